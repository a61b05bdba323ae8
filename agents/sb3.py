"""Stable-Baselines3 policies for ``DeckLanding-v0``: train, save with config, load, act.

* :func:`train` trains PPO or DQN on the *train* split (``split="train"``) with a progress bar
  and an ``EvalCallback`` on the *test* split, saves ``path`` (the SB3 zip) and ``path`` with a
  ``.json`` suffix (the config: algorithm, env kwargs, hyperparameters, budget, wall time), and
  returns an :class:`SB3Agent`.
* :func:`load` reads a saved model (and its config) back as an :class:`SB3Agent`.
* :class:`SB3Agent` makes an SB3 model an agent like the others (``act(obs) -> int``).

CPU only, small networks (two hidden layers of 64), and one torch thread by default: the MLPs are
too small to gain from intra-op threads, and the machine has two cores shared with the env.
The default hyperparameters are :data:`HYPERPARAMS`, the same as the rl-zoo3 files
``agents/hyperparams/{ppo,dqn}.yml`` (a test keeps them equal).
"""

from __future__ import annotations

import copy
import io
import json
import os
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import Agent

ENV_ID: str = "DeckLanding-v0"
ALGOS: tuple[str, ...] = ("ppo", "dqn")

#: Default hyperparameters per algorithm (rl-zoo3 style; ``n_envs``/``n_timesteps`` included).
#: Chosen for this problem, not tuned: episodes are tens of decision steps, rewards sparse
#: (trap +1, unsafe -10), so a long rollout (512 steps x 4 envs) and a small entropy bonus.
HYPERPARAMS: dict[str, dict[str, Any]] = {
    "ppo": {
        "n_envs": 4,
        "n_timesteps": 200_000,
        "policy": "MlpPolicy",
        "n_steps": 512,
        "batch_size": 256,
        "n_epochs": 10,
        "gamma": 0.99,
        "gae_lambda": 0.95,
        "learning_rate": 3e-4,
        "ent_coef": 0.01,
        "clip_range": 0.2,
        "policy_kwargs": {"net_arch": {"pi": [64, 64], "vf": [64, 64]}},
    },
    "dqn": {
        "n_envs": 1,
        "n_timesteps": 200_000,
        "policy": "MlpPolicy",
        "learning_rate": 1e-3,
        "buffer_size": 100_000,
        "learning_starts": 1000,
        "batch_size": 64,
        "gamma": 0.99,
        "train_freq": 4,
        "gradient_steps": 1,
        "target_update_interval": 1000,
        "exploration_fraction": 0.2,
        "exploration_final_eps": 0.02,
        "policy_kwargs": {"net_arch": [64, 64]},
    },
}


def _algo_class(algo: str) -> Any:
    from stable_baselines3 import DQN, PPO

    classes = {"ppo": PPO, "dqn": DQN}
    key = str(algo).lower()
    if key not in classes:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    return classes[key]


def config_path(path: str | os.PathLike) -> Path:
    """The JSON config beside a model: ``model.zip`` -> ``model.json``."""
    return _zip_path(path).with_suffix(".json")


def _zip_path(path: str | os.PathLike) -> Path:
    p = Path(path)
    return p if p.suffix == ".zip" else p.with_name(p.name + ".zip")


class SB3Agent(Agent):
    """An SB3 model as an agent: ``act(obs) = model.predict(obs, deterministic)``.

    Pickles by value (the model is serialised with ``model.save`` to bytes), so it runs in the
    evaluation harness's worker processes.
    """

    def __init__(
        self,
        model: Any,
        config: Mapping[str, Any] | None = None,
        deterministic: bool = True,
        path: str | os.PathLike | None = None,
    ) -> None:
        self.model = model
        self.config = dict(config or {})
        self.deterministic = bool(deterministic)
        self.path = None if path is None else str(path)
        self.name = str(self.config.get("algo", type(model).__name__.lower()))

    def act(self, obs: Any) -> int:
        action, _ = self.model.predict(np.asarray(obs), deterministic=self.deterministic)
        return int(np.asarray(action).reshape(-1)[0])

    def __getstate__(self) -> dict:
        buf = io.BytesIO()
        self.model.save(buf)
        state = self.__dict__.copy()
        state["model"] = (self.config.get("algo") or type(self.model).__name__.lower(),
                          buf.getvalue())
        return state

    def __setstate__(self, state: dict) -> None:
        algo, blob = state["model"]
        state["model"] = _algo_class(algo).load(io.BytesIO(blob), device="cpu")
        self.__dict__.update(state)

    def __repr__(self) -> str:
        where = f", path={self.path!r}" if self.path else ""
        return f"SB3Agent({self.name}{where})"


