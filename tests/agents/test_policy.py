"""The learned policy (``agents.policy``): masks, the reward as minus the cost, the residual
policy, observation statistics, selection on the validation split, and safe loading."""

from __future__ import annotations

import base64
import copy
import io
import json
import pathlib
import pickle
import zipfile

import gymnasium
import numpy as np
import pytest

import deck_env  # noqa: F401  (registers DeckLanding-v0)
from agents.base import Agent
from agents.baselines import AlwaysLand
from agents.evaluation import VALIDATION_SEEDS, Costs, evaluate, make_env, run_episode
from agents.policy import (
    ObservationView,
    ObsNormalizer,
    PolicyAgent,
    PolicyInput,
    cost_rewards,
    load_policy,
    train_policy,
)
from agents.registry import threshold_agent
from agents.sb3 import config_path


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return str(tmp_path_factory.mktemp("policy-cache"))


def _env(cache_dir, **kw):
    return gymnasium.make("DeckLanding-v0", predictor="none", cache_dir=cache_dir, **kw)


@pytest.mark.slow
def test_wave_off_is_masked_exactly_when_the_env_would_ignore_it(cache_dir) -> None:
    env = _env(cache_dir, split="validation")
    rng = np.random.default_rng(0)
    seen = {"allowed": 0, "masked": 0, "in_progress": 0}
    for seed in range(12):
        env.reset(seed=seed)
        done = False
        while not done:
            mask = env.unwrapped.action_masks()
            assert mask.dtype == bool and mask.shape == (2,) and mask[0]
            assert mask[1] == env.unwrapped.wave_off_allowed()
            ttg = env.unwrapped.snapshot().observation["time_to_go"]
            # late calls: past the ramp (ignored), wave-offs that meet the deck (in progress)
            action = int(rng.random() < (0.6 if ttg < 3.0 else 0.01))
            _, _, term, trunc, info = env.step(action)
            if action == 1:
                assert info["wave_off_ignored"] == (not mask[1])
                seen["allowed" if mask[1] else "masked"] += 1
            else:
                assert not info["wave_off_ignored"]
            seen["in_progress"] += bool(info["wave_off_in_progress"])
            done = term or trunc
    assert min(seen.values()) > 0, seen  # every case met


@pytest.mark.slow
def test_cost_rewards_make_the_return_minus_the_cost(cache_dir) -> None:
    costs = Costs(c_unsafe=7.0, c_waveoff=0.2, c_bolter=0.3, c_budget=2.0)
    env = _env(cache_dir, split="train", **cost_rewards(costs))
    agent = threshold_agent("none", margin=0.3)
    agent.bind(env)
    kinds = set()
    for seed in range(40):
        ep = run_episode(env, agent, seed)
        assert ep.total_reward == pytest.approx(-ep.cost(costs), abs=1e-12)
        kinds |= set(ep.outcomes) | ({"budget"} if ep.budget_exhausted else set())
    assert {"trap", "wave_off"} <= kinds
    with pytest.raises(ValueError, match="c_time"):
        cost_rewards(Costs(c_time=0.1))


def test_cost_rewards_mirror_every_cost_term() -> None:
    costs = Costs(c_unsafe=7.0, c_waveoff=0.2, c_bolter=0.3, c_budget=2.0)
    assert cost_rewards(costs) == {"reward_trap": 0.0, "reward_wave_off": -0.2,
                                   "reward_bolter": -0.3, "reward_unsafe": -7.0,
                                   "reward_budget_exhausted": -2.0}


