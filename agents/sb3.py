"""Stable-Baselines3 policies for ``DeckLanding-v0`` (and ``DeckLandingRotorcraft-v0``,
``env_id=``): train, save with config, load, act.

* :func:`train` trains PPO or DQN on the *train* split (``split="train"``) with an
  ``EvalCallback`` on the *validation* split (model selection never looks at the test split,
  ``deck_env.records.SPLITS``), saves ``path`` (the SB3 zip) and ``path`` with a ``.json``
  suffix (the config: algorithm, env kwargs, hyperparameters, budget, wall time, provenance), both
  written atomically, and returns an :class:`SB3Agent`. Progress: SB3's own progress bar on a
  terminal; elsewhere one log line (:mod:`logging`, logger ``agents.sb3``) per evaluation.
* :func:`load` reads a saved model and its config back as an :class:`SB3Agent` *without
  unpickling anything from the files* (:mod:`agents.sb3_zip`): SB3's own ``PPO.load`` unpickles
  entries of the zip and so runs any code a crafted zip hides. A plain SB3 zip (``model.save``)
  or an rl-zoo3 zip, without the project's config, loads the same way with the env given:
  ``load(path, env_id="DeckLanding-v0", env_kwargs={...})`` (algorithm inferred from the zip,
  or ``algo=``). Only load models you trust anyway: torch and SB3 remain large attack surfaces.
* ``train(..., log_dir=...)`` writes SB3's ``progress.csv`` (and TensorBoard event files when
  tensorboard is installed) there (:func:`configure_logger`).
* :class:`SB3Agent` makes an SB3 model an agent like the others (``act(obs) -> int``). Its
  :meth:`~SB3Agent.bind` refuses an env whose observations differ from the training env's
  (:func:`observation_mismatch`: the env id, then every setting that defines the observations
  of that env, :func:`observation_settings`: ``obs_mode``, ``decision_dt``, ``lead_times_s``,
  the deck, the approach, the wave-off or hover, the settings that shape the observation
  layout; and the observation space itself, naming the differing bound); split, conditions,
  predictor and costs may differ, and the fixed-wing env's landing limits unless
  ``forecast_intervals=True`` (whose risk fields they define).

CPU only, small networks (two hidden layers of 64), and one torch thread by default: the MLPs are
too small to gain from intra-op threads, and the machine has two cores shared with the env.
The default hyperparameters are :data:`HYPERPARAMS`, the same as the rl-zoo3 files
``agents/hyperparams/{ppo,dqn}.yml`` (a test keeps them equal).
"""

from __future__ import annotations

import copy
import io
import json
import logging
import os
import sys
import time
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import Agent
from agents.evaluation import ENV_IDS, VALIDATION_SEEDS
from agents.provenance import provenance
from agents.sb3_zip import (
    build_model,
    check_model_size,
    model_from_state,
    model_to_state,
    read_config,
    read_model_zip,
    supplies_from_config,
)
from deck_env import ROTORCRAFT_ENV_ID
from predictor._lib.atomic_io import (
    atomic_write_bytes,
    atomic_write_text,
    check_writable_dir,
    check_writable_file,
)
from predictor._lib.jsonable import to_jsonable

_log = logging.getLogger(__name__)

ENV_ID: str = "DeckLanding-v0"
#: The project's envs (the train/test split rule below applies to them).
DECK_ENV_IDS: tuple[str, ...] = ENV_IDS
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


#: Env settings a policy's observations depend on (what an observation means), per env; a
#: model refuses an env that differs in any (:meth:`SB3Agent.bind`). Both envs: the form
#: (``obs_mode``), the time step (``decision_dt``), the forecasts' lead times and the deck
#: (``geometry``: its target point and ramp, where the deck state and the predictions are taken;
#: compared as ``target_x``, ``target_y``, ``ramp_x``, so the wires, a landing limit, may move).
#: The fixed-wing env adds the glideslope (the predicted sink rate and ramp clearance) and the
#: wave-off manoeuvre (``pred_wave_off_clearance``); the rotorcraft env the hover (its height or
#: the sea's rule for it: ``height``, the descent's predictions) and the touchdown limits, which
#: define its ``fc_quiescent_s`` / ``fc_next_quiescent_s`` fields.
OBSERVATION_SETTINGS: dict[str, tuple[str, ...]] = {
    ENV_ID: ("obs_mode", "decision_dt", "lead_times_s", "geometry", "glideslope_deg",
             "wave_off_delay_s", "wave_off_accel", "wave_off_max_climb"),
    ROTORCRAFT_ENV_ID: ("obs_mode", "decision_dt", "lead_times_s", "geometry", "hover_height_m",
                        "hover_clearance_m", "max_sink_rate", "max_roll", "max_pitch"),
}
#: Env settings that shape the observation layout's field bounds and sizes, per env; refused too.
#: Fixed-wing (``deck_env.observation.build_layout``): groove time, touchdown search window,
#: approach budget, through the closure speed approach speed and wind over deck, and
#: ``forecast_intervals`` (four more fields). Rotorcraft (``deck_env.rotorcraft.observation.
#: build_rotorcraft_layout``): the approach (time, speed, glideslope: ``time_to_hover``,
#: ``height``), the hover budget, and the descent, securing and abort, which set the longest
#: descent, abort and forecast horizon (``descent_time``, ``pred_time_to_touchdown``,
#: ``fc_quiescent_s``).
LAYOUT_SETTINGS: dict[str, tuple[str, ...]] = {
    ENV_ID: ("groove_time_s", "touchdown_search_s", "approach_budget", "approach_speed_kn",
             "wind_over_deck_kn", "forecast_intervals"),
    ROTORCRAFT_ENV_ID: ("approach_time_s", "approach_speed_kn", "approach_glideslope_deg",
                        "hover_budget_s", "descent_rate", "reaction_latency_s",
                        "descent_floor_m", "securing_s", "abort_delay_s", "abort_accel",
                        "abort_climb_rate"),
}
#: Fixed-wing settings that define the observation only with ``forecast_intervals=True``: the
#: intervals' coverage (the half-width fields) and the limits and wave-off margin of
#: ``p_unsafe`` / ``p_wave_off_contact`` (``deck_env.forecasts.uncertainty.RiskSpec``); saved
#: and compared only then (without intervals the landing limits may differ).
INTERVAL_SETTINGS: tuple[str, ...] = ("forecast_interval_coverage", "max_sink_rate", "max_roll",
                                      "max_pitch", "min_ramp_clearance", "wave_off_margin_m")


