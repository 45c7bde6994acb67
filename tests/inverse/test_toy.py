"""The Fig. 4.2 toy: EM one step at a time equals EM run at once."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hri_workbench.inverse.toy import em_trace, toy_data
from hri_workbench.regression.gllim import GLLiM


def test_stepwise_em_is_monotone_and_equals_one_fit():
    x, y = toy_data(200, seed=1)
    states = em_trace(x, y, n_iterations=8, random_state=0)
    ll = [s.log_likelihood for s in states]
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(ll))
    at_once = GLLiM(
        n_components=2, covariance_type="full", init=states[0].responsibilities, max_iter=8, tol=0.0
    ).fit(x, y)
    np.testing.assert_allclose(states[-1].A, at_once.A_, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(states[-1].log_likelihood, at_once.log_likelihood_[-1], rtol=1e-10)


def test_the_two_branches_are_found():
    x, y = toy_data(400, noise=0.03, seed=2)
    last = em_trace(x, y, n_iterations=15, random_state=0)[-1]
    slopes = sorted(last.A[:, 1, 0])  # dx₂/dy of each map: −1 and 2 in the toy
    np.testing.assert_allclose(slopes, [-1.0, 2.0], atol=0.1)


def test_bad_arguments_are_named():
    x, y = toy_data(50)
    with pytest.raises(ValueError, match="n_iterations"):
        em_trace(x, y, n_iterations=0)
    with pytest.raises(ValueError, match=r"n must be an integer in \[4"):
        toy_data(3)
