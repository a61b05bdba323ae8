"""Section 7's AR step and trend rows (issue 24, item 1): the default AR through a level step and
under a steep trend, on the TEST records' series.

The default :class:`predictor.ARPredictor` runs as the environment runs it (fitted once on its
``history_s``, then ``update``-d every 0.5 s, :func:`predictor.rolling_origin`'s real-time mode)
on the first :attr:`~predictor.benchmark.settings.Budget.ar_guard_series` test records' series of
each channel of :data:`~predictor.benchmark.settings.SKILL_CHANNELS` (their first part: the fit
window and about two minutes after it):

* **step**: ``AR_STEP_STD`` standard deviations of the series before the step (both signs) added
  from ``AR_STEP_AFTER_S`` after the fit window's end on; the RMS forecast error per lead
  1-20 s over the ``AR_STEP_SCORE_S`` seconds of origins from the step on, in those standard
  deviations, the worst over the series and the signs (as ``tests/predictor/test_ar.py`` does on
  a synthetic swell);
* **trend**: ``AR_TREND_STD_PER_100S`` standard deviations (of the series over the span used)
  per 100 s added along the whole series; the skill at ``AR_TREND_LEAD_S``, ``1 - RMSE /
  RMSE(mean of the 50 s window)``, over the ``AR_TREND_SCORE_S`` seconds of origins after the
  fit window, pooled over a channel's series, and the same origins without the trend.

The AR's window is its ``history_s`` (600 s), shorter only where a series is too short for it
and the scored span (then stated).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from predictor import ARPredictor, preferred_window_s
from predictor._lib.progress import bar
from predictor._lib.rolling_origin import rolling_origin
from predictor.benchmark.series import SeriesSet, record_label
from predictor.benchmark.settings import (
    AR_STEP_AFTER_S,
    AR_STEP_SCORE_S,
    AR_STEP_STD,
    AR_TREND_LEAD_S,
    AR_TREND_SCORE_S,
    AR_TREND_STD_PER_100S,
    ENV_WINDOW_S,
    SKILL_CHANNELS,
    SKILL_LEADS,
    Budget,
)
from predictor.benchmark.tuning import mean_reference_errors

__all__ = ["MIN_WINDOW_S", "STEP_S", "ar_guards_section", "step_errors", "trend_errors"]

#: The environment's update interval [s].
STEP_S = 0.5
#: Below this window [s] a series is too short for the measurement (the AR's fit would not be
#: the default's in kind).
MIN_WINDOW_S = 100.0


def _span_s() -> float:
    """Seconds a series needs beyond the fit window: the longer of the step's and the trend's
    scored spans, plus the longest lead."""
    return max(AR_STEP_AFTER_S + AR_STEP_SCORE_S, AR_TREND_SCORE_S) + SKILL_LEADS[-1] + 1.0


def _run(y: np.ndarray, fs: float, window_s: float, leads: np.ndarray,
         until_s: float) -> Any:
    step = max(1, int(round(STEP_S * fs)))
    first = int(round(window_s * fs)) - 1
    org = np.arange(first, int(round(until_s * fs)) + 1, step)
    return rolling_origin(ARPredictor(), y, fs, window_s, leads, origins=org, mode="update")


def step_errors(y: np.ndarray, fs: float, window_s: float, size_std: float) -> np.ndarray:
    """RMS error per lead of :data:`SKILL_LEADS` (in standard deviations of ``y`` before the
    step) of the default AR in real time on ``y`` plus a level step of ``size_std`` of those
    standard deviations at ``window_s + AR_STEP_AFTER_S``, over the origins of the
    ``AR_STEP_SCORE_S`` seconds from the step on."""
    t_step = window_s + AR_STEP_AFTER_S
    i_step = int(round(t_step * fs))
    sig = float(np.std(y[:i_step]))
    ys = y + size_std * sig * (np.arange(y.size) >= i_step)
    r = _run(ys, fs, window_s, np.asarray(SKILL_LEADS), t_step + AR_STEP_SCORE_S)
    e = r.errors[r.origins >= i_step]
    return np.sqrt(np.mean(e * e, axis=0)) / sig


def trend_errors(y: np.ndarray, fs: float, window_s: float,
                 trend: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The default AR's errors at ``AR_TREND_LEAD_S`` and the 50 s window mean's, over the
    origins of the ``AR_TREND_SCORE_S`` seconds after the fit window, on ``y`` plus (``trend``)
    ``AR_TREND_STD_PER_100S`` standard deviations of ``y``'s used span per 100 s."""
    end = int(round((window_s + AR_TREND_SCORE_S + SKILL_LEADS[-1]) * fs)) + 1
    sig = float(np.std(y[:end]))
    t = np.arange(y.size) / fs
    yt = y + (AR_TREND_STD_PER_100S * sig / 100.0) * t if trend else y
    leads = np.array([AR_TREND_LEAD_S])
    r = _run(yt, fs, window_s, leads, window_s + AR_TREND_SCORE_S)
    ref = mean_reference_errors(yt, fs, r.origins, leads, ENV_WINDOW_S)
    return r.errors[:, 0], ref[:, 0]


