"""Threshold sweeps and training runs as Ray Tune trials, on this machine or on a Ray cluster.

Optional: ``pip install "deck-landing[ray]"`` (Ray Tune only; RLlib is not used); connecting
(:class:`RaySession`), running trials (:func:`run_trials`) and the evaluation engine
(:class:`RayEngine`) are :mod:`agents.benchmark.ray_trials`'s, importable from here.

* :func:`threshold_sweep_ray` wraps :func:`agents.benchmark.sweep.threshold_sweep` and
  :class:`RayEngine`: each (predictor, value) point is one trial, run with the same seeds as the
  serial engine, and the records come back to the driver, which summarises them exactly as the
  serial engine does, so the results are equal (same episode records, same summaries).
* :func:`train_seeds_ray` trains one Stable-Baselines3 policy per seed, one trial each (and
  evaluates each on the test seeds in the same trial); the model files are written on the driver
  only after every trial succeeded.

Both retry a trial whose worker died, up to :data:`TRIAL_RETRIES` times, keeping the finished
trials; a trial that failed on every attempt is a :class:`TrialFailedError`, one line naming it
(its agent, predictor and seeds, or its training seed).
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agents.benchmark.ray_trials import (
    ADDRESS_TIMEOUT_S,
    CONNECT_TIMEOUT_ENV,
    CONNECT_TIMEOUT_S,
    ENGINES,
    ENV_ID,
    INSTALL_HINT,
    TRIAL_RETRIES,
    WORKER_ENV_CACHE,
    RayEngine,
    RayNotInstalledError,
    RaySession,
    TrialFailedError,
    check_address,
    check_connects,
    connect_timeout,
    job_label,
    parse_address,
    require_ray,
    run_job,
    run_trials,
    worker_env_kwargs,
)
from agents.evaluation import EvaluationResult, check_env_id, evaluate, one_thread
from agents.sb3 import ALGOS, config_path, eval_dir, load, model_zip_path, train
from predictor._lib.atomic_io import atomic_write_bytes, check_writable_dir, check_writable_file
from predictor._lib.jsonable import to_jsonable

__all__ = [
    "ADDRESS_TIMEOUT_S", "CONNECT_TIMEOUT_ENV", "CONNECT_TIMEOUT_S", "ENGINES", "ENV_ID",
    "INSTALL_HINT", "TRIAL_RETRIES", "WORKER_ENV_CACHE", "RayEngine", "RayNotInstalledError",
    "RaySession", "TrainedSeed", "TrialFailedError", "check_address", "check_connects",
    "check_seeds", "connect_timeout", "eval_dir", "job_label", "parse_address", "require_ray",
    "run_job", "run_trials", "seed_paths", "threshold_sweep_ray", "train_seeds_ray",
    "worker_env_kwargs",
]


def threshold_sweep_ray(
    predictors: Sequence[str] | None = None,
    values: Sequence[float] | None = None,
    *,
    address: str | None = None,
    num_cpus: int | None = None,
    cpus_per_trial: float = 1.0,
    prepare: bool = True,
    runtime_env: Mapping[str, Any] | None = None,
    **kwargs: Any,
) -> Any:
    """:func:`agents.benchmark.sweep.threshold_sweep` with each (predictor, value) point, and the
    oracle agent, as one Ray Tune trial; equal to the serial sweep. ``kwargs`` are the sweep's."""
    from agents.benchmark.sweep import DEFAULT_MARGINS, PREDICTORS, threshold_sweep

    engine = RayEngine(address, num_cpus, cpus_per_trial=cpus_per_trial, prepare=prepare,
                       runtime_env=runtime_env)
    return threshold_sweep(PREDICTORS if predictors is None else predictors,
                           DEFAULT_MARGINS if values is None else values,
                           engine=engine, **kwargs)


# -- training ---------------------------------------------------------------------------------


