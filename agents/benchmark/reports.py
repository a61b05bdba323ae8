"""Report writing: results tables (text and markdown), JSON, per-episode CSV and PNG plots.

:func:`write_report` writes ``<dir>/decisions.md`` and ``<dir>/decisions/{results.json,
episodes.csv.gz, summary.csv, tradeoff.png, value_of_predictor.png}`` (the layout of
``docs/benchmarks/``); :func:`write_sweep` writes ``<dir>/{sweep.json, episodes.csv, summary.csv,
tradeoff.png}``. Each set is
written as a whole with one run id in every file (:class:`predictor._lib.atomic_io.ReportSet`: the
markdown footer, the JSON field ``run``, which also holds the provenance, the CSV column
``run_id``, the PNG text chunks).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.benchmark.decisions import BenchmarkResult, Row, best_deployable, deployable
from agents.benchmark.report_parts import PREDICTOR_LABELS as PREDICTOR_LABELS
from agents.benchmark.report_parts import cost as _cost
from agents.benchmark.report_parts import is_rotorcraft as is_rotorcraft
from agents.benchmark.report_parts import label as _label
from agents.benchmark.report_parts import (
    save_figure,
    setting,
    subplots,
    tradeoff_figure,
    unsafe_shown,
    x_value,
)
from agents.benchmark.resolution_report import (
    per_approach_lines,
    resolution_json,
    resolution_lines,
)
from agents.benchmark.risk_report import plot_risk_tradeoff, risk_json, risk_lines
from agents.benchmark.sweep import SweepResult
from agents.benchmark.verdicts import compare_costs, rank_with_ties, window_optimum
from agents.evaluation import (
    SUMMARY_KEYS,
    VALIDATION_SEEDS,
    Costs,
    EpisodeRecord,
    paired_cost_difference,
)
from agents.metrics import metric
from agents.stats import Estimate
from deck_env import ROTORCRAFT_ENV_ID
from predictor._lib.atomic_io import ReportSet
from predictor._lib.jsonable import to_jsonable

#: The folder of the decisions report's JSON, CSV and plots, beside ``decisions.md``.
REPORT_SUBDIR = "decisions"
#: Columns of ``episodes.csv`` (one line per episode of each evaluated agent).
EPISODE_COLUMNS: tuple[str, ...] = (
    "run_id", "group", "agent", "predictor", "params", "seed", "outcomes", "n_approaches",
    "n_wave_offs", "n_bolters", "recovered", "unsafe", "budget_exhausted",
    "missed_opportunities", "elapsed_s", "recovery_time_s", "terminated", "truncated",
    "total_reward", "n_steps", "cost",
)

#: The results tables' metric columns (:mod:`agents.metrics`: one label and unit each).
COLUMNS: tuple[str, ...] = (
    "safe_recovery_rate", "unsafe_landing_rate", "unsafe_per_landing", "wave_offs_per_recovery",
    "bolters_per_recovery", "budget_exhausted_rate", "mean_time_to_recovery_s",
    "missed_opportunity_rate", "expected_cost",
)


def _cell(row: Row, key: str, short: bool = False) -> str:
    """``row``'s ``key`` in its display unit (:mod:`agents.metrics`), with its 95 % interval
    unless ``short``."""
    if key == "unsafe_per_landing":
        value = row.summary["unsafe_landing_rate"].per_landing
    else:
        value = row.summary[key]
    if value is None:
        return "n/a"
    m = metric(key)
    return m.format(value.value) if short else m.format(value.value, value.low, value.high)


def _format_params(params: Mapping[str, Any], skip: str | None = None) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                     for k, v in params.items() if k != skip)


def _params(row: Row) -> str:
    return _format_params(row.params)


def _fixed_width(head: Sequence[str], body: Sequence[Sequence[Any]]) -> str:
    """``head`` and ``body`` as left-aligned columns two spaces apart, a rule under ``head``."""
    widths = [max(len(str(x)) for x in col) for col in zip(head, *body, strict=True)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(line, widths, strict=True)).rstrip()
             for line in [head, *body]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def text_table(rows: Sequence[Row]) -> str:
    """A fixed-width table of point estimates (for the terminal)."""
    head = ["agent", "predictor", "params"] + [metric(k).heading for k in COLUMNS]
    return _fixed_width(head, [[r.agent, r.predictor, _params(r)]
                               + [_cell(r, k, short=True) for k in COLUMNS] for r in rows])


#: The sweep table's metric columns (:func:`sweep_text_table`).
SWEEP_COLUMNS: tuple[str, ...] = ("unsafe_landing_rate", "wave_off_rate", "missed_opportunity_rate",
                                  "safe_recovery_rate", "expected_cost")


def sweep_text_table(sweep: SweepResult) -> str:
    """A fixed-width table of a sweep's points (and the oracle agent) for the terminal, under the
    same labels and units as :func:`text_table` (:mod:`agents.metrics`)."""
    def cells(point: Any) -> list[str]:
        out = []
        for k in SWEEP_COLUMNS:
            v = point.details[k] if k == "wave_off_rate" else point.summary[k]
            out.append(metric(k).format(v.value, v.low, v.high))
        return out

    head = ["predictor", sweep.param, "other params"] + [metric(k).heading for k in SWEEP_COLUMNS]
    body = [[_label(p.predictor), f"{p.value:g}",
             _format_params(p.params, skip=sweep.param) or "-", *cells(p)]
            for p in sweep.points]
    if sweep.oracle is not None:
        body.append(["oracle agent", "-", "-", *cells(sweep.oracle)])
    return _fixed_width(head, body)


def markdown_table(rows: Sequence[Row]) -> str:
    """The results as a markdown table with 95 % intervals."""
    head = ["agent", "predictor", "params"] + [metric(k).heading for k in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r.agent, _label(r.predictor), _params(r)]
        cells += [_cell(r, k) for k in COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# -- plots -----------------------------------------------------------------------------------


def plot_tradeoff(sweep: SweepResult, path: str | os.PathLike,
                  metadata: Mapping[str, str] | None = None) -> Path:
    """Unsafe-landing rate vs wave-off rate and vs missed-opportunity rate, one curve per
    predictor, with the oracle agent as a star; Wilson 95 % bars on the unsafe rate."""
    def draw(ax: Any, xkey: str) -> None:
        for pred in sweep.predictors:
            pts = sweep.curve(pred)
            xs = [x_value(p, xkey) for p in pts]
            shown = [unsafe_shown(p) for p in pts]
            ys = [y for y, _, _ in shown]
            lo = [y - low for y, low, _ in shown]
            hi = [high - y for y, _, high in shown]
            line = ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", ms=4, capsize=0, lw=1.2,
                               elinewidth=0.6, alpha=0.9,
                               label=_label(pred))
            # label the loosest and tightest margins
            for p, x, y in ((pts[0], xs[0], ys[0]), (pts[-1], xs[-1], ys[-1])):
                ax.annotate(f"{p.value:g}", (x, y), textcoords="offset points", xytext=(3, 3),
                            fontsize=7, color=line[0].get_color())

    return tradeoff_figure(draw, sweep.oracle, f"Threshold sweep over {sweep.param} "
                           f"({len(sweep.seeds)} {sweep.split} episodes per point; numbers: "
                           "first and "
                           "last value)", path, metadata)


def plot_value_of_predictor(vop: dict[str, Estimate], path: str | os.PathLike,
                            metadata: Mapping[str, str] | None = None) -> Path:
    """Bar chart of the fraction of the current-state -> oracle gap each predictor closes."""
    names = list(vop)
    vals = [vop[n].value for n in names]
    err = [[v - vop[n].low for n, v in zip(names, vals, strict=True)],
           [vop[n].high - v for n, v in zip(names, vals, strict=True)]]
    fig, ax = subplots(figsize=(7, 4))
    ax.bar([_label(n) for n in names], vals, yerr=err, capsize=4,
           color="tab:blue", alpha=0.8)
    ax.axhline(0, color="k", lw=0.8)
    ax.axhline(1, color="k", lw=0.8, ls="--")
    ax.set_ylabel("fraction of cost gap closed")
    ax.set_title("Value of the predictor (best threshold; bootstrap 95 %)")
    ax.tick_params(axis="x", rotation=20)
    return save_figure(fig, path, metadata)


# -- JSON / markdown -------------------------------------------------------------------------


def baseline_label(rotorcraft: bool) -> str:
    """The row name of the ``"none"`` predictor's rule: the current-state threshold agent, or
    the Energy Index agent in the rotorcraft env."""
    return "energy-index" if rotorcraft else "current-state"


def findings(bench: BenchmarkResult) -> list[str]:
    """The statements of the report, each decided from the numbers by
    :mod:`agents.benchmark.verdicts`."""
    out = []
    w = not is_rotorcraft(bench)
    sel = {p: r.test_selected for p, r in bench.predictors.items()}
    order = sorted(sel, key=lambda p: _cost(sel[p]).value)
    out.append("Selected threshold per predictor (chosen on validation), expected cost on the "
               "test episodes, cheapest first: " + ", ".join(
                   f"{_label(p)} {_cost(sel[p]).value:.3f} [{_cost(sel[p]).low:.3f}, "
                   f"{_cost(sel[p]).high:.3f}] ({setting(bench.predictors[p].selected, w)})"
                   for p in order) + ".")
    never = [p for p, r in bench.predictors.items() if r.never_lands]
    if never:
        out.append("These selected settings never land (they wave off every approach): "
                   + ", ".join(_label(p) for p in never) + ".")
    o = _cost(bench.oracle)
    out.append(f"Oracle agent (the true future of both choices): expected cost {o.value:.3f} "
               f"[{o.low:.3f}, {o.high:.3f}].")
    if "sine-paper" in sel:
        for p in deployable(bench):
            if p == "sine-paper":
                continue
            d = bench.difference(sel[p].episodes, sel["sine-paper"].episodes)
            out.append("Against the paper's method: " + compare_costs(
                f"{_label(p)} ({setting(bench.predictors[p].selected, w)})",
                f"sine (paper) ({setting(bench.predictors['sine-paper'].selected, w)})",
                d).sentence + ".")
    best = best_deployable(bench)
    for p in deployable(bench):
        if p != best:
            d = bench.difference(sel[p].episodes, sel[best].episodes)
            out.append(f"Against the best deployable predictor on validation ({_label(best)}): "
                       + compare_costs(_label(p), _label(best), d).sentence + ".")
    return out


def window_lines(bench: BenchmarkResult, plots_dir: str) -> list[str]:
    """The decision-window section: the test cost of each window at the selected margin, and
    where the optimum lies (:func:`agents.benchmark.verdicts.window_optimum`)."""
    windows = bench.settings["windows"]
    if not windows:
        return []
    lines = [
        "## Decision window",
        "",
        "Expected cost on the test episodes (unsafe landings per episode, wave-offs per "
        "approach) of each predictor's threshold agent, at its selected margin, when it may wave "
        "off only in the last W seconds before the nominal touchdown. A wave-off called late "
        "may no longer clear the deck (the env flies the manoeuvre), an early one waves off on a "
        "worse forecast. The window each predictor uses was selected on validation (marked *).",
        "",
        "| predictor | " + " | ".join(f"W = {w:g} s" for w in windows) + " |",
        "|---|" + "---|" * len(windows),
    ]
    verdicts = []
    for p, r in bench.predictors.items():
        pts = sorted(r.test_windows, key=lambda q: q.value)
        cells = []
        for q in pts:
            c = _cost(q).value
            star = "*" if q.value == r.selected["decision_window_s"] else ""
            cells.append(f"{c:.3f}{star} ({100 * q.summary['unsafe_landing_rate'].value:.1f} %, "
                         f"{100 * q.details['wave_off_rate'].value:.0f} %)")
        lines.append(f"| {_label(p)} | " + " | ".join(cells) + " |")
        best = min(pts, key=lambda q: _cost(q).value)
        d_first = bench.difference(pts[0].episodes, best.episodes)
        d_last = bench.difference(pts[-1].episodes, best.episodes)
        verdicts.append(window_optimum(_label(p), [q.value for q in pts],
                                       [_cost(q).value for q in pts], d_first, d_last).sentence)
    lines += ["", "Where the optimum lies (computed; paired 95 % intervals against the cheapest "
              "window):", ""]
    lines += [f"- {v}." for v in verdicts]
    lines += ["", f"![decision window]({plots_dir}/decision_window.png)", ""]
    return lines


def ranking_lines(bench: BenchmarkResult) -> list[str]:
    """Forecast error at the decision's leads next to the decision cost, with both rankings."""
    preds = [p for p in bench.predictors if bench.predictors[p].forecast_rmse]
    if not preds:
        return []
    leads = sorted(next(iter(bench.predictors[p].forecast_rmse for p in preds)))
    windows = sorted({bench.predictors[p].selected["decision_window_s"] for p in preds})
    # the lead the decision needs: the selected window's, taken at the nearest tabulated lead
    need = {p: min(leads, key=lambda x: abs(x - bench.predictors[p].selected[
        "decision_window_s"])) for p in preds}
    ref = min(leads, key=lambda x: abs(x - float(np.median([need[p] for p in preds]))))
    rmse = {p: bench.predictors[p].forecast_rmse[ref] for p in preds}
    costs = {p: _cost(bench.predictors[p].test_selected).value for p in preds}
    cheapest = min(costs, key=costs.get)
    diffs = {p: bench.difference(bench.predictors[p].test_selected.episodes,
                                 bench.predictors[cheapest].test_selected.episodes)
             for p in preds}
    cost_rank = {n: (r, t) for n, r, t in rank_with_ties(costs, diffs)}
    rmse_rank = {n: i + 1 for i, n in enumerate(sorted(rmse, key=rmse.get))}
    lines = [
        "## Forecast error where the decision needs it, and the decision it buys",
        "",
        f"RMSE of the forecast deck height at the target [m] over every decision time of the "
        f"test records, at each lead; the selected decision windows are "
        f"{', '.join(f'{w:g} s' for w in windows)}, so the ranking uses the {ref:g} s lead. "
        "Cost rank: by the selected threshold's test cost; = marks a tie with the cheapest "
        "(paired 95 % interval of the difference includes 0).",
        "",
        "| predictor | " + " | ".join(f"{x:g} s" for x in leads)
        + " | expected cost (selected) | rank by RMSE | rank by cost |",
        "|---|" + "---|" * (len(leads) + 3),
    ]
    for p in sorted(preds, key=lambda q: cost_rank[q][0]):
        c = _cost(bench.predictors[p].test_selected)
        r, tied = cost_rank[p]
        lines.append(f"| {_label(p)} | " + " | ".join(
            f"{bench.predictors[p].forecast_rmse[x]:.3f}" for x in leads)
            + f" | {c.value:.3f} [{c.low:.3f}, {c.high:.3f}] | {rmse_rank[p]} | "
            f"{r}{' =' if tied and r > 1 else ''} |")
    agree = [p for p in preds if rmse_rank[p] == cost_rank[p][0]]
    lines += ["", (f"The two rankings agree for {len(agree)} of {len(preds)} predictors"
                   + (f" ({', '.join(_label(p) for p in agree)})" if agree else "") + "."), ""]
    return lines


