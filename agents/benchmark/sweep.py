"""Threshold sweeps, trade-off curves and the value of the predictor.

A sweep evaluates a threshold agent at a range of margins (or of one per-limit threshold) with
each predictor in the loop, on the same published seeds, and traces the trade-off of
unsafe-landing rate against wave-off rate and against missed-opportunity rate, like an alerting
system's operating characteristic (``../shared/reference/ship-and-approach-facts.md``,
"Evaluating decision policies"). With ``predictor="none"`` the agent is the current-state variant
(:class:`~agents.baselines.CurrentStateThresholdAgent`); with ``"oracle"`` it is the threshold
rule on the true future (the best any forecast could do for this rule), not the oracle agent.
``env_id="DeckLandingRotorcraft-v0"`` sweeps the rotorcraft env: the threshold agent's land-now
rule, and with ``"none"`` the fielded current-state baseline, the
:class:`~agents.energy_index.EnergyIndexAgent` (the margin shrinks its limits alike), so the value
of a predictor is measured against the Energy Index and the oracle agent.

The value of a predictor is the fraction of the expected-cost gap between the best current-state
threshold agent and the :class:`~agents.oracle.OracleAgent` that the best threshold agent on that
predictor closes: ``(C_current - C_predictor) / (C_current - C_oracle)``. Its interval is a paired
bootstrap over episodes (fixed seed) that re-selects the best threshold in every resample, so it
includes the selection's own variability.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.evaluation import (
    Costs,
    EnvCache,
    EpisodeRecord,
    check_env_id,
    default_costs,
    resolve_seeds,
    run_many,
    summarize,
)
from agents.oracle import OracleAgent
from agents.stats import Estimate
from agents.thresholds import threshold_agent
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID

#: Predictors compared in sweeps (names of ``DeckLandingConfig.predictor``).
PREDICTORS: tuple[str, ...] = ("sine", "sine-long", "sine-paper", "ar", "persistence", "none",
                               "oracle")
#: Default margins: from loosened limits (-0.2) to limits shrunk by 60 %.
DEFAULT_MARGINS: tuple[float, ...] = (-0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
#: Parameters a sweep can vary: the margin or one per-limit threshold of ThresholdAgent.
SWEEP_PARAMS: tuple[str, ...] = (
    "margin", "max_sink_rate", "zone_x_max", "min_ramp_clearance", "wave_off_clearance",
    "max_roll",
    "max_pitch", "rmse_gain", "decision_window_s",
)
#: Parameters a rotorcraft sweep can vary (the Energy Index agent takes the margin and the
#: limits; ``wave_off_clearance`` is the abort's and ``rmse_gain`` need a forecast).
ROTORCRAFT_SWEEP_PARAMS: tuple[str, ...] = (
    "margin", "max_sink_rate", "max_roll", "max_pitch", "wave_off_clearance", "rmse_gain",
)
#: Predictors compared in rotorcraft sweeps.
ROTORCRAFT_PREDICTORS: tuple[str, ...] = ("sine", "ar", "persistence", "none", "oracle")


@dataclass(frozen=True)
class SweepPoint:
    """One evaluated (predictor, parameter value)."""

    predictor: str
    param: str
    value: float
    episodes: tuple[EpisodeRecord, ...]
    summary: dict[str, Any]
    details: dict[str, Any]
    #: every non-default parameter of the agent at this point
    params: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def of(cls, predictor: str, param: str, value: float, params: Mapping[str, Any],
           episodes: Sequence[EpisodeRecord], costs: Costs, n_boot: int) -> SweepPoint:
        """The point of these episodes, summarised (:func:`agents.evaluation.summarize`)."""
        summary, details = summarize(episodes, costs=costs, n_boot=n_boot)
        return cls(predictor, param, float(value), tuple(episodes), summary, details,
                   dict(params))

    def row(self) -> dict[str, float]:
        """Plain numbers for tables and JSON."""
        s, d = self.summary, self.details
        return {
            "predictor": self.predictor,
            "param": self.param,
            "value": self.value,
            **{k: v for k, v in self.params.items() if k != self.param},
            "unsafe_landing_rate": s["unsafe_landing_rate"].value,
            "unsafe_low": s["unsafe_landing_rate"].low,
            "unsafe_high": s["unsafe_landing_rate"].high,
            "wave_off_rate": d["wave_off_rate"].value,
            "missed_opportunity_rate": s["missed_opportunity_rate"].value,
            "safe_recovery_rate": s["safe_recovery_rate"].value,
            "expected_cost": s["expected_cost"].value,
        }


@dataclass
class SweepResult:
    """All points of a sweep, plus the oracle agent's evaluation on the same seeds."""

    param: str
    values: tuple[float, ...]
    points: list[SweepPoint]
    oracle: SweepPoint | None
    costs: Costs
    seeds: tuple[int, ...]
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    env_id: str = ENV_ID

    @property
    def predictors(self) -> list[str]:
        return list(dict.fromkeys(p.predictor for p in self.points))

    @property
    def split(self) -> str:
        """The split the sweep's episodes ran on (the env's default: test)."""
        return str(self.env_kwargs.get("split", "test"))

    def curve(self, predictor: str, param: str | None = None) -> list[SweepPoint]:
        """The points of one predictor sweeping ``param`` (default: the sweep's own), in order."""
        param = param or self.param
        return sorted((p for p in self.points if p.predictor == predictor and p.param == param),
                      key=lambda p: p.value)

    def all_points(self, predictor: str) -> list[SweepPoint]:
        """Every point of one predictor (including merged sweeps of other parameters)."""
        return [p for p in self.points if p.predictor == predictor]

    def merge(self, other: SweepResult) -> SweepResult:
        """This sweep plus the points of ``other`` (same seeds and costs), e.g. a window sweep;
        :meth:`best` and :func:`value_of_predictor` then choose among all of them."""
        if other.seeds != self.seeds or other.costs != self.costs:
            raise ValueError("can only merge sweeps run on the same seeds with the same costs")
        if other.env_id != self.env_id:
            raise ValueError("can only merge sweeps of the same env")
        return SweepResult(param=self.param, values=self.values,
                           points=self.points + other.points, oracle=self.oracle or other.oracle,
                           costs=self.costs, seeds=self.seeds, env_kwargs=self.env_kwargs,
                           env_id=self.env_id)

    def best(self, predictor: str, key: str = "expected_cost") -> SweepPoint:
        """The point of ``predictor`` (any swept parameter) with the lowest ``key``."""
        pts = self.all_points(predictor)
        if not pts:
            raise ValueError(f"predictor {predictor!r} is not in this sweep: {self.predictors}")
        return min(pts, key=lambda p: p.summary[key].value)

    def rows(self) -> list[dict[str, float]]:
        return [p.row() for p in self.points]


