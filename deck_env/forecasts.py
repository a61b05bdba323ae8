"""Forecast provision for DeckLanding: predictor factory, real-time forecasting along a record on
the decision grid, the derived observation tables, and their on-disk cache.

At every decision time ``t_k`` the predictor has seen only the samples up to ``t_k`` (the last
``window_s`` seconds). Real-time mode: the first grid time of a record fits the predictor on its
window, every later grid time calls ``update(new_samples)`` with the samples since the previous
grid time. The forecast of the deck is sampled at leads ``0, forecast_dt, ...`` covering the
groove, and from it the env's observation needs are derived for every possible time-to-go
(approach starts lie on the decision grid, so time-to-go takes ``J`` known values):

- ``fc_td[k, j]``: forecast deck z, vz, roll, pitch at the nominal touchdown (lead = ttg_j);
- ``fc_lead[k]``: forecast deck z at the layout's lead times;
- ``pred[k, j]``: the touchdown model run on the forecast (sink rate, touchdown x, ramp
  clearance, roll, pitch); the clearance is NaN where the ramp was already passed (the env then
  uses the realised clearance, which is in the past);
- ``fit_rmse[k]``: the predictor's fit RMSE of the deck height (confidence proxy).

Forecast channels (``channels``):

- ``"dof"``: heave, roll and pitch, each with its own predictor (the paper's way); the deck at the
  target is ``heave + y sin(roll) - x sin(pitch)``;
- ``"deck_point"``: the deck height at the target point itself, plus roll and pitch (needed for
  the attitude limits and the deck slope along the glideslope).

The cache (NPZ, loaded with ``allow_pickle=False``) is keyed by the record's fingerprint, the
predictor's class and parameters, the forecast settings and a code version (a hash of this
module's, the touchdown solver's and the predictor's source). A stale (other code version) or
corrupt file is detected, logged and rebuilt; writes are atomic.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import inspect
import json
import logging
import math
import os
import re
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from deck_env.approach import ApproachModel, LandingGeometry
from deck_env.motion.record import MotionRecord
from deck_env.touchdown import solve_row, solve_touchdown

log = logging.getLogger("deck_env.forecasts")

#: Bump when the layout of the cached arrays changes.
FORMAT_VERSION = 1
PREDICTOR_NAMES: tuple[str, ...] = (
    "sine",
    "sine-paper",
    "ar",
    "mean",
    "persistence",
    "oracle",
    "none",
)
CHANNEL_MODES: tuple[str, ...] = ("dof", "deck_point")
#: Environment variable naming the default cache directory.
CACHE_ENV_VAR = "DECK_LANDING_CACHE"
_DECK = ("z", "vz", "roll", "pitch", "pitch_rate")


# ---------------------------------------------------------------------------- predictors
#: Predictor names -> (class in the ``predictor`` package, keyword arguments).
_NAMED_PREDICTORS: dict[str, tuple[str, dict[str, Any]]] = {
    "sine": ("SineSummationPredictor", {"mode": "fast"}),
    "sine-paper": ("SineSummationPredictor", {"mode": "paper"}),
    "ar": ("ARPredictor", {}),
    "mean": ("WindowMeanPredictor", {}),
    "persistence": ("PersistencePredictor", {}),
}


def _predictor_class(name: str) -> Any:
    import importlib

    import predictor as pred_pkg

    cls = getattr(pred_pkg, name, None)
    for mod in ("predictor.naive", "predictor.sine_summation", "predictor.ar"):
        if cls is not None:
            break
        try:
            cls = getattr(importlib.import_module(mod), name, None)
        except ImportError:
            continue
    if cls is None:
        raise ValueError(f"the predictor package has no {name}")
    return cls


def make_predictor(predictor: Any) -> Any | None:
    """A prototype (unfitted) predictor for a name, or the object itself after checking it.

    ``"oracle"`` and ``"none"`` return ``None`` (handled without a predictor).
    """
    if isinstance(predictor, str):
        if predictor not in PREDICTOR_NAMES:
            raise ValueError(f"unknown predictor {predictor!r}; known: {PREDICTOR_NAMES}")
        if predictor in ("oracle", "none"):
            return None
        cls_name, kw = _NAMED_PREDICTORS[predictor]
        return _predictor_class(cls_name)(**kw)
    missing = [m for m in ("fit", "predict", "update") if not callable(getattr(predictor, m, None))]
    if missing:
        raise ValueError(
            f"predictor object {type(predictor).__name__} lacks the predictor interface "
            f"method(s) {missing} (needs fit(y, fs), predict(lead_times_s, derivative), update(y))"
        )
    return predictor


def clone_predictor(p: Any) -> Any:
    """An unfitted copy with the same hyperparameters: ``predictor.base.clone`` for objects with
    ``get_params()``, else their ``clone()``, else a deep copy."""
    if callable(getattr(p, "get_params", None)):
        try:
            from predictor.base import clone
        except ImportError:
            return type(p)(**p.get_params())
        return clone(p)
    if callable(getattr(p, "clone", None)):
        return p.clone()
    return copy.deepcopy(p)


def _jsonable(v: Any) -> Any:
    if isinstance(v, (bool, int, str)) or v is None:
        return v
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in sorted(v.items())}
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        return _jsonable(v.item())
    return repr(v)


def predictor_config(p: Any | None, name: str) -> dict[str, Any]:
    """JSON-able description of a predictor (class and hyperparameters) for the cache key."""
    if p is None:
        return {"name": name}
    cls = type(p)
    if callable(getattr(p, "get_params", None)):
        params = p.get_params()
    else:
        params = {k: v for k, v in vars(p).items() if not k.endswith("_") and not k.startswith("_")}
    return {
        "name": name,
        "class": f"{cls.__module__}.{cls.__qualname__}",
        "params": _jsonable(params),
    }


def _source_hash(objs: Sequence[Any]) -> str:
    h = hashlib.sha256()
    for o in objs:
        try:
            src = inspect.getsourcefile(o) or ""
            h.update(Path(src).read_bytes())
        except (TypeError, OSError):
            h.update(repr(o).encode())
    return h.hexdigest()[:16]


def _package_files(p: Any) -> list[Path]:
    """Source files of the package a predictor's class comes from (all of ``predictor/`` for
    the project's predictors: their numerics live in private helper modules)."""
    top = type(p).__module__.split(".")[0]
    mod = sys.modules.get(top)
    paths = list(getattr(mod, "__path__", []) or [])
    if paths:
        return sorted(f for d in paths for f in Path(d).rglob("*.py"))
    try:
        src = inspect.getsourcefile(type(p))
    except TypeError:
        src = None
    return [Path(src)] if src else []