def observation_settings(env_id: str | None) -> tuple[str, ...]:
    """Every setting of ``env_id`` that defines its observations (:data:`OBSERVATION_SETTINGS`,
    :data:`LAYOUT_SETTINGS`, then for ``DeckLanding-v0`` :data:`INTERVAL_SETTINGS`); ``()``
    for other envs (``module:`` prefix ignored)."""
    key = _canonical_id(env_id)
    if key not in OBSERVATION_SETTINGS:
        return ()
    extra = INTERVAL_SETTINGS if key == ENV_ID else ()
    return OBSERVATION_SETTINGS[key] + LAYOUT_SETTINGS[key] + extra


def _algo_class(algo: str) -> Any:
    from stable_baselines3 import DQN, PPO

    classes = {"ppo": PPO, "dqn": DQN}
    key = str(algo).lower()
    if key not in classes:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
    return classes[key]


def config_path(path: str | os.PathLike) -> Path:
    """The JSON config beside a model: ``model.zip`` -> ``model.json``."""
    return model_zip_path(path).with_suffix(".json")


def model_zip_path(path: str | os.PathLike) -> Path:
    """The model file :func:`train` writes for ``path``: ``.zip`` added if missing."""
    p = Path(path)
    return p if p.suffix == ".zip" else p.with_name(p.name + ".zip")


def eval_dir(zip_path: str | os.PathLike) -> Path:
    """Where :func:`train` writes the ``EvalCallback`` files: ``<stem>_eval/``."""
    p = Path(zip_path)
    return p.with_name(p.stem + "_eval")


class SB3Agent(Agent):
    """An SB3 model as an agent: ``act(obs) = model.predict(obs, deterministic)``.

    Pickles by value, so it runs in the evaluation harness's worker processes: the state holds
    the model as zip bytes (``model.save``) plus the model's own objects for the zip's serialized
    entries (spaces, schedules, policy class), carried by the harness's pickle, which is this
    run's own trusted data. Unpickling rebuilds the model with the same loader as :func:`load`
    (members checked, torch weights-only, nothing in the zip unpickled), the serialized entries
    taken from those carried objects instead of a config file (no env is made in the workers).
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

    def bind(self, env: Any) -> None:
        """Refuse an env whose observations differ from the ones the model was trained on
        (``ValueError`` naming every differing setting, :func:`observation_mismatch`)."""
        problems = observation_mismatch(self.config, self.model.observation_space, env)
        if problems:
            what = f"model {self.path}" if self.path else f"this {self.name} model"
            trained_id = _canonical_id(self.config.get("env_id"))
            advice = (f"Evaluate it in {trained_id}" if problems[0].startswith("env id:")
                      else "Evaluate it with the env settings it was trained with (its JSON "
                      "config, field 'env_settings'); split, conditions and predictor may "
                      "differ")
            raise ValueError(f"{what} was trained on observations that differ from this "
                             f"env's: {'; '.join(problems)}. {advice}")

    def act(self, obs: Any) -> int:
        action, _ = self.model.predict(np.asarray(obs), deterministic=self.deterministic)
        return int(np.asarray(action).reshape(-1)[0])

    def __getstate__(self) -> dict:
        blob, supplies = model_to_state(self.model, f"the state of {self!r}")
        state = self.__dict__.copy()
        state["model"] = (type(self.model).__name__.lower(), blob, supplies)
        return state

    def __setstate__(self, state: dict) -> None:
        algo, blob, supplies = state["model"]
        state["model"] = model_from_state(blob, supplies, _algo_class(algo),
                                          f"the pickled state of an SB3Agent ({algo})")
        self.__dict__.update(state)

    def __repr__(self) -> str:
        where = f", path={self.path!r}" if self.path else ""
        return f"SB3Agent({self.name}{where})"


def _canonical_id(env_id: Any) -> str | None:
    """A Gymnasium id without its ``module:`` prefix (``"deck_env:DeckLanding-v0"`` is
    ``"DeckLanding-v0"``), or None."""
    if env_id is None:
        return None
    return str(env_id).rpartition(":")[2]


def _deck_position(geometry: Any) -> dict[str, float]:
    """The part of a ``geometry`` setting (a preset name or a ``LandingGeometry``) the
    observations depend on: the target point and the ramp (not the wires, a landing limit)."""
    from deck_env.approach import LandingGeometry

    g = LandingGeometry.preset(geometry)
    return {"target_x": float(g.target_x), "target_y": float(g.target_y),
            "ramp_x": float(g.ramp_x)}


def env_settings(config: Any) -> dict[str, Any]:
    """The observation-defining settings (:func:`observation_settings`) of an env's config
    (``DeckLandingConfig`` or ``RotorcraftConfig``, by its ``ENV_ID``) as JSON data (what
    :func:`train` saves as ``env_settings``): ``geometry`` as its deck position, the interval
    settings only with ``forecast_intervals=True``; ``{}`` for another env's config."""
    env_id = getattr(config, "ENV_ID", None)
    keys = observation_settings(env_id)
    if env_id == ENV_ID and not config.forecast_intervals:
        keys = tuple(k for k in keys if k not in INTERVAL_SETTINGS)
    return to_jsonable({k: _deck_position(config.geometry) if k == "geometry"
                        else getattr(config, k) for k in keys})


