"""Fixtures shared by the chapter-2 tests: cameras and boxes of known geometry."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.utils import estimator_checks


def _look_at_camera(centre, target, focal=800.0, size=(640, 480)):
    centre, target = np.asarray(centre, float), np.asarray(target, float)
    forward = (target - centre) / np.linalg.norm(target - centre)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    R = np.stack([right, down, forward])
    K = np.array([[focal, 0, size[0] / 2], [0, focal, size[1] / 2], [0, 0, 1.0]])
    return {"K": K, "R": R, "t": -R @ centre, "size": size}


def _project(camera, X):
    cam = X @ camera["R"].T + camera["t"]
    uv = cam @ camera["K"].T
    return uv[..., :2] / uv[..., 2:]


def _boxes_of(camera, ground, height=1.7, half_width=0.25):
    feet = _project(camera, np.c_[ground, np.zeros(len(ground))])
    head = _project(camera, np.c_[ground, np.full(len(ground), height)])
    w = half_width * (feet[:, 1] - head[:, 1]) / height
    return np.c_[feet[:, 0] - w, head[:, 1], feet[:, 0] + w, feet[:, 1]]


@pytest.fixture(scope="session")
def look_at_camera():
    """``look_at_camera(centre, target, focal=800, size=(640, 480))``: an upright pinhole camera
    dict at ``centre`` looking at ``target`` (world z up)."""
    return _look_at_camera


@pytest.fixture(scope="session")
def boxes_of():
    """``boxes_of(camera, ground (N, 2), height=1.7, half_width=0.25)``: boxes (N, 4) whose bottom
    centre is the image of the feet at ``ground``."""
    return _boxes_of


# scikit-learn's checks that need no data: what an estimator that takes scenes, sets of
# descriptors or structured examples (not one array X) can still be held to
_API_CHECKS = (
    estimator_checks.check_estimator_cloneable,
    estimator_checks.check_estimator_repr,
    estimator_checks.check_no_attributes_set_in_init,
    estimator_checks.check_parameters_default_constructible,
    estimator_checks.check_get_params_invariance,
    estimator_checks.check_set_params,
    estimator_checks.check_do_not_raise_errors_in_init_or_set_params,
    estimator_checks.check_estimator_tags_renamed,
    estimator_checks.check_valid_tag_types,
    estimator_checks.check_mixin_order,
)


@pytest.fixture(scope="session")
def check_estimator_api():
    """``check_estimator_api(estimator)``: scikit-learn's data-free checks of the estimator API
    (the constructor stores its parameters and nothing else, get/set_params, clone, repr)."""

    def check(estimator):
        name = type(estimator).__name__
        for check_fn in _API_CHECKS:
            check_fn(name, estimator)

    return check
