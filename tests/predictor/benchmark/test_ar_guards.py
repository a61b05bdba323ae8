"""Section 7's AR step and trend rows (``predictor.benchmark.ar_guards``) and their targets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from predictor import ARPredictor
from predictor.benchmark import QUICK, SKILL_CHANNELS, SKILL_LEADS, BenchmarkSeries, SeriesSet
from predictor.benchmark.ar_guards import ar_guards_section, step_errors, trend_errors
from predictor.benchmark.report import section_ar_guards
from predictor.benchmark.settings import AR_STEP_AFTER_S, AR_STEP_SCORE_S, AR_TREND_SCORE_S
from predictor.benchmark.verdicts import ar_guard_targets

FS = 4.0


def _swell(n, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    y = sum(a * np.sin(2 * np.pi * t / p + rng.uniform(0, 6))
            for a, p in zip(rng.rayleigh(1, 6), rng.uniform(6, 14, 6), strict=True))
    return y + 0.05 * rng.standard_normal(n)


def _reference_run(y, window_s, until_s, leads=SKILL_LEADS):
    """An independent real-time loop: fit on the first window, update every 0.5 s (2 samples),
    forecast at ``leads`` after each update; ``(origin, forecasts)`` pairs."""
    end = int(window_s * FS)
    p = ARPredictor().fit(y[:end], FS)
    out = [(end - 1, p.predict(leads))]
    while end + 2 - 1 <= int(until_s * FS):
        p.update(y[end : end + 2])
        end += 2
        out.append((end - 1, p.predict(leads)))
    return out


def test_step_errors_are_the_rms_error_after_the_step_in_pre_step_std():
    window_s = 120.0
    y = _swell(int((window_s + 100) * FS), seed=1)
    got = step_errors(y, FS, window_s, -2.0)
    i_step = int((window_s + AR_STEP_AFTER_S) * FS)
    sig = np.std(y[:i_step])
    ys = y - 2.0 * sig * (np.arange(y.size) >= i_step)
    leads = (np.asarray(SKILL_LEADS) * FS).astype(int)
    errs = [f - ys[o + leads] for o, f in _reference_run(ys, window_s, window_s + AR_STEP_AFTER_S
                                                        + AR_STEP_SCORE_S) if o >= i_step]
    assert len(errs) == int(AR_STEP_SCORE_S * 2)  # origins from the step on, 0.5 s apart
    np.testing.assert_allclose(got, np.sqrt(np.mean(np.array(errs) ** 2, axis=0)) / sig,
                               rtol=1e-12)
    assert np.all(got < 3.0)  # the guards hold the error down (a 2-std step)


def test_trend_errors_add_one_std_per_100_s_and_score_at_10_s():
    window_s = 120.0
    y = _swell(int((window_s + AR_TREND_SCORE_S + 25) * FS), seed=2)
    err, ref = trend_errors(y, FS, window_s)
    end = int(round((window_s + AR_TREND_SCORE_S + SKILL_LEADS[-1]) * FS)) + 1
    yt = y + (np.std(y[:end]) / 100.0) * (np.arange(y.size) / FS)  # 1 std / 100 s
    run = _reference_run(yt, window_s, window_s + AR_TREND_SCORE_S, [10.0])
    k = int(10 * FS)
    np.testing.assert_allclose(err, [f[0] - yt[o + k] for o, f in run], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ref, [np.mean(yt[o - 199 : o + 1]) - yt[o + k] for o, _ in run],
                               rtol=0, atol=1e-12)
    e0, _ = trend_errors(y, FS, window_s, trend=False)
    assert not np.allclose(e0, err)


def _set(duration_s, realization=3, fs=1.0):
    n = int(duration_s * fs) + 1
    return SeriesSet([BenchmarkSeries(ch, _swell(n, i), fs, "moderate", realization)
                      for i, ch in enumerate(SKILL_CHANNELS)])


def test_section_uses_the_test_records_and_caps_the_window():
    budget = dataclasses.replace(QUICK, ar_guard_series=1)
    out = ar_guards_section(_set(225.0), budget, progress=False)
    assert out["records"] == ["moderate r3"]
    assert out["window_s"] == 225.0 - 121.0 and out["default_window_s"] == 600.0
    for ch in SKILL_CHANNELS:
        st = out["step"][ch]
        assert set(st["by_run"]) == {("moderate r3", 2.0), ("moderate r3", -2.0)}
        np.testing.assert_array_equal(st["worst_per_lead"],
                                      np.max(list(st["by_run"].values()), axis=0))
        assert st["worst"] == st["worst_per_lead"].max()
        # one origin per sample at 1 Hz (0.5 s is under a sample), the fit window's last on
        assert out["trend"][ch]["n_origins"] == int(AR_TREND_SCORE_S) + 2
    assert "no test records" in ar_guards_section(_set(225.0, realization=0), budget,
                                                  False)["skipped"]
    assert "at least 100 s" in ar_guards_section(_set(200.0), budget, False)["skipped"]


def _guards(worst, trend_skill):
    leads = np.asarray(SKILL_LEADS)
    step = {ch: {"worst_per_lead": np.full(leads.size, w), "worst": w, "worst_lead": 3.0,
                 "worst_record": "moderate r3", "worst_size": -2.0, "by_run": {}}
            for ch, w in zip(("heave", "roll"), worst, strict=True)}
    trend = {ch: {"skill": s, "skill_no_trend": 0.4, "by_record": {"moderate r3": s},
                  "n_origins": 201} for ch, s in zip(("heave", "roll"), trend_skill,
                                                     strict=True)}
    return {"records": ["moderate r3"], "window_s": 600.0, "default_window_s": 600.0,
            "leads": leads, "step_std": 2.0, "step_at_s": 620.0, "step_score_s": 50.0,
            "trend_std_per_100s": 1.0, "trend_lead_s": 10.0, "trend_score_s": 100.0,
            "span_s": 121.0,
            "step": step, "trend": trend}


def test_targets_are_met_or_not_from_the_numbers():
    step, trend = ar_guard_targets(_guards((2.5, 2.99), (0.0, 0.3)))
    assert step[2] == "met" and "worst 2.99 std (roll, 3 s lead, step -2 std" in step[1]
    assert trend[2] == "met" and "lowest heave +0.00" in trend[1]  # at least 0: 0 counts
    step, trend = ar_guard_targets(_guards((3.0, 1.0), (0.2, -0.01)))
    assert step[2] == "NOT met" and "worst 3.00 std (heave" in step[1]  # under 3: strict
    assert trend[2] == "NOT met" and "lowest roll -0.01" in trend[1]
    rows = ar_guard_targets({"skipped": "too short"})
    assert [r[2] for r in rows] == ["not decided"] * 2 and "too short" in rows[0][1]


@pytest.mark.parametrize("worst", [2.0, 3.5])
def test_the_report_rows_show_the_measured_figures(worst):
    text = "\n".join(section_ar_guards(_guards((worst, 1.0), (0.1, 0.2))))
    assert f"| heave | {worst:.2f} / " in text
    assert ("| met |" if worst < 3 else "| NOT met |") in text
    assert "fitted once on a 600 s window, updated every 0.5 s) on the first 721 s" in text
