"""Section 8's intervals for each use and across seas (predictor.benchmark.calibration_use), and
their verdicts and targets (predictor.benchmark.verdicts)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from predictor import ConformalPredictor, SineSummationPredictor
from predictor.benchmark.calibration_use import (
    adaptive_run,
    fresh_rows,
    shift_section,
    use_warning,
)
from predictor.benchmark.report import section_calibration
from predictor.benchmark.series import BenchmarkSeries, SeriesSet
from predictor.benchmark.settings import QUICK, calibration_set
from predictor.benchmark.verdicts import (
    coverage_outside,
    shift_targets,
    shift_verdicts,
    use_targets,
    use_verdicts,
)
from predictor.conformal import calibration_from_residuals, collect_residuals

FS = 2.0
W = 50.0  # window [s]
LEADS = (1.0, 3.0, 6.0)


def _series(seed: int, duration_s: float, noise: float) -> np.ndarray:
    """Two sinusoids plus white noise of std ``noise`` at FS."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration_s * FS) + 1) / FS
    return (np.sin(2 * np.pi * 0.1 * t + rng.uniform(0, 6))
            + 0.5 * np.sin(2 * np.pi * 0.17 * t + rng.uniform(0, 6))
            + noise * rng.standard_normal(t.size))


def _direct_fresh_rate(cal, y, step_s):
    """90 % coverage per lead of ``cal``'s intervals around a fresh ConformalPredictor fit at
    every origin ``step_s`` apart (the public API, one new predictor per window)."""
    n, step, lag = int(W * FS), int(step_s * FS), int(LEADS[-1] * FS)
    hits = []
    for o in range(n - 1, y.size - 1 - lag + 1, step):
        cp = ConformalPredictor(SineSummationPredictor(), window_s=W, calibration=cal)
        cp.fit(y[o - n + 1 : o + 1], FS)
        lo, hi = cp.predict_interval(LEADS, 0.9)
        truth = y[o + (np.asarray(LEADS) * FS).astype(int)]
        hits.append((truth >= lo) & (truth <= hi))
    return np.mean(hits, axis=0)


# ------------------------------------------------------------------------------- uses
def test_fresh_rows_calibrate_fresh_and_score_fresh_fits():
    calib, test = _series(1, 150.0, 0.1), _series(2, 150.0, 0.1)
    base = SineSummationPredictor
    realtime = ConformalPredictor(base(), window_s=W).calibrate(
        [calib], FS, LEADS, step_s=0.5).calibration_
    rows = fresh_rows(base, W, [(calib, FS)], [(test, FS, None)], realtime, step_s=5.0,
                      leads=LEADS)
    fresh, bad = rows["fresh"], rows["real-time on fresh"]
    assert (fresh["calibration_use"], fresh["scored_use"]) == ("fresh", "fresh")
    assert (bad["calibration_use"], bad["scored_use"]) == ("realtime", "fresh")
    assert fresh["scored_step_s"] == 5.0 and bad["calibration_step_s"] == 0.5
    # origins every 5 s from the first full window (49.5 s) to 144 s: 19 fresh fits, scored
    # and calibrated alike
    assert fresh["n_origins"] == bad["n_origins"] == fresh["n_calibration"] == 19
    assert bad["n_calibration"] == realtime.n_residuals == 190  # every 0.5 s from 49.5 s
    # the same numbers as fresh ConformalPredictor fits holding each calibration
    cal_fresh = ConformalPredictor(base(), window_s=W).calibrate(
        [calib], FS, LEADS, step_s=5.0, use="fresh").calibration_
    np.testing.assert_allclose(fresh["coverage"][0.9]["rate"],
                               _direct_fresh_rate(cal_fresh, test, 5.0))
    np.testing.assert_allclose(bad["coverage"][0.9]["rate"],
                               _direct_fresh_rate(realtime, test, 5.0))
    # ... and the two calibrations give different intervals on these fits
    assert not np.allclose(fresh["coverage"][0.9]["width"], bad["coverage"][0.9]["width"])


