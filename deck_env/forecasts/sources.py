"""Forecast sources: where the forecast in the agent's observation comes from.

A source is made once per env from its ``predictor`` setting (:func:`forecast_source`, the
only place names are read) and is the only object that knows what it is: its class attributes
say whether it runs in real time (``live``), is worth caching (``cached``), forecasts the truth
(``sees_truth``: it forecasts from the true record, not the measured one), is exact (``exact``:
zero-width intervals) and has a forecast at all (``has_forecast``); :meth:`ForecastSource.tables`
computes its tables, :meth:`ForecastSource.identity` its cache identity and
:meth:`ForecastSource.window_s` the history it asks for. Sources are immutable.

* :class:`PredictorForecasts` wraps a predictor (any object with ``fit(y, fs)``,
  ``predict(lead_times_s, derivative)`` and ``update(y_new)``) that follows the record in real
  time; it can run live (step by step) and its tables are cached on disk;
* :class:`OracleForecasts` is the true future (evaluation only): exact and cheap, computed in
  memory, never cached, and it has no real-time computation to run live;
* :class:`NoForecasts` is no forecast at all (every forecast slot 0).

Built-in names (:data:`PREDICTOR_NAMES`): ``"sine"`` (fast sine summation on the paper's 50 s
window), ``"sine-long"`` (the long-window configuration
:data:`predictor.sine_summation.LONG_WINDOW`: 300 s, the same forecasts under any BLAS kernel)
and ``"ar"`` (long-memory AR), each shrunk per lead toward the window mean with weights fitted
on the train split, or learned online from each record where there is none
(:data:`SHRUNK_NAMES`; ``"sine-raw"``/``"ar-raw"`` unshrunk), ``"sine-paper"`` (the paper's
procedure as written, unshrunk), ``"mean"`` (window mean), ``"persistence"``, ``"oracle"`` and
``"none"``.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import inspect
import logging
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from deck_env.forecasts.tables import (
    channel_series,
    oracle_forecasts,
    realtime_forecasts,
    tables_from_deck,
    zero_tables,
)
from predictor._lib.jsonable import to_jsonable
from predictor.ar import ARPredictor
from predictor.base import check_predictor, clone
from predictor.naive import PersistencePredictor, WindowMeanPredictor
from predictor.shrinkage import ShrunkPredictor
from predictor.sine_summation import LONG_WINDOW, SineSummationPredictor

log = logging.getLogger(__name__)

__all__ = [
    "PREDICTOR_NAMES",
    "SHRUNK_NAMES",
    "ForecastSource",
    "NoForecasts",
    "OracleForecasts",
    "PredictorForecasts",
    "builtin_history_s",
    "ENTRY_POINT_GROUP",
    "check_predictor",
    "is_builtin_predictor",
    "plugin_predictor",
    "clone_predictor",
    "describe",
    "forecast_source",
]

#: Built-in predictor names -> the class and keyword arguments of the prototype predictor.
_NAMED_PREDICTORS: dict[str, tuple[type, dict[str, Any]]] = {
    "sine": (SineSummationPredictor, {"mode": "fast"}),
    "sine-raw": (SineSummationPredictor, {"mode": "fast"}),
    "sine-paper": (SineSummationPredictor, {"mode": "paper"}),
    "sine-long": (SineSummationPredictor, dict(LONG_WINDOW)),
    "ar": (ARPredictor, {}),
    "ar-raw": (ARPredictor, {}),
    "mean": (WindowMeanPredictor, {}),
    "persistence": (PersistencePredictor, {}),
}
#: Built-in names whose channels are shrunk toward the window mean (weights from the train
#: split, :mod:`deck_env.forecasts.shrinkage`); ``"-raw"`` are the same predictors unshrunk and
#: ``"sine-paper"`` stays the paper's method as written.
SHRUNK_NAMES: frozenset[str] = frozenset({"sine", "sine-long", "ar"})
PREDICTOR_NAMES: tuple[str, ...] = (*_NAMED_PREDICTORS, "oracle", "none")


class ForecastSource:
    """Base class of the forecast sources (see the module docstring).

    Class attributes: ``name`` (for tables, logs and cache file names), ``live`` (it can
    forecast step by step, ``forecast_mode="live"``), ``cached`` (its tables are worth caching
    on disk), ``sees_truth`` (its forecast is the true future: it forecasts from the true
    record), ``exact`` (its forecast has no error to calibrate), ``has_forecast`` (False: every
    forecast slot is 0), ``code_class`` (the class whose code decides its numbers besides the
    project's, for the cache's code version; ``None``: none). A subclass computes its deck
    forecasts in ``deck_forecasts`` (or its tables in :meth:`tables`).
    """

    name: str = "source"
    live: bool = False
    cached: bool = False
    sees_truth: bool = False
    exact: bool = False
    has_forecast: bool = True
    code_class: type | None = None
    #: the history this source's predictor asks for [s] (``None``: the env's ``window_s``)
    history_s: float | None = None

    def __setattr__(self, name: str, value: Any) -> None:
        if self.__dict__.get("_frozen"):
            raise AttributeError(f"{type(self).__name__} is immutable (make another source)")
        object.__setattr__(self, name, value)

    def identity(self, record: Any = None, spec: Any = None) -> dict[str, Any]:
        """JSON-safe description of what determines this source's numbers on ``record`` (cache
        key)."""
        return {"name": self.name}

    def with_shrinkage(self, shrinkage: Any) -> ForecastSource:
        """This source with the env's shrinkage weights (a
        :class:`~deck_env.forecasts.shrinkage.Shrinkage`) if it is shrunk, else itself."""
        return self

    def channel_weights(self, record: Any, spec: Any) -> dict[str, tuple[float, ...]] | None:
        """The shrinkage weights of each channel for ``record`` (``None``: unshrunk)."""
        return None

    def window_s(self, spec: Any) -> float:
        """The window this source's predictor sees [s]: its own ``history_s`` if it asks for
        one, else the env's ``window_s``; capped at the env's history."""
        own = self.history_s
        return min(float(own) if own else spec.window_s, spec.history)

    def window_samples(self, spec: Any, fs: float) -> int:
        """:meth:`window_s` in samples at ``fs``."""
        return int(round(self.window_s(spec) * fs))

    def tables(self, record: Any, spec: Any, grid: Any, progress: bool | None = None,
               chunk: int = 64) -> Any:
        """All forecast tables of one record (``spec.tables_type``): the deck forecast at every
        decision time (a subclass's ``deck_forecasts(record, spec, grid, progress)``: deck
        forecasts ``(n_k, 5, n_f)`` and fit RMSEs ``(n_k,)``), then ``spec.derive`` on chunks
        of it; ``ValueError`` naming the source if its forecasts are not finite."""
        deck, rmse = self.deck_forecasts(record, spec, grid, progress)
        return tables_from_deck(deck, rmse, spec, grid, self.name, chunk)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class PredictorForecasts(ForecastSource):
    """Forecasts of a predictor tracking the record in real time (one clone per channel);
    ``shrink``: blend each channel toward its window mean with weights fitted on the train split
    (:mod:`deck_env.forecasts.shrinkage`), where the env gives it train records (``shrinkage``,
    :meth:`with_shrinkage`)."""

    live = True
    cached = True

    def __init__(self, predictor: Any, name: str | None = None, shrink: bool = False,
                 shrinkage: Any = None) -> None:
        self.predictor = check_predictor(predictor)
        self.name = name or "custom"
        self.shrink = bool(shrink) or shrinkage is not None
        #: a deck_env.forecasts.shrinkage.Shrinkage (``None``: unshrunk)
        self.shrinkage: Any = shrinkage if self.shrink else None
        self.code_class = type(self.predictor)
        self.history_s = getattr(self.predictor, "history_s", None)
        self._frozen = True

    def with_shrinkage(self, shrinkage: Any) -> ForecastSource:
        if not self.shrink:
            return self
        return PredictorForecasts(self.predictor, self.name, True, shrinkage)

    def base_identity(self) -> dict[str, Any]:
        """Name, class and hyperparameters of the (unshrunk) predictor; for a class from
        outside the project also every instance attribute but learned ones (``name_``),
        private ones included (``self._level``), so two instances that differ only there
        never share tables."""
        p = self.predictor
        cls = type(p)
        if callable(getattr(p, "get_params", None)):
            params = p.get_params()
        else:
            params = {k: v for k, v in vars(p).items()
                      if not k.endswith("_") and not k.startswith("_")}
        out = {
            "name": self.name,
            "class": f"{cls.__module__}.{cls.__qualname__}",
            "params": describe(params),
        }
        if cls.__module__.split(".")[0] not in ("deck_env", "predictor"):
            out["attributes"] = describe({k: _array_digest(v) for k, v in
                                          sorted(getattr(p, "__dict__", {}).items())
                                          if k.startswith("_") or not k.endswith("_")})
        return out

    def channel_weights(self, record: Any, spec: Any) -> dict[str, tuple[float, ...]] | None:
        if self.shrinkage is None:
            return None
        return self.shrinkage.weights(
            self, lambda r: channel_series(r, spec.channels, spec.geometry), record.fs,
            self.window_s(spec), spec.decision_dt * spec.update_every, record.metadata.condition,
            spec.channels)

    def identity(self, record: Any = None, spec: Any = None) -> dict[str, Any]:
        """The predictor's identity (:meth:`base_identity`), with the shrinkage weights it uses
        on ``record`` (parameter objects are described by their class and values,
        :func:`describe`, never by a repr holding their memory address)."""
        out = self.base_identity()
        if record is not None and spec is not None:
            w = self.channel_weights(record, spec)
            if w is not None:
                out["shrinkage"] = {"leads_s": list(self.shrinkage.leads_s), "weights": w}
            elif self.shrinkage is not None:
                out["shrinkage"] = self.shrinkage.online_identity(self.name)
        return out

    def channel_predictors(self, record: Any, spec: Any, channels: tuple[str, ...]
                           ) -> Any:
        """Unfitted predictors for the channels on ``record``: the prototype, or a
        ``{channel: ShrunkPredictor}`` mapping when shrinkage applies (weights from the train
        split, or learned online where there is none)."""
        w = self.channel_weights(record, spec)
        if w is None and self.shrinkage is not None:
            return {c: self.shrinkage.online(self.new_predictor(), self.name)
                    for c in channels}
        if w is None:
            return self.new_predictor()
        leads = self.shrinkage.leads_s
        return {c: ShrunkPredictor(self.new_predictor(), leads, w[c]) for c in channels}

    def new_predictor(self) -> Any:
        """An unfitted copy of the prototype predictor."""
        return clone_predictor(self.predictor)

    def deck_forecasts(self, record: Any, spec: Any, grid: Any, progress: bool | None
                       ) -> tuple[np.ndarray, np.ndarray]:
        """By the real-time mode (:class:`~deck_env.forecasts.tables.DeckTracker`)."""
        m = record.metadata
        log.info("computing %s forecasts of record %s-%s (%d decision times)", self.name,
                 m.condition or m.source, m.realization, grid.n_k)
        return realtime_forecasts(record, self, spec, grid, progress)

    def __repr__(self) -> str:
        return f"PredictorForecasts({self.predictor!r}, name={self.name!r})"


class OracleForecasts(ForecastSource):
    """The true future as the forecast (evaluation only; never part of a deployable policy)."""

    name = "oracle"
    sees_truth = True
    exact = True

    def deck_forecasts(self, record: Any, spec: Any, grid: Any, progress: bool | None
                       ) -> tuple[np.ndarray, np.ndarray]:
        return oracle_forecasts(record, spec, grid), np.zeros(grid.n_k)


class NoForecasts(ForecastSource):
    """No forecast: every forecast slot of the observation is 0."""

    name = "none"
    has_forecast = False

    def tables(self, record: Any, spec: Any, grid: Any, progress: bool | None = None,
               chunk: int = 64) -> Any:
        return zero_tables(spec, grid)


@functools.cache
def _named_history_s(name: str) -> float | None:
    """The ``history_s`` a built-in predictor asks for (its class's default; no instance)."""
    cls, kwargs = _NAMED_PREDICTORS[name]
    p = inspect.signature(cls).parameters.get("history_s")
    return kwargs.get("history_s", None if p is None else p.default)


def builtin_history_s(window_s: float) -> float:
    """The longest history [s] any built-in predictor asks for (its ``history_s``; ``window_s``
    for those that ask for none)."""
    own = [_named_history_s(name) for name in _NAMED_PREDICTORS]
    return max([float(window_s)] + [float(h) for h in own if h])


def _array_digest(value: Any) -> Any:
    """A large array as its shape, dtype and sha256 (an identity, not its values); anything
    else as it is."""
    if isinstance(value, np.ndarray) and value.size > 64:
        data = np.ascontiguousarray(value)
        return {"array": list(data.shape), "dtype": str(data.dtype),
                "sha256": hashlib.sha256(data.tobytes()).hexdigest()}
    return value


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


def clone_predictor(p: Any) -> Any:
    """An unfitted copy with the same hyperparameters: ``predictor.clone`` for objects with
    ``get_params()``, else their ``clone()``, else a deep copy."""
    if callable(getattr(p, "get_params", None)):
        return clone(p)
    if callable(getattr(p, "clone", None)):
        return p.clone()
    return copy.deepcopy(p)


#: The entry-point group of installed predictor plug-ins: ``name = "package.module:Class"``.
ENTRY_POINT_GROUP = "deck_landing.predictors"


def is_builtin_predictor(name: Any) -> bool:
    """``name`` is one of :data:`PREDICTOR_NAMES` (a built-in, not a plug-in)."""
    return isinstance(name, str) and name in PREDICTOR_NAMES


def plugin_predictor(name: str) -> Any:
    """The predictor a plug-in name stands for: ``"package.module:Class"`` (or a factory
    function there: called with no arguments), or the name of an entry point of the
    :data:`ENTRY_POINT_GROUP` group (an installed package's). The object must meet the predictor
    contract (:func:`predictor.base.check_predictor`); ``ValueError`` naming the setting and the
    problem otherwise. Importing the module runs its code: a name the user gives, never one
    read from a data or model file (their loaders refuse plug-in names)."""
    from predictor._lib.plugins import load_plugin

    try:
        obj = load_plugin(name, ENTRY_POINT_GROUP, "predictor")
    except LookupError:
        raise ValueError(f"unknown predictor {name!r}; known: {PREDICTOR_NAMES}, a plug-in "
                         f"'package.module:Class' or an installed {ENTRY_POINT_GROUP!r} "
                         "entry point") from None
    return check_predictor(obj, f"predictor {name!r}")


def forecast_source(predictor: Any) -> ForecastSource:
    """The source for an env's ``predictor`` setting: a built-in name, a plug-in name
    (:func:`plugin_predictor`: ``"package.module:Class"`` or an entry point's name, labelled by
    that name), a predictor object, or a :class:`ForecastSource` (returned as is). Raises
    ``ValueError`` for anything else."""
    if isinstance(predictor, ForecastSource):
        return predictor
    if isinstance(predictor, str):
        if predictor not in PREDICTOR_NAMES:
            return PredictorForecasts(plugin_predictor(predictor), name=predictor)
        if predictor not in _NAMED_PREDICTORS:
            return {"oracle": OracleForecasts, "none": NoForecasts}[predictor]()
        cls, kwargs = _NAMED_PREDICTORS[predictor]
        return PredictorForecasts(cls(**kwargs), name=predictor, shrink=predictor in SHRUNK_NAMES)
    if inspect.isclass(predictor):
        raise ValueError(
            f"predictor must be a name or a predictor object, got the class "
            f"{predictor.__name__} (instantiate it: {predictor.__name__}())"
        )
    return PredictorForecasts(predictor)
