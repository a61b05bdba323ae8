"""agents.benchmark.verdicts: costs, rankings and decision windows on constructed numbers,
sign conventions included (issue 13)."""

from __future__ import annotations

import math
from collections import namedtuple

from agents.benchmark.verdicts import compare_costs, rank_with_ties, window_optimum

Estimate = namedtuple("Estimate", "value low high")

def est(value, low, high):
    return Estimate(value, low, high)


def test_paired_cost_difference_sign_convention():
    # diff = cost(a) - cost(b): negative means a is cheaper
    assert compare_costs("a", "b", est(-0.2, -0.3, -0.1)).outcome == "cheaper"
    assert compare_costs("a", "b", est(0.2, 0.1, 0.3)).outcome == "costlier"
    v = compare_costs("a", "b", est(-0.05, -0.1, 0.02))
    assert v.outcome == "tie" and "includes 0" in v.sentence
    # an interval touching 0 is a tie, not a difference
    assert compare_costs("a", "b", est(-0.1, -0.2, 0.0)).outcome == "tie"
    assert compare_costs("a", "b", est(0.0, math.nan, math.nan)).outcome == "undecided"
    assert "a is cheaper than b" in compare_costs("a", "b", est(-0.2, -0.3, -0.1)).sentence


def test_rank_with_ties():
    costs = {"a": 0.30, "b": 0.25, "c": 0.90}
    diffs = {"a": est(0.05, -0.01, 0.11), "b": est(0.0, 0.0, 0.0), "c": est(0.65, 0.4, 0.9)}
    assert rank_with_ties(costs, diffs) == [("b", 1, True), ("a", 2, True), ("c", 3, False)]


def test_window_optimum():
    windows = [2.0, 5.0, 8.0, 12.5]
    v = window_optimum("ar", windows, [1.9, 0.2, 0.3, 0.5], est(1.7, 1.2, 2.2), est(0.3, 0.1, 0.5))
    assert v.outcome == "interior" and "5 s" in v.sentence
    # an end that is not significantly worse makes it flat, not interior
    v = window_optimum("ar", windows, [1.9, 0.2, 0.3, 0.5], est(1.7, 1.2, 2.2),
                       est(0.3, -0.1, 0.5))
    assert v.outcome == "flat"
    v = window_optimum("ar", windows, [1.9, 0.9, 0.3, 0.1], est(1.8, 1, 2), est(0.0, 0.0, 0.0))
    assert v.outcome == "edge" and "longest" in v.sentence
    v = window_optimum("ar", windows, [0.1, 0.9, 0.3, 0.2], est(0, 0, 0), est(0.1, 0, 0.2))
    assert v.outcome == "edge" and "shortest" in v.sentence


# -- the rules at their edges (each kills a planted bug of scripts/mutation_test.py) ----------


def test_a_cost_difference_counts_only_when_its_interval_excludes_zero():
    # an interval starting at 0 is a tie, like one ending at 0
    assert compare_costs("a", "b", est(0.1, 0.0, 0.2)).outcome == "tie"
    # the point estimate alone never decides: a positive one with an interval across 0 ties
    assert compare_costs("a", "b", est(0.05, -0.02, 0.1)).outcome == "tie"
    assert compare_costs("a", "b", est(0.2, 0.1, 0.3)).sentence.startswith("a costs more than b")


def test_rank_ties_include_an_interval_touching_zero():
    costs = {"a": 0.30, "b": 0.25}
    diffs = {"a": est(0.05, 0.0, 0.1)}
    assert rank_with_ties(costs, diffs) == [("b", 1, True), ("a", 2, True)]


def test_window_optimum_needs_both_ends_significantly_costlier():
    windows = [2.0, 5.0, 8.0, 12.5]
    # the shortest window's excess is positive but its interval includes 0: flat
    v = window_optimum("ar", windows, [0.4, 0.2, 0.3, 0.5], est(0.2, -0.1, 0.5),
                       est(0.3, 0.1, 0.5))
    assert v.outcome == "flat" and "the shortest window swept, 2 s" in v.sentence
    v = window_optimum("ar", windows, [1.9, 0.2, 0.3, 0.5], est(1.7, 1.2, 2.2),
                       est(0.3, -0.1, 0.5))
    assert v.outcome == "flat" and "the longest window swept, 12.5 s" in v.sentence
    v = window_optimum("ar", windows, [0.4, 0.2, 0.3, 0.5], est(0.2, -0.1, 0.5),
                       est(0.3, -0.1, 0.5))
    assert v.outcome == "flat" and "either end" in v.sentence