#: Unsafe landings per 1,000 episodes as a cost (the paired difference of that count).
UNSAFE_PER_1000 = Costs(c_unsafe=1000.0, c_waveoff=0.0, c_bolter=0.0, c_time=0.0, c_budget=0.0)


def foresight_lines(bench: BenchmarkResult, a: str = "ar", b: str = "oracle") -> list[str]:
    """The fixed-wing target of the carrier recovery issue, from the numbers: the selected
    threshold agents on ``a`` (AR) and ``b`` (the true future) separated in expected cost or in
    unsafe landings per 1,000 approaches, read from the resolving comparison
    (``bench.comparisons["a - b"]``: intervals from a bootstrap over the test records, with
    the minimum detectable difference); without it, paired episode bootstraps (unsafe landings
    per 1,000 episodes)."""
    if is_rotorcraft(bench) or a not in bench.predictors or b not in bench.predictors:
        return []
    la, lb = (f"the threshold agent on {_label(k)}" for k in (a, b))
    c = bench.comparisons.get(f"{a} - {b}")
    if c is not None:
        cost, d, unit = compare_costs(la, lb, c.cost), c.unsafe_per_1000, "approaches"
        how = (f"paired on {c.n_episodes} test episodes, 95 % intervals from a bootstrap over "
               f"the {c.cost.n_clusters} test records; the cost's minimum detectable difference "
               f"{c.cost.mdd:.3f}")
    else:
        ea, eb = (bench.predictors[k].test_selected.episodes for k in (a, b))
        cost = compare_costs(la, lb, bench.difference(ea, eb))
        d, unit = paired_cost_difference(ea, eb, costs=UNSAFE_PER_1000), "episodes"
        how = "paired episode bootstrap on the same test episodes"
    apart = d.low > 0 or d.high < 0
    met = cost.outcome in ("cheaper", "costlier") or apart
    return ["## Does foresight separate the agents?", "",
            f"Target (carrier recovery issue): {la} and {lb}, each with its selected setting, "
            f"separated in expected cost or in unsafe landings per 1,000 {unit} (paired 95 % "
            f"interval excludes 0; {how}): **{'met' if met else 'not met'}**.", "",
            f"- Cost: {cost.sentence}.",
            f"- Unsafe landings per 1,000 {unit}, {la} minus {lb}: {d.value:+.1f}, 95 % "
            f"[{d.low:+.1f}, {d.high:+.1f}]: "
            + ("separated." if apart else "a tie (the interval includes 0)."), ""]


