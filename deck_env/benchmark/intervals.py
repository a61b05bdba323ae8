"""Deck-height intervals in the env (``forecast_intervals=True``, issue 14): coverage, width and
proper scores of the calibrated intervals on the test split, the calibration of ``p_unsafe``,
and what the fields cost.

Per (condition, predictor): the env's forecast error is calibrated on the VALIDATION records of
the condition (``env.unwrapped.forecast_calibration``); on the TEST records every decision
time's forecast at the layout's leads is scored (:func:`deck_env.forecasts.uncertainty.
residual_set`): the coverage of the 50/80/90/95 % symmetric split-conformal intervals per lead
with a Wilson interval on the effective number of independent origins (misses from origins
0.5 s apart come in runs: :func:`predictor._lib.calibration_stats.effective_sample_size`), the mean
width and the interval score of the 90 % interval, the CRPS of the signed-quantile forecast.

``p_unsafe`` is checked through the env's public API: always-land approaches (one per seed,
each with its own aircraft dispersion) record the observed ``p_unsafe`` at fixed times to go and
the approach's outcome; a reliability table (predicted-probability bins against the observed
unsafe frequency, Wilson intervals), the Brier score and its skill against the base rate.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from deck_env.benchmark.common import make_env
from deck_env.forecasts import true_deck
from deck_env.forecasts.uncertainty import residual_set
from predictor._lib.calibration_stats import (
    crps_from_quantiles,
    effective_sample_size,
    interval_coverage,
    interval_score,
    mean_width,
)
from predictor._lib.intervals import wilson_interval

#: Nominal coverages of the interval table.
COVERAGES = (0.5, 0.8, 0.9, 0.95)
#: Quantile levels of the CRPS (the midpoint grid of 50 cells, as the predictor benchmark).
CRPS_LEVELS = tuple((i + 0.5) / 50 for i in range(50))
#: Times to go [s] at which ``p_unsafe`` is read for the reliability check: about the latest
#: clearing wave-off and an earlier call (the calibration section's decision leads).
RELIABILITY_TTG = (3.0, 5.0)
#: Bins of the predicted probability.
P_BINS = (0.0, 0.01, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0)


def interval_records(condition: str, quick: bool) -> dict[str, list[Any]]:
    """``{"train", "validation", "test"}`` records of a condition (quick: shortened)."""
    from deck_env.motion import scone_like_set
    from deck_env.records import SPLITS

    out = {s: list(scone_like_set(conditions=(condition,), realizations=SPLITS[s]))
           for s in ("train", "validation", "test")}
    if quick:
        out["train"] = [r.window(r.time[0], r.time[0] + 1200.0) for r in out["train"][:1]]
        out["validation"] = [r.window(r.time[0], r.time[0] + 1200.0)
                             for r in out["validation"][:1]]
        out["test"] = [r.window(r.time[0], r.time[0] + 600.0) for r in out["test"][:1]]
    return out


def score_intervals(u: Any, condition: str) -> dict[str, Any]:
    """Coverage, width and scores of the env's calibrated intervals on its (test) records."""
    cal = u.forecast_calibration(condition)
    spec = u.forecast_spec
    sets = []
    for i in range(len(u.records)):
        s = u.scenario(i)
        seen = None if s.measured is s.record else true_deck(s.measured, u.geometry)[0]
        sets.append(residual_set(s.record, s.forecasts, s.deck[0], spec, s.grid,
                                 u.forecast_source.window_samples(spec, s.grid.fs),
                                 {"class": "test"}, index=i, seen_z=seen))
    leads = np.asarray(spec.lead_times_s, dtype=np.float64)
    cols = [int(np.flatnonzero(sets[0].lead_times_s == x)[0]) for x in leads]
    pred = np.concatenate([r.predictions[:, cols] for r in sets])
    truth = np.concatenate([r.truth[:, cols] for r in sets])
    scale = np.maximum(np.concatenate([r.spreads for r in sets]), cal.min_spread)[:, None]
    groups = np.concatenate([r.series_index for r in sets])
    cov = {}
    for c in COVERAGES:
        hw = cal.halfwidth(leads, c)[None, :] * scale
        lo, hi = pred - hw, pred + hw
        miss = (truth < lo) | (truth > hi)
        ne = [effective_sample_size(miss[:, j].astype(float), groups,
                                    fallback=(truth - pred)[:, j]) for j in range(leads.size)]
        r = interval_coverage(truth, lo, hi, n_effective=ne)
        cov[c] = {"rate": r.rate.tolist(), "low": r.low.tolist(), "high": r.high.tolist(),
                  "n_effective": r.n_effective.tolist()}
    hw90 = cal.halfwidth(leads, 0.9)[None, :] * scale
    q = pred[None] + scale[None] * cal.quantiles(leads, CRPS_LEVELS)[:, None, :]
    crps = crps_from_quantiles(truth, q, CRPS_LEVELS).mean(axis=0)
    rmse = np.sqrt(np.mean((truth - pred) ** 2, axis=0))
    return {"leads": leads.tolist(), "n_origins": int(pred.shape[0]), "coverage": cov,
            "width90": mean_width(pred - hw90, pred + hw90).tolist(),
            "interval_score90": interval_score(truth, pred - hw90, pred + hw90, 0.9)
            .mean(axis=0).tolist(),
            "crps": crps.tolist(), "rmse": rmse.tolist(),
            "n_calibration": cal.n_residuals, "fingerprint": cal.fingerprint()[:12]}


