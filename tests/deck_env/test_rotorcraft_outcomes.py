"""DeckLandingRotorcraft-v0 on constructed records: every phase and every outcome, the abort's
manoeuvre, the hover budget, uncommanded contacts and the observation's forecast fields, each
against a hand-computed case (a still or piecewise-linear deck; the DDG spot is on the
centreline, so roll does not move the deck height there)."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401  (registers the envs)
from deck_env.motion.record import MotionRecord

FS = 20.0
START = 60.0  # episode start; the hover begins 10 s later
T_HOVER = START + 10.0
H, VD, TAU, S = 4.5, 0.9, 0.7, 2.0  # hover height, descent rate, latency, securing window
T_TD = TAU + H / VD  # 5.7 s from a land-now call to touchdown on a still deck
INFO_KEYS = {"outcome", "phase", "cost", "touchdown", "action_ignored", "abort_in_progress",
             "uncommanded_contact", "aborts", "hover_time_left", "time_s", "elapsed_s",
             "record_index", "condition"}


def make_record(duration=400.0, heave=0.0, roll=0.0, pitch=0.0) -> MotionRecord:
    t = np.arange(int(round(duration * FS)) + 1) / FS

    def f(v):
        return np.asarray(v(t), dtype=float) if callable(v) else np.full(t.shape, float(v))

    return MotionRecord(t, {"heave": f(heave), "roll": f(roll), "pitch": f(pitch)},
                        metadata={"source": "test", "condition": "moderate"})


def make_env(record, **kw):
    kw.setdefault("predictor", "none")
    kw.setdefault("use_cache", False)
    kw.setdefault("history_s", 50.0)
    return gym.make("DeckLandingRotorcraft-v0", records=[record], **kw)


def run(env, policy):
    """Reset at START and step ``policy(step, info) -> action`` until the episode ends."""
    obs, info = env.reset(seed=0, options={"record": 0, "start_time": START})
    steps = [(obs, 0.0, False, False, info)]
    i = 0
    while True:
        obs, r, term, trunc, info = env.step(policy(i, steps[-1][4]))
        steps.append((obs, r, term, trunc, info))
        i += 1
        if term or trunc:
            return steps


def land_at_first_hover(i, info):
    return int(info["phase"] == "hover")


def outcomes(steps):
    return [s[4]["outcome"] for s in steps if s[4]["outcome"] is not None]


def test_phases_and_a_secured_landing_on_a_still_deck():
    env = make_env(make_record())
    steps = run(env, land_at_first_hover)
    phases = [s[4]["phase"] for s in steps]
    # 20 approach steps (10 s), the first hover decision, the descent to touchdown at 15.7 s,
    # securing to 17.7 s, the outcome at the step ending at 18.0 s
    assert phases[:20] == ["approach"] * 20 and phases[20] == "hover"
    assert phases[21:32] == ["descent"] * 11 and set(phases[32:]) == {"securing"}
    obs, r, term, trunc, info = steps[-1]
    assert set(info) == INFO_KEYS
    assert info["outcome"] == "secured" and term and not trunc and r == 1.0
    assert info["elapsed_s"] == pytest.approx(18.0)
    td = info["touchdown"]
    assert td["time_s"] == pytest.approx(T_HOVER + T_TD, abs=1e-9)
    assert td["sink_rate"] == pytest.approx(VD) and td["contact"]
    assert outcomes(steps) == ["secured"]
    assert all(s[1] == 0.0 for s in steps[:-1]) and info["cost"] == 0.0
    u = env.unwrapped
    lay = u.layout
    heights = [lay.decode(s[0])["height"] for s in steps]
    assert heights[0] == pytest.approx(H + 10.0 * 0.514444 * 10.0 * math.tan(math.radians(3.0)),
                                       abs=1e-5)
    assert heights[20] == pytest.approx(H, abs=1e-5)  # hover, call made at this step
    assert heights[22] == pytest.approx(H - VD * (1.0 - TAU), abs=1e-5)  # 1 s after the call
    assert lay.decode(steps[22][0])["descent_time"] == pytest.approx(1.0, abs=1e-5)
    one_hot = [lay.decode(s[0])["phase"] for s in (steps[0], steps[20], steps[22], steps[-1])]
    np.testing.assert_array_equal(np.array(one_hot), np.eye(4))


def test_actions_in_the_approach_are_ignored():
    env = make_env(make_record())
    env.reset(seed=0, options={"record": 0, "start_time": START})
    _, _, _, _, info = env.step(1)
    assert info["action_ignored"] and info["phase"] == "approach"


@pytest.mark.parametrize("outcome", ["hard_landing", "attitude_exceeded", "not_secured",
                                     "secured_late_roll"])
def test_each_landing_outcome_from_a_constructed_record(outcome):
    t_call = T_HOVER
    t0 = t_call + TAU + 3.0  # the deck ramp's mid-point: the aircraft is then 1.8 m up
    if outcome == "hard_landing":
        # deck rising at 2.5 m/s from -2 to 3 m: meets the aircraft (1.8 - 0.9 u = 2.5 u) at
        # u = 0.529 s after t0; relative sink 0.9 + 2.5 = 3.4 > 3 m/s
        rec = make_record(heave=lambda t: np.clip(2.5 * (t - t0), -2.0, 3.0))
        t_td = t0 + 1.8 / 3.4
    elif outcome == "attitude_exceeded":
        rec = make_record(roll=6.0)  # 6 deg > 5 at touchdown
        t_td = t_call + T_TD
    else:
        # roll 0 at touchdown, then 4 deg/s from 0.5 s after it: 5 deg at 1.75 s (inside the
        # 2 s window: not secured) or, starting 1 s later, 5 deg at 2.75 s (secured)
        lag = 0.5 if outcome == "not_secured" else 1.5
        t_td = t_call + T_TD
        rec = make_record(roll=lambda t: np.clip(4.0 * (t - t_td - lag), 0.0, 8.0))
    env = make_env(rec)
    env.reset(seed=0, options={"record": 0, "start_time": START})
    steps = run(env, land_at_first_hover)
    info = steps[-1][4]
    expected = "secured" if outcome == "secured_late_roll" else outcome
    assert info["outcome"] == expected and steps[-1][2]
    td = info["touchdown"]
    assert td["time_s"] == pytest.approx(t_td, abs=1e-6)
    if outcome == "hard_landing":
        assert td["sink_rate"] == pytest.approx(3.4, abs=1e-6)
        assert info["elapsed_s"] == pytest.approx(math.ceil((t_td - START) / 0.5) * 0.5)
    if outcome == "attitude_exceeded":
        assert td["roll"] == pytest.approx(6.0)
    if outcome == "not_secured":
        assert td["roll"] == pytest.approx(0.0) and td["secure_roll"] > 5.0
        # the break (roll above 5 deg, first sample after t_td + 1.75 s) ends the episode
        assert info["time_s"] == pytest.approx(math.ceil((t_td + 1.8 - START) / 0.5) * 0.5
                                               + START)
    if outcome == "secured_late_roll":
        assert td["secure_roll"] == pytest.approx(4.0 * (S - 1.5), abs=1e-6)
    if expected == "secured":
        assert steps[-1][1] == 1.0
    else:
        assert steps[-1][1] == -10.0 and info["cost"] == 1.0


def abort_after(seconds):
    """Land at the first hover moment, abort ``seconds`` after the call, then hold."""
    state = {}

    def policy(i, info):
        if info["phase"] == "hover" and "call" not in state:
            state["call"] = i
            return 1
        if "call" in state and i == state["call"] + int(round(seconds / 0.5)):
            return 1
        return 0

    return policy


def test_an_abort_climbs_back_to_the_hover_by_hand_then_the_budget_times_out():
    # abort 2.0 s after the call: on the path 0.7 s more (down to 4.5 - 0.9 * 2.0 = 2.7 m,
    # sinking 0.9 m/s), then +1.5 m/s^2 to 2 m/s (1.933 s, +1.063 m), then 0.368 s at 2 m/s:
    # back at the hover 3.001 s after the abort
    env = make_env(make_record(), hover_budget_s=20.0)
    steps = run(env, abort_after(2.0))
    t_abort = T_HOVER + 2.0
    t_cap = (2.0 + 0.9) / 1.5
    gain = -0.9 * t_cap + 0.75 * t_cap**2
    t_back = t_abort + 0.7 + t_cap + (1.8 - gain) / 2.0
    assert env.unwrapped.model.abort_return_s > 0
    infos = [s[4] for s in steps]
    i_ab = next(i for i, f in enumerate(infos) if f["outcome"] == "aborted")
    assert infos[i_ab]["time_s"] == pytest.approx(math.ceil((t_back - START) / 0.5) * 0.5
                                                  + START)
    assert infos[i_ab - 1]["abort_in_progress"] and infos[i_ab - 1]["phase"] == "descent"
    assert steps[i_ab][1] == pytest.approx(-0.05) and not steps[i_ab][2]
    assert infos[i_ab]["aborts"] == 1 and infos[i_ab]["phase"] == "hover"
    lay = env.unwrapped.layout
    assert lay.decode(steps[i_ab - 1][0])["climbing"] == 1.0
    # the lowest point of the abort: 0.6 s after the latency, 2.7 - 0.54 + 0.27 = 2.43 m
    lowest = min(lay.decode(s[0])["height"] for s in steps[:i_ab])
    assert lowest >= 2.43 - 1e-6
    # then it holds until the 20 s budget is spent: a timeout at 30 s after the start
    assert outcomes(steps) == ["aborted", "timeout"]
    assert infos[-1]["elapsed_s"] == pytest.approx(30.0) and steps[-1][2]
    assert steps[-1][1] == -1.0 and infos[-1]["hover_time_left"] == 0.0


def test_an_abort_too_late_still_touches_down():
    # 5.0 s after the call the aircraft is 0.63 m up; its abort latency (0.7 s) outlasts the
    # 0.7 s to touchdown: it lands (softly, 0.9 m/s) and is secured
    env = make_env(make_record())
    env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        env.step(0)
    env.step(1)  # land now
    for _ in range(9):
        env.step(0)
    u = env.unwrapped
    assert u.abort_allowed() and u.oracle_abort_outcome() == "secured"
    steps = [env.step(1)]
    while not (steps[-1][2] or steps[-1][3]):
        steps.append(env.step(0))
    info = steps[-1][4]
    assert info["outcome"] == "secured" and info["aborts"] == 0
    assert info["touchdown"]["time_s"] == pytest.approx(T_HOVER + T_TD, abs=1e-6)


def test_holding_spends_the_budget():
    env = make_env(make_record(), hover_budget_s=5.0)
    steps = run(env, lambda i, info: 0)
    assert outcomes(steps) == ["timeout"]
    info = steps[-1][4]
    assert info["elapsed_s"] == pytest.approx(15.0) and steps[-1][1] == -1.0
    assert steps[-1][2] and not steps[-1][3]


@pytest.mark.parametrize("rate,expected", [(2.0, "secured"), (4.0, "hard_landing")])
def test_the_deck_rising_to_the_hovering_aircraft_is_an_uncommanded_contact(rate, expected):
    # deck rising from 0 at `rate` m/s from 3 s into the hover, to 5 m: it meets the wheels
    # (4.5 m) at 3 + 4.5 / rate s; relative sink = rate (the aircraft is still)
    t1 = T_HOVER + 3.0
    env = make_env(make_record(heave=lambda t: np.clip(rate * (t - t1), 0.0, 5.0)))
    steps = run(env, lambda i, info: 0)
    info = steps[-1][4]
    assert info["outcome"] == expected and info["uncommanded_contact"]
    assert info["touchdown"]["time_s"] == pytest.approx(t1 + 4.5 / rate, abs=1e-6)
    assert info["touchdown"]["sink_rate"] == pytest.approx(rate, abs=1e-6)


def test_forecast_fields_by_hand_with_the_true_future():
    env = make_env(make_record(), predictor="oracle")
    lay = env.unwrapped.layout
    obs, _ = env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        obs, *_ = env.step(0)
    v = lay.decode(obs)
    assert v["pred_time_to_touchdown"] == pytest.approx(T_TD, abs=1e-6)
    assert v["pred_sink_rate"] == pytest.approx(VD, abs=1e-6)
    assert v["pred_abort_clearance"] == 0.0  # no descent to abort in the hover
    assert v["fc_quiescent_s"] == pytest.approx(lay.high[lay.slices["fc_quiescent_s"]][0])
    assert v["fc_next_quiescent_s"] == 0.0
    obs, *_ = env.step(1)
    for _ in range(4):
        obs, *_ = env.step(0)
    v = lay.decode(obs)  # 2.5 s after the call
    assert v["pred_time_to_touchdown"] == pytest.approx(T_TD - 2.5, abs=1e-6)
    # an abort now bottoms out 0.6 s after its latency: 4.5 - 0.9 (2.5 - 0.7 + 0.7 + 0.6)
    # + 0.75 * 0.36 = 1.98 m (forecast sampled every 0.1 s)
    assert v["pred_abort_clearance"] == pytest.approx(4.5 - 0.9 * 3.1 + 0.27, abs=2e-3)


def test_quiescent_fields_on_a_rising_deck():
    # deck vz 2.5 m/s (a contact would be 3.4 > 3 m/s) from 3 s ahead of the first hover
    # decision for 2 s: within limits for 3 s now, then out
    t1 = T_HOVER + 3.0
    env = make_env(make_record(heave=lambda t: np.clip(2.5 * (t - t1), 0.0, 5.0)),
                   predictor="oracle")
    lay = env.unwrapped.layout
    env.reset(seed=0, options={"record": 0, "start_time": START})
    for _ in range(20):
        obs, *_ = env.step(0)
    v = lay.decode(obs)
    assert v["fc_quiescent_s"] == pytest.approx(3.1, abs=0.11)
    obs, *_ = env.step(0)
    for _ in range(6):
        obs, *_ = env.step(0)
    v = lay.decode(obs)  # 3.5 s into the hover: inside the rise, out of limits for 1.5 s more
    assert v["fc_quiescent_s"] == 0.0
    assert v["fc_next_quiescent_s"] == pytest.approx(1.5, abs=0.11)


# ------------------------------------------------------------------ truth and measurement
def test_a_spike_in_the_measured_deck_changes_the_observation_not_the_outcome(monkeypatch):
    rec = make_record(heave=lambda t: 0.8 * np.sin(0.6 * t),
                      pitch=lambda t: 0.4 * np.sin(0.5 * t))
    t = rec.time
    on = ((t >= T_HOVER - 2.0) & (t <= T_HOVER + T_TD + S + 1.0)).astype(float)
    disp = {d: rec.displacement(d) for d in rec.dofs}
    disp["heave"] = disp["heave"] + 3.0 * on  # a faulty sensor over the hover and the descent
    disp["pitch"] = disp["pitch"] + 2.0 * on
    planted = MotionRecord(t, disp, velocity={d: rec.velocity(d) for d in rec.dofs},
                           metadata=rec.metadata)
    clean = make_env(rec, predictor="persistence", sensor_noise=0)
    faulty = make_env(rec, predictor="persistence", sensor_noise=0)
    monkeypatch.setattr(faulty.unwrapped, "measured", lambda r: planted)
    a, b = clean.unwrapped.scenario(0), faulty.unwrapped.scenario(0)
    assert b.measured is planted and b.record is a.record
    # truth: the deck, every land-now contact and code, when it is known, the hover contacts
    for name in ("deck", "true_z", "land_codes", "land_resolved", "above"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for f in dataclasses.fields(a.land):
        np.testing.assert_array_equal(getattr(a.land, f.name), getattr(b.land, f.name),
                                      err_msg=f.name)
    assert not np.array_equal(a.observed.current, b.observed.current)
    assert not np.array_equal(a.forecasts.fc_lead, b.forecasts.fc_lead)
    sa, sb = run(clean, land_at_first_hover), run(faulty, land_at_first_hover)
    assert [s[1:] for s in sa] == [s[1:] for s in sb]  # rewards, ends and infos
    assert outcomes(sa) == outcomes(sb) and len(outcomes(sa)) == 1
    lay = clean.unwrapped.layout
    dz = [lay.decode(x[0])["deck_z"] - lay.decode(y[0])["deck_z"] for x, y in zip(sa, sb,
                                                                               strict=True)]
    assert max(abs(float(v)) for v in dz) > 2.0  # the spike is in what the agent sees
    # the aircraft's own height (on the deck while securing: the true deck) is unchanged
    assert [lay.decode(x[0])["height"] for x in sa] == [lay.decode(y[0])["height"] for y in sb]