def value_lines(bench: BenchmarkResult, plots_dir: str) -> list[str]:
    if not bench.value_of_predictor:
        return []
    lines = [
        "## Value of the predictor",
        "",
        "Fraction of the expected-cost gap between the "
        + ("Energy Index agent (no forecast)" if is_rotorcraft(bench)
           else "current-state threshold agent")
        + " and the oracle agent that each predictor's selected threshold agent closes on the "
        "test episodes (1 = the oracle agent, 0 = no better than the current state). The settings "
        "were selected on validation, so the paired bootstrap over test episodes (1000 "
        "resamples, seed 0) needs no re-selection.",
        "",
        "| predictor | gap closed [95 % interval] |",
        "|---|---|",
    ]
    for p, e in bench.value_of_predictor.items():
        val = "n/a" if not math.isfinite(e.value) else f"{e.value:.2f} [{e.low:.2f}, {e.high:.2f}]"
        lines.append(f"| {_label(p)} | {val} |")
    return lines + ["", f"![value of the predictor]({plots_dir}/value_of_predictor.png)", ""]


def result_json(bench: BenchmarkResult) -> dict[str, Any]:
    """Everything but the per-episode records, as JSON-ready data."""
    preds = {}
    for p, r in bench.predictors.items():
        preds[p] = {
            "selected": r.selected, "never_lands": r.never_lands,
            "forecast_rmse": {str(k): v for k, v in r.forecast_rmse.items()},
            "validation": [q.row() for q in r.validation_windows + r.validation_margins],
            "test": [q.row() for q in [r.test_default, r.test_selected] + r.test_windows
                     + r.test_margins],
        }
    return to_jsonable({
        "settings": bench.settings,
        "timings_s": bench.timings_s,
        "rows": [{"agent": r.agent, "predictor": r.predictor, "params": r.params,
                  "summary": r.summary, "details": r.details} for r in bench.rows],
        "predictors": preds,
        "value_of_predictor": bench.value_of_predictor,
        "findings": findings(bench),
        "policy_vs_best_threshold": bench.extra.get("policy_vs_best_threshold"),
        "extra": {k: v for k, v in bench.extra.items() if k != "policy_vs_best_threshold"},
        "risk_aware": risk_json(bench),
        **resolution_json(bench),
    })


