"""The project's main job: landing-decision agents with each predictor in the loop.

:func:`run_benchmark` works in two phases, so that no selection looks at the test split:

1. **Selection, on the validation split** (``split="validation"``,
   :data:`agents.evaluation.VALIDATION_SEEDS`): for every predictor the threshold agent's
   decision window is swept at the default margin, then its margin at the window found; the
   cheapest setting is the sweep's pick, which is then re-run beside the default setting on
   more validation episodes (paired) and replaces it only when significantly cheaper
   (:func:`agents.benchmark.sweep.confirm_selections`); the outcome is the predictor's
   *selected* setting (a setting that never lands in its episodes is flagged: its "cost" is
   that of waving off every approach).
2. **Report, on the test split** (``split="test"``, :data:`agents.evaluation.TEST_SEEDS`): per
   predictor the threshold agent at the defaults and at its selected setting (one row when
   they are the same setting), on :data:`HEADLINE_EPISODES` episodes; the decision-window curve
   at the selected margin and the margin (trade-off) curve at the selected window on the first
   :data:`CURVE_EPISODES` of those seeds; the always-land and random baselines, the oracle
   agent (the true future of both choices) and any extra agents (a trained policy), on the
   headline seeds. The env pairs agents approach by approach (common random numbers, see
   ``DeckLanding-v0``'s "Starting State") and never truncates an episode. For the
   approach-level comparisons each selected threshold agent and the oracle agent also fly the
   first approach of :data:`FIRST_APPROACHES` test seeds in all (the headline episodes', then
   episodes stopped after their first approach).

Computed beside them (:mod:`agents.benchmark.verdicts` decides every sentence of the report):

* the forecast error at the leads the decision needs: the RMSE of the forecast deck height at the
  target at 1-10 s over every decision time of the test records, next to the decision cost, so
  the two rankings can be compared;
* the value of each predictor: the fraction of the expected-cost gap between the current-state
  threshold agent and the oracle agent that the predictor's selected threshold agent closes, on
  the test episodes, with a paired bootstrap interval (the selection is fixed: it was made on
  validation);
* paired cost differences (same seeds) between any two rows;
* with ``risk_predictors``, the risk-aware agent (:mod:`agents.benchmark.risk`: its decision
  window and ``alpha`` selected on validation the same way, reported on the same test seeds).

``env_id="DeckLandingRotorcraft-v0"`` runs the same on the rotorcraft env, without the
decision-window sweep (the rotorcraft has no time-to-go window: the margin alone is selected)
and without the forecast-error table (its tables forecast the spot's z, vz, roll and pitch); its
``"none"`` rows are the Energy Index agent (``agents.energy_index``), so the value of each
predictor is against it and the oracle agent. :func:`agents.benchmark.rotorcraft.run` calls it
with the rotorcraft's defaults.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from agents.baselines import DEFAULT_DECISION_WINDOW_S, DEFAULT_MARGIN, AlwaysLand, RandomAgent
from agents.benchmark.sweep import (
    DEFAULT_MARGINS,
    PREDICTORS,
    Confirmation,
    SweepPoint,
    SweepResult,
    cheapest,
    confirm_selections,
    evaluate_grid,
    gap_closed,
)
from agents.evaluation import (
    TEST_SEEDS,
    VALIDATION_SEEDS,
    Costs,
    EnvCache,
    EpisodeRecord,
    check_env_id,
    default_costs,
    paired_cost_difference,
    prepare_envs,
    resolve_seeds,
    run_many,
)
from agents.oracle import OracleAgent
from agents.stats import Estimate
from agents.thresholds import threshold_agent
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID

#: Decision windows [s] swept (selection on validation, curve on test).
DEFAULT_WINDOWS: tuple[float, ...] = (2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.5)
#: Test episodes per headline row (defaults, selected settings, baselines, the oracle agent):
#: enough to resolve cost differences of about 0.01 between paired agents (issue 22; the
#: report's power block gives the minimum detectable difference of each comparison).
HEADLINE_EPISODES = 10_000
#: Test episodes per point of the decision-window and margin curves (plots; the first ones of
#: the headline seeds).
CURVE_EPISODES = 500
#: Validation episodes per point of the selection sweeps.
VALIDATION_EPISODES = 500
#: Validation episodes of the confirmation of each selected setting against the default.
CONFIRM_EPISODES = 5_000
#: Test first approaches per selected threshold agent and the oracle agent for the
#: approach-level comparisons (the headline episodes' first approaches, then episodes stopped
#: after their first approach on the next test seeds, :func:`agents.evaluation.run_episode`'s
#: ``max_approaches``): an approach costs a third of an episode's variance and of its time.
#: 70,000: the paired cost difference AR - true-future threshold has a per-approach SD of 0.806
#: (docs/benchmarks/decisions.md at 50,000), so its minimum detectable difference at 80 % power
#: is 2.80 * 0.806 / sqrt(70,000) = 0.0085, under the 0.01 target of issue 22 (50,000 gave 0.0101).
FIRST_APPROACHES = 70_000
#: First approaches per headline episode when ``n_first`` is not given (``FIRST_APPROACHES`` at
#: :data:`HEADLINE_EPISODES`).
FIRST_APPROACHES_PER_EPISODE = FIRST_APPROACHES // HEADLINE_EPISODES


def sample_sizes(n_episodes: int = HEADLINE_EPISODES, n_validation: int | None = None,
                 n_curve: int | None = None, n_confirm: int | None = None,
                 n_first: int | None = None) -> dict[str, int]:
    """The benchmark's sample sizes: ``n_episodes`` per headline row, and for the others their
    module defaults capped at ``n_episodes`` (a small smoke run stays small) unless given;
    ``n_first`` (first approaches, :data:`FIRST_APPROACHES`) defaults to
    :data:`FIRST_APPROACHES_PER_EPISODE` per headline episode within that cap and is at least
    ``n_episodes`` (it starts with their first approaches)."""
    n = int(n_episodes)
    if n < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")

    def size(value: int | None, default: int, name: str) -> int:
        v = min(default, n) if value is None else int(value)
        if v < 1:
            raise ValueError(f"{name} must be >= 1, got {value}")
        return v

    if n_first is None:
        first = max(n, min(FIRST_APPROACHES, FIRST_APPROACHES_PER_EPISODE * n))
    else:
        first = size(n_first, FIRST_APPROACHES, "n_first")
        if first < n:
            raise ValueError(f"n_first ({first}) must be at least n_episodes ({n}): the first "
                             "approaches start with the headline episodes'")
    if first > len(TEST_SEEDS):
        raise ValueError(f"n_first = {first} exceeds the {len(TEST_SEEDS)} published test seeds")
    return {"n_episodes": n,
            "n_validation": size(n_validation, VALIDATION_EPISODES, "n_validation"),
            "n_curve": min(size(n_curve, CURVE_EPISODES, "n_curve"), n),
            "n_confirm": size(n_confirm, CONFIRM_EPISODES, "n_confirm"),
            "n_first": first}


#: Leads [s] of the forecast error reported next to the decision cost.
ERROR_LEADS_S: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)


@dataclass(frozen=True)
class Row:
    """One line of the results table (test split)."""

    agent: str
    predictor: str
    params: dict[str, Any]
    summary: dict[str, Any]
    details: dict[str, Any]
    episodes: tuple[EpisodeRecord, ...] = ()


@dataclass
class PredictorResult:
    """Everything measured for one predictor in the loop."""

    predictor: str
    #: the setting selected on validation (margin, decision_window_s) and its validation point
    selected: dict[str, float]
    selected_validation: SweepPoint
    validation_windows: list[SweepPoint]
    validation_margins: list[SweepPoint]
    #: test points: the defaults, the selected setting, and the two curves
    test_default: SweepPoint
    test_selected: SweepPoint
    test_windows: list[SweepPoint]
    test_margins: list[SweepPoint]
    #: RMSE [m] of the forecast deck height at the target at each of ERROR_LEADS_S (test)
    forecast_rmse: dict[float, float] = field(default_factory=dict)
    #: the sweep's pick checked against the default on more validation episodes
    confirmation: Confirmation | None = None

    @property
    def never_lands(self) -> bool:
        """The selected setting landed in none of its validation episodes."""
        return self.selected_validation.details["n_landings"] == 0


@dataclass
class BenchmarkResult:
    rows: list[Row]
    predictors: dict[str, PredictorResult]
    oracle: SweepPoint
    value_of_predictor: dict[str, Estimate]
    settings: dict[str, Any]
    timings_s: dict[str, float] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)
    #: predictor -> agents.benchmark.risk.RiskAwareResult (empty without risk_predictors)
    risk_aware: dict[str, Any] = field(default_factory=dict)
    #: the headline comparisons (:func:`headline_comparisons`), name -> Comparison
    comparisons: dict[str, Any] = field(default_factory=dict)
    #: per table row (``"agent | predictor"``): rates per 1,000 approaches, truncated share
    row_metrics: dict[str, Any] = field(default_factory=dict)
    #: the first-approach sample of each compared agent (``"threshold on <predictor>"``, its
    #: selected setting; ``"oracle agent"``): the headline episodes, then episodes stopped
    #: after their first approach (``settings["n_first"]`` in all, the same seeds for each)
    first_approaches: dict[str, tuple[EpisodeRecord, ...]] = field(default_factory=dict)

    def row(self, agent: str, predictor: str = "-") -> Row:
        for r in self.rows:
            if r.agent == agent and r.predictor == predictor:
                return r
        raise KeyError(f"no row for agent {agent!r} with predictor {predictor!r}")

    @property
    def costs(self) -> Costs:
        return self.settings["costs"]

    @property
    def sweep(self) -> SweepResult:
        """The test margin curves (at each predictor's selected window) as a sweep, for the
        trade-off plot."""
        points = [p for r in self.predictors.values() for p in r.test_margins]
        return SweepResult(param="margin", values=tuple(self.settings["margins"]), points=points,
                           oracle=self.oracle, costs=self.costs,
                           seeds=tuple(e.seed for e in self.oracle.episodes),
                           env_kwargs=self.settings["env_kwargs"],
                           env_id=self.settings.get("env_id", ENV_ID))

    def difference(self, a: Sequence[EpisodeRecord], b: Sequence[EpisodeRecord],
                   n_boot: int = 1000) -> Estimate:
        """Paired expected-cost difference ``a - b`` on the same seeds (negative: a cheaper)."""
        return paired_cost_difference(a, b, costs=self.costs, n_boot=n_boot)


def forecast_rmse(env_kwargs: Mapping[str, Any], predictor: str,
                  leads: Sequence[float] = ERROR_LEADS_S,
                  envs: EnvCache | None = None) -> dict[float, float]:
    """RMSE [m] of the forecast deck height at the target (``fc_z_lead``) at ``leads``, over
    every decision time of the env's records (whose future lies inside them); the env from
    ``envs`` when given."""
    from deck_env.benchmark.forecasts import rmse_of

    with EnvCache.scope(envs) as cache:
        return rmse_of(cache.get(dict(env_kwargs, predictor=predictor)).unwrapped, leads)


def value_of_selected(current: SweepPoint, oracle: SweepPoint,
                      selected: Mapping[str, SweepPoint], costs: Costs, n_boot: int = 1000,
                      seed: int = 0) -> dict[str, Estimate]:
    """Fraction of the cost gap (current-state threshold -> oracle agent) each predictor's
    selected threshold closes on the same episodes, with a paired bootstrap 95 % interval (the
    selection fixed, unlike :func:`agents.benchmark.sweep.value_of_predictor`, which re-selects
    in every resample). 1 = as good as the oracle agent, 0 = no better than the current state,
    negative = worse."""
    return gap_closed([current], oracle, {p: [q] for p, q in selected.items()}, costs, n_boot,
                      seed)


def run_benchmark(
    predictors: Sequence[str] = PREDICTORS,
    margins: Sequence[float] = DEFAULT_MARGINS,
    *,
    windows: Sequence[float] = DEFAULT_WINDOWS,
    n_episodes: int = HEADLINE_EPISODES,
    n_validation: int | None = None,
    n_curve: int | None = None,
    n_confirm: int | None = None,
    n_first: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    n_jobs: int = 1,
    costs: Costs | None = None,
    extra_agents: Mapping[str, tuple[Any, str]] | None = None,
    progress: bool = True,
    n_boot: int = 1000,
    env_id: str = ENV_ID,
    risk_predictors: Sequence[str] = (),
    alphas: Sequence[float] | None = None,
    envs: EnvCache | None = None,
) -> BenchmarkResult:
    """Select on validation, report on test (module docstring).

    Sample sizes (:func:`sample_sizes`): ``n_episodes`` test episodes (``TEST_SEEDS``) per
    headline row (the defaults, the selected settings, the baselines, the oracle agent);
    ``n_curve`` test episodes per point of the curves (decision windows, margins; the first
    ``n_curve`` of the same seeds); ``n_validation`` validation episodes (``VALIDATION_SEEDS``)
    per point of the selection sweeps (the first ones) and ``n_confirm`` for the confirmation
    of each selected setting against the default, on the next ``n_confirm`` validation seeds
    (fresh episodes; :func:`agents.benchmark.sweep.confirm_selections`: the sweep's pick
    replaces the default only when significantly cheaper); ``n_first`` first approaches
    (``TEST_SEEDS``, the headline episodes' then stopped ones) per selected threshold agent and
    the oracle agent for the approach-level comparisons (fixed-wing only;
    :attr:`BenchmarkResult.first_approaches`). ``extra_agents`` maps a row name to
    ``(agent, predictor)`` (evaluated on the test split with that predictor in the loop).
    ``windows`` must be empty for the rotorcraft env. ``risk_predictors``: the predictors the
    risk-aware agent runs with (``alphas``: its sweep, default
    :data:`agents.risk_aware.DEFAULT_ALPHAS`; DeckLanding-v0 only). ``envs``: the
    :class:`~agents.evaluation.EnvCache` the run takes its envs from (default: its own).
    """
    env_id = check_env_id(env_id)
    rotorcraft = env_id == ROTORCRAFT_ENV_ID
    if rotorcraft and list(windows):
        raise ValueError("the rotorcraft env has no decision window to sweep: give windows=()")
    costs = costs or default_costs(env_id)
    env_kwargs = {k: v for k, v in dict(env_kwargs or {}).items() if k != "split"}
    sizes = sample_sizes(n_episodes, n_validation, n_curve, n_confirm, n_first)
    test_seeds = resolve_seeds(sizes["n_episodes"], TEST_SEEDS)
    first_seeds = [] if rotorcraft else list(TEST_SEEDS[len(test_seeds):sizes["n_first"]])
    curve_seeds = test_seeds[:sizes["n_curve"]]
    val_seeds = resolve_seeds(sizes["n_validation"], VALIDATION_SEEDS)
    # the confirmation on fresh validation episodes: the sweep's winner is not re-scored on
    # the episodes that made it the winner
    n_val = sizes["n_validation"]
    if n_val + sizes["n_confirm"] > len(VALIDATION_SEEDS):
        raise ValueError(f"n_validation + n_confirm = {n_val + sizes['n_confirm']} exceeds the "
                         f"{len(VALIDATION_SEEDS)} published validation seeds")
    confirm_seeds = list(VALIDATION_SEEDS[n_val:n_val + sizes["n_confirm"]])
    margins = sorted({float(m) for m in margins} | {DEFAULT_MARGIN})
    windows = [] if rotorcraft else sorted({float(w) for w in windows}
                                           | {DEFAULT_DECISION_WINDOW_S})
    predictors = list(predictors)

    def with_window(params: dict[str, Any], w: float) -> dict[str, Any]:
        return params if rotorcraft else dict(params, decision_window_s=w)

    def grid(specs: list, split: str, seeds: list[int], desc: str) -> list[SweepPoint]:
        return evaluate_grid(specs, lambda pred, params: threshold_agent(pred, env_id, **params),
                             env_kwargs, split, seeds, costs, n_jobs, progress, n_boot, desc,
                             env_id, envs)

    # every agent setting checked before any work (a bad margin or window is refused now,
    # not after minutes of forecast tables)
    for p in predictors:
        for m in margins:
            for w in windows or [math.nan]:
                threshold_agent(p, env_id, **with_window({"margin": m}, w))

    with EnvCache.scope(envs) as envs:  # each distinct env built once for the run
        t0 = time.perf_counter()
        timings: dict[str, float] = {}
        # forecast tables first (from the disk cache when warm): on n_jobs processes, one
        # predictor each, or serially with a time per predictor
        tp = time.perf_counter()
        if n_jobs > 1 and len(predictors) > 1:
            prepare_envs([dict(env_kwargs, predictor=pred, split=s) for pred in predictors
                          for s in ("validation", "test")], progress=progress, env_id=env_id,
                         envs=envs, n_jobs=n_jobs)
            timings[f"prepare (every predictor, {n_jobs} processes)"] = round(
                time.perf_counter() - tp, 1)
        else:
            for pred in predictors:
                tp = time.perf_counter()
                prepare_envs([dict(env_kwargs, predictor=pred, split=s)
                              for s in ("validation", "test")], progress=progress,
                             env_id=env_id, envs=envs)
                timings[f"prepare {pred}"] = round(time.perf_counter() - tp, 1)

        # 1. selection on validation: the window at the default margin, then the margin there
        tv = time.perf_counter()
        specs = [(p, "decision_window_s", w, {"margin": DEFAULT_MARGIN, "decision_window_s": w})
                 for p in predictors for w in windows]
        pts = grid(specs, "validation", val_seeds, "validation windows") if specs else []
        val_windows = {p: [q for q in pts if q.predictor == p] for p in predictors}
        best_w = {p: cheapest(val_windows[p]).value if val_windows[p] else math.nan
                  for p in predictors}
        specs = [(p, "margin", m, with_window({"margin": m}, best_w[p]))
                 for p in predictors for m in margins]
        pts = grid(specs, "validation", val_seeds, "validation margins")
        val_margins = {p: [q for q in pts if q.predictor == p] for p in predictors}
        sel_point = {p: cheapest(val_windows[p] + val_margins[p]) for p in predictors}
        default_params = with_window({"margin": DEFAULT_MARGIN}, DEFAULT_DECISION_WINDOW_S)
        picked = {p: {k: float(v) for k, v in q.params.items()
                      if k in ("margin", "decision_window_s")}
                  for p, q in sel_point.items()}
        timings["validation sweeps"] = round(time.perf_counter() - tv, 1)
        tc = time.perf_counter()  # the pick replaces the default only if significantly cheaper
        confirmed = confirm_selections(
            {p: (default_params, picked[p]) for p in predictors},
            lambda pred, params: threshold_agent(pred, env_id, **params), env_kwargs,
            confirm_seeds, costs, n_jobs, progress, n_boot, "validation confirm", env_id, envs)
        selected = {p: confirmed[p].selected for p in predictors}
        for p in predictors:
            c = confirmed[p]
            if c.candidate_point is not None:
                sel_point[p] = c.candidate_point if c.replaced else c.default_point
        timings["validation confirm"] = round(time.perf_counter() - tc, 1)

        # 2. report on test: the headline rows on every test seed, the curves on the first ones
        tt = time.perf_counter()
        specs = []
        for p in predictors:
            specs.append((p, "default", math.nan, dict(default_params)))
            if selected[p] != default_params:
                specs.append((p, "selected", math.nan, dict(selected[p])))
        pts = grid(specs, "test", test_seeds, "test")
        specs = []
        for p in predictors:
            specs += [(p, "decision_window_s", w, {"margin": selected[p]["margin"],
                                                   "decision_window_s": w}) for w in windows]
            specs += [(p, "margin", m, with_window(
                {"margin": m}, selected[p].get("decision_window_s", math.nan))) for m in margins]
        pts += grid(specs, "test", curve_seeds, "test curves") if specs else []
        by_pred = {p: [q for q in pts if q.predictor == p] for p in predictors}
        test_kw = dict(env_kwargs, split="test")
        base_kw = dict(test_kw, predictor="none")
        baseline_agents = {"always-land-now" if rotorcraft else "always-land": AlwaysLand(),
                           "random": RandomAgent(seed=0, p_wave_off=0.02),
                           "oracle agent": OracleAgent()}
        extra_agents = dict(extra_agents or {})
        jobs = [(a, base_kw, test_seeds) for a in baseline_agents.values()]
        jobs += [(a, dict(test_kw, predictor=pred), test_seeds)
                 for a, pred in extra_agents.values()]
        results = run_many(jobs, n_jobs=n_jobs, progress=progress, desc="baselines",
                           env_id=env_id, envs=envs)
        timings["test"] = round(time.perf_counter() - tt, 1)

        rows: list[Row] = []
        names = list(baseline_agents) + list(extra_agents)
        # a row's predictor is a label: a name as given, an object's class name
        preds = ["-"] * len(baseline_agents) + [
            pred if isinstance(pred, str) else type(pred).__name__
            for _, pred in extra_agents.values()]
        agents = list(baseline_agents.values()) + [a for a, _ in extra_agents.values()]
        oracle = None
        for name, pred, agent, eps in zip(names, preds, agents, results, strict=True):
            params = {"p_wave_off": agent.p_wave_off} if isinstance(agent, RandomAgent) else {}
            point = SweepPoint.of(pred, "-", math.nan, params, eps, costs, n_boot)
            if name == "oracle agent":
                oracle = point
            rows.append(Row(name, pred, params, point.summary, point.details, point.episodes))
        out: dict[str, PredictorResult] = {}
        for p in predictors:
            q = by_pred[p]
            default = q[0]
            chosen = q[1] if q[1].param == "selected" else default
            out[p] = PredictorResult(
                predictor=p, selected=selected[p], selected_validation=sel_point[p],
                validation_windows=val_windows[p], validation_margins=val_margins[p],
                test_default=default, test_selected=chosen,
                test_windows=[x for x in q if x.param == "decision_window_s"],
                test_margins=[x for x in q if x.param == "margin"],
                confirmation=confirmed[p],
            )
            label = ("energy-index" if rotorcraft else "current-state") if p == "none" \
                else "threshold"
            rows.append(Row(label, p, dict(default.params), default.summary, default.details,
                            default.episodes))
            rows.append(Row(f"selected {label}", p, dict(chosen.params), chosen.summary,
                            chosen.details, chosen.episodes))
        assert oracle is not None
        rows.append(rows.pop(names.index("oracle agent")))  # the bound last

        # the first approaches' strata, from every start of the test records (the env of the
        # baselines, built already), and the first-approach samples
        shares = None
        first: dict[str, tuple[EpisodeRecord, ...]] = {}
        if not rotorcraft:
            from agents.benchmark.resolution import always_land_shares

            shares = always_land_shares(envs.get(base_kw, env_id))
            tf = time.perf_counter()
            labelled = [(f"threshold on {p}", threshold_agent(p, env_id, **selected[p]),
                         dict(test_kw, predictor=p), out[p].test_selected.episodes)
                        for p in predictors]
            labelled.append(("oracle agent", baseline_agents["oracle agent"], base_kw,
                             oracle.episodes))
            more = run_many([(a, kw, first_seeds) for _, a, kw, _ in labelled],
                            n_jobs=n_jobs, progress=progress, desc="first approaches",
                            env_id=env_id, envs=envs, max_approaches=1) if first_seeds else \
                [[] for _ in labelled]
            first = {name: tuple(eps) + tuple(extra)
                     for (name, _, _, eps), extra in zip(labelled, more, strict=True)}
            timings["first approaches"] = round(time.perf_counter() - tf, 1)

        # 3. forecast error at the decision's leads (deterministic, over every decision time)
        te = time.perf_counter()
        for p in predictors:
            if p != "none" and not rotorcraft:
                out[p].forecast_rmse = forecast_rmse(test_kw, p, envs=envs)
        timings["forecast error"] = round(time.perf_counter() - te, 1)

        # 4. the value of each predictor (selection fixed, so no re-selection in the bootstrap)
        vop = {}
        if "none" in out:
            vop = value_of_selected(out["none"].test_selected, oracle,
                                     {p: r.test_selected for p, r in out.items()}, costs, n_boot)
        risk = {}
        if risk_predictors and rotorcraft:
            raise ValueError("the risk-aware agent runs on DeckLanding-v0 only (risk_predictors "
                             "must be empty for the rotorcraft env)")
        if risk_predictors:
            from agents.benchmark.risk import run_risk_aware
            from agents.risk_aware import DEFAULT_ALPHAS

            tr = time.perf_counter()
            risk = run_risk_aware(list(risk_predictors), windows=windows, val_seeds=val_seeds,
                                  test_seeds=test_seeds, curve_seeds=curve_seeds,
                                  confirm_seeds=confirm_seeds, env_kwargs=env_kwargs,
                                  alphas=DEFAULT_ALPHAS if alphas is None else alphas, costs=costs,
                                  n_jobs=n_jobs, progress=progress, n_boot=n_boot, envs=envs)
            timings["risk-aware"] = round(time.perf_counter() - tr, 1)
    settings = {
        "predictors": predictors, "margins": margins, "windows": windows,
        "risk_predictors": list(risk_predictors),
        "n_episodes": len(test_seeds), "n_validation": len(val_seeds),
        "n_curve": len(curve_seeds), "n_confirm": len(confirm_seeds),
        "n_first": len(test_seeds) + len(first_seeds) if not rotorcraft else 0,
        "first_seeds": f"agents.evaluation.TEST_SEEDS[:{len(test_seeds) + len(first_seeds)}]",
        "seeds": f"agents.evaluation.TEST_SEEDS[:{len(test_seeds)}]",
        "curve_seeds": f"agents.evaluation.TEST_SEEDS[:{len(curve_seeds)}]",
        "validation_seeds": f"agents.evaluation.VALIDATION_SEEDS[:{len(val_seeds)}]",
        "confirm_seeds": f"agents.evaluation.VALIDATION_SEEDS[{n_val}:"
                         f"{n_val + len(confirm_seeds)}]",
        "env_kwargs": env_kwargs, "costs": costs, "n_jobs": n_jobs,
        "default_margin": DEFAULT_MARGIN, "default_window_s": DEFAULT_DECISION_WINDOW_S,
        "env_id": env_id,
    }
    bench = BenchmarkResult(rows=rows, predictors=out, oracle=oracle, value_of_predictor=vop,
                            settings=settings, timings_s=timings, risk_aware=risk,
                            first_approaches=first)
    score_resolution(bench, shares=shares)
    timings["total"] = round(time.perf_counter() - t0, 1)
    return bench


def deployable(bench: BenchmarkResult) -> list[str]:
    """Predictors a real system could run (not the true future)."""
    return [p for p in bench.predictors if p != "oracle"]


def best_deployable(bench: BenchmarkResult) -> str:
    """The deployable predictor whose selected threshold is cheapest on *validation* (the test
    split never chooses)."""
    return min(deployable(bench),
               key=lambda p: bench.predictors[p].selected_validation.summary["expected_cost"].value)


#: The headline comparisons ``(a, b)`` of selected threshold agents by predictor (when both
#: ran): the two deployable forecasts, each against the true future, the paper's method.
PREDICTOR_PAIRS: tuple[tuple[str, str], ...] = (
    ("ar", "sine"), ("ar", "oracle"), ("sine", "oracle"), ("sine", "sine-paper"),
    ("ar", "sine-paper"),
)


def row_key(row: Row) -> str:
    """The key of a table row in :attr:`BenchmarkResult.row_metrics`."""
    return f"{row.agent} | {row.predictor}"


def headline_comparisons(bench: BenchmarkResult, n_boot: int = 2000,
                         shares: Mapping[str, float] | None = None) -> dict[str, Any]:
    """The paired comparisons the report resolves (:mod:`agents.benchmark.resolution`): the
    :data:`PREDICTOR_PAIRS` present, the best deployable predictor (on validation) against the
    current state, and the true-future threshold against the oracle agent (what the aircraft's
    own dispersion and the rule leave to a perfect deck forecast); with the strata ``shares``
    also the first-approach estimator of each, on :attr:`BenchmarkResult.first_approaches`
    when the run made them (else the headline episodes' first approaches)."""
    from agents.benchmark.resolution import compare

    preds = bench.predictors
    label = {p: f"threshold on {p}" for p in preds}
    fa = bench.first_approaches

    def first(a: str, b: str) -> tuple[Sequence[EpisodeRecord], Sequence[EpisodeRecord]] | None:
        return (fa[a], fa[b]) if a in fa and b in fa else None

    pairs = [(a, b) for a, b in PREDICTOR_PAIRS if a in preds and b in preds]
    best = best_deployable(bench) if any(p not in ("none", "oracle") for p in preds) else None
    if best not in (None, "none") and "none" in preds and (best, "none") not in pairs:
        pairs.append((best, "none"))
    out = {}
    for a, b in pairs:
        out[f"{a} - {b}"] = compare(label[a], preds[a].test_selected.episodes, label[b],
                                    preds[b].test_selected.episodes, bench.costs,
                                    n_boot=n_boot, shares=shares,
                                    first=first(label[a], label[b]))
    if "oracle" in preds:
        out["oracle - oracle agent"] = compare(label["oracle"],
                                               preds["oracle"].test_selected.episodes,
                                               "oracle agent", bench.oracle.episodes,
                                               bench.costs, n_boot=n_boot, shares=shares,
                                               first=first(label["oracle"], "oracle agent"))
    return out


def score_resolution(bench: BenchmarkResult, n_boot: int = 2000,
                     shares: Mapping[str, float] | None = None) -> BenchmarkResult:
    """Fill :attr:`BenchmarkResult.comparisons` and :attr:`~BenchmarkResult.row_metrics`
    (``shares``: the strata of the first-approach estimator, kept in
    ``settings["always_land_shares"]``)."""
    from agents.benchmark.resolution import row_metrics

    if shares is not None:
        bench.settings["always_land_shares"] = dict(shares)
    bench.comparisons = headline_comparisons(bench, n_boot, shares)
    bench.row_metrics = {row_key(r): row_metrics(r.episodes, n_boot) for r in bench.rows}
    return bench


def rerun_check(bench: BenchmarkResult, predictor: str | None = None, n: int = 1000,
                n_jobs: int = 1, progress: bool = True) -> dict[str, Any]:
    """Determinism: re-run the selected threshold agent of ``predictor`` (default: the best
    deployable one) on the first ``n`` headline test seeds in fresh envs and compare every
    episode with the benchmark's; the result (``identical``, ``detail``) is kept in
    ``bench.extra["determinism"]`` for the report's targets."""
    env_id = bench.settings.get("env_id", ENV_ID)
    p = predictor or best_deployable(bench)
    first = bench.predictors[p].test_selected.episodes[:n]
    agent = threshold_agent(p, env_id, **bench.predictors[p].selected)
    kw = dict(bench.settings["env_kwargs"], predictor=p, split="test")
    again = run_many([(agent, kw, [e.seed for e in first])], n_jobs=n_jobs, progress=progress,
                     desc="determinism re-run", env_id=env_id)[0]
    same = sum(a == b for a, b in zip(first, again, strict=True))
    out = {"identical": same == len(first), "predictor": p, "n_episodes": len(first),
           "detail": f"the selected threshold agent on {p} re-run in fresh envs on the first "
                     f"{len(first)} test seeds: {same} of {len(first)} episodes identical "
                     "(every outcome, time, reward and step count)"}
    bench.extra["determinism"] = out
    return out


def add_agent(bench: BenchmarkResult, name: str, agent: Any, predictor: str, *,
              n_jobs: int = 1, progress: bool = True, n_boot: int = 1000) -> Row:
    """Evaluate ``agent`` with ``predictor`` in the loop on the benchmark's test episodes (the
    same seeds, env and env settings as every row) and add its row before the oracle agent's
    (the bound stays last). For an agent made after the selection, e.g. a policy trained from
    the threshold setting the benchmark selected on validation."""
    if any(r.agent == name for r in bench.rows):
        raise ValueError(f"the benchmark has a row named {name!r} already")
    seeds = [e.seed for e in bench.oracle.episodes]
    kw = dict(bench.settings["env_kwargs"], predictor=predictor, split="test")
    eps = run_many([(agent, kw, seeds)], n_jobs=n_jobs, progress=progress, desc=name,
                   env_id=bench.settings.get("env_id", ENV_ID))[0]
    point = SweepPoint.of(predictor, "-", math.nan, {}, eps, bench.costs, n_boot)
    row = Row(name, predictor, {}, point.summary, point.details, point.episodes)
    at = next((i for i, r in enumerate(bench.rows) if r.agent == "oracle agent"), len(bench.rows))
    bench.rows.insert(at, row)
    from agents.benchmark.resolution import row_metrics

    bench.row_metrics[row_key(row)] = row_metrics(row.episodes)
    return row
