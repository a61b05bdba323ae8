"""Reading a Stable-Baselines3 model zip without unpickling anything from it.

Why: an SB3 zip stores the model's attributes in a JSON member ``data``; the attributes JSON
cannot hold (spaces, schedules, the policy class, numpy arrays, deques) are stored as cloudpickle
payloads (``{":type:": ..., ":serialized:": base64}``), and ``PPO.load`` unpickles every one of
them, so a crafted zip runs code the moment it is loaded. Here nothing from the file is
unpickled:

1. :func:`read_model_zip` opens the archive in memory and refuses members SB3 2.9 does not write
   for PPO/DQN (:data:`TENSOR_MEMBERS`, :data:`TEXT_MEMBERS`, ``data``), duplicates and
   oversized archives; parses ``data`` with :mod:`json` (duplicate keys, and attributes SB3
   never saves such as ``policy`` or ``device``, refused) and lists every serialized entry by
   SB3's own test (a top-level object with a ``":serialized:"`` key). Plain JSON entries pass:
   SB3 copies them onto the model as numbers, strings, lists and dicts, which cannot run code.
2. :func:`supplies_from_config` builds a replacement for *every* serialized entry from the JSON
   config saved beside the model (:data:`SUPPLIED`): the spaces from the env the config names,
   the policy class from the algorithm's ``policy_aliases``, schedules as constants from the
   saved hyperparameters. An entry it has no safe replacement for, or whose recorded type is not
   the one expected, is refused with a ``ValueError`` naming the entry. The rebuilt spaces are
   checked against the shape, dtype and size the zip records in plain JSON.
   Without a config (a plain SB3 zip as ``model.save()`` writes it, or an rl-zoo3 zip),
   :func:`supplies_from_env` builds them from an env the caller names and the zip's plain
   JSON: the policy class by the module and name recorded next to its payload
   (:func:`policy_class_name`, which also gives the algorithm, :func:`infer_algo`), schedules
   as constants (the zip's plain value where recorded, else SB3's default), the spaces checked
   against the zip's plain record including a Box's bounds.
3. :func:`build_model` loads each ``.pth`` member with ``torch.load(weights_only=True)`` (as SB3
   2.9's ``load_from_zip_file`` does too; this check keeps it so if SB3 changes), then hands SB3
   a copy of the archive whose serialized payloads are *removed*, with the replacements as
   ``custom_objects``: SB3 then has nothing to unpickle.

This closes the pickle hole, not every hole: torch's weights-only unpickler and SB3's model
construction (e.g. a forged ``policy_kwargs`` asking for a huge network) remain large attack
surfaces. Only load models you trust anyway.
"""

from __future__ import annotations

import functools
import inspect
import io
import json
import math
import re
import zipfile
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "MAX_JSON_DEPTH",
    "MAX_UNCOMPRESSED_BYTES",
    "SUPPLIED",
    "TENSOR_MEMBERS",
    "TEXT_MEMBERS",
    "ModelZip",
    "build_model",
    "check_model_size",
    "check_no_shadowing",
    "env_spaces",
    "infer_algo",
    "policy_class_name",
    "model_from_state",
    "model_to_state",
    "read_config",
    "read_model_zip",
    "supplies_from_config",
    "supplies_from_env",
]

#: Torch members SB3 2.9 writes for PPO and DQN (state dicts of ``policy`` and
#: ``policy.optimizer``, and ``pytorch_variables``); loaded weights-only.
TENSOR_MEMBERS: frozenset[str] = frozenset(
    {"policy.pth", "policy.optimizer.pth", "pytorch_variables.pth"}
)
#: Text members SB3 writes and never parses when loading; accepted and not read.
TEXT_MEMBERS: frozenset[str] = frozenset({"_stable_baselines3_version", "system_info.txt"})
_REQUIRED_MEMBERS: tuple[str, ...] = ("data", "policy.pth")
#: Serialized entries every SB3 model has (SB3 refuses to load without the spaces).
_REQUIRED_SERIALIZED: tuple[str, ...] = ("policy_class", "observation_space", "action_space")
#: Attributes SB3 never saves (``_excluded_save_params`` of PPO/DQN, torch modules): a ``data``
#: entry of that name would overwrite live state when SB3 copies ``data`` into the model.
_NEVER_SAVED: frozenset[str] = frozenset(
    {"policy", "device", "env", "replay_buffer", "rollout_buffer", "_vec_normalize_env",
     "_logger", "_custom_logger", "q_net", "q_net_target"}
)
#: Limit on the declared uncompressed size of an archive (our models are well under 1 MB).
MAX_UNCOMPRESSED_BYTES: int = 256 * 2**20
#: Deepest nesting of lists and objects a model's JSON (its ``data`` member, its config) may
#: have: SB3's ``data`` and our configs nest a few levels (a space's bounds, ``policy_kwargs``'
#: ``net_arch``); deeper is refused with a ``ValueError`` (and :mod:`json`'s ``RecursionError``
#: on thousands of levels is turned into one), never handed on to code that recurses.
MAX_JSON_DEPTH: int = 64