def markdown_report(bench: BenchmarkResult, title: str = "Landing-decision benchmark",
                    preamble: str = "", plots_dir: str = "decisions") -> str:
    s = bench.settings
    costs = s["costs"]
    rotorcraft = is_rotorcraft(bench)
    lines = [f"# {title}", ""]
    if preamble:
        lines += [preamble.strip(), ""]
    margins = ", ".join(f"{m:g}" for m in s["margins"])
    selection = (
        f"each predictor's threshold agent's margin swept ({margins}; for `none` the Energy "
        "Index agent's; the rotorcraft has no decision window)" if rotorcraft else
        f"each predictor's threshold agent's decision window swept "
        f"({', '.join(f'{w:g} s' for w in s['windows'])}) at the default margin "
        f"{s['default_margin']:g}, then its margin ({margins}) at that window")
    lines += [
        "## Setup",
        "",
        f"- Selection on the validation split: {s['n_validation']} episodes per point "
        f"({s['validation_seeds']}); {selection}; the cheapest setting is re-run beside the "
        f"default on {s.get('n_confirm', s['n_validation'])} validation episodes "
        f"({s.get('confirm_seeds', s['validation_seeds'])}) and becomes the predictor's "
        "*selected* setting only when significantly cheaper (else the default is kept). "
        "Nothing is chosen on the test split.",
        f"- Report on the test split: {s['n_episodes']} episodes per table row ({s['seeds']}), "
        "the same seeds for every agent and predictor, paired approach by approach (common "
        "random numbers; no episode is truncated); the curves (decision window, trade-off) on "
        f"the first {s.get('n_curve', s['n_episodes'])} of them. 'threshold' rows use the "
        f"defaults ({setting({}, not rotorcraft)}), 'selected' rows the validation-selected "
        "setting (the same run when it is the default).",
        f"- Env kwargs: `{s['env_kwargs'] or '{}'}` (defaults of "
        f"`{'RotorcraftConfig' if rotorcraft else 'DeckLandingConfig'}` otherwise).",
        f"- Costs: c_unsafe={costs.c_unsafe:g}, c_waveoff={costs.c_waveoff:g}, "
        f"c_bolter={costs.c_bolter:g}, c_time={costs.c_time:g}/s, c_budget={costs.c_budget:g} "
        "(assumed; mirror the env's default rewards).",
        f"- Evaluation wall time: {bench.timings_s.get('total', float('nan')):g} s "
        f"({s['n_jobs']} process(es)).",
        "- Intervals: in the results table Wilson 95 % for rates and bootstrap 95 % over "
        "episodes (1000 resamples, seed 0) for ratios, means and costs; the per-approach "
        "rates and the comparisons below add a bootstrap over the test records (2000 "
        "resamples); differences between rows are paired (same seeds).",
        "",
        "## Results (test split)",
        "",
        markdown_table(bench.rows),
        "",
        "## Findings (computed from the numbers above)",
        "",
    ]
    lines += [f"- {f}" for f in findings(bench)]
    lines += [""]
    lines += per_approach_lines(bench)
    lines += resolution_lines(bench)
    lines += window_lines(bench, plots_dir)
    lines += ranking_lines(bench)
    lines += foresight_lines(bench)
    lines += ["## Trade-off curves", "",
              "Test episodes; each predictor's margin swept"
              + ("." if rotorcraft else " at its selected window."), "",
              f"![trade-off curves]({plots_dir}/tradeoff.png)", ""]
    lines += value_lines(bench, plots_dir)
    lines += risk_lines(bench, plots_dir)
    return "\n".join(lines) + "\n"


