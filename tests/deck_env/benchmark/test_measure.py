"""The env benchmark's pieces (``deck_env.benchmark``): the measurements on a short record,
the verdicts on constructed numbers, and the report's met / not-met against the targets."""

from __future__ import annotations

import numpy as np
import pytest

from deck_env.benchmark import calibration as cal
from deck_env.benchmark import speed as sp
from deck_env.benchmark.common import make_env
from deck_env.benchmark.forecasts import (
    ForecastResult,
    best_at,
    channel_verdicts,
    loss_verdicts,
    rmse_of,
    shrinkage_verdicts,
)
from deck_env.benchmark.report import TARGET_CLI_STARTUP_S, render, speed_targets_met
from deck_env.motion import scone_like_set
from deck_env.touchdown import UNSAFE_OUTCOMES


@pytest.fixture(scope="module")
def short_records():
    # the long-crested sea: every oracle episode on this 400 s slice ends before the record does
    r = scone_like_set(conditions=("moderate",), realizations=(3,), sea="long-crested")[0]
    return [r.window(r.time[0], r.time[0] + 400.0)]


def test_rmse_of_the_oracle_is_zero_and_of_none_is_the_deck_height_rms(short_records):
    oracle = make_env(records=short_records, predictor="oracle", use_cache=False)
    rm = rmse_of(oracle.unwrapped.prepare(), leads=(3.0, 5.0))
    assert max(rm.values()) < 1e-3, rm
    none = make_env(records=short_records, predictor="none", use_cache=False)
    rm0 = rmse_of(none.unwrapped.prepare(), leads=(5.0,))
    s = none.unwrapped.scenario(0)
    t = s.grid.time(s.grid.ks) + 5.0
    t = t[t <= s.record.time[-1]]
    truth = np.interp(t, s.record.time, s.deck[0])
    assert rm0[5.0] == pytest.approx(np.sqrt(np.mean(truth ** 2)), rel=1e-3)


def test_always_land_rates_sum_to_one_and_unsafe_is_the_unsafe_classes(short_records):
    u = make_env(records=short_records, predictor="none", use_cache=False).unwrapped
    a = cal.always_land(u)
    assert sum(a["rates"].values()) == pytest.approx(1.0)
    assert a["unsafe"] == pytest.approx(sum(a["rates"][o] for o in UNSAFE_OUTCOMES))
    lo, hi = a["unsafe_ci"]
    assert lo <= a["unsafe"] <= hi


def test_latest_clearing_wave_off_is_between_the_ramp_and_the_groove_start(short_records):
    env = make_env(records=short_records, predictor="none", use_cache=False)
    w = cal.latest_wave_off(env, 60)
    assert w["approaches"] == 60 and 0 < w["unsafe"] <= 60
    q = w["latest_ttg_q10_50_90"]
    assert q[0] <= q[1] <= q[2]
    # the wave-off is allowed until the hook passes the ramp (about 1.3 s to go); calling it
    # then is too late for an unsafe approach (the 1 s delay alone): the latest clearing call
    # is earlier, and never before the groove starts (18 s)
    assert 1.3 < q[0] and q[2] <= 18.0


def test_the_oracle_episodes_count_every_outcome(short_records):
    env = make_env(records=short_records, predictor="none", use_cache=False)
    o = cal.oracle_episodes(env, 5)
    assert o["landings"] >= 5  # every episode ends in a trap or runs out of approaches
    assert o["unsafe_n"] <= o["landings"]


def _fr(pred, rm, ch="dof", cond="moderate"):
    return ForecastResult(pred, ch, cond, dict(zip((3.0, 5.0, 8.0, 10.0), rm, strict=True)))


def test_forecast_verdicts_on_constructed_numbers():
    res = [_fr("sine", (0.1, 0.4, 0.8, 1.0)), _fr("sine-raw", (0.1, 0.45, 0.9, 1.3)),
           _fr("ar", (0.05, 0.15, 0.9, 1.0)), _fr("mean", (1.5, 1.5, 1.5, 0.9)),
           _fr("sine", (0.2, 0.4, 0.7, 1.0), ch="deck_point"), _fr("oracle", (0, 0, 0, 0))]
    loss = "; ".join(loss_verdicts(res))
    assert "moderate, sine: loses to ar at 3 s, 5 s; mean at 10 s" in loss
    shrink = shrinkage_verdicts(res)[0]
    assert "lowers the RMSE at 5 s, 8 s, 10 s, ties at 3 s" in shrink
    chan = channel_verdicts(res)[0]
    assert "lower at 1, tied at 2, higher at 1" in chan
    assert best_at(res, 5.0) == ["moderate: ar (0.150 m)"]  # the oracle is not deployable
    assert best_at(res, 10.0) == ["moderate: mean (0.900 m)"]
    assert best_at(res, 5.0, deployable=False)[0].startswith("moderate: oracle")


