"""One :class:`RotorcraftScenario` per record: everything a rotorcraft episode looks up, built once.

:func:`build_rotorcraft_scenario` derives, from a motion record:

- the decision grid (the shared :func:`deck_env.forecasts.make_grid` with the rotorcraft's
  :class:`~deck_env.rotorcraft.tables.RotorcraftSpec`);
- the true deck at the landing spot (z, vz, roll, pitch, pitch rate; ``deck_env.forecasts.
  true_deck``) and the current deck state at every decision time as measured (those and the
  roll rate; from ``measured``, the record as the ship's motion reference unit measures it,
  :mod:`deck_env.motion.sensor`);
- the land-now truth: the true contact and outcome code of a land-now call at every decision
  time (:func:`deck_env.rotorcraft.physics.solve_contact` on the record's samples), and when
  each outcome is known;
- the hover height of the record (:func:`record_hover_height`): fixed by ``hover_height_m``, or
  set by the sea, ``max(4.5 m, 2 sigma_z + hover_clearance_m)``, ``sigma_z`` the RMS of the
  *measured* deck height at the spot over the whole record (what the ship's sensor gives; the
  whole record: the sea state judged before the recovery, one hover per record;
  :func:`deck_env.rotorcraft.physics.sea_hover_height`), and the recovery's parameters with it
  (``model``; everything below is solved with it);
- the samples at which the deck is at or above the hovering aircraft (for the ``hover_contact``
  outcome: the deck rising to the hovering aircraft);
- the forecast tables (cached mode; :func:`deck_env.forecasts.tables_for_record`) of the
  predictor run on the measured record (the oracle's: the true future), scaled into observation
  blocks.

Truth decides what happens (``deck``, the land-now truth, ``above``, every contact the env
solves, the oracle); the measurement is what is seen (``current``, the forecasts, the fit
RMSE) and what the hover height is chosen from, as in :mod:`deck_env.scenario`.

A scenario is frozen and its arrays are read-only; ``reset`` only picks a record and a start.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from deck_env.approach import LandingGeometry
from deck_env.forecasts import (
    DecisionGrid,
    ForecastCache,
    ForecastSource,
    make_grid,
    tables_for_record,
    true_deck,
)
from deck_env.motion.record import MotionRecord
from deck_env.observation import ObservationLayout
from deck_env.rotorcraft.physics import (
    HOVER_CLEARANCE_M,
    HOVER_CONTACT,
    HOVER_FLOOR_M,
    NO_CONTACT,
    ContactBatch,
    RotorcraftLimits,
    RotorcraftModel,
    abort_path,
    classify,
    descent_path,
    resolution_time,
    sea_hover_height,
    solve_contact,
)
from deck_env.rotorcraft.tables import RotorcraftSpec, RotorcraftTables
from deck_env.scenario import (
    RecordScenario,
    check_measured,
    current_state,
    forecast_record,
    read_only,
)
from deck_env.touchdown import sample_rows

__all__ = ["RotorcraftObserved", "RotorcraftScenario", "build_rotorcraft_scenario",
           "record_hover_height"]

#: Rows per chunk of the land-now truth solve.
_CHUNK = 512


@dataclasses.dataclass(frozen=True)
class RotorcraftObserved:
    """The scenario's observation blocks, scaled as the layout says (float32): ``current (n_k,
    6)``, ``fc_lead (n_k, 4 L)``, ``pred (n_k, J, 6)``, ``abort (n_k, J, 1)``, ``quiescent
    (n_k, 2)``, ``fit_rmse (n_k, 1)``; all but ``current`` are ``None`` in live mode."""

    current: np.ndarray
    fc_lead: np.ndarray | None = None
    pred: np.ndarray | None = None
    abort: np.ndarray | None = None
    quiescent: np.ndarray | None = None
    fit_rmse: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class RotorcraftScenario(RecordScenario):
    """Everything a rotorcraft episode on one record looks up (module docstring).

    Attributes besides ``index``, ``record`` (truth), ``grid``, ``measured``: ``deck``
    ``(5, n_samples)`` (true z, vz, roll, pitch, pitch rate at the spot), ``current``
    ``(n_k, 6)`` (z, vz, roll, pitch, roll rate, pitch rate at each decision time as measured,
    physical), ``true_z`` ``(n_k,)`` (the true deck height at the spot at each decision time:
    the aircraft's height while it is on the deck), ``land`` (a
    :class:`~deck_env.rotorcraft.physics.ContactBatch` of a land-now call at each decision
    time, ``d`` from the call), ``land_codes`` (their outcome codes; ``NO_CONTACT`` where the
    row does not fit in the record), ``land_resolved`` (when each outcome is known, s after the
    call), ``above`` (cumulative count of samples at which the deck is at or above the hover
    height), ``model`` (the recovery's parameters on this record: its ``hover_height_m`` is
    the record's, :func:`record_hover_height`), ``forecasts`` (physical
    :class:`~deck_env.rotorcraft.tables.RotorcraftTables`; ``None`` in live mode) and
    ``observed`` (:class:`RotorcraftObserved`).
    """

    deck: np.ndarray
    current: np.ndarray
    true_z: np.ndarray
    land: ContactBatch
    land_codes: np.ndarray
    land_resolved: np.ndarray
    above: np.ndarray
    model: RotorcraftModel
    forecasts: RotorcraftTables | None
    observed: RotorcraftObserved

    @property
    def hover_height_m(self) -> float:
        """The record's hover height [m above the spot's mean]."""
        return float(self.model.hover_height_m)

    def row_index(self, k: int) -> int:
        """Index into the per-decision-time arrays of grid index ``k``."""
        return int(k) - self.grid.k_first

    def sample_index(self, t: float) -> int:
        """The last record sample at or before record time ``t``."""
        return int(math.floor((t - self.grid.t0) * self.grid.fs + 1e-6))

    def deck_row(self, t_ref: float, t_from: float, t_to: float
                 ) -> tuple[np.ndarray, tuple[np.ndarray, ...]] | None:
        """``(d, (z, vz, roll, pitch))`` of the record's samples from the last one at or before
        ``t_from`` to the first at or after ``t_to``, ``d`` relative to ``t_ref``; ``None``
        when that runs past the record's end."""
        g = self.grid
        i0 = max(self.sample_index(t_from), 0)
        i1 = int(math.ceil((t_to - g.t0) * g.fs - 1e-6))
        n = self.deck.shape[1]
        if i1 >= n:
            return None
        i1 = max(i1, i0 + 1)
        d = g.t0 + np.arange(i0, i1 + 1) / g.fs - t_ref
        return d, tuple(self.deck[c, i0:i1 + 1] for c in range(4))

    def deck_above(self, t_from: float, t_to: float) -> bool:
        """Whether the deck is at or above the hover height at any sample from the last one
        before ``t_from`` to the first after ``t_to`` (a cheap test before the exact solve)."""
        n = self.deck.shape[1]
        g = self.grid
        i0 = min(max(self.sample_index(t_from), 0), n - 1)
        i1 = min(max(int(math.ceil((t_to - g.t0) * g.fs - 1e-6)), i0), n - 1)
        return bool(self.above[i1 + 1] - self.above[i0] > 0)


