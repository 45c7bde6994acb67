"""The features of a pretrained network, not fine-tuned (hri_workbench.inverse.cnn_features)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from sklearn.base import clone

from hri_workbench.inverse.cnn_features import CNNFeatures
from hri_workbench.regression.training import images_to_tensor

pytestmark = pytest.mark.usefixtures("one_thread")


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


def test_a_clone_copies_the_network_and_gives_the_same_features(tiny_net, heads32):
    X = heads32.images[:6]
    feats = CNNFeatures(tiny_net).fit(X).transform(X)
    copy = clone(CNNFeatures(tiny_net).fit(X))
    assert not hasattr(copy, "n_features_out_")  # unfitted
    assert copy.net is not tiny_net  # deep-copied: fitting a clone never touches the original
    np.testing.assert_allclose(copy.fit(X).transform(X), feats, rtol=1e-6)
