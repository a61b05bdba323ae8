"""Loading a model zip never runs code from it; genuine models load and act as before saving.

A malicious zip here carries a pickle payload whose ``__reduce__`` would create a marker file.
Each attack test also shows the payload is live: Stable-Baselines3's own ``PPO.load`` (or torch
without ``weights_only``) on the same file does create the marker.
"""

from __future__ import annotations

import base64
import io
import json
import logging
import pathlib
import pickle
import sys
import warnings
import zipfile

import numpy as np
import pytest

from agents.sb3 import config_path, load, train
from agents.sb3_zip import MAX_JSON_DEPTH, SUPPLIED, build_model, read_config, read_model_zip


class Touch:
    """Unpickling this creates the file ``path`` (a stand-in for any code a payload runs)."""

    def __init__(self, path: pathlib.Path) -> None:
        self.path = pathlib.Path(path)

    def __reduce__(self):
        return (pathlib.Path.touch, (self.path,))


def _payload(marker: pathlib.Path) -> str:
    return base64.b64encode(pickle.dumps(Touch(marker))).decode()


def _rewrite(src: pathlib.Path, dst: pathlib.Path, *, data=None, members=None) -> pathlib.Path:
    """Copy the model ``src`` (zip and config) to ``dst`` with a new ``data`` and/or members."""
    with zipfile.ZipFile(src) as z:
        contents = {n: z.read(n) for n in z.namelist()}
    if data is not None:
        contents["data"] = json.dumps(data).encode()
    contents.update(members or {})
    with zipfile.ZipFile(dst, "w") as z:
        for name, blob in contents.items():
            z.writestr(name, blob)
    config_path(dst).write_text(config_path(src).read_text())
    return dst


def _data(path: pathlib.Path) -> dict:
    with zipfile.ZipFile(path) as z:
        return json.loads(z.read("data"))