#: Serialized entries :func:`supplies_from_config` replaces, and how (for the docs and errors).
SUPPLIED: dict[str, str] = {
    "observation_space": "the env's space: gymnasium.make(config env_id, **config env_kwargs)",
    "action_space": "the env's space, as observation_space",
    "policy_class": "the algorithm's policy_aliases[config policy]",
    "learning_rate": "config hyperparams.learning_rate (a number: constant rate)",
    "lr_schedule": "a constant FloatSchedule of the learning rate",
    "clip_range": "config hyperparams.clip_range (a number; PPO makes it a constant schedule)",
    "clip_range_vf": "config hyperparams.clip_range_vf (a number)",
    "exploration_schedule": "LinearSchedule of the data's exploration_{initial_eps,final_eps,"
                            "fraction} (DQN rebuilds it from them anyway)",
    "train_freq": "TrainFreq of config hyperparams.train_freq (n or [n, 'step'|'episode'])",
    "rollout_buffer_class": "None: SB3's default buffer (buffers are not saved)",
    "replay_buffer_class": "None: SB3's default buffer (buffers are not saved)",
    "_last_obs": "None (training state; SB3 resets the env when training resumes)",
    "_last_original_obs": "None (training state)",
    "_last_episode_starts": "None (training state)",
    "ep_info_buffer": "an empty deque of the data's _stats_window_size (episode statistics)",
    "ep_success_buffer": "an empty deque, as ep_info_buffer",
}

_SCHEDULE_TYPE = "<class 'stable_baselines3.common.utils.FloatSchedule'>"
_CLASS_TYPE = "<class 'abc.ABCMeta'>"
_ARRAY_TYPES = ("<class 'numpy.ndarray'>", "<class 'dict'>", "<class 'collections.OrderedDict'>")
#: ``":type:"`` an entry must record (SB3 2.9 writes these); spaces are checked on the object.
_EXPECTED_TYPES: dict[str, tuple[str, ...]] = {
    "policy_class": (_CLASS_TYPE,),
    "learning_rate": (_SCHEDULE_TYPE, "<class 'function'>"),
    "lr_schedule": (_SCHEDULE_TYPE,),
    "clip_range": (_SCHEDULE_TYPE,),
    "clip_range_vf": (_SCHEDULE_TYPE,),
    "exploration_schedule": ("<class 'stable_baselines3.common.utils.LinearSchedule'>",),
    "train_freq": ("<class 'stable_baselines3.common.type_aliases.TrainFreq'>",),
    "rollout_buffer_class": (_CLASS_TYPE,),
    "replay_buffer_class": (_CLASS_TYPE,),
    "_last_obs": _ARRAY_TYPES,
    "_last_original_obs": _ARRAY_TYPES,
    "_last_episode_starts": ("<class 'numpy.ndarray'>",),
    "ep_info_buffer": ("<class 'collections.deque'>",),
    "ep_success_buffer": ("<class 'collections.deque'>",),
}
#: Modules a saved rollout/replay buffer class may come from: SB3's and sb3-contrib's
#: ``MaskablePPO`` buffers (replaced by ``None`` either way: the algorithm makes its default).
_BUFFER_MODULES: tuple[str, ...] = ("stable_baselines3.common.buffers",
                                    "sb3_contrib.common.maskable.buffers")


@dataclass(frozen=True)
class ModelZip:
    """A checked SB3 archive: its members' bytes, the parsed ``data`` and its serialized entries
    (name -> the JSON object; the payload is never decoded)."""

    where: str
    members: dict[str, bytes]
    data: dict[str, Any]
    serialized: dict[str, dict[str, Any]]

    @property
    def tensor_members(self) -> list[str]:
        return sorted(n for n in self.members if n in TENSOR_MEMBERS)


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    keys = [k for k, _ in pairs]
    dupes = sorted({k for k in keys if keys.count(k) > 1})
    if dupes:
        raise ValueError(f"duplicate keys {dupes}")
    return dict(pairs)