def _skill(err: list[np.ndarray], ref: list[np.ndarray]) -> float:
    e, r = np.concatenate(err), np.concatenate(ref)
    return float(1.0 - math.sqrt(np.mean(e * e) / np.mean(r * r)))


def ar_guards_section(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """The step and trend measurements: ``{"step": {channel: {...}}, "trend": {channel: {...}},
    "records", "window_s", ...}``, or ``{"skipped": reason}``."""
    test = [r for r in data.records if r[1] in budget.test_realizations]
    test = test[: max(0, int(budget.ar_guard_series))]
    if not test:
        return {"skipped": f"the series hold no test records (test realizations "
                f"{budget.test_realizations}) or ar_guard_series is {budget.ar_guard_series}"}
    shortest = min(data.series(r, ch).duration_s for r in test for ch in SKILL_CHANNELS)
    window_s = min(preferred_window_s(ARPredictor()), math.floor(shortest - _span_s()))
    if window_s < MIN_WINDOW_S:
        return {"skipped": f"the shortest test series ({shortest:g} s) leaves a "
                f"{window_s:g} s window before the scored span ({_span_s():g} s); at least "
                f"{MIN_WINDOW_S:g} s are needed"}
    leads = np.asarray(SKILL_LEADS)
    out: dict[str, Any] = {"records": [record_label(r) for r in test], "window_s": window_s,
                           "default_window_s": preferred_window_s(ARPredictor()),
                           "leads": leads, "step_std": AR_STEP_STD,
                           "step_at_s": window_s + AR_STEP_AFTER_S,
                           "step_score_s": AR_STEP_SCORE_S, "trend_std_per_100s":
                           AR_TREND_STD_PER_100S, "trend_lead_s": AR_TREND_LEAD_S,
                           "trend_score_s": AR_TREND_SCORE_S, "span_s": _span_s(),
                           "step": {}, "trend": {}}
    for ch in bar(list(SKILL_CHANNELS), "section 7: AR step and trend", len(SKILL_CHANNELS),
                  progress):
        rel: dict[tuple[str, float], np.ndarray] = {}
        err, ref, err0, ref0, per = [], [], [], [], {}
        for r in test:
            y, fs = data.get(r, ch), data.fs(r)
            for sign in (1.0, -1.0):
                rel[(record_label(r), sign * AR_STEP_STD)] = step_errors(
                    y, fs, window_s, sign * AR_STEP_STD)
            e, f = trend_errors(y, fs, window_s)
            e0, f0 = trend_errors(y, fs, window_s, trend=False)
            err.append(e)
            ref.append(f)
            err0.append(e0)
            ref0.append(f0)
            per[record_label(r)] = _skill([e], [f])
        stack = np.array(list(rel.values()))
        k, j = np.unravel_index(int(np.argmax(stack)), stack.shape)
        rec, size = list(rel)[k]
        out["step"][ch] = {"worst_per_lead": stack.max(axis=0), "worst": float(stack[k, j]),
                           "worst_lead": float(leads[j]), "worst_record": rec,
                           "worst_size": size, "by_run": rel}
        out["trend"][ch] = {"skill": _skill(err, ref), "skill_no_trend": _skill(err0, ref0),
                            "by_record": per, "n_origins": int(sum(e.size for e in err))}
    return out
