"""Section 9 (predictability): the protocol's pieces, the section on short made-up series, its
targets decided from constructed numbers, and its rendering."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from predictor._lib.blas import single_threaded_blas
from predictor.benchmark import QUICK, SKILL_CHANNELS, BenchmarkSeries, SeriesSet
from predictor.benchmark.longmem import pooled_block_skill
from predictor.benchmark.predictability import (
    group_skill,
    main_protocol,
    measure_series,
    power_above,
    predictability_section,
    protocol_origins,
    sample_at,
)
from predictor.benchmark.report import section_predictability
from predictor.benchmark.settings import (
    PREDICTABILITY_AR_BAND,
    PREDICTABILITY_HAKUSAN_TOLERANCE,
    PREDICTABILITY_MIN_BANDWIDTH,
    PredictabilityProtocol,
)
from predictor.benchmark.verdicts import band_status, predictability_targets, tolerance_status

#: A short protocol for short series (the report's is 1 Hz, 500 s history, 10 s lead).
SHORT = PredictabilityProtocol(history_s=100.0, lead_s=10.0, reference_window_s=50.0,
                               memory_s=20.0, stride_s=10.0, measured_stride_s=5.0,
                               welch_segment_s=64.0)


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """Small least-squares fits: BLAS threads only add latency (``predictor._lib.blas``)."""
    with single_threaded_blas():
        yield


def _sine(n, fs, f0=0.125, phase=0.3):
    return np.sin(2 * np.pi * f0 * np.arange(n) / fs + phase)


def test_sampling_origins_and_power_above():
    y = np.arange(40.0)
    np.testing.assert_array_equal(sample_at(y, 20.0, 1.0), [0.0, 20.0])
    np.testing.assert_array_equal(sample_at(y, 1.0, 1.0), y)
    with pytest.raises(ValueError, match="not a whole number"):
        sample_at(y, 2.5, 1.0)
    with pytest.raises(ValueError, match="not a whole number"):
        sample_at(y, 0.5, 1.0)
    org = protocol_origins(300, SHORT, 5.0)
    assert org[0] == 99 and org[-1] <= 289 and np.all(np.diff(org) == 5)
    with pytest.raises(ValueError, match="too short"):
        protocol_origins(100, SHORT, 5.0)
    fs = 20.0
    t = np.arange(int(600 * fs)) / fs
    slow, fast = np.sin(2 * np.pi * 0.1 * t), 0.5 * np.sin(2 * np.pi * 2.0 * t)
    # the 2 Hz line carries 0.125 / (0.5 + 0.125) = 20 % of the variance
    assert power_above(slow + fast, fs, 0.5, 64.0, 0.5) == pytest.approx(0.2, abs=0.01)
    assert power_above(slow, fs, 0.5, 64.0, 0.5) < 1e-6


def test_measure_series_on_a_sine_and_on_white_noise():
    n, fs = 801, 2.0  # 400 s at 2 Hz, sampled at 1 Hz by the protocol
    sine = measure_series(_sine(n, fs), fs, SHORT, 5.0)
    noise = measure_series(np.random.default_rng(0).standard_normal(n), fs, SHORT, 5.0)
    assert sine["nu"] < 0.1 and noise["nu"] > 0.45  # a line against 1 / sqrt(3)
    assert sine["n_origins"] == protocol_origins(401, SHORT, 5.0).size
    assert sine["n_segments"] == (401 - 64) // 32 + 1
    for m in (sine, noise):
        assert set(m["sums"]) == {"best linear", "AR", "reference"}
        assert all(v.shape[1] == 1 for v in m["sums"].values())
    assert noise["sd"] == pytest.approx(1.0, rel=0.15)  # unit white noise, 401 samples
    s = group_skill([sine], seed=0, n_boot=50)
    assert s["sd"] == [sine["sd"]]
    assert s["skill"]["best linear"] > 0.999 and s["skill"]["AR"] > 0.99
    w = group_skill([noise], seed=0, n_boot=50)
    assert w["skill"]["best linear"] < 0.1 and w["skill"]["AR"] < 0.1
    # skill is 1 - MSE / MSE(reference), pooled
    ref, bl = noise["sums"]["reference"].sum(), noise["sums"]["best linear"].sum()
    assert w["skill"]["best linear"] == pytest.approx(1 - bl / ref)
    assert w["boot"]["AR"].shape == (50,) and w["n_blocks"] == noise["sums"]["AR"].shape[0]
    assert noise["aliased"] is not None and measure_series(
        np.random.default_rng(0).standard_normal(401), 1.0, SHORT, 5.0)["aliased"] is None


def _short_inputs():
    fs, n = 2.0, 601
    rng = np.random.default_rng(5)
    out = []
    for cond, realization in (("moderate", 3), ("high", 3), ("high", 4), ("low", 0)):
        sea = {"hs_m": {"moderate": 2.5, "high": 5.6, "low": 1.6}[cond] + 0.1 * realization,
               "tp_s": 9.0 + realization, "spreading_s_max": None}
        for ch in SKILL_CHANNELS:
            y = (_sine(n, fs, phase=realization) if ch == "heave"
                 else rng.standard_normal(n) if ch == "roll"
                 else _sine(n, fs, 0.1) + 0.3 * _sine(n, fs, 0.07, 1.0))
            out.append(BenchmarkSeries(ch, y, fs, cond, realization, parameters=sea))
    measured = [BenchmarkSeries(ch, _sine(301, 1.0, 0.09) + 0.2 * rng.standard_normal(301),
                                1.0, "hakusan") for ch in ("roll", "pitch")]
    return SeriesSet(out), SeriesSet(measured)


def test_section_on_short_series_has_its_structure_and_numbers():
    data, measured = _short_inputs()
    budget = dataclasses.replace(QUICK, test_realizations=(3, 4), predictability=SHORT)
    pr = predictability_section(data, budget, False, measured, None, None)
    syn = pr["synthetic"]
    assert list(syn) == ["moderate", "high"]  # condition order; realization 0 is not test
    assert syn["high"]["records"] == ["high r3", "high r4"]
    heave, roll = syn["high"]["rows"]["heave"], syn["high"]["rows"]["roll"]
    assert len(heave["nu"]) == 2 and max(heave["nu"]) < 0.1 and min(roll["nu"]) > 0.45
    assert heave["skill"]["best linear"] > 0.999 and roll["skill"]["best linear"] < 0.1
    assert heave["n_origins"] == 2 * protocol_origins(301, SHORT, SHORT.stride_s).size
    hk = pr["measured"]
    assert hk["records"] == ["hakusan"] and set(hk["rows"]) == {"roll", "pitch"}
    assert hk["rows"]["roll"]["n_origins"] == protocol_origins(301, SHORT, 5.0).size
    # the largest share above 0.5 Hz: the white-noise roll at 2 Hz has half its variance there
    assert pr["aliased"] == pytest.approx(0.5, abs=0.05)
    assert pr["parameters"]["high r4"] == {"hs_m": pytest.approx(6.0), "tp_s": 13.0,
                                           "spreading_s_max": None}
    assert "low r0" not in pr["parameters"]
    assert pr["main"] == {"skipped": "section 7 was not measured"}
    rows = predictability_targets(pr)
    assert rows[0][2] == "not decided"  # the main protocol needs section 7
    nu_rows = [r for r in rows if r[0].startswith("spectral bandwidth")]
    assert [r[2].split(" (")[0] for r in nu_rows] == ["NOT met", "NOT met"]  # heave is a line
    text = "\n".join(section_predictability({"predictability": pr}))
    assert "## 9. Predictability" in text and "| high r3, r4 | heave |" in text
    assert "| parameter | moderate r3 | high r3 | high r4 |" in text
    assert "| spreading_s_max | none | none | none |" in text
    # without HAKUSAN or test records each part says why
    pr2 = predictability_section(data, dataclasses.replace(budget, test_realizations=(9,)),
                                 False, None, "no file here", None)
    assert pr2["measured"] == {"skipped": "no file here"}
    assert "no test records" in pr2["synthetic"]["skipped"]
    text2 = "\n".join(section_predictability({"predictability": pr2}))
    assert "| synthetic | | skipped: the series hold no test records" in text2
    assert "| HAKUSAN | | skipped: no file here |" in text2
    assert {r[2] for r in predictability_targets(pr2)} == {"not decided"}
    short = dataclasses.replace(budget, predictability=dataclasses.replace(SHORT,
                                                                           history_s=500.0))
    pr3 = predictability_section(data, short, False, measured, None, None)
    assert "too short" in pr3["synthetic"]["skipped"] and "too short" in \
        pr3["measured"]["skipped"]


def test_main_protocol_pools_section7_records_per_condition():
    rng = np.random.default_rng(1)
    leads = np.arange(1.0, 21.0)

    def sums(scale):
        return {"AR": scale * rng.uniform(0.5, 1, (4, leads.size)),
                "reference": rng.uniform(1, 2, (4, leads.size))}

    rec = {("high r3", "deck_z"): sums(0.3), ("high r4", "deck_z"): sums(0.5),
           ("moderate r3", "deck_z"): sums(0.1)}
    lm = {"leads": leads, "hakusan": {"skipped": "none"},
          "test": {"channels": ["deck_z"], "windows": {"AR": 600.0}, "record_sums": rec}}
    out = main_protocol(lm, {"high": ["high r3", "high r4"], "moderate": ["moderate r3"]}, 10.0)
    a = np.concatenate([rec[("high r3", "deck_z")]["AR"], rec[("high r4", "deck_z")]["AR"]])
    r = np.concatenate([rec[("high r3", "deck_z")]["reference"],
                        rec[("high r4", "deck_z")]["reference"]])
    point, boot = pooled_block_skill(a, r)
    assert out["skill"][("high", "deck_z")] == pytest.approx(point[9])  # lead 10 s
    np.testing.assert_array_equal(out["boot"][("high", "deck_z")], boot[:, 9])
    assert out["window_s"] == 600.0 and out["records"]["high"] == ["high r3", "high r4"]
    assert main_protocol({"skipped": "no"}, {}, 10.0) == {"skipped": "no"}
    assert "no 30 s lead" in main_protocol(lm, {}, 30.0)["skipped"]


def test_band_and_tolerance_statuses():
    assert band_status(0.5, 0.3, 0.65) == "met"
    assert band_status(0.7, 0.3, 0.65) == "NOT met"
    assert band_status(0.5, 0.3, 0.65, (0.4, 0.6)) == "met"
    assert band_status(0.62, 0.3, 0.65, (0.58, 0.70)) \
        == "met (the 95 % interval crosses the band's edge)"
    assert band_status(0.7, 0.3, 0.65, (0.66, 0.75)) == "NOT met"
    assert band_status(0.7, 0.3, 0.65, (0.6, 0.75)).startswith("NOT met (the 95 %")
    assert tolerance_status({"low": 0.1, "high": -0.15}, 0.2) == "met"
    assert tolerance_status({"low": 0.5, "high": -0.3}, 0.2) \
        == "NOT met (beyond +-0.2 by 0.30 at low, 0.10 at high)"
    got = tolerance_status({"low": 0.25, "high": 0.1}, 0.2,
                           {"low": (0.1, 0.4), "high": (0.0, 0.15)})
    assert got == ("NOT met (beyond +-0.2 by 0.05 at low); within sampling error of +-0.2 at "
                   "low (the 95 % interval of the difference crosses it)")


def test_statuses_at_their_edges():
    lo, hi = PREDICTABILITY_AR_BAND
    # the band's edges are inside, for the value and for its interval
    assert band_status(lo, lo, hi) == band_status(hi, lo, hi) == "met"
    assert band_status(hi + 1e-9, lo, hi) == band_status(lo - 1e-9, lo, hi) == "NOT met"
    assert band_status(0.5, lo, hi, (lo, hi)) == "met"
    assert band_status(0.5, lo, hi, (lo - 1e-9, hi)) == (
        "met (the 95 % interval crosses the band's edge)")
    # outside: the interval agrees only when it lies wholly beyond an edge
    assert band_status(0.7, lo, hi, (hi + 1e-9, 0.8)) == "NOT met"
    assert band_status(0.7, lo, hi, (hi, 0.8)) == (
        "NOT met (the 95 % interval crosses the band's edge)")
    assert band_status(0.2, lo, hi, (0.1, lo - 1e-9)) == "NOT met"
    tol = PREDICTABILITY_HAKUSAN_TOLERANCE
    assert tolerance_status({"a": tol, "b": -tol}, tol) == "met"  # |diff| == tol is within
    assert tolerance_status({"a": 0.25, "b": -0.2}, 0.2) == (
        "NOT met (beyond +-0.2 by 0.05 at a)")
    assert tolerance_status({"a": 0.1}, 0.2, {"a": (-0.2, 0.2)}) == "met"
    assert tolerance_status({"a": 0.1}, 0.2, {"a": (-0.2, 0.2001)}) == (
        "met; within sampling error of +-0.2 at a (the 95 % interval of the difference "
        "crosses it)")
    assert tolerance_status({"a": 0.3}, 0.2, {"a": (0.2001, 0.4)}) == (
        "NOT met (beyond +-0.2 by 0.10 at a)")
    assert tolerance_status({"a": -0.3}, 0.2, {"a": (-0.4, -0.2)}).endswith(
        "within sampling error of +-0.2 at a (the 95 % interval of the difference crosses it)")


def test_bandwidth_target_at_its_threshold():
    thr = PREDICTABILITY_MIN_BANDWIDTH

    def pr(nu_r3, nu_r4):
        rows = {ch: {"nu": [nu_r3, nu_r4]} for ch in ("heave", "roll", "pitch", "deck_z")}
        rows["roll"]["nu"] = [0.0, 0.0]  # not one of the target's channels
        return {"protocol": PredictabilityProtocol(), "measured_channels": [],
                "synthetic": {"moderate": {"records": ["moderate r3", "moderate r4"],
                                           "rows": rows}},
                "measured": {"skipped": "no file"}, "main": {"skipped": "not measured"}}

    row = next(r for r in predictability_targets(pr(thr, 0.5)) if "bandwidth" in r[0])
    assert row[2] == "met"  # nu equal to the threshold is enough
    row = next(r for r in predictability_targets(pr(thr - 1e-3, 0.5)) if "bandwidth" in r[0])
    assert row[2] == ("NOT met (below at heave moderate r3 0.25, pitch moderate r3 0.25, "
                      "deck_z moderate r3 0.25)")


def _row(nu, best, ar, boot_width=0.05):
    return {"nu": nu, "skill": {"best linear": best, "AR": ar},
            "boot": {"best linear": np.linspace(best - boot_width, best + boot_width, 101),
                     "AR": np.linspace(ar - boot_width, ar + boot_width, 101)},
            "n_origins": 100, "n_blocks": 10}


def test_predictability_targets_decide_from_constructed_numbers():
    chans = ("heave", "roll", "pitch", "deck_z")

    def group(conds_nu, best):
        return {"records": ["x r3", "x r4"],
                "rows": {ch: _row([conds_nu, conds_nu + 0.1], best, 0.5) for ch in chans}}

    pr = {"protocol": PredictabilityProtocol(), "measured_channels": ["roll", "pitch"],
          "synthetic": {"moderate": group(0.3, 0.6), "high": group(0.2, 0.9)},
          "measured": {"records": ["hakusan"],
                       "rows": {ch: _row([0.4], 0.5, 0.5) for ch in ("roll", "pitch")}},
          "main": {"skill": {("moderate", "deck_z"): 0.45, ("high", "deck_z"): 0.7},
                   "boot": {("moderate", "deck_z"): np.linspace(0.4, 0.5, 101),
                            ("high", "deck_z"): np.linspace(0.66, 0.74, 101)}}}
    rows = predictability_targets(pr)
    assert len(rows) == 1 + 2 + 2
    target, measured, status = rows[0]
    assert "0.30-0.65" in target and status == "NOT met (high above the band)"
    # the 1 Hz figure alongside: MSE skill 0.5 is 1 - sqrt(0.5) as an RMSE skill
    assert "moderate +0.45 [+0.40, +0.50] (1 Hz protocol, 1 - MSE / MSE: +0.50, i.e. " \
        f"{1 - math.sqrt(0.5):+.2f} as 1 - RMSE / RMSE)" in measured
    assert rows[1][2] == "met" and "heave 0.30 / 0.40" in rows[1][1]
    assert rows[2][2].startswith("NOT met (below at heave x r3 0.20, pitch x r3 0.20")
    assert rows[3][2] == "NOT met (beyond +-0.2 by 0.20 at high)"
    assert "moderate +0.60 (difference +0.10" in rows[3][1]
    pr["main"]["skill"][("high", "deck_z")] = 0.6
    pr["main"]["boot"][("high", "deck_z")] = np.linspace(0.55, 0.68, 101)
    assert predictability_targets(pr)[0][2] \
        == "met (high its 95 % interval crosses the band's edge)"
    del pr["main"]["skill"][("high", "deck_z")]
    assert predictability_targets(pr)[0][2] == "met where measured"
    pr["measured"] = {"skipped": "no file"}
    assert predictability_targets(pr)[3][1:] == ("not measured: no file", "not decided")
