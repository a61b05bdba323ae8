"""The learned landing-decision policy: MaskablePPO on the report's cost, selected on validation.

:func:`train_policy` trains sb3-contrib's ``MaskablePPO`` on ``DeckLanding-v0`` and returns a
:class:`PolicyAgent`; :func:`load_policy` reads a saved one back without unpickling anything.
What it does, and why:

* **Action masks.** A wave-off is only accepted while the hook has not reached the ramp and no
  wave-off is in progress (``DeckLandingEnv.wave_off_allowed()``); otherwise the env ignores it.
  ``DeckLandingEnv.action_masks()`` says so, and ``MaskablePPO`` samples and learns only the
  actions that have an effect, so no capacity is spent on ignored ones. In evaluation a masked
  action would be ignored by the env anyway, so the masks change no outcome there (a test checks
  it); the agent still applies them when its bound env has them.
* **The reward is the negative of the report's cost.** :func:`cost_rewards` sets the env's
  ``reward_*`` settings from :class:`agents.evaluation.Costs` (no reward for a trap, ``-c`` for
  each costed event), so an episode's return is exactly ``-cost`` and the discount ``gamma`` is 1
  by default: the objective trained is the expected cost the report measures. The env's default
  rewards (trap +1) would instead put a price on not recovering that the cost model does not have.
* **Normalised observations.** SB3's ``VecNormalize`` (observations; returns scaled for the value
  function) during training; its statistics are frozen in the saved config as JSON numbers (never
  a pickle) and applied by :class:`ObsNormalizer`, bit for bit as ``VecNormalize`` does.
* **The policy's view** (:class:`ObservationView`): the env's flat observation, optionally only
  some fields and the last ``frame_stack`` observations stacked (history), with the same code in
  training (:class:`PolicyObservation`) and in the agent.
* **A residual policy** (default, :class:`PolicyInput`): the policy starts as a threshold agent
  (``settings["base"]``: the setting selected on validation) and learns where to depart from
  it; in ``"commit"`` mode it decides, at each wave-off the threshold agent calls, whether to
  wave off or to commit to landing that approach. The threshold agent's calls are exact (a
  function of the observation), so the learned part only has to find the calls that are not
  worth their cost, e.g. a last approach where a wave-off exhausts the budget.
* **The initial policy** takes action 1 (a wave-off, or a departure from the base) with
  probability ``initial_action_prob`` (the action head's bias; weights only, saved as usual), so
  early rollouts explore without waving off at every step; the deterministic initial policy is
  the base agent itself.
* **Model selection on the validation split**: every ``eval_freq`` timesteps the current policy
  is evaluated with the project's harness on the first ``n_eval_episodes`` of
  :data:`agents.evaluation.VALIDATION_SEEDS` (``split="validation"``, fixed seeds, so every
  checkpoint sees the same episodes) and the checkpoint with the lowest upper end of the
  bootstrap 95 % interval of the expected cost (``select="upper"``; ``"mean"``: the lowest
  cost) is the one returned and saved. The learning curve (validation cost against training
  steps) is kept in the config. Nothing here looks at the test split.

CPU, one torch thread and single-threaded BLAS (:mod:`predictor._lib.blas`; the MLP is small and the
machine's two cores are shared with the env). Defaults: :data:`POLICY_HYPERPARAMS` and
:data:`POLICY_SETTINGS`; the rl-zoo3 file ``agents/hyperparams/ppo_mask.yml`` holds the same
hyperparameters (a test keeps them equal).
"""

from __future__ import annotations

import copy
import io
import json
import logging
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.base import Agent, unwrapped
from agents.evaluation import VALIDATION_SEEDS, Costs, make_env, run_episode, summarize
from agents.provenance import provenance
from agents.sb3_zip import (
    MAX_UNCOMPRESSED_BYTES,
    build_model,
    model_from_state,
    model_to_state,
    read_config,
    read_model_zip,
    supplies_from_config,
)
from predictor._lib.atomic_io import atomic_write_bytes, atomic_write_text, check_writable_file
from predictor._lib.blas import single_threaded_blas
from predictor._lib.jsonable import to_jsonable

_log = logging.getLogger(__name__)

ENV_ID: str = "DeckLanding-v0"
#: The ``algo`` field of a saved policy's config.
ALGO: str = "maskable-ppo"
#: The most observations a policy may stack (a guard on configs read from files).
MAX_FRAME_STACK: int = 16

#: MaskablePPO hyperparameters (rl-zoo3 style; ``agents/hyperparams/ppo_mask.yml`` is the same).
#: ``gamma`` 1: the return is then exactly minus the episode's cost (module docstring); episodes
#: are at most five approaches of about 40 decision steps.
POLICY_HYPERPARAMS: dict[str, Any] = {
    "n_envs": 4,
    "n_timesteps": 150_000,
    "policy": "MlpPolicy",
    "n_steps": 1024,
    "batch_size": 256,
    "n_epochs": 10,
    "gamma": 1.0,
    "gae_lambda": 0.95,
    "learning_rate": 3e-4,
    "ent_coef": 0.0,
    "clip_range": 0.2,
    "policy_kwargs": {"net_arch": {"pi": [64, 64], "vf": [64, 64]}},
}

