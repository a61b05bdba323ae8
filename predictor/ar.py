"""Autoregressive baseline: least squares on a decimated window, forecasts by iteration.

Why these choices (``../shared/reference/ship-and-approach-facts.md``, "The seed paper"): on a
continuous-spectrum sea a least-squares AR(20) at 2.5 Hz beat every sine-summation variant at 5-20 s
leads. One-step information criteria pick orders far too short for 10 s forecasts, so the order
rule here spans at least one dominant period of the window.

* Decimation: block means of ``D = round(fs / fit_rate_hz)`` samples (a simple anti-alias filter),
  aligned so that the last block ends at the window's last sample. Ship motion has periods of
  3-20 s, far above the 0.8 s Nyquist period at 2.5 Hz.
* Order rule (``order=None``): ``p = max(min_order, ceil(periods * T_dom * f_d))`` with ``T_dom``
  the period of the strongest periodogram peak of the decimated window and ``f_d`` the decimated
  rate, capped at ``(n_d - 1) // 3`` so at least two equations per coefficient remain. The order is
  chosen by ``fit`` and kept by ``update``.
* Fit: least squares on the de-meaned decimated series with a small ridge; if the fitted model is
  not stable its characteristic roots are pulled inside radius 0.995 (``a_k -> a_k rho^k``), so
  forecasts decay to the window mean instead of exploding.
* Forecast and derivatives: the AR recursion is iterated on the decimated grid; a cubic spline
  through the decimated history and forecast gives values and analytic first and second
  derivatives at any lead time.
* ``fit_rmse_``: RMS one-step-ahead residual on the decimated window (units of the data).
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.interpolate import CubicSpline

from predictor.base import BasePredictor

#: Characteristic roots of an unstable fit are pulled inside this radius.
STABLE_RADIUS = 0.995


class ARPredictor(BasePredictor):
    """AR(p) forecaster on a block-mean decimated window.

    Parameters
    ----------
    order : fixed AR order, or ``None`` for the period-spanning rule above.
    fit_rate_hz : target rate of the decimation (2.5 Hz as in the facts file's AR(20) result).
    min_order : lower bound of the order rule (20, the facts file's AR(20) at 2.5 Hz).
    periods : the order rule spans at least this many dominant periods.
    ridge : relative ridge on the least-squares normal equations.

    Fitted attributes: ``coef_`` (``a_1..a_p`` of ``x_t = sum a_k x_{t-k} + e_t`` on the de-meaned
    decimated series), ``order_``, ``mean_``, ``decimation_``, ``dominant_period_s_``,
    ``stabilized_`` (True if roots were pulled in), ``fit_rmse_``, ``cutoff_``.
    """

    def __init__(
        self,
        order: int | None = None,
        fit_rate_hz: float = 2.5,
        min_order: int = 20,
        periods: float = 1.0,
        ridge: float = 1e-6,
    ) -> None:
        self.order = order
        self.fit_rate_hz = fit_rate_hz
        self.min_order = min_order
        self.periods = periods
        self.ridge = ridge

    def _validate_params(self) -> None:
        if self.order is not None and (isinstance(self.order, bool) or int(self.order) < 1):
            raise ValueError(f"order must be None or an integer >= 1, got {self.order!r}")
        for name in ("fit_rate_hz", "periods"):
            v = getattr(self, name)
            if not np.isfinite(float(v)) or float(v) <= 0:
                raise ValueError(f"{name} must be a positive number, got {v!r}")
        if int(self.min_order) < 1:
            raise ValueError(f"min_order must be >= 1, got {self.min_order!r}")
        if not np.isfinite(float(self.ridge)) or float(self.ridge) < 0:
            raise ValueError(f"ridge must be >= 0, got {self.ridge!r}")

    # ----------------------------------------------------------------------------- helpers
    def _decimate(self, y: np.ndarray, fs: float) -> np.ndarray:
        d = self.decimation_
        nb = y.size // d
        return y[y.size - nb * d :].reshape(nb, d).mean(axis=1)

    def _choose_order(self, x: np.ndarray, fd: float) -> int:
        cap = (x.size - 1) // 3
        if self.order is not None:
            if int(self.order) > cap:
                raise ValueError(
                    f"order={self.order} needs at least {3 * int(self.order) + 1} decimated "
                    f"samples, the window gives {x.size} at {fd:g} Hz"
                )
            self.dominant_period_s_ = float("nan")
            return int(self.order)
        if cap < 1:
            raise ValueError(
                f"the window gives only {x.size} samples at {fd:g} Hz; the AR fit needs at least 4"
            )
        spec = np.abs(np.fft.rfft(x - x.mean())) ** 2
        freqs = np.fft.rfftfreq(x.size, 1.0 / fd)
        if spec.size > 1 and np.any(spec[1:] > 0):
            k = 1 + int(np.argmax(spec[1:]))
            t_dom = 1.0 / freqs[k]
        else:
            t_dom = 0.0
        self.dominant_period_s_ = float(t_dom)
        rule = max(int(self.min_order), int(np.ceil(float(self.periods) * t_dom * fd)))
        return max(1, min(rule, cap))

    def _fit_coefficients(self, x_raw: np.ndarray) -> None:
        p = self.order_
        self.mean_ = float(np.mean(x_raw))
        x = x_raw - self.mean_
        # rows: [x_{t-1}, ..., x_{t-p}] for t = p..n-1
        lagged = sliding_window_view(x[:-1], p)[:, ::-1]
        target = x[p:]
        gram = lagged.T @ lagged
        scale = float(np.trace(gram)) / p if p else 0.0
        gram.flat[:: p + 1] += float(self.ridge) * scale + 1e-300
        coef = np.linalg.solve(gram, lagged.T @ target)
        resid = target - lagged @ coef
        roots = np.roots(np.concatenate([[1.0], -coef]))
        radius = float(np.max(np.abs(roots))) if roots.size else 0.0
        self.stabilized_ = bool(radius >= STABLE_RADIUS)
        if self.stabilized_:
            rho = STABLE_RADIUS / radius
            coef = coef * rho ** np.arange(1, p + 1)
            resid = target - lagged @ coef
        if not np.all(np.isfinite(coef)):  # pragma: no cover - solve on finite data
            coef = np.zeros(p)
            resid = target
        self.coef_ = coef
        self._history = x
        self.fit_rmse_ = float(np.sqrt(np.mean(resid**2))) if resid.size else 0.0
        self._spline = None
        self._spline_horizon = 0.0

    # ----------------------------------------------------------------------------- protocol
    def _fit(self, y: np.ndarray, fs: float) -> None:
        self.decimation_ = max(1, int(round(fs / float(self.fit_rate_hz))))
        x = self._decimate(y, fs)
        fd = fs / self.decimation_
        self.order_ = self._choose_order(x, fd)
        self._fit_coefficients(x)

    def _update(self, y: np.ndarray, n_new: int) -> None:
        self._fit_coefficients(self._decimate(y, self.fs_))

    def _forecast_spline(self, horizon_s: float) -> CubicSpline:
        if self._spline is not None and self._spline_horizon >= horizon_s:
            return self._spline
        d = self.decimation_
        dt_d = d / self.fs_
        lag = (d - 1) / (2.0 * self.fs_)  # the last block's centre is this far before the cutoff
        n_steps = int(np.ceil((max(horizon_s, 0.0) + lag) / dt_d)) + 3
        p = self.order_
        buf = np.concatenate([self._history, np.zeros(n_steps)])
        n0 = self._history.size
        a = self.coef_
        for j in range(n0, n0 + n_steps):
            buf[j] = a @ buf[j - p : j][::-1]
        t = (np.arange(buf.size) - (n0 - 1)) * dt_d - lag  # relative to the cutoff
        self._spline = CubicSpline(t, buf + self.mean_)
        self._spline_horizon = float(t[-1] - dt_d)
        return self._spline

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        horizon = float(np.max(lead_times_s)) if lead_times_s.size else 0.0
        spline = self._forecast_spline(horizon)
        return spline(lead_times_s, derivative)
