"""agents.metrics: one label and unit per metric, the display scale, and every summary key named."""

from __future__ import annotations

import math

import pytest

from agents.evaluation import SUMMARY_KEYS
from agents.metrics import METRICS, metric


def test_every_summary_key_has_one_metric():
    assert set(SUMMARY_KEYS) <= set(METRICS)
    assert len({m.label for m in METRICS.values()}) == len(METRICS)  # no label shared


def test_rates_display_in_percent_and_others_as_stored():
    unsafe = metric("unsafe_landing_rate")
    assert unsafe.heading == "unsafe / episode [%]"
    assert unsafe.format(0.1234) == "12.3"
    assert unsafe.format(0.1234, 0.1, 0.15) == "12.3 [10.0, 15.0]"
    assert metric("mean_time_to_recovery_s").heading == "time to recovery [s]"
    assert metric("expected_cost").heading == "expected cost"
    assert metric("expected_cost").format(0.15678) == "0.157"
    for m in METRICS.values():
        assert m.scale == (100.0 if m.unit == "%" else 1.0), m.key
    assert metric("wave_offs_per_recovery").format(math.nan) == "n/a"


def test_unknown_metric_lists_the_known_ones():
    with pytest.raises(KeyError, match="unknown metric 'cost'.*expected_cost"):
        metric("cost")
