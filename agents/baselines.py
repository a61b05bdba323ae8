"""Baseline landing-decision agents: threshold rules, always-land and random.

* :class:`ThresholdAgent` weighs landing against waving off now, on the forecast: it waves off
  when the *predicted* touchdown (``pred_sink_rate``, ``pred_touchdown_x``,
  ``pred_ramp_clearance``, ``pred_roll``, ``pred_pitch``, corrected for the aircraft's current
  glidepath deviation) breaks the env's landing limits shrunk by a margin, *and* the touchdown
  model says a wave-off called now clears the ramp and the deck (``pred_wave_off_clearance``,
  corrected likewise, at least ``wave_off_clearance``). A wave-off into the deck is no better
  than the landing it avoids (the env flies it, and its contact decides the outcome).
* :class:`CurrentStateThresholdAgent` applies the same rule to touchdown quantities estimated
  from the *current* deck state only (what an observer without a predictor would use).
* :class:`AlwaysLand` never waves off; :class:`RandomAgent` waves off at random (seeded).

Each reads the env it is bound to (:func:`agents.base.env_kind`). In ``DeckLandingRotorcraft-v0``
:class:`ThresholdAgent` calls "land now" in the hover when the forecast touchdown of a landing
now (``pred_sink_rate``, ``pred_roll``, ``pred_pitch``) and its securing window
(``pred_secure_roll``, ``pred_secure_pitch``) are within the env's limits shrunk by the margin,
and aborts a descent whose forecast touchdown breaks them when the forecast abort clears the
deck (``pred_abort_clearance`` at least ``wave_off_clearance``); its decision window and the
fixed-wing's wires, ramp and glidepath do not apply. :class:`AlwaysLand` calls "land now" at the
first hover moment and never aborts; :class:`RandomAgent` presses 1 (land now, or abort) with
its probability. The rotorcraft's current-state baseline is
:class:`agents.energy_index.EnergyIndexAgent`; :class:`CurrentStateThresholdAgent` refuses it.

The threshold agents only wave off once ``time_to_go <= decision_window_s``. A manual wave-off
may be called at any time (``../shared/reference/ship-and-approach-facts.md``, "Landing limits
and approach parameters": automatic carrier landing checks run from 12.5 s to 1.5 s), so the
window may be up to the groove's 18 s. A late decision sees a better forecast but its wave-off
may no longer clear; an early one waves off on a worse forecast: the default window
(:data:`DEFAULT_DECISION_WINDOW_S`) is the decisions benchmark's choice on the *validation*
split (``docs/benchmarks/decisions.md``, "Decision window").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.base import (
    CONTINUE,
    FIXED_WING,
    ROTORCRAFT,
    WAVE_OFF,
    Agent,
    ObservationDecoder,
    env_kind,
    phase_of,
    unwrapped,
)
from deck_env.rotorcraft.physics import RotorcraftLimits
from predictor.base import check_finite, check_in_range, check_nonneg, check_positive

#: The rotorcraft's actions: 1 is "land now" in the hover and "abort" in the descent.
LAND_NOW: int = 1
ABORT: int = 1

#: Earliest decision window [s before touchdown]: the groove (facts file, about 18 s).
MAX_DECISION_WINDOW_S: float = 18.0
#: Default decision window [s]: selected on the validation split by the decisions benchmark
#: (module docstring): the cheapest window of 2-12.5 s at the default margin for the default
#: predictor ``sine`` (and for ``sine-raw``, ``persistence`` and the current state; ``ar`` and
#: the true future chose 8 s) in ``docs/benchmarks/decisions.md``'s validation sweep, 400
#: episodes per point (results.json, ``predictors.*.validation``). A 200-episode sweep had
#: put 5 s first; the physics bounds it below: the latest wave-off that still clears is called
#: about 3.5 s before touchdown (docs/benchmarks/env.md).
DEFAULT_DECISION_WINDOW_S: float = 6.0
#: Default least predicted clearance of a wave-off before the rule calls one [m].
DEFAULT_WAVE_OFF_CLEARANCE_M: float = 0.0
#: Default margin: every limit tightened by 10 % (*assumed*; the sweeps measure the others).
DEFAULT_MARGIN: float = 0.1
#: Scale of the margin on ramp clearance [m]: the 10 ft (3.05 m) NATOPS minimum hook-to-ramp
#: clearance (facts file, "Landing limits"), so ``margin=0.1`` asks for 0.305 m more clearance.
DEFAULT_CLEARANCE_SCALE_M: float = 3.05
#: Basic carrier glideslope [deg] (LSO NATOPS, facts file); used when the env does not say.
DEFAULT_GLIDESLOPE_DEG: float = 3.5
#: Closure speed [m/s]: about 130 kn approach minus about 25 kn wind over deck (facts file and
#: issue 4); used when the env does not say.
DEFAULT_CLOSURE_SPEED_MS: float = (130.0 - 25.0) * 0.514444


@dataclass(frozen=True)
class Thresholds:
    """The acceptance region an agent lands inside (physical units, relative to the target).
    A touchdown short of the first wire with the hook above the ramp is a (1-wire) trap, so the
    region has no aft end along the deck."""

    max_sink_rate: float
    zone_x_max: float
    min_ramp_clearance: float
    max_roll: float
    max_pitch: float

    def violations(
        self,
        sink_rate: float,
        touchdown_x: float,
        ramp_clearance: float | None,
        roll: float,
        pitch: float,
    ) -> tuple[str, ...]:
        """Names of the limits the given touchdown quantities break (empty: land)."""
        out = []
        if sink_rate > self.max_sink_rate:
            out.append("sink_rate")
        if touchdown_x > self.zone_x_max:
            out.append("long")
        if ramp_clearance is not None and ramp_clearance < self.min_ramp_clearance:
            out.append("ramp_clearance")
        if abs(roll) > self.max_roll:
            out.append("roll")
        if abs(pitch) > self.max_pitch:
            out.append("pitch")
        return tuple(out)


@dataclass(frozen=True)
class RotorcraftThresholds:
    """The rotorcraft's acceptance region: sink rate [m/s], roll and pitch at touchdown [deg],
    and the largest roll and pitch over the securing window [deg]."""

    max_sink_rate: float
    max_roll: float
    max_pitch: float
    secure_roll: float
    secure_pitch: float

    def violations(self, sink_rate: float, roll: float, pitch: float, secure_roll: float,
                   secure_pitch: float) -> tuple[str, ...]:
        """Names of the limits the given quantities break (empty: land)."""
        out = []
        if sink_rate > self.max_sink_rate:
            out.append("sink_rate")
        if abs(roll) > self.max_roll:
            out.append("roll")
        if abs(pitch) > self.max_pitch:
            out.append("pitch")
        if secure_roll > self.secure_roll:
            out.append("secure_roll")
        if secure_pitch > self.secure_pitch:
            out.append("secure_pitch")
        return tuple(out)


class ThresholdAgent(Agent):
    """Weigh landing against waving off now, on the forecast (see the module docstring; in
    ``DeckLandingRotorcraft-v0``: land now when the forecast landing is within the limits,
    abort when the forecast touchdown breaks them and the abort clears).

    Args:
        margin: fraction by which every limit is tightened: sink-rate, roll and pitch limits are
            multiplied by ``1 - margin``; the last wire's distance from the target shrinks by
            ``margin``; the ramp-clearance minimum grows by ``margin * clearance_scale_m``.
            Negative values loosen the limits. Must be < 1.
        max_sink_rate, zone_x_max, min_ramp_clearance, max_roll, max_pitch: absolute per-limit
            thresholds [m/s, m, m, deg, deg] overriding the margin-derived value of that limit
            (``None``: derive from the env's limits and ``margin``).
        wave_off_long: also wave off for a predicted touchdown beyond the last wire (a bolter).
            A bolter is safe but costs a go-around like a wave-off.
        wave_off_clearance: wave off only when the predicted wave-off clears the ramp and the
            deck by at least this [m] (default 0: the forecast says it misses them).
        decision_window_s: only wave off when ``time_to_go`` is at most this [s] (see the module
            docstring).
        use_glidepath: correct the predicted touchdown and wave-off for the aircraft's current
            glidepath deviation ``e`` and rate ``e'`` (observed, assumed to persist): hook
            clearances ``+ e`` (the ramp clearance only while the ramp is ahead), touchdown point
            ``+ e / tan(gs)``, sink rate ``- e'``.
        rmse_gain: tighten the sink-rate limit, the last wire and the ramp-clearance minimum
            further by ``rmse_gain * fit_rmse`` (the predictor's fit RMSE of the deck height
            [m], used as is against m/s and m; roll and pitch limits are not changed); 0
            ignores the confidence. Needs the ``fit_rmse`` observation field, so
            :class:`CurrentStateThresholdAgent` refuses it.
        layout, limits: the env's ``ObservationLayout`` and ``LandingLimits``; taken from the env
            by :meth:`bind` when not given.
        clearance_scale_m: metres of clearance per unit of margin.
    """

    name = "threshold"
    #: Observation fields the rule reads.
    FIELDS: tuple[str, ...] = (
        "time_to_go", "pred_sink_rate", "pred_touchdown_x", "pred_ramp_clearance", "pred_roll",
        "pred_pitch", "pred_wave_off_clearance", "glidepath_dev", "glidepath_dev_rate",
        "fit_rmse",
    )
    #: Observation fields the rotorcraft rule reads (besides the phase).
    ROTORCRAFT_FIELDS: tuple[str, ...] = (
        "pred_sink_rate", "pred_roll", "pred_pitch", "pred_secure_roll", "pred_secure_pitch",
        "pred_abort_clearance", "fit_rmse",
    )

    def __init__(
        self,
        margin: float = DEFAULT_MARGIN,
        *,
        max_sink_rate: float | None = None,
        zone_x_max: float | None = None,
        min_ramp_clearance: float | None = None,
        max_roll: float | None = None,
        max_pitch: float | None = None,
        wave_off_long: bool = True,
        wave_off_clearance: float = DEFAULT_WAVE_OFF_CLEARANCE_M,
        decision_window_s: float = DEFAULT_DECISION_WINDOW_S,
        use_glidepath: bool = True,
        rmse_gain: float = 0.0,
        layout: Any | None = None,
        limits: Any | None = None,
        clearance_scale_m: float = DEFAULT_CLEARANCE_SCALE_M,
    ) -> None:
        margin = check_in_range("margin", margin, high=1.0, high_open=True)
        check_positive("decision_window_s", decision_window_s)
        if not rmse_gain >= 0:
            raise ValueError(f"rmse_gain must be >= 0, got {rmse_gain}")
        check_finite("wave_off_clearance", wave_off_clearance)
        for name, value in (("max_sink_rate", max_sink_rate), ("zone_x_max", zone_x_max),
                            ("max_roll", max_roll), ("max_pitch", max_pitch)):
            if value is not None:  # a limit override is a positive number
                check_positive(name, value)
        if min_ramp_clearance is not None:
            check_nonneg("min_ramp_clearance", min_ramp_clearance)
        self.margin = margin
        self.overrides = {
            "max_sink_rate": max_sink_rate,
            "zone_x_max": zone_x_max,
            "min_ramp_clearance": min_ramp_clearance,
            "max_roll": max_roll,
            "max_pitch": max_pitch,
        }
        self.wave_off_long = bool(wave_off_long)
        self.wave_off_clearance = float(wave_off_clearance)
        self.decision_window_s = float(decision_window_s)
        self.use_glidepath = bool(use_glidepath)
        self.rmse_gain = float(rmse_gain)
        self.clearance_scale_m = float(clearance_scale_m)
        self.decoder = ObservationDecoder(layout)
        self._given = (layout is not None, limits is not None)
        self.limits = limits
        self.kind = ROTORCRAFT if isinstance(limits, RotorcraftLimits) else FIXED_WING
        self.thresholds: Thresholds | RotorcraftThresholds | None = None
        if limits is not None:
            self.thresholds = self._make_thresholds(limits)
        self._set_geometry({})

    # -- configuration -------------------------------------------------------------------------
    def bind(self, env: Any) -> None:
        base = unwrapped(env)
        self.kind = env_kind(env)
        if not self._given[0]:
            self.decoder.layout = base.layout
        if not self._given[1]:
            self.limits = base.limits
            self.thresholds = self._make_thresholds(self.limits)
        self._set_geometry(approach_geometry(env))

    def _set_geometry(self, from_env: dict[str, float]) -> None:
        """Glideslope and ramp timing from the env where exposed, else the cited defaults."""
        gs = from_env.get("glideslope_deg", DEFAULT_GLIDESLOPE_DEG)
        self.tan_gs = math.tan(math.radians(float(gs)))
        self.ramp_time_to_go = from_env.get("ramp_time_to_go", 0.0)

    def _make_thresholds(self, limits: Any) -> Thresholds | RotorcraftThresholds:
        m = self.margin
        if isinstance(limits, RotorcraftLimits):
            out = {
                "max_sink_rate": float(limits.max_sink_rate) * (1 - m),
                "max_roll": float(limits.max_roll) * (1 - m),
                "max_pitch": float(limits.max_pitch) * (1 - m),
                "secure_roll": float(limits.secure_roll) * (1 - m),
                "secure_pitch": float(limits.secure_pitch) * (1 - m),
            }
            for key in ("max_sink_rate", "max_roll", "max_pitch"):
                if self.overrides[key] is not None:
                    out[key] = float(self.overrides[key])
            return RotorcraftThresholds(**out)
        derived = {
            "max_sink_rate": float(limits.max_sink_rate) * (1 - m),
            "zone_x_max": float(limits.zone_x_max) * (1 - m),
            "min_ramp_clearance": float(limits.min_ramp_clearance) + m * self.clearance_scale_m,
            "max_roll": float(limits.max_roll) * (1 - m),
            "max_pitch": float(limits.max_pitch) * (1 - m),
        }
        for key, value in self.overrides.items():
            if value is not None:
                derived[key] = float(value)
        if not self.wave_off_long:
            derived["zone_x_max"] = math.inf
        return Thresholds(**derived)

    def params(self) -> dict[str, Any]:
        """The agent's parameters (for reports)."""
        out: dict[str, Any] = {"margin": self.margin}
        out.update({k: v for k, v in self.overrides.items() if v is not None})
        if not self.wave_off_long:
            out["wave_off_long"] = False
        if self.wave_off_clearance != DEFAULT_WAVE_OFF_CLEARANCE_M:
            out["wave_off_clearance"] = self.wave_off_clearance
        if not self.use_glidepath:
            out["use_glidepath"] = False
        if self.rmse_gain:
            out["rmse_gain"] = self.rmse_gain
        if self.decision_window_s != DEFAULT_DECISION_WINDOW_S:
            out["decision_window_s"] = self.decision_window_s
        return out

    # -- decision ------------------------------------------------------------------------------
    def touchdown_estimate(
        self, fields: Mapping[str, float]
    ) -> tuple[float, float, float | None, float, float]:
        """(sink_rate, touchdown_x, ramp_clearance, roll, pitch) the rule checks, before the
        glidepath correction."""
        return (
            fields["pred_sink_rate"],
            fields["pred_touchdown_x"],
            fields["pred_ramp_clearance"],
            fields["pred_roll"],
            fields["pred_pitch"],
        )

    def wave_off_estimate(self, fields: Mapping[str, float]) -> float:
        """Least clearance [m] of a wave-off called now, before the glidepath correction."""
        return fields["pred_wave_off_clearance"]

    def _corrected(self, fields: Mapping[str, float]
                   ) -> tuple[tuple[float, float, float | None, float, float], float]:
        sink, x, clearance, roll, pitch = self.touchdown_estimate(fields)
        wave_off = self.wave_off_estimate(fields)
        if self.use_glidepath:
            e, rate = fields["glidepath_dev"], fields["glidepath_dev_rate"]
            sink, x, wave_off = sink - rate, x + e / self.tan_gs, wave_off + e
            if clearance is not None and fields["time_to_go"] > self.ramp_time_to_go:
                clearance = clearance + e
        return (sink, x, clearance, roll, pitch), wave_off

    def violations(self, obs: Any) -> tuple[str, ...]:
        """The limits the observation's touchdown estimate breaks (ignores the decision window
        and the wave-off's prospects)."""
        return self._violations(self.decoder.scalars(obs, self.FIELDS))

    def _violations(self, fields: Any, estimate: Any = None) -> tuple[str, ...]:
        if self.thresholds is None:
            raise ValueError(
                "this agent needs the env's landing limits: pass limits= or call bind(env)"
            )
        sink, x, clearance, roll, pitch = estimate or self._corrected(fields)[0]
        th = self.thresholds
        extra = self.rmse_gain * fields["fit_rmse"] if self.rmse_gain else 0.0
        if extra:
            th = Thresholds(
                max_sink_rate=th.max_sink_rate - extra,
                zone_x_max=th.zone_x_max - extra,
                min_ramp_clearance=th.min_ramp_clearance + extra,
                max_roll=th.max_roll,
                max_pitch=th.max_pitch,
            )
        return th.violations(sink, x, clearance, roll, pitch)

    def act(self, obs: Any) -> int:
        if self.kind == ROTORCRAFT:
            return self._act_rotorcraft(obs)
        fields = self.decoder.scalars(obs, self.FIELDS)
        if fields["time_to_go"] > self.decision_window_s:
            return CONTINUE
        estimate, wave_off = self._corrected(fields)
        if not self._violations(fields, estimate):
            return CONTINUE
        return WAVE_OFF if wave_off >= self.wave_off_clearance else CONTINUE

    def rotorcraft_violations(self, fields: Mapping[str, float]) -> tuple[str, ...]:
        """The rotorcraft limits the forecast landing (``pred_*``) breaks, the sink-rate limit
        tightened by ``rmse_gain * fit_rmse``."""
        th = self.thresholds
        if not isinstance(th, RotorcraftThresholds):
            raise ValueError("this agent needs the rotorcraft env's limits: bind(env) first")
        if self.rmse_gain:
            th = RotorcraftThresholds(th.max_sink_rate - self.rmse_gain * fields["fit_rmse"],
                                      th.max_roll, th.max_pitch, th.secure_roll,
                                      th.secure_pitch)
        return th.violations(fields["pred_sink_rate"], fields["pred_roll"], fields["pred_pitch"],
                             fields["pred_secure_roll"], fields["pred_secure_pitch"])

    def _act_rotorcraft(self, obs: Any) -> int:
        phase = phase_of(obs, self.decoder.layout)
        if phase not in ("hover", "descent"):
            return CONTINUE
        fields = self.decoder.scalars(obs, self.ROTORCRAFT_FIELDS)
        bad = self.rotorcraft_violations(fields)
        if phase == "hover":
            return CONTINUE if bad else LAND_NOW
        if bad and fields["pred_abort_clearance"] >= self.wave_off_clearance:
            return ABORT
        return CONTINUE

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params().items())
        return f"{type(self).__name__}({args})"


