"""predictor/conformal/_adaptive.py: the interval scale per lead learned from the record's own
matured errors (adaptive conformal inference on the scale)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import lfilter

from predictor import ConformalPredictor, PersistencePredictor
from predictor.conformal._adaptive import AdaptiveScale

FS = 10.0


def test_factor_rises_on_misses_and_falls_on_hits_at_the_stated_rate():
    a = AdaptiveScale(np.array([0.0, 1.0]), FS, rate=0.1, coverage=0.9)
    a.start(20)  # window of 20 samples, last index 19
    a.remember(point=np.array([0.0, 0.0]), halfwidth=np.array([1.0, 1.0]))
    window = np.zeros(20)
    window[-1] = 5.0  # lead 0 (origin 19) is already matured: scored at the next advance
    a.advance(np.concatenate([window[1:], [0.0]]), 1)
    # lead 0 at index 19: 5.0, outside [-1, 1]: a miss -> log factor + 0.1 * (1 - 0.1)
    assert a.log_factor[0] == pytest.approx(0.09)
    assert a.log_factor[1] == 0.0 and a.matured.tolist() == [1, 0]
    a.advance(np.zeros(20), 9)  # index 29 = origin 19 + 10 samples: lead 1 s, a hit
    assert a.log_factor[1] == pytest.approx(-0.01)
    assert a.matured.tolist() == [1, 1] and a.misses.tolist() == [1, 0]
    np.testing.assert_allclose(a.factor(np.array([0.0, 0.5, 1.0])),
                               np.exp([0.09, 0.04, -0.01]))


def test_a_target_older_than_the_window_is_not_scored():
    a = AdaptiveScale(np.array([1.0]), FS, rate=0.1, coverage=0.9)
    a.start(5)
    a.remember(np.array([0.0]), np.array([1.0]))
    a.advance(np.zeros(5), 30)  # the target (index 14) has left the 5-sample window (30-34)
    assert a.matured.tolist() == [0] and a.log_factor[0] == 0.0


def _ar2(seed: int, n: int, period_s: float, r: float) -> np.ndarray:
    w = 2 * np.pi / (period_s * FS)
    e = np.random.default_rng(seed).standard_normal(n)
    return lfilter([1.0], [1.0, -2 * r * np.cos(w), r * r], e)


def _coverage(cp: ConformalPredictor, y: np.ndarray, lead: float, n_window: int) -> float:
    """Real-time 90 % coverage at ``lead`` along ``y`` (updates every 0.5 s)."""
    k = int(round(lead * FS))
    cp.fit(y[:n_window], FS)
    hits = []
    for end in range(n_window, y.size - k, 5):
        if end > n_window:
            cp.update(y[end - 5:end])
        lo, hi = cp.predict_interval([lead], 0.9)
        hits.append(lo[0] <= y[end - 1 + k] <= hi[0])
    return float(np.mean(hits[len(hits) // 3:]))  # after the adaptation's first third


@pytest.mark.slow
def test_adaptive_intervals_recover_coverage_on_another_sea():
    calib = [_ar2(s, 6000, 20.0, 0.995) for s in (1, 2)]  # a slow, narrow-band sea
    other = _ar2(3, 12000, 5.0, 0.98)  # a faster one: persistence errs far more per window std
    lead = 1.0
    plain = ConformalPredictor(PersistencePredictor(), window_s=20.0)
    plain.calibrate(calib, FS, lead_times_s=[0.0, 1.0, 2.0, 3.0])
    adaptive = ConformalPredictor(PersistencePredictor(), window_s=20.0, adapt_rate=0.02,
                                  calibration=plain.calibration_)
    c_plain = _coverage(plain, other, lead, 200)
    c_adapt = _coverage(adaptive, other, lead, 200)
    assert c_plain < 0.6  # the calibration's sea is not this one
    assert 0.85 <= c_adapt <= 0.95
    assert adaptive.adaptive_.log_factor[1] > 0.5  # widened
    # on the calibration's own sea the factor stays near 1 and the coverage near 90 %
    own = ConformalPredictor(PersistencePredictor(), window_s=20.0, adapt_rate=0.02,
                             calibration=plain.calibration_)
    assert 0.85 <= _coverage(own, _ar2(4, 12000, 20.0, 0.995), lead, 200) <= 0.95
    assert abs(own.adaptive_.log_factor[1]) < 0.3


def test_the_factor_is_bounded():
    a = AdaptiveScale(np.array([0.0]), FS, rate=1.0, coverage=0.9)
    a.start(3)
    for _ in range(50):  # a zero-width interval that always hits
        a.remember(np.array([0.0]), np.array([0.0]))
        a.advance(np.zeros(3), 1)
    assert a.log_factor[0] == pytest.approx(-math.log(100.0))
    for _ in range(50):  # then misses only
        a.remember(np.array([0.0]), np.array([0.0]))
        a.advance(np.ones(3), 1)
    assert a.log_factor[0] == pytest.approx(math.log(100.0))


def test_without_adapt_rate_nothing_is_learned_and_intervals_are_unchanged():
    y = _ar2(5, 3000, 8.0, 0.99)
    plain = ConformalPredictor(PersistencePredictor(), window_s=20.0)
    plain.calibrate([y], FS, lead_times_s=[0.0, 1.0])
    ada = ConformalPredictor(PersistencePredictor(), window_s=20.0, adapt_rate=0.05,
                             calibration=plain.calibration_)
    plain.fit(y[:200], FS)
    ada.fit(y[:200], FS)
    assert not hasattr(plain, "adaptive_")
    np.testing.assert_array_equal(plain.predict_interval([1.0]), ada.predict_interval([1.0]))
    for k in range(40):
        for p in (plain, ada):
            p.update(y[200 + 5 * k: 205 + 5 * k])
    assert ada.adaptive_.matured.sum() > 0
    lo_p, hi_p = plain.predict_interval([0.5, 1.0])
    lo_a, hi_a = ada.predict_interval([0.5, 1.0])
    f = ada.adaptive_.factor(np.array([0.5, 1.0]))
    np.testing.assert_allclose(hi_a - lo_a, (hi_p - lo_p) * f)
    q = ada.predict_quantiles([1.0], [0.25, 0.75])
    qp = plain.predict_quantiles([1.0], [0.25, 0.75])
    point = ada.predict([1.0])
    np.testing.assert_allclose(q - point, (qp - point) * f[1])
    with pytest.raises(ValueError, match="adapt_rate"):
        ConformalPredictor(PersistencePredictor(), adapt_rate=0.0).fit(y[:200], FS)
    with pytest.raises(ValueError, match="coverage"):
        ConformalPredictor(PersistencePredictor(), adapt_coverage=1.0).fit(y[:200], FS)
