"""Several channels (for example heave, roll and pitch), each with its own 1-D predictor."""

from __future__ import annotations

import copy
import inspect
import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from predictor.base import BasePredictor, NotFittedError, check_derivatives, check_fs, clone


class MultiChannelPredictor:
    """One independent predictor per named channel.

    Parameters
    ----------
    base_or_factory : a predictor instance (cloned, unfitted, per channel), a predictor class
        (instantiated with no arguments), a callable taking the channel name or no argument and
        returning a predictor, or a mapping ``{channel: predictor}`` (each cloned).
    channels : channel names, in order.

    ``fit({name: y}, fs)``, ``predict(lead_times_s, derivative=0) -> {name: array}``,
    ``predict_many(lead_times_s, derivatives=(0,)) -> array (n_derivatives, n_channels, ...)``
    (all channels and derivative orders at once; the sine summations in one pass),
    ``update({name: y_new})``. Fitted attributes: ``predictors_`` (``{name: predictor}``),
    ``cutoff_``, ``fit_rmse_`` (``{name: float}``; NaN for a channel predictor without one).
    Predictor objects without ``get_params`` are copied with their ``clone()`` or, failing that,
    ``copy.deepcopy``.
    """

    def __init__(
        self,
        base_or_factory: Any,
        channels: Iterable[str] = ("heave", "roll", "pitch"),
    ) -> None:
        self.base_or_factory = base_or_factory
        self.channels = tuple(channels)

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        return {"base_or_factory": self.base_or_factory, "channels": self.channels}

    def set_params(self, **params: Any) -> MultiChannelPredictor:
        for key, value in params.items():
            if key not in ("base_or_factory", "channels"):
                raise ValueError(f"MultiChannelPredictor has no parameter {key!r}")
            setattr(self, key, value)
        return self

    def clone(self) -> MultiChannelPredictor:
        """Unfitted copy (predictor instances in the parameters are cloned, not shared)."""
        base = self.base_or_factory
        if isinstance(base, BasePredictor):
            base = clone(base)
        elif isinstance(base, Mapping):
            base = {k: clone(v) for k, v in base.items()}
        return MultiChannelPredictor(base, self.channels)

    def __repr__(self) -> str:
        return f"MultiChannelPredictor({self.base_or_factory!r}, channels={self.channels!r})"

    # ----------------------------------------------------------------------------- helpers
    def _make(self, name: str) -> Any:
        base = self.base_or_factory
        if isinstance(base, Mapping):
            if name not in base:
                raise ValueError(f"no predictor given for channel {name!r}")
            return clone(base[name])
        if isinstance(base, BasePredictor) or hasattr(base, "get_params") and not isinstance(
            base, type
        ):
            return clone(base)
        if isinstance(base, type):
            return base()
        if all(callable(getattr(base, m, None)) for m in ("fit", "predict", "update")):
            # a predictor object without get_params: its own clone(), else a deep copy
            return base.clone() if callable(getattr(base, "clone", None)) else copy.deepcopy(base)
        if callable(base):
            return _call_factory(base, name)
        raise ValueError(
            "base_or_factory must be a predictor, a predictor class, a factory or a mapping, "
            f"got {base!r}"
        )

    def _check_channels(self, data: Mapping[str, Any], what: str) -> None:
        if not isinstance(data, Mapping):
            raise ValueError(f"{what} must be a mapping {{channel: array}}, got {type(data)}")
        missing = [c for c in self.channels if c not in data]
        extra = [c for c in data if c not in self.channels]
        if missing or extra:
            raise ValueError(
                f"{what} channels do not match {self.channels}: missing {missing}, extra {extra}"
            )

    def _check_fitted(self) -> None:
        if not hasattr(self, "predictors_"):
            raise NotFittedError("this MultiChannelPredictor is not fitted yet; call fit first")

    # ----------------------------------------------------------------------------- protocol
    def fit(self, data: Mapping[str, Any], fs: float) -> MultiChannelPredictor:
        """Fit one predictor per channel on ``data[channel]`` (1-D windows, same length)."""
        if len(self.channels) == 0:
            raise ValueError("channels must not be empty")
        if len(set(self.channels)) != len(self.channels):
            raise ValueError(f"channel names must be unique, got {self.channels}")
        fs_ = check_fs(fs)
        self._check_channels(data, "fit data")
        lengths = {c: np.size(data[c]) for c in self.channels}
        if len(set(lengths.values())) != 1:
            raise ValueError(f"all channel windows must have the same length, got {lengths}")
        predictors = {c: self._make(c).fit(data[c], fs_) for c in self.channels}
        self.predictors_ = predictors
        self.fs_ = fs_
        self.cutoff_ = getattr(predictors[self.channels[0]], "cutoff_", None)
        self.fit_rmse_ = _fit_rmses(predictors)
        return self

    def predict(self, lead_times_s: Any, derivative: int = 0) -> dict[str, np.ndarray]:
        """``{channel: forecast}`` at ``lead_times_s`` seconds after the cutoff."""
        out = self.predict_many(lead_times_s, (derivative,))[0]
        return dict(zip(self.channels, out, strict=True))

    def predict_many(self, lead_times_s: Any, derivatives: Iterable[int] = (0,)) -> np.ndarray:
        """Forecasts of every channel for every derivative order, as one array:
        ``out[d, i]`` is channel ``channels[i]``'s forecast (``derivatives[d]``-th time
        derivative) at ``lead_times_s``; shape ``(len(derivatives), n_channels,
        *np.shape(lead_times_s))``.

        Channel predictors of one class with a ``predict_many(predictors, lead_times_s,
        derivatives)`` class method (:meth:`SineSummationPredictor.predict_many`) are evaluated
        together by it, the others by their ``predict``.
        """
        self._check_fitted()
        ds = tuple(check_derivatives(derivatives))
        preds = [self.predictors_[c] for c in self.channels]
        parts = []
        for cls, idx in _by_class(preds).items():
            many = getattr(cls, "predict_many", None)
            if callable(many) and len(idx) > 1:
                part = np.asarray(many([preds[i] for i in idx], lead_times_s, ds))
            else:
                part = np.array([[np.asarray(preds[i].predict(lead_times_s, d), dtype=np.float64)
                                  for i in idx] for d in ds])
            parts.append((idx, part))
        if len(parts) == 1:
            return parts[0][1]
        out = np.empty((len(ds), len(preds), *parts[0][1].shape[2:]))
        for idx, part in parts:
            out[:, idx] = part
        return out

    def update(self, data: Mapping[str, Any]) -> MultiChannelPredictor:
        """Append ``data[channel]`` to every channel (same number of samples) and re-fit."""
        self._check_fitted()
        self._check_channels(data, "update data")
        lengths = {c: np.size(data[c]) for c in self.channels}
        if len(set(lengths.values())) != 1:
            raise ValueError(f"all channel updates must have the same length, got {lengths}")
        for c in self.channels:
            self.predictors_[c].update(data[c])
        self.cutoff_ = getattr(self.predictors_[self.channels[0]], "cutoff_", None)
        self.fit_rmse_ = _fit_rmses(self.predictors_)
        return self


def _by_class(preds: list[Any]) -> dict[type, list[int]]:
    """Indices of ``preds`` grouped by their class, in order of first appearance."""
    groups: dict[type, list[int]] = {}
    for i, p in enumerate(preds):
        groups.setdefault(type(p), []).append(i)
    return groups


def _fit_rmses(predictors: Mapping[str, Any]) -> dict[str, float]:
    """Each channel's ``fit_rmse_`` (NaN for a predictor that does not report one)."""
    return {c: float(getattr(p, "fit_rmse_", math.nan)) for c, p in predictors.items()}


def _call_factory(factory: Callable[..., Any], name: str) -> Any:
    try:
        sig = inspect.signature(factory)
        n_required = sum(
            1
            for p in sig.parameters.values()
            if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
        )
        takes_arg = n_required >= 1 or any(
            p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD, p.VAR_POSITIONAL)
            for p in sig.parameters.values()
        )
    except (TypeError, ValueError):
        takes_arg = False
    return factory(name) if takes_arg else factory()
