"""Interval estimates for evaluation summaries: Wilson score intervals and seeded bootstraps.

Rates (a count ``k`` of ``n`` trials) get the Wilson score interval (Wilson 1927; recommended by
Newcombe 1998 and by ``../shared/reference/ship-and-approach-facts.md``, "Evaluating decision
policies"). Ratios and means (wave-offs per recovery, time to recovery, expected cost) get a
percentile bootstrap over episodes with a fixed seed, so every interval is reproducible.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

#: Two-sided 95 % standard-normal quantile, ``scipy.stats.norm.ppf(0.975)``.
Z_95: float = 1.959963984540054


@dataclass(frozen=True)
class Rate:
    """A proportion ``k / n`` with its Wilson 95 % interval ``[low, high]``.

    ``value`` is NaN (and the interval ``[0, 1]``) when ``n == 0``.
    """

    value: float
    low: float
    high: float
    k: int
    n: int

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        return format_interval(self.value, self.low, self.high, percent=True)


@dataclass(frozen=True)
class UnsafeLandingRate(Rate):
    """The unsafe-landing rate per episode (``value``/``low``/``high``), and per landing.

    A landing is an approach that reached the deck (trap, bolter or unsafe outcome).
    """

    per_landing: Rate | None = None

    def to_dict(self) -> dict:
        d = {f: getattr(self, f) for f in ("value", "low", "high", "k", "n")}
        d["per_landing"] = None if self.per_landing is None else self.per_landing.to_dict()
        return d


@dataclass(frozen=True)
class Estimate:
    """A ratio or mean with a 95 % bootstrap interval; ``n`` is the number of episodes used."""

    value: float
    low: float
    high: float
    n: int

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        return format_interval(self.value, self.low, self.high, percent=False)


def format_interval(value: float, low: float, high: float, percent: bool = False) -> str:
    """``"12.3 % [10.1, 14.8]"`` or ``"0.412 [0.38, 0.45]"``; ``"n/a"`` for NaN."""
    if not math.isfinite(value):
        return "n/a"
    if percent:
        return f"{100 * value:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"
    return f"{value:.3g} [{low:.3g}, {high:.3g}]"


def wilson_interval(k: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval for ``k`` successes in ``n`` trials (``(0, 1)`` when ``n == 0``).

    >>> [round(x, 4) for x in wilson_interval(5, 10)]
    [0.2366, 0.7634]
    """
    k, n = int(k), int(n)
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"wilson_interval needs 0 <= k <= n, got k={k}, n={n}")
    if z <= 0 or not math.isfinite(z):
        raise ValueError(f"z must be positive and finite, got {z}")
    if n == 0:
        return 0.0, 1.0
    p = k / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    # Clamp rounding noise; at k = 0 (k = n) the exact lower (upper) bound is 0 (1).
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return low, high


def rate(k: int, n: int) -> Rate:
    """:class:`Rate` for ``k`` of ``n``."""
    low, high = wilson_interval(k, n)
    value = k / n if n > 0 else math.nan
    return Rate(value=value, low=low, high=high, k=int(k), n=int(n))


def bootstrap_interval(
    statistic: Callable[[np.ndarray], float],
    n: int,
    n_boot: int = 1000,
    seed: int = 0,
    level: float = 0.95,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic(indices)`` over ``n`` resampled episodes.

    ``statistic`` receives an integer index array (a resample with replacement of ``range(n)``)
    and returns a float; NaN resamples (e.g. no recoveries drawn) are dropped. Seeded, so the
    interval is reproducible. Returns ``(nan, nan)`` when ``n == 0`` or every resample is NaN.
    """
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    if not 0 < level < 1:
        raise ValueError(f"level must be in (0, 1), got {level}")
    if n <= 0:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    values = np.array([statistic(row) for row in idx], dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return math.nan, math.nan
    alpha = (1 - level) / 2
    low, high = np.quantile(values, [alpha, 1 - alpha])
    return float(low), float(high)


def estimate(
    statistic: Callable[[np.ndarray], float], n: int, n_boot: int = 1000, seed: int = 0
) -> Estimate:
    """:class:`Estimate`: ``statistic`` on all ``n`` episodes with its bootstrap interval."""
    value = float(statistic(np.arange(n))) if n > 0 else math.nan
    low, high = bootstrap_interval(statistic, n, n_boot=n_boot, seed=seed)
    return Estimate(value=value, low=low, high=high, n=int(n))
