"""Shared by the backbone tests: one thread, the small size, and the valid §6.5 variants."""

from __future__ import annotations

import itertools

import pytest
import torch


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    # The networks here are tiny: one intra-op thread is faster and steadier on a busy machine.
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


@pytest.fixture(scope="session")
def small() -> dict:
    """Width 1/8 and 32-pixel inputs."""
    return {"width": 0.125, "input_size": 32}


@pytest.fixture(scope="session")
def n_params():
    """``n_params(net)``: the number of parameters of a network."""
    return lambda net: sum(p.numel() for p in net.parameters())


# --------------------------------------------------------------------------------------------
# The valid variants, written out from the rules of §6.5 (independently of the module's checks)
# --------------------------------------------------------------------------------------------


def _valid_variants() -> list[dict]:
    out = []
    for rl in ("CB5", "FC1", "FC2"):
        poolings = ("flatten",) if rl == "CB5" else ("flatten", "gap", "gmp")
        bns = ("BN", "none", "BNB") if rl == "FC2" else ("BN", "none")
        dos = {"CB5": ("00",), "FC1": ("00", "10"), "FC2": ("00", "10", "01", "11")}[rl]
        for pl, bn, do in itertools.product(poolings, bns, dos):
            out.append(dict(arch="vgg16", regress_from=rl, pooling=pl, batch_norm=bn, dropout=do))
    for rl in ("CB5", "GAP"):
        poolings = ("flatten",) if rl == "CB5" else ("flatten", "gap", "gmp")
        for pl, bn in itertools.product(poolings, ("BN", "none")):
            out.append(
                dict(arch="resnet50", regress_from=rl, pooling=pl, batch_norm=bn, dropout="00")
            )
    return out


VALID = _valid_variants()


def _id(v: dict) -> str:
    return "-".join(str(v[k]) for k in ("arch", "regress_from", "pooling", "batch_norm", "dropout"))


@pytest.fixture(scope="session")
def valid_variants() -> list[dict]:
    """Every valid combination of arch, regressed layer, pooling, batch norm and dropout."""
    return VALID


def pytest_generate_tests(metafunc):
    # a test that takes ``variant`` runs once for each valid variant
    if "variant" in metafunc.fixturenames:
        metafunc.parametrize("variant", VALID, ids=_id)
