"""Pins of the threshold agents (issue 13): the current-state agent's touchdown estimate with a
pitched deck against a hand computation from the touchdown geometry of
``deck_env/touchdown.py``'s docstring, and what ``rmse_gain`` applies to.

``scripts/mutation_test.py`` plants mutations in ``agents/baselines.py`` that these must kill.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from agents import CurrentStateThresholdAgent, ThresholdAgent
from agents.base import CONTINUE, WAVE_OFF
from agents.benchmark.sweep import threshold_sweep

LIMITS = SimpleNamespace(
    max_sink_rate=7.3, zone_x_max=10.0, min_ramp_clearance=0.0, max_roll=5.0, max_pitch=3.0,
)
GS = 3.5
SINK = 3.3
RAMP_DX = -10.0


def _agent(**kw) -> CurrentStateThresholdAgent:
    return CurrentStateThresholdAgent(margin=0.0, limits=LIMITS, glideslope_deg=GS,
                                      aircraft_sink_rate=SINK, ramp_dx=RAMP_DX, **kw)


def _fields(z=0.0, vz=0.0, roll=0.0, pitch=0.0, time_to_go=2.0):
    return {"time_to_go": time_to_go, "deck_z": z, "deck_vz": vz, "deck_roll": roll,
            "deck_pitch": pitch, "glidepath_dev": 0.0, "glidepath_dev_rate": 0.0}


@pytest.mark.parametrize(
    ("z", "vz", "roll", "pitch"),
    [(0.3, 0.5, 1.0, 1.2), (-0.4, -1.0, -2.0, -1.5), (0.2, 0.0, 0.0, 2.5),
     (-0.25, 2.0, 3.0, 2.0)],
)
def test_touchdown_estimate_with_pitch_by_hand(z, vz, roll, pitch):
    # touchdown.py: hook at height -x tan(gs) along the deck, deck under it z - x sin(p) (bow
    # down +); a frozen deck meets the hook where -x tan(gs) = z - x sin(p); at the ramp
    # (x = ramp_dx) the clearance is -ramp_dx tan(gs) - (z - ramp_dx sin(p))
    tan_gs, sin_p = math.tan(math.radians(GS)), math.sin(math.radians(pitch))
    x = -z / (tan_gs - sin_p)
    assert -x * tan_gs == pytest.approx(z - x * sin_p, abs=1e-12)  # the hand solution
    clearance = -RAMP_DX * tan_gs - (z - RAMP_DX * sin_p)
    got = _agent().touchdown_estimate(_fields(z, vz, roll, pitch))
    assert got == pytest.approx((SINK + vz, x, clearance, roll, pitch), rel=1e-12, abs=1e-12)


def test_pitch_decides_the_ramp_clearance():
    # deck 0.2 m up: level, the clearance is 10 tan(3.5) - 0.2 = 0.41 m; pitched 2 deg bow down
    # (p = +2) the stern rises, the ramp 10 m aft of the target by 10 sin(2 deg) = 0.35 m: 0.06 m
    # left, which a 0.1 m minimum refuses (the opposite sign of the pitch term would give 0.76 m)
    agent = _agent(min_ramp_clearance=0.1)
    assert agent.act(_fields(z=0.2)) == CONTINUE
    assert agent.act(_fields(z=0.2, pitch=2.0)) == WAVE_OFF
    assert agent.act(_fields(z=0.2, pitch=-2.0)) == CONTINUE
    assert agent.violations(_fields(z=0.2, pitch=2.0)) == ("ramp_clearance",)


def test_pitch_moves_the_touchdown_point():
    # deck 0.2 m down: level, 3.3 m long; pitched 2.9 deg bow down the deck falls away under the
    # hook: x = 0.2 / (tan 3.5 - sin 2.9) = 0.2 / 0.0106 = 18.9 m, a bolter; pitched 2.9 deg
    # bow up it rises to meet it: 0.2 / (0.0612 + 0.0506) = 1.79 m
    agent = _agent()
    x_down = agent.touchdown_estimate(_fields(z=-0.2, pitch=2.9))[1]
    x_up = agent.touchdown_estimate(_fields(z=-0.2, pitch=-2.9))[1]
    assert x_down == pytest.approx(18.9, abs=0.1)
    assert x_up == pytest.approx(1.79, abs=0.01)
    assert agent.act(_fields(z=-0.2, pitch=2.9)) == WAVE_OFF  # predicted bolter
    assert agent.act(_fields(z=-0.2, pitch=-2.9)) == CONTINUE


# -- rmse_gain -------------------------------------------------------------------------------


def test_current_state_agent_refuses_rmse_gain():
    # it has no forecast, so no fit RMSE to scale (the env's fit_rmse slot is 0 with
    # predictor="none"): refused at construction, naming the setting
    with pytest.raises(ValueError, match="rmse_gain"):
        CurrentStateThresholdAgent(rmse_gain=0.5)
    assert CurrentStateThresholdAgent(rmse_gain=0.0).rmse_gain == 0.0


def test_rmse_gain_sweep_with_the_current_state_curve_fails_before_any_episode(tmp_path):
    with pytest.raises(ValueError, match="rmse_gain"):
        threshold_sweep(("none",), (0.0, 0.5), param="rmse_gain",
                        env_kwargs={"cache_dir": str(tmp_path)}, n_episodes=2, progress=False)


def test_rmse_gain_tightens_sink_last_wire_and_ramp_clearance_as_documented():
    agent = ThresholdAgent(margin=0.0, rmse_gain=2.0, limits=LIMITS)
    base = {"time_to_go": 2.0, "pred_sink_rate": 3.3, "pred_touchdown_x": 0.0,
            "pred_ramp_clearance": 1.0, "pred_roll": 0.0, "pred_pitch": 0.0, "fit_rmse": 0.25,
            "glidepath_dev": 0.0, "glidepath_dev_rate": 0.0, "pred_wave_off_clearance": 5.0}
    extra = 2.0 * 0.25  # each of the three limits moves by rmse_gain * fit_rmse
    cases = {
        "sink_rate": {"pred_sink_rate": 7.3 - extra + 0.01},
        "long": {"pred_touchdown_x": 10.0 - extra + 0.01},
        "ramp_clearance": {"pred_ramp_clearance": 0.0 + extra - 0.01},
    }
    for name, change in cases.items():
        assert agent.violations(dict(base, **change)) == (name,)
        inside = {k: v - 0.02 if name in ("sink_rate", "long") else v + 0.02
                  for k, v in change.items()}
        assert agent.violations(dict(base, **inside)) == ()
    # roll and pitch limits are not tightened by the fit RMSE
    assert agent.violations(dict(base, pred_roll=4.99, pred_pitch=-2.99)) == ()