def _save_cost_plot(fig: Any, ax: Any, xlabel: str, ylabel: str, title: str,
                    path: str | os.PathLike, metadata: Mapping[str, str] | None) -> Path:
    """Finish a plot of the expected cost per episode (log scale, grid, legend) and save it."""
    ax.set(xlabel=xlabel, ylabel=ylabel, yscale="log", title=title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return save_figure(fig, path, metadata)


def plot_decision_window(bench: BenchmarkResult, path: str | os.PathLike,
                         metadata: Mapping[str, str] | None = None) -> Path:
    """Expected cost against the decision window per predictor: test (solid, with bootstrap 95 %
    bars) and validation (dashed; the selection's data)."""
    fig, ax = subplots(figsize=(8, 4.8))
    for p, r in bench.predictors.items():
        pts = sorted(r.test_windows, key=lambda q: q.value)
        xs = [q.value for q in pts]
        ys = [_cost(q).value for q in pts]
        err = [[y - _cost(q).low for y, q in zip(ys, pts, strict=True)],
               [_cost(q).high - y for y, q in zip(ys, pts, strict=True)]]
        line = ax.errorbar(xs, ys, yerr=err, marker="o", ms=4, lw=1.3, capsize=2,
                           label=_label(p))
        val = sorted(r.validation_windows, key=lambda q: q.value)
        ax.plot([q.value for q in val], [_cost(q).value for q in val], ls="--", lw=0.8,
                color=line[0].get_color(), alpha=0.7)
    o = _cost(bench.oracle).value
    ax.axhline(o, color="k", ls=":", lw=1, label="oracle agent")
    return _save_cost_plot(fig, ax, "decision window W [s before nominal touchdown]",
                           "expected cost per episode",
                           "Decision window: test (solid, 95 %) and validation (dashed)",
                           path, metadata)


def episodes_csv(groups: Iterable[tuple[str, str, str, Mapping[str, Any],
                                        Sequence[EpisodeRecord]]],
                 costs: Costs, run_id: str) -> str:
    """CSV text, one line per episode: ``groups`` yields ``(group, agent, predictor, params,
    episodes)``; columns :data:`EPISODE_COLUMNS` (outcomes joined by ``;``, params as JSON)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(EPISODE_COLUMNS)
    for group, agent, predictor, params, episodes in groups:
        p = json.dumps(to_jsonable(dict(params)), sort_keys=True)
        for e in episodes:
            w.writerow([run_id, group, agent, predictor, p, e.seed, ";".join(e.outcomes),
                        e.n_approaches, e.n_wave_offs, e.n_bolters, e.recovered, e.unsafe,
                        e.budget_exhausted, e.missed_opportunities, repr(e.elapsed_s),
                        "" if e.recovery_time_s is None else repr(e.recovery_time_s),
                        e.terminated, e.truncated, repr(e.total_reward), e.n_steps,
                        repr(e.cost(costs))])
    return buf.getvalue()


def summary_csv(groups: Iterable[tuple[str, str, str, Mapping[str, Any],
                                       Mapping[str, Any]]], run_id: str) -> str:
    """CSV text, one line per evaluated agent: ``groups`` yields ``(group, agent, predictor,
    params, summary)`` with ``summary`` an evaluation summary (:data:`agents.evaluation.
    SUMMARY_KEYS`); per metric its value and 95 % interval under the summary's own names and
    units (rates as fractions, times in s, costs per episode), beside ``episodes.csv``."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["run_id", "group", "agent", "predictor", "params", "n_episodes",
                *[f"{k}{s}" for k in SUMMARY_KEYS for s in ("", "_low", "_high")]])
    for group, agent, predictor, params, summary in groups:
        n = getattr(summary.get("expected_cost"), "n", "")
        cells = []
        for k in SUMMARY_KEYS:
            v = summary.get(k)
            cells += ["", "", ""] if v is None else [repr(float(v.value)), repr(float(v.low)),
                                                     repr(float(v.high))]
        w.writerow([run_id, group, agent, predictor,
                    json.dumps(to_jsonable(dict(params)), sort_keys=True), n, *cells])
    return buf.getvalue()


def write_gzip_text(path: str | os.PathLike, text: str) -> None:
    """``text`` as UTF-8 in a gzip file whose bytes depend on the text only (no file name, time
    stamp 0), so a re-run with the same numbers writes the same file."""
    import gzip

    with open(path, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", filename="",
                                                 mtime=0) as gz:
        gz.write(text.encode("utf-8"))


def _sweep_groups(sweep: SweepResult) -> list[tuple[str, str, str, dict, tuple]]:
    base = baseline_label(sweep.env_id == ROTORCRAFT_ENV_ID)
    out = [("sweep", base if p.predictor == "none" else "threshold", p.predictor,
            dict(p.params), p.episodes) for p in sweep.points]
    if sweep.oracle is not None:
        out.append(("sweep", "oracle agent", "-", {}, sweep.oracle.episodes))
    return out


def learning_curve(bench: BenchmarkResult) -> dict[str, Any] | None:
    """The learning curve of the report's policy (``bench.extra["policy_config"]``, a config of
    :func:`agents.policy.train_policy`) with its selected checkpoint and the best threshold's
    cost on the same validation episodes; ``None`` without one."""
    val = (bench.extra.get("policy_config") or {}).get("validation") or {}
    if not val.get("curve"):
        return None
    point = bench.predictors[best_deployable(bench)].selected_validation
    ref = threshold_cost_on(point, list(VALIDATION_SEEDS[:int(val["n_episodes"])]), bench.costs)
    return {"curve": val["curve"], "selected": val.get("selected_timesteps"), "reference": ref}


