"""Section 7: the long-memory AR, per-lead shrinkage, and the best achievable linear predictor.

Every predictor runs as the environment runs it: fitted once, then ``update``-d every 0.5 s,
forecasting at every origin (the real-time mode of :func:`predictor.rolling_origin`), on the
window it asks for (``history_s``; the environment's 50 s otherwise). Skill is against the
mean of the environment's 50 s window at the same origins, the one reference of every row.

* Shrinkage weights (:func:`predictor.fit_shrinkage`, least squares per lead, clipped to
  [0, 1]) are fitted on the TRAIN realizations and scored on the TEST ones; on HAKUSAN they are
  fitted on the record's first half and scored on its second half (origins from the half on;
  their windows may reach back, which uses only past data).
* The shrunk rows are computed from the base run: ``m + w(L) (f - m)`` with ``m`` the mean of the
  base's window, exactly :class:`predictor.ShrunkPredictor`'s forecast (tested there).
* "bound": the optimal linear predictor with 60 s of memory from each scored record's own sample
  autocovariance (:mod:`predictor.benchmark.bound`), pooled over the records like the RMSEs.
* Intervals: a percentile bootstrap over blocks of :data:`BLOCK_S` seconds of consecutive origins
  (the origins, 0.5 s apart, are strongly correlated; blocks about one memory long are close to
  independent), :data:`N_BOOT` resamples, seed 0
  (:func:`predictor._lib.intervals.bootstrap_indices`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from predictor import ARPredictor, ShrunkPredictor, fit_shrinkage, preferred_window_s
from predictor._lib.intervals import bootstrap_indices
from predictor._lib.progress import bar
from predictor._lib.rolling_origin import rolling_origin
from predictor.benchmark.bound import optimal_linear_mse
from predictor.benchmark.series import SeriesSet, record_label
from predictor.benchmark.settings import (
    BOUND,
    BOUND_MEMORY_S,
    ENV_WINDOW_S,
    HAKUSAN_HISTORY_S,
    LONG_MEAN,
    SHRINK_LEADS,
    SHRUNK_BASES,
    SKILL_CHANNELS,
    SKILL_LEADS,
    Budget,
    longmem_set,
)
from predictor.benchmark.tuning import mean_reference_errors

__all__ = ["BLOCK_S", "N_BOOT", "STEP_S", "block_starts", "block_sums", "longmem_section",
           "method_names", "pooled_block_skill"]

#: Bootstrap unit: this many seconds of consecutive origins.
BLOCK_S = 60.0
N_BOOT = 1000
#: The environment's update interval [s].
STEP_S = 0.5
#: Leads [s] and CPU timing of the env's forecast request: 300 leads, 0.1 s apart.
TIMING_LEADS = np.arange(300) * 0.1


def method_names() -> list[str]:
    """The rows of section 7, in order (the reference, the 50 s window mean, is not a row)."""
    names: list[str] = []
    for name in longmem_set():
        names.append(name)
        if name in SHRUNK_BASES:
            names.append(f"shrunk {name}")
    return names + [LONG_MEAN, BOUND]


def _windows(cap_s: float) -> dict[str, float]:
    """The window [s] each section-7 predictor gets (its ``history_s``, at most ``cap_s``)."""
    out = {}
    for name, (factory, fixed) in longmem_set().items():
        out[name] = float(fixed) if fixed is not None else min(preferred_window_s(factory()),
                                                               cap_s)
    return out


def _origins(n: int, fs: float, window_s: float, start: int | None,
             duration_s: float | None) -> np.ndarray:
    step = max(1, int(round(STEP_S * fs)))
    first = int(round(window_s * fs)) - 1 if start is None else max(start,
                                                                    int(round(window_s * fs)) - 1)
    last = n - 1 - int(math.ceil(SKILL_LEADS[-1] * fs))
    if duration_s is not None:
        last = min(last, first + int(round(duration_s * fs)))
    if last < first:
        raise ValueError(f"a series of {n} samples at {fs:g} Hz is too short for a "
                         f"{window_s:g} s window and {SKILL_LEADS[-1]:g} s of lead")
    return np.arange(first, last + 1, step)


def block_starts(origins: np.ndarray, fs: float) -> np.ndarray:
    """Indices into ``origins`` (sample indices at ``fs``) where each bootstrap block of
    :data:`BLOCK_S` seconds of origins starts."""
    block = (origins - origins[0]) // max(1, int(round(BLOCK_S * fs)))
    return np.flatnonzero(np.r_[True, np.diff(block) != 0])


def block_sums(errors: np.ndarray, origins: np.ndarray, fs: float) -> np.ndarray:
    """Per-block sums of squared ``errors`` (``(origins, leads)`` -> ``(blocks, leads)``)."""
    return np.add.reduceat(errors * errors, block_starts(origins, fs), axis=0)


def _score_series(y: np.ndarray, fs: float, origins: np.ndarray, windows: dict[str, float],
                  weights: dict[str, tuple[float, ...]]) -> dict[str, np.ndarray]:
    """Per-block sums of squared errors ``(blocks, leads)`` of every row on one series, and the
    50 s window mean's under ``"reference"``."""
    leads = np.asarray(SKILL_LEADS)
    sums: dict[str, np.ndarray] = {}

    def add(name: str, err: np.ndarray) -> None:
        sums[name] = block_sums(err, origins, fs)

    for name, (factory, _) in longmem_set().items():
        r = rolling_origin(factory(), y, fs, windows[name], leads, origins=origins,
                           mode="update")
        add(name, r.errors)
        m = r.window_mean[:, None]
        if name in SHRUNK_BASES:
            w = ShrunkPredictor(factory(), SHRINK_LEADS, weights[name]).weight(leads)
            add(f"shrunk {name}", m + w * (r.predictions - m) - r.truth)
        if name == "AR":
            add(LONG_MEAN, m - r.truth)
    add("reference", mean_reference_errors(y, fs, origins, leads, ENV_WINDOW_S))
    return sums


