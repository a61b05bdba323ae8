"""The policy's input (:mod:`agents.policy`): its view of the env's observation
(:class:`ObservationView`), the residual base agent's flags and the action that reaches the env
(:class:`PolicyInput`), the same in training (:class:`PolicyObservation`, a wrapper) and the
frozen observation normalisation (:class:`ObsNormalizer`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from agents.base import unwrapped

#: The most observations a policy may stack (a guard on configs read from files).
MAX_FRAME_STACK: int = 16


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
    current-state variant for ``predictor="none"`` (:func:`agents.thresholds.threshold_agent`).
    ``params`` may set only :data:`BASE_PARAMS`, each a finite number."""
    from agents.thresholds import threshold_agent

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
        # the approach counter: a residual base's "committed" lasts one approach
        self._used = None if base is None else u.layout.index("approaches_used")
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
