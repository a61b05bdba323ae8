"""The benchmark's measurements: one function per report section, returning plain dicts.

Every function takes a :class:`~predictor.benchmark.series.SeriesSet` (the synthetic records, or
the measured one for :func:`hakusan_section`) and a :class:`~predictor.benchmark.settings.Budget`;
none writes files or plots. Windows are 50 s unless said otherwise; errors are measured by
:func:`predictor.rolling_origin` on windows spread over each record
(:func:`predictor._lib.rolling_origin.spread_origins`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from predictor import ARPredictor, SineSummationPredictor, WindowMeanPredictor, rolling_origin
from predictor._lib.progress import bar
from predictor._lib.rolling_origin import spread_origins
from predictor.benchmark.series import RecordKey, SeriesSet, record_label
from predictor.benchmark.settings import (
    DOFS,
    SKILL_CHANNELS,
    SKILL_LEADS,
    WINDOWS_S,
    Budget,
    fast,
    paper,
    predictor_set,
)

__all__ = [
    "case_400",
    "fig11",
    "fit_vs_sines",
    "hakusan_section",
    "polish_section",
    "realtime_section",
    "sines_sweep",
    "skill_section",
    "table1",
    "timing_vs_sines",
]


def origins(n: int, fs: float, window_s: float, max_lead_s: float, k: int) -> np.ndarray:
    """``k`` origins spread over a series of ``n`` samples (window and lead in seconds)."""
    return spread_origins(n, int(round(window_s * fs)), int(math.ceil(max_lead_s * fs)), k)


def median(x: Any) -> float:
    """Median of ``x``; NaN for an empty input."""
    a = np.asarray(x, dtype=np.float64)
    return float(np.median(a)) if a.size else float("nan")


def timed(fn: Callable[[], Any]) -> tuple[float, float]:
    """Wall-clock and process CPU seconds of ``fn()``."""
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


# ------------------------------------------------------------------------------- 1 and 4
def sines_sweep(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Fig. 10 (fit RMSE vs n, four window lengths) and Figs. 12-13 (compute time vs n)."""
    return {**fit_vs_sines(data, budget, progress), **timing_vs_sines(data, budget, progress)}


def _heave_windows(data: SeriesSet, records: list[RecordKey], window_s: float,
                   k: int) -> list[tuple[np.ndarray, float]]:
    """The first ``k`` heave windows of ``window_s`` seconds spread over ``records``, each with
    its sample rate."""
    per_rec = max(1, math.ceil(k / len(records)))
    wins = []
    for rec in records:
        y, fs = data.get(rec, "heave"), data.fs(rec)
        for o in origins(y.size, fs, window_s, 0.0, per_rec):
            wins.append((y[o - int(round(window_s * fs)) + 1 : o + 1], fs))
    return wins[:k]


