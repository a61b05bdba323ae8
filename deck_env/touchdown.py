"""Touchdown solver and outcome classification.

The hook flies in the ship's *mean* frame. With ``d = t - t_nominal`` (time relative to the
nominal touchdown time), its position along the deck relative to the target point is
``x_a(d) = V d`` (``V``: closure speed), and its height above the mean deck ``h_a(d)``:

* on the glideslope, ``h_a(d) = -V tan(gs) d`` (0 at the target at ``d = 0``), plus the
  aircraft's own glidepath-tracking error where the env disperses it
  (:class:`deck_env.approach.AircraftDispersion`);
* in a wave-off called at ``d_c`` (:func:`wave_off_path`, :class:`deck_env.approach.
  WaveOffManoeuvre`): on its path until ``d_c + tau``, then accelerating upward at ``a`` until
  its climb rate reaches ``c``. The altitude lost below the path after the call is
  ``w0 tau + w0^2 / (2 a)`` for a sink rate ``w0`` (facts, "Wave-off manoeuvre").

The deck under the aircraft (on the target's line, y = target_y) is, from the rigid-body formula
``z = heave + y sin(roll) - x sin(pitch)`` (facts, "Coordinates")::

    z_deck(x, t) = z_T(t) - x sin(pitch(t))     (z_T: deck height at the target point)

Touchdown is the first time the gap ``h_a - z_deck(x_a, t)`` reaches zero after the hook has
passed the ramp (there is no deck aft of it), found on the samples of a row and refined by
linear interpolation between the two samples that bracket the sign change. At that instant the
relative sink rate is the aircraft's sink ``w_a = -dh_a/dt`` plus the upward velocity of the deck
point under it::

    sink = w_a + vz_T - x cos(pitch) pitch'

The hook-to-ramp clearance is the gap at the instant the aircraft passes the ramp
(``x_a = ramp_dx``); ``min_clearance`` is the smallest of it and the gaps after it (how close the
hook came to the ramp or the deck; <= 0 where it met the deck). A constant deck offset ``z0``
shifts the touchdown point on the glideslope by ``-z0 / tan(gs)`` (short when the deck is high).

Classification (:func:`classify`): the hook meeting the ramp (clearance below 0) is a ramp
strike; passing it by less than the LSO's 10 ft minimum is its own unsafe outcome
(``low_ramp_clearance``); a hook touching down after the ramp engages the next wire ahead of
it, so a short touchdown with positive clearance is a low (1-wire) trap, not a strike (facts,
"Wave-off manoeuvre, ramp geometry, dispersion"); a touchdown beyond the last wire, or no
contact within the search, is a bolter; limits exceeded at contact are unsafe whatever the
point.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from deck_env.approach import ApproachModel, LandingLimits, WaveOffManoeuvre

OUTCOMES: tuple[str, ...] = (
    "trap",
    "bolter",
    "hard_landing",
    "ramp_strike",
    "attitude_exceeded",
    "wave_off",
    "low_ramp_clearance",
    "touch_and_go",
)
UNSAFE_OUTCOMES: frozenset[str] = frozenset(
    {"hard_landing", "ramp_strike", "attitude_exceeded", "low_ramp_clearance"})
#: Landings that are not unsafe.
SAFE_LANDING_OUTCOMES: frozenset[str] = frozenset({"trap", "bolter"})
#: Outcomes that cost and use an approach as a bolter does (the harness's bolter count): the
#: bolter and the ``touch_and_go``, a wave-off whose hook met the deck (or came within the
#: wave-off margin of it) and flew on: never a trap, not a landing.
BOLTER_OUTCOMES: frozenset[str] = frozenset({"bolter", "touch_and_go"})
OUTCOME_CODES: dict[str, int] = {name: i for i, name in enumerate(OUTCOMES)}
(TRAP, BOLTER, HARD_LANDING, RAMP_STRIKE, ATTITUDE_EXCEEDED, WAVE_OFF, LOW_RAMP_CLEARANCE,
 TOUCH_AND_GO) = range(8)
#: Codes of the unsafe outcomes, for vectorised tests (``np.isin(codes, UNSAFE_CODES)``).
UNSAFE_CODES: tuple[int, ...] = (HARD_LANDING, RAMP_STRIKE, ATTITUDE_EXCEEDED, LOW_RAMP_CLEARANCE)


class RowBatch:
    """Base of the frozen dataclasses whose fields are ``(m,)`` arrays, one entry per row of a
    batch solve (:class:`TouchdownBatch`, the rotorcraft's ``ContactBatch``)."""

    d: np.ndarray

    def __len__(self) -> int:
        return int(self.d.shape[0])

    def row(self, i: int) -> Any:
        """The ``i``-th row as a batch of one (the same class)."""
        return type(self)(**{f.name: getattr(self, f.name)[i : i + 1]
                             for f in dataclasses.fields(self)})


@dataclasses.dataclass(frozen=True)
class TouchdownBatch(RowBatch):
    """Touchdown quantities of a batch of approaches (arrays of shape ``(m,)``).

    ``d``: touchdown time relative to the nominal touchdown time [s]; ``touchdown_x``: along the
    deck relative to the target point [m, + forward]; ``sink_rate``: relative sink rate [m/s,
    + closing]; ``roll``, ``pitch``: deck attitude at touchdown [deg]; ``ramp_clearance``: hook
    height above the ramp when passing it [m] (NaN if the ramp was passed before the row's first
    sample); ``contact``: False if the hook never met the deck within the row (then the other
    quantities are those at the row's last sample); ``min_clearance``: the least of the ramp
    clearance and the hook's height above the deck after the ramp [m] (<= 0 with contact).
    """

    d: np.ndarray
    touchdown_x: np.ndarray
    sink_rate: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    ramp_clearance: np.ndarray
    contact: np.ndarray
    min_clearance: np.ndarray

    def as_dict(self, i: int, t_nominal: float) -> dict[str, Any]:
        """One approach's touchdown as the ``info["touchdown"]`` dictionary (Python floats)."""
        return {
            "sink_rate": float(self.sink_rate[i]),
            "touchdown_x": float(self.touchdown_x[i]),
            "ramp_clearance": float(self.ramp_clearance[i]),
            "roll": float(self.roll[i]),
            "pitch": float(self.pitch[i]),
            "time_s": float(t_nominal + self.d[i]),
            "contact": bool(self.contact[i]),
        }


def _rows(a: Any, shape: tuple[int, int]) -> np.ndarray:
    return np.broadcast_to(np.asarray(a, dtype=np.float64), shape)


def touchdown_gap(height: Any, z: Any, x: Any = None, pitch: Any = None) -> Any:
    """The hook's height above the deck under it [m], ``x`` [m, + forward] from the target
    point whose height is ``z``: ``height - (z - x sin(pitch))`` (pitch [deg]; without ``x``,
    ``z`` is the deck under the aircraft itself: the rotorcraft's spot)."""
    return height - (z if x is None else z - x * np.sin(np.deg2rad(pitch)))


def touchdown_sink(sink: Any, vz: Any, x: Any = None, pitch: Any = None,
                   pitch_rate: Any = None) -> Any:
    """Relative sink rate [m/s, + closing]: the aircraft's ``sink`` plus the upward velocity of
    the deck point under it, ``vz - x cos(pitch) pitch'`` (pitch [deg], rate [deg/s]; without
    ``x``, ``vz`` is that point's own)."""
    if x is None:
        return sink + vz
    return sink + (vz - x * np.cos(np.deg2rad(pitch)) * np.deg2rad(pitch_rate))


def interp_rows(d: np.ndarray, a: np.ndarray, x: Any) -> np.ndarray:
    """Row-wise linear interpolation of ``a`` ``(m, n)`` on uniform rows ``d`` at ``x``
    ``(m,)`` (or a scalar; clamped to each row)."""
    m, n = d.shape
    step = d[:, 1] - d[:, 0]
    fi = np.clip((x - d[:, 0]) / step, 0.0, n - 1)
    i0 = np.minimum(np.floor(fi).astype(np.int64), n - 2)
    w = fi - i0
    r = np.arange(m)
    return a[r, i0] + w * (a[r, i0 + 1] - a[r, i0])


def first_contact(gap: np.ndarray, valid: np.ndarray, last: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(contact, i0, i1, frac)`` of rows of gaps ``(m, n)``: whether the gap reaches zero on
    a ``valid`` sample, the samples bracketing the first such one (``last`` without contact)
    and the linear crossing's fraction between them (1 where not bracketed; not clipped)."""
    hit = (gap <= 0.0) & valid
    contact = hit.any(axis=1)
    i1 = np.where(contact, np.argmax(hit, axis=1), last)
    i0 = np.maximum(i1 - 1, 0)
    r = np.arange(gap.shape[0])
    g0, g1 = gap[r, i0], gap[r, i1]
    denom = g0 - g1
    bracketed = contact & (i1 > i0) & (denom > 0)
    return contact, i0, i1, np.where(bracketed, g0 / np.where(denom > 0, denom, 1.0), 1.0)


def glide_path(d: np.ndarray, approach: ApproachModel) -> tuple[np.ndarray, np.ndarray]:
    """Hook height above the mean deck [m] and sink rate [m/s, + down] on the glideslope."""
    d = np.asarray(d, dtype=np.float64)
    return -approach.sink_rate * d, np.full(d.shape, approach.sink_rate)


def wave_off_path(
    d: np.ndarray,
    d_call: np.ndarray | float,
    height: np.ndarray,
    sink: np.ndarray,
    manoeuvre: WaveOffManoeuvre,
    start: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The hook's height [m] and sink rate [m/s, + down] on rows ``d`` (``(m, n)``, uniformly
    spaced, increasing) when a wave-off is called at ``d_call`` (per row) on a path given by
    ``height`` and ``sink`` (same shape).

    Until ``d_call + delay_s`` the aircraft stays on its path; from there its vertical velocity
    ``u = -sink`` grows at ``accel`` until ``max_climb`` (a climb already faster than that is
    kept). The path's height and vertical velocity at ``d_call + delay_s`` are interpolated from
    the row, or given as ``start = (h0, u0)`` (per row) when that time lies outside the row.
    """
    if _one_row(d, height, sink) and np.ndim(d_call) == 0:
        return _wave_off_one_row(d, float(d_call), height, sink, manoeuvre, start)
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    m, n = d.shape
    height = _rows(height, (m, n))
    sink = _rows(sink, (m, n))
    t0 = np.broadcast_to(np.asarray(d_call, dtype=np.float64), (m,)) + manoeuvre.delay_s
    if start is None:
        h0, u0 = interp_rows(d, height, t0), -interp_rows(d, sink, t0)
    else:
        h0, u0 = (np.broadcast_to(np.asarray(a, dtype=np.float64), (m,)) for a in start)
    a, c = manoeuvre.accel, manoeuvre.max_climb
    s = np.maximum(d - t0[:, None], 0.0)
    s_cap = np.maximum((c - u0) / a, 0.0)[:, None]  # time to reach the climb cap
    s1 = np.minimum(s, s_cap)
    u_start = u0[:, None]
    climb = u_start * s1 + 0.5 * a * s1 * s1 + np.maximum(u_start + a * s_cap, c) * (s - s1)
    u = np.where(s < s_cap, u_start + a * s, np.maximum(u_start, c))
    after = d > t0[:, None]
    return (np.where(after, h0[:, None] + climb, height),
            np.where(after, -u, sink))


def _wave_off_one_row(d: np.ndarray, d_call: float, height: np.ndarray, sink: np.ndarray,
                      manoeuvre: WaveOffManoeuvre, start: Any = None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`wave_off_path` for one 1-D row with few numpy calls (the env's wave-offs)."""
    n = d.shape[0]
    t0 = d_call + manoeuvre.delay_s
    if start is None:
        fi = min(max((t0 - d[0]) / (d[1] - d[0]), 0.0), n - 1.0)
        i0 = min(int(fi), n - 2)
        w = fi - i0
        h0 = height[i0] + w * (height[i0 + 1] - height[i0])
        u0 = -(sink[i0] + w * (sink[i0 + 1] - sink[i0]))
    else:
        h0, u0 = (float(np.asarray(a).reshape(-1)[0]) for a in start)
    a, c = manoeuvre.accel, manoeuvre.max_climb
    s_cap = max((c - u0) / a, 0.0)
    # the path is the row's until t0; from the first sample after it, the manoeuvre (the batch
    # path's elementwise arithmetic on those samples only)
    i = int(np.searchsorted(d, t0, side="right"))
    s = d[i:] - t0
    s1 = np.minimum(s, s_cap)
    climb = u0 * s1 + 0.5 * a * s1 * s1 + max(u0 + a * s_cap, c) * (s - s1)
    u = np.where(s < s_cap, u0 + a * s, max(u0, c))
    h_out, s_out = np.array(height, dtype=np.float64), np.array(sink, dtype=np.float64)
    h_out[i:] = h0 + climb
    s_out[i:] = -u
    return h_out, s_out


def solve_touchdown(
    d: np.ndarray,
    z: np.ndarray,
    vz: np.ndarray,
    roll: np.ndarray,
    pitch: np.ndarray,
    pitch_rate: np.ndarray,
    approach: ApproachModel,
    ramp_dx: float,
    d_max: float | None = None,
    *,
    height: np.ndarray | None = None,
    sink: np.ndarray | None = None,
) -> TouchdownBatch:
    """Solve the touchdown of each row.

    Parameters
    ----------
    d:
        ``(m, n)`` or ``(n,)``: sample times relative to each row's nominal touchdown [s],
        increasing and uniformly spaced along the last axis.
    z, vz:
        Deck height [m] and vertical velocity [m/s, + up] at the target point, same shape
        (or broadcastable to it).
    roll, pitch, pitch_rate:
        Deck roll and pitch [deg] and pitch rate [deg/s].
    approach:
        The glideslope (closure speed and sink rate).
    ramp_dx:
        Ramp position relative to the target point [m, negative].
    d_max:
        End of the search [s after nominal touchdown]; samples beyond it are ignored (a row
        without contact up to ``d_max`` reports the quantities at its last sample within it).
    height, sink:
        The hook's height above the mean deck [m] and sink rate [m/s, + down] on the rows;
        default the glideslope (:func:`glide_path`).
    """
    if _one_row(d, z, vz, roll, pitch, pitch_rate, height, sink):
        return _solve_one_row(d, z, vz, roll, pitch, pitch_rate, approach, ramp_dx, d_max,
                              height, sink)
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    arrays = (z, vz, roll, pitch, pitch_rate) + tuple(a for a in (height, sink) if a is not None)
    shape = np.broadcast_shapes(d.shape, *(np.shape(a) for a in arrays))
    if len(shape) == 1:
        shape = (1, shape[0])
    m, n = shape
    if n < 2:
        raise ValueError(f"a touchdown row needs at least two samples, got {n}")
    d = _rows(d, shape)
    z, vz, roll, pitch, prate = (_rows(a, shape) for a in (z, vz, roll, pitch, pitch_rate))
    speed = approach.closure_speed
    if height is None:
        height = -approach.sink_rate * d
    if sink is None:
        sink = np.full(shape, approach.sink_rate)
    height, sink = _rows(height, shape), _rows(sink, shape)
    gap = touchdown_gap(height, z, speed * d, pitch)

    # Aft of the ramp there is no deck: contact counts only once the hook has passed the ramp
    # (an aircraft below the ramp when passing it is a ramp strike, via the clearance).
    d_r = ramp_dx / speed
    on_deck = d >= d_r - 1e-12
    if d_max is None:
        last = np.full(m, n - 1)
    else:
        searched = d <= d_max + 1e-9
        on_deck &= searched
        last = np.maximum(searched.sum(axis=1) - 1, 0)
    contact, i0, i1, frac = first_contact(gap, on_deck, last)
    frac = np.clip(frac, 0.0, 1.0)
    r = np.arange(m)

    def at(a: np.ndarray) -> np.ndarray:
        return a[r, i0] + frac * (a[r, i1] - a[r, i0])

    d_td = at(d)
    x_td = speed * d_td
    p_td = at(pitch)
    sink_td = touchdown_sink(at(sink), at(vz), x_td, p_td, at(prate))

    # Ramp pass: interpolate the row at d_r = ramp_dx / V.
    fi = (d_r - d[:, 0]) / (d[:, 1] - d[:, 0])
    inside = (fi >= 0.0) & (fi <= n - 1)
    h_r, z_r, p_r = (interp_rows(d, a, d_r) for a in (height, z, pitch))
    clearance = np.where(inside, touchdown_gap(h_r, z_r, ramp_dx, p_r), np.nan)
    min_gap = np.where(on_deck, gap, np.inf).min(axis=1)
    min_clearance = np.fmin(np.where(contact, np.minimum(min_gap, 0.0), min_gap), clearance)

    return TouchdownBatch(
        d=d_td,
        touchdown_x=x_td,
        sink_rate=sink_td,
        roll=at(roll),
        pitch=p_td,
        ramp_clearance=clearance,
        contact=contact,
        min_clearance=min_clearance,
    )


_F64 = np.dtype(np.float64)


def _one_row(*arrays: Any) -> bool:
    """True when every given array is a 1-D float64 array of one length (one approach)."""
    n = None
    for a in arrays:
        if a is None:
            continue
        if not (isinstance(a, np.ndarray) and a.ndim == 1
                and (a.dtype is _F64 or a.dtype == np.float64)):
            return False
        if n is None:
            n = a.shape[0]
        elif a.shape[0] != n:
            return False
    return n is not None and n >= 2


def _solve_one_row(d, z, vz, roll, pitch, prate, approach, ramp_dx, d_max, height, sink
                   ) -> TouchdownBatch:
    """:func:`solve_touchdown` for one row of 1-D arrays with far fewer numpy calls (the env
    flies one approach at a time); the same formulas, tested against the batch path."""
    n = d.shape[0]
    speed = approach.closure_speed
    if height is None:
        height = -approach.sink_rate * d
    d_r = ramp_dx / speed
    lo = int(np.searchsorted(d, d_r - 1e-12, side="left"))
    hi = n if d_max is None else int(np.searchsorted(d, d_max + 1e-9, side="right"))
    last = max(hi - 1, 0)
    # the gap only where it is read (the searched samples and the one before them): the same
    # elementwise arithmetic as on the whole row, on a sixth of a groove-long row
    a = max(min(lo, hi - 1) - 1, 0)
    b = max(hi, a + 1)
    gap = touchdown_gap(height[a:b], z[a:b], speed * d[a:b], pitch[a:b])
    seg = gap[lo - a : hi - a] if hi > lo else gap[:0]
    hit = seg <= 0.0
    first = int(hit.argmax()) if seg.size else 0  # the first contact, if any
    contact = bool(seg.size and hit[first])
    i1 = lo + first if contact else last
    i0 = max(i1 - 1, 0)
    g0, g1 = gap.item(i0 - a), gap.item(i1 - a)
    denom = g0 - g1
    frac = g0 / denom if (contact and i1 > i0 and denom > 0) else 1.0
    frac = min(max(frac, 0.0), 1.0)

    def at(a: np.ndarray) -> Any:  # Python floats: the same doubles, cheaper arithmetic
        a0 = a.item(i0)
        return a0 + frac * (a.item(i1) - a0)

    d_td = at(d)
    x_td = speed * d_td
    p_td = at(pitch)
    sink_td = touchdown_sink(approach.sink_rate if sink is None else at(sink), at(vz), x_td,
                             p_td, at(prate))
    fi = (d_r - d[0]) / (d[1] - d[0])
    if 0.0 <= fi <= n - 1:
        j0 = min(max(math.floor(fi), 0), n - 2)
        w = min(max(fi - j0, 0.0), 1.0)

        def at_ramp(a: np.ndarray) -> Any:
            a0 = a.item(j0)
            return a0 + w * (a.item(j0 + 1) - a0)

        clearance = touchdown_gap(at_ramp(height), at_ramp(z), ramp_dx, at_ramp(pitch))
    else:
        clearance = np.nan
    min_gap = seg.min() if seg.size else np.inf
    if contact:
        min_gap = min(min_gap, 0.0)
    min_clearance = min_gap if np.isnan(clearance) else min(min_gap, clearance)

    # the seven quantities in one array, each field a batch of one (a view of it)
    v = np.array([d_td, x_td, sink_td, at(roll), p_td, clearance, min_clearance],
                 dtype=np.float64)
    return TouchdownBatch(
        d=v[0:1], touchdown_x=v[1:2], sink_rate=v[2:3], roll=v[3:4], pitch=v[4:5],
        ramp_clearance=v[5:6], contact=np.array([contact]), min_clearance=v[6:7],
    )


def classify(td: TouchdownBatch, limits: LandingLimits) -> np.ndarray:
    """Outcome code (index into :data:`OUTCOMES`) of each touchdown, by this precedence:

    1. ``ramp_strike``: the hook passes the ramp below it (clearance < 0: it meets the ramp);
    2. ``low_ramp_clearance``: it passes above the ramp by less than ``min_ramp_clearance``
       (the LSO's 10 ft = 3.05 m minimum, facts: unsafe although nothing is hit);
    3. ``bolter``: the hook never met the deck within the search (it flew past the wires);
    4. ``hard_landing``: relative sink rate above ``max_sink_rate``;
    5. ``attitude_exceeded``: ``|roll| > max_roll`` or ``|pitch| > max_pitch``;
    6. ``bolter``: touchdown beyond ``zone_x_max`` (past the last wire: a touch-and-go);
    7. ``trap`` otherwise: the hook engages the next wire ahead of its touchdown point, so a
       touchdown short of the first wire with the hook above the ramp is a 1-wire trap.

    A bolter touchdown with an excessive sink rate or attitude is therefore unsafe, as on a real
    deck. A NaN clearance (ramp passed before the data) never triggers rules 1-2. Limits are
    strict: a value exactly at a limit is safe.
    """
    if len(td) == 1:
        return np.array([_classify_one(td, limits)], dtype=np.int8)
    with np.errstate(invalid="ignore"):
        low_clear = td.ramp_clearance < limits.min_ramp_clearance
        strike = td.ramp_clearance < 0.0
    codes = np.full(len(td), TRAP, dtype=np.int8)
    codes[td.touchdown_x > limits.zone_x_max] = BOLTER
    codes[(np.abs(td.roll) > limits.max_roll) | (np.abs(td.pitch) > limits.max_pitch)] = (
        ATTITUDE_EXCEEDED
    )
    codes[td.sink_rate > limits.max_sink_rate] = HARD_LANDING
    codes[~td.contact] = BOLTER
    codes[low_clear] = LOW_RAMP_CLEARANCE
    codes[strike] = RAMP_STRIKE
    return codes


def _classify_one(td: TouchdownBatch, limits: LandingLimits) -> int:
    """:func:`classify` of a batch of one (the env's approaches), the same comparisons on
    scalars in the same precedence."""
    clearance = td.ramp_clearance[0]
    if clearance < 0.0:  # False for NaN
        return RAMP_STRIKE
    if clearance < limits.min_ramp_clearance:
        return LOW_RAMP_CLEARANCE
    if not td.contact[0]:
        return BOLTER
    if td.sink_rate[0] > limits.max_sink_rate:
        return HARD_LANDING
    if abs(td.roll[0]) > limits.max_roll or abs(td.pitch[0]) > limits.max_pitch:
        return ATTITUDE_EXCEEDED
    if td.touchdown_x[0] > limits.zone_x_max:
        return BOLTER
    return TRAP


def sample_rows(
    deck: np.ndarray,
    t0: float,
    fs: float,
    t_nominal: np.ndarray,
    groove_time_s: float,
    late_s: float,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """The record's samples around approaches with nominal touchdown times ``t_nominal`` [s]:
    ``(d, rows)`` with ``d`` ``(m, n)`` relative to each nominal touchdown and ``rows`` the five
    deck quantities (see :func:`solve_on_samples`) on those samples.

    Each row runs from the last sample at or before the start of the groove to the first sample
    at or after ``late_s`` past the nominal touchdown (which must lie inside the record).
    """
    t_nominal = np.atleast_1d(np.asarray(t_nominal, dtype=np.float64))
    n_samples = deck.shape[1]
    i_start = np.floor((t_nominal - groove_time_s - t0) * fs + 1e-6).astype(np.int64)
    n = int(math.ceil((groove_time_s + late_s) * fs)) + 2
    if np.any(i_start < 0) or np.any(i_start + n > n_samples + 1):
        raise ValueError("an approach does not fit inside the record")
    idx = np.minimum(i_start[:, None] + np.arange(n)[None, :], n_samples - 1)
    d = t0 + idx / fs - t_nominal[:, None]
    # the clamped tail (at most one sample) repeats the last sample; keep d increasing
    d = np.maximum.accumulate(d + 1e-12 * np.arange(n)[None, :], axis=1)
    return d, [deck[i][idx] for i in range(5)]


def solve_on_samples(
    deck: np.ndarray,
    t0: float,
    fs: float,
    t_nominal: np.ndarray,
    groove_time_s: float,
    late_s: float,
    approach: ApproachModel,
    ramp_dx: float,
) -> TouchdownBatch:
    """True touchdowns on the glideslope of approaches with nominal touchdown times
    ``t_nominal`` [s], solved on the record's samples (:func:`sample_rows`).

    ``deck`` is ``(5, n)``: deck z and vz at the target point, roll, pitch and pitch rate,
    sampled at ``fs`` from ``t0`` (see :func:`deck_env.forecasts.true_deck`).
    """
    d, rows = sample_rows(deck, t0, fs, t_nominal, groove_time_s, late_s)
    return solve_touchdown(d, *rows, approach=approach, ramp_dx=ramp_dx, d_max=late_s)
