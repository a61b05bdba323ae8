"""One :class:`Scenario` per record: everything an episode on that record looks up, built once.

:func:`build_scenario` derives, from a motion record, the env's physics and the forecast source:

- the decision grid (:func:`deck_env.forecasts.make_grid`: the record's decision times and the
  valid approach starts);
- the true deck at the touchdown target (z, vz, roll, pitch, pitch rate);
- the true touchdown and outcome code of the approach starting at every valid start, if flown
  to touchdown (:func:`deck_env.touchdown.solve_on_samples` and ``classify``);
- the current deck state at every decision time, as measured (interpolated between samples);
- the forecast tables (cached mode) of the predictor run on the measured record: computed or
  loaded from the disk cache, the predicted ramp clearance filled where the ramp was already
  passed (then it is in the past: the realised clearance of that approach, true), and scaled
  into observation blocks;
- with an error model (``forecast_intervals=True``, :mod:`deck_env.forecasts.uncertainty`): the
  spread ``s`` of the measured deck height over the predictor's window at each decision time,
  the half-widths of the calibrated intervals (both modes) and the risk arrays (cached mode;
  ``spec`` then carries a :class:`~deck_env.forecasts.RiskSpec`).

Truth and measurement: ``record`` is the ship's true motion and ``measured`` the same record as
the ship's motion reference unit measures it (:mod:`deck_env.motion.sensor`; the same object
when the env's ``sensor_noise`` is off). Truth decides what happens: ``deck``, the touchdown
solve (``truth``, ``codes``), the realised clearance and everything the oracle reads. The
measurement is what is seen: ``current`` (the observation's deck state now), the forecast tables
(the predictors fit and update on the measured channels, so the cache key follows the measured
record's content), the fit RMSE and the window spreads. The ``"oracle"`` source's forecast is
the true future (evaluation only), so its tables come from ``record``.

A scenario is frozen and its arrays are read-only, so benchmarks and tests can use the env's
scenarios (``env.unwrapped.scenario(i)``) without touching its state. ``reset`` only picks a
record and an approach start.

The data a scenario is made of is prepared here too, not in the env: :class:`ScenarioBuilder`
(one per env) holds the forecast source with its shrinkage weights (fitted on the train split),
measures records and builds the scenarios; :class:`DeckScenarioBuilder` (the fixed-wing env's)
adds the interval calibration on the validation split (:meth:`DeckScenarioBuilder.error_model`).
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import numpy as np

from deck_env.approach import ApproachModel, LandingGeometry, LandingLimits
from deck_env.forecasts import (
    DecisionGrid,
    DeckErrorModel,
    ForecastCache,
    ForecastCalibrator,
    ForecastSource,
    ForecastSpec,
    ForecastTables,
    make_grid,
    tables_for_record,
    true_deck,
)
from deck_env.forecasts.shrinkage import Shrinkage
from deck_env.forecasts.uncertainty import window_ends, window_spreads
from deck_env.motion.record import MotionRecord
from deck_env.motion.sensor import measure
from deck_env.observation import ObservationLayout
from deck_env.records import records_for_split
from deck_env.touchdown import OUTCOMES, TouchdownBatch, classify, solve_on_samples

__all__ = ["DeckScenarioBuilder", "MEASURED_MEMO", "ObservedTables", "RecordScenario", "Scenario",
           "ScenarioBuilder", "build_scenario", "check_measured", "current_state",
           "forecast_record", "read_only"]

_log = logging.getLogger(__name__)
#: How many measured records a builder keeps in memory besides its scenarios' (train and
#: validation records are measured again when evicted: the result is the same).
MEASURED_MEMO = 32


@dataclasses.dataclass(frozen=True)
class ObservedTables:
    """The scenario's observation blocks, scaled as the layout says (float32): ``current
    (n_k, 4)``, ``fc_td (n_k, J, 4)``, ``fc_lead (n_k, L)``, ``pred (n_k, J, 5)``,
    ``wave_off (n_k, J, 1)``, ``fit_rmse (n_k, 1)``. All but ``current`` are ``None`` in live
    mode."""

    current: np.ndarray
    fc_td: np.ndarray | None = None
    fc_lead: np.ndarray | None = None
    pred: np.ndarray | None = None
    wave_off: np.ndarray | None = None
    fit_rmse: np.ndarray | None = None
    fc_z_lead_halfwidth: np.ndarray | None = None
    fc_td_z_halfwidth: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class RecordScenario:
    """What every env's scenario of one record has: ``index`` (the record's index in the env),
    ``record`` (the true motion) and its decision ``grid``, ``measured`` (the record as the
    ship's sensor measures it: what predictors and the observation see; ``record`` itself
    without sensor noise); the condition label and episode starts by time.
    :class:`Scenario` (the fixed-wing env's) and ``deck_env.rotorcraft.scenario.
    RotorcraftScenario`` extend it."""

    index: int
    record: MotionRecord
    grid: DecisionGrid
    measured: MotionRecord

    @functools.cached_property
    def condition(self) -> str:
        """The record's sea condition label ("" when it has none)."""
        return str(self.record.metadata.condition or "")

    def start_at(self, time_s: float) -> int:
        """The grid index of an episode (approach) starting at ``time_s``; ``ValueError``
        outside the valid starts."""
        g = self.grid
        k = int(round((float(time_s) - g.t0) / g.dt))
        if not g.first_start <= k <= g.last_start:
            raise ValueError(
                f"start_time={time_s} s is outside the valid approach starts "
                f"[{g.time(g.first_start):.1f}, {g.time(g.last_start):.1f}] s of record "
                f"{self.index}"
            )
        return k


@dataclasses.dataclass(frozen=True)
class Scenario(RecordScenario):
    """Everything an episode on one record looks up (see the module docstring).

    Attributes: ``index`` (the record's index in the env), ``record`` (truth), ``grid``,
    ``measured`` (the measured record), ``deck`` ``(5, n_samples)`` (the true deck),
    ``truth`` (a :class:`~deck_env.touchdown.TouchdownBatch` per approach start
    ``grid.first_start ... grid.last_start``, on the true deck), ``codes`` (their outcome
    codes), ``current`` ``(n_k, 4)`` (deck z, vz, roll, pitch at each decision time as
    measured, physical), ``forecasts`` (physical :class:`~deck_env.forecasts.ForecastTables`
    with the clearance filled; ``None`` in live mode) and ``observed``
    (:class:`ObservedTables`); with an error model, ``error_scale`` ``(n_k,)`` (the spread ``s``
    of the measured deck height over the predictor's window at each decision time, floored as
    the calibration says) and ``error_model``.
    """

    deck: np.ndarray
    truth: TouchdownBatch
    codes: np.ndarray
    current: np.ndarray
    forecasts: ForecastTables | None
    observed: ObservedTables
    error_scale: np.ndarray | None = None
    error_model: DeckErrorModel | None = None

    def start_offset(self, k_start: int) -> int:
        """Index into ``truth`` / ``codes`` of the approach starting at grid index ``k_start``."""
        return k_start - self.grid.first_start

    def outcome(self, k_start: int) -> str:
        """Outcome of the approach starting at ``k_start`` if flown to touchdown."""
        return OUTCOMES[int(self.codes[k_start - self.grid.first_start])]

    def touchdown_info(self, k_start: int, groove_time_s: float) -> dict[str, Any]:
        """The ``info["touchdown"]`` dictionary of the approach starting at ``k_start``."""
        t_nominal = float(self.grid.time(k_start)) + groove_time_s
        return self.truth.as_dict(k_start - self.grid.first_start, t_nominal)

    def realised_clearance(self, k_start: np.ndarray | int) -> np.ndarray | float:
        """The true hook-to-ramp clearance of approaches starting at ``k_start`` (0 outside the
        valid starts)."""
        g = self.grid
        k = np.asarray(k_start)
        valid = (k >= g.first_start) & (k <= g.last_start)
        out = np.zeros(k.shape)
        out[valid] = self.truth.ramp_clearance[k[valid] - g.first_start]
        return float(out) if out.ndim == 0 else out


def read_only(a: np.ndarray) -> np.ndarray:
    """``a`` as an array that cannot be written (a scenario's arrays are shared)."""
    a = np.asarray(a)
    a.flags.writeable = False
    return a


def _fill_clearance(grid: DecisionGrid, truth: TouchdownBatch,
                    tables: ForecastTables) -> ForecastTables:
    """Replace NaN predicted clearances (ramp already passed) by the realised ones."""
    pred = np.array(tables.pred, dtype=np.float64, copy=True)
    clr = pred[..., 2]
    nan = np.isnan(clr)
    if nan.any():
        kk, jj = np.nonzero(nan)
        start = grid.k_first + kk - jj
        valid = (start >= grid.first_start) & (start <= grid.last_start)
        vals = np.zeros(len(kk))
        vals[valid] = truth.ramp_clearance[start[valid] - grid.first_start]
        clr[kk, jj] = vals
    return dataclasses.replace(tables, pred=pred)


def current_state(channels: np.ndarray, grid: DecisionGrid, n_samples: int) -> np.ndarray:
    """``(n_k, c)``: the record's channels ``(c, n_samples)`` at each grid time (interpolated
    between samples); the fixed-wing env's current state is the deck's first four (z, vz,
    roll, pitch)."""
    f = np.clip((grid.time(grid.ks) - grid.t0) * grid.fs, 0, n_samples - 1)
    i0 = np.minimum(np.floor(f + 1e-9).astype(np.int64), n_samples - 2)
    w = np.clip(f - i0, 0.0, 1.0)
    return (channels[:, i0] * (1 - w) + channels[:, i0 + 1] * w).T


def check_measured(record: MotionRecord, measured: MotionRecord) -> None:
    """``ValueError`` unless ``measured`` can be the measurement of ``record`` (the same time
    vector and DOFs)."""
    if measured is record:
        return
    if measured.n_samples != record.n_samples or not np.array_equal(measured.time, record.time):
        raise ValueError("the measured record must have the true record's time vector")
    if measured.dofs != record.dofs:
        raise ValueError(f"the measured record has the DOFs {measured.dofs}, the true record "
                         f"{record.dofs}")


def forecast_record(record: MotionRecord, measured: MotionRecord,
                    source: ForecastSource) -> MotionRecord:
    """The record a source forecasts from: the measured one, except for a source whose
    forecast is the true future (``source.sees_truth``: the ``"oracle"``)."""
    return record if source.sees_truth else measured


def build_scenario(
    index: int,
    record: MotionRecord,
    *,
    spec: ForecastSpec,
    limits: LandingLimits,
    layout: ObservationLayout,
    source: ForecastSource,
    cache: ForecastCache | None = None,
    live: bool = False,
    progress: bool | None = None,
    grid: DecisionGrid | None = None,
    error_model: DeckErrorModel | None = None,
    measured: MotionRecord | None = None,
) -> Scenario:
    """Build the scenario of one record (see the module docstring).

    ``live=True`` leaves out the forecast tables (the env forecasts step by step).
    ``grid`` may be passed when already made (it must be ``make_grid(record, spec)``).
    ``error_model`` (with a ``spec`` carrying a risk spec) adds the interval and risk fields.
    ``measured``: the record as measured (:func:`deck_env.motion.sensor.measure`; the same time
    vector); ``None``: no sensor noise, the record itself.
    """
    approach: ApproachModel = spec.approach
    geometry: LandingGeometry = spec.geometry
    grid = grid or make_grid(record, spec)
    measured = record if measured is None else measured
    check_measured(record, measured)
    deck = true_deck(record, geometry)
    seen = deck if measured is record else true_deck(measured, geometry)
    starts = grid.starts
    truth = solve_on_samples(
        deck, grid.t0, grid.fs, grid.time(starts) + spec.groove_time_s, spec.groove_time_s,
        spec.late_s, approach, geometry.ramp_dx,
    )
    codes = classify(truth, limits)
    current = current_state(seen[:4], grid, record.n_samples)
    s = layout.slices
    observed = {"current": layout.scale_clip(current, layout.block("deck_z", "deck_pitch"))}
    forecasts = None
    scale = None
    if error_model is not None:
        if error_model.exact:
            scale = np.ones(grid.n_k)
        else:
            n_window = source.window_samples(spec, grid.fs)
            scale = window_spreads(seen[0], window_ends(grid, spec.update_every), n_window,
                                   error_model)
        observed.update(
            fc_z_lead_halfwidth=layout.scale_clip(
                scale[:, None] * error_model.halfwidth_leads[None, :],
                s["fc_z_lead_halfwidth"]),
            fc_td_z_halfwidth=layout.scale_clip(
                (scale[:, None] * error_model.halfwidth_steps[None, :])[..., None],
                s["fc_td_z_halfwidth"]),
        )
    if not live:
        tables = tables_for_record(forecast_record(record, measured, source), source, spec,
                                   grid, cache, progress)
        forecasts = _fill_clearance(grid, truth, tables)
        observed.update(
            fc_td=layout.scale_clip(forecasts.fc_td, layout.block("fc_td_z", "fc_td_pitch")),
            fc_lead=layout.scale_clip(forecasts.fc_lead, s["fc_z_lead"]),
            pred=layout.scale_clip(forecasts.pred, layout.block("pred_sink_rate", "pred_pitch")),
            wave_off=layout.scale_clip(forecasts.wave_off[..., None],
                                       s["pred_wave_off_clearance"]),
            fit_rmse=layout.scale_clip(forecasts.fit_rmse[:, None], s["fit_rmse"]),
        )
        forecasts = type(forecasts)(**{k: read_only(v) for k, v in forecasts.arrays().items()})
    return Scenario(
        index=int(index),
        record=record,
        grid=grid,
        measured=measured,
        deck=read_only(deck),
        truth=TouchdownBatch(**{f.name: read_only(getattr(truth, f.name))
                                for f in dataclasses.fields(truth)}),
        codes=read_only(codes),
        current=read_only(current),
        forecasts=forecasts,
        observed=ObservedTables(**{k: read_only(v) for k, v in observed.items()}),
        error_scale=None if scale is None else read_only(scale),
        error_model=error_model,
    )


class ScenarioBuilder:
    """Prepares the data an env's scenarios are made of and builds them (one per record): the
    forecast source with its shrinkage weights (fitted on the train split; their file in the
    cache directory even without ``use_cache``), the records as the ship's sensor measures them
    (:meth:`measured`), and each scenario by ``build`` (:func:`build_scenario`, or the
    rotorcraft's ``build_rotorcraft_scenario``) with ``kwargs`` (the env's ``layout``, ...).
    ``config``: the env's (:class:`deck_env.config.ReplayConfig`); ``spec``: its table spec;
    ``cache``: its forecast cache (``None``: ``use_cache=False``)."""

    def __init__(self, config: Any, spec: Any, cache: ForecastCache | None,
                 build: Any = None, **kwargs: Any) -> None:
        self.config, self.spec, self.cache = config, spec, cache
        self.live = config.forecast_mode == "live"
        self._build, self._kwargs = build, kwargs
        #: the motion reference unit's error (``sensor_noise``, resolved)
        self.sensor_noise = config.sensor()
        #: id(true record) -> (true record, measured record): the latest records measured
        self._measured: OrderedDict[int, tuple[MotionRecord, MotionRecord]] = OrderedDict()
        self._told_unshrunk = False
        #: the env's forecast source, with its shrinkage weights if it is shrunk
        self.source: ForecastSource = config.forecast_source().with_shrinkage(
            Shrinkage(lambda c: self.split_records("train", c), ForecastCache(config.cache_dir)))

    def measured(self, record: MotionRecord) -> MotionRecord:
        """``record`` (true motion) as the env's motion reference unit measures it (``record``
        itself when ``sensor_noise`` is off): :func:`deck_env.motion.sensor.measure` with the
        ``sensor_noise`` and ``sensor_seed`` settings; the latest :data:`MEASURED_MEMO` record
        objects are memoised, and a record is measured the same however often)."""
        memo = self._measured
        hit = memo.get(id(record))
        if hit is None or hit[0] is not record:
            hit = (record, measure(record, self.sensor_noise, self.config.sensor_seed))
            memo[id(record)] = hit
            while len(memo) > MEASURED_MEMO:
                memo.popitem(last=False)
        memo.move_to_end(id(record))
        return hit[1]

    def split_records(self, split: str, condition: str | None) -> list[MotionRecord]:
        """The ``"train"`` (shrinkage weights) or ``"validation"`` (interval calibration)
        split's records of a sea condition, as measured for the train split (the predictors are
        fitted on what the ship's sensor gives): the synthesised set's (for the validation
        split without a condition, those of every condition of the env), or those of a
        ``records={split: [...]}`` mapping (all of them when none has that condition, logged
        for the validation split); no train records for a plain list (logged once)."""
        cfg = self.config
        if cfg.records is None:
            conditions = (condition,) if condition else (
                () if split == "train" else tuple(cfg.conditions))
            found = records_for_split(None, split, conditions, cfg.hull, cfg.record_duration_s,
                                      sea=cfg.sea, cache=self.cache) if conditions else []
        elif not (isinstance(cfg.records, Mapping) and split in cfg.records):
            if not self._told_unshrunk:  # only "train": the config checks "validation"
                _log.info("the records have no train split: a shrunk predictor (%r) learns "
                          "its shrinkage weights online from each record (pass records="
                          "{'train': [...], ...} to fit them on train records)",
                          self.source.name)
                self._told_unshrunk = True
            found = []
        else:
            every = records_for_split(cfg.records, split)
            found = [r for r in every if r.metadata.condition == condition]
            if not found and split == "validation":
                _log.info("no validation record has condition %r: calibrating the forecast "
                          "intervals on all %d validation records", condition, len(every))
            found = found or every
        return [self.measured(r) for r in found] if split == "train" else found

    def build(self, index: int, record: MotionRecord, grid: DecisionGrid,
              measured: MotionRecord, **extra: Any) -> Any:
        """The scenario of record ``index`` (its decision ``grid`` made already; ``measured``:
        the record as measured, the env's :meth:`deck_env.replay.ReplayEnv.measured`)."""
        return self._build(index, record, **{
            "spec": self.spec, "source": self.source, "cache": self.cache, "live": self.live,
            "progress": self.config.progress, "grid": grid, "measured": measured,
            **self._kwargs, **extra})


class DeckScenarioBuilder(ScenarioBuilder):
    """The fixed-wing env's :class:`ScenarioBuilder`: :func:`build_scenario` with the env's
    ``limits`` and ``layout`` and, with ``forecast_intervals=True``, the calibrated error model
    of each record's condition (:meth:`error_model`, on the validation split)."""

    def __init__(self, config: Any, spec: ForecastSpec, cache: ForecastCache | None,
                 **kwargs: Any) -> None:
        super().__init__(config, spec, cache, build_scenario, **kwargs)
        self._calibrator = ForecastCalibrator(cache)
        self._error_models: dict[str | None, DeckErrorModel] = {}

    @property
    def plain_spec(self) -> ForecastSpec:
        """The forecast spec without the risk arrays (the calibration's tables)."""
        return dataclasses.replace(self.spec, risk=None)

    def error_model(self, condition: str | None) -> DeckErrorModel:
        """The error model behind the interval and risk fields for records of ``condition``:
        exact for a source whose forecast is (``source.exact``), else calibrated on the
        validation records of ``condition`` as measured (computed once, cached)."""
        model = self._error_models.get(condition)
        if model is None:
            cal = None
            if not self.source.exact:
                records = self.split_records("validation", condition)
                cal = self._calibrator.calibration(
                    self.source, self.plain_spec, condition, records,
                    [self.measured(r) for r in records], self.config.progress)
            model = DeckErrorModel(cal, self.spec, self.config.forecast_interval_coverage)
            self._error_models[condition] = model
        return model

    def build(self, index: int, record: MotionRecord, grid: DecisionGrid,
              measured: MotionRecord, **extra: Any) -> Scenario:
        if self.spec.risk is None:
            return super().build(index, record, grid, measured, **extra)
        model = self.error_model(record.metadata.condition)  # paired with the record's tables
        spec = dataclasses.replace(self.spec, risk=dataclasses.replace(
            self.spec.risk, calibration=model.fingerprint))
        return super().build(index, record, grid, measured, spec=spec, error_model=model,
                             **extra)
