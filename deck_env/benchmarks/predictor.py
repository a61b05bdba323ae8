"""Predictor benchmark (``scripts/benchmark_predictor.py`` -> ``docs/benchmarks/predictor.md``).

Reproduces, in kind, the paper's Section IV (``../shared/reference/sine-summation-paper.md``) on
the SCONE-like synthetic records of :func:`deck_env.motion.synthesize`, and measures where the
sine summation wins and loses against AR, the window mean and persistence
(``../shared/reference/ship-and-approach-facts.md``: benchmarks report skill, not RMSE alone):

1. Fig. 10: fit nondimensional RMSE against the number of sines (1-15), 50/75/100/125 s windows;
2. Fig. 11: prediction nondimensional RMSE over the prediction interval against its length
   (1-20 s), 10 sines;
3. Table I: six DOFs, 50 s window, 15 s horizon, best of 1-10 sines, on acceleration (as the
   paper) and displacement; the paper's protocol (one window) and medians over >= 100 windows;
4. Figs. 12-13: start-up and real-time compute time against the number of sines, paper mode
   and fast mode side by side, the speed-up, and the paper's 400 s / 15 sines / 20 s case;
5. skill ``1 - RMSE / RMSE(window mean)`` against lead (1-20 s) of every predictor on heave,
   roll, pitch and the deck-point height, including real-time (``update``) operation along a
   30-minute record with the env's 0.5 s schedule;
6. the same predictors on the measured HAKUSAN roll and pitch.

All numbers in the report come from one run; the verdicts are computed from them.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from predictor import (
    ARPredictor,
    PersistencePredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
    rolling_origin,
)
from predictor.evaluation import spread_origins

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
CONDITIONS = ("low", "moderate", "high")
SKILL_CHANNELS = ("heave", "roll", "pitch", "deck_z")
SKILL_LEADS = tuple(float(x) for x in range(1, 21))
FS = 20.0  # the SCONE records' rate (paper, Section IV)


# ------------------------------------------------------------------------------- settings
@dataclasses.dataclass(frozen=True)
class Budget:
    """How many windows/fits each section uses (``quick`` is the < 1 minute smoke run)."""

    conditions: tuple[str, ...]
    realizations: tuple[int, ...]
    fig10_windows: int
    fig10_sines: tuple[int, ...]
    fig11_windows: int
    paper_fig11_windows: int
    table_windows_per_record: int
    table_paper: bool
    timing_sines: tuple[int, ...]
    timing_fast_windows: int
    timing_paper_windows: int
    timing_corrected: bool
    case400_paper: bool
    skill_windows_per_record: int
    skill_paper_windows: int
    skill_corrected_windows: int
    realtime_duration_s: float
    paper_update_count: int
    polish_windows: int
    hakusan_paper_windows: int


FULL = Budget(
    conditions=CONDITIONS, realizations=(0, 1, 2, 3, 4),
    fig10_windows=30, fig10_sines=tuple(range(1, 16)), fig11_windows=50, paper_fig11_windows=8,
    table_windows_per_record=7, table_paper=True,
    timing_sines=(1, 2, 3, 4, 5, 6, 8, 10, 12, 15), timing_fast_windows=20,
    timing_paper_windows=2, timing_corrected=True, case400_paper=True,
    skill_windows_per_record=14, skill_paper_windows=12, skill_corrected_windows=12,
    realtime_duration_s=1800.0, paper_update_count=60, polish_windows=100,
    hakusan_paper_windows=8,
)
QUICK = Budget(
    conditions=("moderate",), realizations=(0, 1),
    fig10_windows=3, fig10_sines=(1, 5, 10, 15), fig11_windows=4, paper_fig11_windows=0,
    table_windows_per_record=2, table_paper=False,
    timing_sines=(1, 5, 10), timing_fast_windows=3, timing_paper_windows=1,
    timing_corrected=False, case400_paper=False,
    skill_windows_per_record=6, skill_paper_windows=1, skill_corrected_windows=0,
    realtime_duration_s=200.0, paper_update_count=3, polish_windows=5,
    hakusan_paper_windows=0,
)


def _progress(it: Iterable[Any], desc: str, total: int | None, enabled: bool) -> Iterable[Any]:
    if not enabled:
        return it
    from tqdm.auto import tqdm

    return tqdm(it, desc=desc, total=total, leave=False, disable=not sys.stderr.isatty())


def _paper(n: int, corrected: bool = False) -> SineSummationPredictor:
    """Paper mode with a fixed number of sines (the paper's Figs. 10-13 and Table I vary n)."""
    return SineSummationPredictor(
        n_sines=n, mode="paper", rmse_tol=0.0,
        paper_guess="corrected" if corrected else "as_written",
    )


def _fast(n: int = 10, **kw: Any) -> SineSummationPredictor:
    return SineSummationPredictor(n_sines=n, mode="fast", rmse_tol=0.0, **kw)


def predictor_set() -> dict[str, Callable[[], Any]]:
    """The predictors compared by skill (the env's names where they exist)."""
    return {
        "sine fast": lambda: SineSummationPredictor(),
        "sine paper": lambda: _paper(10),
        "sine paper (corrected guesses)": lambda: _paper(10, corrected=True),
        "AR": lambda: ARPredictor(),
        "window mean": lambda: WindowMeanPredictor(),
        "persistence": lambda: PersistencePredictor(),
    }


# ------------------------------------------------------------------------------- data
def _records(budget: Budget) -> list[Any]:
    from deck_env.motion import scone_like_set

    return scone_like_set(conditions=budget.conditions, realizations=budget.realizations,
                          progress=False)


def channel_series(record: Any, channel: str, quantity: str = "displacement") -> np.ndarray:
    """A DOF's series, or ``deck_z``: the deck height at the hull's touchdown point."""
    if channel == "deck_z":
        from deck_env.motion import get_hull

        hull = get_hull(record.metadata.hull or "ddg51")
        pm = record.point_motion(hull.touchdown_x, hull.touchdown_y)
        return {"displacement": pm.z, "velocity": pm.vz, "acceleration": pm.az}[quantity]
    return np.asarray(record.get(channel, quantity), dtype=np.float64)


def _origins(n: int, fs: float, window_s: float, max_lead_s: float, k: int) -> np.ndarray:
    return spread_origins(n, int(round(window_s * fs)), int(math.ceil(max_lead_s * fs)), k)


def _median(x: Any) -> float:
    a = np.asarray(x, dtype=np.float64)
    return float(np.median(a)) if a.size else float("nan")


def _timed(fn: Callable[[], Any]) -> tuple[float, float]:
    """Wall-clock and process CPU seconds of ``fn()``."""
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


# ------------------------------------------------------------------------------- 1 and 4
def sines_sweep(records: Sequence[Any], budget: Budget, progress: bool) -> dict[str, Any]:
    """Fig. 10 (fit RMSE vs n, four window lengths) and Figs. 12-13 (compute time vs n)."""
    low = [r for r in records if r.metadata.condition == "low"] or list(records)
    out: dict[str, Any] = {"windows_s": (50.0, 75.0, 100.0, 125.0), "sines": budget.fig10_sines}
    fit_nd: dict[float, dict[int, float]] = {}
    jobs = [(w, n) for w in out["windows_s"] for n in budget.fig10_sines]
    per_rec = max(1, math.ceil(budget.fig10_windows / len(low)))
    wins: dict[float, list[np.ndarray]] = {}
    for w in out["windows_s"]:
        wins[w] = []
        for rec in low:
            y = channel_series(rec, "heave")
            for o in _origins(y.size, rec.fs, w, 0.0, per_rec):
                wins[w].append(y[o - int(round(w * rec.fs)) + 1 : o + 1])
        wins[w] = wins[w][: budget.fig10_windows]
    for w, n in _progress(jobs, "Fig. 10 fast", len(jobs), progress):
        vals = []
        for y in wins[w]:
            p = _fast(n, recency_s=None).fit(y, FS)  # uniform weights: the paper's objective
            vals.append(p.fit_rmse_ / np.max(np.abs(y)))
        fit_nd.setdefault(w, {})[n] = _median(vals)
    out["fit_nd_fast"] = fit_nd
    out["fig10_n_windows"] = len(wins[50.0])

    # timing (and the paper's fit RMSE for Fig. 10 at 50 s) on moderate heave 50 s windows
    mod = [r for r in records if r.metadata.condition == "moderate"] or list(records)
    y_all = channel_series(mod[0], "heave")
    org = _origins(y_all.size, FS, 50.0, 2.0, max(budget.timing_fast_windows, 2))
    timing: dict[str, dict[int, dict[str, float]]] = {
        "fast": {}, "paper": {}, "paper corrected": {}
    }
    modes = ["fast", "paper"] + (["paper corrected"] if budget.timing_corrected else [])
    jobs2 = [(m, n) for m in modes for n in budget.timing_sines]
    paper_fit_nd: dict[int, float] = {}
    for mode, n in _progress(jobs2, "Figs. 12-13 timing", len(jobs2), progress):
        k = budget.timing_fast_windows if mode == "fast" else budget.timing_paper_windows
        starts, updates, nds = [], [], []
        for o in org[:k]:
            y = y_all[o - 999 : o + 1]
            p = _fast(n) if mode == "fast" else _paper(n, corrected=(mode == "paper corrected"))
            starts.append(_timed(lambda p=p, y=y: p.fit(y, FS)))
            nds.append(p.fit_rmse_ / np.max(np.abs(y)))
            for j in range(3):  # three real-time steps of 0.5 s (10 samples)
                new = y_all[o + 1 + 10 * j : o + 11 + 10 * j]
                updates.append(_timed(lambda p=p, new=new: p.update(new)))
        st, up = np.array(starts), np.array(updates)
        timing[mode][n] = {"startup_s": _median(st[:, 0]), "update_s": _median(up[:, 0]),
                           "startup_cpu_s": _median(st[:, 1]), "update_cpu_s": _median(up[:, 1]),
                           "n_windows": len(starts)}
        if mode == "paper":
            paper_fit_nd[n] = _median(nds)
    out["timing"] = timing
    out["paper_fit_nd_50"] = paper_fit_nd
    out["timing_windows"] = {"fast": budget.timing_fast_windows,
                             "paper": budget.timing_paper_windows}
    return out


def case_400(records: Sequence[Any], budget: Budget) -> dict[str, Any]:
    """The paper's 400 s window, 15 sines, 20 s prediction (Zhao's MCA comparison)."""
    rec = [r for r in records if r.metadata.condition == "moderate"][0]
    y = channel_series(rec, "heave")
    n_win = int(400 * FS)
    leads = np.arange(1, int(20 * FS) + 1) / FS
    res: dict[str, Any] = {}
    fast_t = []
    for o in _origins(y.size, FS, 400.0, 20.0, 5):
        t0 = time.perf_counter()
        _fast(15).fit(y[o - n_win + 1 : o + 1], FS).predict(leads)
        fast_t.append(time.perf_counter() - t0)
    res["fast_s"] = _median(fast_t)
    res["fast_windows"] = len(fast_t)
    if budget.case400_paper:
        t0 = time.perf_counter()
        _paper(15).fit(y[:n_win], FS).predict(leads)
        res["paper_s"] = time.perf_counter() - t0
    return res


# ------------------------------------------------------------------------------- 2
def fig11(records: Sequence[Any], budget: Budget, progress: bool) -> dict[str, Any]:
    """Prediction nondimensional RMSE over (0, L] against L, 10 sines, heave (low condition)."""
    low = [r for r in records if r.metadata.condition == "low"] or list(records)
    leads = np.round(np.arange(1, 201) * 0.1, 10)
    L = np.arange(1, 21, dtype=float)
    out: dict[str, Any] = {"L": L, "curves": {}, "n_windows": {}}
    jobs = [(w, "sine fast") for w in (50.0, 75.0, 100.0, 125.0)]
    if budget.paper_fig11_windows:
        jobs.append((50.0, "sine paper"))
    for w, name in _progress(jobs, "Fig. 11", len(jobs), progress):
        k = budget.fig11_windows if name == "sine fast" else budget.paper_fig11_windows
        per_rec = max(1, math.ceil(k / len(low)))
        nd = []
        for rec in low:
            y = channel_series(rec, "heave")
            p = _fast(10) if name == "sine fast" else _paper(10)
            r = rolling_origin(p, y, FS, w, leads, origins=_origins(y.size, FS, w, 20.0, per_rec))
            nd.append(np.stack([r.interval_nondimensional_rmse(x) for x in L], axis=1))
        arr = np.concatenate(nd)[:k]
        out["curves"][(w, name)] = np.median(arr, axis=0)
        out["n_windows"][(w, name)] = arr.shape[0]
    return out


# ------------------------------------------------------------------------------- 3
def _interval_errors(p: Any, y: np.ndarray, origins: np.ndarray, horizon: float,
                     window_s: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    leads = np.round(np.arange(1, int(horizon * 10) + 1) * 0.1, 10)
    r = rolling_origin(p, y, FS, window_s, leads, origins=origins)
    return r.interval_rmse(horizon), r.interval_nondimensional_rmse(horizon)


def table1(records: Sequence[Any], budget: Budget, progress: bool) -> dict[str, Any]:
    """Best number of sines (1-10) and its 15 s prediction RMSE per DOF, two protocols."""
    horizon = 15.0
    sines = tuple(range(1, 11))
    paper_rec = next((r for r in records if r.metadata.condition == "low"
                      and r.metadata.realization == 0), records[0])
    rows: dict[tuple[str, str], dict[str, Any]] = {}
    jobs = [(d, q) for q in ("acceleration", "displacement") for d in DOFS]
    for dof, q in _progress(jobs, "Table I", len(jobs), progress):
        row: dict[str, Any] = {}
        # the paper's protocol: one window (the record's first 50 s), best n
        y0 = channel_series(paper_rec, dof, q)
        o0 = np.array([int(50 * FS) - 1])
        for mode in ("fast", "paper") if budget.table_paper else ("fast",):
            best = None
            for n in sines:
                p = _fast(n) if mode == "fast" else _paper(n)
                dim, nd = _interval_errors(p, y0, o0, horizon)
                if best is None or dim[0] < best[1]:
                    best = (n, float(dim[0]), float(nd[0]))
            row[f"one_{mode}"] = best
        # many windows from all records (fast mode): per-window best n, and the best fixed n
        dims, nds = [], []
        ref_nd, ar_nd = [], []
        for rec in records:
            y = channel_series(rec, dof, q)
            org = _origins(y.size, FS, 50.0, horizon, budget.table_windows_per_record)
            d_n, nd_n = zip(
                *[_interval_errors(_fast(n), y, org, horizon) for n in sines], strict=True
            )
            dims.append(np.stack(d_n, axis=1))
            nds.append(np.stack(nd_n, axis=1))
            ref_nd.append(_interval_errors(WindowMeanPredictor(), y, org, horizon)[1])
            ar_nd.append(_interval_errors(ARPredictor(), y, org, horizon)[1])
        dim_a, nd_a = np.concatenate(dims), np.concatenate(nds)
        best_idx = np.argmin(dim_a, axis=1)
        rows_i = np.arange(dim_a.shape[0])
        counts = np.bincount(best_idx, minlength=len(sines))
        fixed = int(np.argmin(np.median(nd_a, axis=0)))
        row["many"] = {
            "n_windows": int(dim_a.shape[0]),
            "mode_best_n": int(sines[int(np.argmax(counts))]),
            "median_best_dim": _median(dim_a[rows_i, best_idx]),
            "median_best_nd": _median(nd_a[rows_i, best_idx]),
            "fixed_n": int(sines[fixed]),
            "fixed_nd": _median(nd_a[:, fixed]),
            "mean_nd": _median(np.concatenate(ref_nd)),
            "ar_nd": _median(np.concatenate(ar_nd)),
        }
        rows[(dof, q)] = row
    mirrored = []
    for i, a in enumerate(DOFS):
        for c in DOFS[i + 1 :]:
            r = float(np.corrcoef(channel_series(paper_rec, a), channel_series(paper_rec, c))[0, 1])
            if abs(r) > 0.999:
                mirrored.append((a, c, r))
    return {"rows": rows, "mirrored": mirrored, "paper_record": f"{paper_rec.metadata.condition} r"
            f"{paper_rec.metadata.realization}", "horizon": horizon}


# ------------------------------------------------------------------------------- 5
def skill_section(records: Sequence[Any], budget: Budget, progress: bool) -> dict[str, Any]:
    """Skill against lead for every predictor and channel, on the same windows."""
    leads = np.array(SKILL_LEADS)
    preds = predictor_set()
    counts = {
        "sine paper": budget.skill_paper_windows,
        "sine paper (corrected guesses)": budget.skill_corrected_windows,
    }
    out: dict[str, Any] = {"leads": leads, "skill": {}, "rmse": {}, "n_windows": {},
                           "paper_vs_fast": {}}
    jobs = [(c, name) for c in SKILL_CHANNELS for name in preds if counts.get(name, 1) > 0]
    for ch, name in _progress(jobs, "skill vs lead", len(jobs), progress):
        k_total = counts.get(name)
        errs, truth_dev = [], []
        fast_errs = []
        if k_total is None:
            per_rec = budget.skill_windows_per_record
            use = list(records)
        else:
            pick = np.unique(np.linspace(0, len(records) - 1, max(1, k_total)).astype(int))
            use = [records[i] for i in pick]
            per_rec = max(1, math.ceil(k_total / len(use)))
        for rec in use:
            y = channel_series(rec, ch)
            org = _origins(y.size, FS, 50.0, leads[-1], per_rec)
            r = rolling_origin(preds[name](), y, FS, 50.0, leads, origins=org)
            errs.append(r.errors)
            truth_dev.append(r.window_mean[:, None] - r.truth)
            if k_total is not None:  # the fast mode on exactly these windows
                fast_errs.append(rolling_origin(preds["sine fast"](), y, FS, 50.0, leads,
                                                origins=org).errors)
        e = np.concatenate(errs)
        ref = np.concatenate(truth_dev)
        if k_total is not None:
            e, ref = e[:k_total], ref[:k_total]
        rm = np.sqrt(np.mean(e**2, axis=0))
        rref = np.sqrt(np.mean(ref**2, axis=0))
        out["rmse"][(ch, name)] = rm
        out["skill"][(ch, name)] = 1.0 - rm / rref
        out["n_windows"][(ch, name)] = int(e.shape[0])
        if k_total is not None:
            fe = np.concatenate(fast_errs)[:k_total]
            # median over windows of the per-window RMSE over leads 1-15 s
            sel = leads <= 15.0
            out["paper_vs_fast"][(ch, name)] = (
                _median(np.sqrt(np.mean(fe[:, sel] ** 2, axis=1))),
                _median(np.sqrt(np.mean(e[:, sel] ** 2, axis=1))),
            )
    return out


def realtime_section(records: Sequence[Any], budget: Budget, progress: bool) -> dict[str, Any]:
    """Real-time operation: ``update`` every 0.5 s (10 samples) along one record per channel."""
    rec = next((r for r in records if r.metadata.condition == "moderate"), records[0])
    leads = np.array(SKILL_LEADS)
    n_upd = int(round(budget.realtime_duration_s / 0.5))
    out: dict[str, Any] = {"record": f"{rec.metadata.condition} r{rec.metadata.realization}",
                           "skill": {}, "update_ms": {}, "n_updates": {}, "full_fits": {}}
    names = ["sine fast", "AR", "window mean", "persistence"]
    jobs = [(c, n) for c in SKILL_CHANNELS for n in names]
    for ch, name in _progress(jobs, "real-time updates", len(jobs), progress):
        y = channel_series(rec, ch)
        first = int(50 * FS) - 1
        last = y.size - 1 - int(leads[-1] * FS)
        org = np.arange(first, min(last, first + 10 * n_upd) + 1, 10)
        p = predictor_set()[name]()
        r = rolling_origin(p, y, FS, 50.0, leads, origins=org, mode="update")
        out["skill"][(ch, name)] = r.skill()
        if name == "sine fast":  # fresh fits at every 10th origin: same record, same windows
            sub = org[::10]
            fresh = rolling_origin(predictor_set()[name](), y, FS, 50.0, leads, origins=sub)
            e = r.errors[::10]
            ref = r.window_mean[::10, None] - r.truth[::10]
            warm = 1.0 - np.sqrt(np.mean(e**2, 0)) / np.sqrt(np.mean(ref**2, 0))
            out.setdefault("warm_vs_fresh", {})[ch] = (warm, fresh.skill(), int(sub.size))
        t = r.compute_time_s[1:] * 1e3
        out["update_ms"][(ch, name)] = (float(np.median(t)), float(np.mean(t)),
                                        float(np.percentile(t, 99)), float(np.max(t)),
                                        float(np.median(r.cpu_time_s[1:] * 1e3)))
        out["n_updates"][(ch, name)] = int(t.size)
    # paper mode's real-time step (warm-started BFGS with the reduced cap), fewer updates
    y = channel_series(rec, "heave")
    p = _paper(10).fit(y[:1000], FS)
    ts = []
    for j in range(budget.paper_update_count):
        t0 = time.perf_counter()
        p.update(y[1000 + 10 * j : 1010 + 10 * j])
        ts.append(time.perf_counter() - t0)
    out["paper_update_ms"] = (float(np.median(ts)) * 1e3, float(np.mean(ts)) * 1e3, len(ts))
    return out


def polish_section(records: Sequence[Any], budget: Budget) -> dict[str, Any]:
    """Does the optional full-rate frequency polish measurably help?"""
    rec = next((r for r in records if r.metadata.condition == "moderate"), records[0])
    y = channel_series(rec, "heave")
    leads = np.array([2.0, 5.0, 10.0])
    org = _origins(y.size, FS, 50.0, 10.0, budget.polish_windows)
    res = {}
    for label, kw in (("fast", {}), ("fast + polish", {"polish": True})):
        r = rolling_origin(SineSummationPredictor(**kw), y, FS, 50.0, leads, origins=org)
        res[label] = {"skill": r.skill(), "fit_rmse": _median(r.fit_rmse),
                      "ms": _median(r.compute_time_s) * 1e3}
    res["n_windows"] = int(org.size)
    return res


# ------------------------------------------------------------------------------- 6
def hakusan_section(budget: Budget, progress: bool, window_s: float = 100.0) -> dict[str, Any]:
    """Every predictor on the measured HAKUSAN roll and pitch (1 Hz); the slow paper mode on
    ``budget.hakusan_paper_windows`` windows spread over the record."""
    from deck_env.motion import load_hakusan

    path = Path(__file__).resolve().parents[3] / "shared" / "data" / "hakusan" / "hakusan.csv"
    if not path.exists():
        return {"missing": str(path)}
    rec = load_hakusan(path)
    leads = np.array(SKILL_LEADS)
    out: dict[str, Any] = {"skill": {}, "n_windows": {}, "window_s": window_s, "fs": rec.fs}
    preds = predictor_set()
    paper = {n for n in preds if n.startswith("sine paper")}
    if budget.hakusan_paper_windows == 0:
        preds = {k: v for k, v in preds.items() if k not in paper}
    jobs = [(c, n) for c in ("roll", "pitch") for n in preds]
    for ch, name in _progress(jobs, "HAKUSAN", len(jobs), progress):
        y = channel_series(rec, ch)
        if name in paper:
            org = _origins(y.size, rec.fs, window_s, leads[-1], budget.hakusan_paper_windows)
            r = rolling_origin(preds[name](), y, rec.fs, window_s, leads, origins=org)
        else:
            r = rolling_origin(preds[name](), y, rec.fs, window_s, leads, stride_s=5.0)
        out["skill"][(ch, name)] = r.skill()
        out["n_windows"][(ch, name)] = int(r.origins.size)
        out["fallbacks"] = out.get("fallbacks", 0) + r.fallbacks
    return out


# ------------------------------------------------------------------------------- plots
def _plots(res: dict[str, Any], fig_dir: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir.mkdir(parents=True, exist_ok=True)
    names: list[str] = []

    def save(fig: Any, name: str) -> None:
        fd, tmp = tempfile.mkstemp(suffix=".png", dir=fig_dir)
        os.close(fd)
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        plt.close(fig)
        os.replace(tmp, fig_dir / name)
        names.append(name)

    sw = res["sweep"]
    fig, ax = plt.subplots(figsize=(6, 4))
    for w in sw["windows_s"]:
        d = sw["fit_nd_fast"][w]
        ax.plot(list(d), list(d.values()), marker="o", label=f"fast, {w:g} s")
    if sw["paper_fit_nd_50"]:
        d = sw["paper_fit_nd_50"]
        ax.plot(list(d), list(d.values()), "k--s", label="paper (as written), 50 s")
    ax.set(xlabel="number of sines", ylabel="fit RMSE / max|window|",
           title="Fig. 10 in kind: heave, low condition")
    ax.legend(fontsize=8)
    save(fig, "fig10_fit_rmse_vs_sines.png")

    f11 = res["fig11"]
    fig, ax = plt.subplots(figsize=(6, 4))
    for (w, name), c in f11["curves"].items():
        ax.plot(f11["L"], c, "--" if "paper" in name else "-", label=f"{name}, {w:g} s")
    ax.set(xlabel="prediction interval [s]", ylabel="prediction RMSE / max|window|",
           title="Fig. 11 in kind: heave, 10 sines")
    ax.legend(fontsize=8)
    save(fig, "fig11_pred_rmse_vs_interval.png")

    tm = sw["timing"]
    fig, axs = plt.subplots(1, 3, figsize=(13, 3.8))
    for mode, st in (("fast", "-o"), ("paper", "--s"), ("paper corrected", ":^")):
        d = tm.get(mode) or {}
        if not d:
            continue
        ns = list(d)
        axs[0].semilogy(ns, [d[n]["startup_s"] * 1e3 for n in ns], st, label=mode)
        axs[1].semilogy(ns, [d[n]["update_s"] * 1e3 for n in ns], st, label=mode)
    for mode, st in (("paper", "--s"), ("paper corrected", ":^")):
        d = tm.get(mode) or {}
        ns = [n for n in d if n in tm["fast"]]
        if ns:
            axs[2].semilogy(ns, [d[n]["startup_s"] / tm["fast"][n]["startup_s"] for n in ns], st,
                            label=f"start-up, {mode} / fast")
            axs[2].semilogy(ns, [d[n]["update_s"] / tm["fast"][n]["update_s"] for n in ns],
                            st.replace("s", "x").replace("^", "v"),
                            label=f"real-time, {mode} / fast")
    axs[0].set(xlabel="number of sines", ylabel="ms", title="Fig. 12: start-up, 50 s window")
    axs[1].set(xlabel="number of sines", ylabel="ms", title="Fig. 13: real-time step (0.5 s)")
    axs[2].set(xlabel="number of sines", ylabel="ratio", title="speed-up of the fast mode")
    axs[2].axhline(50, color="grey", lw=0.8)
    for a in axs:
        a.legend(fontsize=7)
    save(fig, "fig12_13_timing.png")

    sk = res["skill"]
    fig, axs = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    for ax, ch in zip(axs.flat, SKILL_CHANNELS, strict=True):
        for (c, name), s in sk["skill"].items():
            if c == ch:
                ax.plot(sk["leads"], s, marker=".", label=f"{name} ({sk['n_windows'][(c, name)]})")
        rt = res["realtime"]["skill"].get((ch, "sine fast"))
        if rt is not None:
            ax.plot(sk["leads"], rt, "k:", label="sine fast, real-time updates")
        ax.axhline(0, color="grey", lw=0.8)
        ax.set(title=ch, ylabel="skill vs window mean", ylim=(-1.5, 1.05))
        ax.legend(fontsize=6)
    for ax in axs[-1]:
        ax.set_xlabel("lead [s]")
    save(fig, "skill_vs_lead.png")

    hk = res["hakusan"]
    if "skill" in hk:
        fig, axs = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
        for ax, ch in zip(axs, ("roll", "pitch"), strict=True):
            for (c, name), s in hk["skill"].items():
                if c == ch:
                    ax.plot(SKILL_LEADS, s, marker=".", label=name)
            ax.axhline(0, color="grey", lw=0.8)
            ax.set(title=f"HAKUSAN {ch} (measured, 1 Hz)", xlabel="lead [s]", ylim=(-1.5, 1.05))
            ax.legend(fontsize=7)
        axs[0].set_ylabel("skill vs window mean")
        save(fig, "hakusan_skill.png")
    return names


# ------------------------------------------------------------------------------- report
def _f(x: Any, nd: int = 3) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not np.isfinite(v):
        return "n/a"
    return f"{v:.{nd}f}"


def _machine() -> dict[str, str]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy

    return {"cpu": cpu, "cores": str(os.cpu_count()), "python": platform.python_version(),
            "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "library default"),
            "numpy": np.__version__, "scipy": scipy.__version__,
            "platform": platform.platform()}


def _first_below(leads: np.ndarray, s: np.ndarray, level: float = 0.0) -> float | None:
    idx = np.flatnonzero(s < level)
    return float(leads[idx[0]]) if idx.size else None


def verdicts(res: dict[str, Any]) -> list[str]:
    """Plain statements computed from the measured numbers."""
    out: list[str] = []
    sk = res["skill"]
    leads = sk["leads"]
    n_full = max(sk["n_windows"].values())
    full = sorted({n for (c, n), k in sk["n_windows"].items() if k == n_full})
    for ch in SKILL_CHANNELS:
        avail = [n for n in full if (ch, n) in sk["skill"] and n != "window mean"]
        for lo, hi in ((1, 4), (5, 9), (10, 14), (15, 20)):
            sel = (leads >= lo) & (leads <= hi)
            means = {n: float(np.mean(sk["skill"][(ch, n)][sel])) for n in avail}
            best = max(means, key=means.get)
            others = ", ".join(f"{n} {v:+.2f}" for n, v in sorted(means.items()) if n != best)
            if means[best] <= 0:
                out.append(f"{ch}, {lo}-{hi} s: nothing beats the window mean (best {best} "
                           f"{means[best]:+.2f}; {others}).")
            else:
                out.append(f"{ch}, {lo}-{hi} s: {best} wins (mean skill {means[best]:+.2f}; "
                           f"{others}).")
        s = sk["skill"].get((ch, "sine fast"))
        if s is not None:
            x = _first_below(leads, s)
            out.append(f"{ch}: sine fast is worse than the window mean from "
                       + (f"{x:g} s on." if x is not None else "no lead up to 20 s."))
    pairs = [(ch, x) for ch in SKILL_CHANNELS for x in range(leads.size)
             if (ch, "AR") in sk["skill"] and (ch, "sine fast") in sk["skill"]]
    ar_wins = sum(sk["skill"][(ch, "AR")][x] > sk["skill"][(ch, "sine fast")][x] for ch, x in pairs)
    out.append(f"AR beats sine fast at {ar_wins} of {len(pairs)} (channel, lead) points "
               f"({n_full} windows per channel).")
    for (ch, name), (fast_m, paper_m) in sk["paper_vs_fast"].items():
        rel = "lower than" if fast_m < paper_m else "HIGHER than"
        out.append(f"{ch}: on the same {sk['n_windows'][(ch, name)]} windows the fast mode's "
                   f"median RMSE over 1-15 s ({fast_m:.3g}) is {rel} {name}'s ({paper_m:.3g}).")
    for ch, (warm, fresh, k) in res["realtime"].get("warm_vs_fresh", {}).items():
        d = warm - fresh
        out.append(f"{ch}: sine fast in real time (warm-started updates) minus fresh fits on the "
                   f"same {k} windows, skill at 1/5/10 s: {d[0]:+.2f} / {d[4]:+.2f} / "
                   f"{d[9]:+.2f}.")
    hk = res.get("hakusan", {})
    if "skill" in hk:
        for ch in ("roll", "pitch"):
            names = [n for (c, n) in hk["skill"] if c == ch and n != "window mean"]
            for lo, hi in ((1, 5), (10, 20)):
                m = {n: float(np.mean(hk["skill"][(ch, n)][lo - 1 : hi])) for n in names}
                best = max(m, key=m.get)
                out.append(f"HAKUSAN {ch}, {lo}-{hi} s: best {best} ({m[best]:+.2f}); sine fast "
                           f"{m.get('sine fast', float('nan')):+.2f}, AR "
                           f"{m.get('AR', float('nan')):+.2f}.")
    return out


def targets(res: dict[str, Any]) -> list[tuple[str, str, str]]:
    """The issue's targets, each with the measured value and met / not met."""
    tm = res["sweep"]["timing"]
    rows = []
    f10 = tm["fast"].get(10)
    p10 = tm["paper"].get(10)
    if f10:
        ms = f10["startup_s"] * 1e3
        cpu = f10["startup_cpu_s"] * 1e3
        rows.append(("fast start-up, 50 s at 20 Hz, 10 sines, < 10 ms",
                     f"{ms:.2f} ms wall, {cpu:.2f} ms CPU (medians)",
                     "met" if ms < 10 else "NOT met (wall clock)" if cpu < 10 else "NOT met"))
    if f10 and p10:
        ratio = p10["startup_s"] / f10["startup_s"]
        rows.append(("start-up >= 50x faster than paper mode (as written)", f"{ratio:.0f}x",
                     "met" if ratio >= 50 else "NOT met"))
        pc = tm.get("paper corrected", {}).get(10)
        if pc:
            r2 = pc["startup_s"] / f10["startup_s"]
            rows.append(("... and than paper mode with corrected guesses", f"{r2:.0f}x",
                         "met" if r2 >= 50 else "NOT met"))
    rt = res["realtime"]["update_ms"]
    med = [v[0] for (c, n), v in rt.items() if n == "sine fast"]
    mean = [v[1] for (c, n), v in rt.items() if n == "sine fast"]
    cpu = [v[4] for (c, n), v in rt.items() if n == "sine fast"]
    if med:
        rows.append(("fast real-time update < 2 ms (0.5 s of new data, along a record)",
                     f"median {max(med):.2f} ms wall ({max(cpu):.2f} ms CPU), mean "
                     f"{max(mean):.2f} ms wall, worst channel (the mean includes the full refits "
                     "that the RMSE trigger starts)",
                     "met (median)" if max(med) < 2 else "NOT met"))
    pv = res["skill"]["paper_vs_fast"]
    lit = [(f, p) for (c, n), (f, p) in pv.items() if n == "sine paper"]
    if lit:
        ok = all(f <= p for f, p in lit)
        rows.append(("fast forecast error no worse than paper mode (median over windows)",
                     "; ".join(f"{c}: {f:.3g} vs {p:.3g}" for (c, n), (f, p) in pv.items()
                               if n == "sine paper"), "met" if ok else "NOT met"))
    return rows


def render(res: dict[str, Any], figs: Sequence[str], fig_rel: str) -> str:
    m = res["machine"]
    b: Budget = res["budget"]
    L: list[str] = []
    L.append("# Predictor benchmark")
    L.append("")
    L.append("Generated by `scripts/benchmark_predictor.py` (`deck-landing benchmark-predictor`; "
             "logic in `deck_env/benchmarks/predictor.py`). Do not edit by hand: re-run it.")
    L.append("")
    L.append(f"- date (UTC): {res['date']}; run time {res['run_time_s']:.0f} s; "
             f"{'QUICK smoke run' if res['quick'] else 'full run'}")
    L.append(f"- machine: {m['cpu']}, {m['cores']} cores; Python {m['python']}, numpy "
             f"{m['numpy']}, scipy {m['scipy']}; {m['platform']}; OpenBLAS threads: "
             f"{m['blas_threads']} (multi-threaded BLAS on small matrices is much slower when "
             "the cores are shared)")
    L.append(f"- load average at start / end: {res['load_start']} / {res['load_end']} "
             "(timings were taken while other work shared the cores whenever the load exceeds "
             "1; wall-clock times then overstate single-core cost)")
    L.append(f"- records: SCONE-like synthetic (`deck_env.motion.synthesize`), conditions "
             f"{', '.join(b.conditions)}, realizations {', '.join(map(str, b.realizations))}, "
             "30 min at 20 Hz; units m, deg (SI, where the paper used ft)")
    L.append("- `sine paper` = `SineSummationPredictor(mode=\"paper\", n_sines=10, rmse_tol=0)`: "
             "eq. (7)-(12) literally (eq. 8-9 as written); `sine paper (corrected guesses)` is the "
             "same with `paper_guess=\"corrected\"`; `sine fast` = the default "
             "`SineSummationPredictor()` (the env's `\"sine\"`).")
    L.append("")

    L.append("## Targets")
    L.append("")
    L.append("| target | measured | |")
    L.append("|---|---|---|")
    for t, v, ok in targets(res):
        L.append(f"| {t} | {v} | {ok} |")
    L.append("")

    L.append("## Where each method wins and loses (computed from the numbers below)")
    L.append("")
    for s in verdicts(res):
        L.append(f"- {s}")
    L.append("")

    sw = res["sweep"]
    L.append("## 1. Fit RMSE against the number of sines (paper Fig. 10)")
    L.append("")
    L.append(f"Heave, low condition, median over {sw['fig10_n_windows']} windows per length "
             "(fast mode with uniform weights, `recency_s=None`, the paper's objective); paper "
             "mode (as written) at 50 s on the timing windows "
             f"({sw['timing_windows']['paper']} per point). Nondimensional = fit RMSE / "
             "max|window|.")
    L.append("")
    ws = sw["windows_s"]
    L.append("| sines | " + " | ".join(f"fast {w:g} s" for w in ws) + " | paper 50 s |")
    L.append("|---|" + "---|" * (len(ws) + 1))
    for n in sw["sines"]:
        pv = sw["paper_fit_nd_50"].get(n)
        L.append(f"| {n} | " + " | ".join(_f(sw["fit_nd_fast"][w][n]) for w in ws)
                 + f" | {_f(pv) if pv is not None else ''} |")
    L.append("")
    L.append(f"![Fig. 10]({fig_rel}/fig10_fit_rmse_vs_sines.png)")
    L.append("")

    f11 = res["fig11"]
    L.append("## 2. Prediction RMSE against the prediction interval (paper Fig. 11)")
    L.append("")
    L.append("Heave, low condition, 10 sines; RMSE over the whole interval (0, L] divided by "
             "max|window|, median over windows (count in brackets).")
    L.append("")
    keys = list(f11["curves"])
    L.append("| L [s] | " + " | ".join(f"{n} {w:g} s ({f11['n_windows'][(w, n)]})"
                                      for w, n in keys) + " |")
    L.append("|---|" + "---|" * len(keys))
    for i, x in enumerate(f11["L"]):
        if x in (1, 2, 5, 10, 15, 20):
            L.append(f"| {x:g} | " + " | ".join(_f(f11["curves"][k][i]) for k in keys) + " |")
    L.append("")
    L.append(f"![Fig. 11]({fig_rel}/fig11_pred_rmse_vs_interval.png)")
    L.append("")

    t1 = res["table1"]
    L.append("## 3. Minimum prediction RMSE per DOF (paper Table I)")
    L.append("")
    L.append(f"50 s window, {t1['horizon']:g} s prediction interval, best of 1-10 sines. "
             f"'One window': the paper's protocol, the first 50 s of record {t1['paper_record']} "
             "(best n chosen on that window itself, as the paper did). 'Many windows': fast mode "
             "on windows from every record: median of each window's best (an oracle choice, "
             "like the paper's), the most frequent best n, and the best *fixed* n (chosen by the "
             "median) with its median, next to the window mean's and AR's medians on the same "
             "windows. Units: m/s^2, deg/s^2 (acceleration), m, deg (displacement).")
    L.append("")
    L.append("| DOF | quantity | one window: paper n / RMSE / nd | one window: fast n / RMSE / nd "
             "| many: windows | many: best-n median nd (mode n) | many: fixed n / nd "
             "| window mean nd | AR nd |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for (dof, q), row in t1["rows"].items():
        po = row.get("one_paper")
        fo = row["one_fast"]
        mn = row["many"]
        pcell = f"{po[0]} / {po[1]:.4g} / {po[2]:.3f}" if po else "(not run)"
        L.append(f"| {dof} | {q} | {pcell} | {fo[0]} / {fo[1]:.4g} / {fo[2]:.3f} | "
                 f"{mn['n_windows']} | {mn['median_best_nd']:.3f} ({mn['mode_best_n']}) | "
                 f"{mn['fixed_n']} / {mn['fixed_nd']:.3f} | {mn['mean_nd']:.3f} | "
                 f"{mn['ar_nd']:.3f} |")
    L.append("")
    L.append("The paper reports nondimensional RMSE 0.34-0.57 across the six DOFs (acceleration, "
             "one window, best n <= 6).")
    for a, c, r in t1.get("mirrored", []):
        L.append("")
        L.append(f"Note: in these synthetic records {a} and {c} are the same series up to sign "
                 f"(correlation {r:+.4f}), so their rows coincide.")
    L.append("")

    L.append("## 4. Compute time (paper Figs. 12-13)")
    L.append("")
    tm = sw["timing"]
    L.append(f"Moderate heave, 50 s windows at 20 Hz; medians over {sw['timing_windows']['fast']} "
             f"(fast) and {sw['timing_windows']['paper']} (paper) windows; real-time = one "
             "`update` with 0.5 s (10 samples) of new data (median of 3 per window). The paper "
             "reports 0.88 s for its 50 s start-up example (i7-4790, Python).")
    L.append("")
    modes = [mo for mo in ("fast", "paper", "paper corrected") if tm.get(mo)]
    head = " | ".join(f"{mo} start-up [ms] | {mo} real-time [ms]" for mo in modes)
    L.append("Wall-clock medians; the fast mode's CPU-time medians are in brackets.")
    L.append("")
    L.append(f"| sines | {head} | speed-up start-up | speed-up real-time |")
    L.append("|---|" + "---|---|" * len(modes) + "---|---|")
    for n in tm["fast"]:
        cells = []
        for mo in modes:
            d = tm[mo].get(n)
            if d is None:
                cells += ["", ""]
            elif mo == "fast":
                cells += [f"{d['startup_s'] * 1e3:.2f} ({d['startup_cpu_s'] * 1e3:.2f})",
                          f"{d['update_s'] * 1e3:.2f} ({d['update_cpu_s'] * 1e3:.2f})"]
            else:
                cells += [_f(d["startup_s"] * 1e3, 1), _f(d["update_s"] * 1e3, 1)]
        p = tm["paper"].get(n)
        f = tm["fast"][n]
        su = _f(p["startup_s"] / f["startup_s"], 0) if p else ""
        ru = _f(p["update_s"] / f["update_s"], 0) if p else ""
        L.append(f"| {n} | " + " | ".join(cells) + f" | {su}x | {ru}x |")
    L.append("")
    c4 = res["case400"]
    L.append(f"Paper's 400 s window / 15 sines / 20 s prediction (fit + forecast): fast mode "
             f"{c4['fast_s'] * 1e3:.1f} ms (median of {c4['fast_windows']} windows)"
             + (f"; paper mode {c4['paper_s']:.2f} s (one window)" if "paper_s" in c4 else
                "; paper mode not run in this (quick) run")
             + ". The paper reports 4.39 s; Zhao's MCA 40.9 s, AR 53.4 s.")
    L.append("")
    L.append(f"![Figs. 12-13]({fig_rel}/fig12_13_timing.png)")
    L.append("")

    rt = res["realtime"]
    L.append("### Real-time operation along a record")
    L.append("")
    L.append(f"`update` every 0.5 s (10 samples at 20 Hz) along record {rt['record']}, as the env "
             "does; times per update in ms.")
    L.append("")
    L.append("| channel | predictor | updates | median | mean | p99 | max | median CPU |")
    L.append("|---|---|---|---|---|---|---|---|")
    for (ch, name), v in rt["update_ms"].items():
        L.append(f"| {ch} | {name} | {rt['n_updates'][(ch, name)]} | {v[0]:.3f} | {v[1]:.3f} | "
                 f"{v[2]:.3f} | {v[3]:.3f} | {v[4]:.3f} |")
    pu = rt["paper_update_ms"]
    L.append("")
    L.append(f"Paper mode real-time step (10 sines, warm-started BFGS capped at 10 iterations): "
             f"median {pu[0]:.1f} ms, mean {pu[1]:.1f} ms over {pu[2]} updates.")
    L.append("")
    po = res["polish"]
    L.append("### Optional full-rate frequency polish")
    L.append("")
    L.append(f"Moderate heave, {po['n_windows']} windows: skill at 2 / 5 / 10 s, median fit RMSE, "
             "median start-up time.")
    L.append("")
    L.append("| variant | skill 2 s | skill 5 s | skill 10 s | fit RMSE | ms |")
    L.append("|---|---|---|---|---|---|")
    for label in ("fast", "fast + polish"):
        d = po[label]
        L.append(f"| {label} | {d['skill'][0]:+.3f} | {d['skill'][1]:+.3f} | "
                 f"{d['skill'][2]:+.3f} | {d['fit_rmse']:.4f} | {d['ms']:.2f} |")
    gain = po["fast + polish"]["skill"] - po["fast"]["skill"]
    L.append("")
    L.append(f"Polish changes skill by {', '.join(f'{g:+.3f}' for g in gain)} at 2/5/10 s; it "
             "stays off by default" + (" (it does not measurably help)." if np.max(gain) < 0.02
                                       else " (cost/benefit: see the table)."))
    L.append("")

    sk = res["skill"]
    L.append("## 5. Skill against lead time")
    L.append("")
    L.append("Skill = 1 - RMSE / RMSE(window mean) at each lead, RMSE over windows (count in "
             "brackets) spread over all records; 50 s windows. 0 = no better than the window "
             "mean, negative = worse. `deck_z` is the deck height at the hull's touchdown point "
             "(x = -60 m).")
    L.append("")
    show = [1, 2, 5, 10, 15, 20]
    idx = [int(np.flatnonzero(sk["leads"] == x)[0]) for x in show]
    L.append("| channel | predictor (windows) | " + " | ".join(f"{x} s" for x in show) + " |")
    L.append("|---|---|" + "---|" * len(show))
    for (ch, name), s in sk["skill"].items():
        L.append(f"| {ch} | {name} ({sk['n_windows'][(ch, name)]}) | "
                 + " | ".join(f"{s[i]:+.2f}" for i in idx) + " |")
    for (ch, name), s in rt["skill"].items():
        if name in ("sine fast", "AR"):
            L.append(f"| {ch} | {name}, real-time updates ({rt['n_updates'][(ch, name)] + 1}) | "
                     + " | ".join(f"{s[i]:+.2f}" for i in idx) + " |")
    L.append("")
    L.append(f"![skill]({fig_rel}/skill_vs_lead.png)")
    L.append("")

    hk = res["hakusan"]
    L.append("## 6. HAKUSAN (measured roll and pitch)")
    L.append("")
    if "skill" in hk:
        L.append(f"`../shared/data/hakusan/hakusan.csv` via `deck_env.motion.load_hakusan`, "
                 f"{hk['fs']:g} Hz, {hk['window_s']:g} s windows every 5 s (the slow paper mode: "
                 "windows spread over the record); skill against the window mean. Fallbacks to "
                 f"the window mean: {hk.get('fallbacks', 0)}.")
        L.append("")
        L.append("| channel | predictor (windows) | " + " | ".join(f"{x} s" for x in show) + " |")
        L.append("|---|---|" + "---|" * len(show))
        for (ch, name), s in hk["skill"].items():
            L.append(f"| {ch} | {name} ({hk['n_windows'][(ch, name)]}) | "
                     + " | ".join(f"{s[x - 1]:+.2f}" for x in show) + " |")
        L.append("")
        L.append(f"![HAKUSAN]({fig_rel}/hakusan_skill.png)")
    else:
        L.append(f"Not run: {hk.get('missing')} not found.")
    L.append("")
    return "\n".join(L) + "\n"


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".md", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


def run(quick: bool = False, output_dir: str | os.PathLike[str] = "docs/benchmarks",
        progress: bool = True) -> dict[str, Any]:
    """Run every section and write ``<output_dir>/predictor.md`` and its PNGs."""
    t0 = time.perf_counter()
    budget = QUICK if quick else FULL
    load_start = " ".join(f"{x:.2f}" for x in os.getloadavg())
    records = _records(budget)
    res: dict[str, Any] = {"quick": quick, "budget": budget, "machine": _machine(),
                           "load_start": load_start,
                           "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M")}
    sections: list[tuple[str, Callable[[], Any]]] = [
        ("sweep", lambda: sines_sweep(records, budget, progress)),
        ("case400", lambda: case_400(records, budget)),
        ("fig11", lambda: fig11(records, budget, progress)),
        ("table1", lambda: table1(records, budget, progress)),
        ("skill", lambda: skill_section(records, budget, progress)),
        ("realtime", lambda: realtime_section(records, budget, progress)),
        ("polish", lambda: polish_section(records, budget)),
        ("hakusan", lambda: hakusan_section(budget, progress)),
    ]
    for name, fn in _progress(sections, "predictor benchmark", len(sections), progress):
        res[name] = fn()
    out_dir = Path(output_dir)
    figs = _plots(res, out_dir / "predictor")
    res["load_end"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    res["run_time_s"] = time.perf_counter() - t0
    _write_atomic(out_dir / "predictor.md", render(res, figs, "predictor"))
    return res