def code_version(p: Any | None) -> str:
    """Hash of the code that determines the cached numbers: this module, the touchdown solver,
    and every source file of the predictor's package."""
    import deck_env.touchdown as td_mod

    h = hashlib.sha256(_source_hash([sys.modules[__name__], td_mod]).encode())
    if p is not None:
        files = _package_files(p)
        for f in files:
            h.update(f.name.encode())
            h.update(f.read_bytes())
        if not files:
            h.update(repr(type(p)).encode())
    return f"{FORMAT_VERSION}-{h.hexdigest()[:16]}"


# ---------------------------------------------------------------------------- specs
@dataclasses.dataclass(frozen=True)
class ForecastSpec:
    """Everything the forecast tables depend on besides the record and the predictor."""

    window_s: float
    channels: str
    forecast_dt: float
    lead_times_s: tuple[float, ...]
    decision_dt: float
    groove_time_s: float
    late_s: float
    approach: ApproachModel
    geometry: LandingGeometry
    update_every: int = 1  # decision steps between predictor updates

    @property
    def ttg(self) -> np.ndarray:
        """The time-to-go values of the decision steps of an approach [s]."""
        # enough steps that the last one is at or past the end of the touchdown search
        n = int(math.ceil((self.groove_time_s + self.late_s) / self.decision_dt - 1e-9)) + 1
        return self.groove_time_s - self.decision_dt * np.arange(n)

    @property
    def lead_grid(self) -> np.ndarray:
        """Leads at which the forecast is sampled [s]."""
        horizon = max(self.groove_time_s + self.late_s, max(self.lead_times_s, default=0.0))
        n = int(math.ceil(horizon / self.forecast_dt - 1e-9)) + 4
        return self.forecast_dt * np.arange(n)

    def solve_rows(self) -> np.ndarray:
        """``(J, W)`` lead-grid indices of the touchdown solve for each time-to-go: from just
        before the ramp pass (no contact can happen earlier) to the end of the search."""
        fdt = self.forecast_dt
        d_r = self.geometry.ramp_dx / self.approach.closure_speed
        width = int(math.ceil((self.late_s - d_r) / fdt - 1e-9)) + 3
        l0 = np.maximum(np.floor((self.ttg + d_r) / fdt + 1e-9).astype(np.int64) - 1, 0)
        idx = l0[:, None] + np.arange(width)[None, :]
        return np.minimum(idx, len(self.lead_grid) - 1)

    def key_dict(self) -> dict[str, Any]:
        g, a = self.geometry, self.approach
        return {
            "window_s": repr(self.window_s),
            "channels": self.channels,
            "forecast_dt": repr(self.forecast_dt),
            "lead_times_s": [repr(x) for x in self.lead_times_s],
            "decision_dt": repr(self.decision_dt),
            "groove_time_s": repr(self.groove_time_s),
            "late_s": repr(self.late_s),
            "approach": _jsonable(dataclasses.asdict(a)),
            "target": [repr(g.target_x), repr(g.target_y), repr(g.ramp_x)],
            "update_every": int(self.update_every),
        }


