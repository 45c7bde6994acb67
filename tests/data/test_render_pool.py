"""The chunked, multi-process render loop shared by the head and body renderers."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.data.render_pool import render_in_chunks


class _Rows:
    def __init__(self, values):
        self.values = np.asarray(values)

    def __len__(self):
        return len(self.values)

    def take(self, rows):
        return _Rows(self.values[rows])


class _Squares:
    """A stand-in renderer: one row per draw, and it records that it was closed."""

    closed = 0

    def __init__(self, offset):
        self.offset = offset

    def render(self, draws):
        return {"square": draws.values.astype(float) ** 2 + self.offset}

    def close(self):
        type(self).closed += 1


@pytest.mark.parametrize("n_workers", [1, 2])
def test_every_row_is_rendered_at_its_place_whatever_the_chunks_and_workers(n_workers):
    values = np.arange(23)[::-1]
    identity = values % 4  # chunks follow the identities, results land at their rows
    out = {"square": np.full(23, -1.0)}
    done = []
    render_in_chunks(
        _Squares, (0.5,), _Rows(values), identity, out, n_workers, chunk=5, progress=done.append
    )
    np.testing.assert_array_equal(out["square"], values.astype(float) ** 2 + 0.5)
    assert sum(done) == 23 and len(done) == 5


def test_the_local_renderer_is_closed_and_a_wrong_identity_is_refused():
    before = _Squares.closed
    render_in_chunks(_Squares, (0,), _Rows([1, 2]), np.zeros(2), {"square": np.zeros(2)})
    assert _Squares.closed == before + 1
    with pytest.raises(ValueError, match="identity has 3 rows, the draws 2"):
        render_in_chunks(_Squares, (0,), _Rows([1, 2]), np.zeros(3), {"square": np.zeros(2)})
