"""``deck-landing evaluate --quick`` end to end, play, and the commands' bad-input errors.

Also here:

* ``deck-landing evaluate | sweep | train | play --env rotorcraft`` (and ``--env-id``).
"""

from __future__ import annotations

import json

import pytest

from agents.cli import main


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return str(tmp_path_factory.mktemp("cli-cache"))


@pytest.mark.slow
def test_evaluate_quick_end_to_end(tmp_path, cache_dir, capsys) -> None:
    out = tmp_path / "report"
    rc = main(["evaluate", "--quick", "-o", str(out), "--episodes", "20",
               "--predictors", "persistence,none,oracle", "--cache-dir", cache_dir,
               "--windows", "3", "--jobs", "1", "--no-progress"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "always-land" in printed and "oracle agent" in printed
    md = (out / "decisions.md").read_text()
    assert "| current-state | none (current state) |" in md
    assert (out / "decisions" / "tradeoff.png").stat().st_size > 1000
    assert (out / "decisions" / "value_of_predictor.png").is_file()
    data = json.loads((out / "decisions" / "results.json").read_text())
    assert {r["agent"] for r in data["rows"]} >= {"always-land", "random", "oracle agent",
                                                  "threshold", "current-state"}
    assert data["settings"]["n_episodes"] == 20
    from agents.baselines import DEFAULT_DECISION_WINDOW_S

    assert data["settings"]["windows"] == sorted({3.0, DEFAULT_DECISION_WINDOW_S})
    assert "## Decision window" in md


@pytest.mark.slow
def test_sweep_and_play(tmp_path, cache_dir) -> None:
    rc = main(["sweep", "-o", str(tmp_path / "sw"), "--predictors", "none", "--values", "0,0.5",
               "--episodes", "8", "--cache-dir", cache_dir, "--jobs", "1", "--no-progress"])
    assert rc == 0
    points = json.loads((tmp_path / "sw" / "sweep.json").read_text())["points"]
    assert [p["value"] for p in points] == [0.0, 0.5]
    gif = tmp_path / "ep.gif"
    rc = main(["play", "--agent", "current-state", "--predictor", "none", "--max-frames", "3",
               "-o", str(gif), "--cache-dir", cache_dir])
    assert rc == 0 and gif.stat().st_size > 100
    frames = tmp_path / "frames"
    rc = main(["play", "--agent", "always-land", "--predictor", "none", "--max-frames", "2",
               "-o", str(frames), "--cache-dir", cache_dir])
    assert rc == 0 and len(list(frames.glob("frame_*.png"))) == 2


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["evaluate", "--episodes", "0"], "--episodes must be >= 1"),
        (["evaluate", "--predictors", "sine,crystal-ball"], "unknown predictor"),
        (["evaluate", "--margins", "0.1,abc"], "comma-separated numbers"),
        (["evaluate", "--windows", "20"], "--windows must lie in"),
        (["evaluate", "--jobs", "0"], "--jobs must be >= 1"),
        (["evaluate", "--risk-predictors", "none"], "needs DeckLanding-v0 and a forecast"),
        (["evaluate", "--risk-predictors", "sine", "--alphas", "0.1,1"],
         "--alphas must lie strictly between 0 and 1"),
        (["evaluate", "--env", "rotorcraft", "--risk-predictors", "ar"],
         "needs DeckLanding-v0"),
        (["play", "--agent", "genius"], "unknown agent"),
        (["play", "--agent", "no/such/model.zip"], "no model file"),
        (["train", "--timesteps", "0"], "--timesteps must be >= 1"),
    ],
)
def test_bad_input_is_a_clean_error(argv, message, capsys, tmp_path) -> None:
    assert main(argv + ["--cache-dir", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["sweep", "--param", "colour", "--predictors", "none"], "invalid choice: 'colour'"),
        (["train", "--algo", "a2c"], "invalid choice: 'a2c'"),
        (["play", "--predictor", "crystal-ball"],
         "argument --predictor: unknown predictor 'crystal-ball'; known:"),
    ],
)
def test_bad_choices_are_usage_errors(argv, message, capsys) -> None:
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2 and message in capsys.readouterr().err


def test_play_with_a_file_that_is_not_a_model(tmp_path, capsys) -> None:
    junk = tmp_path / "junk.zip"
    junk.write_text("not a model")
    assert main(["play", "--agent", str(junk), "-o", str(tmp_path / "x.gif")]) == 2
    assert "not a Stable-Baselines3 model" in capsys.readouterr().err


