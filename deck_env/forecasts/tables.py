"""Forecast tables: the deck forecast along a record, on the decision grid, and what the
observation derives from it.

At every decision time ``t_k`` the predictor has seen only the samples up to ``t_k`` (the last
``window_s`` seconds). Real-time mode (:class:`DeckTracker`): the first grid time of a record
fits the channel predictors on its window, every later grid time calls ``update(new_samples)``
with the samples since the previous update. The forecast of the deck is sampled at leads
``0, forecast_dt, ...`` covering the groove, and from it the observation's forecast fields are
derived for every possible time-to-go (approach starts lie on the decision grid, so time-to-go
takes ``J`` known values):

- ``fc_td[k, j]``: forecast deck z, vz, roll, pitch at the nominal touchdown (lead = ttg_j);
- ``fc_lead[k]``: forecast deck z at the layout's lead times;
- ``pred[k, j]``: the touchdown model run on the forecast (sink rate, touchdown x, ramp
  clearance, roll, pitch); the clearance is NaN where the ramp was already passed (the scenario
  then uses the realised clearance, which is in the past);
- ``wave_off[k, j]``: the touchdown model on the forecast for a wave-off called now: the least
  clearance of its hook over the ramp and the deck [m] (<= 0: it meets them); 0 once the hook is
  over the ramp (a wave-off can no longer be called);
- ``fit_rmse[k]``: the predictor's fit RMSE of the deck height (confidence proxy).
- with a :class:`~deck_env.forecasts.uncertainty.RiskSpec` (``forecast_intervals=True``), the
  risk arrays ``unsafe_lo``/``unsafe_hi[k, j, i]`` (the deck offsets for which landing is unsafe)
  and ``wave_off_x[k, j]`` (the offset from which a wave-off called now meets the deck):
  :class:`RiskForecastTables`, :mod:`deck_env.forecasts.uncertainty`.

Both touchdown predictions fly the *nominal* glideslope: the aircraft's own tracking error is
observed separately (as an LSO sees it), not forecast.

Those are the fixed-wing env's tables (:class:`ForecastTables`, :func:`derive_tables`). The
tracking (:class:`DeckTracker`), the deck forecasts, :func:`compute_tables` and live mode
(:class:`LiveForecaster`) are shared by every env: they call the table spec's ``derive`` and
build its ``tables_type`` (:class:`deck_env.grid.TableSpec`), e.g. the rotorcraft
env's tables in ``deck_env.rotorcraft.tables``.

Forecast channels (``channels``):

- ``"dof"``: heave, roll and pitch, each with its own predictor (the paper's way); the deck at the
  target is ``heave + y sin(roll) - x sin(pitch)``;
- ``"deck_point"``: the deck height at the target point itself, plus roll and pitch (needed for
  the attitude limits and the deck slope along the glideslope).
"""

from __future__ import annotations

import bisect
import copy
import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from deck_env.approach import LandingGeometry
from deck_env.forecasts.uncertainty import RISK_TABLE_NAMES, RiskSpec, risk_tables
from deck_env.motion.record import MotionRecord
from deck_env.motion.series import DECK_Z, record_series
from deck_env.touchdown import solve_touchdown, wave_off_path
from predictor.multichannel import MultiChannelPredictor

__all__ = [
    "CHANNEL_MODES",
    "TABLE_NAMES",
    "RiskForecastTables",
    "interp_rows",
    "DeckTracker",
    "ForecastTables",
    "LiveForecaster",
    "channel_names",
    "channel_series",
    "compute_tables",
    "deck_from_channels",
    "derive_tables",
    "oracle_forecasts",
    "realtime_forecasts",
    "tables_from_deck",
    "true_deck",
    "zero_tables",
]

#: What this module reads of the table spec (:class:`deck_env.grid.TableSpec`,
#: :class:`deck_env.grid.ForecastSpec`), the decision grid (:class:`deck_env.grid.DecisionGrid`)
#: and the forecast source (:class:`deck_env.forecasts.sources.PredictorForecasts`): duck-typed,
#: so that this module imports neither (they import it).
_Spec = _Grid = _Source = Any

CHANNEL_MODES: tuple[str, ...] = ("dof", "deck_point")
#: The arrays of a :class:`ForecastTables`, in order.
TABLE_NAMES: tuple[str, ...] = ("fc_td", "fc_lead", "pred", "wave_off", "fit_rmse")