def fit_vs_sines(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Fig. 10: median nondimensional fit RMSE of the fast mode against the number of sines,
    heave of the low condition (uniform weights, ``recency_s=None``: the paper's objective)."""
    low = data.in_condition("low")
    wins = {w: _heave_windows(data, low, w, budget.fig10_windows) for w in WINDOWS_S}
    jobs = [(w, n) for w in WINDOWS_S for n in budget.fig10_sines]
    fit_nd: dict[float, dict[int, float]] = {}
    for w, n in bar(jobs, "Fig. 10 fast", len(jobs), progress):
        vals = [fast(n, recency_s=None).fit(y, fs).fit_rmse_ / np.max(np.abs(y))
                for y, fs in wins[w]]
        fit_nd.setdefault(w, {})[n] = median(vals)
    return {"windows_s": WINDOWS_S, "sines": budget.fig10_sines, "fit_nd_fast": fit_nd,
            "fig10_n_windows": len(wins[50.0])}


def _time_one(mode: str, n: int, y_all: np.ndarray, fs: float,
              orgs: np.ndarray) -> tuple[dict[str, float], float]:
    """Start-up and real-time times of ``mode`` with ``n`` sines on 50 s windows ending at
    ``orgs``: the timing row and the median nondimensional fit RMSE."""
    n_win, step = int(round(50.0 * fs)), int(round(0.5 * fs))
    starts, updates, nds = [], [], []
    for o in orgs:
        y = y_all[o - n_win + 1 : o + 1]
        p = fast(n) if mode == "fast" else paper(n, corrected=(mode == "paper corrected"))
        starts.append(timed(lambda p=p, y=y: p.fit(y, fs)))
        nds.append(p.fit_rmse_ / np.max(np.abs(y)))
        for j in range(3):  # three real-time steps of 0.5 s
            new = y_all[o + 1 + step * j : o + 1 + step * (j + 1)]
            updates.append(timed(lambda p=p, new=new: p.update(new)))
    st, up = np.array(starts), np.array(updates)
    row = {"startup_s": median(st[:, 0]), "update_s": median(up[:, 0]),
           "startup_cpu_s": median(st[:, 1]), "update_cpu_s": median(up[:, 1]),
           "n_windows": len(starts)}
    return row, median(nds)


def timing_vs_sines(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Figs. 12-13: start-up and real-time compute time against n, fast and paper mode, on
    moderate heave 50 s windows (and the paper mode's fit RMSE for Fig. 10 at 50 s)."""
    rec = data.first("moderate")
    y_all, fs = data.get(rec, "heave"), data.fs(rec)
    org = origins(y_all.size, fs, 50.0, 2.0, max(budget.timing_fast_windows, 2))
    timing: dict[str, dict[int, dict[str, float]]] = {
        "fast": {}, "paper": {}, "paper corrected": {}
    }
    modes = ["fast", "paper"] + (["paper corrected"] if budget.timing_corrected else [])
    jobs = [(m, n) for m in modes for n in budget.timing_sines]
    paper_fit_nd: dict[int, float] = {}
    for mode, n in bar(jobs, "Figs. 12-13 timing", len(jobs), progress):
        k = budget.timing_fast_windows if mode == "fast" else budget.timing_paper_windows
        timing[mode][n], nd = _time_one(mode, n, y_all, fs, org[:k])
        if mode == "paper":
            paper_fit_nd[n] = nd
    return {"timing": timing, "paper_fit_nd_50": paper_fit_nd,
            "timing_windows": {"fast": budget.timing_fast_windows,
                               "paper": budget.timing_paper_windows},
            "fs": fs}


def case_400(data: SeriesSet, budget: Budget) -> dict[str, Any]:
    """The paper's 400 s window, 15 sines, 20 s prediction (Zhao's MCA comparison)."""
    rec = data.first("moderate")
    y, fs = data.get(rec, "heave"), data.fs(rec)
    n_win = int(400 * fs)
    leads = np.arange(1, int(20 * fs) + 1) / fs
    res: dict[str, Any] = {}
    fast_t = []
    for o in origins(y.size, fs, 400.0, 20.0, 5):
        t0 = time.perf_counter()
        fast(15).fit(y[o - n_win + 1 : o + 1], fs).predict(leads)
        fast_t.append(time.perf_counter() - t0)
    res["fast_s"] = median(fast_t)
    res["fast_windows"] = len(fast_t)
    if budget.case400_paper:
        t0 = time.perf_counter()
        paper(15).fit(y[:n_win], fs).predict(leads)
        res["paper_s"] = time.perf_counter() - t0
    return res


# ------------------------------------------------------------------------------- 2
def fig11(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Prediction nondimensional RMSE over (0, L] against L, 10 sines, heave (low condition)."""
    low = data.in_condition("low")
    leads = np.round(np.arange(1, 201) * 0.1, 10)
    L = np.arange(1, 21, dtype=float)
    out: dict[str, Any] = {"L": L, "curves": {}, "n_windows": {}}
    jobs = [(w, "sine fast") for w in WINDOWS_S]
    if budget.paper_fig11_windows:
        jobs.append((50.0, "sine paper"))
    for w, name in bar(jobs, "Fig. 11", len(jobs), progress):
        k = budget.fig11_windows if name == "sine fast" else budget.paper_fig11_windows
        per_rec = max(1, math.ceil(k / len(low)))
        nd = []
        for rec in low:
            y, fs = data.get(rec, "heave"), data.fs(rec)
            p = fast(10) if name == "sine fast" else paper(10)
            r = rolling_origin(p, y, fs, w, leads, origins=origins(y.size, fs, w, 20.0, per_rec))
            nd.append(np.stack([r.interval_nondimensional_rmse(x) for x in L], axis=1))
        arr = np.concatenate(nd)[:k]
        out["curves"][(w, name)] = np.median(arr, axis=0)
        out["n_windows"][(w, name)] = arr.shape[0]
    return out


# ------------------------------------------------------------------------------- 3
TABLE_SINES = tuple(range(1, 11))
TABLE_HORIZON_S = 15.0


def _interval_errors(p: Any, y: np.ndarray, fs: float, orgs: np.ndarray, horizon: float,
                     window_s: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """Per origin: dimensional and nondimensional RMSE over the prediction interval."""
    leads = np.round(np.arange(1, int(horizon * 10) + 1) * 0.1, 10)
    r = rolling_origin(p, y, fs, window_s, leads, origins=orgs)
    return r.interval_rmse(horizon), r.interval_nondimensional_rmse(horizon)


def _one_window_best(y: np.ndarray, fs: float, mode: str) -> tuple[int, float, float]:
    """The paper's protocol: best n (1-10) on the record's first 50 s, chosen on that window:
    ``(n, RMSE, nondimensional RMSE)``."""
    o0 = np.array([int(50 * fs) - 1])
    best = None
    for n in TABLE_SINES:
        p = fast(n) if mode == "fast" else paper(n)
        dim, nd = _interval_errors(p, y, fs, o0, TABLE_HORIZON_S)
        if best is None or dim[0] < best[1]:
            best = (n, float(dim[0]), float(nd[0]))
    assert best is not None
    return best


def _many_windows(data: SeriesSet, dof: str, q: str, budget: Budget) -> dict[str, Any]:
    """Fast mode on windows from every record: per-window best n and the best fixed n, next to
    the window mean and AR on the same windows (nondimensional medians)."""
    dims, nds, ref_nd, ar_nd = [], [], [], []
    for rec in data.records:
        y, fs = data.get(rec, dof, q), data.fs(rec)
        org = origins(y.size, fs, 50.0, TABLE_HORIZON_S, budget.table_windows_per_record)
        d_n, nd_n = zip(
            *[_interval_errors(fast(n), y, fs, org, TABLE_HORIZON_S) for n in TABLE_SINES],
            strict=True,
        )
        dims.append(np.stack(d_n, axis=1))
        nds.append(np.stack(nd_n, axis=1))
        ref_nd.append(_interval_errors(WindowMeanPredictor(), y, fs, org, TABLE_HORIZON_S)[1])
        ar_nd.append(_interval_errors(ARPredictor(), y, fs, org, TABLE_HORIZON_S)[1])
    dim_a, nd_a = np.concatenate(dims), np.concatenate(nds)
    best_idx = np.argmin(dim_a, axis=1)
    rows_i = np.arange(dim_a.shape[0])
    counts = np.bincount(best_idx, minlength=len(TABLE_SINES))
    fixed = int(np.argmin(np.median(nd_a, axis=0)))
    return {
        "n_windows": int(dim_a.shape[0]),
        "mode_best_n": int(TABLE_SINES[int(np.argmax(counts))]),
        "median_best_dim": median(dim_a[rows_i, best_idx]),
        "median_best_nd": median(nd_a[rows_i, best_idx]),
        "fixed_n": int(TABLE_SINES[fixed]),
        "fixed_nd": median(nd_a[:, fixed]),
        "mean_nd": median(np.concatenate(ref_nd)),
        "ar_nd": median(np.concatenate(ar_nd)),
    }


def mirrored_pairs(data: SeriesSet, record: RecordKey,
                   threshold: float = 0.999) -> list[tuple[str, str, float]]:
    """DOF pairs whose displacements in ``record`` are the same series up to sign:
    ``(a, b, correlation)`` for ``|correlation| > threshold``."""
    out = []
    for i, a in enumerate(DOFS):
        for c in DOFS[i + 1 :]:
            r = float(np.corrcoef(data.get(record, a), data.get(record, c))[0, 1])
            if abs(r) > threshold:
                out.append((a, c, r))
    return out


def table1(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Best number of sines (1-10) and its 15 s prediction RMSE per DOF, two protocols."""
    paper_rec = data.first("low", 0)
    fs0 = data.fs(paper_rec)
    rows: dict[tuple[str, str], dict[str, Any]] = {}
    jobs = [(d, q) for q in ("acceleration", "displacement") for d in DOFS]
    for dof, q in bar(jobs, "Table I", len(jobs), progress):
        y0 = data.get(paper_rec, dof, q)
        row: dict[str, Any] = {
            f"one_{mode}": _one_window_best(y0, fs0, mode)
            for mode in (("fast", "paper") if budget.table_paper else ("fast",))
        }
        row["many"] = _many_windows(data, dof, q, budget)
        rows[(dof, q)] = row
    return {"rows": rows, "mirrored": mirrored_pairs(data, paper_rec),
            "paper_record": record_label(paper_rec), "horizon": TABLE_HORIZON_S}


# ------------------------------------------------------------------------------- 5
def _skill_counts(budget: Budget) -> dict[str, int]:
    """Window budgets of the slow predictors (the others use every record's windows)."""
    return {"sine paper": budget.skill_paper_windows,
            "sine paper (corrected guesses)": budget.skill_corrected_windows}


def _skill_one(data: SeriesSet, ch: str, name: str, budget: Budget) -> dict[str, Any]:
    """One predictor's errors on ``ch`` (and, for a slow predictor on a window budget, the fast
    mode's on exactly the same windows)."""
    preds = predictor_set()
    leads = np.array(SKILL_LEADS)
    k_total = _skill_counts(budget).get(name)
    if k_total is None:
        per_rec, use = budget.skill_windows_per_record, list(data.records)
    else:
        pick = np.unique(np.linspace(0, len(data.records) - 1, max(1, k_total)).astype(int))
        use = [data.records[i] for i in pick]
        per_rec = max(1, math.ceil(k_total / len(use)))
    errs, truth_dev, fast_errs = [], [], []
    for rec in use:
        y, fs = data.get(rec, ch), data.fs(rec)
        org = origins(y.size, fs, 50.0, leads[-1], per_rec)
        r = rolling_origin(preds[name](), y, fs, 50.0, leads, origins=org)
        errs.append(r.errors)
        truth_dev.append(r.window_mean[:, None] - r.truth)
        if k_total is not None:  # the fast mode on exactly these windows
            fast_errs.append(rolling_origin(preds["sine fast"](), y, fs, 50.0, leads,
                                            origins=org).errors)
    e, ref = np.concatenate(errs), np.concatenate(truth_dev)
    fe = np.concatenate(fast_errs)[:k_total] if k_total is not None else None
    if k_total is not None:
        e, ref = e[:k_total], ref[:k_total]
    return {"errors": e, "reference": ref, "fast_errors": fe}


def skill_section(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Skill against lead for every predictor and channel, on the same windows."""
    leads = np.array(SKILL_LEADS)
    counts = _skill_counts(budget)
    out: dict[str, Any] = {"leads": leads, "skill": {}, "rmse": {}, "n_windows": {},
                           "paper_vs_fast": {}}
    jobs = [(c, name) for c in SKILL_CHANNELS for name in predictor_set()
            if counts.get(name, 1) > 0]
    for ch, name in bar(jobs, "skill vs lead", len(jobs), progress):
        m = _skill_one(data, ch, name, budget)
        e = m["errors"]
        rm = np.sqrt(np.mean(e**2, axis=0))
        rref = np.sqrt(np.mean(m["reference"] ** 2, axis=0))
        out["rmse"][(ch, name)] = rm
        out["skill"][(ch, name)] = 1.0 - rm / rref
        out["n_windows"][(ch, name)] = int(e.shape[0])
        if m["fast_errors"] is not None:
            # median over windows of the per-window RMSE over leads 1-15 s
            sel = leads <= 15.0
            out["paper_vs_fast"][(ch, name)] = (
                median(np.sqrt(np.mean(m["fast_errors"][:, sel] ** 2, axis=1))),
                median(np.sqrt(np.mean(e[:, sel] ** 2, axis=1))),
            )
    return out


def _warm_vs_fresh(r: Any, y: np.ndarray, fs: float, org: np.ndarray,
                   name: str) -> tuple[np.ndarray, np.ndarray, int]:
    """Skill of the real-time run at every 10th origin and of fresh fits at the same origins."""
    leads = np.array(SKILL_LEADS)
    sub = org[::10]
    fresh = rolling_origin(predictor_set()[name](), y, fs, 50.0, leads, origins=sub)
    e = r.errors[::10]
    ref = r.window_mean[::10, None] - r.truth[::10]
    warm = 1.0 - np.sqrt(np.mean(e**2, 0)) / np.sqrt(np.mean(ref**2, 0))
    return warm, fresh.skill(), int(sub.size)


def _paper_update_ms(y: np.ndarray, fs: float, count: int) -> tuple[float, float, int]:
    """Paper mode's real-time step (warm-started BFGS with the reduced cap): median and mean ms
    over ``count`` updates of 0.5 s after a 50 s fit."""
    n_win, step = int(round(50.0 * fs)), int(round(0.5 * fs))
    p = paper(10).fit(y[:n_win], fs)
    ts = []
    for j in range(count):
        t0 = time.perf_counter()
        p.update(y[n_win + step * j : n_win + step * (j + 1)])
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)) * 1e3, float(np.mean(ts)) * 1e3, len(ts)


def realtime_section(data: SeriesSet, budget: Budget, progress: bool) -> dict[str, Any]:
    """Real-time operation: ``update`` every 0.5 s along one record per channel."""
    rec = data.first("moderate")
    fs = data.fs(rec)
    step = int(round(0.5 * fs))
    leads = np.array(SKILL_LEADS)
    n_upd = int(round(budget.realtime_duration_s / 0.5))
    out: dict[str, Any] = {"record": record_label(rec), "skill": {}, "update_ms": {},
                           "n_updates": {}, "full_fits": {}, "step": step, "fs": fs}
    names = ["sine fast", "AR", "window mean", "persistence"]
    jobs = [(c, n) for c in SKILL_CHANNELS for n in names]
    for ch, name in bar(jobs, "real-time updates", len(jobs), progress):
        y = data.get(rec, ch)
        first = int(50 * fs) - 1
        last = y.size - 1 - int(leads[-1] * fs)
        org = np.arange(first, min(last, first + step * n_upd) + 1, step)
        r = rolling_origin(predictor_set()[name](), y, fs, 50.0, leads, origins=org,
                           mode="update")
        out["skill"][(ch, name)] = r.skill()
        if name == "sine fast":  # fresh fits at every 10th origin: same record, same windows
            out.setdefault("warm_vs_fresh", {})[ch] = _warm_vs_fresh(r, y, fs, org, name)
        t = r.compute_time_s[1:] * 1e3
        out["update_ms"][(ch, name)] = (float(np.median(t)), float(np.mean(t)),
                                        float(np.percentile(t, 99)), float(np.max(t)),
                                        float(np.median(r.cpu_time_s[1:] * 1e3)))
        out["n_updates"][(ch, name)] = int(t.size)
    out["paper_update_ms"] = _paper_update_ms(data.get(rec, "heave"), fs,
                                              budget.paper_update_count)
    return out


def polish_section(data: SeriesSet, budget: Budget) -> dict[str, Any]:
    """Does the optional full-rate frequency polish measurably help?"""
    rec = data.first("moderate")
    y, fs = data.get(rec, "heave"), data.fs(rec)
    leads = np.array([2.0, 5.0, 10.0])
    org = origins(y.size, fs, 50.0, 10.0, budget.polish_windows)
    res: dict[str, Any] = {}
    for label, kw in (("fast", {}), ("fast + polish", {"polish": True})):
        r = rolling_origin(SineSummationPredictor(**kw), y, fs, 50.0, leads, origins=org)
        res[label] = {"skill": r.skill(), "fit_rmse": median(r.fit_rmse),
                      "ms": median(r.compute_time_s) * 1e3}
    res["n_windows"] = int(org.size)
    return res


# ------------------------------------------------------------------------------- 6
def hakusan_section(data: SeriesSet, budget: Budget, progress: bool,
                    window_s: float = 100.0) -> dict[str, Any]:
    """Every predictor on measured roll and pitch (HAKUSAN, the set's first record), windows
    every 5 s; the slow paper mode on ``budget.hakusan_paper_windows`` windows spread over it."""
    rec = data.records[0]
    fs = data.fs(rec)
    leads = np.array(SKILL_LEADS)
    out: dict[str, Any] = {"skill": {}, "n_windows": {}, "window_s": window_s, "fs": fs,
                           "fallbacks": 0, "source": ", ".join(data.sources())}
    preds = predictor_set()
    slow = {n for n in preds if n.startswith("sine paper")}
    if budget.hakusan_paper_windows == 0:
        preds = {k: v for k, v in preds.items() if k not in slow}
    jobs = [(c, n) for c in ("roll", "pitch") for n in preds]
    for ch, name in bar(jobs, "HAKUSAN", len(jobs), progress):
        y = data.get(rec, ch)
        if name in slow:
            org = origins(y.size, fs, window_s, leads[-1], budget.hakusan_paper_windows)
            r = rolling_origin(preds[name](), y, fs, window_s, leads, origins=org)
        else:
            r = rolling_origin(preds[name](), y, fs, window_s, leads, stride_s=5.0)
        out["skill"][(ch, name)] = r.skill()
        out["n_windows"][(ch, name)] = int(r.origins.size)
        out["fallbacks"] += r.fallbacks
    return out