@dataclass
class TrainedSeed:
    """One seed's training run: the agent (loaded back from its files) and, if asked, its
    evaluation on the test seeds."""

    seed: int
    agent: Any
    evaluation: EvaluationResult | None = None


def check_seeds(seeds: Sequence[int]) -> list[int]:
    """Seeds as distinct non-negative ints (``ValueError`` otherwise)."""
    out = [int(s) for s in seeds]
    if not out:
        raise ValueError("give at least one seed")
    if any(s < 0 for s in out):
        raise ValueError(f"seeds must be >= 0, got {out}")
    if len(set(out)) != len(out):
        raise ValueError(f"seeds must be distinct, got {out}")
    return out


def seed_paths(path: str | os.PathLike, seeds: Sequence[int]) -> list[Path]:
    """The model path of each seed: ``path`` itself for one seed, else ``<stem>_seed<N>.zip``
    beside it (``models/ppo.zip`` -> ``models/ppo_seed0.zip``, ...)."""
    zip_path = model_zip_path(path)
    seeds = check_seeds(seeds)
    if len(seeds) == 1:
        return [zip_path]
    return [zip_path.with_name(f"{zip_path.stem}_seed{s}.zip") for s in seeds]


def _train_trial(config: dict[str, Any], seeds: Sequence[int] = (), algo: str = "ppo",
                 env_kwargs: Mapping[str, Any] | None = None,
                 saved_env_kwargs: Mapping[str, Any] | None = None,
                 train_kwargs: Mapping[str, Any] | None = None,
                 eval_episodes: int = 0, env_id: str = ENV_ID) -> None:
    """Tune trainable: train seed ``seeds[config["trial"]]`` into a temporary folder, evaluate
    it, and report every file :func:`agents.sb3.train` wrote (bytes) and the evaluation."""
    from ray import tune

    seed = seeds[config["trial"]]
    with one_thread(), tempfile.TemporaryDirectory(prefix="dl-train-") as tmp:
        model = Path(tmp) / "model.zip"
        agent = train(algo, env_kwargs=env_kwargs, seed=seed, path=model, progress=False,
                      env_id=check_env_id(env_id), **dict(train_kwargs or {}))
        evaluation = None
        if eval_episodes > 0:
            evaluation = evaluate(agent, env_kwargs, n_episodes=eval_episodes, progress=False,
                                  env_id=check_env_id(env_id))
            evaluation.details["env_kwargs"] = to_jsonable(dict(saved_env_kwargs or {}))
        # The config records the env kwargs as the caller gave them: the cache directory the
        # engine made explicit is this run's, not the model's (it is noted under "engine").
        cfg = json.loads(config_path(model).read_text(encoding="utf-8"))
        given = dict(saved_env_kwargs or {})
        if "cache_dir" not in given:
            cfg["env_kwargs"].pop("cache_dir", None)
        cfg["engine"] = {"name": "ray", "node": socket.gethostname(),
                         "cache_dir": (env_kwargs or {}).get("cache_dir")}
        config_path(model).write_text(json.dumps(cfg, indent=2) + "\n", encoding="utf-8")
        files = {str(f.relative_to(tmp)): f.read_bytes()
                 for f in sorted(Path(tmp).rglob("*")) if f.is_file()}
    tune.report({"seed": seed, "files": files, "evaluation": evaluation})


def _target(rel: str, zip_path: Path) -> Path:
    """Where a file the worker's ``train`` wrote (relative to its folder) goes on the driver."""
    if rel == "model.zip":
        return zip_path
    if rel == "model.json":
        return config_path(zip_path)
    head, _, tail = rel.partition("/")
    if head == "model_eval" and tail and "/" not in tail and tail not in ("..", "."):
        return eval_dir(zip_path) / tail
    raise RuntimeError(f"a training trial returned an unexpected file {rel!r}")


