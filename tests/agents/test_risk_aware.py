"""The risk-aware agent: bad input, its rule on constructed observations, episodes in an env with
calibrated intervals, and its decisions-benchmark report section on constructed episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents import RiskAwareAgent, evaluate
from agents.base import CONTINUE, WAVE_OFF
from agents.benchmark.decisions import BenchmarkResult, PredictorResult
from agents.benchmark.risk import RiskAwareResult, cost_components
from agents.benchmark.risk_report import plot_risk_tradeoff, risk_json, risk_lines
from agents.benchmark.sweep import SweepPoint
from agents.evaluation import Costs, EpisodeRecord, paired_cost_difference, summarize
from agents.registry import make_agent
from deck_env.motion.record import MotionRecord

FS = 20.0


@pytest.mark.parametrize("alpha", [0, 1, 1.5, -0.1, math.nan, math.inf, True, "0.1", None])
def test_alpha_outside_the_open_unit_interval_is_refused(alpha):
    with pytest.raises(ValueError, match="alpha"):
        RiskAwareAgent(alpha)


def fields(**kw):
    base = {"time_to_go": 3.0, "p_unsafe": 0.0, "p_wave_off_contact": 0.0,
            "pred_touchdown_x": 0.0, "glidepath_dev": 0.0}
    base.update(kw)
    return base


def test_rule_on_constructed_observations():
    a = RiskAwareAgent(0.1, decision_window_s=5.0, zone_x_max=20.0)
    assert a.act(fields(p_unsafe=0.05)) == CONTINUE
    assert a.act(fields(p_unsafe=0.2)) == WAVE_OFF
    assert a.act(fields(p_unsafe=0.2, time_to_go=6.0)) == CONTINUE  # outside the window
    assert a.act(fields(p_unsafe=0.2, p_wave_off_contact=0.3)) == CONTINUE  # worse risk
    assert a.act(fields(p_unsafe=0.1)) == CONTINUE  # strictly above alpha
    # a predicted bolter (corrected for the glidepath deviation) is waved off when that clears
    assert a.act(fields(pred_touchdown_x=25.0)) == WAVE_OFF
    assert a.act(fields(pred_touchdown_x=15.0, glidepath_dev=0.5)) == WAVE_OFF  # +8.2 m long
    assert a.act(fields(pred_touchdown_x=25.0, p_wave_off_contact=0.6)) == CONTINUE
    assert RiskAwareAgent(0.1, zone_x_max=20.0, wave_off_long=False).act(
        fields(pred_touchdown_x=25.0)) == CONTINUE
    assert make_agent("risk-aware", alpha=0.3).alpha == 0.3


def test_the_rule_at_its_edges():
    a = RiskAwareAgent(0.1, decision_window_s=5.0, zone_x_max=20.0)
    # the window includes its start: time_to_go == decision_window_s may wave off
    assert a.act(fields(p_unsafe=0.2, time_to_go=5.0)) == WAVE_OFF
    # a wave-off exactly as risky as the landing is not the lesser risk
    assert a.act(fields(p_unsafe=0.2, p_wave_off_contact=0.2)) == CONTINUE
    assert a.act(fields(p_unsafe=0.2, p_wave_off_contact=0.19)) == WAVE_OFF
    # a predicted bolter: waved off only while the wave-off meets the deck less than half the time
    assert a.act(fields(pred_touchdown_x=25.0, p_wave_off_contact=0.5)) == CONTINUE
    assert a.act(fields(pred_touchdown_x=25.0, p_wave_off_contact=0.49)) == WAVE_OFF
    # the glidepath deviation moves the touchdown: high (+) is long, low (-) short
    assert a.act(fields(pred_touchdown_x=25.0, glidepath_dev=-0.5)) == CONTINUE
    assert make_agent("risk-aware", alpha=0.3, decision_window_s=3.0).decision_window_s == 3.0


def sea_record(duration=260.0, seed=0, amp=1.4) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    w = np.array([0.55, 0.7, 0.9, 1.1])
    ph = rng.uniform(0, 2 * np.pi, w.size)
    heave = amp * sum(a * np.sin(wi * t + p) for a, wi, p in
                      zip([0.6, 0.9, 0.5, 0.2], w, ph, strict=True))
    pitch = amp * sum(a * np.sin(wi * t + p + 1.0) for a, wi, p in
                      zip([0.4, 0.8, 0.5, 0.2], w, ph, strict=True))
    return MotionRecord(t, {"heave": heave, "roll": np.sin(0.6 * t), "pitch": pitch},
                        metadata={"source": "test", "condition": "moderate",
                                  "realization": seed})


@pytest.mark.slow
def test_needs_the_interval_fields_and_acts_in_episodes():
    recs = {"train": [sea_record(seed=0)], "validation": [sea_record(seed=5)],
            "test": [sea_record(seed=3)]}
    plain = dict(records=recs, predictor="persistence", use_cache=False)
    with pytest.raises(ValueError, match="forecast_intervals=True"):
        evaluate(RiskAwareAgent(0.1), plain, n_episodes=1, progress=False)
    kw = dict(plain, forecast_intervals=True)
    strict = evaluate(RiskAwareAgent(0.001, decision_window_s=8.0), kw, n_episodes=12,
                      progress=False)
    loose = evaluate(RiskAwareAgent(0.999, decision_window_s=8.0, wave_off_long=False), kw,
                     n_episodes=12, progress=False)
    n_wo = [sum(e.n_wave_offs for e in r.episodes) for r in (strict, loose)]
    assert n_wo[0] > n_wo[1]  # a lower risk level waves off more often


def episode(seed, outcomes, elapsed=100.0):
    trap = "trap" in outcomes
    return EpisodeRecord(seed=seed, outcomes=tuple(outcomes),
                         oracle_at_wave_offs=tuple("bolter" for o in outcomes if o == "wave_off"),
                         elapsed_s=elapsed, recovery_time_s=elapsed if trap else None,
                         terminated=True, truncated=False, total_reward=0.0, n_steps=10)


def point(pred, param, value, params, eps):
    summary, details = summarize(eps, n_boot=200)
    return SweepPoint(pred, param, value, tuple(eps), summary, details, params)


def fake_bench(risk_unsafe: int, threshold_unsafe: int, n: int = 60) -> BenchmarkResult:
    def eps(k_unsafe, n_wave_offs):
        out = []
        for s in range(n):
            first = ["wave_off"] * (n_wave_offs if s % 3 == 0 else 0)
            out.append(episode(s, first + (["hard_landing"] if s < k_unsafe else ["trap"])))
        return out

    th = point("sine", "selected", math.nan, {"margin": 0.1, "decision_window_s": 5.0},
               eps(threshold_unsafe, 1))
    ra = point("sine", "selected", math.nan, {"alpha": 0.05, "decision_window_s": 4.0},
               eps(risk_unsafe, 2))
    curve = [point("sine", "alpha", a, {"alpha": a, "decision_window_s": 4.0},
                   eps(risk_unsafe + i, 2 - i)) for i, a in enumerate((0.05, 0.2))]
    margins = [point("sine", "margin", m, {"margin": m, "decision_window_s": 5.0},
                     eps(threshold_unsafe + i, 1)) for i, m in enumerate((0.0, 0.1))]
    pr = PredictorResult("sine", {"margin": 0.1, "decision_window_s": 5.0}, th, [], [], th, th,
                         [], margins)
    oracle = point("-", "-", math.nan, {}, [episode(s, ["trap"]) for s in range(n)])
    risk = RiskAwareResult("sine", {"alpha": 0.05, "decision_window_s": 4.0}, ra, [ra], curve,
                           ra, curve)
    return BenchmarkResult(rows=[], predictors={"sine": pr}, oracle=oracle,
                           value_of_predictor={}, settings={"costs": Costs()},
                           risk_aware={"sine": risk})


def test_report_section_states_the_target_from_the_paired_difference(tmp_path):
    cheaper = "\n".join(risk_lines(fake_bench(0, 12), "plots"))
    assert "**met**" in cheaper and "risk-aware is cheaper than threshold" in cheaper
    costlier = "\n".join(risk_lines(fake_bench(12, 0), "plots"))
    assert "**not met**" in costlier and "risk-aware costs more than threshold" in costlier
    assert "unsafe +2.000" in costlier  # 12 of 60 episodes unsafe at c_unsafe = 10
    assert "0.05*" in costlier and "![risk-aware against threshold" in costlier
    close = "\n".join(risk_lines(fake_bench(3, 4), "plots"))  # lower, interval includes 0
    assert "**met on the point estimate only**" in close and "not established" in close
    bench = fake_bench(3, 4)
    assert set(risk_json(bench)["sine"]) == {"selected", "validation", "test"}
    png = plot_risk_tradeoff(bench, tmp_path / "risk.png")
    assert png.stat().st_size > 1000


def test_cost_components_add_up_to_the_paired_difference():
    a = [episode(s, ["wave_off", "bolter", "trap"] if s % 2 else ["ramp_strike"])
         for s in range(30)]
    b = [episode(s, ["trap"] if s % 4 else ["wave_off", "hard_landing"]) for s in range(30)]
    parts = cost_components(a, b, Costs(c_time=0.01))
    d = paired_cost_difference(a, b, Costs(c_time=0.01), n_boot=10)
    assert sum(parts.values()) == pytest.approx(d.value)
    with pytest.raises(ValueError):
        cost_components(a, b[:3], Costs())