class CurrentStateThresholdAgent(ThresholdAgent):
    """:class:`ThresholdAgent` on touchdown quantities estimated from the current deck state.

    It reads only ``time_to_go``, the deck now (``deck_z``, ``deck_vz``, ``deck_roll``,
    ``deck_pitch``) and the aircraft's deviation (no forecast slots), and assumes the deck stays
    as it is now (height ``z``, pitch ``p``, + bow down), using the env's touchdown geometry
    (``deck_env.touchdown``: hook height ``-x tan(gs)`` along the deck, deck height under it
    ``z - x sin(p)``):

    * touchdown point ``x = -z / (tan(gs) - sin(p))`` (a raised deck meets the hook short);
    * sink rate = aircraft sink rate on the glideslope + current deck vertical velocity (+ up);
    * ramp clearance at the ramp (``ramp_dx < 0`` along the deck from the target):
      ``-ramp_dx tan(gs) - z + ramp_dx sin(p)``; not checked when ``ramp_dx`` is unknown;
    * roll, pitch = current deck roll and pitch;
    * a wave-off called now: the env's manoeuvre (:func:`deck_env.touchdown.wave_off_path`) over
      that frozen deck, its least clearance over the ramp and the deck (assumed to clear when
      the env does not expose the manoeuvre).

    Glideslope, aircraft sink rate, ``ramp_dx``, the closure speed and the manoeuvre come from
    the env (``approach``, ``geometry``, ``manoeuvre`` of the unwrapped env) when :meth:`bind`
    finds them, else the arguments or the cited defaults (3.5 deg, 105 kn closure).

    ``rmse_gain`` must be 0 (a ``ValueError`` otherwise): this agent uses no forecast, so there
    is no fit RMSE to scale (the env's ``fit_rmse`` slot is 0 with ``predictor="none"``, so a
    gain on it would change nothing while looking like a tuned parameter).
    """

    name = "current-state"
    FIELDS: tuple[str, ...] = ("time_to_go", "deck_z", "deck_vz", "deck_roll", "deck_pitch",
                               "glidepath_dev", "glidepath_dev_rate")

    def __init__(
        self,
        margin: float = DEFAULT_MARGIN,
        *,
        glideslope_deg: float | None = None,
        aircraft_sink_rate: float | None = None,
        ramp_dx: float | None = None,
        **kwargs: Any,
    ) -> None:
        gain = kwargs.get("rmse_gain", 0.0)
        if gain != 0:
            raise ValueError(
                f"CurrentStateThresholdAgent: rmse_gain must be 0, got {gain!r}: this agent uses "
                "no forecast, so there is no fit_rmse to tighten its limits by (sweep rmse_gain "
                "only over forecasting predictors, not 'none')"
            )
        self._geometry_given = {
            "glideslope_deg": glideslope_deg,
            "aircraft_sink_rate": aircraft_sink_rate,
            "ramp_dx": ramp_dx,
        }
        super().__init__(margin, **kwargs)

    def bind(self, env: Any) -> None:
        if env_kind(env) == ROTORCRAFT:
            raise ValueError(
                "CurrentStateThresholdAgent decides a fixed-wing approach's wave-off; the "
                "rotorcraft's current-state baseline is agents.EnergyIndexAgent"
            )
        super().bind(env)

    def _set_geometry(self, from_env: dict[str, Any]) -> None:
        given = getattr(self, "_geometry_given", {})
        g = {k: (v if v is not None else from_env.get(k)) for k, v in given.items()}
        super()._set_geometry({**from_env, **{k: v for k, v in g.items() if v is not None}})
        sink = g.get("aircraft_sink_rate")
        self.aircraft_sink_rate = float(
            sink if sink is not None else DEFAULT_CLOSURE_SPEED_MS * self.tan_gs
        )
        self.ramp_dx = None if g.get("ramp_dx") is None else float(g["ramp_dx"])
        self.closure_speed = float(from_env.get("closure_speed", DEFAULT_CLOSURE_SPEED_MS))
        self.manoeuvre = from_env.get("manoeuvre")
        self.late_s = float(from_env.get("late_s", 2.0))

    def touchdown_estimate(
        self, fields: Mapping[str, float]
    ) -> tuple[float, float, float | None, float, float]:
        z = fields["deck_z"]
        pitch = fields["deck_pitch"]
        sin_p = math.sin(math.radians(pitch))
        denom = self.tan_gs - sin_p
        # A deck pitched bow-down more steeply than the glideslope never meets the hook on
        # this model; call that an infinitely long (or short) touchdown.
        x = -z / denom if abs(denom) > 1e-9 else math.copysign(math.inf, -z)
        sink = self.aircraft_sink_rate + fields["deck_vz"]
        clearance = None
        if self.ramp_dx is not None:
            clearance = -self.ramp_dx * self.tan_gs - z + self.ramp_dx * sin_p
        return sink, x, clearance, fields["deck_roll"], pitch

    def wave_off_estimate(self, fields: Mapping[str, float]) -> float:
        if self.manoeuvre is None or self.ramp_dx is None:
            return math.inf
        from deck_env.touchdown import touchdown_gap, wave_off_path

        d_call = -fields["time_to_go"]
        d_r = self.ramp_dx / self.closure_speed
        if d_call >= d_r:
            return 0.0  # the hook is over the ramp: no wave-off any more
        w0 = self.aircraft_sink_rate
        d = np.arange(d_call, self.late_s + 1e-9, 0.05)
        t0 = d_call + self.manoeuvre.delay_s
        h = wave_off_path(d[None, :], d_call, -w0 * d, w0, self.manoeuvre,
                          start=(-w0 * t0, -w0))[0][0]
        z, pitch = fields["deck_z"], fields["deck_pitch"]
        gap = touchdown_gap(h, z, self.closure_speed * d, pitch)
        on_deck = d >= d_r
        ramp = float(touchdown_gap(float(np.interp(d_r, d, h)), z, self.ramp_dx, pitch))
        return min(float(gap[on_deck].min()) if on_deck.any() else math.inf, ramp)


