"""Pins of ``agents.stats`` (issue 13): the result objects carry exactly the numbers of
``predictor._lib.intervals``, with the seed and bootstrap size they were asked for.

``scripts/mutation_test.py`` plants mutations in ``agents/stats.py`` that these must kill.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.stats import (
    Estimate,
    Rate,
    UnsafeLandingRate,
    bootstrap_interval,
    estimate,
    format_interval,
    rate,
    wilson_interval,
)

X = np.random.default_rng(2).exponential(size=60)


def _mean(idx: np.ndarray) -> float:
    return float(X[idx].mean())


def test_estimate_is_the_statistic_on_all_units_with_the_seeded_bootstrap():
    e = estimate(_mean, X.size, n_boot=250, seed=9)
    assert isinstance(e, Estimate)
    assert e.value == pytest.approx(X.mean(), rel=1e-15)
    assert (e.low, e.high) == bootstrap_interval(_mean, X.size, n_boot=250, seed=9)
    assert (e.low, e.high) != bootstrap_interval(_mean, X.size, n_boot=250, seed=0)
    assert e.n == X.size
    empty = estimate(_mean, 0)
    assert math.isnan(empty.value) and math.isnan(empty.low) and empty.n == 0


@pytest.mark.parametrize(("k", "n"), [(0, 12), (3, 12), (12, 12), (7, 1000)])
def test_rate_is_k_over_n_with_the_wilson_interval(k, n):
    r = rate(k, n)
    assert isinstance(r, Rate)
    assert r.value == k / n
    assert (r.low, r.high) == wilson_interval(k, n)
    assert (r.k, r.n) == (k, n)
    assert r.to_dict() == {"value": k / n, "low": r.low, "high": r.high, "k": k, "n": n}


def test_unsafe_rate_dict_nests_the_per_landing_rate():
    per = rate(2, 9)
    u = UnsafeLandingRate(**rate(2, 30).to_dict(), per_landing=per)
    d = u.to_dict()
    assert d["k"] == 2 and d["n"] == 30 and d["value"] == 2 / 30
    assert d["per_landing"] == per.to_dict()


def test_format_interval():
    assert format_interval(0.123, 0.101, 0.148, percent=True) == "12.3 % [10.1, 14.8]"
    assert format_interval(0.412, 0.38, 0.45) == "0.412 [0.38, 0.45]"
    assert format_interval(math.nan, 0.0, 1.0) == "n/a"
    assert str(rate(1, 4)) == "25.0 % [{:.1f}, {:.1f}]".format(
        *(100 * v for v in wilson_interval(1, 4)))
