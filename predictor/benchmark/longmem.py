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
* The ``shrunk X, online`` rows: the weights ``ShrunkPredictor(X, ONLINE_SHRINK_LEADS,
  decaying_prior(ONLINE_SHRINK_LEADS, decay_s), online=True, prior_origins=n0)`` (``(decay_s,
  n0) = ONLINE_PRIORS[X]``) would use at each origin, the environment's configuration for
  records without a train split (settings), learned from the scored record's own matured
  forecasts from its first scored origin on, computed from the same base run
  (:func:`online_shrunk_forecast`; equal to the predictor's forecasts, tested).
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

from predictor import (
    ARPredictor,
    ShrunkPredictor,
    decaying_prior,
    fit_shrinkage,
    preferred_window_s,
)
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
    ONLINE_PRIORS,
    ONLINE_SHRINK_LEADS,
    ONLINE_SUFFIX,
    SHRINK_LEADS,
    SHRUNK_BASES,
    SKILL_CHANNELS,
    SKILL_LEADS,
    Budget,
    longmem_set,
)
from predictor.benchmark.tuning import mean_reference_errors

__all__ = ["BLOCK_S", "N_BOOT", "RUN_LEADS", "STEP_S", "block_starts", "block_sums",
           "longmem_section", "method_names", "online_shrunk_forecast", "online_weights",
           "pooled_block_skill", "scoring_origins", "section_forecasts", "sine_long_timing"]

#: Bootstrap unit: this many seconds of consecutive origins.
BLOCK_S = 60.0
N_BOOT = 1000
#: The environment's update interval [s].
STEP_S = 0.5
#: Leads [s] and CPU timing of the env's forecast request: 300 leads, 0.1 s apart.
TIMING_LEADS = np.arange(300) * 0.1
#: Leads [s] of every base run: the skill leads and the online weights' points.
RUN_LEADS = tuple(sorted(set(SKILL_LEADS) | set(ONLINE_SHRINK_LEADS)))


def method_names() -> list[str]:
    """The rows of section 7, in order (the reference, the 50 s window mean, is not a row)."""
    names: list[str] = []
    for name in longmem_set():
        names.append(name)
        if name in SHRUNK_BASES:
            names += [f"shrunk {name}", f"shrunk {name}{ONLINE_SUFFIX}"]
    return names + [LONG_MEAN, BOUND]


def online_weights(g: np.ndarray, dev: np.ndarray, origins: np.ndarray,
                   offsets: np.ndarray, prior: np.ndarray, prior_origins: float) -> np.ndarray:
    """The weights ``(origins, leads)`` an online :class:`predictor.ShrunkPredictor` uses at each
    origin of a real-time run, from that run's forecasts: ``g`` = forecast minus window mean at
    the weight points, ``dev`` = truth (the sample ``offsets`` after the origin) minus the window
    mean, ``origins`` increasing sample indices (the run's fit and updates). At origin ``k`` the
    pairs of the origins ``j < k`` whose target has arrived (``origins[j] + offset <=
    origins[k]``) have matured: ``w = (n w_ls + n0 w_prior) / (n + n0)`` with ``w_ls = sum g dev
    / sum g^2`` (the prior where ``sum g^2 = 0``), clipped to [0, 1] (the predictor's rule, no
    forgetting: the environment's ``online_memory_s=None``)."""
    o = np.asarray(origins, dtype=np.int64)
    num_c = np.cumsum(g * dev, axis=0)
    den_c = np.cumsum(g * g, axis=0)
    out = np.empty(g.shape)
    before = np.arange(o.size)
    for j, d in enumerate(np.asarray(offsets, dtype=np.int64)):
        n = np.minimum(np.searchsorted(o, o - d, side="right"), before)
        last = np.maximum(n - 1, 0)
        num = np.where(n > 0, num_c[last, j], 0.0)
        den = np.where(n > 0, den_c[last, j], 0.0)
        p = np.full(o.size, float(prior[j]))
        ls = np.divide(num, den, out=p.copy(), where=den > 0)
        total = n + prior_origins
        w = np.divide(n * ls + prior_origins * p, total, out=p.copy(), where=total > 0)
        out[:, j] = np.clip(w, 0.0, 1.0)
    return out