def approach_geometry(env: Any) -> dict[str, Any]:
    """Glideslope [deg], aircraft sink rate [m/s], closure speed [m/s], ramp_dx [m], the ramp
    crossing's time-to-go [s], the wave-off manoeuvre and the touchdown search [s] of the env,
    where exposed."""
    base = unwrapped(env)
    out: dict[str, Any] = {}
    approach = getattr(base, "approach", None)
    geometry = getattr(base, "geometry", None)
    if approach is not None:
        if hasattr(approach, "glideslope_deg"):
            out["glideslope_deg"] = float(approach.glideslope_deg)
        if hasattr(approach, "sink_rate"):
            out["aircraft_sink_rate"] = float(approach.sink_rate)
        if hasattr(approach, "closure_speed"):
            out["closure_speed"] = float(approach.closure_speed)
    if geometry is not None and hasattr(geometry, "ramp_dx"):
        out["ramp_dx"] = float(geometry.ramp_dx)
    if hasattr(base, "ramp_time_to_go"):
        out["ramp_time_to_go"] = float(base.ramp_time_to_go)
    if hasattr(base, "manoeuvre"):
        out["manoeuvre"] = base.manoeuvre
    config = getattr(base, "config", None)
    if hasattr(config, "touchdown_search_s"):
        out["late_s"] = float(config.touchdown_search_s)
    return out


