"""The "best achievable" line: the optimal linear predictor of a record from its own statistics.

The predictor's information at time ``t`` is the last ``p`` block means ``z_j`` of ``D``
samples ending at ``t`` (what :class:`predictor.ARPredictor` sees: ``p`` = memory x decimated
rate); the best linear forecast of ``y(t + h)`` from them has the mean square error

    MSE(h) = gamma(0) - c^T Gamma^-1 c,
    Gamma[j, k] = cov(z_j, z_k) = (1/D^2) sum_{|m| < D} (D - |m|) gamma(|(j - k) D + m|),
    c_j = cov(y(t + h), z_j) = (1/D) sum_{i < D} gamma(h + j D + i),

with ``gamma`` the series' autocovariance. Two estimates from the record itself (an in-sample
oracle: a bound in kind, not a forecast anyone could make; the record's mean is taken as known):

* ``method="toeplitz"``: ``gamma`` = the biased sample autocovariance, solved with
  ``scipy.linalg.solve_toeplitz`` (Levinson). Right for continuous spectra, but a very
  predictable series (the synthetic records are sums of 400 sinusoids) is ill-conditioned: the
  periodogram's leakage, which the biased estimator implies, puts a floor under the error that
  was measured 10-10^4 times above what a least-squares fit of the same 150 block means reaches
  on the same record (1-10 s leads), far below the AR's own out-of-sample skill.
* ``method="regression"`` (default): the same optimal predictor estimated by least squares of
  ``y(t + h)`` on the ``z_j`` over the admissible ``t`` of the record, every ``max(1, D // 2)``
  samples (neighbouring rows are nearly copies; QR, so exact fits stay accurate), with the
  unbiased residual variance ``RSS / (rows - p)``. It agrees with the
  Toeplitz estimate on a continuous spectrum (an AR(1) in the tests) and stays valid on line
  spectra.

:func:`held_out_linear_errors` is the same least-squares estimator used as a forecaster: fitted
at each origin on the ``history_s`` seconds before it only (its mean included), then applied to
the block means ending at the origin, so its errors are out of sample (section 9's protocol).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.linalg import lstsq, solve_toeplitz

__all__ = ["METHODS", "held_out_linear_errors", "optimal_linear_mse",
           "sample_autocovariance"]

METHODS = ("regression", "toeplitz")


def sample_autocovariance(y: np.ndarray, max_lag: int) -> np.ndarray:
    """Biased sample autocovariance ``gamma(0..max_lag)`` of ``y`` about its mean (by FFT; the
    biased estimator keeps every Toeplitz matrix built from it positive semi-definite)."""
    x = np.asarray(y, dtype=np.float64)
    x = x - np.mean(x)
    n = x.size
    if max_lag >= n:
        raise ValueError(f"max_lag={max_lag} needs more than {max_lag} samples, got {n}")
    nfft = 1 << int(math.ceil(math.log2(2 * n - 1)))
    f = np.fft.rfft(x, nfft)
    return np.fft.irfft(f * np.conj(f), nfft)[: max_lag + 1] / n


def optimal_linear_mse(y: np.ndarray, fs: float, lead_times_s: Sequence[float],
                       memory_s: float = 60.0, fit_rate_hz: float = 2.5,
                       method: str = "regression") -> np.ndarray:
    """``MSE(h)`` (module docstring) at each lead [s] for a predictor with ``memory_s`` seconds of
    block means at about ``fit_rate_hz`` (block length ``D = round(fs / fit_rate_hz)``, at least
    1; ``p = round(memory_s x fs / D)`` blocks, at least 1). Leads are rounded to whole samples."""
    d, p, h = _sizes(fs, lead_times_s, memory_s, fit_rate_hz)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "regression":
        return _regression_mse(np.asarray(y, dtype=np.float64), d, p, h)
    max_lag = int(h.max(initial=0)) + p * d + d
    g = sample_autocovariance(y, max_lag)
    lags = np.arange(p)[:, None] * d + np.arange(-(d - 1), d)[None, :]  # (p, 2D - 1)
    tri = (d - np.abs(np.arange(-(d - 1), d))) / d**2
    col = (g[np.abs(lags)] * tri).sum(axis=1)  # Gamma's first column
    out = np.empty(h.size)
    for i, hh in enumerate(h):
        c = g[hh + np.arange(p)[:, None] * d + np.arange(d)[None, :]].mean(axis=1)
        if col[0] <= 0:
            out[i] = float(g[0])
            continue
        sol = solve_toeplitz(col, c)
        out[i] = max(float(g[0] - c @ sol), 0.0)
    return out


def _sizes(fs: float, lead_times_s: Sequence[float], memory_s: float,
           fit_rate_hz: float) -> tuple[int, int, np.ndarray]:
    """Block length ``D``, number of blocks ``p`` and the leads in samples."""
    fs = float(fs)
    d = max(1, int(round(fs / float(fit_rate_hz))))
    p = max(1, int(round(float(memory_s) * fs / d)))
    h = np.rint(np.asarray(lead_times_s, dtype=np.float64) * fs).astype(np.int64).reshape(-1)
    if np.any(h < 0):
        raise ValueError("lead_times_s must be >= 0")
    return d, p, h


def _design(x: np.ndarray, d: int, p: int, max_lead: int) -> tuple[np.ndarray, np.ndarray]:
    """The regression rows of a de-meaned series ``x``: the admissible ``t`` (every
    ``max(1, D // 2)`` samples) and the ``p`` block means ending at each, ``(rows, p)``."""
    t = np.arange(p * d - 1, x.size - 1 - max_lead, max(1, d // 2))
    if t.size <= p:
        raise ValueError(f"a series of {x.size} samples gives {t.size} rows for {p} block means "
                         "of memory; the regression needs more rows than that")
    return t, _block_means(np.concatenate([[0.0], np.cumsum(x)]), t, d, p)


def _block_means(c: np.ndarray, t: np.ndarray, d: int, p: int) -> np.ndarray:
    """``(len(t), p)``: the means of the ``p`` blocks of ``d`` samples ending at each ``t``
    (block 0 last), from the cumulative sum ``c`` (``c[0] = 0``)."""
    ends = t[:, None] - d * np.arange(p)[None, :]  # last sample of block j
    return (c[ends + 1] - c[ends + 1 - d]) / d


def _regression_mse(y: np.ndarray, d: int, p: int, h: np.ndarray) -> np.ndarray:
    x = y - np.mean(y)
    t, z = _design(x, d, p, int(h.max(initial=0)))
    q, _ = np.linalg.qr(z)
    targets = x[t[:, None] + h[None, :]]
    resid = targets - q @ (q.T @ targets)
    return np.sum(resid**2, axis=0) / (t.size - p)


def held_out_linear_errors(y: np.ndarray, fs: float, origins: Sequence[int],
                           lead_times_s: Sequence[float], history_s: float,
                           memory_s: float = 60.0, fit_rate_hz: float = 2.5) -> np.ndarray:
    """Errors (forecast minus truth, ``(origins, leads)``) of the regression estimator of
    :func:`optimal_linear_mse` used as a forecaster: at each origin (a sample index) it is fitted
    on the ``history_s`` seconds ending there only (de-meaned by that window's mean; least
    squares, ``scipy.linalg.lstsq``'s pivoted QR, so exact fits stay accurate) and applied to the
    block means ending at the origin. Leads are rounded to whole samples; ``ValueError`` when an
    origin leaves no full history or no truth, or the history gives too few rows."""
    x_all = np.asarray(y, dtype=np.float64)
    d, p, h = _sizes(fs, lead_times_s, memory_s, fit_rate_hz)
    n_hist = int(round(float(history_s) * float(fs)))
    org = np.asarray(origins, dtype=np.int64).reshape(-1)
    h_max = int(h.max(initial=0))
    if org.size and (org.min() < n_hist - 1 or org.max() + h_max > x_all.size - 1):
        raise ValueError(f"origins must lie in [{n_hist - 1}, {x_all.size - 1 - h_max}] for a "
                         f"{history_s:g} s history and {h_max} samples of lead, got "
                         f"{org.min()}-{org.max()}")
    out = np.empty((org.size, h.size))
    for i, o in enumerate(org):
        win = x_all[o - n_hist + 1 : o + 1]
        m = float(np.mean(win))
        x = win - m
        t, z = _design(x, d, p, h_max)
        coef = lstsq(z, x[t[:, None] + h[None, :]], lapack_driver="gelsy",
                     check_finite=False)[0]
        z0 = _block_means(np.concatenate([[0.0], np.cumsum(x)]), np.array([n_hist - 1]), d, p)
        out[i] = m + (z0 @ coef)[0] - x_all[o + h]
    return out
