"""The non-fine-tuned baselines of Table 4.1 (§4.5): HOG-SVR, HOG-IR, VGG-SVR, VGG-IR."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from skimage.color import rgb2gray
from skimage.feature import hog
from skimage.transform import resize
from sklearn.base import clone
from sklearn.dummy import DummyRegressor
from sklearn.model_selection import GridSearchCV
from threadpoolctl import threadpool_limits

from hri_workbench.data.faces import render_heads
from hri_workbench.inverse.baselines import (
    CNNFeatures,
    HOGPyramid,
    make_cnn_ir,
    make_cnn_svr,
    make_hog_ir,
    make_hog_svr,
)
from hri_workbench.regression.backbones import BackboneConfig, build_backbone
from hri_workbench.regression.training import images_to_tensor
from hri_workbench.regression.vanilla import mean_pose_baseline

TINY = BackboneConfig(arch="vgg16", width=0.125, input_size=32, conv_batch_norm=True)


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    # Tiny problems on 2 shared cores: with 2 threads OpenBLAS's SVD (in PCA) and torch's
    # kernels were measured 100x+ slower than with one (busy-waiting threads).
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    with threadpool_limits(limits=1):
        yield
    torch.set_num_threads(n)


@pytest.fixture(scope="module")
def heads64():
    return render_heads(
        120, n_identities=6, image_size=64, seed=3, progress=False, use_cache=False, n_workers=1
    )


@pytest.fixture(scope="module")
def heads32():
    return render_heads(
        120, n_identities=6, image_size=32, seed=4, progress=False, use_cache=False, n_workers=1
    )


@pytest.fixture(scope="module")
def tiny_net():
    torch.manual_seed(0)
    return build_backbone(TINY)


def _mae(pred, y):
    return float(np.abs(np.asarray(pred) - y).mean())


def _mean_pose_mae(X, y):
    """The better of Table 4.1's (0°, 0°, 0°) and the training mean, on the training set."""
    zeros = mean_pose_baseline(y.shape[1]).fit(X.reshape(len(X), -1), y)
    mean = DummyRegressor(strategy="mean").fit(X.reshape(len(X), -1), y)
    flat = X.reshape(len(X), -1)
    return min(_mae(zeros.predict(flat), y), _mae(mean.predict(flat), y))


# ------------------------------------------------------------------------------------- p-HOG


def _formula(side, levels, o, ppc, cpb):
    total = 0
    for f in levels:
        s = side if f == 1 else round(side / f)
        n = s // ppc - cpb + 1
        total += max(0, n) ** 2
    return o * cpb * cpb * total


@pytest.mark.parametrize(
    ("side", "expected"),
    [(64, 8 * 4 * (7**2 + 3**2 + 1**2)), (32, 8 * 4 * (3**2 + 1**2))],
)
def test_default_pyramid_dimension_follows_the_formula(side, expected, heads64, heads32):
    images = (heads64 if side == 64 else heads32).images[:5]
    pyr = HOGPyramid().fit(images)
    feats = pyr.transform(images)
    assert expected == _formula(side, (1, 2, 4), 8, 8, 2)
    assert pyr.n_features_out_ == expected == HOGPyramid.output_dim((side, side))
    assert feats.shape == (5, expected) and feats.dtype == np.float32
    if side == 64:
        assert expected == 1888  # the thesis's p-HOG dimension (§4.5)
        assert pyr.skipped_levels_ == []
    else:
        assert pyr.skipped_levels_ == [4.0]  # 8 px: no 2x2 block of 8-px cells


@pytest.mark.parametrize("side", [64, 32])
def test_other_layouts_follow_the_formula(side, heads64, heads32):
    images = (heads64 if side == 64 else heads32).images[:3]
    pyr = HOGPyramid(levels=(1, 2), orientations=9, pixels_per_cell=4, cells_per_block=(3, 3))
    feats = pyr.fit_transform(images)
    assert feats.shape == (3, _formula(side, (1, 2), 9, 4, 3))