@dataclasses.dataclass(frozen=True)
class DecisionGrid:
    """Decision times ``t_k = t0 + k dt`` of one record with a full predictor window.

    Tables are indexed by ``k - k_first`` for ``k_first <= k < k_first + n_k``.
    """

    t0: float
    dt: float
    fs: float
    k_first: int
    n_k: int
    n_window: int

    def time(self, k: int | np.ndarray) -> Any:
        return self.t0 + self.dt * k

    def last_sample(self, k: int | np.ndarray) -> Any:
        """Index of the last record sample at or before grid time ``k``."""
        return np.floor(np.asarray(k) * self.dt * self.fs + 1e-6).astype(np.int64)


def make_grid(record: MotionRecord, spec: ForecastSpec) -> DecisionGrid:
    """The decision grid of a record: from the first time a full window exists to the last time
    a decision of an approach that fits in the record can fall on."""
    fs = record.fs
    n_window = int(round(spec.window_s * fs))
    if n_window < 2:
        raise ValueError(f"predictor_window_s={spec.window_s} holds fewer than two samples")
    dt = spec.decision_dt
    k_first = int(math.ceil((n_window - 1) / (dt * fs) - 1e-9))
    while int(math.floor(k_first * dt * fs + 1e-6)) < n_window - 1:
        k_first += 1
    k_end = int(math.floor(record.duration / dt + 1e-9))  # last grid time inside the record
    n_k = k_end - k_first + 1
    need = spec.window_s + spec.groove_time_s + spec.late_s
    if n_k < len(spec.ttg) or record.duration < need:
        raise ValueError(
            f"record is too short: {record.duration:.1f} s, but the predictor window "
            f"({spec.window_s:g} s) plus one approach ({spec.groove_time_s:g} s groove + "
            f"{spec.late_s:g} s touchdown search) needs {need:.1f} s"
        )
    return DecisionGrid(float(record.time[0]), dt, fs, k_first, n_k, n_window)


# ---------------------------------------------------------------------------- channels
def channel_names(channels: str) -> tuple[str, str, str]:
    if channels == "dof":
        return ("heave", "roll", "pitch")
    if channels == "deck_point":
        return ("deck_z", "roll", "pitch")
    raise ValueError(f"unknown forecast_channels {channels!r}; known: {CHANNEL_MODES}")


def channel_series(record: MotionRecord, channels: str, geometry: LandingGeometry) -> list:
    """The three series the predictors see, in :func:`channel_names` order."""
    channel_names(channels)  # validates
    first = (
        record.displacement("heave")
        if channels == "dof"
        else record.point_motion(geometry.target_x, geometry.target_y).z
    )
    return [first, record.displacement("roll"), record.displacement("pitch")]


