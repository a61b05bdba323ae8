"""Section 8: calibrated forecast intervals (split conformal, `predictor.ConformalPredictor`).

Every predictor runs as the environment runs it (fitted once, ``update``-d every 0.5 s,
forecasting at every origin; :func:`predictor.conformal.collect_residuals`) on the window it asks
for (sine fast: the environment's 50 s; AR: its ``history_s``, capped as in section 7). The
residual quantile tables (:func:`predictor.conformal.calibration_from_residuals`, scaled by the
window's standard deviation unless the row says ``unscaled``) are made on the VALIDATION
realizations (``Budget.calibration_realizations``, the project's split 5-6) and scored on the
TEST realizations; on HAKUSAN they are made on the record's first half and scored on its second
half (origins from the half on; their windows may reach back, which uses only past data).
``shrunk X`` is ``ShrunkPredictor(X, SHRINK_LEADS, w)`` with section 7's weights (fitted on the
train split; on HAKUSAN on its first half, the calibration half too), computed from X's run
(``m + w(L)(f - m)``, exactly its forecast).

Scores per lead (1-15 s), pooled over the scored series' origins: coverage of the 50/80/90/95 %
intervals with a Wilson interval on the effective number of independent origins (the
autocorrelation of each lead's miss indicator, :func:`predictor._lib.calibration_stats.
effective_sample_size`; the scaled residuals' where a series has no miss: misses from origins
0.5 s apart come in runs), mean width, the interval
score (Gneiting & Raftery 2007) and the CRPS of the quantile forecast on :data:`CRPS_LEVELS`.

The intervals for each use (fresh fits besides real time) and across seas (split conformal
against the adaptive option) are measured in the same run by
:mod:`predictor.benchmark.calibration_use`, from the same calibration records (results
``uses`` and ``shifts``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from predictor import ShrunkPredictor, preferred_window_s
from predictor._lib.calibration_stats import (
    crps_from_quantiles,
    effective_sample_size,
    reliability_curve,
)
from predictor._lib.progress import bar
from predictor.benchmark.calibration_use import (
    section_records,
    shift_section,
    split_scores,
    use_section,
)
from predictor.benchmark.series import SeriesSet, record_label
from predictor.benchmark.settings import (
    CALIBRATION_COVERAGES,
    CALIBRATION_LEADS,
    ENV_WINDOW_S,
    HAKUSAN_HISTORY_S,
    RELIABILITY_NOMINAL,
    SHRINK_LEADS,
    SKILL_CHANNELS,
    Budget,
    calibration_set,
)
from predictor.conformal import (
    ConformalCalibration,
    ResidualSet,
    base_description,
    calibration_from_residuals,
    collect_residuals,
)

__all__ = ["CRPS_LEVELS", "RUN_LEAD_S", "STEP_S", "calibration_section", "evaluate",
           "method_names"]

#: The environment's update interval [s].
STEP_S = 0.5
#: Quantile levels of the CRPS (the midpoint grid of 50 cells).
CRPS_LEVELS = tuple((i + 0.5) / 50 for i in range(50))
#: The lead [s] at which the report quotes the mean length of the 90 % interval's runs of misses.
RUN_LEAD_S = 10.0


def method_names(shrunk: bool = True) -> list[str]:
    """The rows of section 8 per channel, in order."""
    names: list[str] = []
    for base in calibration_set():
        names.append(base)
        if shrunk:
            names.append(f"shrunk {base}")
    return names + [f"{base}, unscaled" for base in calibration_set()]


def _run_length(miss: np.ndarray, groups: np.ndarray, spacing_s: Sequence[float]) -> float:
    """Mean length [s] of the runs of consecutive misses (NaN without a miss); the origins of
    series ``g`` are ``spacing_s[g]`` seconds apart."""
    runs, total = 0, 0.0
    for g in np.unique(groups):
        m = miss[groups == g].astype(int)
        total += float(m.sum()) * spacing_s[int(g)]
        runs += int(np.sum(np.diff(np.r_[0, m]) == 1))
    return total / runs if runs else float("nan")


def evaluate(cal: ConformalCalibration, rs: ResidualSet) -> dict[str, Any]:
    """Scores of ``cal``'s intervals and quantiles on the forecasts ``rs`` (module docstring):
    per coverage ``rate``, ``low``, ``high`` (Wilson), ``n_eff``, ``width``, ``score``; ``crps``;
    the reliability curve; the 90 % misses' mean run length at :data:`RUN_LEAD_S`."""
    leads = rs.lead_times_s
    s = (np.maximum(rs.spreads, cal.min_spread) if cal.scale == "window_std"
         else np.ones(rs.n_origins))[:, None]
    p, y = rs.predictions, rs.truth
    z = (y - p) / s  # the scaled residuals: the autocorrelation where a lead has no miss
    out: dict[str, Any] = {"coverage": {}, "n_origins": rs.n_origins,
                           "n_calibration": cal.n_residuals}
    for c in CALIBRATION_COVERAGES:
        out["coverage"][c], miss = split_scores(cal, rs, c)
        if c == 0.9:
            j = int(np.argmin(np.abs(leads - RUN_LEAD_S)))
            spacing = [max(1, int(round(rs.step_s * f))) / f for f in rs.fs]
            out["miss_run"] = _run_length(miss[:, j], rs.series_index, spacing)
    qs = cal.quantiles(leads, CRPS_LEVELS)
    out["crps"] = np.array([np.mean(crps_from_quantiles(
        y[:, j], p[None, :, j] + qs[:, j][:, None] * s[None, :, 0], CRPS_LEVELS))
        for j in range(leads.size)])
    nom = np.asarray(RELIABILITY_NOMINAL)
    lows, highs, n_eff = [], [], []
    for c in nom:
        hw = cal.halfwidth(leads, float(c))[None, :] * s
        lows.append(p - hw)
        highs.append(p + hw)
        miss = (y < lows[-1]) | (y > highs[-1])
        n_eff.append(float(np.median([effective_sample_size(miss[:, j], rs.series_index,
                                                            z[:, j])
                                      for j in range(leads.size)])))
    out["reliability"] = reliability_curve(y, np.stack(lows), np.stack(highs), nom,
                                           n_effective=np.array(n_eff))
    return out