def _trained_settings(config: Mapping[str, Any]) -> dict[str, Any] | None:
    """The settings a model was trained with: the env's defaults updated with the saved
    ``env_kwargs`` (what configs saved before ``env_settings``, or before a setting joined it,
    leave out), updated with the config's ``env_settings`` (saved by :func:`train`, resolved);
    None for other envs or when neither gives them."""
    env_id = _canonical_id(config.get("env_id"))
    if env_id not in OBSERVATION_SETTINGS:
        return None
    from deck_env import config_class

    try:
        defaults = env_settings(config_class(env_id)(**dict(config.get("env_kwargs") or {})))
    except (TypeError, ValueError):
        defaults = None
    saved = config.get("env_settings")
    if not isinstance(saved, Mapping):
        return defaults
    if defaults is not None and saved.get("forecast_intervals", False) != defaults.get(
            "forecast_intervals", False):  # the defaults' interval settings would not apply
        defaults = {k: v for k, v in defaults.items() if k not in INTERVAL_SETTINGS}
    return {**(defaults or {}), **dict(saved)}


def _env_id_of(env: Any) -> str | None:
    """The id of a made env: its spec's (``gymnasium.make``), else the env class's ``ENV_ID``
    (an env built directly); None if neither says."""
    spec_id = _canonical_id(getattr(getattr(env, "spec", None), "id", None))
    if spec_id is not None:
        return spec_id
    own = getattr(getattr(env, "unwrapped", env), "ENV_ID", None)
    return own if isinstance(own, str) else None


def _number(v: Any) -> str:
    return f"{float(v):.6g}"


def _layout_field(env: Any, index: int, size: int) -> str:
    """`` (field NAME)`` of an index of a flat observation of ``size`` elements in the env's
    layout (when it has that size: no wrapper changed the observation), or ``""``."""
    layout = getattr(getattr(env, "unwrapped", env), "layout", None)
    if getattr(layout, "size", None) != size:
        return ""
    for name, sl in (getattr(layout, "slices", None) or {}).items():
        if sl.start <= index < sl.stop:
            return f" (field {name})"
    return ""


def space_difference(trained: Any, current: Any, env: Any = None, where: str = "") -> str | None:
    """How the observation space ``current`` (the env's) differs from ``trained`` (the
    model's): the first of the space type, a ``Dict``'s keys (then each field's space), the
    shape, the dtype, a ``Box``'s bound (``low`` or ``high``: the first differing index, with
    its layout field when ``env`` has a flat ``layout``, the two values and how many elements
    differ) or a ``Discrete``'s ``n`` / ``start``; None when they are equal."""
    from gymnasium import spaces

    if type(trained) is not type(current):
        return (f"{where}the model's is a {type(trained).__name__} space, the env's a "
                f"{type(current).__name__}")
    if isinstance(trained, spaces.Dict):
        a, b = list(trained.spaces), list(current.spaces)
        if a != b:
            return f"{where}the model's fields are {a}, the env's {b}"
        for key in a:
            found = space_difference(trained[key], current[key], None, f"{where}field {key}: ")
            if found:
                return found
        return None
    if isinstance(trained, spaces.Box):
        if trained.shape != current.shape:
            return f"{where}shape: model {trained.shape}, env {current.shape}"
        if trained.dtype != current.dtype:
            return f"{where}dtype: model {trained.dtype}, env {current.dtype}"
        for bound in ("low", "high"):
            a = np.asarray(getattr(trained, bound), dtype=np.float64)
            b = np.asarray(getattr(current, bound), dtype=np.float64)
            differ = ~((a == b) | (np.isnan(a) & np.isnan(b)))
            if differ.any():
                i = tuple(int(x) for x in np.argwhere(differ)[0])
                index = i[0] if len(i) == 1 else i
                field = _layout_field(env, i[0], a.size) if a.ndim == 1 else ""
                n = int(differ.sum())
                more = f" ({n} elements of {bound} differ)" if n > 1 else ""
                return (f"{where}bound {bound}[{index}]{field}: model {_number(a[i])}, env "
                        f"{_number(b[i])}{more}")
        return None
    if isinstance(trained, spaces.Discrete):
        for name in ("n", "start"):
            x, y = int(getattr(trained, name)), int(getattr(current, name))
            if x != y:
                return f"{where}Discrete {name}: model {x}, env {y}"
        return None
    return None if trained == current else f"{where}model {trained}, env {current}"


