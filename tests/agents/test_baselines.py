"""Each agent's decisions on constructed observations (physical values encoded by the layout).

Also here (the aspects marked `pinned` or `hardening`):

* Pins of the threshold agents (issue 13): the current-state agent's touchdown estimate with a
  pitched deck against a hand computation from the touchdown geometry of ``deck_env/touchdown.py``'s
  docstring, and what ``rmse_gain`` applies to. ``scripts/mutation_test.py`` plants mutations in
  ``agents/baselines.py`` that these must kill.
* Late decisions are no longer free (issue 11): with the true future in the loop, a threshold agent
  that may wave off only in the last 2 s lands unsafely more often than one with 5 s, because a
  wave-off called that late does not clear the ramp and the deck.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from agents import (
    AlwaysLand,
    CurrentStateThresholdAgent,
    OracleAgent,
    RandomAgent,
    ThresholdAgent,
    evaluate,
)
from agents.base import CONTINUE, WAVE_OFF
from agents.benchmark.sweep import threshold_sweep
from deck_env.rotorcraft.physics import RotorcraftLimits
from predictor._lib.verdicts import compare_rates

LIMITS = SimpleNamespace(
    max_sink_rate=7.3, zone_x_max=12.0, min_ramp_clearance=0.0, max_roll=5.0, max_pitch=3.0,
)


@pytest.fixture(scope="module")
def layout():
    from deck_env.observation import build_layout

    return build_layout(groove_time_s=18.0, late_s=3.0, approach_budget=4,
                        lead_times_s=(1.0, 2.0, 5.0, 10.0), closure_speed=54.0)


def make_obs(layout, **values):
    """A flat observation from physical values; defaults describe a safe approach."""
    phys = {
        "time_to_go": 2.5, "approaches_used": 0.0,
        "deck_z": 0.0, "deck_vz": 0.0, "deck_roll": 0.0, "deck_pitch": 0.0,
        "fc_td_z": 0.0, "fc_td_vz": 0.0, "fc_td_roll": 0.0, "fc_td_pitch": 0.0,
        "fc_z_lead": np.zeros(len(layout.lead_times_s)),
        "pred_sink_rate": 3.3, "pred_touchdown_x": 0.0, "pred_ramp_clearance": 3.0,
        "pred_roll": 0.0, "pred_pitch": 0.0, "fit_rmse": 0.1,
        "glidepath_dev": 0.0, "glidepath_dev_rate": 0.0, "pred_wave_off_clearance": 5.0,
    }
    phys.update(values)
    return layout.encode(phys)


@pytest.mark.parametrize(
    ("field", "bad", "ok_at_zero_margin"),
    [
        ("pred_sink_rate", 7.0, True),        # limit 7.3, shrunk to 6.57 at margin 0.1
        ("pred_touchdown_x", 11.5, True),     # last wire 12 m shrunk to 10.8 m
        ("pred_ramp_clearance", 0.2, True),   # min 0 m raised by 0.1 * 3.05 m
        ("pred_roll", -4.7, True),            # 5 deg shrunk to 4.5
        ("pred_pitch", 2.8, True),            # 3 deg shrunk to 2.7
        ("pred_sink_rate", 8.0, False),
        ("pred_ramp_clearance", -0.1, False),
    ],
)
def test_threshold_agent_each_limit(layout, field, bad, ok_at_zero_margin) -> None:
    tight = ThresholdAgent(margin=0.1, layout=layout, limits=LIMITS)
    loose = ThresholdAgent(margin=0.0, layout=layout, limits=LIMITS)
    assert tight.act(make_obs(layout)) == CONTINUE
    assert tight.act(make_obs(layout, **{field: bad})) == WAVE_OFF
    expected = CONTINUE if ok_at_zero_margin else WAVE_OFF
    assert loose.act(make_obs(layout, **{field: bad})) == expected


def test_threshold_agent_window_overrides_and_options(layout) -> None:
    bad = make_obs(layout, pred_sink_rate=9.0, time_to_go=14.0)
    agent = ThresholdAgent(margin=0.1, layout=layout, limits=LIMITS)
    assert agent.act(bad) == CONTINUE  # outside the default decision window
    assert ThresholdAgent(margin=0.1, layout=layout, limits=LIMITS,
                          decision_window_s=15.0).act(bad) == WAVE_OFF
    # per-limit override beats the margin
    strict = ThresholdAgent(margin=0.0, max_sink_rate=5.0, layout=layout, limits=LIMITS)
    assert strict.act(make_obs(layout, pred_sink_rate=5.5)) == WAVE_OFF
    assert strict.thresholds.max_roll == 5.0
    # bolters are accepted when wave_off_long is off
    lenient = ThresholdAgent(margin=0.1, layout=layout, limits=LIMITS, wave_off_long=False)
    assert lenient.act(make_obs(layout, pred_touchdown_x=30.0)) == CONTINUE
    # a short touchdown with clearance is a 1-wire trap: no reason to wave off
    assert agent.act(make_obs(layout, pred_touchdown_x=-40.0)) == CONTINUE
    # confidence term: a large fit RMSE tightens the sink-rate limit
    cautious = ThresholdAgent(margin=0.0, rmse_gain=1.0, layout=layout, limits=LIMITS)
    assert cautious.act(make_obs(layout, pred_sink_rate=6.0, fit_rmse=2.0)) == WAVE_OFF
    assert cautious.act(make_obs(layout, pred_sink_rate=6.0, fit_rmse=0.1)) == CONTINUE
    # a physical dict works without a layout
    bare = ThresholdAgent(margin=0.1, limits=LIMITS)
    assert bare.act(layout.decode(make_obs(layout, pred_roll=4.8))) == WAVE_OFF
    assert set(bare.violations(layout.decode(make_obs(layout, pred_roll=4.8)))) == {"roll"}


def test_threshold_agent_weighs_landing_against_waving_off(layout) -> None:
    agent = ThresholdAgent(margin=0.1, layout=layout, limits=LIMITS)
    unsafe = dict(pred_sink_rate=9.0)
    # the forecast says a wave-off now clears: wave off
    assert agent.act(make_obs(layout, pred_wave_off_clearance=0.4, **unsafe)) == WAVE_OFF
    # ... says it meets the deck: no better than landing, continue
    assert agent.act(make_obs(layout, pred_wave_off_clearance=-0.4, **unsafe)) == CONTINUE
    # a demanded wave-off margin
    careful = ThresholdAgent(margin=0.1, wave_off_clearance=1.0, layout=layout, limits=LIMITS)
    assert careful.act(make_obs(layout, pred_wave_off_clearance=0.4, **unsafe)) == CONTINUE
    assert careful.params()["wave_off_clearance"] == 1.0


def test_threshold_agent_corrects_for_the_aircraft_deviation(layout) -> None:
    agent = ThresholdAgent(margin=0.0, layout=layout, limits=LIMITS)
    agent.ramp_time_to_go = 1.3  # as bind() reads it from the env
    tan = math.tan(math.radians(3.5))
    # 0.5 m low: the ramp clearance of 0.3 m becomes -0.2 m (while the ramp is ahead)
    assert agent.act(make_obs(layout, pred_ramp_clearance=0.3, glidepath_dev=-0.5)) == WAVE_OFF
    assert agent.act(make_obs(layout, pred_ramp_clearance=0.3, glidepath_dev=-0.5,
                              time_to_go=1.0)) == CONTINUE  # realised: already includes it
    # 0.3 m high: the touchdown moves 0.3 / tan(gs) = 4.9 m long, past 12 m from 8 m
    assert agent.act(make_obs(layout, pred_touchdown_x=8.0, glidepath_dev=0.3)) == WAVE_OFF
    assert 8.0 + 0.3 / tan > 12.0
    # sinking 1 m/s faster than the glideslope: sink 6.5 + 1 > 7.3
    assert agent.act(make_obs(layout, pred_sink_rate=6.5, glidepath_dev_rate=-1.0)) == WAVE_OFF
    # the wave-off's clearance moves with the deviation too
    assert agent.act(make_obs(layout, pred_sink_rate=9.0, pred_wave_off_clearance=0.3,
                              glidepath_dev=-0.5)) == CONTINUE
    off = ThresholdAgent(margin=0.0, use_glidepath=False, layout=layout, limits=LIMITS)
    assert off.act(make_obs(layout, pred_touchdown_x=8.0, glidepath_dev=0.3)) == CONTINUE


def test_threshold_agent_bad_input(layout) -> None:
    with pytest.raises(ValueError, match="margin"):
        ThresholdAgent(margin=1.0)
    with pytest.raises(ValueError, match="margin"):
        ThresholdAgent(margin=math.nan)
    with pytest.raises(ValueError, match="layout"):
        ThresholdAgent(limits=LIMITS).act(make_obs(layout))
    with pytest.raises(ValueError, match="limits"):
        ThresholdAgent(layout=layout).act(make_obs(layout))


def test_current_state_agent_reads_only_the_current_deck(layout) -> None:
    agent = CurrentStateThresholdAgent(margin=0.1, layout=layout, limits=LIMITS,
                                       glideslope_deg=3.5, aircraft_sink_rate=3.3)
    # terrible forecasts are ignored
    assert agent.act(make_obs(layout, pred_sink_rate=20.0, pred_roll=30.0)) == CONTINUE
    # sink = 3.3 + deck_vz; 3.3 + 3.5 = 6.8 > 6.57
    assert agent.act(make_obs(layout, deck_vz=3.5)) == WAVE_OFF
    assert agent.act(make_obs(layout, deck_vz=3.0)) == CONTINUE
    # a level deck 1 m high meets the hook 1 / tan(3.5 deg) = 16.3 m short: a 1-wire trap
    assert agent.act(make_obs(layout, deck_z=1.0)) == CONTINUE
    assert agent.act(make_obs(layout, deck_roll=4.6)) == WAVE_OFF
    assert agent.act(make_obs(layout, deck_pitch=-2.8)) == WAVE_OFF
    # pitch moves the touchdown point: x = -z / (tan(gs) - sin(p)); z = -0.5 m, p = 1 deg
    # -> 0.5 / (0.0612 - 0.0175) = 11.4 m, past the last wire shrunk to 10.8 m
    assert agent.act(make_obs(layout, deck_z=-0.5, deck_pitch=1.0)) == WAVE_OFF
    assert agent.touchdown_estimate(layout.decode(make_obs(layout, deck_z=0.3, deck_pitch=2.0)))[
        1] == pytest.approx(-0.3 / (math.tan(math.radians(3.5)) - math.sin(math.radians(2.0))),
                            rel=1e-6)  # float32 observation: measured 4e-8
    # ramp clearance is estimated only when the ramp distance is known
    kw = dict(layout=layout, limits=LIMITS, glideslope_deg=3.5, aircraft_sink_rate=3.3)
    with_ramp = CurrentStateThresholdAgent(margin=0.5, ramp_dx=-20.0, **kw)
    without = CurrentStateThresholdAgent(margin=0.5, **kw)
    # nominal clearance 20 tan(3.5) = 1.22 m; a deck 0.3 m up keeps 0.92 m < 0.5 * 3.05 m
    assert with_ramp.act(make_obs(layout, deck_z=0.3)) == WAVE_OFF
    assert without.act(make_obs(layout, deck_z=0.3)) == CONTINUE


def test_current_state_agent_flies_the_wave_off_over_the_frozen_deck(layout) -> None:
    from deck_env.approach import WaveOffManoeuvre

    kw = dict(layout=layout, limits=LIMITS, glideslope_deg=3.5, aircraft_sink_rate=3.3,
              ramp_dx=-70.0)
    agent = CurrentStateThresholdAgent(margin=0.0, **kw)
    agent._set_geometry({"closure_speed": 54.0, "manoeuvre": WaveOffManoeuvre(),
                         "late_s": 2.0})
    fields = layout.decode(make_obs(layout, time_to_go=1.5))
    # called 1.5 s out over a still deck the hook dips w0 * 0.5 - w0^2 / 4 = -1.07 m below it
    assert agent.wave_off_estimate(fields) == pytest.approx(3.3 * 0.5 - 3.3 ** 2 / 4, abs=0.02)
    fields = layout.decode(make_obs(layout, time_to_go=8.0))
    assert agent.wave_off_estimate(fields) > 3.0  # 8 s out it climbs away
    # a deck 4.5 m high strikes the ramp (4.28 m nominal clearance); a wave-off called 1.5 s
    # out is still on the path at the ramp and strikes it too (continue), one called 4 s out
    # has climbed clear by then (wave off)
    assert agent.act(make_obs(layout, deck_z=4.5, time_to_go=1.5)) == CONTINUE
    assert agent.act(make_obs(layout, deck_z=4.5, time_to_go=4.0)) == WAVE_OFF


def test_always_land_and_random(layout) -> None:
    obs = make_obs(layout, pred_sink_rate=20.0)
    assert AlwaysLand().act(obs) == CONTINUE
    a, b = RandomAgent(seed=3, p_wave_off=0.3), RandomAgent(seed=3, p_wave_off=0.3)
    a.reset(11)
    b.reset(11)
    xs = [a.act(obs) for _ in range(2000)]
    assert xs == [b.act(obs) for _ in range(2000)]
    assert 0.25 < np.mean(xs) < 0.35
    b.reset(12)
    assert xs != [b.act(obs) for _ in range(2000)]
    never, always = RandomAgent(p_wave_off=0.0), RandomAgent(p_wave_off=1.0)
    assert {never.act(obs) for _ in range(50)} == {CONTINUE}
    assert {always.act(obs) for _ in range(50)} == {WAVE_OFF}
    with pytest.raises(ValueError, match="p_wave_off"):
        RandomAgent(p_wave_off=1.5)


class ScriptedEnv:
    """Stands in for the env: the oracle methods replay a script of (continue, wave off)."""

    def __init__(self, outcomes):
        self.outcomes = list(outcomes)
        self.unwrapped = self

    def oracle_outcome(self):
        return self.outcomes[0][0]

    def oracle_wave_off_outcome(self):
        return self.outcomes[0][1]

    def next(self):
        self.outcomes.pop(0)


@pytest.mark.parametrize(("stay", "leave", "action"), [
    ("trap", "wave_off", CONTINUE),
    ("bolter", "wave_off", WAVE_OFF),
    ("hard_landing", "wave_off", WAVE_OFF),
    ("ramp_strike", "trap", WAVE_OFF),  # a wave-off arrested in the wires
    ("ramp_strike", "ramp_strike", CONTINUE),  # no better: ties continue
    ("attitude_exceeded", "bolter", WAVE_OFF),
    ("bolter", "hard_landing", CONTINUE),  # a wave-off into the deck is worse
])
def test_oracle_agent_takes_the_better_true_outcome(layout, stay, leave, action) -> None:
    agent = OracleAgent(ScriptedEnv([(stay, leave)]))
    assert agent.act(make_obs(layout)) == action


def test_oracle_agent_options_and_binding(layout) -> None:
    obs = make_obs(layout)
    assert OracleAgent(ScriptedEnv([("bolter", "wave_off")]),
                       wave_off_bolters=False).act(obs) == CONTINUE
    with pytest.raises(ValueError, match="not bound"):
        OracleAgent().act(obs)
    with pytest.raises(ValueError, match="oracle_outcome"):
        OracleAgent(SimpleNamespace(unwrapped=object()))


# --- pinned: from test_current_state_pinned.py ----------


PINNED_LIMITS = SimpleNamespace(
    max_sink_rate=7.3, zone_x_max=10.0, min_ramp_clearance=0.0, max_roll=5.0, max_pitch=3.0,
)


GS = 3.5


SINK = 3.3


RAMP_DX = -10.0


def _agent(**kw) -> CurrentStateThresholdAgent:
    return CurrentStateThresholdAgent(margin=0.0, limits=PINNED_LIMITS, glideslope_deg=GS,
                                      aircraft_sink_rate=SINK, ramp_dx=RAMP_DX, **kw)


def _fields(z=0.0, vz=0.0, roll=0.0, pitch=0.0, time_to_go=2.0):
    return {"time_to_go": time_to_go, "deck_z": z, "deck_vz": vz, "deck_roll": roll,
            "deck_pitch": pitch, "glidepath_dev": 0.0, "glidepath_dev_rate": 0.0}


@pytest.mark.pinned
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


@pytest.mark.pinned
def test_pitch_decides_the_ramp_clearance():
    # deck 0.2 m up: level, the clearance is 10 tan(3.5) - 0.2 = 0.41 m; pitched 2 deg bow down
    # (p = +2) the stern rises, the ramp 10 m aft of the target by 10 sin(2 deg) = 0.35 m: 0.06 m
    # left, which a 0.1 m minimum refuses (the opposite sign of the pitch term would give 0.76 m)
    agent = _agent(min_ramp_clearance=0.1)
    assert agent.act(_fields(z=0.2)) == CONTINUE
    assert agent.act(_fields(z=0.2, pitch=2.0)) == WAVE_OFF
    assert agent.act(_fields(z=0.2, pitch=-2.0)) == CONTINUE
    assert agent.violations(_fields(z=0.2, pitch=2.0)) == ("ramp_clearance",)


@pytest.mark.pinned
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


@pytest.mark.pinned
def test_current_state_agent_refuses_rmse_gain():
    # it has no forecast, so no fit RMSE to scale (the env's fit_rmse slot is 0 with
    # predictor="none"): refused at construction, naming the setting
    with pytest.raises(ValueError, match="rmse_gain"):
        CurrentStateThresholdAgent(rmse_gain=0.5)
    assert CurrentStateThresholdAgent(rmse_gain=0.0).rmse_gain == 0.0


@pytest.mark.pinned
def test_rmse_gain_sweep_with_the_current_state_curve_fails_before_any_episode(tmp_path):
    with pytest.raises(ValueError, match="rmse_gain"):
        threshold_sweep(("none",), (0.0, 0.5), param="rmse_gain",
                        env_kwargs={"cache_dir": str(tmp_path)}, n_episodes=2, progress=False)


@pytest.mark.pinned
def test_rmse_gain_tightens_sink_last_wire_and_ramp_clearance_as_documented():
    agent = ThresholdAgent(margin=0.0, rmse_gain=2.0, limits=PINNED_LIMITS)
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


@pytest.mark.slow
def test_a_2_s_decision_window_lands_unsafely_more_often_than_5_s():
    kw = {"predictor": "oracle", "split": "validation"}
    res = {w: evaluate(ThresholdAgent(margin=0.1, decision_window_s=w), kw, n_episodes=120,
                       progress=False, n_boot=50).summary["unsafe_landing_rate"]
           for w in (2.0, 5.0)}
    late, early = res[2.0], res[5.0]
    v = compare_rates("2 s", "5 s", late.k, late.n, early.k, early.n, "unsafe-landing rate")
    assert v.outcome == "higher", v.sentence


# ------------------------------------------------------------------ the rotorcraft threshold rule
def pred(phase, **v):
    base = dict(pred_sink_rate=1.0, pred_roll=0.0, pred_pitch=0.0, pred_secure_roll=1.0,
                pred_secure_pitch=1.0, pred_abort_clearance=1.0, fit_rmse=0.0)
    base.update(v)
    return dict(base, phase=phase)


def test_threshold_agent_rotorcraft_rule():
    ag = ThresholdAgent(margin=0.1, limits=RotorcraftLimits())  # sink 2.7, roll 4.5, pitch 2.7
    assert ag.kind == "rotorcraft"
    assert ag.act(pred("hover")) == 1
    assert ag.act(pred("hover", pred_sink_rate=2.8)) == 0
    assert ag.act(pred("hover", pred_secure_pitch=2.8)) == 0
    assert ag.act(pred("hover", pred_roll=-4.6)) == 0
    assert ag.act(pred("approach")) == 0 and ag.act(pred("securing", pred_sink_rate=9)) == 0
    assert ag.act(pred("descent")) == 0
    assert ag.act(pred("descent", pred_sink_rate=3.5)) == 1  # breaks, the abort clears
    assert ag.act(pred("descent", pred_sink_rate=3.5, pred_abort_clearance=-0.1)) == 0
    strict = ThresholdAgent(margin=0.1, rmse_gain=10.0, limits=RotorcraftLimits())
    assert strict.act(pred("hover", pred_sink_rate=2.0, fit_rmse=0.08)) == 0  # 2.7 - 0.8
    assert ThresholdAgent(max_sink_rate=1.5, limits=RotorcraftLimits()).act(pred("hover")) == 1
    assert ThresholdAgent(max_sink_rate=0.5, limits=RotorcraftLimits()).act(pred("hover")) == 0


@pytest.mark.parametrize("kw, name", [({"max_sink_rate": -5.0}, "max_sink_rate"),
                                      ({"max_roll": 0.0}, "max_roll"),
                                      ({"zone_x_max": float("nan")}, "zone_x_max"),
                                      ({"min_ramp_clearance": -1.0}, "min_ramp_clearance")])
def test_a_limit_override_must_be_a_positive_number(kw, name):
    from agents.baselines import ThresholdAgent

    with pytest.raises(ValueError, match=name):
        ThresholdAgent(**kw)