def test_use_warning_reports_fresh_fits_on_a_realtime_calibration_only():
    y = _series(3, 80.0, 0.1)
    base = SineSummationPredictor
    realtime = ConformalPredictor(base(), window_s=W).calibrate(
        [y], FS, LEADS, step_s=0.5).calibration_
    fresh = ConformalPredictor(base(), window_s=W).calibrate(
        [y], FS, LEADS, step_s=2.0, use="fresh").calibration_
    msg = use_warning(base, W, realtime, y, FS)
    assert msg.startswith("ConformalPredictor: this predictor was fitted afresh")
    assert "use='fresh'" in msg
    assert use_warning(base, W, fresh, y, FS) == ""  # fresh fits are that calibration's use
    with pytest.raises(ValueError, match="use_warning needs 101 samples"):
        use_warning(base, W, realtime, y[:100], FS)


# ------------------------------------------------------------------------------- adaptive
def test_adaptive_run_widens_intervals_on_a_rougher_sea():
    # calibrated where the forecast is nearly exact, used where white noise dominates: the
    # split-conformal intervals miss most of the time, the adaptive ones learn a wider factor
    calm, rough = _series(4, 100.0, 0.02), _series(5, 150.0, 1.5)
    base = SineSummationPredictor
    cal = ConformalPredictor(base(), window_s=W).calibrate(
        [calm], FS, LEADS, step_s=0.5).calibration_
    got = adaptive_run(base, W, cal, [(rough, FS, None)], adapt_rate=0.2)
    split, adaptive = (np.asarray(got[m]["coverage"][0.9]["rate"]) for m in ("split",
                                                                            "adaptive"))
    assert got["split"]["n_origins"] == got["adaptive"]["n_origins"] == 190  # 49.5-144 s
    assert np.all(split < 0.5)
    assert np.all(adaptive > split + 0.2)
    assert np.all(np.asarray(got["adaptive"]["factor"]) > 2.0)
    assert np.all(np.asarray(got["adaptive"]["coverage"][0.9]["width"])
                  > 2 * np.asarray(got["split"]["coverage"][0.9]["width"]))
    # the split row is the calibration's interval around the same real-time forecasts
    rs = collect_residuals(base(), [rough], FS, LEADS, window_s=W, step_s=0.5)
    hw = cal.halfwidth(LEADS, 0.9)[None, :] * np.maximum(rs.spreads, cal.min_spread)[:, None]
    np.testing.assert_allclose(split, np.mean(np.abs(rs.residuals) <= hw, axis=0))
    # max_duration_s keeps that many seconds of origins
    short = adaptive_run(base, W, cal, [(rough, FS, None)], adapt_rate=0.2, max_duration_s=20.0)
    assert short["adaptive"]["n_origins"] == 41


def _records(conditions, fs=FS, duration_s=100.0):
    out = []
    for k, (cond, r) in enumerate(conditions):
        noise = 0.05 if cond == "low" else 1.0
        out.append(BenchmarkSeries("heave", _series(10 + k, duration_s, noise), fs, cond, r))
    return SeriesSet(out)


