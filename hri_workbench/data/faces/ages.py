"""Rendered heads that age: the synthetic analogue of CACD for the age estimation of thesis §5.4.2.

CACD (the thesis's [21]) shows 2 000 celebrities in photographs taken from 2004 to 2013, each
labelled with the year of the photograph minus the year of birth. Our analogue: each synthetic
person (:func:`~.head.sample_identities`) gets an age in 2004, uniform over
:data:`AGE_RANGE` less ``years``, and is rendered at ``years`` successive ages; what changes with
age is visible (:func:`age_identity`): the hair and brows turn grey, the skin darkens slightly
and the jaw grows longer and wider. Nothing else tells the age (every other trait is the
person's), so the task is to read those cues.

The labels returned are the true ages; the web-like label noise (a wrong person, a wrong date) is
:func:`hri_workbench.robust.outliers.web_age_labels`.

This age model is ours: the thesis gives no model of how a face ages (CACD is photographs).
"""

from __future__ import annotations

import dataclasses
from dataclasses import fields

import numpy as np

from ...profiles import n_cores
from ...progress import progress_bar
from ...validation import check_int
from ..cache import cached_arrays
from .dataset import RENDERER_VERSION, HeadPoseData, _draw_params
from .head import BROW, EAR, HAIR, LIPS, NECK, SKIN, HeadIdentity, sample_identities
from .renderer import render_parallel

__all__ = ["AGE_RANGE", "age_identity", "render_aged_heads"]

#: The ages of the synthetic people, in years (CACD's celebrities are about 14 to 62).
AGE_RANGE = (14.0, 62.0)

#: The grey that hair turns to.
_GREY = np.array([200.0, 200.0, 195.0])

#: Bumped whenever :func:`age_identity` changes, so that old caches are not reused.
AGE_MODEL_VERSION = 1


def _ageing(age: float) -> tuple[float, float]:
    """(greying in [0, 1], ageing t in [0, 1]) at ``age``: grey from 30, fully at 60."""
    lo, hi = AGE_RANGE
    grey = float(np.clip((age - 30.0) / 30.0, 0.0, 1.0))
    return grey, float(np.clip((age - lo) / (hi - lo), 0.0, 1.0))


def age_identity(person: HeadIdentity, age: float, index: int) -> HeadIdentity:
    """``person`` at ``age`` (years), as a new identity numbered ``index``.

    Hair and brows blend towards grey (from 30 years, fully at 60), the skin (and lips, ears,
    neck) darkens by up to 12 %, the jaw's vertical semi-axis grows by up to 15 % and its width
    by up to 8 % over :data:`AGE_RANGE`.
    """
    grey, t = _ageing(age)
    pal = person.palette.astype(float).copy()
    pal[HAIR] = (1 - grey) * pal[HAIR] + grey * _GREY
    pal[BROW] = (1 - grey) * pal[BROW] + grey * _GREY * 0.85
    for part in (SKIN, LIPS, EAR, NECK):
        pal[part] = pal[part] * (1 - 0.12 * t)
    jx, jy, jz = person.jaw
    return dataclasses.replace(
        person,
        index=int(index),
        jaw=(jx * (1 + 0.08 * t), jy, jz * (1 + 0.15 * t)),
        palette=np.clip(np.round(pal), 0, 255).astype(np.uint8),
    )


def render_aged_heads(
    n_images: int,
    *,
    n_people: int = 50,
    years: int = 10,
    pose: str = "frontal",
    image_size: int = 64,
    seed: int = 0,
    n_workers: int | None = None,
    progress: bool = True,
    use_cache: bool = True,
) -> tuple[HeadPoseData, np.ndarray]:
    """Render ``n_images`` heads of ``n_people`` people at ``years`` successive ages (cached).

    Parameters
    ----------
    n_images : int
    n_people : int
        Distinct people; ``HeadPoseData.identity`` is the person (for identity-disjoint splits).
    years : int
        Successive ages (one per year) at which each person is rendered; CACD spans 10 years.
    pose : str
        The pose sampler (:func:`~.poses.sample_poses`); near-frontal by default, as the faces
        a face detector finds.
    image_size : int
    seed : int
        People, their ages and the per-image draws.
    n_workers : int, optional
    progress : bool
    use_cache : bool
        Read and write ``<cache>/aged-heads/``.

    Returns
    -------
    (HeadPoseData, ndarray)
        The images and the true age of each (years, float64).
    """
    check_int(n_images, "n_images", low=1)
    check_int(n_people, "n_people", low=1)
    check_int(years, "years", low=1, high=int(AGE_RANGE[1] - AGE_RANGE[0]))
    params = dict(
        version=RENDERER_VERSION,
        age_model=AGE_MODEL_VERSION,
        n_images=int(n_images),
        n_people=int(n_people),
        years=int(years),
        pose=pose,
        image_size=int(image_size),
        seed=int(seed),
    )

    def build():
        people = sample_identities(n_people, seed=seed)
        rng = np.random.default_rng([seed, 7])
        first = rng.integers(int(AGE_RANGE[0]), int(AGE_RANGE[1]) - years + 2, size=n_people)
        identities = [
            age_identity(people[p], first[p] + y, p * years + y)
            for p in range(n_people)
            for y in range(years)
        ]
        draws = _draw_params(n_images, n_people * years, pose, False, 0.01, seed)
        workers = n_workers if n_workers is not None else n_cores()
        with progress_bar(
            total=n_images, desc="rendering aged heads", unit="img", disable=not progress
        ) as bar:
            out = render_parallel(
                identities, draws, image_size, n_workers=workers, progress=bar.update
            )
        k = np.asarray(draws.identity)
        return {
            **out,
            "pose": draws.pose.astype(np.float32),
            "identity": (k // years).astype(np.int32),
            "age": (first[k // years] + k % years).astype(np.float64),
        }

    arrays = cached_arrays("aged-heads", params, build, use_cache=use_cache)
    data = HeadPoseData(**{f.name: arrays[f.name] for f in fields(HeadPoseData)})
    return data, np.asarray(arrays["age"], dtype=np.float64)
