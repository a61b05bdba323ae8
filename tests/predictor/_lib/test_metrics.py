"""predictor._lib.metrics: RMSE, non-dimensional RMSE and skill."""

from __future__ import annotations

import numpy as np
import pytest

from predictor import (
    nondimensional_rmse,
    rmse,
    skill,
)

FS = 20.0


def test_metrics():
    a = np.array([1.0, 2.0, 3.0])
    b = np.array([1.0, 2.0, 5.0])
    assert rmse(a, b) == pytest.approx(np.sqrt(4 / 3))
    assert rmse(a - b) == pytest.approx(np.sqrt(4 / 3))
    assert nondimensional_rmse(a, b, window=[-4.0, 2.0]) == pytest.approx(np.sqrt(4 / 3) / 4)
    assert nondimensional_rmse(a - b, None, [-4.0, 2.0]) == pytest.approx(np.sqrt(4 / 3) / 4)
    assert skill(0.5, 1.0) == pytest.approx(0.5)
    np.testing.assert_allclose(skill([1.0, 2.0], [1.0, 1.0]), [0.0, -1.0])
    assert skill(0.0, 0.0) == 0.0
    with pytest.raises(ValueError):
        nondimensional_rmse(a, b, np.zeros(3))
    with pytest.raises(ValueError):
        rmse([])
