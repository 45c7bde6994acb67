"""The chapter-6 grids: they load, match their profile's sizes, and every configuration is valid."""

from __future__ import annotations

import dataclasses

import pytest

import hri_workbench as hw
from hri_workbench.analysis import runs
from hri_workbench.analysis.problems import PREPROCESSING
from hri_workbench.regression.backbones import BackboneConfig


@pytest.mark.parametrize("name", ["ci", "class", "full"])
def test_each_profiles_grid_matches_its_sizes(name):
    sizes = hw.profile(name).analysis
    grid = hw.study.load_grid(sizes.grid)
    assert grid.run == "analysis.deep_regression" and grid.profile == name
    assert len(grid.seeds) == sizes.runs
    for config in grid.configs:
        assert config["profile"] == name
        if config.get("early_stopping") is False:
            assert config["epochs"] == sizes.curve_epochs


@pytest.mark.parametrize("name", ["ci", "class", "full"])
def test_every_configuration_builds_its_network(name):
    grid = hw.study.load_grid(hw.profile(name).analysis.grid)
    for config in grid.configs:
        runs._checked(config)
        trunk = BackboneConfig(arch=config["network"], width=0.125, input_size=64)
        dataclasses.replace(trunk, **runs._variant(config)).resolved()  # raises when invalid
        assert (
            config.get("preprocessing", PREPROCESSING[config["problem"]][0])
            in (PREPROCESSING[config["problem"]])
        )


def test_the_full_grid_is_the_thesiss_study():
    grid = hw.study.load_grid("analysis-full")
    assert len(grid.runs) == 655  # "more than 600 experimental runs" (§6.2.3)
    networks = {(c["network"], c["problem"]) for c in grid.configs}
    assert len(networks) == 6
