"""``deck-landing --help`` imports none of the command groups' heavy dependencies (not a timing
test: ``agents.benchmark.startup`` times it).

Also here (the aspects marked `pinned` or `hardening`):

* The ``deck-landing`` commands as a new user and an attacker meet them (issue 12): output paths
  checked before the work, report sets with one run id, per-episode exports, version and provenance,
  help with choices, defaults and examples, ``--env-kwargs``, progress logging, and early errors for
  bad ``play`` / ``synth`` arguments.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import logging
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from agents.cli import COMMAND_MODULES, build_parser, listed_commands, main
from predictor._lib.atomic_io import read_run_id

ROOT = Path(__file__).resolve().parents[2]


HEAVY = ("scipy", "numpy", "gymnasium", "predictor.sine_summation", "predictor.ar",
         "deck_env.env", "deck_env.motion", "stable_baselines3", "torch")


def _modules_after(*args: str) -> set[str]:
    code = ("import runpy, sys\n"
            f"sys.argv = ['deck-landing', *{list(args)!r}]\n"
            "try:\n    runpy.run_module('agents.cli', run_name='__main__')\n"
            "except SystemExit:\n    pass\n"
            "print(' '.join(sys.modules))\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "usage: deck-landing" in done.stdout
    return set(done.stdout.split("\n")[-2].split())


def test_help_imports_no_heavy_module():
    loaded = _modules_after("--help")
    assert not [m for m in HEAVY if m in loaded]


def test_a_command_help_imports_only_its_group():
    loaded = _modules_after("benchmark-env", "--help")
    assert "agents.commands.env" in loaded and "agents.commands.decisions" not in loaded


def test_listed_commands_match_the_registered_ones():
    full = next(a for a in build_parser()._actions if a.dest == "command")
    listed = [c for m in COMMAND_MODULES for c in listed_commands(m) or ()]
    assert listed == [(a.dest, a.help) for a in full._choices_actions]
    lazy = next(a for a in build_parser(["--help"])._actions if a.dest == "command")
    assert [(a.dest, a.help) for a in lazy._choices_actions] == listed


def test_top_level_help_is_the_full_parsers(capsys):
    try:
        main(["--help"])
    except SystemExit:
        pass
    assert capsys.readouterr().out == build_parser().format_help()


def test_listed_commands_needs_literals(tmp_path, monkeypatch):
    (tmp_path / "fpa_cmds.py").write_text(
        "def register(s):\n    s.add_parser('a', help='one')\n    s.add_parser('b', help=H)\n")
    (tmp_path / "fpa_ok.py").write_text("def register(s):\n    s.add_parser('a', help='one')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert listed_commands("fpa_cmds") is None
    assert listed_commands("fpa_ok") == [("a", "one")]
    assert listed_commands("fpa_missing_module") is None


def test_cli_startup_seconds():
    from agents.benchmark.startup import cli_startup_seconds

    assert 0 < cli_startup_seconds(repeats=1) < 60
    with pytest.raises(ValueError, match="repeats"):
        cli_startup_seconds(repeats=0)


@pytest.mark.parametrize("package", ["agents", "deck_env", "predictor"])
def test_every_name_of_a_lazy_package_face_resolves(package):
    import importlib

    face = importlib.import_module(package)
    assert [n for n in face.__all__ if getattr(face, n, None) is None] == []
    with pytest.raises(AttributeError, match=f"module '{package}' has no attribute 'nope'"):
        face.nope  # noqa: B018


# --- hardening: from test_cli_hardening.py ----------


N_EPISODES = 6


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    """One ``evaluate`` run on a cold cache, into a folder holding a stale plot of an earlier
    run, with stderr captured (progress log lines)."""
    import contextlib
    import io

    base = tmp_path_factory.mktemp("evaluated")
    out, cache = base / "report", base / "cache"
    stale = out / "decisions" / "value_of_predictor.png"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"an earlier run's plot")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["evaluate", "-o", str(out), "--episodes", str(N_EPISODES), "--predictors",
                   "persistence", "--margins", "0.1", "--windows", "none", "--cache-dir",
                   str(cache), "--no-progress", "--env-kwargs", "pattern_time_s=70",
                   "approach_budget=4"])
    assert rc == 0, err.getvalue()
    return out, err.getvalue()


@pytest.mark.hardening
# ------------------------------------------------------------------ item 7: report sets
@pytest.mark.slow
def test_evaluate_writes_one_report_set_with_one_run_id(evaluated):
    out, _ = evaluated
    files = [out / "decisions.md", out / "decisions" / "results.json",
             out / "decisions" / "tradeoff.png", out / "decisions" / "episodes.csv.gz",
             out / "decisions" / "summary.csv"]
    ids = {read_run_id(f) for f in files}
    assert len(ids) == 1 and None not in ids
    # summary.csv: one line per table row, the summary's metrics under their own names
    rows = list(csv.DictReader((out / "decisions" / "summary.csv").open()))
    data = json.loads((out / "decisions" / "results.json").read_text())
    assert [(r["agent"], r["predictor"]) for r in rows] == [
        (r["agent"], r["predictor"]) for r in data["rows"]]
    first = data["rows"][0]["summary"]["expected_cost"]
    assert float(rows[0]["expected_cost"]) == first["value"]
    assert float(rows[0]["expected_cost_low"]) == first["low"]
    # the earlier run's plot (this run has no value-of-predictor plot) is gone, not mixed in
    assert not (out / "decisions" / "value_of_predictor.png").exists()
    assert not [p for p in out.rglob(".*") if p.name.startswith(".report-set")]


@pytest.mark.hardening
# ------------------------------------------------------------------ item 15: provenance
@pytest.mark.slow
def test_results_and_report_record_version_and_git_revision(evaluated):
    from predictor._lib.provenance import provenance

    out, _ = evaluated
    data = json.loads((out / "decisions" / "results.json").read_text())
    prov = data["run"]["provenance"]
    assert prov["git_revision"] == provenance()["git_revision"]
    assert prov["deck_landing"] == provenance()["deck_landing"]
    md = (out / "decisions.md").read_text()
    assert f"deck-landing {prov['deck_landing'] or 'unknown'}" in md
    assert data["run"]["id"] in md


@pytest.mark.hardening
def test_version_flag(capsys):
    import agents

    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert f"deck-landing {agents.__version__}" in capsys.readouterr().out


@pytest.mark.hardening
# ------------------------------------------------------------------ item 17: exports
@pytest.mark.slow
def test_evaluate_exports_every_episode(evaluated):
    out, _ = evaluated
    import gzip

    from agents.evaluation import TEST_SEEDS

    assert not (out / "decisions" / "episodes.csv").exists()
    with gzip.open(out / "decisions" / "episodes.csv.gz", "rt", newline="") as f:
        rows = list(csv.DictReader(f))
    always = [r for r in rows if r["agent"] == "always-land" and r["group"] == "table"]
    assert [int(r["seed"]) for r in always] == list(TEST_SEEDS[:N_EPISODES])
    assert {"outcomes", "cost", "recovered", "unsafe", "n_wave_offs", "elapsed_s",
            "params", "run_id"} <= set(rows[0])
    data = json.loads((out / "decisions" / "results.json").read_text())
    n_table = len(data["rows"]) * N_EPISODES
    assert sum(r["group"] == "table" for r in rows) == n_table
    # every curve point of every predictor, on validation and on test
    n_curve = sum(len(p["validation"]) + len(p["test"]) - 2 for p in data["predictors"].values())
    assert sum(r["group"] != "table" for r in rows) == n_curve * N_EPISODES
    assert {r["group"] for r in rows} >= {"validation decision_window_s", "validation margin",
                                          "test decision_window_s", "test margin"}


@pytest.mark.hardening
@pytest.mark.slow
def test_env_kwargs_reach_the_env(evaluated):
    out, _ = evaluated
    data = json.loads((out / "decisions" / "results.json").read_text())
    assert data["settings"]["env_kwargs"]["pattern_time_s"] == 70
    assert data["settings"]["env_kwargs"]["approach_budget"] == 4


@pytest.mark.hardening
@pytest.mark.slow
def test_sweep_exports_episodes_in_one_set(tmp_path):
    out = tmp_path / "sw"
    assert main(["sweep", "-o", str(out), "--predictors", "none", "--values", "0,0.5",
                 "--episodes", "4", "--cache-dir", str(tmp_path / "c"), "--no-progress"]) == 0
    files = [out / "sweep.json", out / "tradeoff.png", out / "episodes.csv"]
    assert len({read_run_id(f) for f in files} - {None}) == 1
    with open(out / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * 4  # two points and the oracle agent
    assert "provenance" in json.loads((out / "sweep.json").read_text())["run"]


@pytest.mark.hardening
@pytest.mark.slow
def test_train_saves_its_evaluation_and_logs_evaluations(tmp_path, capsys):
    model = tmp_path / "m.zip"
    rc = main(["train", "--timesteps", "64", "--n-envs", "1", "--predictor", "none",
               "--eval-episodes", "2", "--eval-freq", "32", "-o", str(model),
               "--cache-dir", str(tmp_path / "c")])  # stderr is no terminal here: log lines
    assert rc == 0
    ev = json.loads((tmp_path / "m.evaluation.json").read_text())
    assert ev["n_episodes"] == 2 and len(ev["episodes"]) == 2
    assert "expected_cost" in ev["summary"] and ev["model"] == str(model)
    assert ev["versions"]["git_revision"] == json.loads(
        (tmp_path / "m.json").read_text())["versions"]["git_revision"]
    assert "evaluation at" in capsys.readouterr().err  # one log line per SB3 evaluation


@pytest.mark.hardening
# ------------------------------------------------------------------ item 18: progress logs
@pytest.mark.slow
def test_first_precompute_logs_a_line_per_record(evaluated):
    _, err = evaluated
    # every validation and test record, once each
    from deck_env.records import SPLITS

    n = len(SPLITS["validation"]) + len(SPLITS["test"])
    assert err.count("computing persistence forecasts of record") == n == 12
    for k in (*SPLITS["validation"], *SPLITS["test"]):
        assert err.count(f"computing persistence forecasts of record moderate-{k} ") == 1


@pytest.mark.hardening
def test_quiet_silences_the_info_lines(capsys):
    assert main(["cache", "info", "--cache-dir", "/nonexistent-deck-cache"]) == 0
    assert logging.getLogger("deck_env").getEffectiveLevel() == logging.INFO
    assert main(["--quiet", "cache", "info", "--cache-dir", "/nonexistent-deck-cache"]) == 0
    assert logging.getLogger("deck_env").getEffectiveLevel() == logging.WARNING


@pytest.mark.hardening
@pytest.mark.slow
def test_quiet_also_silences_the_progress_lines(tmp_path, monkeypatch, capsys):
    import predictor._lib.progress as progress_mod

    class EveryUnit(progress_mod.Progress):  # a line per episode: any progress shows
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **{**kwargs, "every_s": 1e-9})

    monkeypatch.setattr(progress_mod, "Progress", EveryUnit)
    args = ["sweep", "--predictors", "persistence", "--values", "0", "--episodes", "2"]
    assert main(args + ["-o", str(tmp_path / "a"), "--cache-dir", str(tmp_path / "c1")]) == 0
    err = capsys.readouterr().err
    assert "episodes (" in err and "forecasts (persistence, record" in err
    assert main(["--quiet", *args, "-o", str(tmp_path / "b"),
                 "--cache-dir", str(tmp_path / "c2")]) == 0  # computes its forecasts again
    err = capsys.readouterr().err
    assert "episodes (" not in err and "forecasts (" not in err


# ------------------------------------------------------------------ item 8: outputs first
def _blocker(tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    return f


BAD_OUTPUTS = [
    (["evaluate", "--quick", "-o", "/proc/deck-x"], "/proc/deck-x"),
    (["evaluate", "--quick", "-o", "{file}"], "not a directory"),
    (["sweep", "--predictors", "none", "-o", "{file}"], "not a directory"),
    (["train", "--predictor", "none", "-o", "/proc/deck-x/m.zip"], "/proc/deck-x"),
    (["train", "--predictor", "none", "-o", "{dir}"], "is a directory"),
    (["play", "--predictor", "none", "-o", "/proc/deck-x.gif"], "/proc"),
    (["play", "--predictor", "none", "-o", "{file}"], "not a directory"),
    (["benchmark-env", "--quick", "-o", "/proc/deck-x/env.md"], "/proc/deck-x"),
    (["benchmark-predictor", "--quick", "-o", "/proc/deck-x"], "/proc/deck-x"),
]


@pytest.mark.hardening
@pytest.mark.parametrize("argv,message", BAD_OUTPUTS, ids=[" ".join(a[:2]) + " " + a[-1]
                                                           for a, _ in BAD_OUTPUTS])
def test_output_paths_are_checked_before_the_work(tmp_path, capsys, argv, message):
    f, d = _blocker(tmp_path), tmp_path / "a-dir"
    d.mkdir()
    argv = [a.format(file=f, dir=d) for a in argv]
    cache = tmp_path / "cache"
    t0 = time.perf_counter()
    extra = [] if argv[0] == "synth" or argv[0] == "benchmark-predictor" else \
        ["--cache-dir", str(cache)]
    assert main(argv + extra) == 2
    assert time.perf_counter() - t0 < 5
    assert message in capsys.readouterr().err
    assert not cache.exists() or not list(cache.iterdir())  # no forecasts were computed


@pytest.mark.hardening
@pytest.mark.parametrize("output", ["/proc/deck-x.csv", "{dir}"])
def test_synth_checks_its_output_before_synthesising(tmp_path, capsys, monkeypatch, output):
    import deck_env.motion

    d = tmp_path / "a-dir"
    d.mkdir()
    calls = []
    monkeypatch.setattr(deck_env.motion, "synthesize", lambda *a, **k: calls.append(a))
    assert main(["synth", "-o", output.format(dir=d)]) == 2
    assert calls == []  # no record was made
    assert str(output.format(dir=d)) in capsys.readouterr().err


def _script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.hardening
@pytest.mark.parametrize("name,argv", [
    ("evaluate_decisions", ["-o", "/proc/deck-x", "--no-ppo", "--episodes", "2"]),
    ("evaluate_decisions", ["--model-dir", "/proc/deck-x", "--episodes", "2"]),
    ("benchmark_env", ["--quick", "-o", "/proc/deck-x/env.md"]),
    ("benchmark_predictor", ["--quick", "-o", "/proc/deck-x"]),
])
def test_scripts_check_outputs_first(name, argv):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="/proc/deck-x"):
        _script(name).main(argv)
    assert time.perf_counter() - t0 < 5


@pytest.mark.parametrize("script,argv,message", [
    ("evaluate_decisions", ["--policy-variants", "residual,nope"], "nope"),
    ("evaluate_decisions", ["--policy-seeds", "0,-1"], "-1"),
    # the rotorcraft has no residual variant (its threshold base is the fixed-wing agent)
    ("evaluate_rotorcraft", ["--policy-variants", "scratch,residual"], "residual"),
    ("evaluate_rotorcraft", ["--policy-seeds", "0,-1"], "-1"),
])
def test_report_scripts_check_policy_variants_and_seeds_first(tmp_path, script, argv, message):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=message):
        _script(script).main(argv + ["-o", str(tmp_path), "--episodes", "2"])
    assert time.perf_counter() - t0 < 5
    assert not any(p.is_file() for p in tmp_path.rglob("*"))  # nothing written


@pytest.mark.hardening
# ------------------------------------------------------------------ item 14: early errors
@pytest.mark.parametrize("argv,message", [
    (["play", "--seed", "-5"], "--seed must be >= 0"),
    (["play", "--fps", "0"], "--fps must be a finite frame rate in [0.1, 100]"),
    (["play", "--fps", "nan"], "--fps must be a finite frame rate in [0.1, 100]"),
    (["play", "--max-frames", "0"], "--max-frames must be >= 1"),
])
def test_play_rejects_bad_arguments_before_rendering(tmp_path, capsys, argv, message):
    out = tmp_path / "ep.gif"
    t0 = time.perf_counter()
    assert main(argv + ["--predictor", "none", "-o", str(out), "--cache-dir",
                        str(tmp_path / "c")]) == 2
    assert time.perf_counter() - t0 < 5
    assert message in capsys.readouterr().err and not out.exists()


@pytest.mark.hardening
@pytest.mark.parametrize("realization", ["-1", "99"])
def test_synth_rejects_a_realization_out_of_range_before_work(tmp_path, capsys, realization):
    from deck_env.records import SPLITS

    t0 = time.perf_counter()
    with pytest.raises(SystemExit):
        main(["synth", "--realization", realization, "-o", str(tmp_path / "r.csv")])
    assert time.perf_counter() - t0 < 5
    err = capsys.readouterr().err
    assert "--realization" in err and str(max(SPLITS["all"])) in err
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.hardening
# ------------------------------------------------------------------ item 17: play outputs
@pytest.mark.slow
def test_play_replaces_the_frame_set(tmp_path):
    frames = tmp_path / "frames"
    common = ["play", "--agent", "always-land", "--predictor", "none", "-o", str(frames),
              "--cache-dir", str(tmp_path / "c")]
    assert main(common + ["--max-frames", "3"]) == 0
    first = read_run_id(frames / "frame_0000.png")
    (frames / "mine.txt").write_text("not a frame")
    assert main(common + ["--max-frames", "2"]) == 0
    assert sorted(p.name for p in frames.glob("frame_*.png")) == ["frame_0000.png",
                                                                  "frame_0001.png"]
    ids = {read_run_id(p) for p in frames.glob("frame_*.png")}
    assert len(ids) == 1 and first not in ids
    assert (frames / "mine.txt").exists()  # only the frame set is replaced


@pytest.mark.hardening
def test_play_mp4_without_ffmpeg_is_a_clear_error_up_front(tmp_path, capsys, monkeypatch):
    import matplotlib.animation as animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    t0 = time.perf_counter()
    assert main(["play", "--predictor", "none", "-o", str(tmp_path / "ep.mp4"),
                 "--cache-dir", str(tmp_path / "c")]) == 2
    assert time.perf_counter() - t0 < 5
    err = capsys.readouterr().err
    assert "ffmpeg" in err and ".gif" in err


def _ffmpeg() -> str | None:
    """A system ffmpeg, else imageio-ffmpeg's (the plots extra's), else None."""
    exe = shutil.which("ffmpeg")
    if exe:
        return exe
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return None


@pytest.mark.hardening
@pytest.mark.skipif(_ffmpeg() is None, reason="neither ffmpeg nor imageio-ffmpeg installed")
@pytest.mark.slow
def test_play_mp4_with_ffmpeg(tmp_path, monkeypatch):
    # without a system ffmpeg on the PATH the bundled one is used (the plots extra brings it)
    if shutil.which("ffmpeg") is None:
        monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    out = tmp_path / "ep.mp4"
    assert main(["play", "--agent", "always-land", "--predictor", "none", "--max-frames", "3",
                 "-o", str(out), "--cache-dir", str(tmp_path / "c")]) == 0
    probe = subprocess.run([_ffmpeg(), "-v", "error", "-i", str(out), "-f", "null", "-"],
                           capture_output=True, text=True)
    assert out.stat().st_size > 100 and probe.returncode == 0


# ------------------------------------------------------------------ item 16: help
def _subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return parser, action.choices


@pytest.mark.hardening
def test_every_command_help_shows_defaults_and_an_example():
    parser, commands = _subparsers()
    assert "examples:" in parser.format_help()
    for name, p in commands.items():
        text = p.format_help()
        assert "examples:" in text and f"deck-landing {name}" in text, name
        if any(a.default not in (None, False) and a.option_strings and a.help
               for a in p._actions if a.dest != "help"):
            assert "(default:" in text, name


@pytest.mark.hardening
def test_help_lists_valid_values():
    from agents.benchmark.sweep import SWEEP_PARAMS
    from agents.sb3 import ALGOS
    from deck_env.forecasts import PREDICTOR_NAMES
    from deck_env.motion.hulls import HULLS
    from deck_env.motion.synthesis import CONDITION_NAMES

    _, c = _subparsers()
    flat = {k: " ".join(v.format_help().split()) for k, v in c.items()}
    for cmd in ("evaluate", "sweep", "train", "play"):
        assert all(n in flat[cmd] for n in PREDICTOR_NAMES), cmd
        assert all(n in flat[cmd] for n in CONDITION_NAMES), cmd
        assert "--env-kwargs" in flat[cmd], cmd
    assert all(a in flat["train"] for a in ALGOS)
    assert all(p in flat["sweep"] for p in SWEEP_PARAMS)
    assert all(h in flat["synth"] for h in HULLS) and all(h in flat["synth"] for h in
                                                        CONDITION_NAMES)
    with pytest.raises(SystemExit):
        build_parser().parse_args(["train", "--algo", "a2c"])
    with pytest.raises(SystemExit):
        build_parser().parse_args(["sweep", "--param", "colour"])


@pytest.mark.hardening
def test_env_kwargs_parsing():
    from agents.commands import parse_env_kwargs

    kw = parse_env_kwargs(["decision_dt=0.25", 'conditions=["low", "high"]', "use_cache=false",
                           "obs_mode=dict", "pattern_time_s=[60, 90]", "cache_dir=/tmp/x y"])
    assert kw == {"decision_dt": 0.25, "conditions": ["low", "high"], "use_cache": False,
                  "obs_mode": "dict", "pattern_time_s": [60, 90], "cache_dir": "/tmp/x y"}
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_env_kwargs(["decision_dt"])
    with pytest.raises(ValueError, match="twice"):
        parse_env_kwargs(["decision_dt=1", "decision_dt=2"])


@pytest.mark.hardening
@pytest.mark.parametrize("argv,message", [
    (["evaluate", "--env-kwargs", "predictr=sine"], "did you mean 'predictor'"),
    (["evaluate", "--env-kwargs", "decision_dt=abc"], "decision_dt"),
    (["sweep", "--env-kwargs", "forecast_mode=live"], "forecast_mode='live'"),
    (["train", "--env-kwargs", "approach_budget=0"], "approach_budget"),
    (["play", "--env-kwargs", "render_mode=ansi"], "render_mode"),
    (["evaluate", "--env-kwargs", "predictor=sine"], "--predictors"),
    (["evaluate", "--conditions", "low", "--env-kwargs", "conditions=high"], "--conditions"),
])
def test_env_kwargs_are_validated_before_the_work(tmp_path, capsys, argv, message):
    t0 = time.perf_counter()
    assert main(argv + ["-o", str(tmp_path / "o"), "--cache-dir", str(tmp_path / "c")]) == 2
    assert time.perf_counter() - t0 < 5
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("flags, expect", [
    ([], {"n_episodes": 1000, "n_validation": 250, "n_curve": 200, "n_confirm": 800}),
    (["--full"], {"n_episodes": 10_000, "n_validation": None, "n_curve": None,
                  "n_confirm": None}),
    (["--episodes", "300"], {"n_episodes": 300, "n_validation": 250, "n_curve": 200,
                             "n_confirm": 300}),
])
def test_evaluate_passes_the_design_sizes(monkeypatch, tmp_path, flags, expect):
    import agents.benchmark.decisions as decisions

    seen = {}

    class Stop(Exception):
        pass

    def fake(predictors, margins, **kw):
        seen.update(kw, predictors=predictors)
        raise Stop

    monkeypatch.setattr(decisions, "run_benchmark", fake)
    with pytest.raises(Stop):
        main(["evaluate", "-o", str(tmp_path / "out"), *flags])
    assert {k: seen[k] for k in expect} == expect
    assert ("sine-paper" in seen["predictors"]) == ("--full" in flags)


def test_evaluate_quick_and_full_exclude_each_other(capsys):
    with pytest.raises(SystemExit):
        main(["evaluate", "--quick", "--full", "-o", "x"])
    assert "not allowed with" in capsys.readouterr().err


# ------------------------------------------------------------------ plug-in predictors
_PLUGIN = '''
import numpy as np


class Level:
    """The window mean as the forecast: a user's predictor."""

    def get_params(self, deep=True):
        return {}

    def fit(self, y, fs):
        self.y_ = float(np.mean(y))
        return self

    def update(self, y_new):
        return self

    def predict(self, lead_times_s, derivative=0):
        return np.full(np.shape(lead_times_s), self.y_ if derivative == 0 else 0.0)
