"""Sweeps and training on Ray Tune (``agents.benchmark.ray_engine``): equal to the serial engine,
and the engine's bad input (unknown engine, Ray missing, unreachable address, another service at
the address) fails cleanly, leaving nothing behind; a killed worker's trial runs again, the
finished trials kept, and a trial failing every attempt is one line naming it (issue 25).

One local Ray instance (2 CPUs) serves the whole module; the tests needing it skip where Ray is
not installed (CI installs the ``[ray]`` extra, so they run there).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from agents.cli import main

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory) -> str:
    return str(tmp_path_factory.mktemp("ray-cache"))


@pytest.fixture(scope="module")
def ray_session():
    pytest.importorskip("ray.tune")
    from agents.benchmark.ray_engine import RaySession

    with RaySession(num_cpus=2) as session:
        assert session.owned and len(session.temp_dir) < 40  # Unix socket paths < 107 bytes
        yield session
    assert session.temp_dir is None  # removed on exit


def _closed_port() -> int:
    """A loopback port nothing listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: An HTTP/2 SETTINGS frame (empty), the first thing a gRPC server (Ray's GCS) sends.
SETTINGS_FRAME = bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])


@contextlib.contextmanager
def _server(reply: bytes | None):
    """A loopback TCP service in a thread: each connection gets ``reply`` once the client has
    sent something (None: it never answers; ``b""``: it is closed then) and stays open until the
    block ends."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen()
    srv.settimeout(0.1)
    stop, conns = threading.Event(), []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = srv.accept()
            except OSError:
                continue
            conns.append(conn)
            if reply is not None:
                with contextlib.suppress(OSError):
                    conn.settimeout(2.0)
                    conn.recv(64)
                    conn.sendall(reply)
                    if not reply:
                        conn.close()

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield srv.getsockname()[1]
    finally:
        stop.set()
        thread.join()
        for c in conns:
            c.close()
        srv.close()


def _same_points(a, b) -> None:
    assert len(a.points) == len(b.points)
    for p, q in zip(a.points, b.points, strict=True):
        assert (p.predictor, p.param, p.value, p.params) == (q.predictor, q.param, q.value,
                                                             q.params)
        assert p.episodes == q.episodes
        assert repr(p.summary) == repr(q.summary) and repr(p.details) == repr(q.details)
    assert a.rows() == b.rows() and a.seeds == b.seeds and a.env_kwargs == b.env_kwargs


@pytest.mark.slow
def test_threshold_sweep_on_ray_equals_the_serial_sweep(ray_session, cache_dir) -> None:
    from agents.benchmark.sweep import threshold_sweep

    args = dict(env_kwargs={"cache_dir": cache_dir}, n_episodes=8, include_oracle=False,
                progress=False)
    serial = threshold_sweep(["none"], [0.0, 0.3], **args)
    on_ray = threshold_sweep(["none"], [0.0, 0.3], engine="ray", **args)  # two trials
    _same_points(serial, on_ray)
    # the two points differ, so an exchange of the trials' results would show
    assert serial.points[0].episodes != serial.points[1].episodes


@pytest.mark.slow
def test_rotorcraft_sweep_on_ray_equals_the_serial_sweep(ray_session, cache_dir) -> None:
    from agents.benchmark.sweep import threshold_sweep
    from deck_env import ROTORCRAFT_ENV_ID

    args = dict(env_kwargs={"cache_dir": cache_dir}, n_episodes=6, include_oracle=False,
                progress=False, env_id=ROTORCRAFT_ENV_ID)
    serial = threshold_sweep(["none"], [0.0, 0.3], **args)  # the Energy Index agent
    on_ray = threshold_sweep(["none"], [0.0, 0.3], engine="ray", **args)
    _same_points(serial, on_ray)
    assert on_ray.env_id == ROTORCRAFT_ENV_ID
    assert any(o in ("secured", "aborted", "timeout", "hard_landing", "not_secured",
                     "attitude_exceeded") for p in on_ray.points for e in p.episodes
               for o in e.outcomes)


@pytest.mark.slow
def test_cli_sweep_on_ray_writes_the_serial_report(ray_session, cache_dir, tmp_path,
                                                   capsys) -> None:
    common = ["--predictors", "none", "--values", "0.2", "--episodes", "6",
              "--cache-dir", cache_dir, "--no-progress"]  # one point + the oracle: two trials
    assert main(["sweep", "-o", str(tmp_path / "serial"), *common]) == 0
    serial_out = capsys.readouterr().out
    assert main(["sweep", "--engine", "ray", "-o", str(tmp_path / "ray"), *common]) == 0
    ray_out = capsys.readouterr().out
    assert ray_out.replace("/ray/", "/serial/") == serial_out  # no Ray output in the report
    a, b = (json.loads((tmp_path / d / "sweep.json").read_text()) for d in ("serial", "ray"))
    assert a["points"] == b["points"] and a["oracle_agent"] == b["oracle_agent"]

    def episodes(d: str) -> list[str]:  # every row but its run id
        lines = (tmp_path / d / "episodes.csv").read_text().splitlines()
        col = lines[0].split(",").index("run_id")
        return [",".join(x for i, x in enumerate(row.split(",")) if i != col) for row in lines]

    assert episodes("serial") == episodes("ray") and len(episodes("ray")) == 13


@pytest.mark.slow
def test_training_seeds_on_ray_equal_serial_training(ray_session, cache_dir, tmp_path,
                                                     monkeypatch) -> None:
    import torch

    from agents import evaluate
    from agents.benchmark.ray_engine import train_seeds_ray
    from agents.sb3 import config_path, train

    monkeypatch.setenv("DECK_LANDING_CACHE", cache_dir)  # the default cache, made explicit
    kw = {"predictor": "none"}
    budget = dict(total_timesteps=64, n_envs=1, eval_freq=0)
    serial = train("ppo", env_kwargs=kw, seed=1, progress=False, **budget)
    runs = train_seeds_ray("ppo", [0, 1], kw, path=tmp_path / "m" / "ppo.zip",
                           eval_episodes=3, progress=False, **budget)
    assert [r.seed for r in runs] == [0, 1]
    for s, run in zip((0, 1), runs, strict=True):
        assert run.agent.path == str(tmp_path / "m" / f"ppo_seed{s}.zip")
        assert config_path(run.agent.path).is_file()
    a, b, c = (x.model.policy.state_dict() for x in (serial, runs[1].agent, runs[0].agent))
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], c[k]) for k in a)
    ref = evaluate(serial, kw, n_episodes=3, progress=False)
    assert runs[1].evaluation.episodes == ref.episodes
    assert repr(runs[1].evaluation.summary) == repr(ref.summary)
    cfg = json.loads(config_path(runs[1].agent.path).read_text())
    assert cfg["env_kwargs"] == {"predictor": "none", "split": "train"}  # as given
    assert cfg["engine"]["cache_dir"] == str(Path(cache_dir).resolve())
    assert cfg["seed"] == 1 and cfg["hyperparams"] == serial.config["hyperparams"]


@pytest.mark.slow
def test_a_sweep_of_two_predictors_on_one_ray_worker_keeps_their_envs_apart(ray_session,
                                                                              cache_dir) -> None:
    """Both trials on one worker (each takes both CPUs; Tune reuses the actor): its env cache
    must give the second predictor its own env, as two separate serial sweeps do."""
    from agents.benchmark.ray_engine import threshold_sweep_ray
    from agents.benchmark.sweep import threshold_sweep

    args = dict(env_kwargs={"cache_dir": cache_dir}, n_episodes=6, include_oracle=False,
                progress=False)
    on_ray = threshold_sweep_ray(["none", "oracle"], [0.1], cpus_per_trial=2.0, **args)
    alone = [threshold_sweep([p], [0.1], **args).points[0] for p in ("none", "oracle")]
    assert [p.predictor for p in on_ray.points] == ["none", "oracle"]
    for p, q in zip(on_ray.points, alone, strict=True):
        assert p.episodes == q.episodes, p.predictor
    assert alone[0].episodes != alone[1].episodes  # the two predictors' episodes differ


def test_a_workers_env_cache_keeps_two_predictors_apart(cache_dir) -> None:
    """The worker-side job runner (no Ray needed): one process, two predictors, two envs."""
    from agents.base import unwrapped
    from agents.benchmark import ray_trials
    from agents.evaluation import evaluate
    from agents.registry import threshold_agent

    seeds = [1_000_000, 1_000_001, 1_000_002]
    got = {}
    for p in ("none", "oracle"):
        kw = {"cache_dir": cache_dir, "predictor": p}
        agent = threshold_agent(p, margin=0.1)
        got[p] = ray_trials.run_job(agent, kw, seeds)
        assert unwrapped(ray_trials._ENVS.get(kw)).config.predictor == p
        assert got[p] == list(evaluate(agent, kw, seeds=seeds, n_episodes=None,
                                       progress=False).episodes), p
    assert got["none"] != got["oracle"]


def test_worker_paths_and_seeds(tmp_path, monkeypatch) -> None:
    from agents.benchmark import ray_engine
    from agents.benchmark.ray_trials import worker_env_kwargs

    monkeypatch.chdir(tmp_path)
    kw = worker_env_kwargs({"cache_dir": "rel/cache", "predictor": "ar"})
    assert kw == {"cache_dir": str(tmp_path.resolve() / "rel" / "cache"), "predictor": "ar"}
    zip_path = tmp_path / "m" / "ppo.zip"
    assert ray_engine._target("model_eval/evaluations.npz", zip_path) == \
        tmp_path / "m" / "ppo_eval" / "evaluations.npz"
    for rel in ("model_eval/../../evil.py", "model_eval/..", "other/x", "model_eval/"):
        with pytest.raises(RuntimeError, match="unexpected file"):
            ray_engine._target(rel, zip_path)
    assert ray_engine.check_seeds([2, 0, 1]) == [2, 0, 1]
    for seeds, why in (([0, 1, 0], "distinct"), ([], "at least one"), ([-1], ">= 0")):
        with pytest.raises(ValueError, match=why):
            ray_engine.check_seeds(seeds)


@pytest.mark.slow
def test_cli_train_on_ray_saves_every_seed(ray_session, cache_dir, tmp_path, capsys) -> None:
    out = tmp_path / "models" / "ppo.zip"
    rc = main(["train", "--engine", "ray", "--seeds", "3,4", "--timesteps", "64",
               "--n-envs", "1", "--eval-freq", "32", "--eval-episodes", "2",
               "--predictor", "none", "-o", str(out), "--cache-dir", cache_dir,
               "--no-progress"])
    assert rc == 0
    printed = capsys.readouterr().out
    for s in (3, 4):
        stem = out.parent / f"ppo_seed{s}"
        assert f"(seed {s})" in printed
        assert Path(f"{stem}.zip").is_file() and Path(f"{stem}.json").is_file()
        assert (out.parent / f"ppo_seed{s}_eval" / "evaluations.npz").is_file()
        ev = json.loads(Path(f"{stem}.evaluation.json").read_text())
        assert ev["model"] == f"{stem}.zip" and len(ev["episodes"]) == 2
    assert not out.exists()


# -- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["sweep", "train"])
def test_unknown_engine_is_a_usage_error(command, capsys) -> None:
    with pytest.raises(SystemExit) as e:
        main([command, "--engine", "spark"])
    assert e.value.code == 2 and "invalid choice: 'spark'" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["sweep", "--address", "127.0.0.1:6379"], "add --engine ray"),
        (["train", "--seeds", "0,0"], "--seeds: seeds must be distinct"),
        (["train", "--seeds", "0,x"], "--seeds must be comma-separated integers"),
        (["train", "--seeds", "1", "--seed", "2"], "give --seed or --seeds, not both"),
    ],
)
def test_engine_options_are_checked(argv, message, tmp_path, capsys) -> None:
    assert main(argv + ["-o", str(tmp_path / "out" / "x.zip")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_several_seeds_check_the_output_path_first(tmp_path, capsys) -> None:
    folder = tmp_path / "models"
    folder.mkdir()
    assert main(["train", "--seeds", "0,1", "--predictor", "none", "-o", str(folder)]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert list(folder.iterdir()) == []


def test_ray_not_installed_names_the_extra(monkeypatch, tmp_path, capsys) -> None:
    from agents.benchmark.ray_engine import RayNotInstalledError, train_seeds_ray
    from agents.benchmark.sweep import threshold_sweep

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails
    monkeypatch.setitem(sys.modules, "ray.tune", None)
    hint = 'pip install "deck-landing[ray]"'
    for argv in (["sweep", "-o", str(tmp_path / "sw")],
                 ["train", "--seeds", "0,1", "-o", str(tmp_path / "m" / "ppo.zip")]):
        assert main([*argv, "--engine", "ray"]) == 2
        assert hint in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RayNotInstalledError, match=re.escape(hint)):
        threshold_sweep(["none"], [0.0], engine="ray", n_episodes=2)
    with pytest.raises(ImportError, match=re.escape(hint)):
        train_seeds_ray("ppo", [0])


@pytest.mark.slow
def test_unreachable_address_fails_fast_and_writes_nothing(tmp_path, capsys) -> None:
    pytest.importorskip("ray.tune")
    address = f"127.0.0.1:{_closed_port()}"
    kept = tmp_path / "existing"
    kept.mkdir()
    (kept / "notes.txt").write_text("mine")
    runs = [
        ["sweep", "-o", str(tmp_path / "new" / "sw"), "--predictors", "none"],
        ["sweep", "-o", str(kept), "--predictors", "none"],
        ["train", "--seeds", "0,1", "-o", str(tmp_path / "models" / "ppo.zip")],
    ]
    for argv in runs:
        assert main([*argv, "--engine", "ray", "--address", address]) == 2
        err = capsys.readouterr().err
        assert f"cannot reach a Ray cluster at address '{address}'" in err
        assert "Nothing was run or written" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing"]
    assert [p.name for p in kept.iterdir()] == ["notes.txt"]


def test_address_checks(monkeypatch) -> None:
    pytest.importorskip("ray.tune")
    from agents.benchmark.ray_engine import RaySession, check_address, parse_address

    assert parse_address("10.1.2.3:6379") == ("10.1.2.3", 6379)
    assert parse_address("ray://head:10001") == ("head", 10001)
    assert parse_address("[::1]:6379") == ("::1", 6379)
    assert parse_address("auto") is None
    for bad in ("head", "head:", "head:port", ":6379", "head:70000"):
        with pytest.raises(ValueError, match="not host:port"):
            parse_address(bad)
    with pytest.raises(ValueError, match="cannot reach a Ray cluster"):
        check_address(f"127.0.0.1:{_closed_port()}", timeout_s=1.0)
    with _server(SETTINGS_FRAME) as port:  # a gRPC server's answer: the probe passes
        check_address(f"127.0.0.1:{port}", timeout_s=1.0)
    with pytest.raises(ValueError, match="num_cpus sets a local Ray"):
        RaySession(address="127.0.0.1:6379", num_cpus=2)


@pytest.mark.slow
def test_agents_import_and_parse_without_ray() -> None:
    code = (
        "import sys\n"
        "import agents, agents.cli, agents.benchmark.sweep, agents.benchmark.ray_engine\n"
        "agents.cli.build_parser().parse_args(['sweep', '--engine', 'ray'])\n"
        "assert 'ray' not in sys.modules, 'agents imported ray eagerly'\n"
        "sys.modules['ray'] = None\n"
        "import importlib\n"
        "for m in ('agents.benchmark.ray_engine', 'agents.benchmark.sweep', 'agents.cli'):\n"
        "    importlib.reload(importlib.import_module(m))\n"
        "agents.cli.build_parser()\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


# -- issue 25, item 11: killed workers, trial names, another service at the address -----------


def _attempts(folder: Path, trial: int) -> int:
    return len(list(folder.glob(f"ran-{trial}-*")))


@pytest.mark.slow
def test_a_killed_worker_is_retried_and_the_finished_trials_are_kept(ray_session, tmp_path):
    from agents.benchmark.ray_engine import run_trials

    def trainable(config, folder=""):  # defined here: Ray pickles it by value
        import os
        from pathlib import Path

        from ray import tune

        i = config["trial"]
        n = len(list(Path(folder).glob(f"ran-{i}-*")))
        (Path(folder) / f"ran-{i}-{n}").touch()
        if i == 2 and n == 0:
            os._exit(1)  # the worker process dies mid-trial, once
        tune.report({"trial": i, "attempt": n, "value": 10 * i})

    metrics = run_trials(trainable, 3, parameters={"folder": str(tmp_path)}, progress=False,
                         labels=["first", "second", "third"])
    assert [(m["trial"], m["value"]) for m in metrics] == [(0, 0), (1, 10), (2, 20)]
    assert metrics[2]["attempt"] == 1  # the killed trial ran again ...
    assert [_attempts(tmp_path, i) for i in range(3)] == [1, 1, 2]  # ... and only it


@pytest.mark.slow
def test_a_trial_failing_every_attempt_is_one_line_naming_it(ray_session, tmp_path):
    from agents.benchmark.ray_engine import TrialFailedError, run_trials

    def trainable(config, folder=""):
        import os
        from pathlib import Path

        from ray import tune

        i = config["trial"]
        (Path(folder) / f"ran-{i}-{len(list(Path(folder).glob(f'ran-{i}-*')))}").touch()
        if i == 0:
            os._exit(3)  # every attempt
        tune.report({"trial": i})

    with pytest.raises(TrialFailedError) as e:
        run_trials(trainable, 2, parameters={"folder": str(tmp_path)}, progress=False,
                   desc="sweep margin", retries=1,
                   labels=["agent ThresholdAgent(margin=0.25), predictor 'ar', seeds 7-9 (3)",
                           "other"])
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("sweep margin: Ray trial 0 (agent ThresholdAgent(margin=0.25), "
                          "predictor 'ar', seeds 7-9 (3)) failed 2 time(s), retried 1 time(s);")
    assert "1 of 2 trial(s) finished" in msg
    assert e.value.finished == {1: {**e.value.finished[1], "trial": 1}}
    assert [_attempts(tmp_path, i) for i in range(2)] == [2, 1]


def test_job_labels_name_the_agent_predictor_and_seeds() -> None:
    from agents.baselines import ThresholdAgent
    from agents.benchmark.ray_engine import job_label

    label = job_label((ThresholdAgent(margin=0.35), {"predictor": "ar"}, range(4000, 4006)))
    assert "margin=0.35" in label and "predictor 'ar'" in label
    assert label.endswith("seeds 4000-4005 (6)")
    assert job_label((ThresholdAgent(), {}, [5, 9])).endswith("the default predictor, seeds 5, 9")
    assert job_label((ThresholdAgent(), {}, [1, 3, 5, 7, 9, 11, 13])).endswith(
        "7 seeds 1, 3, ..., 13")


@pytest.mark.parametrize(("reply", "said"), [(None, "it answered nothing"),
                                             (b"HTTP/1.1 400 Bad Request\r\n\r\n",
                                              "it answered b'HTTP/1.1 "),
                                             (b"", "it closed the connection")])
@pytest.mark.slow
def test_another_service_at_the_address_is_refused_fast(reply, said, tmp_path, capsys) -> None:
    pytest.importorskip("ray.tune")
    with _server(reply) as port:
        address = f"127.0.0.1:{port}"
        t0 = time.monotonic()
        assert main(["sweep", "--engine", "ray", "--address", address, "--predictors", "none",
                     "-o", str(tmp_path / "sw")]) == 2
        assert time.monotonic() - t0 < 30  # the probe's 5 s, not Ray's minutes
    err = capsys.readouterr().err
    assert f"the service at address '{address}' is not a Ray cluster: {said}" in err
    assert len([line for line in err.splitlines() if "error:" in line]) == 1
    assert "Nothing was run or written" in err
    assert not (tmp_path / "sw").exists()


def test_the_connect_timeout_setting(monkeypatch) -> None:
    pytest.importorskip("ray.tune")
    from agents.benchmark.ray_engine import (
        CONNECT_TIMEOUT_ENV,
        CONNECT_TIMEOUT_S,
        RaySession,
        connect_timeout,
    )

    monkeypatch.delenv(CONNECT_TIMEOUT_ENV, raising=False)
    assert connect_timeout() == CONNECT_TIMEOUT_S == 30.0
    assert RaySession("127.0.0.1:6379", connect_timeout_s=7).connect_timeout_s == 7.0
    monkeypatch.setenv(CONNECT_TIMEOUT_ENV, "12.5")
    assert RaySession("127.0.0.1:6379").connect_timeout_s == 12.5
    for bad in ("soon", "0.5", "nan"):
        monkeypatch.setenv(CONNECT_TIMEOUT_ENV, bad)
        with pytest.raises(ValueError, match=f"\\${CONNECT_TIMEOUT_ENV} must be a number"):
            connect_timeout()
    with pytest.raises(ValueError, match="connect_timeout_s must be a number of seconds >= 1"):
        RaySession("127.0.0.1:6379", connect_timeout_s=0)


@pytest.mark.slow
def test_the_probe_passes_a_real_ray_head(ray_session) -> None:
    import ray

    from agents.benchmark.ray_engine import check_address, check_connects

    address = ray.get_runtime_context().gcs_address
    check_address(address, timeout_s=5.0)  # its GCS answers
    check_connects(address, timeout_s=90.0)  # and a driver connects to it


@pytest.mark.slow
def test_a_grpc_service_that_is_no_ray_head_is_refused_at_the_timeout() -> None:
    pytest.importorskip("ray.tune")
    from agents.benchmark.ray_engine import check_address, check_connects

    with _server(SETTINGS_FRAME) as port:
        address = f"127.0.0.1:{port}"
        check_address(address, timeout_s=2.0)  # it answers as a gRPC server does ...
        t0 = time.monotonic()
        with pytest.raises(ValueError, match=re.escape(
                f"Ray did not connect to address '{address}' within 4 s (connect_timeout_s")):
            check_connects(address, timeout_s=4)  # ... but Ray's attempts go on for minutes
        assert time.monotonic() - t0 < 10


def test_a_trial_with_no_result_is_named_not_a_key_error():
    """A trial Ray returned no result for has no error recorded: the retry's log line and the
    final message say so (it used to raise KeyError while logging the retry)."""
    from agents.benchmark.ray_trials import _failure

    assert _failure(None) == "Ray returned no result"
    assert _failure(RuntimeError("worker died")) == "worker died"
