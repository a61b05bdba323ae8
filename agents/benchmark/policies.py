"""The policy benchmark (issue 27): learned landing-decision policies against the best threshold
agent, every variant trained with the same budget and seeds, selected on validation, reported on
the test split in one table.

* :class:`PolicyVariant` is one way to train the policy of :func:`agents.policy.train_policy`
  (sb3-contrib ``MaskablePPO`` on the report's cost): a name, the algorithm, env settings over
  the run's, ``train_policy`` settings and hyperparameters over its defaults.
  :data:`VARIANTS` lists them per env (:func:`variants_for`); each fixed-wing variant differs
  from the current residual policy (what the decisions report trains today) in one thing:

  - ``residual``: :data:`agents.policy.POLICY_SETTINGS` as they are (residual on the threshold
    agent selected on validation for AR, ``"commit"`` mode);
  - ``scratch``: no residual base (``base=None``): the policy decides every step itself;
  - ``risk-aware``: the env's calibrated interval and risk fields in the observation
    (``forecast_intervals=True``: ``fc_z_lead_halfwidth``, ``fc_td_z_halfwidth``, ``p_unsafe``,
    ``p_wave_off_contact``);
  - ``history``: the last :data:`HISTORY_FRAMES` observations stacked (``frame_stack``).

  History is the project's own frame stack (:class:`agents.policy.ObservationView`), not SB3's
  ``VecFrameStack`` nor ``sb3_contrib.RecurrentPPO``: the same code builds the input in
  training (the wrapper) and in the agent (:class:`agents.policy.PolicyAgent`), so a saved
  policy sees at evaluation what it saw in training; it keeps the action masks and the
  residual flags (``VecFrameStack`` would stack the flags too and the agent could not rebuild
  its input; ``RecurrentPPO`` has no masks, and no validation selection, agent or safe loader
  here). On ``DeckLandingRotorcraft-v0`` only ``scratch`` and ``history`` run: a residual base
  is the fixed-wing threshold agent (``train_policy`` refuses one there) and the rotorcraft env
  has no interval fields.
* :func:`train_variants` trains every (variant, seed) with the same budget, keeps each run's
  validation score (the checkpoint selection's own: :data:`agents.policy.SELECTION_RULES`, on
  the validation split) and training time, and selects each variant's seed by that score on
  validation (the lowest; ties: the earlier seed). Nothing there looks at the test split.
* :func:`policy_table` evaluates each variant's selected policy on the test episodes of a
  :func:`agents.benchmark.decisions.run_benchmark` result (the same seeds as its threshold rows,
  paired by common random numbers) and scores each against the best threshold agent (on
  validation: :func:`best_threshold`) and, for the rotorcraft, the selected Energy Index agent,
  with :func:`agents.benchmark.resolution.compare` (paired difference, its 95 % interval and
  minimum detectable difference) and :func:`~agents.benchmark.resolution.row_metrics`. Variants
  that lose stay in the table.
"""

from __future__ import annotations

import logging
import math
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.benchmark.decisions import BenchmarkResult, best_deployable
from agents.evaluation import (
    EpisodeRecord,
    check_env_id,
    default_costs,
    one_thread,
    run_many,
    spawned_pool,
    summarize,
)
from agents.policy import ALGO, load_policy, train_policy
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID

__all__ = ["DEFAULT_SEEDS", "HISTORY_FRAMES", "INTERVAL_FIELDS", "PolicyRow", "PolicyTable",
           "PolicyVariant", "REPORT_BUDGET_STEPS", "SeedRun", "VARIANTS", "VariantResult",
           "VariantsResult",
           "best_threshold", "check_variants", "policy_table", "table_markdown",
           "train_variants", "variants_for"]

log = logging.getLogger(__name__)