def test_observation_view_selects_and_stacks(cache_dir) -> None:
    env = _env(cache_dir)
    lay = env.unwrapped.layout
    view = ObservationView(lay, ["time_to_go", "fc_z_lead"], frame_stack=3)
    n = 1 + len(lay.lead_times_s)
    assert view.size == 3 * n
    a, _ = env.reset(seed=0)
    b = env.step(0)[0]
    assert not np.array_equal(a[view.index], b[view.index])
    first = view.start(a)
    np.testing.assert_array_equal(first, np.tile(a[view.index], 3))
    second = view.push(b)
    np.testing.assert_array_equal(second[:2 * n], np.tile(a[view.index], 2))
    np.testing.assert_array_equal(second[2 * n:], b[view.index])
    box = view.space(env.observation_space)
    assert box.shape == (3 * n,) and box.contains(first)
    with pytest.raises(ValueError, match="unknown observation field"):
        ObservationView(lay, ["no_such_field"])
    with pytest.raises(ValueError, match="frame_stack"):
        ObservationView(lay, None, 0)


class _Constant(Agent):
    """A residual 'policy' that always takes the same action, through a PolicyInput."""

    def __init__(self, action: int, mode: str, masked: bool = True) -> None:
        self.action, self.mode, self.masked = action, mode, masked
        self.offers = 0

    def bind(self, env) -> None:
        self.env = env
        self.input = PolicyInput(env, base=threshold_agent("none", margin=0.1), mode=self.mode)

    def reset(self, seed=None) -> None:
        self.first = True

    def act(self, obs) -> int:
        x = self.input.observe(obs, first=self.first)
        self.first = False
        if self.mode == "commit":
            assert list(x[-2:]) == [self.input.offer, self.input.committed]
        else:
            assert x[-1] == self.input.base_action
        mask = self.input.masks(self.env.unwrapped.action_masks())
        self.offers += bool(mask[1])
        a = self.action if (mask[1] or not self.masked) else 0
        return self.input.env_action(a)


def test_residual_policy_starts_as_its_base_agent(cache_dir) -> None:
    env = _env(cache_dir, split="validation")
    base = threshold_agent("none", margin=0.1)
    base.bind(env)
    seeds = range(15)
    ref = [run_episode(env, base, s) for s in seeds]
    land = [run_episode(env, AlwaysLand(), s) for s in seeds]
    assert ref != land
    for mode in ("commit", "depart"):
        follow = _Constant(0, mode)
        follow.bind(env)
        assert [run_episode(env, follow, s) for s in seeds] == ref
    # committing at every call the base makes is landing every approach; an unmasked action 1
    # where it has no effect changes nothing
    for masked in (True, False):
        commit = _Constant(1, "commit", masked)
        commit.bind(env)
        assert [run_episode(env, commit, s) for s in seeds] == land
    assert commit.offers > 0
    made = PolicyInput(env, base=threshold_agent("none", margin=0.1), mode="depart")
    obs, _ = env.reset(seed=3)
    assert made.observe(obs, first=True).shape == (env.observation_space.shape[0] + 1,)
    assert made.env_action(1) == 1 - base.act(obs)
    with pytest.raises(ValueError, match="residual mode"):
        PolicyInput(env, base=base, mode="xor")


def test_obs_normalizer_matches_vec_normalize_and_round_trips_as_json(cache_dir) -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(make_vec_env("DeckLanding-v0", n_envs=2, seed=0,
                                     env_kwargs={"predictor": "none", "cache_dir": cache_dir}))
    venv.reset()
    for _ in range(30):
        venv.step(np.zeros(2, dtype=np.int64))
    raw = venv.get_original_obs()
    norm = ObsNormalizer.from_vec_normalize(venv)
    np.testing.assert_array_equal(norm(raw[0]), venv.normalize_obs(raw)[0].astype(np.float32))
    text = json.dumps(norm.to_dict())
    back = ObsNormalizer.from_dict(json.loads(text), raw.shape[1], "test")
    np.testing.assert_array_equal(back.mean, norm.mean)  # bit for bit through JSON
    np.testing.assert_array_equal(back.var, norm.var)
    np.testing.assert_array_equal(back(raw[1]), norm(raw[1]))
    bad = dict(norm.to_dict(), var=[-1.0] * raw.shape[1])
    with pytest.raises(ValueError, match="negative variance"):
        ObsNormalizer.from_dict(bad, raw.shape[1], "test")
    with pytest.raises(ValueError, match="list of 3 finite numbers"):
        ObsNormalizer.from_dict(norm.to_dict(), 3, "test")
    venv.close()


