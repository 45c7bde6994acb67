"""The LSP skeleton: joint order, mirroring, the PCP parts and the humanoid correspondence."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.data import bodies
from hri_workbench.data.bodies.skeleton import HUMANOID_LANDMARKS
from hri_workbench.data.humanoid import LANDMARK_ORDER
from hri_workbench.regression.metrics import PARSE_LIMBS, PCP_PARTS


def test_lsp_joint_order():
    assert len(bodies.LSP_JOINTS) == 14
    assert bodies.LSP_JOINTS[:3] == ("right_ankle", "right_knee", "right_hip")
    assert bodies.LSP_JOINTS[6] == "right_wrist" and bodies.LSP_JOINTS[11] == "left_wrist"
    assert bodies.LSP_JOINTS[12:] == ("neck", "head_top")


def test_humanoid_landmarks_are_the_same_joints():
    for name, k in zip(bodies.LSP_JOINTS[:13], HUMANOID_LANDMARKS, strict=True):
        assert LANDMARK_ORDER[k] == name


def test_mirror_order_swaps_left_and_right_names():
    order = bodies.MIRROR_ORDER
    assert sorted(order) == list(range(14))
    assert all(order[order[k]] == k for k in range(14))  # an involution
    for k, name in enumerate(bodies.LSP_JOINTS):
        twin = bodies.LSP_JOINTS[order[k]]
        if name.startswith("left_"):
            assert twin == "right_" + name[5:]
        elif name.startswith("right_"):
            assert twin == "left_" + name[6:]
        else:
            assert twin == name


def test_mirroring_twice_is_the_identity_numpy_torch_and_flat():
    rng = np.random.default_rng(0)
    joints = rng.uniform(0, 64, size=(3, 14, 2))
    once = bodies.mirror_joints(joints, 64)
    np.testing.assert_allclose(once[:, 13, 0], 64 - joints[:, 13, 0])
    # the mirrored right ankle is the left ankle, flipped
    np.testing.assert_allclose(once[:, 0, 0], 64 - joints[:, 5, 0])
    np.testing.assert_allclose(once[:, 0, 1], joints[:, 5, 1])
    np.testing.assert_allclose(bodies.mirror_joints(once, 64), joints)
    flat = torch.tensor(joints.reshape(3, 28), dtype=torch.float32)
    mirror = bodies.joint_mirror_targets(64)
    out = mirror(flat)
    assert isinstance(out, torch.Tensor) and out.shape == (3, 28)
    np.testing.assert_allclose(out.numpy().reshape(3, 14, 2), once, atol=1e-4)
    np.testing.assert_allclose(mirror(out).numpy(), flat.numpy(), atol=1e-4)


def test_mirroring_names_a_bad_shape():
    with pytest.raises(ValueError, match=r"joints must have shape \(\.\.\., 14, 2\).*\(2, 13, 2\)"):
        bodies.mirror_joints(np.zeros((2, 13, 2)), 64)


def test_pcp_parts_agree_with_the_metrics_limbs():
    assert bodies.PCP_LIMBS == PCP_PARTS
    limbs = [limb for group in bodies.PCP_LIMBS.values() for limb in group]
    assert len(limbs) == 10
    # the same ten limbs as PARSE_LIMBS, whichever way round each is written
    assert {frozenset(map(str, limb)) for limb in limbs} == {
        frozenset(map(str, limb)) for limb in PARSE_LIMBS.values()
    }
    assert bodies.PCP_LIMBS["torso"] == [((2, 3), 12)]
