"""The approach model: landing geometry per hull, the glideslope, landing limits and rewards.

Sources (``../shared/reference/ship-and-approach-facts.md``, "Landing limits and approach
parameters"; called *facts* below):

- glideslope 3.5 deg (LSO NATOPS basic angle);
- approach speed about 130 kn (F/A-18), wind over deck about 25 kn (the issue's figures), so the
  closure speed relative to the ship is 105 kn = 54.0 m/s and the aircraft sinks at
  54.0 m/s * tan(3.5 deg) = 3.3 m/s relative to the ship's mean frame (facts: touchdown sink rate
  around 12 ft/s = 3.7 m/s);
- about 18 s in the groove (15-18 s ideal);
- gear designed for about 24 ft/s = 7.3 m/s sink rate;
- hook-to-ramp clearance minimum 10 ft = 3.05 m (LSO); a ramp strike is clearance below zero;
- STANAG 4154 significant amplitudes roll 5 deg, pitch 3 deg.

The aircraft flies a straight glideslope fixed in the ship's *mean* frame: it does not track or
compensate deck motion (the model is simple by design). Its hook reaches the touchdown target
point at mean deck height (z = 0) exactly at the nominal touchdown time; deck motion makes the
real touchdown earlier and short (deck high) or later and long (deck low).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

KNOT = 0.514444  # m/s per knot (exact: 1852 m / 3600 s)

#: Landing zone along the deck [m relative to the target point, + forward] per hull preset.
#: *Assumed* (no primary source). With the other defaults (facts-file limits) an always-land
#: policy in the "moderate" condition on the test split is safe (trap or bolter) on about 61 % of
#: approaches with the ddg51 hull (ramp strikes are the main failure: the ramp is only 10 m aft of
#: the target), and landing only when the true future says safe is safe on > 99 % of landings
#: (docs/benchmarks/env.md, tests/test_env_calibration.py). The zone's aft end barely matters
#: for the ddg51 (the clearance decides); its forward end splits traps from bolters. For the
#: carrier the span loosely follows four arresting wires about 12 m (40 ft) apart with the target
#: between wires 2 and 3.
ZONE_DEFAULTS: dict[str, tuple[float, float]] = {
    # DDG: target 60 m aft of the CG, ramp 10 m further aft (deck_env.motion.hulls): the zone
    # runs from 2 m past the ramp to 10 m forward of the target.
    "ddg51": (-8.0, 10.0),
    # carrier: target 65 m past the ramp; +-20 m spans wires 1-4 with margins.
    "cvn": (-20.0, 20.0),
}


@dataclasses.dataclass(frozen=True)
class ApproachModel:
    """Glideslope approach fixed in the ship's mean frame.

    Attributes
    ----------
    glideslope_deg: 3.5 deg (facts, LSO NATOPS basic angle).
    approach_speed_kn: 130 kn (facts, F/A-18 approach speed).
    wind_over_deck_kn: 25 kn (issue 4; the ship steams into the wind to make it).
    groove_time_s: 18 s from the start of the groove to nominal touchdown (facts, "about 18 s").
    """

    glideslope_deg: float = 3.5
    approach_speed_kn: float = 130.0
    wind_over_deck_kn: float = 25.0
    groove_time_s: float = 18.0

    def __post_init__(self) -> None:
        if not 0.5 <= self.glideslope_deg <= 10.0:
            raise ValueError(f"glideslope_deg must lie in [0.5, 10] deg, got {self.glideslope_deg}")
        if self.approach_speed_kn <= 0:
            raise ValueError(f"approach_speed_kn must be positive, got {self.approach_speed_kn}")
        if self.wind_over_deck_kn < 0:
            raise ValueError(f"wind_over_deck_kn must be >= 0, got {self.wind_over_deck_kn}")
        if self.wind_over_deck_kn >= self.approach_speed_kn:
            raise ValueError(
                "wind_over_deck_kn must be below approach_speed_kn (the aircraft must close on "
                f"the ship), got {self.wind_over_deck_kn} >= {self.approach_speed_kn}"
            )
        if self.groove_time_s <= 0:
            raise ValueError(f"groove_time_s must be positive, got {self.groove_time_s}")

    @property
    def closure_speed(self) -> float:
        """Speed of the aircraft along the deck relative to the ship [m/s]."""
        return (self.approach_speed_kn - self.wind_over_deck_kn) * KNOT

    @property
    def tan_glideslope(self) -> float:
        return math.tan(math.radians(self.glideslope_deg))

    @property
    def sink_rate(self) -> float:
        """Aircraft sink rate relative to the ship's mean frame [m/s, + down]."""
        return self.closure_speed * self.tan_glideslope