def online_shrunk_forecast(predictions: np.ndarray, window_mean: np.ndarray, y: np.ndarray,
                           fs: float, origins: np.ndarray, run_leads: Sequence[float],
                           leads: Sequence[float],
                           weight_leads: Sequence[float] = ONLINE_SHRINK_LEADS,
                           prior: Sequence[float] | None = None,
                           prior_origins: float = 20.0
                           ) -> tuple[np.ndarray, np.ndarray]:
    """``ShrunkPredictor(base, weight_leads, prior, online=True, prior_origins)``'s forecasts
    ``(origins, leads)`` along a real-time run of ``base`` on ``y`` (its ``predictions`` at
    ``run_leads``, which must hold ``weight_leads``, and its ``window_mean``), and the weights in
    use at each origin ``(origins, weight_leads)`` (:func:`online_weights`; the truth of a weight
    point is the nearest sample, as the predictor's). ``prior``: 1 at every point by default."""
    rl = [float(x) for x in run_leads]
    wl = np.asarray(weight_leads, dtype=np.float64)
    missing = [x for x in wl if float(x) not in rl]
    if missing:
        raise ValueError(f"online shrinkage: the run's leads lack the weight points {missing}")
    cols = [rl.index(float(x)) for x in wl]
    pri = np.ones(wl.size) if prior is None else np.asarray(prior, dtype=np.float64)
    o = np.asarray(origins, dtype=np.int64)
    m = np.asarray(window_mean)[:, None]
    offsets = np.rint(wl * fs).astype(np.int64)
    dev = y[np.minimum(o[:, None] + offsets[None, :], y.size - 1)] - m
    w = online_weights(predictions[:, cols] - m, dev, o, offsets, pri, float(prior_origins))
    out_leads = np.asarray(leads, dtype=np.float64)
    interp = np.array([np.interp(out_leads, wl, e) for e in np.eye(wl.size)])
    f = predictions[:, [rl.index(float(x)) for x in out_leads]]
    return m + (w @ interp) * (f - m), w


def _windows(cap_s: float) -> dict[str, float]:
    """The window [s] each section-7 predictor gets (its ``history_s``, at most ``cap_s``)."""
    out = {}
    for name, (factory, fixed) in longmem_set().items():
        out[name] = float(fixed) if fixed is not None else min(preferred_window_s(factory()),
                                                               cap_s)
    return out


def scoring_origins(n: int, fs: float, window_s: float, start: int | None,
                    duration_s: float | None) -> np.ndarray:
    """Section 7's origins on a series of ``n`` samples: every :data:`STEP_S` from the end of
    the first ``window_s`` window (or ``start``, if later) to the last that leaves the longest
    lead, at most ``duration_s`` seconds of them."""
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