def true_deck(record: MotionRecord, geometry: LandingGeometry) -> np.ndarray:
    """``(5, n)``: true deck z, vz at the target point, roll, pitch [deg], pitch rate [deg/s]."""
    pm = record.point_motion(geometry.target_x, geometry.target_y)
    return np.stack(
        [pm.z, pm.vz, record.displacement("roll"), record.displacement("pitch"),
         record.velocity("pitch")]
    )


def deck_from_channels(
    channels: str, geometry: LandingGeometry, val: np.ndarray, der: np.ndarray
) -> np.ndarray:
    """``(3, n)`` channel values and first derivatives -> ``(5, n)`` deck quantities."""
    roll, pitch = val[1], val[2]
    if channels == "dof":
        x, y = geometry.target_x, geometry.target_y
        r, p = np.deg2rad(roll), np.deg2rad(pitch)
        z = val[0] + y * np.sin(r) - x * np.sin(p)
        vz = der[0] + y * np.cos(r) * np.deg2rad(der[1]) - x * np.cos(p) * np.deg2rad(der[2])
    else:
        z, vz = val[0], der[0]
    return np.stack([z, vz, roll, pitch, der[2]])


def _fit_rmse_z(channels: str, geometry: LandingGeometry, preds: Sequence[Any]) -> float:
    r = [float(getattr(p, "fit_rmse_", 0.0) or 0.0) for p in preds]
    r = [v if math.isfinite(v) else 0.0 for v in r]
    if channels == "deck_point":
        return r[0]
    arm_roll = geometry.target_y * math.pi / 180.0
    arm_pitch = geometry.target_x * math.pi / 180.0
    return math.sqrt(r[0] ** 2 + (arm_roll * r[1]) ** 2 + (arm_pitch * r[2]) ** 2)


# ---------------------------------------------------------------------------- derived tables
def _interp_rows(a: np.ndarray, grid_dt: float, leads: np.ndarray) -> np.ndarray:
    """Interpolate ``a[..., n]`` sampled at ``grid_dt * i`` at ``leads`` (clamped to the grid)."""
    n = a.shape[-1]
    f = np.clip(np.asarray(leads) / grid_dt, 0.0, n - 1)
    i0 = np.minimum(np.floor(f).astype(np.int64), n - 2)
    w = f - i0
    return a[..., i0] * (1.0 - w) + a[..., i0 + 1] * w


def derive_tables(deck: np.ndarray, spec: ForecastSpec) -> dict[str, np.ndarray]:
    """Observation tables from deck forecasts ``deck[m, 5, n_f]`` (sampled on ``lead_grid``)."""
    ttg = spec.ttg
    J = len(ttg)
    m = deck.shape[0]
    lead_grid = spec.lead_grid
    fdt = spec.forecast_dt
    # forecast at the nominal touchdown (lead max(ttg, 0)) of z, vz, roll, pitch
    fc_td = _interp_rows(deck[:, :4, :], fdt, np.maximum(ttg, 0.0))  # (m, 4, J)
    fc_td = np.transpose(fc_td, (0, 2, 1))
    fc_lead = _interp_rows(deck[:, 0, :], fdt, np.asarray(spec.lead_times_s))  # (m, L)
    idx = spec.solve_rows()  # (J, W)
    W = idx.shape[1]
    d = lead_grid[idx] - ttg[:, None]  # (J, W)
    rows = [deck[:, i, :][:, idx].reshape(m * J, W) for i in range(5)]
    dd = np.broadcast_to(d[None], (m, J, W)).reshape(m * J, W)
    td = solve_touchdown(
        dd, *rows, approach=spec.approach, ramp_dx=spec.geometry.ramp_dx, d_max=spec.late_s
    )
    pred = np.stack(
        [td.sink_rate, td.touchdown_x, td.ramp_clearance, td.roll, td.pitch], axis=-1
    ).reshape(m, J, 5)
    return {"fc_td": fc_td, "fc_lead": fc_lead, "pred": pred}


