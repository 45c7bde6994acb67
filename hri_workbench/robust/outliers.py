"""Outliers generated in controlled conditions (thesis §5.4.4), and McGill-like yaw labels (§5.4.3).

To find DeepGUM's breakdown point, §5.4.4 corrupts the (outlier-free) facial landmarks of LFW
and NET with three kinds of synthetic outliers, at a given percentage:

- **NGO** (normally generated outliers, :func:`ngo`): a percentage of the landmarks, "selected
  regardless of whether they belong to the same image or not", is shifted by a distance
  d ~ N(25, 2) pixels in a uniformly chosen direction (a click slightly off);
- **l-UGO** (local uniformly generated outliers, :func:`l_ugo`): the same selection, but each
  selected landmark is moved to a position uniform over the image (a missed or misunderstood
  point). The thesis says "sampling the distance d from a uniform distribution over the image";
  we read it as a new *position* uniform over the image, the usual meaning of uniform noise;
- **g-UGO** (global UGO, :func:`g_ugo`): a percentage of the *images* is selected and all their
  landmarks are moved to uniform positions (a broken annotation file or sensor).

Conventions (all functions):

- landmarks are an array (N, J, 2) of pixel positions (x, y) in images of side S
  (``image_size``); the image is the square [0, S)²;
- the number of corrupted items is exactly :func:`n_corrupted` ``(rate, n)`` = round(rate · n)
  (Python's ``round``, halves to even) with n = N·J landmarks for NGO and l-UGO and n = N
  images for g-UGO, chosen uniformly without replacement;
- ``seed`` is anything :func:`numpy.random.default_rng` accepts: an int (the default 0, so
  that a call is reproducible), ``None`` (fresh entropy) or a :class:`numpy.random.Generator`,
  which is used as is (and advanced);
- the input is never modified: each function returns a new float64 array and a boolean mask
  (N, J), True where a landmark was corrupted (whole rows for g-UGO); :func:`image_mask` gives
  the image-level mask ``mask.any(axis=1)``.

§5.4.4 ends with "The first and the last types of outlier contamination employ landmark-wise
r_n, while the second uses image-wise r_n"; in the order listed (NGO, l-UGO, g-UGO) this would
make l-UGO image-wise and g-UGO landmark-wise, the opposite of what the corruptions are. We read
it in the order of Fig. 5.8's plots (l-UGO, g-UGO, NGO): :data:`GRANULARITY` maps NGO and l-UGO
to landmark-wise and g-UGO to image-wise r_n (see
:class:`~hri_workbench.regression.gum.GaussianUniformMixture`).

:func:`two_step_labels` imitates the annotation noise of the McGill yaw labels (§5.4.3).
"""

from __future__ import annotations

import numpy as np

from ..validation import check_int, check_real

__all__ = [
    "GRANULARITY",
    "OUTLIER_TYPES",
    "corrupt",
    "g_ugo",
    "image_mask",
    "l_ugo",
    "n_corrupted",
    "ngo",
    "two_step_labels",
    "web_age_labels",
]


# --------------------------------------------------------------------------------------------
# checks


def _check_rate(rate) -> float:
    return check_real(rate, "rate", low=0, high=1)


def _check_positive(value, name: str) -> float:
    return check_real(value, name, low=0, low_open=True)