def test_pyramid_equals_hand_stacked_skimage_hog(heads64):
    images = heads64.images[:4]
    feats = HOGPyramid().fit(images).transform(images)
    grey = rgb2gray(images[2])
    kw = dict(orientations=8, pixels_per_cell=(8, 8), cells_per_block=(2, 2), block_norm="L2-Hys")
    levels = [grey, resize(grey, (32, 32), anti_aliasing=True)]
    levels.append(resize(grey, (16, 16), anti_aliasing=True))
    expected = np.concatenate([hog(level, **kw) for level in levels]).astype(np.float32)
    np.testing.assert_array_equal(feats[2], expected)


def test_pyramid_validates_its_inputs(heads64, heads32):
    images = heads64.images[:3]
    with pytest.raises(ValueError, match="uint8"):
        HOGPyramid().fit(images.astype(np.float32))
    with pytest.raises(ValueError, match="uint8"):
        HOGPyramid().fit(images[0])
    with pytest.raises(ValueError, match="RGB"):
        HOGPyramid().fit(images[..., :1])
    pyr = HOGPyramid().fit(images)
    with pytest.raises(ValueError, match="uint8"):
        pyr.transform(images.astype(np.float64))
    with pytest.raises(ValueError, match=r"fitted on \(64, 64, 3\)"):
        pyr.transform(heads32.images[:2])
    with pytest.raises(ValueError, match="no level"):
        HOGPyramid(levels=(8,)).fit(heads32.images[:2])
    with pytest.raises(ValueError, match="levels"):
        HOGPyramid(levels=(0.5,)).fit(images)
    with pytest.raises(ValueError, match="pixels_per_cell"):
        HOGPyramid(pixels_per_cell=0).fit(images)
    with pytest.raises(Exception, match="not fitted"):
        HOGPyramid().transform(images)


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


def test_cnn_features_equal_net_features_and_leave_the_net_alone(tiny_net, heads32):
    X = heads32.images[:20]
    tiny_net.train()
    before = {k: v.clone() for k, v in tiny_net.state_dict().items()}
    feats = CNNFeatures(tiny_net, batch_size=8).fit(X).transform(X)  # 3 mini-batches

    assert tiny_net.training  # mode restored
    after = tiny_net.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)  # BN statistics included

    tiny_net.eval()
    with torch.no_grad():
        direct = tiny_net.features(images_to_tensor(X)).numpy()
    tiny_net.train()
    assert feats.shape == (20, tiny_net.feature_dim) and feats.dtype == np.float32
    np.testing.assert_allclose(feats, direct, rtol=1e-5, atol=1e-6)

    tiny_net.eval()
    CNNFeatures(tiny_net).fit(X).transform(X)
    assert not tiny_net.training  # eval mode kept too
    tiny_net.train()


def test_cnn_features_validate_inputs(tiny_net, heads64, heads32):
    with pytest.raises(ValueError, match="network takes"):
        CNNFeatures(tiny_net).fit(heads64.images[:2])
    with pytest.raises(ValueError, match="uint8"):
        CNNFeatures(tiny_net).fit(heads32.images[:2].astype(np.float32))
    with pytest.raises(TypeError, match="RegressionNet"):
        CNNFeatures(object()).fit(heads32.images[:2])
    with pytest.raises(ValueError, match="batch_size"):
        CNNFeatures(tiny_net, batch_size=0).fit(heads32.images[:2])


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


# ------------------------------------------------------------------------- sklearn conventions


def test_every_pipeline_can_be_cloned(tiny_net):
    pipelines = [
        make_hog_svr(),
        make_hog_svr(search=True),
        make_hog_ir(pca_components=32),
        make_cnn_svr(tiny_net, pca_components=16),
        make_cnn_ir(tiny_net, n_components=3),
    ]
    for pipe in pipelines:
        copy = clone(pipe)
        assert type(copy) is type(pipe)
        assert [name for name, _ in copy.steps] == [name for name, _ in pipe.steps]
        assert copy.get_params().keys() == pipe.get_params().keys()
    pyr = clone(HOGPyramid(levels=(1, 2), orientations=9))
    assert pyr.get_params()["orientations"] == 9 and pyr.levels == (1, 2)
