"""agents.benchmark.policy_search and ``deck-landing tune``: the grid, the serial search's pick
(the lowest mean validation score over the seeds), its refusals, the command's output, and the
Ray Tune engine equal to the serial one on a local Ray (slow)."""

from __future__ import annotations

import json

import pytest

from agents.benchmark import policy_search
from agents.benchmark.policies import variants_for
from agents.benchmark.policy_search import (
    DEFAULT_SPACE,
    SEARCH_SPACES,
    grid_points,
    search_policy,
    search_space,
)
from deck_env import ENV_ID


class _Run:
    """What the fake train_policy returns: a config with the validation result."""

    def __init__(self, score):
        self.config = {"validation": {"selected_score": score,
                                      "selected_expected_cost": score / 2,
                                      "selected_timesteps": 64,
                                      "curve": [{"expected_cost": score / 2}]}}


def _fake(monkeypatch, score):
    """train_policy replaced: ``score(hyperparams, seed)`` is the run's validation score."""
    calls = []

    def train_policy(env_kwargs, total_timesteps=None, n_envs=None, seed=0, **kw):
        calls.append(dict(kw, env_kwargs=env_kwargs, total_timesteps=total_timesteps, seed=seed))
        return _Run(score(kw["hyperparams"], seed))

    monkeypatch.setattr(policy_search, "train_policy", train_policy)
    return calls


def test_grid_points_in_order_and_refusals():
    assert grid_points({"learning_rate": (1e-4, 1e-3), "n_steps": (64, 128, 256)}) == [
        {"learning_rate": 1e-4, "n_steps": 64}, {"learning_rate": 1e-4, "n_steps": 128},
        {"learning_rate": 1e-4, "n_steps": 256}, {"learning_rate": 1e-3, "n_steps": 64},
        {"learning_rate": 1e-3, "n_steps": 128}, {"learning_rate": 1e-3, "n_steps": 256}]
    scratch, residual = variants_for(ENV_ID, ["scratch", "residual"])
    assert search_space(scratch) == SEARCH_SPACES["scratch"]
    assert search_space(residual) == DEFAULT_SPACE
    for space, match in (({}, "at least one"), ({"n_timesteps": (1, 2)}, "unknown hyper"),
                         ({"learning_rate": ()}, "non-empty"),
                         ({"learning_rate": (1e-3, 1e-3)}, "twice")):
        with pytest.raises(ValueError, match=match):
            grid_points(space)


def test_serial_search_picks_the_lowest_mean_validation_score(monkeypatch):
    """Seed 1 alone would pick 1e-3; the mean over seeds 0 and 1 picks 3e-4."""
    table = {(1e-4, 0): 0.9, (1e-4, 1): 0.8, (3e-4, 0): 0.3, (3e-4, 1): 0.5,
             (1e-3, 0): 0.8, (1e-3, 1): 0.1}
    calls = _fake(monkeypatch, lambda hp, seed: table[(hp["learning_rate"], seed)])
    variant = variants_for(ENV_ID, ["history"])[0]
    res = search_policy(ENV_ID, {"predictor": "none"}, variant,
                        space={"learning_rate": (1e-4, 3e-4, 1e-3)}, seeds=(0, 1),
                        budget_steps=128, settings={"n_eval_episodes": 7}, progress=False)
    assert res.best == {"learning_rate": 3e-4}
    assert res.best_score == pytest.approx(0.4)
    assert [s for _, s in res.mean_scores()] == pytest.approx([0.85, 0.4, 0.45])
    assert [(t.point["learning_rate"], t.seed, t.score) for t in res.trials] == [
        (lr, s, table[(lr, s)]) for lr in (1e-4, 3e-4, 1e-3) for s in (0, 1)]
    # every run: the same budget, the point over the variant's hyperparameters, the variant's
    # settings over the shared ones, on the validation-selecting trainer
    assert {c["total_timesteps"] for c in calls} == {128}
    assert all(c["settings"] == {"n_eval_episodes": 7, "frame_stack": 4} for c in calls)
    assert [c["hyperparams"] for c in calls[::2]] == [{"learning_rate": lr}
                                                      for lr in (1e-4, 3e-4, 1e-3)]
    # a tie: the earlier point
    table[(1e-4, 0)], table[(1e-4, 1)] = 0.3, 0.5
    res = search_policy(ENV_ID, {"predictor": "none"}, variant,
                        space={"learning_rate": (1e-4, 3e-4, 1e-3)}, seeds=(0, 1),
                        budget_steps=128, progress=False)
    assert res.best == {"learning_rate": 1e-4}


