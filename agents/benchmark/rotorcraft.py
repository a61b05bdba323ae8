"""The rotorcraft recovery's benchmark: agents x predictors in ``DeckLandingRotorcraft-v0``.

:func:`run` is :func:`agents.benchmark.decisions.run_benchmark` with
``env_id="DeckLandingRotorcraft-v0"`` and the rotorcraft's defaults: on the same published test
seeds, the always-land-now and random baselines, the oracle agent (upper bound), a margin sweep of
the threshold agent's land-now rule for every predictor and of the Energy Index agent (the fielded
current-state baseline, the ``"none"`` rows), the setting of each selected on the validation split,
the value of each predictor (the fraction of the expected-cost gap between the selected Energy Index
setting and the oracle agent that the selected threshold on that predictor closes, paired bootstrap)
and, in every row, the mean time to recovery (``mean_time_to_recovery_s``). Composing a report from
it is left to the caller (``agents.benchmark.reports`` writes the generic one). Its default costs
are the rotorcraft's (:func:`agents.evaluation.rotorcraft_costs`: a cost of time, ``c_time``
0.01 per second, as the env's default ``reward_per_second`` charges)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from agents.benchmark.decisions import BenchmarkResult, run_benchmark
from agents.benchmark.report_parts import cost, setting
from agents.benchmark.sweep import DEFAULT_MARGINS, ROTORCRAFT_PREDICTORS
from agents.benchmark.verdicts import compare_costs
from agents.evaluation import Costs, rotorcraft_costs
from deck_env import ROTORCRAFT_ENV_ID

__all__ = ["run"]


def run(
    predictors: Sequence[str] = ROTORCRAFT_PREDICTORS,
    margins: Sequence[float] = DEFAULT_MARGINS,
    *,
    n_episodes: int = 200,
    n_validation: int | None = None,
    n_curve: int | None = None,
    n_confirm: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    n_jobs: int = 1,
    costs: Costs | None = None,
    extra_agents: Mapping[str, tuple[Any, str]] | None = None,
    progress: bool = True,
    n_boot: int = 1000,
) -> BenchmarkResult:
    """Agents x predictors in the rotorcraft env (module docstring); ``predictors`` must hold
    ``"none"`` for the value of the predictors against the Energy Index. Margins are selected
    on ``n_validation`` validation episodes (confirmed against the default on ``n_confirm``),
    reported on ``n_episodes`` test episodes (the margin curves on ``n_curve``). The
    result's rows: ``always-land-now``, ``random``, per predictor ``threshold`` (margin 0.1)
    and ``selected threshold`` (``energy-index`` and ``selected energy-index`` for ``"none"``),
    ``oracle agent``; ``value_of_predictor`` per predictor. ``costs``: ``None`` is
    :func:`agents.evaluation.rotorcraft_costs` (the time the env charges, ``c_time`` 0.01/s)."""
    return run_benchmark(predictors, margins, windows=(), n_episodes=n_episodes,
                         n_validation=n_validation, n_curve=n_curve, n_confirm=n_confirm,
                         env_kwargs=env_kwargs, n_jobs=n_jobs,
                         costs=costs or rotorcraft_costs(), extra_agents=extra_agents,
                         progress=progress, n_boot=n_boot, env_id=ROTORCRAFT_ENV_ID)


#: The issue's target (issue 15): the threshold agent on AR forecasts, its margin selected on
#: validation, costs less on the test split than the Energy Index agent (also selected).
TARGET_PREDICTOR = "ar"


def target_lines(bench: BenchmarkResult, predictor: str = TARGET_PREDICTOR) -> list[str]:
    """Markdown lines: the selected threshold agent on ``predictor`` against the selected Energy
    Index agent on the same test episodes (paired 95 % interval of the cost difference, the
    verdict of :func:`agents.benchmark.verdicts.compare_costs`), then every predictor against it,
    and
    the mean time to recovery per row."""
    if "none" not in bench.predictors:
        return []
    ei = bench.predictors["none"].test_selected
    ei_label = f"the Energy Index agent ({setting(bench.predictors['none'].selected, False)})"
    lines = ["## Against the fielded baseline", ""]
    if predictor in bench.predictors:
        r = bench.predictors[predictor]
        v = compare_costs(f"the threshold agent on {predictor} ({setting(r.selected, False)})",
                          ei_label, bench.difference(r.test_selected.episodes, ei.episodes))
        met = v.outcome == "cheaper"
        lines += [f"Target (issue 15): the threshold agent on `{predictor}` forecasts, its margin "
                  "selected on validation, cheaper on the test split than the Energy Index agent "
                  f"(paired 95 % interval below 0): **{'met' if met else 'not met'}**. "
                  + v.sentence[0].upper() + v.sentence[1:] + ".", ""]
    lines += ["Every predictor's selected threshold agent against the selected Energy Index "
              "agent (paired, same test episodes):", ""]
    for p, r in bench.predictors.items():
        if p == "none":
            continue
        v = compare_costs(f"`{p}`", "the Energy Index agent",
                          bench.difference(r.test_selected.episodes, ei.episodes))
        lines.append(f"- {v.sentence}.")
    lines += ["", *separation_lines(bench)]
    lines += ["", "Mean time to recovery [s] (from the episode start to secured; episodes that "
              "recover), selected settings:", "",
              "| agent | predictor | mean time to recovery [s] |", "|---|---|---|"]
    for row in bench.rows:
        if row.agent.startswith("selected") or row.agent in ("always-land-now", "oracle agent"):
            t = row.summary["mean_time_to_recovery_s"]
            cell = (f"{t.value:.1f} [{t.low:.1f}, {t.high:.1f}]" if t.value == t.value
                    else "n/a")
            lines.append(f"| {row.agent} | {row.predictor} | {cell} |")
    return lines + [""]


#: The agents whose costs the carrier-recovery issue asks to separate, in order of foresight:
#: (label, predictor key; ``None`` for the oracle agent).
LADDER: tuple[tuple[str, str | None], ...] = (
    ("the Energy Index agent", "none"), ("the threshold agent on sine", "sine"),
    ("the threshold agent on AR", "ar"), ("the threshold agent on the true future", "oracle"),
    ("the oracle agent", None))


def separation_lines(bench: BenchmarkResult) -> list[str]:
    """Markdown lines: the :data:`LADDER` agents present (selected settings) ordered by mean test
    cost, each against its neighbour (paired 95 % interval, :func:`compare_costs`), whether
    every neighbour is separated, and whether the AR threshold agent beats the Energy Index
    agent (the issue's targets, from the numbers)."""
    points = {label: bench.oracle if key is None else bench.predictors[key].test_selected
              for label, key in LADDER if key is None or key in bench.predictors}
    eps = {k: p.episodes for k, p in points.items()}
    mean = {k: cost(p).value for k, p in points.items()}
    order = sorted(mean, key=lambda k: (-mean[k], k))
    lines = ["Separation of the agents by foresight (selected settings, ordered by mean test "
             "cost; each against the next cheaper one, paired on the same episodes):", ""]
    separated = True
    for a, b in zip(order, order[1:], strict=False):
        v = compare_costs(f"{b} ({mean[b]:.3f})", f"{a} ({mean[a]:.3f})",
                          bench.difference(eps[b], eps[a]))
        separated &= v.outcome == "cheaper"
        lines.append(f"- {v.sentence}.")
    lines += ["", f"Target (carrier recovery issue): every neighbour separated (interval "
              f"excludes 0): **{'met' if separated else 'not met'}**."]
    ar, ei = "the threshold agent on AR", "the Energy Index agent"
    if ar in eps and ei in eps:
        v = compare_costs(ar, ei, bench.difference(eps[ar], eps[ei]))
        lines.append(f"Target: the AR threshold agent beats the Energy Index agent: "
                     f"**{'met' if v.outcome == 'cheaper' else 'not met'}** ({v.sentence}).")
    return lines
