"""The agents and the harness in DeckLandingRotorcraft-v0: the Energy Index by hand, the threshold
and oracle rules, always-land-now, the summary of the rotorcraft outcomes (secured = recovery,
aborted = wave-off, timeout = budget exhausted), env_id through run_many (in workers too), the
sweep (the Energy Index as the "none" baseline) and the rotorcraft benchmark on a quick budget."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import deck_env
from agents import (
    AlwaysLand,
    CurrentStateThresholdAgent,
    EnergyIndexAgent,
    OracleAgent,
    RandomAgent,
    ThresholdAgent,
    evaluate,
)
from agents.base import Agent
from agents.benchmark.sweep import threshold_sweep, value_of_predictor
from agents.evaluation import SUMMARY_KEYS, run_many
from deck_env.motion.record import MotionRecord
from deck_env.rotorcraft.physics import RotorcraftLimits

ID = "DeckLandingRotorcraft-v0"
FS = 20.0
T_HOVER = 70.0  # episodes start at 60 s here


def record(duration=320.0, heave=0.0, roll=0.0, pitch=0.0, seed=None) -> MotionRecord:
    t = np.arange(int(round(duration * FS)) + 1) / FS
    if seed is not None:  # a sea: a few coherent sines
        rng = np.random.default_rng(seed)
        ph = rng.uniform(0, 2 * np.pi, 4)
        w = np.array([0.55, 0.7, 0.9, 1.1])
        heave = sum(a * np.sin(wi * t + p) for a, wi, p in zip([0.3, 0.5, 0.3, 0.1], w, ph,
                                                               strict=True))
        pitch = sum(a * np.sin(wi * t + p + 1) for a, wi, p in zip([0.4, 0.8, 0.5, 0.2], w, ph,
                                                                   strict=True))
        roll = 3.0 * np.sin(0.6 * t + ph[0])

    def f(v):
        if isinstance(v, np.ndarray):
            return v
        return np.asarray(v(t), dtype=float) if callable(v) else np.full(t.shape, float(v))

    return MotionRecord(t, {"heave": f(heave), "roll": f(roll), "pitch": f(pitch)},
                        metadata={"source": "test", "condition": "moderate",
                                  "realization": seed or 0})


def kw(rec, **extra):
    """Env settings replaying ``rec`` (a record or a list) as the test split."""
    recs = [rec] if isinstance(rec, MotionRecord) else list(rec)
    return dict(dict(records={"test": recs}, split="test", predictor="none", use_cache=False,
                     history_s=50.0), **extra)


@pytest.fixture(scope="module")
def sea():
    return [record(seed=0), record(seed=1)]


# ------------------------------------------------------------------------- the Energy Index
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


def test_energy_index_agent_binds_to_the_rotorcraft_only(sea):
    with pytest.raises(ValueError, match="DeckLandingRotorcraft-v0"):
        EnergyIndexAgent().bind(gym.make("DeckLanding-v0", **kw(sea)))
    with pytest.raises(ValueError, match="EnergyIndexAgent"):
        CurrentStateThresholdAgent().bind(gym.make(ID, **kw(sea)))
    env = gym.make(ID, **kw(sea, max_roll=4.0, descent_rate=1.0))
    ag = EnergyIndexAgent()
    ag.bind(env)
    assert ag.limits["max_roll"] == 4.0 and ag.limits["descent_rate"] == 1.0
    obs, _ = env.reset(seed=0)
    v = env.unwrapped.layout.decode(obs)  # physical values: an unbound agent reads them as is
    loose = EnergyIndexAgent(max_sink_rate=3.0, max_roll=4.0, max_pitch=3.0, descent_rate=1.0)
    assert ag.index(obs) == pytest.approx(loose.index(v), rel=1e-5)


# ------------------------------------------------------------------------- the threshold rule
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


# ------------------------------------------------------------------------- in episodes
def one_start_record(**deck):
    """A record just long enough for one recovery (10 s hover budget): every seed starts the
    episode at the same time; returns it and its hover's start."""
    for duration in np.arange(95.0, 110.0, 0.05):
        try:
            env = gym.make(ID, **kw(record(duration=duration), hover_budget_s=10.0))
        except ValueError:
            continue
        g = env.unwrapped.scenario(0).grid
        assert g.first_start == g.last_start
        t_hover = float(g.time(g.first_start)) + 10.0
        heave = deck["heave"](t_hover)
        return record(duration=duration, heave=heave), t_hover
    raise AssertionError("no duration fits one recovery")