def _evil_model(src: pathlib.Path, tmp_path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    """``tmp_path / "evil.zip"``, a copy of ``src`` whose data holds an unknown pickled entry
    ``"evil"``, and the file that unpickling it would create."""
    marker = tmp_path / "pwned"
    data = _data(src)
    data["evil"] = {":type:": "<class 'builtins.object'>", ":serialized:": _payload(marker)}
    return _rewrite(src, tmp_path / "evil.zip", data=data), marker


OBS = np.random.default_rng(7).normal(scale=[1.0, 1.0, 0.2, 1.0], size=(200, 4)).astype(np.float32)


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """A genuine PPO and DQN trained a few hundred steps on CartPole-v1, saved with configs."""
    out = {}
    for algo in ("ppo", "dqn"):
        path = tmp_path_factory.mktemp(algo) / f"{algo}.zip"
        agent = train(algo, env_id="CartPole-v1", total_timesteps=512, n_envs=1, seed=3,
                      path=path, eval_freq=0, progress=False)
        out[algo] = (agent, path)
    return out


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_genuine_model_acts_the_same_after_loading(models, algo) -> None:
    import torch

    agent, path = models[algo]
    loaded = load(path)
    assert loaded.config == agent.config == json.loads(config_path(path).read_text())
    before = agent.model.policy.state_dict()
    after = loaded.model.policy.state_dict()
    assert before.keys() == after.keys()
    assert all(torch.equal(before[k], after[k]) for k in before)
    actions = [agent.act(o) for o in OBS]
    assert len(set(actions)) == 2, "the fixed observations should exercise both actions"
    assert [loaded.act(o) for o in OBS] == actions
    # Every serialized entry of the zip was supplied, none unpickled.
    serialized = read_model_zip(path.read_bytes(), "m").serialized
    assert serialized and set(serialized) <= set(SUPPLIED)
    assert loaded.model.observation_space == agent.model.observation_space
    assert loaded.model.action_space == agent.model.action_space
    assert type(loaded.model.policy) is type(agent.model.policy)
    assert loaded.model.lr_schedule(0.5) == agent.model.lr_schedule(0.5)
    if algo == "ppo":
        assert loaded.model.clip_range(0.3) == agent.model.clip_range(0.3) == 0.2
    else:
        assert loaded.model.train_freq == agent.model.train_freq
        assert loaded.model.exploration_schedule(0.5) == agent.model.exploration_schedule(0.5)


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_pickled_agent_goes_through_the_safe_loader(models, algo) -> None:
    agent, path = models[algo]
    copy = pickle.loads(pickle.dumps(load(path)))
    assert [copy.act(o) for o in OBS] == [agent.act(o) for o in OBS]
    assert copy.config == agent.config


def test_unknown_serialized_entry_is_refused_and_not_run(models, tmp_path) -> None:
    from stable_baselines3 import PPO

    _, src = models["ppo"]
    bad, marker = _evil_model(src, tmp_path)
    with pytest.raises(ValueError, match=r"evil\.zip.*serialized.*\['evil'\]"):
        load(bad)
    assert not marker.exists()
    with pytest.raises(ValueError, match="evil"):  # the agent transport checks the same way
        build_model(read_model_zip(bad.read_bytes(), "state"), PPO, {})
    assert not marker.exists()
    PPO.load(bad, device="cpu")  # control: SB3's own loader runs the payload
    assert marker.exists()


@pytest.mark.parametrize("entry", [
    lambda payload: {":serialized:": payload},  # no ":type:" marker at all
    lambda payload: {":serialized:": payload, ":type:": None},
    lambda payload: {"x": 1, ":serialized:": payload},
])
def test_a_serialized_entry_without_its_type_marker_is_still_seen(models, tmp_path,
                                                                  entry) -> None:
    from stable_baselines3 import PPO

    _, src = models["ppo"]
    marker = tmp_path / "pwned"
    data = _data(src)
    data["evil"] = entry(_payload(marker))
    bad = _rewrite(src, tmp_path / "untyped.zip", data=data)
    with pytest.raises(ValueError, match=r"untyped\.zip.*serialized.*\['evil'\]"):
        load(bad)
    assert not marker.exists()
    PPO.load(bad, device="cpu")  # control: SB3's own loader runs an untyped payload too
    assert marker.exists()


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_payload_in_any_known_entry_is_never_run(models, algo, tmp_path) -> None:
    """The payload replaces each serialized entry in turn (recorded type kept, so the file looks
    genuine): load supplies its own object, the model acts as the genuine one, no marker."""
    from stable_baselines3 import DQN, PPO

    agent, src = models[algo]
    genuine = _data(src)
    serialized = sorted(k for k, v in genuine.items()
                        if isinstance(v, dict) and ":serialized:" in v)
    assert {"observation_space", "action_space", "policy_class", "lr_schedule"} <= set(serialized)
    for key in serialized:
        marker = tmp_path / f"pwned-{key}"
        data = json.loads(json.dumps(genuine))
        data[key][":serialized:"] = _payload(marker)
        bad = _rewrite(src, tmp_path / f"{key}.zip", data=data)
        loaded = load(bad)
        assert not marker.exists(), key
        assert [loaded.act(o) for o in OBS[:50]] == [agent.act(o) for o in OBS[:50]], key
        copy = pickle.loads(pickle.dumps(loaded))  # re-saved and rebuilt: still no payload
        assert not marker.exists(), key
        assert copy.act(OBS[0]) == agent.act(OBS[0])
        try:  # control: SB3's own loader runs it (and may fail afterwards)
            {"ppo": PPO, "dqn": DQN}[algo].load(bad, device="cpu")
        except Exception:
            pass
        assert marker.exists(), key


def test_entry_recorded_with_another_type_is_refused(models, tmp_path) -> None:
    _, src = models["ppo"]
    marker = tmp_path / "pwned"
    data = _data(src)
    data["lr_schedule"] = {":type:": "<class 'test_sb3_safe_load.Touch'>",
                           ":serialized:": _payload(marker)}
    with pytest.raises(ValueError, match=r"'lr_schedule' is recorded as .*Touch"):
        load(_rewrite(src, tmp_path / "typed.zip", data=data))
    assert not marker.exists()


def test_a_zip_holding_a_member_twice_is_refused(models, tmp_path) -> None:
    # which copy SB3 would read is the zip library's choice: a genuine one next to a crafted one
    _, src = models["ppo"]
    bad = tmp_path / "twice.zip"
    with zipfile.ZipFile(src) as z, zipfile.ZipFile(bad, "w") as out, warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # zipfile warns of the duplicate name
        for name in z.namelist():
            out.writestr(name, z.read(name))
        out.writestr("data", z.read("data"))
    config_path(bad).write_text(config_path(src).read_text())
    with pytest.raises(ValueError, match=r"twice\.zip: the zip holds duplicate members "
                                         r"\['data'\]"):
        load(bad)


@pytest.mark.parametrize("key", ["__class__", "__dict__"])
def test_a_dunder_data_entry_is_refused(models, tmp_path, key) -> None:
    _, src = models["ppo"]
    data = _data(src)
    data[key] = {}
    with pytest.raises(ValueError, match=rf"entries \['{key}'\] that Stable-Baselines3 never"):
        load(_rewrite(src, tmp_path / "dunder.zip", data=data))


def test_a_buffer_class_from_another_module_is_refused(models, tmp_path) -> None:
    _, src = models["ppo"]
    data = _data(src)
    assert "rollout_buffer_class" in data
    data["rollout_buffer_class"]["__module__"] = "evil.buffers"
    with pytest.raises(ValueError, match=r"its rollout_buffer_class comes from 'evil.buffers'"):
        load(_rewrite(src, tmp_path / "buffer.zip", data=data))


def test_unexpected_zip_member_is_refused(models, tmp_path) -> None:
    _, src = models["ppo"]
    bad = _rewrite(src, tmp_path / "extra.zip",
                   members={"payload.pkl": pickle.dumps(Touch(tmp_path / "pwned"))})
    with pytest.raises(ValueError, match=r"unexpected members \['payload.pkl'\]"):
        load(bad)
    assert not (tmp_path / "pwned").exists()


def test_data_entry_sb3_never_saves_is_refused(models, tmp_path) -> None:
    _, src = models["ppo"]
    data = _data(src)
    data["device"] = "cuda"
    with pytest.raises(ValueError, match=r"entries \['device'\] that Stable-Baselines3 never"):
        load(_rewrite(src, tmp_path / "device.zip", data=data))


@pytest.mark.parametrize("member", ["policy.pth", "policy.optimizer.pth", "pytorch_variables.pth"])
def test_torch_member_with_pickled_code_is_refused(models, member, tmp_path) -> None:
    import torch

    _, src = models["ppo"]
    marker = tmp_path / "pwned"
    buf = io.BytesIO()
    torch.save({"weights": Touch(marker)}, buf)
    bad = _rewrite(src, tmp_path / "torch.zip", members={member: buf.getvalue()})
    with pytest.raises(ValueError, match=rf"member '{member}' is not a weights-only torch file"):
        load(bad)
    assert not marker.exists()
    torch.load(io.BytesIO(buf.getvalue()), weights_only=False)  # control: the payload is live
    assert marker.exists()


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
@pytest.mark.parametrize("key,value", [("predict", 5), ("learn", None), ("save", "x"),
                                       ("logger", {}), ("set_env", [1])])
def test_data_entry_shadowing_a_method_is_refused_at_load(models, tmp_path, algo, key,
                                                          value) -> None:
    # SB3 copies data onto the model's __dict__: "predict": 5 loaded, then act() failed
    _, src = models[algo]
    data = _data(src)
    data[key] = value
    bad = _rewrite(src, tmp_path / "shadow.zip", data=data)
    with pytest.raises(ValueError, match=rf"shadow\.zip: its data holds entries \['{key}'\] "
                                         r"named like methods or properties"):
        load(bad)


def _deep(n: int) -> str:
    return "[" * n + "]" * n


@pytest.mark.parametrize("depth", [MAX_JSON_DEPTH + 1, 5000, 200_000])
def test_deeply_nested_json_is_a_clear_error_naming_file_and_member(tmp_path, depth) -> None:
    # json.loads raised RecursionError (not a ValueError) on thousands of levels
    blob = io.BytesIO()
    with zipfile.ZipFile(blob, "w") as z:
        z.writestr("data", '{"policy_class": {"x": ' + _deep(depth) + "}}")
        z.writestr("policy.pth", b"")
    with pytest.raises(ValueError, match=r"model deep\.zip: its 'data' member nests lists or "
                                         r"objects more than 64 levels"):
        read_model_zip(blob.getvalue(), "model deep.zip")
    cfg = tmp_path / "deep.json"
    cfg.write_text('{"algo": "ppo", "hyperparams": {"policy_kwargs": ' + _deep(depth) + "}}")
    with pytest.raises(ValueError, match=r"model config .*deep\.json nests lists or objects "
                                         r"more than 64 levels"):
        read_config(cfg)


def test_json_nested_to_the_limit_still_reads(tmp_path) -> None:
    cfg = tmp_path / "ok.json"
    cfg.write_text('{"algo": "ppo", "x": ' + _deep(MAX_JSON_DEPTH - 1) + "}")
    assert read_config(cfg)["algo"] == "ppo"


def test_deeply_nested_model_config_is_refused_by_load(models, tmp_path) -> None:
    dst = _with_config(models, tmp_path, text='{"algo": "ppo", "x": ' + _deep(10_000) + "}")
    with pytest.raises(ValueError, match=r"m\.json nests lists or objects more than 64"):
        load(dst)


def test_not_a_model(tmp_path) -> None:
    junk = tmp_path / "junk.zip"
    with zipfile.ZipFile(junk, "w") as z:
        z.writestr("data", "{}")
        z.writestr("policy.pth", b"")
    with pytest.raises(ValueError, match=r"junk\.zip is not a Stable-Baselines3 model .*"
                                         r"policy_class"):
        load(junk)


# -- the config beside the model --------------------------------------------------------------


def _with_config(models, tmp_path, edit=None, text=None) -> pathlib.Path:
    """A copy of the PPO model whose config is edited by ``edit(cfg)`` or replaced by ``text``."""
    _, src = models["ppo"]
    dst = _rewrite(src, tmp_path / "m.zip")
    cfg = json.loads(config_path(src).read_text())
    if edit is not None:
        edit(cfg)
    config_path(dst).write_text(json.dumps(cfg) if text is None else text)
    return dst


def test_missing_config_is_a_clear_error(models, tmp_path) -> None:
    dst = _with_config(models, tmp_path)
    config_path(dst).unlink()
    with pytest.raises(ValueError, match=r"m\.zip: its config .*m\.json is missing.*'env_id'"):
        load(dst)


def test_malformed_config_is_a_clear_error(models, tmp_path) -> None:
    dst = _with_config(models, tmp_path, text='{"algo": "ppo",')
    with pytest.raises(ValueError, match=r"m\.json is not valid JSON"):
        load(dst)
    config_path(dst).write_text("[1, 2]")
    with pytest.raises(ValueError, match=r"m\.json: expected a JSON object"):
        load(dst)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("algo", 5, r"field 'algo' must be a string"),
        ("algo", "a2c", r"field 'algo' is 'a2c'"),
        ("env_kwargs", "none", r"field 'env_kwargs' must be an object"),
        ("hyperparams", [1], r"field 'hyperparams' must be an object"),
        ("total_timesteps", "512", r"field 'total_timesteps' must be an integer"),
        ("policy", "CnnPolicyX", r"field 'policy' is 'CnnPolicyX'"),
        ("env_id", "os:system", r"field 'env_id' is 'os:system', not a registered"),
        ("env_id", "NoSuchEnv-v0", r"field 'env_id' is 'NoSuchEnv-v0', not a registered"),
    ],
)
def test_config_field_of_wrong_type_names_the_field(models, tmp_path, field, value,
                                                     message) -> None:
    dst = _with_config(models, tmp_path, lambda cfg: cfg.__setitem__(field, value))
    with pytest.raises(ValueError, match=r"m\.json: " + message):
        load(dst)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("clip_range", "0.2", r"field 'hyperparams.clip_range' must be a finite number"),
        ("clip_range", None, r"field 'hyperparams.clip_range' must be a finite number"),
        ("clip_range", "delete", r"field 'hyperparams.clip_range' is missing"),
    ],
)
def test_hyperparameter_of_wrong_type_names_the_field(models, tmp_path, field, value,
                                                      message) -> None:
    def edit(cfg):
        if value == "delete":
            del cfg["hyperparams"][field]
        else:
            cfg["hyperparams"][field] = value

    with pytest.raises(ValueError, match=r"m\.json: " + message):
        load(_with_config(models, tmp_path, edit))