#: Training seeds per variant (issue 27: at least three).
DEFAULT_SEEDS: tuple[int, ...] = (0, 1, 2)
#: Timesteps per (variant, seed) of the reports' policy benchmark (issue 27: each run within
#: 10 minutes on this 2-core machine): the residual policy's 150,000 default took 834 s in the
#: decisions report at 2026-12-23 (its validation selection chose the 100,000-step checkpoint);
#: 100,000 is about 560 s a run, one run per core. ``--timesteps`` runs longer.
REPORT_BUDGET_STEPS = 100_000
#: Observations the ``history`` variant stacks (the current one and three before it: 1.5 s at
#: the default ``decision_dt`` of 0.5 s).
HISTORY_FRAMES: int = 4
#: The fixed-wing observation's fields with ``forecast_intervals=True`` (``DeckLanding-v0``).
INTERVAL_FIELDS: tuple[str, ...] = ("fc_z_lead_halfwidth", "fc_td_z_halfwidth", "p_unsafe",
                                    "p_wave_off_contact")
#: Env settings a run may differ in from the benchmark it is reported beside: where forecasts
#: are cached and whether the env prints progress (not what an episode is).
_RUN_ONLY = frozenset({"cache_dir", "use_cache", "progress", "predictor"})


@dataclass(frozen=True)
class PolicyVariant:
    """One way to train the policy: ``env_kwargs`` over the run's env settings, ``settings``
    over :data:`agents.policy.POLICY_SETTINGS`, ``hyperparams`` (``policy_kwargs`` included)
    over :data:`agents.policy.POLICY_HYPERPARAMS`. ``algo``: :data:`agents.policy.ALGO` (the
    one trainer with the validation checkpoint selection on the report's cost)."""

    name: str
    description: str
    algo: str = ALGO
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    settings: Mapping[str, Any] = field(default_factory=dict)
    hyperparams: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"a policy variant needs a name, got {self.name!r}")
        if self.algo != ALGO:
            raise ValueError(f"policy variant {self.name!r}: algo must be {ALGO!r} (trained by "
                             f"agents.policy.train_policy), got {self.algo!r}")
        for what in ("env_kwargs", "settings", "hyperparams"):
            if not isinstance(getattr(self, what), Mapping):
                raise ValueError(f"policy variant {self.name!r}: {what} must be a mapping, got "
                                 f"{type(getattr(self, what)).__name__}")
        clash = sorted(k for k in self.env_kwargs if k == "split" or k.startswith("reward_"))
        if clash:
            raise ValueError(f"policy variant {self.name!r}: env_kwargs {clash} are set by "
                             "train_policy (splits and rewards from the costs)")
        if "n_timesteps" in self.hyperparams or "n_envs" in self.hyperparams:
            raise ValueError(f"policy variant {self.name!r}: the budget (n_timesteps, n_envs) "
                             "is the run's, the same for every variant")


_RESIDUAL = PolicyVariant(
    "residual", "MaskablePPO residual on the selected threshold agent (the decisions report's)")
#: The variants per env (module docstring).
VARIANTS: dict[str, tuple[PolicyVariant, ...]] = {
    ENV_ID: (
        _RESIDUAL,
        PolicyVariant("scratch", "MaskablePPO from scratch (no residual base)",
                      settings={"base": None}),
        PolicyVariant("risk-aware", "the residual policy with the interval and risk fields",
                      env_kwargs={"forecast_intervals": True}),
        PolicyVariant("history", f"the residual policy on the last {HISTORY_FRAMES} "
                      "observations (frame stack)", settings={"frame_stack": HISTORY_FRAMES}),
    ),
    ROTORCRAFT_ENV_ID: (
        PolicyVariant("scratch", "MaskablePPO from scratch, unmasked (the env has no masks)",
                      settings={"base": None}),
        PolicyVariant("history", f"from scratch on the last {HISTORY_FRAMES} observations "
                      "(frame stack)", settings={"base": None, "frame_stack": HISTORY_FRAMES}),
    ),
}


def variants_for(env_id: str = ENV_ID, names: Sequence[str] | None = None
                 ) -> tuple[PolicyVariant, ...]:
    """The :data:`VARIANTS` of ``env_id``, or those named (in the order given; ``ValueError``
    naming the known ones for another name)."""
    known = {v.name: v for v in VARIANTS[check_env_id(env_id)]}
    if names is None:
        return tuple(known.values())
    out = []
    for n in names:
        if n not in known:
            raise ValueError(f"unknown policy variant {n!r} for {check_env_id(env_id)}; known: "
                             f"{sorted(known)}")
        out.append(known[n])
    return tuple(out)


