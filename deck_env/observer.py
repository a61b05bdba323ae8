"""Observations of DeckLanding, assembled from a scenario, the approach flown and its position.

:class:`TableObserver` reads the scenario's precomputed observation blocks (cached mode: an
approach's observations are assembled from them once, when it starts, and each step hands out a
copy of its row). :class:`LiveObserver` forecasts at each step instead
(``forecast_mode="live"``) with the same arithmetic as the tables, from the same measured record
(``scenario.measured``: the ship's sensor, :mod:`deck_env.motion.sensor`). Both return the
flat, scaled float32 observation of :class:`deck_env.observation.ObservationLayout`, and both
add what the
approach itself contributes (:class:`ApproachView`): the aircraft's current glidepath deviation
and rate, and, once the hook has passed the ramp, the realised hook-to-ramp clearance (it is in
the past). With ``forecast_intervals=True`` both add the interval half-widths (precomputed per
decision time) and the two risk probabilities, evaluated at each step from the risk arrays, the
window's spread and the approach's glidepath deviation
(:meth:`deck_env.forecasts.DeckErrorModel.probabilities`: one small interpolation per step).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from deck_env.flight import ApproachFlight
from deck_env.forecasts import ForecastSpec, LiveForecaster, PredictorForecasts
from deck_env.observation import ObservationLayout
from deck_env.scenario import Scenario

__all__ = ["ApproachView", "LiveObserver", "TableObserver"]


@dataclasses.dataclass(frozen=True)
class ApproachView:
    """What one approach adds to the observation, scaled: ``aircraft (J, 2)`` (glidepath
    deviation and rate at each decision step) and ``clearance`` (the realised hook-to-ramp
    clearance); ``deviation (J,)``: the glidepath deviation in metres (for the risk fields)."""

    aircraft: np.ndarray
    clearance: np.float32
    deviation: np.ndarray | None = None


class TableObserver:
    """Observations from the scenario's tables (cached mode)."""

    def __init__(self, layout: ObservationLayout, spec: ForecastSpec,
                 intervals: bool = False) -> None:
        self.layout = layout
        self.ttg = spec.ttg
        self.intervals = bool(intervals)
        if self.intervals:
            self._p_block = layout.block("p_unsafe", "p_wave_off_contact")
        block = layout.block("time_to_go", "approaches_used")
        n_used = int(round(layout.high[layout.slices["approaches_used"]][0])) + 1
        jj, uu = np.meshgrid(np.asarray(self.ttg, dtype=np.float64),
                             np.arange(n_used, dtype=float), indexing="ij")
        #: scaled (time_to_go, approaches_used) for every decision step and count
        self._heads = layout.scale_clip(np.stack([jj, uu], axis=-1), block)
        self._aircraft = layout.block("glidepath_dev", "glidepath_dev_rate")
        self._clearance = layout.slices["pred_ramp_clearance"]
        self._i_clearance = self._clearance.start
        #: per decision step, whether the hook has passed the ramp
        self._ramp_passed = spec.ramp_passed()
        #: the current approach's observations, every step (:meth:`_approach_rows`), and
        #: what they were assembled for
        self._rows: np.ndarray | None = None
        self._rows_for: tuple[object, int, int, object] | None = None

    def head(self, j: int, used: int) -> np.ndarray:
        """The scaled ``time_to_go`` and ``approaches_used`` fields."""
        return self._heads[j, used]

    def view(self, flight: ApproachFlight) -> ApproachView:
        """The approach's own observation fields, for every decision step."""
        d = -np.asarray(self.ttg, dtype=np.float64)
        dev = np.interp(d, flight.d, flight.deviation)
        pair = np.empty((d.shape[0], 2))  # (deviation, rate) per step
        pair[:, 0] = dev
        pair[:, 1] = np.interp(d, flight.d, flight.deviation_rate)
        clr = float(flight.touchdown.ramp_clearance[0])
        return ApproachView(
            aircraft=self.layout.scale_clip(pair, self._aircraft),
            clearance=self.layout.scale_clip(np.array([clr]), self._clearance)[0],
            deviation=dev,
        )

    def start(self, scenario: Scenario) -> None:
        """Called when an episode starts on ``scenario`` (after a reset)."""

    def _risk(self, scenario: Scenario, i: int, j: int, view: ApproachView, lo: np.ndarray,
              hi: np.ndarray, wave_off_x: float) -> tuple[np.ndarray, ...]:
        """The interval and probability blocks (scaled) at table row ``i``, step ``j``."""
        t = scenario.observed
        p = scenario.error_model.probabilities(j, float(scenario.error_scale[i]),
                                               float(view.deviation[j]), lo, hi, wave_off_x)
        return (t.fc_z_lead_halfwidth[i], t.fc_td_z_halfwidth[i, j],
                self.layout.scale_clip(np.array(p), self._p_block))

    def _finish(self, obs: np.ndarray, j: int, view: ApproachView) -> np.ndarray:
        if self._ramp_passed[j]:
            obs[self._i_clearance] = view.clearance
        return obs

    def observe(self, scenario: Scenario, k_start: int, j: int, used: int,
                view: ApproachView) -> np.ndarray:
        """The observation at decision step ``j`` of the approach starting at ``k_start`` (a
        new array: the caller may keep it). Every step's table part is assembled once per
        approach and count (:meth:`_approach_rows`); the risk fields are evaluated per step."""
        key = self._rows_for
        if (key is None or key[0] is not view or key[1] != k_start or key[2] != used
                or key[3] is not scenario):
            self._rows = self._approach_rows(scenario, k_start, used, view)
            self._rows_for = (view, k_start, used, scenario)
        if self.intervals:
            i = k_start + j - scenario.grid.k_first
            f = scenario.forecasts
            return np.concatenate((self._rows[j], *self._risk(
                scenario, i, j, view, f.unsafe_lo[i, j], f.unsafe_hi[i, j], f.wave_off_x[i, j])))
        return self._rows[j].copy()

    def _approach_rows(self, scenario: Scenario, k_start: int, used: int,
                       view: ApproachView) -> np.ndarray:
        """``(J, n)``: the observations of every decision step ``j`` of the approach starting
        at ``k_start`` with ``used`` approaches used, without the risk fields: step ``j`` reads
        table row ``k_start + j - k_first`` (and, in the per-step tables, its step ``j``)."""
        t = scenario.observed
        i0 = k_start - scenario.grid.k_first
        rows = slice(i0, i0 + len(self._ramp_passed))
        parts = (self._heads[:, used], t.current[rows], view.aircraft, _diagonal(t.fc_td[rows]),
                 t.fc_lead[rows], _diagonal(t.pred[rows]), _diagonal(t.wave_off[rows]),
                 t.fit_rmse[rows])
        obs = np.concatenate(parts, axis=-1)
        obs[self._ramp_passed, self._i_clearance] = view.clearance  # the realised clearance
        return obs


