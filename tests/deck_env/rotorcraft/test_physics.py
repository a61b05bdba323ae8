"""The rotorcraft's recovery physics (:mod:`deck_env.rotorcraft.physics`) by hand: the contact
and its securing window, the outcome precedence and its limits, and when each outcome is known."""

from __future__ import annotations

import numpy as np
import pytest

from deck_env.rotorcraft.physics import (
    ATTITUDE_EXCEEDED,
    HARD_LANDING,
    NO_CONTACT,
    NOT_SECURED,
    SECURED,
    ContactBatch,
    RotorcraftLimits,
    classify,
    resolution_time,
    solve_contact,
)

LIMITS = RotorcraftLimits()  # sink 3 m/s, roll 5 deg, pitch 3 deg


def batch(sink=(1.0,), roll=(0.0,), pitch=(0.0,), secure_roll=None, secure_pitch=None,
          contact=None, d=None, d_break=None) -> ContactBatch:
    sink = np.asarray(sink, dtype=float)
    m = sink.size
    roll, pitch = np.broadcast_to(roll, m).astype(float), np.broadcast_to(pitch, m).astype(float)
    return ContactBatch(
        d=np.zeros(m) if d is None else np.asarray(d, dtype=float), sink_rate=sink, roll=roll,
        pitch=pitch,
        contact=np.ones(m, dtype=bool) if contact is None else np.asarray(contact, dtype=bool),
        secure_roll=np.abs(roll) if secure_roll is None else np.asarray(secure_roll, float),
        secure_pitch=np.abs(pitch) if secure_pitch is None else np.asarray(secure_pitch, float),
        min_clearance=np.zeros(m),
        d_break=np.full(m, np.nan) if d_break is None else np.asarray(d_break, float))


def test_classify_limits_are_strict_and_each_rule_alone():
    # at each limit: safe (secured); just beyond it: that rule's outcome
    b = batch(sink=[3.0, 3.0 + 1e-9, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
              roll=[0.0, 0.0, 5.0, -5.0 - 1e-9, 0.0, 0.0, 0.0, 0.0],
              pitch=[0.0, 0.0, 0.0, 0.0, 3.0, -3.0 - 1e-9, 0.0, 0.0],
              secure_roll=[0, 0, 5.0, 5.0 + 1e-9, 0, 0, 5.0 + 1e-9, 0],
              secure_pitch=[0, 0, 0, 0, 3.0, 3.0 + 1e-9, 0, 3.0 + 1e-9])
    assert classify(b, LIMITS).tolist() == [
        SECURED, HARD_LANDING, SECURED, ATTITUDE_EXCEEDED, SECURED, ATTITUDE_EXCEEDED,
        NOT_SECURED, NOT_SECURED]


def test_classify_precedence():
    # hard before attitude before not secured; no contact beats everything
    b = batch(sink=[4.0, 4.0, 1.0, 4.0], roll=[6.0, 0.0, 6.0, 6.0], pitch=[0.0, 4.0, 0.0, 4.0],
              secure_roll=[9.0, 9.0, 9.0, 9.0], contact=[True, True, True, False])
    assert classify(b, LIMITS).tolist() == [HARD_LANDING, HARD_LANDING, ATTITUDE_EXCEEDED,
                                            NO_CONTACT]
    # the securing limits are their own when set
    lim = RotorcraftLimits(secure_max_roll=8.0, secure_max_pitch=4.0)
    b = batch(sink=[1.0] * 3, secure_roll=[7.9, 8.1, 0.0], secure_pitch=[3.9, 0.0, 4.1])
    assert classify(b, lim).tolist() == [SECURED, NOT_SECURED, NOT_SECURED]


def test_resolution_time_of_each_outcome():
    b = batch(sink=[1.0, 4.0, 1.0, 1.0, 1.0], roll=[0.0, 0.0, 6.0, 0.0, 0.0],
              secure_roll=[0.0, 0.0, 6.0, 6.0, 0.0], d=[1.0, 2.0, 3.0, 4.0, 5.0],
              d_break=[np.nan, np.nan, 3.0, 4.7, np.nan], contact=[1, 1, 1, 1, 0])
    codes = classify(b, LIMITS)
    assert codes.tolist() == [SECURED, HARD_LANDING, ATTITUDE_EXCEEDED, NOT_SECURED, NO_CONTACT]
    out = resolution_time(b, codes, securing_s=2.0)
    np.testing.assert_array_equal(out[:4], [3.0, 2.0, 3.0, 4.7])  # secured: after the window
    assert np.isnan(out[4])


@pytest.mark.parametrize("channel", ["roll", "pitch"])
def test_a_pulse_inside_the_securing_window_is_seen(channel):
    # the aircraft sinks at 1 m/s from 2 m onto a still deck: contact at d = 2 s; a 4 deg
    # triangle pulse of roll or pitch peaking at d = 3 s, zero at contact and at the window's
    # end (d = 4 s with a 2 s window)
    d = np.linspace(0.0, 6.0, 601)
    pulse = np.clip(4.0 - 8.0 * np.abs(d - 3.0), 0.0, None)
    att = {"roll": np.zeros_like(d), "pitch": np.zeros_like(d)}
    att[channel] = pulse
    res = solve_contact(d, np.zeros_like(d), np.zeros_like(d), att["roll"], att["pitch"],
                        2.0 - d, np.ones_like(d), securing_s=2.0,
                        secure_limits=(LIMITS.secure_roll, LIMITS.secure_pitch))
    assert res.contact[0] and res.d[0] == pytest.approx(2.0, abs=1e-9)
    assert res.roll[0] == pytest.approx(0.0) and res.pitch[0] == pytest.approx(0.0)
    peak = res.secure_roll[0] if channel == "roll" else res.secure_pitch[0]
    other = res.secure_pitch[0] if channel == "roll" else res.secure_roll[0]
    assert peak == pytest.approx(4.0, abs=1e-9) and other == 0.0
    code = classify(res, LIMITS)[0]
    # 4 deg is within the roll limit (5) but beyond the pitch limit (3)
    assert code == (SECURED if channel == "roll" else NOT_SECURED)
    if channel == "pitch":  # the break: the first sample above 3 deg (d = 3 - 1/8 s)
        assert res.d_break[0] == pytest.approx(2.88, abs=1e-9)
        assert resolution_time(res, classify(res, LIMITS), 2.0)[0] == pytest.approx(2.88)
