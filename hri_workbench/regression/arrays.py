"""Array inputs of the estimators (GLLiM, the Gaussian-uniform mixture) as float64 numpy arrays.

scikit-learn's :func:`~sklearn.utils.check_array` does the conversion, so that these estimators
refuse what scikit-learn's own refuse, with the same kinds of error: ``TypeError`` for sparse
matrices and for objects that are not numbers, ``ValueError`` for complex values and strings.
The shape and finiteness checks, which name the offending row, are the estimators' own.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from sklearn.utils import check_array

__all__ = ["float_array"]


def float_array(a: Any, name: str) -> np.ndarray:
    """``a`` as a float64 numpy array of any shape (not copied when it already is one).

    Parameters
    ----------
    a : array-like
        The input (not None: the caller says what None means).
    name : str
        Its name, for the messages.

    Raises
    ------
    TypeError
        For sparse matrices ("Sparse data was passed ...") and elements that are not numbers,
        naming ``name``.
    ValueError
        For complex values ("Complex data not supported") and strings, naming ``name``.
    """
    try:
        return check_array(
            a,
            dtype=np.float64,
            ensure_all_finite=False,
            ensure_2d=False,
            allow_nd=True,
            ensure_min_samples=0,
            ensure_min_features=0,
            input_name=name,
        )
    except TypeError as exc:
        raise TypeError(f"{name} must be an array of numbers: {exc}") from exc
    except ValueError as exc:
        if "Complex data not supported" in str(exc):
            raise ValueError(f"Complex data not supported: {name} is complex") from exc
        raise ValueError(f"{name} must be an array of numbers: {exc}") from exc