def p_unsafe_reliability(env: Any, n_approaches: int) -> dict[str, Any]:
    """Always land one approach per seed; ``p_unsafe`` observed at :data:`RELIABILITY_TTG` and
    the approach's outcome (unsafe or not): reliability per probability bin, Brier score."""
    from deck_env.touchdown import UNSAFE_OUTCOMES

    u = env.unwrapped
    lay = u.layout
    ip = lay.index("p_unsafe")
    preds: dict[float, list[float]] = {t: [] for t in RELIABILITY_TTG}
    outcome: dict[float, list[bool]] = {t: [] for t in RELIABILITY_TTG}
    for seed in range(n_approaches):
        obs, info = env.reset(seed=seed)
        seen = {}
        while True:
            for t in RELIABILITY_TTG:
                if abs(info["time_to_go"] - t) < 1e-6:
                    seen[t] = float(obs[ip] * lay.scales[ip])
            obs, _, _, _, info = env.step(0)
            if info["outcome"] is not None:
                break
        for t, p in seen.items():
            preds[t].append(p)
            outcome[t].append(info["outcome"] in UNSAFE_OUTCOMES)
    out = {}
    edges = np.asarray(P_BINS)
    for t in RELIABILITY_TTG:
        p, y = np.asarray(preds[t]), np.asarray(outcome[t], dtype=float)
        b = np.clip(np.searchsorted(edges, p, side="right") - 1, 0, edges.size - 2)
        rows = []
        for i in range(edges.size - 1):
            m = b == i
            k, n = int(y[m].sum()), int(m.sum())
            lo, hi = wilson_interval(k, n)
            rows.append({"bin": [float(edges[i]), float(edges[i + 1])], "n": n,
                         "mean_p": float(p[m].mean()) if n else float("nan"),
                         "observed": k / n if n else float("nan"), "low": lo, "high": hi})
        brier = float(np.mean((p - y) ** 2))
        base = float(y.mean())
        ref = float(np.mean((base - y) ** 2))
        out[t] = {"n": int(p.size), "bins": rows, "brier": brier, "base_rate": base,
                  "brier_skill": 1.0 - brier / ref if ref > 0 else float("nan"),
                  "mean_p": float(p.mean())}
    return out


def cost_of_fields(recs: dict[str, list[Any]], predictor: str, cache_dir: str,
                   n_steps: int) -> dict[str, Any]:
    """Precompute time of the test records' tables and cached steps/s, with and without the
    interval fields (the calibration loaded from the cache first)."""
    from deck_env.benchmark.speed import run_steps

    out = {}
    for on in (False, True):
        env = make_env(records=recs, split="test", predictor=predictor, use_cache=False,
                       progress=False, forecast_intervals=on, cache_dir=cache_dir)
        u = env.unwrapped
        if on:  # the calibration (validation tables, JSON) from the cache: not timed
            cal_env = make_env(records=recs, split="test", predictor=predictor,
                               cache_dir=cache_dir, progress=False, forecast_intervals=True)
            cal_env.unwrapped.forecast_calibration(recs["test"][0].metadata.condition)
        u.forecast_source.channel_weights(u.records[0], u.forecast_spec)
        t0, c0 = time.perf_counter(), time.process_time()
        u.prepare()
        out["precompute_s" + ("_intervals" if on else "")] = (
            (time.perf_counter() - t0) / len(u.records),
            (time.process_time() - c0) / len(u.records))
        out["cached_steps_s" + ("_intervals" if on else "")] = run_steps(env, n_steps, 0.05)
    return out


