"""Hyperparameter search of a policy variant (issue 27), scored on the validation split, on this
machine or as Ray Tune trials (on a local Ray or a cluster).

A search space is a fixed grid (:data:`SEARCH_SPACES`, per variant of
:mod:`agents.benchmark.policies`; :func:`grid_points`): every point is trained on every seed with
the same budget by :func:`agents.policy.train_policy` (the variant's own settings and
hyperparameters, the point's on top), and scored by the checkpoint selection's own validation
score (:data:`agents.policy.SELECTION_RULES`: by default the upper end of the validation expected
cost's 95 % interval; nothing looks at the test split). The point with the lowest mean score
across the seeds is the search's pick (ties: the earlier in grid order).

Engines (:data:`agents.benchmark.ray_engine.ENGINES`): ``"local"`` trains the (point, seed)
pairs one after another here; ``"ray"`` runs each pair as one Ray Tune trial
(``ray.tune.Tuner`` over a ``tune.grid_search`` of the trials, through
:func:`agents.benchmark.ray_engine.run_trials`; ``address``: a cluster, ``"auto"`` or
``"ray://host:port"``; default a local instance) and only the scores come back. Each trial is
the same training as the local engine's (one torch thread, single-threaded BLAS, the same seed),
so both engines give the same scores and the same pick (a test checks it on a local Ray).
ASHA is not used: a grid this small is cheaper to run in full than to schedule, and early
stopping would make the two engines' results differ by design.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from agents.benchmark.policies import PolicyVariant, check_variants
from agents.evaluation import check_env_id, default_costs
from agents.policy import POLICY_HYPERPARAMS, train_policy

__all__ = ["DEFAULT_SPACE", "SEARCH_SPACES", "SEARCHABLE", "SearchResult", "SearchTrial",
           "grid_points", "search_policy", "search_space"]

#: The grid of every variant without one of its own: the learning rate around the default
#: (3e-4) and the rollout length per env (the default 1024, and a quarter of it).
DEFAULT_SPACE: dict[str, tuple[Any, ...]] = {"learning_rate": (1e-4, 3e-4, 1e-3),
                                             "n_steps": (256, 1024)}
#: Per variant name: from scratch the policy must find every wave-off call itself, so the
#: entropy bonus is searched beside the learning rate.
SEARCH_SPACES: dict[str, dict[str, tuple[Any, ...]]] = {
    "scratch": {"learning_rate": (3e-4, 1e-3), "ent_coef": (0.0, 0.01)},
}
#: Hyperparameters a search may vary (:data:`agents.policy.POLICY_HYPERPARAMS`' but the budget
#: and the policy class).
SEARCHABLE: tuple[str, ...] = tuple(k for k in POLICY_HYPERPARAMS
                                    if k not in ("n_envs", "n_timesteps", "policy"))


def search_space(variant: PolicyVariant) -> dict[str, tuple[Any, ...]]:
    """The variant's grid: :data:`SEARCH_SPACES` by its name, else :data:`DEFAULT_SPACE`."""
    return dict(SEARCH_SPACES.get(variant.name, DEFAULT_SPACE))


