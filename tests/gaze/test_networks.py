"""The four Q-networks of §3.4 (hri_workbench.gaze.networks): inputs, outputs, sizes."""

from __future__ import annotations

import pytest
import torch

from hri_workbench.gaze.networks import NETWORKS, make_network

USES = {
    "AudNet": {"audio"},
    "VisNet": {"visual"},
    "EFNet": {"audio", "visual"},
    "LFNet": {"audio", "visual"},
}


@pytest.mark.parametrize("name", NETWORKS)
def test_network_output_shape_and_inputs(name, random_batch):
    torch.manual_seed(0)
    net = make_network(name).eval()
    batch = random_batch()
    q = net(batch)
    assert q.shape == (6, 5)
    for key in ("visual", "audio"):
        changed = dict(batch, **{key: 1.0 - batch[key]})
        differs = not torch.allclose(net(changed), q)
        assert differs == (key in USES[name]), (name, key)


@pytest.mark.parametrize("name", NETWORKS)
def test_motor_enters_at_the_last_step_only(name, random_batch):
    torch.manual_seed(1)
    net = make_network(name).eval()
    batch = random_batch(seed=1)
    q = net(batch)
    earlier = batch["motor"].clone()
    earlier[:, :-1] = -earlier[:, :-1] + 0.5
    assert torch.equal(net(dict(batch, motor=earlier)), q)
    last = batch["motor"].clone()
    last[:, -1] = -last[:, -1] + 0.5
    assert not torch.allclose(net(dict(batch, motor=last)), q)


def test_network_sizes_follow_arguments():
    net = make_network("LFNet", lstm_size=8, grid=(3, 2), n_landmarks=4, n_actions=3).eval()
    b = {
        "motor": torch.zeros(2, 4, 2),
        "visual": torch.zeros(2, 4, 3, 2, 4),
        "audio": torch.zeros(2, 4, 3, 2),
    }
    assert net(b).shape == (2, 3)
    assert net.visual_stream.lstm.hidden_size == 8
    with pytest.raises(ValueError, match="network must be one of"):
        make_network("CNNNet")
