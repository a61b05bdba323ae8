"""The measurements behind ARPredictor's defaults (predictor.benchmark.tuning) on small series."""

from __future__ import annotations

import numpy as np

from predictor import ARPredictor, WindowMeanPredictor, rolling_origin
from predictor._lib.blas import single_threaded_blas
from predictor.benchmark import BenchmarkSeries
from predictor.benchmark.tuning import mean_reference_errors, refit_sweep, variant_sweep

FS = 4.0


def _series(seed, channel="heave"):
    rng = np.random.default_rng(seed)
    t = np.arange(int(400 * FS)) / FS
    y = np.sin(2 * np.pi * t / 9.0 + seed) + 0.3 * np.sin(2 * np.pi * t / 14.0)
    return BenchmarkSeries(channel, y + 0.05 * rng.standard_normal(t.size), FS, "low", seed)


def test_reference_errors_are_the_window_means():
    s = _series(0)
    leads = np.array([1.0, 5.0, 10.0])
    org = np.arange(int(50 * FS) - 1, int(300 * FS), 37)
    r = rolling_origin(WindowMeanPredictor(), s.values, FS, 50.0, leads, origins=org)
    np.testing.assert_allclose(mean_reference_errors(s.values, FS, org, leads, 50.0), r.errors,
                               rtol=0, atol=1e-12)


def test_sweeps_give_skill_per_channel_and_variant():
    series = [_series(0), _series(1), _series(2, "roll")]
    leads = (1.0, 5.0)
    with single_threaded_blas():
        v = variant_sweep(series, {"30 s": lambda: ARPredictor(memory_s=30.0),
                                   "20 s": lambda: ARPredictor(memory_s=20.0)},
                          window_s=200.0, leads=leads, windows_per_series=3)
        r = refit_sweep(series, lambda e: ARPredictor(memory_s=20.0, refit_every_s=e),
                        [0.0, None], window_s=200.0, duration_s=20.0, leads=leads)
    assert set(v["skill"]) == {(c, n) for c in ("heave", "roll") for n in ("30 s", "20 s")}
    assert v["n_windows"][("heave", "30 s")] == 6 and v["n_windows"][("roll", "20 s")] == 3
    assert all(np.all(s > 0.5) for s in v["skill"].values())  # two clean sines
    assert set(r["skill"]) == {(c, e) for c in ("heave", "roll") for e in (0.0, None)}
    assert r["n_updates"][None] == 3 * 40
