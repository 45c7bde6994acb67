"""The features of a pretrained network, not fine-tuned: the input of VGG-SVR and VGG-IR (§4.5).

Table 4.1's VGG-SVR and VGG-IR fit their regressor "on the output of the network pretrained for
classification", with its softmax layer removed and *no fine-tuning*. Here the network is a
:class:`~hri_workbench.regression.backbones.RegressionNet` whose trunk comes from
:func:`~hri_workbench.regression.pretraining.pretrain_classification` (our stand-in for
ImageNet); :class:`CNNFeatures` is the batched, gradient-free ``net.features(x)`` of it as a
scikit-learn transformer.
"""

from __future__ import annotations

import numpy as np
import torch
from sklearn.base import BaseEstimator, TransformerMixin

from ..regression.training import check_uint8_images, images_to_tensor
from ..validation import check_int

__all__ = ["CNNFeatures"]


class CNNFeatures(TransformerMixin, BaseEstimator):
    """The features of a pretrained network, not fine-tuned: the input of VGG-SVR and VGG-IR.

    ``transform(images)`` returns ``net.features(x)`` — the representation that enters the
    network's BN + REG layers, i.e. the network with its classification (softmax) head removed —
    computed in eval mode, without gradients, in mini-batches of ``batch_size`` on the network's
    device, ``x`` being :func:`~hri_workbench.regression.training.images_to_tensor` of the uint8
    images. The network's weights are never changed and its train/eval mode is restored after
    each call. ``fit`` only checks the network and records the feature dimension.

    Parameters
    ----------
    net : RegressionNet
        A network with a ``features`` method and a ``config`` (``input_size``, ``in_channels``),
        e.g. ``build_backbone(cfg)`` with :func:`~hri_workbench.regression.pretraining.
        load_pretrained` weights, or the ``net_`` of a fitted ``DeepRegressor``. Note that
        ``sklearn.base.clone`` deep-copies it (it is not an estimator).
    batch_size : int, default=256

    Attributes
    ----------
    n_features_out_ : int
        The network's ``feature_dim``.
    n_features_in_ : int
        S · S · C.
    """

    def __init__(self, net=None, batch_size: int = 256):
        self.net = net
        self.batch_size = batch_size

    def _checked_net(self):
        """The network, checked to be a RegressionNet; the batch size checked too."""
        net = self.net
        if hasattr(net, "net_") and not isinstance(net, torch.nn.Module):
            raise TypeError(
                "CNNFeatures needs the network itself: pass the fitted DeepRegressor's net_"
            )
        if not isinstance(net, torch.nn.Module) or not callable(getattr(net, "features", None)):
            raise TypeError(
                f"net must be a RegressionNet (a torch module with .features), got "
                f"{type(net).__name__}"
            )
        check_int(self.batch_size, "batch_size", low=1)
        return net

    def _check_X(self, X, net) -> np.ndarray:
        """uint8 images of the network's input shape."""
        X = check_uint8_images(X, "X")
        cfg = getattr(net, "config", None)
        if cfg is not None:
            expected = (cfg.input_size, cfg.input_size, cfg.in_channels)
            if tuple(X.shape[1:]) != expected:
                raise ValueError(
                    f"X has images of shape {tuple(X.shape[1:])}, but the network takes {expected}"
                )
        return X

    def fit(self, X, y=None):
        """Check the network and the images; nothing is learnt."""
        net = self._checked_net()
        X = self._check_X(X, net)
        self.n_features_in_ = int(np.prod(X.shape[1:]))
        dim = getattr(net, "feature_dim", None)
        self.n_features_out_ = int(dim) if dim is not None else self.transform(X[:1]).shape[1]
        return self

    def transform(self, X) -> np.ndarray:
        """``net.features`` of the images, (N, feature_dim) float32."""
        net = self._checked_net()
        X = self._check_X(X, net)
        try:
            device = next(net.parameters()).device
        except StopIteration:
            device = torch.device("cpu")
        was_training = net.training
        net.eval()
        try:
            with torch.no_grad():
                out = [
                    net.features(images_to_tensor(X[s : s + self.batch_size]).to(device))
                    .reshape(min(self.batch_size, len(X) - s), -1)
                    .cpu()
                    .numpy()
                    for s in range(0, len(X), self.batch_size)
                ]
        finally:
            net.train(was_training)
        return np.concatenate(out).astype(np.float32, copy=False)
