"""Ray Tune underneath :mod:`agents.benchmark.ray_engine` (whose names these are): connecting,
running trials, and evaluation jobs as trials.

Optional: ``pip install "deck-landing[ray]"`` (Ray Tune only; RLlib is not used). Nothing here
imports Ray at module level, so ``agents`` works without it; every entry point calls
:func:`require_ray` first, which raises :class:`RayNotInstalledError` naming the extra.

* :class:`RaySession` connects: a local Ray instance by default (``ray.init(num_cpus=...)``, its
  session files in a short temporary directory, since Ray's Unix socket paths must stay under
  107 bytes), or an existing cluster (``address="host:port"``, ``"ray://host:port"`` or
  ``"auto"``). A ``host:port`` address is probed first (:func:`check_address`): a TCP
  connection, then the gRPC answer Ray's servers give: Ray itself retries an unreachable address
  for many minutes (13.7 on this machine) before failing, and hangs on another service. Then Ray
  gets :data:`CONNECT_TIMEOUT_S` (``connect_timeout_s``) to connect, tried in a child process
  killed at the limit (:func:`check_connects`). An already connected Ray
  (``ray.is_initialized()``) is reused and left connected.
* :func:`run_trials` runs trials; a failed one (a worker killed) runs again, up to
  :data:`TRIAL_RETRIES` times, the finished ones kept; a trial failed on every attempt is one
  :class:`TrialFailedError` line naming it (:func:`job_label`: agent, predictor, seeds).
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
import math
import os
import shutil
import signal
import socket
import subprocess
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
#: Seconds :func:`check_address` waits for a TCP connection to a cluster's address, and then
#: for its gRPC answer.
ADDRESS_TIMEOUT_S: float = 5.0
#: Seconds :class:`RaySession` gives Ray to connect to a cluster's address once the address
#: answers (:func:`check_connects`; Ray's own attempts go on for minutes, 40 s each here, where
#: the service is no Ray head); ``connect_timeout_s=`` or the environment variable
#: :data:`CONNECT_TIMEOUT_ENV` changes it. A connection to a live head takes a few seconds.
CONNECT_TIMEOUT_S: float = 30.0
#: The environment variable that overrides :data:`CONNECT_TIMEOUT_S` (seconds).
CONNECT_TIMEOUT_ENV: str = "DECK_LANDING_RAY_CONNECT_TIMEOUT_S"
#: Envs a worker process keeps between trials (least recently used closed first).
WORKER_ENV_CACHE: int = 4
#: Times :func:`run_trials` runs a failed trial again (a killed worker; the trials are
#: deterministic, so a retry gives the result the first attempt would have).
TRIAL_RETRIES: int = 2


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


#: The client's HTTP/2 connection preface and an empty SETTINGS frame: Ray's GCS and Ray Client
#: servers speak gRPC, over HTTP/2, and answer it with a SETTINGS frame of their own.
_HTTP2_HELLO = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])
_SETTINGS_FRAME = 4


def _grpc_answer(sock: socket.socket) -> str | None:
    """None if the server on ``sock`` answers the HTTP/2 preface with a SETTINGS frame (as a
    gRPC server does), else what it did instead (the socket's timeout bounds the wait)."""
    head = b""
    try:
        sock.sendall(_HTTP2_HELLO)
        while len(head) < 9:
            chunk = sock.recv(9 - len(head))
            if not chunk:
                return "it closed the connection" if not head else f"it answered {head!r}"
            head += chunk
    except TimeoutError:
        return "it answered nothing" if not head else f"it answered {head!r}, then nothing"
    except OSError as exc:
        return f"the connection failed: {exc.strerror or exc}"
    return None if head[3] == _SETTINGS_FRAME else f"it answered {head!r}"


def check_address(address: str, timeout_s: float = ADDRESS_TIMEOUT_S) -> None:
    """``ValueError`` naming the address if nothing accepts a TCP connection there within
    ``timeout_s``, or if what does is not a gRPC server (Ray's GCS and Ray Client servers are:
    they answer an HTTP/2 preface with a SETTINGS frame within ``timeout_s``; a cluster with
    ``RAY_USE_TLS=1`` is only probed for the connection). Ray's own connection attempt would
    retry an unreachable address for many minutes, and hang on another service."""
    target = parse_address(address)
    if target is None:
        return
    try:
        sock = socket.create_connection(target, timeout=timeout_s)
    except OSError as exc:
        raise ValueError(
            f"cannot reach a Ray cluster at address {address!r} ({exc}); is `ray start --head` "
            "running there and the port open? Nothing was run or written"
        ) from None
    with sock:
        if os.environ.get("RAY_USE_TLS", "0").lower() in ("1", "true"):
            return  # TLS first: the handshake is Ray's to make
        problem = _grpc_answer(sock)
    if problem is not None:
        raise ValueError(
            f"the service at address {address!r} is not a Ray cluster: {problem} within "
            f"{timeout_s:g} s, where Ray's gRPC server answers at once; give the head node's "
            "address (`ray start --head` prints it; port 6379 by default, ray://host:10001 for "
            "Ray Client). Nothing was run or written"
        )


def connect_timeout(value: float | None = None) -> float:
    """The connection timeout [s]: ``value``, else ``$DECK_LANDING_RAY_CONNECT_TIMEOUT_S``, else
    :data:`CONNECT_TIMEOUT_S`; ``ValueError`` naming the setting unless a number >= 1."""
    where = "connect_timeout_s"
    if value is None:
        text = os.environ.get(CONNECT_TIMEOUT_ENV)
        if text is None or not text.strip():
            return CONNECT_TIMEOUT_S
        where = f"${CONNECT_TIMEOUT_ENV}"
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{where} must be a number of seconds >= 1, got {text!r}") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value >= 1):
        raise ValueError(f"{where} must be a number of seconds >= 1, got {value!r}")
    return float(value)


#: What :func:`check_connects` runs in a child process: connect to ``sys.argv[1]`` and leave.
_CONNECT_PROBE = ("import logging, sys, ray\n"
                  "ray.init(address=sys.argv[1], log_to_driver=False, "
                  "logging_level=logging.ERROR)\n"
                  "ray.shutdown()\n")


def check_connects(address: str, timeout_s: float | None = None) -> None:
    """``ValueError`` naming the address unless Ray connects to it within ``timeout_s`` (default
    :func:`connect_timeout`): ``ray.init(address=...)`` is tried in a child process, killed at
    the limit. Ray's own attempts at a service that answers but is no Ray head (or one Ray
    resolves to another interface) go on for minutes, 40 s an attempt here, and cannot be
    interrupted in this process."""
    timeout_s = connect_timeout(timeout_s)
    posix = hasattr(os, "killpg")
    proc = subprocess.Popen([sys.executable, "-c", _CONNECT_PROBE, str(address)],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=posix)
    try:
        _, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        if posix:
            with contextlib.suppress(OSError):
                os.killpg(proc.pid, signal.SIGKILL)  # the probe and anything it started
        proc.kill()
        proc.communicate()
        raise ValueError(
            f"Ray did not connect to address {address!r} within {timeout_s:g} s "
            f"(connect_timeout_s, or ${CONNECT_TIMEOUT_ENV}); is a Ray head node of this Ray "
            "version running there (`ray start --head`)? Nothing was run or written"
        ) from None
    if proc.returncode != 0:
        lines = [line.strip() for line in (err or "").splitlines() if line.strip()]
        last = lines[-1] if lines else f"exit code {proc.returncode}"
        raise ValueError(f"cannot connect to Ray at address {address!r}: {last}. Nothing was "
                         "run or written")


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
        connect_timeout_s: how long Ray may take to connect to ``address`` (seconds; default
            :data:`CONNECT_TIMEOUT_S`, or ``$DECK_LANDING_RAY_CONNECT_TIMEOUT_S``).

    Raises :class:`RayNotInstalledError` without Ray, ``ValueError`` for a bad or unreachable
    address, a service there that is not a Ray cluster (:func:`check_address`) or a cluster
    that does not connect within ``connect_timeout_s``, all before anything starts.
    """

    def __init__(self, address: str | None = None, num_cpus: int | None = None,
                 runtime_env: Mapping[str, Any] | None = None, *,
                 connect_timeout_s: float | None = None) -> None:
        if address is not None and num_cpus is not None:
            raise ValueError("num_cpus sets a local Ray instance's CPUs; a cluster at an "
                             "address has its own")
        if num_cpus is not None and int(num_cpus) < 1:
            raise ValueError(f"num_cpus must be >= 1, got {num_cpus}")
        if address is not None:
            parse_address(address)
        self.connect_timeout_s = connect_timeout(connect_timeout_s)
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
            check_connects(self.address, self.connect_timeout_s)  # bounded, in a child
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


class TrialFailedError(RuntimeError):
    """A Ray trial failed on every attempt (:func:`run_trials`); its message is one line naming
    the trial, what it was and its last error. ``finished``: the metrics of the trials that
    did finish (trial index -> metrics), kept for a caller that can use them."""

    def __init__(self, message: str, finished: Mapping[int, Mapping[str, Any]] | None = None
                 ) -> None:
        super().__init__(message)
        self.finished = dict(finished or {})


def _first_line(error: BaseException) -> str:
    text = str(error).strip()
    return text.splitlines()[0].strip() if text else type(error).__name__


def run_trials(
    trainable: Callable[..., None],
    n_trials: int,
    *,
    parameters: Mapping[str, Any],
    cpus_per_trial: float = 1.0,
    progress: bool = True,
    desc: str = "ray",
    name: str = "deck-landing",
    labels: Sequence[str] | None = None,
    retries: int = TRIAL_RETRIES,
) -> list[dict[str, Any]]:
    """Run ``trainable(config, **parameters)`` as ``n_trials`` Ray Tune trials (``config["trial"]``
    = 0 .. n_trials-1; ``parameters`` go through Ray's object store once) on the connected Ray
    (else on a local instance for this call), and return each trial's last reported metrics,
    in trial order.

    The trials are deterministic, so a trial that fails for any reason but a ``ValueError``
    (above all a worker process killed or crashed) runs again, up to ``retries`` times
    (default :data:`TRIAL_RETRIES`), while the others go on; the trials that finished are
    kept, never re-run. ``labels``: what each trial is (e.g. its agent, predictor and seeds),
    for the messages; default ``"trial i"``.

    Raises ``ValueError`` when a trial raises one (bad input, not retried: it would fail again),
    naming the trial; :class:`TrialFailedError` (one line: the trial, what it was, its attempts
    and last error; the finished trials' metrics in its ``finished``) when a trial failed on
    every attempt.
    """
    require_ray()
    n_trials = int(n_trials)
    retries = int(retries)
    if retries < 0:
        raise ValueError(f"retries must be >= 0, got {retries}")
    labels = [f"trial {i}" for i in range(n_trials)] if labels is None else list(labels)
    if len(labels) != n_trials:
        raise ValueError(f"{len(labels)} labels for {n_trials} trials")
    metrics: dict[int, dict[str, Any]] = {}
    errors: dict[int, BaseException] = {}
    pending = list(range(n_trials))
    with RaySession():  # a local instance for this call unless Ray is connected already
        for attempt in range(retries + 1):
            if attempt:
                _log.warning("%s: %d trial(s) failed (%s); running them again (retry %d of "
                             "%d; the %d finished trial(s) are kept)", desc, len(pending),
                             "; ".join(f"{labels[i]}: {_failure(errors.get(i))}"
                                       for i in pending), attempt, retries, len(metrics))
            for trial, result in _fit_trials(trainable, pending, parameters, cpus_per_trial,
                                             progress, desc if not attempt else
                                             f"{desc} (retry {attempt})", name):
                if result.error is None:
                    metrics[trial] = dict(result.metrics)
                    errors.pop(trial, None)
                    continue
                cause = getattr(result.error, "cause", None) or result.error
                if isinstance(cause, ValueError):
                    raise ValueError(f"{desc}: Ray trial {trial} ({labels[trial]}): "
                                     f"{cause}") from None
                _log.debug("%s: Ray trial %d (%s) failed: %s", desc, trial, labels[trial],
                           result.error)
                errors[trial] = cause
            pending = [i for i in pending if i not in metrics]
            if not pending:
                break
    if pending:
        i = pending[0]
        others = f" ({len(pending) - 1} more trial(s) failed too)" if len(pending) > 1 else ""
        why = errors.get(i)
        last = f"{type(why).__name__}: {_first_line(why)}" if why is not None else _failure(why)
        raise TrialFailedError(
            f"{desc}: Ray trial {i} ({labels[i]}) failed {retries + 1} time(s), retried "
            f"{retries} time(s){others}; last error: {last}. {len(metrics)} of {n_trials} "
            "trial(s) finished; nothing was written", finished=metrics)
    return [metrics[i] for i in range(n_trials)]


def _failure(error: BaseException | None) -> str:
    """A failed trial's error in one line; a trial Ray returned no result for (its worker died
    before it reported, or the run ended first) has none."""
    return "Ray returned no result" if error is None else _first_line(error)


def _fit_trials(trainable: Callable[..., None], trials: Sequence[int],
                parameters: Mapping[str, Any], cpus_per_trial: float, progress: bool, desc: str,
                name: str) -> list[tuple[int, Any]]:
    """One Tune run of the trials ``trials`` (``config["trial"]``), none stopping the others
    (no fail-fast, no retry of Tune's own: :func:`run_trials` retries); ``(trial, result)``
    pairs. Tune's storage is a temporary directory, removed afterwards."""
    from ray import tune

    storage = tempfile.mkdtemp(prefix="dl-tune-", dir=_short_temp_root())
    try:
        tuner = tune.Tuner(
            tune.with_resources(tune.with_parameters(trainable, **parameters),
                                {"cpu": float(cpus_per_trial)}),
            param_space={"trial": tune.grid_search([int(i) for i in trials])},
            tune_config=tune.TuneConfig(reuse_actors=True),
            run_config=tune.RunConfig(
                name=name, storage_path=storage, verbose=0,
                callbacks=[_progress_callback(len(trials), desc, progress)],
                failure_config=tune.FailureConfig(max_failures=0, fail_fast=False),
            ),
        )
        with _quiet_tune():
            grid = tuner.fit()
        out = []
        for result in grid:
            trial = result.config.get("trial") if result.config else None
            if trial is not None:
                out.append((int(trial), result))
        return out
    finally:
        shutil.rmtree(storage, ignore_errors=True)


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


def seeds_text(seeds: Sequence[int]) -> str:
    """Seeds for a message: a run ``"seeds 3000-3007 (8)"``, a few listed, else the first two
    and the last."""
    seeds = [int(x) for x in seeds]
    if not seeds:
        return "no seeds"
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"seeds {seeds[0]}-{seeds[-1]} ({len(seeds)})"
    if len(seeds) <= 6:
        return ("seed " if len(seeds) == 1 else "seeds ") + ", ".join(map(str, seeds))
    return f"{len(seeds)} seeds {seeds[0]}, {seeds[1]}, ..., {seeds[-1]}"


def job_label(job: Job) -> str:
    """What an evaluation job is, for messages: its agent (whose repr holds the swept value),
    its predictor and its seeds."""
    agent, kw, seeds = job
    predictor = kw.get("predictor")
    what = "the default predictor" if predictor is None else f"predictor {predictor!r}"
    return f"agent {agent!r}, {what}, {seeds_text(seeds)}"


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
                                 desc=desc, name="sweep", labels=[job_label(j) for j in jobs])
        return [[_record(d) for d in m["episodes"]] for m in metrics]