def test_missing_field_is_named(models, tmp_path) -> None:
    with pytest.raises(ValueError, match=r"m\.json: field 'env_id' is missing"):
        load(_with_config(models, tmp_path, lambda cfg: cfg.pop("env_id")))


def test_config_of_another_model_is_refused(models, tmp_path) -> None:
    with pytest.raises(ValueError, match=r"m\.zip: its observation_space does not match .*"
                                         r"shape \[4\] != \[29\]"):
        load(_with_config(models, tmp_path, lambda cfg: cfg.update(
            env_id="DeckLanding-v0", env_kwargs={"predictor": "none"})))
    with pytest.raises(ValueError, match=r"policy class comes from "
                                         r"'stable_baselines3.common.policies'.*DQN"):
        load(_with_config(models, tmp_path, lambda cfg: cfg.update(algo="dqn")))


# -- training: progress, atomic writes ----------------------------------------------------------


@pytest.mark.slow
def test_off_a_terminal_training_logs_one_line_per_evaluation(tmp_path, caplog) -> None:
    with caplog.at_level(logging.INFO, logger="agents.sb3"):
        train("ppo", env_id="CartPole-v1", total_timesteps=256, n_envs=1, path=None,
              eval_freq=64, n_eval_episodes=1, progress=True)
    lines = [r.getMessage() for r in caplog.records if r.name == "agents.sb3"]
    assert [int(m.split()[2]) for m in lines] == [64, 128, 192, 256]
    assert all("mean reward" in m for m in lines)
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="agents.sb3"):
        train("ppo", env_id="CartPole-v1", total_timesteps=128, n_envs=1, eval_freq=64,
              n_eval_episodes=1, progress=False)
    assert not [r for r in caplog.records if r.name == "agents.sb3"]