def land_now_truth(deck: np.ndarray, grid: DecisionGrid, model: RotorcraftModel,
                   limits: RotorcraftLimits) -> tuple[ContactBatch, np.ndarray, np.ndarray]:
    """The true contact, code and resolution time of a land-now call at every grid time of the
    tables (``NO_CONTACT`` where the row runs past the record), solved on the record's samples
    in chunks. ``ValueError`` if a call that fits finds no contact before the descent's floor."""
    times = grid.time(grid.ks)
    horizon = model.search_s + model.securing_s
    n_row = int(math.ceil(horizon * grid.fs)) + 2
    i_start = np.floor((times - grid.t0) * grid.fs + 1e-6).astype(np.int64)
    fits = i_start + n_row <= deck.shape[1]
    parts: list[ContactBatch] = []
    for a in range(0, len(times), _CHUNK):
        t = times[a:a + _CHUNK]
        ok = fits[a:a + _CHUNK]
        tt = np.where(ok, t, times[0])  # rows past the record: solved on the first row, dropped
        d, rows = sample_rows(deck, grid.t0, grid.fs, tt, 0.0, horizon)
        h, s = descent_path(d, model)
        parts.append(solve_contact(d, rows[0], rows[1], rows[2], rows[3], h, s, d_min=0.0,
                                   d_max=model.search_s, securing_s=model.securing_s,
                                   secure_limits=(limits.secure_roll, limits.secure_pitch)))
    batch = ContactBatch(**{f.name: np.concatenate([getattr(p, f.name) for p in parts])
                            for f in dataclasses.fields(ContactBatch)})
    codes = classify(batch, limits)
    codes[~fits] = NO_CONTACT
    missing = fits & ~batch.contact
    if missing.any():
        t = float(times[np.argmax(missing)])
        raise ValueError(
            f"a land-now call at t={t:.1f} s finds no deck within {model.search_s:.1f} s: the "
            f"deck at the spot stays more than descent_floor_m={model.descent_floor_m:g} m below "
            "its mean; increase descent_floor_m"
        )
    return batch, codes, resolution_time(batch, codes, model.securing_s)