def grid_points(space: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """Every point of the grid ``space`` (name -> values), the last name varying fastest.
    ``ValueError`` for an unknown hyperparameter (:data:`SEARCHABLE`), an empty or repeated
    list of values, or an empty space."""
    if not isinstance(space, Mapping) or not space:
        raise ValueError("a search space needs at least one hyperparameter and its values")
    names = list(space)
    for name in names:
        if name not in SEARCHABLE:
            raise ValueError(f"search space: unknown hyperparameter {name!r}; searchable: "
                             f"{list(SEARCHABLE)}")
        values = space[name]
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
            raise ValueError(f"search space: {name!r} needs a non-empty list of values, got "
                             f"{values!r}")
        if len({repr(v) for v in values}) != len(values):
            raise ValueError(f"search space: {name!r} lists a value twice: {list(values)}")
    return [dict(zip(names, combo, strict=True))
            for combo in itertools.product(*(list(space[n]) for n in names))]


@dataclass(frozen=True)
class SearchTrial:
    """One (point, seed) training run's validation result."""

    point: dict[str, Any]
    seed: int
    #: the selection rule's validation score of the selected checkpoint (lower is better)
    score: float
    #: its validation expected cost
    expected_cost: float
    selected_timesteps: int
    #: the validation expected cost at every checkpoint evaluated, in training order
    curve: tuple[float, ...]
    #: wall time of the run [s] (not compared between engines)
    train_s: float


@dataclass
class SearchResult:
    """A search's trials, in grid order then seed order, and its pick."""

    env_id: str
    variant: str
    space: dict[str, tuple[Any, ...]]
    seeds: tuple[int, ...]
    budget_steps: int
    engine: str
    trials: list[SearchTrial]
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def points(self) -> list[dict[str, Any]]:
        return grid_points(self.space)

    def mean_scores(self) -> list[tuple[dict[str, Any], float]]:
        """Each grid point and its mean validation score across the seeds, in grid order."""
        out = []
        for p in self.points:
            scores = [t.score for t in self.trials if t.point == p]
            out.append((p, sum(scores) / len(scores)))
        return out

    @property
    def best(self) -> dict[str, Any]:
        """The point with the lowest mean validation score (ties: the earlier)."""
        scored = self.mean_scores()
        i = min(range(len(scored)), key=lambda k: (scored[k][1], k))
        return dict(scored[i][0])

    @property
    def best_score(self) -> float:
        return min(s for _, s in self.mean_scores())

    def to_dict(self) -> dict[str, Any]:
        return {"env_id": self.env_id, "variant": self.variant,
                "space": {k: list(v) for k, v in self.space.items()},
                "seeds": list(self.seeds), "budget_steps": self.budget_steps,
                "engine": self.engine, "best": self.best, "best_score": self.best_score,
                "mean_scores": [{"point": p, "score": s} for p, s in self.mean_scores()],
                "trials": [{"point": t.point, "seed": t.seed, "score": t.score,
                            "expected_cost": t.expected_cost,
                            "selected_timesteps": t.selected_timesteps,
                            "curve": list(t.curve), "train_s": t.train_s}
                           for t in self.trials],
                "settings": self.settings}


def _train_point(env_id: str, env_kwargs: Mapping[str, Any], variant: PolicyVariant,
                 point: Mapping[str, Any], seed: int, budget_steps: int,
                 n_envs: int | None, settings: Mapping[str, Any], costs: Any) -> dict[str, Any]:
    """One (point, seed) run, the same on either engine (one BLAS and torch thread throughout,
    the env's forecasts included): its validation result as plain data."""
    from agents.evaluation import one_thread

    t0 = time.perf_counter()
    with one_thread():
        agent = train_policy(dict(env_kwargs, **variant.env_kwargs),
                             total_timesteps=budget_steps, n_envs=n_envs, seed=seed,
                             hyperparams={**dict(variant.hyperparams), **dict(point)},
                             settings={**dict(settings), **dict(variant.settings)}, costs=costs,
                             progress=False, torch_threads=1, env_id=env_id)
    val = agent.config["validation"]
    return {"score": float(val["selected_score"]),
            "expected_cost": float(val["selected_expected_cost"]),
            "selected_timesteps": int(val["selected_timesteps"]),
            "curve": [float(c["expected_cost"]) for c in val["curve"]],
            "train_s": round(time.perf_counter() - t0, 2)}


def _search_trial(config: dict[str, Any], jobs: Sequence[tuple[dict[str, Any], int]] = (),
                  env_id: str = "DeckLanding-v0", env_kwargs: Mapping[str, Any] | None = None,
                  variant: PolicyVariant | None = None, budget_steps: int = 1,
                  n_envs: int | None = None, settings: Mapping[str, Any] | None = None,
                  costs: Any = None) -> None:
    """Tune trainable: train (point, seed) ``jobs[config["trial"]]`` and report its result."""
    from ray import tune

    point, seed = jobs[config["trial"]]
    tune.report(_train_point(env_id, dict(env_kwargs or {}), variant, point, seed,
                             budget_steps, n_envs, dict(settings or {}), costs))


def search_policy(
    env_id: str,
    env_kwargs: Mapping[str, Any] | None,
    variant: PolicyVariant,
    *,
    space: Mapping[str, Sequence[Any]] | None = None,
    seeds: Sequence[int] = (0,),
    budget_steps: int = 50_000,
    engine: str = "local",
    address: str | None = None,
    num_cpus: int | None = None,
    cpus_per_trial: float = 1.0,
    n_envs: int | None = None,
    settings: Mapping[str, Any] | None = None,
    costs: Any = None,
    progress: bool = True,
) -> SearchResult:
    """Search ``variant``'s grid (``space``, default :func:`search_space`) on the validation
    split: every point on every seed, ``budget_steps`` timesteps each (module docstring).

    ``engine``: ``"local"`` or ``"ray"`` (``address``, ``num_cpus`` and ``cpus_per_trial`` are
    the Ray engine's: :class:`agents.benchmark.ray_engine.RaySession`; ``address`` with the
    local engine is a ``ValueError``). ``settings``: shared overrides of
    :data:`agents.policy.POLICY_SETTINGS` (e.g. ``eval_freq``, ``n_eval_episodes``), the
    variant's own on top. Everything is checked before the first trial.
    """
    from agents.benchmark.ray_engine import ENGINES, check_seeds

    env_id = check_env_id(env_id)
    check_variants(env_id, [variant])
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
    if engine == "local" and (address is not None or num_cpus is not None):
        raise ValueError("address and num_cpus are the Ray engine's: give engine='ray'")
    space = search_space(variant) if space is None else {k: tuple(v) for k, v in space.items()}
    points = grid_points(space)
    clash = sorted(set(space) & set(variant.hyperparams))
    if clash:
        raise ValueError(f"search space: {clash} are fixed by policy variant {variant.name!r}")
    seeds = tuple(check_seeds(seeds))
    if isinstance(budget_steps, bool) or int(budget_steps) != budget_steps or budget_steps < 1:
        raise ValueError(f"budget_steps must be a whole number >= 1, got {budget_steps!r}")
    budget_steps = int(budget_steps)
    if not (isinstance(cpus_per_trial, (int, float)) and math.isfinite(cpus_per_trial)
            and cpus_per_trial > 0):
        raise ValueError(f"cpus_per_trial must be > 0, got {cpus_per_trial!r}")
    costs = costs or default_costs(env_id)
    settings = dict(settings or {})
    kw = dict(env_kwargs or {})
    jobs = [(p, s) for p in points for s in seeds]
    if engine == "local":
        from predictor._lib.progress import Progress

        bar = Progress(len(jobs), f"search {variant.name}", enabled=progress, unit="runs")
        results = []
        try:
            for p, s in jobs:
                results.append(_train_point(env_id, kw, variant, p, s, budget_steps, n_envs,
                                            settings, costs))
                bar.update(1)
        finally:
            bar.close()
    else:
        from agents.benchmark.ray_engine import (
            RaySession,
            require_ray,
            run_trials,
            worker_env_kwargs,
        )

        require_ray()
        with RaySession(address, num_cpus):
            results = run_trials(
                _search_trial, len(jobs),
                parameters={"jobs": jobs, "env_id": env_id, "env_kwargs": worker_env_kwargs(kw),
                            "variant": variant, "budget_steps": budget_steps,
                            "n_envs": n_envs, "settings": settings, "costs": costs},
                cpus_per_trial=cpus_per_trial, progress=progress,
                desc=f"search {variant.name}", name="policy-search",
                labels=[f"policy {variant.name} {p} seed {s}" for p, s in jobs])
    trials = [SearchTrial(point=dict(p), seed=s, score=float(r["score"]),
                          expected_cost=float(r["expected_cost"]),
                          selected_timesteps=int(r["selected_timesteps"]),
                          curve=tuple(r["curve"]), train_s=float(r["train_s"]))
              for (p, s), r in zip(jobs, results, strict=True)]
    return SearchResult(env_id=env_id, variant=variant.name, space=space, seeds=seeds,
                        budget_steps=budget_steps, engine=engine, trials=trials,
                        settings={"n_envs": n_envs, "settings": settings, "costs": costs,
                                  "address": address})
