"""Section 8's intervals for the way they are used (issue 24, item 4): coverage for each use, and
adaptive intervals across seas.

**Coverage for each use.** :class:`predictor.ConformalPredictor` calibrations record how their
residuals were made (``use``). Per channel and section-8 base, on the test split:

* ``real-time``: section 8's rows as they are (fitted once, updated every 0.5 s; calibrated the
  same way on the validation split; not recomputed here);
* ``fresh``: a fresh fit at every origin, ``Budget.calibration_fresh_step_s`` apart, calibrated
  with ``use="fresh"`` on the validation split the same way
  (:func:`predictor.conformal.collect_residuals`; at most ``Budget.calibration_fresh_duration_s``
  seconds of origins per series);
* ``real-time on fresh``: the real-time calibration's intervals around the same fresh fits (the
  mismatch the interval methods warn about: :func:`use_warning` records the
  :class:`~predictor.conformal.CalibrationUseWarning` a predictor fitted afresh gets).

**Adaptive intervals across seas.** A real-time calibration made on one condition's validation
records is used on another condition's test records (:data:`~predictor.benchmark.settings.
CALIBRATION_SHIFTS`), and a calibration made on the synthetic validation records (sampled at
HAKUSAN's rate) is used on HAKUSAN's second half. Each scored series is run in real time through a
``ConformalPredictor(adapt_rate=...)`` (:func:`adaptive_run`: fitted once, updated every 0.5 s,
intervals asked at every origin, ``check_use="error"`` so the run is the calibration's use); the
split-conformal intervals are the calibration's around the same forecasts. Origins: at most
``Budget.calibration_shift_duration_s`` seconds per series (HAKUSAN's calibration too).

Scores: the 90 % interval's coverage per lead (1-15 s) pooled over the scored origins, with a
Wilson interval on the effective number of independent origins (:func:`coverage_scores`), mean
width and interval score; :func:`split_scores` is the split-conformal interval of a calibration
around a :class:`~predictor.conformal.ResidualSet`'s forecasts (section 8's :func:`~predictor.
benchmark.calibration.evaluate` uses it too).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from predictor._lib.calibration_stats import (
    effective_sample_size,
    interval_coverage,
    interval_score,
    mean_width,
)
from predictor._lib.progress import bar
from predictor._lib.rolling_origin import stepped_origins
from predictor.benchmark.predictability import sample_at
from predictor.benchmark.series import SeriesSet, record_label
from predictor.benchmark.settings import (
    CALIBRATION_LEADS,
    CALIBRATION_SHIFTS,
    Budget,
    calibration_set,
)
from predictor.conformal import (
    DEFAULT_ADAPT_RATE,
    CalibrationUseWarning,
    ConformalCalibration,
    ConformalPredictor,
    ResidualSet,
    base_description,
    calibration_from_residuals,
    collect_residuals,
    window_spread,
)

__all__ = ["ADAPT_RATE", "COVERAGE", "USE_ROWS", "adaptive_run", "coverage_scores",
           "fresh_rows", "section_records", "shift_section", "split_scores", "use_section",
           "use_warning"]

#: The adaptive option's learning rate here: the library's default.
ADAPT_RATE = DEFAULT_ADAPT_RATE
#: The nominal coverage scored (and tracked by the adaptive option).
COVERAGE = 0.9
#: The rows of the coverage-for-each-use table per (channel, base), in order.
USE_ROWS = ("real-time", "fresh", "real-time on fresh")

Factory = Callable[[], Any]
#: ``(values, fs, start_s)``: a series to score and where its origins may start [s] (``None``:
#: from the first full window).
Scored = tuple[np.ndarray, float, "float | None"]


# ------------------------------------------------------------------------------- scores
def coverage_scores(truth: np.ndarray, low: np.ndarray, high: np.ndarray, groups: np.ndarray,
                    z: np.ndarray, coverage: float) -> tuple[dict[str, Any], np.ndarray]:
    """Scores of intervals ``[low, high]`` (origins x leads) around ``truth``: ``rate``,
    ``low``/``high`` (Wilson, on the effective number of independent origins ``n_eff`` of each
    lead's miss indicator per series ``groups``, from ``z``, the scaled residuals, where a series
    has no miss), ``width``, ``score`` (interval score); and the miss indicator."""
    miss = (truth < low) | (truth > high)
    n_eff = np.array([effective_sample_size(miss[:, j], groups, z[:, j])
                      for j in range(truth.shape[1])])
    cov = interval_coverage(truth, low, high, n_effective=n_eff)
    return ({"rate": cov.rate, "low": cov.low, "high": cov.high, "n_eff": cov.n_effective,
             "width": mean_width(low, high),
             "score": np.mean(interval_score(truth, low, high, coverage), axis=0)}, miss)


def _spreads(cal: ConformalCalibration, rs: ResidualSet) -> np.ndarray:
    """The ``s`` of each origin's intervals (column): the window's floored spread, or 1."""
    return (np.maximum(rs.spreads, cal.min_spread) if cal.scale == "window_std"
            else np.ones(rs.n_origins))[:, None]


def split_scores(cal: ConformalCalibration, rs: ResidualSet,
                 coverage: float) -> tuple[dict[str, Any], np.ndarray]:
    """:func:`coverage_scores` of ``cal``'s split-conformal ``coverage`` intervals around the
    forecasts of ``rs`` (``forecast -/+ s q``)."""
    s = _spreads(cal, rs)
    hw = cal.halfwidth(rs.lead_times_s, coverage)[None, :] * s
    p, y = rs.predictions, rs.truth
    return coverage_scores(y, p - hw, p + hw, rs.series_index, (y - p) / s, coverage)


def _row(cal: ConformalCalibration, rs: ResidualSet) -> dict[str, Any]:
    """A use row: the split-conformal 90 % scores and how calibration and forecasts were made."""
    scores, _ = split_scores(cal, rs, COVERAGE)
    return {"coverage": {COVERAGE: scores}, "n_origins": rs.n_origins,
            "n_calibration": cal.n_residuals, "calibration_use": cal.use,
            "calibration_step_s": cal.step_s, "scored_use": rs.use, "scored_step_s": rs.step_s}


# ------------------------------------------------------------------------------- uses
def fresh_rows(factory: Factory, window_s: float, calib: Sequence[tuple[np.ndarray, float]],
               scored: Sequence[Scored], realtime_cal: ConformalCalibration, *, step_s: float,
               leads: Sequence[float] = CALIBRATION_LEADS,
               calibration_duration_s: float | None = None,
               test_duration_s: float | None = None) -> dict[str, dict[str, Any]]:
    """The ``fresh`` and ``real-time on fresh`` rows of one (channel, base): fresh fits every
    ``step_s`` seconds on ``calib`` make a ``use="fresh"`` calibration; fresh fits on ``scored``
    are scored with it and with ``realtime_cal`` (module docstring)."""
    kw = {"window_s": window_s, "step_s": step_s, "seed": 0, "use": "fresh"}
    rc = collect_residuals(factory(), [y for y, _ in calib], [f for _, f in calib], leads,
                           max_duration_s=calibration_duration_s, **kw)
    rt = collect_residuals(factory(), [y for y, _, _ in scored], [f for _, f, _ in scored],
                           leads, start_s=[s0 for _, _, s0 in scored],
                           max_duration_s=test_duration_s, **kw)
    fresh = calibration_from_residuals(rc)
    return {"fresh": _row(fresh, rt), "real-time on fresh": _row(realtime_cal, rt)}


def use_warning(factory: Factory, window_s: float, cal: ConformalCalibration, y: np.ndarray,
                fs: float) -> str:
    """What a ``ConformalPredictor`` holding ``cal`` says when it is fitted afresh on a second
    window of ``y`` and then asked for an interval (``check_use="warn"``, the default): the
    :class:`~predictor.conformal.CalibrationUseWarning`'s text, or ``""`` if it says nothing."""
    n = int(round(window_s * fs))
    step = max(1, int(round(cal.step_s * fs)))
    if y.size < n + step:
        raise ValueError(f"use_warning needs {n + step} samples ({window_s:g} s window plus one "
                         f"step), got {y.size}")
    cp = ConformalPredictor(factory(), window_s=window_s, calibration=cal, check_use="warn")
    cp.fit(y[:n], fs)
    cp.fit(y[step:n + step], fs)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always", CalibrationUseWarning)
        cp.predict_interval(cal.lead_times_s, COVERAGE)
    found = [str(w.message) for w in got if issubclass(w.category, CalibrationUseWarning)]
    return found[0] if found else ""