'''
_SMALL = ["--episodes", "6", "--margins", "0.1", "--windows", "5", "--env-kwargs",
          "record_duration_s=600"]


def _plugin_rows(out):
    data = json.loads((out / "decisions" / "results.json").read_text())
    return [r["predictor"] for r in data["rows"]], (out / "decisions.md").read_text()


@pytest.mark.slow
def test_a_module_class_predictor_runs_through_evaluate(tmp_path, monkeypatch, capsys):
    (tmp_path / "plugmod_cli.py").write_text(_PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "out"
    assert main(["evaluate", "--predictors", "plugmod_cli:Level,none", "-o", str(out),
                 "--cache-dir", str(tmp_path / "c"), *_SMALL]) == 0
    rows, md = _plugin_rows(out)
    assert "plugmod_cli:Level" in rows and "| threshold | plugmod_cli:Level |" in md
    assert list((tmp_path / "c").glob("*plugmod_cli*Level*.npz"))  # its tables are cached
    # a bad plug-in name fails before any work, naming it
    for bad, why in (("plugmod_cli:Nope", "has no 'Nope'"), ("no_such_mod:X", "cannot import"),
                     ("plugmod_cli:np", "predictor 'plugmod_cli:np' (module) lacks the "
                                        "predictor method")):
        assert main(["evaluate", "--predictors", bad, "-o", str(tmp_path / "x")]) == 2, bad
        assert why in capsys.readouterr().err, bad


@pytest.mark.slow
def test_a_predictor_defined_in_python_c_runs_through_evaluate(tmp_path):
    code = _PLUGIN + (f"\nfrom agents.cli import main\nraise SystemExit(main(['evaluate', "
                      f"'--predictors', '__main__:Level,none', '-o', {str(tmp_path / 'out')!r}, "
                      f"'--cache-dir', {str(tmp_path / 'c')!r}, *{_SMALL!r}]))\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    rows, md = _plugin_rows(tmp_path / "out")
    assert "__main__:Level" in rows and "__main__:Level" in md
    assert "has no source file or text" in run.stderr  # uncached, and said so


_AGENT_PLUGIN = '''
from agents.base import WAVE_OFF


