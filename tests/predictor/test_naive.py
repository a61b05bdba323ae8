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
