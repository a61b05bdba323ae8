"""Common machinery of every predictor: parameters, validation, cloning and the update protocol.

Predictors follow the scikit-learn / sktime shape (``DEVELOPERS.md``): hyperparameters are the
keyword arguments of ``__init__`` and are stored unchanged under the same names; ``fit(y, fs)``
learns from a one-dimensional window sampled at ``fs`` Hz, sets trailing-underscore attributes and
returns ``self``; ``predict(lead_times_s, derivative=0)`` forecasts at lead times in seconds after
the window's last sample (``cutoff_``); ``update(y_new)`` appends new samples, drops as many of the
oldest and re-fits cheaply (the paper's real-time mode).

Time convention: ``fit`` puts the origin of time at the first sample of the window it is given, so
``cutoff_ = (n - 1) / fs`` after ``fit`` and each ``update`` advances it by ``len(y_new) / fs``.

The predictor contract (what ``DeckLanding-v0`` and ``DeckLandingRotorcraft-v0`` need of a user's
predictor object, checked by :func:`check_predictor` when the env is made):

* ``fit(y, fs)``: learn from a 1-D window ``y`` sampled at ``fs`` Hz; return ``self``.
* ``predict(lead_times_s, derivative=0)``: the forecast at each lead [s] after the window's last
  sample, as an array of the leads' shape; ``derivative=1`` its time derivative (the env asks for
  the deck's rate).
* ``update(y_new)``: append the new samples, drop as many of the oldest and re-fit (real time);
  :class:`BasePredictor` provides one that re-fits on the shifted window.
* optional ``fit_rmse_``: the in-sample RMSE of the last fit (the observation's ``fit_rmse``
  field; 0 when the predictor has none).
* optional ``history_s``: the window length [s] the predictor wants (else the env's
  ``history_s``).
* the cache key: ``get_params()`` when it has one, else its public attributes; for a class from
  outside this project also every instance attribute but learned ones (``name_``) and its
  source (its package's files, its module file, or a notebook cell's text); a class with no
  source at all (``python -c``) runs uncached, with one log line saying so.

Subclass :class:`BasePredictor` and implement ``_fit``/``_predict`` to get the validation, the
parameters and ``update`` for free (``predictor/naive.py`` is the smallest example).
"""

from __future__ import annotations

import copy
import inspect
import math
from collections.abc import Iterable
from typing import Any

import numpy as np


class NotFittedError(ValueError, AttributeError):
    """Raised when a predictor is used before ``fit`` (a ``ValueError``, like scikit-learn's)."""


def check_series(y: Any, name: str = "y", min_samples: int = 1) -> np.ndarray:
    """Return ``y`` as a 1-D float64 array of finite values, or raise ``ValueError``."""
    try:
        arr = np.asarray(y, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 1-D array of numbers: {exc}") from exc
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
    if arr.size < min_samples:
        raise ValueError(f"{name} needs at least {min_samples} samples, got {arr.size}")
    if not np.isfinite(arr).all():
        n_bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise ValueError(f"{name} contains {n_bad} non-finite value(s) (NaN or inf)")
    return arr


def _bound_text(low: float, high: float, low_open: bool, high_open: bool) -> str:
    if low == -math.inf and high == math.inf:
        return ""
    if high == math.inf:
        return f" {'>' if low_open else '>='} {low:g}"
    if low == -math.inf:
        return f" {'<' if high_open else '<='} {high:g}"
    return f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


def check_in_range(name: str, value: Any, low: float = -math.inf, high: float = math.inf, *,
                   low_open: bool = False, high_open: bool = False,
                   what: str = "number") -> float:
    """Return ``value`` as a finite float between ``low`` and ``high`` (each bound included
    unless ``low_open`` / ``high_open``; an infinite bound is no bound), or raise ``ValueError``
    naming ``name``, the bound and the value. Bools and strings are refused."""
    bound = _bound_text(low, high, low_open, high_open)
    if isinstance(value, (bool, np.bool_, str, bytes)):  # float() would take True, "2", b"2"
        raise ValueError(f"{name} must be a {what}{bound}, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a {what}{bound}, got {value!r}") from exc
    if not (math.isfinite(v) and (low < v if low_open else low <= v)
            and (v < high if high_open else v <= high)):
        raise ValueError(f"{name} must be a finite {what}{bound}, got {value!r}")
    return v


def check_finite(name: str, value: Any, what: str = "number") -> float:
    """Return ``value`` as a finite float, or raise ``ValueError`` naming ``name``."""
    return check_in_range(name, value, what=what)


def check_positive(name: str, value: Any, what: str = "number") -> float:
    """Return ``value`` as a finite float > 0, or raise ``ValueError`` naming ``name``."""
    return check_in_range(name, value, 0.0, low_open=True, what=what)


def check_nonneg(name: str, value: Any, what: str = "number") -> float:
    """Return ``value`` as a finite float >= 0, or raise ``ValueError`` naming ``name``."""
    return check_in_range(name, value, 0.0, what=what)


def check_integer(name: str, value: Any, low: float = -math.inf, high: float = math.inf) -> int:
    """Return ``value`` as an ``int`` in ``[low, high]`` (an infinite bound is no bound), or
    raise ``ValueError`` naming ``name``, the bound and the value. Only integers pass (numpy's
    too): bools, floats such as ``4.5`` (``int()`` would truncate it silently) and strings are
    refused."""
    bound = _bound_text(low, high, False, False)
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer))
            or not low <= value <= high):
        raise ValueError(f"{name} must be an integer{bound}, got {value!r}")
    return int(value)


