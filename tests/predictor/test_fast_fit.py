"""The fast engine's shortcuts must be exact: full-rate RMSE by blocks, the warm-start basis
carried between updates, and the repair of warm-started solutions."""

from __future__ import annotations

import numpy as np
import pytest

import predictor.sine_summation as ss
from predictor import SineSummationPredictor
from predictor._fast_fit import FastSettings, fast_realtime
from predictor._sines import evaluate_sines

FS = 20.0


def _signal(n: int, fs: float = FS, seed: int = 0) -> np.ndarray:
    t = np.arange(n) / fs
    y = evaluate_sines(t, 0.3, np.array([1.0, 0.5, 0.2]), np.array([0.6, 1.1, 2.0]),
                       np.array([0.4, -1.0, 2.0]))
    return y + 0.1 * np.random.default_rng(seed).standard_normal(n)


@pytest.mark.parametrize(
    ("n", "fs", "kw"),
    [
        (1000, FS, {}),  # 100 blocks of 10, recency weights
        (1003, FS, {}),  # 3 samples before the first block
        (1000, FS, {"recency_s": None}),
        (1003, FS, {"fit_rate_hz": None}),  # no decimation, weighted
        (1003, FS, {"fit_rate_hz": None, "recency_s": None}),
        (1003, FS, {"polish": True}),
        (400, 2.0, {}),  # rate at or below fit_rate_hz: no decimation
    ],
)
def test_fit_rmse_is_the_full_rate_rms_residual(n, fs, kw):
    y = _signal(n + 40, fs)
    p = SineSummationPredictor(**kw).fit(y[:n], fs)
    for _ in range(3):
        resid = p.window_ - p.fitted_values()
        assert p.fit_rmse_ == pytest.approx(np.sqrt(np.mean(resid**2)), rel=1e-9)
        p.update(y[n : n + 10])
        n += 10


def test_warm_update_with_carried_basis_equals_recomputed_basis():
    y = _signal(1100)
    a = SineSummationPredictor().fit(y[:1000], FS)
    b = SineSummationPredictor().fit(y[:1000], FS)
    assert a._basis is not None
    b._basis = None  # forces the basis to be recomputed from the frequencies
    a.update(y[1000:1010])
    b.update(y[1000:1010])
    np.testing.assert_allclose(a.frequencies_, b.frequencies_, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.predict([1.0, 5.0]), b.predict([1.0, 5.0]), atol=1e-9)


def test_carried_basis_is_dropped_when_the_settings_change(monkeypatch):
    seen = []
    real = ss.fast_realtime

    def spy(*args):
        seen.append(args[-1])
        return real(*args)

    monkeypatch.setattr(ss, "fast_realtime", spy)
    y = _signal(1100)
    p = SineSummationPredictor().fit(y[:1000], FS)
    p.update(y[1000:1010])
    p.set_params(recency_s=5.0)  # other weights: the carried basis is not this fit's
    p.update(y[1010:1020])
    assert seen[0] is not None and seen[1] is None
    resid = p.window_ - p.fitted_values()
    assert p.fit_rmse_ == pytest.approx(np.sqrt(np.mean(resid**2)), rel=1e-9)


def test_warm_start_from_a_cancelling_pair_is_repaired_not_abandoned():
    # previous frequencies: a pair 0.3 and 0.4 Rayleigh resolutions above a single true sine,
    # which the least squares can only reach with large cancelling amplitudes (the blow-up
    # guard); the update drops one sine and re-fits instead of giving up
    n = 1000
    t = np.arange(n) / FS
    y = np.sin(0.8 * t + 0.3) + 0.01 * np.random.default_rng(1).standard_normal(n)
    rayleigh = 2 * np.pi / (n / FS)
    w0 = 0.8 + np.array([0.3, 0.4]) * rayleigh
    ff = fast_realtime(y, FS, w0, FastSettings(), 0, 1)
    assert ff is not None
    assert ff.amplitudes.size == 1
    assert ff.amplitudes[0] == pytest.approx(1.0, abs=0.01)
    assert ff.frequencies[0] == pytest.approx(0.8, abs=0.05 * rayleigh)
    assert any("dropped: amplitude blow-up" in note for note in ff.rejected)