def check_variants(env_id: str, variants: Sequence[PolicyVariant]) -> list[PolicyVariant]:
    """``variants`` as a list, checked for ``env_id`` before any training: at least one,
    distinct names, and on the rotorcraft no residual base (``settings={"base": None}``: its
    base would be the fixed-wing threshold agent) and no interval fields."""
    env_id = check_env_id(env_id)
    variants = list(variants)
    if not variants:
        raise ValueError("give at least one policy variant")
    for v in variants:
        if not isinstance(v, PolicyVariant):
            raise ValueError(f"variants must be PolicyVariant objects, got {type(v).__name__}")
    names = [v.name for v in variants]
    if len(set(names)) != len(names):
        raise ValueError(f"policy variant names must be distinct, got {names}")
    if env_id == ROTORCRAFT_ENV_ID:
        for v in variants:
            if v.settings.get("base", "missing") is not None:
                raise ValueError(f"policy variant {v.name!r}: on {env_id} give settings "
                                 "{'base': None} (a residual base is the DeckLanding-v0 "
                                 "threshold agent)")
    return variants


@dataclass
class SeedRun:
    """One (variant, seed) training run."""

    seed: int
    #: the validation-selected checkpoint (:class:`agents.policy.PolicyAgent`)
    agent: Any
    #: the selection rule's score of that checkpoint on the validation episodes (lower is
    #: better; ``"upper"``: the upper end of its expected cost's 95 % interval)
    validation_score: float
    #: its expected cost on the validation episodes
    validation_cost: float
    #: wall time of the run [s]: env set-up (the forecast tables, unless cached), training
    #: and its validation evaluations
    train_s: float
    #: wall time of the training itself [s] (``model.learn``, its validation evaluations
    #: included: the config's ``wall_time_s``)
    learn_s: float = math.nan


@dataclass
class VariantResult:
    """Every seed's run of one variant and the seed selected on validation."""

    variant: PolicyVariant
    runs: list[SeedRun]
    selected_seed: int

    @property
    def selected(self) -> SeedRun:
        return next(r for r in self.runs if r.seed == self.selected_seed)

    @property
    def validation_scores(self) -> dict[int, float]:
        return {r.seed: r.validation_score for r in self.runs}


@dataclass
class VariantsResult:
    """What :func:`train_variants` returns: per variant name, its :class:`VariantResult`."""

    env_id: str
    env_kwargs: dict[str, Any]
    budget_steps: int
    seeds: tuple[int, ...]
    variants: dict[str, VariantResult]
    settings: dict[str, Any] = field(default_factory=dict)


def _select_seed(runs: Sequence[SeedRun]) -> int:
    """The seed whose run scores lowest on validation (ties: the earlier in the seed list)."""
    best = min(range(len(runs)), key=lambda i: (runs[i].validation_score, i))
    return runs[best].seed


