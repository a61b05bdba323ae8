"""Forecast sources: where the forecast in the agent's observation comes from.

A source is made once from the env's ``predictor`` setting (:func:`forecast_source`) and is
the only object that knows what it is:

* :class:`PredictorForecasts` wraps a predictor (any object with ``fit(y, fs)``,
  ``predict(lead_times_s, derivative)`` and ``update(y_new)``) that follows the record in real
  time; it can run live (step by step) and its tables are cached on disk;
* :class:`OracleForecasts` is the true future (evaluation only): exact and cheap, computed in
  memory, never cached, and it has no real-time computation to run live;
* :class:`NoForecasts` is no forecast at all (every forecast slot 0).

Built-in names (:data:`PREDICTOR_NAMES`): ``"sine"`` (fast sine summation) and ``"ar"``
(long-memory AR), both shrunk per lead toward the window mean with weights fitted on the train
split (:data:`SHRUNK_NAMES`; ``"sine-raw"``/``"ar-raw"`` unshrunk), ``"sine-paper"`` (the paper's
procedure as written, unshrunk), ``"mean"`` (window mean), ``"persistence"``, ``"oracle"`` and
``"none"``.
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
import os
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from predictor import (
    ARPredictor,
    PersistencePredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
)
from predictor._lib.jsonable import to_jsonable

__all__ = [
    "PREDICTOR_NAMES",
    "SHRUNK_NAMES",
    "ForecastSource",
    "NoForecasts",
    "OracleForecasts",
    "PredictorForecasts",
    "builtin_history_s",
    "check_predictor",
    "clone_predictor",
    "describe",
    "forecast_source",
]

#: Built-in predictor names -> a factory of the prototype predictor.
_NAMED_PREDICTORS: dict[str, Callable[[], Any]] = {
    "sine": lambda: SineSummationPredictor(mode="fast"),
    "sine-raw": lambda: SineSummationPredictor(mode="fast"),
    "sine-paper": lambda: SineSummationPredictor(mode="paper"),
    "ar": ARPredictor,
    "ar-raw": ARPredictor,
    "mean": WindowMeanPredictor,
    "persistence": PersistencePredictor,
}
#: Built-in names whose channels are shrunk toward the window mean (weights from the train
#: split, :mod:`deck_env.forecasts.shrinkage`); ``"-raw"`` are the same predictors unshrunk and
#: ``"sine-paper"`` stays the paper's method as written.
SHRUNK_NAMES: frozenset[str] = frozenset({"sine", "ar"})
PREDICTOR_NAMES: tuple[str, ...] = (*_NAMED_PREDICTORS, "oracle", "none")
_INTERFACE = ("fit", "predict", "update")


class ForecastSource:
    """Base class of the forecast sources (see the module docstring).

    Attributes: ``name`` (for tables, logs and cache file names), ``live`` (True if the source
    can forecast step by step, ``forecast_mode="live"``), ``cached`` (True if its tables are
    worth caching on disk).
    """

    name: str = "source"
    live: bool = False
    cached: bool = False

    def identity(self, record: Any = None, spec: Any = None) -> dict[str, Any]:
        """JSON-safe description of what determines this source's numbers on ``record`` (cache
        key)."""
        return {"name": self.name}

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class PredictorForecasts(ForecastSource):
    """Forecasts of a predictor tracking the record in real time (one clone per channel)."""

    live = True
    cached = True

    def __init__(self, predictor: Any, name: str | None = None, shrink: bool = False) -> None:
        self.predictor = check_predictor(predictor)
        self.name = name or "custom"
        #: blend each channel toward its window mean with weights fitted on the train split
        #: (:mod:`deck_env.forecasts.shrinkage`), where the env gives it train records
        self.shrink = bool(shrink)
        self.shrinkage: Any = None  # a deck_env.forecasts.shrinkage.Shrinkage, set by the env

    def base_identity(self) -> dict[str, Any]:
        """Name, class and hyperparameters of the (unshrunk) predictor."""
        p = self.predictor
        cls = type(p)
        if callable(getattr(p, "get_params", None)):
            params = p.get_params()
        else:
            params = {k: v for k, v in vars(p).items()
                      if not k.endswith("_") and not k.startswith("_")}
        return {
            "name": self.name,
            "class": f"{cls.__module__}.{cls.__qualname__}",
            "params": describe(params),
        }

    def channel_weights(self, record: Any, spec: Any) -> dict[str, tuple[float, ...]] | None:
        """The shrinkage weights of each channel for ``record`` (``None``: unshrunk)."""
        if not self.shrink or self.shrinkage is None:
            return None
        from deck_env.forecasts.tables import channel_series

        return self.shrinkage.weights(
            self.predictor, self.base_identity(),
            lambda r: channel_series(r, spec.channels, spec.geometry), record.fs,
            self.window_s(spec), spec.decision_dt * spec.update_every, record.metadata.condition,
        )

    def identity(self, record: Any = None, spec: Any = None) -> dict[str, Any]:
        """The predictor's identity (:meth:`base_identity`), with the shrinkage weights it uses
        on ``record`` (parameter objects are described by their class and values,
        :func:`describe`, never by a repr holding their memory address)."""
        out = self.base_identity()
        if record is not None and spec is not None:
            w = self.channel_weights(record, spec)
            if w is not None:
                out["shrinkage"] = {"leads_s": list(self.shrinkage.leads_s), "weights": w}
        return out

    def channel_predictors(self, record: Any, spec: Any, channels: tuple[str, ...]
                           ) -> Any:
        """Unfitted predictors for the channels on ``record``: the prototype, or a
        ``{channel: ShrunkPredictor}`` mapping when shrinkage applies."""
        w = self.channel_weights(record, spec)
        if w is None:
            return self.new_predictor()
        from predictor import ShrunkPredictor

        leads = self.shrinkage.leads_s
        return {c: ShrunkPredictor(self.new_predictor(), leads, w[c]) for c in channels}

    def window_s(self, spec: Any) -> float:
        """The window this source's predictor sees [s]: its own ``history_s`` if it asks for
        one, else the env's ``window_s``; capped at the env's history."""
        own = getattr(self.predictor, "history_s", None)
        return min(float(own) if own else spec.window_s, spec.history)

    def window_samples(self, spec: Any, fs: float) -> int:
        """:meth:`window_s` in samples at ``fs``."""
        return int(round(self.window_s(spec) * fs))

    def new_predictor(self) -> Any:
        """An unfitted copy of the prototype predictor."""
        return clone_predictor(self.predictor)

    def __repr__(self) -> str:
        return f"PredictorForecasts({self.predictor!r}, name={self.name!r})"


class OracleForecasts(ForecastSource):
    """The true future as the forecast (evaluation only; never part of a deployable policy)."""

    name = "oracle"


class NoForecasts(ForecastSource):
    """No forecast: every forecast slot of the observation is 0."""

    name = "none"


def builtin_history_s(window_s: float) -> float:
    """The longest history [s] any built-in predictor asks for (its ``history_s``; ``window_s``
    for those that ask for none)."""
    own = [getattr(make(), "history_s", None) for make in _NAMED_PREDICTORS.values()]
    return max([float(window_s)] + [float(h) for h in own if h])


def describe(value: Any, depth: int = 0) -> Any:
    """A JSON-safe description of a hyperparameter value that is the same in every process
    where possible: plain data as :func:`predictor._lib.jsonable.to_jsonable` converts it; objects
    with ``get_params()``, or with plain attributes and no repr of their own, as their class
    and (recursively) their parameters. Anything else (functions, random generators) becomes
    its repr, which may hold a memory address (the cache then refuses it)."""
    if depth > 8:
        return to_jsonable(value)
    if value is None or isinstance(value, (bool, int, float, str, np.generic, np.ndarray,
                                           os.PathLike)):
        return to_jsonable(value)
    if isinstance(value, Mapping):
        return {str(k): describe(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [describe(v, depth + 1) for v in value]
    cls = type(value)
    name = f"{cls.__module__}.{cls.__qualname__}"
    if callable(getattr(value, "get_params", None)) and not isinstance(value, type):
        return {"class": name, "params": describe(value.get_params(), depth + 1)}
    if callable(getattr(value, "to_dict", None)) or dataclasses.is_dataclass(value):
        return to_jsonable(value)
    if (hasattr(value, "__dict__") and not callable(value) and not isinstance(value, type)
            and cls.__repr__ is object.__repr__):
        attrs = {k: v for k, v in vars(value).items() if not k.startswith("_")}
        return {"class": name, "attributes": describe(attrs, depth + 1)}
    return to_jsonable(value)


def check_predictor(predictor: Any) -> Any:
    """``predictor`` itself if it has the predictor interface, else ``ValueError``."""
    missing = [m for m in _INTERFACE if not callable(getattr(predictor, m, None))]
    if missing:
        raise ValueError(
            f"predictor object {type(predictor).__name__} lacks the predictor interface "
            f"method(s) {missing} (needs fit(y, fs), predict(lead_times_s, derivative), update(y))"
        )
    return predictor


def clone_predictor(p: Any) -> Any:
    """An unfitted copy with the same hyperparameters: ``predictor.clone`` for objects with
    ``get_params()``, else their ``clone()``, else a deep copy."""
    if callable(getattr(p, "get_params", None)):
        from predictor import clone

        return clone(p)
    if callable(getattr(p, "clone", None)):
        return p.clone()
    return copy.deepcopy(p)


def forecast_source(predictor: Any) -> ForecastSource:
    """The source for an env's ``predictor`` setting: a built-in name, a predictor object, or a
    :class:`ForecastSource` (returned as is). Raises ``ValueError`` for anything else."""
    if isinstance(predictor, ForecastSource):
        return predictor
    if isinstance(predictor, str):
        if predictor == "oracle":
            return OracleForecasts()
        if predictor == "none":
            return NoForecasts()
        if predictor not in _NAMED_PREDICTORS:
            raise ValueError(f"unknown predictor {predictor!r}; known: {PREDICTOR_NAMES}")
        return PredictorForecasts(_NAMED_PREDICTORS[predictor](), name=predictor,
                                  shrink=predictor in SHRUNK_NAMES)
    if inspect.isclass(predictor):
        raise ValueError(
            f"predictor must be a name or a predictor object, got the class "
            f"{predictor.__name__} (instantiate it: {predictor.__name__}())"
        )
    return PredictorForecasts(predictor)
