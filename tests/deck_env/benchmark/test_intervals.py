"""The env benchmark's deck-height interval section: the measurements on short records, and the
computed coverage / reliability verdicts on constructed numbers."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from deck_env.benchmark.common import make_env
from deck_env.benchmark.intervals import (
    COVERAGES,
    RELIABILITY_TTG,
    coverage_verdict,
    interval_lines,
    p_unsafe_reliability,
    plot_reliability,
    reliability_verdict,
    score_intervals,
)
from deck_env.motion import scone_like_set
from deck_env.records import SPLITS


@pytest.fixture(scope="module")
def interval_env(tmp_path_factory):
    def short(split, seconds):
        r = scone_like_set(conditions=("moderate",), realizations=SPLITS[split][:1])[0]
        return [r.window(r.time[0], r.time[0] + seconds)]

    recs = {"train": short("train", 500.0), "validation": short("validation", 500.0),
            "test": short("test", 400.0)}
    return make_env(records=recs, split="test", predictor="persistence",
                    forecast_intervals=True, cache_dir=str(tmp_path_factory.mktemp("c")),
                    progress=False)


@pytest.mark.slow
def test_scores_and_reliability_on_a_short_record(interval_env):
    u = interval_env.unwrapped.prepare()
    s = score_intervals(u, "moderate")
    assert s["leads"] == list(u.layout.lead_times_s)
    for c in COVERAGES:
        rate = np.asarray(s["coverage"][c]["rate"])
        assert np.all((rate >= 0) & (rate <= 1))
        assert np.all(np.asarray(s["coverage"][c]["low"]) <= rate)
    # wider intervals cover more, at every lead
    rates = np.array([s["coverage"][c]["rate"] for c in COVERAGES])
    assert np.all(np.diff(rates, axis=0) >= 0)
    assert all(w > 0 for w in s["width90"])
    assert all(x > 0 for x in s["crps"]) and all(x > 0 for x in s["interval_score90"])
    rel = p_unsafe_reliability(interval_env, 30)
    for t in RELIABILITY_TTG:
        r = rel[t]
        assert sum(b["n"] for b in r["bins"]) == r["n"] > 0
        assert 0.0 <= r["brier"] <= 1.0


def fake(rate90=0.9, low90=0.85, high90=0.95, mean_p=0.5, low_p=0.4, high_p=0.6):
    leads = [1.0, 5.0]
    cov = {c: {"rate": [c, c], "low": [c - 0.05] * 2, "high": [c + 0.04] * 2,
               "n_effective": [100.0, 100.0]} for c in COVERAGES}
    cov[0.9] = {"rate": [rate90] * 2, "low": [low90] * 2, "high": [high90] * 2,
                "n_effective": [50.0, 50.0]}
    bins = [{"bin": [0.4, 0.6], "n": 20, "mean_p": mean_p, "observed": 0.5, "low": low_p,
             "high": high_p}]
    rel = {t: {"n": 20, "bins": bins, "brier": 0.1, "base_rate": 0.5, "brier_skill": 0.2,
               "mean_p": mean_p} for t in RELIABILITY_TTG}
    run = {"leads": leads, "n_origins": 10, "coverage": cov, "width90": [0.1, 0.5],
           "interval_score90": [0.2, 0.9], "crps": [0.03, 0.1], "rmse": [0.05, 0.2],
           "n_calibration": 100, "fingerprint": "abc", "reliability": rel}
    return {"runs": {"moderate/sine": run},
            "cost": {"precompute_s": (1.0, 1.0), "precompute_s_intervals": (1.5, 1.5),
                     "cached_steps_s": (9000.0, 9000.0),
                     "cached_steps_s_intervals": (7000.0, 7000.0)}}


def test_coverage_verdict_at_the_nominal():
    leads = [1.0, 5.0, 10.0]
    # upper ends below / at / above 0.9: only the one wholly below under-covers
    assert coverage_verdict(0.9, leads, [0.80, 0.85, 0.88], [0.899, 0.90, 0.95]) == (
        "90 %: under-covers (interval below the nominal) at 1 s; over-covers at no lead")
    # lower ends above / at / below 0.9: only the one wholly above over-covers
    assert coverage_verdict(0.9, leads, [0.901, 0.90, 0.85], [0.95, 0.95, 0.95]) == (
        "90 %: under-covers (interval below the nominal) at no lead; over-covers at 1 s")
    assert coverage_verdict(0.5, leads, [0.6, 0.2, 0.3], [0.7, 0.4, 0.6]) == (
        "50 %: under-covers (interval below the nominal) at 5 s; over-covers at 1 s")


def test_reliability_verdict_at_the_interval_edges():
    def b(mean_p, low=0.4, high=0.6, n=20, observed=0.5):
        return {"bin": [0.0, 1.0], "n": n, "mean_p": mean_p, "observed": observed,
                "low": low, "high": high}

    inside = ("moderate/sine at 3 s: every bin's mean prediction inside its observed "
              "frequency's 95 % interval")
    # on either edge of the interval is inside; an empty bin is never judged
    assert reliability_verdict("moderate/sine", 3.0, [b(0.4), b(0.6), b(0.9, n=0)]) == inside
    assert reliability_verdict("moderate/sine", 5, [b(0.61), b(0.5), b(0.39, observed=0.45)]) == (
        "moderate/sine at 5 s: 2 of 3 bins outside (0.610 predicted, 0.500 observed: "
        "over-predicts, 0.390 predicted, 0.450 observed: under-predicts)")


def test_interval_lines_render_their_sections(tmp_path):
    text = "\n".join(interval_lines(fake(), "p.png"))
    for part in ("**moderate/sine** (10 test origins", "| coverage 90 % | 90 [85, 95] (50) |",
                 "Coverage against the nominal (computed): 50 %: ",
                 "Reliability (computed): moderate/sine at 3 s: ", "![p_unsafe reliability](p.png)",
                 "**What the fields cost**"):
        assert part in text, part
    assert "+0.50 s" in text and "7,000 /s with" in text
    res = copy.deepcopy(fake())
    assert plot_reliability(res, tmp_path / "r.png").stat().st_size > 1000
