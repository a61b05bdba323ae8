"""Calibrated forecast intervals around any predictor: split conformal prediction per lead.

A landing decision is a risk decision: not "is the forecast touchdown inside the limits" but "how
likely is it to be outside them". :class:`ConformalPredictor` wraps any predictor (the
:class:`~predictor.base.BasePredictor` protocol) and turns its point forecast into intervals,
quantiles and exceedance probabilities that hold, on data like the calibration data, for forecasts
made the way the environment makes them.

How (split conformal, Vovk et al. 2005; Lei et al. 2018; Angelopoulos & Bates 2023):

1. **Residuals in real-time mode.** :meth:`ConformalPredictor.calibrate` runs the base along each
   calibration series exactly as the environment runs predictors: fitted once on a window of
   ``window_s`` seconds at the first origin, then ``update``-d every ``step_s`` seconds (0.5 s,
   the environment's forecast update) with the new samples, forecasting at every origin
   (:func:`collect_residuals`, built on :func:`predictor.rolling_origin`). The residual at origin
   ``o`` and lead ``L`` is ``r = truth(o + L) - forecast(L)``. Give it VALIDATION data (the
   project's splits: ``deck_env.records.SPLITS``, realizations 5-6): never the test split.
   ``calibrate(..., use="fresh")`` makes the residuals of a fresh fit at every origin instead,
   for that use. The calibration records its ``use`` and ``step_s``; the interval methods warn
   (:class:`CalibrationUseWarning`, or refuse with ``check_use="error"``) when the predictor is
   used another way (:mod:`predictor.conformal._use`: another update cadence, repeated fresh
   fits on a real-time calibration, updates on a fresh one), because the coverage holds only for
   the use calibrated (issue 24: a 0.5 s real-time calibration covered 79-84 % at 90 % with fresh
   fits and 69-89 % updated every 5 s).
2. **Local scaling** (``scale="window_std"``, the default). Each residual is divided by the
   spread ``s`` of the window the forecast was made from (its population standard deviation,
   floored at ``spread_floor`` times the median calibration spread so a constant window still
   gets a non-zero interval); at prediction the tables are multiplied by the current window's
   ``s``. Intervals then widen in rougher seas. ``scale=None`` uses raw residuals (``s = 1``).
3. **Quantile tables per lead.** Per calibrated lead the empirical quantile function of
   ``|r| / s`` (for intervals) and of the signed ``r / s`` (for quantiles and probabilities) is
   stored on a grid of levels (every order statistic when there are at most ``max_levels``
   residuals per lead; else ``max_levels + 1`` evenly spaced levels, linear in between), in a
   :class:`ConformalCalibration`: plain arrays, JSON-safe (``to_dict``/``from_dict``, no pickle),
   with a :meth:`~ConformalCalibration.fingerprint` for cache keys.
4. **Finite-sample correction.** The interval at coverage ``c`` is ``f +- s q`` with ``q`` the
   ``k``-th smallest ``|r| / s``, ``k = ceil((n + 1) c)`` (the split-conformal rank: its level is
   ``ceil((n + 1) c) / n``); a coverage needing ``k > n`` raises ``ValueError`` (the interval
   would be infinite). For exchangeable residuals this covers with probability >= ``c``.
   Signed quantiles at level ``q`` use rank ``ceil((n + 1) q)`` for ``q >= 1/2`` and
   ``floor((n + 1) q)`` below (each one-sided bound conservative), clipped to ``[1, n]``: levels
   0 and 1 give the smallest and largest calibration residual.
5. **Between and beyond calibrated leads.** Tables are interpolated linearly in the lead between
   calibrated leads (quantile averaging keeps them monotone). A lead outside the calibrated range
   raises ``ValueError`` (nothing is extrapolated).

Choices where the method leaves room (documented, tested):

* :meth:`~ConformalPredictor.predict_interval` is symmetric in ``|r|``: it always contains the
  point forecast (``low <= point <= high``) and has the exact split-conformal guarantee;
  :meth:`~ConformalPredictor.predict_quantiles` and the probabilities use the signed residuals, so
  a biased or skewed error distribution shows there honestly (the central interval between the
  signed quantiles ``(1 - c) / 2`` and ``(1 + c) / 2`` also covers with probability >= ``c``, but
  need not contain the point forecast).
* :meth:`~ConformalPredictor.predict_cdf`: the empirical CDF of the calibration residuals (linear
  between order statistics), shrunk toward 1/2 as ``(n F + 1/2) / (n + 1)``, so an event beyond
  every calibration residual gets probability ``1 / (2 (n + 1))``, not 0 (the midpoint of the
  conformal predictive distribution's bounds ``[j, j + 1] / (n + 1)``).

**Adaptive intervals** (``adapt_rate``; :mod:`predictor.conformal._adaptive`): for a record
whose sea differs from the calibration's, a per-lead factor on every interval learned in real
time from the record's own matured errors (adaptive conformal inference on the scale, Gibbs &
Candes 2021), so the miss rate at ``adapt_coverage`` tends to its target whatever the sea.

What the guarantee does NOT cover (say so wherever the numbers are used): consecutive origins
0.5 s apart give strongly correlated residuals, so the calibration sample holds far fewer
independent errors than residuals, and the coverage guarantee is marginal over origins of data
*like the calibration data*: a test sea state with other statistics (spread, spectrum) than the
calibration one can under- or over-cover; the window-std scaling absorbs a change in spread, not
one in spectral shape. Intervals are for the value (``derivative=0``) only.

Layers: the calibration tables (``_tables``: :class:`ConformalCalibration`, the checks and
defaults), fitting them (``_fitting``: :func:`collect_residuals`, :class:`ResidualSet`,
:func:`calibration_from_residuals`), the use check (``_use``), the adaptive scale
(``_adaptive``) and, here, the predictor wrapper :class:`ConformalPredictor`;
every public name is imported from ``predictor.conformal``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from predictor.base import (
    WrappedPredictor,
    check_in_range,
    check_lead_times,
    check_positive,
    check_predictor,
)
from predictor.conformal._adaptive import DEFAULT_ADAPT_RATE, AdaptiveScale
from predictor.conformal._fitting import (
    ResidualSet,
    base_description,
    calibration_from_residuals,
    collect_residuals,
)
from predictor.conformal._tables import (
    CALIBRATION_FORMAT,
    DEFAULT_CALIBRATION_LEADS_S,
    DEFAULT_MAX_LEVELS,
    DEFAULT_SPREAD_FLOOR,
    SCALES,
    USES,
    ConformalCalibration,
    check_coverage,
    check_quantile_levels,
    window_spread,
)
from predictor.conformal._use import USE_CHECKS, CalibrationUseWarning, UseTracker
from predictor.shrinkage import preferred_window_s

__all__ = [
    "CALIBRATION_FORMAT",
    "DEFAULT_ADAPT_RATE",
    "DEFAULT_CALIBRATION_LEADS_S",
    "DEFAULT_MAX_LEVELS",
    "DEFAULT_SPREAD_FLOOR",
    "SCALES",
    "USES",
    "USE_CHECKS",
    "CalibrationUseWarning",
    "ConformalCalibration",
    "ConformalPredictor",
    "ResidualSet",
    "base_description",
    "calibration_from_residuals",
    "check_coverage",
    "check_quantile_levels",
    "collect_residuals",
    "window_spread",
]


# ------------------------------------------------------------------------------- predictor
class ConformalPredictor(WrappedPredictor):
    """Any predictor with split-conformal intervals, quantiles and probabilities per lead.

    Point forecasts (``fit``/``update``/``predict``, derivatives included) are the base's,
    unchanged; the wrapper only tracks its window's spread. Calibrate first
    (:meth:`calibrate`, on validation series), or pass a stored calibration.

    Parameters
    ----------
    base : the predictor to wrap (cloned, unfitted, at ``fit`` and in :meth:`calibrate`).
    window_s : the window [s] the base is calibrated on and should be given (default: the base's
        ``history_s``, else 50 s); also this predictor's ``history_s`` (what the env reads), so
        a wrapped sine summation asks for 50 s even if the environment's own window differs.
    scale : ``"window_std"`` (residuals relative to the window's standard deviation) or ``None``.
    spread_floor : the floor of the spread, as a fraction of the median calibration spread.
    max_levels : most levels stored per quantile table (module docstring).
    calibration : a stored :class:`ConformalCalibration` (or its ``to_dict()``) to use when
        :meth:`calibrate` has not been called; it survives :func:`predictor.clone` (the learned
        ``calibration_`` does not), so pass ``calibration=cp.calibration_`` to a copy that must
        keep it (the environment clones its prototype predictor per channel). It must match
        ``base``, ``window_s`` and ``scale`` (else ``ValueError`` at ``fit``).
    check_use : what the interval methods do when the predictor is used another way than the
        calibration's residuals were made (its ``use`` and ``step_s``; :mod:`._use`): ``"warn"``
        (a :class:`CalibrationUseWarning`, once per kind), ``"error"`` (``ValueError``) or
        ``"off"``.
    adapt_rate : ``None`` (the calibration's intervals as they are) or the learning rate of the
        adaptive interval scale (e.g. :data:`DEFAULT_ADAPT_RATE`): per calibrated lead a factor
        learned in real time from this record's own matured errors, so the miss rate at
        ``adapt_coverage`` tends to its target on a sea unlike the calibration's
        (:mod:`._adaptive`; adaptive conformal inference on the scale). It learns from
        ``update``: use it in real time.
    adapt_coverage : the coverage the adaptive scale tracks (default 0.9); every interval,
        quantile and probability at a lead is scaled by that lead's factor.

    Learned attributes: ``calibration_`` (set by :meth:`calibrate`, kept by ``fit``; else taken
    from ``calibration`` at ``fit``), ``base_`` (the fitted clone), ``spread_`` (the current
    window's standard deviation), ``scale_`` (the ``s`` intervals are multiplied by),
    ``fit_rmse_`` and ``fallback_`` (the base's), ``cutoff_``; with ``adapt_rate``,
    ``adaptive_`` (the :class:`~predictor.conformal._adaptive.AdaptiveScale`: ``log_factor``,
    ``matured`` and ``misses`` per calibrated lead; reset by ``fit``).

    Lead times outside the calibrated ones raise ``ValueError`` in the interval methods.
    """

    def __init__(self, base: Any, window_s: float | None = None,
                 scale: str | None = "window_std", spread_floor: float = DEFAULT_SPREAD_FLOOR,
                 max_levels: int = DEFAULT_MAX_LEVELS,
                 calibration: ConformalCalibration | Mapping[str, Any] | None = None,
                 check_use: str = "warn", adapt_rate: float | None = None,
                 adapt_coverage: float = 0.9) -> None:
        self.base = base
        self.window_s = window_s
        self.scale = scale
        self.spread_floor = spread_floor
        self.max_levels = max_levels
        self.calibration = calibration
        self.check_use = check_use
        self.adapt_rate = adapt_rate
        self.adapt_coverage = adapt_coverage
        self._use = UseTracker()

    @property
    def history_s(self) -> float:
        """The window this predictor asks for [s]: the one its intervals are calibrated for
        (``window_s``, else the base's ``history_s``, else 50 s, the environment's window), so
        the environment, which reads ``history_s``, hands over exactly that window."""
        return self.calibration_window_s()

    def calibration_window_s(self) -> float:
        """The window [s] calibration runs the base on (``window_s``, else the base's)."""
        return float(self.window_s) if self.window_s is not None else preferred_window_s(
            self.base)

    # ----------------------------------------------------------------------------- checks
    def _validate_params(self) -> None:
        check_predictor(self.base, "base")
        if self.window_s is not None:
            check_positive("window_s", self.window_s, "number of seconds")
        if self.scale not in SCALES:
            raise ValueError(f"scale must be one of {SCALES}, got {self.scale!r}")
        check_positive("spread_floor", self.spread_floor)
        m = self.max_levels
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
            raise ValueError(f"max_levels must be an integer >= 1, got {m!r}")
        if self.check_use not in USE_CHECKS:
            raise ValueError(f"check_use must be one of {USE_CHECKS}, got {self.check_use!r}")
        if self.adapt_rate is not None:
            check_in_range("adapt_rate", self.adapt_rate, 0.0, 1.0, low_open=True)
        check_coverage(self.adapt_coverage)
        if self.calibration is not None:
            self._check_compatible(self._param_calibration(), "calibration")

    def _param_calibration(self) -> ConformalCalibration:
        c = self.calibration
        if isinstance(c, ConformalCalibration):
            return c
        if isinstance(c, Mapping):
            return ConformalCalibration.from_dict(c)
        raise ValueError(f"calibration must be None, a ConformalCalibration or its to_dict(), "
                         f"got {type(c).__name__}")

    def _check_compatible(self, cal: ConformalCalibration, where: str) -> None:
        mine = base_description(self.base)
        if cal.base != mine:
            raise ValueError(f"{where} was made for {cal.base['class']} with parameters "
                             f"{cal.base.get('params')}, this wraps {mine['class']} with "
                             f"{mine['params']}")
        if cal.scale != self.scale:
            raise ValueError(f"{where} was made with scale={cal.scale!r}, this predictor has "
                             f"scale={self.scale!r}")
        w = self.calibration_window_s()
        if abs(cal.window_s - w) > 1e-9 * max(1.0, w):
            raise ValueError(f"{where} was made on {cal.window_s:g} s windows, this predictor's "
                             f"window is {w:g} s")

    # ----------------------------------------------------------------------------- calibration
    def calibrate(
        self,
        signals: Sequence[Any],
        fs: float | Sequence[float],
        lead_times_s: Iterable[float] = DEFAULT_CALIBRATION_LEADS_S,
        step_s: float = 0.5,
        *,
        start_s: float | Sequence[float | None] | None = None,
        max_duration_s: float | None = None,
        seed: int = 0,
        progress: bool = False,
        use: str = "realtime",
    ) -> ConformalPredictor:
        """Collect the base's residuals along ``signals`` (a list of 1-D series) made the way the
        predictor will be used (``use``: ``"realtime"``, fitted once and updated every
        ``step_s``, the environment's use; or ``"fresh"``, a fresh fit on the window at each
        origin ``step_s`` apart) and set ``calibration_``; returns ``self``. The calibration
        records its ``use`` and ``step_s``, and the interval methods check the predictor is used
        that way (``check_use``). See :func:`collect_residuals` for the run (``start_s``,
        ``max_duration_s``, ``seed``, ``progress``) and the module docstring for the tables. Use
        validation series, never the test split."""
        self._validate_params()
        if isinstance(signals, np.ndarray) and signals.ndim == 1:
            raise ValueError("signals must be a list of 1-D series (wrap a single series in a "
                             "list)")
        rs = collect_residuals(self.base, signals, fs, lead_times_s,
                               window_s=self.calibration_window_s(), step_s=step_s,
                               start_s=start_s, max_duration_s=max_duration_s, seed=seed,
                               progress=progress, use=use)
        self.calibration_ = calibration_from_residuals(rs, self.scale, float(self.spread_floor),
                                                       int(self.max_levels))
        return self

    # ----------------------------------------------------------------------------- protocol
    def fit(self, y: Any, fs: float) -> ConformalPredictor:
        """Fit the base on ``y`` (see :meth:`BasePredictor.fit`); ``calibration_`` is kept."""
        cal = getattr(self, "calibration_", None)
        super().fit(y, fs)
        if cal is not None:
            self._check_compatible(cal, "calibration_ (from calibrate)")
            self.calibration_ = cal
        elif self.calibration is not None:
            self.calibration_ = self._param_calibration()
        self._use.fitted()
        self._start_adaptive()
        return self

    def _update(self, y: np.ndarray, n_new: int) -> None:
        super()._update(y, n_new)
        self._use.updated(n_new)
        a = getattr(self, "adaptive_", None)
        if a is not None:
            a.advance(self.window_, n_new)
            self._remember_forecast(a)

    # ----------------------------------------------------------------------------- adaptive
    def _start_adaptive(self) -> None:
        cal = getattr(self, "calibration_", None)
        if self.adapt_rate is None or cal is None:
            return
        a = AdaptiveScale(cal.lead_times_s, self.fs_, float(self.adapt_rate),
                          float(self.adapt_coverage))
        a.start(self.n_samples_)
        self.adaptive_ = a
        self._remember_forecast(a)

    def _remember_forecast(self, a: AdaptiveScale) -> None:
        cal = self.calibration_
        leads = cal.lead_times_s
        hw = cal.halfwidth(leads, float(self.adapt_coverage)) * cal.scale_for_spread(self.spread_)
        a.remember(self._point(leads), hw * a.factor(leads))

    def _scales(self, flat: np.ndarray) -> np.ndarray:
        """The scale at each lead: the window's ``s`` times the adaptive factor (if any)."""
        a = getattr(self, "adaptive_", None)
        return self.scale_ if a is None else self.scale_ * a.factor(flat)

    def _refresh(self, y: np.ndarray) -> None:
        self.spread_ = window_spread(y)
        super()._refresh(y)
        self._cache = None  # (leads, point forecast) of the last request since the last change

    def _point(self, lt: np.ndarray) -> np.ndarray:
        c = self._cache
        if c is not None and np.array_equal(c[0], lt):
            return c[1]
        f = np.asarray(self.base_.predict(lt, 0), dtype=np.float64)
        self._cache = (lt.copy(), f)
        return f

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        if derivative == 0:
            return self._point(lead_times_s).copy()
        return self.base_.predict(lead_times_s, derivative)

    # ----------------------------------------------------------------------------- intervals
    def _ready(self) -> ConformalCalibration:
        """The calibration, after checking it applies to the current window."""
        self._check_fitted()
        cal = getattr(self, "calibration_", None)
        if cal is None:
            raise ValueError(f"this {type(self).__name__} has no calibration data: call "
                             "calibrate(signals, fs) (validation series) or pass calibration=... "
                             "before asking for intervals, quantiles or probabilities")
        expect = int(round(cal.window_s * self.fs_))
        if self.n_samples_ != expect:
            raise ValueError(f"the calibration holds for {cal.window_s:g} s windows ({expect} "
                             f"samples at {self.fs_:g} Hz); this predictor was fitted on "
                             f"{self.n_samples_} samples")
        if not any(abs(self.fs_ - f) <= 1e-9 * f for f in cal.fs):
            raise ValueError(f"the calibration was made at {', '.join(f'{f:g}' for f in cal.fs)} "
                             f"Hz; this predictor was fitted at {self.fs_:g} Hz")
        self.scale_ = cal.scale_for_spread(self.spread_)  # spread_: this window's (_refresh)
        self._use.check(cal.use, cal.step_s, self.fs_, self.check_use, self)
        return cal

    def predict_interval(self, lead_times_s: Any,
                         coverage: float = 0.9) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` of the split-conformal ``coverage`` interval at each lead (arrays of the
        leads' shape): ``point -/+ s q_c(L)``, so ``low <= point <= high``, always finite."""
        c = check_coverage(coverage)
        cal = self._ready()
        lt = check_lead_times(lead_times_s)
        flat = lt.reshape(-1)
        hw = cal.halfwidth(flat, c) * self._scales(flat)
        f = self._point(flat)
        return (f - hw).reshape(lt.shape), (f + hw).reshape(lt.shape)

    def predict_quantiles(self, lead_times_s: Any, q: Any) -> np.ndarray:
        """Forecast quantiles from the SIGNED residuals at levels ``q`` (sorted, in [0, 1]):
        shape ``(len(q),) + leads' shape``, non-decreasing along ``q``."""
        qs = check_quantile_levels(q)
        cal = self._ready()
        lt = check_lead_times(lead_times_s)
        flat = lt.reshape(-1)
        out = self._point(flat)[None, :] + self._scales(flat) * cal.quantiles(flat, qs)
        return out.reshape((qs.size,) + lt.shape)

    def predict_cdf(self, lead_times_s: Any, x: Any) -> np.ndarray:
        """``P(y(L) <= x)`` at each lead, from the signed residuals (module docstring: never
        exactly 0 or 1 for finite ``x``). ``x`` broadcasts to the leads' shape; extra leading
        axes ask for several thresholds at once (shape ``x.shape[:-ndim] + leads' shape``)."""
        cal = self._ready()
        lt = check_lead_times(lead_times_s)
        flat = lt.reshape(-1)
        cal.check_leads(flat)
        xx = np.asarray(x, dtype=np.float64)
        shape = np.broadcast_shapes(xx.shape, lt.shape)  # extra leading axes: several x
        xx = np.broadcast_to(xx, shape).reshape(-1, flat.size)
        if np.any(np.isnan(xx)):
            raise ValueError("x must not be NaN")
        with np.errstate(invalid="ignore", over="ignore"):
            z = (xx - self._point(flat)[None, :]) / self._scales(flat)
        z = np.where(np.isinf(xx), xx, z)
        return cal.cdf(flat, z).reshape(shape)

    def predict_probability_outside(self, lead_times_s: Any, low: Any = None,
                                    high: Any = None) -> np.ndarray:
        """``P(y(L) < low or y(L) > high)`` at each lead (``None``: no limit on that side), from
        the signed residuals: ``cdf(low) + 1 - cdf(high)`` (the smoothed CDF is continuous
        between the smallest and the largest residual, so a tie at a limit carries no mass)."""
        lt = check_lead_times(lead_times_s)
        lo = np.broadcast_to(np.asarray(-np.inf if low is None else low, dtype=np.float64),
                             lt.shape).reshape(-1)
        hi = np.broadcast_to(np.asarray(np.inf if high is None else high, dtype=np.float64),
                             lt.shape).reshape(-1)
        if np.any(lo > hi):
            raise ValueError("low must not exceed high")
        both = self.predict_cdf(lt.reshape(-1), np.stack([lo, hi]))
        return np.clip(both[0] + 1.0 - both[1], 0.0, 1.0).reshape(lt.shape)
