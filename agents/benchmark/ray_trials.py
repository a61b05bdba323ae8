"""Ray Tune underneath :mod:`agents.benchmark.ray_engine` (whose names these are): connecting,
running trials, and evaluation jobs as trials.

Optional: ``pip install "deck-landing[ray]"`` (Ray Tune only; RLlib is not used). Nothing here
imports Ray at module level, so ``agents`` works without it; every entry point calls
:func:`require_ray` first, which raises :class:`RayNotInstalledError` naming the extra.

* :class:`RaySession` connects: a local Ray instance by default (``ray.init(num_cpus=...)``, its
  session files in a short temporary directory, since Ray's Unix socket paths must stay under
  107 bytes), or an existing cluster (``address="host:port"``, ``"ray://host:port"`` or
  ``"auto"``). A ``host:port`` address is probed with a TCP connection first
  (:func:`check_address`): Ray itself retries an unreachable address for many minutes (13.7 on
  this machine) before failing. An already connected Ray (``ray.is_initialized()``) is reused and
  left connected.
* :class:`RayEngine` runs evaluation jobs (agent, env kwargs, seeds; :data:`agents.evaluation.Job`)
  as trials, one per job (the ``engine`` of :func:`agents.benchmark.sweep.threshold_sweep`).

Workers make the env by its module-qualified id (:data:`ENV_ID`, which imports ``deck_env``) and
share the forecast cache: :func:`worker_env_kwargs` passes ``cache_dir`` explicitly as an
absolute path (the driver's default cache unless given; Tune also moves each trial into its own
working directory, where a relative path would point elsewhere). On a cluster, make it a path
every node shares (NFS) or let every node fill its own cache; install this package on every node
(or pass ``runtime_env``). Tune's own console output and result files are switched off (the
driver keeps the results in memory; its storage directory is a temporary one, removed
afterwards); trial progress shows as a tqdm bar on a terminal, else one log line per trial
(logger ``agents.benchmark.ray_engine``).
"""
from __future__ import annotations

import contextlib
import io
import logging
import os
import shutil
import socket
import sys
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from agents import evaluation
from agents.evaluation import EnvCache, EpisodeRecord, Job, check_env_id, prepare_envs

_log = logging.getLogger("agents.benchmark.ray_engine")

#: Engines of ``deck-landing sweep`` and ``train`` (``--engine``).
ENGINES: tuple[str, ...] = ("local", "ray")
#: What to install for this module.
INSTALL_HINT: str = 'pip install "deck-landing[ray]"'
#: The env as workers make it: the module-qualified id imports (and so registers) ``deck_env``.
ENV_ID: str = "deck_env:DeckLanding-v0"
#: Seconds :func:`check_address` waits for a TCP connection to a cluster's address.
ADDRESS_TIMEOUT_S: float = 5.0
#: Envs a worker process keeps between trials (least recently used closed first).
WORKER_ENV_CACHE: int = 4


class RayNotInstalledError(ImportError):
    """Ray Tune is not installed (the ``[ray]`` extra)."""


def require_ray() -> Any:
    """The ``ray`` module, with Ray Tune importable; :class:`RayNotInstalledError` otherwise."""
    try:
        import ray
        import ray.tune  # noqa: F401
    except ImportError as exc:
        raise RayNotInstalledError(
            f"the Ray engine needs Ray Tune, which is not installed ({exc}); install the "
            f"extra: {INSTALL_HINT}"
        ) from exc
    return ray


# -- connecting -------------------------------------------------------------------------------


def parse_address(address: str) -> tuple[str, int] | None:
    """``(host, port)`` of ``"host:port"``, ``"ray://host:port"`` or ``"[::1]:port"``; None for
    ``"auto"`` (Ray finds the cluster itself). ``ValueError`` for anything else."""
    text = str(address).strip()
    if text == "auto":
        return None
    bare = text.removeprefix("ray://")
    host, sep, port = bare.rpartition(":")
    host = host.removeprefix("[").removesuffix("]")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(
            f"Ray address {address!r} is not host:port, ray://host:port or auto "
            "(e.g. 10.0.0.5:6379 from `ray start --head`)"
        )
    return host, int(port)


