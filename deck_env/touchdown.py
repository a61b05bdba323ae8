"""Touchdown solver and outcome classification.

The hook flies the glideslope of :class:`deck_env.approach.ApproachModel` in the ship's mean
frame. With ``d = t - t_nominal`` (time relative to the nominal touchdown time), its position
along the deck relative to the target point and its height above the mean deck are::

    x_a(d) = V d            (V: closure speed)
    h_a(d) = -V tan(gs) d   (reaches 0 at the target at d = 0)

The deck under the aircraft (on the target's line, y = target_y) is, from the rigid-body formula
``z = heave + y sin(roll) - x sin(pitch)`` (facts, "Coordinates")::

    z_deck(x, t) = z_T(t) - x sin(pitch(t))     (z_T: deck height at the target point)

Touchdown is the first time the gap ``h_a - z_deck(x_a, t)`` reaches zero, found on the samples
of a row and refined by linear interpolation between the two samples that bracket the sign
change. At that instant the relative sink rate is the aircraft's sink plus the upward velocity of
the deck point under it::

    sink = V tan(gs) + vz_T - x cos(pitch) pitch'

The hook-to-ramp clearance is the gap at the instant the aircraft passes the ramp
(``x_a = ramp_dx``). A constant deck offset ``z0`` therefore shifts the touchdown point by
``-z0 / tan(gs)`` (short when the deck is high).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from deck_env.approach import ApproachModel, LandingLimits

OUTCOMES: tuple[str, ...] = (
    "trap",
    "bolter",
    "hard_landing",
    "ramp_strike",
    "attitude_exceeded",
    "wave_off",
)
UNSAFE_OUTCOMES: frozenset[str] = frozenset({"hard_landing", "ramp_strike", "attitude_exceeded"})
SAFE_LANDING_OUTCOMES: frozenset[str] = frozenset({"trap", "bolter"})
OUTCOME_CODES: dict[str, int] = {name: i for i, name in enumerate(OUTCOMES)}
TRAP, BOLTER, HARD_LANDING, RAMP_STRIKE, ATTITUDE_EXCEEDED, WAVE_OFF = range(6)
#: Codes of the unsafe outcomes, for vectorised tests (``np.isin(codes, UNSAFE_CODES)``).
UNSAFE_CODES: tuple[int, ...] = (HARD_LANDING, RAMP_STRIKE, ATTITUDE_EXCEEDED)


@dataclasses.dataclass(frozen=True)
class TouchdownBatch:
    """Touchdown quantities of a batch of approaches (arrays of shape ``(m,)``).

    ``d``: touchdown time relative to the nominal touchdown time [s]; ``touchdown_x``: along the
    deck relative to the target point [m, + forward]; ``sink_rate``: relative sink rate [m/s,
    + closing]; ``roll``, ``pitch``: deck attitude at touchdown [deg]; ``ramp_clearance``: hook
    height above the ramp when passing it [m] (NaN if the ramp was passed before the row's first
    sample); ``contact``: False if the hook never met the deck within the row (then the other
    quantities are those at the row's last sample).
    """

    d: np.ndarray
    touchdown_x: np.ndarray
    sink_rate: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    ramp_clearance: np.ndarray
    contact: np.ndarray

    def __len__(self) -> int:
        return int(self.d.shape[0])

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
    """
    d = np.atleast_2d(np.asarray(d, dtype=np.float64))
    shape = np.broadcast_shapes(d.shape, *(np.shape(a) for a in (z, vz, roll, pitch, pitch_rate)))
    if len(shape) == 1:
        shape = (1, shape[0])
    m, n = shape
    if n < 2:
        raise ValueError(f"a touchdown row needs at least two samples, got {n}")
    d = _rows(d, shape)
    z, vz, roll, pitch, prate = (_rows(a, shape) for a in (z, vz, roll, pitch, pitch_rate))
    speed = approach.closure_speed
    tan_gs = approach.tan_glideslope
    sin_p = np.sin(np.deg2rad(pitch))
    gap = -speed * tan_gs * d - (z - speed * d * sin_p)

    # Aft of the ramp there is no deck: contact counts only once the hook has passed the ramp
    # (an aircraft below the ramp when passing it is a ramp strike, via the clearance).
    contact_mask = (gap <= 0.0) & (d >= ramp_dx / speed - 1e-12)
    if d_max is None:
        last = np.full(m, n - 1)
    else:
        searched = d <= d_max + 1e-9
        contact_mask &= searched
        last = np.maximum(searched.sum(axis=1) - 1, 0)
    contact = contact_mask.any(axis=1)
    first = np.argmax(contact_mask, axis=1)
    i1 = np.where(contact, first, last)
    i0 = np.maximum(i1 - 1, 0)
    r = np.arange(m)
    g0, g1 = gap[r, i0], gap[r, i1]
    denom = g0 - g1
    bracketed = contact & (i1 > i0) & (denom > 0)
    frac = np.where(bracketed, g0 / np.where(denom > 0, denom, 1.0), 1.0)
    frac = np.clip(frac, 0.0, 1.0)

    def at(a: np.ndarray) -> np.ndarray:
        return a[r, i0] + frac * (a[r, i1] - a[r, i0])

    d_td = at(d)
    x_td = speed * d_td
    p_td = at(pitch)
    vz_point = at(vz) - x_td * np.cos(np.deg2rad(p_td)) * np.deg2rad(at(prate))
    sink = speed * tan_gs + vz_point

    # Ramp pass: interpolate the row at d_r = ramp_dx / V.
    d_r = ramp_dx / speed
    step = d[:, 1] - d[:, 0]
    fi = (d_r - d[:, 0]) / step
    inside = (fi >= 0.0) & (fi <= n - 1)
    j0 = np.clip(np.floor(fi).astype(np.int64), 0, n - 2)
    w = np.clip(fi - j0, 0.0, 1.0)
    z_r = z[r, j0] + w * (z[r, j0 + 1] - z[r, j0])
    p_r = pitch[r, j0] + w * (pitch[r, j0 + 1] - pitch[r, j0])
    deck_ramp = z_r - ramp_dx * np.sin(np.deg2rad(p_r))
    clearance = np.where(inside, -tan_gs * ramp_dx - deck_ramp, np.nan)

    return TouchdownBatch(
        d=d_td,
        touchdown_x=x_td,
        sink_rate=sink,
        roll=at(roll),
        pitch=p_td,
        ramp_clearance=clearance,
        contact=contact,
    )


def solve_row(
    d: np.ndarray,
    z: np.ndarray,
    vz: np.ndarray,
    roll: np.ndarray,
    pitch: np.ndarray,
    pitch_rate: np.ndarray,
    approach: ApproachModel,
    ramp_dx: float,
    d_max: float | None = None,
) -> tuple[float, float, float, float, float, float, bool]:
    """:func:`solve_touchdown` for one row of 1-D arrays, with less overhead (live mode).

    Returns ``(sink_rate, touchdown_x, ramp_clearance, roll, pitch, d, contact)``.
    """
    n = d.shape[0]
    if n < 2:
        raise ValueError(f"a touchdown row needs at least two samples, got {n}")
    speed = approach.closure_speed
    tan_gs = approach.tan_glideslope
    gap = -speed * tan_gs * d - (z - speed * d * np.sin(np.deg2rad(pitch)))
    d_r = ramp_dx / speed
    ok = (gap <= 0.0) & (d >= d_r - 1e-12)
    last = n - 1
    if d_max is not None:
        searched = d <= d_max + 1e-9
        ok &= searched
        last = max(int(np.count_nonzero(searched)) - 1, 0)
    hits = np.flatnonzero(ok)
    contact = hits.size > 0
    i1 = int(hits[0]) if contact else last
    i0 = max(i1 - 1, 0)
    g0, g1 = float(gap[i0]), float(gap[i1])
    denom = g0 - g1
    frac = g0 / denom if (contact and i1 > i0 and denom > 0) else 1.0
    frac = min(max(frac, 0.0), 1.0)

    def at(a: np.ndarray) -> float:
        a0 = float(a[i0])
        return a0 + frac * (float(a[i1]) - a0)

    d_td = at(d)
    x_td = speed * d_td
    p_td = at(pitch)
    vz_point = at(vz) - x_td * math.cos(math.radians(p_td)) * math.radians(at(pitch_rate))
    sink = speed * tan_gs + vz_point
    fi = (d_r - float(d[0])) / (float(d[1]) - float(d[0]))
    if 0.0 <= fi <= n - 1:
        j0 = min(max(int(math.floor(fi)), 0), n - 2)
        w = min(max(fi - j0, 0.0), 1.0)
        z_r = float(z[j0]) + w * (float(z[j0 + 1]) - float(z[j0]))
        p_r = float(pitch[j0]) + w * (float(pitch[j0 + 1]) - float(pitch[j0]))
        clearance = -tan_gs * ramp_dx - (z_r - ramp_dx * math.sin(math.radians(p_r)))
    else:
        clearance = float("nan")
    return sink, x_td, clearance, at(roll), p_td, d_td, contact


def classify(td: TouchdownBatch, limits: LandingLimits) -> np.ndarray:
    """Outcome code (index into :data:`OUTCOMES`) of each touchdown, by this precedence:

    1. ``ramp_strike``: hook-to-ramp clearance below ``min_ramp_clearance``;
    2. ``bolter``: the hook never met the deck within the search (flew past the zone);
    3. ``ramp_strike``: touchdown short of ``zone_x_min``;
    4. ``hard_landing``: relative sink rate above ``max_sink_rate``;
    5. ``attitude_exceeded``: ``|roll| > max_roll`` or ``|pitch| > max_pitch``;
    6. ``bolter``: touchdown beyond ``zone_x_max``;
    7. ``trap`` otherwise.

    A bolter touchdown with an excessive sink rate or attitude is therefore unsafe, as on a real
    deck. A NaN clearance (ramp passed before the data) never triggers rule 1.
    """
    with np.errstate(invalid="ignore"):
        low_clear = td.ramp_clearance < limits.min_ramp_clearance
    codes = np.full(len(td), TRAP, dtype=np.int8)
    codes[td.touchdown_x > limits.zone_x_max] = BOLTER
    codes[(np.abs(td.roll) > limits.max_roll) | (np.abs(td.pitch) > limits.max_pitch)] = (
        ATTITUDE_EXCEEDED
    )
    codes[td.sink_rate > limits.max_sink_rate] = HARD_LANDING
    codes[td.touchdown_x < limits.zone_x_min] = RAMP_STRIKE
    codes[~td.contact] = BOLTER
    codes[low_clear] = RAMP_STRIKE
    return codes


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
    """True touchdowns of approaches with nominal touchdown times ``t_nominal`` [s], solved on
    the record's samples.

    ``deck`` is ``(5, n)``: deck z and vz at the target point, roll, pitch and pitch rate,
    sampled at ``fs`` from ``t0`` (see :func:`deck_env.forecasts.true_deck`). Each row runs from
    the last sample at or before the start of the groove to the first sample at or after
    ``late_s`` past the nominal touchdown (which must lie inside the record).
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
    rows = [deck[i][idx] for i in range(5)]
    return solve_touchdown(d, *rows, approach=approach, ramp_dx=ramp_dx, d_max=late_s)