def train_seeds_ray(
    algo: str = "ppo",
    seeds: Sequence[int] = (0, 1, 2),
    env_kwargs: Mapping[str, Any] | None = None,
    *,
    path: str | os.PathLike | None = None,
    total_timesteps: int | None = None,
    n_envs: int | None = None,
    hyperparams: Mapping[str, Any] | None = None,
    eval_freq: int = 10_000,
    n_eval_episodes: int = 50,
    eval_episodes: int = 0,
    torch_threads: int = 1,
    address: str | None = None,
    num_cpus: int | None = None,
    cpus_per_trial: float = 1.0,
    runtime_env: Mapping[str, Any] | None = None,
    progress: bool = True,
    env_id: str = ENV_ID,
) -> list[TrainedSeed]:
    """:func:`agents.sb3.train` once per seed, each seed one Ray Tune trial.

    Each trial trains on a worker (the same as ``train(algo, env_kwargs, seed=seed, ...)`` would
    here: same hyperparameters, same seed) and, with ``eval_episodes > 0``, evaluates the policy
    on that many test seeds (:func:`agents.evaluate`). ``path``: the model path
    (:func:`seed_paths`: ``path`` itself for one seed, ``<stem>_seed<N>.zip`` for several), each
    with its JSON config and ``<stem>_eval/`` folder as :func:`agents.sb3.train` writes them;
    checked before connecting, written only after every trial succeeded (atomically; ones
    already written are removed if a later write fails). None: nothing is written.

    Returns one :class:`TrainedSeed` per seed, in order; each agent is loaded back from its
    files with :func:`agents.sb3.load` (so it is checked like any saved model).
    """
    require_ray()
    if str(algo).lower() not in ALGOS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    seeds = check_seeds(seeds)
    if eval_episodes < 0:
        raise ValueError(f"eval_episodes must be >= 0, got {eval_episodes}")
    given = dict(env_kwargs or {})
    targets = None if path is None else seed_paths(path, seeds)
    for target in targets or ():  # before connecting
        check_writable_file(target, "model path")
        check_writable_file(config_path(target), "model path")
        if eval_freq > 0:
            check_writable_dir(eval_dir(target), "evaluation log directory")
    train_kwargs = {"total_timesteps": total_timesteps, "n_envs": n_envs,
                    "hyperparams": None if hyperparams is None else dict(hyperparams),
                    "eval_freq": int(eval_freq), "n_eval_episodes": int(n_eval_episodes),
                    "torch_threads": int(torch_threads)}
    with RaySession(address, num_cpus, runtime_env):
        metrics = run_trials(
            _train_trial, len(seeds),
            parameters={"seeds": seeds, "algo": str(algo).lower(),
                        "env_kwargs": worker_env_kwargs(given), "saved_env_kwargs": given,
                        "train_kwargs": train_kwargs, "eval_episodes": int(eval_episodes),
                        "env_id": check_env_id(env_id)},
            cpus_per_trial=cpus_per_trial, progress=progress, desc=f"train {algo}",
            name="train", labels=[f"{str(algo).lower()} training seed {s}" for s in seeds])
    out: list[TrainedSeed] = []
    with contextlib.ExitStack() as stack:
        if targets is None:
            tmp = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="dl-models-")))
            zips = [tmp / f"seed{s}.zip" for s in seeds]
        else:
            zips = targets
        written: list[Path] = []
        try:
            for m, zip_path in zip(metrics, zips, strict=True):
                for rel, blob in m["files"].items():
                    target = _target(rel, zip_path)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    written.append(atomic_write_bytes(target, blob))
            for s, m, zip_path in zip(seeds, metrics, zips, strict=True):
                agent = load(zip_path)
                if targets is None:
                    agent.path = None
                if m["evaluation"] is not None:
                    m["evaluation"].details["agent"] = repr(agent)
                out.append(TrainedSeed(seed=s, agent=agent, evaluation=m["evaluation"]))
        except BaseException:
            for f in written:
                f.unlink(missing_ok=True)
            raise
    return out
