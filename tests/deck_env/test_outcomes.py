"""DeckLanding episodes on constructed records: every outcome, the wave-off manoeuvre and its
window, the pattern, the approach budget and truncation (carrier geometry, no dispersion:
hand-computed cases)."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401  (registers DeckLanding-v0)
from deck_env.motion.record import MotionRecord

FS = 20.0
START = 60.0  # approach start; nominal touchdown at START + 18 s
T_NOM = START + 18.0
INFO_KEYS = {
    "outcome", "approach", "approaches_used", "cost", "touchdown", "wave_off_ignored",
    "wave_off_in_progress", "wave_off_touched_deck", "time_s", "elapsed_s", "time_to_go",
    "record_index", "condition",
}
TAN = math.tan(math.radians(3.5))


def make_record(duration=400.0, heave=0.0, roll=0.0, pitch=0.0) -> MotionRecord:
    t = np.arange(int(round(duration * FS)) + 1) / FS

    def f(v):
        return np.asarray(v(t), dtype=float) if callable(v) else np.full(t.shape, float(v))

    return MotionRecord(
        t, {"heave": f(heave), "roll": f(roll), "pitch": f(pitch)},
        metadata={"source": "test", "condition": "moderate"},
    )


def make_env(record, **kw):
    kw.setdefault("predictor", "none")
    kw.setdefault("use_cache", False)
    kw.setdefault("pattern_time_s", 60.0)
    kw.setdefault("history_s", 50.0)
    kw.setdefault("glidepath_sd_m", 0.0)  # the aircraft on its glideslope exactly
    return gym.make("DeckLanding-v0", records=[record], **kw)


def fly(env, actions=()):
    """Reset at START and step (actions first, then 0) until an outcome; return the steps."""
    obs, info = env.reset(seed=0, options={"record": 0, "start_time": START})
    steps = []
    i = 0
    while True:
        a = actions[i] if i < len(actions) else 0
        obs, r, term, trunc, info = env.step(a)
        steps.append((obs, r, term, trunc, info))
        i += 1
        if info["outcome"] is not None or term or trunc:
            return steps


CASES = {
    "trap": dict(),
    "bolter": dict(heave=-1.5),  # deck 1.5 m low: touchdown 24.5 m long, past the 4th wire
    "ramp_strike": dict(heave=5.0),  # deck 5 m high: hook below the ramp (4.28 m nominal)
    "hard_landing": dict(heave=lambda t: np.clip(5.0 * (t - T_NOM), -2.5, 2.5)),
    "attitude_exceeded": dict(roll=6.0),
}


@pytest.mark.parametrize("outcome", list(CASES))
def test_each_outcome_from_a_constructed_record(outcome):
    env = make_env(make_record(**CASES[outcome]))
    env.reset(seed=0, options={"record": 0, "start_time": START})
    assert env.unwrapped.oracle_outcome() == outcome
    steps = fly(env)
    obs, r, term, trunc, info = steps[-1]
    assert info["outcome"] == outcome
    assert set(info) == INFO_KEYS
    assert isinstance(r, float) and isinstance(term, bool) and isinstance(trunc, bool)
    td = info["touchdown"]
    assert set(td) >= {"sink_rate", "touchdown_x", "ramp_clearance", "roll", "pitch", "time_s"}
    rw = env.unwrapped.rewards
    if outcome == "trap":
        assert term and r == rw.trap and info["cost"] == 0.0
        assert td["touchdown_x"] == pytest.approx(0.0, abs=1e-6)
        assert td["time_s"] == pytest.approx(T_NOM)
        assert len(steps) == 36  # 18 s / 0.5 s
    elif outcome == "bolter":
        assert not term and not trunc and r == rw.bolter and info["cost"] == 0.0
        assert td["touchdown_x"] == pytest.approx(1.5 / TAN, abs=1e-4)
        assert info["approaches_used"] == 1 and info["approach"] == 1
        assert env.unwrapped.layout.decode(obs)["time_to_go"] == pytest.approx(18.0, abs=1e-5)
    else:
        assert term and r == rw.unsafe and info["cost"] == 1.0
    if outcome == "hard_landing":
        assert td["sink_rate"] == pytest.approx(env.unwrapped.approach.sink_rate + 5.0, abs=1e-3)
    if outcome == "ramp_strike":
        assert td["ramp_clearance"] < 0


def test_flying_steps_have_no_outcome_and_zero_reward():
    env = make_env(make_record())
    steps = fly(env)
    for obs, r, term, trunc, info in steps[:-1]:
        assert info["outcome"] is None and r == 0.0 and not term and not trunc
        assert info["touchdown"] == {} and info["cost"] == 0.0
        assert env.observation_space.contains(obs)
    ttg = [s[4]["time_to_go"] for s in steps]
    assert ttg[:3] == [17.5, 17.0, 16.5]
    assert steps[0][4]["elapsed_s"] == 0.5


def test_short_touchdown_with_clearance_is_a_one_wire_trap():
    # deck 1.5 m high: touchdown 24.5 m short of the target, 6 m short of the 1st wire, but the
    # hook passed the ramp 2.78 m above it: it engages wire 1 (facts: a low trap, not a strike)
    env = make_env(make_record(heave=1.5))
    info = fly(env)[-1][4]
    assert info["outcome"] == "trap"
    assert info["touchdown"]["touchdown_x"] == pytest.approx(-1.5 / TAN, abs=1e-4)
    assert info["touchdown"]["touchdown_x"] < env.unwrapped.geometry.zone_x_min
    assert info["touchdown"]["ramp_clearance"] == pytest.approx(70.0 * TAN - 1.5, abs=1e-9)


def test_wave_off_manoeuvre_by_hand_on_a_still_deck():
    env = make_env(make_record())
    u = env.unwrapped
    w0 = u.approach.sink_rate
    # called at time-to-go 1.5 s: on the path for 1 s (hook w0 * 0.5 s above the deck), then
    # h(s) = h0 - w0 s + s^2 (a = 2 m/s^2) reaches 0 at s = (w0 - sqrt(w0^2 - 4 h0)) / 2
    steps = fly(env, actions=[0] * 33 + [1])
    first = steps[33][4]
    assert first["outcome"] is None and first["wave_off_in_progress"]
    info = steps[-1][4]
    h0 = 0.5 * w0
    s_c = (w0 - math.sqrt(w0 * w0 - 4.0 * h0)) / 2.0
    d_contact = -0.5 + s_c
    assert info["outcome"] == "trap" and info["wave_off_touched_deck"]  # in the wires
    assert info["touchdown"]["time_s"] == pytest.approx(T_NOM + d_contact, abs=2e-3)
    assert info["touchdown"]["touchdown_x"] == pytest.approx(
        u.approach.closure_speed * d_contact, abs=0.1)
    assert info["touchdown"]["sink_rate"] == pytest.approx(w0 - 2.0 * s_c, abs=0.01)
    assert steps[-1][1] == u.rewards.trap
    # the lowest point of a wave-off: w0 tau + w0^2 / (2 a) below the path (facts: 4-10 m)
    assert u.manoeuvre.altitude_loss(w0) == pytest.approx(w0 + w0 * w0 / 4.0)
    # called at 2.0 s the hook stays w0 (2 - 1) - w0^2 / 4 = 0.58 m above the deck: it clears
    steps = fly(env, actions=[0] * 32 + [1])
    info = steps[-1][4]
    assert len(steps) == 33 and info["outcome"] == "wave_off"
    assert not info["wave_off_touched_deck"] and info["touchdown"] == {}
    assert steps[-1][1] == u.rewards.wave_off


def test_wave_off_window_ends_at_the_ramp():
    env = make_env(make_record())
    u = env.unwrapped
    assert u.ramp_time_to_go == pytest.approx(70.0 / u.approach.closure_speed)  # 1.30 s
    # at 1.5 s (before the ramp) a call is accepted, at 1.0 s (hook past the ramp) ignored
    steps = fly(env, actions=[0] * 33 + [1])
    assert not steps[33][4]["wave_off_ignored"]
    steps = fly(env, actions=[0] * 34 + [1])
    ignored = [s[4]["wave_off_ignored"] for s in steps]
    assert ignored[34] and sum(ignored) == 1
    assert steps[-1][4]["outcome"] == "trap" and not steps[-1][4]["wave_off_touched_deck"]
    with pytest.raises(ValueError, match="later than the ramp crossing"):
        make_env(make_record(), wave_off_cutoff_s=1.0)


def test_late_wave_off_in_a_rising_deck_is_unsafe_an_early_one_never():
    # the deck rises 6 m over the two seconds before the hook reaches the ramp
    heave = lambda t: np.clip(3.0 * (t - (T_NOM - 3.3)), 0.0, 6.0)  # noqa: E731
    env = make_env(make_record(heave=heave))
    assert fly(env)[-1][4]["outcome"] == "ramp_strike"  # continuing strikes the ramp
    late = fly(env, actions=[0] * 32 + [1])[-1][4]  # called at 2.0 s: still on the path there
    assert late["outcome"] == "ramp_strike" and late["wave_off_touched_deck"]
    for j in range(0, 21):  # called 8 s out or earlier: it clears whatever the deck does
        info = fly(env, actions=[0] * j + [1])[-1][4]
        assert info["outcome"] == "wave_off", j
    # the oracle sees both futures
    env.reset(seed=0, options={"record": 0, "start_time": START})
    assert env.unwrapped.oracle_outcome() == "ramp_strike"
    assert env.unwrapped.oracle_wave_off_outcome() == "wave_off"


def test_configurable_wave_off_cutoff():
    env = make_env(make_record(), wave_off_cutoff_s=5.0)
    steps = fly(env, actions=[0] * 27 + [1])  # ttg 4.5 s
    assert steps[27][4]["wave_off_ignored"] and steps[27][4]["outcome"] is None
    assert steps[-1][4]["outcome"] == "trap"
    steps = fly(env, actions=[0] * 26 + [1])  # ttg 5.0 s
    assert steps[-1][4]["outcome"] == "wave_off"


def test_pattern_after_wave_off_and_bolter():
    env = make_env(make_record(heave=-1.5), pattern_time_s=60.0)
    env.reset(seed=0, options={"record": 0, "start_time": START})
    obs, r, term, trunc, info = env.step(1)  # wave off at once
    assert info["outcome"] == "wave_off" and info["approach"] == 1
    assert info["approaches_used"] == 1
    assert info["time_s"] == pytest.approx(START + 60.0)  # next approach starts a pattern later
    assert info["time_to_go"] == 18.0
    assert env.unwrapped.layout.decode(obs)["approaches_used"] == pytest.approx(1.0)
    # the second approach bolters; the next starts a pattern after the bolter
    while True:
        obs, r, term, trunc, info = env.step(0)
        if info["outcome"]:
            break
    assert info["outcome"] == "bolter" and info["approach"] == 2
    assert info["approaches_used"] == 2
    t_bolter_step = START + 60.0 + 37 * 0.5  # touchdown 0.45 s after nominal -> step 37
    assert info["time_s"] == pytest.approx(t_bolter_step + 60.0)
    obs, r, term, trunc, info = env.step(0)
    assert info["approach"] == 3


def test_pattern_time_drawn_from_range_on_the_grid():
    env = make_env(make_record(duration=1200.0), pattern_time_s=(60.0, 90.0), approach_budget=50)
    env.reset(seed=3, options={"record": 0, "start_time": START})
    times = []
    t = START
    while True:
        obs, r, term, trunc, info = env.step(1)
        if term or trunc:
            break
        times.append(info["time_s"] - t)
        t = info["time_s"]
    assert len(times) > 5
    assert all(60.0 - 1e-9 <= p <= 90.0 + 1e-9 for p in times)
    assert all(abs(p / 0.5 - round(p / 0.5)) < 1e-9 for p in times)
    assert len(set(times)) > 1


def test_budget_exhausted_terminates():
    env = make_env(make_record(), approach_budget=2)
    env.reset(seed=0, options={"record": 0, "start_time": START})
    _, r1, term1, _, info1 = env.step(1)
    assert not term1 and r1 == env.unwrapped.rewards.wave_off
    _, r2, term2, trunc2, info2 = env.step(1)
    rw = env.unwrapped.rewards
    assert term2 and not trunc2
    assert r2 == pytest.approx(rw.wave_off + rw.budget_exhausted)
    assert info2["approaches_used"] == 2 and info2["outcome"] == "wave_off"
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(0)


def test_truncated_when_record_runs_out():
    env = make_env(make_record(duration=200.0))
    env.reset(seed=0, options={"record": 0, "start_time": START})
    _, _, term, trunc, info = env.step(1)  # next approach at 120 s fits
    assert not term and not trunc
    _, _, term, trunc, info = env.step(1)  # at 180 s it would not
    assert trunc and not term and info["outcome"] == "wave_off"


def test_reset_options_are_checked():
    env = make_env(make_record())
    with pytest.raises(ValueError, match="start_time"):
        env.reset(options={"start_time": 10.0})  # before a full predictor window
    with pytest.raises(ValueError, match="record"):
        env.reset(options={"record": 5})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"bogus": 1})


def test_calibration_outcome_table_api():
    env = make_env(make_record(heave=-1.5))
    times, codes = env.unwrapped.approach_outcomes(0, seed=None)
    assert times[0] == pytest.approx(50.0) and np.all(codes == deck_env.OUTCOMES.index("bolter"))
    # with the aircraft's dispersion (seeded), some of these long landings reach a wire
    env = make_env(make_record(heave=-1.5), glidepath_sd_m=0.5)
    _, c1 = env.unwrapped.approach_outcomes(0, seed=1)
    _, c2 = env.unwrapped.approach_outcomes(0, seed=1)
    np.testing.assert_array_equal(c1, c2)
    assert 0 < np.mean(c1 == deck_env.OUTCOMES.index("trap")) < 1


# ------------------------------------------------------------------ truth and measurement
def spiked(record, t0, t1, heave=3.0, pitch=1.5):
    """``record`` as a faulty sensor might measure it: heave and pitch displaced by a large
    spike between ``t0`` and ``t1`` (the velocities stay the true ones)."""
    t = record.time
    on = ((t >= t0) & (t <= t1)).astype(float)
    disp = {d: record.displacement(d) for d in record.dofs}
    disp["heave"] = disp["heave"] + heave * on
    disp["pitch"] = disp["pitch"] + pitch * on
    return MotionRecord(t, disp, velocity={d: record.velocity(d) for d in record.dofs},
                        metadata=record.metadata, fs=record.fs)


def test_a_spike_in_the_measured_deck_changes_the_observation_not_the_outcome(monkeypatch):
    rec = make_record(heave=lambda t: 0.6 * np.sin(0.6 * t),
                      pitch=lambda t: 0.3 * np.sin(0.5 * t))
    planted = spiked(rec, START + 4.0, T_NOM + 2.0)  # over the approach and its touchdown
    clean = make_env(rec, predictor="persistence", sensor_noise=0)
    faulty = make_env(rec, predictor="persistence", sensor_noise=0)
    monkeypatch.setattr(faulty.unwrapped, "measured", lambda r: planted)
    a, b = clean.unwrapped.scenario(0), faulty.unwrapped.scenario(0)
    assert a.measured is a.record and b.measured is planted and b.record is a.record
    # truth: the deck, every approach's touchdown and code, the realised clearances
    assert np.array_equal(a.deck, b.deck) and np.array_equal(a.codes, b.codes)
    for f in dataclasses.fields(a.truth):
        np.testing.assert_array_equal(getattr(a.truth, f.name), getattr(b.truth, f.name),
                                      err_msg=f.name)
    ks = np.arange(a.grid.first_start, a.grid.last_start + 1)
    assert np.array_equal(a.realised_clearance(ks), b.realised_clearance(ks))
    assert np.array_equal(clean.unwrapped.approach_outcomes(0, seed=3)[1],
                          faulty.unwrapped.approach_outcomes(0, seed=3)[1])
    # measurement: the deck state now and the forecasts made from it
    assert not np.array_equal(a.observed.current, b.observed.current)
    assert not np.array_equal(a.forecasts.fc_td, b.forecasts.fc_td)
    # an always-land episode: the same outcome, touchdown and rewards, other observations
    for env in (clean, faulty):
        env.reset(seed=0, options={"record": 0, "start_time": START})
    assert clean.unwrapped.oracle_outcome() == faulty.unwrapped.oracle_outcome()
    sa, sb = fly(clean), fly(faulty)
    assert len(sa) == len(sb)
    assert [s[1:4] for s in sa] == [s[1:4] for s in sb]
    assert [s[4] for s in sa] == [s[4] for s in sb]
    assert sa[-1][4]["outcome"] is not None and sa[-1][4]["touchdown"]
    lay = clean.unwrapped.layout
    z_a = np.array([lay.decode(s[0])["deck_z"] for s in sa])
    z_b = np.array([lay.decode(s[0])["deck_z"] for s in sb])
    assert np.abs(z_b - z_a).max() > 2.0  # the spike is in what the agent sees


def test_sensor_noise_off_reproduces_the_noise_free_observations_exactly():
    rec = make_record(heave=lambda t: 0.6 * np.sin(0.6 * t),
                      pitch=lambda t: 0.3 * np.sin(0.5 * t))
    from deck_env.scenario import build_scenario

    runs = {}
    for off in (0, 0.0, None, "none", {"angle_sd_deg": 0.0, "angle_bias_sd_deg": 0.0,
                                        "angle_rate_sd_deg_s": 0.0, "linear_sd_m": 0.0,
                                        "linear_sd_fraction": 0.0, "linear_rate_sd_m_s": 0.0}):
        env = make_env(rec, predictor="persistence", sensor_noise=off, glidepath_sd_m=0.5)
        u = env.unwrapped
        sc = u.scenario(0)
        assert sc.measured is sc.record  # the same object: nothing measured differently
        # the scenario equals one built without any measurement (the noise-free build)
        ref = build_scenario(0, rec, spec=u.forecast_spec, limits=u.limits, layout=u.layout,
                             source=u.forecast_source, grid=sc.grid)
        for name in ("current", "fc_td", "fc_lead", "pred", "wave_off", "fit_rmse"):
            assert np.array_equal(getattr(sc.observed, name), getattr(ref.observed, name)), name
        obs, _ = env.reset(seed=4)
        steps = [obs] + [s[0] for s in fly_all(env)]
        runs[repr(off)] = np.stack(steps)
    first = next(iter(runs.values()))
    for v in runs.values():
        assert np.array_equal(v, first)
    noisy = make_env(rec, predictor="persistence", glidepath_sd_m=0.5)
    obs, _ = noisy.reset(seed=4)
    other = np.stack([obs] + [s[0] for s in fly_all(noisy)])
    assert other.shape == first.shape and not np.array_equal(other, first)


def fly_all(env, n=60):
    """``n`` always-land steps (or up to the episode's end) from the current state."""
    out = []
    for _ in range(n):
        out.append(env.step(0))
        if out[-1][2] or out[-1][3]:
            break
    return out
