"""Calibration tables of :mod:`predictor.conformal`: the residual quantile tables per lead
(:class:`ConformalCalibration`, JSON-safe) and the checks and constants they share."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from predictor._lib.jsonable import to_jsonable
from predictor.base import (
    check_in_range,
    check_lead_times,
    check_nonneg,
    check_positive,
    check_series,
)

#: Leads [s] calibrated by default: 0-30 s, 1 s apart (the environment asks for up to 29.9 s).
DEFAULT_CALIBRATION_LEADS_S: tuple[float, ...] = tuple(float(x) for x in range(0, 31))
#: The local spread estimates ``scale`` may name (``None``: raw residuals).
SCALES: tuple[str | None, ...] = ("window_std", None)
#: The spread floor, as a fraction of the median calibration window spread (*assumed*: a window
#: ten times calmer than typical is still given a tenth of the typical interval).
DEFAULT_SPREAD_FLOOR = 0.1
#: How the calibration residuals were made, i.e. the use the intervals hold for: ``"realtime"``
#: (fitted once, then ``update``-d every ``step_s`` seconds with the new samples: the
#: environment's use) or ``"fresh"`` (a fresh fit on the window at every origin, ``step_s``
#: apart). Forecast errors differ between the two (a warm-started update is not a refit), so
#: intervals calibrated one way need not cover the other way (issue 24: a real-time calibration
#: of the sine summation covered 79-84 % at 90 % used with fresh fits).
USES: tuple[str, ...] = ("realtime", "fresh")
#: Most levels stored per quantile table (beyond this many residuals per lead the table is a grid).
DEFAULT_MAX_LEVELS = 1000
#: Version of :meth:`ConformalCalibration.to_dict`'s layout.
CALIBRATION_FORMAT = 1
_FUZZ = 1e-9  # rank arithmetic: (n + 1) c is an integer up to rounding


# ------------------------------------------------------------------------------- validation
def check_coverage(coverage: Any) -> float:
    """``coverage`` as a float in (0, 1), or ``ValueError``."""
    return check_in_range("coverage", coverage, 0.0, 1.0, low_open=True, high_open=True)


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
    window_s, step_s, fs : the window [s], step between origins [s] (the update cadence in
        real-time use) and sample rate(s) [Hz] calibrated.
    base : class and hyperparameters of the base predictor (:func:`base_description`).
    n_series : how many calibration series.
    use : how the residuals were made (:data:`USES`): ``"realtime"`` (the default, and what a
        stored calibration without the key holds) or ``"fresh"``.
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
    use: str = "realtime"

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
            set_(self, name, check_nonneg(f"calibration {name}", getattr(self, name)))
        if self.scale == "window_std" and not self.min_spread > 0:
            raise ValueError("calibration with scale='window_std' needs min_spread > 0")
        for name in ("window_s", "step_s"):
            set_(self, name, check_positive(f"calibration {name}", getattr(self, name)))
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
        if self.use not in USES:
            raise ValueError(f"calibration use must be one of {USES}, got {self.use!r}")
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
        return self.scale_for_spread(window_spread(check_series(window, "window", 1)))

    def scale_for_spread(self, spread: float) -> float:
        """:meth:`scale_for` of a window whose spread (:func:`window_spread`) is known."""
        if self.scale != "window_std":
            return 1.0
        return max(float(spread), self.min_spread)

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
