"""agents.energy_index: the Energy Index by hand (per channel, max and weighted sum, a sinusoid at
its channel's period), the agent's dwell before landing (it never aborts) and its binding to
DeckLandingRotorcraft-v0 only."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from agents import CurrentStateThresholdAgent, EnergyIndexAgent
from deck_env import ROTORCRAFT_ENV_ID as ID


def fields(phase="hover", **v):
    base = dict(deck_z=0.0, deck_vz=0.0, deck_roll=0.0, deck_pitch=0.0, deck_roll_rate=0.0,
                deck_pitch_rate=0.0)
    base.update(v)
    return dict(base, phase=phase)


LIM = dict(max_sink_rate=3.0, max_roll=5.0, max_pitch=3.0, descent_rate=0.9, decision_dt=0.5)


def test_energy_index_by_hand():
    ag = EnergyIndexAgent(margin=0.0, dwell_s=0.0, **LIM)
    # heave: ((w z)^2 + vz^2) / (3 - 0.9)^2 with w = 2 pi / 7.2 s
    w = 2 * math.pi / 7.2
    f = fields(deck_z=1.0, deck_vz=0.5)
    assert ag.terms(f)["heave"] == pytest.approx((w**2 + 0.25) / 2.1**2)
    # roll: (2 / 5)^2 + (1 / (w_r 5))^2, w_r = 2 pi / 9.1 s
    wr = 2 * math.pi / 9.1
    f = fields(deck_roll=2.0, deck_roll_rate=1.0, deck_pitch=1.5, deck_pitch_rate=0.5)
    e = ag.terms(f)
    assert e["roll"] == pytest.approx(0.16 + (1.0 / (wr * 5.0)) ** 2)
    assert e["pitch"] == pytest.approx(0.25 + (0.5 / (w * 3.0)) ** 2)
    assert ag.index(f) == pytest.approx(max(e.values()))
    summed = EnergyIndexAgent(margin=0.0, combine="sum", weights={"roll": 2.0}, **LIM)
    assert summed.index(f) == pytest.approx(e["heave"] + 2 * e["roll"] + e["pitch"])
    # a sinusoid at the channel's own period has the same index all along: its amplitude
    for phase in np.linspace(0, 2 * np.pi, 7):
        f = fields(deck_roll=4.0 * math.sin(phase), deck_roll_rate=4.0 * wr * math.cos(phase))
        assert ag.terms(f)["roll"] == pytest.approx((4.0 / 5.0) ** 2)
    assert EnergyIndexAgent(margin=0.2).threshold == pytest.approx(0.64)


def test_energy_index_agent_dwells_then_lands_and_never_aborts():
    ag = EnergyIndexAgent(margin=0.1, dwell_s=1.0, **LIM)  # 3 steps at or below 0.81
    calm, rough = fields(), fields(deck_vz=2.0)  # 2^2 / 2.1^2 = 0.91 > 0.81
    seq = [("approach", calm), ("hover", rough), ("hover", calm), ("hover", calm),
           ("hover", calm)]
    acts = [ag.act(dict(f, phase=p)) for p, f in seq]
    assert acts == [0, 0, 0, 0, 1]
    ag.reset(0)
    assert [ag.act(dict(calm, phase=p)) for p in ("approach", "approach", "hover")] == [0, 0, 1]
    assert ag.act(fields("descent", deck_vz=5.0)) == 0  # the LPD signals the start only
    with pytest.raises(ValueError, match="dwell_s"):
        EnergyIndexAgent(dwell_s=-1.0)
    with pytest.raises(ValueError, match="unknown channel"):
        EnergyIndexAgent(periods_s={"yaw": 5.0})


def test_energy_index_agent_binds_to_the_rotorcraft_only(rotorcraft_sea, rotorcraft_kw):
    with pytest.raises(ValueError, match="DeckLandingRotorcraft-v0"):
        EnergyIndexAgent().bind(gym.make("DeckLanding-v0", **rotorcraft_kw(rotorcraft_sea)))
    with pytest.raises(ValueError, match="EnergyIndexAgent"):
        CurrentStateThresholdAgent().bind(gym.make(ID, **rotorcraft_kw(rotorcraft_sea)))
    env = gym.make(ID, **rotorcraft_kw(rotorcraft_sea, max_roll=4.0, descent_rate=1.0))
    ag = EnergyIndexAgent()
    ag.bind(env)
    assert ag.limits["max_roll"] == 4.0 and ag.limits["descent_rate"] == 1.0
    obs, _ = env.reset(seed=0)
    v = env.unwrapped.layout.decode(obs)  # physical values: an unbound agent reads them as is
    loose = EnergyIndexAgent(max_sink_rate=3.0, max_roll=4.0, max_pitch=3.0, descent_rate=1.0)
    assert ag.index(obs) == pytest.approx(loose.index(v), rel=1e-5)


def test_the_threshold_and_the_limits_at_their_edges():
    # an index exactly at the threshold (roll at its limit, margin 0: 1.0 <= 1.0) is calm enough
    ag = EnergyIndexAgent(margin=0.0, dwell_s=0.0, **LIM)
    at_limit = fields(deck_roll=5.0)
    assert ag.index(at_limit) == 1.0 == ag.threshold
    assert ag.act(at_limit) == 1
    assert ag.act(fields(deck_roll=5.001)) == 0
    # the heave limit is the sink-rate margin over the aircraft's own descent
    with pytest.raises(ValueError, match=r"max_sink_rate \(0.9\) must exceed descent_rate"):
        EnergyIndexAgent(**dict(LIM, max_sink_rate=0.9))