@pytest.fixture(scope="module")
def trained(tmp_path_factory, cache_dir):
    """A residual policy trained a few hundred steps (predictor none), saved."""
    path = tmp_path_factory.mktemp("policy") / "policy.zip"
    agent = train_policy(
        {"predictor": "none", "cache_dir": cache_dir}, total_timesteps=512, n_envs=2, seed=1,
        path=path, hyperparams={"n_steps": 128, "batch_size": 64, "n_epochs": 2},
        settings={"eval_freq": 256, "n_eval_episodes": 6, "frame_stack": 2,
                  "base": {"margin": 0.1}, "initial_action_prob": 0.3},
        progress=False)
    return agent, path


@pytest.mark.slow
def test_selection_is_made_on_the_validation_split(trained, cache_dir) -> None:
    agent, path = trained
    val = agent.config["validation"]
    assert [p["timesteps"] for p in val["curve"]] == [0, 256, 512]
    # the recorded cost of the selected checkpoint is its cost on the validation episodes
    loaded = load_policy(path)
    kw = {"predictor": "none", "cache_dir": cache_dir}
    res = evaluate(loaded, dict(kw, split="validation"), n_episodes=6, seeds=VALIDATION_SEEDS,
                   progress=False)
    assert res.summary["expected_cost"].value == pytest.approx(val["selected_expected_cost"])
    # the rule: the lowest upper 95 % bound of the validation cost (the earliest on a tie)
    uppers = [p["ci95"][1] for p in val["curve"]]
    chosen = val["curve"][uppers.index(min(uppers))]
    assert val["select"] == "upper" and val["selected_score"] == min(uppers)
    assert (chosen["timesteps"], chosen["expected_cost"]) == (val["selected_timesteps"],
                                                             val["selected_expected_cost"])