#: Settings of :func:`train_policy` beyond the algorithm's hyperparameters.
POLICY_SETTINGS: dict[str, Any] = {
    #: predictor in the loop: the one whose selected threshold agent was cheapest on validation
    #: when these defaults were set (agents.benchmark.decisions.run_benchmark, 400 validation
    #: episodes:
    #: ar 0.1025, sine 0.1218, none 0.361); scripts/evaluate_decisions.py takes the benchmark's
    #: own choice instead
    "predictor": "ar",
    #: the threshold agent a residual policy departs from (its parameters), or None: a policy
    #: from scratch. AR's setting selected on validation in that run (the script: its own)
    "base": {"margin": 0.1, "decision_window_s": 8.0},
    #: how the residual policy departs from its base (:data:`RESIDUAL_MODES`)
    "residual": "commit",
    "frame_stack": 1,
    "fields": None,
    "normalize": True,
    "norm_reward": True,
    "initial_action_prob": 0.25,
    "eval_freq": 12_500,
    #: the checkpoint rule (:data:`SELECTION_RULES`): the lowest upper 95 % bound of the
    #: validation cost prefers a checkpoint whose low cost does not rest on few episodes (a
    #: single unsafe landing costs as much as 200 wave-offs)
    "select": "upper",
    "n_eval_episodes": 400,
}


def cost_rewards(costs: Costs | None = None) -> dict[str, float]:
    """The env's ``reward_*`` settings for which an episode's return is ``-cost`` under
    ``costs`` (:meth:`agents.evaluation.EpisodeRecord.cost`): trap 0, wave-off ``-c_waveoff``,
    bolter ``-c_bolter``, unsafe ``-c_unsafe``, budget exhausted ``-c_budget``.

    Raises ``ValueError`` for ``c_time > 0``: the env has no per-second reward to mirror it.
    """
    costs = costs or Costs()
    if costs.c_time != 0:
        raise ValueError(f"cost c_time={costs.c_time} has no env reward to mirror it (the env "
                         "rewards outcomes only); train with c_time=0")
    return {"reward_trap": 0.0, "reward_wave_off": -costs.c_waveoff,
            "reward_bolter": -costs.c_bolter, "reward_unsafe": -costs.c_unsafe,
            "reward_budget_exhausted": -costs.c_budget}


# -- the policy's view of the observation --------------------------------------------------


class ObservationView:
    """Selected fields of the env's flat observation, the last ``frame_stack`` stacked (oldest
    first; at the first observation of an episode that one repeated).

    ``start(obs)`` begins an episode, ``push(obs)`` adds the next observation; both return the
    policy's input (float32). ``fields=None``: every field, in the layout's order.
    """

    def __init__(self, layout: Any, fields: Sequence[str] | None = None,
                 frame_stack: int = 1) -> None:
        if isinstance(frame_stack, bool) or not isinstance(frame_stack, (int, np.integer)) \
                or not 1 <= frame_stack <= MAX_FRAME_STACK:
            raise ValueError(f"frame_stack must be an integer in [1, {MAX_FRAME_STACK}], got "
                             f"{frame_stack!r}")
        self.fields = None if fields is None else tuple(str(f) for f in fields)
        if self.fields is not None:
            if not self.fields:
                raise ValueError("fields: give at least one observation field (or None: all)")
            for name in self.fields:
                layout.field(name)  # a ValueError naming the known fields
            if len(set(self.fields)) != len(self.fields):
                raise ValueError(f"fields lists a field twice: {list(self.fields)}")
        names = layout.names if self.fields is None else self.fields
        self.index = np.concatenate(
            [np.arange(layout.slices[n].start, layout.slices[n].stop) for n in names])
        self.frame_stack = int(frame_stack)
        self.size = self.index.size * self.frame_stack
        self._frames: list[np.ndarray] = []

    def space(self, box: gym.spaces.Box) -> gym.spaces.Box:
        """The policy's observation space from the env's flat ``Box``."""
        k = self.frame_stack
        return gym.spaces.Box(low=np.tile(box.low[self.index], k),
                              high=np.tile(box.high[self.index], k), dtype=np.float32)

    def start(self, obs: Any) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)[self.index]
        self._frames = [x] * self.frame_stack
        return self._stacked()

    def push(self, obs: Any) -> np.ndarray:
        if not self._frames:
            return self.start(obs)
        self._frames = self._frames[1:] + [np.asarray(obs, dtype=np.float32)[self.index]]
        return self._stacked()

    def _stacked(self) -> np.ndarray:
        return np.concatenate(self._frames).astype(np.float32, copy=False)