def section_records(data: SeriesSet, validation: SeriesSet | None,
                    budget: Budget) -> tuple[list, list]:
    """Section 8's test and calibration (validation) records, in the order given."""
    test = [r for r in data.records if r[1] in budget.test_realizations]
    cal = [] if validation is None else [r for r in validation.records
                                         if r[1] in budget.calibration_realizations]
    return test, cal


def use_section(data: SeriesSet, validation: SeriesSet | None, budget: Budget, progress: bool,
                part: Mapping[str, Any],
                realtime: Mapping[tuple[str, str], tuple[ResidualSet, ConformalCalibration]]
                ) -> dict[str, Any]:
    """Coverage for each use on the test split (module docstring): ``rows[(channel, base,
    use)]`` for :data:`USE_ROWS` (``real-time``: section 8's row ``part["rows"][(channel,
    base)]``), ``warnings[base]``; ``realtime[(channel, base)]`` holds section 8's real-time
    calibration residuals and tables."""
    if "skipped" in part:
        return {"skipped": part["skipped"]}
    test, cal = section_records(data, validation, budget)
    assert validation is not None
    step = float(budget.calibration_fresh_step_s)
    dur = budget.calibration_fresh_duration_s
    first = realtime[(part["channels"][0], next(iter(calibration_set())))][1]
    out: dict[str, Any] = {"channels": list(part["channels"]), "fresh_step_s": step,
                           "realtime_step_s": float(first.step_s), "rows": {},
                           "duration_s": dur,
                           "warnings": {}, "records": list(part["records"]),
                           "calibration_records": list(part["calibration_records"])}
    jobs = [(ch, b) for ch in part["channels"] for b in calibration_set()]
    for ch, base in bar(jobs, "section 8 uses", len(jobs), progress):
        factory = calibration_set()[base][0]
        w = float(part["windows"][base])
        out["rows"][(ch, base, "real-time")] = part["rows"][(ch, base)]
        rows = fresh_rows(factory, w, [(validation.get(r, ch), validation.fs(r)) for r in cal],
                          [(data.get(r, ch), data.fs(r), None) for r in test],
                          realtime[(ch, base)][1], step_s=step,
                          calibration_duration_s=dur, test_duration_s=dur)
        for name, row in rows.items():
            out["rows"][(ch, base, name)] = row
        if base not in out["warnings"]:
            out["warnings"][base] = use_warning(factory, w, realtime[(ch, base)][1],
                                                data.get(test[0], ch), data.fs(test[0]))
    return out