def test_always_land_now_and_the_oracle_on_a_constructed_deck():
    # a deck ramp rising at 2.5 m/s through the first landing's touchdown: hard (0.9 + 2.5 m/s);
    # the oracle waits until a landing meets the deck after the ramp, at rest 3 m up: secured
    def heave(t_hover):
        t0 = t_hover + 0.7 + 3.0
        return lambda t: np.clip(2.5 * (t - t0), -2.0, 3.0)

    rec, _ = one_start_record(heave=heave)
    env_kw = kw(rec, hover_budget_s=10.0)
    opts = dict(n_episodes=None, seeds=[1, 2], progress=False, env_id=ID)
    first = evaluate(AlwaysLand(), env_kw, **opts)
    oracle = evaluate(OracleAgent(), env_kw, **opts)
    assert first.episodes[0].outcomes == ("hard_landing",)
    assert oracle.episodes[0].outcomes == ("secured",)
    assert oracle.episodes[0].recovery_time_s > first.episodes[0].elapsed_s


class AbortOnce(Agent):
    """Land at once, abort 2 s into the first descent, land again at once."""

    name = "abort-once"

    def bind(self, env):
        self.env = env.unwrapped

    def reset(self, seed=None):
        self.calls, self.steps = 0, 0

    def act(self, obs):
        u = self.env
        if u.land_allowed():
            self.calls += 1
            self.steps = 0
            return 1
        if u.abort_allowed():
            self.steps += 1
            return int(self.calls == 1 and self.steps == 5)
        return 0


class Hold(Agent):
    name = "hold"

    def act(self, obs):
        return 0


def test_the_summary_reads_the_rotorcraft_outcomes():
    env_kw = kw(record(), hover_budget_s=20.0)
    opts = dict(n_episodes=None, seeds=[1, 2], progress=False, env_id=ID)
    res = evaluate(AbortOnce(), env_kw, **opts)
    assert set(res.summary) == set(SUMMARY_KEYS)
    e = res.episodes[0]
    assert e.outcomes == ("aborted", "secured") and e.recovered and e.n_wave_offs == 1
    assert e.missed_opportunities == 1  # the aborted descent would have been secured
    assert e.n_landings == 1 and e.n_approaches == 2 and not e.budget_exhausted
    s = res.summary
    assert s["safe_recovery_rate"].value == 1.0
    assert s["wave_offs_per_recovery"].value == pytest.approx(1.0)
    assert s["missed_opportunity_rate"].value == pytest.approx(0.5)
    assert s["unsafe_landing_rate"].per_landing.value == 0.0
    assert s["mean_time_to_recovery_s"].value == pytest.approx(e.recovery_time_s)
    assert s["expected_cost"].value == pytest.approx(0.05)  # one wave-off's cost
    hold = evaluate(Hold(), env_kw, **opts)
    assert hold.episodes[0].outcomes == ("timeout",) and hold.episodes[0].budget_exhausted
    assert hold.summary["budget_exhausted_rate"].value == 1.0
    assert hold.summary["expected_cost"].value == pytest.approx(1.0)
    assert hold.details["n_approaches"] == 0 and hold.details["env_id"] == ID
    unsafe = evaluate(AlwaysLand(), kw(record(roll=6.0)), **opts)
    assert unsafe.episodes[0].outcomes == ("attitude_exceeded",)
    assert unsafe.summary["unsafe_landing_rate"].per_landing.value == 1.0


def test_agents_in_the_rotorcraft_env_with_a_forecast(sea):
    opts = dict(n_episodes=None, seeds=list(range(1_000_000, 1_000_012)), progress=False,
                env_id=ID)
    oracle = evaluate(OracleAgent(), kw(sea), **opts)
    assert oracle.summary["unsafe_landing_rate"].value == 0.0
    assert oracle.summary["safe_recovery_rate"].value == 1.0
    thr = evaluate(ThresholdAgent(margin=0.1), kw(sea, predictor="oracle"), **opts)
    assert thr.summary["unsafe_landing_rate"].value == 0.0  # the true future, shrunk limits
    ei = evaluate(EnergyIndexAgent(), kw(sea), **opts)
    rnd = evaluate(RandomAgent(seed=0, p_wave_off=0.2), kw(sea), **opts)
    for r in (thr, ei, rnd):
        assert all(e.outcomes and e.terminated for e in r.episodes)