#: Threshold-agent parameters a residual policy's base may set (plain numbers in its config).
BASE_PARAMS: tuple[str, ...] = (
    "margin", "decision_window_s", "max_sink_rate", "zone_x_max", "min_ramp_clearance",
    "wave_off_clearance", "max_roll", "max_pitch", "rmse_gain",
)


def base_agent(predictor: str, params: Mapping[str, Any] | None, where: str = "base") -> Any:
    """The threshold agent a residual policy starts from (``None`` for ``params=None``): the
    current-state variant for ``predictor="none"`` (:func:`agents.registry.threshold_agent`).
    ``params`` may set only :data:`BASE_PARAMS`, each a finite number."""
    from agents.registry import threshold_agent

    if params is None:
        return None
    if not isinstance(params, Mapping):
        raise ValueError(f"{where} must be an object of threshold parameters or null, got "
                         f"{params!r}")
    for key, value in params.items():
        if key not in BASE_PARAMS:
            raise ValueError(f"{where}: unknown threshold parameter {key!r}; known: "
                             f"{list(BASE_PARAMS)}")
        if not isinstance(value, (int, float)) or isinstance(value, bool) \
                or not math.isfinite(value):
            raise ValueError(f"{where}: parameter {key!r} must be a finite number, got {value!r}")
    return threshold_agent(predictor, **{k: float(v) for k, v in params.items()})


#: How a residual policy's action 1 departs from its base agent (:class:`PolicyInput`).
RESIDUAL_MODES: tuple[str, ...] = ("commit", "depart")


class PolicyInput:
    """What the network sees and how its action becomes the env's, for one episode at a time.

    The input is :class:`ObservationView`'s, followed, for a *residual* policy (``base`` a
    threshold agent), by flags. Without a base the action is the env's action. With one, the
    policy starts as the base agent (a low initial probability of action 1) and learns where to
    depart from it, in one of two ways (``mode``):

    * ``"commit"``: two flags, *offer* (1 where the base agent calls a wave-off and the policy has
      not committed to this approach) and *committed*. At an offer action 0 waves off (the
      base's call) and action 1 *commits*: the approach is flown to the deck, the base's later
      calls in it overruled. Elsewhere the action has no effect (it is masked): the policy only
      decides whether each wave-off the base calls is worth its cost, one decision per call.
    * ``"depart"``: one flag, the base agent's action; action 1 does the opposite of it, at any
      step.
    """

    def __init__(self, env: Any, fields: Sequence[str] | None = None, frame_stack: int = 1,
                 base: Any = None, mode: str = "commit") -> None:
        u = unwrapped(env)
        if mode not in RESIDUAL_MODES:
            raise ValueError(f"residual mode must be one of {RESIDUAL_MODES}, got {mode!r}")
        self.view = ObservationView(u.layout, fields, frame_stack)
        self.base = base
        self.mode = mode
        if base is not None:
            base.bind(env)
        self.n_flags = 0 if base is None else (2 if mode == "commit" else 1)
        self.size = self.view.size + self.n_flags
        self._used = u.layout.index("approaches_used")
        self.base_action = 0
        self.offer = False
        self.committed = False
        self._approach = -1.0

    def space(self, box: gym.spaces.Box) -> gym.spaces.Box:
        inner = self.view.space(box)
        k = self.n_flags
        return gym.spaces.Box(low=np.append(inner.low, np.zeros(k, np.float32)),
                              high=np.append(inner.high, np.ones(k, np.float32)),
                              dtype=np.float32)

    def observe(self, obs: Any, first: bool) -> np.ndarray:
        """The network's input for the episode's next observation (``first``: its first)."""
        x = self.view.start(obs) if first else self.view.push(obs)
        if self.base is None:
            return x
        if first:
            self.base.reset()
        approach = float(np.asarray(obs, dtype=np.float32)[self._used])
        if first or approach != self._approach:  # a new approach: nothing committed yet
            self.committed = False
            self._approach = approach
        self.base_action = int(self.base.act(obs))
        self.offer = self.base_action == 1 and not self.committed
        flags = ([self.offer, self.committed] if self.mode == "commit"
                 else [self.base_action])
        return np.append(x, np.asarray(flags, dtype=np.float32))

    def masks(self, env_masks: Any) -> np.ndarray:
        """The policy's action masks from the env's (``[continue, wave off]``): action 1 has an
        effect exactly when it may change what the env does."""
        env_masks = np.asarray(env_masks, dtype=bool)
        if self.base is None or self.mode == "depart":
            return env_masks  # a departure differs from the base only in calling a wave-off
        return np.array([True, bool(env_masks[1]) and self.offer])

    def env_action(self, action: Any) -> int:
        a = int(np.asarray(action).reshape(-1)[0])
        if self.base is None:
            return a
        if self.mode == "depart":
            return a ^ self.base_action
        if self.offer and a == 1:
            self.committed, self.offer = True, False
            return 0
        return 0 if self.committed else self.base_action


