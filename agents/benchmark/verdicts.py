"""The decision benchmark's verdicts: costs, rankings and decision windows, each decided from the
numbers with their intervals by a stated rule (the shared rules, rates and deterministic
figures, are :mod:`predictor._lib.verdicts`).

Rules:

* a paired difference (``a - b``, with its bootstrap 95 % interval) counts only when the interval
  excludes 0: ``a`` is *cheaper* (high < 0), *costlier* (low > 0), else the two *tie*;
* a decision window is an *interior optimum* only when the cheapest window is neither end of the
  sweep and both ends cost more by a paired difference that excludes 0;
* a "best" threshold setting that never lands (no landing in its episodes) is named as such.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from predictor._lib.verdicts import Verdict
from predictor._lib.verdicts import format_signed as _fmt

__all__ = ["compare_costs", "rank_with_ties", "window_optimum"]

def compare_costs(a: str, b: str, diff: Any) -> Verdict:
    """``a`` against ``b`` by the paired expected-cost difference ``diff`` = cost(a) - cost(b)
    (an object with ``value``, ``low``, ``high``): negative means ``a`` is cheaper."""
    if not (math.isfinite(diff.low) and math.isfinite(diff.high)):
        return Verdict("undecided", f"{a} and {b} cannot be compared (no interval)")
    ci = f"difference {_fmt(diff.value)}, 95 % [{_fmt(diff.low)}, {_fmt(diff.high)}]"
    if diff.high < 0:
        return Verdict("cheaper", f"{a} is cheaper than {b} ({ci})")
    if diff.low > 0:
        return Verdict("costlier", f"{a} costs more than {b} ({ci})")
    return Verdict("tie", f"{a} and {b} tie ({ci}: the interval includes 0)")


def rank_with_ties(costs: Mapping[str, float], diffs_to_best: Mapping[str, Any]
                   ) -> list[tuple[str, int, bool]]:
    """``[(name, rank, tied_with_best)]`` by point estimate (rank 1 = cheapest);
    ``tied_with_best`` when the paired difference to the cheapest includes 0 (the cheapest is
    tied with itself)."""
    order = sorted(costs, key=lambda k: (costs[k], k))
    out = []
    for rank, name in enumerate(order, 1):
        d = diffs_to_best.get(name)
        tied = rank == 1 or (d is not None and d.low <= 0 <= d.high)
        out.append((name, rank, bool(tied)))
    return out


def window_optimum(label: str, windows: Sequence[float], costs: Sequence[float],
                   diff_first: Any, diff_last: Any) -> Verdict:
    """Where the cheapest decision window of a curve lies. ``diff_first`` and ``diff_last`` are
    the paired differences cost(first window) - cost(cheapest) and cost(last) - cost(cheapest)."""
    i = min(range(len(costs)), key=lambda k: costs[k])
    w = windows[i]
    if i in (0, len(costs) - 1):
        return Verdict("edge", f"{label}: the cheapest window is {w:g} s, the "
                               f"{'shortest' if i == 0 else 'longest'} swept (no interior "
                               "optimum in this range)")
    first = diff_first.low > 0
    last = diff_last.low > 0
    if first and last:
        return Verdict("interior", f"{label}: an interior optimum at {w:g} s (the shortest, "
                                   f"{windows[0]:g} s, costs {_fmt(diff_first.value)} more, "
                                   f"95 % [{_fmt(diff_first.low)}, {_fmt(diff_first.high)}]; "
                                   f"the longest, {windows[-1]:g} s, {_fmt(diff_last.value)}, "
                                   f"[{_fmt(diff_last.low)}, {_fmt(diff_last.high)}])")
    if not (first or last):
        ends = f"either end of the swept range ({windows[0]:g}-{windows[-1]:g} s)"
    else:
        end, d = (windows[-1], diff_last) if first else (windows[0], diff_first)
        ends = (f"the {'longest' if first else 'shortest'} window swept, {end:g} s "
                f"({_fmt(d.value)} more, 95 % [{_fmt(d.low)}, {_fmt(d.high)}])")
    return Verdict("flat", f"{label}: cheapest at {w:g} s, but not significantly cheaper than "
                           f"{ends}")