def _bound_sums(y: np.ndarray, fs: float, origins: np.ndarray) -> np.ndarray:
    """Per-block sums of the bound's MSE; NaN when the series is too short to estimate it."""
    try:
        mse = optimal_linear_mse(y, fs, SKILL_LEADS, BOUND_MEMORY_S, ARPredictor().fit_rate_hz)
    except ValueError:
        mse = np.full(len(SKILL_LEADS), np.nan)
    starts = block_starts(origins, fs)
    counts = np.diff(np.r_[starts, origins.size])
    return counts[:, None] * mse[None, :]


def pooled_block_skill(sums: np.ndarray, reference: np.ndarray,
                       n_boot: int = N_BOOT, seed: int = 0,
                       mse: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Skill per lead from per-block sums of squared errors, and its bootstrap replicates
    ``(n_boot, leads)`` (the same block resamples for every row, ``seed``): ``1 - RMSE /
    RMSE(reference)``, or ``1 - MSE / MSE(reference)`` with ``mse``."""
    def skill(ratio: np.ndarray) -> np.ndarray:
        return 1.0 - (ratio if mse else np.sqrt(ratio))

    point = skill(sums.sum(axis=0) / reference.sum(axis=0))
    idx = bootstrap_indices(sums.shape[0], n_boot, seed)
    boot = skill(sums[idx].sum(axis=1) / reference[idx].sum(axis=1))
    return point, boot


def _part(label: str, scored: list[tuple[str, np.ndarray, float, np.ndarray, np.ndarray]],
          fitting: list[tuple[str, np.ndarray, float]], windows: dict[str, float],
          channels: Sequence[str], fit_duration_s: float | None, progress: bool,
          desc: str) -> dict[str, Any]:
    """Weights from ``fitting`` (record label, series, fs), skill on ``scored`` (record label,
    series, fs, origins, the series whose autocovariance gives the bound), per channel; the
    lists hold one entry per (record, channel) in ``channels`` order. ``record_sums[(record
    label, channel)]`` keeps each scored record's per-block sums of squared errors by row (the
    50 s window mean's under ``"reference"``), for skills of a subset of the records."""
    out: dict[str, Any] = {"label": label, "channels": list(channels), "windows": windows,
                           "skill": {}, "boot": {}, "weights": {}, "raw_weights": {},
                           "weight_origins": {}, "n_origins": {}, "n_blocks": {},
                           "record_sums": {},
                           "records": sorted({e[0] for e in scored}),
                           "fit_records": sorted({r for r, _, _ in fitting})}
    per_ch = len(channels)
    jobs = [(ch, base) for ch in channels for base in SHRUNK_BASES]
    for ch, base in bar(jobs, f"{desc}: shrinkage weights", len(jobs), progress):
        i = list(channels).index(ch)
        fit_items = fitting[i::per_ch]
        factory = longmem_set()[base][0]
        d = fit_shrinkage(factory(), [y for _, y, _ in fit_items], [f for _, _, f in fit_items],
                          SHRINK_LEADS, window_s=windows[base], step_s=STEP_S,
                          max_duration_s=fit_duration_s, seed=0, details=True)
        out["weights"][(ch, base)] = d["weights"]
        out["raw_weights"][(ch, base)] = d["raw_weights"]
        out["weight_origins"][(ch, base)] = d["n_origins"]
    for i, ch in enumerate(bar(list(channels), f"{desc}: skill", per_ch, progress)):
        sums: dict[str, list[np.ndarray]] = {}
        for rec, y, fs, org, y_bound in scored[i::per_ch]:
            w = {b: out["weights"][(ch, b)] for b in SHRUNK_BASES}
            one = {**_score_series(y, fs, org, windows, w), BOUND: _bound_sums(y_bound, fs, org)}
            out["record_sums"][(rec, ch)] = one
            for name, s in one.items():
                sums.setdefault(name, []).append(s)
        ref = np.concatenate(sums.pop("reference"))
        for name, parts in sums.items():
            point, boot = pooled_block_skill(np.concatenate(parts), ref)
            out["skill"][(ch, name)] = point
            out["boot"][(ch, name)] = boot
        out["n_origins"][ch] = int(sum(e[3].size for e in scored[i::per_ch]))
        out["n_blocks"][ch] = int(ref.shape[0])
    return out


def _synthetic_part(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    train = [r for r in data.records if r[1] in budget.train_realizations]
    test = [r for r in data.records if r[1] in budget.test_realizations]
    if not train or not test:
        return {"skipped": f"the series hold no {'train' if not train else 'test'} records "
                f"(train realizations {budget.train_realizations}, test "
                f"{budget.test_realizations}; records given: "
                f"{', '.join(record_label(r) for r in data.records)})"}
    durations = [data.series(r, ch).duration_s for r in train + test for ch in SKILL_CHANNELS]
    windows = _windows(min(durations) / 2.0)
    w_max = max(windows.values())
    fitting = [(record_label(r), data.get(r, ch), data.fs(r)) for r in train
               for ch in SKILL_CHANNELS]
    scored = []
    for r in test:
        for ch in SKILL_CHANNELS:
            y, fs = data.get(r, ch), data.fs(r)
            org = _origins(y.size, fs, w_max, None, budget.longmem_duration_s)
            scored.append((record_label(r), y, fs, org, y))
    realz = ", ".join(str(x) for x in budget.test_realizations)
    return _part(f"synthetic test split (realizations {realz})", scored, fitting, windows,
                 SKILL_CHANNELS, budget.shrink_fit_duration_s, progress, "section 7")


def _hakusan_part(measured: SeriesSet, progress: bool) -> dict[str, Any]:
    rec = measured.records[0]
    fs = measured.fs(rec)
    channels = ("roll", "pitch")
    n = measured.get(rec, channels[0]).size
    half = n // 2
    windows = _windows(min(HAKUSAN_HISTORY_S, half / fs / 2.0))
    label = record_label(rec)
    fitting = [(f"{label} first half", measured.get(rec, ch)[:half], fs) for ch in channels]
    scored = []
    for ch in channels:
        y = measured.get(rec, ch)
        org = _origins(y.size, fs, max(windows.values()), half, None)
        scored.append((f"{label} second half", y, fs, org, y[half:]))  # bound: scored half
    return _part(f"HAKUSAN second half (weights fitted on its first {half / fs:g} s)", scored,
                 fitting, windows, channels, None, progress, "section 7 HAKUSAN")


def _timing(data: SeriesSet, budget: Budget) -> dict[str, dict[str, float]]:
    """CPU ms of the AR's ``update`` (0.5 s of data) and of ``predict`` + first derivative at
    the env's 300 leads, on the first test record (else the first record), per channel; the same
    for the shrunk AR's forecast request."""
    test = [r for r in data.records if r[1] in budget.test_realizations] or list(data.records)
    rec = test[0]
    fs = data.fs(rec)
    step = max(1, int(round(STEP_S * fs)))
    out: dict[str, dict[str, float]] = {}
    for ch in SKILL_CHANNELS:
        y = data.get(rec, ch)
        p = ARPredictor()
        n_win = min(int(round(preferred_window_s(p) * fs)), y.size // 2)
        p.fit(y[:n_win], fs)
        shrunk = ShrunkPredictor(ARPredictor(), SHRINK_LEADS, [0.5] * len(SHRINK_LEADS))
        shrunk.fit(y[:n_win], fs)
        upd, pred, spred = [], [], []
        for k in range(min(budget.longmem_timing_updates, (y.size - n_win) // step)):
            new = y[n_win + k * step : n_win + (k + 1) * step]
            c0 = time.process_time()
            p.update(new)
            c1 = time.process_time()
            p.predict(TIMING_LEADS)
            p.predict(TIMING_LEADS, 1)
            c2 = time.process_time()
            shrunk.update(new)
            c3 = time.process_time()
            shrunk.predict(TIMING_LEADS)
            shrunk.predict(TIMING_LEADS, 1)
            c4 = time.process_time()
            upd.append(c1 - c0)
            pred.append(c2 - c1)
            spred.append(c4 - c3)
        u, q, s = (np.array(v) * 1e3 for v in (upd, pred, spred))
        out[ch] = {"n": int(u.size), "update_median": float(np.median(u)),
                   "update_mean": float(np.mean(u)), "update_max": float(np.max(u)),
                   "predict_median": float(np.median(q)),
                   "predict_p99": float(np.percentile(q, 99)),
                   "shrunk_predict_median": float(np.median(s)), "refits": int(p.n_refits_),
                   "order": int(p.order_), "window_s": n_win / fs}
    return out


def longmem_section(data: SeriesSet, budget: Budget, progress: bool,
                    measured: SeriesSet | None = None,
                    measured_skipped: str | None = None) -> dict[str, Any]:
    """Section 7's measurements: ``{"test": part, "hakusan": part, "timing": ...}``; a part is
    ``{"skipped": reason}`` when its records are missing."""
    res: dict[str, Any] = {"leads": np.asarray(SKILL_LEADS), "weight_leads": SHRINK_LEADS,
                           "methods": method_names(), "block_s": BLOCK_S, "n_boot": N_BOOT,
                           "step_s": STEP_S, "reference_window_s": ENV_WINDOW_S}
    res["test"] = _synthetic_part(data, budget, progress)
    res["hakusan"] = (_hakusan_part(measured, progress) if measured is not None
                      else {"skipped": measured_skipped or "no HAKUSAN series were given"})
    res["timing"] = _timing(data, budget)
    return res