def check_address(address: str, timeout_s: float = ADDRESS_TIMEOUT_S) -> None:
    """``ValueError`` if nothing accepts a TCP connection at the cluster's address within
    ``timeout_s`` (Ray's own connection attempt would retry for many minutes)."""
    target = parse_address(address)
    if target is None:
        return
    try:
        with socket.create_connection(target, timeout=timeout_s):
            pass
    except OSError as exc:
        raise ValueError(
            f"cannot reach a Ray cluster at address {address!r} ({exc}); is `ray start --head` "
            "running there and the port open? Nothing was run or written"
        ) from None


def _short_temp_root() -> str:
    """The system temp directory if its path is short, else ``/tmp``: Ray's socket paths
    (``<temp>/session_<date>_<pid>/sockets/...``) must stay under the 107-byte Unix limit."""
    root = tempfile.gettempdir()
    if len(root) > 40 and os.path.isdir("/tmp"):
        return "/tmp"
    return root


class RaySession:
    """Connects to Ray for a ``with`` block; disconnects (and removes its temporary directory)
    afterwards, unless Ray was connected already.

    Args:
        address: an existing cluster (``"host:port"`` of its head, as tested here; ``"auto"``;
            or ``"ray://host:port"`` for Ray Client, accepted but not tested); None starts a
            local instance.
        num_cpus: CPUs of a local instance (default: all); not with ``address``.
        runtime_env: Ray's ``runtime_env`` (e.g. ``{"pip": [...]}`` or ``{"working_dir": ...}``
            when the cluster's nodes lack this package).

    Raises :class:`RayNotInstalledError` without Ray, ``ValueError`` for a bad or unreachable
    address, both before anything starts.
    """

    def __init__(self, address: str | None = None, num_cpus: int | None = None,
                 runtime_env: Mapping[str, Any] | None = None) -> None:
        if address is not None and num_cpus is not None:
            raise ValueError("num_cpus sets a local Ray instance's CPUs; a cluster at an "
                             "address has its own")
        if num_cpus is not None and int(num_cpus) < 1:
            raise ValueError(f"num_cpus must be >= 1, got {num_cpus}")
        if address is not None:
            parse_address(address)
        self.address = address
        self.num_cpus = None if num_cpus is None else int(num_cpus)
        self.runtime_env = None if runtime_env is None else dict(runtime_env)
        self.owned = False
        self.temp_dir: str | None = None

    def __enter__(self) -> RaySession:
        ray = require_ray()
        if self.address is not None:
            check_address(self.address)
        if ray.is_initialized():
            return self
        kwargs: dict[str, Any] = {"log_to_driver": False, "logging_level": logging.WARNING}
        if self.runtime_env is not None:
            kwargs["runtime_env"] = self.runtime_env
        if self.address is None:
            self.temp_dir = tempfile.mkdtemp(prefix="dl-ray-", dir=_short_temp_root())
            kwargs.update(num_cpus=self.num_cpus, include_dashboard=False,
                          _temp_dir=self.temp_dir)
        else:
            kwargs["address"] = self.address
        try:
            ray.init(**kwargs)
        except ConnectionError as exc:
            self._remove_temp()
            raise ValueError(f"cannot connect to Ray at address {self.address!r}: {exc}. "
                             "Nothing was run or written") from None
        except BaseException:
            self._remove_temp()
            raise
        self.owned = True
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.owned:
            import ray

            ray.shutdown()
            self.owned = False
        self._remove_temp()

    def _remove_temp(self) -> None:
        if self.temp_dir is not None:
            shutil.rmtree(self.temp_dir, ignore_errors=True)
            self.temp_dir = None


# -- running trials ---------------------------------------------------------------------------


class _DropTuneNoise(logging.Filter):
    """Drops Tune's warning that trials left no result files (switched off here on purpose: the
    results come back in memory) and its logged tracebacks of a failed trial (:func:`run_trials`
    raises the trial's error itself, its remote traceback included unless it is a
    ``ValueError``)."""

    DROPPED = ("Failed to fetch metrics", "Trial task failed", "Trials did not complete",
               "Unhandled error")

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(self.DROPPED)