class PolicyObservation(gym.Wrapper):
    """The env as the policy sees it in training (:class:`PolicyInput`): its observations, its
    actions and its action masks (from the env's ``action_masks()``)."""

    def __init__(self, env: gym.Env, fields: Sequence[str] | None = None,
                 frame_stack: int = 1, base: Mapping[str, Any] | None = None,
                 predictor: str = "sine", mode: str = "commit") -> None:
        super().__init__(env)
        self.input = PolicyInput(env, fields, frame_stack, base_agent(predictor, base), mode)
        self.observation_space = self.input.space(env.observation_space)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return self.input.observe(obs, first=True), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(self.input.env_action(action))
        return self.input.observe(obs, first=False), reward, terminated, truncated, info

    def action_masks(self) -> np.ndarray:
        return self.input.masks(unwrapped(self.env).action_masks())


class ObsNormalizer:
    """Frozen ``VecNormalize`` observation statistics: ``clip((x - mean) / sqrt(var + eps),
    -clip_obs, clip_obs)``, as ``VecNormalize._normalize_obs`` computes it. Saved as JSON numbers
    (:meth:`to_dict`), never as a pickle."""

    def __init__(self, mean: Any, var: Any, epsilon: float = 1e-8,
                 clip_obs: float = 10.0) -> None:
        self.mean = np.asarray(mean, dtype=np.float64).copy()
        self.var = np.asarray(var, dtype=np.float64).copy()
        self.epsilon = float(epsilon)
        self.clip_obs = float(clip_obs)

    @classmethod
    def from_vec_normalize(cls, venv: Any) -> ObsNormalizer:
        return cls(venv.obs_rms.mean, venv.obs_rms.var, venv.epsilon, venv.clip_obs)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.clip((np.asarray(obs) - self.mean) / np.sqrt(self.var + self.epsilon),
                    -self.clip_obs, self.clip_obs)
        return x.astype(np.float32)

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean.tolist(), "var": self.var.tolist(), "epsilon": self.epsilon,
                "clip_obs": self.clip_obs}

    @classmethod
    def from_dict(cls, data: Any, size: int, where: str) -> ObsNormalizer:
        """Statistics read from a config (``where`` names it in errors), checked: numbers only,
        ``size`` finite means, finite non-negative variances, positive epsilon and clip."""
        if not isinstance(data, Mapping):
            raise ValueError(f"{where}: field 'obs_normalization' must be an object or null, got "
                             f"{type(data).__name__}")
        unknown = sorted(set(data) - {"mean", "var", "epsilon", "clip_obs"})
        if unknown:
            raise ValueError(f"{where}: field 'obs_normalization' has unknown keys {unknown}")
        out = {}
        for key in ("mean", "var"):
            value = data.get(key)
            if not isinstance(value, list) or len(value) != size or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    for v in value):
                raise ValueError(f"{where}: field 'obs_normalization.{key}' must be a list of "
                                 f"{size} finite numbers (the policy's observation size)")
            out[key] = value
        if min(out["var"]) < 0:
            raise ValueError(f"{where}: field 'obs_normalization.var' has a negative variance")
        for key in ("epsilon", "clip_obs"):
            value = data.get(key)
            if not isinstance(value, (int, float)) or isinstance(value, bool) \
                    or not (math.isfinite(value) and value > 0):
                raise ValueError(f"{where}: field 'obs_normalization.{key}' must be a positive "
                                 f"number, got {value!r}")
            out[key] = float(value)
        return cls(out["mean"], out["var"], out["epsilon"], out["clip_obs"])


# -- the agent ---------------------------------------------------------------------------------


def _maskable_ppo() -> Any:
    from sb3_contrib import MaskablePPO

    return MaskablePPO