def threshold_sweep(
    predictors: Sequence[str] = PREDICTORS,
    values: Sequence[float] = DEFAULT_MARGINS,
    *,
    param: str = "margin",
    base_params: Mapping[str, Any] | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    n_episodes: int | None = 200,
    seeds: Sequence[int] | None = None,
    n_jobs: int = 1,
    costs: Costs | None = None,
    include_oracle: bool = True,
    progress: bool = True,
    n_boot: int = 200,
    env_id: str = ENV_ID,
    engine: Any = None,
) -> SweepResult:
    """Evaluate threshold agents over ``values`` of ``param`` with each predictor in the loop,
    in ``env_id``'s env (``"DeckLanding-v0"`` or ``"DeckLandingRotorcraft-v0"``).

    ``base_params`` are the other :class:`ThresholdAgent` parameters; ``env_kwargs`` the env's
    (``predictor`` is set per curve; the split defaults to test). Every point uses the same seeds
    (default: the first ``n_episodes`` published seeds of the split,
    :func:`agents.evaluation.split_seeds`).
    A non-zero ``rmse_gain`` needs a forecast: with ``"none"`` among the predictors it raises a
    ``ValueError`` (from :class:`CurrentStateThresholdAgent`) before any episode runs.

    ``engine``: where the episodes run. None or ``"local"``: this machine, on ``n_jobs``
    processes. ``"ray"`` (a local Ray instance) or an :class:`agents.benchmark.ray_engine.RayEngine`
    (e.g. ``RayEngine(address="head:6379")``): each (predictor, value) point as one Ray Tune
    trial; the result equals the local engine's. Any object with ``run_jobs(jobs, progress,
    desc, env_id)`` returning :func:`~agents.evaluation.run_many`'s result works.
    """
    env_id = check_env_id(env_id)
    runner = _engine(engine, n_jobs)
    allowed = ROTORCRAFT_SWEEP_PARAMS if env_id == ROTORCRAFT_ENV_ID else SWEEP_PARAMS
    if param not in allowed:
        raise ValueError(f"unknown sweep parameter {param!r} for {env_id}; choose one of "
                         f"{allowed}")
    predictors = list(predictors)
    if not predictors:
        raise ValueError("give at least one predictor to sweep")
    values = [float(v) for v in values]
    if not values:
        raise ValueError("give at least one value to sweep")
    for what, given in (("predictors", predictors), ("values", values)):
        twice = sorted({x for x in given if given.count(x) > 1}, key=str)
        if twice:  # each point once: a repeat would only duplicate results
            raise ValueError(f"sweep {what} given more than once: {twice}")
    env_kwargs = dict(env_kwargs or {})
    seed_list = resolve_seeds(n_episodes, seeds, env_kwargs.get("split", "test"))
    costs = costs or default_costs(env_id)
    jobs = []
    keys = []
    for pred in predictors:
        kw = dict(env_kwargs, predictor=pred)
        for v in values:
            params = dict(base_params or {})
            params[param] = v
            jobs.append((threshold_agent(pred, env_id, **params), kw, seed_list))
            keys.append((pred, v, params))
    if include_oracle:
        # The oracle agent ignores forecasts; "none" is the cheapest env to run it in.
        jobs.append((OracleAgent(), dict(env_kwargs, predictor="none"), seed_list))
    if runner is None:
        results = run_many(jobs, n_jobs=n_jobs, progress=progress, desc=f"sweep {param}",
                           env_id=env_id)
    else:
        results = runner.run_jobs(jobs, progress=progress, desc=f"sweep {param}", env_id=env_id)
    points = [SweepPoint.of(pred, param, v, params, eps, costs, n_boot)
              for (pred, v, params), eps in zip(keys, results, strict=False)]
    oracle = None
    if include_oracle:
        oracle = SweepPoint.of("oracle-agent", param, math.nan, {}, results[-1], costs, n_boot)
    return SweepResult(param=param, values=tuple(values), points=points, oracle=oracle,
                       costs=costs, seeds=tuple(seed_list), env_kwargs=env_kwargs,
                       env_id=env_id)


