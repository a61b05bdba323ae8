"""predictor._lib.verdicts: the shared rules (rates, deterministic figures), constructed numbers."""

from __future__ import annotations

import math
from collections import namedtuple

import pytest

from predictor._lib.verdicts import compare_deterministic, compare_rates, newcombe_interval

Estimate = namedtuple("Estimate", "value low high")

def est(value, low, high):
    return Estimate(value, low, high)


def test_newcombe_interval_known_values():
    # Newcombe (1998), Table II, example (a): 56/70 - 48/80 -> [0.0524, 0.3339]
    lo, hi = newcombe_interval(56, 70, 48, 80)
    assert lo == pytest.approx(0.0524, abs=5e-4) and hi == pytest.approx(0.3339, abs=5e-4)
    # symmetric in sign
    lo2, hi2 = newcombe_interval(48, 80, 56, 70)
    assert (lo2, hi2) == pytest.approx((-hi, -lo))
    assert all(math.isnan(x) for x in newcombe_interval(1, 0, 1, 5))


def test_rates_differ_only_beyond_noise():
    # the example: 0.6 % vs 0.6 % is a tie, not a loss
    assert compare_rates("sine", "ar", 6, 1000, 6, 1000, "unsafe-landing rate").outcome == "tie"
    assert compare_rates("sine", "ar", 40, 1000, 6, 1000).outcome == "higher"
    assert compare_rates("sine", "ar", 6, 1000, 40, 1000).outcome == "lower"


def test_deterministic_figures_tie_within_the_tolerance():
    # the example: window-mean RMSEs differing by 5e-6 m are a tie
    assert compare_deterministic("dof", "deck point", 1.372005, 1.372, "RMSE").outcome == "tie"
    assert compare_deterministic("dof", "deck point", 0.32, 0.38, "RMSE").outcome == "lower"
    assert compare_deterministic("dof", "deck point", 0.38, 0.32, "RMSE").outcome == "higher"
    assert compare_deterministic("a", "b", 0.0, 0.0, "RMSE").outcome == "tie"


def test_rates_whose_point_values_differ_still_tie_within_newcombes_interval():
    lo, hi = newcombe_interval(5, 1000, 6, 1000)
    assert lo < 0 < hi
    assert compare_rates("a", "b", 5, 1000, 6, 1000).outcome == "tie"
    assert compare_rates("a", "b", 6, 1000, 5, 1000).outcome == "tie"


def test_newcombe_interval_uses_the_given_z():
    lo95, hi95 = newcombe_interval(56, 70, 48, 80)
    lo68, hi68 = newcombe_interval(56, 70, 48, 80, z=1.0)
    d = 56 / 70 - 48 / 80
    assert lo95 < lo68 < d < hi68 < hi95


def test_the_deterministic_tie_tolerance_is_relative_to_the_larger_figure_and_inclusive():
    # exactly 1 % of the larger figure (the default RMSE_RTOL) is still a tie
    assert compare_deterministic("a", "b", 100.0, 99.0, "RMSE").outcome == "tie"
    assert compare_deterministic("a", "b", 99.0, 100.0, "RMSE").outcome == "tie"
    # relative, not absolute: 5 units apart at 1000 is 0.5 %, a tie
    assert compare_deterministic("a", "b", 1000.0, 1005.0, "RMSE").outcome == "tie"
    assert compare_deterministic("a", "b", 100.0, 98.9, "RMSE").outcome == "higher"
    assert compare_deterministic("a", "b", 98.9, 100.0, "RMSE").outcome == "lower"
