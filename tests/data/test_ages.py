"""Rendered heads that age (hri_workbench.data.faces.ages), the CACD-like set of §5.4.2."""

from __future__ import annotations

import numpy as np

from hri_workbench.data.faces import ages as A
from hri_workbench.data.faces.head import BROW, HAIR, SKIN, sample_identities


def test_the_hair_greys_and_the_skin_darkens_with_age():
    person = sample_identities(3, seed=4)[0]
    young, mid, old = (A.age_identity(person, a, i) for i, a in enumerate((20, 45, 62)))
    np.testing.assert_array_equal(young.palette[HAIR], person.palette[HAIR])  # grey from 30
    grey = np.array([200, 200, 195])
    dist = [np.abs(p.palette[HAIR].astype(int) - grey).sum() for p in (young, mid, old)]
    assert dist[0] >= dist[1] >= dist[2]
    assert old.palette[SKIN].sum() < young.palette[SKIN].sum()
    assert old.jaw[2] > young.jaw[2]
    assert old.palette[BROW].tolist() != person.palette[BROW].tolist() or dist[0] == 0
    assert (young.index, old.index) == (0, 2)


def test_each_person_is_rendered_at_successive_ages():
    data, ages = A.render_aged_heads(
        40, n_people=4, years=5, image_size=32, n_workers=1, progress=False, use_cache=False
    )
    assert len(ages) == len(data) == 40
    lo, hi = A.AGE_RANGE
    assert np.all((ages >= lo) & (ages <= hi))
    assert set(np.unique(data.identity)) <= {0, 1, 2, 3}
    for person in np.unique(data.identity):
        span = ages[data.identity == person]
        assert span.max() - span.min() <= 4
