"""DeepIRConfig's checks."""

from __future__ import annotations

import dataclasses

import pytest


def test_config_errors(tiny_config, tiny_step):
    with pytest.raises(ValueError, match="mirror must be False"):
        tiny_config(network=dataclasses.replace(tiny_step, mirror=True))
    with pytest.raises(ValueError, match="covariance_type"):
        tiny_config(covariance_type="full")
    with pytest.raises(ValueError, match="max_outer"):
        tiny_config(max_outer=-1)