class _Terminal(io.TextIOBase):
    """A stderr that says it is a terminal."""

    def __init__(self, inner) -> None:
        self.inner = inner

    def isatty(self) -> bool:
        return True

    def write(self, text: str) -> int:
        return self.inner.write(text)

    def flush(self) -> None:
        self.inner.flush()


def test_on_a_terminal_training_uses_sb3s_progress_bar(monkeypatch, caplog) -> None:
    from stable_baselines3 import PPO

    seen = {}
    learn = PPO.learn

    def spy(self, *args, **kwargs):
        seen["progress_bar"] = kwargs.get("progress_bar")
        return learn(self, *args, **kwargs)

    monkeypatch.setattr(PPO, "learn", spy)
    monkeypatch.setattr(sys, "stderr", _Terminal(sys.stderr))
    with caplog.at_level(logging.INFO, logger="agents.sb3"):
        train("ppo", env_id="CartPole-v1", total_timesteps=64, n_envs=1, eval_freq=32,
              n_eval_episodes=1, progress=True)
    assert seen == {"progress_bar": True}
    assert not [r for r in caplog.records if r.name == "agents.sb3"]  # the bar, not log lines


def test_saving_is_atomic_and_checked_first(tmp_path) -> None:
    path = tmp_path / "out" / "m.zip"
    path.parent.mkdir()
    path.write_bytes(b"old")
    train("dqn", env_id="CartPole-v1", total_timesteps=64, n_envs=1, path=path, eval_freq=0,
          progress=False)
    assert sorted(p.name for p in path.parent.iterdir()) == ["m.json", "m.zip"]  # no temp files
    assert load(path).config["versions"]["python"]
    (tmp_path / "dir.json").mkdir()
    with pytest.raises(ValueError, match=r"dir\.json is a directory"):
        train("dqn", env_id="CartPole-v1", total_timesteps=10**9, path=tmp_path / "dir.zip",
              progress=False)


