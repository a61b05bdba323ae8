"""Autoregressive predictor with a long memory: least squares on a decimated history.

Why these choices:

* Memory in seconds (``memory_s``, default 60 s; order = memory x decimated rate, 150 at 2.5 Hz).
  Issue 10 (measured on ship-motion and wave-elevation records that no one on this project
  wrote): an AR with about 60 s of memory fitted on a 600-1000 s history about doubles the 10 s
  skill on ship motion and turns negative skill positive on wave elevation, against the earlier
  rule (one dominant period of a 50 s window, 8-14 s of memory); memory beyond about 60 s gains
  nothing on real seas (it only exploits the line spectra of simulations). The seed result
  (``../shared/reference/ship-and-approach-facts.md``, "The seed paper": a least-squares AR(20)
  at 2.5 Hz beat every sine-summation variant at 5-20 s) fixes the method and the rate.
* History (``history_s``, default 600 s): the window length this predictor asks for. It is only a
  request: the environment reads ``getattr(predictor, "history_s", None)`` and hands over that
  many seconds (predictors without the attribute get its 50 s window). Whatever window ``fit`` is
  given is used whole; a short window caps the order at ``n_d // 8`` (``ORDER_CAP_DIVISOR``,
  ``n_d`` decimated samples; issue 24: the earlier cap ``(n_d - 1) // 3``, 41 on a 50 s window,
  over-fitted, measured below) and still forecasts, it never raises for that. 600 s gives 187,
  so the default window keeps the memory's 150. A fixed ``order`` needs ``3 order + 1``.
* Decimation: block means of ``D = round(fs / fit_rate_hz)`` samples (a simple anti-alias filter),
  aligned so that the last block ends at the window's last sample. Ship motion has periods of
  3-20 s, far above the 0.8 s Nyquist period at 2.5 Hz.
* Fit: least squares on the de-meaned decimated window (the covariance method) with a small
  relative ridge. Stabilisation (``stabilize``, ``stable_radius``): ``"outside"`` moves only the
  characteristic roots at ``|z| >= 1`` radially to ``stable_radius`` and leaves the others as
  fitted; ``"scale"`` pulls all roots in by one factor (``a_k -> a_k rho^k``) when the largest
  reaches ``stable_radius``. Long-order fits on line-like spectra put their largest root within
  1e-4 of the unit circle in almost every window, so ``"scale"`` fires on nearly every fit and
  damps every component; the measurements behind the defaults are in the comment below the
  module constants.
* Real-time mode: ``update`` keeps the coefficients and the mean and only moves the state (the
  last ``max(order, HISTORY_NODES)`` end-aligned block means) until ``refit_every_s`` seconds of
  new data have arrived, then refits on the whole current window. A state update costs
  O(new samples + order x D): when the update is a multiple of ``D`` the block means shift and
  only the new ones are computed, otherwise the block grid moves with the window's end and the
  tail's block means are recomputed from the raw samples. Either way the state equals the
  end-aligned decimation of the current window bit for bit, so the forecasts are exactly those
  of the last refit's coefficients applied to a from-scratch decimation, and a refit equals a
  fresh ``fit`` on the same window. Everything is deterministic given the same calls. Block
  means and the step test's one-step residuals computed at an earlier update on the same block
  grid (the window's end the same modulo ``D``) are reused, only the newer ones computed: the
  same numbers row by row, so the same bits (tested against from-scratch computation).
* Forecast and derivatives: the AR recursion (``scipy.signal.lfilter`` with its initial state
  set from the last ``order`` values) gives the decimated forecast; a natural cubic spline
  through the last ``HISTORY_NODES`` decimated values and the forecast nodes gives values and
  analytic first and second derivatives at any lead. The forecast nodes are computed in chunks of
  ``HORIZON_CHUNK`` with ``TAIL_NODES`` beyond the last lead asked for, and cached until the
  next state change, so a value call and a derivative call at the same leads share one curve.
  Leads must lie in ``[0, MAX_LEAD_S]`` (every predictor's rule,
  :func:`predictor.base.check_lead_times`); the cost is bounded by that horizon.
* Bad data: a window whose magnitude exceeds ``HUGE_DATA`` (its squares would overflow the normal
  equations), or a fit that fails or gives non-finite coefficients, falls back to the window mean
  and records why in ``fallback_`` (as the sine summation does). Forecasts are always finite.
* ``fit_rmse_``: RMS one-step-ahead residual on the decimated window at the last refit (units of
  the data).

Guards against running away (issue 24; the helpers are in the private ``predictor._ar_guard``):

* Bounded forecast (``bound_factor``, 1.5): the forecast nodes' deviation from the level may not
  exceed ``bound_ = bound_factor x`` the window's largest deviation from its level (at the last
  refit). From the first node beyond it every node is scaled by ``(bound_ / running max)^2``:
  a forecast that strays a little is pulled back inside, one that diverges falls back toward
  the level. Whole nodes are scaled before the spline is laid through them, so values and
  analytic derivatives stay one smooth curve, and the rule is causal (a longer forecast leaves
  earlier leads alone). It never fired on 600 s windows of the train records (measured below).
* Level shifts (``shift_threshold``, 1.0, in window standard deviations; ``shift_window_s``,
  20 s), in ``update`` only: a long-memory AR fitted before a step sees the step in its state
  and forecasts nonsense for a minute (issue 24: 258 std within 5 s). At every update the step
  test asks the model (the generalised likelihood ratio of an additive step over the last
  ``shift_window_s`` seconds of the one-step residuals; the recent mean against the level when
  there is no model) where a step began and how big it is; a step beyond ``shift_threshold``
  window stds is a shift, recorded in ``level_shifts_``. The test is skipped when
  Cauchy-Schwarz proves no step it could find exceeds the threshold (``|h| <= |r| / sqrt(den)``,
  :func:`predictor._ar_guard.no_step_beyond`; on the train records the bound is about 1 % of
  the threshold), which leaves every decision and number unchanged. Until the part of the
  window after it is ``SHIFT_REFIT_MIN_S`` (50 s) long the old coefficients forecast around
  the new level, the samples before the shift raised by its size in the state (the step taken
  out), and the size is re-estimated at every update; from then on each refit uses only the
  part after the shift (the short-window order rule), until the shift leaves the window. A
  refit on that part equals a fresh ``fit`` on it. Meanwhile (``shift_settle_s``, 50 s) the
  forecast's deviation from the new level is damped by lead, ``exp(-L (1 - a / T) /
  SHIFT_DAMP_S)`` (``SHIFT_DAMP_S`` = 1 s, ``a`` the shift's age, ``T`` = ``shift_settle_s``):
  the estimated step in the state is off by the error of its size, which the old coefficients
  turn into an oscillation of several stds at 2-5 s leads; the damping fades out as the shift
  ages. Nothing changes while no shift is detected.
* Detrending (``detrend``, off): a straight line fitted to the block means is the level (``mean_``
  its value at the last refit's cutoff, ``slope_`` its slope); the AR forecasts the rest and
  the line's extrapolation is added back (its slope to the first derivative). Off by default:
  it cost skill on the stationary train records (measured below).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.linalg import solve_banded
from scipy.signal import deconvolve, lfilter

from predictor._ar_guard import (
    bound_deviation,
    no_step_beyond,
    one_step_residuals,
    shift_start,
    shift_start_residuals,
    step_responses,
    step_size_ar,
)
from predictor.base import MAX_LEAD_S as MAX_LEAD_S  # the one lead rule (re-exported)
from predictor.base import (
    BasePredictor,
    NotFittedError,
    check_derivatives,
    check_lead_times,
)

#: Windows whose largest absolute value exceeds this fall back to the window mean: squares of
#: 1e155 overflow float64, and the normal equations sum squares.
HUGE_DATA = 1e150
#: Decimated history values the forecast spline runs through before the cutoff (the natural end
#: condition's influence decays by 0.268 per node: 0.268**16 < 1e-9 at the cutoff).
HISTORY_NODES = 16
#: Spline nodes computed beyond the largest lead asked for (end effect below 1e-5 there).
TAIL_NODES = 10
#: Time constant [s] of the damping toward the level, by lead, of a forecast made just after a
#: level shift (``shift_settle_s``): the state holds an estimated step whose error the model
#: would turn into an oscillation (measured below).
SHIFT_DAMP_S = 1.0
#: Forecast nodes are computed in multiples of this many decimated steps.
HORIZON_CHUNK = 32
STABILIZE_MODES = ("outside", "scale")
#: The order rule's cap: at most one coefficient per this many decimated samples (``n_d // 8``;
#: 600 s at 2.5 Hz gives 187, so the 60 s memory's 150 still holds there). Measured below.
ORDER_CAP_DIVISOR = 8
#: After a level shift the coefficients are refitted on the part of the window after it once
#: that part is this long [s] (the paper's short window, where the cap above was measured);
#: before, the old coefficients forecast around the new level.
SHIFT_REFIT_MIN_S = 50.0

# The defaults' measurements (TRAIN split only: SCONE-like records of deck_env.motion, conditions
# low/moderate/high, realizations 0-2, channels heave/roll/pitch/deck_z at 20 Hz; the test
# realizations 3-4 were not looked at). Skill = 1 - RMSE / RMSE(mean of the 50 s window) at the
# same origins. Made with predictor.benchmark.tuning (variant_sweep, refit_sweep).
#
# Stabilisation and memory: fresh fits on 600 s windows, 12 per record (108 per channel); skill
# at 5 / 10 / 20 s and the mean over 1-20 s; median fit time. How often it fires, on 180 raw
# least-squares fits of 600 s windows of those records: largest root >= 0.995 in 179, >= 0.999 in
# 170, >= 1 in 7 (the Schur-Cohn test agreed with np.roots on all 540 checks).
#
#   skill at 5 / 10 / 20 s | mean 1-20 s
#   variant            heave                roll                 pitch
#   scale R=0.995   .908 .699 .105|.638  .886 .666 .376|.662  .887 .537 .160|.540
#   scale R=0.999   .914 .725 .064|.655  .904 .693 .351|.704  .899 .632 .183|.585
#   outside R=0.999 .913 .724 .044|.648  .906 .693 .333|.706  .899 .647 .181|.591
#   variant            deck_z               median fit time
#   scale R=0.995   .879 .457 .052|.479  13.3 ms
#   scale R=0.999   .892 .525 .080|.516  12.9 ms
#   outside R=0.999 .895 .537 .082|.520   2.4 ms
#   outside, R = 0.9999  same to +-0.002 (R only matters in the 7 of 180 fits with a root outside)
#   memory 30 s (outside, 0.999): mean 1-20 s  .558 / .624 / .536 / .469
#   memory 60 s                                .648 / .706 / .591 / .520
#   memory 90 s                                .634 / .702 / .568 / .491
#   memory 120 s                               .631 / .673 / .552 / .472
#
# So: R = 0.995 costs 0.04-0.05 of mean skill on every channel (issue 10 saw the same at sea);
# "scale" and "outside" at 0.999 tie (mean over the four channels .6147 vs .6160) and "outside"
# fits 5x faster (it needs the roots only when the O(p^2) test finds one outside): the default is
# "outside", R = 0.999. 60 s of memory is the best of 30-120 s here as in issue 10.
#
# Refit interval, real-time mode: fitted on the first 600 s of each of the 36 train series, then
# updated every 0.5 s for 600 s (1200 updates each); mean skill over 1-20 s per channel and CPU
# time per update (mean / median):
#
#   refit_every_s   heave  roll   pitch  deck_z   update ms (mean / median)
#   0 (each step)   .6089  .7358  .5567  .5364    2.803 / 2.291
#   2               .6074  .7350  .5555  .5349    0.727 / 0.030
#   5               .6069  .7338  .5544  .5332    0.308 / 0.023
#   10              .6046  .7327  .5531  .5325    0.167 / 0.022
#   30              .6040  .7326  .5522  .5309    0.073 / 0.021
#   60              .6036  .7320  .5504  .5296    0.046 / 0.020
#   120             .6067  .7331  .5542  .5334    0.034 / 0.019
#   None (never)    .6292  .7464  .5781  .5568    0.020 / 0.019
#
# Any refit schedule is within 0.006 of refitting at every step; 10 s costs 6 % of that. Never
# refitting scored higher on these records, which are stationary by construction (one spectrum
# per record); it cannot follow a sea that changes, so it is not the default (an assumption:
# measured data long enough to show drift were not available). Default: 10 s.
#
# Issue 24 (the guards; the TRAIN series regenerated today: 9 records x heave/roll/pitch/deck_z,
# 20 Hz, 1800 s). The absolute skills are lower than in the tables above (made earlier; the
# records or the code changed since, not investigated here), so every comparison below is made
# in one run on the same series and origins.
#
# Short-window order cap, fresh fits, 12 windows per series; mean skill 1-20 s:
#
#   window  cap        heave  roll   pitch  deck_z  (AICc/BIC: the review's 5-20, lost .1-.3)
#   50 s    n_d/3      .069   .215   .093   .037    (order 41; 10 s skill -.135/.067/-.063/-.120)
#           n_d/4      .118   .262   .144   .133
#           n_d/6      .171   .256   .167   .177
#           n_d/8      .171   .283   .189   .221    (order 15; 10 s skill -.050/.112/.053/.043)
#           n_d/10     .147   .294   .217   .232
#   100 s   n_d/3      .079   .266   .148   .113
#           n_d/6      .227   .311   .248   .231
#           n_d/8      .241   .328   .275   .232
#           n_d/10     .241   .353   .282   .255
#   200 s   n_d/3      .279   .361   .262   .176
#           n_d/6      .342   .372   .321   .270
#           n_d/8      .350   .387   .317   .310
#           n_d/10     .344   .397   .329   .288
#   400 s   n_d/3      .408   .408   .377   .367    (n_d/3 and n_d/6: the memory's 150)
#           n_d/8      .382   .439   .391   .376
#           n_d/10     .373   .453   .390   .371
#
# n_d/8 and n_d/10 tie (means over the four windows and channels .306 / .311); n_d/8 is the cap:
# it leaves 600 s at the memory's 150 with a margin (187; n_d/10 gives exactly 150 there and
# 149 one sample shorter), and 400 s windows lose on heave (.408 -> .382) but gain elsewhere.
#
# Default 600 s window, fresh fits (bound 1.5 against no bound, i.e. today's code, 12 windows
# per series): mean skill 1-20 s .3860 / .4635 / .4005 / .3897 both (difference 0 on every
# channel); detrend .3792 / .4570 / .4014 / .3918 (-.007 / -.007 / +.001 / +.002). On 50 s
# windows detrend loses .067 / .029 / .023 / .047 and on 200 s .041 / .018 / .020 / .033: off.
#
# How often the bound fires (forecasts 0-20 s deviating from the mean beyond the factor x the
# window's largest deviation, fresh fits, 432 windows): 600 s: factor 1.0 8, 1.25 0, 1.5 0, 2.0 0;
# 50 s: 61, 15, 3, 1. Default 1.5: never on 600 s windows, 0.7 % of 50 s windows (where it
# moves the mean 1-20 s skill by -.0001 / 0 / -.002 / 0).
#
# Real time (600 s fit, updates every 0.5 s for 600 s, 36 series, refit every 10 s): the step test
# found no shift in the 43,200 updates (nor on 50 s windows: 0 in 43,200, skill unchanged);
# skill equal to the unguarded predictor's to 4 decimals (.4083 / .5012 / .3680 / .3513); CPU
# per update, median 0.10 -> 0.31 ms (the step test; mean 0.55 -> 0.77 ms with the refits; the
# machine was shared; measured before the gate and the reused block means, which a later
# paired measurement on another series set put at a median 0.38 -> 0.21 ms with the same
# bits). After a 2-std level step at 620 s
# (the same series, origins 620-670 s): RMS error at 5 / 10 / 20 s in pre-step stds, median over
# the series, unguarded 10.4 / 14.9 / 6.2 (worst lead 29 std, every series above 3 std), guarded
# 2.0 / 1.7 / 1.4 (worst 3.5 std; 6 of 36 series above 3 std at their worst lead). The model's
# step test found one shift per series, placed within 0.1 s of the step (619.9-620.0 s), about
# 1.5 s after it; the recent-mean test alone (the fallback) needed about 10 s and placed it up to
# 4 s off (worst lead 5.2 std, 10 of 36 above 3 std).
# A trend of 1 std per 100 s (heave / roll / pitch, same real-time run): 10 s skill unguarded
# .340 / .482 / .339, default the same (the step test sees no step in a ramp: no shift found),
# detrend .408 / .512 / .385 (mean 1-20 s +.032 / +.015 / +.038). Detrend helps under a steep
# trend and costs skill on stationary motion (above), so it stays an option.
#
# Damping after a shift (shift_settle_s, SHIFT_DAMP_S), chosen on VALIDATION realizations 5-6
# (low and moderate; heave, roll, pitch, deck_z; a +-2 std step 20 s after a 600 s fit, RMS error
# over the 50 s of origins from the step on, in pre-step stds, the worst lead, worst over the 32
# runs): no damping 3.22 (heave); settle 5 / 10 / 20 / 30 / 40 / 60 s at 2 s: 3.19 / 3.15 / 2.93 /
# 2.66 / 2.34 / 2.05; settle 50 s at 4 / 2 / 1 s: 2.59 / 2.15 / 1.78 (chosen: 50 s, the refit's
# SHIFT_REFIT_MIN_S, and 1 s). Left alone by the damping: the errors of the first 1-1.5 s of
# origins, before the test can see the step.


class ARPredictor(BasePredictor):
    """AR(p) forecaster with ``memory_s`` seconds of memory on a block-mean decimated window.

    Parameters
    ----------
    order : fixed AR order, or ``None`` for ``round(memory_s x decimated rate)`` (capped by the
        window). A fixed order the window cannot support raises ``ValueError``.
    memory_s : memory of the order rule [s] (60 s; issue 10's measurement, module docstring).
    history_s : preferred window length [s] the caller should give ``fit`` (600 s), or ``None``.
    fit_rate_hz : target rate of the decimation (2.5 Hz as in the facts file's AR(20) result).
    stable_radius : radius roots are moved to (``"outside"``) or pulled inside (``"scale"``).
    stabilize : ``"outside"`` or ``"scale"`` (module docstring).
    refit_every_s : during ``update``, refit the coefficients once this many seconds of new data
        have arrived (0 = at every update, ``None`` = never; the state always follows the data).
    ridge : relative ridge on the least-squares normal equations.
    bound_factor : the forecast's deviation from the level is bounded by this multiple of the
        window's largest deviation from its level (at the last refit); a forecast beyond it
        falls back toward the level (module docstring). ``None``: no bound. Default 1.5.
    shift_threshold : during ``update``, a level shift is detected when the step the model
        finds in the last ``shift_window_s`` seconds (or, without a model, their mean's offset
        from the level) exceeds this many window standard deviations (module docstring).
        ``None``: no detection. Default 1.0.
    shift_window_s : the recent stretch the shift test looks at [s] (20 s).
    shift_settle_s : for this long after a detected shift [s] (50 s, ``SHIFT_REFIT_MIN_S``: until
        the coefficients can be refitted on the part after it) the forecast's deviation from
        the new level is damped by lead, ``exp(-L (1 - a / shift_settle_s) / SHIFT_DAMP_S)``
        at lead ``L`` and shift age ``a`` (module docstring). ``None``: no damping.
    detrend : remove a straight line fitted to the window, forecast the rest with the AR and
        add the line's extrapolation back (default ``False``: measured, module comment).

    Fitted attributes: ``coef_`` (``a_1..a_p`` of ``x_t = sum a_k x_{t-k} + e_t`` on the de-meaned
    decimated series), ``order_``, ``mean_``, ``decimation_``, ``stabilized_`` (True if roots were
    moved), ``max_root_`` (largest root modulus before stabilisation; NaN when the cheap stability
    test made computing the roots unnecessary), ``fallback_`` (``None`` or why the window mean is
    forecast), ``n_refits_``, ``fit_rmse_``, ``cutoff_``; ``mean_`` is the level: the window's
    mean, or with ``detrend`` the line's value at the last refit's cutoff, ``slope_`` the line's
    slope [units/s] (0 without ``detrend``); ``bound_`` the bound on the forecast's deviation
    from the level (data units; ``inf`` without one); ``level_shifts_``, the shifts detected
    since ``fit``: ``(time_s, size)`` pairs, the time of the first sample after the shift (the
    ``cutoff_`` time base) and the step in data units.
    """

    def __init__(
        self,
        order: int | None = None,
        memory_s: float = 60.0,
        history_s: float | None = 600.0,
        fit_rate_hz: float = 2.5,
        stable_radius: float = 0.999,
        stabilize: str = "outside",
        refit_every_s: float | None = 10.0,
        ridge: float = 1e-6,
        bound_factor: float | None = 1.5,
        shift_threshold: float | None = 1.0,
        shift_window_s: float = 20.0,
        shift_settle_s: float | None = 50.0,
        detrend: bool = False,
    ) -> None:
        self.order = order
        self.memory_s = memory_s
        self.history_s = history_s
        self.fit_rate_hz = fit_rate_hz
        self.stable_radius = stable_radius
        self.stabilize = stabilize
        self.refit_every_s = refit_every_s
        self.ridge = ridge
        self.bound_factor = bound_factor
        self.shift_threshold = shift_threshold
        self.shift_window_s = shift_window_s
        self.shift_settle_s = shift_settle_s
        self.detrend = detrend

    def _validate_params(self) -> None:
        if self.order is not None and (isinstance(self.order, bool) or int(self.order) < 1):
            raise ValueError(f"order must be None or an integer >= 1, got {self.order!r}")
        for name in ("fit_rate_hz", "memory_s"):
            _positive(name, getattr(self, name))
        if self.history_s is not None:
            _positive("history_s", self.history_s)
        r = _number("stable_radius", self.stable_radius)
        if not 0.0 < r <= 1.0:
            raise ValueError(f"stable_radius must be in (0, 1], got {self.stable_radius!r}")
        if self.stabilize not in STABILIZE_MODES:
            raise ValueError(f"stabilize must be one of {STABILIZE_MODES}, got "
                             f"{self.stabilize!r}")
        if self.refit_every_s is not None and _number("refit_every_s", self.refit_every_s) < 0:
            raise ValueError(f"refit_every_s must be None or >= 0, got {self.refit_every_s!r}")
        if _number("ridge", self.ridge) < 0:
            raise ValueError(f"ridge must be >= 0, got {self.ridge!r}")
        for name in ("bound_factor", "shift_threshold"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name))
        _positive("shift_window_s", self.shift_window_s)
        if self.shift_settle_s is not None:
            _positive("shift_settle_s", self.shift_settle_s)
        if not isinstance(self.detrend, (bool, np.bool_)):
            raise ValueError(f"detrend must be True or False, got {self.detrend!r}")

    # ----------------------------------------------------------------------------- fitting
    def _choose_order(self, n_d: int, fd: float) -> int:
        cap = (n_d - 1) // 3
        if self.order is not None:
            if int(self.order) > cap:
                raise ValueError(
                    f"order={self.order} needs at least {3 * int(self.order) + 1} decimated "
                    f"samples, the window gives {n_d} at {fd:g} Hz"
                )
            return int(self.order)
        if cap < 1:
            raise ValueError(
                f"the window gives only {n_d} samples at {fd:g} Hz; the AR fit needs at least 4"
            )
        return max(1, min(int(round(float(self.memory_s) * fd)), cap, n_d // ORDER_CAP_DIVISOR))

    def _can_hold(self, n: int) -> bool:
        """Whether ``n`` samples are long enough for a refit after a level shift."""
        n_d = n // self.decimation_
        if n < SHIFT_REFIT_MIN_S * self.fs_ or n_d < 4:
            return False
        return self.order is None or int(self.order) <= (n_d - 1) // 3

    def _refit(self, y: np.ndarray) -> None:
        """Order, coefficients, level and state from ``y``: the whole window (also a fresh
        ``fit``), or the part of it after a level shift."""
        d = self.decimation_
        self.n_refits_ = getattr(self, "n_refits_", 0) + 1
        self._since_refit = 0
        self._curve = None
        self._corrections: list[list[float]] = []
        self._responses: tuple[np.ndarray, np.ndarray] | None = None  # of the step test
        nb = y.size // d
        self.order_ = self._choose_order(nb, self.fs_ / d)
        self._n_state = min(max(self.order_, HISTORY_NODES), nb)
        big = float(np.max(np.abs(y)))
        if not big <= HUGE_DATA:
            self._set_flat(y, f"window magnitude {big:.3g} exceeds HUGE_DATA={HUGE_DATA:g} "
                           "(its squares overflow the normal equations)")
            return
        x_raw = y[y.size - nb * d :].reshape(nb, d).mean(axis=1)
        mean, slope = float(np.mean(x_raw)), 0.0
        if self.detrend and nb >= 2:
            age = np.arange(nb - 1, -1, -1) * d + (d - 1) / 2.0  # block centres, samples
            t = -age / self.fs_
            tc = t - np.mean(t)
            slope = float(np.dot(tc, x_raw - mean) / np.dot(tc, tc))
            mean = mean - slope * float(np.mean(t))  # the line's value at the cutoff
        self.mean_, self.slope_ = mean, slope
        level = self._level(np.arange(nb - 1, -1, -1) * d + (d - 1) / 2.0)
        try:
            coef, rmse, moved, max_root = self._solve(x_raw - level)
        except (np.linalg.LinAlgError, ValueError, FloatingPointError, ArithmeticError) as exc:
            self._set_flat(y, f"fit failed ({type(exc).__name__}: {exc})")
            return
        if not (np.all(np.isfinite(coef)) and math.isfinite(rmse)):
            self._set_flat(y, "fit produced non-finite coefficients")
            return
        self.coef_, self.fit_rmse_ = coef, rmse
        self.stabilized_, self.max_root_ = moved, max_root
        self.fallback_ = None
        self._den = np.concatenate([[1.0], -coef])
        self._state = (x_raw - level)[-self._n_state :]
        dev = y - self._level(np.arange(y.size - 1, -1, -1, dtype=np.float64))
        self._scale = float(np.sqrt(np.mean(dev * dev)))
        self.bound_ = (math.inf if self.bound_factor is None
                       else float(self.bound_factor) * float(np.max(np.abs(dev))))

    def _level(self, age: np.ndarray | float) -> np.ndarray | float:
        """The level of the samples ``age`` samples before the window's end: the mean, or with
        ``detrend`` the line through the last refit's window."""
        if not self.slope_:
            return self.mean_
        return self.mean_ + self.slope_ * ((self._since_refit - age) / self.fs_)

    def _solve(self, x: np.ndarray) -> tuple[np.ndarray, float, bool, float]:
        p = self.order_
        lagged = sliding_window_view(x[:-1], p)[:, ::-1]  # rows [x_{t-1}, ..., x_{t-p}]
        target = x[p:]
        gram = lagged.T @ lagged
        scale = float(np.trace(gram)) / p
        gram.flat[:: p + 1] += float(self.ridge) * scale + 1e-300
        coef = np.linalg.solve(gram, lagged.T @ target)
        coef, moved, max_root = stabilize(coef, float(self.stable_radius), self.stabilize)
        resid = target - lagged @ coef
        return coef, float(np.sqrt(np.mean(resid**2))), moved, max_root

    def _set_flat(self, y: np.ndarray, reason: str) -> None:
        p = self.order_
        self.mean_, self.slope_ = _safe_mean(y), 0.0
        self.coef_ = np.zeros(p)
        self._den = np.concatenate([[1.0], self.coef_])
        self.fit_rmse_ = _safe_std(y, self.mean_)
        self.stabilized_, self.max_root_ = False, float("nan")
        self.fallback_ = reason
        self._state = np.zeros(self._n_state)
        self._scale, self.bound_ = self.fit_rmse_, math.inf

    # ----------------------------------------------------------------------------- protocol
    def _fit(self, y: np.ndarray, fs: float) -> None:
        self.decimation_ = max(1, int(round(fs / float(self.fit_rate_hz))))
        self.n_refits_ = 0
        self.level_shifts_: list[tuple[float, float]] = []
        self._shift_age: int | None = None  # age of the first sample after the last shift
        # reuse between updates (_raw_blocks, _step_residuals): the samples seen since fit,
        # and per phase of the block grid (end mod D) the last block means and residuals
        self._end = y.size
        self._block_memo: dict[int, tuple[int, np.ndarray]] = {}
        self._resid_memo: dict[int, tuple[int, np.ndarray, np.ndarray, float, float]] = {}
        self._refit(y)

    def _refit_due(self, n_new: int, n: int) -> bool:
        if self.fallback_ is not None or n_new >= n:
            return True
        every = self.refit_every_s
        return every is not None and self._since_refit >= float(every) * self.fs_

    def _update(self, y: np.ndarray, n_new: int) -> None:
        self._since_refit += n_new
        self._end += n_new
        for c in self._corrections:
            c[0] += n_new
        if self._shift_age is not None:
            self._shift_age += n_new
            if self._shift_age >= y.size - 1 or n_new >= y.size:  # the shift left the window
                self._shift_age, self._corrections = None, []
        shifted = self._detect_shift(y, n_new)
        due = self._refit_due(n_new, y.size)
        if self._shift_age is not None and (due or shifted or self._corrections):
            if due and self._can_hold(self._shift_age + 1):  # refit on the part after it
                self._refit(y[y.size - self._shift_age - 1 :])
                return
            if self._corrections:  # too short yet: the old coefficients, the new level
                self._centre(y)
                return
        if due:
            self._refit(y)
            return
        d, s = self.decimation_, self._n_state
        self._curve = None
        if n_new % d == 0 and n_new // d < s and not self._corrections:
            k = n_new // d
            new = y[y.size - k * d :].reshape(k, d).mean(axis=1)
            self._state = np.concatenate([self._state[k:], new - self._block_level(k)])
        else:  # the block grid moved with the window's end: recompute the tail's block means
            self._state = self._tail_state(y)

    def _block_level(self, k: int) -> np.ndarray | float:
        """The level of the last ``k`` end-aligned blocks."""
        if not self.slope_:
            return self.mean_
        d = self.decimation_
        return self._level(np.arange(k - 1, -1, -1) * d + (d - 1) / 2.0)

    def _tail_state(self, y: np.ndarray) -> np.ndarray:
        """The state from scratch (the last ``_n_state`` blocks, :meth:`_blocks`)."""
        return self._blocks(y, self._n_state)

    def _blocks(self, y: np.ndarray, nb: int) -> np.ndarray:
        """The last ``nb`` end-aligned block means of ``y`` minus their level, the samples
        before a shift the old coefficients still see raised by its size."""
        if not self._corrections:
            return self._raw_blocks(y, nb) - self._block_level(nb)
        d = self.decimation_
        tail = y[y.size - nb * d :]
        age = np.arange(tail.size - 1, -1, -1)
        tail = tail + sum(h * (age > a) for a, h in self._corrections)
        return tail.reshape(nb, d).mean(axis=1) - self._block_level(nb)

    def _raw_blocks(self, y: np.ndarray, nb: int) -> np.ndarray:
        """The last ``nb`` end-aligned block means of ``y`` (no level subtracted; read only).

        The blocks of an earlier call on the same block grid (the window's end the same modulo
        ``D``) are reused and only the newer ones computed: a block's mean is the same number
        whichever call computes it (row by row one reduction; measured for every block count up
        to 260), so this equals the from-scratch decimation bit for bit."""
        d, end = self.decimation_, self._end
        memo = self._block_memo.get(end % d)
        q = nb if memo is None else (end - memo[0]) // d  # blocks newer than the memo's
        if q == 0 and memo[1].size >= nb:
            return memo[1][memo[1].size - nb :]
        if q >= nb or memo[1].size < nb - q:
            raw = y[y.size - nb * d :].reshape(nb, d).mean(axis=1)
        else:
            old = memo[1]
            # the mean's own arithmetic (numpy's mean is this sum, then this division)
            new = np.add.reduce(y[y.size - q * d :].reshape(q, d), axis=1) / d
            raw = np.concatenate([old[old.size - (nb - q) :], new])
        self._block_memo[end % d] = (end, raw)
        return raw

    def _step_residuals(self, x: np.ndarray, k: int) -> np.ndarray:
        """The one-step residuals of the last ``k`` values of ``x`` (:meth:`_blocks` of the
        current window), those of an earlier update on the same block grid reused while the
        model and level are the same and no shift is corrected (row by row the same numbers,
        :func:`predictor._ar_guard.one_step_residuals`)."""
        if self._corrections:
            return one_step_residuals(x, self.coef_, k)
        d, end = self.decimation_, self._end
        memo = self._resid_memo.get(end % d)
        q = k
        if (memo is not None and memo[2] is self.coef_ and memo[3] == self.mean_
                and memo[4] == self.slope_ and memo[1].size == k):
            q = min(k, (end - memo[0]) // d)  # residuals newer than the memo's
        if q == 0:
            return memo[1]
        new = one_step_residuals(x[x.size - self.order_ - q :], self.coef_, q)
        r = new if q == k else np.concatenate([memo[1][q:], new])
        self._resid_memo[end % d] = (end, r, self.coef_, self.mean_, self.slope_)
        return r

    def _ar_blocks(self, y: np.ndarray, k: int) -> bool:
        """Whether the AR model can judge a step over the last ``k`` blocks of ``y``."""
        return bool(self.coef_.any()) and k >= 1 and (self.order_ + k) * self.decimation_ \
            <= y.size

    # ----------------------------------------------------------------------------- level shifts
    def _detect_shift(self, y: np.ndarray, n_new: int) -> bool:
        """Test the last ``shift_window_s`` seconds (after the last shift) for a step from the
        level; on a shift, record it, raise the level and mark the samples before it (True)."""
        m = int(round(float(self.shift_window_s) * self.fs_))
        if (self.shift_threshold is None or self.fallback_ is not None or n_new >= y.size
                or m > y.size or not 0.0 < self._scale < math.inf
                or (self._shift_age is not None and self._shift_age + 1 < m)):
            return False
        limit = float(self.shift_threshold) * self._scale
        d, k = self.decimation_, m // self.decimation_
        if k >= 2 and self._ar_blocks(y, k):  # the model's step test (module docstring)
            if self._responses is None or self._responses[1].size != k:
                self._responses = step_responses(self.coef_, k)
            r = self._step_residuals(self._blocks(y, self.order_ + k), k)
            min_len = max(1, int(round(self.fs_ / d)))
            if no_step_beyond(r, self._responses[1], min_len, limit):
                return False  # no step the test can find exceeds the limit
            j, h = shift_start_residuals(r, self._responses, min_len)
            j *= d
        else:  # no model to judge by: the recent mean against the level
            age = np.arange(m - 1, -1, -1, dtype=np.float64)
            if not abs(float(np.mean(y[y.size - m :] - self._level(age)))) > limit:
                return False
            span = min(2 * m, y.size if self._shift_age is None else self._shift_age + 1)
            age = np.arange(span - 1, -1, -1, dtype=np.float64)
            j, h = shift_start(y[y.size - span :] - self._level(age), int(round(self.fs_)))
        if not abs(h) > limit:
            return False
        self.level_shifts_.append((self.cutoff_ + (n_new - j + 1) / self.fs_, h))
        self._shift_age = j - 1
        self.mean_ += h
        self._corrections.append([float(j - 1), h])
        return True

    def _centre(self, y: np.ndarray) -> None:
        """Keep the coefficients; re-estimate the size of the last shift from the samples
        after it (with the model while they are fewer than ``shift_window_s`` seconds, then
        their mean) and recompute the state around the new level."""
        n, d = self._shift_age + 1, self.decimation_
        k = -(-n // d)  # blocks holding samples after the shift
        delta = math.nan
        if n < float(self.shift_window_s) * self.fs_ and self._ar_blocks(y, k):
            nb = self.order_ + k
            step = (np.arange(nb * d - 1, -1, -1) < n).reshape(nb, d).mean(axis=1)
            delta = step_size_ar(self._blocks(y, nb), step, self.coef_, k)
        if not math.isfinite(delta):
            age = np.arange(n - 1, -1, -1, dtype=np.float64)
            delta = float(np.mean(y[y.size - n :] - self._level(age)))
        self.mean_ += delta
        last = self._corrections[-1]
        last[1] += delta
        self.level_shifts_[-1] = (self.level_shifts_[-1][0], last[1])  # the size, refined
        self._curve = None
        self._state = self._tail_state(y)
        span = self._n_state * d  # earlier shifts no state sample sees: dropped
        self._corrections = [c for c in self._corrections[:-1] if c[0] < span - 1] + [last]

    # ----------------------------------------------------------------------------- forecasting
    def _nodes(self, horizon_s: float) -> tuple[np.ndarray, float]:
        """The forecast curve through the last history nodes and the forecast nodes (de-meaned;
        per-interval cubic coefficients) and the time of node 0 relative to the cutoff."""
        d = self.decimation_
        dt = d / self.fs_
        lag = (d - 1) / (2.0 * self.fs_)  # the last block's centre is this far before the cutoff
        need = int(math.ceil((horizon_s + lag) / dt)) + TAIL_NODES
        n_fc = HORIZON_CHUNK * max(1, -(-need // HORIZON_CHUNK))
        c = self._curve
        if c is not None and c[2] >= n_fc:
            return c[0], c[1]
        p = self.order_
        past = self._state[::-1][:p]  # most recent first
        hist = self._state[-HISTORY_NODES:]
        if self.coef_.any():
            zi = np.correlate(self.coef_, past, "full")[p - 1 :]
            fc = lfilter([1.0], self._den, np.zeros(n_fc), zi=zi)[0]
            fc = bound_deviation(fc, self.bound_)[0]
            fc = self._settle(fc, dt, lag)
        else:
            fc = np.zeros(n_fc)
        nodes = np.concatenate([hist, fc])
        table = _spline_table(nodes, _natural_moments(nodes, dt), dt)
        t0 = -lag - (hist.size - 1) * dt
        self._curve = (table, t0, n_fc)
        return table, t0

    def _settle(self, fc: np.ndarray, dt: float, lag: float) -> np.ndarray:
        """``fc`` (the forecast nodes' deviations from the level, ``dt`` apart, the first at
        lead ``dt - lag``) damped toward the level while the last level shift is younger than
        ``shift_settle_s``: by ``exp(-L (1 - a / T) / SHIFT_DAMP_S)`` at lead ``L``, ``a`` the
        shift's age, ``T`` = ``shift_settle_s`` (the same array when no shift is that recent)."""
        if self._shift_age is None or self.shift_settle_s is None:
            return fc
        left = 1.0 - (self._shift_age + 1) / (float(self.shift_settle_s) * self.fs_)
        if left <= 0.0:
            return fc
        leads = np.maximum(np.arange(1, fc.size + 1) * dt - lag, 0.0)
        return fc * np.exp(-leads * (left / SHIFT_DAMP_S))

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        return self._predict_orders(lead_times_s, (derivative,))[0]

    def _predict_orders(self, lead_times_s: np.ndarray, orders: Sequence[int]) -> np.ndarray:
        """``(len(orders), leads)``: the forecast's ``orders``-th derivatives at the validated
        leads, from one look-up of the leads' spline intervals (each order's numbers are the
        ones a separate ``predict`` computes)."""
        out = np.empty((len(orders), lead_times_s.size))
        if lead_times_s.size == 0:
            return out
        if self.fallback_ is not None:
            for j, d in enumerate(orders):
                out[j] = self.mean_ if d == 0 else 0.0
            return out
        hi = float(lead_times_s.max())  # in [0, MAX_LEAD_S]: predictor.base.check_lead_times
        table, t0 = self._nodes(hi)
        dt = self.decimation_ / self.fs_
        coef, u = _spline_lookup(table, (lead_times_s - t0) / dt)
        for j, d in enumerate(orders):
            v = _spline_value(coef, u, dt, d)
            if d == 0:
                out[j] = v + (self._level(-lead_times_s * self.fs_) if self.slope_
                              else self.mean_)
            else:
                out[j] = v + self.slope_ if d == 1 else v
        return out

    @classmethod
    def predict_many(cls, predictors: Sequence[Any], lead_times_s: Any,
                     derivatives: Sequence[int] = (0,)) -> np.ndarray:
        """Forecasts of several predictors at the same leads, for several derivative orders:
        ``out[d, i]`` is ``predictors[i].predict(lead_times_s, derivatives[d])`` (bit for bit),
        shape ``(len(derivatives), len(predictors), *np.shape(lead_times_s))``.

        One lead check for all, one forecast curve and one look-up of the leads' spline
        intervals per AR predictor for every order (the environment asks for values and
        slopes at once); other predictors use their ``predict``.
        """
        preds = list(predictors)
        lt = check_lead_times(lead_times_s)
        ds = check_derivatives(derivatives)
        q = lt.reshape(-1)
        out = np.empty((len(ds), len(preds), q.size))
        for i, p in enumerate(preds):
            if isinstance(p, ARPredictor) and type(p)._predict is ARPredictor._predict:
                if not p.is_fitted:
                    raise NotFittedError(f"predictor {i} ({type(p).__name__}) is not fitted "
                                         "yet; call fit(y, fs) before predict_many()")
                out[:, i] = p._predict_orders(q, ds)
            else:
                for j, d in enumerate(ds):
                    out[j, i] = p.predict(q, d)
        return out.reshape((len(ds), len(preds), *lt.shape))


# --------------------------------------------------------------------------------- helpers
def _number(name: str, value: object) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _positive(name: str, value: object) -> float:
    v = _number(name, value)
    if v <= 0:
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return v


def _safe_mean(y: np.ndarray) -> float:
    """The mean, computed on a power-of-two rescaling when the plain sum would overflow."""
    with np.errstate(over="ignore", invalid="ignore"):
        m = float(np.mean(y))
    if math.isfinite(m):
        return m
    e = math.frexp(float(np.max(np.abs(y))))[1]
    return math.ldexp(float(np.mean(np.ldexp(y, -e))), e)


def _safe_std(y: np.ndarray, mean: float) -> float:
    e = math.frexp(float(np.max(np.abs(y))) or 1.0)[1]
    z = np.ldexp(y, -e) - math.ldexp(mean, -e)
    s = math.ldexp(float(np.sqrt(np.mean(z * z))), e)
    return s if math.isfinite(s) else float(np.finfo(np.float64).max)


def schur_stable(coef: np.ndarray, radius: float = 1.0) -> bool:
    """True if every root of ``z^p - a_1 z^(p-1) - ... - a_p`` has modulus < ``radius``.

    The Schur-Cohn (Levinson step-down) test, O(p^2): stable iff every reflection coefficient
    lies strictly inside (-1, 1). Used to skip the O(p^3) root computation for fits that need no
    stabilisation; a borderline case (a reflection coefficient within 1e-9 of +-1) is reported as
    not stable, so the caller computes the roots.
    """
    p = coef.size
    phi = -np.asarray(coef, dtype=np.float64) / radius ** np.arange(1, p + 1)
    for m in range(p, 0, -1):
        k = phi[m - 1]
        if not abs(k) < 1.0 - 1e-9:
            return False
        if m > 1:
            head = phi[: m - 1]
            phi = (head - k * head[::-1]) / (1.0 - k * k)
    return True


def stabilize(coef: np.ndarray, radius: float, mode: str) -> tuple[np.ndarray, bool, float]:
    """Stabilised AR coefficients, whether roots were moved, and the largest root modulus
    before (NaN when the Schur-Cohn test showed no root needs moving).

    ``mode="outside"``: roots with ``|z| >= 1`` are moved radially to ``radius`` (the polynomial
    is deflated by their factors in reversed form, the stable direction for the largest roots,
    and multiplied by the moved factors); the other roots are untouched. ``mode="scale"``: when
    the largest root reaches ``radius`` every root is scaled by ``radius / max|z|``.
    """
    coef = np.asarray(coef, dtype=np.float64)
    if coef.size == 0:
        return coef, False, float("nan")
    threshold = 1.0 if mode == "outside" else radius
    if schur_stable(coef, threshold):
        return coef, False, float("nan")
    roots = np.roots(np.concatenate([[1.0], -coef]))
    mags = np.abs(roots)
    max_root = float(np.max(mags))
    if mode == "scale":
        if max_root < radius:
            return coef, False, max_root
        rho = radius / max_root
        return coef * rho ** np.arange(1, coef.size + 1), True, max_root
    bad = mags >= 1.0
    if not np.any(bad):
        return coef, False, max_root
    poly = np.concatenate([[1.0], -coef])
    for z in roots[bad & (roots.imag >= 0)]:
        z_new = z * (radius / abs(z))
        if z.imag > 0:
            old = np.array([1.0, -2.0 * z.real, abs(z) ** 2])
            new = np.array([1.0, -2.0 * z_new.real, abs(z_new) ** 2])
        else:
            old = np.array([1.0, -z.real])
            new = np.array([1.0, -z_new.real])
        quot = deconvolve(poly[::-1], old[::-1])[0][::-1]  # deflate in reversed form
        poly = np.convolve(quot / quot[0], new)
    return -poly[1 : coef.size + 1].real, True, max_root


#: Node counts up to this solve the spline's tridiagonal system with a cached dense inverse.
_DENSE_MAX = 256
_INVERSES: dict[int, np.ndarray] = {}


def _natural_moments(y: np.ndarray, h: float) -> np.ndarray:
    """Second derivatives of the natural cubic spline through ``y`` on a grid of spacing ``h``."""
    n = y.size
    m = np.zeros(n)
    if n < 3:
        return m
    rhs = (6.0 / (h * h)) * (y[:-2] - 2.0 * y[1:-1] + y[2:])
    if n <= _DENSE_MAX:
        inv = _INVERSES.get(n)
        if inv is None:
            a = 4.0 * np.eye(n - 2) + np.eye(n - 2, k=1) + np.eye(n - 2, k=-1)
            inv = _INVERSES.setdefault(n, np.linalg.inv(a))
        m[1:-1] = inv @ rhs
        return m
    ab = np.empty((3, n - 2))
    ab[0], ab[1], ab[2] = 1.0, 4.0, 1.0
    m[1:-1] = solve_banded((1, 1), ab, rhs, overwrite_ab=True, overwrite_b=True,
                           check_finite=False)
    return m


def _spline_table(y: np.ndarray, m: np.ndarray, h: float) -> np.ndarray:
    """Per-interval cubic coefficients ``c0 + c1 u + c2 u^2 + c3 u^3`` (``u`` in [0, 1] across
    the interval) of the natural spline with nodes ``y`` and moments ``m``: row ``j`` holds
    ``c_j`` of every interval (shape ``(4, n - 1)``)."""
    k = h * h / 6.0
    y0, y1, m0, m1 = y[:-1], y[1:], m[:-1], m[1:]
    table = np.empty((4, y0.size))
    table[0], table[1] = y0, (y1 - y0) - k * (2.0 * m0 + m1)
    table[2], table[3] = 3.0 * k * m0, k * (m1 - m0)
    return table


def _spline_lookup(table: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cubic coefficients ``(4, points)`` of the intervals holding ``s`` (node units, node
    ``i`` at ``s = i``, ``s >= 0``; beyond the last node the last cubic is continued) and the
    position ``u`` in each."""
    i = np.minimum(s.astype(np.int64), table.shape[1] - 1)
    return table[:, i], s - i


def _spline_value(coef: np.ndarray, u: np.ndarray, h: float, derivative: int) -> np.ndarray:
    """The spline (or its time derivative) from :func:`_spline_lookup`'s coefficients."""
    c0, c1, c2, c3 = coef
    if derivative == 0:
        return ((c3 * u + c2) * u + c1) * u + c0
    if derivative == 1:
        return ((3.0 * c3 * u + 2.0 * c2) * u + c1) / h
    return (6.0 * c3 * u + 2.0 * c2) / (h * h)
