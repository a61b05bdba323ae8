"""Calibrated forecast intervals around any predictor: split conformal prediction per lead.

A landing decision is a risk decision: not "is the forecast touchdown inside the limits" but "how
likely is it to be outside them". :class:`ConformalPredictor` wraps any predictor (the
:class:`~predictor.base.BasePredictor` protocol) and turns its point forecast into intervals,
quantiles and exceedance probabilities that hold, on data like the calibration data, for forecasts
made the way the environment makes them.

How (split conformal, Vovk et al. 2005; Lei et al. 2018; Angelopoulos & Bates 2023):

1. **Residuals in real-time mode.** :meth:`ConformalPredictor.calibrate` runs the base along each
   calibration series exactly as the environment runs predictors: fitted once on a window of
   ``window_s`` seconds at the first origin, then ``update``-d every ``step_s`` seconds (0.5 s,
   the environment's forecast update) with the new samples, forecasting at every origin
   (:func:`collect_residuals`, built on :func:`predictor.rolling_origin`). The residual at origin
   ``o`` and lead ``L`` is ``r = truth(o + L) - forecast(L)``. Give it VALIDATION data (the
   project's splits: ``deck_env.records.SPLITS``, realizations 5-6): never the test split.
2. **Local scaling** (``scale="window_std"``, the default). Each residual is divided by the
   spread ``s`` of the window the forecast was made from (its population standard deviation,
   floored at ``spread_floor`` times the median calibration spread so a constant window still
   gets a non-zero interval); at prediction the tables are multiplied by the current window's
   ``s``. Intervals then widen in rougher seas. ``scale=None`` uses raw residuals (``s = 1``).
3. **Quantile tables per lead.** Per calibrated lead the empirical quantile function of
   ``|r| / s`` (for intervals) and of the signed ``r / s`` (for quantiles and probabilities) is
   stored on a grid of levels (every order statistic when there are at most ``max_levels``
   residuals per lead; else ``max_levels + 1`` evenly spaced levels, linear in between), in a
   :class:`ConformalCalibration`: plain arrays, JSON-safe (``to_dict``/``from_dict``, no pickle),
   with a :meth:`~ConformalCalibration.fingerprint` for cache keys.
4. **Finite-sample correction.** The interval at coverage ``c`` is ``f +- s q`` with ``q`` the
   ``k``-th smallest ``|r| / s``, ``k = ceil((n + 1) c)`` (the split-conformal rank: its level is
   ``ceil((n + 1) c) / n``); a coverage needing ``k > n`` raises ``ValueError`` (the interval
   would be infinite). For exchangeable residuals this covers with probability >= ``c``.
   Signed quantiles at level ``q`` use rank ``ceil((n + 1) q)`` for ``q >= 1/2`` and
   ``floor((n + 1) q)`` below (each one-sided bound conservative), clipped to ``[1, n]``: levels
   0 and 1 give the smallest and largest calibration residual.
5. **Between and beyond calibrated leads.** Tables are interpolated linearly in the lead between
   calibrated leads (quantile averaging keeps them monotone). A lead outside the calibrated range
   raises ``ValueError`` (nothing is extrapolated).

Choices where the method leaves room (documented, tested):

* :meth:`~ConformalPredictor.predict_interval` is symmetric in ``|r|``: it always contains the
  point forecast (``low <= point <= high``) and has the exact split-conformal guarantee;
  :meth:`~ConformalPredictor.predict_quantiles` and the probabilities use the signed residuals, so
  a biased or skewed error distribution shows there honestly (the central interval between the
  signed quantiles ``(1 - c) / 2`` and ``(1 + c) / 2`` also covers with probability >= ``c``, but
  need not contain the point forecast).
* :meth:`~ConformalPredictor.predict_cdf`: the empirical CDF of the calibration residuals (linear
  between order statistics), shrunk toward 1/2 as ``(n F + 1/2) / (n + 1)``, so an event beyond
  every calibration residual gets probability ``1 / (2 (n + 1))``, not 0 (the midpoint of the
  conformal predictive distribution's bounds ``[j, j + 1] / (n + 1)``).

What the guarantee does NOT cover (say so wherever the numbers are used): consecutive origins
0.5 s apart give strongly correlated residuals, so the calibration sample holds far fewer
independent errors than residuals, and the coverage guarantee is marginal over origins of data
*like the calibration data*: a test sea state with other statistics (spread, spectrum) than the
calibration one can under- or over-cover; the window-std scaling absorbs a change in spread, not
one in spectral shape. Intervals are for the value (``derivative=0``) only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from predictor._lib.jsonable import to_jsonable
from predictor._lib.rolling_origin import rolling_origin, stepped_origins
from predictor.base import WrappedPredictor, check_fs, check_lead_times, check_series
from predictor.shrinkage import preferred_window_s

__all__ = [
    "CALIBRATION_FORMAT",
    "DEFAULT_CALIBRATION_LEADS_S",
    "DEFAULT_MAX_LEVELS",
    "DEFAULT_SPREAD_FLOOR",
    "SCALES",
    "ConformalCalibration",
    "ConformalPredictor",
    "ResidualSet",
    "base_description",
    "calibration_from_residuals",
    "check_coverage",
    "check_quantile_levels",
    "collect_residuals",
    "window_spread",
]

#: Leads [s] calibrated by default: 0-30 s, 1 s apart (the environment asks for up to 29.9 s).
DEFAULT_CALIBRATION_LEADS_S: tuple[float, ...] = tuple(float(x) for x in range(0, 31))
#: The local spread estimates ``scale`` may name (``None``: raw residuals).
SCALES: tuple[str | None, ...] = ("window_std", None)
#: The spread floor, as a fraction of the median calibration window spread (*assumed*: a window
#: ten times calmer than typical is still given a tenth of the typical interval).
DEFAULT_SPREAD_FLOOR = 0.1
#: Most levels stored per quantile table (beyond this many residuals per lead the table is a grid).
DEFAULT_MAX_LEVELS = 1000
#: Version of :meth:`ConformalCalibration.to_dict`'s layout.
CALIBRATION_FORMAT = 1
_FUZZ = 1e-9  # rank arithmetic: (n + 1) c is an integer up to rounding


# ------------------------------------------------------------------------------- validation
def check_coverage(coverage: Any) -> float:
    """``coverage`` as a float in (0, 1), or ``ValueError``."""
    try:
        c = float(coverage)
    except (TypeError, ValueError):
        raise ValueError(f"coverage must be a number in (0, 1), got {coverage!r}") from None
    if not (math.isfinite(c) and 0.0 < c < 1.0):
        raise ValueError(f"coverage must lie strictly between 0 and 1, got {coverage!r}")
    return c


def check_quantile_levels(q: Any) -> np.ndarray:
    """Quantile levels as a 1-D float array in [0, 1], non-decreasing; else ``ValueError``."""
    try:
        arr = np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"q must be a sequence of quantile levels in [0, 1], got {q!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"q must be a non-empty 1-D sequence of levels, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
        bad = arr[~(np.isfinite(arr) & (arr >= 0.0) & (arr <= 1.0))]
        raise ValueError(f"quantile levels must lie in [0, 1], got {bad.tolist()}")
    if np.any(np.diff(arr) < 0):
        i = int(np.flatnonzero(np.diff(arr) < 0)[0])
        raise ValueError(f"quantile levels must be sorted (non-decreasing): q[{i}]={arr[i]:g} > "
                         f"q[{i + 1}]={arr[i + 1]:g}")
    return arr


def window_spread(y: Any) -> float:
    """Population standard deviation of a window, computed without overflow (finite for any
    finite input): the local spread ``s`` of ``scale="window_std"``."""
    arr = np.asarray(y, dtype=np.float64)
    big = float(np.max(np.abs(arr))) if arr.size else 0.0
    if big == 0.0:
        return 0.0
    return big * float(np.std(arr / big))


def base_description(base: Any) -> dict[str, Any]:
    """JSON-safe class and hyperparameters of a predictor (what the calibration was made for)."""
    cls = type(base)
    params = base.get_params() if callable(getattr(base, "get_params", None)) else {}
    desc = {"class": f"{cls.__module__}.{cls.__qualname__}", "params": to_jsonable(params)}
    return json.loads(json.dumps(desc, sort_keys=True))


# ------------------------------------------------------------------------------- residuals
@dataclasses.dataclass(frozen=True, eq=False)
class ResidualSet:
    """Real-time forecasts of one predictor along some series, pooled over origins.

    Row ``i`` is one origin: ``predictions[i, j]`` the forecast at ``lead_times_s[j]``,
    ``truth[i, j]`` the series there, ``residuals = truth - predictions``; ``spreads[i]`` and
    ``window_means[i]`` the population std and the mean of the window the forecast was made from;
    ``series_index[i]`` which series, ``origins[i]`` the sample index of the window's last sample.
    """

    lead_times_s: np.ndarray
    predictions: np.ndarray
    truth: np.ndarray
    spreads: np.ndarray
    window_means: np.ndarray
    series_index: np.ndarray
    origins: np.ndarray
    window_s: float
    step_s: float
    fs: tuple[float, ...]
    base: dict[str, Any]
    fallbacks: int = 0

    @property
    def residuals(self) -> np.ndarray:
        return self.truth - self.predictions

    @property
    def n_origins(self) -> int:
        return int(self.predictions.shape[0])

    def subset(self, rows: Any) -> ResidualSet:
        """The same set restricted to ``rows`` (an index or boolean array)."""
        r = np.asarray(rows)
        return dataclasses.replace(
            self, predictions=self.predictions[r], truth=self.truth[r], spreads=self.spreads[r],
            window_means=self.window_means[r], series_index=self.series_index[r],
            origins=self.origins[r])

    def with_predictions(self, predictions: Any, base: Mapping[str, Any]) -> ResidualSet:
        """The same origins with other forecasts (e.g. a shrunk variant computed from these)."""
        p = np.asarray(predictions, dtype=np.float64)
        if p.shape != self.predictions.shape or not np.all(np.isfinite(p)):
            raise ValueError(f"predictions must be finite with shape {self.predictions.shape}, "
                             f"got {p.shape}")
        return dataclasses.replace(self, predictions=p, base=dict(base))


def _check_leads_for_calibration(lead_times_s: Any) -> np.ndarray:
    lt = check_lead_times(lead_times_s).reshape(-1)
    if lt.size == 0:
        raise ValueError("lead_times_s must not be empty")
    if lt[0] < 0 or np.any(np.diff(lt) <= 0):
        raise ValueError(f"calibration lead_times_s must be >= 0 and strictly increasing, got "
                         f"{lt.tolist()}")
    return lt


def collect_residuals(
    base: Any,
    series: Sequence[Any],
    fs: float | Sequence[float],
    lead_times_s: Iterable[float] = DEFAULT_CALIBRATION_LEADS_S,
    *,
    window_s: float | None = None,
    step_s: float = 0.5,
    start_s: float | Sequence[float | None] | None = None,
    max_duration_s: float | None = None,
    seed: int = 0,
    progress: bool = False,
) -> ResidualSet:
    """Run ``base`` in real-time mode along each 1-D series and pool its forecasts.

    Per series: fitted (a fresh clone) on the window of ``window_s`` seconds (default: the base's
    ``history_s``, else 50 s; :func:`predictor.preferred_window_s`) ending at the first origin,
    then ``update``-d every ``step_s`` seconds (``max(1, round(step_s fs))`` samples) with the new
    samples, forecasting ``lead_times_s`` at every origin. Origins run from the first full window
    (or from ``start_s`` seconds into the series, one value or one per series; the window may
    reach back before it) to the last one whose longest lead is still in the series;
    ``max_duration_s`` keeps that many seconds of them, from an offset drawn from
    ``numpy.random.default_rng(seed)`` (the only random choice). ``fs``: one rate for all series
    or one per series. ``progress`` shows a tqdm bar over the origins (tqdm imported only then).
    """
    lt = _check_leads_for_calibration(lead_times_s)
    for m in ("fit", "predict", "update"):
        if not callable(getattr(base, m, None)):
            raise ValueError(f"base must be a predictor (fit, predict, update), got {base!r}")
    items = list(series)
    if not items:
        raise ValueError("collect_residuals needs at least one series")
    rates = list(fs) if isinstance(fs, (list, tuple, np.ndarray)) else [fs] * len(items)
    if len(rates) != len(items):
        raise ValueError(f"fs gives {len(rates)} sample rates for {len(items)} series")
    starts = (list(start_s) if isinstance(start_s, (list, tuple, np.ndarray))
              else [start_s] * len(items))
    if len(starts) != len(items):
        raise ValueError(f"start_s gives {len(starts)} start times for {len(items)} series")
    win_s = preferred_window_s(base) if window_s is None else float(window_s)
    if not (math.isfinite(win_s) and win_s > 0):
        raise ValueError(f"window_s must be a positive number of seconds, got {window_s!r}")
    if not (math.isfinite(float(step_s)) and float(step_s) > 0):
        raise ValueError(f"step_s must be a positive number of seconds, got {step_s!r}")
    rng = np.random.default_rng(seed)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("p", "t", "s", "m", "i", "o")}
    rates_f: list[float] = []
    fallbacks = 0
    for i, item in enumerate(items):
        f_s = check_fs(rates[i])
        rates_f.append(f_s)
        where = f"series[{i}]"
        y = check_series(item, where, 2)
        window = int(round(win_s * f_s))
        step = max(1, int(round(float(step_s) * f_s)))
        org = stepped_origins(y.size, f_s, window, float(lt[-1]), step, start_s=starts[i],
                              max_duration_s=max_duration_s, rng=rng, where=where)
        iterate = None
        if progress:
            from tqdm.auto import tqdm

            def iterate(it, _i=i, _n=org.size):
                return tqdm(it, desc=f"conformal residuals, series {_i + 1}/{len(items)}",
                            total=_n, leave=False)
        r = rolling_origin(base, y, f_s, win_s, lt, origins=org, mode="update", iterate=iterate)
        parts["p"].append(r.predictions)
        parts["t"].append(r.truth)
        parts["s"].append(np.array([window_spread(y[o - window + 1 : o + 1]) for o in org]))
        parts["m"].append(r.window_mean)
        parts["i"].append(np.full(org.size, i))
        parts["o"].append(org)
        fallbacks += int(r.fallbacks)
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    return ResidualSet(lead_times_s=lt, predictions=cat["p"], truth=cat["t"], spreads=cat["s"],
                       window_means=cat["m"], series_index=cat["i"], origins=cat["o"],
                       window_s=win_s, step_s=float(step_s), fs=tuple(rates_f),
                       base=base_description(base), fallbacks=fallbacks)


# ------------------------------------------------------------------------------- tables
def _quantile_table(values: np.ndarray, max_levels: int) -> tuple[np.ndarray, np.ndarray]:
    """Levels and the inverted-CDF quantile function of each column of ``values`` (n, m):
    ``Q(p) = x_(max(1, ceil(n p)))``; every order statistic when ``n <= max_levels``."""
    n = values.shape[0]
    x = np.sort(values, axis=0)
    k = n if n <= max_levels else int(max_levels)
    j = np.arange(k + 1)
    levels = j / k
    ranks = np.maximum(1, -(-n * j // k))  # ceil(n j / k) in integers
    return levels, np.ascontiguousarray(x[ranks - 1].T)


def calibration_from_residuals(
    rs: ResidualSet,
    scale: str | None = "window_std",
    spread_floor: float = DEFAULT_SPREAD_FLOOR,
    max_levels: int = DEFAULT_MAX_LEVELS,
) -> ConformalCalibration:
    """The :class:`ConformalCalibration` of a :class:`ResidualSet` (see the module docstring)."""
    if scale not in SCALES:
        raise ValueError(f"scale must be one of {SCALES}, got {scale!r}")
    floor = float(spread_floor)
    if not (math.isfinite(floor) and floor > 0):
        raise ValueError(f"spread_floor must be a finite number > 0, got {spread_floor!r}")
    if isinstance(max_levels, bool) or not isinstance(max_levels, (int, np.integer)) \
            or max_levels < 1:
        raise ValueError(f"max_levels must be an integer >= 1, got {max_levels!r}")
    r = rs.residuals
    if r.shape[0] < 1 or not np.all(np.isfinite(r)):
        raise ValueError("calibration needs at least one origin with finite residuals")
    reference = float(np.median(rs.spreads))
    if scale == "window_std":
        if not reference > 0:
            raise ValueError("scale='window_std' needs calibration windows that vary: the median "
                             "window standard deviation is 0 (use scale=None)")
        min_spread = floor * reference
        z = r / np.maximum(rs.spreads, min_spread)[:, None]
    else:
        min_spread = 0.0
        z = r
    levels, abs_q = _quantile_table(np.abs(z), int(max_levels))
    _, signed_q = _quantile_table(z, int(max_levels))
    return ConformalCalibration(
        lead_times_s=rs.lead_times_s, levels=levels, abs_quantiles=abs_q,
        signed_quantiles=signed_q, n_residuals=int(r.shape[0]), scale=scale,
        min_spread=min_spread, reference_spread=reference, window_s=rs.window_s,
        step_s=rs.step_s, fs=tuple(sorted(set(rs.fs))), base=dict(rs.base),
        n_series=int(np.unique(rs.series_index).size))


def _array(name: str, value: Any, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"calibration {name} must be an array of numbers") from None
    if arr.ndim != ndim:
        raise ValueError(f"calibration {name} must be {ndim}-D, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"calibration {name} holds non-finite values")
    arr.setflags(write=False)
    return arr


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class ConformalCalibration:
    """Residual quantile tables per lead (see the module docstring); JSON-safe, no pickle.

    Attributes
    ----------
    lead_times_s : (m,) calibrated leads [s], strictly increasing, >= 0.
    levels : (k,) levels from 0 to 1, strictly increasing.
    abs_quantiles : (m, k) quantile function of ``|r| / s`` per lead (non-decreasing rows, >= 0).
    signed_quantiles : (m, k) quantile function of ``r / s`` per lead (``r = truth - forecast``).
    n_residuals : residuals per lead (origins pooled over the calibration series).
    scale : ``"window_std"`` or ``None`` (then ``s = 1``).
    min_spread : the floor of ``s`` (``spread_floor`` x ``reference_spread``; 0 when unscaled).
    reference_spread : median window spread over the calibration origins.
    window_s, step_s, fs : the window [s], real-time step [s] and sample rate(s) [Hz] calibrated.
    base : class and hyperparameters of the base predictor (:func:`base_description`).
    n_series : how many calibration series.
    """

    lead_times_s: np.ndarray
    levels: np.ndarray
    abs_quantiles: np.ndarray
    signed_quantiles: np.ndarray
    n_residuals: int
    scale: str | None
    min_spread: float
    reference_spread: float
    window_s: float
    step_s: float
    fs: tuple[float, ...]
    base: dict[str, Any]
    n_series: int = 1

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        lt = _array("lead_times_s", self.lead_times_s, 1)
        if lt.size == 0 or lt[0] < 0 or np.any(np.diff(lt) <= 0):
            raise ValueError("calibration lead_times_s must be non-empty, >= 0 and strictly "
                             "increasing")
        lv = _array("levels", self.levels, 1)
        if lv.size < 2 or lv[0] != 0.0 or lv[-1] != 1.0 or np.any(np.diff(lv) <= 0):
            raise ValueError("calibration levels must rise strictly from 0 to 1")
        for name in ("abs_quantiles", "signed_quantiles"):
            t = _array(name, getattr(self, name), 2)
            if t.shape != (lt.size, lv.size):
                raise ValueError(f"calibration {name} must have shape ({lt.size}, {lv.size}) "
                                 f"(leads, levels), got {t.shape}")
            if np.any(np.diff(t, axis=1) < 0):
                raise ValueError(f"calibration {name} must be non-decreasing along the levels")
            set_(self, name, t)
        if np.any(self.abs_quantiles < 0):
            raise ValueError("calibration abs_quantiles must be >= 0")
        n = self.n_residuals
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"calibration n_residuals must be an integer >= 1, got {n!r}")
        if self.scale not in SCALES:
            raise ValueError(f"calibration scale must be one of {SCALES}, got {self.scale!r}")
        for name in ("min_spread", "reference_spread"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) \
                    or not math.isfinite(v) or v < 0:
                raise ValueError(f"calibration {name} must be a finite number >= 0, got {v!r}")
            set_(self, name, float(v))
        if self.scale == "window_std" and not self.min_spread > 0:
            raise ValueError("calibration with scale='window_std' needs min_spread > 0")
        for name in ("window_s", "step_s"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) \
                    or not (math.isfinite(v) and v > 0):
                raise ValueError(f"calibration {name} must be a positive number, got {v!r}")
            set_(self, name, float(v))
        try:
            rates = tuple(float(f) for f in self.fs)
        except (TypeError, ValueError):
            raise ValueError(f"calibration fs must be a list of rates, got {self.fs!r}") from None
        if not rates or not all(math.isfinite(f) and f > 0 for f in rates):
            raise ValueError(f"calibration fs must be positive rates, got {self.fs!r}")
        set_(self, "fs", rates)
        if not isinstance(self.base, Mapping) or "class" not in self.base:
            raise ValueError("calibration base must be a mapping with the base's 'class' and "
                             "'params'")
        set_(self, "base", json.loads(json.dumps(to_jsonable(dict(self.base)), sort_keys=True)))
        ns = self.n_series
        if isinstance(ns, bool) or not isinstance(ns, (int, np.integer)) or ns < 1:
            raise ValueError(f"calibration n_series must be an integer >= 1, got {ns!r}")
        set_(self, "n_residuals", int(n))
        set_(self, "n_series", int(ns))
        set_(self, "lead_times_s", lt)
        set_(self, "levels", lv)

    # ---------------------------------------------------------------------- storage
    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-safe data (lists, numbers, strings): ``json.dumps`` writes it and
        :meth:`from_dict` reads it back to the same numbers."""
        return {"format": CALIBRATION_FORMAT,
                **{f.name: to_jsonable(getattr(self, f.name))
                   for f in dataclasses.fields(self)}}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ConformalCalibration:
        """Rebuild from :meth:`to_dict`'s output (validated; ``ValueError`` naming a bad key)."""
        if not isinstance(data, Mapping):
            raise ValueError(f"calibration data must be a mapping, got {type(data).__name__}")
        fmt = data.get("format")
        if fmt != CALIBRATION_FORMAT:
            raise ValueError(f"calibration data has format {fmt!r}; this version reads format "
                             f"{CALIBRATION_FORMAT}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names - {"format"})
        if unknown:
            raise ValueError(f"calibration data has unknown key(s) {unknown}")
        required = {f.name for f in dataclasses.fields(cls)
                    if f.default is dataclasses.MISSING}
        missing = sorted(required - set(data))
        if missing:
            raise ValueError(f"calibration data lacks the key(s) {missing}")
        return cls(**{k: v for k, v in data.items() if k != "format"})

    def fingerprint(self) -> str:
        """SHA-256 (hex) of the numbers and the base's class and hyperparameters: equal for
        calibrations that give the same intervals, for cache keys."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"),
                          allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()

    def __repr__(self) -> str:
        lt = self.lead_times_s
        return (f"ConformalCalibration(leads {lt[0]:g}-{lt[-1]:g} s x {lt.size}, "
                f"n={self.n_residuals}, scale={self.scale!r}, window {self.window_s:g} s, "
                f"base {self.base.get('class')}, fingerprint {self.fingerprint()[:12]})")

    # ---------------------------------------------------------------------- queries
    def scale_for(self, window: Any) -> float:
        """The ``s`` the tables are multiplied by for a forecast made from ``window``: its
        spread floored at ``min_spread`` (``scale="window_std"``), else 1."""
        if self.scale != "window_std":
            return 1.0
        return max(window_spread(check_series(window, "window", 1)), self.min_spread)

    def check_leads(self, lead_times_s: Any) -> np.ndarray:
        """Leads as a flat array, or ``ValueError`` if any lies outside the calibrated range."""
        lt = check_lead_times(lead_times_s).reshape(-1)
        lo, hi = float(self.lead_times_s[0]), float(self.lead_times_s[-1])
        if lt.size and (lt.min() < lo - _FUZZ or lt.max() > hi + _FUZZ):
            raise ValueError(f"lead_times_s must lie within the calibrated leads [{lo:g}, {hi:g}] "
                             f"s (nothing is extrapolated), got {lt.min():g} to {lt.max():g} s")
        return np.clip(lt, lo, hi)

    def _at_levels(self, table: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``table`` (m, k) read at levels ``p`` (r,), linear between levels: (r, m)."""
        lv = self.levels
        i = np.clip(np.searchsorted(lv, p, side="right"), 1, lv.size - 1)
        t = np.clip((p - lv[i - 1]) / (lv[i] - lv[i - 1]), 0.0, 1.0)
        return (table[:, i - 1] * (1.0 - t) + table[:, i] * t).T

    def _over_leads(self, values: np.ndarray, lt: np.ndarray) -> np.ndarray:
        """Rows of per-calibrated-lead values (r, m) interpolated to ``lt``: (r, len(lt))."""
        return np.stack([np.interp(lt, self.lead_times_s, v) for v in values])

    def rank(self, coverage: float) -> int:
        """The split-conformal rank ``ceil((n + 1) coverage)``; ``ValueError`` beyond ``n``."""
        c = check_coverage(coverage)
        n = self.n_residuals
        k = int(math.ceil((n + 1) * c - _FUZZ))
        if k > n:
            need = int(math.ceil(c / (1 - c) - _FUZZ))
            raise ValueError(f"coverage {c:g} needs at least {need} calibration residuals per "
                             f"lead (the interval would be infinite); this calibration has {n}")
        return max(k, 1)

    def halfwidth(self, lead_times_s: Any, coverage: float = 0.9) -> np.ndarray:
        """Half-width of the ``coverage`` interval at each lead, in units of ``s``."""
        lt = self.check_leads(lead_times_s)
        p = np.array([self.rank(coverage) / self.n_residuals])
        return self._over_leads(self._at_levels(self.abs_quantiles, p), lt)[0]

    def quantile_ranks(self, q: Any) -> np.ndarray:
        """The ranks (1..n) of the signed quantiles at levels ``q`` (module docstring)."""
        qs = check_quantile_levels(q)
        n1 = self.n_residuals + 1
        up = np.ceil(n1 * qs - _FUZZ)
        down = np.floor(n1 * qs + _FUZZ)
        return np.clip(np.where(qs >= 0.5, up, down), 1, self.n_residuals).astype(int)

    def quantiles(self, lead_times_s: Any, q: Any) -> np.ndarray:
        """Signed residual quantiles (units of ``s``) at levels ``q``: (len(q), n_leads)."""
        lt = self.check_leads(lead_times_s)
        p = self.quantile_ranks(q) / self.n_residuals
        return self._over_leads(self._at_levels(self.signed_quantiles, p), lt)

    def _rows(self, lt: np.ndarray) -> np.ndarray:
        """The signed table's rows at the leads ``lt`` (quantile averaging between calibrated
        leads): (len(lt), k)."""
        cl = self.lead_times_s
        if cl.size == 1:
            return np.repeat(self.signed_quantiles, lt.size, axis=0)
        j = np.clip(np.searchsorted(cl, lt, side="right"), 1, cl.size - 1)
        w = np.clip((lt - cl[j - 1]) / (cl[j] - cl[j - 1]), 0.0, 1.0)[:, None]
        return self.signed_quantiles[j - 1] * (1.0 - w) + self.signed_quantiles[j] * w

    def cdf(self, lead_times_s: Any, z: Any) -> np.ndarray:
        """``P(r / s <= z)`` at each lead, from the signed table: linear between order
        statistics, shrunk as ``(n F + 1/2) / (n + 1)``; exactly 0 at ``z = -inf`` and 1 at
        ``+inf``. ``z`` broadcasts to ``(..., n_leads)`` (several thresholds per lead at once);
        the result has its shape."""
        lt = self.check_leads(lead_times_s)
        zz = np.asarray(z, dtype=np.float64)
        zz = np.broadcast_to(zz, np.broadcast_shapes(zz.shape, lt.shape))
        if np.any(np.isnan(zz)):
            raise ValueError("cdf thresholds must not be NaN")
        rows = self._rows(lt)
        lv, k = self.levels, self.levels.size
        flat = zz.reshape(-1, lt.size)
        out = np.empty(flat.shape)
        r = np.arange(lt.size)
        for t, zt in enumerate(flat):
            count = np.count_nonzero(rows <= zt[:, None], axis=1)  # right-continuous
            i = np.clip(count, 1, k - 1)
            lo_v, hi_v = rows[r, i - 1], rows[r, i]
            gap = hi_v - lo_v
            frac = np.clip((zt - lo_v) / np.where(gap > 0, gap, 1.0), 0.0, 1.0)
            f = lv[i - 1] + np.where(gap > 0, frac, 0.0) * (lv[i] - lv[i - 1])
            f = np.where(count == 0, 0.0, np.where(count >= k, 1.0, f))
            out[t] = f
        n = self.n_residuals
        with np.errstate(invalid="ignore"):
            res = (n * out + 0.5) / (n + 1)
        res = np.where(flat == -np.inf, 0.0, np.where(flat == np.inf, 1.0, res))
        return res.reshape(zz.shape)


# ------------------------------------------------------------------------------- predictor
class ConformalPredictor(WrappedPredictor):
    """Any predictor with split-conformal intervals, quantiles and probabilities per lead.

    Point forecasts (``fit``/``update``/``predict``, derivatives included) are the base's,
    unchanged; the wrapper only tracks its window's spread. Calibrate first
    (:meth:`calibrate`, on validation series), or pass a stored calibration.

    Parameters
    ----------
    base : the predictor to wrap (cloned, unfitted, at ``fit`` and in :meth:`calibrate`).
    window_s : the window [s] the base is calibrated on and should be given (default: the base's
        ``history_s``, else 50 s); also this predictor's ``history_s`` (what the env reads), so
        a wrapped sine summation asks for 50 s even if the environment's own window differs.
    scale : ``"window_std"`` (residuals relative to the window's standard deviation) or ``None``.
    spread_floor : the floor of the spread, as a fraction of the median calibration spread.
    max_levels : most levels stored per quantile table (module docstring).
    calibration : a stored :class:`ConformalCalibration` (or its ``to_dict()``) to use when
        :meth:`calibrate` has not been called; it survives :func:`predictor.clone` (the learned
        ``calibration_`` does not), so pass ``calibration=cp.calibration_`` to a copy that must
        keep it (the environment clones its prototype predictor per channel). It must match
        ``base``, ``window_s`` and ``scale`` (else ``ValueError`` at ``fit``).

    Learned attributes: ``calibration_`` (set by :meth:`calibrate`, kept by ``fit``; else taken
    from ``calibration`` at ``fit``), ``base_`` (the fitted clone), ``spread_`` (the current
    window's standard deviation), ``scale_`` (the ``s`` intervals are multiplied by),
    ``fit_rmse_`` and ``fallback_`` (the base's), ``cutoff_``.

    Lead times outside the calibrated ones raise ``ValueError`` in the interval methods.
    """

    def __init__(self, base: Any, window_s: float | None = None,
                 scale: str | None = "window_std", spread_floor: float = DEFAULT_SPREAD_FLOOR,
                 max_levels: int = DEFAULT_MAX_LEVELS,
                 calibration: ConformalCalibration | Mapping[str, Any] | None = None) -> None:
        self.base = base
        self.window_s = window_s
        self.scale = scale
        self.spread_floor = spread_floor
        self.max_levels = max_levels
        self.calibration = calibration

    @property
    def history_s(self) -> float:
        """The window this predictor asks for [s]: the one its intervals are calibrated for
        (``window_s``, else the base's ``history_s``, else 50 s, the environment's window), so
        the environment, which reads ``history_s``, hands over exactly that window."""
        return self.calibration_window_s()

    def calibration_window_s(self) -> float:
        """The window [s] calibration runs the base on (``window_s``, else the base's)."""
        return float(self.window_s) if self.window_s is not None else preferred_window_s(
            self.base)

    # ----------------------------------------------------------------------------- checks
    def _validate_params(self) -> None:
        if not all(callable(getattr(self.base, m, None)) for m in ("fit", "predict", "update")):
            raise ValueError(f"base must be a predictor (fit, predict, update), got {self.base!r}")
        if self.window_s is not None:
            w = self.window_s
            if isinstance(w, bool) or not isinstance(w, (int, float, np.number)) \
                    or not (math.isfinite(float(w)) and float(w) > 0):
                raise ValueError(f"window_s must be None or a positive number of seconds, got "
                                 f"{w!r}")
        if self.scale not in SCALES:
            raise ValueError(f"scale must be one of {SCALES}, got {self.scale!r}")
        f = self.spread_floor
        if isinstance(f, bool) or not isinstance(f, (int, float, np.number)) \
                or not (math.isfinite(float(f)) and float(f) > 0):
            raise ValueError(f"spread_floor must be a finite number > 0, got {f!r}")
        m = self.max_levels
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
            raise ValueError(f"max_levels must be an integer >= 1, got {m!r}")
        if self.calibration is not None:
            self._check_compatible(self._param_calibration(), "calibration")

    def _param_calibration(self) -> ConformalCalibration:
        c = self.calibration
        if isinstance(c, ConformalCalibration):
            return c
        if isinstance(c, Mapping):
            return ConformalCalibration.from_dict(c)
        raise ValueError(f"calibration must be None, a ConformalCalibration or its to_dict(), "
                         f"got {type(c).__name__}")

    def _check_compatible(self, cal: ConformalCalibration, where: str) -> None:
        mine = base_description(self.base)
        if cal.base != mine:
            raise ValueError(f"{where} was made for {cal.base['class']} with parameters "
                             f"{cal.base.get('params')}, this wraps {mine['class']} with "
                             f"{mine['params']}")
        if cal.scale != self.scale:
            raise ValueError(f"{where} was made with scale={cal.scale!r}, this predictor has "
                             f"scale={self.scale!r}")
        w = self.calibration_window_s()
        if abs(cal.window_s - w) > 1e-9 * max(1.0, w):
            raise ValueError(f"{where} was made on {cal.window_s:g} s windows, this predictor's "
                             f"window is {w:g} s")

    # ----------------------------------------------------------------------------- calibration
    def calibrate(
        self,
        signals: Sequence[Any],
        fs: float | Sequence[float],
        lead_times_s: Iterable[float] = DEFAULT_CALIBRATION_LEADS_S,
        step_s: float = 0.5,
        *,
        start_s: float | Sequence[float | None] | None = None,
        max_duration_s: float | None = None,
        seed: int = 0,
        progress: bool = False,
    ) -> ConformalPredictor:
        """Collect the base's real-time residuals along ``signals`` (a list of 1-D series) and
        set ``calibration_``; returns ``self``. See :func:`collect_residuals` for the run
        (``start_s``, ``max_duration_s``, ``seed``, ``progress``) and the module docstring for the
        tables. Use validation series, never the test split."""
        self._validate_params()
        if isinstance(signals, np.ndarray) and signals.ndim == 1:
            raise ValueError("signals must be a list of 1-D series (wrap a single series in a "
                             "list)")
        rs = collect_residuals(self.base, signals, fs, lead_times_s,
                               window_s=self.calibration_window_s(), step_s=step_s,
                               start_s=start_s, max_duration_s=max_duration_s, seed=seed,
                               progress=progress)
        self.calibration_ = calibration_from_residuals(rs, self.scale, float(self.spread_floor),
                                                       int(self.max_levels))
        return self

    # ----------------------------------------------------------------------------- protocol
    def fit(self, y: Any, fs: float) -> ConformalPredictor:
        """Fit the base on ``y`` (see :meth:`BasePredictor.fit`); ``calibration_`` is kept."""
        cal = getattr(self, "calibration_", None)
        super().fit(y, fs)
        if cal is not None:
            self._check_compatible(cal, "calibration_ (from calibrate)")
            self.calibration_ = cal
        elif self.calibration is not None:
            self.calibration_ = self._param_calibration()
        return self

    def _refresh(self, y: np.ndarray) -> None:
        self.spread_ = window_spread(y)
        super()._refresh(y)
        self._cache = None  # (leads, point forecast) of the last request since the last change

    def _point(self, lt: np.ndarray) -> np.ndarray:
        c = self._cache
        if c is not None and np.array_equal(c[0], lt):
            return c[1]
        f = np.asarray(self.base_.predict(lt, 0), dtype=np.float64)
        self._cache = (lt.copy(), f)
        return f

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        if derivative == 0:
            return self._point(lead_times_s).copy()
        return self.base_.predict(lead_times_s, derivative)

    # ----------------------------------------------------------------------------- intervals
    def _ready(self) -> ConformalCalibration:
        """The calibration, after checking it applies to the current window."""
        self._check_fitted()
        cal = getattr(self, "calibration_", None)
        if cal is None:
            raise ValueError(f"this {type(self).__name__} has no calibration data: call "
                             "calibrate(signals, fs) (validation series) or pass calibration=... "
                             "before asking for intervals, quantiles or probabilities")
        expect = int(round(cal.window_s * self.fs_))
        if self.n_samples_ != expect:
            raise ValueError(f"the calibration holds for {cal.window_s:g} s windows ({expect} "
                             f"samples at {self.fs_:g} Hz); this predictor was fitted on "
                             f"{self.n_samples_} samples")
        if not any(abs(self.fs_ - f) <= 1e-9 * f for f in cal.fs):
            raise ValueError(f"the calibration was made at {', '.join(f'{f:g}' for f in cal.fs)} "
                             f"Hz; this predictor was fitted at {self.fs_:g} Hz")
        self.scale_ = cal.scale_for(self.window_)
        return cal

    def predict_interval(self, lead_times_s: Any,
                         coverage: float = 0.9) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` of the split-conformal ``coverage`` interval at each lead (arrays of the
        leads' shape): ``point -/+ s q_c(L)``, so ``low <= point <= high``, always finite."""
        c = check_coverage(coverage)
        cal = self._ready()
        lt = check_lead_times(lead_times_s)
        flat = lt.reshape(-1)
        hw = cal.halfwidth(flat, c) * self.scale_
        f = self._point(flat)
        return (f - hw).reshape(lt.shape), (f + hw).reshape(lt.shape)

    def predict_quantiles(self, lead_times_s: Any, q: Any) -> np.ndarray:
        """Forecast quantiles from the SIGNED residuals at levels ``q`` (sorted, in [0, 1]):
        shape ``(len(q),) + leads' shape``, non-decreasing along ``q``."""
        qs = check_quantile_levels(q)
        cal = self._ready()
        lt = check_lead_times(lead_times_s)
        flat = lt.reshape(-1)
        out = self._point(flat)[None, :] + self.scale_ * cal.quantiles(flat, qs)
        return out.reshape((qs.size,) + lt.shape)

    def predict_cdf(self, lead_times_s: Any, x: Any) -> np.ndarray:
        """``P(y(L) <= x)`` at each lead, from the signed residuals (module docstring: never
        exactly 0 or 1 for finite ``x``). ``x`` broadcasts to the leads' shape; extra leading
        axes ask for several thresholds at once (shape ``x.shape[:-ndim] + leads' shape``)."""
        cal = self._ready()
        lt = check_lead_times(lead_times_s)
        flat = lt.reshape(-1)
        cal.check_leads(flat)
        xx = np.asarray(x, dtype=np.float64)
        shape = np.broadcast_shapes(xx.shape, lt.shape)  # extra leading axes: several x
        xx = np.broadcast_to(xx, shape).reshape(-1, flat.size)
        if np.any(np.isnan(xx)):
            raise ValueError("x must not be NaN")
        with np.errstate(invalid="ignore", over="ignore"):
            z = (xx - self._point(flat)[None, :]) / self.scale_
        z = np.where(np.isinf(xx), xx, z)
        return cal.cdf(flat, z).reshape(shape)

    def predict_probability_outside(self, lead_times_s: Any, low: Any = None,
                                    high: Any = None) -> np.ndarray:
        """``P(y(L) < low or y(L) > high)`` at each lead (``None``: no limit on that side), from
        the signed residuals: ``cdf(low) + 1 - cdf(high)`` (the smoothed CDF is continuous
        between the smallest and the largest residual, so a tie at a limit carries no mass)."""
        lt = check_lead_times(lead_times_s)
        lo = np.broadcast_to(np.asarray(-np.inf if low is None else low, dtype=np.float64),
                             lt.shape).reshape(-1)
        hi = np.broadcast_to(np.asarray(np.inf if high is None else high, dtype=np.float64),
                             lt.shape).reshape(-1)
        if np.any(lo > hi):
            raise ValueError("low must not exceed high")
        both = self.predict_cdf(lt.reshape(-1), np.stack([lo, hi]))
        return np.clip(both[0] + 1.0 - both[1], 0.0, 1.0).reshape(lt.shape)