def observation_mismatch(config: Mapping[str, Any], observation_space: Any,
                         env: Any) -> list[str]:
    """How the observations of ``env`` differ from those a model was trained on: the env id
    alone if it differs (a model acts only in its own env), else one entry per differing
    setting (:func:`observation_settings` of the env) or, if none of these explains it, the
    observation space (:func:`space_difference`: which bound, index and values); empty when
    they match.

    ``config`` is the model's config (:func:`train`), ``observation_space`` the model's. Split,
    conditions, predictor, costs and (in the fixed-wing env without ``forecast_intervals``)
    landing limits are not compared: they may differ.
    """
    problems = []
    trained_id = _canonical_id(config.get("env_id"))
    env_id = _env_id_of(env)
    if trained_id is not None and env_id is not None and trained_id != env_id:
        return [f"env id: model {trained_id!r}, env {env_id!r} (a model acts only in the env "
                "it was trained in)"]
    trained = _trained_settings(config)
    env_config = getattr(getattr(env, "unwrapped", env), "config", None)
    if (trained is not None and env_config is not None
            and getattr(env_config, "ENV_ID", None) == trained_id):
        current = env_settings(env_config)
        layout = LAYOUT_SETTINGS[trained_id]
        for key in observation_settings(trained_id):
            if key in trained and key in current and trained[key] != current[key]:
                what = f"{key} (observation layout)" if key in layout else key
                problems.append(f"{what}: model {trained[key]!r}, env {current[key]!r}")
    space = getattr(env, "observation_space", None)
    if not problems and space is not None:
        found = space_difference(observation_space, space, env)
        if found:
            problems.append(f"observation space: {found}")
    return problems


# -- the training setup (train and agents.policy.train_policy) ------------------------------