def check_fs(fs: Any) -> float:
    """Return the sample rate as a positive finite float, or raise ``ValueError``."""
    return check_positive("fs", fs, "sample rate in Hz")


#: The methods of the predictor contract (module docstring).
PREDICTOR_METHODS: tuple[str, ...] = ("fit", "predict", "update")


def check_predictor(predictor: Any, name: str = "predictor") -> Any:
    """Return ``predictor`` if it meets the predictor contract (module docstring): callable
    ``fit``, ``predict`` and ``update``, and a ``predict`` that takes ``derivative`` (by name or
    ``**kwargs``); else ``ValueError`` naming ``name``, its class and what is missing."""
    what = f"{name} ({type(predictor).__name__})"
    missing = [m for m in PREDICTOR_METHODS if not callable(getattr(predictor, m, None))]
    if missing:
        raise ValueError(f"{what} lacks the predictor method(s) {', '.join(missing)}: a "
                         "predictor needs fit(y, fs), predict(lead_times_s, derivative=0) and "
                         "update(y_new) (predictor.base's contract)")
    try:
        params = inspect.signature(predictor.predict).parameters
    except (TypeError, ValueError):  # no signature to read (a builtin): trust it
        return predictor
    if "derivative" not in params and not any(p.kind is p.VAR_KEYWORD for p in params.values()):
        raise ValueError(f"{what}.predict must take derivative=0|1 (the env asks for the deck "
                         "rate with derivative=1): predict(lead_times_s, derivative=0)")
    return predictor


#: The longest lead [s] any predictor forecasts at: one hour, far past any deck-motion forecast
#: (the seed paper forecasts seconds ahead; skill is gone beyond about 20 s, facts "The seed
#: paper"). The bound is the AR's (``predictor.ar``, whose recursion runs out to the largest lead,
#: so it bounds a forecast's cost) made every predictor's: a sine summation's phase ``w t`` has
#: no significant digit left far out (float64's spacing exceeds ``2 pi`` beyond 2**55 s, about
#: 4e16 s; at 1e300 s the forecast is a number without meaning), and a lead is never negative
#: (the past is the fit, not a forecast).
MAX_LEAD_S: float = 3600.0


def check_lead_times(lead_times_s: Any) -> np.ndarray:
    """Return lead times [s] as a float64 array (any shape, scalars allowed): the one lead rule of
    every predictor's ``predict``, each lead finite and in ``[0, MAX_LEAD_S]`` (a lead is a time
    after the window's last sample: the past is the fit, not a forecast); else ``ValueError``
    naming the range and the values outside it."""
    try:
        lt = np.asarray(lead_times_s, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"lead_times_s must be numbers of seconds: {exc}") from exc
    if not lt.size:
        return lt
    lo, hi = float(lt.min()), float(lt.max())  # NaN propagates; +-inf lies outside the range
    if not 0.0 <= lo <= hi <= MAX_LEAD_S:
        if not np.isfinite(lt).all():
            raise ValueError("lead_times_s must be finite (got NaN or inf)")
        raise ValueError(f"lead_times_s must lie in [0, MAX_LEAD_S={MAX_LEAD_S:g}] s "
                         f"(predictor.base.MAX_LEAD_S), got {lo:g} to {hi:g} s")
    return lt


def check_derivative(derivative: Any) -> int:
    """Return the derivative order (0, 1 or 2), or raise ``ValueError``."""
    if isinstance(derivative, bool) or derivative not in (0, 1, 2):
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
    return int(derivative)


def check_derivatives(derivatives: Iterable[Any]) -> list[int]:
    """The derivative orders of a ``predict_many`` call: at least one, each 0, 1 or 2."""
    ds = [check_derivative(d) for d in derivatives]
    if not ds:
        raise ValueError("derivatives must name at least one derivative order")
    return ds