def test_sb3_train_evaluates_on_the_validation_split(monkeypatch, cache_dir, tmp_path) -> None:
    from stable_baselines3.common import callbacks

    from agents import sb3
    from agents.sb3 import eval_dir, train

    seen = []

    class Recording(callbacks.EvalCallback):
        def __init__(self, eval_env, *args, **kwargs):
            seen.append(eval_env.get_attr("config")[0].split)
            super().__init__(eval_env, *args, **kwargs)

    made = []
    real_make = sb3.make_training_env

    def recording_make(env_id, env_kwargs, n_envs, seed, **wrapper):
        made.append((env_kwargs.get("split"), n_envs, seed))
        return real_make(env_id, env_kwargs, n_envs, seed, **wrapper)

    # the evaluations' rewards set by hand (the first is the best), after the real episodes
    rewards = iter([2.0, 1.0, 3.0])
    real_evaluate = callbacks.evaluate_policy

    def evaluate_policy(*args, **kwargs):
        _, lengths = real_evaluate(*args, **kwargs)
        return [next(rewards)] * len(lengths), lengths

    monkeypatch.setattr(callbacks, "EvalCallback", Recording)
    monkeypatch.setattr(callbacks, "evaluate_policy", evaluate_policy)
    monkeypatch.setattr(sb3, "make_training_env", recording_make)
    kw = {"predictor": "none", "cache_dir": cache_dir}
    agent = train("ppo", env_kwargs=kw, total_timesteps=64, n_envs=2, seed=3, eval_freq=32,
                  n_eval_episodes=2, progress=False, path=tmp_path / "m.zip",
                  hyperparams={"n_steps": 32, "batch_size": 32, "n_epochs": 1})
    # training on the train split, the evaluation env on validation, seeded from its seeds
    assert seen == ["validation"]
    assert made == [("train", 2, 3), ("validation", 1, VALIDATION_SEEDS[0] + 3)]
    # eval_freq counts timesteps across the envs: an evaluation at 32 and at 64 timesteps
    with np.load(eval_dir(tmp_path / "m.zip") / "evaluations.npz") as npz:
        timesteps, results = npz["timesteps"].tolist(), npz["results"].mean(axis=1)
    assert timesteps == [32, 64] and results.tolist() == [2.0, 1.0]
    assert (agent.config["best_eval_mean_reward"], agent.config["last_eval_mean_reward"]) == \
        (2.0, 1.0)
    # the returned (and saved) model is the one selected at 32 timesteps, not the last one
    assert agent.config["selected_timestep"] == 32
    import torch
    from stable_baselines3 import PPO

    best = PPO.load(eval_dir(tmp_path / "m.zip") / "best_model.zip", device="cpu")
    saved = sb3.load(tmp_path / "m.zip")
    for model in (agent.model, saved.model):
        mine, theirs = model.policy.state_dict(), best.policy.state_dict()
        assert mine.keys() == theirs.keys()
        assert all(torch.equal(mine[k], theirs[k]) for k in mine)
    final = train("ppo", env_kwargs=kw, total_timesteps=64, n_envs=2, seed=3, eval_freq=0,
                  progress=False, hyperparams={"n_steps": 32, "batch_size": 32, "n_epochs": 1})
    assert final.config["selected_timestep"] is None  # no evaluation: the last model
    assert not all(torch.equal(v, best.policy.state_dict()[k])
                   for k, v in final.model.policy.state_dict().items())
    # a split the caller gives is the training envs'; the selection stays on validation
    seen.clear()
    train("ppo", env_kwargs=dict(kw, split="train"), total_timesteps=32, n_envs=1,
          eval_freq=32, n_eval_episodes=1, progress=False,
          hyperparams={"n_steps": 32, "batch_size": 32, "n_epochs": 1})
    assert seen == ["validation"]


@pytest.mark.slow
def test_saved_policy_loads_and_acts_the_same(trained, cache_dir) -> None:
    agent, path = trained
    cfg = json.loads(config_path(path).read_text())
    assert cfg["algo"] == "maskable-ppo" and cfg["reward_kwargs"]["reward_trap"] == 0.0
    assert cfg["base"] == {"agent": "threshold", "predictor": "none", "params": {"margin": 0.1},
                           "mode": "commit"}
    loaded = load_policy(path)
    kw = {"predictor": "none", "cache_dir": cache_dir}
    a = evaluate(agent, kw, n_episodes=4, progress=False)
    b = evaluate(loaded, kw, n_episodes=4, progress=False)
    c = evaluate(pickle.loads(pickle.dumps(loaded)), kw, n_episodes=4, progress=False)
    assert a.episodes == b.episodes == c.episodes
    np.testing.assert_array_equal(loaded.normalizer.mean, agent.normalizer.mean)


@pytest.mark.slow
def test_masks_change_no_outcome_in_evaluation(trained, cache_dir) -> None:
    agent, _ = trained
    unmasked = copy.copy(agent)
    unmasked.use_masks = False
    kw = {"predictor": "none", "cache_dir": cache_dir}
    a = evaluate(agent, kw, n_episodes=5, progress=False)
    b = evaluate(unmasked, kw, n_episodes=5, progress=False)
    assert a.episodes == b.episodes


def _copy_model(src: pathlib.Path, dst: pathlib.Path, *, data=None, members=None,
                config=None) -> pathlib.Path:
    with zipfile.ZipFile(src) as z:
        contents = {n: z.read(n) for n in z.namelist()}
    if data is not None:
        contents["data"] = json.dumps(data).encode()
    contents.update(members or {})
    with zipfile.ZipFile(dst, "w") as z:
        for name, blob in contents.items():
            z.writestr(name, blob)
    cfg = json.loads(config_path(src).read_text()) if config is None else config
    config_path(dst).write_text(json.dumps(cfg))
    return dst