def _json_depth(value: Any) -> int:
    """The nesting depth of parsed JSON (a scalar is 0), counted without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, depth = stack.pop()
        if isinstance(v, dict):
            v = list(v.values())
        if isinstance(v, list):
            deepest = max(deepest, depth + 1)
            stack.extend((x, depth + 1) for x in v)
    return deepest


def _parse_json(text: str, what: str, **kwargs: Any) -> Any:
    """``json.loads(text)``, or ``ValueError`` naming ``what`` (the file and member) for
    invalid JSON or nesting deeper than :data:`MAX_JSON_DEPTH`."""
    too_deep = ValueError(f"{what} nests lists or objects more than {MAX_JSON_DEPTH} levels "
                          "deep (a model's JSON needs a few); refusing it")
    try:
        value = json.loads(text, **kwargs)
    except RecursionError:
        raise too_deep from None
    except ValueError as exc:  # json.JSONDecodeError, or a duplicate key (_unique_keys)
        raise ValueError(f"{what} is not valid JSON ({exc})") from None
    if _json_depth(value) > MAX_JSON_DEPTH:
        raise too_deep
    return value


def read_model_zip(blob: bytes, where: str) -> ModelZip:
    """Check the archive ``blob`` (``where`` names it in errors) and parse its ``data``.

    Raises ``ValueError`` for a file that is not a zip, has members other than SB3's, lacks
    ``data`` or ``policy.pth``, or whose ``data`` is not a JSON object with the serialized
    policy class and spaces.
    """
    try:
        archive = zipfile.ZipFile(io.BytesIO(blob))
    except zipfile.BadZipFile as exc:
        raise ValueError(f"{where} is not a Stable-Baselines3 model (not a zip archive)") from exc
    allowed = TENSOR_MEMBERS | TEXT_MEMBERS | {"data"}
    with archive:
        infos = archive.infolist()
        names = [i.filename for i in infos]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"{where}: the zip holds duplicate members {dupes}; refusing it")
        unexpected = sorted(set(names) - allowed)
        if unexpected:
            raise ValueError(
                f"{where}: unexpected members {unexpected} in the model zip (a Stable-Baselines3 "
                f"PPO/DQN zip holds only {sorted(allowed)}); refusing to load it"
            )
        missing = [n for n in _REQUIRED_MEMBERS if n not in names]
        if missing:
            raise ValueError(
                f"{where} is not a Stable-Baselines3 model (the zip lacks {missing})"
            )
        size = sum(i.file_size for i in infos)
        if size > MAX_UNCOMPRESSED_BYTES:
            raise ValueError(f"{where}: the zip unpacks to {size} bytes, more than the "
                             f"{MAX_UNCOMPRESSED_BYTES} a model of this project needs; refusing it")
        try:
            members = {n: archive.read(n) for n in names if n not in TEXT_MEMBERS}
        except (zipfile.BadZipFile, RuntimeError, OSError, EOFError) as exc:
            raise ValueError(f"{where}: the zip is damaged ({exc})") from exc
    try:
        text = members["data"].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{where}: its 'data' member is not valid JSON ({exc})") from exc
    data = _parse_json(text, f"{where}: its 'data' member", object_pairs_hook=_unique_keys)
    if not isinstance(data, dict):
        raise ValueError(f"{where}: its 'data' member is not a JSON object")
    odd = sorted(k for k in data if k in _NEVER_SAVED or (k.startswith("__") and k.endswith("__")))
    if odd:
        raise ValueError(f"{where}: its data holds entries {odd} that Stable-Baselines3 never "
                         "saves; refusing to load it")
    serialized = {k: v for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v}
    absent = [k for k in _REQUIRED_SERIALIZED if k not in serialized]
    if absent:
        raise ValueError(
            f"{where} is not a Stable-Baselines3 model (its data has no serialized {absent})"
        )
    return ModelZip(where=where, members=members, data=data, serialized=serialized)


# -- the config beside the model ------------------------------------------------------------

#: Top-level config fields and their JSON types (checked when present; unknown fields pass).
_CONFIG_TYPES: dict[str, tuple[str, tuple[type, ...]]] = {
    "algo": ("a string", (str,)),
    "env_id": ("a string", (str,)),
    "env_kwargs": ("an object", (dict,)),
    "env_kwargs_not_saved": ("an object", (dict,)),
    "policy": ("a string", (str,)),
    "hyperparams": ("an object", (dict,)),
    "total_timesteps": ("an integer", (int,)),
    "n_envs": ("an integer", (int,)),
    "seed": ("an integer", (int,)),
    "torch_threads": ("an integer", (int,)),
    "wall_time_s": ("a number", (int, float)),
    "timesteps_per_s": ("a number or null", (int, float, type(None))),
    "last_eval_mean_reward": ("a number or null", (int, float, type(None))),
    "best_eval_mean_reward": ("a number or null", (int, float, type(None))),
    "selected_timestep": ("an integer or null", (int, type(None))),
    "versions": ("an object", (dict,)),
}


def _is_a(value: Any, types: tuple[type, ...]) -> bool:
    return isinstance(value, types) and not (isinstance(value, bool) and bool not in types)


def check_model_size(zip_path: Path) -> None:
    """``ValueError`` for a model file larger than :data:`MAX_UNCOMPRESSED_BYTES`."""
    if zip_path.stat().st_size > MAX_UNCOMPRESSED_BYTES:
        raise ValueError(f"model {zip_path}: {zip_path.stat().st_size} bytes, more than the "
                         f"{MAX_UNCOMPRESSED_BYTES} a model of this project needs; refusing it")


def read_config(path: Path) -> dict[str, Any] | None:
    """The JSON config at ``path`` (``None`` if there is no such file), its field types checked.

    Raises ``ValueError`` naming the file (and field) for unreadable or malformed JSON, a value
    that is not an object, or a field of the wrong type (:data:`_CONFIG_TYPES`).
    """
    if not path.is_file():
        return None
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"model config {path} cannot be read: {exc}") from exc
    config = _parse_json(text, f"model config {path}")
    if not isinstance(config, dict):
        raise ValueError(f"model config {path}: expected a JSON object, got "
                         f"{type(config).__name__}")
    for name, (kind, types) in _CONFIG_TYPES.items():
        if name in config and not _is_a(config[name], types):
            raise ValueError(f"model config {path}: field {name!r} must be {kind}, "
                             f"got {config[name]!r}")
    check_config_settings(config.get("env_kwargs") or {}, f"model config {path}")
    return config


#: Env settings that name files or directories: a model's config never holds them.
FILE_SETTINGS: frozenset[str] = frozenset({"records", "cache_dir"})


def is_path_like(value: Any) -> bool:
    """A string that reads as a file path (a separator, ``~`` or a drive), e.g. ``/etc/passwd``."""
    return isinstance(value, str) and (any(c in value for c in "/\\") or value.startswith("~")
                                       or (len(value) > 1 and value[1] == ":"
                                           and value[0].isalpha()))


def check_config_settings(env_kwargs: Mapping[str, Any], where: str) -> None:
    """A model config's ``env_kwargs`` name settings, never files or code: ``ValueError``
    naming the setting for :data:`FILE_SETTINGS`, any path-like string (at any depth) and a
    predictor that is not built in (a plug-in name imports a module; pass it on the command
    line instead). The values are not quoted beyond the setting's name."""
    from deck_env.forecasts.sources import is_builtin_predictor

    for key, value in env_kwargs.items():
        if key in FILE_SETTINGS:
            raise ValueError(f"{where}: field 'env_kwargs.{key}' names files; a model's config "
                             f"names settings only (give {key} when loading, e.g. --env-kwargs)")
        if key == "predictor" and not is_builtin_predictor(value):
            raise ValueError(f"{where}: field 'env_kwargs.predictor' is not a built-in "
                             "predictor; a plug-in imports code, so give it on the command line "
                             "(--predictor), not in a model file")
        stack = [value]
        while stack:
            v = stack.pop()
            if isinstance(v, Mapping):
                stack.extend(v.values())
            elif isinstance(v, (list, tuple)):
                stack.extend(v)
            elif is_path_like(v):
                raise ValueError(f"{where}: field 'env_kwargs.{key}' holds a file path; a "
                                 "model's config names settings only")


