"""deck_env.motion.summary: the dominant period and a record's summary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from deck_env.motion.summary import dominant_period, summarize


def test_dominant_period_and_summary():
    fs = 10.0
    t = np.arange(6000) / fs
    assert dominant_period(np.sin(2 * math.pi * t / 8.0), fs) == pytest.approx(8.0, rel=0.05)
    from deck_env.motion import MotionRecord

    rec = MotionRecord(t, {"heave": 0.5 * np.sin(2 * math.pi * t / 8.0),
                           "pitch": np.sin(2 * math.pi * t / 6.0)})
    s = summarize(rec, point=(-10.0, 0.0))
    heave = next(d for d in s.dofs if d.dof == "heave")
    assert heave.rms == pytest.approx(0.5 / math.sqrt(2), rel=1e-3)
    assert heave.significant_amplitude == pytest.approx(2 * 0.5 / math.sqrt(2), rel=1e-3)
    assert s.point is not None and s.point.x == -10.0
    pm = rec.point_motion(-10.0, 0.0)
    assert s.point.vz_rms == pytest.approx(np.sqrt(np.mean(pm.vz**2)))
    s2 = summarize(MotionRecord(t, {"roll": np.sin(t)}))
    assert s2.point is None and "lacks" in s2.point_note