class Touch:
    """Unpickling this creates ``path`` (a stand-in for any code a payload runs)."""

    def __init__(self, path: pathlib.Path) -> None:
        self.path = pathlib.Path(path)

    def __reduce__(self):
        return (pathlib.Path.touch, (self.path,))


def test_loading_refuses_pickles(trained, tmp_path, monkeypatch) -> None:
    _, path = trained
    marker = tmp_path / "ran"
    payload = base64.b64encode(pickle.dumps(Touch(marker))).decode()
    with zipfile.ZipFile(path) as z:
        data = json.loads(z.read("data"))
    # a pickled entry the loader has no replacement for
    evil = dict(data, extra={":type:": "<class 'object'>", ":serialized:": payload})
    with pytest.raises(ValueError, match="serialized .pickled. entries \\['extra'\\]"):
        load_policy(_copy_model(path, tmp_path / "a.zip", data=evil))
    # a pickled payload in an entry the loader replaces is never decoded
    swapped = copy.deepcopy(data)
    swapped["observation_space"][":serialized:"] = payload
    load_policy(_copy_model(path, tmp_path / "b.zip", data=swapped))
    # a VecNormalize pickle beside the weights is an unexpected member
    blob = io.BytesIO()
    pickle.dump(Touch(marker), blob)
    with pytest.raises(ValueError, match="unexpected members \\['vecnormalize.pkl'\\]"):
        load_policy(_copy_model(path, tmp_path / "c.zip",
                                members={"vecnormalize.pkl": blob.getvalue()}))
    assert not marker.exists()
    # statistics that are not plain numbers are refused
    cfg = json.loads(config_path(path).read_text())
    cfg["obs_normalization"]["mean"] = payload
    with pytest.raises(ValueError, match="obs_normalization.mean"):
        load_policy(_copy_model(path, tmp_path / "d.zip", config=cfg))
    cfg = json.loads(config_path(path).read_text())
    cfg["base"]["params"] = {"margin": "__import__('os')"}
    with pytest.raises(ValueError, match="must be a finite number"):
        load_policy(_copy_model(path, tmp_path / "e.zip", config=cfg))
    # and a genuine model loads with unpickling disabled altogether
    def refuse(*args, **kwargs):
        raise AssertionError("something was unpickled")

    monkeypatch.setattr(pickle, "loads", refuse)
    monkeypatch.setattr(pickle, "load", refuse)
    import cloudpickle

    monkeypatch.setattr(cloudpickle, "loads", refuse)
    assert isinstance(load_policy(path), PolicyAgent)