class _Config:
    """Field access with errors naming the config file and the field."""

    def __init__(self, config: Mapping[str, Any], path: Path) -> None:
        self.config = config
        self.path = path

    def get(self, name: str, kind: str, types: tuple[type, ...], why: str) -> Any:
        section, _, key = name.rpartition(".")
        where = self.config if not section else self.config.get(section, {})
        if key not in where:
            raise ValueError(f"model config {self.path}: field {name!r} is missing (needed for "
                             f"{why})")
        value = where[key]
        if not _is_a(value, types) or (isinstance(value, float) and not math.isfinite(value)):
            raise ValueError(f"model config {self.path}: field {name!r} must be {kind} (needed "
                             f"for {why}), got {value!r}")
        return value

    def number(self, name: str, why: str) -> float:
        return float(self.get(name, "a finite number", (int, float), why))


def _stats_window(zipped: ModelZip) -> int:
    """The zip's ``_stats_window_size`` (default 100) as a positive integer, else
    ``ValueError`` naming the zip."""
    value = zipped.data.get("_stats_window_size", 100)
    if not _is_a(value, (int,)) or value < 1:
        raise ValueError(f"{zipped.where}: its data field '_stats_window_size' must be a "
                         f"positive integer, got {value!r}")
    return int(value)


def _data_number(zipped: ModelZip, name: str, why: str) -> float:
    value = zipped.data.get(name)
    if not _is_a(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{zipped.where}: its data field {name!r} must be a finite number "
                         f"(needed for {why}), got {value!r}")
    return float(value)


def _spaces(cfg: _Config, zipped: ModelZip,
            observation_space: Callable[[Any], Any] | None = None) -> dict[str, Any]:
    """The observation and action spaces of the env the config names (made, read, closed);
    ``observation_space(env)``, when given, makes the model's observation space from the env
    (a policy that sees the observation through a view of its own)."""
    why = "the observation and action spaces"
    env_id = cfg.get("env_id", "a string", (str,), why)
    env_kwargs = cfg.get("env_kwargs", "an object", (dict,), why)
    not_saved = sorted(cfg.config.get("env_kwargs_not_saved") or {})
    return env_spaces(env_id, env_kwargs, zipped, source=f"model config {cfg.path}",
                      fields=("field 'env_id'", "fields 'env_id'/'env_kwargs'"),
                      not_saved=not_saved, observation_space=observation_space)[0]


def env_spaces(env_id: str, env_kwargs: Mapping[str, Any], zipped: ModelZip, *, source: str,
               fields: tuple[str, str] = ("env_id", "env_id/env_kwargs"),
               not_saved: list[str] | None = None,
               observation_space: Callable[[Any], Any] | None = None,
               check_bounds: bool = False) -> tuple[dict[str, Any], Any]:
    """``(spaces, settings)``: the observation and action spaces of ``gymnasium.make(env_id,
    **env_kwargs)`` (made, read, closed), each checked against what the zip records in plain
    JSON (type, shape, dtype, ``n``; with ``check_bounds`` also a Box's bounds), and the env's
    ``config`` (``None`` if it has none). ``source`` names where env id and kwargs come from in
    errors, ``fields`` the id and the pair."""
    import gymnasium

    if env_id in ("DeckLanding-v0", "DeckLandingRotorcraft-v0"):
        import deck_env  # noqa: F401  (registers the envs)
    if not isinstance(env_id, str) or ":" in env_id or env_id not in gymnasium.registry:
        prefix = "" if source.startswith(_GIVEN) else f"{source}: "
        raise ValueError(
            f"{prefix}{fields[0]} is {env_id!r}, not a registered Gymnasium "
            "id (module-qualified ids are refused: making one imports a module the file names)"
        )
    try:
        env = gymnasium.make(env_id, **dict(env_kwargs))
    except Exception as exc:  # the env's own validation errors, of any type
        prefix = "" if source.startswith(_GIVEN) else f"{source}: "
        raise ValueError(f"{prefix}{fields[1]} do not make an "
                         f"environment: {type(exc).__name__}: {exc}") from exc
    try:
        spaces = {"observation_space": env.observation_space if observation_space is None
                  else observation_space(env), "action_space": env.action_space}
        settings = getattr(env.unwrapped, "config", None)
    finally:
        env.close()
    for key, space in spaces.items():
        _check_space(key, space, zipped, source, list(not_saved or []), check_bounds)
    return spaces, settings


#: How :func:`supplies_from_env` names its env in errors (``source`` starts with it).
_GIVEN = "given to load: "


def _recorded_array(text: Any) -> Any:
    """The numpy array a space's plain JSON records as its ``str`` (``'[-4.8 -inf 0.4]'``), or
    None when it cannot be read back exactly enough (summarised with ``...``, not text)."""
    import numpy as np

    if not isinstance(text, str) or "..." in text:
        return None
    try:
        return np.array([float(x) for x in text.replace("[", " ").replace("]", " ").split()])
    except ValueError:
        return None