@contextlib.contextmanager
def _quiet_tune() -> Iterator[None]:
    """Tune without its console tables and per-trial result files (CSV, JSON, TensorBoard),
    and its stray prints sent to the debug log instead of the report's stdout."""
    saved = {k: os.environ.get(k) for k in ("RAY_AIR_NEW_OUTPUT",
                                              "TUNE_DISABLE_AUTO_CALLBACK_LOGGERS")}
    os.environ["RAY_AIR_NEW_OUTPUT"] = "0"
    os.environ["TUNE_DISABLE_AUTO_CALLBACK_LOGGERS"] = "1"
    noise = _DropTuneNoise()
    tune_logger = logging.getLogger("ray.tune")
    handlers = [h for name in ("ray.tune", "ray") for h in logging.getLogger(name).handlers]
    for h in handlers:
        h.addFilter(noise)
    tune_logger.addFilter(noise)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            yield
    finally:
        for h in handlers:
            h.removeFilter(noise)
        tune_logger.removeFilter(noise)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        if printed.getvalue().strip():
            _log.debug("Ray Tune printed: %s", printed.getvalue().strip())


def _progress_callback(total: int, desc: str, progress: bool) -> Any:
    """A Tune callback on the driver: a tqdm bar of finished trials on a terminal, else one
    log line per finished trial."""
    from ray.tune import Callback

    show_bar = bool(progress) and sys.stderr.isatty()

    class _Progress(Callback):
        def __init__(self) -> None:
            self.done = 0
            self.bar: Any = None

        def __getstate__(self) -> dict:  # Tune may pickle its run config: no bar in it
            return {"done": self.done, "bar": None}

        def _finished(self, trial: Any, how: str) -> None:
            from tqdm.auto import tqdm

            if self.bar is None:
                self.bar = tqdm(total=total, desc=desc, disable=not show_bar, unit="trial",
                                leave=False)
            self.done += 1
            self.bar.update(1)
            if progress and not show_bar:
                _log.info("%s: trial %d/%d %s", desc, self.done, total, how)

        def on_trial_complete(self, iteration: int, trials: list, trial: Any, **info: Any):
            self._finished(trial, "done")

        def on_trial_error(self, iteration: int, trials: list, trial: Any, **info: Any):
            self._finished(trial, "failed")

        def on_experiment_end(self, trials: list, **info: Any) -> None:
            if self.bar is not None:
                self.bar.close()

    return _Progress()


def run_trials(
    trainable: Callable[..., None],
    n_trials: int,
    *,
    parameters: Mapping[str, Any],
    cpus_per_trial: float = 1.0,
    progress: bool = True,
    desc: str = "ray",
    name: str = "deck-landing",
) -> list[dict[str, Any]]:
    """Run ``trainable(config, **parameters)`` as ``n_trials`` Ray Tune trials (``config["trial"]``
    = 0 .. n_trials-1; ``parameters`` go through Ray's object store once) on the connected Ray
    (else on a local instance for this call), and return each trial's last reported metrics,
    in trial order.

    A failing trial stops the run; its error is raised (a ``ValueError`` of the trial stays a
    ``ValueError``, naming the trial), else a ``RuntimeError``.
    """
    require_ray()
    from ray import tune

    storage = tempfile.mkdtemp(prefix="dl-tune-", dir=_short_temp_root())
    try:
        with RaySession():  # a local instance for this call unless Ray is connected already
            tuner = tune.Tuner(
                tune.with_resources(tune.with_parameters(trainable, **parameters),
                                    {"cpu": float(cpus_per_trial)}),
                param_space={"trial": tune.grid_search(list(range(int(n_trials))))},
                tune_config=tune.TuneConfig(reuse_actors=True),
                run_config=tune.RunConfig(
                    name=name, storage_path=storage, verbose=0,
                    callbacks=[_progress_callback(n_trials, desc, progress)],
                    failure_config=tune.FailureConfig(max_failures=0, fail_fast=True),
                ),
            )
            with _quiet_tune():
                grid = tuner.fit()
    finally:
        shutil.rmtree(storage, ignore_errors=True)
    metrics: dict[int, dict[str, Any]] = {}
    for result in grid:
        trial = result.config.get("trial") if result.config else None
        if result.error is not None:
            cause = getattr(result.error, "cause", None) or result.error
            where = f"{desc}: Ray trial {trial}"
            if isinstance(cause, ValueError):
                raise ValueError(f"{where}: {cause}") from None
            raise RuntimeError(f"{where} failed: {type(cause).__name__}: {cause}\n"
                               f"{result.error}") from None
        metrics[int(trial)] = dict(result.metrics)
    missing = [i for i in range(n_trials) if i not in metrics]
    if missing:
        raise RuntimeError(f"{desc}: Ray returned no result for trial(s) {missing}")
    return [metrics[i] for i in range(n_trials)]


