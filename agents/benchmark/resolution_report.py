"""The decisions report's sections on what the benchmark resolves (issue 22): rates per 1,000
approaches per row, the paired comparisons with their power, the cost-ratio sweep, the value of
each predictor anchored at the true future, the selection's confirmation and the targets; and
the JSON of all of it (:func:`resolution_json`). The numbers come from
:mod:`agents.benchmark.resolution` (filled in by
:func:`agents.benchmark.decisions.score_resolution`)."""

from __future__ import annotations

import math
from typing import Any

from agents.benchmark.decisions import HEADLINE_EPISODES, BenchmarkResult, row_key
from agents.benchmark.report_parts import is_rotorcraft, setting
from agents.benchmark.report_parts import label as _label
from agents.benchmark.resolution import RESOLVE_COST, attainable_gap
from agents.metrics import metric
from predictor._lib.jsonable import to_jsonable

__all__ = ["matched_safety", "per_approach_lines", "resolution_json", "resolution_lines",
           "targets"]

#: The comparisons whose cost-ratio curves are tabulated (when present).
RATIO_TABLE = ("ar - sine", "ar - oracle", "sine - oracle")


def _est(e: Any, digits: int = 1) -> str:
    if not math.isfinite(e.value):
        return "n/a"
    return f"{e.value:.{digits}f} [{e.low:.{digits}f}, {e.high:.{digits}f}]"


def _pd(d: Any, digits: int = 3) -> str:
    if not math.isfinite(d.mean):
        return "n/a"
    return f"{d.mean:+.{digits}f} [{d.low:+.{digits}f}, {d.high:+.{digits}f}]"