class TqdmCallback:
    """Factory for an SB3 callback showing a tqdm bar of timesteps (no ``rich`` needed)."""

    @staticmethod
    def make(total: int, enabled: bool) -> Any:
        from stable_baselines3.common.callbacks import BaseCallback
        from tqdm.auto import tqdm

        class _Bar(BaseCallback):
            def _on_training_start(self) -> None:
                self.bar = tqdm(total=total, desc="train", unit="step", disable=not enabled)
                self._last = 0

            def _on_step(self) -> bool:
                self.bar.update(self.num_timesteps - self._last)
                self._last = self.num_timesteps
                return True

            def _on_training_end(self) -> None:
                self.bar.close()

        return _Bar()


def _make_vec_env(env_id: str, env_kwargs: Mapping[str, Any], n_envs: int, seed: int) -> Any:
    from stable_baselines3.common.env_util import make_vec_env

    if env_id == ENV_ID:
        import deck_env  # noqa: F401  (registers DeckLanding-v0)
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=dict(env_kwargs))


def train(
    algo: str = "ppo",
    env_kwargs: Mapping[str, Any] | None = None,
    total_timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int = 0,
    path: str | os.PathLike | None = None,
    *,
    hyperparams: Mapping[str, Any] | None = None,
    eval_freq: int = 10_000,
    n_eval_episodes: int = 50,
    progress: bool = True,
    torch_threads: int = 1,
    env_id: str = ENV_ID,
    verbose: int = 0,
) -> SB3Agent:
    """Train ``algo`` ("ppo" or "dqn") and return it as an :class:`SB3Agent`.

    Args:
        env_kwargs: ``gymnasium.make`` kwargs; for ``DeckLanding-v0`` the training envs use
            ``split="train"`` and the ``EvalCallback`` env ``split="test"`` unless given.
        total_timesteps, n_envs: default from :data:`HYPERPARAMS`.
        seed: seeds the vector env, the evaluation env and the algorithm (reproducible).
        path: where to save the model (``.zip`` added if missing) and its ``.json`` config; the
            ``EvalCallback`` logs and best model go to ``<stem>_eval/``. ``None``: not saved.
        hyperparams: overrides of :data:`HYPERPARAMS`.
        eval_freq: evaluate every this many total timesteps (across envs); 0 disables.
        torch_threads: ``torch.set_num_threads`` during training.
        env_id: another Gymnasium id (e.g. ``CartPole-v1`` for smoke tests).
    """
    import torch
    from stable_baselines3.common.callbacks import EvalCallback

    cls = _algo_class(algo)
    algo = algo.lower()
    params = copy.deepcopy(HYPERPARAMS[algo])
    params.update(copy.deepcopy(dict(hyperparams or {})))
    n_envs = int(n_envs if n_envs is not None else params.pop("n_envs"))
    params.pop("n_envs", None)
    total = int(total_timesteps if total_timesteps is not None else params.pop("n_timesteps"))
    params.pop("n_timesteps", None)
    if total < 1:
        raise ValueError(f"total_timesteps must be >= 1, got {total}")
    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    if torch_threads < 1:
        raise ValueError(f"torch_threads must be >= 1, got {torch_threads}")
    if algo == "ppo":
        # A PPO minibatch cannot exceed the rollout; shrink for short smoke runs.
        params["n_steps"] = max(8, min(int(params["n_steps"]), total // n_envs or 8))
        params["batch_size"] = min(int(params["batch_size"]), params["n_steps"] * n_envs)
    if algo == "dqn":
        params["learning_starts"] = min(int(params["learning_starts"]), max(1, total // 10))
    policy = params.pop("policy")

    env_kwargs = dict(env_kwargs or {})
    train_kwargs = dict(env_kwargs)
    eval_kwargs = dict(env_kwargs)
    if env_id == ENV_ID:
        train_kwargs.setdefault("split", "train")
        eval_kwargs["split"] = "test"

    torch.set_num_threads(int(torch_threads))
    venv = _make_vec_env(env_id, train_kwargs, n_envs, seed)
    eval_env = _make_vec_env(env_id, eval_kwargs, 1, seed + 1_000_000)
    zip_path = None if path is None else _zip_path(path)
    eval_dir = None
    if zip_path is not None:
        zip_path.parent.mkdir(parents=True, exist_ok=True)
        eval_dir = zip_path.with_name(zip_path.stem + "_eval")
    callbacks = [TqdmCallback.make(total, progress and sys.stderr.isatty())]
    eval_cb = None
    if eval_freq > 0:
        eval_cb = EvalCallback(
            eval_env,
            n_eval_episodes=int(n_eval_episodes),
            eval_freq=max(1, int(eval_freq) // n_envs),
            best_model_save_path=None if eval_dir is None else str(eval_dir),
            log_path=None if eval_dir is None else str(eval_dir),
            deterministic=True,
            verbose=0,
        )
        callbacks.append(eval_cb)
    model = cls(policy, venv, seed=seed, device="cpu", verbose=verbose, **params)
    t0 = time.perf_counter()
    model.learn(total_timesteps=total, callback=callbacks)
    wall = time.perf_counter() - t0
    config: dict[str, Any] = {
        "algo": algo,
        "env_id": env_id,
        "env_kwargs": {k: v for k, v in train_kwargs.items() if _is_json(v)},
        "total_timesteps": total,
        "n_envs": n_envs,
        "seed": int(seed),
        "policy": policy,
        "hyperparams": params,
        "torch_threads": int(torch_threads),
        "wall_time_s": round(wall, 2),
        "timesteps_per_s": round(total / wall, 1) if wall > 0 else None,
        "last_eval_mean_reward": None if eval_cb is None else float(eval_cb.last_mean_reward),
        "best_eval_mean_reward": None if eval_cb is None else float(eval_cb.best_mean_reward),
        "versions": _versions(),
    }
    agent = SB3Agent(model, config=config, path=zip_path)
    if zip_path is not None:
        tmp = zip_path.with_name(zip_path.stem + ".tmp.zip")
        model.save(str(tmp))
        os.replace(tmp, zip_path)
        _atomic_write_text(config_path(zip_path), json.dumps(config, indent=2, default=str))
    venv.close()
    eval_env.close()
    return agent


def load(path: str | os.PathLike, deterministic: bool = True) -> SB3Agent:
    """Load a model saved by :func:`train` (``.zip`` optional) as an :class:`SB3Agent`.

    Raises ``FileNotFoundError`` if there is no such file, ``ValueError`` if it is not an SB3
    model of a known algorithm.
    """
    zip_path = _zip_path(path)
    if not zip_path.is_file():
        if Path(path).is_file():
            zip_path = Path(path)
        else:
            raise FileNotFoundError(f"no model file {zip_path}")
    cfg_file = config_path(zip_path)
    config: dict[str, Any] = {}
    if cfg_file.is_file():
        try:
            config = json.loads(cfg_file.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"model config {cfg_file} is not valid JSON: {exc}") from exc
    algos = [config["algo"]] if config.get("algo") else list(ALGOS)
    errors = []
    for algo in algos:
        try:
            model = _algo_class(algo).load(str(zip_path), device="cpu")
        except Exception as exc:  # SB3 raises many types on a bad file
            errors.append(f"{algo}: {type(exc).__name__}: {exc}")
            continue
        config.setdefault("algo", algo)
        return SB3Agent(model, config=config, deterministic=deterministic, path=zip_path)
    raise ValueError(
        f"{zip_path} is not a Stable-Baselines3 model ({'; '.join(errors)[:300]})"
    )


def _versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    return {
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
    }


def _is_json(value: Any) -> bool:
    try:
        json.dumps(value)
    except TypeError:
        return False
    return True


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