def _check_space(key: str, space: Any, zipped: ModelZip, source: Any,
                 not_saved: list[str], check_bounds: bool = False) -> None:
    """The rebuilt ``space`` against what the zip records in plain JSON about it."""
    import numpy as np

    entry = zipped.serialized[key]
    problems = []
    if entry.get(":type:") != str(type(space)):
        problems.append(f"type {entry.get(':type:')} != {type(space)}")
    shape = entry.get("_shape")
    if shape is not None and list(space.shape or ()) != shape:
        problems.append(f"shape {shape} != {list(space.shape or ())}")
    if entry.get("dtype") is not None and str(space.dtype) != entry["dtype"]:
        problems.append(f"dtype {entry['dtype']} != {space.dtype}")
    if entry.get("n") is not None and str(getattr(space, "n", None)) != str(entry["n"]):
        problems.append(f"n {entry['n']} != {getattr(space, 'n', None)}")
    if check_bounds and not problems:
        for bound in ("low", "high"):
            saved = _recorded_array(entry.get(bound))
            current = getattr(space, bound, None)
            if saved is None or current is None:
                continue
            current = np.asarray(current, dtype=float).reshape(-1)
            if saved.shape != current.shape or not np.allclose(saved, current, rtol=1e-5,
                                                               atol=1e-6, equal_nan=True):
                differ = (np.flatnonzero(~np.isclose(saved, current, rtol=1e-5, atol=1e-6))
                          if saved.shape == current.shape else [])
                problems.append(f"{bound} differs (at indices {list(map(int, differ))[:10]})")
    if problems:
        hint = f" (the config lists env kwargs it could not save: {not_saved})" if not_saved else ""
        where = str(source)
        if where.startswith(_GIVEN):
            env = where.removeprefix(_GIVEN)
            hint = " (pass the env_kwargs the model was trained with)"
        else:
            env = f"the env in {where.removeprefix('model config ')}"
        raise ValueError(
            f"{zipped.where}: its {key} does not match the one of {env}"
            f"{hint}: {'; '.join(problems)} (model saved / env rebuilt)"
        )


def _policy_class(cfg: _Config, zipped: ModelZip, algo_class: Any) -> Any:
    name = cfg.get("policy", "a string", (str,), "the policy class")
    aliases = algo_class.policy_aliases
    if name not in aliases:
        raise ValueError(f"model config {cfg.path}: field 'policy' is {name!r}; "
                         f"{algo_class.__name__} knows {sorted(aliases)}")
    policy = aliases[name]
    saved_module = zipped.serialized["policy_class"].get("__module__")
    if saved_module is not None and saved_module != policy.__module__:
        raise ValueError(
            f"{zipped.where}: its policy class comes from {saved_module!r}, but the config "
            f"{cfg.path} (algo {algo_class.__name__}, policy {name!r}) gives "
            f"{policy.__module__}.{policy.__qualname__}"
        )
    return policy


def _train_freq(cfg: _Config) -> Any:
    from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit

    value = cfg.get("hyperparams.train_freq", "an integer or [integer, 'step'|'episode']",
                    (int, list), "DQN's train_freq")
    parts = [value, "step"] if isinstance(value, int) else list(value)
    if len(parts) != 2 or not _is_a(parts[0], (int,)) or parts[0] < 1 \
            or parts[1] not in ("step", "episode"):
        raise ValueError(f"model config {cfg.path}: field 'hyperparams.train_freq' must be a "
                         f"positive integer or [n, 'step'|'episode'], got {value!r}")
    return TrainFreq(int(parts[0]), TrainFrequencyUnit(parts[1]))


def _check_entries(zipped: ModelZip, expected_types: Mapping[str, tuple[str, ...]]) -> None:
    """Every serialized entry has a replacement (:data:`SUPPLIED`) and the recorded ``":type:"``
    ``expected_types`` lists; buffer classes come from SB3 / sb3-contrib. ``ValueError``
    naming the entry otherwise."""
    unknown = sorted(set(zipped.serialized) - set(SUPPLIED))
    if unknown:
        raise ValueError(
            f"{zipped.where}: its data holds serialized (pickled) entries {unknown} that this "
            "loader cannot replace without unpickling them; refusing to load it"
        )
    for key, entry in zipped.serialized.items():
        expected = expected_types.get(key)
        if expected is not None and entry.get(":type:") not in expected:
            raise ValueError(f"{zipped.where}: its serialized entry {key!r} is recorded as "
                             f"{entry.get(':type:')!r}, expected one of {list(expected)}; "
                             "refusing to load it")
    for key in ("rollout_buffer_class", "replay_buffer_class"):
        module = zipped.serialized.get(key, {}).get("__module__", _BUFFER_MODULES[0])
        if module not in _BUFFER_MODULES:
            raise ValueError(f"{zipped.where}: its {key} comes from {module!r}, not one of "
                             f"{list(_BUFFER_MODULES)}; refusing to load it")