def per_approach_lines(bench: BenchmarkResult) -> list[str]:
    """Each row's outcomes per 1,000 approaches flown (record-cluster bootstrap intervals)."""
    if not bench.row_metrics:
        return []
    rc = is_rotorcraft(bench)
    what = "attempts (landings and aborts)" if rc else "approaches"
    lines = [
        f"## Per 1,000 {what} (test split)", "",
        f"Rates per 1,000 {what} flown, with 95 % intervals from a bootstrap over the test "
        "records (the episodes of one record are not independent draws of the sea); budget "
        "exhaustions per 1,000 episodes. Truncated: the share of episodes that ended for lack "
        "of record (the env continues cyclically on the record instead, so 0 by construction: "
        "shown as the check).", "",
        f"| agent | predictor | episodes | {what} | unsafe | {'secured' if rc else 'traps'} | "
        f"{'aborts' if rc else 'wave-offs'} | bolters | budget exhausted / 1,000 episodes | "
        "time to recovery [s] | truncated |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in bench.rows:
        m = bench.row_metrics.get(row_key(r))
        if m is None:
            continue
        lines.append(
            f"| {r.agent} | {_label(r.predictor) if r.predictor != '-' else '-'} | "
            f"{m['n_episodes']} | {m['n_approaches']} | "
            f"{_est(m['unsafe_per_1000_approaches'])} | {_est(m['traps_per_1000_approaches'])} | "
            f"{_est(m['wave_offs_per_1000_approaches'])} | "
            f"{_est(m['bolters_per_1000_approaches'])} | "
            f"{m['budget_exhausted_per_1000_episodes']:.1f} | "
            f"{m['mean_time_to_recovery_s']:.1f} | {100 * m['truncated_share']:.1f} % |")
    return lines + [""]


def _confirmation_lines(bench: BenchmarkResult) -> list[str]:
    w = not is_rotorcraft(bench)
    out = []
    for p, r in bench.predictors.items():
        c = r.confirmation
        if c is None:
            continue
        if c.difference is None:
            out.append(f"- {_label(p)}: the sweep picked the default ({setting(c.default, w)}).")
            continue
        d = c.difference
        verdict = ("significantly cheaper: it replaces the default" if c.replaced else
                   "not significantly cheaper: the default is kept")
        out.append(f"- {_label(p)}: the sweep's pick ({setting(c.candidate, w)}) minus the "
                   f"default ({setting(c.default, w)}) on {c.n_episodes} validation episodes: "
                   f"{d.value:+.4f} [{d.low:+.4f}, {d.high:+.4f}]; {verdict}.")
    for p, r in bench.risk_aware.items():
        c = getattr(r, "confirmation", None)
        if c is None or c.difference is None:
            continue
        d = c.difference
        out.append(f"- risk-aware on {_label(p)}: pick (alpha {c.candidate['alpha']:g}, window "
                   f"{c.candidate['decision_window_s']:g} s) minus default: {d.value:+.4f} "
                   f"[{d.low:+.4f}, {d.high:+.4f}]; "
                   + ("replaces the default." if c.replaced else "the default is kept."))
    return out


def _first_approach_lines(bench: BenchmarkResult) -> list[str]:
    comps = {k: c for k, c in bench.comparisons.items() if c.approach is not None}
    if not comps:
        return []
    sh = bench.settings.get("always_land_shares") or {}
    n_first = next(iter(comps.values())).approach["cost_plain"].n
    n_ep = bench.settings.get("n_episodes")
    sample = (f"{n_first} first approaches per agent: the {n_ep} headline episodes' and "
              f"{n_first - n_ep} more episodes on the next test seeds stopped after their first "
              f"approach (`{bench.settings.get('first_seeds', '')}`)"
              if bench.first_approaches and n_ep is not None and n_first > n_ep else
              f"the first approaches of the {n_first} headline episodes")
    lines = ["### The first approach, post-stratified", "",
             f"On {sample}. The first approach of an episode (a fresh aircraft, budget full: "
             "the same estimand for every agent, whatever its memory; common random numbers "
             "make it the same approach for both agents of a pair), a - b: its cost (c_unsafe, "
             "c_waveoff or c_bolter by its outcome, 0 for a trap) and unsafe outcomes per 1,000 "
             "first approaches, post-stratified on what always landing would give the approach "
             "(population shares from every start of the test records, 4 tracking-error draws "
             "each: " + ", ".join(f"{h} {100 * w:.1f} %" for h, w in sh.items()) + "; normal "
             "95 % intervals), beside the plain paired mean. Variance cut: 1 - (SD stratified "
             "/ SD plain)^2.", "",
             "| a - b | cost / approach, stratified | plain | variance cut | MDD | "
             "unsafe / 1,000 first approaches, stratified | plain |",
             "|---|---|---|---|---|---|---|"]
    for name, c in comps.items():
        ap = c.approach
        plain = ap["cost_plain"]
        if not ap["stratified"]:
            lines.append(f"| {name} | n/a (no episode in {', '.join(ap['missing_strata'])}) | "
                         f"{_pd(plain, 4)} | - | {plain.mdd:.4f} | n/a | "
                         f"{_pd(ap['unsafe_plain'], 1)} |")
            continue
        st = ap["cost"]
        cut = (1 - (st.sd / plain.sd) ** 2) if plain.sd > 0 else math.nan
        lines.append(f"| {name} | {_pd(st, 4)} | {_pd(plain, 4)} | "
                     + ("n/a" if not math.isfinite(cut) else f"{100 * cut:.0f} %")
                     + f" | {st.mdd:.4f} | {_pd(ap['unsafe'], 1)} | "
                     f"{_pd(ap['unsafe_plain'], 1)} |")
    return lines + [""]


def matched_safety(bench: BenchmarkResult) -> list[dict[str, Any]]:
    """For each :data:`RATIO_TABLE` pair: both predictors' wave-offs per approach at the same
    unsafe rate per episode (b's selected setting's), read off their test margin curves
    (:func:`agents.comparison.matched_safety_waveoffs`; NaN where a curve does not reach it)."""
    from agents.comparison import matched_safety_waveoffs

    out = []
    for key in RATIO_TABLE:
        a, b = key.split(" - ")
        if a not in bench.predictors or b not in bench.predictors:
            continue

        def curve(p: str) -> list[tuple[float, float]]:
            return [(q.summary["unsafe_landing_rate"].value, q.details["wave_off_rate"].value)
                    for q in bench.predictors[p].test_margins]

        ca, cb = curve(a), curve(b)
        if not ca or not cb:
            continue
        level = bench.predictors[b].test_selected.summary["unsafe_landing_rate"].value
        wa, wb = matched_safety_waveoffs(ca, cb, level)
        out.append({"a": a, "b": b, "unsafe_rate": level, "wave_off_rate_a": wa,
                    "wave_off_rate_b": wb})
    return out


def _matched_safety_lines(bench: BenchmarkResult) -> list[str]:
    rows = matched_safety(bench)
    if not rows:
        return []
    n = bench.settings.get("n_curve", bench.settings["n_episodes"])
    unsafe, waveoffs = metric("unsafe_landing_rate"), metric("wave_off_rate")
    lines = ["### At matched safety", "",
             "Wave-offs per approach of each predictor's threshold agent at the same unsafe "
             "landings per episode (b's selected setting's), interpolated along the margin "
             f"curves (test, {n} episodes per point; a point estimate; n/a: the curve does not "
             "reach that unsafe rate).", "",
             f"| a - b | {unsafe.heading} | {waveoffs.heading}, a | b |", "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['a']} - {r['b']} | {unsafe.format(r['unsafe_rate'])} | "
                     f"{waveoffs.format(r['wave_off_rate_a'])} | "
                     f"{waveoffs.format(r['wave_off_rate_b'])} |")
    return lines + [""]


def _gap(bench: BenchmarkResult) -> dict[str, dict[str, float]]:
    preds = bench.predictors
    if "none" not in preds or "oracle" not in preds:
        return {}
    cands = {p: r.test_selected.episodes for p, r in preds.items() if p not in ("none", "oracle")}
    return attainable_gap(preds["none"].test_selected.episodes,
                          preds["oracle"].test_selected.episodes, cands, bench.costs)


def resolution_lines(bench: BenchmarkResult) -> list[str]:
    """The comparisons with their power, the cost ratios, the anchored value, the selection's
    confirmation and the targets."""
    comps = bench.comparisons
    if not comps:
        return []
    n_rec = max((m.get("n_records", 0) for m in bench.row_metrics.values()), default=0)
    lines = [
        "## Does the benchmark resolve its comparisons?", "",
        f"Selected threshold agents, paired on the same {bench.settings['n_episodes']} test "
        "episodes (the env gives approach n of a seed the same start, deck window and tracking "
        "error whatever the agent did before: common random numbers). Cost intervals: 95 %, "
        f"bootstrap over the {n_rec} test records (the headline interval: it speaks of the "
        "sea, not of the records replayed), and over episodes in the next column. MDD: the "
        "minimum detectable difference in expected cost at 80 % power (alpha 0.05, two-sided) "
        "from the per-episode SD of the paired difference; 'for 0.01': the episodes that would "
        "detect a difference of 0.01. Per 1,000 approaches: paired ratio differences (record "
        "bootstrap). McNemar: episodes only a ended unsafely / only b (exact two-sided p). "
        "Break-even: the ratio c_unsafe / c_waveoff at which the two cost the same (n/a: no "
        "crossing at a positive ratio).", "",
        "| a - b | cost [records] | cost [episodes] | SD / episode | MDD | for 0.01 | "
        "unsafe / 1,000 app. | traps / 1,000 app. | wave-offs / 1,000 app. | McNemar | "
        "break-even |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, c in comps.items():
        mc = c.unsafe_episodes
        be = "n/a" if not math.isfinite(c.break_even_ratio) else f"{c.break_even_ratio:.0f}"
        lines.append(
            f"| {name} | {_pd(c.cost)} | [{c.cost_episode.low:+.3f}, {c.cost_episode.high:+.3f}]"
            f" | {c.cost.sd:.3f} | {c.cost.mdd:.4f} | {c.n_for_resolve} | "
            f"{_pd(c.unsafe_per_1000, 1)} | {_pd(c.traps_per_1000, 1)} | "
            f"{_pd(c.wave_offs_per_1000, 1)} | {mc.a_only} / {mc.b_only} (p {mc.p_value:.2g}) | "
            f"{be} |")
    lines.append("")
    lines += _first_approach_lines(bench)
    tab = [k for k in RATIO_TABLE if k in comps]
    if tab:
        ratios = [r["ratio"] for r in comps[tab[0]].cost_ratios]
        lines += ["### Across cost ratios", "",
                  "Paired cost difference per episode, a - b, with the unsafe outcome costing r "
                  "wave-offs (a bolter costs one wave-off; record bootstrap 95 %): where one "
                  "agent's fewer unsafe landings outweigh its extra wave-offs.", "",
                  "| a - b | " + " | ".join(f"r = {r:g}" for r in ratios) + " |",
                  "|---|" + "---|" * len(ratios)]
        for k in tab:
            lines.append(f"| {k} | " + " | ".join(_pd(r["difference"], 2)
                                                  for r in comps[k].cost_ratios) + " |")
        lines.append("")
    lines += _matched_safety_lines(bench)
    gap = _gap(bench)
    if gap:
        lines += ["### Value of the predictor, anchored at the true future", "",
                  "Fraction of the attainable gap each predictor's selected threshold closes: "
                  "(current state - predictor) / (current state - true-future threshold), the "
                  "true-future threshold being the same rule on a perfect deck forecast (what a "
                  "deck forecast can attain; record bootstrap 95 %). The oracle agent also knows "
                  "the aircraft's own future path; the part of its gap no deck forecast closes "
                  "is the last comparison above (true-future threshold - oracle agent).", "",
                  "| predictor | attainable gap closed |", "|---|---|"]
        for p, g in gap.items():
            v = ("n/a" if not math.isfinite(g["value"]) else
                 f"{g['value']:.2f} [{g['low']:.2f}, {g['high']:.2f}]")
            lines.append(f"| {_label(p)} | {v} |")
        lines.append("")
    conf = _confirmation_lines(bench)
    if conf:
        lines += ["### Selection", "",
                  "Each sweep's cheapest point is re-run beside the default on "
                  f"{bench.settings.get('n_confirm', 'n/a')} fresh validation episodes "
                  f"(`{bench.settings.get('confirm_seeds', '')}`, paired; not the sweep's, so "
                  "the winner is not re-scored on the luck that made it win); it replaces the "
                  "default only when the paired 95 % interval lies below 0.", ""]
        lines += conf + [""]
    lines += target_lines(bench)
    return lines


def targets(bench: BenchmarkResult) -> dict[str, Any]:
    """The issue's targets, computed: each ``{"met": bool | None, "detail": str}``."""
    comps = bench.comparisons
    out: dict[str, Any] = {}
    n_min = min((m["n_episodes"] for m in bench.row_metrics.values()), default=0)
    out["n_episodes"] = {"met": n_min >= HEADLINE_EPISODES,
                         "detail": f"fewest test episodes in a headline row: {n_min} (target "
                                   f">= {HEADLINE_EPISODES})"}
    trunc = max((m["truncated_share"] for m in bench.row_metrics.values()), default=0.0)
    out["truncated_share"] = {"met": trunc == 0.0,
                              "detail": f"largest truncated share: {100 * trunc:.1f} %"}
    c = comps.get("ar - sine")
    if c is not None:
        out["ar_vs_sine_resolved"] = {
            "met": c.resolved,
            "detail": f"AR - sine: cost {_pd(c.cost)}, unsafe per 1,000 approaches "
                      f"{_pd(c.unsafe_per_1000, 1)} (record bootstrap)"}
    c = comps.get("ar - oracle")
    if c is not None:
        # the issue allows the approach-level equivalent: the plain paired mean over the first
        # approaches (the estimator whose variance does not depend on a choice of strata)
        ap = c.approach["cost_plain"] if c.approach is not None else None
        mdd = c.cost.mdd if ap is None else ap.mdd
        detail = (f"MDD of AR - true future per episode: {c.cost.mdd:.4f} (per-episode SD "
                  f"{c.cost.sd:.3f}, {c.n_episodes} episodes)")
        if ap is not None:
            detail += (f"; per first approach: {ap.mdd:.4f} (SD {ap.sd:.3f}, {ap.n} first "
                       "approaches, the approach-level equivalent)")
        out["mdd_ar_vs_true_future"] = {"met": bool(mdd <= RESOLVE_COST),
                                        "detail": detail + f"; target <= {RESOLVE_COST:g}"}
    det = bench.extra.get("determinism")
    if det is not None:
        out["determinism"] = {"met": bool(det["identical"]), "detail": det["detail"]}
    return out


def target_lines(bench: BenchmarkResult) -> list[str]:
    t = targets(bench)
    if not t:
        return []
    lines = ["### Targets (issue 22, computed)", ""]
    for key, v in t.items():
        lines.append(f"- `{key}`: **{'met' if v['met'] else 'not met'}**: {v['detail']}.")
    return lines + [""]


def resolution_json(bench: BenchmarkResult) -> dict[str, Any]:
    """The ``power`` block (one entry per comparison), the per-row metrics, the anchored
    value, the confirmations and the targets, JSON-ready."""
    return to_jsonable({
        "power": {k: c.to_dict() for k, c in bench.comparisons.items()},
        "row_metrics": bench.row_metrics,
        "attainable_gap_closed": _gap(bench),
        "matched_safety": matched_safety(bench),
        "confirmations": {p: r.confirmation.to_dict() for p, r in bench.predictors.items()
                          if r.confirmation is not None},
        "targets": targets(bench),
    })
