"""predictor.naive: the window-mean and persistence predictors."""

from __future__ import annotations

import numpy as np
import pytest

from predictor import (
    PersistencePredictor,
    WindowMeanPredictor,
)

FS = 20.0


def test_naive_predictors():
    y = np.array([1.0, 2.0, 4.0, 3.0])
    m = WindowMeanPredictor().fit(y, 2.0)
    np.testing.assert_allclose(m.predict([0.0, 5.0]), 2.5)
    np.testing.assert_allclose(m.predict([1.0], derivative=2), 0.0)
    assert m.fit_rmse_ == pytest.approx(np.std(y))
    assert m.cutoff_ == pytest.approx(1.5)
    q = PersistencePredictor().fit(y, 2.0)
    np.testing.assert_allclose(q.predict([0.0, 5.0]), 3.0)
    np.testing.assert_allclose(q.predict([1.0], derivative=1), 0.0)
    q.update([7.0])
    np.testing.assert_allclose(q.predict([1.0]), 7.0)
    assert q.cutoff_ == pytest.approx(2.0)
    np.testing.assert_array_equal(q.window_, [2.0, 4.0, 3.0, 7.0])


@pytest.mark.parametrize("cls", [PersistencePredictor, WindowMeanPredictor])
@pytest.mark.parametrize("bad", [[-1.0], [1e300], [0.0, -1e-6], 3600.001])
def test_naive_leads_follow_the_one_lead_rule(cls, bad):
    # persistence answered any lead, negative or 1e300 s; the AR refused them: one rule now
    p = cls().fit(np.array([1.0, 2.0, 4.0, 3.0]), FS)
    with pytest.raises(ValueError, match=r"lead_times_s must lie in \[0, MAX_LEAD_S=3600\] s"):
        p.predict(bad)
    np.testing.assert_array_equal(p.predict([0.0, 3600.0]).shape, (2,))
