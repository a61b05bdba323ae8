"""The risk-aware agent's section of ``decisions.md``, its JSON and its trade-off plot.

Every sentence is decided from the numbers: the paired cost difference against the selected
threshold agent on the same predictor and episodes
(:func:`agents.benchmark.verdicts.compare_costs`), the rates
(:func:`predictor._lib.verdicts.compare_rates`) and, where the risk-aware agent is not the
cheaper, the terms of the cost difference (:func:`agents.benchmark.risk.cost_components`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from agents.benchmark.report_parts import cost as _cost
from agents.benchmark.report_parts import label as _label
from agents.benchmark.report_parts import setting, tradeoff_figure, unsafe_shown, x_value
from agents.benchmark.risk import cost_components
from agents.benchmark.verdicts import compare_costs
from agents.metrics import metric
from predictor._lib.verdicts import compare_rates

__all__ = ["plot_risk_tradeoff", "risk_json", "risk_lines"]


def _risk_setting(params: Mapping[str, Any]) -> str:
    return f"alpha {params['alpha']:g}, window {params['decision_window_s']:g} s"


def risk_lines(bench: Any, plots_dir: str) -> list[str]:
    """The markdown section (empty when the benchmark ran no risk-aware agent)."""
    if not bench.risk_aware:
        return []
    costs = bench.costs
    alphas = ", ".join(f"{a:g}" for a in sorted({q.value for r in bench.risk_aware.values()
                                                 for q in r.validation_alphas}))
    lines = [
        "## Risk-aware agent against the best threshold agent",
        "",
        "`agents.RiskAwareAgent(alpha)` waves off (within its decision window) when the env's "
        "`p_unsafe` exceeds `alpha` and a wave-off called now is the lesser risk "
        "(`p_wave_off_contact < p_unsafe`); like the threshold agent it also waves off a "
        "predicted bolter. `p_unsafe` is the calibrated error of the deck-height forecast "
        "(split conformal on the validation records) run through the touchdown model "
        "(`forecast_intervals=True`, docs/benchmarks/env.md, deck-height intervals). Its "
        f"decision window and then `alpha` ({alphas}) were selected on the validation split "
        "exactly as the threshold margins were; both rows "
        "below are on the same test episodes. Differences are paired (same seeds), bootstrap "
        "95 %.",
        "",
        "| predictor | risk-aware (selected on validation) | expected cost | selected threshold "
        "| expected cost | difference (risk-aware - threshold) | verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    notes = []
    for p, r in bench.risk_aware.items():
        th = bench.predictors.get(p)
        a = _cost(r.test_selected)
        if th is None:
            lines.append(f"| {_label(p)} | {_risk_setting(r.selected)} | {a.value:.3f} "
                         f"[{a.low:.3f}, {a.high:.3f}] | - | - | - | no threshold row |")
            continue
        b = _cost(th.test_selected)
        d = bench.difference(r.test_selected.episodes, th.test_selected.episodes)
        v = compare_costs("risk-aware", "threshold", d)
        lines.append(f"| {_label(p)} | {_risk_setting(r.selected)} | {a.value:.3f} "
                     f"[{a.low:.3f}, {a.high:.3f}] | {setting(th.selected)} | {b.value:.3f} "
                     f"[{b.low:.3f}, {b.high:.3f}] | {d.value:+.3f} [{d.low:+.3f}, "
                     f"{d.high:+.3f}] | {v.outcome} |")
        met = d.value < 0
        status = ("met" if v.outcome == "cheaper" else
                  "met on the point estimate only" if met else "not met")
        note = (f"{_label(p)}: target (issue 14: the risk-aware agent's expected cost below the "
                f"best threshold agent's on the same predictor) **{status}**: {v.sentence}")
        if met and v.outcome != "cheaper":
            note += ("; the point estimate is lower but the paired interval includes 0, so the "
                     "difference is not established")
        eps_r, eps_t = r.test_selected.episodes, th.test_selected.episodes
        ku = sum(e.unsafe for e in eps_r)
        kt = sum(e.unsafe for e in eps_t)
        n = len(eps_r)
        note += ". Unsafe episodes: " + compare_rates("risk-aware", "threshold", ku, n, kt, n,
                                                       "unsafe-episode rate").sentence
        wa = sum(e.n_wave_offs for e in eps_r)
        na = sum(e.n_approaches for e in eps_r)
        wt = sum(e.n_wave_offs for e in eps_t)
        nt = sum(e.n_approaches for e in eps_t)
        note += "; wave-offs: " + compare_rates("risk-aware", "threshold", wa, na, wt, nt,
                                                 "wave-off rate per approach").sentence
        if not met:
            parts = cost_components(eps_r, eps_t, costs)
            order = sorted(parts, key=lambda k: -parts[k])
            note += (". Where the extra cost comes from (terms of the difference, per "
                     "episode): " + ", ".join(f"{k} {parts[k]:+.3f}" for k in order
                                              if abs(parts[k]) > 0) + "")
            va, vb = _cost(r.selected_validation), _cost(th.selected_validation)
            note += (f". On validation the two selected settings cost {va.value:.3f} "
                     f"(risk-aware) and {vb.value:.3f} (threshold), so the selection "
                     + ("already expected the threshold agent to be cheaper" if va.value >= vb.value
                        else "expected the risk-aware agent to be cheaper: the ranking did not "
                             "carry over to the test episodes"))
        notes.append(note + ".")
    lines += ["", "Verdicts (computed):", ""] + [f"- {n}" for n in notes] + [""]
    rates = [metric(k) for k in ("unsafe_landing_rate", "wave_off_rate",
                                 "missed_opportunity_rate")]
    lines += ["Test-split trade-off of `alpha` at each predictor's selected window:", "",
              "| predictor | alpha | expected cost | " + " | ".join(m.heading for m in rates)
              + " |", "|---|---|---|---|---|---|"]
    for p, r in bench.risk_aware.items():
        for q in sorted(r.test_alphas, key=lambda x: x.value):
            star = "*" if q.value == r.selected["alpha"] else ""
            c = _cost(q)
            values = (q.summary["unsafe_landing_rate"].value, q.details["wave_off_rate"].value,
                      q.summary["missed_opportunity_rate"].value)
            lines.append(f"| {_label(p)} | {q.value:g}{star} | {c.value:.3f} [{c.low:.3f}, "
                         f"{c.high:.3f}] | "
                         + " | ".join(m.format(v) for m, v in zip(rates, values, strict=True))
                         + " |")
    lines += ["", "(* the selected alpha.)", "",
              f"![risk-aware against threshold trade-off]({plots_dir}/risk_tradeoff.png)", ""]
    return lines


def risk_json(bench: Any) -> dict[str, Any]:
    """The risk-aware results as plain data (without episodes)."""
    return {p: {"selected": r.selected,
                "validation": [q.row() for q in r.validation_windows + r.validation_alphas],
                "test": [q.row() for q in [r.test_selected] + r.test_alphas]}
            for p, r in bench.risk_aware.items()}


def plot_risk_tradeoff(bench: Any, path: str | os.PathLike,
                       metadata: Mapping[str, str] | None = None) -> Path:
    """Unsafe-landing rate against the wave-off rate and the missed-opportunity rate: each
    risk predictor's ``alpha`` curve (dashed, squares) beside its threshold margin curve (solid,
    circles), both at their selected windows on the test episodes; selected points ringed."""
    def draw(ax: Any, key: str) -> None:
        for pred, r in bench.risk_aware.items():
            curves = [("risk-aware", "--", "s", sorted(r.test_alphas, key=lambda q: q.value),
                       r.test_selected)]
            th = bench.predictors.get(pred)
            if th is not None:
                curves.insert(0, ("threshold", "-", "o",
                                  sorted(th.test_margins, key=lambda q: q.value),
                                  th.test_selected))
            color = None
            for name, ls, mk, pts, chosen in curves:
                line = ax.plot([x_value(q, key) for q in pts],
                               [unsafe_shown(q)[0] for q in pts], ls=ls,
                               marker=mk, ms=4, color=color,
                               label=f"{name}, {_label(pred)}")[0]
                color = line.get_color()
                ax.plot([x_value(chosen, key)], [unsafe_shown(chosen)[0]],
                        marker="o", ms=11, mfc="none", color=color)

    return tradeoff_figure(draw, bench.oracle, "Risk-aware (alpha swept) and threshold (margin "
                           "swept) agents, test episodes; rings: the settings selected on "
                           "validation", path, metadata)