class Cautious:
    """Waves off every approach (a user's agent without reset or bind)."""

    def act(self, obs):
        return WAVE_OFF
'''


@pytest.mark.slow
def test_a_plugin_agent_is_a_row_of_evaluate(tmp_path, monkeypatch, capsys):
    (tmp_path / "agentmod_cli.py").write_text(_AGENT_PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "out"
    assert main(["evaluate", "--predictors", "none", "--agent", "agentmod_cli:Cautious",
                 "--agent-predictor", "persistence", "-o", str(out),
                 "--cache-dir", str(tmp_path / "c"), *_SMALL]) == 0
    data = json.loads((out / "decisions" / "results.json").read_text())
    row = next(r for r in data["rows"] if r["agent"] == "agentmod_cli:Cautious")
    assert row["predictor"] == "persistence"
    assert "| agentmod_cli:Cautious | persistence |" in (out / "decisions.md").read_text()
    assert main(["evaluate", "--predictors", "none", "--agent", "agentmod_cli:Missing",
                 "-o", str(tmp_path / "x")]) == 2
    assert "has no 'Missing'" in capsys.readouterr().err


@pytest.mark.hardening
@pytest.mark.parametrize("argv, message", [
    (["evaluate", "--margins", "nan"], "--margins must be finite numbers"),
    (["evaluate", "--margins", "5"], "margin must be"),
    (["sweep", "--predictors", "none,none"], "sweep predictors given more than once"),
    (["sweep", "--predictors", "none", "--values", "0,0"], "sweep values given more than once"),
    (["sweep", "--param", "max_sink_rate", "--values=-5", "--predictors", "none"],
     "max_sink_rate must be"),
])
def test_bad_settings_are_refused_before_any_work(tmp_path, capsys, argv, message):
    t0 = time.perf_counter()
    assert main([*argv, "-o", str(tmp_path / "out"), "--cache-dir", str(tmp_path / "c")]) == 2
    assert time.perf_counter() - t0 < 20  # no forecast was computed
    assert message in capsys.readouterr().err
    assert not list((tmp_path / "c").glob("*.npz")) if (tmp_path / "c").exists() else True


@pytest.mark.hardening
@pytest.mark.parametrize("fps", ["1e-9", "0", "1e6", "nan"])
def test_play_refuses_a_frame_rate_a_gif_cannot_hold(tmp_path, capsys, fps):
    assert main(["play", "--predictor", "none", "--fps", fps, "-o", str(tmp_path / "e.gif"),
                 "--cache-dir", str(tmp_path / "c")]) == 2
    assert "--fps must be a finite frame rate in [0.1, 100]" in capsys.readouterr().err


@pytest.mark.hardening
@pytest.mark.parametrize("exc, code, line", [(KeyboardInterrupt, 130, "interrupted"),
                                             (BrokenPipeError, 141, None)])
def test_ctrl_c_and_a_closed_pipe_end_without_a_traceback(monkeypatch, capsys, exc, code, line):
    def command(args):  # a command interrupted, or whose reader closed the pipe
        raise exc

    parser = build_parser(["info"])
    action = next(a for a in parser._actions if a.dest == "command")
    monkeypatch.setattr(action.choices["info"], "_defaults",
                        dict(action.choices["info"]._defaults, func=command))
    monkeypatch.setattr("agents.cli.build_parser", lambda argv=None: parser)
    with monkeypatch.context() as m:
        m.setattr("os.dup2", lambda *a: None)  # keep pytest's captured stdout
        assert main(["info", "x.csv"]) == code
    err = capsys.readouterr().err.strip()
    assert err == ("" if line is None else f"deck-landing info: {line}")


@pytest.mark.slow
def test_train_log_dir_writes_progress_csv_per_seed(tmp_path):
    out = tmp_path / "m" / "dqn.zip"
    logs = tmp_path / "logs"
    assert main(["train", "--algo", "dqn", "--seeds", "1,2", "--timesteps", "64",
                 "--n-envs", "1", "--eval-freq", "0", "--eval-episodes", "0",
                 "--predictor", "none", "-o", str(out), "--log-dir", str(logs),
                 "--cache-dir", str(tmp_path / "c"), "--no-progress"]) == 0
    for s in (1, 2):
        assert (logs / f"seed{s}" / "progress.csv").is_file()


def _user_csv(path, realization, frame_sign=1.0):
    """A record as a user's file: units in the header, heave in feet, another sign for heave."""
    from deck_env.motion import synthesize

    r = synthesize("moderate", realization, duration=600.0, fs=10.0)
    lines = ["Time (s),Heave [ft],Roll (deg),Pitch (deg)"]
    z = frame_sign * r.displacement("heave") / 0.3048
    for t, a, b, c in zip(r.time, z, r.displacement("roll"), r.displacement("pitch"),
                          strict=True):
        lines.append(f"{t:.2f},{a:.6f},{b:.6f},{c:.6f}")
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.slow
def test_evaluate_runs_on_a_users_files_read_with_the_loader_flags(tmp_path, capsys):
    val = [_user_csv(tmp_path / f"v{i}.csv", i, -1.0) for i in (5, 6)]
    test = [_user_csv(tmp_path / f"t{i}.csv", i, -1.0) for i in (3, 4)]
    out = tmp_path / "out"
    small = [a for a in _SMALL if a not in ("--env-kwargs", "record_duration_s=600")]
    assert main(["evaluate", "--predictors", "none", "--records",
                 "validation=" + ",".join(map(str, val)), "--records",
                 "test=" + ",".join(map(str, test)), "--frame", "heave=-1", "-o", str(out),
                 "--cache-dir", str(tmp_path / "c"), *small]) == 0
    data = json.loads((out / "decisions" / "results.json").read_text())
    # the test episodes replayed the two test files
    assert all(m["n_records"] == 2 for m in data["row_metrics"].values())
    assert "| oracle agent |" in (out / "decisions.md").read_text()
    for bad, why in ((["--records", "test=" + str(test[0])], "give validation= files too"),
                     (["--records", "tset=x.csv"], "SPLIT one of train, validation, test"),
                     (["--records", f"validation={val[0]}", "--records", f"test={test[0]}",
                       "--units", "heave=furlong"], "--units")):
        assert main(["evaluate", "--predictors", "none", *bad, "-o", str(tmp_path / "x")]) == 2
        assert why in capsys.readouterr().err, bad


@pytest.mark.slow
def test_evaluate_takes_a_plain_sb3_zip_as_an_agent(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import PPO

    import deck_env  # noqa: F401

    env = gym.make("DeckLanding-v0", predictor="none", cache_dir=str(tmp_path / "c"),
                   record_duration_s=600.0)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0)
    model.learn(64)
    model.save(tmp_path / "plain.zip")  # no project config beside it
    env.close()
    out = tmp_path / "out"
    assert main(["evaluate", "--predictors", "none", "--agent", str(tmp_path / "plain.zip"),
                 "--agent-predictor", "none", "-o", str(out), "--cache-dir",
                 str(tmp_path / "c"), *_SMALL]) == 0
    data = json.loads((out / "decisions" / "results.json").read_text())
    assert any(r["agent"] == str(tmp_path / "plain.zip") for r in data["rows"])


# ------------------------------------------------------------------ issue 25, item 12: disk full
def _no_space(code):
    def fail(*args, **kwargs):
        raise OSError(code, os.strerror(code))
    return fail


@pytest.mark.hardening
@pytest.mark.parametrize("code", ["ENOSPC", "EDQUOT"])
def test_a_full_disk_is_one_error_line_and_the_previous_file_stays(tmp_path, capsys, monkeypatch,
                                                                   code):
    import errno

    code = getattr(errno, code)
    out = tmp_path / "data" / "rec.csv"
    argv = ["synth", "--condition", "low", "--realization", "4", "--duration", "60", "--fs",
            "5", "-o", str(out)]
    assert main(argv) == 0
    before = out.read_bytes()
    capsys.readouterr()
    # the disk fills while the new file is flushed: after its data, before its rename
    monkeypatch.setattr("deck_env.motion._project_format.os.fsync", _no_space(code))
    assert main([*argv[:4], "5", *argv[5:]]) == 1  # another realization, other bytes
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("deck-landing synth: error: ")
    problem = "the disk is full" if code == errno.ENOSPC else "the disk quota is exceeded"
    assert f"{problem} ({errno.errorcode[code]}: " in err
    assert f"writing {out}" in err and "the previous files were left as they were" in err
    assert out.read_bytes() == before
    assert sorted(p.name for p in out.parent.iterdir()) == ["rec.csv"]  # no temporary file


def _run_as_info(monkeypatch, command):
    """``main(["info", ...])`` runs ``command(args)`` instead (the ``info`` parser kept)."""
    parser = build_parser(["info"])
    action = next(a for a in parser._actions if a.dest == "command")
    monkeypatch.setattr(action.choices["info"], "_defaults",
                        dict(action.choices["info"]._defaults, func=command))
    monkeypatch.setattr("agents.cli.build_parser", lambda argv=None: parser)


@pytest.mark.hardening
def test_a_full_disk_while_a_report_set_is_written_keeps_the_previous_set(tmp_path, capsys,
                                                                          monkeypatch):
    import errno

    from predictor._lib.atomic_io import ReportSet

    out = tmp_path / "report"

    def command(args):  # a report of two files, written as the report commands write theirs
        with ReportSet(out) as rs:
            rs.path("results.json").write_text(json.dumps({"run": args.path}))
            rs.path("report.md").write_text(f"# run {args.path}\n")
        return 0

    _run_as_info(monkeypatch, command)
    assert main(["info", "first"]) == 0
    run = read_run_id(out / "report.md")
    write_text = Path.write_text

    def full(self, *args, **kwargs):  # the disk fills while the markdown is written
        if self.name == "report.md":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
        return write_text(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", full)
    assert main(["info", "second"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("deck-landing info: error: the disk is full (ENOSPC: "
                          f"{os.strerror(errno.ENOSPC)}) writing {out}{os.sep}.report-set-")
    assert err.rstrip().endswith("report.md; the previous files were left as they were "
                                 "(nothing is replaced until it is written whole)")
    assert json.loads((out / "results.json").read_text())["run"] != "second"
    assert {read_run_id(out / f) for f in ("report.md", "results.json")} == {run}
    assert sorted(p.name for p in out.iterdir()) == ["report.md", "results.json"]


def test_os_error_line_names_the_problem_the_file_and_the_output():
    import errno

    from agents.cli import os_error_line

    line = os_error_line(OSError(errno.EACCES, "Permission denied", "/r/x.json"), "/r")
    assert line.startswith("Permission denied (EACCES) writing /r/x.json; the previous files")
    line = os_error_line(OSError(errno.EROFS, "Read-only file system", "/tmp/in.csv"), "out/a")
    assert "Read-only file system (EROFS) at /tmp/in.csv (output out/a);" in line
    line = os_error_line(OSError(errno.EIO, "I/O error", "/d/.rec.csv.x1.csv"), "/d/rec.csv")
    assert line.startswith("I/O error (EIO) writing /d/.rec.csv.x1.csv; the previous")
    line = os_error_line(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), Path("rep") / "b")
    assert line.startswith(f"the disk is full (ENOSPC: {os.strerror(errno.ENOSPC)}) writing "
                           f"{Path('rep') / 'b'};")
    assert "\n" not in os_error_line(OSError("a\nb"), None)


@pytest.mark.hardening
def test_a_ray_trial_failed_on_every_attempt_is_one_error_line(monkeypatch, capsys):
    from agents.benchmark.ray_trials import TrialFailedError

    def command(args):
        raise TrialFailedError("sweep margin: Ray trial 1 (agent ThresholdAgent(margin=0.3), "
                               "predictor 'ar', seeds 3000-3003 (4)) failed 3 time(s)")

    _run_as_info(monkeypatch, command)
    assert main(["info", "x.csv"]) == 1
    err = capsys.readouterr().err
    assert err == ("deck-landing info: error: sweep margin: Ray trial 1 (agent "
                   "ThresholdAgent(margin=0.3), predictor 'ar', seeds 3000-3003 (4)) failed 3 "
                   "time(s)\n")


def test_deeply_nested_env_kwargs_are_a_clear_error():
    from agents.commands import parse_env_kwargs

    deep = "[" * 100_000 + "]" * 100_000
    with pytest.raises(ValueError, match="--env-kwargs records: the value is nested too deeply"):
        parse_env_kwargs([f"records={deep}"])
    assert parse_env_kwargs(["x=[[1]]"]) == {"x": [[1]]}
