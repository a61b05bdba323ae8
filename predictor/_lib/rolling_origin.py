"""Rolling-origin evaluation of any predictor on a 1-D series (numpy only).

For each origin (the index of a window's last sample) the predictor is fitted on the window ending
there (``mode="refit"``: a fresh clone per origin) or carried along by ``update`` from the previous
origin (``mode="update"``: the real-time mode), then asked for forecasts at the lead times; the
errors against the series (or a separate ``truth`` series, for example a recorded velocity when
``derivative=1``) are collected together with fit diagnostics and compute times.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from predictor._lib.metrics import skill
from predictor.base import check_fs, check_lead_times, check_positive, check_series, clone


@dataclass
class RollingResult:
    """Errors and diagnostics of a rolling-origin evaluation.

    ``errors[i, j]`` is forecast minus truth for origin ``origins[i]`` at ``lead_times_s[j]``.
    """

    lead_times_s: np.ndarray
    origins: np.ndarray
    errors: np.ndarray
    predictions: np.ndarray
    truth: np.ndarray
    window_max_abs: np.ndarray
    window_mean: np.ndarray
    fit_rmse: np.ndarray
    compute_time_s: np.ndarray  # wall clock of each fit / update
    cpu_time_s: np.ndarray  # process CPU time of each fit / update
    fallbacks: int

    def rmse(self) -> np.ndarray:
        """RMSE over origins at each lead time."""
        return np.sqrt(np.mean(self.errors**2, axis=0))

    def mean_forecast_rmse(self) -> np.ndarray:
        """RMSE over origins of the window-mean forecast at each lead time (skill reference)."""
        ref = self.window_mean[:, None] - self.truth
        return np.sqrt(np.mean(ref**2, axis=0))

    def skill(self) -> np.ndarray:
        """``1 - RMSE / RMSE(window mean)`` at each lead time."""
        return np.asarray(skill(self.rmse(), self.mean_forecast_rmse()))

    def interval_nondimensional_rmse(self, lead_s: float) -> np.ndarray:
        """Per origin: RMSE over the leads ``<= lead_s`` divided by ``max |window|`` (the paper's
        prediction RMSE over a prediction interval, Step V / Fig. 11 / Table I)."""
        sel = self.lead_times_s <= lead_s + 1e-9
        if not np.any(sel):
            raise ValueError(f"no lead times <= {lead_s} s")
        r = np.sqrt(np.mean(self.errors[:, sel] ** 2, axis=1))
        return r / np.where(self.window_max_abs > 0, self.window_max_abs, 1.0)

    def interval_rmse(self, lead_s: float) -> np.ndarray:
        """Per origin: dimensional RMSE over the leads ``<= lead_s``."""
        sel = self.lead_times_s <= lead_s + 1e-9
        if not np.any(sel):
            raise ValueError(f"no lead times <= {lead_s} s")
        return np.sqrt(np.mean(self.errors[:, sel] ** 2, axis=1))


def valid_origins(n: int, window: int, max_lead_samples: int) -> tuple[int, int]:
    """First and last admissible origin index (inclusive)."""
    first = window - 1
    last = n - 1 - max_lead_samples
    if last < first:
        raise ValueError(
            f"series of {n} samples is too short for a {window}-sample window plus "
            f"{max_lead_samples} samples of lead"
        )
    return first, last


def spread_origins(n: int, window: int, max_lead_samples: int, n_windows: int) -> np.ndarray:
    """``n_windows`` origins spread evenly over the admissible range."""
    first, last = valid_origins(n, window, max_lead_samples)
    if n_windows < 1:
        raise ValueError(f"n_windows must be >= 1, got {n_windows}")
    return np.unique(np.round(np.linspace(first, last, n_windows)).astype(int))


def check_stepped_runs(caller: str, series: Iterable[Any], fs: Any, window_s: Any, step_s: Any,
                       start_s: Any = None) -> tuple[list, list, list, float, float]:
    """The shared arguments of a real-time run along several series (the shrinkage fit, the
    conformal residuals), checked: the series as a list (at least one, else ``ValueError`` naming
    ``caller``), one sample rate and one ``start_s`` per series (a sequence of that length, or one
    value for all), and ``window_s`` and ``step_s`` as positive floats."""
    items = list(series)
    if not items:
        raise ValueError(f"{caller} needs at least one series")
    per_series = []
    for name, value, what in (("fs", fs, "sample rates"), ("start_s", start_s, "start times")):
        values = list(value) if isinstance(value, (list, tuple, np.ndarray)) \
            else [value] * len(items)
        if len(values) != len(items):
            raise ValueError(f"{name} gives {len(values)} {what} for {len(items)} series")
        per_series.append(values)
    return (items, *per_series, check_positive("window_s", window_s, "number of seconds"),
            check_positive("step_s", step_s, "number of seconds"))


def stepped_origins(n: int, fs: float, window: int, max_lead_s: float, step: int, *,
                    start_s: float | None = None, max_duration_s: float | None = None,
                    rng: np.random.Generator | None = None, where: str = "series"
                    ) -> np.ndarray:
    """Every ``step``-th admissible origin of a series of ``n`` samples at ``fs`` Hz: after a
    ``window``-sample window (and from ``start_s`` seconds on, if given), leaving ``max_lead_s``
    seconds of truth after it. ``max_duration_s`` keeps a run of that many seconds of origins
    starting at an offset drawn from ``rng`` (the only random choice). ``ValueError`` naming
    ``where`` if no origin is admissible. (Used by the shrinkage fit and the conformal
    residuals.)"""
    first = window - 1
    if start_s is not None:
        first = max(first, int(math.ceil(float(start_s) * fs - 1e-9)))
    last = n - 1 - int(math.ceil(max_lead_s * fs))
    if window < 2 or last < first:
        raise ValueError(f"{where}: {n} samples at {fs:g} Hz are too short for a "
                         f"{window / fs:g} s window plus {max_lead_s:g} s of lead"
                         + (f" from {start_s:g} s on" if start_s is not None else ""))
    if max_duration_s is not None:
        span = int(round(float(max_duration_s) * fs))
        if span < 0:
            raise ValueError(f"max_duration_s must be >= 0, got {max_duration_s!r}")
        if last - first > span:
            if rng is None:
                raise ValueError("max_duration_s needs an rng to draw the run's offset")
            first += int(rng.integers(0, last - first - span + 1))
            last = first + span
    return np.arange(first, last + 1, step)


def rolling_origin(
    predictor: Any,
    y: Any,
    fs: float,
    window_s: float,
    lead_times_s: Any,
    *,
    origins: Any = None,
    n_windows: int | None = None,
    stride_s: float | None = None,
    derivative: int = 0,
    truth: Any = None,
    mode: str = "refit",
    iterate: Callable[[Iterable[Any]], Iterable[Any]] | None = None,
) -> RollingResult:
    """Evaluate ``predictor`` on windows of ``window_s`` seconds of ``y`` at the given origins.

    Origins are sample indices of each window's last sample: given explicitly, or ``n_windows``
    spread evenly, or every ``stride_s`` seconds (default: 10 windows). ``iterate`` wraps the loop
    (pass ``tqdm`` for a progress bar). ``mode="update"`` fits once at the first origin and then
    calls ``predictor.update`` with the samples between consecutive origins.
    """
    fs = check_fs(fs)
    series = check_series(y, "y", 2)
    leads = check_lead_times(lead_times_s).reshape(-1)
    if leads.size == 0:
        raise ValueError("lead_times_s must not be empty")
    if derivative not in (0, 1, 2):
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
    if truth is None:
        if derivative != 0:
            raise ValueError("derivative > 0 needs the matching truth series")
        truth_series = series
    else:
        truth_series = check_series(truth, "truth", series.size)
        if truth_series.size != series.size:
            raise ValueError("truth must have the same length as y")
    if mode not in ("refit", "update"):
        raise ValueError(f"mode must be 'refit' or 'update', got {mode!r}")
    window = int(round(float(window_s) * fs))
    if window < 2:
        raise ValueError(f"window_s={window_s} gives fewer than 2 samples at {fs} Hz")
    max_lead = int(np.ceil(max(float(np.max(leads)), 0.0) * fs))
    first, last = valid_origins(series.size, window, max_lead)
    if origins is not None:
        org = np.asarray(origins, dtype=int).reshape(-1)
        if org.size == 0 or org.min() < first or org.max() > last:
            raise ValueError(f"origins must lie in [{first}, {last}]")
    elif n_windows is not None:
        org = spread_origins(series.size, window, max_lead, n_windows)
    else:
        stride = int(round(float(stride_s) * fs)) if stride_s is not None else None
        if stride is None:
            org = spread_origins(series.size, window, max_lead, 10)
        else:
            if stride < 1:
                raise ValueError(f"stride_s={stride_s} is below one sample")
            org = np.arange(first, last + 1, stride)
    if mode == "update" and np.any(np.diff(org) <= 0):
        raise ValueError("mode='update' needs strictly increasing origins")

    t_all = np.arange(series.size) / fs
    n_o, n_l = org.size, leads.size
    pred = np.empty((n_o, n_l))
    tru = np.empty((n_o, n_l))
    wmax = np.empty(n_o)
    wmean = np.empty(n_o)
    frmse = np.empty(n_o)
    ctime = np.empty(n_o)
    cputime = np.empty(n_o)
    fallbacks = 0
    loop: Iterable[Any] = range(n_o)
    if iterate is not None:
        loop = iterate(loop)
    model = None
    for i in loop:
        o = int(org[i])
        win = series[o - window + 1 : o + 1]
        t0, c0 = time.perf_counter(), time.process_time()
        if mode == "refit" or model is None:
            model = clone(predictor)
            model.fit(win, fs)
        else:
            model.update(series[int(org[i - 1]) + 1 : o + 1])
        ctime[i] = time.perf_counter() - t0
        cputime[i] = time.process_time() - c0
        pred[i] = model.predict(leads, derivative)
        tru[i] = np.interp(t_all[o] + leads, t_all, truth_series)
        wmax[i] = float(np.max(np.abs(win)))
        wmean[i] = float(np.mean(win)) if derivative == 0 else 0.0
        frmse[i] = float(model.fit_rmse_)
        fallbacks += int(getattr(model, "fallback_", None) is not None)
    return RollingResult(
        lead_times_s=leads,
        origins=org,
        errors=pred - tru,
        predictions=pred,
        truth=tru,
        window_max_abs=wmax,
        window_mean=wmean,
        fit_rmse=frmse,
        compute_time_s=ctime,
        cpu_time_s=cputime,
        fallbacks=fallbacks,
    )
