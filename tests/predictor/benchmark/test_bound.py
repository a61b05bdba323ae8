"""The benchmark's "best achievable" line: the optimal linear predictor's MSE."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lfilter

from predictor._lib.blas import single_threaded_blas
from predictor.benchmark.bound import (
    held_out_linear_errors,
    optimal_linear_mse,
    sample_autocovariance,
)


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Small least-squares fits: BLAS threads only add latency (``predictor._lib.blas``)."""
    with single_threaded_blas():
        yield


def _ar1(phi, n, seed=0):
    e = np.random.default_rng(seed).standard_normal(n + 1000)
    return lfilter([1.0], [1.0, -phi], e)[1000:]


@pytest.mark.parametrize("method", ["regression", "toeplitz"])
def test_ar1_mse_matches_the_analytic_value(method):
    phi = 0.9
    y = _ar1(phi, 200_000)
    leads = np.array([1.0, 2.0, 5.0, 10.0])
    # h-step optimal MSE of an AR(1) with unit innovations, any memory >= 1 sample
    exact = (1 - phi ** (2 * leads)) / (1 - phi**2)
    got = optimal_linear_mse(y, 1.0, leads, memory_s=5.0, fit_rate_hz=1.0, method=method)
    np.testing.assert_allclose(got, exact, rtol=0.03)
    # lead 0 is known exactly; more memory does not help an AR(1)
    zero = optimal_linear_mse(y, 1.0, [0.0], memory_s=5.0, fit_rate_hz=1.0, method=method)
    assert zero[0] < 1e-9
    longer = optimal_linear_mse(y, 1.0, leads, memory_s=20.0, fit_rate_hz=1.0, method=method)
    np.testing.assert_allclose(longer, got, rtol=0.01)


def test_block_means_toeplitz_and_regression_agree_on_a_continuous_spectrum():
    rng = np.random.default_rng(2)
    fs, r, w = 8.0, 0.99, 2 * np.pi * 0.1 / 8.0
    y = lfilter([1.0], [1.0, -2 * r * np.cos(w), r * r], rng.standard_normal(120_000))[2000:]
    leads = [1.0, 4.0, 8.0]
    a = optimal_linear_mse(y, fs, leads, memory_s=20.0, fit_rate_hz=2.0, method="toeplitz")
    b = optimal_linear_mse(y, fs, leads, memory_s=20.0, fit_rate_hz=2.0, method="regression")
    np.testing.assert_allclose(a, b, rtol=0.05)
    # the information is 20 s of 4-sample block means: worse than the AR(2)'s own 2 samples at 1 s
    assert np.all(np.diff(a) > 0)


def test_sample_autocovariance_and_bad_input():
    y = np.array([1.0, 2.0, 3.0, 4.0])
    g = sample_autocovariance(y, 3)
    x = y - y.mean()
    np.testing.assert_allclose(g, [np.dot(x[: 4 - k], x[k:]) / 4 for k in range(4)])
    with pytest.raises(ValueError, match="max_lag"):
        sample_autocovariance(y, 4)
    with pytest.raises(ValueError, match="method"):
        optimal_linear_mse(y, 1.0, [1.0], method="spectral")
    with pytest.raises(ValueError, match="more rows"):
        optimal_linear_mse(np.zeros(100), 1.0, [10.0], memory_s=60.0, fit_rate_hz=1.0)
    with pytest.raises(ValueError, match=">= 0"):
        optimal_linear_mse(np.zeros(100), 1.0, [-1.0], memory_s=5.0, fit_rate_hz=1.0)


def test_held_out_estimator_forecasts_a_sine_and_an_ar1_out_of_sample():
    fs = 1.0
    t = np.arange(1200) / fs
    sine = 3.0 + np.sin(2 * np.pi * 0.07 * t + 0.4)  # the history's mean is not the sine's
    org = np.arange(499, 1189, 7)
    e = held_out_linear_errors(sine, fs, org, [1.0, 10.0], history_s=500.0, memory_s=60.0,
                               fit_rate_hz=1.0)
    assert e.shape == (org.size, 2) and np.max(np.abs(e)) < 1e-6
    # an AR(1): the held-out error approaches the optimal h-step MSE (estimation adds about
    # p / rows = 1 %; 784 origins 25 samples apart leave a sampling error of about 5-10 %)
    phi = 0.9
    y = _ar1(phi, 20_000, seed=3)
    org = np.arange(399, y.size - 6, 25)
    e = held_out_linear_errors(y, fs, org, [1.0, 5.0], history_s=400.0, memory_s=5.0,
                               fit_rate_hz=1.0)
    exact = (1 - phi ** (2 * np.array([1.0, 5.0]))) / (1 - phi**2)
    np.testing.assert_allclose(np.mean(e**2, axis=0), exact, rtol=0.15)
    # one origin by hand: least squares of y(t + 5) on y(t - 4..t) over the 400 s history,
    # de-meaned by the history's mean
    o = int(org[3])
    w = y[o - 399 : o + 1]
    m = w.mean()
    rows = np.arange(4, 400 - 1 - 5)
    z = np.stack([w[rows - j] - m for j in range(5)], axis=1)
    coef = np.linalg.lstsq(z, w[rows + 5] - m, rcond=None)[0]
    by_hand = m + (w[399 - np.arange(5)] - m) @ coef - y[o + 5]
    assert e[3, 1] == pytest.approx(by_hand, rel=1e-9, abs=1e-12)
    # only the history is used: changing the series after the truth changes nothing
    y2 = y.copy()
    y2[o + 6 :] += 100.0
    np.testing.assert_array_equal(
        held_out_linear_errors(y, fs, [o], [5.0], 400.0, 5.0, 1.0),
        held_out_linear_errors(y2, fs, [o], [5.0], 400.0, 5.0, 1.0))


def test_held_out_estimator_rejects_origins_without_history_or_truth():
    y = np.sin(np.arange(300.0) / 3)
    with pytest.raises(ValueError, match=r"origins must lie in \[99, 289\]"):
        held_out_linear_errors(y, 1.0, [98], [10.0], history_s=100.0, memory_s=10.0,
                               fit_rate_hz=1.0)
    with pytest.raises(ValueError, match=r"origins must lie in \[99, 289\]"):
        held_out_linear_errors(y, 1.0, [290], [10.0], history_s=100.0, memory_s=10.0,
                               fit_rate_hz=1.0)
    with pytest.raises(ValueError, match="more rows"):
        held_out_linear_errors(y, 1.0, [99], [10.0], history_s=100.0, memory_s=60.0,
                               fit_rate_hz=1.0)
