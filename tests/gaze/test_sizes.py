"""Notebook 03's sizes per profile (hri_workbench.gaze.sizes)."""

from __future__ import annotations

import dataclasses

import pytest

import hri_workbench as hw


def test_sizes_refuse_evaluations_that_cut_an_episode():
    sizes = hw.profile("ci").gaze
    with pytest.raises(ValueError, match="multiple of episode_steps"):
        dataclasses.replace(sizes, eval_steps=150)


def test_sizes_grow_from_ci_to_full():
    ci, cls, full = (hw.profile(p).gaze for p in ("ci", "class", "full"))
    assert ci.train_steps < cls.train_steps < full.train_steps == 150_000
    assert full.runs == full.study_runs == 5  # the thesis's 5 runs per row
    assert set(full.windows) == {1, 2, 3, 5, 10, 20, 128}  # Table 3.1's rows
