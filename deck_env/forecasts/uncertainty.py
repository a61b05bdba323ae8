"""Calibrated uncertainty of the env's deck-height forecast, and the landing risk it implies.

With ``forecast_intervals=True`` the env adds four observation fields (``fc_z_lead_halfwidth``,
``fc_td_z_halfwidth``, ``p_unsafe``, ``p_wave_off_contact``). This module holds what they are
made of, in four parts.

**1. The error model** (:class:`DeckErrorModel`). The error of the env's combined forecast of the
deck height at the touchdown target (``fc_z_lead`` and ``fc_td_z``: with ``forecast_channels=
"dof"`` the heave, roll and pitch forecasts combined at the target) is calibrated by split
conformal prediction (:mod:`predictor.conformal`): residuals ``truth - forecast`` of the env's
own forecast tables on the VALIDATION records of the same sea condition (:func:`residual_set`,
then :func:`predictor.conformal.calibration_from_residuals` with ``scale="window_std"``: residuals
relative to the standard deviation of the deck height over the predictor's window). Leads: every
nominal-touchdown lead of the decision steps (``max(time_to_go, 0)``) and the layout's
``lead_times_s``. The train split (the shrinkage weights) and the test split are never used. The
``"oracle"`` forecast is the truth: its error model is exact (zero-width intervals, probabilities
0 or 1). ``"none"`` has no forecast and is refused by the config.

**2. The unsafe set of a forecast** (:func:`risk_tables`). The deck-height error is modelled as one
offset ``e`` of the whole forecast row the touchdown solve uses (the ramp pass to the end of the
search, under 3 s: forecast errors at leads so close are strongly correlated; *assumed*, and the
deck's velocity, roll and pitch keep their forecast values). A hook ``delta`` above its glideslope
is the same as a deck ``delta`` lower, so the touchdown on the forecast deck raised by ``x = e -
delta`` decides the outcome. For each forecast row the set of ``x`` for which landing is unsafe is
computed once: exactly in the ramp clearance (``x > clearance - min_ramp_clearance``: a pass under
the minimum or a strike) and, for the contact classes (hard landing, attitude exceeded), by
following the touchdown point as ``x`` moves it along the row (the limit margins at the row's
samples, by the solver's formulas, taken as linear in ``x`` between consecutive samples, as the
solver interpolates the touchdown between them). The set is stored as at most :data:`N_INTERVALS`
intervals ``[lo, hi)`` of ``x`` (more are merged, which can only over-state the risk). A wave-off
called now meets the ramp or the deck, or fails to clear them, when ``x`` reaches one threshold (its
least clearance less the wave-off margin, or its ramp clearance less ``min_ramp_clearance``). These
are the cached tables ``unsafe_lo``, ``unsafe_hi`` and ``wave_off_x`` (they depend on the landing
limits, not on the calibration); live mode computes the same rows step by step.

**3. The probabilities** (:meth:`DeckErrorModel.probabilities`), at each step from the tables, the
window's spread ``s`` and the aircraft's observed glidepath deviation ``delta`` (assumed to persist,
as the threshold agent assumes): ``p_unsafe = sum_i F((hi_i + delta) / s) - F((lo_i + delta) / s)``
and ``p_wave_off_contact = 1 - F((wave_off_x + delta) / s)`` with ``F`` the conformal CDF of the
scaled error at the step's lead (:meth:`predictor.conformal. ConformalCalibration.cdf`'s rule:
linear between order statistics, shrunk toward 1/2 so no finite event gets probability 0 or 1). The
deviation's rate (which changes the sink rate) is not included. ``p_wave_off_contact`` (a wave-off
called now meets the deck or does not clear it, or the ramp, by the env's rules) is 1 where no
wave-off can be called.

**4. Calibration storage**: :class:`deck_env.forecasts.calibration.ForecastCalibrator`, one
calibration per (forecast source, settings, condition, validation records, code version), kept as
JSON in the project's cache; its :meth:`~predictor.conformal.ConformalCalibration.fingerprint` is
part of the key of the forecast tables that carry the risk arrays.
"""

from __future__ import annotations

