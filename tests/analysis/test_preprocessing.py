"""§6.6's pre-processing variants and their maps to the common space, as known answers."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.analysis.preprocessing import (
    BIWI_VARIANTS,
    biwi_window,
    fld_to_common,
    thesis_window,
)
from hri_workbench.data.faces import crop_faces


def test_the_thesiss_windows_scale_to_our_image_side():
    assert [thesis_window(w, 64) for w in (64, 128, 224)] == [18, 37, 64]
    assert thesis_window(224, 224) == 224


def _images(n=3, size=32):
    rng = np.random.default_rng(0)
    images = rng.integers(1, 255, size=(n, size, size, 3), dtype=np.uint8)
    bbox = np.tile([8.0, 8.0, 24.0, 24.0], (n, 1))
    return images, bbox


def test_the_224_window_is_the_image_itself():
    images, bbox = _images()
    assert biwi_window(images, bbox, "224") is images


@pytest.mark.parametrize("variant", [v for v in BIWI_VARIANTS if v != "224"])
def test_every_window_keeps_the_input_side(variant):
    images, bbox = _images()
    assert biwi_window(images, bbox, variant).shape == images.shape


def test_padding_centres_the_crop_on_a_zero_or_mean_canvas():
    images, bbox = _images()
    w = thesis_window(64, 32)  # 9 pixels
    zero = biwi_window(images, bbox, "64-0Pad")
    mean = biwi_window(images, bbox, "64-muPad")
    o = (32 - w) // 2
    # the face box centre is (16, 16): the window starts at 16 - w // 2
    start = 16 - w // 2
    np.testing.assert_array_equal(
        zero[:, o : o + w, o : o + w], images[:, start : start + w, start : start + w]
    )
    assert (zero[:, 0] == 0).all() and (mean[:, 0] == [124, 116, 104]).all()


def test_windows_near_the_border_stay_inside_the_image():
    images, _ = _images()
    corner = np.tile([0.0, 0.0, 4.0, 4.0], (len(images), 1))
    out = biwi_window(images, corner, "128-0Pad")
    w = thesis_window(128, 32)
    o = (32 - w) // 2
    np.testing.assert_array_equal(out[:, o : o + w, o : o + w], images[:, :w, :w])


def test_an_unknown_variant_is_refused_by_name():
    images, bbox = _images()
    with pytest.raises(ValueError, match="Biwi pre-processing"):
        biwi_window(images, bbox, "32-Re")


def test_fld_errors_map_to_the_eps_5_space_exactly(render_tiny_heads):
    heads = render_tiny_heads(6, image_size=64)
    crops = {e: crop_faces(heads, size=32, margin=m) for e, m in (("eps-5", 0.05), ("eps-50", 0.5))}

    def spread(data):  # distance between two landmarks scales like any error
        return np.linalg.norm(data.landmarks[:, 0] - data.landmarks[:, 2], axis=1)

    mapped = spread(crops["eps-50"]) * fld_to_common(heads.bbox, "eps-50")
    np.testing.assert_allclose(mapped, spread(crops["eps-5"]), rtol=1e-5)


def test_fld_maps_are_inverse_to_each_other_and_the_identity_on_eps_5(render_tiny_heads):
    bbox = render_tiny_heads(6, image_size=64).bbox
    np.testing.assert_allclose(fld_to_common(bbox, "eps-5"), 1.0)
    there = fld_to_common(bbox, "eps-15")
    back = fld_to_common(bbox, "eps-5", common="eps-15")
    np.testing.assert_allclose(there * back, 1.0)
