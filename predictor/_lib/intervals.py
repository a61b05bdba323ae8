"""Interval estimates, the one implementation every package uses: Wilson score intervals for
rates and seeded percentile bootstraps for ratios and means.

Rates (a count ``k`` of ``n`` trials: unsafe landings, interval coverage) get the Wilson score
interval (Wilson 1927; recommended by Newcombe 1998 and by
``../shared/reference/ship-and-approach-facts.md``, "Evaluating decision policies"). Ratios and
means get a percentile bootstrap over independent units with a fixed seed, so every interval is
reproducible bit for bit.

Both are written here rather than taken from scipy, measured (scipy 1.17, numpy 2.4): scipy's
``binomtest(k, n).proportion_ci(method="wilson")`` differs from :func:`wilson_interval` in the last
bit (up to 2.2e-16) in 105 of 189 ``(k, n)`` cases (n 1-2400) and takes 2.8 ms against 4 us (700x);
``scipy.stats.bootstrap(..., method="percentile", vectorized=False)`` on the index array draws
the same resamples but differs in the last bit (up to 4.4e-16: percentile against quantile
arithmetic) in 53 of 120 cases (mean and ratio statistics, n 5-400, 1000 resamples), returns
``(nan, nan)`` where a resample's statistic is NaN (no recoveries drawn) instead of dropping it,
and takes 73 ms against 19 ms (a 300-episode mean, 1000 resamples).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from predictor.base import check_in_range, check_positive

__all__ = ["Z_95", "bootstrap_indices", "bootstrap_interval", "wilson_interval"]

#: Two-sided 95 % standard-normal quantile, ``scipy.stats.norm.ppf(0.975)``.
Z_95: float = 1.959963984540054


def wilson_interval(k: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval for ``k`` successes in ``n`` trials (``(0, 1)`` when ``n == 0``).

    >>> [round(x, 4) for x in wilson_interval(5, 10)]
    [0.2366, 0.7634]
    """
    k, n = int(k), int(n)
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"wilson_interval needs 0 <= k <= n, got k={k}, n={n}")
    check_positive("z", z)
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


def bootstrap_indices(n: int, n_boot: int = 1000, seed: int = 0) -> np.ndarray:
    """The ``(n_boot, n)`` resample index matrix :func:`bootstrap_interval` draws (same seed,
    same draws), for statistics computed on all resamples at once."""
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    return np.random.default_rng(seed).integers(0, max(n, 1), size=(n_boot, n))


def bootstrap_interval(
    statistic: Callable[[np.ndarray], float],
    n: int,
    n_boot: int = 1000,
    seed: int = 0,
    level: float = 0.95,
    quantiles: tuple[float, float] | None = None,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic(indices)`` over ``n`` resampled units.

    ``statistic`` receives an integer index array (a resample with replacement of ``range(n)``,
    the rows of :func:`bootstrap_indices`) and returns a float; NaN resamples (e.g. no recoveries
    drawn) are dropped. Seeded, so the interval is reproducible. Returns ``(nan, nan)`` when
    ``n == 0`` or every resample is NaN. The bounds are the resamples' quantiles at
    ``(alpha, 1 - alpha)``, ``alpha = (1 - level) / 2``, or at ``quantiles`` if given: the
    literal ``(0.025, 0.975)`` is not level 0.95's (``alpha`` is 0.025000000000000022 in floating
    point), so its bounds may differ from that level's in the last bit.
    """
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    check_in_range("level", level, 0.0, 1.0, low_open=True, high_open=True)
    if n <= 0:
        return math.nan, math.nan
    idx = bootstrap_indices(n, n_boot, seed)
    values = np.array([statistic(row) for row in idx], dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return math.nan, math.nan
    alpha = (1 - level) / 2
    low, high = np.quantile(values, list(quantiles or (alpha, 1 - alpha)))
    return float(low), float(high)