class _Tracker:
    """Predictors of the three channels following a record in real time.

    The predictors are updated at every ``update_every``-th grid time (by absolute grid index,
    so cached and live forecasts share the schedule); at grid times in between the forecast is
    the latest fit projected from its window end (leads shifted by the elapsed time). A jump
    back in time, or forward by a full window or more, re-fits from scratch.
    """

    def __init__(self, record: MotionRecord, proto: Any, spec: ForecastSpec, grid: DecisionGrid):
        self.record, self.spec, self.grid = record, spec, grid
        self.series = channel_series(record, spec.channels, spec.geometry)
        self.preds = [clone_predictor(proto) for _ in self.series]
        self.every = max(1, int(spec.update_every))
        self.prev = -1
        self.ku: int | None = None

    def reset(self) -> None:
        self.prev, self.ku = -1, None

    def advance(self, k: int) -> float:
        """Bring the predictors to grid time ``k``; return the forecast origin's offset [s]
        (grid time ``k`` minus the last sample the predictors have seen)."""
        g = self.grid
        ku = max(k - k % self.every, g.k_first)
        if ku != self.ku:
            end = int(g.last_sample(ku))
            if self.prev < 0 or end < self.prev or end - self.prev >= g.n_window:
                for p, s in zip(self.preds, self.series, strict=True):
                    p.fit(np.asarray(s[end - g.n_window + 1 : end + 1]), g.fs)
            elif end > self.prev:
                for p, s in zip(self.preds, self.series, strict=True):
                    p.update(np.asarray(s[self.prev + 1 : end + 1]))
            self.prev, self.ku = end, ku
        return float(g.time(k) - self.record.time[self.prev])

    def deck(self, q: np.ndarray) -> np.ndarray:
        """``(5, len(q))`` deck forecast at leads ``q`` from the predictors' window end."""
        val = np.empty((len(self.preds), len(q)))
        der = np.empty_like(val)
        for i, p in enumerate(self.preds):
            val[i] = p.predict(q)
            der[i] = p.predict(q, derivative=1)
        return deck_from_channels(self.spec.channels, self.spec.geometry, val, der)

    def rmse(self) -> float:
        return _fit_rmse_z(self.spec.channels, self.spec.geometry, self.preds)