def evaluate_grid(specs: Sequence[tuple[str, str, float, dict[str, Any]]],
                  make_agent: Callable[[str, dict[str, Any]], Any],
                  env_kwargs: Mapping[str, Any], split: str, seeds: Sequence[int],
                  costs: Costs, n_jobs: int, progress: bool, n_boot: int, desc: str,
                  env_id: str = ENV_ID, envs: EnvCache | None = None) -> list[SweepPoint]:
    """The agents ``make_agent(predictor, params)`` of the points ``(predictor, param, value,
    params)`` on one split, in one pool (the envs from ``envs`` when given)."""
    jobs = [(make_agent(pred, params), dict(env_kwargs, predictor=pred, split=split), seeds)
            for pred, _, _, params in specs]
    results = run_many(jobs, n_jobs=n_jobs, progress=progress, desc=desc, env_id=env_id,
                       envs=envs)
    return [SweepPoint.of(pred, param, value, params, eps, costs, n_boot)
            for (pred, param, value, params), eps in zip(specs, results, strict=True)]


def cheapest(points: Sequence[SweepPoint]) -> SweepPoint:
    """The point with the lowest expected cost (ties: the first in sweep order)."""
    return min(points, key=lambda p: p.summary["expected_cost"].value)


@dataclass(frozen=True)
class Confirmation:
    """The validation check of a setting chosen by a sweep against the default setting.

    A sweep's cheapest point is the cheapest of many noisy estimates, so on its own it is biased
    towards luck (the winner's curse). The candidate is re-run beside the default on more
    validation episodes (the same seeds for both: paired) and replaces the default only when the
    paired 95 % interval of ``candidate - default`` lies below 0 (significantly cheaper);
    otherwise the default is kept (:attr:`replaced` False) and the report says so.
    """

    predictor: str
    default: dict[str, Any]
    candidate: dict[str, Any]
    #: ``candidate - default`` in expected cost per episode (None: the candidate is the default)
    difference: Estimate | None
    #: the confirmation's validation points of the default and the candidate (same seeds)
    default_point: SweepPoint | None
    candidate_point: SweepPoint | None
    n_episodes: int

    @property
    def replaced(self) -> bool:
        """The candidate replaced the default (significantly cheaper on validation)."""
        return self.difference is not None and self.difference.high < 0

    @property
    def selected(self) -> dict[str, Any]:
        return dict(self.candidate if self.replaced else self.default)

    def to_dict(self) -> dict[str, Any]:
        return {"predictor": self.predictor, "default": self.default,
                "candidate": self.candidate, "replaced": self.replaced,
                "selected": self.selected, "n_episodes": self.n_episodes,
                "difference": None if self.difference is None else self.difference.to_dict()}


