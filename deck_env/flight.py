"""One approach as flown: the aircraft's path over the true deck, what continuing to touchdown
ends in, and what a wave-off called at a given time ends in.

:func:`fly_approach` draws the aircraft's glidepath-tracking error for the approach (seeded from
the env's ``np_random``; :class:`deck_env.approach.AircraftDispersion`) and solves the true
touchdown of its path on the record's samples. :func:`wave_off` solves the wave-off manoeuvre
(:func:`deck_env.touchdown.wave_off_path`) from the same path against the same deck: its hook may
still meet the ramp or the deck. Pure functions on frozen results (the env keeps no physics);
the aircraft's parameters come as one :class:`deck_env.approach.Aircraft`.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np

from deck_env.approach import Aircraft, ApproachModel
from deck_env.scenario import Scenario
from deck_env.touchdown import (
    LOW_RAMP_CLEARANCE,
    RAMP_STRIKE,
    TOUCH_AND_GO,
    UNSAFE_CODES,
    WAVE_OFF,
    TouchdownBatch,
    classify,
    sample_rows,
    solve_touchdown,
    wave_off_path,
)

__all__ = ["ApproachFlight", "WaveOffResult", "fly_approach", "wave_off"]


@dataclasses.dataclass(frozen=True)
class ApproachFlight:
    """One approach's path and its true touchdown if flown to the end.

    ``d`` ``(n,)`` sample times relative to the nominal touchdown [s]; ``rows`` the five true deck
    quantities there; ``height``/``sink`` the hook's path [m above the mean deck; m/s, + down];
    ``deviation``/``deviation_rate`` the tracking error and its rate [m, + high; m/s, + up];
    ``touchdown`` (a batch of one) and ``code`` (its outcome code) if the aircraft continues.
    """

    k_start: int
    t_nominal: float
    d: np.ndarray
    rows: tuple[np.ndarray, ...]
    height: np.ndarray
    sink: np.ndarray
    deviation: np.ndarray
    deviation_rate: np.ndarray
    touchdown: TouchdownBatch
    code: int

    def deviation_at(self, d: float) -> tuple[float, float]:
        """The tracking error and its rate at time ``d`` (what an LSO sees now)."""
        return (float(np.interp(d, self.d, self.deviation)),
                float(np.interp(d, self.d, self.deviation_rate)))


@dataclasses.dataclass(frozen=True)
class WaveOffResult:
    """The outcome of a wave-off called at ``d_call``: ``code`` (``WAVE_OFF`` when the hook clears
    the ramp and the deck by the manoeuvre's margin, else :func:`wave_off`'s class), ``touchdown``
    (the manoeuvre's solve, a batch of one), ``d_resolved`` (when the outcome happens: the call for
    a clean wave-off, the contact or the ramp pass otherwise) and ``touched`` (the hook met the ramp
    or the deck)."""

    d_call: float
    code: int
    touchdown: TouchdownBatch
    d_resolved: float
    touched: bool


def fly_approach(scenario: Scenario, k_start: int, aircraft: Aircraft,
                 rng: np.random.Generator) -> ApproachFlight:
    """The approach starting at grid index ``k_start``: its dispersed path and true touchdown."""
    g, groove = scenario.grid, aircraft.approach.groove_time_s
    t_nominal = float(g.time(k_start)) + groove
    d, rows = _row(scenario.deck, g.t0, g.fs, t_nominal, groove, aircraft.late_s)
    e, rate = aircraft.dispersion.sample(rng, 1, d.shape[0], g.fs)
    height, sink = dispersed_path(aircraft.approach, d, e[0], rate[0])
    td = _solve(aircraft, d, rows, height, sink)
    return ApproachFlight(
        k_start=int(k_start), t_nominal=t_nominal, d=d, rows=rows, height=height, sink=sink,
        deviation=e[0], deviation_rate=rate[0], touchdown=td,
        code=int(classify(td, aircraft.limits)[0]),
    )


def _solve(aircraft: Aircraft, d: np.ndarray, rows: Any, height: np.ndarray,
           sink: np.ndarray) -> TouchdownBatch:
    """The true touchdown of a path ``height``/``sink`` over deck ``rows`` on times ``d``."""
    return solve_touchdown(d, *rows, approach=aircraft.approach, ramp_dx=aircraft.ramp_dx,
                           d_max=aircraft.late_s, height=height, sink=sink)


def dispersed_path(approach: ApproachModel, d: np.ndarray, deviation: np.ndarray,
                   deviation_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(height, sink)`` of the aircraft's hook at times ``d`` [s] from the nominal touchdown:
    the glideslope (``-sink_rate * d``) plus the tracking error ``deviation`` [m, + up], and
    the sink rate less the error's rate (any matching shapes)."""
    w0 = approach.sink_rate
    return -w0 * d + deviation, w0 - deviation_rate


