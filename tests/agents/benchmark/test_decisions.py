"""agents.benchmark.decisions: sample sizes, the confirmation of a selected setting, and a small
benchmark run end to end (headline rows on every seed, curves on the first ones, comparisons and
per-approach metrics filled, the same numbers on a re-run)."""

from __future__ import annotations

import math

import pytest

from agents.benchmark.decisions import (
    CONFIRM_EPISODES,
    CURVE_EPISODES,
    FIRST_APPROACHES,
    FIRST_APPROACHES_PER_EPISODE,
    HEADLINE_EPISODES,
    VALIDATION_EPISODES,
    run_benchmark,
    sample_sizes,
)
from agents.benchmark.sweep import Confirmation
from agents.evaluation import TEST_SEEDS
from agents.stats import Estimate


def test_sample_sizes_default_and_capped():
    s = sample_sizes()
    assert s == {"n_episodes": HEADLINE_EPISODES, "n_validation": VALIDATION_EPISODES,
                 "n_curve": CURVE_EPISODES, "n_confirm": CONFIRM_EPISODES,
                 "n_first": FIRST_APPROACHES}
    assert HEADLINE_EPISODES >= 10_000
    small = sample_sizes(50)
    assert small == {"n_episodes": 50, "n_validation": 50, "n_curve": 50, "n_confirm": 50,
                     "n_first": 50 * FIRST_APPROACHES_PER_EPISODE}
    assert sample_sizes(20_000)["n_first"] == FIRST_APPROACHES
    assert sample_sizes(80_000)["n_first"] == 80_000  # never fewer than the episodes
    assert FIRST_APPROACHES_PER_EPISODE * HEADLINE_EPISODES == FIRST_APPROACHES
    assert sample_sizes(50, n_first=80)["n_first"] == 80
    with pytest.raises(ValueError, match="n_first .* at least n_episodes"):
        sample_sizes(50, n_first=20)
    with pytest.raises(ValueError, match="published test seeds"):
        sample_sizes(50, n_first=10**6)
    assert sample_sizes(50, n_validation=200, n_curve=400)["n_curve"] == 50  # curves on test
    assert sample_sizes(50, n_validation=200)["n_validation"] == 200
    with pytest.raises(ValueError, match="n_confirm"):
        sample_sizes(50, n_confirm=0)
    with pytest.raises(ValueError, match="n_episodes"):
        sample_sizes(0)


def _confirmation(low, high):
    diff = Estimate(value=(low + high) / 2, low=low, high=high, n=100)
    return Confirmation("sine", {"margin": 0.1}, {"margin": 0.3}, diff, None, None, 100)


def test_a_pick_replaces_the_default_only_when_significantly_cheaper():
    assert _confirmation(-0.05, -0.01).replaced
    assert _confirmation(-0.05, -0.01).selected == {"margin": 0.3}
    for low, high in ((-0.05, 0.01), (0.01, 0.05), (-0.02, 0.0)):
        c = _confirmation(low, high)
        assert not c.replaced and c.selected == {"margin": 0.1}
    same = Confirmation("sine", {"margin": 0.1}, {"margin": 0.1}, None, None, None, 100)
    assert not same.replaced and same.to_dict()["difference"] is None


@pytest.fixture(scope="module")
def small_records():
    from deck_env.motion import scone_like_set

    def recs(realizations):
        return list(scone_like_set(conditions=("moderate",), realizations=realizations,
                                   duration=420.0))

    return {"train": recs((0,)), "validation": recs((5, 6)), "test": recs((3, 4))}


@pytest.fixture(scope="module")
def bench_run(small_records):
    from agents.evaluation import EnvCache

    with EnvCache() as envs:  # both runs on the same envs (built once)
        def run():
            return run_benchmark(["none", "oracle"], [0.3], windows=[3.0],
                                 n_episodes=16, n_validation=8, n_curve=6, n_confirm=12,
                                 n_first=40,
                                 env_kwargs={"records": small_records, "use_cache": False},
                                 progress=False, n_boot=50, envs=envs)
        yield run