def test_env_id_reaches_the_worker_processes(sea):
    seeds = [1_000_000, 1_000_001, 1_000_002]
    jobs = [(ThresholdAgent(), kw(sea, predictor="persistence"), seeds),
            (EnergyIndexAgent(), kw(sea), seeds)]
    serial = run_many(jobs, n_jobs=1, progress=False, env_id=ID)
    parallel = run_many(jobs, n_jobs=2, progress=False, env_id=ID)
    assert serial == parallel
    with pytest.raises(ValueError, match="unknown env_id"):
        run_many(jobs, progress=False, env_id="CartPole-v1")


def test_sweep_and_benchmark_in_the_rotorcraft_env(sea):
    from agents.benchmark.rotorcraft import run

    seeds = list(range(1_000_000, 1_000_010))
    sweep = threshold_sweep(["persistence", "none", "oracle"], [0.0, 0.3], env_kwargs=kw(sea),
                            seeds=seeds, n_episodes=None, progress=False, env_id=ID)
    assert sweep.env_id == ID
    assert [p.value for p in sweep.curve("none")] == [0.0, 0.3]
    vop = value_of_predictor(sweep, n_boot=50)
    assert set(vop) == {"persistence", "none", "oracle"}
    assert vop["none"].value == 0.0 or math.isnan(vop["none"].value)
    with pytest.raises(ValueError, match="decision_window_s"):
        threshold_sweep(["none"], [3.0], param="decision_window_s", env_kwargs=kw(sea),
                        seeds=seeds, n_episodes=None, progress=False, env_id=ID)
    with pytest.raises(ValueError, match="Energy Index agent"):
        threshold_sweep(["none"], [1.0], param="rmse_gain", env_kwargs=kw(sea), seeds=seeds,
                        n_episodes=None, progress=False, env_id=ID)
    # selection on validation, report on test
    two = dict(kw(sea), records={"test": [sea[0]], "validation": [sea[1]]})
    bench = run(["persistence", "none"], [0.1, 0.3], n_episodes=10, n_validation=6,
                env_kwargs=two, progress=False, n_boot=50)
    names = [r.agent for r in bench.rows]
    assert names == ["always-land-now", "random", "threshold", "selected threshold",
                     "energy-index", "selected energy-index", "oracle agent"]
    assert all("decision_window_s" not in r.selected for r in bench.predictors.values())
    assert bench.settings["env_id"] == ID and bench.settings["windows"] == []
    assert set(bench.value_of_predictor) == {"persistence", "none"}
    for r in bench.rows:
        assert set(r.summary) == set(SUMMARY_KEYS)
        assert r.summary["mean_time_to_recovery_s"].n == 10
    assert bench.row("oracle agent").summary["unsafe_landing_rate"].value == 0.0
    from agents.benchmark.rotorcraft import target_lines

    text = "\n".join(target_lines(bench, "persistence"))
    d = bench.difference(bench.predictors["persistence"].test_selected.episodes,
                         bench.predictors["none"].test_selected.episodes)
    assert ("**met**" in text) == (d.high < 0) and ("**not met**" in text) == (d.high >= 0)
    assert "| selected energy-index | none |" in text
    from agents.benchmark.decisions import run_benchmark

    with pytest.raises(ValueError, match="no decision window"):
        run_benchmark(["none"], [0.1], windows=(3.0,), n_episodes=4, env_kwargs=two,
                      progress=False, env_id=ID)


def test_the_energy_index_is_the_rotorcraft_sweeps_none_baseline():
    from agents.registry import threshold_agent

    assert isinstance(threshold_agent("none", ID, margin=0.2), EnergyIndexAgent)
    assert isinstance(threshold_agent("none", margin=0.2), CurrentStateThresholdAgent)
    assert type(threshold_agent("sine", ID)) is ThresholdAgent
    assert deck_env.ROTORCRAFT_ENV_ID == ID