def train_variants(
    env_id: str,
    env_kwargs: Mapping[str, Any] | None,
    variants: Sequence[PolicyVariant],
    seeds: Sequence[int] = DEFAULT_SEEDS,
    budget_steps: int = 50_000,
    *,
    n_envs: int | None = None,
    hyperparams: Mapping[str, Any] | None = None,
    settings: Mapping[str, Any] | None = None,
    costs: Any = None,
    progress: bool = True,
    torch_threads: int = 1,
    n_jobs: int = 1,
) -> VariantsResult:
    """Train every (variant, seed) with ``budget_steps`` timesteps (:func:`train_policy`: the
    train split for training, the validation split for the checkpoint) and select each
    variant's seed on validation (module docstring).

    ``n_jobs > 1`` trains that many runs at once in spawned worker processes (one torch and
    BLAS thread each), each saving its policy to a temporary folder that this process loads
    back with :func:`agents.policy.load_policy` (no unpickling); a run's numbers are the ones
    it gets alone (the same seeds, tested), only the wall times differ. A failed run raises
    here, naming the variant and seed.

    ``env_kwargs``: the env settings every variant shares (its own ``env_kwargs`` on top);
    ``hyperparams`` and ``settings``: shared overrides of ``train_policy``'s defaults (e.g.
    ``{"eval_freq": 5000, "n_eval_episodes": 200}``), each variant's own on top. ``costs``:
    default the env's (:func:`agents.evaluation.default_costs`).
    """
    from agents.benchmark.ray_engine import check_seeds

    env_id = check_env_id(env_id)
    variants = check_variants(env_id, variants)
    seeds = tuple(check_seeds(seeds))
    if isinstance(budget_steps, bool) or int(budget_steps) != budget_steps or budget_steps < 1:
        raise ValueError(f"budget_steps must be a whole number >= 1, got {budget_steps!r}")
    if isinstance(n_jobs, bool) or int(n_jobs) != n_jobs or n_jobs < 1:
        raise ValueError(f"n_jobs must be a whole number >= 1, got {n_jobs!r}")
    costs = costs or default_costs(env_id)
    base_kw = dict(env_kwargs or {})
    jobs = [(v, seed, {
        "env_kwargs": dict(base_kw, **v.env_kwargs), "total_timesteps": int(budget_steps),
        "n_envs": n_envs, "seed": seed,
        "hyperparams": {**dict(hyperparams or {}), **dict(v.hyperparams)},
        "settings": {**dict(settings or {}), **dict(v.settings)}, "costs": costs,
        "torch_threads": torch_threads, "env_id": env_id}) for v in variants for seed in seeds]
    if int(n_jobs) == 1:
        done = [_train_run(kw, progress) for _, _, kw in jobs]
    else:
        done = _train_in_workers(jobs, int(n_jobs), progress)
    out: dict[str, VariantResult] = {}
    for v in variants:
        runs = [run for (w, _, _), run in zip(jobs, done, strict=True) if w is v]
        out[v.name] = VariantResult(variant=v, runs=runs, selected_seed=_select_seed(runs))
    return VariantsResult(env_id=env_id, env_kwargs=base_kw, budget_steps=int(budget_steps),
                          seeds=seeds, variants=out,
                          settings={"n_envs": n_envs, "hyperparams": dict(hyperparams or {}),
                                    "settings": dict(settings or {}), "costs": costs})


def _train_run(job: Mapping[str, Any], progress: bool = False,
               path: str | None = None) -> SeedRun:
    """Train one (variant, seed) (:func:`train_policy` with ``job``'s arguments)."""
    t0 = time.perf_counter()
    agent = train_policy(**job, path=path, progress=progress)
    val = agent.config["validation"]
    return SeedRun(seed=int(job["seed"]), agent=agent,
                   validation_score=float(val["selected_score"]),
                   validation_cost=float(val["selected_expected_cost"]),
                   train_s=round(time.perf_counter() - t0, 2),
                   learn_s=float(agent.config.get("wall_time_s", math.nan)))


def _train_to(job: Mapping[str, Any], path: str) -> dict[str, float]:
    """In a worker process: train one run into ``path``; its numbers, the agent left there."""
    with one_thread():
        run = _train_run(job, False, path)
    return {"validation_score": run.validation_score, "validation_cost": run.validation_cost,
            "train_s": run.train_s, "learn_s": run.learn_s}


def _train_in_workers(jobs: Sequence[tuple[PolicyVariant, int, Mapping[str, Any]]],
                      n_jobs: int, progress: bool) -> list[SeedRun]:
    """Every job's :class:`SeedRun`, trained ``n_jobs`` at a time in spawned workers."""
    with tempfile.TemporaryDirectory(prefix="dl-variants-") as tmp, \
            spawned_pool(min(n_jobs, len(jobs))) as pool:
        paths = [str(Path(tmp) / f"run{i}.zip") for i in range(len(jobs))]
        futures = [pool.submit(_train_to, kw, path)
                   for (_, _, kw), path in zip(jobs, paths, strict=True)]
        runs = []
        for (v, seed, _), fut, path in zip(jobs, futures, paths, strict=True):
            try:
                got = fut.result()
            except Exception as exc:
                pool.shutdown(wait=True, cancel_futures=True)  # the runs not started: dropped
                raise RuntimeError(f"policy variant {v.name!r}, seed {seed}: training "
                                   f"failed: {exc}") from exc
            agent = load_policy(path)
            agent.path = None  # the folder goes with this call
            runs.append(SeedRun(seed=seed, agent=agent, **got))
            if progress:
                log.info("policy variant %s, seed %d trained in %.0f s", v.name, seed,
                         got["train_s"])
    return runs


