from __future__ import annotations

import random
import subprocess
import sys
from dataclasses import dataclass

import numpy as np
import pytest
import torch

import hri_workbench as hw
from hri_workbench import profiles


def test_default_profile_is_class(monkeypatch):
    monkeypatch.delenv("HRI_PROFILE", raising=False)
    assert hw.profile().name == "class"


@pytest.mark.parametrize("name", ["ci", "class", "full"])
def test_environment_variable_selects_the_profile(monkeypatch, name):
    monkeypatch.setenv("HRI_PROFILE", name)
    assert hw.profile().name == name
    assert hw.profile("ci").name == "ci"  # an explicit name wins


def test_unknown_profile_is_named_in_the_error(monkeypatch):
    monkeypatch.setenv("HRI_PROFILE", "huge")
    with pytest.raises(ValueError, match=r"HRI_PROFILE is 'huge'.*ci, class, full"):
        hw.profile()
    with pytest.raises(ValueError, match="argument name is 'tiny'"):
        hw.profile("tiny")


def test_sizes_grow_from_ci_to_full():
    ci, cl, full = (hw.profile(n).intro for n in ("ci", "class", "full"))
    assert ci.n_test_samples <= cl.n_test_samples <= full.n_test_samples
    assert ci.coverage_trials <= cl.coverage_trials <= full.coverage_trials
    # ci keeps CI to its budget; a user's class or full run has no deadline to lose its work to
    assert hw.profile("ci").notebook_timeout == 300
    assert hw.profile("class").notebook_timeout is None is hw.profile("full").notebook_timeout


def test_unknown_section_lists_the_known_ones():
    with pytest.raises(AttributeError, match=r"no section 'nonexistent'.*intro"):
        _ = hw.profile("ci").nonexistent


@pytest.mark.parametrize(
    "section", ["intro", "regression", "inverse", "robust", "gaze", "activity"]
)
def test_every_chapter_section_resolves_in_a_fresh_interpreter(section):
    # a notebook asks hw.profile().<section> before importing the module that registers it
    code = f"import hri_workbench as hw; print(type(hw.profile('ci').{section}).__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("Sizes")


def test_to_dict_is_plain_data():
    d = hw.profile("ci").to_dict()
    assert d["name"] == "ci"
    assert d["sections"]["intro"]["n_test_samples"] == hw.profile("ci").intro.n_test_samples


@dataclass(frozen=True)
class _Sizes:
    steps: int


@dataclass(frozen=True)
class _Other:
    steps: int


def test_register_sizes_validates(monkeypatch):
    monkeypatch.setattr(profiles, "_SECTIONS", dict(profiles._SECTIONS))
    with pytest.raises(ValueError, match=r"missing \['full'\]"):
        profiles.register_sizes("toy", {"ci": _Sizes(1), "class": _Sizes(2)})
    with pytest.raises(ValueError, match="one dataclass"):
        profiles.register_sizes("toy", {"ci": _Sizes(1), "class": _Other(2), "full": _Sizes(3)})
    with pytest.raises(ValueError, match="taken by a Profile field"):
        profiles.register_sizes("name", {"ci": _Sizes(1), "class": _Sizes(2), "full": _Sizes(3)})
    profiles.register_sizes("toy", {"ci": _Sizes(1), "class": _Sizes(2), "full": _Sizes(3)})
    assert hw.profile("full").toy.steps == 3


def _draws():
    return random.random(), np.random.rand(), torch.rand(1).item()  # noqa: NPY002


def test_seed_everything_makes_every_generator_repeat():
    rng1 = hw.seed_everything(123)
    first = (*_draws(), rng1.random())
    rng2 = hw.seed_everything(123)
    second = (*_draws(), rng2.random())
    assert first == second
    hw.seed_everything(124)
    assert _draws() != first[:3]


def test_seed_everything_uses_the_machines_cores(monkeypatch):
    hw.seed_everything(0)
    assert torch.get_num_threads() == profiles.n_cores()
    monkeypatch.setenv("HRI_NUM_THREADS", "1")
    hw.seed_everything(0)
    assert torch.get_num_threads() == 1
    monkeypatch.setenv("HRI_NUM_THREADS", "zero")
    with pytest.raises(ValueError, match="HRI_NUM_THREADS"):
        profiles.n_cores()


@pytest.mark.parametrize(
    "seed, error", [(-1, ValueError), (2**32, ValueError), (1.5, TypeError), (True, TypeError)]
)
def test_bad_seeds_are_refused(seed, error):
    with pytest.raises(error, match="seed"):
        hw.seed_everything(seed)


def test_importing_the_package_lets_openmp_threads_sleep_unless_the_user_chose():
    import os
    import subprocess
    import sys

    code = "import os, hri_workbench; print(os.environ['OMP_WAIT_POLICY'])"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "PASSIVE", out.stderr
    env["OMP_WAIT_POLICY"] = "ACTIVE"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "ACTIVE", out.stderr