def _realtime_forecasts(
    record: MotionRecord,
    proto: Any,
    spec: ForecastSpec,
    grid: DecisionGrid,
    progress: bool | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Deck forecasts ``(n_k, 5, n_f)`` and fit RMSEs ``(n_k,)`` by the real-time mode."""
    from tqdm.auto import tqdm

    tracker = _Tracker(record, proto, spec, grid)
    leads = spec.lead_grid
    deck = np.empty((grid.n_k, 5, len(leads)))
    rmse = np.empty(grid.n_k)
    disable = (not sys.stderr.isatty()) if progress is None else (not progress)
    for i in tqdm(range(grid.n_k), desc="forecasts", unit="step", disable=disable, leave=False):
        offset = tracker.advance(grid.k_first + i)
        deck[i] = tracker.deck(leads + offset)
        rmse[i] = tracker.rmse()
    return deck, rmse


def _oracle_forecasts(record: MotionRecord, spec: ForecastSpec, grid: DecisionGrid) -> np.ndarray:
    """The true future as the forecast, ``(n_k, 5, n_f)`` (held at the record's last sample)."""
    truth = true_deck(record, spec.geometry)
    ks = np.arange(grid.k_first, grid.k_first + grid.n_k)
    t = (grid.time(ks) - grid.t0)[:, None] + spec.lead_grid[None, :]
    return _interp_rows(truth, 1.0 / grid.fs, t).transpose(1, 0, 2)


def compute_tables(
    record: MotionRecord,
    proto: Any | None,
    name: str,
    spec: ForecastSpec,
    grid: DecisionGrid,
    progress: bool | None = None,
    chunk: int = 64,
) -> dict[str, np.ndarray]:
    """All forecast tables of one record (float32), as described in the module docstring."""
    J, L = len(spec.ttg), len(spec.lead_times_s)
    if name == "none":
        return {
            "fc_td": np.zeros((grid.n_k, J, 4), np.float32),
            "fc_lead": np.zeros((grid.n_k, L), np.float32),
            "pred": np.zeros((grid.n_k, J, 5), np.float32),
            "fit_rmse": np.zeros(grid.n_k, np.float32),
        }
    if name == "oracle":
        deck = _oracle_forecasts(record, spec, grid)
        rmse = np.zeros(grid.n_k)
    else:
        deck, rmse = _realtime_forecasts(record, proto, spec, grid, progress)
    parts: dict[str, list[np.ndarray]] = {"fc_td": [], "fc_lead": [], "pred": []}
    for i0 in range(0, grid.n_k, chunk):
        t = derive_tables(deck[i0 : i0 + chunk], spec)
        for k, v in t.items():
            parts[k].append(v)
    out = {k: np.concatenate(v).astype(np.float32) for k, v in parts.items()}
    out["fit_rmse"] = rmse.astype(np.float32)
    for k, v in out.items():
        finite = np.isfinite(v)
        if k == "pred":  # NaN clearance = ramp already passed (filled by the env)
            finite[..., 2] |= np.isnan(v[..., 2]) & np.isfinite(v[..., 0])
        if not np.all(finite):
            raise ValueError(f"predictor {name!r} produced non-finite forecasts ({k})")
    return out


# ---------------------------------------------------------------------------- live mode
class LiveForecaster:
    """Forecasts step by step (``forecast_mode="live"``): the same real-time schedule and the
    same arithmetic as the cached tables, evaluated at each decision step for the current
    time-to-go only (and only at the leads that step needs)."""

    def __init__(self, record: MotionRecord, proto: Any, spec: ForecastSpec, grid: DecisionGrid):
        self.record, self.spec, self.grid = record, spec, grid
        self._tracker = _Tracker(record, proto, spec, grid)
        self._leads = spec.lead_grid
        self._rows = spec.solve_rows()
        fdt = spec.forecast_dt
        n = len(self._leads)
        lt = np.asarray(spec.lead_times_s)
        i0 = np.minimum(np.floor(np.clip(lt / fdt, 0, n - 1)).astype(np.int64), n - 2)
        lead_idx = np.concatenate([i0, i0 + 1])
        td_idx = np.minimum(np.floor(np.maximum(spec.ttg, 0.0) / fdt).astype(np.int64), n - 2)
        # lead-grid indices each time-to-go needs: its solve row, the lead times, its touchdown
        self._need = [
            np.unique(np.concatenate([self._rows[j], lead_idx, [td_idx[j], td_idx[j] + 1]]))
            for j in range(len(spec.ttg))
        ]
        self._buf = np.zeros((5, n))

    def reset(self) -> None:
        self._tracker.reset()

    def at(self, k: int, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """``fc_td (4,)``, ``fc_lead (L,)``, ``pred (5,)`` and fit RMSE at grid time ``k`` for
        time-to-go index ``j``."""
        spec = self.spec
        offset = self._tracker.advance(k)
        ttg = float(spec.ttg[j])
        fdt = spec.forecast_dt
        lead_td = np.array([max(ttg, 0.0)])
        row = self._rows[j]
        need = self._need[j]
        buf = self._buf
        buf[:, need] = self._tracker.deck(self._leads[need] + offset)
        fc_td = _interp_rows(buf[:4], fdt, lead_td)[:, 0]
        fc_lead = _interp_rows(buf[0], fdt, np.asarray(spec.lead_times_s))
        sub = buf[:, row]
        sink, x, clr, roll, pitch, _, _ = solve_row(
            self._leads[row] - ttg, sub[0], sub[1], sub[2], sub[3], sub[4],
            approach=spec.approach, ramp_dx=spec.geometry.ramp_dx, d_max=spec.late_s,
        )
        pred = np.array([sink, x, clr, roll, pitch])
        return (fc_td.astype(np.float32), fc_lead.astype(np.float32), pred.astype(np.float32),
                float(np.float32(self._tracker.rmse())))


# ---------------------------------------------------------------------------- cache
def default_cache_dir() -> Path:
    """``$DECK_LANDING_CACHE`` or ``~/.cache/deck-landing``."""
    env = os.environ.get(CACHE_ENV_VAR)
    return Path(env) if env else Path.home() / ".cache" / "deck-landing"


_TABLE_SHAPES = ("fc_td", "fc_lead", "pred", "fit_rmse")


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for k in _TABLE_SHAPES:
        a = np.ascontiguousarray(arrays[k])
        h.update(k.encode())
        h.update(str(a.dtype).encode())
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


class ForecastCache:
    """On-disk cache of forecast tables (one NPZ file per record, predictor and settings).

    The file name carries a hash of what is cached (record, predictor, settings); the file holds
    the full key including the code version and a checksum of the arrays. A file whose key or
    checksum does not match is stale or corrupt: it is logged and rebuilt, never used.
    """

    def __init__(self, cache_dir: str | os.PathLike[str] | None = None) -> None:
        self.dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()

    def key(
        self, record: MotionRecord, proto: Any | None, name: str, spec: ForecastSpec,
        grid: DecisionGrid,
    ) -> tuple[Path, str]:
        """``(path, full_key_json)`` of a record's tables."""
        what = {
            "record": record.fingerprint(),
            "predictor": predictor_config(proto, name),
            "spec": spec.key_dict(),
            "grid": [repr(grid.t0), repr(grid.dt), grid.k_first, grid.n_k, grid.n_window],
        }
        what_json = json.dumps(what, sort_keys=True)
        full = dict(what, code=code_version(proto))
        digest = hashlib.sha256(what_json.encode()).hexdigest()[:24]
        m = record.metadata
        label = f"{m.condition or m.source}-{m.realization}-{name}"
        label = re.sub(r"[^A-Za-z0-9_.-]+", "_", label)[:60]
        return self.dir / f"{label}-{digest}.npz", json.dumps(full, sort_keys=True)

    def load(self, path: Path, key_json: str) -> dict[str, np.ndarray] | None:
        """The cached tables, or ``None`` if missing, stale or corrupt (logged)."""
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                stored_key = str(z["key"][()])
                if stored_key != key_json:
                    log.warning("forecast cache %s is stale (other key or code version); "
                                "rebuilding", path)
                    return None
                arrays = {k: np.array(z[k]) for k in _TABLE_SHAPES}
                checksum = str(z["checksum"][()])
        except Exception as exc:  # noqa: BLE001 - any unreadable file is corrupt
            log.warning("forecast cache %s is corrupt (%s); rebuilding", path, exc)
            return None
        if _checksum(arrays) != checksum:
            log.warning("forecast cache %s is corrupt (checksum mismatch); rebuilding", path)
            return None
        return arrays

    def save(self, path: Path, key_json: str, arrays: dict[str, np.ndarray]) -> None:
        """Write atomically (temporary file in the same directory, then rename)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.stem + ".", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(
                    f,
                    key=np.array(key_json),
                    checksum=np.array(_checksum(arrays)),
                    **{k: arrays[k] for k in _TABLE_SHAPES},
                )
            os.chmod(tmp, 0o644)  # mkstemp makes 0600; a cache file is not a secret
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def load_or_compute_tables(
    record: MotionRecord,
    proto: Any | None,
    name: str,
    spec: ForecastSpec,
    grid: DecisionGrid,
    cache: ForecastCache | None,
    progress: bool | None = None,
) -> dict[str, np.ndarray]:
    """Tables from the cache if valid, else computed (and cached when ``cache`` is given).

    ``"none"`` and ``"oracle"`` are cheap and never cached.
    """
    if cache is None or name in ("none", "oracle"):
        return compute_tables(record, proto, name, spec, grid, progress)
    path, key_json = cache.key(record, proto, name, spec, grid)
    tables = cache.load(path, key_json)
    if tables is not None:
        return tables
    tables = compute_tables(record, proto, name, spec, grid, progress)
    try:
        cache.save(path, key_json, tables)
    except OSError as exc:
        log.warning("could not write forecast cache %s: %s", path, exc)
    return tables
