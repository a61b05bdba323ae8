"""Measure how much a sine threshold agent's result depends on the OpenBLAS kernel.

For each core type (default ``Haswell`` and ``Nehalem``) a subprocess runs with
``OPENBLAS_CORETYPE`` set, one BLAS thread (:func:`predictor._lib.blas.single_threaded_blas`) and
its own empty forecast cache (so every forecast table and shrinkage weight is computed under that
kernel): it evaluates ``threshold_agent(predictor, "DeckLanding-v0")`` with the predictor in
the loop (``--predictor``: ``sine``, the default, or ``sine-long``) on the test split and saves
its episodes and the test records' forecast tables. The parent compares the two runs: expected
cost and unsafe rate with their intervals, the paired cost difference, the share of episodes
whose outcomes differ, and the forecast tables' differences. It writes
``docs/benchmarks/blas.md`` (``sine``; ``blas-sine-long.md`` for ``sine-long``; generated, never
edit by hand) and prints progress to stderr.

Usage: ``python scripts/blas_stability.py [--predictor sine-long] [--episodes N]
[--core-types Haswell Nehalem]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "benchmarks" / "blas.md"
ENV_ID = "DeckLanding-v0"
#: decision-level thresholds of a forecast difference [m]: below ROUNDING it is floating-point
#: noise carried through the fit; above BRANCH a fit took another path (a different sine set).
ROUNDING_M = 1e-6
BRANCH_M = 1e-3


def log(msg: str) -> None:
    print(f"[blas_stability {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


# -------------------------------------------------------------------------------- worker
def _shrinkage_weights(cache_dir: Path) -> dict:
    """The shrinkage weights in a forecast cache (its JSON files with a ``weights`` field), by
    file name (the name holds the key's digest, the same under every kernel)."""
    found = {}
    for f in sorted(cache_dir.glob("*.json")):
        try:
            stored = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        if isinstance(stored, dict) and "weights" in stored:
            found[f.name] = stored["weights"]
    return found


#: The predictors this script compares (the env's names) and each one's report.
PREDICTORS = ("sine", "sine-long")


def report_path(predictor: str) -> Path:
    """``docs/benchmarks/blas.md`` for ``sine``, ``blas-<predictor>.md`` otherwise."""
    return OUT if predictor == "sine" else OUT.with_name(f"blas-{predictor}.md")


def worker(core_type: str, cache_dir: str, n_episodes: int, result: Path,
           predictor: str = "sine") -> int:
    """One run under the kernel the environment forced (this process's numpy loads it)."""
    import numpy as np

    from agents.evaluation import EnvCache, evaluate
    from agents.thresholds import threshold_agent
    from predictor._lib.blas import blas_info, single_threaded_blas

    t0 = time.perf_counter()
    kwargs = {"predictor": predictor, "cache_dir": cache_dir}
    with single_threaded_blas():
        info = blas_info()
        log(f"{core_type}: BLAS {info['vendor']} {info['version']} kernel {info['core_type']} "
            f"({info['threads']} thread(s)); cache {cache_dir}")
        with EnvCache() as envs:
            env = envs.get(kwargs, ENV_ID)
            n_rec = len(env.unwrapped.records)
            tables, weights = {}, {}
            for i in range(n_rec):  # the cold part: shrinkage weights and forecast tables
                ts = time.perf_counter()
                fc = env.unwrapped.scenario(i).forecasts
                for name, arr in fc.arrays().items():
                    tables[f"{i}/{name}"] = np.asarray(arr)
                weights.update(_shrinkage_weights(Path(cache_dir)))  # before any eviction
                log(f"{core_type}: record {i + 1}/{n_rec} forecast tables in "
                    f"{time.perf_counter() - ts:.0f} s")
            t_tables = time.perf_counter() - t0
            te = time.perf_counter()
            res = evaluate(threshold_agent(predictor, ENV_ID), kwargs, n_episodes=n_episodes,
                           progress=False, envs=envs)
            t_eval = time.perf_counter() - te
            log(f"{core_type}: {n_episodes} episodes in {t_eval:.0f} s")
    np.savez(result.with_suffix(".npz"), **tables)
    records = env.unwrapped.records  # the test records as synthesised under this kernel
    np.savez(result.with_name("motion.npz"),
             **{f"{i}/{d}": np.asarray(r.displacement(d), float)
                for i, r in enumerate(records) for d in ("heave", "roll", "pitch")})
    out = {
        "fingerprints": [r.fingerprint() for r in records],
        "weights": weights,
        "decision_dt": float(env.unwrapped.config.decision_dt),
        "core_type_requested": core_type,
        "predictor": predictor,
        "blas": info,
        "summary": {k: v.to_dict() for k, v in res.summary.items()},
        "episodes": [e.to_dict() for e in res.episodes],
        "seconds_tables": t_tables,
        "seconds_episodes": t_eval,
    }
    result.write_text(json.dumps(out))
    return 0


# -------------------------------------------------------------------------------- parent
def run_all(core_types: list[str], n_episodes: int,
            predictor: str = "sine") -> tuple[list[dict], list[dict]]:
    """Start one worker per core type (concurrently: each uses one BLAS thread) and wait."""
    procs, tmps = [], []
    for ct in core_types:
        tmp = tempfile.TemporaryDirectory(prefix=f"blas_{ct}_")
        tmps.append(tmp)
        cache = Path(tmp.name) / "cache"
        cache.mkdir()
        # the results outlive the run (a failed report can be rewritten with --from-results)
        result = Path(tempfile.mkdtemp(prefix=f"blas_result_{ct}_")) / "result.json"
        env = dict(os.environ, OPENBLAS_CORETYPE=ct)
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", ct, "--cache", str(cache),
               "--result", str(result), "--episodes", str(n_episodes),
               "--predictor", predictor]
        log(f"starting {ct} (OPENBLAS_CORETYPE={ct}), cache {cache}")
        procs.append((ct, subprocess.Popen(cmd, env=env, cwd=ROOT), result))
    for ct, p, result in procs:
        rc = p.wait()
        if rc != 0:
            raise SystemExit(f"worker {ct} failed with exit code {rc}")
        log(f"{ct} done: results in {result}")
    for tmp in tmps:
        tmp.cleanup()
    return load_results([result for _, _, result in procs])


