"""agents.benchmark.rotorcraft on a quick budget: the threshold sweep and the value of the
predictor in DeckLandingRotorcraft-v0 (the Energy Index as the "none" baseline), the benchmark's
rows (selection on validation, report on test), its target sentence and the refusals (no
decision-window or rmse_gain sweep, no decision-window benchmark)."""

from __future__ import annotations

import math

import pytest

from agents.benchmark.sweep import threshold_sweep, value_of_predictor
from agents.evaluation import SUMMARY_KEYS
from deck_env import ROTORCRAFT_ENV_ID as ID


def test_sweep_and_benchmark_in_the_rotorcraft_env(rotorcraft_sea, rotorcraft_kw):
    from agents.benchmark.rotorcraft import run

    sea, kw = rotorcraft_sea, rotorcraft_kw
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

    lines = target_lines(bench, "persistence")
    text = "\n".join(lines)
    d = bench.difference(bench.predictors["persistence"].test_selected.episodes,
                         bench.predictors["none"].test_selected.episodes)
    first = next(x for x in lines if x.startswith("Target (issue 15)"))
    assert ("**met**" in first) == (d.high < 0) and ("**not met**" in first) == (d.high >= 0)
    assert "| selected energy-index | none |" in text
    # the separation ladder: of its agents only the Energy Index and the oracle agent ran here
    ei = bench.predictors["none"].test_selected.episodes
    sep = bench.difference(bench.oracle.episodes, ei)
    ladder = next(x for x in lines if x.startswith("Target (carrier recovery issue)"))
    assert ("**met**" in ladder) == (sep.high < 0)
    assert sum(x.startswith(("- the oracle agent", "- the Energy Index agent")) for x in lines) == 1
    assert not any("threshold agent on AR" in x for x in lines)
    from agents.benchmark.decisions import run_benchmark

    with pytest.raises(ValueError, match="no decision window"):
        run_benchmark(["none"], [0.1], windows=(3.0,), n_episodes=4, env_kwargs=two,
                      progress=False, env_id=ID)
