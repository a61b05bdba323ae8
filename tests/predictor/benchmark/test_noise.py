"""Section 10 (``predictor.benchmark.noise``): section 7's rows on measured (noisy) motion, scored
against the true and the measured future."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from predictor.benchmark import QUICK, SKILL_CHANNELS, SKILL_LEADS, BenchmarkSeries, SeriesSet
from predictor.benchmark.noise import measured_errors, noise_section
from predictor.benchmark.report import section_noise
from predictor.benchmark.settings import SHRINK_LEADS, SHRUNK_BASES, longmem_set
from predictor.benchmark.verdicts import noise_verdicts

FS = 4.0


def _swell(n, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return sum(a * np.sin(2 * np.pi * t / p + rng.uniform(0, 6))
               for a, p in zip(rng.rayleigh(1, 5), rng.uniform(6, 14, 5), strict=True))


def test_errors_are_against_the_true_and_the_measured_future():
    n = 400
    y_true = _swell(n, 0)
    y_meas = y_true + np.random.default_rng(1).normal(0.0, 0.5, n) + 0.3
    org = np.array([250, 252, 300])
    f = {"x": np.full((org.size, len(SKILL_LEADS)), 0.1)}
    e = measured_errors(f, y_true, y_meas, FS, org)
    k = (np.asarray(SKILL_LEADS) * FS).astype(int)
    fut_t, fut_m = y_true[org[:, None] + k], y_meas[org[:, None] + k]
    np.testing.assert_allclose(e["true"]["x"], 0.1 - fut_t, atol=1e-12)
    np.testing.assert_allclose(e["measured"]["x"], 0.1 - fut_m, atol=1e-12)
    m = np.array([np.mean(y_meas[o - 199 : o + 1]) for o in org])[:, None]  # measured 50 s
    np.testing.assert_allclose(e["true"]["reference"], m - fut_t, atol=1e-12)
    np.testing.assert_allclose(e["measured"]["reference"], m - fut_m, atol=1e-12)


def _sets(duration_s=140.0, bias=0.0, realization=3):
    n = int(duration_s * FS) + 1
    true = [BenchmarkSeries(ch, _swell(n, i), FS, "moderate", realization)
            for i, ch in enumerate(SKILL_CHANNELS)]
    meas = [dataclasses.replace(s, values=s.values + bias * np.std(s.values), source="made up")
            for s in true]
    return SeriesSet(true), SeriesSet(meas)


def _longmem():
    return {"test": {"windows": dict.fromkeys(longmem_set(), 50.0),
                     "weights": {(ch, b): (0.5,) * len(SHRINK_LEADS) for ch in SKILL_CHANNELS
                                 for b in SHRUNK_BASES}}}


BUDGET = dataclasses.replace(QUICK, noise_duration_s=15.0)


@pytest.fixture(scope="module")
def biased():
    true, meas = _sets(bias=1.0)
    return noise_section(meas, true, BUDGET, False, _longmem())


def test_a_constant_sensor_bias_costs_skill_against_the_truth_only(biased):
    """A bias shifts every forecast and the measured window's mean alike: against the measured
    future nothing changes (the noise-free run's skill), against the true one both miss by the
    bias."""
    nz = biased
    assert nz["records"] == ["moderate r3"] and nz["duration_s"] == 15.0
    assert nz["n_origins"] == dict.fromkeys(SKILL_CHANNELS, 31)
    true, _ = _sets()
    for ch in SKILL_CHANNELS:  # the bias is one standard deviation of each series
        assert nz["noise_rms"][("moderate r3", ch)] == pytest.approx(np.std(true.get(
            ("moderate", 3), ch)), rel=1e-9)
    assert set(longmem_set()) <= set(nz["methods"])
    assert "window mean, AR's history" not in nz["methods"]
    for ch in SKILL_CHANNELS:
        for n in ("AR", "AR, 50 s window", "shrunk AR", "shrunk AR, online"):
            clean = nz["skill"][(ch, n, "noise-free")]
            np.testing.assert_allclose(nz["skill"][(ch, n, "measured")], clean, atol=1e-6)
            assert np.all(np.abs(nz["skill"][(ch, n, "true")] - clean) > 0.02)
        assert nz["boot"][(ch, "AR", "true")].shape == (nz["n_boot"], len(SKILL_LEADS))
    text = "\n".join(section_noise({"noise": nz}))
    assert "| heave | AR | true |" in text and "| heave | AR | measured |" in text


def test_skipped_and_mismatched_input_say_why():
    true, meas = _sets()
    assert "no measured" in noise_section(None, true, BUDGET, False, _longmem())["skipped"]
    assert noise_section(None, true, BUDGET, False, _longmem(), "no sensor")["skipped"] == \
        "no sensor"
    got = noise_section(meas, true, BUDGET, False, {"test": {"skipped": "no test records"}})
    assert "no test records" in got["skipped"]
    _, other = _sets(realization=4)
    assert "test realizations (3,)" in noise_section(other, true, BUDGET, False,
                                                     _longmem())["skipped"]
    both = SeriesSet(list(meas) + list(other))
    got = noise_section(both, true, dataclasses.replace(BUDGET, noise_duration_s=2.0), False,
                        _longmem())
    assert got["records"] == ["moderate r3"] and got["not_scored"] == ["moderate r4"]
    assert "not scored (not among the test realizations of `Budget.noise_realizations`): " \
        "moderate r4." in "\n".join(section_noise({"noise": got}))
    _, short = _sets(duration_s=130.0)
    with pytest.raises(ValueError, match="record moderate r3 heave: the measured series has 521"):
        noise_section(short, true, BUDGET, False, _longmem())
    t4, _ = _sets(realization=4)
    with pytest.raises(ValueError, match="moderate r3 have no true series"):
        noise_section(meas, t4, dataclasses.replace(BUDGET, test_realizations=(3, 4)), False,
                      _longmem())
    assert "Skipped: no sensor" in "\n".join(section_noise({"noise": {"skipped": "no sensor"}}))


def test_verdicts_name_the_rows_worse_than_the_mean_against_the_truth():
    leads = np.asarray(SKILL_LEADS)
    rng = np.random.default_rng(0)

    def boot(c):
        return c + 0.01 * rng.standard_normal((200, leads.size))

    nz = {"leads": leads, "channels": ["heave"], "records": ["moderate r3"],
          "methods": ["AR", "sine fast"], "skill": {}, "boot": {}}
    for n, true, clean in (("AR", 0.3, 0.4), ("sine fast", -0.2, 0.1)):
        for fut, c in (("true", true), ("measured", 0.5), ("noise-free", clean)):
            nz["skill"][("heave", n, fut)] = np.full(leads.size, c)
            nz["boot"][("heave", n, fut)] = boot(c)
    (line,) = noise_verdicts(nz)
    assert "against the true future: sine fast at 1-20 s." in line
    assert "noise-free run at 5 / 10 s: sine fast +0.30 / +0.30." in line
    nz["skill"][("heave", "sine fast", "true")] = np.full(leads.size, 0.05)
    nz["boot"][("heave", "sine fast", "true")] = boot(0.05)
    assert "true future: no row at any lead." in noise_verdicts(nz)[0]
    assert noise_verdicts({"skipped": "x"}) == []