def load_results(paths: list[Path]) -> tuple[list[dict], list[dict]]:
    import numpy as np

    runs = []
    for result in paths:
        runs.append(json.loads(Path(result).read_text()))
        with np.load(Path(result).with_suffix(".npz")) as z:
            runs[-1]["tables"] = {k: z[k] for k in z.files}
        with np.load(Path(result).with_name("motion.npz")) as z:
            runs[-1]["motion"] = {k: z[k] for k in z.files}
    return runs, [r["blas"] for r in runs]


def table_diffs(a: dict, b: dict) -> list[dict]:
    """Per table name: max |a - b|, scale, and the share of decision times (rows) whose
    difference exceeds the rounding and branch thresholds."""
    import numpy as np

    names = sorted({k.split("/", 1)[1] for k in a})
    rows = []
    for name in names:
        keys = sorted(k for k in a if k.split("/", 1)[1] == name)
        diffs, scales, n_rows, n_round, n_branch, n_nan = [], [], 0, 0, 0, 0
        for k in keys:
            x, y = np.asarray(a[k], float), np.asarray(b[k], float)
            nan_mismatch = np.isnan(x) != np.isnan(y)
            d = np.abs(np.where(np.isnan(x) | np.isnan(y), 0.0, x - y))
            per_row = d.reshape(d.shape[0], -1).max(axis=1)
            n_rows += per_row.size
            n_round += int((per_row > ROUNDING_M).sum())
            n_branch += int((per_row > BRANCH_M).sum())
            n_nan += int(nan_mismatch.reshape(d.shape[0], -1).any(axis=1).sum())
            diffs.append(float(d.max()) if d.size else 0.0)
            finite = np.abs(x[np.isfinite(x)])
            scales.append(float(np.percentile(finite, 99)) if finite.size else 0.0)
        rows.append({"name": name, "max": max(diffs), "scale": max(scales), "rows": n_rows,
                     "rows_rounding": n_round, "rows_branch": n_branch, "rows_nan": n_nan})
    return rows


def _flat(x) -> list[float]:
    if isinstance(x, dict):
        return [v for k in sorted(x) for v in _flat(x[k])]
    if isinstance(x, (list, tuple)):
        return [v for e in x for v in _flat(e)]
    return [float(x)] if isinstance(x, (int, float)) and x is not None else []


