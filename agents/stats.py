"""Interval estimates for evaluation summaries: Wilson score intervals and seeded bootstraps
(:mod:`predictor._lib.intervals`, the project's one implementation) wrapped as result objects.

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

from predictor._lib.intervals import Z_95, bootstrap_interval, wilson_interval

__all__ = ["Z_95", "Estimate", "Rate", "UnsafeLandingRate", "bootstrap_interval", "check_count",
           "estimate", "format_interval", "rate", "wilson_interval"]


def check_count(name: str, value, minimum: int = 0) -> int:
    """Return ``value`` as an ``int`` >= ``minimum`` (a count: episodes, approaches, draws), or
    raise ``ValueError`` naming ``name``; bools and non-integers are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)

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


def rate(k: int, n: int) -> Rate:
    """:class:`Rate` for ``k`` of ``n``."""
    low, high = wilson_interval(k, n)
    value = k / n if n > 0 else math.nan
    return Rate(value=value, low=low, high=high, k=int(k), n=int(n))


def estimate(
    statistic: Callable[[np.ndarray], float], n: int, n_boot: int = 1000, seed: int = 0
) -> Estimate:
    """:class:`Estimate`: ``statistic`` on all ``n`` episodes with its bootstrap interval."""
    value = float(statistic(np.arange(n))) if n > 0 else math.nan
    low, high = bootstrap_interval(statistic, n, n_boot=n_boot, seed=seed)
    return Estimate(value=value, low=low, high=high, n=int(n))