class PolicyAgent(Agent):
    """A trained ``MaskablePPO`` policy as an agent: the observation through its
    :class:`PolicyInput` (view, and the base agent's action for a residual policy) and its
    frozen normalisation, then the policy's most probable action (``deterministic``), masked by
    the bound env's ``action_masks()`` when it has one and ``use_masks``.

    Pickles by value for the harness's worker processes like :class:`agents.sb3.SB3Agent`: the
    model as zip bytes plus the model's own objects for the zip's serialized entries, rebuilt
    with the loader of :func:`load_policy` (nothing in the zip unpickled); the bound env is not
    carried (each worker binds its own).
    """

    name = "policy"

    def __init__(self, model: Any, config: Mapping[str, Any] | None = None, *,
                 normalizer: ObsNormalizer | None = None, fields: Sequence[str] | None = None,
                 frame_stack: int = 1, base: Mapping[str, Any] | None = None,
                 predictor: str = "sine", mode: str = "commit", deterministic: bool = True,
                 use_masks: bool = True, path: str | os.PathLike | None = None) -> None:
        self.model = model
        self.config = dict(config or {})
        self.normalizer = normalizer
        self.fields = None if fields is None else tuple(fields)
        self.frame_stack = int(frame_stack)
        self.base = None if base is None else dict(base)
        self.predictor = str(predictor)
        self.mode = str(mode)
        self.deterministic = bool(deterministic)
        self.use_masks = bool(use_masks)
        self.path = None if path is None else str(path)
        self._input: PolicyInput | None = None
        self._masks: Any = None
        self._fresh = True
        #: how often the policy chose action 1 (a departure from its base, or a wave-off)
        #: where it had an effect, since construction or unpickling (a diagnostic)
        self.n_action1 = 0

    def bind(self, env: Any) -> None:
        self._input = PolicyInput(env, self.fields, self.frame_stack,
                                  base_agent(self.predictor, self.base), self.mode)
        if self._input.size != int(np.prod(self.model.observation_space.shape)):
            raise ValueError(f"{self!r}: the policy takes {self.model.observation_space.shape} "
                             f"observations, this env gives it {self._input.size}")
        masks = getattr(unwrapped(env), "action_masks", None)
        self._masks = masks if callable(masks) and self.use_masks else None

    def reset(self, seed: int | None = None) -> None:
        self._fresh = True

    def policy_input(self, obs: Any) -> np.ndarray:
        """The (normalised) input the network sees for ``obs``, the next of the episode."""
        if self._input is None:
            raise ValueError(f"{self!r} needs the env's observation layout: call bind(env) "
                             "first (the evaluation harness does)")
        x = self._input.observe(obs, first=self._fresh)
        self._fresh = False
        return x if self.normalizer is None else self.normalizer(x)

    def act(self, obs: Any) -> int:
        x = self.policy_input(obs)
        mask = None if self._masks is None else self._input.masks(self._masks())
        action, _ = self.model.predict(x, deterministic=self.deterministic, action_masks=mask)
        a = int(np.asarray(action).reshape(-1)[0])
        self.n_action1 += a == 1 and (mask is None or bool(mask[1]))
        return self._input.env_action(a)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.update(model=model_to_state(self.model, f"the state of {self!r}"), _input=None,
                     _masks=None, _fresh=True)
        return state

    def __setstate__(self, state: dict) -> None:
        blob, supplies = state["model"]
        state["model"] = model_from_state(blob, supplies, _maskable_ppo(),
                                          "the pickled state of a PolicyAgent")
        self.__dict__.update(state)

    def __repr__(self) -> str:
        where = f", path={self.path!r}" if self.path else ""
        return f"PolicyAgent({ALGO}{where})"


# -- training ----------------------------------------------------------------------------------


#: Checkpoint selection rules (:data:`POLICY_SETTINGS` ``"select"``): ``"upper"``, the lowest
#: upper end of the bootstrap 95 % interval of the validation expected cost; ``"mean"``, the
#: lowest point estimate.
SELECTION_RULES: tuple[str, ...] = ("upper", "mean")