def test_search_refuses_bad_input_before_training(monkeypatch):
    calls = _fake(monkeypatch, lambda hp, seed: 1.0)
    variant = variants_for(ENV_ID, ["scratch"])[0]
    for kwargs, match in (({"engine": "spark"}, "unknown engine"),
                          ({"address": "auto"}, "engine='ray'"),
                          ({"seeds": (0, 0)}, "distinct"),
                          ({"budget_steps": 0}, "budget_steps"),
                          ({"space": {"policy": ("MlpPolicy",)}}, "unknown hyper")):
        with pytest.raises(ValueError, match=match):
            search_policy(ENV_ID, {}, variant, progress=False, **kwargs)
    assert calls == []


def test_tune_command_writes_the_search(monkeypatch, tmp_path, capsys):
    from agents.cli import main

    _fake(monkeypatch, lambda hp, seed: hp["learning_rate"] * 1000 + hp["ent_coef"])
    out = tmp_path / "search"
    rc = main(["tune", "--variant", "scratch", "--space", "learning_rate=3e-4,1e-3",
               "--space", "ent_coef=0,0.01", "--seeds", "0,1", "--timesteps", "64",
               "--predictor", "none", "-o", str(out), "--no-progress"])
    assert rc == 0
    data = json.loads((out / "search.json").read_text())
    assert data["best"] == {"learning_rate": 3e-4, "ent_coef": 0}
    assert data["variant"] == "scratch" and data["engine"] == "local"
    assert len(data["trials"]) == 8 and data["seeds"] == [0, 1]
    printed = capsys.readouterr().out
    assert '{"learning_rate": 0.0003, "ent_coef": 0}  0.3000  <- selected' in printed
    for argv, match in ((["--address", "auto"], "add --engine ray"),
                        (["--space", "learning_rate=fast"], "not a number"),
                        (["--variant", "nope"], "unknown policy variant")):
        assert main(["tune", "-o", str(tmp_path / "x"), *argv]) != 0
        assert match in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_ray_search_equals_the_serial_search(rotorcraft_record):
    """2 grid points x 1 seed x 256 steps on a local Ray: the same validation scores, curves
    and pick as the serial engine (the points' curves differ, so equality is not trivial)."""
    pytest.importorskip("ray.tune")
    from agents.benchmark.ray_engine import RaySession

    records = {"train": [rotorcraft_record(seed=0)], "validation": [rotorcraft_record(seed=1)],
               "test": [rotorcraft_record(seed=2)]}
    kw = {"records": records, "use_cache": False, "history_s": 50.0, "predictor": "none",
          "progress": False}
    variant = variants_for(ENV_ID, ["scratch"])[0]
    args = dict(space={"learning_rate": (1e-3, 3e-2)}, seeds=(0,), budget_steps=256, n_envs=1,
                settings={"eval_freq": 128, "n_eval_episodes": 6, "initial_action_prob": 0.5,
                          "select": "mean"}, progress=False)
    hyper = {"n_steps": 64, "batch_size": 64, "n_epochs": 4}
    variant = type(variant)(variant.name, variant.description, settings=variant.settings,
                            hyperparams=hyper)
    serial = search_policy(ENV_ID, kw, variant, **args)
    with RaySession(num_cpus=2):
        on_ray = search_policy(ENV_ID, kw, variant, engine="ray", **args)
    key = [(t.point, t.seed, t.score, t.expected_cost, t.selected_timesteps, t.curve)
           for t in serial.trials]
    assert key == [(t.point, t.seed, t.score, t.expected_cost, t.selected_timesteps, t.curve)
                   for t in on_ray.trials]
    assert serial.best == on_ray.best and on_ray.engine == "ray"
    assert serial.trials[0].curve != serial.trials[1].curve