def record_hover_height(measured: MotionRecord, geometry: LandingGeometry,
                        hover_height_m: float | None = None,
                        clearance_m: float = HOVER_CLEARANCE_M) -> float:
    """A record's hover height [m above the spot's mean]: ``hover_height_m`` when given, else
    the one set by its sea, ``max(4.5 m, 2 sigma_z + clearance_m)`` with ``sigma_z`` the RMS
    (about its mean) of the deck height at the spot (``geometry``'s target point) over the
    whole *measured* record ``measured`` (the record as the ship's motion reference unit
    gives it, not the truth: :func:`deck_env.rotorcraft.physics.sea_hover_height`)."""
    if hover_height_m is not None:
        return float(hover_height_m)
    z = true_deck(measured, geometry)[0]  # the deck-point formula on the measured motion
    return sea_hover_height(z, clearance_m, HOVER_FLOOR_M)


def build_rotorcraft_scenario(
    index: int,
    record: MotionRecord,
    *,
    spec: RotorcraftSpec,
    layout: ObservationLayout,
    source: ForecastSource,
    cache: ForecastCache | None = None,
    live: bool = False,
    progress: bool | None = None,
    grid: DecisionGrid | None = None,
    measured: MotionRecord | None = None,
    hover_height_m: float | None = None,
) -> RotorcraftScenario:
    """Build the scenario of one record (module docstring). ``live=True`` leaves out the
    forecast tables; ``grid`` may be passed when already made (``make_grid(record, spec)``,
    with a ``spec`` whose hover is at least the record's, so that a recovery fits);
    ``measured``: the record as measured (``None``: no sensor noise, the record itself);
    ``hover_height_m``: the record's hover height (:func:`record_hover_height`; ``None``:
    ``spec.model``'s). ``spec.model`` with the record's hover height is the scenario's
    ``model``, and the land-now truth, the hover contacts and the tables are solved with it."""
    grid = grid or make_grid(record, spec)
    measured = record if measured is None else measured
    check_measured(record, measured)
    if hover_height_m is not None and float(hover_height_m) > spec.model.hover_height_m:
        raise ValueError(
            f"hover_height_m={hover_height_m:g} m of record {index} is above the spec's hover "
            f"({spec.model.hover_height_m:g} m), for which its grid leaves room: build the spec "
            "with the highest hover of the records"
        )
    spec = record_spec(spec, hover_height_m)
    deck = true_deck(record, spec.geometry)
    seen = deck if measured is record else true_deck(measured, spec.geometry)
    channels = np.vstack([seen[:4], measured.velocity("roll")[None], seen[4:5]])
    current = current_state(channels, grid, record.n_samples)
    true_z = current_state(deck[:1], grid, record.n_samples)[:, 0]
    land, codes, resolved = land_now_truth(deck, grid, spec.model, spec.limits)
    above = np.concatenate([[0], np.cumsum(deck[0] >= spec.model.hover_height_m)])
    observed = {"current": layout.scale_clip(current, layout.block("deck_z", "deck_pitch_rate"))}
    forecasts = None
    if not live:
        tables = tables_for_record(forecast_record(record, measured, source), source, spec,
                                   grid, cache, progress)
        s = layout.slices
        n_k = grid.n_k
        observed.update(
            fc_lead=layout.scale_clip(tables.fc_lead.reshape(n_k, -1),
                                      layout.block("fc_z_lead", "fc_pitch_lead")),
            pred=layout.scale_clip(tables.pred, layout.block("pred_time_to_touchdown",
                                                             "pred_secure_pitch")),
            abort=layout.scale_clip(tables.abort[..., None], s["pred_abort_clearance"]),
            quiescent=layout.scale_clip(tables.quiescent,
                                        layout.block("fc_quiescent_s", "fc_next_quiescent_s")),
            fit_rmse=layout.scale_clip(tables.fit_rmse[:, None], s["fit_rmse"]),
        )
        forecasts = RotorcraftTables(**{k: read_only(v) for k, v in tables.arrays().items()})
    return RotorcraftScenario(
        index=int(index),
        record=record,
        grid=grid,
        measured=measured,
        deck=read_only(deck),
        current=read_only(current),
        true_z=read_only(true_z),
        land=ContactBatch(**{f.name: read_only(getattr(land, f.name))
                             for f in dataclasses.fields(land)}),
        land_codes=read_only(codes),
        land_resolved=read_only(resolved),
        above=read_only(above),
        model=spec.model,
        forecasts=forecasts,
        observed=RotorcraftObserved(**{k: read_only(v) for k, v in observed.items()}),
    )