def section_forecasts(y: np.ndarray, fs: float, origins: np.ndarray,
                      windows: dict[str, float], weights: dict[str, tuple[float, ...]]
                      ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Every row's real-time forecasts ``(origins, SKILL_LEADS)`` on the series ``y`` (what
    the predictors see), and the online rows' final weights at :data:`ONLINE_SHRINK_LEADS`
    (``{base: weights}``)."""
    leads = np.asarray(SKILL_LEADS)
    cols = [RUN_LEADS.index(float(x)) for x in leads]
    out: dict[str, np.ndarray] = {}
    final: dict[str, np.ndarray] = {}
    for name, (factory, _) in longmem_set().items():
        r = rolling_origin(factory(), y, fs, windows[name], RUN_LEADS, origins=origins,
                           mode="update")
        f = r.predictions[:, cols]
        out[name] = f
        m = r.window_mean[:, None]
        if name in SHRUNK_BASES:
            w = ShrunkPredictor(factory(), SHRINK_LEADS, weights[name]).weight(leads)
            out[f"shrunk {name}"] = m + w * (f - m)
            decay_s, n0 = ONLINE_PRIORS[name]
            out[f"shrunk {name}{ONLINE_SUFFIX}"], w_on = online_shrunk_forecast(
                r.predictions, r.window_mean, y, fs, origins, RUN_LEADS, leads,
                prior=decaying_prior(ONLINE_SHRINK_LEADS, decay_s), prior_origins=n0)
            final[name] = w_on[-1]
        if name == "AR":
            out[LONG_MEAN] = np.broadcast_to(m, f.shape)
    return out, final


def _score_series(y: np.ndarray, fs: float, origins: np.ndarray, windows: dict[str, float],
                  weights: dict[str, tuple[float, ...]]
                  ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Per-block sums of squared errors ``(blocks, leads)`` of every row on one series, and the
    50 s window mean's under ``"reference"``; the online rows' final weights."""
    leads = np.asarray(SKILL_LEADS)
    t_all = np.arange(y.size) / fs
    truth = np.interp(t_all[origins][:, None] + leads[None, :], t_all, y)
    forecasts, final = section_forecasts(y, fs, origins, windows, weights)
    sums = {name: block_sums(f - truth, origins, fs) for name, f in forecasts.items()}
    sums["reference"] = block_sums(mean_reference_errors(y, fs, origins, leads, ENV_WINDOW_S),
                                   origins, fs)
    return sums, final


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
                           "record_sums": {}, "online_weights": {},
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
            one, final = _score_series(y, fs, org, windows, w)
            one[BOUND] = _bound_sums(y_bound, fs, org)
            out["record_sums"][(rec, ch)] = one
            for base, w_end in final.items():
                out["online_weights"][(rec, ch, base)] = tuple(float(x) for x in w_end)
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
            org = scoring_origins(y.size, fs, w_max, None, budget.longmem_duration_s)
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
        org = scoring_origins(y.size, fs, max(windows.values()), half, None)
        scored.append((f"{label} second half", y, fs, org, y[half:]))  # bound: scored half
    return _part(f"HAKUSAN second half (weights fitted on its first {half / fs:g} s)", scored,
                 fitting, windows, channels, None, progress, "section 7 HAKUSAN")


def _timing(data: SeriesSet, budget: Budget) -> dict[str, dict[str, float]]:
    """CPU ms of the AR's ``update`` (0.5 s of data) and of its forecast request as the env
    makes it (values and first derivative at the env's 300 leads in one ``predict_many``), on
    the first test record (else the first record), per channel; the same for the shrunk AR's
    forecast request."""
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
            ARPredictor.predict_many([p], TIMING_LEADS, (0, 1))  # the env's request
            c2 = time.process_time()
            shrunk.update(new)
            c3 = time.process_time()
            ShrunkPredictor.predict_many([shrunk], TIMING_LEADS, (0, 1))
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


def sine_long_timing(data: SeriesSet, budget: Budget) -> dict[str, dict[str, float]]:
    """CPU ms of the long-window sine summation (``longmem_set()["sine long"]``, on its own
    history): its start-up fit, its ``update`` (0.5 s of data; every tenth is a full refit,
    ``refit_interval_s``) and its forecast request, on the first test record, per channel."""
    test = [r for r in data.records if r[1] in budget.test_realizations] or list(data.records)
    rec = test[0]
    fs = data.fs(rec)
    step = max(1, int(round(STEP_S * fs)))
    factory = longmem_set()["sine long"][0]
    out: dict[str, dict[str, float]] = {}
    for ch in SKILL_CHANNELS:
        y = data.get(rec, ch)
        p = factory()
        n_win = min(int(round(preferred_window_s(p) * fs)), y.size // 2)
        c0 = time.process_time()
        p.fit(y[:n_win], fs)
        fit_ms = (time.process_time() - c0) * 1e3
        upd, pred = [], []
        for k in range(min(budget.longmem_timing_updates, (y.size - n_win) // step)):
            c0 = time.process_time()
            p.update(y[n_win + k * step : n_win + (k + 1) * step])
            c1 = time.process_time()
            type(p).predict_many([p], TIMING_LEADS, (0, 1))  # the env's request
            upd.append(c1 - c0)
            pred.append(time.process_time() - c1)
        u, q = (np.array(v) * 1e3 for v in (upd, pred))
        out[ch] = {"n": int(u.size), "window_s": n_win / fs, "fit": fit_ms,
                   "update_median": float(np.median(u)), "update_mean": float(np.mean(u)),
                   "update_max": float(np.max(u)), "predict_median": float(np.median(q)),
                   "full_fits": int(p.n_full_fits_), "n_sines": int(p.n_sines_)}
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
    res["sine_long_timing"] = sine_long_timing(data, budget)
    return res