def _check_landmarks(landmarks) -> np.ndarray:
    """A float64 *copy* of the landmarks, checked to be a finite (N, J, 2) array."""
    try:
        arr = np.array(landmarks, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"landmarks must be an array of numbers: {exc}") from exc
    if arr.ndim != 3 or arr.shape[2] != 2:
        raise ValueError(
            f"landmarks must have shape (N, J, 2) (pixel positions x, y), got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        n, j, _ = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"landmarks contain NaN or infinity (first at image {n}, landmark {j})")
    return arr


def n_corrupted(rate: float, n: int) -> int:
    """How many of ``n`` items a ``rate`` corrupts: round(rate · n), halves to even.

    Parameters
    ----------
    rate : float in [0, 1]
    n : int >= 0
        N·J landmarks (NGO, l-UGO), N images (g-UGO) or N labels (:func:`two_step_labels`).

    Returns
    -------
    int
    """
    rate = _check_rate(rate)
    return round(rate * check_int(n, "n", low=0))


def image_mask(mask) -> np.ndarray:
    """Image-level mask (N,) from a landmark mask (N, J): True where any landmark was corrupted.

    Parameters
    ----------
    mask : array-like of bool, shape (N, J)
        As returned by :func:`ngo`, :func:`l_ugo` or :func:`g_ugo`.

    Returns
    -------
    ndarray of bool, shape (N,)
        ``mask.any(axis=1)``.
    """
    m = np.asarray(mask)
    if m.ndim != 2 or m.dtype != bool:
        raise ValueError(f"mask must be a boolean array (N, J), got {m.dtype} of shape {m.shape}")
    return m.any(axis=1)


# --------------------------------------------------------------------------------------------
# the three outlier types of §5.4.4


def _pick_landmarks(rng, shape, rate) -> tuple[np.ndarray, np.ndarray]:
    """round(rate · N·J) flat landmark indices, uniformly among all, and their (N, J) mask."""
    N, J = shape
    k = n_corrupted(rate, N * J)
    idx = rng.choice(N * J, size=k, replace=False)
    mask = np.zeros(N * J, dtype=bool)
    mask[idx] = True
    return idx, mask.reshape(N, J)


def ngo(
    landmarks,
    rate: float,
    image_size: float,
    seed=0,
    mean: float = 25.0,
    std: float = 2.0,
    reference_size: float = 224,
) -> tuple[np.ndarray, np.ndarray]:
    """Normally generated outliers (NGO, §5.4.4): landmarks shifted by d ~ N(mean, std) pixels.

    Exactly round(rate · N·J) landmarks, chosen uniformly among all N·J (regardless of the
    image they belong to), are each moved by a distance d in a direction drawn uniformly in
    [0, 2π). The thesis gives d ~ N(25, 2) pixels, which we read as mean 25 and *standard
    deviation* 2, for its face images; we assume those were the network's 224 × 224 input
    (the thesis does not say), so d is scaled by ``image_size / reference_size``:
    d ~ N(mean, std) · image_size / reference_size. Shifted landmarks are not clipped to the
    image (clipping would change the distance distribution). A negative draw of d (probability
    ~10⁻³⁶ with the defaults) moves the landmark the other way by |d|.

    Parameters
    ----------
    landmarks : array-like of shape (N, J, 2)
        Pixel positions (x, y).
    rate : float in [0, 1]
        Fraction of the N·J landmarks to corrupt.
    image_size : float > 0
        Side S of the images, in pixels.
    seed : int, numpy.random.Generator or None, default 0
        Passed to :func:`numpy.random.default_rng`.
    mean, std : float, default 25.0 and 2.0
        Distance distribution, in pixels of a ``reference_size`` image.
    reference_size : float > 0, default 224
        The image side that ``mean`` and ``std`` refer to.

    Returns
    -------
    corrupted : ndarray of shape (N, J, 2), float64
        A new array; the unselected landmarks are unchanged.
    mask : ndarray of bool, shape (N, J)
        True for the shifted landmarks.
    """
    X = _check_landmarks(landmarks)
    rate = _check_rate(rate)
    image_size = _check_positive(image_size, "image_size")
    reference_size = _check_positive(reference_size, "reference_size")
    check_real(mean, "mean")
    check_real(std, "std", low=0)
    rng = np.random.default_rng(seed)
    idx, mask = _pick_landmarks(rng, X.shape[:2], rate)
    d = rng.normal(mean, std, size=len(idx)) * (image_size / reference_size)
    angle = rng.uniform(0.0, 2.0 * np.pi, size=len(idx))
    flat = X.reshape(-1, 2)  # a view of the copy
    flat[idx] += d[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
    return X, mask


def l_ugo(landmarks, rate: float, image_size: float, seed=0) -> tuple[np.ndarray, np.ndarray]:
    """Local uniformly generated outliers (l-UGO, §5.4.4): landmarks moved anywhere in the image.

    Exactly round(rate · N·J) landmarks, chosen uniformly among all N·J, are each replaced by a
    position drawn uniformly over the image [0, S)².

    Parameters
    ----------
    landmarks : array-like of shape (N, J, 2)
        Pixel positions (x, y).
    rate : float in [0, 1]
        Fraction of the N·J landmarks to corrupt.
    image_size : float > 0
        Side S of the images, in pixels.
    seed : int, numpy.random.Generator or None, default 0
        Passed to :func:`numpy.random.default_rng`.

    Returns
    -------
    corrupted : ndarray of shape (N, J, 2), float64
        A new array; the unselected landmarks are unchanged.
    mask : ndarray of bool, shape (N, J)
        True for the replaced landmarks (a replacement may by chance land near the truth).
    """
    X = _check_landmarks(landmarks)
    rate = _check_rate(rate)
    image_size = _check_positive(image_size, "image_size")
    rng = np.random.default_rng(seed)
    idx, mask = _pick_landmarks(rng, X.shape[:2], rate)
    X.reshape(-1, 2)[idx] = rng.uniform(0.0, image_size, size=(len(idx), 2))
    return X, mask


def g_ugo(landmarks, rate: float, image_size: float, seed=0) -> tuple[np.ndarray, np.ndarray]:
    """Global uniformly generated outliers (g-UGO, §5.4.4): whole images with uniform landmarks.

    Exactly round(rate · N) images, chosen uniformly among the N, have all their J landmarks
    replaced by positions drawn uniformly over the image [0, S)².

    Parameters
    ----------
    landmarks : array-like of shape (N, J, 2)
        Pixel positions (x, y).
    rate : float in [0, 1]
        Fraction of the N images to corrupt.
    image_size : float > 0
        Side S of the images, in pixels.
    seed : int, numpy.random.Generator or None, default 0
        Passed to :func:`numpy.random.default_rng`.

    Returns
    -------
    corrupted : ndarray of shape (N, J, 2), float64
        A new array; the unselected images are unchanged.
    mask : ndarray of bool, shape (N, J)
        True on the whole rows of the corrupted images (:func:`image_mask` gives them as (N,)).
    """
    X = _check_landmarks(landmarks)
    rate = _check_rate(rate)
    image_size = _check_positive(image_size, "image_size")
    rng = np.random.default_rng(seed)
    N, J, _ = X.shape
    rows = rng.choice(N, size=n_corrupted(rate, N), replace=False)
    X[rows] = rng.uniform(0.0, image_size, size=(len(rows), J, 2))
    mask = np.zeros((N, J), dtype=bool)
    mask[rows] = True
    return X, mask


OUTLIER_TYPES = {"NGO": ngo, "l-UGO": l_ugo, "g-UGO": g_ugo}
"""The generators of §5.4.4 by the thesis's names."""

GRANULARITY = {"NGO": "landmark", "l-UGO": "landmark", "g-UGO": "image"}
"""The granularity of r_n used against each outlier type (our reading of §5.4.4, see above)."""


def corrupt(
    kind: str, landmarks, rate: float, image_size: float, seed=0, **kwargs
) -> tuple[np.ndarray, np.ndarray]:
    """Corrupt landmarks with the outlier type named ``kind`` (a key of :data:`OUTLIER_TYPES`).

    Parameters
    ----------
    kind : {"NGO", "l-UGO", "g-UGO"}
    landmarks, rate, image_size, seed
        As for :func:`ngo`, :func:`l_ugo` and :func:`g_ugo`.
    **kwargs
        Passed on (e.g. ``mean``, ``std``, ``reference_size`` for NGO).

    Returns
    -------
    corrupted : ndarray of shape (N, J, 2)
    mask : ndarray of bool, shape (N, J)
    """
    try:
        fn = OUTLIER_TYPES[kind]
    except (KeyError, TypeError):
        raise ValueError(f"kind must be one of {sorted(OUTLIER_TYPES)}, got {kind!r}") from None
    return fn(landmarks, rate, image_size, seed=seed, **kwargs)


# --------------------------------------------------------------------------------------------
# McGill-like yaw labels (§5.4.3)


def two_step_labels(
    angles,
    rate: float,
    seed=0,
    noise_std: float = 3.0,
    low: float = -90.0,
    high: float = 90.0,
    min_error: float = 20.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Yaw labels corrupted like McGill's two-step annotation (§5.4.3).

    McGill's yaw labels come from "a two-step labeling procedure that, first, automatically
    provides the most probable angle as well as a degree of confidence, and then the final
    label is chosen by a human annotator among the plausible angle values". The thesis gives no
    noise model; ours is the one its Fig. 5.7 suggests (a Gaussian bulk of errors and a flat
    floor of large ones, which DeepGUM models):

    1. *the annotator picks the right plausible value*: every label is the true angle plus
       Gaussian noise of standard deviation ``noise_std`` (the spread of the plausible values
       around the truth), clipped to [low, high];
    2. *the annotator picks a wrong plausible value*: exactly round(rate · N) labels, chosen
       uniformly, are replaced by a value drawn uniformly over the part of [low, high] at
       least ``min_error`` degrees away from the true angle (so that every replaced label is
       really far off).

    Parameters
    ----------
    angles : array-like of shape (N,)
        True yaw angles in degrees, inside [low, high].
    rate : float in [0, 1]
        Fraction of the labels that get a wrong value.
    seed : int, numpy.random.Generator or None, default 0
        Passed to :func:`numpy.random.default_rng`.
    noise_std : float >= 0, default 3.0
        Standard deviation (degrees) of the noise of every label.
    low, high : float, default -90.0 and 90.0
        Range of the yaw (McGill: −90° to 90°); every label lies inside it.
    min_error : float, default 20.0
        Smallest error (degrees) of a wrong label; 0 <= min_error < (high − low) / 2.

    Returns
    -------
    labels : ndarray of shape (N,), float64
        A new array.
    mask : ndarray of bool, shape (N,)
        True for the round(rate · N) labels replaced in step 2.
    """
    try:
        t = np.array(angles, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"angles must be an array of numbers: {exc}") from exc
    if t.ndim != 1:
        raise ValueError(f"angles must be 1-D (N,), got shape {t.shape}")
    rate = _check_rate(rate)
    check_real(low, "low")
    check_real(high, "high")
    if not low < high:
        raise ValueError(f"low must be smaller than high, got low={low!r}, high={high!r}")
    check_real(noise_std, "noise_std", low=0)
    # at most half the range away from every angle: a wrong label always has room
    check_real(min_error, "min_error", low=0, high=(high - low) / 2, high_open=True)
    if not np.isfinite(t).all():
        raise ValueError(
            f"angles contain NaN or infinity (first at {np.flatnonzero(~np.isfinite(t))[0]})"
        )
    outside = (t < low) | (t > high)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise ValueError(
            f"angles must lie in [low, high] = [{low:g}, {high:g}], got {t[i]!r} at {i}"
        )

    rng = np.random.default_rng(seed)
    N = len(t)
    labels = np.clip(t + rng.normal(0.0, noise_std, size=N), low, high)
    idx = rng.choice(N, size=n_corrupted(rate, N), replace=False)
    # uniform over [low, t − m] ∪ [t + m, high]: a point u of [0, a + b) of the two lengths
    ti = t[idx]
    a = np.maximum(ti - min_error - low, 0.0)
    b = np.maximum(high - ti - min_error, 0.0)
    u = rng.uniform(0.0, 1.0, size=len(idx)) * (a + b)
    labels[idx] = np.where(u < a, low + u, ti + min_error + (u - a))
    labels = np.clip(labels, low, high)  # only rounding can step outside
    mask = np.zeros(N, dtype=bool)
    mask[idx] = True
    return labels, mask


def web_age_labels(
    ages,
    rate: float,
    seed=0,
    low: float = 14.0,
    high: float = 62.0,
    min_error: float = 10.0,
    noise_std: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Age labels corrupted as CACD's are, collected from search engines (§5.4.2).

    CACD labels each image with the year of the photograph minus the celebrity's year of birth;
    "it assumes that the automatically collected and annotated images show the right celebrity
    and that the time-stamp and date of birth are correct" (§5.4.2). The thesis gives no noise
    model; ours: every label is off by a little (``noise_std`` years: a birthday late in the
    year, a photograph dated by its upload), and round(rate · N) of them, chosen uniformly,
    show another person or carry a wrong date, their label uniform over the ages [low, high] at
    least ``min_error`` years from the truth. It is :func:`two_step_labels` with ages for
    angles; the validation and test labels of CACD were cleaned by hand, so only the training
    labels are corrupted.

    Returns
    -------
    labels : ndarray (N,), float64
    mask : ndarray of bool (N,)
        True for the round(rate · N) far-off labels.
    """
    return two_step_labels(
        ages, rate, seed=seed, noise_std=noise_std, low=low, high=high, min_error=min_error
    )