def intervals_section(conditions: tuple[str, ...], quick: bool, cache_dir: str
                      ) -> dict[str, Any]:
    """Every measurement of the module docstring: ``sine`` in every condition measured, ``ar``
    in moderate (quick: ``sine`` in moderate on shortened records)."""
    runs = [(c, "sine") for c in conditions] + ([] if quick else [("moderate", "ar")])
    res: dict[str, Any] = {"runs": {}, "quick": quick}
    recs_by = {}
    for cond, pred in runs:
        recs = recs_by.setdefault(cond, interval_records(cond, quick))
        env = make_env(records=recs, split="test", predictor=pred, forecast_intervals=True,
                       cache_dir=cache_dir, progress=False)
        u = env.unwrapped.prepare()
        entry = score_intervals(u, cond)
        entry["reliability"] = p_unsafe_reliability(env, 150 if quick else 800)
        res["runs"][f"{cond}/{pred}"] = entry
    res["cost"] = cost_of_fields(recs_by["moderate"], "sine", cache_dir,
                                 3000 if quick else 20000)
    return res


def plot_reliability(res: dict[str, Any], path: Any, metadata: Any = None) -> Any:
    """Reliability diagram of ``p_unsafe``: mean predicted probability per bin against the
    observed unsafe frequency (Wilson 95 % bars), one curve per run and time to go."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from predictor._lib.atomic_io import atomic_path

    fig, ax = plt.subplots(figsize=(6.4, 5.6))
    ax.plot([0, 1], [0, 1], "k:", lw=1, label="perfect calibration")
    for name, entry in res["runs"].items():
        for t, r in entry["reliability"].items():
            rows = [b for b in r["bins"] if b["n"] > 0]
            x = [b["mean_p"] for b in rows]
            y = [b["observed"] for b in rows]
            err = [[b["observed"] - b["low"] for b in rows], [b["high"] - b["observed"]
                                                             for b in rows]]
            ax.errorbar(x, y, yerr=err, marker="o", ms=4, capsize=2, lw=1,
                        label=f"{name}, {float(t):g} s to go (n={r['n']})")
    ax.set_xlabel("predicted p_unsafe (bin mean)")
    ax.set_ylabel("observed unsafe frequency")
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("Calibration of p_unsafe (test split, always land)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, metadata=dict(metadata or {}))
    plt.close(fig)
    return path


def coverage_verdict(nominal: float, leads: Any, low: Any, high: Any) -> str:
    """The coverage sentence of one nominal level: the leads whose Wilson interval
    ``[low, high]`` lies wholly below the nominal (under-covers) or wholly above it
    (over-covers); an interval that reaches the nominal is neither."""
    under = [f"{x:g} s" for x, hi in zip(leads, high, strict=True) if hi < nominal]
    over = [f"{x:g} s" for x, lo in zip(leads, low, strict=True) if lo > nominal]
    return (f"{100 * nominal:g} %: under-covers (interval below the nominal) at "
            f"{', '.join(under) or 'no lead'}; over-covers at {', '.join(over) or 'no lead'}")


def reliability_verdict(name: str, ttg: float, bins: list[dict[str, Any]]) -> str:
    """The reliability sentence of one run at one time to go: the non-empty bins whose mean
    prediction lies outside its observed frequency's 95 % interval ``[low, high]`` (an edge
    counts as inside), each called under- or over-predicting."""
    off = [b for b in bins if b["n"] and not b["low"] <= b["mean_p"] <= b["high"]]
    return f"{name} at {float(ttg):g} s: " + (
        "every bin's mean prediction inside its observed frequency's 95 % interval"
        if not off else f"{len(off)} of {sum(1 for b in bins if b['n'])} bins "
        "outside (" + ", ".join(
            f"{b['mean_p']:.3f} predicted, {b['observed']:.3f} observed: "
            + ("under" if b["mean_p"] < b["low"] else "over") + "-predicts"
            for b in off) + ")")


def interval_lines(res: dict[str, Any], plot: str) -> list[str]:
    """The report section (every met / not met computed from the numbers)."""
    L = ["## Deck-height intervals in the env (issue 14)", "",
         "`forecast_intervals=True`: the env's deck-height forecast at the target (`fc_z_lead`, "
         "per DOF combined) calibrated by split conformal prediction on the validation records "
         "of the condition (realizations 5, 6 and 11-14; scaled by the deck height's standard "
         "deviation over the predictor's window), scored here on the test records at every "
         "decision time. "
         "Coverage: the share of truths inside the symmetric interval `fc +- halfwidth`, with a "
         "Wilson 95 % interval on the effective number of independent origins (in brackets: "
         "origins 0.5 s apart miss in runs). Interval score (Gneiting & Raftery 2007) of the "
         "90 % interval and CRPS of the signed-quantile forecast: lower is better, in metres.",
         ""]
    for name, e in res["runs"].items():
        leads = e["leads"]
        L += [f"**{name}** ({e['n_origins']} test origins; calibration {e['n_calibration']} "
              f"residuals per lead, fingerprint `{e['fingerprint']}`)", "",
              "| | " + " | ".join(f"{x:g} s" for x in leads) + " |",
              "|---|" + "---|" * len(leads)]
        for c in COVERAGES:
            v = e["coverage"][c]
            L.append(f"| coverage {100 * c:g} % | " + " | ".join(
                f"{100 * r:.0f} [{100 * lo:.0f}, {100 * hi:.0f}] ({ne:.0f})"
                for r, lo, hi, ne in zip(v["rate"], v["low"], v["high"], v["n_effective"],
                                         strict=True)) + " |")
        for key, label in (("width90", "90 % width [m]"),
                           ("interval_score90", "90 % interval score [m]"),
                           ("crps", "CRPS [m]"), ("rmse", "RMSE [m]")):
            L.append(f"| {label} | " + " | ".join(f"{x:.3f}" for x in e[key]) + " |")
        L.append("")
        verdicts = [coverage_verdict(c, leads, e["coverage"][c]["low"],
                                     e["coverage"][c]["high"]) for c in COVERAGES]
        L += ["Coverage against the nominal (computed): " + "; ".join(verdicts) + ".", ""]
    L += ["**Calibration of `p_unsafe`.** Always-land approaches on the test records (one per "
          "seed, each with its own aircraft dispersion): the observed `p_unsafe` at the stated "
          "time to go against whether the approach ended unsafe. Brier skill: against always "
          "predicting the base rate (> 0: better).", "",
          "| run | time to go | approaches | unsafe (base rate) | mean p_unsafe | Brier | "
          "Brier skill | bins: predicted -> observed [95 %] (n) |",
          "|---|---|---|---|---|---|---|---|"]
    for name, e in res["runs"].items():
        for t, r in e["reliability"].items():
            bins = "; ".join(f"{b['mean_p']:.3f} -> {b['observed']:.3f} [{b['low']:.2f}, "
                             f"{b['high']:.2f}] ({b['n']})" for b in r["bins"] if b["n"])
            L.append(f"| {name} | {float(t):g} s | {r['n']} | {100 * r['base_rate']:.1f} % | "
                     f"{100 * r['mean_p']:.1f} % | {r['brier']:.4f} | {r['brier_skill']:.2f} "
                     f"| {bins} |")
    L.append("")
    verdicts = [reliability_verdict(name, t, r["bins"])
                for name, e in res["runs"].items() for t, r in e["reliability"].items()]
    L += ["Reliability (computed): " + "; ".join(verdicts) + ".", "",
          f"![p_unsafe reliability]({plot})", ""]
    c = res["cost"]
    pre, pre_i = c["precompute_s"][0], c["precompute_s_intervals"][0]
    st, st_i = c["cached_steps_s"][0], c["cached_steps_s_intervals"][0]
    L += ["**What the fields cost** (`sine`, moderate, per test record; the calibration itself "
          "is a precompute of the validation records, then cached as JSON): table precompute "
          f"{pre:.2f} s without, {pre_i:.2f} s with the risk arrays ({pre_i - pre:+.2f} s); "
          f"cached steps {st:,.0f} /s without, {st_i:,.0f} /s with the fields (5 % wave-offs; "
          "the probabilities are one interpolation per step, the aircraft's glidepath deviation "
          "being known only then).", ""]
    return L
