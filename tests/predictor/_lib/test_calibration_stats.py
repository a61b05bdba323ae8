"""Calibration statistics on constructed cases with known values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from predictor._lib.calibration_stats import (
    crps_from_quantiles,
    effective_sample_size,
    interval_coverage,
    interval_score,
    mean_width,
    quantile_score,
    reliability_curve,
)
from predictor._lib.intervals import wilson_interval


def test_interval_score_of_constructed_cases():
    low, high = np.zeros(4), np.ones(4)
    y = np.array([0.5, -0.5, 1.25, 1.0])
    # inside: the width; below by 0.5 at 90 %: 1 + 2/0.1 * 0.5 = 11; above by 0.25: 1 + 5;
    # on the upper limit: inside
    np.testing.assert_allclose(interval_score(y, low, high, 0.9), [1.0, 11.0, 6.0, 1.0])
    np.testing.assert_allclose(interval_score(y, low, high, 0.5), [1.0, 3.0, 2.0, 1.0])
    with pytest.raises(ValueError, match=r"coverage must be a finite number in \(0, 1\)"):
        interval_score(y, low, high, 1.0)
    with pytest.raises(ValueError, match="low must not exceed high"):
        interval_score(y, high, low, 0.9)
    with pytest.raises(ValueError, match="one shape"):
        interval_score(y[:3], low, high, 0.9)


def test_quantile_score_is_the_pinball_loss():
    y = np.array([0.0, 2.0])
    x = np.array([[1.0, 1.0], [1.0, 1.0]])  # levels 0.1 and 0.9, both quantiles at 1
    qs = quantile_score(y, x, [0.1, 0.9])
    # y below x: (1 - q)(x - y); y above x: q (y - x)
    np.testing.assert_allclose(qs, [[0.9, 0.1], [0.1, 0.9]])
    with pytest.raises(ValueError, match="levels first"):
        quantile_score(y, x[:, :1], [0.1, 0.9])
    with pytest.raises(ValueError, match="strictly increasing"):
        quantile_score(y, x, [0.9, 0.1])


@pytest.mark.parametrize("levels", [(np.arange(100) + 0.5) / 100, np.linspace(0, 1, 11)])
def test_crps_of_a_point_forecast_is_the_absolute_error(levels):
    y = np.array([0.0, 3.0, -1.0])
    x = np.full((levels.size, 3), 1.0)
    np.testing.assert_allclose(crps_from_quantiles(y, x, levels), np.abs(1.0 - y), rtol=1e-12)


def test_crps_of_normal_quantiles_matches_the_closed_form():
    levels = (np.arange(2000) + 0.5) / 2000
    mu, sigma = 0.3, 2.0
    y = np.array([0.3, 1.0, -4.0])
    x = np.repeat((mu + sigma * stats.norm.ppf(levels))[:, None], 3, axis=1)
    z = (y - mu) / sigma
    exact = sigma * (z * (2 * stats.norm.cdf(z) - 1) + 2 * stats.norm.pdf(z) - 1 / math.sqrt(np.pi))
    np.testing.assert_allclose(crps_from_quantiles(y, x, levels), exact, rtol=2e-3)


def test_coverage_counts_and_wilson_interval():
    y = np.array([[0.0, 5.0], [1.0, 5.0], [2.0, 5.0], [3.0, 0.5]])
    low, high = np.zeros((4, 2)), np.full((4, 2), 2.0)
    cov = interval_coverage(y, low, high)
    np.testing.assert_array_equal(cov.hits, [3, 1])  # limits are inside
    np.testing.assert_allclose(cov.rate, [0.75, 0.25])
    assert cov.n == 4
    assert (cov.low[0], cov.high[0]) == wilson_interval(3, 4)
    # fewer effective origins: the same rate, a wider interval
    thin = interval_coverage(y, low, high, n_effective=2)
    assert (thin.low[0], thin.high[0]) == wilson_interval(2, 2)  # round(0.75 * 2) = 2
    assert thin.high[1] - thin.low[1] > cov.high[1] - cov.low[1]
    with pytest.raises(ValueError, match=r"n_effective must lie in \[1, 4\]"):
        interval_coverage(y, low, high, n_effective=5)
    np.testing.assert_allclose(mean_width(low, high), [2.0, 2.0])
    with pytest.raises(ValueError, match="non-finite"):
        interval_coverage(np.full((4, 2), np.nan), low, high)


def test_effective_sample_size():
    rng = np.random.default_rng(0)
    iid = rng.standard_normal(20000)
    assert 0.9 * 20000 < effective_sample_size(iid) <= 20000
    blocks = np.repeat(rng.standard_normal(2000), 10)  # each value held 10 samples
    # triangular autocorrelation of width 10: tau = 1 + 2 sum_k (1 - k/10) = 10
    assert effective_sample_size(blocks) == pytest.approx(2000, rel=0.1)
    groups = np.repeat([0, 1], 10000)
    both = effective_sample_size(np.r_[iid[:10000], blocks[:10000]], groups)
    assert both == pytest.approx(10000 + 1000, rel=0.1)
    # a constant group counts as one sample, or takes the fallback's autocorrelation time
    assert effective_sample_size(np.zeros(50)) == 1.0
    assert effective_sample_size(np.zeros(20000), fallback=blocks) == pytest.approx(2000, rel=0.1)
    with pytest.raises(ValueError, match="groups has 3 entries"):
        effective_sample_size(iid, groups=[0, 1, 2])


def test_reliability_curve():
    rng = np.random.default_rng(1)
    y = rng.standard_normal(50000)
    nominal = [0.5, 0.8, 0.95]
    half = stats.norm.ppf(0.5 + np.asarray(nominal) / 2)
    lows = np.stack([np.full(y.size, -h) for h in half])
    rel = reliability_curve(y, lows, -lows, nominal)
    np.testing.assert_allclose(rel["observed"], nominal, atol=0.01)
    assert np.all(rel["low"] < rel["observed"]) and np.all(rel["observed"] < rel["high"])
    assert np.all(rel["n"] == y.size)
    with pytest.raises(ValueError, match=r"levels must lie in \(0, 1\)"):
        reliability_curve(y, lows, -lows, [0.5, 0.8, 1.0])
    with pytest.raises(ValueError, match="must have shape"):
        reliability_curve(y, lows[:2], -lows[:2], nominal)