def test_the_returned_policy_is_the_selected_checkpoint_not_the_last(monkeypatch,
                                                                      cache_dir) -> None:
    """The validation costs are set by hand (the trained fixture's curve is flat): the middle
    checkpoint is the cheapest by the upper bound, tied with the last (a tie: the earlier), so
    the policy returned must hold the middle checkpoint's weights, not the last's. eval_freq does
    not divide the budget: the end of training is a checkpoint of its own."""
    import torch

    from agents import policy_training
    from agents.stats import Estimate

    uppers = iter([0.5, 0.3, 0.3])  # at 0, 384 and 512 timesteps (the end)
    weights, splits = [], []
    real_summarize, real_run = policy_training.summarize, policy_training.run_episode
    real_make_env, real_training_env = policy_training.make_env, policy_training.make_training_env

    def summarize(episodes, **kw):
        summary, details = real_summarize(episodes, **kw)
        high = next(uppers)
        summary["expected_cost"] = Estimate(high - 0.1, high - 0.2, high, len(episodes))
        return summary, details

    def run_episode(env, agent, seed, **kw):
        weights.append(copy.deepcopy(agent.model.policy.state_dict()))
        return real_run(env, agent, seed, **kw)

    def make_env(env_kwargs, *a, **kw):
        splits.append(("make_env", env_kwargs.get("split")))
        return real_make_env(env_kwargs, *a, **kw)

    def make_training_env(env_id, env_kwargs, *a, **kw):
        splits.append(("training", env_kwargs.get("split")))
        return real_training_env(env_id, env_kwargs, *a, **kw)

    for name, f in (("summarize", summarize), ("run_episode", run_episode),
                    ("make_env", make_env), ("make_training_env", make_training_env)):
        monkeypatch.setattr(policy_training, name, f)
    agent = train_policy(
        {"predictor": "none", "cache_dir": cache_dir}, total_timesteps=512, n_envs=2, seed=0,
        hyperparams={"n_steps": 128, "batch_size": 128, "n_epochs": 1, "learning_rate": 3e-3},
        settings={"eval_freq": 384, "n_eval_episodes": 1, "base": {"margin": 0.1},
                  "initial_action_prob": 0.3}, progress=False)
    val = agent.config["validation"]
    assert [p["timesteps"] for p in val["curve"]] == [0, 384, 512]
    assert [p["ci95"][1] for p in val["curve"]] == [0.5, 0.3, 0.3]
    assert (val["selected_timesteps"], val["selected_score"]) == (384, 0.3)
    assert val["selected_expected_cost"] == pytest.approx(0.2)
    # the probe and the training envs on train; the checkpoints judged on validation
    assert splits == [("make_env", "train"), ("training", "train"),
                      ("make_env", "validation")]

    def same(a, b) -> bool:
        return all(torch.equal(a[k], b[k]) for k in a)

    got = agent.model.policy.state_dict()
    assert not same(weights[1], weights[2])  # the last update came after 384 timesteps
    assert same(got, weights[1])


def test_train_policy_refuses_the_settings_it_owns(cache_dir) -> None:
    for kw in ({"split": "test"}, {"split": "train"}, {"reward_trap": 1.0}):
        with pytest.raises(ValueError, match=r"are set by train_policy \(train split for "
                                             "training, validation for selection"):
            train_policy(dict(kw, predictor="none", cache_dir=cache_dir), total_timesteps=64,
                         n_envs=1, settings={"eval_freq": 0, "n_eval_episodes": 1},
                         hyperparams={"n_steps": 64, "batch_size": 64, "n_epochs": 1},
                         progress=False)  # tiny: a mutant that accepts it fails fast


def test_rl_zoo_file_matches_the_defaults() -> None:
    from importlib import resources

    import yaml  # a dev dependency

    from agents.policy import POLICY_HYPERPARAMS, POLICY_SETTINGS

    text = resources.files("agents").joinpath("hyperparams/ppo_mask.yml").read_text()
    params = yaml.safe_load(text)["DeckLanding-v0"]
    params["policy_kwargs"] = eval(params["policy_kwargs"], {"dict": dict})  # zoo format
    normalize = eval(params.pop("normalize"))
    (wrapper,) = params.pop("env_wrapper")
    assert params == POLICY_HYPERPARAMS
    assert normalize == {"norm_obs": POLICY_SETTINGS["normalize"],
                         "norm_reward": POLICY_SETTINGS["norm_reward"]}
    kwargs = wrapper["agents.policy.PolicyObservation"]
    assert kwargs == {"predictor": POLICY_SETTINGS["predictor"], "base": POLICY_SETTINGS["base"],
                      "mode": POLICY_SETTINGS["residual"]}
    assert POLICY_SETTINGS["frame_stack"] == 1 and POLICY_SETTINGS["fields"] is None
    # the zoo's reward is minus the cost with the default costs: only reward_trap differs
    assert "reward_trap:0.0" in text
    assert {k: v for k, v in cost_rewards().items() if k != "reward_trap"} == {
        "reward_wave_off": -0.05, "reward_bolter": -0.1, "reward_unsafe": -10.0,
        "reward_budget_exhausted": -1.0}