def write_report(bench: BenchmarkResult, out_dir: str | os.PathLike, *,
                 title: str = "Landing-decision benchmark", preamble: str = "",
                 appendix: str = "") -> dict[str, Path]:
    """Write ``decisions.md`` and ``decisions/{results.json,episodes.csv.gz,summary.csv,*.png}``
    under
    ``out_dir`` as one :class:`~predictor._lib.atomic_io.ReportSet` (nothing is replaced until every
    file is complete; one run id in all of them; the value-of-predictor plot of an earlier run
    is removed when this run has none). ``episodes.csv.gz`` (gzip, reproducible: no time stamp)
    holds every episode of the table's
    rows (group ``table``) and of the sweep points (group ``sweep``)."""
    sub = REPORT_SUBDIR
    costs = bench.settings["costs"]
    with ReportSet(out_dir) as rs:
        meta = rs.png_metadata
        plot_tradeoff(bench.sweep, rs.path(f"{sub}/tradeoff.png"), meta)
        names = ["tradeoff", "json", "episodes", "summary", "markdown"]
        if bench.settings["windows"]:
            plot_decision_window(bench, rs.path(f"{sub}/decision_window.png"), meta)
            names.insert(1, "decision_window")
        else:
            rs.remove(f"{sub}/decision_window.png")
        curve = learning_curve(bench)
        if curve is not None:
            plot_learning_curve(curve["curve"], rs.path(f"{sub}/learning_curve.png"),
                                selected=curve["selected"], reference=curve["reference"],
                                metadata=meta)
            names.insert(1, "learning_curve")
        else:
            rs.remove(f"{sub}/learning_curve.png")
        if bench.value_of_predictor:
            plot_value_of_predictor(bench.value_of_predictor,
                                    rs.path(f"{sub}/value_of_predictor.png"), meta)
            names.insert(1, "value_of_predictor")
        else:
            rs.remove(f"{sub}/value_of_predictor.png")
        if bench.risk_aware:
            plot_risk_tradeoff(bench, rs.path(f"{sub}/risk_tradeoff.png"), meta)
            names.insert(1, "risk_tradeoff")
        else:
            rs.remove(f"{sub}/risk_tradeoff.png")
        rs.path(f"{sub}/results.json").write_text(
            json.dumps(dict(result_json(bench), run=rs.stamp(),
                            provenance=to_jsonable(dict(rs.stamp()["provenance"]))),
                       indent=1) + "\n", encoding="utf-8")
        table = [("table", r.agent, r.predictor, r.params, r.episodes) for r in bench.rows]
        base = baseline_label(is_rotorcraft(bench))
        curves = [(f"{split} {q.param}", base if q.predictor == "none"
                   else "threshold", q.predictor, dict(q.params), q.episodes)
                  for r in bench.predictors.values()
                  for split, pts in (("validation", r.validation_windows + r.validation_margins),
                                     ("test", r.test_windows + r.test_margins))
                  for q in pts]
        curves += [(f"{split} {q.param}", "risk-aware", q.predictor, dict(q.params), q.episodes)
                   for r in bench.risk_aware.values()
                   for split, pts in (("validation", r.validation_windows + r.validation_alphas),
                                      ("test", [r.test_selected] + r.test_alphas))
                   for q in pts]
        write_gzip_text(rs.path(f"{sub}/episodes.csv.gz"),
                        episodes_csv(table + curves, costs, rs.run_id))
        rs.path(f"{sub}/summary.csv").write_text(summary_csv(
            [("table", r.agent, r.predictor, r.params, r.summary) for r in bench.rows],
            rs.run_id), encoding="utf-8")
        rs.remove(f"{sub}/episodes.csv")  # an earlier run's plain CSV
        md = markdown_report(bench, title=title, preamble=preamble, plots_dir=sub)
        if appendix:
            md += "\n" + appendix.strip() + "\n"
        rs.path("decisions.md").write_text(md + rs.footer(), encoding="utf-8")
    rel = {"tradeoff": f"{sub}/tradeoff.png", "decision_window": f"{sub}/decision_window.png",
           "value_of_predictor": f"{sub}/value_of_predictor.png",
           "risk_tradeoff": f"{sub}/risk_tradeoff.png",
           "learning_curve": f"{sub}/learning_curve.png",
           "json": f"{sub}/results.json", "episodes": f"{sub}/episodes.csv.gz",
           "summary": f"{sub}/summary.csv", "markdown": "decisions.md"}
    return {k: rs.target(rel[k]) for k in names}


def write_sweep(sweep: SweepResult, out_dir: str | os.PathLike) -> dict[str, Path]:
    """Write ``sweep.json``, ``episodes.csv``, ``summary.csv`` and ``tradeoff.png`` under
    ``out_dir`` as one
    :class:`~predictor._lib.atomic_io.ReportSet` (one run id and the provenance in every file)."""
    with ReportSet(out_dir) as rs:
        plot_tradeoff(sweep, rs.path("tradeoff.png"), rs.png_metadata)
        oracle = None if sweep.oracle is None else sweep.oracle.row()
        data = {"param": sweep.param, "points": sweep.rows(), "oracle_agent": oracle,
                "n_episodes": len(sweep.seeds), "env_kwargs": sweep.env_kwargs,
                "run": rs.stamp()}
        rs.path("sweep.json").write_text(
            json.dumps(to_jsonable(data), indent=1) + "\n", encoding="utf-8")
        rs.path("episodes.csv").write_text(
            episodes_csv(_sweep_groups(sweep), sweep.costs, rs.run_id), encoding="utf-8")
        base = baseline_label(sweep.env_id == ROTORCRAFT_ENV_ID)
        groups = [("sweep", base if p.predictor == "none" else "threshold", p.predictor,
                   dict(p.params), p.summary) for p in sweep.points]
        if sweep.oracle is not None:
            groups.append(("sweep", "oracle agent", "-", {}, sweep.oracle.summary))
        rs.path("summary.csv").write_text(summary_csv(groups, rs.run_id), encoding="utf-8")
    return {"tradeoff": rs.target("tradeoff.png"), "json": rs.target("sweep.json"),
            "episodes": rs.target("episodes.csv"), "summary": rs.target("summary.csv")}


#: The training budget of the report's policy [s] (issue 16: at most 10 minutes on this
#: 2-core machine); the report says whether the run kept it.
POLICY_BUDGET_S: float = 600.0


def threshold_cost_on(point: Any, seeds: Sequence[int], costs: Costs) -> float | None:
    """Mean cost of a sweep point's episodes on exactly ``seeds`` (``None`` unless the point has
    every one of them): a threshold agent's cost on the episodes a learning curve used."""
    by_seed = {e.seed: e for e in point.episodes}
    if not seeds or any(s not in by_seed for s in seeds):
        return None
    return float(np.mean([by_seed[s].cost(costs) for s in seeds]))