def test_shift_section_calibrates_on_one_condition_and_scores_another():
    budget = dataclasses.replace(QUICK, calibration_realizations=(5,), test_realizations=(3,),
                                 calibration_shift_duration_s=10.0)
    data = _records((("low", 3), ("high", 3)))
    validation = _records((("low", 5), ("high", 5)))
    windows = {"sine fast": W, "AR": W}
    realtime = {}
    for base, (factory, _) in calibration_set().items():
        rc = collect_residuals(factory(), [validation.get(r, "heave") for r in
                                           validation.records], FS, window_s=W,
                               lead_times_s=[float(x) for x in range(1, 16)], step_s=0.5)
        realtime[("heave", base)] = (rc, calibration_from_residuals(rc))
    part = {"channels": ["heave"], "windows": windows}
    sh = shift_section(data, validation, budget, False, part, realtime)
    assert [p["label"] for p in sh["parts"]] == ["low -> high", "high -> low"]
    assert sh["not_measured"] == ["synthetic -> HAKUSAN: no HAKUSAN series were given"]
    low_high = sh["parts"][0]
    assert low_high["calibrated_on"] == "low r5 (validation)"
    assert low_high["used_on"] == "high r3 (test)"
    per_series = realtime[("heave", "AR")][0].n_origins // 2
    for base in calibration_set():
        row = low_high["rows"][("heave", base, "adaptive")]
        assert row["n_calibration"] == per_series  # the low record's residuals only
        assert row["n_origins"] == 21  # 10 s of origins every 0.5 s
    # calibrated on the calm sea, the split intervals under-cover the rough one
    assert np.mean(low_high["rows"][("heave", "AR", "split")]["coverage"][0.9]["rate"]) < 0.6
    one = shift_section(_records((("low", 3),)), _records((("low", 5),)), budget, False, part,
                        realtime)
    assert one["parts"] == []
    assert one["not_measured"][0] == ("low -> high: needs validation records of low and test "
                                      "records of high; these records hold low only")
    skipped = shift_section(data, validation, budget, False, {"skipped": "no records"}, {})
    assert skipped["not_measured"] == ["synthetic seas and HAKUSAN: no records"]


def test_shift_section_uses_the_synthetic_calibration_on_hakusan_at_its_rate():
    budget = dataclasses.replace(QUICK, calibration_realizations=(5,), test_realizations=(3,),
                                 calibration_shift_duration_s=40.0)
    validation = _records((("low", 5),), duration_s=120.0)
    measured = SeriesSet([BenchmarkSeries("heave", _series(20, 199.0, 0.3) * 4.0, 1.0,
                                          "hakusan", None)])
    part = {"channels": ["heave"], "windows": {"sine fast": W, "AR": W}}
    hk = {"channels": ["heave"], "windows": {"sine fast": W, "AR": 40.0}}
    rc = collect_residuals(SineSummationPredictor(), [validation.get(("low", 5), "heave")], FS,
                           [float(x) for x in range(1, 16)], window_s=W, step_s=0.5)
    realtime = {("heave", "sine fast"): (rc, calibration_from_residuals(rc))}
    sh = shift_section(_records((("low", 3),)), validation, budget, False, part, realtime,
                       measured, hk)
    (got,) = sh["parts"]
    assert got["label"] == "synthetic -> HAKUSAN"
    assert got["calibrated_on"] == "low r5 (validation, sampled at 1 Hz)"
    assert got["used_on"] == "hakusan second half"
    assert got["windows"] == hk["windows"]  # HAKUSAN's windows (section 8's HAKUSAN part)
    for base in hk["windows"]:
        row = got["rows"][("heave", base, "split")]
        # calibrated at 1 Hz, one origin a second: 40 s of the (120 - window - 15) s there are
        assert row["n_calibration"] == 41
        # scored from the second half (sample 100) to 199 - 15: 85 origins, 40 s of them
        assert row["n_origins"] == 41
    # a rate that is not a whole multiple of HAKUSAN's is said, not dropped
    odd = SeriesSet([BenchmarkSeries("heave", _series(21, 199.0, 0.3), 0.75, "hakusan", None)])
    sh = shift_section(_records((("low", 3),)), validation, budget, False, part, realtime, odd,
                       hk)
    assert sh["parts"] == []
    assert sh["not_measured"][-1].startswith("synthetic -> HAKUSAN: cannot sample a 2 Hz series "
                                             "at 0.75 Hz")


# ------------------------------------------------------------------------------- verdicts
LEADS3 = np.array([1.0, 2.0, 3.0])


