"""The measurements behind ARPredictor's defaults (predictor.benchmark.tuning) on small series."""

from __future__ import annotations

import numpy as np
import pytest

from predictor import ARPredictor, WindowMeanPredictor, rolling_origin
from predictor._lib.blas import single_threaded_blas
from predictor.benchmark import BenchmarkSeries
from predictor.benchmark.tuning import (
    mean_reference_errors,
    realtime_sweep,
    refit_sweep,
    variant_sweep,
)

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


def test_realtime_sweep_scores_every_window_at_the_same_origins():
    # the 200 s configuration sets the first origin for both: the 100 s mean is scored from
    # there too, so its skill equals the skill computed by hand at those origins
    series = [_series(0), _series(1, "roll")]
    leads = (1.0, 5.0)
    configs = {"mean 100 s": (lambda: WindowMeanPredictor(), 100.0),
               "AR 200 s": (lambda: ARPredictor(memory_s=20.0), 200.0)}
    with single_threaded_blas():
        r = realtime_sweep(series, configs, duration_s=20.0, leads=leads)
    org = np.arange(int(200 * FS) - 1, int(220 * FS), int(0.5 * FS))
    assert r["n_updates"]["mean 100 s"] == 2 * (org.size - 1)
    lt = np.asarray(leads)
    s = series[0]
    mine = mean_reference_errors(s.values, FS, org, lt, 100.0)
    ref = mean_reference_errors(s.values, FS, org, lt, 50.0)
    expect = 1 - np.sqrt(np.mean(mine**2, 0)) / np.sqrt(np.mean(ref**2, 0))
    np.testing.assert_allclose(r["skill"][("heave", "mean 100 s")], expect, rtol=0, atol=1e-12)
    assert np.all(r["skill"][("roll", "AR 200 s")] > 0.5)
    assert set(r["fit_ms_median"]) == set(configs)
    with pytest.raises(ValueError, match="too short for a 500 s window"):
        realtime_sweep(series, {"x": (lambda: WindowMeanPredictor(), 500.0)}, leads=leads)
    with pytest.raises(ValueError, match="configs is empty"):
        realtime_sweep(series, {}, leads=leads)