def _cartpole_ignoring_kwargs(**kwargs):
    from gymnasium.envs.classic_control import CartPoleEnv

    return CartPoleEnv()


def test_env_kwargs_that_are_not_data_are_listed_not_dropped(tmp_path) -> None:
    import gymnasium

    env_id = "SB3SafeLoadTest-v0"
    if env_id not in gymnasium.registry:
        gymnasium.register(env_id, entry_point=_cartpole_ignoring_kwargs, max_episode_steps=200)
    thing = object()
    path = tmp_path / "m.zip"
    agent = train("dqn", env_id=env_id, env_kwargs={"thing": thing, "where": tmp_path / "w",
                                                   "n": np.int64(3)},
                  total_timesteps=64, n_envs=1, path=path, eval_freq=0, progress=False)
    saved = json.loads(config_path(path).read_text())
    assert saved["env_kwargs"] == {"n": 3}
    # a path is data, but a model's config names no files (check_config_settings refuses them)
    assert saved["env_kwargs_not_saved"] == {"thing": repr(thing), "where": repr(tmp_path / "w")}
    assert load(path).act(OBS[0]) == agent.act(OBS[0])  # spaces rebuilt without "thing"


def test_agent_state_never_unpickles_its_zip(models, tmp_path) -> None:
    """The worker transport rebuilds through the same loader: a payload in the carried zip is
    not run (the serialized entries come from the carried objects)."""
    from agents.sb3 import SB3Agent

    agent, _ = models["ppo"]
    state = agent.__getstate__()
    algo, blob, supplies = state["model"]
    marker = tmp_path / "pwned"
    with zipfile.ZipFile(io.BytesIO(blob)) as z:
        contents = {n: z.read(n) for n in z.namelist()}
    data = json.loads(contents["data"])
    data["observation_space"][":serialized:"] = _payload(marker)
    contents["data"] = json.dumps(data).encode()
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        for name, member in contents.items():
            z.writestr(name, member)
    state["model"] = (algo, buf.getvalue(), supplies)
    rebuilt = SB3Agent.__new__(SB3Agent)
    rebuilt.__setstate__(state)
    assert not marker.exists()
    assert [rebuilt.act(o) for o in OBS] == [agent.act(o) for o in OBS]


@pytest.mark.slow
def test_loaded_deck_landing_model_evaluates_the_same_in_workers(tmp_path) -> None:
    from agents import evaluate

    kw = {"predictor": "none", "cache_dir": str(tmp_path / "cache")}
    path = tmp_path / "ppo.zip"
    train("ppo", env_kwargs=kw, total_timesteps=256, n_envs=1, path=path, eval_freq=0,
          progress=False)
    agent = load(path)
    one = evaluate(agent, kw, n_episodes=4, progress=False)
    two = evaluate(agent, kw, n_episodes=4, n_jobs=2, progress=False)
    def rows(result):
        return [(e.seed, e.outcomes, e.n_steps, e.total_reward) for e in result.episodes]

    assert rows(one) == rows(two) and len(rows(one)) == 4


def test_cli_play_refuses_a_malicious_model(models, tmp_path, capsys) -> None:
    from agents.cli import main

    _, src = models["ppo"]
    bad, marker = _evil_model(src, tmp_path)
    assert main(["play", "--agent", str(bad), "-o", str(tmp_path / "e.gif")]) == 2
    err = capsys.readouterr().err
    assert "evil.zip: its data holds serialized (pickled) entries ['evil']" in err
    assert not marker.exists() and not (tmp_path / "e.gif").exists()