# ------------------------------------------------------------------------------- adaptive
def adaptive_run(factory: Factory, window_s: float, cal: ConformalCalibration,
                 scored: Sequence[Scored], *, adapt_rate: float = ADAPT_RATE,
                 max_duration_s: float | None = None, seed: int = 0) -> dict[str, dict[str, Any]]:
    """Split-conformal and adaptive 90 % intervals of ``cal`` on ``scored`` in real time.

    Per series a ``ConformalPredictor(factory(), window_s, calibration=cal, adapt_rate=...,
    check_use="error")`` is fitted on the window ending at the first origin and ``update``-d
    at the calibration's cadence, every ``cal.step_s`` seconds (``max(1, round(step_s fs))``
    samples; origins as
    :func:`predictor.conformal.collect_residuals` places them, ``max_duration_s`` seconds of
    them from an offset drawn from ``numpy.random.default_rng(seed)``); at every origin its
    ``predict_interval`` is the adaptive interval, and ``cal``'s own interval around the same
    forecast the split-conformal one. Returns ``{"split": row, "adaptive": row}``; the adaptive
    row also holds ``factor``, the median over series of the learned factor at the last origin,
    per calibrated lead."""
    leads = np.asarray(cal.lead_times_s, dtype=np.float64)
    step_s = float(cal.step_s)
    rng = np.random.default_rng(seed)
    keys = ("p", "t", "s", "m", "lo", "hi")
    parts: dict[str, list[np.ndarray]] = {k: [] for k in (*keys, "i", "o")}
    factors, rates = [], []
    for i, (y, fs, start_s) in enumerate(scored):
        y = np.asarray(y, dtype=np.float64)
        fs = float(fs)
        window = int(round(window_s * fs))
        step = max(1, int(round(step_s * fs)))
        org = stepped_origins(y.size, fs, window, float(leads[-1]), step, start_s=start_s,
                              max_duration_s=max_duration_s, rng=rng, where=f"scored[{i}]")
        t_all = np.arange(y.size) / fs
        cp = ConformalPredictor(factory(), window_s=window_s, calibration=cal,
                                adapt_rate=adapt_rate, adapt_coverage=COVERAGE,
                                check_use="error")
        rows: dict[str, list[Any]] = {k: [] for k in keys}
        for j, o in enumerate(org):
            if j == 0:
                cp.fit(y[o - window + 1 : o + 1], fs)
            else:
                cp.update(y[int(org[j - 1]) + 1 : o + 1])
            lo, hi = cp.predict_interval(leads, COVERAGE)
            win = y[o - window + 1 : o + 1]
            rows["p"].append(cp.predict(leads))
            rows["t"].append(np.interp(t_all[o] + leads, t_all, y))
            rows["s"].append(window_spread(win))
            rows["m"].append(float(np.mean(win)))
            rows["lo"].append(lo)
            rows["hi"].append(hi)
        for k in keys:
            parts[k].append(np.asarray(rows[k], dtype=np.float64))
        parts["i"].append(np.full(org.size, i))
        parts["o"].append(org)
        factors.append(np.exp(cp.adaptive_.log_factor))
        rates.append(fs)
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    rs = ResidualSet(lead_times_s=leads, predictions=cat["p"], truth=cat["t"], spreads=cat["s"],
                     window_means=cat["m"], series_index=cat["i"], origins=cat["o"],
                     window_s=float(window_s), step_s=float(step_s), fs=tuple(rates),
                     base=base_description(factory()))
    split = _row(cal, rs)
    z = (rs.truth - rs.predictions) / _spreads(cal, rs)
    scores, _ = coverage_scores(rs.truth, cat["lo"], cat["hi"], rs.series_index, z, COVERAGE)
    adaptive = {**split, "coverage": {COVERAGE: scores},
                "factor": np.median(np.stack(factors), axis=0)}
    return {"split": split, "adaptive": adaptive}