@dataclasses.dataclass(frozen=True)
class LandingGeometry:
    """Where the hook should touch down, where the ramp is, and the landing zone.

    ``target_x``, ``target_y`` and ``ramp_x`` are ship coordinates from the centre of gravity
    [m] (X forward, Y port; from the hull preset). ``zone_x_min`` and ``zone_x_max`` are along the
    deck relative to the target point [m, + forward]: a touchdown short of ``zone_x_min`` is a
    ramp strike, one beyond ``zone_x_max`` a bolter.
    """

    target_x: float
    target_y: float
    ramp_x: float
    zone_x_min: float
    zone_x_max: float
    hull: str = "custom"

    def __post_init__(self) -> None:
        for name in ("target_x", "target_y", "ramp_x", "zone_x_min", "zone_x_max"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"LandingGeometry.{name} must be finite")
        if self.ramp_x >= self.target_x:
            raise ValueError(
                f"the ramp (x={self.ramp_x} m) must lie aft of the touchdown target "
                f"(x={self.target_x} m)"
            )
        if not self.zone_x_min < self.zone_x_max:
            raise ValueError(
                f"zone_x_min ({self.zone_x_min}) must be below zone_x_max ({self.zone_x_max})"
            )
        if self.zone_x_min > 0 or self.zone_x_max < 0:
            raise ValueError(
                f"the landing zone [{self.zone_x_min}, {self.zone_x_max}] m must contain the "
                "target point (0)"
            )
        if self.zone_x_min < self.ramp_dx:
            raise ValueError(
                f"zone_x_min ({self.zone_x_min} m) lies aft of the ramp ({self.ramp_dx:.2f} m "
                "from the target)"
            )

    @property
    def ramp_dx(self) -> float:
        """Ramp position along the deck relative to the target point [m, negative]."""
        return self.ramp_x - self.target_x

    @classmethod
    def from_hull(
        cls,
        hull: Any,
        zone_x_min: float | None = None,
        zone_x_max: float | None = None,
    ) -> LandingGeometry:
        """Geometry of a hull preset (a name or a ``deck_env.motion.hulls.Hull``).

        The target point and ramp come from the hull (``touchdown_x``, ``touchdown_y``,
        ``ramp_x``); the landing zone from :data:`ZONE_DEFAULTS` unless given.
        """
        from deck_env.motion.hulls import get_hull

        h = get_hull(hull)
        name = str(getattr(h, "name", hull if isinstance(hull, str) else "custom"))
        default = ZONE_DEFAULTS.get(name)
        if default is None and (zone_x_min is None or zone_x_max is None):
            raise ValueError(
                f"no default landing zone for hull {name!r}; pass zone_x_min and zone_x_max"
            )
        lo = default[0] if zone_x_min is None else zone_x_min
        hi = default[1] if zone_x_max is None else zone_x_max
        return cls(
            target_x=float(h.touchdown_x),
            target_y=float(h.touchdown_y),
            ramp_x=float(h.ramp_x),
            zone_x_min=float(lo),
            zone_x_max=float(hi),
            hull=name,
        )


@dataclasses.dataclass(frozen=True)
class LandingLimits:
    """Limits that classify a touchdown (see :func:`deck_env.touchdown.classify`).

    Attributes
    ----------
    max_sink_rate: 7.3 m/s relative sink rate (facts: gear designed for about 24 ft/s).
    zone_x_min, zone_x_max: the landing zone along the deck relative to the target [m]
        (*assumed*, per hull, :data:`ZONE_DEFAULTS`).
    min_ramp_clearance: 0.0 m: hook height above the ramp as the aircraft passes it; below this
        it is a ramp strike. The physical strike is at 0; set 3.05 m (facts: LSO 10 ft minimum)
        to count a violation of the LSO minimum as unsafe.
    max_roll, max_pitch: 5 deg and 3 deg absolute deck attitude at touchdown (facts: STANAG 4154
        RMS limits 2.5 and 1.5 deg as single significant amplitudes).
    """

    max_sink_rate: float = 7.3
    zone_x_min: float = -8.0
    zone_x_max: float = 10.0
    min_ramp_clearance: float = 0.0
    max_roll: float = 5.0
    max_pitch: float = 3.0

    def __post_init__(self) -> None:
        for name in ("max_sink_rate", "max_roll", "max_pitch"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"LandingLimits.{name} must be positive and finite, got {v}")
        if not math.isfinite(self.min_ramp_clearance):
            raise ValueError("LandingLimits.min_ramp_clearance must be finite")
        if not self.zone_x_min < self.zone_x_max:
            raise ValueError(
                f"zone_x_min ({self.zone_x_min}) must be below zone_x_max ({self.zone_x_max})"
            )


@dataclasses.dataclass(frozen=True)
class Rewards:
    """Reward per event (issue 4 defaults; all configurable).

    trap +1; wave-off -0.05 and bolter -0.1 (small costs: a pattern costs fuel and time);
    unsafe outcome (hard landing, ramp strike, attitude exceeded) -10; approach budget
    exhausted without a trap -1 (added to the last approach's reward).
    """

    trap: float = 1.0
    wave_off: float = -0.05
    bolter: float = -0.1
    unsafe: float = -10.0
    budget_exhausted: float = -1.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if not math.isfinite(getattr(self, f.name)):
                raise ValueError(f"Rewards.{f.name} must be finite")
