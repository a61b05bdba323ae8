"""The approach model: landing geometry, the glideslope, the wave-off manoeuvre, the aircraft's
own dispersion, landing limits and rewards.

Sources (``../shared/reference/ship-and-approach-facts.md``, called *facts* below):

- glideslope 3.5 deg (LSO NATOPS basic angle; "Landing limits and approach parameters");
- approach speed about 130 kn (F/A-18), wind over deck about 25 kn, so the closure speed
  relative to the ship is 105 kn = 54.0 m/s and the aircraft sinks at 54.0 m/s * tan(3.5 deg) =
  3.3 m/s relative to the ship's mean frame (facts: touchdown sink rate around 12 ft/s = 3.7 m/s;
  Hornet about 800 ft/min = 4.1 m/s);
- about 18 s in the groove (15-18 s ideal);
- gear designed for about 24 ft/s = 7.3 m/s sink rate;
- carrier geometry ("Wave-off manoeuvre, ramp geometry, dispersion"): the target (hook
  touchdown) point about 230 ft (70 m) past the ramp, between the 2nd and 3rd of 4 wires, so the
  nominal hook-to-ramp clearance at 3.5 deg is 70 m * tan(3.5 deg) = 4.28 m (facts: about 14 ft =
  4.3 m); 10 ft = 3.05 m is the LSO minimum; a ramp strike is the hook meeting the ramp;
- the wave-off manoeuvre: a reaction delay (LSO call about 0.5 s, pilot 0.3-0.5 s, and engine
  spool-up: full thrust in about 2 s from approach power), then an upward acceleration of about
  1-3 m/s^2 up to a climb rate of about 5 m/s; all *assumed* in the facts (generic human factors
  and the FAA Airplane Flying Handbook, ch. 15): defaults 1.0 s, 2.0 m/s^2, 5 m/s;
- aircraft dispersion: glideslope tracking error of order 0.5 m at the ramp with a few seconds'
  correlation (*assumed* in the facts); touchdown dispersion of about 6 m (precision landing mode)
  to 12 m (unaided) sigma, which 0.5 m of height error gives through the glideslope
  (0.5 m / tan(3.5 deg) = 8 m);
- the 10 ft (3.05 m) minimum hook-to-ramp clearance as an unsafe limit; relative roll and
  deck pitch limits from the aircraft's geometry (:class:`LandingLimits`, *assumed*), not the
  STANAG 4154 helicopter limits.

The aircraft flies a straight glideslope fixed in the ship's *mean* frame: it does not track or
compensate deck motion. Its hook reaches the touchdown target point at mean deck height (z = 0)
at the nominal touchdown time, up to its own tracking error; deck motion makes the real
touchdown earlier and short (deck high) or later and long (deck low).
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from deck_env.motion.hulls import CVN, DDG51
from predictor.base import check_nonneg, check_positive

KNOT = 0.514444  # m/s per knot (exact: 1852 m / 3600 s)

#: Arresting-wire spacing on a carrier [m]: about 40 ft (*assumed*: public descriptions; the
#: facts give only "4 wires, the target between the 2nd and 3rd").
WIRE_SPACING_M = 40 * 0.3048
#: Landing geometry presets: target point and ramp [m from the ship's CG], and the first and
#: last wire [m relative to the target, + forward]. The target and ramp are the hull presets'
#: (:data:`deck_env.motion.hulls.HULLS`: one source of truth for where the deck is).
GEOMETRY_PRESETS: dict[str, dict[str, float]] = {
    # Carrier (facts: target 70 m past the ramp, between wires 2 and 3 of 4), on the ``cvn``
    # hull: its ramp 150 m aft of the CG (about L/2 of the 317 m hull) and the angled deck's
    # 5 m to port are *assumed* there.
    "carrier": {"target_x": CVN.touchdown_x, "target_y": CVN.touchdown_y, "ramp_x": CVN.ramp_x,
                "zone_x_min": -1.5 * WIRE_SPACING_M, "zone_x_max": 1.5 * WIRE_SPACING_M},
    # DDG-51 stern flight deck (target 60 m aft of the CG, its aft edge 10 m further): a
    # rotorcraft deck; no fixed-wing aircraft recovers aboard a DDG (facts). Kept for
    # experiments; the zone (-8, +10) m about the target is *assumed*.
    "ddg51": {"target_x": DDG51.touchdown_x, "target_y": DDG51.touchdown_y,
              "ramp_x": DDG51.ramp_x, "zone_x_min": -8.0, "zone_x_max": 10.0},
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
        check_positive("approach_speed_kn", self.approach_speed_kn)
        check_nonneg("wind_over_deck_kn", self.wind_over_deck_kn)
        if self.wind_over_deck_kn >= self.approach_speed_kn:
            raise ValueError(
                "wind_over_deck_kn must be below approach_speed_kn (the aircraft must close on "
                f"the ship), got {self.wind_over_deck_kn} >= {self.approach_speed_kn}"
            )
        check_positive("groove_time_s", self.groove_time_s)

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
    """Where the hook should touch down, where the ramp is, and the wires.

    ``target_x``, ``target_y`` and ``ramp_x`` are ship coordinates from the centre of gravity
    [m] (X forward, Y port). ``zone_x_min`` and ``zone_x_max`` are the first and the last wire
    along the deck relative to the target point [m, + forward]: a touchdown beyond the last wire
    is a bolter; one short of the first wire (the hook above the ramp) engages the first wire.
    ``name`` is the preset's (:data:`GEOMETRY_PRESETS`) or ``"custom"``.
    """

    target_x: float
    target_y: float
    ramp_x: float
    zone_x_min: float
    zone_x_max: float
    name: str = "custom"

    def __post_init__(self) -> None:
        for name in ("target_x", "target_y", "ramp_x", "zone_x_min", "zone_x_max"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"LandingGeometry.{name} must be a finite number, got {v!r}")
        if self.ramp_x >= self.target_x:
            raise ValueError(
                f"the target (x={self.target_x} m) lies before the ramp (x={self.ramp_x} m): "
                "the ramp must lie aft of the touchdown target"
            )
        if not self.zone_x_min < self.zone_x_max:
            raise ValueError(
                f"zone_x_min ({self.zone_x_min}) must be below zone_x_max ({self.zone_x_max})"
            )
        if self.zone_x_min > 0 or self.zone_x_max < 0:
            raise ValueError(
                f"the wires [{self.zone_x_min}, {self.zone_x_max}] m must span the target "
                "point (0)"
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

    def nominal_ramp_clearance(self, approach: ApproachModel) -> float:
        """Hook-to-ramp clearance on the glideslope over a still deck [m]."""
        return -self.ramp_dx * approach.tan_glideslope

    @classmethod
    def preset(
        cls,
        name: str | LandingGeometry,
        zone_x_min: float | None = None,
        zone_x_max: float | None = None,
    ) -> LandingGeometry:
        """A preset of :data:`GEOMETRY_PRESETS` (or a geometry itself), with the wires
        optionally moved."""
        if isinstance(name, LandingGeometry):
            g = name
            if zone_x_min is None and zone_x_max is None:
                return g
            return dataclasses.replace(
                g, zone_x_min=g.zone_x_min if zone_x_min is None else float(zone_x_min),
                zone_x_max=g.zone_x_max if zone_x_max is None else float(zone_x_max))
        if not isinstance(name, str) or name not in GEOMETRY_PRESETS:
            raise ValueError(
                f"unknown geometry {name!r}; presets: {sorted(GEOMETRY_PRESETS)} (or pass a "
                "LandingGeometry)"
            )
        p = dict(GEOMETRY_PRESETS[name])
        if zone_x_min is not None:
            p["zone_x_min"] = float(zone_x_min)
        if zone_x_max is not None:
            p["zone_x_max"] = float(zone_x_max)
        return cls(**p, name=name)


@dataclasses.dataclass(frozen=True)
class LandingLimits:
    """Limits that classify a fixed-wing touchdown (see :func:`deck_env.touchdown.classify`).

    Attributes
    ----------
    max_sink_rate: 7.3 m/s sink rate relative to the deck (facts: the gear is designed for about 24
        ft/s, the structural limit). It is taken at the hook's touchdown point; the main gear lies a
        few metres further forward (about 5 m on an F/A-18, *recalled*), where the deck's vertical
        velocity differs by that distance times the pitch rate: about 0.03 m/s RMS on the ``cvn``
        hull (pitch rate 0.27-0.31 deg/s RMS on its "moderate" test records), below the model's
        resolution, so the hook point stands for the gear.
    zone_x_max: the last wire along the deck relative to the target [m]: a touchdown beyond it
        is a bolter (the geometry's, *assumed* wire spacing).
    min_ramp_clearance: 3.05 m, the LSO's 10 ft minimum hook-to-ramp clearance (facts): a pass
        below it is ``low_ramp_clearance``, unsafe although nothing is hit; below 0 the hook
        meets the ramp (``ramp_strike``, physics, not a setting). 0 counts strikes only.
    max_roll: 10 deg of roll of the deck relative to the aircraft, which touches down wings
        level in the ship's mean frame (*assumed*: an F/A-18E/F on its gear touches a wingtip at
        about 20 deg of relative roll, from a 6.8 m half-span, a 3.1 m gear track and the
        wingtip about 2 m above the deck, *recalled* figures; half of it bounds the one-wheel
        landing the gear design allows). The STANAG 4154 values (5 deg roll, 3 deg pitch) are
        helicopter operating limits and stay with the rotorcraft env.
    max_pitch: 10 deg of deck pitch at touchdown (*assumed*, a hook-and-tail geometry bound
        never approached on a carrier deck, whose pitch stays under 1 deg RMS in these seas;
        the deck's pitch acts on the touchdown through the gap and sink formulas).
    """

    max_sink_rate: float = 7.3
    zone_x_max: float = 1.5 * WIRE_SPACING_M
    min_ramp_clearance: float = 3.05
    max_roll: float = 10.0
    max_pitch: float = 10.0

    def __post_init__(self) -> None:
        for name in ("max_sink_rate", "max_roll", "max_pitch"):
            check_positive(f"LandingLimits.{name}", getattr(self, name))
        for name in ("min_ramp_clearance", "zone_x_max"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"LandingLimits.{name} must be finite, got {v!r}")


@dataclasses.dataclass(frozen=True)
class WaveOffManoeuvre:
    """The wave-off: after the call the aircraft stays on its path for ``delay_s``, then climbs
    with ``accel`` up to ``max_climb`` (facts, "Wave-off manoeuvre"; all three *assumed* there).

    delay_s: 1.0 s reaction and spool-up delay (facts: LSO about 0.5 s + pilot 0.3-0.5 s; the
        engine reaches full thrust in about 2 s from approach power; 0.5-0.7 s in total for
        automatic systems).
    accel: 2.0 m/s^2 upward acceleration once it climbs (facts: about 1-3 m/s^2).
    max_climb: 5.0 m/s climb-rate cap (facts: about 5 m/s).
    margin_m: 1.0 m: the wave-off clears only when the hook stays at least this far above the
        ramp, the deck and the wires (*assumed*, about 1-1.5 m: a hook passing closer over the
        wires risks an in-flight engagement); closer, or meeting the deck, is a touch-and-go
        (:func:`deck_env.flight.wave_off`).
    """

    delay_s: float = 1.0
    accel: float = 2.0
    max_climb: float = 5.0
    margin_m: float = 1.0

    def __post_init__(self) -> None:
        check_nonneg("wave-off delay_s", self.delay_s)
        check_nonneg("wave-off margin_m", self.margin_m)
        for name in ("accel", "max_climb"):
            check_positive(f"wave-off {name}", getattr(self, name))

    def altitude_loss(self, sink_rate: float) -> float:
        """Height lost below the path after the call [m]: ``w0 tau + w0^2 / (2 a)``."""
        return sink_rate * self.delay_s + sink_rate * sink_rate / (2.0 * self.accel)


@dataclasses.dataclass(frozen=True)
class AircraftDispersion:
    """The aircraft's glidepath-tracking error: a stationary, damped second-order process.

    ``e'' + 2 zeta omega e' + omega^2 e = noise`` with ``omega = 2 pi / period_s``, scaled to a
    standard deviation of ``glidepath_sd_m`` (height error, + high); its rate ``e'`` changes the
    touchdown sink rate (sd ``omega * glidepath_sd_m``, 0.79 m/s with the defaults).

    glidepath_sd_m: 0.5 m (facts: glideslope tracking error of order 0.5 m at the ramp,
        *assumed*); 0 turns the dispersion off.
    period_s: 4 s natural period (*assumed*; facts: "a few seconds' correlation time"): the
        touchdown sink rate then spreads by 0.79 m/s on a still deck, about the 2.5 ft/s of
        carrier sink-speed surveys (*recalled*, not checked against a source).
    damping: 0.7 (*assumed*: a well-damped pilot-in-the-loop correction).
    """

    glidepath_sd_m: float = 0.5
    period_s: float = 4.0
    damping: float = 0.7

    def __post_init__(self) -> None:
        check_nonneg("dispersion glidepath_sd_m", self.glidepath_sd_m)
        for name in ("period_s", "damping"):
            check_positive(f"dispersion {name}", getattr(self, name))
        if self.damping >= 1.0:
            raise ValueError(f"dispersion damping must be below 1 (an oscillator), got "
                             f"{self.damping!r}")

    def sample(self, rng: np.random.Generator, m: int, n: int,
               fs: float) -> tuple[np.ndarray, np.ndarray]:
        """``(e, rate)``: ``m`` independent stationary realisations of ``n`` samples at ``fs``
        [m, m/s]. The sampled process is the AR(2) with the continuous system's poles
        (``exp(s / fs)``), started from its exact stationary distribution (the first two
        samples drawn with the stationary variance and lag-1 correlation); the rate is the
        backward difference."""
        if self.glidepath_sd_m == 0:
            return np.zeros((m, n)), np.zeros((m, n))
        from scipy.signal import lfilter

        a1, a2, var = self._ar2(fs)
        rho1 = a1 / (1.0 - a2)  # lag-1 autocorrelation of the AR(2)
        u = rng.standard_normal((m, n + 1))
        x0 = u[:, 0] * math.sqrt(var)
        x1 = rho1 * x0 + u[:, 1] * math.sqrt(var * (1.0 - rho1 * rho1))
        # continue the recursion from (x0, x1): lfilter's initial state for those two outputs
        zi = np.array([a1 * x1 + a2 * x0, a2 * x1]).T  # (m, 2); np.stack costs more
        x = np.empty((m, n + 1))
        x[:, 0], x[:, 1] = x0, x1
        x[:, 2:] = lfilter([1.0], [1.0, -a1, -a2], u[:, 2:], axis=1, zi=zi)[0]
        x *= self.glidepath_sd_m / math.sqrt(var)
        return x[:, 1:], (x[:, 1:] - x[:, :-1]) * fs  # np.diff's subtraction, fewer calls

    @functools.lru_cache(maxsize=8)  # noqa: B019 - frozen, hashable, a handful of rates
    def _ar2(self, fs: float) -> tuple[float, float, float]:
        """AR(2) coefficients of the sampled process and the variance of its unit-noise form."""
        dt = 1.0 / fs
        w = 2.0 * math.pi / self.period_s
        z = self.damping
        r = math.exp(-z * w * dt)
        theta = w * math.sqrt(1.0 - z * z) * dt
        a1, a2 = 2.0 * r * math.cos(theta), -r * r
        # stationary variance of x_n = a1 x_{n-1} + a2 x_{n-2} + u_n with unit-variance u
        var = (1.0 - a2) / ((1.0 + a2) * ((1.0 - a2) ** 2 - a1 * a1))
        return a1, a2, var


@dataclasses.dataclass(frozen=True)
class Aircraft:
    """The approach's physical parameters as flown (:mod:`deck_env.flight`): the glideslope
    (``approach``, its ``groove_time_s`` the groove), the ramp along the deck relative to the
    target (``ramp_dx`` [m, negative]), the landing ``limits``, the wave-off ``manoeuvre``, the
    tracking error (``dispersion``) and the end of the touchdown search (``late_s`` [s after
    the nominal touchdown])."""

    approach: ApproachModel
    ramp_dx: float
    limits: LandingLimits
    manoeuvre: WaveOffManoeuvre
    dispersion: AircraftDispersion
    late_s: float

    @property
    def ramp_time(self) -> float:
        """When the hook passes the ramp [s relative to the nominal touchdown, negative]."""
        return self.ramp_dx / self.approach.closure_speed


@dataclasses.dataclass(frozen=True)
class Rewards:
    """Reward per event (issue 4 defaults; all configurable).

    trap +1; wave-off -0.05 and bolter -0.1 (small costs: a pattern costs fuel and time);
    unsafe outcome (hard landing, ramp strike, low ramp clearance, attitude exceeded) -10; a
    touch-and-go (a wave-off that met the deck) costs a bolter's; approach budget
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
