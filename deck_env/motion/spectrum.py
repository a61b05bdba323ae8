"""Sea spectra: JONSWAP / Pierson-Moskowitz, the Bales (1983) sea-state table, cos-2s spreading.

Sources (``../shared/reference/ship-and-approach-facts.md``, "Sea states"): JONSWAP with peak
enhancement ``gamma = 3.3`` is the usual open-sea choice, Pierson-Moskowitz is ``gamma = 1``; the
spectrum is normalised so that ``4 sqrt(m0) = Hs``. The sea-state table is Bales (1983), open-ocean
North Atlantic. The JONSWAP shape (sigma = 0.07 below the peak, 0.09 above) is Hasselmann et al.
(1973); the cos-2s spreading function is Longuet-Higgins et al. (1963) / Mitsuyasu et al. (1975).
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType

import numpy as np
from scipy import integrate, special

from predictor.base import check_positive

__all__ = [
    "SEA_STATES",
    "SeaState",
    "cos2s_spreading",
    "get_sea_state",
    "jonswap",
    "sample_cos2s_directions",
    "sample_cos2s_directions_each",
]


@dataclasses.dataclass(frozen=True)
class SeaState:
    """One row of the Bales (1983) table (facts file, "Sea states")."""

    number: int
    hs_range_m: tuple[float, float]
    hs_m: float  # mean significant wave height [m]
    tp_s: float  # most probable peak period [s]
    tp_range_s: tuple[float, float]  # 5-95 % peak period [s]


#: Bales (1983) open-ocean North Atlantic sea states 3-6 (facts file, "Sea states") and 7
#: (Hs 6-9 m, mean 7.5 m, Tp most probable 15.0 s, 5-95 % 11.7-18.5 s: the same table as
#: usually reproduced, *recalled*, not in the facts file; used by the carrier's "high").
SEA_STATES = MappingProxyType(
    {
        3: SeaState(3, (0.5, 1.25), 0.88, 7.5, (5.0, 14.8)),
        4: SeaState(4, (1.25, 2.5), 1.88, 8.8, (6.1, 15.2)),
        5: SeaState(5, (2.5, 4.0), 3.25, 9.7, (8.3, 15.5)),
        6: SeaState(6, (4.0, 6.0), 5.0, 12.4, (9.8, 16.2)),
        7: SeaState(7, (6.0, 9.0), 7.5, 15.0, (11.7, 18.5)),
    }
)


def get_sea_state(number: int) -> SeaState:
    """The Bales sea state ``number`` (3-7); ``ValueError`` for others."""
    try:
        return SEA_STATES[int(number)]
    except (KeyError, TypeError, ValueError):
        raise ValueError(
            f"unknown sea state {number!r}; the Bales table here has {sorted(SEA_STATES)}"
        ) from None


def _jonswap_shape(omega: np.ndarray, omega_p: float, gamma: float) -> np.ndarray:
    w = np.asarray(omega, dtype=np.float64)
    out = np.zeros_like(w)
    pos = w > 0
    wp = w[pos]
    sigma = np.where(wp <= omega_p, 0.07, 0.09)
    r = np.exp(-((wp - omega_p) ** 2) / (2.0 * sigma**2 * omega_p**2))
    out[pos] = wp**-5.0 * np.exp(-1.25 * (omega_p / wp) ** 4) * gamma**r
    return out


def _shape_m0(omega_p: float, gamma: float) -> float:
    f = lambda w: float(_jonswap_shape(np.array([w]), omega_p, gamma)[0])  # noqa: E731
    lo, hi = 0.3 * omega_p, 3.0 * omega_p
    m_mid = integrate.quad(f, lo, hi, points=[omega_p], limit=200, epsabs=0, epsrel=1e-10)[0]
    m_hi = integrate.quad(f, hi, np.inf, limit=200, epsabs=0, epsrel=1e-10)[0]
    return m_mid + m_hi  # below 0.3 omega_p the shape is < exp(-150): nothing


def jonswap(omega, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP wave spectrum ``S(omega)`` [m^2 s / rad] normalised so ``4 sqrt(m0) = hs``.

    ``omega`` in rad/s; ``tp`` is the peak period [s]; ``gamma = 1`` gives Pierson-Moskowitz.
    """
    check_positive("significant wave height", hs)
    check_positive("peak period", tp)
    if not (np.isfinite(gamma) and gamma >= 1.0):
        raise ValueError(f"JONSWAP gamma must be >= 1, got {gamma!r}")
    omega_p = 2.0 * math.pi / tp
    scale = (hs / 4.0) ** 2 / _shape_m0(omega_p, gamma)
    return scale * _jonswap_shape(np.asarray(omega, dtype=np.float64), omega_p, gamma)


def _cos2s_norm(s: float) -> float:
    # C(s) = 2^(2s-1) Gamma(s+1)^2 / (pi Gamma(2s+1)), computed in logs for large s.
    return math.exp(
        (2 * s - 1) * math.log(2.0) + 2 * special.gammaln(s + 1) - special.gammaln(2 * s + 1)
    ) / math.pi


def cos2s_spreading(theta, s: float) -> np.ndarray:
    """Directional spreading ``D(theta) = C(s) cos^(2s)(theta / 2)`` [1/rad] on ``(-pi, pi]``.

    ``theta`` is the offset from the mean wave direction [rad]; ``D`` integrates to one.
    """
    check_positive("spreading exponent s", s)
    th = np.asarray(theta, dtype=np.float64)
    return _cos2s_norm(s) * np.abs(np.cos(th / 2.0)) ** (2.0 * s)


def sample_cos2s_directions(rng: np.random.Generator, n: int, s: float) -> np.ndarray:
    """``n`` direction offsets [rad] drawn from :func:`cos2s_spreading` (inverse CDF on a grid)."""
    grid = np.linspace(-math.pi, math.pi, 4001)
    pdf = cos2s_spreading(grid, s)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]) * np.diff(grid))])
    cdf /= cdf[-1]
    return np.interp(rng.random(n), cdf, grid)


def sample_cos2s_directions_each(rng: np.random.Generator, s: np.ndarray,
                                 n_grid: int = 1441) -> np.ndarray:
    """One direction offset [rad] per entry of ``s``, each drawn from ``cos2s_spreading(., s_i)``
    (inverse CDF on a grid of ``n_grid`` points; for frequency-dependent spreading)."""
    s = np.asarray(s, dtype=np.float64)
    if s.ndim != 1 or not np.all(np.isfinite(s) & (s > 0)):
        raise ValueError("spreading exponents s must be a 1-D array of positive numbers")
    grid = np.linspace(-math.pi, math.pi, int(n_grid))
    u = rng.random(s.size)
    log_c = np.abs(np.cos(grid / 2.0))
    with np.errstate(divide="ignore"):
        log_c = np.log(log_c)  # -inf at the ends: cos^(2s) -> 0 there
    out = np.empty(s.size)
    for i, si in enumerate(s):
        pdf = np.exp(2.0 * si * log_c)
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]))])
        out[i] = np.interp(u[i] * cdf[-1], cdf, grid)
    return out
