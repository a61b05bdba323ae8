"""The rotorcraft recovery's physics: parameters, limits, rewards, the aircraft's paths and the
deck contact, and the outcome classification.

Sources (``../shared/reference/ship-and-approach-facts.md``, *facts*, section "Rotorcraft and
VTOL-UAV recovery on a small ship", unless a value says otherwise):

- procedure: an approach to a hover over the flight deck, a "land now" call when the deck is
  judged quiescent, a descent from the hover height, and securing (harpoon, grid or deck lock)
  within a few seconds of touchdown;
- illustrative parameters, all *assumed* in the facts ("for a model, not test values"): hover
  4-5 m above the spot (:data:`HOVER_FLOOR_M`, 4.5 m: the lowest hover), descent about
  0.9 m/s, reaction latency about 0.7 s, securing window about 2 s; touchdown limits of order
  sink 3 m/s relative to the deck, roll 5 deg, pitch 3 deg (the STANAG 4154 significant
  amplitudes, "Landing limits and approach parameters");
- everything else here has no source and is *assumed*: the approach (10 s along a 3 deg path
  at 10 kn relative to the ship), the hover set by the sea (:func:`sea_hover_height`: the
  significant deck-heave amplitude at the spot plus :data:`HOVER_CLEARANCE_M`, 2 m), the
  descent rate of the env's default, 1.2 m/s (faster than the facts' 0.9 m/s: a shorter
  exposure to the deck's motion), the hover budget (60 s of fuel for waiting), the cost of
  time (:data:`TIME_COST_PER_S`, 0.01 per second), the abort manoeuvre (0.7 s latency like the
  land-now call, then 1.5 m/s^2 upward to a 2 m/s climb back to the hover), the securing
  limits (the touchdown's attitude limits), the floor of the descent (10 m below the mean
  deck; our records' deck point stays within +-8 m).

Hover height set by the sea (:func:`sea_hover_height`). A pilot hovers clear of the deck's
motion: the hover is ``max(HOVER_FLOOR_M, 2 sigma_z + hover_clearance_m)``, ``sigma_z`` the
RMS (about its mean) of the deck height at the spot. ``2 sigma_z`` is the significant single
amplitude of the deck heave (for a narrow-band Gaussian process the significant double
amplitude is ``4 sigma``, as ``Hs = 4 sqrt(m0)``, facts "Sea states"; half of it is the single
amplitude, the convention of the facts' STANAG figures, "Landing limits"). ``sigma_z`` is the
*measured* deck height (what the ship's motion reference unit gives, not the truth) over the
whole record, computed once per record by the scenario builder
(:func:`deck_env.rotorcraft.scenario.record_hover_height`): the sea state a landing officer
would have judged before the recovery; within a record the hover is constant.

Geometry. The aircraft is over the landing spot (the deck geometry's target point) from the
first hover moment on; its wheel height ``h`` is measured above the spot's *mean* height in the
ship's mean frame: it holds its hover in that frame and does not chase the deck's heave
("don't chase the deck"; the facts' hover is fixed like the fixed-wing glideslope). The deck
at the spot is ``z(t)`` (``deck_env.forecasts.true_deck``: ``heave + y sin(roll) - x
sin(pitch)``, facts "Coordinates"). Contact is the first time the gap ``h - z`` reaches zero,
found on a row's samples and refined linearly between the two samples around the sign change
(as the fixed-wing solver does); the deck slope under the gear and horizontal drift are not
modelled. At contact the relative sink rate is the aircraft's own sink plus the deck's upward
velocity ``vz``.

Paths (``d``: time from now [s]):

- hover: ``h = hover_height_m``, sink 0. The deck rising to the hovering aircraft (before any
  call, or back in the hover after an abort) is its own unsafe outcome, ``hover_contact``
  (:data:`HOVER_CONTACT`): an uncommanded contact, known at contact whatever its sink and
  attitude (the aircraft was not landing);
- descent after a land-now call ``e`` seconds ago: ``h = hover_height - descent_rate *
  max(d + e - reaction_latency_s, 0)``;
- abort: on the descent path for the abort's latency, then climbing
  (:func:`deck_env.touchdown.wave_off_path`, the shared climb manoeuvre) until back at the hover
  height, then hovering. A contact before that is the abort's outcome ("an abort too late
  still touches down").

Classification of a landing (:func:`classify`), strict limits as in
:func:`deck_env.touchdown.classify`: ``hard_landing`` (relative sink above ``max_sink_rate``),
else ``attitude_exceeded`` (``|roll|`` or ``|pitch|`` at contact above its limit), else
``not_secured`` (``|roll|`` or ``|pitch|`` above the securing limits at any time in the
``securing_s`` after contact), else ``secured``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from deck_env.approach import KNOT, WaveOffManoeuvre
from deck_env.touchdown import (
    RowBatch,
    first_contact,
    interp_rows,
    touchdown_gap,
    touchdown_sink,
    wave_off_path,
)
from predictor.base import check_nonneg, check_positive

__all__ = [
    "ABORTED", "ATTITUDE_EXCEEDED", "HARD_LANDING", "HOVER_CLEARANCE_M", "HOVER_CONTACT",
    "HOVER_FLOOR_M", "NOT_SECURED", "OUTCOMES", "PHASES", "RECOVERY_OUTCOMES", "SECURED",
    "TIMEOUT", "TIME_COST_PER_S", "UNSAFE_CODES", "UNSAFE_OUTCOMES", "ContactBatch",
    "RotorcraftLimits", "RotorcraftModel", "RotorcraftRewards", "abort_path", "classify",
    "descent_path", "resolution_time", "sea_hover_height", "solve_contact", "within_limits",
]

OUTCOMES: tuple[str, ...] = (
    "secured", "hard_landing", "attitude_exceeded", "not_secured", "aborted", "timeout",
    "hover_contact",
)
SECURED, HARD_LANDING, ATTITUDE_EXCEEDED, NOT_SECURED, ABORTED, TIMEOUT, HOVER_CONTACT = range(7)
#: Unsafe outcomes (each a landing in the per-landing rates; ``hover_contact``, the deck rising
#: to the hovering aircraft, is no landing the aircraft chose but counts as one there).
UNSAFE_OUTCOMES: frozenset[str] = frozenset({"hard_landing", "attitude_exceeded", "not_secured",
                                             "hover_contact"})
UNSAFE_CODES: tuple[int, ...] = (HARD_LANDING, ATTITUDE_EXCEEDED, NOT_SECURED, HOVER_CONTACT)
#: The lowest hover [m above the spot's mean]: the facts' "hover 4-5 m above the spot"
#: (illustrative, *assumed* there), the hover of a calm sea (:func:`sea_hover_height`).
HOVER_FLOOR_M = 4.5
#: Clearance [m] of the hover set by the sea above the deck's significant heave amplitude at
#: the spot (:func:`sea_hover_height`; *assumed*: no source gives one).
HOVER_CLEARANCE_M = 2.0
#: Cost of time per second of the episode: the env's default ``reward_per_second`` is its
#: negative and the evaluation's rotorcraft ``c_time`` (``agents.evaluation.
#: rotorcraft_costs``) is it (*assumed*: no source gives a cost ratio; at 0.01/s a minute of
#: hover costs 0.6, about 12 aborts, 6 % of an unsafe landing).
TIME_COST_PER_S = 0.01
#: The outcome that recovers the aircraft.
RECOVERY_OUTCOMES: frozenset[str] = frozenset({"secured"})
#: ``info["phase"]`` values, in order (the observation's one-hot ``phase`` field).
PHASES: tuple[str, ...] = ("approach", "hover", "descent", "securing")
#: Code of a row whose aircraft never met the deck within the search.
NO_CONTACT = -1


def _finite(name: str, v: Any) -> None:
    """A finite real number, any sign (bounded ones: ``predictor.base.check_positive``)."""
    if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v)):
        raise ValueError(f"{name} must be a finite number, got {v!r}")


@dataclasses.dataclass(frozen=True)
class RotorcraftModel:
    """The recovery's parameters (module docstring: sources; all *assumed*).

    hover_height_m: 4.5 m wheel height above the spot's mean height (facts: 4-5 m); the env's
        default sets it per record from the sea (:func:`sea_hover_height`).
    descent_rate: 0.9 m/s after the call and the latency (facts: about 0.9 m/s; the env's
        default is 1.2 m/s, *assumed*).
    reaction_latency_s: 0.7 s from the call to the start of the descent (facts: about 0.7 s).
    securing_s: 2.0 s after contact during which the deck must stay within the securing limits
        (facts: about 2 s).
    descent_floor_m: 10 m: the descent's search ends this far below the spot's mean height (no
        contact by then is an error on the true deck; *assumed*, our records stay within 8 m).
    approach_time_s: 10 s from the episode's start to the hover (*assumed*).
    approach_speed_kn, approach_glideslope_deg: 10 kn along a 3 deg path to the hover point
        (*assumed*; facts: "often along a glide-slope indicator's path"); they give only the
        height shown during the approach (no contact is modelled before the hover: the aircraft
        is aft of and above the deck).
    hover_budget_s: 120 s of hover (fuel) from the first hover moment; still airborne in the
        hover after it is a timeout (*assumed*; the env's default is 60 s, *assumed*).
    abort: the abort manoeuvre (a :class:`deck_env.approach.WaveOffManoeuvre`): 0.7 s latency,
        1.5 m/s^2 upward, 2 m/s climb back to the hover height (*assumed*).
    """

    hover_height_m: float = 4.5
    descent_rate: float = 0.9
    reaction_latency_s: float = 0.7
    securing_s: float = 2.0
    descent_floor_m: float = 10.0
    approach_time_s: float = 10.0
    approach_speed_kn: float = 10.0
    approach_glideslope_deg: float = 3.0
    hover_budget_s: float = 120.0
    abort: WaveOffManoeuvre = WaveOffManoeuvre(delay_s=0.7, accel=1.5, max_climb=2.0)

    def __post_init__(self) -> None:
        for name in ("hover_height_m", "descent_rate", "descent_floor_m", "approach_time_s",
                     "approach_speed_kn", "hover_budget_s"):
            check_positive(name, getattr(self, name))
        for name in ("reaction_latency_s", "securing_s"):
            check_nonneg(name, getattr(self, name))
        check_positive("approach_glideslope_deg", self.approach_glideslope_deg)
        if self.approach_glideslope_deg >= 45.0:
            raise ValueError(f"approach_glideslope_deg must be below 45 deg, got "
                             f"{self.approach_glideslope_deg}")
        if not isinstance(self.abort, WaveOffManoeuvre):
            raise ValueError(f"abort must be a WaveOffManoeuvre, got {self.abort!r}")

    @property
    def search_s(self) -> float:
        """Longest descent [s after the call]: the latency and the fall to the floor."""
        return self.reaction_latency_s + (self.hover_height_m + self.descent_floor_m) / (
            self.descent_rate)

    @property
    def abort_return_s(self) -> float:
        """Longest abort [s after its call]: called at the floor, it sinks on for its latency,
        then climbs back to the hover height."""
        m = self.abort
        u0 = -self.descent_rate
        gain = self.hover_height_m + self.descent_floor_m + self.descent_rate * m.delay_s
        t_cap = max((m.max_climb - u0) / m.accel, 0.0)
        dist_cap = u0 * t_cap + 0.5 * m.accel * t_cap * t_cap
        if gain <= dist_cap:
            t = (-u0 + math.sqrt(u0 * u0 + 2.0 * m.accel * gain)) / m.accel
        else:
            t = t_cap + (gain - dist_cap) / m.max_climb
        return m.delay_s + t

    def approach_height(self, time_to_hover: float | np.ndarray) -> Any:
        """Wheel height [m above the spot's mean] on the approach path, ``time_to_hover`` s
        before the hover."""
        speed = self.approach_speed_kn * KNOT
        return self.hover_height_m + speed * np.maximum(time_to_hover, 0.0) * math.tan(
            math.radians(self.approach_glideslope_deg))


@dataclasses.dataclass(frozen=True)
class RotorcraftLimits:
    """Touchdown and securing limits (strict: a value at a limit is safe).

    max_sink_rate: 3.0 m/s relative to the deck (facts: of order 3 m/s, *assumed*).
    max_roll, max_pitch: 5 and 3 deg at contact (facts: STANAG 4154 RMS limits 2.5 and 1.5
        deg as single significant amplitudes; using them as instantaneous limits is a
        modelling choice, stated).
    secure_max_roll, secure_max_pitch: the limits during the securing window; ``None``: the
        touchdown's (*assumed*).
    """

    max_sink_rate: float = 3.0
    max_roll: float = 5.0
    max_pitch: float = 3.0
    secure_max_roll: float | None = None
    secure_max_pitch: float | None = None

    def __post_init__(self) -> None:
        for name in ("max_sink_rate", "max_roll", "max_pitch", "secure_max_roll",
                     "secure_max_pitch"):
            if getattr(self, name) is not None:
                check_positive(name, getattr(self, name))

    @property
    def secure_roll(self) -> float:
        return float(self.max_roll if self.secure_max_roll is None else self.secure_max_roll)

    @property
    def secure_pitch(self) -> float:
        return float(self.max_pitch if self.secure_max_pitch is None else self.secure_max_pitch)


@dataclasses.dataclass(frozen=True)
class RotorcraftRewards:
    """Reward per event, as the fixed-wing env's (``deck_env.approach.Rewards``): secured +1;
    an abort -0.05 (a wave-off); unsafe -10; a timeout -1 (an exhausted budget, added to the
    last event's reward when an abort ends after the budget); ``per_second`` (default
    ``-TIME_COST_PER_S``, -0.01, *assumed*) added for every second of the episode: a cost of
    time, so that waiting in the hover is not free."""

    secured: float = 1.0
    abort: float = -0.05
    unsafe: float = -10.0
    timeout: float = -1.0
    per_second: float = -TIME_COST_PER_S

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _finite(f"reward_{f.name}", getattr(self, f.name))


def sea_hover_height(deck_z: np.ndarray, clearance_m: float = HOVER_CLEARANCE_M,
                     floor_m: float = HOVER_FLOOR_M) -> float:
    """The hover height set by the sea [m above the spot's mean] (module docstring):
    ``max(floor_m, 2 * RMS(deck_z - mean) + clearance_m)`` of a deck-height series at the spot
    (the measured record's, :func:`deck_env.rotorcraft.scenario.record_hover_height`).
    ``ValueError`` for a negative clearance, a floor <= 0 or a series without finite values."""
    check_nonneg("hover_clearance_m", clearance_m)
    check_positive("hover_floor_m", floor_m)
    z = np.asarray(deck_z, dtype=np.float64).ravel()
    z = z[np.isfinite(z)]
    if z.size < 2:
        raise ValueError(f"the deck height series needs at least two finite samples for the "
                         f"hover height set by the sea, got {z.size}")
    significant = 2.0 * float(np.std(z))
    return max(float(floor_m), significant + float(clearance_m))


# ---------------------------------------------------------------------------- paths
def descent_path(d: np.ndarray, model: RotorcraftModel,
                 elapsed: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Wheel height [m] and sink rate [m/s, + down] at times ``d`` from now of an aircraft
    whose land-now call was ``elapsed`` seconds ago (per row: ``(m, 1)`` against ``d`` of
    ``(m, n)``; 0: the call is now)."""
    s = np.asarray(d, dtype=np.float64) + np.asarray(elapsed, dtype=np.float64)
    falling = s - model.reaction_latency_s
    h = model.hover_height_m - model.descent_rate * np.maximum(falling, 0.0)
    sink = np.where(falling > 0.0, model.descent_rate, 0.0)
    return h, np.broadcast_to(sink, h.shape).astype(np.float64)


def abort_path(d: np.ndarray, height: np.ndarray, sink: np.ndarray,
               model: RotorcraftModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(height, sink, d_back)`` of an abort called at ``d = 0`` on rows ``d`` ``(m, n)``
    (uniform, increasing, holding ``d = abort.delay_s``) of a path ``height``/``sink``: the
    path until the latency is over, then the shared climb (:func:`deck_env.touchdown.
    wave_off_path`) until the hover height, then hovering. ``d_back`` ``(m,)``: when the
    aircraft is back at the hover height (``inf`` if not within the row)."""
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    m, n = d.shape
    height = np.broadcast_to(np.asarray(height, dtype=np.float64), (m, n))
    sink = np.broadcast_to(np.asarray(sink, dtype=np.float64), (m, n))
    h_climb, s_climb = wave_off_path(d, np.zeros(m), height, sink, model.abort)
    hh = model.hover_height_m
    t0 = model.abort.delay_s
    back = (d > t0) & (h_climb >= hh - 1e-12)
    has = back.any(axis=1)
    i1 = np.argmax(back, axis=1)
    i0 = np.maximum(i1 - 1, 0)
    r = np.arange(m)
    h0, h1 = h_climb[r, i0], h_climb[r, i1]
    rise = h1 - h0
    frac = np.where((i1 > i0) & (rise > 0), (hh - h0) / np.where(rise > 0, rise, 1.0), 0.0)
    d_back = d[r, i0] + np.clip(frac, 0.0, 1.0) * (d[r, i1] - d[r, i0])
    d_back = np.where(has, np.maximum(d_back, 0.0), np.inf)
    after = d >= d_back[:, None]
    return (np.where(after, hh, np.minimum(h_climb, hh)), np.where(after, 0.0, s_climb),
            d_back)


# ---------------------------------------------------------------------------- contact
@dataclasses.dataclass(frozen=True)
class ContactBatch(RowBatch):
    """The deck contact of a batch of rows (arrays ``(m,)``).

    ``d``: contact time [s from the row's reference]; ``sink_rate``: relative sink at contact
    [m/s, + closing]; ``roll``, ``pitch``: deck attitude then [deg]; ``contact``: False if the
    aircraft never met the deck within the search (the other quantities are then those at the
    search's end); ``secure_roll``, ``secure_pitch``: the largest ``|roll|``, ``|pitch|`` from
    contact to ``securing_s`` after it (over the row's samples in that window and its
    interpolated ends); ``min_clearance``: the least gap over the search up to contact (<= 0
    with contact); ``d_break``: the first time in the securing window at which the securing
    limits were exceeded (NaN: never, or not asked for).
    """

    d: np.ndarray
    sink_rate: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    contact: np.ndarray
    secure_roll: np.ndarray
    secure_pitch: np.ndarray
    min_clearance: np.ndarray
    d_break: np.ndarray

    def as_dict(self, i: int, t_ref: float) -> dict[str, Any]:
        """Row ``i`` as the ``info["touchdown"]`` dictionary (Python numbers; ``time_s`` is
        ``t_ref + d``)."""
        return {
            "sink_rate": float(self.sink_rate[i]),
            "roll": float(self.roll[i]),
            "pitch": float(self.pitch[i]),
            "secure_roll": float(self.secure_roll[i]),
            "secure_pitch": float(self.secure_pitch[i]),
            "time_s": float(t_ref + self.d[i]),
            "contact": bool(self.contact[i]),
        }


def solve_contact(
    d: np.ndarray,
    z: np.ndarray,
    vz: np.ndarray,
    roll: np.ndarray,
    pitch: np.ndarray,
    height: np.ndarray,
    sink: np.ndarray,
    *,
    d_min: np.ndarray | float = 0.0,
    d_max: np.ndarray | float | None = None,
    securing_s: float = 0.0,
    secure_limits: tuple[float, float] | None = None,
    clearance: bool = True,
) -> ContactBatch:
    """The first contact of each row (module docstring).

    ``d`` ``(m, n)`` (or ``(n,)``): uniform, increasing sample times [s]; ``z``, ``vz``,
    ``roll``, ``pitch``: the deck at the spot on them (broadcastable); ``height``, ``sink``:
    the aircraft's path. The search runs over ``d_min <= d <= d_max`` (per row or scalar); a
    crossing between the last sample before ``d_min`` and the first after it is placed at
    ``d_min``. ``secure_limits = (roll, pitch)`` also gives ``d_break``. ``securing_s = 0``
    makes the securing maxima the values at contact; ``clearance=False`` skips
    ``min_clearance`` (NaN), for speed where it is not used.
    """
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    shape = np.broadcast_shapes(d.shape, *(np.shape(a) for a in (z, vz, roll, pitch, height,
                                                                  sink)))
    if len(shape) == 1:
        shape = (1, shape[0])
    m, n = shape
    if n < 2:
        raise ValueError(f"a contact row needs at least two samples, got {n}")
    d = np.broadcast_to(d, shape)
    z, vz, roll, pitch, height, sink = (np.broadcast_to(np.asarray(a, dtype=np.float64), shape)
                                        for a in (z, vz, roll, pitch, height, sink))
    lo = np.broadcast_to(np.asarray(d_min, dtype=np.float64), (m,))
    gap = touchdown_gap(height, z)
    valid = d >= lo[:, None] - 1e-12
    if d_max is not None:
        hi = np.broadcast_to(np.asarray(d_max, dtype=np.float64), (m,))
        valid &= d <= hi[:, None] + 1e-9
    idx = np.arange(n)[None, :]
    last = np.where(valid.any(axis=1), n - 1 - np.argmax(valid[:, ::-1], axis=1), 0)
    contact, i0, i1, frac = first_contact(gap, valid, last)
    r = np.arange(m)
    span = d[r, i1] - d[r, i0]
    f_lo = np.where(span > 0, (lo - d[r, i0]) / np.where(span > 0, span, 1.0), 0.0)
    frac = np.clip(np.maximum(frac, np.where(contact, f_lo, 0.0)), 0.0, 1.0)

    def at(a: np.ndarray) -> np.ndarray:
        return a[r, i0] + frac * (a[r, i1] - a[r, i0])

    d_td = at(d)
    roll_td, pitch_td = at(roll), at(pitch)
    sink_td = touchdown_sink(at(sink), at(vz))
    if clearance:
        upto = valid & (idx <= i1[:, None])
        min_gap = np.where(upto, gap, np.inf).min(axis=1)
        min_clearance = np.where(contact, np.minimum(min_gap, 0.0), min_gap)
    else:
        min_clearance = np.full(m, np.nan)
    if securing_s == 0.0 and secure_limits is None:
        return ContactBatch(d=d_td, sink_rate=sink_td, roll=roll_td, pitch=pitch_td,
                            contact=contact, secure_roll=np.abs(roll_td),
                            secure_pitch=np.abs(pitch_td), min_clearance=min_clearance,
                            d_break=np.full(m, np.nan))

    end = d_td + securing_s
    window = (d > d_td[:, None]) & (d <= end[:, None] + 1e-9)
    ar, ap = np.abs(roll), np.abs(pitch)
    roll_end, pitch_end = np.abs(interp_rows(d, roll, end)), np.abs(interp_rows(d, pitch, end))
    secure_roll = np.maximum.reduce([np.abs(roll_td), roll_end,
                                     np.where(window, ar, 0.0).max(axis=1)])
    secure_pitch = np.maximum.reduce([np.abs(pitch_td), pitch_end,
                                      np.where(window, ap, 0.0).max(axis=1)])
    d_break = np.full(m, np.nan)
    if secure_limits is not None:
        lr, lp = secure_limits
        over = window & ((ar > lr) | (ap > lp))
        first = np.where(over.any(axis=1), d[r, np.argmax(over, axis=1)], np.nan)
        at_end = (roll_end > lr) | (pitch_end > lp)
        at_td = (np.abs(roll_td) > lr) | (np.abs(pitch_td) > lp)
        d_break = np.where(at_td, d_td, np.where(np.isfinite(first), first,
                                                 np.where(at_end, end, np.nan)))
    return ContactBatch(d=d_td, sink_rate=sink_td, roll=roll_td, pitch=pitch_td,
                        contact=contact, secure_roll=secure_roll, secure_pitch=secure_pitch,
                        min_clearance=min_clearance, d_break=d_break)


def classify(batch: ContactBatch, limits: RotorcraftLimits) -> np.ndarray:
    """Outcome code (index into :data:`OUTCOMES`) of each contact, by this precedence:
    ``hard_landing`` (sink above ``max_sink_rate``), ``attitude_exceeded`` (``|roll|`` above
    ``max_roll`` or ``|pitch|`` above ``max_pitch`` at contact), ``not_secured`` (the
    securing window's largest ``|roll|``/``|pitch|`` above the securing limits), else
    ``secured``; ``NO_CONTACT`` (-1) for rows without contact. Strict: a value at a limit is
    safe."""
    codes = np.full(len(batch), SECURED, dtype=np.int8)
    codes[(batch.secure_roll > limits.secure_roll)
          | (batch.secure_pitch > limits.secure_pitch)] = NOT_SECURED
    codes[(np.abs(batch.roll) > limits.max_roll)
          | (np.abs(batch.pitch) > limits.max_pitch)] = ATTITUDE_EXCEEDED
    codes[batch.sink_rate > limits.max_sink_rate] = HARD_LANDING
    codes[~batch.contact] = NO_CONTACT
    return codes


def resolution_time(batch: ContactBatch, codes: np.ndarray, securing_s: float) -> np.ndarray:
    """When each contact's outcome is known [s, as ``batch.d``]: at contact for a hard landing
    or an attitude exceeded, at ``d_break`` for not secured, ``securing_s`` after contact when
    secured (NaN without contact)."""
    out = np.where(codes == NOT_SECURED, batch.d_break, batch.d)
    out = np.where(codes == SECURED, batch.d + securing_s, out)
    return np.where(codes == NO_CONTACT, np.nan, out)


def within_limits(vz: np.ndarray, roll: np.ndarray, pitch: np.ndarray,
                  limits: RotorcraftLimits, descent_rate: float) -> np.ndarray:
    """Whether a contact at each instant, descending at ``descent_rate``, would be within the
    touchdown limits: ``descent_rate + vz <= max_sink_rate`` and the attitude limits (the
    quiescent-period criterion of the observation)."""
    return ((touchdown_sink(descent_rate, np.asarray(vz)) <= limits.max_sink_rate)
            & (np.abs(roll) <= limits.max_roll) & (np.abs(pitch) <= limits.max_pitch))
