"""The trained policy as an agent (:class:`PolicyAgent`, :mod:`agents.policy`) and its loading
from a saved zip and config (:func:`load_policy`), nothing unpickled."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import Agent, unwrapped
from agents.policy_input import RESIDUAL_MODES, ObsNormalizer, PolicyInput, base_agent
from agents.sb3 import config_path
from agents.sb3_zip import (
    build_model,
    check_model_size,
    model_from_state,
    model_to_state,
    read_config,
    read_model_zip,
    supplies_from_config,
)

#: The ``algo`` field of a saved policy's config.
ALGO: str = "maskable-ppo"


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
        if self.config:  # trained by train_policy: its env's observation-defining settings
            from agents.sb3 import observation_mismatch

            space = unwrapped(env).observation_space  # the settings decide, not the space
            problems = observation_mismatch(self.config, space, env)
            if problems:
                raise ValueError(f"{self!r} was trained on an env whose observations differ "
                                 f"from this one's: {'; '.join(problems)}")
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
    check_model_size(zip_path)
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
