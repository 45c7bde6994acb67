"""The non-fine-tuned baselines of Table 4.1 (§4.5): HOG-SVR, HOG-IR, VGG-SVR, VGG-IR."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.dummy import DummyRegressor
from sklearn.model_selection import GridSearchCV

from hri_workbench.inverse.baselines import (
    make_cnn_ir,
    make_cnn_svr,
    make_hog_ir,
    make_hog_svr,
)
from hri_workbench.regression.vanilla import mean_pose_baseline

pytestmark = pytest.mark.usefixtures("one_thread")


def _mae(pred, y):
    return float(np.abs(np.asarray(pred) - y).mean())


def _mean_pose_mae(X, y):
    """The better of Table 4.1's (0°, 0°, 0°) and the training mean, on the training set."""
    zeros = mean_pose_baseline(y.shape[1]).fit(X.reshape(len(X), -1), y)
    mean = DummyRegressor(strategy="mean").fit(X.reshape(len(X), -1), y)
    flat = X.reshape(len(X), -1)
    return min(_mae(zeros.predict(flat), y), _mae(mean.predict(flat), y))


# ------------------------------------------------------------------------- HOG-SVR / HOG-IR


@pytest.mark.parametrize("factory", ["svr", "svr_search", "ir"])
def test_hog_pipelines_fit_predict_and_learn(factory, heads64):
    X, y = heads64.images, heads64.pose.astype(np.float64)
    model = {
        "svr": lambda: make_hog_svr(),
        "svr_search": lambda: make_hog_svr(search=True),
        "ir": lambda: make_hog_ir(n_components=2, random_state=0),
    }[factory]()
    pred = model.fit(X, y).predict(X)
    assert pred.shape == y.shape
    assert _mae(pred, y) < _mean_pose_mae(X, y)
    assert model.predict(X[:7]).shape == (7, 3)


def test_hog_svr_search_selects_C_per_angle(heads32):
    X, y = heads32.images, heads32.pose
    model = make_hog_svr(search=True, search_C=(1.0, 100.0)).fit(X, y)
    searches = model.named_steps["svr"].estimators_
    assert len(searches) == 3 and all(isinstance(s, GridSearchCV) for s in searches)
    assert all(s.best_params_["C"] in (1.0, 100.0) for s in searches)


def test_hog_ir_with_pca_on_small_images(heads32):
    X, y = heads32.images, heads32.pose
    model = make_hog_ir(n_components=2, pca_components=16, random_state=0).fit(X, y)
    assert model.named_steps["gllim"].n_features_in_ == 16
    assert model.named_steps["hog"].n_features_out_ == 320
    assert _mae(model.predict(X), y) < _mean_pose_mae(X, y)


def test_defaults_and_parameters_reach_the_estimators():
    svr = make_hog_svr(C=10.0, epsilon=0.5).named_steps["svr"].estimator
    assert (svr.kernel, svr.C, svr.epsilon, svr.gamma) == ("rbf", 10.0, 0.5, "scale")
    assert make_hog_svr().named_steps["svr"].estimator.C == 100.0
    gllim = make_hog_ir().named_steps["gllim"]
    assert (gllim.n_components, gllim.covariance_type) == (50, "diag")
    assert make_hog_ir().named_steps["pca"] == "passthrough"
    assert make_hog_ir(pca_components=64).named_steps["pca"].n_components == 64


# ------------------------------------------------------------------------- VGG-SVR / VGG-IR


def test_cnn_pipelines_fit_and_predict(tiny_net, heads32):
    X, y = heads32.images, heads32.pose
    for model in (
        make_cnn_svr(tiny_net),
        make_cnn_svr(tiny_net, pca_components=16),
        make_cnn_ir(tiny_net, n_components=2, pca_components=16, random_state=0),
    ):
        pred = model.fit(X, y).predict(X)
        assert pred.shape == (120, 3) and np.isfinite(pred).all()
    assert model.named_steps["features"].n_features_out_ == tiny_net.feature_dim