def test_calibration_verdicts_state_met_and_not_met():
    c = {"unsafe": 0.2, "unsafe_ci": (0.18, 0.22), "rates": {}, "below_10ft": 0.2,
         "ramp_rms_m": 1.5, "oracle": {"unsafe": 0.005, "unsafe_ci": (0.0, 0.03), "landings": 100},
         "median_ramp_clearance_m": 4.0}
    v = cal.calibration_verdicts({"moderate": c})
    assert len(v) == 4 and all(x.endswith(": met") for x in v), v
    # each target on its own: just outside its band
    for key, bad in (("unsafe", 0.05), ("below_10ft", 0.36), ("ramp_rms_m", 0.49),
                     ("oracle", dict(c["oracle"], unsafe=0.011))):
        v = cal.calibration_verdicts({"moderate": dict(c, **{key: bad})})
        assert [x.endswith("NOT met") for x in v].count(True) == 1, (key, v)
    rates = {o: 0.01 for o in cal.REQUIRED_CLASSES}
    v = cal.calibration_verdicts({"moderate": dict(c, rates=rates),
                                  "high": dict(c, rates=dict(rates, hard_landing=0.0))})
    assert v[-1].endswith(": met")
    v = cal.calibration_verdicts({"moderate": dict(c, rates=dict(rates, hard_landing=0.0)),
                                  "high": dict(c, rates=dict(rates, hard_landing=0.004))})
    assert v[-1].endswith("NOT met (hard_landing)")


def _fake_results(short_records):
    """A results dict as ``measure`` returns it: real forecast and calibration sections on a
    short record, invented speed figures (the speed section alone takes minutes)."""
    sets = {"moderate": {"test": short_records, "train": []}}
    fc = [ForecastResult(p, "dof", "moderate", rmse_of(
        make_env(records=short_records, predictor=p, use_cache=False).unwrapped.prepare()))
        for p in ("mean", "none", "persistence")]
    calib = {"moderate": dict(cal.always_land(
        make_env(records=short_records, predictor="none", use_cache=False).unwrapped),
        oracle=cal.oracle_episodes(make_env(records=short_records, predictor="none",
                                            use_cache=False), 3),
        latest_wave_off=cal.latest_wave_off(make_env(records=short_records, predictor="none",
                                                     use_cache=False), 20))}
    speed = {"record_duration_s": 1800.0, "vector": {"gymnasium make_vec sync (2 envs)": 1e4},
             "precompute_paper_slice_duration_s": 150.0}
    for k in ("precompute_sine_s", "precompute_ar_s", "precompute_sine-raw_s",
              "precompute_sine_update_2s_s", "weights_sine_s", "precompute_paper_slice_s",
              "precompute_paper_est_s"):
        speed[k] = (2.0, 2.0)
    for k in ("cached_steps_s_p0.05", "cached_steps_s_p0", "cached_steps_s_unwrapped_p0.05"):
        speed[k] = (150_000.0, 150_000.0)
    for k in ("live_steps_s_p0.05", "live_steps_s_p0"):
        speed[k] = (500.0, 500.0)
    del sets
    return {"quick": True, "conditions": ["moderate"], "speed": speed, "forecast": fc,
            "update_interval": [], "calibration": calib, "calibration_ddg51": calib,
            "decision_lead_s": 3.5, "decision_leads": (3.0, 5.0), "machine": "test",
            "date": "today", "run_time_s": 1.0}