import bisect
import dataclasses
import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from deck_env.touchdown import touchdown_gap, touchdown_sink
from predictor.conformal import (
    ConformalCalibration,
    ResidualSet,
    check_coverage,
    window_spread,
)

log = logging.getLogger(__name__)

__all__ = [
    "CALIBRATION_SCALE",
    "N_INTERVALS",
    "RISK_TABLE_NAMES",
    "DeckErrorModel",
    "RiskSpec",
    "calibration_leads",
    "pool_residuals",
    "residual_set",
    "risk_tables",
    "window_ends",
    "window_spreads",
]

#: Most intervals of ``x`` stored per forecast row for the unsafe set (a ramp strike above one
#: threshold, and runs of touchdown points where a contact class is unsafe).
N_INTERVALS = 4
#: The local spread estimate of the calibration (:data:`predictor.conformal.SCALES`).
CALIBRATION_SCALE = "window_std"
#: The risk arrays of a :class:`~deck_env.forecasts.tables.ForecastTables`, in order.
RISK_TABLE_NAMES: tuple[str, ...] = ("unsafe_lo", "unsafe_hi", "wave_off_x")


@dataclasses.dataclass(frozen=True)
class RiskSpec:
    """What the risk tables depend on besides the forecast rows: the landing limits (those of
    :class:`deck_env.approach.LandingLimits` that make an outcome unsafe), the wave-off's
    clearing margin (:class:`deck_env.approach.WaveOffManoeuvre` ``margin_m``); and, for a record's
    tables, ``calibration``: the fingerprint of the forecast calibration the env pairs them with
    (not used by the arithmetic; it puts the calibration in the tables' cache key)."""

    max_sink_rate: float
    max_roll: float
    max_pitch: float
    min_ramp_clearance: float
    wave_off_margin: float = 0.0
    n_intervals: int = N_INTERVALS
    calibration: str = ""

    @classmethod
    def from_limits(cls, limits: Any, manoeuvre: Any = None) -> RiskSpec:
        """The spec of ``limits`` and the wave-off ``manoeuvre``'s margin (``None``: 0)."""
        return cls(float(limits.max_sink_rate), float(limits.max_roll), float(limits.max_pitch),
                   float(limits.min_ramp_clearance),
                   0.0 if manoeuvre is None else float(manoeuvre.margin_m))

    def key_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


# ---------------------------------------------------------------------------- risk tables
def _shift(a: np.ndarray) -> np.ndarray:
    """``a`` shifted one sample right along the last axis (the first column repeated)."""
    return np.concatenate([a[:, :1], a[:, :-1]], axis=1)


def _margins(d: np.ndarray, z: np.ndarray, vz: np.ndarray, roll: np.ndarray, pitch: np.ndarray,
             prate: np.ndarray, approach: Any, risk: RiskSpec) -> np.ndarray:
    """``(5, ...)``: how far a touchdown at each sample exceeds each contact limit (sink rate,
    +-roll, +-pitch; > 0: unsafe), by the solver's formulas."""
    sink = touchdown_sink(approach.sink_rate, vz, approach.closure_speed * d, pitch, prate)
    return np.stack([sink - risk.max_sink_rate, roll - risk.max_roll,
                     -roll - risk.max_roll, pitch - risk.max_pitch, -pitch - risk.max_pitch])