def supplies_from_config(zipped: ModelZip, algo_class: Any, config: Mapping[str, Any],
                         config_file: Path, *,
                         observation_space: Callable[[Any], Any] | None = None
                         ) -> dict[str, Any]:
    """A replacement for every serialized entry of ``zipped``, built from ``config``.

    ``observation_space(env)``: the model's observation space made from the config's env, for a
    model that does not see the env's own observations (``agents.policy``); still checked
    against what the zip records.

    Raises ``ValueError`` naming the entries it cannot replace safely (not in :data:`SUPPLIED`)
    or whose recorded ``":type:"`` is not the expected one, and naming the config field that is
    missing or of the wrong type.
    """
    from stable_baselines3.common.utils import FloatSchedule, LinearSchedule

    _check_entries(zipped, _EXPECTED_TYPES)
    cfg = _Config(config, config_file)
    spaces: dict[str, Any] = {}

    def space(name: str) -> Any:
        if not spaces:
            spaces.update(_spaces(cfg, zipped, observation_space))
        return spaces[name]

    def learning_rate() -> float:
        plain = zipped.data.get("learning_rate")
        if "learning_rate" not in zipped.serialized and _is_a(plain, (int, float)):
            return float(plain)
        return cfg.number("hyperparams.learning_rate", "the learning rate")

    eps = "DQN's exploration schedule"
    makers: dict[str, Callable[[], Any]] = {
        "observation_space": lambda: space("observation_space"),
        "action_space": lambda: space("action_space"),
        "policy_class": lambda: _policy_class(cfg, zipped, algo_class),
        "learning_rate": lambda: cfg.number("hyperparams.learning_rate", "the learning rate"),
        "lr_schedule": lambda: FloatSchedule(learning_rate()),
        "clip_range": lambda: cfg.number("hyperparams.clip_range", "PPO's clip range"),
        "clip_range_vf": lambda: cfg.number("hyperparams.clip_range_vf", "PPO's value clip"),
        "exploration_schedule": lambda: LinearSchedule(
            _data_number(zipped, "exploration_initial_eps", eps),
            _data_number(zipped, "exploration_final_eps", eps),
            _data_number(zipped, "exploration_fraction", eps)),
        "train_freq": lambda: _train_freq(cfg),
        "rollout_buffer_class": lambda: None,
        "replay_buffer_class": lambda: None,
        "_last_obs": lambda: None,
        "_last_original_obs": lambda: None,
        "_last_episode_starts": lambda: None,
        "ep_info_buffer": lambda: deque(maxlen=_stats_window(zipped)),
        "ep_success_buffer": lambda: deque(maxlen=_stats_window(zipped)),
    }
    assert set(makers) == set(SUPPLIED)
    # Spaces first: the env check is the one that tells a mismatched config apart.
    order = sorted(zipped.serialized, key=lambda k: (k not in ("observation_space",
                                                                "action_space"), k))
    return {key: makers[key]() for key in order}


# -- a plain SB3 / rl-zoo3 zip (no project config) ---------------------------------------

#: Schedule types a plain SB3 or rl-zoo3 zip records (SB3 2.9's schedules, plain functions and
#: rl-zoo3's ``linear_schedule``); each is replaced by a constant, never unpickled.
_PLAIN_SCHEDULE_TYPES: tuple[str, ...] = (
    _SCHEDULE_TYPE, "<class 'function'>",
    "<class 'stable_baselines3.common.utils.ConstantSchedule'>",
    "<class 'stable_baselines3.common.utils.LinearSchedule'>",
    "<class 'rl_zoo3.utils.SimpleLinearSchedule'>",
)
_PLAIN_EXPECTED_TYPES: dict[str, tuple[str, ...]] = {
    **_EXPECTED_TYPES,
    **{k: _PLAIN_SCHEDULE_TYPES for k in ("learning_rate", "lr_schedule", "clip_range",
                                           "clip_range_vf")},
}

#: Algorithms :func:`infer_algo` recognises by the policy class's module (the project's key
#: for each: ``"ppo_mask"`` is sb3-contrib's MaskablePPO).
POLICY_MODULES: dict[str, str] = {
    "stable_baselines3.dqn.policies": "dqn",
    "stable_baselines3.common.policies": "ppo",
    "sb3_contrib.common.maskable.policies": "ppo_mask",
}
#: Policy classes of ``stable_baselines3.common.policies`` that are actor-critic (PPO's, and
#: A2C's: the zip cannot tell the two apart).
_ACTOR_CRITIC: tuple[str, ...] = ("ActorCriticPolicy", "ActorCriticCnnPolicy",
                                  "MultiInputActorCriticPolicy")

_FUNCTION_REPR = re.compile(r"<(?:function|staticmethod\(<function|classmethod\(<function) "
                            r"([A-Za-z_]\w*)\.[A-Za-z_]\w* at 0x[0-9a-fA-F]+>")


def policy_class_name(zipped: ModelZip) -> tuple[str | None, str | None]:
    """``(module, qualname)`` of the zip's policy class from the plain JSON SB3 records next to
    its pickled payload: ``__module__``, and ``__qualname__`` if recorded, else the class name
    shared by the reprs of the methods it defines (``"<function ActorCriticPolicy.forward at
    0x...>"``); None for what the zip does not say unambiguously."""
    entry = zipped.serialized["policy_class"]
    module = entry.get("__module__")
    module = module if isinstance(module, str) else None
    qualname = entry.get("__qualname__")
    if isinstance(qualname, str):
        return module, qualname
    names = {m.group(1) for v in entry.values() if isinstance(v, str)
             for m in [_FUNCTION_REPR.fullmatch(v)] if m}
    return module, (names.pop() if len(names) == 1 else None)


