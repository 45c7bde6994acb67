"""The estimators' array inputs as float64 arrays, with scikit-learn's kinds of error."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse

from hri_workbench.regression.arrays import float_array


def test_a_float64_array_is_returned_as_it_is_and_other_numbers_are_converted():
    a = np.arange(6.0).reshape(2, 3)
    assert float_array(a, "X") is a
    converted = float_array([[1, 2], [3, 4]], "X")
    assert converted.dtype == np.float64 and converted.shape == (2, 2)
    assert float_array(np.float32(2.5), "X").ndim == 0  # any shape: the caller checks it


@pytest.mark.parametrize(
    ("bad", "error", "match"),
    [
        (sparse.csr_matrix(np.eye(3)), TypeError, r"X must be an array of numbers: Sparse data"),
        (np.array([[1.0, {"a": 1}]], dtype=object), TypeError, r"X .* not 'dict'"),
        (np.zeros((2, 2)) + 1j, ValueError, r"Complex data not supported: X is complex"),
        ([["a", "b"]], ValueError, r"X must be an array of numbers: could not convert"),
    ],
    ids=["sparse", "object", "complex", "strings"],
)
def test_what_is_refused_and_how(bad, error, match):
    with pytest.raises(error, match=match):
        float_array(bad, "X")