@pytest.mark.hardening
@pytest.mark.parametrize("env_kwargs, field", [
    ({"records": ["/etc/passwd"]}, "env_kwargs.records"),
    ({"records": {"test": ["passwd.csv"]}}, "env_kwargs.records"),  # a bare file name too
    ({"cache_dir": "here"}, "env_kwargs.cache_dir"),
    ({"cache_dir": "/tmp/elsewhere"}, "env_kwargs.cache_dir"),
    ({"conditions": ["moderate", "../../etc/passwd"]}, "env_kwargs.conditions"),
    ({"hull": "C:\\\\Windows\\\\x"}, "env_kwargs.hull"),
    ({"predictor": "os:system"}, "env_kwargs.predictor"),
])
def test_a_model_config_naming_files_or_code_is_refused(tmp_path, env_kwargs, field) -> None:
    from agents.sb3_zip import read_config

    cfg = tmp_path / "m.json"
    cfg.write_text(json.dumps({"algo": "ppo", "env_id": "DeckLanding-v0",
                               "env_kwargs": env_kwargs}))
    with pytest.raises(ValueError, match=f"field '{field}'") as err:
        read_config(cfg)
    assert "root:" not in str(err.value) and "passwd" not in str(err.value)  # nothing quoted


def test_training_config_keeps_files_and_plugins_out_of_the_saved_settings() -> None:
    from agents.sb3 import training_config

    cfg = training_config("ppo", "DeckLanding-v0",
                          {"records": ["a/b.csv"], "cache_dir": "/c", "predictor": "m:P",
                           "split": "train", "decision_dt": 0.5},
                          total=1, n_envs=1, seed=0, policy="MlpPolicy", params={},
                          torch_threads=1, wall=1.0)
    assert cfg["env_kwargs"] == {"split": "train", "decision_dt": 0.5}
    assert set(cfg["env_kwargs_not_saved"]) == {"records", "cache_dir", "predictor"}


# -- a plain SB3 / rl-zoo3 zip: no project config, the env given to load ----------------------


def _plain(src: pathlib.Path, dst: pathlib.Path, *, data=None) -> pathlib.Path:
    """A copy of the model ``src`` without its config (as ``model.save()`` writes it), with a
    new ``data`` if given."""
    _rewrite(src, dst, data=data)
    config_path(dst).unlink()
    return dst


@pytest.mark.parametrize("algo", ["ppo", "dqn"])
def test_plain_zip_loads_with_env_id_and_acts_the_same(models, algo, tmp_path) -> None:
    agent, src = models[algo]
    plain = _plain(src, tmp_path / "plain.zip")
    loaded = load(plain, env_id="CartPole-v1")  # algorithm inferred from the policy class
    assert loaded.config["algo"] == algo and loaded.config["env_id"] == "CartPole-v1"
    assert loaded.config["env_kwargs"] == {}
    assert [loaded.act(o) for o in OBS] == [agent.act(o) for o in OBS]
    assert type(loaded.model) is type(agent.model)
    assert type(loaded.model.policy) is type(agent.model.policy)
    assert loaded.model.lr_schedule(0.5) == agent.model.lr_schedule(0.5)  # the zip's value
    assert "the zip's plain value" in loaded.config["supplied"]["lr_schedule"]
    if algo == "ppo":
        assert loaded.model.clip_range(0.3) == 0.2
    else:
        assert loaded.model.exploration_schedule(0.5) == agent.model.exploration_schedule(0.5)
    copy = pickle.loads(pickle.dumps(loaded))  # to the harness's workers and back
    assert [copy.act(o) for o in OBS[:50]] == [agent.act(o) for o in OBS[:50]]
    assert load(plain, env_id="CartPole-v1", algo=algo.upper()).act(OBS[0]) == agent.act(OBS[0])


def test_plain_zip_without_env_id_asks_for_it(models, tmp_path) -> None:
    plain = _plain(models["ppo"][1], tmp_path / "plain.zip")
    with pytest.raises(ValueError, match=r"plain\.zip: its config .*plain\.json is missing; "
                                         r"for a plain SB3 or rl-zoo3 zip pass env_id="):
        load(plain)