def _diagonal(a: np.ndarray) -> np.ndarray:
    """``(J, c)`` of a ``(J, J, c)`` block: row ``j`` is ``a[j, j]`` (a view)."""
    return np.diagonal(a, axis1=0, axis2=1).T


class LiveObserver(TableObserver):
    """Observations forecast step by step by the source's predictor (live mode): the same rows
    and scaling as the scenario's tables, so they equal cached observations."""

    def __init__(self, layout: ObservationLayout, spec: ForecastSpec,
                 source: PredictorForecasts) -> None:
        super().__init__(layout, spec, intervals=getattr(spec, "risk", None) is not None)
        self.spec, self.source = spec, source
        self.forecaster: LiveForecaster | None = None
        lay = layout
        self._blocks = (lay.block("fc_td_z", "fc_td_pitch"), lay.slices["fc_z_lead"],
                        lay.block("pred_sink_rate", "pred_pitch"),
                        lay.slices["pred_wave_off_clearance"], lay.slices["fit_rmse"])
        #: the forecast fields, adjacent in the layout: scaled together (elementwise, so the
        #: same numbers as block by block)
        self._forecast = lay.block("fc_td_z", "fit_rmse")
        b = self._blocks
        assert [x.stop for x in b[:-1]] == [x.start for x in b[1:]], lay

    def start(self, scenario: Scenario) -> None:
        f = self.forecaster
        if f is None or f.record is not scenario.measured:  # the predictor sees the sensor
            self.forecaster = LiveForecaster(scenario.measured, self.source, self.spec,
                                             scenario.grid)

    def observe(self, scenario: Scenario, k_start: int, j: int, used: int,
                view: ApproachView) -> np.ndarray:
        assert self.forecaster is not None, "start() first"
        row = self.forecaster.row(k_start + j, j)
        pred = row.pred[0].astype(np.float64)
        if self._ramp_passed[j]:  # NaN in the row; the approach's own value is patched in
            pred[2] = 0.0
        i = k_start + j - scenario.grid.k_first
        lay = self.layout
        forecast = np.concatenate((row.fc_td[0], row.fc_lead, pred, row.wave_off[0:1],
                                   row.fit_rmse.reshape(1)))
        parts = (self.head(j, used), scenario.observed.current[i], view.aircraft[j],
                 lay.scale_clip(forecast, self._forecast))
        if self.intervals:
            parts += self._risk(scenario, i, j, view, row.unsafe_lo[0], row.unsafe_hi[0],
                                row.wave_off_x[0])
        return self._finish(np.concatenate(parts), j, view)