# ---------------------------------------------------------------------------- channels
def channel_names(channels: str) -> tuple[str, str, str]:
    """The three forecast channels of a ``forecast_channels`` mode."""
    if channels == "dof":
        return ("heave", "roll", "pitch")
    if channels == "deck_point":
        return (DECK_Z, "roll", "pitch")
    raise ValueError(f"unknown forecast_channels {channels!r}; known: {CHANNEL_MODES}")


def channel_series(record: MotionRecord, channels: str,
                   geometry: LandingGeometry) -> dict[str, np.ndarray]:
    """The series the predictors see, ``{channel: samples}`` in :func:`channel_names` order."""
    point = (geometry.target_x, geometry.target_y)
    return {c: record_series(record, c, point=point if c == DECK_Z else None)
            for c in channel_names(channels)}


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
    if not (val.dtype == der.dtype == np.float64 and val.ndim == der.ndim == 2):
        return _deck_from_channels_any(channels, geometry, val, der)
    out = np.empty((5, val.shape[-1]))
    if channels == "dof":
        # z = val[0] + y sin(r) - x sin(p), vz = der[0] + y cos(r) r' - x cos(p) p' (r, p, r',
        # p' in radians), evaluated in that order into the output rows (live mode's per-step
        # cost: no temporaries, no stacking; the same doubles as _deck_from_channels_any)
        x, y = geometry.target_x, geometry.target_y
        r, p = np.deg2rad(roll), np.deg2rad(pitch)
        z, vz = out[0], out[1]
        t = np.sin(p)
        np.multiply(x, t, out=t)
        np.sin(r, out=z)
        np.multiply(y, z, out=z)
        np.add(val[0], z, out=z)
        np.subtract(z, t, out=z)
        np.cos(r, out=vz)
        np.multiply(y, vz, out=vz)
        np.multiply(vz, np.deg2rad(der[1]), out=vz)
        np.add(der[0], vz, out=vz)
        np.cos(p, out=t)
        np.multiply(x, t, out=t)
        np.multiply(t, np.deg2rad(der[2]), out=t)
        np.subtract(vz, t, out=vz)
    else:
        out[0], out[1] = val[0], der[0]
    out[2], out[3], out[4] = roll, pitch, der[2]
    return out


def _deck_from_channels_any(channels: str, geometry: LandingGeometry, val: np.ndarray,
                            der: np.ndarray) -> np.ndarray:
    """:func:`deck_from_channels` of any shape and dtype, by whole-array expressions."""
    roll, pitch = val[1], val[2]
    if channels == "dof":
        x, y = geometry.target_x, geometry.target_y
        r, p = np.deg2rad(roll), np.deg2rad(pitch)
        z = val[0] + y * np.sin(r) - x * np.sin(p)
        vz = der[0] + y * np.cos(r) * np.deg2rad(der[1]) - x * np.cos(p) * np.deg2rad(der[2])
    else:
        z, vz = val[0], der[0]
    return np.stack([z, vz, roll, pitch, der[2]])


def fit_rmse_z(channels: str, geometry: LandingGeometry, rmse: dict[str, float]) -> float:
    """The channels' fit RMSEs combined into the deck height's (non-finite counts as 0)."""
    r = [v if math.isfinite(v) else 0.0 for v in (float(x or 0.0) for x in rmse.values())]
    if channels == "deck_point":
        return r[0]
    arm_roll = geometry.target_y * math.pi / 180.0
    arm_pitch = geometry.target_x * math.pi / 180.0
    return math.sqrt(r[0] ** 2 + (arm_roll * r[1]) ** 2 + (arm_pitch * r[2]) ** 2)