@pytest.fixture(scope="module")
def rotorcraft_cache_dir(tmp_path_factory):
    return str(tmp_path_factory.mktemp("cli-rotorcraft-cache"))


@pytest.mark.slow
def test_evaluate_rotorcraft_quick(tmp_path, rotorcraft_cache_dir, capsys) -> None:
    out = tmp_path / "report"
    rc = main(["evaluate", "--env", "rotorcraft", "--quick", "-o", str(out), "--episodes", "8",
               "--predictors", "none,oracle", "--margins", "0.1",
               "--cache-dir", rotorcraft_cache_dir,
               "--no-progress"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "always-land-now" in printed and "energy-index" in printed
    md = (out / "decisions.md").read_text()
    assert md.startswith("# Rotorcraft recovery benchmark")
    data = json.loads((out / "decisions" / "results.json").read_text())
    assert data["settings"]["env_id"] == "DeckLandingRotorcraft-v0"
    assert data["settings"]["windows"] == []
    assert {r["agent"] for r in data["rows"]} >= {"energy-index", "oracle agent", "threshold"}


@pytest.mark.slow
def test_sweep_play_and_train_rotorcraft(tmp_path, rotorcraft_cache_dir) -> None:
    rc = main(["sweep", "--env-id", "DeckLandingRotorcraft-v0", "-o", str(tmp_path / "sw"),
               "--predictors", "none", "--values", "0,0.3", "--episodes", "4",
               "--cache-dir", rotorcraft_cache_dir, "--no-progress",
               "--env-kwargs", "hover_budget_s=60"])
    assert rc == 0
    data = json.loads((tmp_path / "sw" / "sweep.json").read_text())
    assert [p["value"] for p in data["points"]] == [0.0, 0.3]
    assert data["env_kwargs"]["hover_budget_s"] == 60
    frames = tmp_path / "frames"
    rc = main(["play", "--env", "rotorcraft", "--agent", "energy-index", "--predictor", "none",
               "--max-frames", "2", "-o", str(frames), "--cache-dir", rotorcraft_cache_dir])
    assert rc == 0 and len(list(frames.glob("frame_*.png"))) == 2
    model = tmp_path / "heli.zip"
    rc = main(["train", "--env", "rotorcraft", "--algo", "ppo", "--timesteps", "64",
               "--n-envs", "1", "--predictor", "none", "--eval-freq", "0",
               "--eval-episodes", "2", "-o", str(model), "--cache-dir", rotorcraft_cache_dir,
               "--no-progress"])
    assert rc == 0
    config = json.loads(model.with_suffix(".json").read_text())
    assert config["env_id"] == "DeckLandingRotorcraft-v0"
    assert config["env_kwargs"]["split"] == "train"
    from agents.sb3 import load

    agent = load(model)  # spaces rebuilt from the rotorcraft env the config names
    assert agent.model.observation_space.shape[0] == 70


@pytest.mark.parametrize(("argv", "message"), [
    (["evaluate", "--env", "fixed-wing", "--env-id", "DeckLandingRotorcraft-v0"],
     "name different envs"),
    (["evaluate", "--env-id", "CartPole-v1"], "is not one of"),
    (["evaluate", "--env", "rotorcraft", "--windows", "3"], "--windows does not apply"),
    (["sweep", "--env", "rotorcraft", "--env-kwargs", "groove_time_s=18"],
     "unknown setting 'groove_time_s' of DeckLandingRotorcraft-v0"),
    (["sweep", "--env-kwargs", "hover_budget_s=60"],
     "unknown setting 'hover_budget_s' of DeckLanding-v0"),
    (["sweep", "--env", "rotorcraft", "--env-kwargs", "descent_rate=5"], "descent_rate"),
    (["sweep", "--env", "rotorcraft", "--param", "decision_window_s", "--values", "3",
      "--predictors", "none", "--episodes", "2"], "decision_window_s"),
])
def test_rotorcraft_command_errors(tmp_path, argv, message, capsys) -> None:
    rc = main([*argv, "-o", str(tmp_path / "x")] if argv[0] != "play" else argv)
    assert rc == 2
    assert message in capsys.readouterr().err


# -- a failed or interrupted run leaves no new empty folder ------------------------------------
def _interrupt(*args, **kwargs):
    raise KeyboardInterrupt


def _folders(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("made", ["nothing", "empty_subfolders", "a_file"])
def test_evaluate_interrupted_leaves_no_new_empty_folders(tmp_path, monkeypatch, made) -> None:
    import agents.benchmark.decisions as bench

    keep = tmp_path / "kept"  # existed before the run: never removed, even empty
    keep.mkdir()
    out = keep / "new" / "deeper" / "report"

    def run_benchmark(*args, **kwargs):  # fails after the output checks made the folders
        assert (out / "decisions").is_dir()
        if made == "empty_subfolders":
            (out / "decisions" / "figures" / "x").mkdir(parents=True)
        elif made == "a_file":
            (out / "partial.md").write_text("half")
        raise KeyboardInterrupt

    monkeypatch.setattr(bench, "run_benchmark", run_benchmark)
    rc = main(["evaluate", "--quick", "-o", str(out), "--predictors", "none", "--windows",
               "3", "--jobs", "1", "--no-progress", "--cache-dir", str(tmp_path / "cache")])
    assert rc == 130
    after = _folders(keep)
    if made == "a_file":  # a folder holding a file stays, with its parents; empty ones go
        assert after == ["new", "new/deeper", "new/deeper/report",
                         "new/deeper/report/partial.md"]
    else:
        assert after == [] and keep.is_dir()


def test_evaluate_failure_keeps_an_existing_output_folder(tmp_path, monkeypatch) -> None:
    import agents.benchmark.decisions as bench

    out = tmp_path / "report"
    out.mkdir()
    (out / "old.md").write_text("an earlier report")

    def fail(*args, **kwargs):
        raise ValueError("the run failed")

    monkeypatch.setattr(bench, "run_benchmark", fail)
    assert main(["evaluate", "--quick", "-o", str(out), "--predictors", "none", "--windows",
                 "3", "--jobs", "1", "--no-progress", "--cache-dir",
                 str(tmp_path / "cache")]) == 2
    assert _folders(out) == ["old.md"]  # its new decisions/ subfolder removed, the rest kept


@pytest.mark.parametrize("target", ["frames", "clip.gif"])
def test_play_failure_leaves_no_new_folders(tmp_path, capsys, target) -> None:
    out = tmp_path / "new" / "dir" / target
    assert main(["play", "--agent", "no/such/model.zip", "-o", str(out)]) == 2
    assert "no model file" in capsys.readouterr().err
    assert _folders(tmp_path) == []


@pytest.mark.parametrize("eval_freq", ["0", "100"])
def test_train_interrupted_leaves_no_new_folders(tmp_path, monkeypatch, eval_freq) -> None:
    import agents.sb3

    monkeypatch.setattr(agents.sb3, "train", _interrupt)
    out = tmp_path / "models" / "run" / "ppo.zip"
    rc = main(["train", "--algo", "ppo", "--timesteps", "8", "-o", str(out), "--eval-freq",
               eval_freq, "--eval-episodes", "0", "--no-progress", "--log-dir",
               str(tmp_path / "logs" / "tb")])
    assert rc == 130
    assert _folders(tmp_path) == []


def test_new_dirs_are_removed_only_when_new_and_empty(tmp_path) -> None:
    from agents.commands.decisions import _new_dirs_removed_on_error

    old = tmp_path / "old"
    old.mkdir()
    full = tmp_path / "n1" / "full"
    empty = tmp_path / "n2" / "a" / "b"
    with pytest.raises(RuntimeError), _new_dirs_removed_on_error([old, full, empty, old / "x"]):
        for d in (full, empty / "c" / "d", old / "x"):
            d.mkdir(parents=True)
        (full / "f.txt").write_text("kept")
        raise RuntimeError
    assert _folders(tmp_path) == ["n1", "n1/full", "n1/full/f.txt", "old"]
    with _new_dirs_removed_on_error([tmp_path / "ok"]):  # success: nothing removed
        (tmp_path / "ok").mkdir()
    assert (tmp_path / "ok").is_dir()


def test_the_argument_checks_at_their_edges() -> None:
    from agents.commands.decisions import _at_least, _check_windows

    _check_windows([1.0, 18.0])  # the groove's ends are allowed
    for bad in (0.99, 18.01):
        with pytest.raises(ValueError, match=r"--windows must lie in \[1, 18\] s"):
            _check_windows([5.0, bad])
    assert _at_least(1, "--episodes") == 1 and _at_least(None, "--episodes") is None
    with pytest.raises(ValueError, match="--episodes must be >= 1, got 0"):
        _at_least(0, "--episodes")