@pytest.mark.hardening
@pytest.mark.parametrize("algo", ["ppo", "dqn"])
@pytest.mark.slow
def test_plain_zip_payload_in_any_entry_is_never_run(models, algo, tmp_path) -> None:
    """A plain zip whose serialized entries (``observation_space`` first) each hold a payload
    that creates a file when unpickled: replaced from the env, the file never created (SB3's
    own loader creates it)."""
    from stable_baselines3 import DQN, PPO

    agent, src = models[algo]
    genuine = _data(src)
    serialized = sorted((k for k, v in genuine.items()
                         if isinstance(v, dict) and ":serialized:" in v),
                        key=lambda k: k != "observation_space")
    assert serialized[0] == "observation_space"
    for key in serialized:
        marker = tmp_path / f"pwned-{key}"
        data = json.loads(json.dumps(genuine))
        data[key][":serialized:"] = _payload(marker)
        bad = _plain(src, tmp_path / f"{key}.zip", data=data)
        loaded = load(bad, env_id="CartPole-v1")
        assert not marker.exists(), key
        assert [loaded.act(o) for o in OBS[:50]] == [agent.act(o) for o in OBS[:50]], key
        pickle.loads(pickle.dumps(loaded))
        assert not marker.exists(), key
        try:  # control: SB3's own loader runs it
            {"ppo": PPO, "dqn": DQN}[algo].load(bad, device="cpu")
        except Exception:
            pass
        assert marker.exists(), key


@pytest.mark.hardening
def test_plain_zip_with_an_unknown_or_mistyped_entry_is_refused(models, tmp_path) -> None:
    _, src = models["ppo"]
    marker = tmp_path / "pwned"
    data = _data(src)
    data["evil"] = {":type:": "<class 'builtins.object'>", ":serialized:": _payload(marker)}
    with pytest.raises(ValueError, match=r"evil\.zip.*serialized.*\['evil'\]"):
        load(_plain(src, tmp_path / "evil.zip", data=data), env_id="CartPole-v1")
    data = _data(src)
    data["lr_schedule"] = {":type:": "<class 'test_sb3_safe_load.Touch'>",
                           ":serialized:": _payload(marker)}
    with pytest.raises(ValueError, match=r"'lr_schedule' is recorded as .*Touch"):
        load(_plain(src, tmp_path / "typed.zip", data=data), env_id="CartPole-v1")
    assert not marker.exists()


def test_plain_zip_schedules_are_the_zips_plain_values_or_constants(models, tmp_path) -> None:
    """rl-zoo3 records the learning rate as a ``ConstantSchedule`` (plain ``val``) and a linear
    schedule by its ``initial_value``; a schedule recorded only pickled becomes SB3's default."""
    agent, src = models["ppo"]
    marker = tmp_path / "pwned"
    data = _data(src)
    data["learning_rate"] = {":type:": "<class 'stable_baselines3.common.utils.ConstantSchedule'>",
                             ":serialized:": _payload(marker), "val": 0.001}
    data["lr_schedule"] = {":type:": "<class 'stable_baselines3.common.utils.FloatSchedule'>",
                           ":serialized:": _payload(marker)}  # no plain value: the rate's
    data["clip_range"] = {":type:": "<class 'rl_zoo3.utils.SimpleLinearSchedule'>",
                          ":serialized:": _payload(marker), "initial_value": 0.3}
    loaded = load(_plain(src, tmp_path / "zoo.zip", data=data), env_id="CartPole-v1")
    assert not marker.exists()
    assert loaded.model.learning_rate == 0.001 and loaded.model.lr_schedule(0.2) == 0.001
    assert loaded.model.clip_range(0.2) == 0.3
    assert [loaded.act(o) for o in OBS[:50]] == [agent.act(o) for o in OBS[:50]]
    data = _data(src)
    del data["learning_rate"]
    data["lr_schedule"] = {":type:": "<class 'function'>", ":serialized:": _payload(marker)}
    loaded = load(_plain(src, tmp_path / "f.zip", data=data), env_id="CartPole-v1")
    assert loaded.model.lr_schedule(0.2) == 3e-4 and not marker.exists()
    assert "SB3's default" in loaded.config["supplied"]["lr_schedule"]


@pytest.mark.parametrize(("module", "message"), [
    ("somewhere.else", r"cannot tell its algorithm .*somewhere\.else.*pass algo="),
    ("sb3_contrib.common.maskable.policies", r"its algorithm is 'ppo_mask' \(inferred\); this "
                                             "loader supports ppo, dqn"),
])
def test_plain_zip_of_an_unknown_algorithm_asks_for_algo(models, tmp_path, module,
                                                         message) -> None:
    _, src = models["ppo"]
    data = _data(src)
    data["policy_class"]["__module__"] = module
    bad = _plain(src, tmp_path / "odd.zip", data=data)
    with pytest.raises(ValueError, match=message):
        load(bad, env_id="CartPole-v1")
    with pytest.raises(ValueError, match=rf"policy class {module}\.ActorCriticPolicy is none of "
                                         "PPO's policies"):
        load(bad, env_id="CartPole-v1", algo="ppo")  # the zip's class must be the algorithm's
    with pytest.raises(ValueError, match="its algorithm is 'a2c'; this loader supports ppo, dqn"):
        load(_plain(src, tmp_path / "p.zip"), env_id="CartPole-v1", algo="a2c")