def fly_every_approach(scenario: Scenario, aircraft: Aircraft,
                       rng: np.random.Generator | None) -> np.ndarray:
    """Outcome codes of every approach start of ``scenario`` flown to touchdown (batch), each
    with its own tracking error drawn from ``rng`` (``None``: on the nominal glideslope, the
    scenario's own codes)."""
    g, groove = scenario.grid, aircraft.approach.groove_time_s
    if rng is None:
        return scenario.codes.copy()
    t_nom = g.time(g.starts) + groove
    d, rows = sample_rows(scenario.deck, g.t0, g.fs, t_nom, groove, aircraft.late_s)
    e, rate = aircraft.dispersion.sample(rng, *d.shape, g.fs)
    height, sink = dispersed_path(aircraft.approach, d, e, rate)
    return classify(_solve(aircraft, d, rows, height, sink), aircraft.limits)


def _row(deck: np.ndarray, t0: float, fs: float, t_nominal: float, groove_time_s: float,
         late_s: float) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """:func:`deck_env.touchdown.sample_rows` for one approach, as views of the deck where the
    row lies inside the record (the common case)."""
    i_start = int(np.floor((t_nominal - groove_time_s - t0) * fs + 1e-6))
    n = int(np.ceil((groove_time_s + late_s) * fs)) + 2
    if i_start < 0 or i_start + n > deck.shape[1]:
        d2, rows2 = sample_rows(deck, t0, fs, np.array([t_nominal]), groove_time_s, late_s)
        return d2[0], tuple(r[0] for r in rows2)
    d = _sample_times(t0, fs, deck.shape[1])[i_start:i_start + n] - t_nominal
    return d, tuple(deck[:5, i_start:i_start + n])


@functools.lru_cache(maxsize=16)
def _sample_times(t0: float, fs: float, n: int) -> np.ndarray:
    """``t0 + i / fs`` for the samples ``i < n`` of a record (read-only; each element the same
    double whichever slice of the record it is computed for)."""
    t = t0 + np.arange(n) / fs
    t.flags.writeable = False
    return t


def wave_off(flight: ApproachFlight, d_call: float, aircraft: Aircraft) -> WaveOffResult:
    """What a wave-off called at ``d_call`` (relative to the nominal touchdown) ends in.

    The manoeuvre's path over the true deck, classified as a pass (:func:`deck_env.touchdown.
    classify`): below the ramp a ``ramp_strike``, over it by less than ``min_ramp_clearance``
    ``low_ramp_clearance`` (resolved at the ramp); a deck contact beyond a limit its unsafe
    class, any other contact a ``touch_and_go`` (resolved at the contact); no contact but the
    hook within the manoeuvre's ``margin_m`` of the deck or wires also a ``touch_and_go``
    (resolved at the end of the search); otherwise a clean ``wave_off`` at the call.
    """
    h, s = wave_off_path(flight.d, float(d_call), flight.height, flight.sink, aircraft.manoeuvre)
    td = _solve(aircraft, flight.d, flight.rows, h, s)
    code = int(classify(td, aircraft.limits)[0])
    d_call = float(d_call)
    if code in (RAMP_STRIKE, LOW_RAMP_CLEARANCE):
        return WaveOffResult(d_call, code, td, max(d_call, aircraft.ramp_time), True)
    if bool(td.contact[0]):
        return WaveOffResult(d_call, code if code in UNSAFE_CODES else TOUCH_AND_GO, td,
                             float(td.d[0]), True)
    if td.min_clearance[0] < aircraft.manoeuvre.margin_m:
        return WaveOffResult(d_call, TOUCH_AND_GO, td, max(d_call, float(td.d[0])), False)
    return WaveOffResult(d_call, WAVE_OFF, td, d_call, False)