# ---------------------------------------------------------------------------- tables
class TableSet:
    """Base of a record's forecast tables (frozen dataclasses of float32 arrays): ``NAMES``
    (the arrays, in order: the cache stores and checksums them), :meth:`arrays` and
    :meth:`problems`; a subclass gives ``shapes(spec, grid)`` and, where some non-finite values
    are meaningful, :meth:`_finite`."""

    NAMES: ClassVar[tuple[str, ...]] = ()

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in self.NAMES}

    @staticmethod
    def shapes(spec: Any, grid: _Grid) -> dict[str, tuple[int, ...]]:
        raise NotImplementedError  # pragma: no cover - abstract

    def _finite(self, name: str, a: np.ndarray) -> tuple[np.ndarray, str]:
        """``(acceptable, what)``: which values of table ``name`` are valid, and what the others
        are called in a problem report. Default: finite values only."""
        return np.isfinite(a), "non-finite"

    def problems(self, spec: Any, grid: _Grid) -> list[str]:
        """What is wrong with these tables for ``spec`` and ``grid`` (empty: valid): shapes,
        dtype, and values :meth:`_finite` does not accept."""
        out = []
        for name, shape in self.shapes(spec, grid).items():
            a = getattr(self, name)
            if a.shape != shape:
                out.append(f"{name} has shape {a.shape}, expected {shape}")
            elif a.dtype != np.float32:
                out.append(f"{name} has dtype {a.dtype}, expected float32")
            else:
                ok, what = self._finite(name, a)
                if not ok.all():
                    out.append(f"{name} has {int((~ok).sum())} {what} value(s)")
        return out


@dataclasses.dataclass(frozen=True)
class ForecastTables(TableSet):
    """The forecast fields of every decision time of one record, in physical units (float32).

    ``fc_td (n_k, J, 4)``, ``fc_lead (n_k, L)``, ``pred (n_k, J, 5)``, ``wave_off (n_k, J)``,
    ``fit_rmse (n_k,)``; see the module docstring. ``pred[..., 2]`` (ramp clearance) is NaN where
    the ramp was passed before the forecast's first sample.
    """

    fc_td: np.ndarray
    fc_lead: np.ndarray
    pred: np.ndarray
    wave_off: np.ndarray
    fit_rmse: np.ndarray

    NAMES: ClassVar[tuple[str, ...]] = TABLE_NAMES

    @staticmethod
    def shapes(spec: _Spec, grid: _Grid) -> dict[str, tuple[int, ...]]:
        """The shape each table must have for ``spec`` and ``grid``."""
        J, L = len(spec.ttg), len(spec.lead_times_s)
        return {"fc_td": (grid.n_k, J, 4), "fc_lead": (grid.n_k, L),
                "pred": (grid.n_k, J, 5), "wave_off": (grid.n_k, J), "fit_rmse": (grid.n_k,)}

    def _finite(self, name: str, a: np.ndarray) -> tuple[np.ndarray, str]:
        if name in RISK_TABLE_NAMES:  # infinities are meaningful there, NaN is not
            return ~np.isnan(a), "non-finite (NaN)"
        finite = np.isfinite(a)
        if name == "pred":  # NaN clearance = ramp already passed (where the rest is finite)
            finite[..., 2] |= np.isnan(a[..., 2]) & np.isfinite(a[..., 0])
        return finite, "non-finite"


@dataclasses.dataclass(frozen=True)
class RiskForecastTables(ForecastTables):
    """:class:`ForecastTables` with the risk arrays (``forecast_intervals=True``):
    ``unsafe_lo``, ``unsafe_hi (n_k, J, N_INTERVALS)`` (the deck offsets for which landing is
    unsafe, as intervals; infinities allowed) and ``wave_off_x (n_k, J)`` (the offset from which
    a wave-off called now meets the deck; ``-inf`` where none can be called):
    :mod:`deck_env.forecasts.uncertainty`."""

    unsafe_lo: np.ndarray
    unsafe_hi: np.ndarray
    wave_off_x: np.ndarray

    NAMES: ClassVar[tuple[str, ...]] = TABLE_NAMES + RISK_TABLE_NAMES

    @staticmethod
    def shapes(spec: _Spec, grid: _Grid) -> dict[str, tuple[int, ...]]:
        J, k = len(spec.ttg), spec.risk.n_intervals
        return dict(ForecastTables.shapes(spec, grid), unsafe_lo=(grid.n_k, J, k),
                    unsafe_hi=(grid.n_k, J, k), wave_off_x=(grid.n_k, J))


def interp_rows(a: np.ndarray, grid_dt: float, leads: np.ndarray) -> np.ndarray:
    """Interpolate ``a[..., n]`` sampled at ``grid_dt * i`` at ``leads`` (clamped to the grid)."""
    i0, w = _interp_weights(a.shape[-1], grid_dt, leads)
    return a[..., i0] * (1.0 - w) + a[..., i0 + 1] * w