def _pieces(a: np.ndarray, b: np.ndarray, m_a: np.ndarray, m_b: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Within a cell ``[a, b)`` whose limit margins are ``m_a`` at ``a`` and ``m_b`` at ``b``
    (``(5, ...)``, linear in between), the unsafe widths at its lower and upper end (the whole
    width at the lower end when it is unsafe throughout). Computed only where a margin is
    positive at an end (elsewhere both widths are 0)."""
    w_lo = np.zeros(a.shape)
    w_hi = np.zeros(a.shape)
    sel = ((m_a > 0) | (m_b > 0)).any(axis=0)
    if not sel.any():
        return w_lo, w_hi
    ma, mb = m_a[:, sel], m_b[:, sel]
    width = b[sel] - a[sel]
    pa, pb = ma > 0, mb > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        low = np.where(pa & ~pb, width * ma / (ma - mb), 0.0)
        up = np.where(pb & ~pa, width * mb / (mb - ma), 0.0)
    lo_w, hi_w = low.max(axis=0), up.max(axis=0)
    whole = (pa & pb).any(axis=0) | (lo_w + hi_w >= width)
    w_lo[sel] = np.where(whole, width, lo_w)
    w_hi[sel] = np.where(whole, 0.0, hi_w)
    return w_lo, w_hi


def _runs(lo: np.ndarray, hi: np.ndarray, flag: np.ndarray, k: int
          ) -> tuple[np.ndarray, np.ndarray]:
    """The union of the flagged cells (rows of cells ordered by decreasing ``x``, contiguous) as
    at most ``k`` intervals per row; runs beyond the ``k``-th are merged into it (their gaps
    counted in: an over-statement). Empty slots are ``[0, 0)``."""
    R, C = flag.shape
    nonempty = hi > lo
    # empty cells take the flag of the last non-empty cell before them (zero width: no measure)
    idx = np.where(nonempty, np.arange(C)[None, :], -1)
    last = np.maximum.accumulate(idx, axis=1)
    eff = np.where(last >= 0, np.take_along_axis(flag & nonempty, np.maximum(last, 0), axis=1),
                   False)
    start = eff & ~np.concatenate([np.zeros((R, 1), bool), eff[:, :-1]], axis=1)
    run = np.minimum(np.cumsum(start, axis=1) - 1, k - 1)
    out_lo = np.zeros((R, k))
    out_hi = np.zeros((R, k))
    use = eff & nonempty
    for r in range(k):
        m = use & (run == r)
        any_ = m.any(axis=1)
        out_lo[:, r] = np.where(any_, np.where(m, lo, np.inf).min(axis=1), 0.0)
        out_hi[:, r] = np.where(any_, np.where(m, hi, -np.inf).max(axis=1), 0.0)
    return out_lo, out_hi


def risk_tables(dd: np.ndarray, rows: Sequence[np.ndarray], td: Any, wave_off_td: Any,
                allowed: np.ndarray, spec: Any, risk: RiskSpec) -> dict[str, np.ndarray]:
    """The unsafe set and the wave-off threshold of forecast rows (module docstring, part 2).

    ``dd`` ``(R, W)`` (or one row ``(W,)``): the touchdown solve's times relative to the nominal
    touchdown; ``rows``: the five forecast deck quantities there; ``td``/``wave_off_td``: the
    touchdown batches of the nominal glideslope and of a wave-off called now on those rows;
    ``allowed`` ``(R,)``: whether a wave-off can be called. Returns ``unsafe_lo``, ``unsafe_hi``
    ``(R, N_INTERVALS)`` and ``wave_off_x`` ``(R,)`` (float64; ``-inf`` where no wave-off can be
    called, ``+inf`` for an unbounded interval). Every row is computed by the same arithmetic
    whatever ``R`` (live mode asks for one)."""
    d = np.atleast_2d(np.asarray(dd, dtype=np.float64))
    z, vz, roll, pitch, prate = (np.broadcast_to(np.atleast_2d(np.asarray(a, np.float64)),
                                                 d.shape) for a in rows)
    R, W = d.shape
    ap = spec.approach
    d_r = spec.geometry.ramp_dx / ap.closure_speed
    g0 = touchdown_gap(-ap.sink_rate * d, z, ap.closure_speed * d, pitch)
    on = (d >= d_r - 1e-12) & (d <= spec.late_s + 1e-9)
    m_prev = np.concatenate([np.full((R, 1), np.inf),
                             np.minimum.accumulate(np.where(on, g0, np.inf), axis=1)[:, :-1]],
                            axis=1)
    # the first contact is at sample i for x in [g0_i, m_prev_i) (m_prev: the least gap before)
    x_rs = np.reshape(np.asarray(td.ramp_clearance, np.float64), (R,)) - risk.min_ramp_clearance
    cap = np.where(np.isnan(x_rs), np.inf, x_rs)
    lo = g0
    hi = np.where(on & (g0 < m_prev), np.minimum(m_prev, cap[:, None]), g0)
    g_prev = _shift(g0)
    denom = g_prev - g0
    lin = (denom > 0) & (np.arange(W)[None, :] > 0)  # interpolated between i - 1 and i
    # the limit margins at each sample, taken as linear between samples (module docstring)
    marg = _margins(d, z, vz, roll, pitch, prate, ap, risk)  # (5, R, W)
    marg_prev = np.concatenate([marg[..., :1], marg[..., :-1]], axis=-1)
    safe_denom = np.where(lin, denom, 1.0)
    # beyond g_prev the solver's fraction is clipped to 0 (or is 1 without a bracket)
    c_lo = np.where(lin, np.maximum(lo, g_prev), lo)
    c_flag = (np.where(lin, marg_prev, marg) > 0).any(axis=0)
    l_hi = np.where(lin, np.minimum(hi, g_prev), lo)  # the interpolated part [lo, l_hi)
    f_hi = np.clip((g_prev - l_hi) / safe_denom, 0.0, 1.0)  # the fraction at l_hi
    m_hi = marg_prev + f_hi * (marg - marg_prev)
    w_lo, w_hi = _pieces(lo, l_hi, marg, m_hi)
    one = np.ones((R, W), dtype=bool)
    # per sample, in order of decreasing x: the clipped part, the upper unsafe piece of the
    # interpolated part, its safe middle, its lower unsafe piece
    cells_lo = np.stack([c_lo, l_hi - w_hi, lo + w_lo, lo], axis=-1).reshape(R, -1)
    cells_hi = np.stack([hi, l_hi, l_hi - w_hi, lo + w_lo], axis=-1).reshape(R, -1)
    cells_flag = np.stack([c_flag, one, ~one, one], axis=-1).reshape(R, -1)
    # the ramp strike first (the highest x)
    lo_all = np.concatenate([cap[:, None], cells_lo], axis=1)
    hi_all = np.concatenate([np.where(np.isfinite(cap), np.inf, cap)[:, None], cells_hi], axis=1)
    flag_all = np.concatenate([np.isfinite(cap)[:, None], cells_flag], axis=1)
    k = int(risk.n_intervals)
    # rows without an unsafe contact cell: the ramp strike alone (the common case, no runs)
    u_lo = np.zeros((R, k))
    u_hi = np.zeros((R, k))
    rs = np.isfinite(cap)
    u_lo[:, 0] = np.where(rs, cap, 0.0)
    u_hi[:, 0] = np.where(rs, np.inf, 0.0)
    busy = (cells_flag & (cells_hi > cells_lo)).any(axis=1)
    if busy.any():
        u_lo[busy], u_hi[busy] = _runs(lo_all[busy], hi_all[busy], flag_all[busy], k)
    wo_min = np.reshape(np.asarray(wave_off_td.min_clearance, np.float64), (R,))
    wo_ramp = np.reshape(np.asarray(wave_off_td.ramp_clearance, np.float64), (R,))
    wo_x = np.fmin(wo_min - risk.wave_off_margin, wo_ramp - risk.min_ramp_clearance)
    ok = np.reshape(np.asarray(allowed), (R,))
    return {"unsafe_lo": u_lo, "unsafe_hi": u_hi, "wave_off_x": np.where(ok, wo_x, -np.inf)}


# ---------------------------------------------------------------------------- error model
def calibration_leads(spec: Any) -> np.ndarray:
    """The leads [s] the env calibrates: the decision steps' nominal-touchdown leads
    ``max(time_to_go, 0)`` and the layout's ``lead_times_s`` (sorted, unique)."""
    steps = np.maximum(np.asarray(spec.ttg, dtype=np.float64), 0.0)
    return np.unique(np.concatenate([steps, np.asarray(spec.lead_times_s, dtype=np.float64)]))


def _signed_rows(cal: ConformalCalibration, leads: np.ndarray) -> np.ndarray:
    """The signed quantile table's rows at ``leads`` (quantile averaging between calibrated
    leads, as :meth:`~predictor.conformal.ConformalCalibration.cdf` reads them)."""
    lt = cal.check_leads(leads)
    cl, table = cal.lead_times_s, cal.signed_quantiles
    if cl.size == 1:
        return np.repeat(table, lt.size, axis=0)
    j = np.clip(np.searchsorted(cl, lt, side="right"), 1, cl.size - 1)
    w = np.clip((lt - cl[j - 1]) / (cl[j] - cl[j - 1]), 0.0, 1.0)[:, None]
    return table[j - 1] * (1.0 - w) + table[j] * w


class DeckErrorModel:
    """The deck-height forecast error at each decision step and field lead (module docstring).

    ``calibration``: a :class:`~predictor.conformal.ConformalCalibration` of the env's forecast
    (``None``: the exact forecast of the oracle). ``spec``: the env's
    :class:`~deck_env.forecasts.ForecastSpec`; ``coverage``: of the observed half-widths.
    Attributes: ``halfwidth_steps`` ``(J,)`` and ``halfwidth_leads`` ``(L,)``, in units of the
    window spread; ``fingerprint`` (of the calibration; ``"exact"`` for the oracle).
    """

    def __init__(self, calibration: ConformalCalibration | None, spec: Any,
                 coverage: float) -> None:
        self.calibration = calibration
        self.coverage = check_coverage(coverage)
        steps = np.maximum(np.asarray(spec.ttg, dtype=np.float64), 0.0)
        leads = np.asarray(spec.lead_times_s, dtype=np.float64)
        if calibration is None:
            self.fingerprint = "exact"
            self.halfwidth_steps = np.zeros(steps.size)
            self.halfwidth_leads = np.zeros(leads.size)
            self._rows = None
            self._lists = None
            return
        self.fingerprint = calibration.fingerprint()
        self.halfwidth_steps = calibration.halfwidth(steps, self.coverage)
        self.halfwidth_leads = (calibration.halfwidth(leads, self.coverage) if leads.size
                                else np.zeros(0))
        self._rows = _signed_rows(calibration, steps)
        self._levels = calibration.levels
        self._n = calibration.n_residuals
        self._lists = [r.tolist() for r in self._rows]  # for bisect, one step at a time
        self._level_list = self._levels.tolist()

    @property
    def exact(self) -> bool:
        return self.calibration is None

    def scale(self, window: np.ndarray) -> float:
        """The spread ``s`` the scaled error is multiplied by for a forecast made from
        ``window`` (the deck height over the predictor's window); 1 for an exact forecast."""
        if self.calibration is None:
            return 1.0
        return self.calibration.scale_for(window)

    def cdf(self, j: int, z: np.ndarray) -> np.ndarray:
        """``P(error / s <= z)`` at decision step ``j`` (the calibration's CDF rule; a step at 0
        for an exact forecast); exactly 0 at ``-inf`` and 1 at ``+inf``."""
        z = np.asarray(z, dtype=np.float64)
        if self._rows is None:
            return (z >= 0.0).astype(np.float64)
        n = self._n
        f = (n * np.interp(z, self._rows[j], self._levels) + 0.5) / (n + 1)
        return np.where(z == np.inf, 1.0, np.where(z == -np.inf, 0.0, f))

    def cdf_scalar(self, j: int, z: float) -> float:
        """:meth:`cdf` for one Python float (what each step needs; no numpy call)."""
        if z == math.inf:
            return 1.0
        if z == -math.inf:
            return 0.0
        if self._lists is None:
            return 1.0 if z >= 0.0 else 0.0
        row = self._lists[j]
        i = bisect.bisect_right(row, z)
        if i == 0:
            g = 0.0
        elif i >= len(row):
            g = 1.0
        else:
            x0, x1 = row[i - 1], row[i]
            g0, g1 = self._level_list[i - 1], self._level_list[i]
            g = g0 + min(max((z - x0) / (x1 - x0), 0.0), 1.0) * (g1 - g0)
        return (self._n * g + 0.5) / (self._n + 1)

    def probabilities(self, j: int, s: float, delta: float, lo: np.ndarray, hi: np.ndarray,
                      wave_off_x: float) -> tuple[float, float]:
        """``(p_unsafe, p_wave_off_contact)`` at decision step ``j`` for a window spread ``s``
        and a hook ``delta`` [m] above its glideslope (module docstring, part 3)."""
        f = self.cdf_scalar
        p = 0.0
        for a, b in zip(lo.tolist(), hi.tolist(), strict=True):
            if b > a:
                p += f(j, (b + delta) / s) - f(j, (a + delta) / s)
        p_wave_off = 1.0 - f(j, (float(wave_off_x) + delta) / s)
        return min(max(p, 0.0), 1.0), p_wave_off


# ---------------------------------------------------------------------------- calibration
def window_ends(grid: Any, every: int) -> np.ndarray:
    """The last record sample the predictors have seen at each decision time of the tables
    (the latest scheduled fit or update: :class:`~deck_env.forecasts.DeckTracker`)."""
    ks = grid.ks
    ku = np.maximum(ks - ks % max(1, int(every)), grid.k_first)
    return np.asarray(grid.last_sample(ku), dtype=np.int64)


def window_spreads(deck_z: np.ndarray, ends: np.ndarray, n_window: int,
                   model: DeckErrorModel | None = None) -> np.ndarray:
    """Per decision time, the spread of the deck height over the predictor's window ending at
    ``ends``: the raw population standard deviation (``model=None``, what the calibration
    scales residuals by) or the model's floored scale ``s``."""
    out = np.empty(ends.size)
    for i, e in enumerate(ends):
        w = deck_z[max(0, int(e) - n_window + 1): int(e) + 1]
        out[i] = window_spread(w) if model is None else model.scale(w)
    return out


def residual_set(record: Any, tables: Any, deck_z: np.ndarray, spec: Any, grid: Any,
                 n_window: int, base: dict[str, Any], index: int = 0,
                 seen_z: np.ndarray | None = None) -> ResidualSet:
    """The residuals ``truth - forecast`` of the env's deck-height forecast on one record at the
    calibration leads (:func:`calibration_leads`), at every decision time whose longest lead is
    still inside the record. ``tables``: the record's forecast tables; ``deck_z``: the true deck
    height at the target on the record's samples; ``seen_z``: the deck height the predictor saw
    there (the measured one, :mod:`deck_env.motion.sensor`; default ``deck_z``), whose window
    spreads and means scale the residuals."""
    leads = calibration_leads(spec)
    steps = np.maximum(np.asarray(spec.ttg, dtype=np.float64), 0.0)
    field = [float(x) for x in spec.lead_times_s]
    cols = []
    for lead in leads:
        if float(lead) in field:
            cols.append(np.asarray(tables.fc_lead[:, field.index(float(lead))], np.float64))
        else:
            j = int(np.flatnonzero(steps == lead)[0])
            cols.append(np.asarray(tables.fc_td[:, j, 0], np.float64))
    pred = np.stack(cols, axis=1)
    t = grid.time(grid.ks)
    ok = t + leads[-1] <= record.time[-1]
    if not ok.any():
        raise ValueError("record too short to calibrate the forecast at its longest lead")
    truth = np.interp(t[ok, None] + leads[None, :], record.time, deck_z)
    ends = window_ends(grid, spec.update_every)[ok]
    seen = deck_z if seen_z is None else seen_z
    spreads = window_spreads(seen, ends, n_window)
    means = np.array([float(np.mean(seen[max(0, e - n_window + 1): e + 1])) for e in ends])
    return ResidualSet(lead_times_s=leads, predictions=pred[ok], truth=truth, spreads=spreads,
                       window_means=means, series_index=np.full(int(ok.sum()), index),
                       origins=ends, window_s=n_window / grid.fs,
                       step_s=spec.decision_dt * spec.update_every, fs=(float(grid.fs),),
                       base=base)


def pool_residuals(sets: list[ResidualSet]) -> ResidualSet:
    """Residual sets of several records as one (the first one's settings)."""
    first = sets[0]
    if len(sets) == 1:
        return first
    cat = {f: np.concatenate([getattr(s, f) for s in sets])
           for f in ("predictions", "truth", "spreads", "window_means", "series_index",
                     "origins")}
    return dataclasses.replace(first, fs=tuple(sorted({f for s in sets for f in s.fs})), **cat)