def _shrunk(rs: ResidualSet, factory: Any, weights: Sequence[float]) -> ResidualSet:
    sp = ShrunkPredictor(factory(), SHRINK_LEADS, weights)
    w = sp.weight(rs.lead_times_s)[None, :]
    m = rs.window_means[:, None]
    return rs.with_predictions(m + w * (rs.predictions - m), base_description(sp))


def _windows(cap_s: float) -> dict[str, float]:
    """The window [s] each section-8 base gets (its ``history_s``, at most ``cap_s``): section 7's
    rule."""
    return {name: float(fixed) if fixed is not None else min(preferred_window_s(factory()), cap_s)
            for name, (factory, fixed) in calibration_set().items()}


def _part(label: str, fit_label: str, channels: Sequence[str],
          calib: list[list[tuple[np.ndarray, float]]],
          scored: list[list[tuple[np.ndarray, float, float | None]]],
          windows: Mapping[str, float], weights: Mapping[tuple[str, str], Sequence[float]],
          budget: Budget | None, progress: bool, desc: str,
          realtime: dict[tuple[str, str], tuple[ResidualSet, ConformalCalibration]] | None = None
          ) -> dict[str, Any]:
    """Calibrate on ``calib[i]`` (series, fs) and score on ``scored[i]`` (series, fs, start_s)
    for channel ``channels[i]``; ``realtime``, if given, receives each (channel, base)'s
    calibration residuals and tables (what :mod:`~predictor.benchmark.calibration_use` builds
    on)."""
    cal_d = None if budget is None else budget.calibration_duration_s
    test_d = None if budget is None else budget.calibration_test_duration_s
    out: dict[str, Any] = {"label": label, "fit_label": fit_label, "channels": list(channels),
                           "windows": dict(windows), "rows": {}, "spread_ratio": {},
                           "shrunk": bool(weights)}
    jobs = [(i, ch, b) for i, ch in enumerate(channels) for b in calibration_set()]
    for i, ch, base in bar(jobs, desc, len(jobs), progress):
        factory = calibration_set()[base][0]
        kw = {"window_s": windows[base], "step_s": STEP_S, "seed": 0}
        rc = collect_residuals(factory(), [y for y, _ in calib[i]], [f for _, f in calib[i]],
                               CALIBRATION_LEADS, max_duration_s=cal_d, **kw)
        rt = collect_residuals(factory(), [y for y, _, _ in scored[i]],
                               [f for _, f, _ in scored[i]], CALIBRATION_LEADS,
                               start_s=[s0 for _, _, s0 in scored[i]], max_duration_s=test_d,
                               **kw)
        out["spread_ratio"][(ch, base)] = float(np.median(rt.spreads) / np.median(rc.spreads))
        variants = [(base, rc, rt, "window_std")]
        if (ch, base) in weights:
            variants.append((f"shrunk {base}", _shrunk(rc, factory, weights[(ch, base)]),
                             _shrunk(rt, factory, weights[(ch, base)]), "window_std"))
        variants.append((f"{base}, unscaled", rc, rt, None))
        for name, c_rs, t_rs, scale in variants:
            cal = calibration_from_residuals(c_rs, scale)
            if realtime is not None and name == base:
                realtime[(ch, base)] = (c_rs, cal)
            row = evaluate(cal, t_rs)
            row["fingerprint"] = cal.fingerprint()[:12]
            row["fallbacks"] = int(c_rs.fallbacks + t_rs.fallbacks)
            out["rows"][(ch, name)] = row
    return out