def training_params(defaults: Mapping[str, Any], hyperparams: Mapping[str, Any] | None,
                    total_timesteps: int | None, n_envs: int | None, rollout: bool
                    ) -> tuple[dict[str, Any], int, int]:
    """``(params, total timesteps, n_envs)`` of a run: ``defaults`` updated with
    ``hyperparams``, the budget (default: their ``n_timesteps`` and ``n_envs``) taken out; with
    ``rollout`` (PPO) the rollout and minibatch shrunk to fit a short budget."""
    params = copy.deepcopy(dict(defaults))
    params.update(copy.deepcopy(dict(hyperparams or {})))
    n_envs = int(n_envs if n_envs is not None else params.pop("n_envs"))
    params.pop("n_envs", None)
    total = int(total_timesteps if total_timesteps is not None else params.pop("n_timesteps"))
    params.pop("n_timesteps", None)
    if rollout and total >= 1 and n_envs >= 1:
        # A PPO minibatch cannot exceed the rollout; shrink for short smoke runs.
        params["n_steps"] = max(8, min(int(params["n_steps"]), total // n_envs or 8))
        params["batch_size"] = min(int(params["batch_size"]), params["n_steps"] * n_envs)
    return params, total, n_envs


def checked_model_path(path: str | os.PathLike | None) -> Path | None:
    """The model file of ``path`` (:func:`model_zip_path`) after checking that it and its
    config can be written (before the long work); None for ``path=None``."""
    if path is None:
        return None
    zip_path = model_zip_path(path)
    for target in (zip_path, config_path(zip_path)):
        check_writable_file(target, "model path")
    return zip_path


def make_training_env(env_id: str, env_kwargs: Mapping[str, Any], n_envs: int, seed: int,
                      **wrapper: Any) -> Any:
    """SB3's ``make_vec_env`` of ``n_envs`` envs seeded from ``seed`` (``wrapper``: its
    ``wrapper_class`` and ``wrapper_kwargs``); this project's envs registered first."""
    from stable_baselines3.common.env_util import make_vec_env

    if env_id in DECK_ENV_IDS:
        import deck_env  # noqa: F401  (registers the envs)
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=dict(env_kwargs), **wrapper)


#: Env settings of the run, not of the model: never saved in its config (the display).
RUN_SETTINGS: frozenset[str] = frozenset({"progress"})


def _saved(key: str, value: Any) -> bool:
    """An env setting the model's config keeps: plain data that names no file or code
    (:func:`agents.sb3_zip.check_config_settings` refuses the others when loading) and is not
    a setting of the run (:data:`RUN_SETTINGS`)."""
    from agents.sb3_zip import check_config_settings

    if key in RUN_SETTINGS:
        return False
    if not is_plain(value):
        return False
    try:
        check_config_settings({key: to_jsonable(value)}, "config")  # a Path as saved: a str
    except ValueError:
        return False
    return True


def training_config(algo: str, env_id: str, env_kwargs: Mapping[str, Any], *, total: int,
                    n_envs: int, seed: int, policy: str, params: Mapping[str, Any],
                    torch_threads: int, wall: float, env: Mapping[str, Any] | None = None,
                    setup: Mapping[str, Any] | None = None,
                    result: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A trained model's JSON config: the algorithm, the env (its plain ``env_kwargs``, the
    others' reprs, then ``env``), the budget and hyperparameters (then ``setup``), the run's
    threads and speed (then ``result``) and the provenance."""
    return to_jsonable({
        "algo": algo,
        "env_id": env_id,
        "env_kwargs": {k: v for k, v in env_kwargs.items() if _saved(k, v)},
        "env_kwargs_not_saved": {k: repr(v) for k, v in env_kwargs.items()
                                 if not _saved(k, v) and k not in RUN_SETTINGS},
        **dict(env or {}),
        "total_timesteps": total,
        "n_envs": n_envs,
        "seed": int(seed),
        "policy": policy,
        "hyperparams": params,
        **dict(setup or {}),
        "torch_threads": int(torch_threads),
        "wall_time_s": round(wall, 2),
        "timesteps_per_s": round(total / wall, 1) if wall > 0 else None,
        **dict(result or {}),
        "versions": provenance(),
    })


def save_model(model: Any, zip_path: Path, config: Mapping[str, Any]) -> None:
    """Write the model's zip and its JSON config beside it, each atomically."""
    buf = io.BytesIO()
    model.save(buf)
    atomic_write_bytes(zip_path, buf.getvalue())
    atomic_write_text(config_path(zip_path), json.dumps(config, indent=2) + "\n")


def log_formats() -> list[str]:
    """SB3 logger formats :func:`configure_logger` writes: ``csv``, and ``tensorboard`` when the
    ``tensorboard`` package is installed."""
    import importlib.util

    return ["csv"] + (["tensorboard"] if importlib.util.find_spec("tensorboard") else [])


def check_log_dir(log_dir: str | os.PathLike | None) -> Path | None:
    """``log_dir`` as a path after checking it can be written (before the long work); None for
    None."""
    if log_dir is None:
        return None
    folder = Path(log_dir)
    check_writable_dir(folder, "log directory")
    return folder


def configure_logger(model: Any, log_dir: str | os.PathLike | None) -> None:
    """Point ``model``'s SB3 logger at ``log_dir`` (``progress.csv``, plus TensorBoard event
    files when tensorboard is installed, :func:`log_formats`). ``None``: a logger that writes no
    file (stdout with ``verbose >= 1``, as SB3's default), unless the model logs to TensorBoard
    (``tensorboard_log``: SB3's own then). SB3's default logger would create an empty
    ``SB3-<date>`` folder in the temporary folder on every ``learn``."""
    if log_dir is None:
        if getattr(model, "tensorboard_log", None) is None:
            from stable_baselines3.common.logger import HumanOutputFormat, Logger

            formats = [HumanOutputFormat(sys.stdout)] if int(model.verbose) >= 1 else []
            model.set_logger(Logger(folder=None, output_formats=formats))
        return
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(str(log_dir), log_formats()))


def _evaluation_logger(n_eval_episodes: int) -> Any:
    """An SB3 callback for ``EvalCallback(callback_after_eval=...)``: one log line per evaluation
    (the progress report off a terminal)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class _LogEvaluation(BaseCallback):
        def _on_step(self) -> bool:
            evaluation = self.parent
            _log.info("evaluation at %d timesteps: mean reward %.4g over %d episodes (best %.4g)",
                      self.num_timesteps, evaluation.last_mean_reward, n_eval_episodes,
                      evaluation.best_mean_reward)
            return True

    return _LogEvaluation()


def is_plain(value: Any) -> bool:
    """Whether ``value`` is data :func:`to_jsonable` converts without loss of meaning (JSON
    types, numpy scalars, paths, and lists/tuples/str-keyed dicts of them)."""
    if value is None or isinstance(value, (bool, int, float, str, np.generic, os.PathLike)):
        return True
    if isinstance(value, (list, tuple)):
        return all(is_plain(v) for v in value)
    if isinstance(value, Mapping):
        return all(isinstance(k, str) and is_plain(v) for k, v in value.items())
    return False


def _best_keeper() -> Any:
    """A ``callback_on_new_best`` of SB3's ``EvalCallback``: a copy of the policy's parameters
    at each new best validation evaluation (``state``, at ``timestep``), so :func:`train`
    returns the model the evaluation selected, not the last one."""
    from stable_baselines3.common.callbacks import BaseCallback

    class KeepBest(BaseCallback):
        state: dict[str, Any] | None = None
        timestep: int | None = None

        def _on_step(self) -> bool:
            self.state = copy.deepcopy(self.model.policy.state_dict())
            self.timestep = int(self.model.num_timesteps)
            return True

    return KeepBest()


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
    log_dir: str | os.PathLike | None = None,
) -> SB3Agent:
    """Train ``algo`` ("ppo" or "dqn") and return it as an :class:`SB3Agent`: the model at
    the best validation evaluation (``EvalCallback``, every ``eval_freq`` timesteps; its
    timestep is ``config["selected_timestep"]``), or the last one when ``eval_freq=0``.

    Args:
        env_kwargs: ``gymnasium.make`` kwargs; for this project's envs the training envs use
            ``split="train"`` (unless given) and the ``EvalCallback`` env, which selects the
            best model, ``split="validation"`` (always: selection never sees the test split). The
            config records them for :func:`load`; values that are not plain data (objects such
            as a motion record) are listed under ``env_kwargs_not_saved`` instead.
        total_timesteps, n_envs: default from :data:`HYPERPARAMS`.
        seed: seeds the vector env, the evaluation env and the algorithm (reproducible).
        path: where to save the model (``.zip`` added if missing) and its ``.json`` config, each
            written atomically (temporary file + rename); the ``EvalCallback`` logs and best
            model go to ``<stem>_eval/``. ``None``: not saved.
        hyperparams: overrides of :data:`HYPERPARAMS`.
        eval_freq: evaluate every this many total timesteps (across envs); 0 disables.
        progress: SB3's progress bar (``progress_bar=True``, tqdm + rich) when stderr is a
            terminal; otherwise one ``logging`` INFO line per evaluation. False: neither.
        torch_threads: ``torch.set_num_threads`` during training.
        env_id: ``"DeckLandingRotorcraft-v0"``, or another Gymnasium id (e.g. ``CartPole-v1``
            for smoke tests).
        log_dir: SB3's training log: ``progress.csv`` (and TensorBoard event files when
            tensorboard is installed) in this directory (:func:`configure_logger`), checked
            before training. ``None``: no log file (stdout with ``verbose``).
    """
    import torch
    from stable_baselines3.common.callbacks import EvalCallback

    cls = _algo_class(algo)
    algo = algo.lower()
    params, total, n_envs = training_params(HYPERPARAMS[algo], hyperparams, total_timesteps,
                                            n_envs, rollout=algo == "ppo")
    if total < 1:
        raise ValueError(f"total_timesteps must be >= 1, got {total}")
    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    if torch_threads < 1:
        raise ValueError(f"torch_threads must be >= 1, got {torch_threads}")
    if algo == "dqn":
        params["learning_starts"] = min(int(params["learning_starts"]), max(1, total // 10))
    policy = params.pop("policy")

    train_kwargs = dict(env_kwargs or {})
    eval_kwargs = dict(train_kwargs)
    if env_id in DECK_ENV_IDS:
        train_kwargs.setdefault("split", "train")
        eval_kwargs["split"] = "validation"

    zip_path = checked_model_path(path)  # output paths checked before the long work
    eval_folder = None
    if zip_path is not None:
        eval_folder = eval_dir(zip_path)
        if eval_freq > 0:
            check_writable_dir(eval_folder, "evaluation log directory")
    log_folder = check_log_dir(log_dir)

    torch.set_num_threads(int(torch_threads))
    venv = make_training_env(env_id, train_kwargs, n_envs, seed)
    # the evaluation env's first episode seed: from the validation seeds for this project's envs
    eval_seed = (VALIDATION_SEEDS[0] if env_id in DECK_ENV_IDS else 1_000_000) + seed
    eval_env = make_training_env(env_id, eval_kwargs, 1, eval_seed)
    settings = (env_settings(venv.get_attr("config", [0])[0])
                if _canonical_id(env_id) in OBSERVATION_SETTINGS else None)
    show_bar = bool(progress) and sys.stderr.isatty()
    callbacks = []
    eval_cb = None
    keeper = _best_keeper()
    if eval_freq > 0:
        eval_cb = EvalCallback(
            eval_env,
            n_eval_episodes=int(n_eval_episodes),
            eval_freq=max(1, int(eval_freq) // n_envs),
            best_model_save_path=None if eval_folder is None else str(eval_folder),
            log_path=None if eval_folder is None else str(eval_folder),
            deterministic=True,
            verbose=0,
            callback_on_new_best=keeper,
            callback_after_eval=(_evaluation_logger(int(n_eval_episodes))
                                 if progress and not show_bar else None),
        )
        callbacks.append(eval_cb)
    model = cls(policy, venv, seed=seed, device="cpu", verbose=verbose, **params)
    configure_logger(model, log_folder)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        if show_bar:  # SB3's bar is tqdm.rich, which warns it is experimental on every run
            from tqdm import TqdmExperimentalWarning

            warnings.simplefilter("ignore", TqdmExperimentalWarning)
        model.learn(total_timesteps=total, callback=callbacks, progress_bar=show_bar)
    wall = time.perf_counter() - t0
    if keeper.state is not None:  # the selected model, not the last
        model.policy.load_state_dict(keeper.state)
    config = training_config(
        algo, env_id, train_kwargs, total=total, n_envs=n_envs, seed=seed, policy=policy,
        params=params, torch_threads=torch_threads, wall=wall,
        # what the observations depend on, resolved (defaults included): SB3Agent.bind checks it
        env=None if settings is None else {"env_settings": settings},
        result={"last_eval_mean_reward": None if eval_cb is None
                else float(eval_cb.last_mean_reward),
                "best_eval_mean_reward": None if eval_cb is None
                else float(eval_cb.best_mean_reward),
                "selected_timestep": keeper.timestep})
    agent = SB3Agent(model, config=config, path=zip_path)
    if zip_path is not None:
        save_model(model, zip_path, config)
    venv.close()
    eval_env.close()
    return agent


def _vecnormalize_file(zip_path: Path) -> Path | None:
    """The ``vecnormalize.pkl`` rl-zoo3 saves beside a run's models (``<run>/`` or
    ``<run>/<env id>/``), if any: such a model expects normalised observations."""
    folder = zip_path.parent
    found = [folder / "vecnormalize.pkl", *sorted(folder.glob("*/vecnormalize.pkl"))]
    return next((f for f in found if f.is_file()), None)


def load(path: str | os.PathLike, deterministic: bool = True, *, env_id: str | None = None,
         env_kwargs: Mapping[str, Any] | None = None, algo: str | None = None) -> SB3Agent:
    """Load a model (``.zip`` optional) as an :class:`SB3Agent`, without unpickling anything
    from the files.

    **With the project's config** (the JSON :func:`train` saves beside the model,
    :func:`config_path`): the config gives the algorithm, and the env (``env_id``,
    ``env_kwargs``) whose observation and action spaces replace the pickled ones in the zip; the
    policy class comes from the algorithm's ``policy_aliases[policy]`` and schedules from the
    saved hyperparameters (the full list: :data:`agents.sb3_zip.SUPPLIED`). ``env_id``,
    ``env_kwargs`` and ``algo`` may be given then only if they agree with the config: the same
    env id (``module:`` prefix ignored), ``env_kwargs`` a subset of the config's with equal
    values, the same algorithm; anything else is a ``ValueError`` (the config decides, and a
    differing value would be ignored otherwise).

    **Without it** (a plain SB3 zip as ``model.save()`` writes it, or an rl-zoo3 zip; rl-zoo3's
    ``config.yml``/``args.yml`` are not read): ``env_id`` is required and ``env_kwargs``
    (default ``{}``) are the caller's choice; the spaces come from
    ``gymnasium.make(env_id, **env_kwargs)`` and must match what the zip records in plain JSON
    (type, shape, dtype, ``n``, a Box's bounds), else ``ValueError``. The algorithm is ``algo``
    (``"ppo"`` or ``"dqn"``) or inferred from the policy class the zip records in plain JSON
    next to its pickled payload (:func:`agents.sb3_zip.infer_algo`): a
    ``stable_baselines3.dqn.policies`` class is DQN; an ``ActorCriticPolicy`` (or its CNN /
    multi-input variants) of ``stable_baselines3.common.policies`` is PPO (A2C saves the same
    policy classes and would match too: A2C is not supported, :data:`ALGOS` has no ``"a2c"``,
    and an A2C zip is read as PPO); sb3-contrib's maskable policies are MaskablePPO, which this
    loader refuses (the project's MaskablePPO policies load with
    :func:`agents.policy.load_policy` and their config). Anything else is a ``ValueError``
    asking for ``algo=``; a given ``algo`` must own the zip's policy class. Schedules
    (learning rate, clip ranges) do
    not matter for evaluation: they become constants, the zip's plain value where it records
    one, else SB3's default (:data:`agents.sb3_zip.SCHEDULE_DEFAULTS`; a linear schedule becomes
    its start value), and DQN's ``train_freq`` SB3's default; the agent's ``config["supplied"]``
    says what each entry was replaced with (:func:`agents.sb3_zip.supplies_from_env`). A zip
    beside an rl-zoo3 ``vecnormalize.pkl`` is refused: its observation statistics are a pickle
    this loader does not read, and without them the model would see unnormalised observations.
    The agent's config records ``env_id``, the plain ``env_kwargs`` and, for this project's
    envs, the resolved observation settings, so :meth:`SB3Agent.bind` refuses an env whose
    observations differ from the ones given here.

    Torch weights load with ``weights_only=True``. Only load models you trust anyway: this
    closes the pickle hole, but torch and SB3 remain large attack surfaces.

    Raises ``FileNotFoundError`` if there is no such file; ``ValueError`` naming the file (and
    the field or entry) if the config is missing and no ``env_id`` is given, the config is not
    valid JSON or has a field of the wrong type, the zip is not an SB3 PPO/DQN model, holds
    members SB3 does not write, holds a serialized entry that cannot be replaced safely, or does
    not match its config or the given env.
    """
    zip_path = model_zip_path(path)
    if not zip_path.is_file():
        if Path(path).is_file():
            zip_path = Path(path)
        else:
            raise FileNotFoundError(f"no model file {zip_path}")
    cfg_file = config_path(zip_path)
    config = read_config(cfg_file)
    check_model_size(zip_path)
    zipped = read_model_zip(zip_path.read_bytes(), f"model {zip_path}")
    if config is None:
        if env_id is None:
            raise ValueError(
                f"model {zip_path}: its config {cfg_file} is missing; for a plain SB3 or rl-zoo3 "
                "zip pass env_id= (and env_kwargs=, algo= if needed) to load it, e.g. "
                "load(path, env_id='DeckLanding-v0'); the project's config gives the algorithm "
                "and the env (fields 'algo', 'env_id', 'env_kwargs', 'policy', 'hyperparams') "
                "from which the observation/action spaces and schedules are rebuilt instead of "
                "unpickled"
            )
        return _load_plain(zip_path, zipped, deterministic, env_id, env_kwargs, algo)
    _check_agrees(config, cfg_file, env_id, env_kwargs, algo)
    if "algo" not in config:
        raise ValueError(f"model config {cfg_file}: field 'algo' is missing (one of "
                         f"{', '.join(ALGOS)})")
    if str(config["algo"]).lower() not in ALGOS:
        raise ValueError(f"model config {cfg_file}: field 'algo' is {config['algo']!r}; "
                         f"choose one of {', '.join(ALGOS)}")
    cls = _algo_class(config["algo"])
    supplies = supplies_from_config(zipped, cls, config, cfg_file)
    model = build_model(zipped, cls, supplies)
    return SB3Agent(model, config=config, deterministic=deterministic, path=zip_path)


def _check_agrees(config: Mapping[str, Any], cfg_file: Path, env_id: str | None,
                  env_kwargs: Mapping[str, Any] | None, algo: str | None) -> None:
    """``env_id``/``env_kwargs``/``algo`` given to :func:`load` with a config must agree with
    it (:func:`load`); ``ValueError`` naming the config field otherwise."""
    why = "the config beside the model decides; drop the argument or fix the config"
    if env_id is not None and _canonical_id(env_id) != _canonical_id(config.get("env_id")):
        raise ValueError(f"model config {cfg_file}: field 'env_id' is "
                         f"{config.get('env_id')!r}, but env_id={env_id!r} was given ({why})")
    if algo is not None and str(algo).lower() != str(config.get("algo", "")).lower():
        raise ValueError(f"model config {cfg_file}: field 'algo' is {config.get('algo')!r}, "
                         f"but algo={algo!r} was given ({why})")
    saved = config.get("env_kwargs") or {}
    for key, value in dict(env_kwargs or {}).items():
        if key not in saved:
            raise ValueError(f"model config {cfg_file}: field 'env_kwargs.{key}' is absent, but "
                             f"env_kwargs gives {key}={value!r} ({why}; give evaluation "
                             "settings to the evaluation env instead)")
        if to_jsonable(value) != saved[key]:
            raise ValueError(f"model config {cfg_file}: field 'env_kwargs.{key}' is "
                             f"{saved[key]!r}, but env_kwargs gives {key}={value!r} ({why})")


def _load_plain(zip_path: Path, zipped: Any, deterministic: bool, env_id: str,
                env_kwargs: Mapping[str, Any] | None, algo: str | None) -> SB3Agent:
    """:func:`load` of a zip without the project's config (see there)."""
    from agents.sb3_zip import infer_algo, supplies_from_env

    where = f"model {zip_path}"
    if not isinstance(env_id, str) or not env_id:
        raise ValueError(f"{where}: env_id must be a Gymnasium id (a string), got {env_id!r}")
    if env_kwargs is not None and not isinstance(env_kwargs, Mapping):
        raise ValueError(f"{where}: env_kwargs must be a mapping, got {env_kwargs!r}")
    env_kwargs = dict(env_kwargs or {})
    inferred = infer_algo(zipped) if algo is None else str(algo).lower()
    if inferred not in ALGOS:
        raise ValueError(
            f"{where}: its algorithm is {inferred!r}{' (inferred)' if algo is None else ''}; "
            f"this loader supports {', '.join(ALGOS)} (a MaskablePPO policy of this project "
            "loads with agents.policy.load_policy and its config)")
    stats = _vecnormalize_file(zip_path)
    if stats is not None:
        raise ValueError(
            f"{where}: {stats} lies beside it: the model was trained on VecNormalize-d "
            "observations whose statistics are a pickle, which this loader never reads; "
            "retrain without normalize (or with the project's train_policy, which keeps them "
            "as JSON)")
    cls = _algo_class(inferred)
    supplies, how = supplies_from_env(zipped, cls, env_id, env_kwargs)
    model = build_model(zipped, cls, supplies)
    settings = how["settings"]
    config: dict[str, Any] = {
        "algo": inferred,
        "env_id": env_id,
        # as training_config: plain settings only, files and objects listed by repr
        "env_kwargs": {k: v for k, v in env_kwargs.items() if _saved(k, v)},
        "env_kwargs_not_saved": {k: repr(v) for k, v in env_kwargs.items()
                                 if not _saved(k, v) and k not in RUN_SETTINGS},
        "source": "plain SB3/rl-zoo3 zip (no project config): env given to load",
        "supplied": how["supplied"],
    }
    if settings is not None and _canonical_id(env_id) in OBSERVATION_SETTINGS:
        config["env_settings"] = env_settings(settings)
    return SB3Agent(model, config=to_jsonable(config), deterministic=deterministic,
                    path=zip_path)