def _row(rate, n=400):
    rate = np.asarray(rate, dtype=float)
    return {"coverage": {0.9: {"rate": rate, "low": rate - 0.02, "high": rate + 0.02,
                               "n_eff": np.full(rate.size, 100.0),
                               "width": np.ones(rate.size), "score": np.ones(rate.size)}},
            "n_origins": n, "n_calibration": 2 * n}


def _uses(fresh_roll, warning="ConformalPredictor: this predictor was fitted afresh"):
    good = _row([0.9, 0.91, 0.89])
    rows = {}
    for ch in ("heave", "roll"):
        for base in ("sine fast", "AR"):
            rows[(ch, base, "real-time")] = good
            rows[(ch, base, "fresh")] = _row(fresh_roll) if (ch, base) == ("roll", "AR") \
                else good
            rows[(ch, base, "real-time on fresh")] = _row([0.80, 0.82, 0.84])
    return {"leads": LEADS3, "uses": {
        "channels": ["heave", "roll"], "realtime_step_s": 0.5, "fresh_step_s": 5.0,
        "duration_s": 900.0,
        "rows": rows, "warnings": {"sine fast": warning, "AR": ""}}}


def test_use_targets_judge_each_supported_use_at_every_lead():
    rows = use_targets(_uses([0.9, 0.86, 0.95]))
    assert [r[2] for r in rows] == ["met", "NOT met"]
    assert rows[0][0].startswith("90 % coverage 87 %-93 % at every lead 1-3 s for each "
                                 "supported use (real-time (updated every 0.5 s), fresh fits "
                                 "(5 s apart)")
    assert rows[0][0].endswith("test split, sine fast")
    assert rows[1][1] == ("real-time 89.0 %-91.0 %; fresh 86.0 %-95.0 % over 2 channels x 3 "
                          "leads each; outside at 2 of 12 points (fresh: roll 2-3 s)")
    # the mismatched row (80-84 %) is not a supported use: it does not fail the target
    assert use_targets(_uses([0.9, 0.9, 0.9]))[1][2] == "met"
    assert use_targets({"leads": LEADS3, "uses": {"skipped": "x"}}) == []
    assert use_targets({"leads": LEADS3}) == []


def test_use_verdicts_name_the_mismatch_and_the_warning():
    out = use_verdicts(_uses([0.9, 0.86, 0.95]))
    assert ("AR, fresh fits (5 s apart), calibrated the same way (test split): 90 % coverage "
            "86.0 %-95.0 % over 2 channels x 3 leads; outside 87 %-93 % at 2 of 6 points "
            "(roll 2-3 s).") in out
    assert ("sine fast, real-time (updated every 0.5 s), calibrated the same way (test split): "
            "90 % coverage 89.0 %-91.0 % over 2 channels x 3 leads; inside 87 %-93 % at every "
            "point.") in out
    bad = [v for v in out if "a real-time calibration used on fresh fits" in v]
    assert bad[0].startswith("sine fast: a real-time calibration used on fresh fits covers "
                             "80.0 %-84.0 % (outside 87 %-93 % at 6 of 6 points")
    assert bad[0].endswith('warns (CalibrationUseWarning): "ConformalPredictor: this predictor '
                           'was fitted afresh".')
    assert bad[1].endswith("the predictor gave NO warning.")


def _shifts(adaptive_high, not_measured=()):
    def part(label, adaptive):
        rows = {}
        for base in ("sine fast", "AR"):
            rows[("deck_z", base, "split")] = _row([0.5, 0.6, 0.7])
            rows[("deck_z", base, "adaptive")] = {**_row(adaptive), "factor": np.ones(3)}
        return {"label": label, "calibrated_on": "low r5 (validation)", "used_on": "x",
                "channels": ["deck_z"], "rows": rows}

    return {"leads": LEADS3, "shifts": {
        "adapt_rate": 0.01, "duration_s": 900.0, "not_measured": list(not_measured),
        "parts": [part("low -> high", [0.86, 0.9, 0.94]),
                  part("high -> low", adaptive_high)]}}


