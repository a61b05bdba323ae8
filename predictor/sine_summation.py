"""Sine-summation deck-motion predictor (``../shared/reference/sine-summation-paper.md``, III).

A window is approximated by ``z + sum_j A_j sin(w_j t + phi_j)`` (eq. 13), built greedily one sine
per iteration from the FFT of the residual, and the summation is projected past the window's end
(Step V). Two engines share this model:

* ``mode="paper"``: the paper's start-up and real-time procedures literally (eq. 7-12, BFGS with a
  numerical gradient on a down-sampled window); see :mod:`predictor._paper_fit`. It is the
  reference for speed and accuracy.
* ``mode="fast"`` (default): the same greedy structure with corrected initial guesses, a
  parameterisation linear in the amplitudes, variable-projection Levenberg-Marquardt on the
  frequencies with an analytic Jacobian, and guards against the failure modes of greedy fits;
  see :mod:`predictor._fast_fit`.

Forecasts are never NaN and never explode: if a fit fails (an exception, non-finite parameters,
or a summation whose amplitudes exceed ``50 x`` the window's largest deviation from its mean) the
predictor falls back to the window mean and records why in ``fallback_``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from scipy.linalg import LinAlgError

from predictor._fast_fit import FastSettings, fast_realtime, fast_startup, is_constant
from predictor._paper_fit import DOWNSAMPLE_RULES, GUESS_RULES, paper_realtime, paper_startup
from predictor._sines import canonical, evaluate_many, evaluate_sines
from predictor.base import (
    BasePredictor,
    NotFittedError,
    check_derivatives,
    check_integer,
    check_lead_times,
    check_nonneg,
    check_positive,
)

MODES = ("fast", "paper")
#: Where the fast mode's real-time update starts its Levenberg-Marquardt iteration
#: (``warm_start``): the previous update's frequencies, or those of the last full fit.
WARM_STARTS = ("previous", "last_refit")

#: Most sines a fit may hold (``n_sines``): the paper uses up to 10-15 (Table I, Fig. 10, its
#: 15-sine timing); 100 is far past any deck-motion use (*assumed*) and bounds the fit's cost
#: (one greedy iteration and a least-squares basis column pair per sine).
MAX_SINES = 100
#: Largest FFT zero-padding factor (``zero_pad``): the padded spectrum only seeds the
#: Levenberg-Marquardt refinement of each frequency, and 4x already places a peak within a
#: quarter of a Rayleigh bin; 64x (*assumed*) pads a 600 s window at 20 Hz to 768 000 points
#: (6 MB), where ``zero_pad=10**7`` asked for terabytes.
MAX_ZERO_PAD = 64

#: The long-window configuration (``SineSummationPredictor(**LONG_WINDOW)``; the env's
#: ``"sine-long"``), issue 24 item 3. Chosen with
#: :func:`predictor.benchmark.tuning.realtime_sweep` on the VALIDATION realization 5 (low,
#: moderate and high; heave, roll, pitch, deck height; real-time updates every 0.5 s over 300 s
#: from the 300 s mark, the same origins for every row; skill against the 50 s window mean,
#: pooled over the 12 series). Mean skill at 5 / 10 s and mean over 1-10 s, in stages (each
#: "..." row changes one thing from the row above it; the stages' scripts call
#: :func:`predictor.benchmark.tuning.realtime_sweep`), median CPU per update (a loaded machine).
#: Rows marked (b) come from a stage scored from the 600 s mark (it held 600 s windows and the
#: AR); its 300 s, 20-sine baseline scored +.524 / -.236 / +.317 there:
#:
#: ============================================  ===========================  ==================
#: configuration                                 5 s / 10 s / 1-10 s          update ms (median)
#: ============================================  ===========================  ==================
#: default: 50 s, 10 sines, recency 20 s, chain  +.473 / -.430 / +.235         0.75
#: 300 s, 20 sines, from the last refit (5 s)    +.534 / -.257 / +.319         2.2
#: ... 100 s / 150 s window                      +.473 / +.496 at 5 s          1.9 / 2.2
#: ... 30 sines / 600 s, 30 sines (b)            +.565 / +.575 at 5 s          5.5 / 6.9
#: ... recency 40 / 80 s / uniform (b)           +.348 / +.192 / +.031 at 5 s
#: ... rmse_tol 1e-4 or 0 (b); zero_pad 8        no change (within .005)
#: ... recency 10 s                              +.579 / -.267 / +.352         2.8
#: ... recency 5 / 7.5 / 15 s                    +.504 / +.559 / +.581 at 5 s
#: ... recency 10 s, ridge 1e-6                  +.597 / -.190 / +.384         2.4
#: ... ridge 1e-5 / 1e-4 / 1e-3 / 1e-2            +.638 / +.648 / +.584 / +.464 at 5 s
#: ... ridge 1e-4 (10 s: +.077, 1-10 s: +.498)   +.648 / +.077 / +.498         3.4
#: ... the same on a 150 s window: CHOSEN        +.652 / +.068 / +.498         2.7
#: ... 150 s, 10 / 30 sines; ridge 3e-5 / 3e-4   +.524 / +.651; +.641 / +.627 at 5 s
#: ... 150 s, recency 15 s; refit every 10 s     +.646; +.643 at 5 s
#: ... 300 s, ridge 1e-4, the default chain      +.637 / +.052 / +.483         2.8
#: 50 s, 10 sines, recency 10 s, ridge 1e-4      +.534 / -.105 / +.378         1.2
#: ============================================  ===========================  ==================
#:
#: The levers are the recency weighting (a 10-15 s time constant: the forecast depends on the
#: last few periods, and a long window then only sharpens the frequencies: 150 s and 300 s tie)
#: and the ridge (1e-4 of the weights' sum: it damps the weak, poorly determined sines whose
#: projection goes wrong first); more sines, finer FFT padding and the stopping tolerance
#: barely move it. ``warm_start="last_refit"`` with a full fit every 5 s makes every forecast a
#: function of its window and the last refit's: the same forecasts under two OpenBLAS kernels
#: to 1e-7 of the range and the same decisions, where the default chain ends on other sine
#: sets (``tests/predictor/_lib/test_blas.py``, ``tests/deck_env/forecasts/test_sources.py``).
#: With the ridge this costs no skill (the chain: +.637 against +.648 at 300 s); without it the
#: chain is ahead (+.547 against +.524 at 300 s; at 50 s +.487 against +.384 in another stage
#: at the 50 s mark), which is why the paper-window default ``SineSummationPredictor()`` keeps
#: the chain. A 50 s window with the recency and ridge chosen here scores +.534 / -.105 (the
#: default +.473 / -.430): a candidate for the default, not switched here (every paper-window
#: measurement would move). Against the AR (+.794 / +.375 at 5 / 10 s in stage (b)):
#: ``docs/benchmarks/predictor.md`` (section 7) reports where and why the sum of sines falls
#: short.
LONG_WINDOW: Mapping[str, Any] = MappingProxyType({
    "history_s": 150.0, "n_sines": 20, "recency_s": 10.0, "ridge": 1e-4,
    "warm_start": "last_refit", "refit_interval_s": 5.0,
})

#: Default real-time iteration caps: BFGS iterations (paper; "drastically reduced" relative to the
#: start-up, Real-Time Implementation) and Levenberg-Marquardt iterations (fast).
DEFAULT_UPDATE_ITER = {"paper": 10, "fast": 1}
#: Default start-up cap of the fast mode's Levenberg-Marquardt iterations per greedy step.
DEFAULT_FAST_MAX_ITER = 1
#: A summation whose total amplitude exceeds this multiple of the window's largest deviation from
#: its mean is treated as a failed fit (its forecast could explode).
EXPLOSION_RATIO = 50.0


class SineSummationPredictor(BasePredictor):
    """Greedy sine-summation fit of a window, projected forward (the paper's method).

    Parameters
    ----------
    n_sines : maximum number of sines (the paper uses up to 10-15; Table I, Fig. 10), an integer
        in ``[0, MAX_SINES]``.
    mode : ``"fast"`` (engineered, default) or ``"paper"`` (literal reproduction).
    rmse_tol : stop adding sines when the fit RMSE changes by less than ``rmse_tol`` times the
        window's standard deviation (the paper's "threshold value", Step IV, made unit-free).
    points_per_period : paper mode's down-sampling, points per shortest period (eq. 10; 4).
    max_iter : start-up iteration cap per added sine: BFGS iterations (paper; ``None`` = scipy's
        default ``200 x n_params``) or Levenberg-Marquardt iterations on each new frequency
        (fast; ``None`` = 1; 2 joint iterations on all frequencies follow the greedy loop).
    max_update_iter : real-time iteration cap (``None``: paper 10 BFGS, fast 1 LM iteration).
    min_cycles : fast mode: admissible frequencies complete at least this many periods in the
        window (slower "sines" are trends whose projection is unreliable).
    max_frequency_hz : fast mode: upper frequency limit (``None`` = 0.98 x Nyquist).
    min_separation : fast mode: minimum spacing of two frequencies, in Rayleigh resolutions
        ``2 pi / T_window`` (closer pairs are the cancelling-amplitude failure mode).
    max_amplitude_ratio : fast mode: reject a sine set with an amplitude above this multiple of the
        window's largest deviation from its mean.
    ridge : fast mode: relative ridge on the linear least-squares solve (conditioning).
    zero_pad : fast mode: FFT zero-padding factor for the peak search (an integer in
        ``[1, MAX_ZERO_PAD]``).
    refit_interval_s : fast mode: during ``update``, run the full start-up again once this many
        seconds of new data have arrived since the last one, so new components are picked up
        (``None`` = only when triggered by ``refit_rmse_ratio`` or a failed warm update).
    refit_rmse_ratio : fast mode: full refit during ``update`` when the warm-started relative RMSE
        exceeds this multiple of the last full fit's.
    fit_rate_hz : fast mode: the window is block-mean decimated to about this rate before the
        greedy fit (the block mean's known gain on each sinusoid is undone exactly); ``None`` = fit
        at the full rate. 2 Hz admits periods down to about 1 s, far shorter than ship-motion
        periods (wave peak periods 5-16 s, ``ship-and-approach-facts.md``, Sea states).
    polish : fast mode: finish with two Levenberg-Marquardt iterations on the full-rate window.
    paper_downsample : paper mode's reading of eq. (10): ``"upfront"`` (the paper's text: highest of
        the ``n_sines`` strongest bins of the window's spectrum) or ``"so_far"`` (highest of the
        frequencies chosen so far); see :mod:`predictor._paper_fit`.
    paper_guess : paper mode's initial amplitude and phase: ``"as_written"`` (eq. 8-9 literally,
        the default and the reference) or ``"corrected"`` (``2|X|/N`` and ``+ pi/2``; everything
        else stays the paper's). As written, BFGS's first step (identity initial Hessian, gradient
        in frequency scaled by time) usually throws the frequency far away, so the optimiser does
        not "correct" the guesses; the benchmark measures both.
    recency_s : fast mode: least-squares weights ``exp((t - t_end) / recency_s)`` emphasise the
        end of the window, which a forecast depends on most (default 20 s, measured to raise skill
        at 1-10 s leads on SCONE-like records); ``None`` = the paper's uniform RMSE (eq. 12).
    warm_start : fast mode: a real-time update starts from the frequencies of the previous update
        (``"previous"``, default: a chain of warm starts) or of the last full fit
        (``"last_refit"``). The chain amplifies each update's rounding into the next (10-30x per
        update, ``docs/benchmarks/blas.md``), so another BLAS kernel ends on another sine set
        within ~10 updates; from the last full fit every update is a function of its own window
        and that fit's, and the rounding is not carried. Use it with ``refit_interval_s`` (the
        anchor then is at most that old): :data:`LONG_WINDOW` does.
    history_s : the window length [s] this predictor asks its caller for (the environment reads it,
        as it does the AR's), or ``None`` (default: the caller's window, the environment's 50 s,
        the paper's). The predictor fits whatever window it is given.

    Fitted attributes
    -----------------
    ``amplitudes_`` (>= 0), ``frequencies_`` [rad/s, > 0 in fast mode], ``phases_`` [rad, relative
    to the first sample of the current window], ``offset_``, ``n_sines_``, ``fit_rmse_`` (full-rate
    RMS residual on the window), ``rmse_history_`` (RMSE after 0, 1, ... sines at start-up),
    ``fallback_`` (``None`` or the reason the window mean is forecast instead), ``stop_reason_``,
    ``rejected_`` (fast mode: candidate sines the guards rejected), ``n_full_fits_``,
    ``n_warm_updates_``, ``cutoff_``.
    """

    def __init__(
        self,
        n_sines: int = 10,
        mode: str = "fast",
        rmse_tol: float = 1e-3,
        points_per_period: int = 4,
        max_iter: int | None = None,
        max_update_iter: int | None = None,
        min_cycles: float = 1.0,
        max_frequency_hz: float | None = None,
        min_separation: float = 0.05,
        max_amplitude_ratio: float = 2.0,
        ridge: float = 1e-8,
        zero_pad: int = 4,
        refit_interval_s: float | None = None,
        refit_rmse_ratio: float = 1.5,
        fit_rate_hz: float | None = 2.0,
        polish: bool = False,
        paper_downsample: str = "upfront",
        paper_guess: str = "as_written",
        recency_s: float | None = 20.0,
        warm_start: str = "previous",
        history_s: float | None = None,
    ) -> None:
        self.n_sines = n_sines
        self.mode = mode
        self.rmse_tol = rmse_tol
        self.points_per_period = points_per_period
        self.max_iter = max_iter
        self.max_update_iter = max_update_iter
        self.min_cycles = min_cycles
        self.max_frequency_hz = max_frequency_hz
        self.min_separation = min_separation
        self.max_amplitude_ratio = max_amplitude_ratio
        self.ridge = ridge
        self.zero_pad = zero_pad
        self.refit_interval_s = refit_interval_s
        self.refit_rmse_ratio = refit_rmse_ratio
        self.fit_rate_hz = fit_rate_hz
        self.polish = polish
        self.paper_downsample = paper_downsample
        self.paper_guess = paper_guess
        self.recency_s = recency_s
        self.warm_start = warm_start
        self.history_s = history_s

    # ----------------------------------------------------------------------------- checks
    def _validate_params(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        check_integer("n_sines", self.n_sines, 0, MAX_SINES)
        check_nonneg("rmse_tol", self.rmse_tol)
        # no upper bound: more points per period only lowers the paper's down-sampling stride
        # to 1 (the full window), it allocates nothing beyond it
        check_integer("points_per_period", self.points_per_period, 2)
        for name in ("max_iter", "max_update_iter"):  # iteration caps: time, not memory
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, np.integer))
                                      and not isinstance(v, (bool, np.bool_)) and v >= 0):
                raise ValueError(f"{name} must be None or an integer >= 0, got {v!r}")
        check_nonneg("min_cycles", self.min_cycles)
        if self.max_frequency_hz is not None:
            check_positive("max_frequency_hz", self.max_frequency_hz)
        check_nonneg("min_separation", self.min_separation)
        check_positive("max_amplitude_ratio", self.max_amplitude_ratio)
        check_nonneg("ridge", self.ridge)
        check_integer("zero_pad", self.zero_pad, 1, MAX_ZERO_PAD)
        if self.refit_interval_s is not None:
            check_positive("refit_interval_s", self.refit_interval_s)
        check_positive("refit_rmse_ratio", self.refit_rmse_ratio)
        if self.fit_rate_hz is not None:
            check_positive("fit_rate_hz", self.fit_rate_hz)
        if self.paper_downsample not in DOWNSAMPLE_RULES:
            raise ValueError(
                f"paper_downsample must be one of {DOWNSAMPLE_RULES}, got {self.paper_downsample!r}"
            )
        if self.recency_s is not None:
            check_positive("recency_s", self.recency_s)
        if self.history_s is not None:
            check_positive("history_s", self.history_s)
        if self.warm_start not in WARM_STARTS:
            raise ValueError(f"warm_start must be one of {WARM_STARTS}, got {self.warm_start!r}")
        if self.paper_guess not in GUESS_RULES:
            raise ValueError(f"paper_guess must be one of {GUESS_RULES}, got {self.paper_guess!r}")

    def _min_samples(self) -> int:
        # Strictly more samples than the 3 n + 1 parameters of eq. (13).
        return 3 * int(self.n_sines) + 2

    def _settings(self) -> FastSettings:
        return FastSettings(
            rmse_tol=float(self.rmse_tol),
            min_cycles=float(self.min_cycles),
            max_frequency_hz=self.max_frequency_hz,
            min_separation=float(self.min_separation),
            max_amplitude_ratio=float(self.max_amplitude_ratio),
            ridge=float(self.ridge),
            zero_pad=int(self.zero_pad),
            max_iter=DEFAULT_FAST_MAX_ITER if self.max_iter is None else int(self.max_iter),
            fit_rate_hz=self.fit_rate_hz,
            polish=bool(self.polish),
            recency_s=None if self.recency_s is None else float(self.recency_s),
        )

    def _update_iter(self) -> int:
        if self.max_update_iter is not None:
            return int(self.max_update_iter)
        return DEFAULT_UPDATE_ITER[self.mode]

    # ----------------------------------------------------------------------------- fitting
    def _fit(self, y: np.ndarray, fs: float) -> None:
        self.n_full_fits_ = 0
        self.n_warm_updates_ = 0
        self._full_fit(y, fs)

    def _full_fit(self, y: np.ndarray, fs: float) -> None:
        self.n_full_fits_ += 1
        self._since_refit = 0
        if is_constant(y):
            self._set_flat(y, None, "constant window")
            self.rmse_history_ = [self.fit_rmse_]
            return
        try:
            if self.mode == "paper":
                tol = float(self.rmse_tol) * float(np.std(y))
                pf = paper_startup(
                    y, fs, int(self.n_sines), tol, int(self.points_per_period), self.max_iter,
                    self.paper_downsample, self.paper_guess,
                )
                self._set_paper(pf.params, pf.rmse, y)
                self._stride = pf.stride
                self.rmse_history_ = list(pf.rmse_history)
                self.stop_reason_ = (
                    f"reached n_sines={self.n_sines}"
                    if self.n_sines_ >= self.n_sines
                    else "RMSE changed by less than rmse_tol"
                )
                self.rejected_ = []
            else:
                settings = self._settings()
                ff = fast_startup(y, fs, int(self.n_sines), settings)
                self._set_fast(ff, settings)
                # the start of every update until the next full fit (warm_start="last_refit")
                self._anchor = (self.frequencies_, self._basis)
                self.rmse_history_ = list(ff.rmse_history)
                self.stop_reason_ = ff.stop_reason
                self.rejected_ = list(ff.rejected)
                scale, sd = ff.window_scale, ff.window_sd
        except (LinAlgError, FloatingPointError, ArithmeticError, np.linalg.LinAlgError) as exc:
            self._set_flat(y, f"fit failed ({type(exc).__name__}: {exc})", "fallback")
            self.rmse_history_ = [self.fit_rmse_]
            return
        if self.mode == "paper":
            scale = sd = None
        self._check_safe(y, scale)
        self._rel_rmse_full = self._relative_rmse(y, sd)

    def _update(self, y: np.ndarray, n_new: int) -> None:
        fs = self.fs_
        if self.fallback_ is not None or self.n_sines_ == 0:
            self._full_fit(y, fs)
            return
        if self.mode == "paper":
            try:
                pf = paper_realtime(
                    y, fs, self._params, n_new / fs, self._stride, self._update_iter(),
                )
            except (LinAlgError, FloatingPointError, ArithmeticError) as exc:
                self._set_flat(y, f"update failed ({type(exc).__name__}: {exc})", "fallback")
                return
            self._set_paper(pf.params, pf.rmse, y)
            self.n_warm_updates_ += 1
            self._check_safe(y)
            return
        self._since_refit += n_new
        due = self.refit_interval_s is not None and self._since_refit >= self.refit_interval_s * fs
        if due or n_new >= y.size // 4:
            self._full_fit(y, fs)
            return
        settings = self._settings()
        start, basis = self.frequencies_, self._basis
        if self.warm_start == "last_refit":
            start, basis = self._anchor
        # the last fit's basis is also this shifted window's (times are window-relative)
        basis = basis[1] if basis is not None and basis[0] == settings else None
        try:
            ff = fast_realtime(
                y, fs, start, settings, self._update_iter(), int(self.n_sines), basis
            )
        except (LinAlgError, FloatingPointError, ArithmeticError):
            ff = None
        if ff is None:
            self._full_fit(y, fs)
            return
        since = self._since_refit
        self._set_fast(ff, settings)
        self._since_refit = since
        self.n_warm_updates_ += 1
        rel = self._relative_rmse(y, ff.window_sd)
        if rel > self.refit_rmse_ratio * max(self._rel_rmse_full, 1e-12):
            self._full_fit(y, fs)
            return
        self._check_safe(y, ff.window_scale)

    # ----------------------------------------------------------------------------- state
    def _set_paper(self, params: np.ndarray, rmse: float, y: np.ndarray) -> None:
        self._basis = None
        self._params = np.asarray(params, dtype=np.float64).copy()
        a, w, p = canonical(params[1::3], params[2::3], params[3::3])
        self.offset_ = float(params[0])
        self.amplitudes_, self.frequencies_, self.phases_ = a, w, p
        self.n_sines_ = int(a.size)
        self.fit_rmse_ = float(rmse)
        self.fallback_ = None

    def _set_fast(self, ff: Any, settings: FastSettings) -> None:
        self.offset_ = float(ff.offset)
        self.amplitudes_ = np.asarray(ff.amplitudes, dtype=np.float64)
        self.frequencies_ = np.asarray(ff.frequencies, dtype=np.float64)
        self.phases_ = np.asarray(ff.phases, dtype=np.float64)
        self.n_sines_ = int(self.amplitudes_.size)
        self.fit_rmse_ = float(ff.rmse)
        self.fallback_ = None
        self._params = _pack(self.offset_, self.amplitudes_, self.frequencies_, self.phases_)
        basis = getattr(ff, "basis", None)
        self._basis = None if basis is None else (settings, basis)

    def _set_flat(self, y: np.ndarray, fallback: str | None, stop_reason: str) -> None:
        e = np.empty(0)
        self.offset_ = float(np.mean(y))
        self.amplitudes_, self.frequencies_, self.phases_ = e, e.copy(), e.copy()
        self.n_sines_ = 0
        self.fit_rmse_ = float(np.std(y))
        self.fallback_ = fallback
        self.stop_reason_ = stop_reason
        self.rejected_ = getattr(self, "rejected_", [])
        self._params = np.array([self.offset_])
        self._rel_rmse_full = 1.0
        self._basis = None

    def _check_safe(self, y: np.ndarray, scale: float | None = None) -> None:
        """Fall back to the window mean if the fit is non-finite or would explode; ``scale`` is
        the window's largest deviation from its mean, if already known."""
        total = (self.offset_ + self.fit_rmse_ + float(self.frequencies_.sum())
                 + float(self.phases_.sum()))
        amp_sum = float(self.amplitudes_.sum())
        if not math.isfinite(total + amp_sum):  # a NaN or inf anywhere (or absurd magnitudes)
            self._set_flat(y, "fit produced non-finite parameters", "fallback")
            return
        if scale is None or not np.isfinite(scale):
            scale = float(np.max(np.abs(y - np.mean(y))))
        if amp_sum > EXPLOSION_RATIO * scale:
            self._set_flat(
                y, f"summed amplitude exceeds {EXPLOSION_RATIO:g}x the window's largest "
                "deviation from its mean (forecast would explode)", "fallback",
            )

    def _relative_rmse(self, y: np.ndarray, sd: float | None = None) -> float:
        if sd is None or not np.isfinite(sd):
            sd = float(np.std(y))
        return self.fit_rmse_ / sd if sd > 0 else 0.0

    # ----------------------------------------------------------------------------- forecasting
    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        t = (self.n_samples_ - 1) / self.fs_ + lead_times_s
        return evaluate_sines(
            t, self.offset_, self.amplitudes_, self.frequencies_, self.phases_, derivative
        )

    @classmethod
    def predict_many(cls, predictors: Sequence[Any], lead_times_s: Any,
                     derivatives: Sequence[int] = (0,)) -> np.ndarray:
        """Forecasts of several predictors at the same leads, for several derivative orders:
        ``out[d, i]`` is ``predictors[i].predict(lead_times_s, derivatives[d])``, shape
        ``(len(derivatives), len(predictors), *np.shape(lead_times_s))``.

        The sine summations among them are evaluated together, all their sines for every
        derivative order in one pass (:func:`predictor._sines.evaluate_many`; equal to their own
        ``predict`` up to floating-point rounding, about 1e-13 of the signal); other predictors
        use their ``predict``.
        """
        preds = list(predictors)
        lt = check_lead_times(lead_times_s)
        ds = check_derivatives(derivatives)
        # plain sine summations (a subclass with its own _predict is asked for its predict)
        sines = [i for i, p in enumerate(preds) if isinstance(p, SineSummationPredictor)
                 and type(p)._predict is SineSummationPredictor._predict]
        others = [i for i in range(len(preds)) if i not in sines]
        for i in sines:
            if not preds[i].is_fitted:
                raise NotFittedError(f"predictor {i} ({type(preds[i]).__name__}) is not fitted "
                                     "yet; call fit(y, fs) before predict_many()")
        q = lt.reshape(-1)
        out = np.empty((len(ds), len(preds), q.size))
        for i in others:
            for j, d in enumerate(ds):
                out[j, i] = preds[i].predict(q, d)
        if sines:
            sp = [preds[i] for i in sines]
            vals = evaluate_many(
                q, [(p.n_samples_ - 1) / p.fs_ for p in sp], [p.offset_ for p in sp],
                [p.amplitudes_ for p in sp], [p.frequencies_ for p in sp],
                [p.phases_ for p in sp], ds,
            )
            if others:
                out[:, sines] = vals
            else:
                out = vals
        return out.reshape((len(ds), len(preds), *lt.shape))

    def fitted_values(self, derivative: int = 0) -> np.ndarray:
        """The sine-summation fit on the current window (Step IV), sample by sample."""
        self._check_fitted()
        t = np.arange(self.n_samples_) / self.fs_
        return evaluate_sines(
            t, self.offset_, self.amplitudes_, self.frequencies_, self.phases_, derivative
        )


def _pack(offset: float, a: np.ndarray, w: np.ndarray, p: np.ndarray) -> np.ndarray:
    params = np.empty(1 + 3 * a.size)
    params[0] = offset
    params[1::3], params[2::3], params[3::3] = a, w, p
    return params