def _synthetic_part(data: SeriesSet, validation: SeriesSet | None, budget: Budget,
                    progress: bool, longmem: Mapping[str, Any] | None,
                    realtime: dict[tuple[str, str], tuple[ResidualSet, ConformalCalibration]]
                    ) -> dict[str, Any]:
    test, cal = section_records(data, validation, budget)
    if not test or not cal:
        given = ", ".join(record_label(r) for r in data.records + (
            validation.records if validation is not None else ()))
        return {"skipped": f"the series hold no {'test' if not test else 'validation'} records "
                f"(validation realizations {budget.calibration_realizations}, test "
                f"{budget.test_realizations}; records given: {given})"}
    assert validation is not None
    lm = (longmem or {}).get("test") or {}
    if "windows" in lm:
        windows = {b: float(lm["windows"][b]) for b in calibration_set()}
    else:
        durations = [s.duration_s for s in list(data) + list(validation)
                     if s.channel in SKILL_CHANNELS]
        windows = _windows(min(durations) / 2.0)
    weights = dict(lm.get("weights", {}))
    calib = [[(validation.get(r, ch), validation.fs(r)) for r in cal] for ch in SKILL_CHANNELS]
    scored = [[(data.get(r, ch), data.fs(r), None) for r in test] for ch in SKILL_CHANNELS]
    out = _part(f"synthetic test split ({', '.join(record_label(r) for r in test)})",
                ", ".join(record_label(r) for r in cal), SKILL_CHANNELS, calib, scored, windows,
                weights, budget, progress, "section 8", realtime)
    out["records"] = [record_label(r) for r in test]
    out["calibration_records"] = [record_label(r) for r in cal]
    return out


def _hakusan_part(measured: SeriesSet, progress: bool,
                  longmem: Mapping[str, Any] | None) -> dict[str, Any]:
    rec = measured.records[0]
    fs = measured.fs(rec)
    channels = ("roll", "pitch")
    n = measured.get(rec, channels[0]).size
    half = n // 2
    lm = (longmem or {}).get("hakusan") or {}
    if "windows" in lm:
        windows = {b: float(lm["windows"][b]) for b in calibration_set()}
    else:
        windows = _windows(min(HAKUSAN_HISTORY_S, half / fs / 2.0))
    label = record_label(rec)
    calib = [[(measured.get(rec, ch)[:half], fs)] for ch in channels]
    scored = [[(measured.get(rec, ch), fs, half / fs)] for ch in channels]
    out = _part(f"{label} second half", f"{label} first {half / fs:g} s", channels, calib,
                scored, windows, dict(lm.get("weights", {})), None, progress,
                "section 8 HAKUSAN")
    out["records"] = [f"{label} second half"]
    out["calibration_records"] = [f"{label} first half"]
    return out


def calibration_section(data: SeriesSet, validation: SeriesSet | None, budget: Budget,
                        progress: bool, measured: SeriesSet | None = None,
                        measured_skipped: str | None = None,
                        longmem: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Section 8's measurements: ``{"test": part, "hakusan": part, "uses": ..., "shifts": ...,
    ...}``; a part is ``{"skipped": reason}`` when its records are missing. ``longmem`` is
    section 7's result (its windows and shrinkage weights are reused; without it there are no
    shrunk rows). ``uses`` and ``shifts``: :func:`~predictor.benchmark.calibration_use.
    use_section` and :func:`~predictor.benchmark.calibration_use.shift_section`."""
    res: dict[str, Any] = {"leads": np.asarray(CALIBRATION_LEADS),
                           "coverages": CALIBRATION_COVERAGES, "step_s": STEP_S,
                           "crps_levels": len(CRPS_LEVELS), "env_window_s": ENV_WINDOW_S,
                           "run_lead_s": RUN_LEAD_S}
    realtime: dict[tuple[str, str], tuple[ResidualSet, ConformalCalibration]] = {}
    res["test"] = _synthetic_part(data, validation, budget, progress, longmem, realtime)
    res["hakusan"] = (_hakusan_part(measured, progress, longmem) if measured is not None
                      else {"skipped": measured_skipped or "no HAKUSAN series were given"})
    res["uses"] = use_section(data, validation, budget, progress, res["test"], realtime)
    res["shifts"] = shift_section(data, validation, budget, progress, res["test"], realtime,
                                  measured, res["hakusan"])
    res["methods"] = method_names()
    return res