def plot_learning_curve(curve: Sequence[Mapping[str, Any]], path: str | os.PathLike, *,
                        selected: int | None = None, reference: float | None = None,
                        reference_label: str = "best threshold",
                        metadata: Mapping[str, str] | None = None) -> Path:
    """Validation expected cost (bootstrap 95 % band) against training timesteps, the selected
    checkpoint starred and a threshold agent's cost on the same validation episodes dashed."""
    xs = [p["timesteps"] for p in curve]
    ys = [p["expected_cost"] for p in curve]
    fig, ax = subplots(figsize=(8, 4.5))
    ax.fill_between(xs, [p["ci95"][0] for p in curve], [p["ci95"][1] for p in curve],
                    color="tab:blue", alpha=0.2, lw=0, label="bootstrap 95 %")
    ax.plot(xs, ys, "o-", color="tab:blue", ms=4, lw=1.3, label="policy (validation)")
    if selected is not None and selected in xs:
        i = xs.index(selected)
        ax.plot([xs[i]], [ys[i]], "*", color="tab:red", ms=14, label="selected checkpoint")
    if reference is not None:
        ax.axhline(reference, color="k", ls="--", lw=1,
                   label=f"{reference_label} (same episodes)")
    return _save_cost_plot(fig, ax, "training timesteps", "expected cost per episode (validation)",
                           "Learning curve: validation cost of each checkpoint", path, metadata)


def _policy_setup(agent: str, config: Mapping[str, Any], bench: BenchmarkResult) -> list[str]:
    """The paragraph saying how a policy of :func:`agents.policy.train_policy` was trained and
    selected, every number from its config."""
    val = config.get("validation") or {}
    opts = config.get("settings") or {}
    hp = config.get("hyperparams") or {}
    base = config.get("base")
    pred = (config.get("env_kwargs") or {}).get("predictor", "?")
    wall = float(config.get("wall_time_s") or math.nan)
    kept = "within" if wall <= POLICY_BUDGET_S else "over"
    text = (f"`{agent}`: {str(config.get('algo', '?'))} (sb3-contrib `MaskablePPO`, wave-off "
            f"masked where the env would ignore it) trained by `agents.policy.train_policy` for "
            f"{config.get('total_timesteps')} timesteps on {config.get('n_envs')} envs of the "
            f"train split, seed {config.get('seed')}, predictor `{pred}`; reward = minus the "
            f"report's cost (`reward_*` = {config.get('reward_kwargs')}), gamma "
            f"{hp.get('gamma')}, learning rate {hp.get('learning_rate')}, {hp.get('n_steps')} "
            f"steps x {config.get('n_envs')} envs per update, batch {hp.get('batch_size')}, "
            f"{hp.get('n_epochs')} epochs, clip {hp.get('clip_range')}, entropy "
            f"{hp.get('ent_coef')}, network {hp.get('policy_kwargs')}; observations "
            f"normalised: {opts.get('normalize')}; frame stack {opts.get('frame_stack')}; fields "
            f"{'all' if opts.get('fields') is None else opts.get('fields')}. ")
    if base is not None:
        how = {"commit": "decides, at each wave-off that agent calls, whether to wave off or to "
                         "commit to landing the approach (seeing the call as an input)",
               "depart": "sees that agent's action as one more input and learns where to do "
                         "the opposite"}.get(base.get("mode"), "learns where to depart from it")
        text += (f"Residual policy: it starts as the threshold agent on `{base['predictor']}` "
                 f"({setting(base['params'])}, the setting the benchmark selected on validation "
                 f"for that predictor) and {how}. ")
    text += (f"Training wall time {wall:g} s, {kept} the {POLICY_BUDGET_S:g} s budget. Model "
             "selection: the checkpoint with the lowest "
             + ("upper end of the bootstrap 95 % interval of the expected cost"
                if val.get("select") == "upper" else "expected cost")
             + f" on the validation split ({val.get('seeds')}, evaluated every "
             f"{opts.get('eval_freq')} timesteps), selected at {val.get('selected_timesteps')} "
             f"timesteps with validation cost "
             f"{float(val.get('selected_expected_cost', math.nan)):.4f}.")
    return [text, ""]


