"""Hull particulars and reference landing geometry.

``ddg51`` is DTMB 5415, the public DDG-51 preliminary-design geometry (ITTC/SIMMAN benchmark), with
the particulars of ``../shared/reference/ship-and-approach-facts.md`` ("Hull"). ``cvn`` is a
carrier-size hull from the facts file's *assumed* round figures for a Nimitz-class hull (L, B, T);
everything else about it is assumed here and marked so. Assumed values are plain dataclass fields:
make your own with :func:`dataclasses.replace` or by constructing :class:`Hull`.
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

from predictor.base import check_nonneg, check_positive

__all__ = ["HULLS", "Hull", "get_hull", "imo_roll_period"]


def imo_roll_period(length: float, beam: float, draft: float, gm: float) -> float:
    """Roll natural period [s] by the IMO-style estimate (facts file, "Ship responses").

    ``T = 2 f B / sqrt(GM)`` with ``f = 0.373 + 0.023 B/T - 0.043 L/100``.
    """
    if gm <= 0:
        raise ValueError(f"GM must be positive for a roll period, got {gm!r}")
    f = 0.373 + 0.023 * beam / draft - 0.043 * length / 100.0
    return 2.0 * f * beam / math.sqrt(gm)


@dataclasses.dataclass(frozen=True)
class Hull:
    """A monohull's main particulars, roll parameters and reference landing geometry.

    Lengths in m, volume in m^3. ``roll_period`` defaults to :func:`imo_roll_period`;
    ``roll_damping`` is the linear roll damping ratio, *assumed* 0.05-0.10 with bilge keels (facts
    file). ``roll_damping_quadratic`` is the quadratic (viscous, bilge-keel) roll damping
    ``B2 / M44`` [1/rad] of ``B1 phi' + B2 phi'|phi'|``, *assumed* 2.0: with it the equivalent
    linear ratio (stochastic linearisation, :func:`deck_env.motion.response.
    equivalent_roll_damping`) of a harmonic roll of 5 deg at the natural frequency is about 0.14,
    in the facts file's 0.1-0.2 at moderate amplitudes ("Realistic seas"; Himeno's components
    are the classical reference). The short-crested synthesis uses it; the long-crested one
    (``sea="long-crested"``) keeps roll damping linear.
    ``touchdown_x``, ``touchdown_y`` are the target touchdown point [m from the CG, x < 0 aft,
    y > 0 port]; ``ramp_x`` is the aft edge of the landing area (stern / ramp) [m from the CG].
    ``dataclasses.replace`` keeps the resolved ``roll_period``; pass ``roll_period=None`` with
    changed particulars to re-estimate it.
    """

    name: str
    length: float
    beam: float
    draft: float
    block_coefficient: float
    displacement_volume: float
    kg: float
    gm: float
    touchdown_x: float
    touchdown_y: float
    ramp_x: float
    roll_damping: float = 0.07
    roll_period: float | None = None
    roll_damping_quadratic: float = 2.0
    description: str = ""

    def __post_init__(self) -> None:
        for field in ("length", "beam", "draft", "displacement_volume", "gm"):
            v = getattr(self, field)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"hull {field} must be positive and finite, got {v!r}")
        if not 0.0 < self.block_coefficient <= 1.0:
            raise ValueError(f"block coefficient must be in (0, 1], got {self.block_coefficient}")
        if not 0.0 < self.roll_damping < 1.0:
            raise ValueError(f"roll damping ratio must be in (0, 1), got {self.roll_damping}")
        check_nonneg("quadratic roll damping", self.roll_damping_quadratic)
        if self.ramp_x > self.touchdown_x:
            raise ValueError(
                f"ramp_x ({self.ramp_x}) must be aft of (less than) touchdown_x "
                f"({self.touchdown_x})"
            )
        if self.roll_period is None:
            period = imo_roll_period(self.length, self.beam, self.draft, self.gm)
            object.__setattr__(self, "roll_period", period)
        else:
            check_positive("roll period", self.roll_period)

    @property
    def roll_omega(self) -> float:
        """Roll natural frequency [rad/s]."""
        return 2.0 * math.pi / float(self.roll_period)  # type: ignore[arg-type]


#: DTMB 5415 (facts file, "Hull"): Lwl 142.18 m, B 19.06 m, T 6.15 m, V 8424 m^3, Cb 0.506,
#: KG 7.555 m, GM 1.95 m. Target touchdown point 60 m aft of the CG on the centreline (the facts
#: file's deck point, "Ship responses"); ramp (aft edge of the flight deck) at -70 m, just inside
#: the stern (half of Lwl = 71.1 m; the CG is taken at midships, *assumed*).
DDG51 = Hull(
    name="ddg51",
    length=142.18,
    beam=19.06,
    draft=6.15,
    block_coefficient=0.506,
    displacement_volume=8424.0,
    kg=7.555,
    gm=1.95,
    touchdown_x=-60.0,
    touchdown_y=0.0,
    ramp_x=-70.0,
    roll_damping=0.07,  # assumed (facts file: 0.05-0.10 with bilge keels); roll RMS is insensitive
    # to it in our conditions (0.59-0.62 deg at sea state 5 over 0.05-0.10)
    description="DTMB 5415 (public DDG-51 preliminary-design geometry)",
)

#: Carrier-size hull: L 317 m, B 41 m, T 11.3 m (facts file, assumed round Nimitz figures).
#: Assumed here: Cb 0.62 (V = Cb L B T, about 91,000 m^3, roughly the 100,000 t class), KG 15 m,
#: GM 3.0 m (an IMO-estimate roll period of about 15 s), ramp at -150 m (L/2 = 158.5 m) and the
#: angled deck's target 5 m to port, all *assumed*; the target 70 m forward of the ramp
#: (x = -80 m: facts, "about 230 ft past the ramp"). The ``"carrier"`` landing geometry
#: (``deck_env.approach.GEOMETRY_PRESETS``) takes its target and ramp from here.
CVN = Hull(
    name="cvn",
    length=317.0,
    beam=41.0,
    draft=11.3,
    block_coefficient=0.62,
    displacement_volume=0.62 * 317.0 * 41.0 * 11.3,
    kg=15.0,
    gm=3.0,
    touchdown_x=-80.0,
    touchdown_y=5.0,
    ramp_x=-150.0,
    roll_damping=0.07,  # assumed, as for the DDG
    description="carrier-size hull (assumed round Nimitz-class figures)",
)

HULLS = MappingProxyType({"ddg51": DDG51, "cvn": CVN})


def get_hull(hull: str | Hull) -> Hull:
    """A :class:`Hull` itself, or the preset named ``hull`` (case-insensitive)."""
    if isinstance(hull, Hull):
        return hull
    if isinstance(hull, str) and hull.lower() in HULLS:
        return HULLS[hull.lower()]
    raise ValueError(f"unknown hull {hull!r}; presets: {sorted(HULLS)} (or pass a Hull)")