# -- the table (test split) -------------------------------------------------------------------


def best_threshold(bench: BenchmarkResult) -> str:
    """The predictor whose selected threshold agent is cheapest on *validation*: the decisions
    report's :func:`~agents.benchmark.decisions.best_deployable`; on the rotorcraft among the
    forecasts only (its ``"none"`` rows are the Energy Index agent, a comparator of its own)."""
    if bench.settings.get("env_id", ENV_ID) != ROTORCRAFT_ENV_ID:
        return best_deployable(bench)
    cands = [p for p in bench.predictors if p not in ("none", "oracle")]
    if not cands:
        raise ValueError("the rotorcraft benchmark has no threshold agent on a deployable "
                         "forecast to compare the policies with (predictors: "
                         f"{sorted(bench.predictors)})")
    return min(cands, key=lambda p:
               bench.predictors[p].selected_validation.summary["expected_cost"].value)


@dataclass
class PolicyRow:
    """One variant's line of the table: its validation-selected seed on the test episodes."""

    variant: str
    predictor: str
    selected_seed: int
    validation_scores: dict[int, float]
    #: the selected run's training time (``model.learn``) and the mean over the variant's
    #: seeds [s]; ``run_s``: the selected run's wall time with the env set-up
    train_s: float
    mean_train_s: float
    run_s: float
    #: :func:`agents.evaluation.summarize`'s summary (``expected_cost``, rates) on test
    summary: dict[str, Any]
    #: :func:`agents.benchmark.resolution.row_metrics` (rates per 1,000 approaches)
    metrics: dict[str, Any]
    #: comparator name -> :class:`agents.benchmark.resolution.Comparison` (this row minus it)
    comparisons: dict[str, Any]
    episodes: tuple[EpisodeRecord, ...] = ()

    @property
    def seed_spread(self) -> float:
        """Largest minus smallest validation score across the variant's seeds."""
        v = list(self.validation_scores.values())
        return max(v) - min(v)


@dataclass
class PolicyTable:
    """:func:`policy_table`'s result: a row per variant and the comparators' test episodes."""

    env_id: str
    rows: list[PolicyRow]
    #: comparator name -> (predictor, its selected setting, its test episodes)
    comparators: dict[str, tuple[str, dict[str, Any], tuple[EpisodeRecord, ...]]]
    #: the comparator of the ``vs best threshold`` columns
    best: str
    seeds: tuple[int, ...]
    costs: Any
    budget_steps: int

    def row(self, variant: str) -> PolicyRow:
        for r in self.rows:
            if r.variant == variant:
                return r
        raise KeyError(f"no row for policy variant {variant!r}")


def _same_setting(a: Any, b: Any) -> bool:
    """Whether two env settings are the same (the same object, or equal where ``==`` gives a
    plain answer; records holding arrays compare by identity)."""
    if a is b:
        return True
    try:
        return bool(a == b)
    except (TypeError, ValueError):  # an array's ambiguous truth value
        return False


def _check_same_env(bench: BenchmarkResult, result: VariantsResult) -> None:
    env_id = check_env_id(bench.settings.get("env_id", ENV_ID))
    if env_id != result.env_id:
        raise ValueError(f"the policies were trained on {result.env_id}, the benchmark ran "
                         f"{env_id}")
    a = {k: v for k, v in dict(bench.settings["env_kwargs"]).items() if k not in _RUN_ONLY}
    b = {k: v for k, v in result.env_kwargs.items() if k not in _RUN_ONLY}
    differ = sorted(k for k in set(a) | set(b) if k not in a or k not in b
                    or not _same_setting(a[k], b[k]))
    if differ:
        raise ValueError(f"the policies were trained with other env settings than the "
                         f"benchmark's: {differ} differ (train them with the benchmark's "
                         "env_kwargs)")