def worker_env_kwargs(env_kwargs: Mapping[str, Any] | None) -> dict[str, Any]:
    """``env_kwargs`` for a Ray worker: ``cache_dir`` made explicit and absolute (the driver's
    :func:`deck_env.forecasts.default_cache_dir` unless given), so every worker shares it."""
    from deck_env.forecasts import default_cache_dir

    kw = dict(env_kwargs or {})
    where = kw.get("cache_dir")
    kw["cache_dir"] = str(Path(where if where is not None else default_cache_dir())
                          .expanduser().resolve())
    return kw


#: This worker's envs, kept for the next trial Tune gives the same actor.
_ENVS = EnvCache(max_envs=WORKER_ENV_CACHE)


def run_job(agent: Any, env_kwargs: Mapping[str, Any], seeds: Sequence[int],
            env_id: str = ENV_ID) -> list[EpisodeRecord]:
    """One evaluation job in this process, as the serial engine runs it
    (:func:`agents.evaluation.run_job`), with this worker's envs (at most
    :data:`WORKER_ENV_CACHE`)."""
    return evaluation.run_job(agent, env_kwargs, seeds, env_id, _ENVS)


def _record(data: Mapping[str, Any]) -> EpisodeRecord:
    return EpisodeRecord(**{**data, "outcomes": tuple(data["outcomes"]),
                            "oracle_at_wave_offs": tuple(data["oracle_at_wave_offs"]),
                            "always_land": tuple(data.get("always_land", ()))})


def _job_trial(config: dict[str, Any], jobs: Sequence[Job] = (), env_id: str = ENV_ID
               ) -> None:
    """Tune trainable: run job ``config["trial"]`` and report its records (plain data)."""
    from ray import tune

    agent, kw, seeds = jobs[config["trial"]]
    records = run_job(agent, kw, seeds, env_id)
    tune.report({"episodes": [r.to_dict() for r in records]})


class RayEngine:
    """Runs evaluation jobs as Ray Tune trials (the ``engine`` of
    :func:`agents.benchmark.sweep.threshold_sweep`).

    Args:
        address, num_cpus, runtime_env: how to connect (:class:`RaySession`) when Ray is not
            connected already.
        cpus_per_trial: CPUs Tune reserves for each trial.
        prepare: precompute each env's forecast tables on the driver first
            (:func:`agents.evaluation.prepare_envs`), so the workers load them from the shared
            cache instead of all computing them at once (on a cluster whose nodes do not share
            the cache directory, False).
    """

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None, *,
                 cpus_per_trial: float = 1.0, prepare: bool = True,
                 runtime_env: Mapping[str, Any] | None = None) -> None:
        require_ray()
        if not cpus_per_trial > 0:
            raise ValueError(f"cpus_per_trial must be > 0, got {cpus_per_trial}")
        self.session = RaySession(address, num_cpus, runtime_env)
        self.cpus_per_trial = float(cpus_per_trial)
        self.prepare = bool(prepare)

    def run_jobs(self, jobs: Sequence[Job], progress: bool = True, desc: str = "ray",
                 env_id: str = ENV_ID) -> list[list[EpisodeRecord]]:
        """One list of records per job, in seed order, as :func:`agents.evaluation.run_many`
        returns them (one trial per job), in ``env_id``'s env."""
        env_id = check_env_id(env_id)
        jobs = [(agent, worker_env_kwargs(kw), [int(s) for s in seeds])
                for agent, kw, seeds in jobs]
        with self.session:
            if self.prepare:
                prepare_envs([kw for _, kw, _ in jobs], progress=progress, env_id=env_id)
            metrics = run_trials(_job_trial, len(jobs),
                                 parameters={"jobs": jobs, "env_id": env_id},
                                 cpus_per_trial=self.cpus_per_trial, progress=progress,
                                 desc=desc, name="sweep")
        return [[_record(d) for d in m["episodes"]] for m in metrics]
