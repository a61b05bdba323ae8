"""Pins of ``predictor._lib.intervals`` (issue 13): the bootstrap's percentiles reproduced exactly,
and the Wilson interval against published values to the precision they are printed with.

``scripts/mutation_test.py`` plants mutations (a 90 % interval reported as 95 %, the seed or the
NaN filter dropped, the Wilson centre or half-width altered) that these tests must kill.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from predictor._lib.intervals import Z_95, bootstrap_interval, wilson_interval


def _reference(statistic, n: int, n_boot: int, seed: int, level: float) -> tuple[float, float]:
    """The documented percentile bootstrap, written out: ``n_boot`` resamples with replacement
    of ``range(n)`` from ``default_rng(seed)``, NaN statistics dropped, the central ``level``
    interval by ``np.quantile``."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    values = np.array([statistic(row) for row in idx], dtype=float)
    values = values[np.isfinite(values)]
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(values, [alpha, 1.0 - alpha])
    return float(low), float(high)


X = np.random.default_rng(11).gamma(2.0, size=150)  # skewed: the percentiles are asymmetric


def _mean(idx: np.ndarray) -> float:
    return float(X[idx].mean())


@pytest.mark.parametrize("seed", [0, 3, 12345])
@pytest.mark.parametrize("n_boot", [200, 1000])
def test_default_is_the_95_percent_percentile_interval(seed, n_boot):
    got = bootstrap_interval(_mean, X.size, n_boot=n_boot, seed=seed)
    assert got == _reference(_mean, X.size, n_boot, seed, 0.95)
    # and not a narrower interval relabelled as 95 %
    assert got != _reference(_mean, X.size, n_boot, seed, 0.90)


@pytest.mark.parametrize("level", [0.5, 0.8, 0.9, 0.99])
def test_other_levels_are_their_own_percentiles(level):
    got = bootstrap_interval(_mean, X.size, n_boot=500, seed=7, level=level)
    assert got == _reference(_mean, X.size, 500, 7, level)


def test_wider_level_gives_a_wider_interval_in_the_ratio_of_normal_quantiles():
    # for a mean of n = 150 the bootstrap distribution is near normal: the 95 % / 68.3 %
    # width ratio is about 1.96 (measured 1.91 with seed 1, 1.91-2.04 over seeds 1-3; a 90 %
    # interval relabelled as 95 % gives 1.64)
    lo95, hi95 = bootstrap_interval(_mean, X.size, n_boot=4000, seed=1, level=0.95)
    lo68, hi68 = bootstrap_interval(_mean, X.size, n_boot=4000, seed=1,
                                    level=math.erf(1 / math.sqrt(2)))
    assert (hi95 - lo95) / (hi68 - lo68) == pytest.approx(Z_95, rel=0.05)


def test_seed_is_used():
    a = bootstrap_interval(_mean, X.size, n_boot=300, seed=1)
    assert a == bootstrap_interval(_mean, X.size, n_boot=300, seed=1)
    assert a != bootstrap_interval(_mean, X.size, n_boot=300, seed=2)


def test_nan_resamples_are_dropped_not_propagated():
    flags = np.zeros(40, dtype=bool)
    flags[:3] = True  # a resample may draw none of the three "recoveries"

    def per_flag(idx: np.ndarray) -> float:
        k = flags[idx].sum()
        return float(len(idx) / k) if k else math.nan

    got = bootstrap_interval(per_flag, 40, n_boot=500, seed=4)
    assert all(math.isfinite(v) for v in got)
    assert got == _reference(per_flag, 40, 500, 4, 0.95)
    assert bootstrap_interval(lambda idx: math.nan, 10, n_boot=20) == pytest.approx(
        (math.nan, math.nan), nan_ok=True)


def test_resamples_draw_every_unit():
    # with replacement from all of range(n): the last unit is drawn too
    seen = set()

    def record(idx: np.ndarray) -> float:
        seen.update(idx.tolist())
        return 0.0

    bootstrap_interval(record, 5, n_boot=200, seed=0)
    assert seen == {0, 1, 2, 3, 4}


def test_bootstrap_bad_input_and_empty():
    assert bootstrap_interval(_mean, 0) == pytest.approx((math.nan, math.nan), nan_ok=True)
    with pytest.raises(ValueError, match="n_boot"):
        bootstrap_interval(_mean, 10, n_boot=0)
    for level in (0.0, 1.0, 1.5):
        with pytest.raises(ValueError, match="level"):
            bootstrap_interval(_mean, 10, level=level)


# -- Wilson ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        # Newcombe (1998), Table I, method 3 (Wilson score without continuity correction),
        # printed to 4 decimals
        (81, 263, "0.2553", "0.3662"),
        (15, 148, "0.0624", "0.1605"),
        (0, 20, "0.0000", "0.1611"),
        (1, 29, "0.0061", "0.1718"),
    ],
)
def test_wilson_matches_newcombe_to_the_printed_precision(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    tol = 0.5e-4 + 1e-12  # half a unit of the last printed digit
    assert lo == pytest.approx(float(low), abs=tol)
    assert hi == pytest.approx(float(high), abs=tol)


def test_wilson_closed_form_and_symmetry():
    # the score interval solves |p - pi| = z sqrt(pi (1 - pi) / n): both ends satisfy it exactly
    for k, n in [(3, 17), (50, 100), (99, 100), (1, 1000)]:
        p = k / n
        for end in wilson_interval(k, n):
            assert abs(p - end) == pytest.approx(Z_95 * math.sqrt(end * (1 - end) / n),
                                                 rel=1e-9)
        lo, hi = wilson_interval(k, n)
        lo2, hi2 = wilson_interval(n - k, n)
        assert (lo, hi) == pytest.approx((1 - hi2, 1 - lo2), abs=1e-15)
    assert Z_95 == pytest.approx(1.959963984540054, rel=1e-15)
    assert wilson_interval(0, 7)[0] == 0.0 and wilson_interval(7, 7)[1] == 1.0