def test_shift_targets_judge_the_adaptive_intervals_at_every_lead():
    rows = shift_targets(_shifts([0.9, 0.9, 0.9]))
    assert [r[2] for r in rows] == ["met", "met"]
    assert rows[0][0] == ("adaptive intervals (adapt_rate 0.01) 85 %-95 % 90 % coverage at every "
                          "lead 1-3 s when calibrated on one condition and used on another "
                          "(low -> high, high -> low), sine fast")
    rows = shift_targets(_shifts([0.84, 0.9, 0.96], ["synthetic -> HAKUSAN: no file"]))
    assert rows[1][2] == "NOT met"
    assert rows[1][1] == ("adaptive 84.0 %-96.0 % (split conformal 50.0 %-70.0 %, outside at 6 "
                          "of 6) over 2 (shift, channel) pairs x 3 leads; outside at 2 of 6 "
                          "points (high -> low deck_z 1, 3 s); not measured: synthetic -> "
                          "HAKUSAN: no file")
    empty = {"leads": LEADS3, "shifts": {"adapt_rate": 0.01, "duration_s": None, "parts": [],
                                         "not_measured": ["low -> high: none"]}}
    assert shift_targets(empty) == [] and shift_verdicts(empty) == []


def test_shift_verdicts_compare_split_and_adaptive():
    out = shift_verdicts(_shifts([0.9, 0.9, 0.9]))
    assert out[0] == ("low -> high (sine fast, calibrated on low r5 (validation)): split "
                      "conformal 90 % coverage 50.0 %-70.0 %, outside 85 %-95 % at 3 of 3 points "
                      "(deck_z 1-3 s); adaptive (adapt_rate 0.01) 90 % coverage 86.0 %-94.0 %, "
                      "inside 85 %-95 % at every point; adaptive intervals 1.00x as wide as the "
                      "split ones (mean over channels and leads).")
    assert len(out) == 4


def test_coverage_outside_counts_and_names_the_leads():
    leads = np.arange(1.0, 6.0)
    got = coverage_outside({"heave": [0.9, 0.8, 0.8, 0.9, 0.99], "roll": [0.9] * 5}, leads,
                           0.87, 0.93)
    assert got == (3, 10, "heave 2-3, 5 s")
    assert coverage_outside({"roll": [0.87, 0.93]}, leads[:2], 0.87, 0.93) == (0, 2, "")


# ------------------------------------------------------------------------------- report
def test_section_calibration_renders_the_use_and_shift_tables():
    cs = {**_uses([0.9, 0.86, 0.95]), **_shifts([0.9, 0.9, 0.9], ["synthetic -> HAKUSAN: x"]),
          "test": {"skipped": "a"}, "hakusan": {"skipped": "b"}, "step_s": 0.5,
          "methods": ["sine fast", "AR"], "env_window_s": 50.0, "crps_levels": 50}
    text = "\n".join(section_calibration({"calibration": cs}, "fig"))
    assert "### Coverage for each use (test split)" in text
    assert "| roll | AR | fresh | 90 [88, 92] | 86 [84, 88] | 95 [93, 97] | 400 (800) |" in text
    assert 'sine fast: "ConformalPredictor: this predictor was fitted afresh"; AR: nothing ' \
           "(NO warning)" in text
    assert "### Adaptive intervals across seas" in text
    assert ("| high -> low | deck_z | AR | adaptive | 90 [88, 92] | 90 [88, 92] | 90 [88, 92] | "
            "1.00 / 1.00 |") in text
    assert "| low -> high | deck_z | sine fast | split | 50 [48, 52] | 60 [58, 62] | " \
           "70 [68, 72] | 1 / 1 |" in text
    assert "Not measured: synthetic -> HAKUSAN: x." in text
    assert ("At most 900 s of origins per series (from an offset drawn with seed 0) (scored, "
            "and HAKUSAN's calibration on the synthetic records)") in text
    assert "at origins 5 s apart, calibration and scoring; at most 900 s of origins per " \
           "series" in text