def _label(name: str) -> str:
    """A cache file's label: its name without the key digest and code version (the digest
    holds the train records' fingerprints, which differ between kernels: see the motion)."""
    return name.rsplit("-", 2)[0]


def weight_diff(a: dict, b: dict) -> tuple[int, float, float]:
    """(files in common, max |difference| of their shrinkage weights, max |weight|)."""
    a = {_label(k): v for k, v in a.items()}
    b = {_label(k): v for k, v in b.items()}
    common = sorted(set(a) & set(b))
    d, m = 0.0, 0.0
    for name in common:
        x, y = _flat(a[name]), _flat(b[name])
        if len(x) == len(y) and x:
            d = max(d, max(abs(p - q) for p, q in zip(x, y, strict=True)))
            m = max(m, max(abs(p) for p in x))
    return len(common), d, m


def motion_diff(a: dict, b: dict) -> tuple[float, float, float]:
    """(max |difference|, max |value|, share of samples that differ) of the records' DOFs."""
    import numpy as np

    d = m = 0.0
    n = n_diff = 0
    for k in sorted(set(a) & set(b)):
        x, y = np.asarray(a[k]), np.asarray(b[k])
        d, m = max(d, float(np.abs(x - y).max())), max(m, float(np.abs(x).max()))
        n, n_diff = n + x.size, n_diff + int((x != y).sum())
    return d, m, n_diff / max(n, 1)


def first_divergence(a: dict, b: dict, dt: float, name: str = "fc_lead") -> list[str]:
    """Per record: the first decision time whose difference exceeds each threshold."""
    import numpy as np

    out = []
    for k in sorted(a):
        if k.split("/", 1)[1] != name:
            continue
        d = np.abs(np.nan_to_num(np.asarray(a[k], float) - np.asarray(b[k], float)))
        per_row = d.reshape(d.shape[0], -1).max(axis=1)
        parts = [f"record {k.split('/')[0]}: {per_row[0]:.2g} m at the first decision time"]
        for thr in (ROUNDING_M, BRANCH_M, 0.1):
            hit = np.flatnonzero(per_row > thr)
            parts.append(f"> {thr:g} from decision {hit[0]} ({hit[0] * dt:.0f} s)" if hit.size
                         else f"never > {thr:g}")
        out.append(", ".join(parts))
    return out


def row_diff_quantiles(a: dict, b: dict, name: str = "fc_lead") -> dict:
    """Quantiles of the per-decision-time max |difference| of one table (all records)."""
    import numpy as np

    per_row = []
    for k in sorted(a):
        if k.split("/", 1)[1] != name:
            continue
        d = np.abs(np.nan_to_num(np.asarray(a[k], float) - np.asarray(b[k], float)))
        per_row.append(d.reshape(d.shape[0], -1).max(axis=1))
    v = np.concatenate(per_row)
    return {q: float(np.quantile(v, q)) for q in (0.5, 0.9, 0.99, 1.0)}


def compare_episodes(ea: list[dict], eb: list[dict]) -> dict:
    from agents.evaluation import EpisodeRecord, paired_cost_difference

    def rec(d: dict) -> EpisodeRecord:
        d = dict(d, outcomes=tuple(d["outcomes"]),
                 oracle_at_wave_offs=tuple(d["oracle_at_wave_offs"]))
        return EpisodeRecord(**d)

    ra, rb = [rec(d) for d in ea], [rec(d) for d in eb]
    assert [r.seed for r in ra] == [r.seed for r in rb], "the runs used different seeds"
    n = len(ra)
    outcomes = sum(x.outcomes != y.outcomes for x, y in zip(ra, rb, strict=True))
    anything = sum((x.outcomes, x.n_steps, x.elapsed_s) != (y.outcomes, y.n_steps, y.elapsed_s)
                   for x, y in zip(ra, rb, strict=True))
    approaches = sum(max(len(x.outcomes), len(y.outcomes)) for x, y in zip(ra, rb, strict=True))
    diff_appr = sum(
        sum(p != q for p, q in zip(x.outcomes, y.outcomes, strict=False))
        + abs(len(x.outcomes) - len(y.outcomes)) for x, y in zip(ra, rb, strict=True))
    return {"n": n, "outcomes": outcomes, "anything": anything, "approaches": approaches,
            "approaches_diff": diff_appr, "paired": paired_cost_difference(ra, rb)}