def test_ppo_zip_given_as_dqn_is_refused(models, tmp_path) -> None:
    plain = _plain(models["ppo"][1], tmp_path / "plain.zip")
    with pytest.raises(ValueError, match=r"ActorCriticPolicy is none of DQN's policies"):
        load(plain, env_id="CartPole-v1", algo="dqn")


def test_plain_zip_of_another_env_is_refused(models, tmp_path) -> None:
    plain = _plain(models["ppo"][1], tmp_path / "plain.zip")
    with pytest.raises(ValueError, match=r"plain\.zip: its observation_space does not match the "
                                         r"one of the env made from env_id='MountainCar-v0'.*"
                                         r"shape \[4\] != \[2\]"):
        load(plain, env_id="MountainCar-v0")
    with pytest.raises(ValueError, match=r"plain\.zip: env_id is 'NoSuchEnv-v0', not a "
                                         "registered Gymnasium id"):
        load(plain, env_id="NoSuchEnv-v0")
    with pytest.raises(ValueError, match=r"plain\.zip: env_id/env_kwargs do not make an env"):
        load(plain, env_id="CartPole-v1", env_kwargs={"no_such_setting": 1})


def test_plain_deck_landing_zip_with_other_layout_settings_is_refused(tmp_path) -> None:
    """The bounds the zip records tell a layout setting apart (approach_budget changes no
    shape); the agent then refuses an env with other observation settings (bind)."""
    from agents import evaluate

    kw = {"predictor": "none", "cache_dir": str(tmp_path / "cache")}
    path = tmp_path / "ppo.zip"
    train("ppo", env_kwargs=kw, total_timesteps=64, n_envs=1, path=path, eval_freq=0,
          progress=False)
    config_path(path).unlink()
    with pytest.raises(ValueError, match=r"observation_space does not match .*pass the "
                                         r"env_kwargs the model was trained with.*high differs"):
        load(path, env_id="DeckLanding-v0", env_kwargs=dict(kw, approach_budget=3))
    agent = load(path, env_id="DeckLanding-v0", env_kwargs=kw)
    assert agent.config["env_settings"]["approach_budget"] == 5
    with pytest.raises(ValueError, match="decision_dt: model 0.5, env 0.25"):
        evaluate(agent, dict(kw, decision_dt=0.25), n_episodes=1, progress=False)


def test_rl_zoo_vecnormalize_beside_the_zip_is_refused(models, tmp_path) -> None:
    run = tmp_path / "ppo" / "CartPole-v1_1"
    (run / "CartPole-v1").mkdir(parents=True)
    plain = _plain(models["ppo"][1], run / "best_model.zip")
    (run / "CartPole-v1" / "vecnormalize.pkl").write_bytes(pickle.dumps(Touch(tmp_path / "x")))
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl lies beside it"):
        load(plain, env_id="CartPole-v1")
    assert not (tmp_path / "x").exists()


def test_with_a_config_env_id_env_kwargs_and_algo_must_agree(models) -> None:
    agent, path = models["ppo"]
    assert load(path, env_id="CartPole-v1", algo="ppo").act(OBS[0]) == agent.act(OBS[0])
    with pytest.raises(ValueError, match=r"ppo\.json: field 'env_id' is 'CartPole-v1', but "
                                         r"env_id='MountainCar-v0' was given"):
        load(path, env_id="MountainCar-v0")
    with pytest.raises(ValueError, match=r"field 'algo' is 'ppo', but algo='dqn'"):
        load(path, algo="dqn")
    with pytest.raises(ValueError, match=r"field 'env_kwargs.render_mode' is absent"):
        load(path, env_kwargs={"render_mode": "rgb_array"})


def test_env_kwargs_given_to_load_must_equal_the_configs(models, tmp_path) -> None:
    agent, src = models["ppo"]
    path = _rewrite(src, tmp_path / "kw.zip")
    cfg = json.loads(config_path(path).read_text())
    cfg["env_kwargs"]["render_mode"] = None
    config_path(path).write_text(json.dumps(cfg))
    assert load(path, env_kwargs={"render_mode": None}).act(OBS[0]) == agent.act(OBS[0])
    with pytest.raises(ValueError, match=r"kw\.json: field 'env_kwargs.render_mode' is None, "
                                         r"but env_kwargs gives render_mode='rgb_array'"):
        load(path, env_kwargs={"render_mode": "rgb_array"})


def test_a_run_setting_is_not_part_of_a_models_config() -> None:
    from agents.sb3 import training_config

    cfg = training_config("ppo", "DeckLanding-v0", {"progress": False, "split": "train"},
                          total=1, n_envs=1, seed=0, policy="MlpPolicy", params={},
                          torch_threads=1, wall=1.0)
    assert cfg["env_kwargs"] == {"split": "train"} and cfg["env_kwargs_not_saved"] == {}