class BasePredictor:
    """Base class: ``get_params``/``set_params``/``clone``, validation and a default ``update``.

    Subclasses implement ``_fit(y, fs)`` (``y`` already validated) and
    ``_predict(lead_times_s, derivative)`` (validated array of leads after ``cutoff_``), and may
    override ``_update(y, n_new)`` with a cheaper warm-started re-fit of the shifted window ``y``.
    """

    #: Smallest window ``fit`` accepts (subclasses raise it or check in ``_min_samples``).
    _min_samples_default: int = 1

    # ----------------------------------------------------------------------------- parameters
    @classmethod
    def _param_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [
            p.name
            for p in sig.parameters.values()
            if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        ]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Hyperparameters (the ``__init__`` arguments) as a dict."""
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any) -> BasePredictor:
        """Set hyperparameters by name; unknown names raise ``ValueError``."""
        valid = set(self._param_names())
        for key, value in params.items():
            if key not in valid:
                raise ValueError(f"{type(self).__name__} has no parameter {key!r}")
            setattr(self, key, value)
        return self

    def clone(self) -> BasePredictor:
        """Unfitted copy with the same hyperparameters."""
        return clone(self)

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    # ----------------------------------------------------------------------------- state
    @property
    def is_fitted(self) -> bool:
        return hasattr(self, "cutoff_")

    def _check_fitted(self) -> None:
        if not self.is_fitted:
            raise NotFittedError(
                f"this {type(self).__name__} is not fitted yet; call fit(y, fs) before "
                "predict() or update()"
            )

    def _min_samples(self) -> int:
        return self._min_samples_default

    # ----------------------------------------------------------------------------- protocol
    def fit(self, y: Any, fs: float) -> BasePredictor:
        """Fit on the 1-D window ``y`` sampled at ``fs`` Hz; returns ``self``."""
        fs_ = check_fs(fs)
        self._validate_params()  # first: the window's minimum length may depend on them
        arr = check_series(y, "y", self._min_samples())
        for attr in [a for a in vars(self) if a.endswith("_") and not a.startswith("_")]:
            delattr(self, attr)
        self.fs_ = fs_
        self.n_samples_ = int(arr.size)
        self.window_ = arr.copy()
        self.window_.flags.writeable = False
        self._fit(self.window_, fs_)
        self.cutoff_ = (arr.size - 1) / fs_
        return self

    def predict(self, lead_times_s: Any, derivative: int = 0) -> np.ndarray:
        """Forecast (or its 1st/2nd time derivative) at ``lead_times_s`` seconds after the cutoff.

        The result has the shape of ``lead_times_s`` and is always finite.
        """
        self._check_fitted()
        lt = check_lead_times(lead_times_s)
        d = check_derivative(derivative)
        out = np.asarray(self._predict(lt.reshape(-1), d), dtype=np.float64).reshape(lt.shape)
        return out

    def update(self, y_new: Any) -> BasePredictor:
        """Append ``y_new``, drop as many of the oldest samples, and re-fit cheaply."""
        self._check_fitted()
        new = check_series(y_new, "y_new", 0)
        m = int(new.size)
        if m == 0:
            return self
        n = self.n_samples_
        window = np.concatenate([self.window_, new])[-n:]
        window.flags.writeable = False
        self.window_ = window
        self._update(window, m)
        self.cutoff_ = self.cutoff_ + m / self.fs_
        return self

    # ----------------------------------------------------------------------------- hooks
    def _validate_params(self) -> None:
        """Check hyperparameters; raise ``ValueError`` naming the bad one."""

    def _fit(self, y: np.ndarray, fs: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        raise NotImplementedError  # pragma: no cover - abstract

    def _update(self, y: np.ndarray, n_new: int) -> None:
        """Default real-time step: a fresh fit of the shifted window."""
        self._fit(y, self.fs_)


class WrappedPredictor(BasePredictor):
    """Template of a predictor around another one (hyperparameter ``base``).

    ``fit`` fits a clone of ``base`` on the same window (``base_``); ``update`` passes the new
    samples to ``base_`` (its own warm-started step), then appends them to this predictor's
    window; both end in :meth:`_refresh`, where a subclass recomputes what it derives from the
    window (calling ``super()._refresh(y)``, which copies the base's ``fit_rmse_`` and
    ``fallback_``). Subclasses implement ``_predict`` from ``base_``.
    """

    base: Any

    def _fit(self, y: np.ndarray, fs: float) -> None:
        self.base_ = clone(self.base).fit(y, fs)
        self._refresh(y)

    def update(self, y_new: Any) -> WrappedPredictor:
        """Pass ``y_new`` to the base, then append it to this predictor's window."""
        self._check_fitted()
        new = check_series(y_new, "y_new", 0)
        if new.size:
            self.base_.update(new)
            super().update(new)
        return self

    def _update(self, y: np.ndarray, n_new: int) -> None:
        self._refresh(y)

    def _refresh(self, y: np.ndarray) -> None:
        self.fit_rmse_ = float(getattr(self.base_, "fit_rmse_", math.nan))
        self.fallback_ = getattr(self.base_, "fallback_", None)


def clone(predictor: Any) -> Any:
    """Return an unfitted copy of ``predictor`` with the same hyperparameters.

    Works for any object with ``get_params()`` (this package's predictors, scikit-learn-like
    estimators); hyperparameter values are deep-copied.
    """
    if not hasattr(predictor, "get_params"):
        raise ValueError(f"cannot clone {predictor!r}: it has no get_params()")
    params = {k: copy.deepcopy(v) for k, v in predictor.get_params(deep=False).items()}
    return type(predictor)(**params)
