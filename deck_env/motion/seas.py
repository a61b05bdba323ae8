"""What sea each synthetic realization meets: the ranges per condition and the draw.

The long-crested synthesis (``sea="long-crested"``, the project's first model) gives every
realization of a condition the same spectrum (the Bales table's mean Hs and most probable Tp,
one heading, a fixed speed) and lets only the phases differ. Measured ship motion is far less
predictable than that (``../shared/reference/ship-and-approach-facts.md``, "Realistic seas"):
real seas are short-crested, change from hour to hour, are often a wind sea plus a swell from
another direction, and the ship's heading and speed wander. :func:`draw_sea` gives each
realization of the short-crested synthesis (``sea="short-crested"``, the default) its own sea,
drawn from :class:`SeaRanges`:

==========================  =====================================================  ==========
quantity                    default range                                          source
==========================  =====================================================  ==========
wind-sea Hs                 uniform over the Bales range of the sea state          Bales (1983)
wind-sea Tp                 uniform on [0.85, 1.3] x most probable Tp, within      Bales (1983)
                            the Bales 5-95 % range                                 + *assumed*
JONSWAP gamma               uniform on [1, 5] (1 = Pierson-Moskowitz, 3.3 mean)    *assumed*
mean wave heading           condition heading +- 20 deg (uniform)                  *assumed*
wind-sea spreading s_max    uniform on [10, 25]                                    Mitsuyasu (1975)
swell Hs                    uniform on [0.2, 0.5] x wind-sea Hs                    *assumed*
swell Tp                    uniform on [13, 18] s                                  *assumed*
swell direction             30-90 deg either side of the wind sea                  *assumed*
swell spreading s_max       uniform on [25, 75]                                    Goda, *recalled*
heading / speed wander      3 deg / 1 kn RMS, 180 s time scale                     *assumed*
==========================  =====================================================  ==========

The wind sea's directional spreading is Mitsuyasu's frequency-dependent cos-2s
(:func:`mitsuyasu_s`): ``s = s_max (omega/omega_p)^5`` below the peak and
``s_max (omega/omega_p)^-2.5`` above it (Mitsuyasu et al. 1975, in Goda's form), so the sea is
narrowest in direction near its peak and broad in the tail (facts file, "Realistic seas": peak
values of order 10-25 for wind seas). Goda's design values for swell, s_max 25 (short decay
distance) to 75 (long), are recalled, not checked against the source: *assumed*. Every range is
a field of :class:`SeaRanges`; pass your own with ``synthesize(..., sea_ranges=...)``.

The draw uses its own child of the realization's seed (``deck_env.motion.synthesis``,
"Determinism"), so the same realization always meets the same sea, and a realization's sea is
independent of its phases and frequencies.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from deck_env.motion.spectrum import SeaState
from predictor.base import check_nonneg, check_positive

__all__ = ["SeaDraw", "SeaRanges", "draw_sea", "mitsuyasu_s"]


def _check_range(name: str, r: tuple[float, float], lo: float = -math.inf) -> tuple[float, float]:
    if len(r) != 2 or not all(math.isfinite(float(x)) for x in r):
        raise ValueError(f"SeaRanges.{name} must be two finite numbers (low, high), got {r!r}")
    a, b = float(r[0]), float(r[1])
    if a > b or a < lo:
        raise ValueError(
            f"SeaRanges.{name} must be (low, high) with {lo} <= low <= high, got {r!r}")
    return a, b


@dataclasses.dataclass(frozen=True)
class SeaRanges:
    """The ranges each realization's sea is drawn from (module docstring: sources).

    Ratios are of the sea state's values (``tp_ratio`` of the most probable Tp, the result kept
    inside the Bales 5-95 % range), angles in degrees, speeds in knots, times in seconds.
    ``swell=False`` leaves the swell out; a ``wander_*_sd`` of 0 leaves that wander out.
    """

    tp_ratio: tuple[float, float] = (0.85, 1.3)
    gamma: tuple[float, float] = (1.0, 3.3)
    heading_offset_deg: float = 20.0
    spreading_s_max: tuple[float, float] = (5.0, 20.0)
    swell: bool = True
    swell_hs_ratio: tuple[float, float] = (0.3, 0.7)
    swell_tp_s: tuple[float, float] = (13.0, 18.0)
    swell_offset_deg: tuple[float, float] = (30.0, 90.0)
    swell_spreading_s_max: tuple[float, float] = (25.0, 75.0)
    swell_gamma: float = 5.0
    wander_heading_sd_deg: float = 5.0
    wander_speed_sd_kn: float = 1.5
    wander_timescale_s: float = 150.0

    def __post_init__(self) -> None:
        _check_range("tp_ratio", self.tp_ratio, 1e-3)
        _check_range("gamma", self.gamma, 1.0)
        _check_range("spreading_s_max", self.spreading_s_max, 1e-3)
        _check_range("swell_hs_ratio", self.swell_hs_ratio, 0.0)
        _check_range("swell_tp_s", self.swell_tp_s, 1e-3)
        _check_range("swell_offset_deg", self.swell_offset_deg, 0.0)
        _check_range("swell_spreading_s_max", self.swell_spreading_s_max, 1e-3)
        for name in ("heading_offset_deg", "wander_heading_sd_deg", "wander_speed_sd_kn"):
            check_nonneg(f"SeaRanges.{name}", getattr(self, name))
        if not (math.isfinite(self.swell_gamma) and self.swell_gamma >= 1.0):
            raise ValueError(f"SeaRanges.swell_gamma must be >= 1, got {self.swell_gamma!r}")
        check_positive("SeaRanges.wander_timescale_s", self.wander_timescale_s)
        if not isinstance(self.swell, (bool, np.bool_)):
            raise ValueError(f"SeaRanges.swell must be a bool, got {self.swell!r}")


@dataclasses.dataclass(frozen=True)
class SeaDraw:
    """One realization's sea: the wind sea, the swell (``swell_hs_m = 0``: none) and the wander
    of the ship's heading and speed. Headings are wave headings relative to the ship's mean
    course (180 deg = head seas), as ``Condition.heading_deg``."""

    hs_m: float
    tp_s: float
    gamma: float
    heading_deg: float
    spreading_s_max: float
    swell_hs_m: float
    swell_tp_s: float
    swell_heading_deg: float
    swell_spreading_s_max: float
    swell_gamma: float
    wander_heading_sd_deg: float
    wander_speed_sd_kn: float
    wander_timescale_s: float

    def as_metadata(self) -> dict[str, Any]:
        """The drawn values as plain floats (a record's ``metadata.extra``)."""
        return {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}


def mitsuyasu_s(omega: np.ndarray, omega_p: float, s_max: float) -> np.ndarray:
    """Mitsuyasu's frequency-dependent cos-2s exponent (module docstring)."""
    r = np.asarray(omega, dtype=np.float64) / omega_p
    return s_max * np.where(r <= 1.0, r**5, r**-2.5)


def draw_sea(
    rng: np.random.Generator,
    sea_state: SeaState,
    heading_deg: float,
    ranges: SeaRanges,
    *,
    hs: float | None = None,
    tp: float | None = None,
    gamma: float | None = None,
    heading_fixed: bool = False,
) -> SeaDraw:
    """One realization's sea drawn from ``ranges`` for ``sea_state`` around ``heading_deg``.

    ``hs``, ``tp`` and ``gamma`` fix the wind sea's values instead of drawing them (the draws
    are made all the same, so fixing one leaves the others as they were); ``heading_fixed``
    keeps the mean heading at ``heading_deg`` (no offset drawn). The swell is always
    longer than the wind sea: its Tp is at least 1.2 times the wind sea's.
    """
    u = rng.random(12)

    def between(r, x):
        return float(r[0] + (r[1] - r[0]) * x)

    hs_draw = between(sea_state.hs_range_m, u[0])
    lo = max(sea_state.tp_range_s[0], ranges.tp_ratio[0] * sea_state.tp_s)
    hi = min(sea_state.tp_range_s[1], ranges.tp_ratio[1] * sea_state.tp_s)
    tp_draw = between((lo, max(lo, hi)), u[1])
    gamma_draw = between(ranges.gamma, u[2])
    hs_w = hs_draw if hs is None else float(hs)
    tp_w = tp_draw if tp is None else float(tp)
    offset = 0.0 if heading_fixed else ranges.heading_offset_deg * (2.0 * u[3] - 1.0)
    mean_heading = float(heading_deg) + offset
    s_max = between(ranges.spreading_s_max, u[4])
    if ranges.swell:
        swell_hs = hs_w * between(ranges.swell_hs_ratio, u[5])
        swell_tp = max(between(ranges.swell_tp_s, u[6]), 1.2 * tp_w)
        side = 1.0 if u[7] < 0.5 else -1.0
        swell_heading = mean_heading + side * between(ranges.swell_offset_deg, u[8])
        swell_s = between(ranges.swell_spreading_s_max, u[9])
    else:
        swell_hs, swell_tp, swell_heading, swell_s = 0.0, 0.0, mean_heading, 0.0
    return SeaDraw(
        hs_m=hs_w,
        tp_s=tp_w,
        gamma=gamma_draw if gamma is None else float(gamma),
        heading_deg=mean_heading,
        spreading_s_max=s_max,
        swell_hs_m=swell_hs,
        swell_tp_s=swell_tp,
        swell_heading_deg=swell_heading,
        swell_spreading_s_max=swell_s,
        swell_gamma=float(ranges.swell_gamma),
        wander_heading_sd_deg=float(ranges.wander_heading_sd_deg),
        wander_speed_sd_kn=float(ranges.wander_speed_sd_kn),
        wander_timescale_s=float(ranges.wander_timescale_s),
    )