def fmt_est(d: dict, percent: bool = False) -> str:
    from agents.stats import format_interval

    return format_interval(d["value"], d["low"], d["high"], percent=percent)


def write_report(runs: list[dict], n_episodes: int, seconds: float, out: Path,
                 predictor: str = "sine") -> str:
    from predictor._lib.provenance import provenance

    a, b = runs[0], runs[1]
    ca, cb = a["summary"]["expected_cost"], b["summary"]["expected_cost"]
    half = max((ca["high"] - ca["low"]) / 2, (cb["high"] - cb["low"]) / 2)
    ep = compare_episodes(a["episodes"], b["episodes"])
    tabs = table_diffs(a["tables"], b["tables"])
    qs = row_diff_quantiles(a["tables"], b["tables"])
    names = [r["core_type_requested"] for r in runs]
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"# BLAS-kernel stability of the `{predictor}` threshold agent",
        "",
        f"Generated by `python scripts/blas_stability.py` ({now}; total run time "
        f"{seconds:.0f} s). Regenerate, never edit by hand.",
        "",
        f"Each core type ran in its own process with `OPENBLAS_CORETYPE` set, one BLAS thread and "
        f"an empty forecast cache, so the shrinkage weights and every forecast table were computed "
        f"under that kernel; then `evaluate(threshold_agent(\"{predictor}\", \"{ENV_ID}\"), "
        f"{{\"predictor\": \"{predictor}\"}}, n_episodes={n_episodes})` on the test split "
        f"(the same seeds in both).",
        "",
        "## Results",
        "",
        "| Core type (requested) | Kernel reported | Expected cost [95 %] | Unsafe rate [95 %] | "
        "Safe recovery [95 %] | Tables / episodes time |",
        "|---|---|---|---|---|---|",
    ]
    for r in runs:
        s = r["summary"]
        lines.append(
            f"| {r['core_type_requested']} | {r['blas']['core_type']} "
            f"({r['blas']['threads']} thread) | {fmt_est(s['expected_cost'])} | "
            f"{fmt_est(s['unsafe_landing_rate'], True)} | "
            f"{fmt_est(s['safe_recovery_rate'], True)} | "
            f"{r['seconds_tables']:.0f} s / {r['seconds_episodes']:.0f} s |")
    p = ep["paired"]
    within = abs(ca["value"] - cb["value"]) <= half
    lines += [
        "",
        f"- Expected cost {names[0]} - {names[1]}: {ca['value'] - cb['value']:+.4f}; paired "
        f"difference {p.value:+.4f} [{p.low:+.4f}, {p.high:+.4f}]; the rows' larger interval "
        f"half-width is {half:.4f}: the difference is **{'within' if within else 'outside'}** it.",
        f"- Episodes whose outcome sequence differs: {ep['outcomes']} of {ep['n']} "
        f"({100 * ep['outcomes'] / ep['n']:.1f} %); episodes differing in anything (outcomes, "
        f"steps or elapsed time): {ep['anything']} ({100 * ep['anything'] / ep['n']:.1f} %).",
        f"- Approaches (decisions to land or wave off) whose outcome differs: "
        f"{ep['approaches_diff']} of {ep['approaches']} "
        f"({100 * ep['approaches_diff'] / max(ep['approaches'], 1):.1f} %).",
        "",
        "## Forecast tables (test records, physical units)",
        "",
        f"Per table: the largest absolute difference between the kernels, the 99th percentile of "
        f"its magnitude (scale), and the decision times whose largest difference exceeds "
        f"{ROUNDING_M:g} (rounding carried through the fit) and {BRANCH_M:g} (the fit took "
        f"another path: another sine set or iteration count).",
        "",
        "| Table | Max abs difference | Scale (p99 of abs) | Decision times | "
        f"> {ROUNDING_M:g} | > {BRANCH_M:g} | NaN pattern differs |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in tabs:
        lines.append(f"| `{t['name']}` | {t['max']:.3g} | {t['scale']:.3g} | {t['rows']} | "
                     f"{100 * t['rows_rounding'] / t['rows']:.1f} % | "
                     f"{100 * t['rows_branch'] / t['rows']:.1f} % | {t['rows_nan']} |")
    n_w, dw, mw = weight_diff(a.get("weights", {}), b.get("weights", {}))
    fa, fb = a.get("fingerprints", []), b.get("fingerprints", [])
    same = sum(x == y for x, y in zip(fa, fb, strict=False))
    mot = motion_diff(a.get("motion", {}), b.get("motion", {}))
    lines += [
        "",
        f"The test records themselves (synthesised in each process: `deck_env.motion.synthesis` "
        f"sums the wave components in numpy's own einsum loop, not BLAS): {same} of {len(fa)} "
        f"fingerprints equal; heave, roll and pitch differ by at most {mot[0]:.2g} (largest "
        f"value {mot[1]:.3g}), on {100 * mot[2]:.0f} % of the samples. "
        + ("So the predictor's input is the same bits under both kernels, and so are the "
           "forecast cache's keys (they hold the records' fingerprints): every difference "
           "below comes from the fit's own arithmetic."
           if fa and same == len(fa) else
           "So the predictor's input differs by rounding too, and the forecast cache's keys "
           "(they hold the records' fingerprints) differ: tables computed under one kernel are "
           "not reused under the other."),
        "",
        "Where the deck-height forecast (`fc_lead`) starts to differ (decision times from the "
        "record's first): " + "; ".join(first_divergence(a["tables"], b["tables"],
                                                          a.get("decision_dt", 1.0))) + ".",
        "",
        f"Shrinkage weights (fitted on the train split under each kernel, by the same tracker; "
        f"{n_w} cache file(s) compared): max |difference| {dw:.3g} (largest weight {mw:.3g}).",
        "",
        "Per-decision-time max |difference| of `fc_lead` (the deck-height forecast [m]): "
        + ", ".join(f"q{int(100 * q)} {v:.3g}" for q, v in qs.items()) + ".",
        "",
        "## Cause and what would fix it",
        "",
        "- Where the fit meets BLAS: every product in `predictor/_fast_fit.py` (31 `@`: the Gram "
        "matrix `phi @ phi.T`, `phi @ y`, the residual `c @ phi`, the Jacobian products "
        "`d @ d.T`, `phi @ d.T`, `d @ r` and the 1-D `r @ r`, numpy's OpenBLAS) and the "
        "Cholesky solves (`scipy.linalg.lapack.dposv`, scipy's own OpenBLAS; `np.linalg.lstsq` "
        "when it fails); `predictor/_sines.py` evaluates the forecasts with `@` too. The kernels "
        "accumulate these sums in different orders, so they differ by rounding (~1e-16 "
        "relative). Both OpenBLAS libraries honour `OPENBLAS_CORETYPE`.",
        "- How it grows (`tests/predictor/_lib/test_blas.py`'s small case): a start-up fit "
        "differs by at most ~1e-8 of the series' range (nearly collinear noise sines amplify "
        "the rounding), and never took another path in 228 windows. The warm-started updates "
        "(one Levenberg-Marquardt iteration from the last fit's frequencies) carry that into "
        "the next fit and amplify it 10-30x per update, since the weak sines' frequencies are "
        "barely determined by the cost: 1e-14 -> 1e-3 rad/s within ~10 updates of a refit, "
        "then the two trackers hold different sine sets (a frequency 2 rad/s apart, 9 sines "
        "against 10, a refit one update later). A full refit resets the difference to "
        "rounding, but the env's tracker refits rarely (1 in ~700 updates on a synthetic 50 s, "
        "20 Hz series), so nearly every decision time of a record is affected (the shrinkage "
        "weights are fitted by the same tracker). So it is rounding amplified by an "
        "unstable warm-start chain, then branches (other local optima and discrete choices), "
        "not one optimiser stopping elsewhere.",
        "- The records: `deck_env/motion/synthesis.py` sums the wave components in numpy's own "
        "einsum loop (a BLAS product changed their last bits with the kernel and the thread "
        "count, and the tracker amplified that perturbation exactly as it does the fit's own); "
        "numpy's `sin`/`cos` still follow the CPU's SIMD features, so another CPU family may "
        "round them differently.",
        "- Not fixed here (the predictor's code and settings decide every cached table). "
        "Measured on a synthetic 250 s series at 20 Hz, 50 s window, an update every 0.5 s "
        "(500 updates, the env's pattern), forecasts' max |difference| between the kernels: "
        "the default settings 96 % of updates above 1e-3 (max 3.7); `max_update_iter=5` no "
        "better (100 %); `refit_interval_s=5` 2 % (median 4e-10); `refit_interval_s=0.5` (a "
        "start-up fit at every update) none (max 2e-8, rounding). So the fix is to make each "
        "forecast a function of its window, not of the update chain: refit from scratch at "
        "every decision step (the env's predictor settings; cost: a start-up fit is ~7.5 warm "
        "updates, about 5x the tracking time measured there, i.e. a record's ~9 s precompute "
        "becomes ~45 s, once, then cached), or at least every few seconds (3x, rare splits "
        "left). Making the arithmetic itself kernel-independent (fixed-order numpy reductions "
        "for the 31 products, 3-8x slower each at the fit's sizes, a Cholesky written in numpy "
        "instead of `dposv`, as the synthesis now does for its sums) would also have to pin "
        "numpy's AVX-512 `sin`/`cos`/`exp` (SVML, `NPY_DISABLE_CPU_FEATURES`) to hold between "
        "machines; it removes the seed of the divergence but not the amplification, so any "
        "other perturbation (another numpy build) still splits the chains. The env's "
        "`sine-long` (`predictor.sine_summation.LONG_WINDOW`) takes the first road "
        "(`warm_start=\"last_refit\"`, a full fit every 5 s): `python scripts/blas_stability.py "
        "--predictor sine-long` measures it.",
        "",
        "## Provenance",
        "",
        "The parent process's record; each run's BLAS (`blas_info()` inside the worker):",
        "",
        "```json",
        json.dumps({"parent": provenance(), "runs": {r["core_type_requested"]: r["blas"]
                                                     for r in runs}}, indent=2),
        "```",
        "",
    ]
    if predictor != "sine":  # the cause section is the default chain's
        i = lines.index("## Cause and what would fix it")
        j = lines.index("## Provenance")
        lines[i:j] = [
            "## Why the kernels agree or not", "",
            f"`{predictor}` starts every real-time update from its last full fit "
            "(`warm_start=\"last_refit\"`) and fits afresh every 5 s, so each forecast is a "
            "function of its window and that fit's, and no update's rounding is carried into "
            "the next (the default `sine` chains its updates and splits: [blas.md](blas.md)). "
            "What is left is the start-up fit's own rounding (about 1e-8 of a series' range) "
            "and the rare discrete choice it tips (a guard, a sine kept or not), which the "
            "tables above count.", ""]
    text = "\n".join(lines)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000, help="episodes per core type")
    ap.add_argument("--core-types", nargs=2, default=["Haswell", "Nehalem"],
                    metavar=("A", "B"), help="the two OPENBLAS_CORETYPE values to compare")
    ap.add_argument("--predictor", choices=PREDICTORS, default="sine",
                    help="the predictor in the loop (default sine)")
    ap.add_argument("--out", type=Path, default=None,
                    help="report path (default docs/benchmarks/blas.md for sine, "
                    "blas-<predictor>.md otherwise)")
    ap.add_argument("--worker", metavar="CORETYPE", help=argparse.SUPPRESS)
    ap.add_argument("--cache", help=argparse.SUPPRESS)
    ap.add_argument("--result", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--from-results", nargs=2, type=Path, metavar=("A.json", "B.json"),
                    help="write the report from two saved worker results instead of running")
    args = ap.parse_args(argv)
    if args.worker:
        return worker(args.worker, args.cache, args.episodes, args.result, args.predictor)
    t0 = time.perf_counter()
    if args.from_results:
        runs, infos = load_results(list(args.from_results))
        args.core_types = [r["core_type_requested"] for r in runs]
        args.predictor = runs[0].get("predictor", "sine")
        args.episodes = len(runs[0]["episodes"])
    else:
        runs, infos = run_all(list(args.core_types), args.episodes, args.predictor)
    for ct, info in zip(args.core_types, infos, strict=True):
        if info.get("core_type") != ct:
            log(f"warning: {ct} requested but the kernel reported is {info.get('core_type')!r}")
    seconds = time.perf_counter() - t0
    args.out = args.out or report_path(args.predictor)
    if args.from_results:  # the workers' own time (they ran concurrently)
        seconds = max(r["seconds_tables"] + r["seconds_episodes"] for r in runs)
    write_report(runs, args.episodes, seconds, args.out, args.predictor)
    log(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