def infer_algo(zipped: ModelZip) -> str:
    """The algorithm of a plain SB3 zip from its policy class (:func:`policy_class_name`):
    ``stable_baselines3.dqn.policies`` -> ``"dqn"``; an actor-critic policy of
    ``stable_baselines3.common.policies`` -> ``"ppo"`` (A2C saves the same policy classes: an
    A2C zip is read as PPO, whose policy is the same network); sb3-contrib's maskable policies
    -> ``"ppo_mask"``. ``ValueError`` asking for ``algo=`` when the zip does not say."""
    module, name = policy_class_name(zipped)
    algo = POLICY_MODULES.get(module or "")
    if algo == "ppo" and name not in _ACTOR_CRITIC:
        algo = None
    if algo is None:
        what = f"{module}.{name}" if module else "an unrecorded class"
        raise ValueError(f"{zipped.where}: cannot tell its algorithm from its policy class "
                         f"({what}); pass algo= (e.g. algo='ppo')")
    return algo


_CONSTANT_REPR = re.compile(r"\w+\((?:val|initial_value|start|value)=([^,)]+)[,)]")


def _schedule_value(zipped: ModelZip, key: str) -> float | None:
    """The number the zip records in plain JSON for the schedule ``key``: a plain number, a
    ``ConstantSchedule``'s ``val``, a ``LinearSchedule``'s ``start``, rl-zoo3's
    ``initial_value``, or the constant a ``FloatSchedule``'s ``value_schedule`` repr names;
    None if it records none."""
    value = zipped.data.get(key)
    if _is_a(value, (int, float)) and math.isfinite(value):
        return float(value)
    entry = zipped.serialized.get(key)
    if entry is None:
        return None
    for field in ("val", "initial_value", "start"):
        v = entry.get(field)
        if _is_a(v, (int, float)) and math.isfinite(v):
            return float(v)
        if isinstance(v, str):
            try:
                number = float(v)
            except ValueError:
                continue
            if math.isfinite(number):
                return number
    text = entry.get("value_schedule")
    match = _CONSTANT_REPR.match(text) if isinstance(text, str) else None
    if match:
        try:
            number = float(match.group(1))
        except ValueError:
            return None
        return number if math.isfinite(number) else None
    return None


#: Constants for a schedule a plain zip records only pickled (SB3 2.9's defaults; they do not
#: change the actions: they only matter if training resumes).
SCHEDULE_DEFAULTS: dict[str, float] = {"learning_rate": 3e-4, "clip_range": 0.2}