def _interp_weights(n: int, grid_dt: float, leads: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(i0, w)`` of :func:`interp_rows` on ``n`` samples: the value at each lead is
    ``a[i0] * (1 - w) + a[i0 + 1] * w``."""
    f = np.clip(np.asarray(leads) / grid_dt, 0.0, n - 1)
    i0 = np.minimum(np.floor(f).astype(np.int64), n - 2)
    return i0, f - i0


def derive_tables(deck: np.ndarray, spec: _Spec, steps: np.ndarray | None = None,
                  risk: RiskSpec | None = None) -> dict[str, np.ndarray]:
    """Observation tables from deck forecasts ``deck[m, 5, n_f]`` (sampled on ``lead_grid``),
    for every decision step of an approach or only ``steps`` (indices into ``spec.ttg``: live
    mode needs one; every row is computed by the same per-row arithmetic either way), with the
    risk arrays when ``risk`` is given."""
    if steps is not None and deck.shape[0] == 1 and np.shape(steps) == (1,):
        return _derive_one_row(deck[0], spec, int(steps[0]), risk)
    ttg = spec.ttg if steps is None else spec.ttg[steps]
    J = len(ttg)
    m = deck.shape[0]
    lead_grid = spec.lead_grid
    fdt = spec.forecast_dt
    # forecast at the nominal touchdown (lead max(ttg, 0)) of z, vz, roll, pitch
    fc_td = interp_rows(deck[:, :4, :], fdt, np.maximum(ttg, 0.0))  # (m, 4, J)
    fc_td = np.transpose(fc_td, (0, 2, 1))
    fc_lead = interp_rows(deck[:, 0, :], fdt, np.asarray(spec.lead_times_s))  # (m, L)
    idx = spec.solve_rows() if steps is None else spec.solve_rows()[steps]  # (J, W)
    W = idx.shape[1]
    d = lead_grid[idx] - ttg[:, None]  # (J, W)
    rows = [deck[:, i, :][:, idx].reshape(m * J, W) for i in range(5)]
    dd = np.broadcast_to(d[None], (m, J, W)).reshape(m * J, W)
    if m * J == 1:  # one row (live mode): the solver's one-row path, the same arithmetic
        rows, dd = [r[0] for r in rows], np.ascontiguousarray(dd[0])
    td = solve_touchdown(
        dd, *rows, approach=spec.approach, ramp_dx=spec.geometry.ramp_dx, d_max=spec.late_s
    )
    pred = np.stack(
        [td.sink_rate, td.touchdown_x, td.ramp_clearance, td.roll, td.pitch], axis=-1
    ).reshape(m, J, 5)
    wave_off, wo_td, allowed = _wave_off_clearance(dd, rows, ttg, m, spec)
    out = {"fc_td": fc_td, "fc_lead": fc_lead, "pred": pred, "wave_off": wave_off}
    if risk is not None:
        r = risk_tables(dd, rows, td, wo_td, allowed, spec, risk)
        out.update(unsafe_lo=r["unsafe_lo"].reshape(m, J, -1),
                   unsafe_hi=r["unsafe_hi"].reshape(m, J, -1),
                   wave_off_x=r["wave_off_x"].reshape(m, J))
    return out


@dataclasses.dataclass(frozen=True)
class _RowPlan:
    """What :func:`derive_tables` computes for decision step ``j`` of one deck forecast that
    does not depend on the forecast (live mode asks for one row per step): the interpolation
    points and weights of ``fc_td`` and ``fc_lead`` (``lo``, ``hi`` columns, ``w_lo = 1 - w``,
    ``w``), the touchdown solve's columns ``idx``, times ``dd`` and the wave-off path over
    them, ``d_call`` and ``allowed``. Every array is the one the batch path computes (the same
    calls on the same inputs), read-only."""

    td_cols: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    lead_cols: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    idx: np.ndarray
    dd: np.ndarray
    height: np.ndarray
    sink: np.ndarray
    allowed: np.ndarray


#: :class:`_RowPlan` per spec (by identity; the spec is kept, so its id stays its own) and
#: step: ``{id(spec): (spec, {j: plan})}``, the latest :data:`_PLAN_SPECS` specs.
_ROW_PLANS: dict[int, tuple[Any, dict[int, _RowPlan]]] = {}
_PLAN_SPECS = 8


def _row_plan(spec: _Spec, j: int) -> _RowPlan:
    """The :class:`_RowPlan` of step ``j`` of ``spec`` (computed once)."""
    entry = _ROW_PLANS.get(id(spec))
    if entry is None or entry[0] is not spec:
        while len(_ROW_PLANS) >= _PLAN_SPECS:
            del _ROW_PLANS[next(iter(_ROW_PLANS))]
        entry = _ROW_PLANS[id(spec)] = (spec, {})
    plan = entry[1].get(j)
    if plan is None:
        plan = entry[1][j] = _make_row_plan(spec, j)
    return plan


def _make_row_plan(spec: _Spec, j: int) -> _RowPlan:
    steps = np.array([j])
    ttg = spec.ttg[steps]
    n_f = len(spec.lead_grid)
    fdt = spec.forecast_dt

    def cols(leads: Any) -> tuple[np.ndarray, ...]:
        i0, w = _interp_weights(n_f, fdt, leads)
        return i0, i0 + 1, 1.0 - w, w

    idx = spec.solve_rows()[steps]  # (1, W)
    dd = np.ascontiguousarray((spec.lead_grid[idx] - ttg[:, None])[0])
    ap, mano = spec.approach, spec.manoeuvre
    d_call = np.broadcast_to(-ttg[None, :], (1, 1)).reshape(1)
    w0 = ap.sink_rate
    t0 = d_call + mano.delay_s
    height, sink = wave_off_path(dd, float(d_call[0]), -w0 * dd, np.full(dd.shape, w0), mano,
                                 start=(-w0 * t0, np.full(t0.shape, -w0)))
    plan = _RowPlan(td_cols=cols(np.maximum(ttg, 0.0)),
                    lead_cols=cols(np.asarray(spec.lead_times_s)), idx=idx[0], dd=dd,
                    height=height, sink=sink,
                    allowed=d_call < spec.geometry.ramp_dx / ap.closure_speed)
    for a in (*plan.td_cols, *plan.lead_cols, plan.idx, dd, height, sink, plan.allowed):
        a.setflags(write=False)
    return plan


def _derive_one_row(deck: np.ndarray, spec: _Spec, j: int, risk: RiskSpec | None
                    ) -> dict[str, np.ndarray]:
    """:func:`derive_tables` of one deck forecast ``deck (5, n_f)`` at step ``j``: the batch
    path's arithmetic on the same values, with what does not depend on the forecast taken from
    the step's :class:`_RowPlan`."""
    p = _row_plan(spec, j)
    lo, hi, w_lo, w = p.td_cols
    fc_td = (deck[:4, lo] * w_lo + deck[:4, hi] * w).reshape(1, 1, 4)
    lo, hi, w_lo, w = p.lead_cols
    fc_lead = (deck[0, lo] * w_lo + deck[0, hi] * w).reshape(1, -1)
    g = deck[:, p.idx]  # (5, W)
    rows = [g[0], g[1], g[2], g[3], g[4]]
    dd, ap, ramp_dx = p.dd, spec.approach, spec.geometry.ramp_dx
    td = solve_touchdown(dd, *rows, approach=ap, ramp_dx=ramp_dx, d_max=spec.late_s)
    pred = np.concatenate([td.sink_rate, td.touchdown_x, td.ramp_clearance, td.roll,
                           td.pitch]).reshape(1, 1, 5)
    wo_td = solve_touchdown(dd, *rows, approach=ap, ramp_dx=ramp_dx, d_max=spec.late_s,
                            height=p.height, sink=p.sink)
    wave_off = np.where(p.allowed, wo_td.min_clearance, 0.0).reshape(1, 1)
    out = {"fc_td": fc_td, "fc_lead": fc_lead, "pred": pred, "wave_off": wave_off}
    if risk is not None:
        r = risk_tables(dd, rows, td, wo_td, p.allowed, spec, risk)
        out.update(unsafe_lo=r["unsafe_lo"].reshape(1, 1, -1),
                   unsafe_hi=r["unsafe_hi"].reshape(1, 1, -1),
                   wave_off_x=r["wave_off_x"].reshape(1, 1))
    return out


def _wave_off_clearance(dd: np.ndarray, rows: list[np.ndarray], ttg: np.ndarray, m: int,
                        spec: _Spec) -> tuple[np.ndarray, Any, np.ndarray]:
    """``(m, J)``: least clearance of a wave-off called at each time-to-go, on the nominal
    glideslope over the forecast rows (0 where the hook is already over the ramp); with
    the manoeuvre's touchdown batch and whether a wave-off can be called (per row)."""
    J = len(ttg)
    ap, mano = spec.approach, spec.manoeuvre
    d_call = np.broadcast_to(-ttg[None, :], (m, J)).reshape(m * J)
    w0 = ap.sink_rate
    t0 = d_call + mano.delay_s
    if dd.ndim == 1:  # one row
        height, sink = wave_off_path(dd, float(d_call[0]), -w0 * dd, np.full(dd.shape, w0),
                                     mano, start=(-w0 * t0, np.full(t0.shape, -w0)))
    else:
        height, sink = wave_off_path(dd, d_call, -w0 * dd, w0, mano,
                                     start=(-w0 * t0, np.full(t0.shape, -w0)))
    td = solve_touchdown(dd, *rows, approach=ap, ramp_dx=spec.geometry.ramp_dx,
                         d_max=spec.late_s, height=height, sink=sink)
    allowed = d_call < spec.geometry.ramp_dx / ap.closure_speed
    return np.where(allowed, td.min_clearance, 0.0).reshape(m, J), td, allowed


# ---------------------------------------------------------------------------- tracking
class DeckTracker:
    """The channel predictors (a :class:`predictor.MultiChannelPredictor`) following a record
    in real time, as an on-board system would, and the deck forecast they give.

    The predictors are fitted at the grid's first decision time (on the last ``window`` samples:
    the predictor's own ``history_s`` if it asks for one, else the env's ``window_s``, capped at
    the env's history) and updated at every ``update_every``-th grid time after it (by absolute
    grid index), with the samples since the previous update. The tracker only moves forward,
    one scheduled update at a time, so its state at a grid time does not depend on how it got
    there: the cached tables and live mode (which restores :meth:`state` snapshots to move
    back) see identical predictors. At grid times between updates the forecast is the latest fit
    projected from its window end (leads shifted by the elapsed time).
    """

    def __init__(self, record: MotionRecord, source: _Source, spec: _Spec,
                 grid: _Grid) -> None:
        self.record, self.spec, self.grid = record, spec, grid
        self.series = channel_series(record, spec.channels, spec.geometry)
        self.n_window = source.window_samples(spec, grid.fs)
        self.model = MultiChannelPredictor(
            source.channel_predictors(record, spec, tuple(self.series)),
            channels=tuple(self.series))
        self.every = max(1, int(spec.update_every))
        self.prev = -1  # last record sample the predictors have seen
        self.ku: int | None = None  # grid index of the last fit or update

    def update_time(self, k: int) -> int:
        """The grid index of the last scheduled fit or update at or before ``k``."""
        return max(k - k % self.every, self.grid.k_first)

    def reset(self) -> None:
        """Forget the fit (the next :meth:`advance` fits at the grid's first decision time)."""
        self.prev, self.ku = -1, None

    def state(self) -> tuple[MultiChannelPredictor, int, int | None]:
        """A snapshot of the tracker (a deep copy of the predictors) for :meth:`restore`."""
        return copy.deepcopy(self.model), self.prev, self.ku

    def restore(self, state: tuple[MultiChannelPredictor, int, int | None]) -> None:
        model, self.prev, self.ku = state
        self.model = copy.deepcopy(model)

    def _step(self, ku: int) -> None:
        g = self.grid
        end = int(g.last_sample(ku))
        if self.ku is None:
            self.model.fit({c: s[end - self.n_window + 1 : end + 1]
                            for c, s in self.series.items()}, g.fs)
        elif end > self.prev:
            self.model.update({c: s[self.prev + 1 : end + 1] for c, s in self.series.items()})
        self.prev, self.ku = end, ku

    def advance(self, k: int, on_update: Any = None) -> float:
        """Bring the predictors to grid time ``k`` (every scheduled update on the way, in order;
        ``on_update(ku)`` after each); return the forecast origin's offset [s] (grid time ``k``
        minus the last sample the predictors have seen). ``ValueError`` if ``k`` lies before
        the tracker's last update."""
        target = self.update_time(k)
        if self.ku is not None and target < self.ku:
            raise ValueError(f"the tracker is at grid index {self.ku}; it cannot go back to {k}")
        if self.ku is None:
            self._step(self.grid.k_first)
            if on_update is not None:
                on_update(self.ku)
        while self.ku < target:
            nxt = self.ku - self.ku % self.every + self.every
            self._step(nxt)
            if on_update is not None:
                on_update(self.ku)
        return float(self.grid.time(k) - self.record.time[self.prev])

    def deck(self, q: np.ndarray) -> np.ndarray:
        """``(5, len(q))`` deck forecast at leads ``q`` from the predictors' window end."""
        val, der = self.model.predict_many(q, (0, 1))
        return deck_from_channels(self.spec.channels, self.spec.geometry, val, der)

    def rmse(self) -> float:
        """The fit RMSE of the deck height."""
        return fit_rmse_z(self.spec.channels, self.spec.geometry, self.model.fit_rmse_)


def realtime_forecasts(record: MotionRecord, source: _Source, spec: _Spec,
                       grid: _Grid, progress: bool | None) -> tuple[np.ndarray, np.ndarray]:
    """Deck forecasts ``(n_k, 5, n_f)`` and fit RMSEs ``(n_k,)`` by the real-time mode."""
    from predictor._lib.progress import Progress

    tracker = DeckTracker(record, source, spec, grid)
    leads = spec.lead_grid
    deck = np.empty((grid.n_k, 5, len(leads)))
    rmse = np.empty(grid.n_k)
    # None: a bar on a terminal, a line every 10 s elsewhere (a notebook, a log), so a first
    # reset that computes forecasts is never silent
    enabled = True if progress is None else bool(progress)
    m = record.metadata
    label = f"{m.condition or m.source}-{m.realization}"
    with Progress(grid.n_k, f"forecasts ({source.name}, record {label})", enabled,
                  unit="steps", announce=True) as bar:
        for i in range(grid.n_k):
            offset = tracker.advance(grid.k_first + i)
            deck[i] = tracker.deck(leads + offset)
            rmse[i] = tracker.rmse()
            bar.update()
    return deck, rmse


def oracle_forecasts(record: MotionRecord, spec: _Spec, grid: _Grid) -> np.ndarray:
    """The true future as the forecast, ``(n_k, 5, n_f)`` (held at the record's last sample)."""
    truth = true_deck(record, spec.geometry)
    t = (grid.time(grid.ks) - grid.t0)[:, None] + spec.lead_grid[None, :]
    return interp_rows(truth, 1.0 / grid.fs, t).transpose(1, 0, 2)


def zero_tables(spec: _Spec, grid: _Grid) -> Any:
    """Tables of zeros (``spec.tables_type``): no forecast."""
    kind = spec.tables_type
    return kind(**{k: np.zeros(s, np.float32) for k, s in kind.shapes(spec, grid).items()})


def tables_from_deck(deck: np.ndarray, rmse: np.ndarray, spec: _Spec, grid: _Grid,
                     name: str, chunk: int = 64) -> Any:
    """The tables (``spec.tables_type``) of deck forecasts ``(n_k, 5, n_f)`` and fit RMSEs:
    ``spec.derive`` on chunks of them. Raises ``ValueError`` naming the source (``name``) if
    its forecasts are not finite."""
    parts: dict[str, list[np.ndarray]] = {}
    for i0 in range(0, grid.n_k, chunk):
        t = spec.derive(deck[i0 : i0 + chunk])
        for k, v in t.items():
            parts.setdefault(k, []).append(v)
    out = {k: np.concatenate(v).astype(np.float32) for k, v in parts.items()}
    out["fit_rmse"] = rmse.astype(np.float32)
    tables = spec.tables_type(**out)
    bad = [p for p in tables.problems(spec, grid) if "non-finite" in p]
    if bad:
        raise ValueError(f"predictor {name!r} produced non-finite forecasts "
                         f"({'; '.join(bad)})")
    return tables


def compute_tables(record: MotionRecord, source: _Source, spec: _Spec,
                   grid: _Grid, progress: bool | None = None, chunk: int = 64) -> Any:
    """All forecast tables of one record (``spec.tables_type``: :class:`ForecastTables` for the
    fixed-wing :class:`~deck_env.grid.ForecastSpec`, as the module docstring says), as the
    source computes them (:meth:`~deck_env.forecasts.sources.ForecastSource.tables`).

    Raises ``ValueError`` naming the source if its forecasts are not finite.
    """
    return source.tables(record, spec, grid, progress, chunk)


# ---------------------------------------------------------------------------- live mode
class LiveForecaster:
    """Forecast-table rows computed step by step (``forecast_mode="live"``).

    The same tracker schedule and the same arithmetic as :func:`compute_tables`, one decision
    time at a time, so live observations equal cached ones exactly. The tracker replays every
    scheduled update on the way to a grid time (the on-board predictor kept running while the
    aircraft flew the pattern), starting from the latest snapshot at or before the target
    when that is nearer than where it is: the first visit of a stretch of record costs what
    precomputing it would, later visits a restore and a few updates.

    Snapshots (deep copies of the tracker's predictors) are taken at every ``snapshot_every``-th
    scheduled update of the grid, so a record keeps at most ``n_k / snapshot_every`` of them
    however long the run (each one holds the channels' windows and fit state). A smaller
    ``snapshot_every`` replays fewer updates on revisits and holds proportionally more memory;
    :attr:`snapshot_indices` lists them. The tracker restores a snapshot whenever one lies
    between it and the target, forward too: a restore (one deep copy) costs less than the
    update it saves (measured on a loaded 2-core machine: persistence about 0.18 against
    0.34 ms, the paper's sine summation about 0.7 against 4.2 ms).
    """

    def __init__(self, record: MotionRecord, source: _Source, spec: _Spec,
                 grid: _Grid, snapshot_every: int = 5) -> None:
        self.record, self.spec, self.grid = record, spec, grid
        self.tracker = DeckTracker(record, source, spec, grid)
        self.snapshot_every = max(1, int(snapshot_every))
        self._snapshots: dict[int, Any] = {}
        self._snapshot_keys: list[int] = []  # the snapshots' grid indices, sorted (bisected)
        self._last: tuple[tuple[int, int | None], Any] | None = None
        #: the spec's lead grid and tables' class (properties that build them on each call)
        self._leads = spec.lead_grid
        self._leads.setflags(write=False)
        self._tables_type = spec.tables_type

    @property
    def snapshot_indices(self) -> tuple[int, ...]:
        """The grid indices at which the tracker has a snapshot, in order."""
        return tuple(self._snapshot_keys)

    def _on_update(self, ku: int) -> None:
        # at fixed grid indices, so a long run keeps at most n_k / snapshot_every snapshots
        # (counting updates instead let every revisit add new ones, up to one per update)
        if (ku // self.tracker.every) % self.snapshot_every == 0 and ku not in self._snapshots:
            self._snapshots[ku] = self.tracker.state()
            bisect.insort(self._snapshot_keys, ku)

    def _seek(self, k: int) -> float:
        """Bring the tracker to grid time ``k``: from the latest snapshot at or before it when
        that is closer than the tracker (back in time, or far ahead), then replaying."""
        t = self.tracker
        target = t.update_time(k)
        here = -1 if t.ku is None or target < t.ku else t.ku
        i = bisect.bisect_right(self._snapshot_keys, target) - 1  # the latest at or before it
        best = self._snapshot_keys[i] if i >= 0 else -1
        if best > here:
            t.restore(self._snapshots[best])
        elif here < 0:
            t.reset()
        return t.advance(k, on_update=self._on_update)

    def row(self, k: int, j: int | None = None) -> Any:
        """Row ``k`` of the tables (``spec.tables_type``, arrays without the leading axis; for
        the fixed-wing tables ``fc_td (J, 4)``, ``fc_lead (L,)``, ``pred (J, 5)``,
        ``wave_off (J,)``, ``fit_rmse ()``), float32; with ``j`` (a spec whose ``derive`` takes
        ``steps``, the fixed-wing one) only decision step ``j``: ``J = 1``."""
        key = (k, j)
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        offset = self._seek(k)
        deck = self.tracker.deck(self._leads + offset)
        t = (self.spec.derive(deck[None]) if j is None
             else self.spec.derive(deck[None], steps=np.array([j])))
        row = self._tables_type(
            **{name: v[0].astype(np.float32) for name, v in t.items()},
            fit_rmse=np.float32(self.tracker.rmse()),
        )
        self._last = (key, row)
        return row