class AlwaysLand(Agent):
    """Never waves off (the lower baseline); in ``DeckLandingRotorcraft-v0`` it calls "land now"
    at the first hover moment and never aborts (always land now)."""

    name = "always-land"

    def __init__(self) -> None:
        self.layout: Any | None = None
        self.kind = FIXED_WING

    def bind(self, env: Any) -> None:
        self.kind = env_kind(env)
        self.layout = unwrapped(env).layout if self.kind == ROTORCRAFT else None

    def act(self, obs: Any) -> int:
        if self.kind == ROTORCRAFT and phase_of(obs, self.layout) == "hover":
            return LAND_NOW
        return CONTINUE

    def __repr__(self) -> str:
        return "AlwaysLand()"


class RandomAgent(Agent):
    """Waves off with probability ``p_wave_off`` at each decision step.

    Reproducible per episode: :meth:`reset` with an episode seed draws from
    ``SeedSequence([seed, episode_seed])``, so results do not depend on which process or in what
    order episodes run.
    """

    name = "random"

    def __init__(self, seed: int = 0, p_wave_off: float = 0.02) -> None:
        if not 0.0 <= p_wave_off <= 1.0:
            raise ValueError(f"p_wave_off must be in [0, 1], got {p_wave_off}")
        self.seed = int(seed)
        self.p_wave_off = float(p_wave_off)
        self.rng = np.random.default_rng(self.seed)

    def reset(self, seed: int | None = None) -> None:
        entropy = [self.seed] if seed is None else [self.seed, int(seed)]
        self.rng = np.random.default_rng(np.random.SeedSequence(entropy))

    def act(self, obs: Any) -> int:
        return WAVE_OFF if self.rng.random() < self.p_wave_off else CONTINUE

    def __repr__(self) -> str:
        return f"RandomAgent(seed={self.seed}, p_wave_off={self.p_wave_off})"