def policy_table(bench: BenchmarkResult, result: VariantsResult, *, n_jobs: int = 1,
                 progress: bool = True, n_boot: int = 2000) -> PolicyTable:
    """Each variant's selected policy on ``bench``'s test episodes (the seeds of its threshold
    rows, the benchmark's env settings plus the variant's own, with the predictor the policy
    was trained with), scored against the best threshold agent (:func:`best_threshold`, its
    selected setting) and, on the rotorcraft, the selected Energy Index agent (module
    docstring). ``bench`` and ``result`` must share the env and its settings."""
    from agents.benchmark.resolution import compare, row_metrics

    _check_same_env(bench, result)
    env_id = result.env_id
    costs = bench.costs
    seeds = [e.seed for e in bench.oracle.episodes]
    best = best_threshold(bench)
    comparators: dict[str, tuple[str, dict[str, Any], tuple[EpisodeRecord, ...]]] = {}
    best_name = f"best threshold ({best})"
    comparators[best_name] = (best, dict(bench.predictors[best].selected),
                              tuple(bench.predictors[best].test_selected.episodes))
    if env_id == ROTORCRAFT_ENV_ID and "none" in bench.predictors:
        ei = bench.predictors["none"]
        comparators["energy index"] = ("none", dict(ei.selected),
                                       tuple(ei.test_selected.episodes))
    for name, (_, _, eps) in comparators.items():
        if [e.seed for e in eps] != seeds:
            raise ValueError(f"the benchmark's {name} row is not on its headline test seeds")
    test_kw = dict(bench.settings["env_kwargs"], split="test")
    jobs = []
    for vr in result.variants.values():
        agent = vr.selected.agent
        jobs.append((agent, dict(test_kw, **vr.variant.env_kwargs, predictor=agent.predictor),
                     seeds))
    results = run_many(jobs, n_jobs=n_jobs, progress=progress, desc="policy variants",
                       env_id=env_id)
    rows = []
    for vr, eps in zip(result.variants.values(), results, strict=True):
        summary, _ = summarize(eps, costs=costs, n_boot=n_boot)
        rows.append(PolicyRow(
            variant=vr.variant.name, predictor=vr.selected.agent.predictor,
            selected_seed=vr.selected_seed, validation_scores=vr.validation_scores,
            train_s=vr.selected.learn_s,
            mean_train_s=round(sum(r.learn_s for r in vr.runs) / len(vr.runs), 2),
            run_s=vr.selected.train_s,
            summary=summary, metrics=row_metrics(eps, n_boot),
            comparisons={name: compare(f"policy {vr.variant.name}", eps, name, c_eps, costs,
                                       n_boot=n_boot)
                         for name, (_, _, c_eps) in comparators.items()},
            episodes=tuple(eps)))
    return PolicyTable(env_id=env_id, rows=rows, comparators=comparators, best=best_name,
                       seeds=tuple(seeds), costs=costs, budget_steps=result.budget_steps)


def _num(x: float, digits: int = 4) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def table_markdown(table: PolicyTable) -> list[str]:
    """The table as Markdown lines: per variant the test expected cost (95 % interval), unsafe
    landings and wave-offs per 1,000 approaches, training time (selected seed; mean per seed),
    the selected seed and the spread of the validation scores across seeds, and the paired
    difference to each comparator (95 % cluster interval, minimum detectable difference)."""
    comps = list(table.comparators)
    head = ["variant", "expected cost [95 % CI]", "unsafe / 1,000 appr.", "wave-offs / 1,000 "
            "appr.", "training s (seed; mean)", "seed (validation spread)"]
    head += [f"vs {c} [95 % CI] (MDD)" for c in comps]
    lines = [f"{len(table.seeds)} test episodes per row (the threshold rows' seeds), "
             f"{table.budget_steps} training timesteps per seed.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in table.rows:
        c = r.summary["expected_cost"]
        cells = [r.variant, f"{_num(c.value)} [{_num(c.low)}, {_num(c.high)}]",
                 _num(r.metrics["unsafe_per_1000_approaches"].value, 1),
                 _num(r.metrics["wave_offs_per_1000_approaches"].value, 1),
                 f"{r.train_s:g}; {r.mean_train_s:g}",
                 f"{r.selected_seed} ({_num(r.seed_spread)})"]
        for name in comps:
            d = r.comparisons[name].cost
            cells.append(f"{d.mean:+.4f} [{d.low:+.4f}, {d.high:+.4f}] ({_num(d.mdd)})")
        lines.append("| " + " | ".join(cells) + " |")
    return lines
