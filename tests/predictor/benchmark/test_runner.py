"""The predictor benchmark package: input validation, verdicts from numbers, a tiny run."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from predictor.benchmark import (
    QUICK,
    SKILL_CHANNELS,
    SKILL_LEADS,
    SYNTHETIC_CHANNELS,
    BenchmarkSeries,
    SeriesSet,
    band_verdict,
    check_output_dir,
    first_below,
    measure,
    run,
    verdicts,
)
from predictor.benchmark.longmem import pooled_block_skill
from predictor.benchmark.report import render
from predictor.benchmark.settings import BOUND, SHRINK_LEADS, PredictabilityProtocol
from predictor.benchmark.verdicts import (
    ar_vs_fast,
    below_mean_verdict,
    interval,
    lead_ranges,
    longmem_targets,
    longmem_verdicts,
    paper_vs_fast_target,
    paper_vs_fast_verdicts,
    realtime_target,
    startup_targets,
    targets,
    worse_than,
)

ROOT = Path(__file__).resolve().parents[3]


# ------------------------------------------------------------------------------- the input
def _series(**kw):
    base = {"channel": "heave", "values": np.arange(10.0), "fs": 2.0, "condition": "moderate",
            "realization": 0}
    return BenchmarkSeries(**{**base, **kw})


def test_series_keeps_a_read_only_float64_copy():
    raw = np.arange(5, dtype=np.int32)
    s = _series(values=raw)
    assert s.values.dtype == np.float64 and not s.values.flags.writeable
    raw[0] = 99
    assert s.values[0] == 0.0
    assert s.record == ("moderate", 0) and s.duration_s == pytest.approx(2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.fs = 3.0


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"values": np.zeros((3, 2))}, "one-dimensional"),
        ({"values": [1.0]}, "at least 2 samples"),
        ({"values": [0.0, np.nan, 1.0]}, "non-finite .* index 1"),
        ({"values": ["a", "b"]}, "array of numbers"),
        ({"fs": 0.0}, "fs must be finite and > 0"),
        ({"fs": float("nan")}, "fs must be finite and > 0"),
        ({"fs": "fast"}, "fs must be a number"),
        ({"quantity": "jerk"}, "unknown quantity 'jerk'"),
        ({"realization": -1}, "realization must be a non-negative int"),
        ({"realization": True}, "realization must be a non-negative int"),
        ({"realization": 1.5}, "realization must be a non-negative int"),
        ({"channel": ""}, "channel must be a non-empty string"),
        ({"condition": None}, "condition must be a non-empty string"),
        ({"parameters": [("hs_m", 1.0)]}, "parameters must be a mapping"),
        ({"parameters": {"": 1.0}}, "parameter names must be non-empty strings"),
        ({"parameters": {"swell": [1.0, 2.0]}}, "parameter 'swell' must be a number"),
    ],
)
def test_series_rejects_bad_input(kw, message):
    with pytest.raises(ValueError, match=message):
        _series(**kw)


def test_series_set_groups_by_record_in_first_seen_order():
    s = SeriesSet([_series(condition="high"), _series(condition="low"),
                   _series(condition="high", channel="roll")])
    assert s.records == (("high", 0), ("low", 0))
    assert s.in_condition("low") == [("low", 0)]
    assert s.in_condition("moderate") == [("high", 0), ("low", 0)]  # none: every record
    assert s.first("low", 0) == ("low", 0) and s.first("calm") == ("high", 0)
    np.testing.assert_array_equal(s.get(("high", 0), "roll"), np.arange(10.0))


@pytest.mark.parametrize(
    ("items", "message"),
    [
        ([], "no benchmark series"),
        ([_series(), _series()], "duplicate benchmark series: heave displacement"),
        ([_series(), _series(channel="roll", fs=4.0)], "sampled at 4 Hz, its other .* 2 Hz"),
        ([_series(), "heave"], "item 1 is a str"),
    ],
)
def test_series_set_rejects_bad_input(items, message):
    with pytest.raises(ValueError, match=message):
        SeriesSet(items)


def test_series_parameters_are_read_only_and_merged_per_record():
    sea = {"hs_m": np.float64(2.5), "sea_state": np.int64(5), "spreading_s_max": None}
    a = _series(parameters=sea)
    sea["hs_m"] = 9.0
    assert dict(a.parameters) == {"hs_m": 2.5, "sea_state": 5, "spreading_s_max": None}
    assert type(a.parameters["sea_state"]) is int
    with pytest.raises(TypeError):
        a.parameters["hs_m"] = 1.0
    s = SeriesSet([a, _series(channel="roll", parameters={"tp_s": 9.7}), _series(realization=1)])
    assert s.parameters(("moderate", 0)) == {"hs_m": 2.5, "sea_state": 5,
                                             "spreading_s_max": None, "tp_s": 9.7}
    assert s.parameters(("moderate", 1)) == {}
    with pytest.raises(ValueError, match="no series of record low r0"):
        s.parameters(("low", 0))


def test_series_set_names_what_is_missing():
    s = SeriesSet([_series()])
    with pytest.raises(ValueError, match="no roll displacement series for record moderate r0"):
        s.get(("moderate", 0), "roll")
    with pytest.raises(ValueError, match="synthetic: record moderate r0 lacks the series "
                                         "surge displacement, sway displacement"):
        s.require(SYNTHETIC_CHANNELS, "synthetic")


# ------------------------------------------------------------------------------- verdicts
def test_band_verdict_names_the_higher_skill():
    assert band_verdict("heave", 1, 4, {"AR": 0.6, "sine fast": 0.4}).startswith(
        "heave, 1-4 s: AR wins (mean skill +0.60; sine fast +0.40)")
    assert "sine fast wins" in band_verdict("roll", 5, 9, {"AR": 0.1, "sine fast": 0.2})


def test_band_verdict_without_positive_skill_says_nothing_beats_the_mean():
    text = band_verdict("pitch", 15, 20, {"AR": -0.1, "sine fast": -0.5, "persistence": -0.3})
    assert text == ("pitch, 15-20 s: nothing beats the window mean (best AR -0.10; "
                    "persistence -0.30, sine fast -0.50).")
    assert "nothing beats" in band_verdict("pitch", 1, 4, {"AR": 0.0})
    with pytest.raises(ValueError, match="no predictor skills"):
        band_verdict("pitch", 1, 4, {})


def test_first_below():
    leads = np.array([1.0, 2.0, 3.0, 4.0])
    assert first_below(leads, np.array([0.5, 0.1, -0.2, 0.3])) == 3.0
    assert first_below(leads, np.array([0.5, 0.0, -1e-9, 0.3])) == 3.0  # 0 is not below
    assert first_below(leads, np.array([0.5, 0.4, 0.3, 0.2])) is None
    assert first_below(leads, np.array([0.5, 0.4, 0.3, 0.2]), level=0.35) == 3.0


def test_below_mean_verdict_from_the_first_negative_skill():
    leads = np.array([1.0, 2.0, 7.0])
    assert below_mean_verdict("heave", leads, np.array([0.9, 0.0, -0.01])) == (
        "heave: sine fast is worse than the window mean from 7 s on.")
    assert below_mean_verdict("roll", leads, np.array([0.9, 0.0, 0.0])) == (
        "roll: sine fast is worse than the window mean from no lead up to 20 s.")


def test_ar_vs_fast_counts_strict_wins_only():
    sk = {"leads": np.array([1.0, 2.0, 3.0]),
          "skill": {("heave", "AR"): np.array([0.5, 0.4, 0.3]),
                    ("heave", "sine fast"): np.array([0.4, 0.4, 0.31]),  # win, tie, loss
                    ("roll", "AR"): np.array([0.2, 0.2, 0.2])},  # no sine fast: not compared
          "n_windows": {("heave", "AR"): 12, ("heave", "sine fast"): 12, ("roll", "AR"): 3}}
    assert ar_vs_fast(sk) == ("AR beats sine fast at 1 of 3 (channel, lead) points "
                              "(12 windows per channel).")


def test_paper_vs_fast_verdicts_name_the_lower_rmse():
    sk = {"n_windows": {("heave", "sine paper"): 3, ("roll", "sine paper corrected"): 4},
          "paper_vs_fast": {("heave", "sine paper"): (0.2999, 0.3),
                            ("roll", "sine paper corrected"): (0.31, 0.3)}}
    assert paper_vs_fast_verdicts(sk) == [
        "heave: on the same 3 windows the fast mode's median RMSE over 1-15 s (0.3) is lower "
        "than sine paper's (0.3).",
        "roll: on the same 4 windows the fast mode's median RMSE over 1-15 s (0.31) is HIGHER "
        "than sine paper corrected's (0.3)."]
    tie = {"n_windows": {("pitch", "sine paper"): 5},
           "paper_vs_fast": {("pitch", "sine paper"): (0.25, 0.25)}}
    assert paper_vs_fast_verdicts(tie) == [
        "pitch: on the same 5 windows the fast mode's median RMSE over 1-15 s (0.25) is equal to "
        "(a tie with) sine paper's (0.25)."]


def _constructed_result(ar_skill: float, fast_skill: float) -> dict:
    leads = np.array(SKILL_LEADS)
    skill, n = {}, {}
    for ch in SKILL_CHANNELS:
        for name, v in (("AR", ar_skill), ("sine fast", fast_skill), ("window mean", 0.0)):
            skill[(ch, name)] = np.full(leads.size, v)
            n[(ch, name)] = 12
    skill[("heave", "sine fast")] = np.where(leads < 7, 0.9, -0.2)  # below zero from 7 s
    skill[("heave", "sine paper")] = np.full(leads.size, 0.99)  # on 1 window: not in the bands
    n[("heave", "sine paper")] = 1
    return {"skill": {"leads": leads, "skill": skill, "n_windows": n,
                      "paper_vs_fast": {("heave", "sine paper"): (0.3, 0.2)}},
            "realtime": {}, "hakusan": {"skipped": "not here"}}


def test_verdicts_are_computed_from_the_numbers():
    out = verdicts(_constructed_result(ar_skill=0.5, fast_skill=0.3))
    assert "roll, 1-4 s: AR wins (mean skill +0.50; sine fast +0.30)." in out
    assert "heave, 1-4 s: sine fast wins (mean skill +0.90; AR +0.50)." in out
    assert "heave: sine fast is worse than the window mean from 7 s on." in out
    assert "roll: sine fast is worse than the window mean from no lead up to 20 s." in out
    # AR wins at every lead of roll, pitch, deck_z and at heave's leads 7-20 s
    assert "AR beats sine fast at 74 of 80 (channel, lead) points (12 windows per channel)." in out
    assert any("fast mode's median RMSE over 1-15 s (0.3) is HIGHER than sine paper's (0.2)" in s
               for s in out)
    bad = verdicts(_constructed_result(ar_skill=-0.1, fast_skill=-0.4))
    assert "pitch, 15-20 s: nothing beats the window mean (best AR -0.10; sine fast -0.40)." in bad


def test_targets_decide_from_the_numbers():
    def timing(fast_ms, fast_cpu_ms, paper_ms):
        return {"fast": {10: {"startup_s": fast_ms / 1e3, "startup_cpu_s": fast_cpu_ms / 1e3}},
                "paper": {10: {"startup_s": paper_ms / 1e3}}}

    rows = startup_targets(timing(2.0, 2.0, 500.0))
    assert [r[2] for r in rows] == ["met", "met"] and rows[1][1] == "250x"
    rows = startup_targets(timing(12.0, 8.0, 300.0))
    assert [r[2] for r in rows] == ["NOT met (wall clock)", "NOT met"]
    assert startup_targets(timing(12.0, 11.0, 300.0))[0][2] == "NOT met"
    ms = {("heave", "sine fast"): (0.5, 0.6, 1.0, 2.0, 0.5),
          ("roll", "sine fast"): (2.5, 2.6, 3.0, 4.0, 2.4), ("roll", "AR"): (9.0,) * 5}
    assert realtime_target(ms)[0][2] == "NOT met" and "median 2.50 ms" in realtime_target(ms)[0][1]
    assert realtime_target({("roll", "AR"): (9.0,) * 5}) == []
    pv = {("heave", "sine paper"): (0.2, 0.3), ("roll", "sine paper"): (0.25, 0.3)}
    assert paper_vs_fast_target(pv)[0][2] == "met"
    pv[("pitch", "sine paper")] = (0.5, 0.4)
    assert paper_vs_fast_target(pv)[0][2] == "NOT met"


def test_targets_at_their_thresholds():
    def timing(fast_ms, paper_ms, corrected_ms=None):
        t = {"fast": {10: {"startup_s": fast_ms / 1e3, "startup_cpu_s": fast_ms / 1e3}},
             "paper": {10: {"startup_s": paper_ms / 1e3}}}
        if corrected_ms is not None:
            t["paper corrected"] = {10: {"startup_s": corrected_ms / 1e3}}
        return t

    # < 10 ms is strict; >= 50x includes 50x (0.5 s / 10 ms, in binary floats, is 50 exactly)
    assert [r[2] for r in startup_targets(timing(10.0, 500.0, 500.0))] == [
        "NOT met", "met", "met"]
    assert [r[2] for r in startup_targets(timing(9.0, 449.0, 451.0))] == [
        "met", "NOT met", "met"]
    med = {("heave", "sine fast"): (2.0, 2.0, 2.0, 2.0, 2.0)}  # < 2 ms is strict
    assert realtime_target(med)[0][2] == "NOT met"
    med[("heave", "sine fast")] = (1.99, 3.0, 9.0, 9.0, 1.9)  # the median decides
    assert realtime_target(med)[0][2] == "met (median)"
    # no worse is met; only the paper mode as written is judged
    assert paper_vs_fast_target({("heave", "sine paper"): (0.3, 0.3),
                                 ("heave", "sine paper corrected"): (0.5, 0.1)})[0] == (
        "fast forecast error no worse than paper mode (median over windows)",
        "heave: 0.3 vs 0.3", "met")
    assert paper_vs_fast_target({("heave", "sine paper"): (0.3001, 0.3)})[0][2] == "NOT met"


# ------------------------------------------------------------------------------- a tiny run
TINY = dataclasses.replace(
    QUICK, fig10_windows=1, fig10_sines=(1, 2), fig11_windows=1, table_windows_per_record=1,
    timing_sines=(1, 2), timing_fast_windows=1, timing_paper_windows=1,
    skill_windows_per_record=1, skill_paper_windows=1, realtime_duration_s=3.0,
    paper_update_count=1, polish_windows=1, hakusan_paper_windows=0,
    train_realizations=(0,), test_realizations=(3,), longmem_duration_s=10.0,
    shrink_fit_duration_s=10.0, longmem_timing_updates=3,
    calibration_realizations=(5,), calibration_duration_s=20.0, calibration_test_duration_s=20.0,
    predictability=PredictabilityProtocol(history_s=100.0, memory_s=20.0, stride_s=20.0,
                                          measured_stride_s=10.0, welch_segment_s=64.0),
)


def _sines(n, fs, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    f = rng.uniform(0.05, 0.2, 3)
    return sum(np.sin(2 * np.pi * fi * t + rng.uniform(0, 6)) for fi in f)


def _tiny_series(fs=4.0, duration_s=430.0):
    n = int(duration_s * fs) + 1
    out = []
    for r, (cond, realization) in enumerate((("low", 0), ("moderate", 3), ("moderate", 5))):
        for i, (ch, q) in enumerate(SYNTHETIC_CHANNELS):
            out.append(BenchmarkSeries(ch, _sines(n, fs, 100 * r + i), fs, cond, realization, q,
                                       source="sums of sines",
                                       description="a made-up deck point" if ch == "deck_z"
                                       else ""))
    return out


def _tiny_measured(fs=1.0, n=300):
    return [BenchmarkSeries(ch, _sines(n, fs, 7 + i), fs, "hakusan", None, source="made up")
            for i, ch in enumerate(("roll", "pitch"))]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    pytest.importorskip("matplotlib")
    out = tmp_path_factory.mktemp("bench")
    # section 10's measured series: the test records' with a made-up sensor offset
    noisy = [dataclasses.replace(s, values=s.values + 0.01) for s in _tiny_series()
             if s.realization == 3 and s.quantity == "displacement" and s.channel in SKILL_CHANNELS]
    res = run(_tiny_series(), budget=TINY, output_dir=out, hakusan=_tiny_measured(),
              noisy=noisy, progress=False)
    return res, out


@pytest.mark.slow
def test_tiny_run_writes_the_report_and_figures(tiny_run):
    res, out = tiny_run
    text = (out / "predictor.md").read_text()
    for heading in ("## Targets", "## 1. Fit RMSE", "## 2. Prediction RMSE", "## 3. Minimum",
                    "## 4. Compute time", "## 5. Skill", "## 6. HAKUSAN",
                    "## 7. Long-memory AR", "### Shrinkage weights", "### Synthetic test split",
                    "### Cost of the long-memory AR",
                    "## 8. Calibrated forecast intervals (split conformal)",
                    "## 9. Predictability", "### Drawn sea of each test record",
                    "## 10. Measured (noisy) motion", "Cost of `sine long`"):
        assert heading in text
    assert all(f"- {s}" in text for s in verdicts(res))
    assert "records: sums of sines, conditions low, moderate, realizations 0, 3, 430 s at 4 Hz" \
        in text
    assert "`deck_z` is a made-up deck point." in text
    assert "BLAS threads during the measurement: " in text
    assert "skipped" not in text.lower()
    figs = sorted(p.name for p in (out / "predictor").iterdir())
    assert figs == ["calibration_reliability.png", "fig10_fit_rmse_vs_sines.png",
                    "fig11_pred_rmse_vs_interval.png",
                    "fig12_13_timing.png", "hakusan_skill.png", "longmem_skill.png",
                    "skill_vs_lead.png"]
    assert res["skill"]["n_windows"][("heave", "AR")] == 2  # one window per record
    assert res["hakusan"]["n_windows"][("roll", "AR")] == 37  # (300 - 100 - 20) / 5 + 1


@pytest.mark.slow
def test_measurements_are_reproducible_and_skipped_sections_say_why(tiny_run):
    a, _ = tiny_run
    b = measure(_tiny_series(), TINY, hakusan=None, hakusan_skipped="no file here",
                progress=False)
    for key in a["skill"]["skill"]:
        np.testing.assert_array_equal(a["skill"]["skill"][key], b["skill"]["skill"][key])
    for key, s in a["longmem"]["test"]["skill"].items():
        np.testing.assert_array_equal(s, b["longmem"]["test"]["skill"][key])
        np.testing.assert_array_equal(a["longmem"]["test"]["boot"][key],
                                      b["longmem"]["test"]["boot"][key])
    assert a["longmem"]["test"]["weights"] == b["longmem"]["test"]["weights"]
    assert b["longmem"]["hakusan"] == {"skipped": "no file here"}
    assert a["table1"]["rows"] == b["table1"]["rows"]
    assert b["hakusan"] == {"skipped": "no file here"}
    assert "Skipped: no file here" in render(b)
    assert "- HAKUSAN section skipped: no file here" in render(b)
    with pytest.raises(ValueError, match="HAKUSAN benchmark series: record hakusan lacks the "
                                         "series pitch displacement"):
        measure(_tiny_series(), TINY, hakusan=_tiny_measured()[:1], progress=False)
    two = _tiny_measured() + [dataclasses.replace(s, realization=1) for s in _tiny_measured()]
    with pytest.raises(ValueError, match="must come from one record, got 2"):
        measure(_tiny_series(), TINY, hakusan=two, progress=False)


def test_missing_series_fail_before_any_measurement():
    series = [s for s in _tiny_series() if s.channel != "yaw"]
    with pytest.raises(ValueError, match="lacks the series yaw displacement, yaw acceleration"):
        measure(series, TINY, progress=False)


def test_output_dir_is_checked_first(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ValueError, match="exists and is not a directory"):
        check_output_dir(blocker)
    with pytest.raises(ValueError, match="exists and is not a directory"):
        run([], output_dir=blocker)  # before the (empty) input is even looked at


# ------------------------------------------------------------------------------- imports
def test_imports_without_matplotlib():
    code = textwrap.dedent("""
        import sys

        class Block:
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] == "matplotlib":
                    raise ModuleNotFoundError(f"blocked: {name}")
                return None

        sys.meta_path.insert(0, Block())
        import predictor, predictor.benchmark, predictor.benchmark.plots
        assert "matplotlib" not in sys.modules
        assert not {"deck_env", "gymnasium", "tqdm"} & set(sys.modules), sorted(sys.modules)
        try:
            predictor.benchmark.plots.plot_fig10({}, None)
        except ModuleNotFoundError as exc:
            assert "blocked: matplotlib" in str(exc)
        else:
            raise AssertionError("matplotlib was not blocked")
        print("ok")
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "ok"