def record_spec(spec: RotorcraftSpec, hover_height_m: float | None) -> RotorcraftSpec:
    """``spec`` with its model hovering at ``hover_height_m`` (``None`` or the same: ``spec``
    itself)."""
    if hover_height_m is None or float(hover_height_m) == spec.model.hover_height_m:
        return spec
    model = dataclasses.replace(spec.model, hover_height_m=float(hover_height_m))
    return dataclasses.replace(spec, model=model)


def abort_outcome(scenario: RotorcraftScenario, t_call: float, t_abort: float,
                  model: RotorcraftModel, limits: RotorcraftLimits
                  ) -> tuple[ContactBatch, int, float, float] | None:
    """What an abort called at record time ``t_abort`` of a descent called at ``t_call`` ends
    in, on the true deck: ``(contact, code, t_resolved, t_back)`` (``code`` ``NO_CONTACT``
    when it gets back to the hover, at ``t_back``; ``contact.d`` from ``t_abort``); ``None``
    when the record ends first."""
    span = model.abort_return_s + model.securing_s + 0.5
    row = scenario.deck_row(t_abort, t_abort, t_abort + span)
    if row is None:
        return None
    d, (z, vz, roll, pitch) = row
    h, s = descent_path(d, model, t_abort - t_call)
    h_ab, s_ab, d_back = abort_path(d[None], h[None], s[None], model)
    c = solve_contact(d, z, vz, roll, pitch, h_ab[0], s_ab[0], d_min=0.0,
                      d_max=float(d_back[0]), securing_s=model.securing_s,
                      secure_limits=(limits.secure_roll, limits.secure_pitch))
    code = int(classify(c, limits)[0])
    resolved = float(resolution_time(c, np.array([code]), model.securing_s)[0])
    return c, code, t_abort + resolved, t_abort + float(d_back[0])


def hover_contact(scenario: RotorcraftScenario, t_from: float, t_to: float,
                  model: RotorcraftModel, limits: RotorcraftLimits
                  ) -> tuple[ContactBatch, int, float] | None:
    """The first contact of the deck with the aircraft hovering from ``t_from`` to ``t_to``
    (record times): ``(contact, HOVER_CONTACT, t_resolved)`` with ``contact.d`` from
    ``t_from`` and ``t_resolved`` the contact's time (the outcome is known at contact: unsafe
    whatever the sink and attitude, the aircraft was not landing), or ``None`` without one (or
    when the record ends first). ``limits`` is kept for the callers' symmetry."""
    if not scenario.deck_above(t_from, t_to):
        return None
    row = scenario.deck_row(t_from, t_from, t_to + model.securing_s)
    if row is None:
        return None
    d, (z, vz, roll, pitch) = row
    c = solve_contact(d, z, vz, roll, pitch, model.hover_height_m, 0.0, d_min=0.0,
                      d_max=t_to - t_from)
    if not bool(c.contact[0]):
        return None
    return c, HOVER_CONTACT, t_from + float(c.d[0])
