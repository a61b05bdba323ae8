"""Calibration statistics of interval and quantile forecasts (numpy only).

* :func:`interval_coverage`: the fraction of truths inside ``[low, high]`` per lead, with a Wilson
  score interval (:func:`predictor._lib.intervals.wilson_interval`) on an effective number of
  independent origins (:func:`effective_sample_size`: forecasts from origins 0.5 s apart miss in
  runs, so their count overstates the information; the raw count is the default);
* :func:`mean_width`; :func:`interval_score`, Gneiting & Raftery (2007, J. Am. Stat. Assoc. 102,
  eq. 43): ``(high - low) + 2/alpha (low - y) 1{y < low} + 2/alpha (y - high) 1{y > high}`` for
  the central ``1 - alpha`` interval (lower is better; a proper score);
* :func:`quantile_score` (the pinball loss ``(1{y < x} - q)(x - y)``) and
  :func:`crps_from_quantiles`, the CRPS from a grid of forecast quantiles through the
  quantile-score integral ``CRPS = 2 int_0^1 QS_q dq`` (Laio & Tamea 2007; Gneiting & Ranjan
  2011), integrated with one cell of the level grid per quantile;
* :func:`reliability_curve`: the data of a reliability diagram (nominal against observed
  coverage, pooled over origins and leads, with Wilson intervals).

Arrays are ``(origins, leads)`` (any shape works where only elementwise operations are involved);
results are per lead (the last axis) unless said otherwise.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from predictor._lib.intervals import Z_95, wilson_interval
from predictor.base import check_in_range

__all__ = [
    "Coverage",
    "crps_from_quantiles",
    "effective_sample_size",
    "interval_coverage",
    "interval_score",
    "mean_width",
    "quantile_score",
    "reliability_curve",
]


def _finite(name: str, x: Any) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} holds non-finite values (NaN or inf)")
    return arr


def _triple(truth: Any, low: Any, high: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    y, lo, hi = _finite("truth", truth), _finite("low", low), _finite("high", high)
    if not (y.shape == lo.shape == hi.shape):
        raise ValueError(f"truth, low and high must have one shape, got {y.shape}, {lo.shape}, "
                         f"{hi.shape}")
    if np.any(lo > hi):
        raise ValueError("low must not exceed high")
    return y, lo, hi


def _tau(d: np.ndarray) -> float | None:
    """Integrated autocorrelation time of the centred series ``d`` (``None`` if constant)."""
    n = d.size
    var = float(np.dot(d, d))
    if n < 2 or var == 0.0:
        return None
    m = 1 << int(math.ceil(math.log2(2 * n)))
    spec = np.fft.rfft(d, m)
    acf = np.fft.irfft(spec * np.conj(spec), m)[:n] / var
    neg = np.flatnonzero(acf[1:] <= 0.0)
    stop = int(neg[0]) + 1 if neg.size else n
    return 1.0 + 2.0 * float(np.sum(acf[1:stop]))


def effective_sample_size(x: Any, groups: Any = None, fallback: Any = None) -> float:
    """Effective number of independent samples of the series ``x`` (1-D; e.g. a 0/1 miss
    indicator in origin order): ``n / tau``, ``tau = 1 + 2 sum_k rho_k`` with the lag-``k``
    autocorrelations summed up to the first that is <= 0 (the initial positive sequence), per
    contiguous group of ``groups`` (e.g. the series index) and added up; each group's value lies
    in ``[1, n]``. Where ``x`` is constant in a group its autocorrelation is undefined: the
    autocorrelation time of ``fallback`` (a series of the same length, e.g. the residuals the
    indicator was computed from) is used there, else the group counts as one sample."""
    v = _finite("x", x).reshape(-1)
    g = np.zeros(v.size, dtype=int) if groups is None else np.asarray(groups).reshape(-1)
    if g.size != v.size:
        raise ValueError(f"groups has {g.size} entries for {v.size} samples")
    fb = None if fallback is None else _finite("fallback", fallback).reshape(-1)
    if fb is not None and fb.size != v.size:
        raise ValueError(f"fallback has {fb.size} entries for {v.size} samples")
    total = 0.0
    for key in dict.fromkeys(g.tolist()):
        sel = g == key
        part = v[sel]
        n = part.size
        tau = _tau(part - part.mean())
        if tau is None and fb is not None:
            other = fb[sel]
            tau = _tau(other - other.mean())
        total += 1.0 if tau is None else min(float(n), max(1.0, n / tau))
    return total


@dataclasses.dataclass(frozen=True)
class Coverage:
    """Coverage per lead: ``hits`` of ``n`` inside, ``rate = hits / n``, and the Wilson interval
    ``(low, high)`` computed on ``n_effective`` samples with ``rate * n_effective`` hits."""

    hits: np.ndarray
    n: int
    rate: np.ndarray
    low: np.ndarray
    high: np.ndarray
    n_effective: np.ndarray


def interval_coverage(truth: Any, low: Any, high: Any, *, n_effective: Any = None,
                      z: float = Z_95) -> Coverage:
    """Coverage of the intervals ``[low, high]`` (inclusive) per lead (the last axis; over the
    first). ``n_effective``: one number or one per lead, at most the origin count (default: the
    origin count, i.e. independent origins)."""
    y, lo, hi = _triple(truth, low, high)
    y2 = y.reshape(y.shape[0], -1) if y.ndim > 1 else y.reshape(-1, 1)
    inside = (y2 >= lo.reshape(y2.shape)) & (y2 <= hi.reshape(y2.shape))
    n = int(inside.shape[0])
    if n == 0:
        raise ValueError("interval_coverage needs at least one origin")
    hits = inside.sum(axis=0)
    rate = hits / n
    ne, b = _wilson_effective(rate, n_effective, n, "origin", z)
    shape = y.shape[1:] if y.ndim > 1 else ()
    return Coverage(hits=hits.reshape(shape), n=n, rate=rate.reshape(shape),
                    low=b[:, 0].reshape(shape), high=b[:, 1].reshape(shape),
                    n_effective=np.array(ne, dtype=np.float64).reshape(shape))


def _wilson_effective(rate: np.ndarray, n_effective: Any, n: int, what: str,
                      z: float) -> tuple[np.ndarray, np.ndarray]:
    """``n_effective`` broadcast to ``rate`` (default ``n``; checked to lie in ``[1, n]``) and the
    Wilson interval of each rate on its effective count, rounded: ``(n_effective, (m, 2))``."""
    ne = np.broadcast_to(np.asarray(n if n_effective is None else n_effective,
                                    dtype=np.float64), rate.shape)
    if np.any(~np.isfinite(ne)) or np.any(ne < 1) or np.any(ne > n * (1 + 1e-9)):
        raise ValueError(f"n_effective must lie in [1, {n}] (the {what} count)")
    bounds = []
    for r, m in zip(rate, ne, strict=True):
        m_int = max(1, int(round(float(m))))
        bounds.append(wilson_interval(int(round(r * m_int)), m_int, z))
    return ne, np.array(bounds).reshape(-1, 2)


def mean_width(low: Any, high: Any) -> np.ndarray:
    """Mean of ``high - low`` over the first axis."""
    lo, hi = _finite("low", low), _finite("high", high)
    if lo.shape != hi.shape:
        raise ValueError(f"low and high must have one shape, got {lo.shape} and {hi.shape}")
    if np.any(lo > hi):
        raise ValueError("low must not exceed high")
    return np.mean(hi - lo, axis=0)


def interval_score(truth: Any, low: Any, high: Any, coverage: float) -> np.ndarray:
    """Gneiting & Raftery's interval score of the central ``coverage`` interval, per sample:
    ``(high - low) + 2/alpha (low - y)+ + 2/alpha (y - high)+``, ``alpha = 1 - coverage``."""
    c = check_in_range("coverage", coverage, 0.0, 1.0, low_open=True, high_open=True)
    y, lo, hi = _triple(truth, low, high)
    a = 1.0 - c
    return (hi - lo) + (2.0 / a) * np.maximum(lo - y, 0.0) + (2.0 / a) * np.maximum(y - hi, 0.0)


def _levels(levels: Any, allow_ends: bool) -> np.ndarray:
    q = _finite("levels", levels).reshape(-1)
    if q.size == 0:
        raise ValueError("levels must not be empty")
    lo_ok = q >= 0.0 if allow_ends else q > 0.0
    hi_ok = q <= 1.0 if allow_ends else q < 1.0
    if not np.all(lo_ok & hi_ok):
        raise ValueError(f"levels must lie in {'[0, 1]' if allow_ends else '(0, 1)'}, got "
                         f"{q[~(lo_ok & hi_ok)].tolist()}")
    if np.any(np.diff(q) <= 0):
        raise ValueError("levels must be strictly increasing")
    return q


def quantile_score(truth: Any, quantiles: Any, levels: Sequence[float]) -> np.ndarray:
    """Pinball loss ``(1{y < x} - q)(x - y)`` of the forecast quantiles ``quantiles`` (shape
    ``(len(levels),) + truth.shape``) at ``levels``: same shape, >= 0."""
    q = _levels(levels, allow_ends=True)
    y = _finite("truth", truth)
    x = _finite("quantiles", quantiles)
    if x.shape != (q.size,) + y.shape:
        raise ValueError(f"quantiles must have shape {(q.size,) + y.shape} (levels first), got "
                         f"{x.shape}")
    qq = q.reshape((q.size,) + (1,) * y.ndim)
    return ((y[None] < x).astype(np.float64) - qq) * (x - y[None])


def crps_from_quantiles(truth: Any, quantiles: Any, levels: Sequence[float]) -> np.ndarray:
    """CRPS of the quantile forecast, per sample: ``2 sum_i w_i QS_{q_i}`` with ``w_i`` the
    length of level ``q_i``'s cell (bounded by the midpoints to its neighbours and by 0 and 1):
    the midpoint rule on an even midpoint grid ``(i - 1/2) / K``, the trapezoid rule on a grid
    ``0, 1/K, ..., 1``; exact for a point forecast (every quantile equal) on either grid."""
    q = _levels(levels, allow_ends=True)
    qs = quantile_score(truth, quantiles, q)
    edges = np.concatenate([[0.0], (q[1:] + q[:-1]) / 2.0, [1.0]])
    w = np.diff(edges).reshape((q.size,) + (1,) * (qs.ndim - 1))
    return 2.0 * np.sum(w * qs, axis=0)


def reliability_curve(truth: Any, lows: Any, highs: Any, nominal: Sequence[float], *,
                      n_effective: Any = None, z: float = Z_95) -> dict[str, np.ndarray]:
    """Reliability-diagram data: for each nominal coverage ``nominal[i]`` the observed coverage of
    ``[lows[i], highs[i]]`` (each shaped like ``truth``) pooled over every sample, with a Wilson
    interval on ``n_effective[i]`` samples (default: all). Returns ``nominal``, ``observed``,
    ``low``, ``high`` and ``n`` (samples per point)."""
    nom = _levels(nominal, allow_ends=False)
    y = _finite("truth", truth)
    lo, hi = _finite("lows", lows), _finite("highs", highs)
    if lo.shape != (nom.size,) + y.shape or hi.shape != lo.shape:
        raise ValueError(f"lows and highs must have shape {(nom.size,) + y.shape}, got "
                         f"{lo.shape} and {hi.shape}")
    flat_y = y.reshape(1, -1)
    lo2, hi2 = lo.reshape(nom.size, -1), hi.reshape(nom.size, -1)
    if np.any(lo2 > hi2):
        raise ValueError("lows must not exceed highs")
    inside = (flat_y >= lo2) & (flat_y <= hi2)
    n = int(flat_y.shape[1])
    if n == 0:
        raise ValueError("reliability_curve needs at least one sample")
    obs = inside.mean(axis=1)
    _, b = _wilson_effective(obs, n_effective, n, "sample", z)
    return {"nominal": nom, "observed": obs, "low": b[:, 0], "high": b[:, 1],
            "n": np.full(nom.size, n)}