def supplies_from_env(zipped: ModelZip, algo_class: Any, env_id: str,
                      env_kwargs: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(supplies, how)``: a replacement for every serialized entry of a plain SB3 / rl-zoo3
    zip (no project config), built from the env ``env_id``/``env_kwargs`` and the zip's own
    plain JSON; ``how`` says, per entry, what was supplied (kept in the agent's config).

    * Spaces: the env's, checked against the zip's plain record (type, shape, dtype, ``n`` and
      a Box's bounds): ``ValueError`` when they differ.
    * Policy class: the class of ``algo_class.policy_aliases`` whose module and name are the
      ones the zip records (:func:`policy_class_name`); ``ValueError`` otherwise.
    * Schedules (learning rate, clip ranges): constants, the value the zip records in plain
      JSON (:func:`_schedule_value`) where it records one, else :data:`SCHEDULE_DEFAULTS` (a
      linear schedule becomes its start value). They do not change the actions, only a resumed
      training. DQN's exploration schedule from the data's plain numbers, as with a config;
      ``train_freq`` (recorded only pickled) SB3's default ``TrainFreq(4, "step")``.
    * Training state and buffers as with a config (:data:`SUPPLIED`).

    Entries outside :data:`SUPPLIED` or recorded with an unexpected type are refused.
    """
    from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit
    from stable_baselines3.common.utils import FloatSchedule, LinearSchedule

    _check_entries(zipped, _PLAIN_EXPECTED_TYPES)
    desc = f"the env made from env_id={env_id!r} and the env_kwargs given"
    spaces, settings = env_spaces(env_id, env_kwargs, zipped, source=_GIVEN + desc,
                                  fields=(f"{zipped.where}: env_id", f"{zipped.where}: env_id/"
                                          "env_kwargs"), check_bounds=True)
    how: dict[str, Any] = {k: "the env's space" for k in ("observation_space", "action_space")}

    module, name = policy_class_name(zipped)
    matches = [cls for cls in dict.fromkeys(algo_class.policy_aliases.values())
               if cls.__module__ == module and cls.__qualname__ == name]
    if "policy_class" in zipped.serialized and not matches:
        raise ValueError(f"{zipped.where}: its policy class {module}.{name} is none of "
                         f"{algo_class.__name__}'s policies "
                         f"{sorted(algo_class.policy_aliases)}; pass the right algo=")

    def constant(key: str, fallback: str | None = None) -> float:
        value = _schedule_value(zipped, key)
        if value is None and fallback is not None:
            value = _schedule_value(zipped, fallback)
        if value is None:
            value = SCHEDULE_DEFAULTS[fallback or key]
            how[key] = f"constant {value} (SB3's default: the zip records it only pickled)"
        else:
            how[key] = f"constant {value} (the zip's plain value)"
        return value

    eps = "DQN's exploration schedule"
    makers: dict[str, Callable[[], Any]] = {
        "observation_space": lambda: spaces["observation_space"],
        "action_space": lambda: spaces["action_space"],
        "policy_class": lambda: matches[0],
        "learning_rate": lambda: constant("learning_rate"),
        "lr_schedule": lambda: FloatSchedule(constant("lr_schedule", "learning_rate")),
        "clip_range": lambda: constant("clip_range"),
        "clip_range_vf": lambda: constant("clip_range_vf", "clip_range"),
        "exploration_schedule": lambda: LinearSchedule(
            _data_number(zipped, "exploration_initial_eps", eps),
            _data_number(zipped, "exploration_final_eps", eps),
            _data_number(zipped, "exploration_fraction", eps)),
        "train_freq": lambda: TrainFreq(4, TrainFrequencyUnit.STEP),
        "rollout_buffer_class": lambda: None,
        "replay_buffer_class": lambda: None,
        "_last_obs": lambda: None,
        "_last_original_obs": lambda: None,
        "_last_episode_starts": lambda: None,
        "ep_info_buffer": lambda: deque(maxlen=_stats_window(zipped)),
        "ep_success_buffer": lambda: deque(maxlen=_stats_window(zipped)),
    }
    assert set(makers) == set(SUPPLIED)
    supplies = {key: makers[key]() for key in sorted(zipped.serialized)}
    how.setdefault("policy_class", f"{module}.{name}" if "policy_class" in supplies else None)
    if "train_freq" in supplies:
        how["train_freq"] = "TrainFreq(4, 'step') (SB3's default: recorded only pickled)"
    for key in supplies:
        how.setdefault(key, SUPPLIED[key])
    return supplies, {"supplied": how, "settings": settings}


# -- building the model ---------------------------------------------------------------------


def _check_weights(zipped: ModelZip) -> None:
    """Each torch member loads with ``weights_only=True`` into a dict (a state dict)."""
    import torch

    for name in zipped.tensor_members:
        try:
            obj = torch.load(io.BytesIO(zipped.members[name]), map_location="cpu",
                             weights_only=True)
        except Exception as exc:  # torch raises UnpicklingError, RuntimeError, EOFError...
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            raise ValueError(f"{zipped.where}: its member {name!r} is not a weights-only torch "
                             f"file ({type(exc).__name__}: {first[:200]}); refusing to load it"
                             ) from exc
        if not isinstance(obj, dict):
            raise ValueError(f"{zipped.where}: its member {name!r} holds a "
                             f"{type(obj).__name__}, not a state dict")


def check_no_shadowing(zipped: ModelZip, algo_class: Any) -> None:
    """``ValueError`` naming the zip and the entries of its ``data`` that name a method or
    property of ``algo_class`` (``predict``, ``learn``, ``save``, ``logger``...): SB3 copies
    ``data`` onto the model's ``__dict__``, so such an entry would replace the method on the
    loaded model (a ``predict`` that is a number: the model loads, then fails at the first
    ``act``). SB3 saves instance attributes only, never one of these."""
    shadowing = sorted(k for k in zipped.data if _is_method(algo_class, k))
    if shadowing:
        raise ValueError(f"{zipped.where}: its data holds entries {shadowing} named like "
                         f"methods or properties of {getattr(algo_class, '__name__', algo_class)}"
                         " (loading would replace them on the model); Stable-Baselines3 never "
                         "saves such entries; refusing to load it")


def _is_method(cls: Any, name: str) -> bool:
    """Whether the class attribute ``name`` of ``cls`` is a function, a method or a property
    (looked up without running a descriptor)."""
    try:
        attr = inspect.getattr_static(cls, name)
    except AttributeError:
        return False
    return (isinstance(attr, (property, staticmethod, classmethod, functools.cached_property))
            or inspect.isroutine(attr))


def build_model(zipped: ModelZip, algo_class: Any, supplies: Mapping[str, Any]) -> Any:
    """The SB3 model of ``zipped`` on CPU, its serialized entries taken from ``supplies``.

    Every serialized entry must have a supply. SB3 receives a copy of the archive with those
    payloads removed (so it has nothing to unpickle) and ``supplies`` as ``custom_objects``.
    """
    missing = sorted(set(zipped.serialized) - set(supplies))
    if missing:
        raise ValueError(f"{zipped.where}: no safe replacement for its serialized entries "
                         f"{missing}; refusing to load it")
    check_no_shadowing(zipped, algo_class)
    _check_weights(zipped)
    data = {k: (None if k in zipped.serialized else v) for k, v in zipped.data.items()}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as archive:
        archive.writestr("data", json.dumps(data))
        for name in zipped.tensor_members:
            archive.writestr(name, zipped.members[name])
    buf.seek(0)
    custom = {k: supplies[k] for k in zipped.serialized}
    try:
        return algo_class.load(buf, device="cpu", custom_objects=custom)
    except Exception as exc:  # SB3 raises KeyError, RuntimeError, ValueError... on a bad model
        raise ValueError(f"{zipped.where}: Stable-Baselines3 could not rebuild the model: "
                         f"{type(exc).__name__}: {str(exc)[:300]}") from exc


def model_to_state(model: Any, where: str) -> tuple[bytes, dict[str, Any]]:
    """``(zip bytes, supplies)`` of a loaded SB3 model: how the agents pickle themselves for
    worker processes (the zip as SB3 saves it, plus the objects SB3 would unpickle from it,
    taken from the live model); :func:`model_from_state` rebuilds the model without unpickling
    anything from the zip. ``where`` names the model in errors."""
    buf = io.BytesIO()
    model.save(buf)
    blob = buf.getvalue()
    zipped = read_model_zip(blob, where)
    return blob, {key: getattr(model, key) for key in zipped.serialized}


def model_from_state(blob: bytes, supplies: Mapping[str, Any], algo_class: Any,
                     where: str) -> Any:
    """The model :func:`model_to_state` described (the zip read by :func:`read_model_zip`)."""
    return build_model(read_model_zip(blob, where), algo_class, supplies)