# ------------------------------------------------------------------------------- section 7
@pytest.mark.slow
def test_section7_fits_on_train_scores_on_test_and_reports_weights(tiny_run):
    res, out = tiny_run
    lm = res["longmem"]
    test, hk = lm["test"], lm["hakusan"]
    assert test["fit_records"] == ["low r0"] and test["records"] == ["moderate r3"]
    assert hk["fit_records"] == ["hakusan first half"]
    assert hk["records"] == ["hakusan second half"]
    for part in (test, hk):
        for (ch, base), w in part["weights"].items():
            assert len(w) == len(SHRINK_LEADS) and all(0.0 <= x <= 1.0 for x in w)
            raw = part["raw_weights"][(ch, base)]
            np.testing.assert_allclose(w, np.clip(raw, 0, 1))
        for ch in part["channels"]:
            assert set(lm["methods"]) <= {n for c, n in part["skill"] if c == ch}
            assert part["boot"][(ch, "AR")].shape == (lm["n_boot"], len(SKILL_LEADS))
    # each on its own history (the AR's capped at half the shortest record, 430 s)
    assert test["windows"] == {"sine fast": 50.0, "sine long": 150.0, "AR, 50 s window": 50.0,
                               "AR": 215.0}
    assert hk["windows"]["AR"] == 75.0  # a quarter of the 300 s measured record
    # 10 s of origins every 0.5 s (2 samples at 4 Hz)
    assert test["n_origins"] == {ch: 21 for ch in SKILL_CHANNELS}
    assert hk["n_origins"] == {"roll": 130, "pitch": 130}  # from 150 s to 279 s
    text = (out / "predictor.md").read_text()
    assert "| low r0 | heave | AR |" in text
    assert any(t.startswith("no shrunk predictor worse than the 50 s window mean") for t, _, _
               in targets(res))
    assert set(lm["timing"]) == set(SKILL_CHANNELS)
    sl = lm["sine_long_timing"]
    assert set(sl) == set(SKILL_CHANNELS)
    # a full fit every 5 s: one per ten 0.5 s updates, plus the start-up
    assert all(v["full_fits"] >= 1 + v["n"] // 10 for v in sl.values())
    assert "| heave | 150 |" in text.split("Cost of `sine long`")[1]


def test_section7_is_skipped_without_test_records():
    series = [dataclasses.replace(s, realization=0) if s.condition == "moderate" else s
              for s in _tiny_series() if s.realization != 5]
    series = [s for s in series if s.condition == "low"] + [
        dataclasses.replace(s, condition="high") for s in series if s.condition == "moderate"]
    res = measure(series, TINY, hakusan=None, hakusan_skipped="none", progress=False)
    assert "no test records" in res["longmem"]["test"]["skipped"]
    assert "Skipped: the series hold no test records" in render(res)


def test_pooled_block_skill_and_its_bootstrap():
    rng = np.random.default_rng(0)
    ref = rng.uniform(1, 2, (30, 3))
    sums = 0.25 * ref  # RMSE half the reference's in every block: skill 0.5 exactly
    point, boot = pooled_block_skill(sums, ref, n_boot=50)
    np.testing.assert_allclose(point, 0.5)
    np.testing.assert_allclose(boot, 0.5)
    noisy = ref * rng.uniform(0.1, 0.4, ref.shape)
    point, boot = pooled_block_skill(noisy, ref, n_boot=200, seed=3)
    lo, hi = interval(boot)
    assert np.all(lo < point) and np.all(point < hi)
    _, again = pooled_block_skill(noisy, ref, n_boot=200, seed=3)
    np.testing.assert_array_equal(boot, again)


def _part(skills, boots, channels=("heave",)):
    return {"channels": list(channels), "skill": skills, "boot": boots}


def test_section7_verdicts_call_ties_and_losses_from_the_intervals():
    leads = np.asarray(SKILL_LEADS)
    n = leads.size
    rng = np.random.default_rng(1)

    def boot(center, spread):
        return center + spread * rng.standard_normal((400, n))

    skills = {("heave", "AR"): np.full(n, 0.5), ("heave", "shrunk AR"): np.full(n, 0.49),
              ("heave", "sine fast"): np.full(n, -0.3), ("heave", BOUND): np.full(n, 0.8)}
    boots = {("heave", "AR"): boot(0.5, 0.05), ("heave", "shrunk AR"): boot(0.49, 0.05),
             ("heave", "sine fast"): boot(-0.3, 0.01), ("heave", BOUND): boot(0.8, 0.01)}
    lm = {"leads": leads, "methods": ["sine fast", "AR", "shrunk AR", BOUND],
          "test": _part(skills, boots), "hakusan": {"skipped": "x"}, "timing": {}}
    out = longmem_verdicts(lm)
    assert any(v.startswith("heave (test split), 1-4 s: tie between AR (+0.50) and shrunk AR")
               for v in out)
    loss = [v for v in out if v.startswith("heave (test split): worse than")][0]
    assert loss.startswith("heave (test split): worse than the 50 s window mean: sine fast at "
                           "1-20 s; AR at no lead; shrunk AR at no lead.")
    assert lead_ranges(np.array([1.0, 2.0, 3.0, 7.0, 9.0, 10.0])) == "1-3, 7, 9-10 s"
    frac = [v for v in out if "fraction of the bound" in v][0]
    assert "AR 0.62 / 0.62" in frac
    rows = longmem_targets(lm)
    assert rows[0][2] == "met" and "0 of 20" in rows[0][1]
    skills[("heave", "shrunk AR")] = np.full(n, -0.2)
    boots[("heave", "shrunk AR")] = boot(-0.2, 0.01)
    assert longmem_targets(lm)[0][2] == "NOT met"
    worse, tie = worse_than(boot(-0.01, 0.05)[:, :3], np.full(3, -0.01), leads[:3])
    assert worse.size == 0 and tie.tolist() == [1.0, 2.0, 3.0]


# ------------------------------------------------------------------------------- section 8
def test_budgets_ask_for_the_validation_records():
    from predictor.benchmark import FULL

    assert FULL.calibration_realizations == (5, 6)
    assert FULL.record_realizations == (0, 1, 2, 3, 4, 5, 6)
    assert QUICK.record_realizations == (0, 3, 5)


@pytest.mark.slow
def test_section8_calibrates_on_validation_and_scores_on_test(tiny_run):
    res, out = tiny_run
    cs = res["calibration"]
    test, hk = cs["test"], cs["hakusan"]
    assert test["calibration_records"] == ["moderate r5"] and test["records"] == ["moderate r3"]
    assert hk["calibration_records"] == ["hakusan first half"]
    # the validation record is kept out of sections 1-7
    assert res["data"]["realizations"] == [0, 3] and res["data"]["validation_realizations"] == [5]
    assert res["longmem"]["test"]["records"] == ["moderate r3"]
    for ch in SKILL_CHANNELS:
        assert {n for c, n in test["rows"] if c == ch} == set(cs["methods"])
        row = test["rows"][(ch, "AR")]
        assert row["n_calibration"] == 41 and row["n_origins"] == 41  # 20 s every 0.5 s
        for c in cs["coverages"]:
            rate = np.asarray(row["coverage"][c]["rate"])
            assert rate.shape == (len(cs["leads"]),) and np.all((rate >= 0) & (rate <= 1))
            assert np.all(np.asarray(row["coverage"][c]["width"]) >= 0)
        w = [np.asarray(row["coverage"][c]["width"]) for c in cs["coverages"]]
        assert all(np.all(a <= b + 1e-12) for a, b in zip(w, w[1:], strict=False))
        assert np.all(np.asarray(row["crps"]) >= 0)
    assert test["windows"] == {"sine fast": 50.0, "AR": 215.0}  # section 7's windows
    text = (out / "predictor.md").read_text()
    assert "### Synthetic test split" in text and "calibrated on moderate r5" in text
    assert sum(t.startswith("90 % interval coverage within 87 %-93 %") for t, _, _
               in targets(res)) == 2
    assert "validation realizations 5 (section 8's calibration only)" in text


def test_section8_is_skipped_without_validation_records():
    series = [s for s in _tiny_series() if s.realization != 5]
    res = measure(series, TINY, hakusan=None, hakusan_skipped="none", progress=False)
    assert "no validation records" in res["calibration"]["test"]["skipped"]
    assert res["calibration"]["hakusan"] == {"skipped": "none"}
    assert "Skipped: the series hold no validation records" in render(res)
    only_val = [s for s in _tiny_series() if s.realization == 5]
    with pytest.raises(ValueError, match="every synthetic record given is a calibration"):
        measure(only_val, TINY, progress=False)


def _cal_row(rate, n_eff=100.0, n=400):
    rate = np.asarray(rate, dtype=float)
    from predictor._lib.intervals import wilson_interval

    lo, hi = zip(*[wilson_interval(int(round(r * n_eff)), int(n_eff)) for r in rate],
                 strict=True)
    cov = {"rate": rate, "low": np.array(lo), "high": np.array(hi),
           "n_eff": np.full(rate.size, n_eff), "width": np.ones(rate.size),
           "score": np.ones(rate.size)}
    return {"coverage": {0.9: cov}, "crps": np.ones(rate.size), "n_origins": n,
            "miss_run": 1.5}


def test_section8_targets_and_reasons_come_from_the_numbers():
    from predictor.benchmark.verdicts import (
        calibration_reason,
        calibration_targets,
        calibration_verdicts,
        chance_outside,
    )

    leads = np.arange(1.0, 4.0)
    good, low = _cal_row([0.9, 0.91, 0.89]), _cal_row([0.9, 0.80, 0.70], n_eff=2000)
    part = {"channels": ["heave", "roll"], "rows": {
        ("heave", "sine fast"): good, ("roll", "sine fast"): good,
        ("heave", "AR"): good, ("roll", "AR"): low},
        "spread_ratio": {("heave", "sine fast"): 1.0, ("roll", "sine fast"): 1.0,
                         ("heave", "AR"): 1.0, ("roll", "AR"): 1.3}}
    cs = {"leads": leads, "methods": ["sine fast", "AR"], "run_lead_s": 10.0, "test": part,
          "hakusan": {"skipped": "x"}}
    rows = calibration_targets(cs)
    assert [r[2] for r in rows] == ["met", "NOT met"]
    assert rows[1][1] == ("70.0 %-91.0 % over 2 channels x 3 leads; outside at 2 of 6 points "
                          "(roll 2-3 s)")
    assert calibration_reason(good, 1.0, 0.87, 0.93) == "on target"
    assert calibration_reason(low, 1.3, 0.87, 0.93).startswith(
        "the scored seas' median window spread is 1.30x")
    assert calibration_reason(low, 1.0, 0.87, 0.93).startswith("beyond sampling error")
    near = _cal_row([0.9, 0.85, 0.9], n_eff=30)
    assert calibration_reason(near, 1.0, 0.87, 0.93).startswith("within sampling error")
    out = calibration_verdicts(cs)
    assert any(v.startswith("roll (test split) AR: 90 % coverage 70.0 %-90.0 % over leads 1-3 s, "
                            "below 87 % at 2-3 s; reason: the scored seas'") for v in out)
    assert any(v.startswith("heave (test split) sine fast: 90 % coverage 89.0 %-91.0 % over "
                            "leads 1-3 s, inside 87 %-93 % at every lead") for v in out)
    # sd of a 90 % coverage from 100 independent origins: 3 points -> outside +-3 with p 0.317
    assert chance_outside(100, 0.9, 0.87, 0.93) == pytest.approx(0.3173, abs=1e-3)
    assert any("probability 0.32" in v for v in out)