@pytest.mark.slow
def test_small_benchmark_end_to_end(bench_run):
    b = bench_run()
    for p in ("none", "oracle"):
        r = b.predictors[p]
        assert len(r.test_default.episodes) == 16  # headline on every test seed
        assert all(len(q.episodes) == 6 for q in r.test_windows + r.test_margins)  # curves
        assert all(len(q.episodes) == 8 for q in r.validation_margins)
        c = r.confirmation
        assert c is not None and r.selected == c.selected
        if c.difference is not None:
            assert c.n_episodes == 12 and len(c.default_point.episodes) == 12
            # fresh validation episodes: not the sweep's
            sweep_seeds = {e.seed for e in r.validation_margins[0].episodes}
            assert not sweep_seeds & {e.seed for e in c.default_point.episodes}
        # the "selected" row is its own run only when the pick replaced the default
        assert (r.test_selected is r.test_default) == (r.selected == r.test_default.params)
    assert "oracle - oracle agent" in b.comparisons
    cmp = b.comparisons["oracle - oracle agent"]
    assert cmp.n_episodes == 16 and math.isfinite(cmp.cost.mdd)
    # the first approaches: the 16 headline episodes', then 24 stopped after one approach
    assert set(b.first_approaches) == {"threshold on none", "threshold on oracle",
                                       "oracle agent"}
    test_seeds = [e.seed for e in b.oracle.episodes]
    for name, eps in b.first_approaches.items():
        assert [e.seed for e in eps] == list(TEST_SEEDS[:40]), name
        assert eps[:16] == tuple(b.oracle.episodes if name == "oracle agent" else
                                 b.predictors[name.split()[-1]].test_selected.episodes)
        assert all(e.seed not in test_seeds and e.n_approaches == 1 for e in eps[16:])
        assert any(e.stopped_after == 1 for e in eps[16:])  # wave-offs did not fly on
    assert cmp.approach["cost_plain"].n == 40
    assert b.settings["n_first"] == 40
    keys = {f"{r.agent} | {r.predictor}" for r in b.rows}
    assert set(b.row_metrics) == keys
    assert all(m["truncated_share"] == 0.0 and m["n_episodes"] == 16
               for m in b.row_metrics.values())
    assert all(e.record_index in (0, 1) for r in b.rows for e in r.episodes)
    assert b.settings["n_curve"] == 6 and b.settings["n_confirm"] == 12
    assert b.settings["confirm_seeds"] == "agents.evaluation.VALIDATION_SEEDS[8:20]"

    again = bench_run()  # determinism: the same seeds give the same numbers
    assert [r.episodes for r in again.rows] == [r.episodes for r in b.rows]
    assert again.comparisons["oracle - oracle agent"].cost == cmp.cost


@pytest.mark.slow
def test_the_report_carries_power_targets_and_provenance(bench_run, tmp_path):
    import json

    from agents.benchmark.decisions import rerun_check
    from agents.benchmark.reports import write_report
    from agents.benchmark.resolution_report import target_lines, targets

    b = bench_run()
    det = rerun_check(b, "oracle", n=5, progress=False)
    assert det["identical"] and det["n_episodes"] == 5
    t = targets(b)
    assert t["truncated_share"]["met"] and not t["n_episodes"]["met"]  # 16 < 10,000
    assert t["determinism"]["met"]
    paths = write_report(b, tmp_path)
    data = json.loads((tmp_path / "decisions" / "results.json").read_text())
    assert set(data["power"]) == set(b.comparisons)
    p = data["power"]["oracle - oracle agent"]
    assert p["mdd_cost"] == b.comparisons["oracle - oracle agent"].cost.mdd
    assert data["targets"]["truncated_share"]["met"] is True
    assert {"vendor", "core_type", "threads"} <= set(data["provenance"]["blas"])
    md = paths["markdown"].read_text()
    for heading in ("## Per 1,000 approaches", "## Does the benchmark resolve",
                    "### Targets (issue 22, computed)"):
        assert heading in md
    # the targets' verdicts as target_lines writes them (each rule: test_resolution_report.py)
    assert all(line in md.splitlines() for line in target_lines(b) if line)
    assert "On 40 first approaches per agent: the 16 headline episodes' and 24 more" in md
    # the MDD target reads the approach-level comparison when there is one
    import copy
    c = b.comparisons["oracle - oracle agent"]
    b2 = copy.copy(b)
    b2.comparisons = {"ar - oracle": c}
    mdd = targets(b2)["mdd_ar_vs_true_future"]
    assert mdd["met"] == (c.approach["cost_plain"].mdd <= 0.01)
    assert f"per first approach: {c.approach['cost_plain'].mdd:.4f}" in mdd["detail"]
    assert "40 first approaches" in mdd["detail"]
    assert "BLAS openblas" in md or "BLAS " in md


def test_a_bad_setting_is_refused_before_any_forecast_is_computed(monkeypatch):
    import agents.benchmark.decisions as decisions

    def no_work(*a, **k):
        raise AssertionError("prepared envs before checking the settings")

    monkeypatch.setattr(decisions, "prepare_envs", no_work)
    with pytest.raises(ValueError, match="margin"):
        run_benchmark(["none"], [5.0], windows=[3.0], n_episodes=4, progress=False)
    with pytest.raises(ValueError, match="decision_window_s"):
        run_benchmark(["none"], [0.1], windows=[-3.0], n_episodes=4, progress=False)
