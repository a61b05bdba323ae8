"""The metric vocabulary: one key, label and unit per evaluation metric, shared by every output.

Every number the harness reports has one name everywhere. JSON (``results.json``,
``sweep.json``, a training run's ``*.evaluation.json``) and CSV (``summary.csv``,
``episodes.csv``) store a metric under its *key* in its *stored* unit (rates as fractions, times
in seconds, costs per episode); the terminal tables of ``deck-landing evaluate`` and ``sweep``,
the markdown reports and the plots show its *label* and its *display* unit, the stored value
times ``scale`` (rates in percent):

================================== ================================ ==========================
key                                label [display unit]             stored as
================================== ================================ ==========================
``safe_recovery_rate``             safe recovery [%]                traps / episodes
``unsafe_landing_rate``            unsafe / episode [%]             unsafe outcomes / episodes
``unsafe_per_landing``             unsafe / landing [%]             unsafe / landings
``wave_offs_per_recovery``         wave-offs / recovery             wave-offs / traps
``bolters_per_recovery``           bolters / recovery               bolters / traps
``budget_exhausted_rate``          budget exhausted [%]             episodes / episodes
``mean_time_to_recovery_s``        time to recovery [s]             seconds
``missed_opportunity_rate``        missed opp. / approach [%]       approaches / approaches
``wave_off_rate``                  wave-offs / approach [%]         wave-offs / approaches
``expected_cost``                  expected cost                    cost per episode
================================== ================================ ==========================

The first eight but ``unsafe_per_landing`` (a view of ``unsafe_landing_rate``) and
``wave_off_rate`` (an evaluation detail) are :data:`agents.evaluation.SUMMARY_KEYS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Metric:
    """One metric: its ``key`` (JSON, CSV), ``label`` and display ``unit`` (tables, plots) and
    the ``scale`` from the stored value to the displayed one."""

    key: str
    label: str
    unit: str = ""
    scale: float = 1.0

    @property
    def heading(self) -> str:
        """The label with its display unit: ``"unsafe / episode [%]"``."""
        return f"{self.label} [{self.unit}]" if self.unit else self.label

    def shown(self, value: float) -> float:
        """``value`` (stored unit) in the display unit."""
        return float(value) * self.scale

    def format(self, value: float, low: float | None = None, high: float | None = None) -> str:
        """``value`` in the display unit, with ``[low, high]`` when given: ``"12.3"``,
        ``"12.3 [10.1, 14.6]"``; ``"n/a"`` for a missing or non-finite value."""
        if value is None or not math.isfinite(value):
            return "n/a"
        spec = ".1f" if self.unit == "%" else ".3g"
        text = f"{self.shown(value):{spec}}"
        if low is not None and high is not None:
            text += f" [{self.shown(low):{spec}}, {self.shown(high):{spec}}]"
        return text


def _rate(key: str, label: str) -> Metric:
    return Metric(key, label, "%", 100.0)


#: The vocabulary (module docstring), in the order of the tables.
METRICS: dict[str, Metric] = {m.key: m for m in (
    _rate("safe_recovery_rate", "safe recovery"),
    _rate("unsafe_landing_rate", "unsafe / episode"),
    _rate("unsafe_per_landing", "unsafe / landing"),
    Metric("wave_offs_per_recovery", "wave-offs / recovery"),
    Metric("bolters_per_recovery", "bolters / recovery"),
    _rate("budget_exhausted_rate", "budget exhausted"),
    Metric("mean_time_to_recovery_s", "time to recovery", "s"),
    _rate("missed_opportunity_rate", "missed opp. / approach"),
    _rate("wave_off_rate", "wave-offs / approach"),
    Metric("expected_cost", "expected cost"),
)}


def metric(key: str) -> Metric:
    """The :class:`Metric` named ``key``; a ``KeyError`` listing the known keys otherwise."""
    try:
        return METRICS[key]
    except KeyError:
        raise KeyError(f"unknown metric {key!r}; known: {', '.join(METRICS)}") from None
