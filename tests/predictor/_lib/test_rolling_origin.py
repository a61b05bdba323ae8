"""predictor._lib.rolling_origin: rolling-origin evaluation, refit and update."""

from __future__ import annotations

import numpy as np
import pytest

from predictor import (
    ARPredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
    rolling_origin,
)

FS = 20.0


def _ar2(n, a1, a2, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros(n + 200)
    e = rng.standard_normal(n + 200)
    for t in range(2, n + 200):
        x[t] = a1 * x[t - 1] + a2 * x[t - 2] + e[t]
    return x[200:]


def test_rolling_origin_refit_and_update():
    t = np.arange(3000) / FS
    y = np.sin(0.6 * t) + 0.05 * np.random.default_rng(0).standard_normal(t.size)
    leads = np.array([1.0, 5.0, 10.0])
    res = rolling_origin(SineSummationPredictor(n_sines=1), y, FS, 50.0, leads, n_windows=5)
    assert res.errors.shape == (5, 3)
    assert np.all(res.skill() > 0.8)
    mean = rolling_origin(WindowMeanPredictor(), y, FS, 50.0, leads, n_windows=5)
    np.testing.assert_allclose(mean.skill(), 0.0, atol=1e-12)
    upd = rolling_origin(ARPredictor(order=20, refit_every_s=0.0), y, FS, 50.0, leads,
                         origins=np.arange(999, 1200, 10), mode="update")
    ref = rolling_origin(ARPredictor(order=20, refit_every_s=0.0), y, FS, 50.0, leads,
                         origins=np.arange(999, 1200, 10), mode="refit")
    np.testing.assert_allclose(upd.errors, ref.errors, atol=1e-9)
    assert res.interval_nondimensional_rmse(10.0).shape == (5,)
    with pytest.raises(ValueError):
        rolling_origin(WindowMeanPredictor(), y[:100], FS, 50.0, leads)
    with pytest.raises(ValueError):
        rolling_origin(WindowMeanPredictor(), y, FS, 50.0, leads, derivative=1)
