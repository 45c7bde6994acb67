"""Arrays into tensors: uint8 images into the network's float input, and their checks.

The loop reads images as uint8 numpy arrays (N, H, W, C), kept so and converted one mini-batch
at a time by :func:`images_to_tensor`, or as float torch tensors (N, C, H, W) already prepared.
Targets and weights become float32 tensors through :func:`float_tensor`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

__all__ = [
    "PIXEL_MEAN",
    "PIXEL_STD",
    "check_image_batch",
    "check_uint8_images",
    "float_tensor",
    "images_to_tensor",
]

#: Normalisation of :func:`images_to_tensor`: pixels are scaled to [0, 1], then standardised with
#: this mean and standard deviation in every channel, so that inputs lie in [-2, 2]. Fixed
#: constants (not dataset statistics) so that any uint8 mini-batch converts on its own; the thesis's
#: VGG-16 and ResNet-50 subtract ImageNet's channel means instead, which the backbones of the
#: workbench may redo on top of this.
PIXEL_MEAN = 0.5
PIXEL_STD = 0.25

IMAGE_TYPES = "a uint8 numpy array (N, H, W, C) or a float torch tensor (N, C, H, W)"


def check_image_batch(images: Any, name: str, *, accepted: str = IMAGE_TYPES) -> int:
    """Validate images without converting them; return their number.

    Parameters
    ----------
    images : object
        A uint8 numpy array (N, H, W, C) or a float torch tensor (N, C, H, W).
    name : str
        Its name, for the message.
    accepted : str
        What the caller accepts, for the message of a wrong type.

    Raises
    ------
    ValueError
        Naming ``name`` and the dtype and shape (or the type) that is wrong.
    """
    if isinstance(images, np.ndarray):
        if images.dtype != np.uint8 or images.ndim != 4:
            raise ValueError(
                f"{name} as a numpy array must be uint8 of shape (N, H, W, C), got dtype "
                f"{images.dtype} and shape {images.shape}"
            )
        return images.shape[0]
    if isinstance(images, torch.Tensor):
        if not images.is_floating_point() or images.ndim != 4:
            raise ValueError(
                f"{name} as a torch tensor must be float of shape (N, C, H, W), got dtype "
                f"{images.dtype} and shape {tuple(images.shape)}"
            )
        return images.shape[0]
    raise ValueError(f"{name} must be {accepted}, got {type(images).__name__}")


def check_uint8_images(X: Any, name: str = "images", *, square: bool = False) -> np.ndarray:
    """``X`` as a non-empty uint8 numpy array of images (N, H, W, C), square when asked.

    The input check of the estimators that take images (DeepRegressor, DeepInverseRegressor, the
    baselines' transformers); raises ValueError naming ``name``, its dtype and shape.
    """
    if isinstance(X, torch.Tensor):
        raise ValueError(f"{name} must be a uint8 numpy array (N, H, W, C), got a torch tensor")
    X = np.asarray(X)
    layout = "(N, S, S, C)" if square else "(N, H, W, C)"
    if X.dtype != np.uint8 or X.ndim != 4 or (square and X.shape[1] != X.shape[2]):
        raise ValueError(
            f"{name} must be uint8 images of shape {layout}, got dtype {X.dtype} and shape "
            f"{X.shape}"
        )
    if X.shape[0] == 0:
        raise ValueError(f"{name} holds no images (shape {X.shape})")
    return X


def images_to_tensor(images: np.ndarray | torch.Tensor) -> torch.Tensor:
    """The network input of a batch of images.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (N, H, W, C), or torch.Tensor of float, (N, C, H, W)
        A uint8 array is moved to channels-first, scaled to [0, 1] and standardised as
        ``(x - PIXEL_MEAN) / PIXEL_STD`` (0.5 and 0.25 in every channel, so values lie in
        [-2, 2]). A float tensor is taken to be prepared already and is returned as is.

    Returns
    -------
    torch.Tensor
        float32 (N, C, H, W) for uint8 input; the very same tensor for tensor input.

    Raises
    ------
    ValueError
        For anything else (float numpy arrays, wrong number of axes, integer tensors), naming the
        dtype and shape.
    """
    check_image_batch(images, "images")
    if isinstance(images, torch.Tensor):
        return images
    x = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2)
    x = x.to(torch.float32).div_(255.0)
    return x.sub_(PIXEL_MEAN).div_(PIXEL_STD).contiguous()


def float_tensor(x: Any) -> torch.Tensor:
    """A float32 CPU tensor (no gradient) from a tensor or an array-like."""
    if isinstance(x, torch.Tensor):
        return x.detach().to("cpu", torch.float32)
    return torch.as_tensor(np.asarray(x, dtype=np.float32))
