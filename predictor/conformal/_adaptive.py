"""Adaptive intervals for a sea that differs from the calibration's: the interval scale per lead
learned online from the record's own matured forecast errors.

The method is adaptive conformal inference (Gibbs & Candes 2021, "Adaptive conformal inference
under distribution shift", NeurIPS) applied to the interval's scale instead of its level, as
in their multiplicative variant and in Angelopoulos, Candes & Tibshirani 2023 ("Conformal PID
control", the quantile tracker): for each calibrated lead ``L`` a factor ``theta_L`` multiplies
every interval, quantile and probability scale at that lead. Each forecast made in real time
(after ``fit`` and after every ``update``) is remembered with its interval at ``coverage``; once
the series has passed its origin + ``L`` (the truth is in the window), the miss
``err = |truth - forecast| > halfwidth`` updates

    log theta_L <- log theta_L + rate * (err - (1 - coverage)),

so the long-run miss rate at each lead tends to ``1 - coverage`` whatever the sea (the
guarantee of ACI: the average miss rate over ``T`` matured forecasts is within
``(max|log theta| + rate) / (rate T)`` of the target, for any sequence). Between calibrated leads
the factor is interpolated in ``log theta``. ``rate`` trades tracking speed against the
factor's noise (*assumed* default 0.01 per matured forecast: each miss at the 90 % target adds
0.01 x 0.9 to ``log theta``, so at one forecast every 0.5 s the factor doubles after
ln 2 / 0.009 = 77 misses in a row, about 39 s); ``|log theta|`` is bounded by
:data:`MAX_LOG_FACTOR`.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

#: Default learning rate of ``log theta`` per matured forecast (module docstring; *assumed*).
DEFAULT_ADAPT_RATE = 0.01
#: ``|log theta|`` is kept within this bound (*assumed*: a factor of 100 either way), so a lead
#: that never misses (a zero-width interval at lead 0 of a persistence forecast) cannot drive its
#: factor to 0 and a run of misses cannot make it overflow.
MAX_LOG_FACTOR = math.log(100.0)


class AdaptiveScale:
    """Per-lead interval factors learned from matured errors (module docstring).

    ``leads_s``: the calibrated leads; ``fs``: the sample rate; ``rate``, ``coverage``: the
    learning rate and the coverage tracked. Positions are absolute sample indices since the fit.
    """

    def __init__(self, leads_s: np.ndarray, fs: float, rate: float, coverage: float) -> None:
        self.leads_s = np.asarray(leads_s, dtype=np.float64)
        self.lags = self.leads_s * float(fs)  # samples after the origin
        self.rate = float(rate)
        self.alpha = 1.0 - float(coverage)
        self.log_factor = np.zeros(self.leads_s.size)
        self.matured = np.zeros(self.leads_s.size, dtype=np.int64)
        self.misses = np.zeros(self.leads_s.size, dtype=np.int64)
        self.end = -1  # absolute index of the window's last sample
        self._pending: deque[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = deque()

    def start(self, n_samples: int) -> None:
        """A fit on ``n_samples``: forget pending forecasts (factors are kept)."""
        self.end = int(n_samples) - 1
        self._pending.clear()

    def factor(self, lead_times_s: np.ndarray) -> np.ndarray:
        """``theta`` at each lead (interpolated in ``log theta`` between calibrated leads)."""
        return np.exp(np.interp(lead_times_s, self.leads_s, self.log_factor))

    def remember(self, point: np.ndarray, halfwidth: np.ndarray) -> None:
        """The forecast at the calibrated leads made now, with its interval half-widths."""
        self._pending.append((self.end, np.array(point, dtype=np.float64),
                              np.array(halfwidth, dtype=np.float64),
                              np.zeros(self.leads_s.size, dtype=bool)))

    def advance(self, window: np.ndarray, n_new: int) -> None:
        """``n_new`` samples arrived (``window``: the current window, its last sample the newest):
        score every remembered forecast whose lead has now passed and update the factors."""
        self.end += int(n_new)
        first = self.end - window.size + 1  # absolute index of window[0]
        grid = np.arange(window.size, dtype=np.float64)
        err_sum = np.zeros(self.leads_s.size)
        keep: deque[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = deque()
        for origin, point, hw, done in self._pending:
            at = origin + self.lags  # absolute (fractional) sample index of each target
            due = ~done & (at <= self.end)
            if due.any():
                pos = at[due] - first
                seen = pos >= 0  # a target older than the window is not scored
                idx = np.flatnonzero(due)[seen]
                if idx.size:
                    truth = np.interp(pos[seen], grid, window)
                    miss = np.abs(truth - point[idx]) > hw[idx]
                    err_sum[idx] += miss - self.alpha
                    self.matured[idx] += 1
                    self.misses[idx] += miss
                done = done | due
            if not done.all():
                keep.append((origin, point, hw, done))
        self._pending = keep
        self.log_factor = np.clip(self.log_factor + self.rate * err_sum, -MAX_LOG_FACTOR,
                                  MAX_LOG_FACTOR)