def policy_comparison(bench: BenchmarkResult, agent: str, config: dict[str, Any] | None = None,
                      title: str = "Learned policy against thresholds and the oracle",
                      plots_dir: str = REPORT_SUBDIR) -> str:
    """Markdown section comparing the ``agent`` row (a trained policy) with the selected
    threshold agent on its predictor, the best deployable selected threshold (chosen on
    validation) and the oracle agent: paired bootstrap differences of the expected cost and the
    verdicts of :func:`agents.benchmark.verdicts.compare_costs`; whether the policy met the target
    (cheaper than the best threshold on the test split, paired 95 % interval of the difference
    below 0), computed; the learning curve when ``config`` has one (a policy of
    :func:`agents.policy.train_policy`).

    Stores ``bench.extra["policy_vs_best_threshold"]`` = ``{"policy", "threshold",
    "cost_difference", "ci95"}`` with ``cost_difference`` = cost(policy) - cost(threshold)
    (negative: the policy is cheaper), which ``results.json`` holds at its top level, and
    ``bench.extra["policy_verdict"]``; a ``config`` with a learning curve is stored as
    ``bench.extra["policy_config"]`` (without its provenance), for :func:`write_report`."""
    row = next(r for r in bench.rows if r.agent == agent)
    comparisons: list[tuple[str, str, Any]] = []
    same = bench.predictors.get(row.predictor)
    if same is not None:
        comparisons.append((f"selected threshold on {_label(row.predictor)} "
                            f"({setting(same.selected)})", row.predictor, same.test_selected))
    best = best_deployable(bench)
    if best != row.predictor:
        r = bench.predictors[best]
        comparisons.append((f"best threshold (on validation): {_label(best)} "
                            f"({setting(r.selected)})", best, r.test_selected))
    comparisons.append(("oracle agent", "-", bench.oracle))
    lines = [f"## {title}", ""]
    config = dict(config or {})
    if config.get("validation"):
        # the config (learning curve included) goes into results.json and the plot
        bench.extra["policy_config"] = {k: v for k, v in config.items() if k != "versions"}
        lines += _policy_setup(agent, config, bench)
    elif config:
        lines += [
            f"`{agent}`: {str(config.get('algo', '?')).upper()} trained by `agents.sb3.train` "
            f"for {config.get('total_timesteps')} timesteps on {config.get('n_envs')} envs of "
            f"the train split, seed {config.get('seed')}, predictor "
            f"`{config.get('env_kwargs', {}).get('predictor', 'sine')}`; model selection on the "
            f"validation split; training wall time {config.get('wall_time_s')} s.",
            "",
        ]
    heads = " | ".join(metric(k).heading for k in ("expected_cost", "safe_recovery_rate",
                                                    "unsafe_landing_rate"))
    lines += [f"| agent | {heads} | cost difference (policy - row), paired 95 % |",
              "|---|---|---|---|---|"]
    lines.append(f"| {agent} | {_cell(row, 'expected_cost')} | "
                 f"{_cell(row, 'safe_recovery_rate')} | {_cell(row, 'unsafe_landing_rate')} | - |")
    verdicts = []
    target = None
    for label, pred, p in comparisons:
        d = bench.difference(row.episodes, p.episodes)
        r = Row(label, pred, {}, p.summary, p.details)
        lines.append(f"| {label} | {_cell(r, 'expected_cost')} | "
                     f"{_cell(r, 'safe_recovery_rate')} | {_cell(r, 'unsafe_landing_rate')} | "
                     f"{d.value:+.3f} [{d.low:+.3f}, {d.high:+.3f}] |")
        verdict = compare_costs(agent, f"the {label}", d)
        verdicts.append(verdict.sentence)
        if pred == best and target is None:
            chosen = setting(bench.predictors[best].selected)
            bench.extra["policy_vs_best_threshold"] = {
                "policy": agent, "threshold": f"{best} ({chosen})",
                "cost_difference": d.value, "ci95": [d.low, d.high]}
            target = verdict
    lines += ["", "Verdict (computed): " + "; ".join(verdicts) + ".", ""]
    assert target is not None
    met = target.outcome == "cheaper"
    bench.extra["policy_verdict"] = {"target_met": met, "outcome": target.outcome,
                                     "sentence": target.sentence}
    lines += [f"**Target** (expected cost on the test split below the best threshold agent's, "
              f"the paired 95 % interval of the difference below 0): "
              f"**{'met' if met else 'not met'}** ({target.sentence}).", ""]
    curve = (config.get("validation") or {}).get("curve")
    if curve:
        lines += _curve_lines(bench, agent, config, best, met, plots_dir)
    return "\n".join(lines)


def _curve_lines(bench: BenchmarkResult, agent: str, config: Mapping[str, Any], best: str,
                 met: bool, plots_dir: str) -> list[str]:
    """The learning-curve table and plot, and on a missed target what the curve says."""
    val = config["validation"]
    curve = val["curve"]
    n = int(val.get("n_episodes") or 0)
    ref = threshold_cost_on(bench.predictors[best].selected_validation,
                            list(VALIDATION_SEEDS[:n]), bench.costs)
    cost = ("n/a (the benchmark's validation sweep did not run all of them)" if ref is None
            else f"{ref:.4f}")
    unsafe, budget = metric("unsafe_landing_rate"), metric("budget_exhausted_rate")
    lines = [f"Learning curve (validation split, {val.get('seeds')}; the best threshold, "
             f"{_label(best)} ({setting(bench.predictors[best].selected)}), costs {cost} on "
             "these episodes):", "",
             f"| timesteps | validation cost [95 %] | {unsafe.heading} | wave-offs / episode | "
             f"{budget.heading} | action 1 / episode |", "|---|---|---|---|---|---|"]
    for p in curve:
        star = " (selected)" if p["timesteps"] == val.get("selected_timesteps") else ""
        lines.append(f"| {p['timesteps']}{star} | {p['expected_cost']:.4f} "
                     f"[{p['ci95'][0]:.4f}, {p['ci95'][1]:.4f}] | "
                     f"{unsafe.format(p['unsafe_landing_rate'])} | "
                     f"{p['wave_offs_per_episode']:.3f} | "
                     f"{budget.format(p['budget_exhausted_rate'])} | "
                     f"{p.get('action1_per_episode', math.nan):.3f} |")
    mode = (config.get("base") or {}).get("mode")
    action1 = {"commit": "a commitment to land where the threshold agent called a wave-off",
               "depart": "a departure from the threshold agent's action"}.get(mode, "a wave-off")
    lines += ["", f"Action 1 / episode: {action1}, per validation episode.", "",
              f"![learning curve]({plots_dir}/learning_curve.png)", ""]
    if not met and ref is not None:
        sel = float(val["selected_expected_cost"])
        beats = sum(p["expected_cost"] < ref for p in curve)
        got = bench.extra["policy_vs_best_threshold"]
        why = (f"Why the target was missed, from the numbers: {beats} of {len(curve)} "
               f"checkpoints cost less than the best threshold on the validation episodes")
        if beats == 0:
            why += ": training never improved on the threshold agent there."
        else:
            why += (f" (the selected one {sel:.4f} against {ref:.4f}), but on the test "
                    f"episodes the difference is {got['cost_difference']:+.4f} with a paired "
                    f"95 % interval [{got['ci95'][0]:+.4f}, {got['ci95'][1]:+.4f}] that does "
                    "not lie below 0.")
        unsafe = None
        for p in curve:
            if p["timesteps"] == val.get("selected_timesteps"):
                unsafe = p["unsafe_landing_rate"]
        row_unsafe = next(r for r in bench.rows if r.agent == agent).summary[
            "unsafe_landing_rate"]
        if unsafe is not None:
            why += (f" Unsafe landings per episode of the selected checkpoint: "
                    f"{100 * unsafe:.2f} % on validation, {100 * row_unsafe.value:.2f} % on "
                    "test (each costs as much as "
                    f"{bench.costs.c_unsafe / bench.costs.c_waveoff:g} wave-offs).")
        lines += [why, ""]
    return lines