@pytest.mark.slow
def test_cli_trains_and_the_registry_loads_a_policy(monkeypatch, tmp_path, cache_dir) -> None:
    from agents import policy
    from agents.cli import main
    from agents.registry import make_agent

    monkeypatch.setitem(policy.POLICY_SETTINGS, "n_eval_episodes", 2)
    out = tmp_path / "m" / "policy.zip"
    rc = main(["train", "--algo", "maskable-ppo", "--predictor", "none", "--timesteps", "256",
               "--n-envs", "1", "--eval-freq", "128", "--eval-episodes", "2", "--cache-dir",
               cache_dir, "--no-progress", "-o", str(out)])
    assert rc == 0
    cfg = json.loads(config_path(out).read_text())
    assert cfg["algo"] == "maskable-ppo" and cfg["validation"]["n_episodes"] == 2
    assert (tmp_path / "m" / "policy.evaluation.json").is_file()
    agent = make_agent(str(out))
    assert isinstance(agent, PolicyAgent) and agent.config == cfg


@pytest.mark.slow
def test_report_holds_the_comparison_as_data(trained, cache_dir, tmp_path) -> None:
    from agents.benchmark.decisions import add_agent, run_benchmark
    from agents.benchmark.reports import policy_comparison, write_report
    from agents.oracle import OracleAgent

    bench = run_benchmark(["none"], [0.1], windows=[5.0], n_episodes=10,
                          env_kwargs={"cache_dir": cache_dir}, progress=False)
    agent, _ = trained
    add_agent(bench, "policy", agent, "none")
    add_agent(bench, "cheap", OracleAgent(), "none")  # the true future: cheaper than thresholds
    assert [r.agent for r in bench.rows][-1] == "oracle agent"
    with pytest.raises(ValueError, match="already"):
        add_agent(bench, "policy", agent, "none")
    costs = bench.costs
    threshold = bench.predictors["none"].test_selected.episodes
    for name in ("cheap", "policy"):
        md = policy_comparison(bench, name, agent.config if name == "policy" else None)
        row = bench.row(name, "none")
        assert [e.seed for e in row.episodes] == [e.seed for e in threshold]
        d = float(np.mean([a.cost(costs) - b.cost(costs)
                           for a, b in zip(row.episodes, threshold, strict=True)]))
        got = bench.extra["policy_vs_best_threshold"]
        assert set(got) == {"policy", "threshold", "cost_difference", "ci95"}
        assert got["policy"] == name and got["cost_difference"] == pytest.approx(d)
        assert got["ci95"][0] <= d <= got["ci95"][1]
        if name == "cheap":
            assert d < 0  # negative: the policy is cheaper
        met = bench.extra["policy_verdict"]["target_met"]
        assert met == (got["ci95"][1] < 0)
        assert ("**met**" if met else "**not met**") in md
    assert "Learning curve (validation split" in md
    paths = write_report(bench, tmp_path / "rep", appendix=md)
    data = json.loads(paths["json"].read_text())
    assert data["policy_vs_best_threshold"] == bench.extra["policy_vs_best_threshold"]
    assert "policy_vs_best_threshold" not in data["extra"]
    assert paths["learning_curve"].stat().st_size > 1000


def test_a_policy_refuses_an_env_with_other_observation_settings(trained, cache_dir) -> None:
    """Same input size, other meaning: a policy trained at decision_dt=0.5 on the carrier's
    glideslope is refused by an env that steps at 0.25 s or flies another glideslope."""
    agent, _ = trained
    for setting, value in (("decision_dt", 0.25), ("glideslope_deg", 3.0)):
        env = make_env({"predictor": "none", "cache_dir": cache_dir, setting: value})
        try:
            with pytest.raises(ValueError, match=rf"observations differ.*{setting}"):
                agent.bind(env)
        finally:
            env.close()
    env = make_env({"predictor": "none", "cache_dir": cache_dir, "split": "test"})
    agent.bind(env)  # the split may differ
    env.close()