def _validation_callback(agent_at: Any, env_kwargs: Mapping[str, Any], seeds: Sequence[int],
                         eval_freq: int, costs: Costs, report: str | None,
                         select: str = "upper") -> Any:
    """An SB3 callback: every ``eval_freq`` calls (and at the start and the end of training) the
    policy of ``agent_at()`` on the validation ``seeds``; keeps the curve and the best
    checkpoint by ``select`` (:data:`SELECTION_RULES`; ties: the earlier), its policy weights
    and normaliser. ``report``: ``"print"`` one line per evaluation on stderr, ``"log"`` as a
    logging INFO line, ``None`` neither."""
    from stable_baselines3.common.callbacks import BaseCallback

    class ValidationCost(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.curve: list[dict[str, Any]] = []
            #: (score, timesteps, policy state, normaliser, expected cost) of the best
            self.best: tuple[float, int, dict, ObsNormalizer | None, float] | None = None
            self.env = None

        def _on_training_start(self) -> None:
            self.env = make_env(env_kwargs)
            self._evaluate()

        def _on_step(self) -> bool:
            if eval_freq > 0 and self.n_calls % eval_freq == 0:
                self._evaluate()
            return True

        def _on_training_end(self) -> None:
            if not self.curve or self.curve[-1]["timesteps"] != self.num_timesteps:
                self._evaluate()
            self.env.close()

        def _evaluate(self) -> None:
            t0 = time.perf_counter()
            agent = agent_at()
            agent.bind(self.env)
            episodes = []
            for s in seeds:
                episodes.append(run_episode(self.env, agent, s))
            summary, details = summarize(episodes, costs=costs, n_boot=1000)
            cost = summary["expected_cost"]
            point = {
                "timesteps": int(self.num_timesteps),
                "expected_cost": cost.value, "ci95": [cost.low, cost.high],
                "unsafe_landing_rate": summary["unsafe_landing_rate"].value,
                "budget_exhausted_rate": summary["budget_exhausted_rate"].value,
                "wave_offs_per_episode": details["n_wave_offs"] / len(episodes),
                "action1_per_episode": agent.n_action1 / len(episodes),
                "eval_s": round(time.perf_counter() - t0, 2),
            }
            self.curve.append(point)
            score = cost.high if select == "upper" else cost.value
            if self.best is None or score < self.best[0]:
                self.best = (score, int(self.num_timesteps),
                             copy.deepcopy(agent.model.policy.state_dict()),
                             copy.deepcopy(agent.normalizer), cost.value)
            msg = ("validation at %d timesteps: expected cost %.4f [%.4f, %.4f] over %d "
                   "episodes (selected so far: %d timesteps, %s %.4f)")
            args = (point["timesteps"], cost.value, cost.low, cost.high, len(seeds),
                    self.best[1], "upper bound" if select == "upper" else "cost", self.best[0])
            if report == "print":
                print(msg % args, file=sys.stderr)
            elif report == "log":
                _log.info(msg, *args)

    return ValidationCost()


def _set_initial_action_prob(model: Any, p: float | None) -> None:
    """Bias the action head so the initial policy takes action 1 with probability ``p`` (its
    weights start at SB3's small orthogonal initialisation, gain 0.01, so the bias decides)."""
    import torch

    if p is None:
        return
    if not 0 < p < 1:
        raise ValueError(f"initial_action_prob must lie in (0, 1), got {p}")
    with torch.no_grad():
        bias = model.policy.action_net.bias
        bias.zero_()
        bias[1] = math.log(p / (1 - p))


def train_policy(
    env_kwargs: Mapping[str, Any] | None = None,
    total_timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int = 0,
    path: str | os.PathLike | None = None,
    *,
    hyperparams: Mapping[str, Any] | None = None,
    settings: Mapping[str, Any] | None = None,
    costs: Costs | None = None,
    progress: bool = True,
    torch_threads: int = 1,
    verbose: int = 0,
) -> PolicyAgent:
    """Train ``MaskablePPO`` on the train split and return the validation-selected checkpoint.

    Args:
        env_kwargs: ``gymnasium.make`` kwargs of ``DeckLanding-v0`` (``split`` and ``reward_*``
            are this function's: training on ``"train"``, selection on ``"validation"``,
            rewards from ``costs``); ``predictor`` defaults to :data:`POLICY_SETTINGS`'s.
        total_timesteps, n_envs: default from :data:`POLICY_HYPERPARAMS`.
        seed: seeds the vector env and the algorithm (the validation episodes have fixed seeds).
        path: where to save the model (``.zip`` added if missing) and its ``.json`` config
            (hyperparameters, settings, observation statistics, learning curve, provenance),
            each written atomically; checked before training. ``None``: not saved.
        hyperparams: overrides of :data:`POLICY_HYPERPARAMS`.
        settings: overrides of :data:`POLICY_SETTINGS` (``predictor``, ``base`` and
            ``residual``, ``frame_stack``, ``fields``, ``normalize``, ``norm_reward``,
            ``initial_action_prob``, ``eval_freq``, ``n_eval_episodes``, ``select``).
        costs: the cost model the reward mirrors and the selection minimises.
        progress: one line per validation evaluation (stderr on a terminal, else logging).
    """
    import torch
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import deck_env  # noqa: F401  (registers DeckLanding-v0)
    from agents.sb3 import config_path, is_plain

    costs = costs or Costs()
    params = copy.deepcopy(POLICY_HYPERPARAMS)
    params.update(copy.deepcopy(dict(hyperparams or {})))
    opts = dict(POLICY_SETTINGS)
    unknown = sorted(set(settings or {}) - set(opts))
    if unknown:
        raise ValueError(f"unknown policy settings {unknown}; known: {sorted(opts)}")
    opts.update(dict(settings or {}))
    n_envs = int(n_envs if n_envs is not None else params.pop("n_envs"))
    params.pop("n_envs", None)
    total = int(total_timesteps if total_timesteps is not None else params.pop("n_timesteps"))
    params.pop("n_timesteps", None)
    if total < 1 or n_envs < 1 or torch_threads < 1:
        raise ValueError(f"total_timesteps, n_envs and torch_threads must be >= 1, got {total}, "
                         f"{n_envs}, {torch_threads}")
    params["n_steps"] = max(8, min(int(params["n_steps"]), total // n_envs or 8))
    params["batch_size"] = min(int(params["batch_size"]), params["n_steps"] * n_envs)
    policy = params.pop("policy")
    eval_freq = int(opts["eval_freq"])
    n_eval = int(opts["n_eval_episodes"])
    select = opts["select"]
    if select not in SELECTION_RULES:
        raise ValueError(f"settings['select'] must be one of {SELECTION_RULES}, got {select!r}")
    if eval_freq < 0 or n_eval < 1:
        raise ValueError(f"eval_freq must be >= 0 and n_eval_episodes >= 1, got {eval_freq}, "
                         f"{n_eval}")

    env_kwargs = dict(env_kwargs or {})
    reward_kw = cost_rewards(costs)
    clash = sorted(k for k in env_kwargs if k == "split" or k.startswith("reward_"))
    if clash:
        raise ValueError(f"env_kwargs {clash} are set by train_policy (train split for "
                         "training, validation for selection, rewards from the costs)")
    env_kwargs.setdefault("predictor", opts["predictor"])
    predictor = env_kwargs["predictor"]
    if not isinstance(predictor, str):
        raise ValueError("train_policy needs a predictor name (env_kwargs['predictor']), not an "
                         "object: the saved config names it")
    base, mode = opts["base"], opts["residual"]
    obs_kwargs = dict(env_kwargs, split="train")
    val_kwargs = dict(env_kwargs, split="validation")
    fields, stack = opts["fields"], opts["frame_stack"]
    probe = make_env(obs_kwargs)  # the env settings, view and base checked before the work
    try:
        PolicyInput(probe, fields, stack, base_agent(predictor, base, "settings['base']"), mode)
    finally:
        probe.close()

    zip_path = None if path is None else Path(path)
    if zip_path is not None:
        zip_path = zip_path if zip_path.suffix == ".zip" else zip_path.with_name(
            zip_path.name + ".zip")
        for target in (zip_path, config_path(zip_path)):
            check_writable_file(target, "model path")

    torch.set_num_threads(int(torch_threads))
    venv = make_vec_env(ENV_ID, n_envs=n_envs, seed=seed, env_kwargs=dict(obs_kwargs, **reward_kw),
                        wrapper_class=PolicyObservation,
                        wrapper_kwargs={"fields": fields, "frame_stack": stack, "base": base,
                                        "predictor": predictor, "mode": mode})
    norm = None
    if opts["normalize"]:
        venv = norm = VecNormalize(venv, norm_obs=True, norm_reward=bool(opts["norm_reward"]),
                                   gamma=float(params.get("gamma", 0.99)))
    model = MaskablePPO(policy, venv, seed=seed, device="cpu", verbose=verbose, **params)
    _set_initial_action_prob(model, opts["initial_action_prob"])

    def agent_at() -> PolicyAgent:
        normalizer = None if norm is None else ObsNormalizer.from_vec_normalize(norm)
        return PolicyAgent(model, normalizer=normalizer, fields=fields, frame_stack=stack,
                           base=base, predictor=predictor, mode=mode)

    report = None if not progress else ("print" if sys.stderr.isatty() else "log")
    seeds = list(VALIDATION_SEEDS[:n_eval])
    callback = _validation_callback(agent_at, val_kwargs, seeds, max(0, eval_freq // n_envs),
                                    costs, report, select)
    t0 = time.perf_counter()
    with single_threaded_blas():
        model.learn(total_timesteps=total, callback=callback)
    wall = time.perf_counter() - t0
    best_score, best_steps, best_state, best_norm, best_cost = callback.best
    model.policy.load_state_dict(best_state)
    venv.close()
    config: dict[str, Any] = to_jsonable({
        "algo": ALGO,
        "env_id": ENV_ID,
        "env_kwargs": {k: v for k, v in obs_kwargs.items() if is_plain(v)},
        "env_kwargs_not_saved": {k: repr(v) for k, v in obs_kwargs.items() if not is_plain(v)},
        "reward_kwargs": reward_kw,
        "costs": costs,
        "total_timesteps": total,
        "n_envs": n_envs,
        "seed": int(seed),
        "policy": policy,
        "hyperparams": params,
        "settings": opts,
        "observation": {"fields": None if fields is None else list(fields),
                        "frame_stack": int(stack)},
        "base": None if base is None else {"agent": "threshold", "predictor": predictor,
                                           "params": dict(base), "mode": mode},
        "obs_normalization": None if best_norm is None else best_norm.to_dict(),
        "validation": {
            "split": "validation", "seeds": f"agents.evaluation.VALIDATION_SEEDS[:{n_eval}]",
            "n_episodes": n_eval, "curve": callback.curve,
            "select": select, "selected_timesteps": best_steps,
            "selected_expected_cost": best_cost, "selected_score": best_score,
        },
        "torch_threads": int(torch_threads),
        "wall_time_s": round(wall, 2),
        "timesteps_per_s": round(total / wall, 1) if wall > 0 else None,
        "versions": provenance(),
    })
    agent = PolicyAgent(model, config, normalizer=best_norm, fields=fields, frame_stack=stack,
                        base=base, predictor=predictor, mode=mode, path=zip_path)
    if zip_path is not None:
        buf = io.BytesIO()
        model.save(buf)
        atomic_write_bytes(zip_path, buf.getvalue())
        atomic_write_text(config_path(zip_path), json.dumps(config, indent=2) + "\n")
    return agent


# -- loading -----------------------------------------------------------------------------------


def is_policy_config(config: Mapping[str, Any] | None) -> bool:
    """Whether a model config (``read_config``) is one :func:`train_policy` saved."""
    return isinstance(config, Mapping) and str(config.get("algo", "")).lower() == ALGO


def load_policy(path: str | os.PathLike, deterministic: bool = True) -> PolicyAgent:
    """Load a policy saved by :func:`train_policy` without unpickling anything from its files.

    The zip is read by :mod:`agents.sb3_zip` (members checked, every serialized entry replaced
    from the config, torch weights-only); the observation space is rebuilt from the config's env
    and its ``observation`` view (fields, frame stack) and checked against the zip; the
    normalisation statistics are JSON numbers, checked for size and finiteness.

    Raises ``FileNotFoundError`` if there is no such file and ``ValueError`` naming the file and
    the field or entry for anything malformed (as :func:`agents.sb3.load`).
    """
    from agents.sb3 import config_path

    zip_path = Path(path)
    if zip_path.suffix != ".zip" and not zip_path.is_file():
        zip_path = zip_path.with_name(zip_path.name + ".zip")
    if not zip_path.is_file():
        raise FileNotFoundError(f"no model file {zip_path}")
    cfg_file = config_path(zip_path)
    config = read_config(cfg_file)
    if config is None:
        raise ValueError(f"model {zip_path}: its config {cfg_file} is missing; it gives the env, "
                         "the observation view and its normalisation")
    if not is_policy_config(config):
        raise ValueError(f"model config {cfg_file}: field 'algo' is {config.get('algo')!r}, not "
                         f"{ALGO!r} (load PPO/DQN models with agents.sb3.load)")
    if zip_path.stat().st_size > MAX_UNCOMPRESSED_BYTES:
        raise ValueError(f"model {zip_path}: {zip_path.stat().st_size} bytes, more than the "
                         f"{MAX_UNCOMPRESSED_BYTES} a model of this project needs; refusing it")
    obs = config.get("observation")
    if not isinstance(obs, Mapping) or set(obs) != {"fields", "frame_stack"}:
        raise ValueError(f"model config {cfg_file}: field 'observation' must be an object with "
                         "exactly 'fields' (a list of names or null) and 'frame_stack'")
    fields = obs["fields"]
    if fields is not None and not (isinstance(fields, list)
                                   and all(isinstance(f, str) for f in fields)):
        raise ValueError(f"model config {cfg_file}: field 'observation.fields' must be a list "
                         f"of observation field names or null, got {fields!r}")
    base_cfg = config.get("base")
    base = predictor = None
    mode = "commit"
    if base_cfg is not None:
        keys = {"agent", "predictor", "params", "mode"}
        if not isinstance(base_cfg, Mapping) or set(base_cfg) != keys \
                or base_cfg["agent"] != "threshold" or not isinstance(base_cfg["predictor"], str) \
                or base_cfg["mode"] not in RESIDUAL_MODES:
            raise ValueError(f"model config {cfg_file}: field 'base' must be null or an object "
                             "{'agent': 'threshold', 'predictor': name, 'params': {...}, "
                             f"'mode': one of {list(RESIDUAL_MODES)}}}")
        base, predictor = dict(base_cfg["params"] or {}), base_cfg["predictor"]
        mode = base_cfg["mode"]
        base_agent(predictor, base, f"model config {cfg_file}: field 'base.params'")
        env_predictor = (config.get("env_kwargs") or {}).get("predictor")
        if env_predictor != predictor:
            raise ValueError(f"model config {cfg_file}: field 'base.predictor' is {predictor!r} "
                             f"but the env's predictor is {env_predictor!r}")
    inputs: dict[str, PolicyInput] = {}

    def observation_space(env: Any) -> Any:
        try:
            made = PolicyInput(env, fields, obs["frame_stack"],
                               None if base is None else base_agent(predictor, base), mode)
        except ValueError as exc:
            raise ValueError(f"model config {cfg_file}: field 'observation': {exc}") from None
        inputs["input"] = made
        return made.space(env.observation_space)

    zipped = read_model_zip(zip_path.read_bytes(), f"model {zip_path}")
    cls = _maskable_ppo()
    supplies = supplies_from_config(zipped, cls, config, cfg_file,
                                    observation_space=observation_space)
    made = inputs["input"]
    stats = config.get("obs_normalization")
    normalizer = None if stats is None else ObsNormalizer.from_dict(
        stats, made.size, f"model config {cfg_file}")
    model = build_model(zipped, cls, supplies)
    return PolicyAgent(model, config, normalizer=normalizer, fields=fields,
                       frame_stack=made.view.frame_stack, base=base, mode=mode,
                       predictor=predictor or (config.get("env_kwargs") or {}).get("predictor",
                                                                                  "sine"),
                       deterministic=deterministic, path=zip_path)
