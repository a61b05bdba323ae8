"""deck_env.motion.benchmark_input: the drawn sea a record's benchmark series carry."""

from __future__ import annotations

import numpy as np

from deck_env.motion import DOFS, MotionRecord, benchmark_series
from deck_env.motion.benchmark_input import sea_parameters
from predictor.benchmark import SeriesSet


def _rec(**meta):
    t = np.arange(101) / 20.0
    disp = {d: np.sin((0.5 + 0.1 * i) * t) for i, d in enumerate(DOFS)}
    return MotionRecord(t, disp, metadata={"source": "test", "condition": "high",
                                           "realization": 3, **meta})


def test_sea_parameters_are_the_fields_and_extra_keys_that_describe_the_sea():
    rec = _rec(sea_state=6, heading_deg=135.0, speed_kn=15.0,
               extra={"hs_m": 5.6, "tp_s": np.float64(12.0), "spreading_s_max": None,
                      "swell_hs_m": 1.9, "swell_heading_deg": 99.0, "seed": 7,
                      "phase_seed_entropy": [1, 2], "method": "JONSWAP", "swell_list": [1.0]})
    got = sea_parameters(rec.metadata)
    assert got == {"sea_state": 6, "heading_deg": 135.0, "speed_kn": 15.0, "hs_m": 5.6,
                   "tp_s": 12.0, "spreading_s_max": None, "swell_hs_m": 1.9,
                   "swell_heading_deg": 99.0}
    # a drawn value in extra wins over the field of the same name
    assert sea_parameters(_rec(heading_deg=135.0, extra={"heading_deg": 141.5}).metadata) \
        == {"heading_deg": 141.5}
    assert sea_parameters(_rec().metadata) == {}


def test_benchmark_series_carry_their_record_s_sea():
    recs = [_rec(extra={"hs_m": 5.6}), _rec(realization=4, extra={"hs_m": 5.8})]
    data = SeriesSet(benchmark_series(recs, ("heave", "roll")))
    assert data.parameters(("high", 3)) == {"hs_m": 5.6}
    assert data.parameters(("high", 4)) == {"hs_m": 5.8}
