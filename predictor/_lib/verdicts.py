"""Verdicts: the sentences a report states, each decided from numbers with their intervals by a
stated rule (no fixed sentence states a measurable claim). The rules every package's reports
share; the decision benchmark's own wording (costs, decision windows, rankings) is
:mod:`agents.benchmark.verdicts`.

Rules:

* two rates of independent samples differ only when Newcombe's 95 % interval of their difference
  (hybrid Wilson score, Newcombe 1998, method 10) excludes 0;
* deterministic figures (an RMSE over every decision time of the records, no sampling
  interval) differ only beyond a stated relative tolerance (:data:`RMSE_RTOL`).
"""

from __future__ import annotations

import dataclasses
import math

from predictor._lib.intervals import Z_95, wilson_interval

__all__ = [
    "RMSE_RTOL",
    "Verdict",
    "compare_deterministic",
    "compare_rates",
    "format_signed",
    "newcombe_interval",
]

#: Two deterministic RMSEs closer than this relative difference are a tie.
RMSE_RTOL = 0.01


@dataclasses.dataclass(frozen=True)
class Verdict:
    """A decided comparison: ``outcome`` (a short label such as ``"cheaper"``, ``"tie"``) and
    ``sentence`` (what the report prints)."""

    outcome: str
    sentence: str


def format_signed(x: float, digits: int = 3) -> str:
    return f"{x:+.{digits}f}"


def newcombe_interval(k1: int, n1: int, k2: int, n2: int, z: float = Z_95
                      ) -> tuple[float, float]:
    """95 % interval of ``k1/n1 - k2/n2`` for independent samples (Newcombe's hybrid Wilson
    score method); ``(nan, nan)`` when either sample is empty."""
    if n1 <= 0 or n2 <= 0:
        return math.nan, math.nan
    p1, p2 = k1 / n1, k2 / n2
    l1, u1 = wilson_interval(k1, n1, z)
    l2, u2 = wilson_interval(k2, n2, z)
    d = p1 - p2
    low = d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)
    high = d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)
    return low, high


def compare_rates(a: str, b: str, k_a: int, n_a: int, k_b: int, n_b: int,
                  what: str = "rate") -> Verdict:
    """``a``'s rate ``k_a/n_a`` against ``b``'s ``k_b/n_b`` (independent samples)."""
    lo, hi = newcombe_interval(k_a, n_a, k_b, n_b)
    if not math.isfinite(lo):
        return Verdict("undecided", f"{a} and {b} cannot be compared ({what}: no samples)")
    pa, pb = k_a / n_a, k_b / n_b
    ci = (f"{100 * pa:.1f} % vs {100 * pb:.1f} %, difference 95 % "
          f"[{100 * lo:+.1f}, {100 * hi:+.1f}] points")
    if hi < 0:
        return Verdict("lower", f"{a} has the lower {what} ({ci})")
    if lo > 0:
        return Verdict("higher", f"{a} has the higher {what} ({ci})")
    return Verdict("tie", f"{a} and {b} tie in {what} ({ci})")


def compare_deterministic(a: str, b: str, value_a: float, value_b: float, what: str,
                          rtol: float = RMSE_RTOL) -> Verdict:
    """Two deterministic figures (lower is better): a difference counts beyond ``rtol`` of the
    larger one."""
    scale = max(abs(value_a), abs(value_b))
    if scale == 0 or abs(value_a - value_b) <= rtol * scale:
        return Verdict("tie", f"{a} and {b} tie in {what} ({value_a:.3g} vs {value_b:.3g}, "
                              f"within {100 * rtol:g} %)")
    if value_a < value_b:
        return Verdict("lower", f"{a} has the lower {what} ({value_a:.3g} vs {value_b:.3g})")
    return Verdict("higher", f"{a} has the higher {what} ({value_a:.3g} vs {value_b:.3g})")