def confirm_selections(candidates: Mapping[str, tuple[dict[str, Any], dict[str, Any]]],
                       make_agent: Callable[[str, dict[str, Any]], Any],
                       env_kwargs: Mapping[str, Any], seeds: Sequence[int], costs: Costs,
                       n_jobs: int = 1, progress: bool = True, n_boot: int = 1000,
                       desc: str = "validation confirm", env_id: str = ENV_ID,
                       envs: EnvCache | None = None) -> dict[str, Confirmation]:
    """:class:`Confirmation` per predictor of ``candidates`` (``{predictor: (default params,
    candidate params)}``): both settings on the validation ``seeds`` in one pool (a candidate
    equal to its default is not re-run)."""
    from agents.evaluation import paired_cost_difference

    seeds = [int(s) for s in seeds]
    specs = []
    for pred, (default, cand) in candidates.items():
        if dict(default) != dict(cand):
            specs += [(pred, "default", math.nan, dict(default)),
                      (pred, "candidate", math.nan, dict(cand))]
    pts = evaluate_grid(specs, make_agent, env_kwargs, "validation", seeds, costs, n_jobs,
                        progress, n_boot, desc, env_id, envs) if specs else []
    by = {(q.predictor, q.param): q for q in pts}
    out = {}
    for pred, (default, cand) in candidates.items():
        d_pt, c_pt = by.get((pred, "default")), by.get((pred, "candidate"))
        diff = None if d_pt is None else paired_cost_difference(
            c_pt.episodes, d_pt.episodes, costs=costs, n_boot=n_boot)
        out[pred] = Confirmation(pred, dict(default), dict(cand), diff, d_pt, c_pt,
                                 len(seeds))
    return out


def _engine(engine: Any, n_jobs: int) -> Any:
    """The runner of an ``engine`` argument (None for the local engine), checked before any
    work: ``"ray"`` needs Ray installed (:func:`agents.benchmark.ray_engine.require_ray`)."""
    if engine is None or engine == "local":
        return None
    if n_jobs != 1:
        raise ValueError(f"n_jobs={n_jobs} sets the local engine's processes; the {engine!r} "
                         "engine runs the points as its own trials (leave n_jobs at 1)")
    if engine == "ray":
        from agents.benchmark.ray_trials import RayEngine

        return RayEngine()
    if isinstance(engine, str):
        raise ValueError(f"unknown engine {engine!r}; choose 'local' or 'ray'")
    if not callable(getattr(engine, "run_jobs", None)):
        raise ValueError(f"engine must be 'local', 'ray' or have a run_jobs method, got "
                         f"{type(engine).__name__}")
    return engine


def value_of_predictor(
    sweep: SweepResult,
    baseline: str = "none",
    n_boot: int = 1000,
    seed: int = 0,
) -> dict[str, Estimate]:
    """Fraction of the cost gap (best current-state threshold -> oracle agent) each predictor's
    best threshold closes, with a paired bootstrap 95 % interval (re-selecting the best value in
    each resample). 1 = as good as the oracle agent, 0 = no better than the current state,
    negative = worse.
    """
    if sweep.oracle is None:
        raise ValueError("the sweep has no oracle-agent evaluation (include_oracle=False)")
    if baseline not in sweep.predictors:
        raise ValueError(f"baseline predictor {baseline!r} is not in the sweep")
    return gap_closed(sweep.all_points(baseline), sweep.oracle,
                      {pred: sweep.all_points(pred) for pred in sweep.predictors}, sweep.costs,
                      n_boot, seed)


def gap_closed(baseline: Sequence[SweepPoint], oracle: SweepPoint,
               candidates: Mapping[str, Sequence[SweepPoint]], costs: Costs,
               n_boot: int = 1000, seed: int = 0) -> dict[str, Estimate]:
    """Fraction of the expected-cost gap (the cheapest ``baseline`` point -> ``oracle``) that the
    cheapest point of each candidate closes, with a paired bootstrap 95 % interval over the
    episodes that re-selects the cheapest points in every resample (with one point each, the
    selection stays fixed)."""
    def cost_matrix(points: Sequence[SweepPoint]) -> np.ndarray:
        return np.array([[e.cost(costs) for e in p.episodes] for p in points])

    base = cost_matrix(baseline)
    orc = cost_matrix([oracle])[0]
    n = orc.size
    boot_idx = np.random.default_rng(seed).integers(0, n, size=(n_boot, n))

    def closed(mat: np.ndarray, idx: np.ndarray | None) -> float:
        sel = slice(None) if idx is None else idx
        c_base = base[:, sel].mean(axis=1).min()
        c_pred = mat[:, sel].mean(axis=1).min()
        gap = c_base - orc[sel].mean()
        return float((c_base - c_pred) / gap) if gap > 1e-12 else math.nan

    out: dict[str, Estimate] = {}
    for pred, points in candidates.items():
        mat = cost_matrix(points)
        boots = np.array([closed(mat, idx) for idx in boot_idx])
        boots = boots[np.isfinite(boots)]
        low, high = (np.quantile(boots, [0.025, 0.975]) if boots.size else (math.nan, math.nan))
        out[pred] = Estimate(value=closed(mat, None), low=float(low), high=float(high), n=n)
    return out