def test_speed_targets_at_their_thresholds():
    at = {"precompute_sine_s": (sp.TARGET_PRECOMPUTE_S, 9.0),  # CPU time never decides
          "cached_steps_s_p0.05": (sp.TARGET_CACHED_STEPS_S, 1.0),
          "live_steps_s_p0.05": (sp.TARGET_LIVE_STEPS_S, 1.0),
          "synthesis_short-crested_s": (sp.TARGET_SYNTHESIS_S, 9.0),
          "cli_startup_s": TARGET_CLI_STARTUP_S}
    keys = {"precompute", "cached_steps", "live_steps", "synthesis", "cli_startup"}
    assert speed_targets_met(at) == dict.fromkeys(keys, True)  # a target equalled is met
    beyond = {"precompute_sine_s": (sp.TARGET_PRECOMPUTE_S + 0.01, 1.0),
              "cached_steps_s_p0.05": (sp.TARGET_CACHED_STEPS_S - 1, 1e9),
              "live_steps_s_p0.05": (sp.TARGET_LIVE_STEPS_S - 1, 1e9),
              "synthesis_short-crested_s": (sp.TARGET_SYNTHESIS_S + 0.01, 0.1),
              "cli_startup_s": TARGET_CLI_STARTUP_S + 0.01}
    assert speed_targets_met(beyond) == dict.fromkeys(keys, False)
    for k in ("precompute_sine_s", "cached_steps_s_p0.05", "live_steps_s_p0.05"):  # one at a time
        one = {**at, k: beyond[k]}
        assert [n for n, ok in speed_targets_met(one).items() if not ok] == [
            {"precompute_sine_s": "precompute", "cached_steps_s_p0.05": "cached_steps",
             "live_steps_s_p0.05": "live_steps"}[k]]
    # the optional rows are judged only when measured
    assert set(speed_targets_met({k: at[k] for k in list(at)[:3]})) == {
        "precompute", "cached_steps", "live_steps"}


def test_report_renders_its_sections_with_the_computed_verdicts(short_records):
    res = _fake_results(short_records)
    text = render(res)
    for heading in ("# DeckLanding-v0 benchmark", "## Speed", "## Forecast quality in the env",
                    "**Which predictor is best at the leads the decision needs.**",
                    "**Where the sine-summation forecasts lose**",
                    "## Calibration of the default physics"):
        assert heading in text, heading
    # each target row carries speed_targets_met's verdict (the rule is tested above)
    rows = {line.split("|")[1].strip(): line for line in text.splitlines()
            if line.startswith("| ") and "target" not in line.lower()}
    met = speed_targets_met(res["speed"])
    for start, key in (("precompute one 30-minute", "precompute"),
                       ("single env, cached forecasts", "cached_steps"),
                       ("single env, live", "live_steps")):
        row = next(v for k, v in rows.items() if k.startswith(start))
        assert row.rstrip(" |").endswith("**not met**" if not met[key] else "| met"), row
    assert list(met.values()) == [True, True, False]
    # the best predictor at each decision lead, from best_at (tested above)
    for lead in res["decision_leads"]:
        assert f"- at {lead:g} s: " + "; ".join(best_at(res["forecast"], lead)) in text


def test_run_steps_takes_every_step_in_chunks_and_resets_at_episode_ends():
    from deck_env.benchmark.speed import run_steps

    class Counting:
        steps = resets = 0

        def reset(self, seed=None):
            self.resets += 1

        def step(self, action):
            self.steps += 1
            return None, 0.0, self.steps % 10 == 0, False, {}

    env = Counting()
    wall, cpu = run_steps(env, 1000, 0.05, chunks=3)
    assert env.steps == 1000 and env.resets == 1 + 100  # the first reset and one per episode
    assert wall > 0 and cpu > 0


@pytest.mark.slow
def test_rotorcraft_calibration_rows_come_from_the_env():
    from deck_env.benchmark.report import rotorcraft_calibration_lines
    from deck_env.records import records_for_split
    from deck_env.rotorcraft.physics import HOVER_FLOOR_M

    recs = records_for_split(None, "test", ("high",), "ddg51", 900.0)[:2]
    c = cal.rotorcraft_calibration(recs, 8)
    assert len(c["hover_heights_m"]) == 2 and min(c["hover_heights_m"]) >= HOVER_FLOOR_M
    assert sum(c["land_now_rates"].values()) == pytest.approx(1.0)
    assert 0.0 < c["land_now_rates"]["secured"] < 1.0  # the "high" sea decides some calls
    assert c["oracle_hover_contact"] <= c["oracle_unsafe"] <= 1.0
    lines = rotorcraft_calibration_lines({"high": c})
    assert lines[-1].startswith("| high | ") and f"| {c['n_calls']} |" in lines[-1]
    assert rotorcraft_calibration_lines({}) == []