def _shift_part(label: str, calibrated: str, used: str, channels: Sequence[str],
                cals: Mapping[tuple[str, str], ConformalCalibration],
                scored: Mapping[str, Sequence[Scored]], windows: Mapping[str, float],
                budget: Budget, progress: bool) -> dict[str, Any]:
    out: dict[str, Any] = {"label": label, "calibrated_on": calibrated, "used_on": used,
                           "channels": list(channels), "windows": dict(windows), "rows": {}}
    jobs = [(ch, b) for ch in channels for b in calibration_set()]
    for ch, base in bar(jobs, f"section 8 {label}", len(jobs), progress):
        got = adaptive_run(calibration_set()[base][0], windows[base], cals[(ch, base)],
                           scored[ch], max_duration_s=budget.calibration_shift_duration_s)
        for method, row in got.items():
            out["rows"][(ch, base, method)] = row
    return out


def shift_section(data: SeriesSet, validation: SeriesSet | None, budget: Budget, progress: bool,
                  part: Mapping[str, Any],
                  realtime: Mapping[tuple[str, str], tuple[ResidualSet, ConformalCalibration]],
                  measured: SeriesSet | None = None,
                  hakusan_part: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Adaptive intervals across seas (module docstring): ``parts``, one per shift measured
    (``rows[(channel, base, "split" | "adaptive")]``), and ``not_measured``, the shifts these
    records cannot give with the reason. ``realtime`` holds section 8's real-time calibration
    residuals per (channel, base) (their series are ``part``'s calibration records, in order);
    the calibration of a shift is made from the residuals of its condition's records."""
    dur = budget.calibration_shift_duration_s
    out: dict[str, Any] = {"adapt_rate": ADAPT_RATE, "duration_s": dur, "parts": [],
                           "not_measured": []}
    if "skipped" in part:
        out["not_measured"].append(f"synthetic seas and HAKUSAN: {part['skipped']}")
        return out
    assert validation is not None
    test, cal = section_records(data, validation, budget)
    for a, b in CALIBRATION_SHIFTS:
        rows_a = [i for i, r in enumerate(cal) if r[0] == a]
        test_b = [r for r in test if r[0] == b]
        if not rows_a or not test_b:
            given = sorted({r[0] for r in cal + test})
            out["not_measured"].append(
                f"{a} -> {b}: needs validation records of {a} and test records of {b}; these "
                f"records hold {', '.join(given)} only")
            continue
        cals = {}
        for ch in part["channels"]:
            for base in calibration_set():
                rc = realtime[(ch, base)][0]
                cals[(ch, base)] = calibration_from_residuals(
                    rc.subset(np.isin(rc.series_index, rows_a)))
        scored = {ch: [(data.get(r, ch), data.fs(r), None) for r in test_b]
                  for ch in part["channels"]}
        out["parts"].append(_shift_part(
            f"{a} -> {b}", ", ".join(record_label(cal[i]) for i in rows_a) + " (validation)",
            ", ".join(record_label(r) for r in test_b) + " (test)", part["channels"], cals,
            scored, part["windows"], budget, progress))
    if measured is None or hakusan_part is None or "skipped" in hakusan_part:
        reason = (hakusan_part or {}).get("skipped", "no HAKUSAN series were given")
        out["not_measured"].append(f"synthetic -> HAKUSAN: {reason}")
        return out
    rec = measured.records[0]
    fs = measured.fs(rec)
    channels = hakusan_part["channels"]
    try:  # the synthetic records sampled at HAKUSAN's rate, as a logger at that rate would
        calib = {ch: [(sample_at(validation.get(r, ch), validation.fs(r), fs), fs) for r in cal]
                 for ch in channels}
    except ValueError as exc:  # the synthetic rate is not a whole multiple of HAKUSAN's
        out["not_measured"].append(f"synthetic -> HAKUSAN: {exc}")
        return out
    step_s = next(iter(realtime.values()))[1].step_s  # section 8's real-time cadence
    cals = {}
    for ch in channels:
        for base, (factory, _) in calibration_set().items():
            rc = collect_residuals(factory(), [y for y, _ in calib[ch]], [f for _, f in calib[ch]],
                                   CALIBRATION_LEADS, window_s=hakusan_part["windows"][base],
                                   step_s=step_s, seed=0, max_duration_s=dur)
            cals[(ch, base)] = calibration_from_residuals(rc)
    half = measured.get(rec, channels[0]).size // 2
    scored = {ch: [(measured.get(rec, ch), fs, half / fs)] for ch in channels}
    out["parts"].append(_shift_part(
        "synthetic -> HAKUSAN", ", ".join(record_label(r) for r in cal)
        + f" (validation, sampled at {fs:g} Hz)", f"{record_label(rec)} second half",
        channels, cals, scored, hakusan_part["windows"], budget, progress))
    return out
