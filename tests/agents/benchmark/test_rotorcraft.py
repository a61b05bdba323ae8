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


@pytest.mark.slow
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


def _rc_point(outcomes_of, n=120):
    from types import SimpleNamespace

    from agents.evaluation import EpisodeRecord, summarize

    eps = tuple(EpisodeRecord(seed=i, outcomes=tuple(outcomes_of(i)), oracle_at_wave_offs=(),
                              elapsed_s=30.0, recovery_time_s=30.0, terminated=True,
                              truncated=False, total_reward=0.0, n_steps=60) for i in range(n))
    summary, details = summarize(list(eps), n_boot=100)
    return SimpleNamespace(episodes=eps, summary=summary, details=details,
                           test_selected=None, selected={"margin": 0.1})


def _rc_bench(ei, ar, oracle):
    from agents.benchmark.decisions import BenchmarkResult
    from agents.evaluation import Costs

    for p in (ei, ar):
        p.test_selected = p
    return BenchmarkResult(rows=[], predictors={"none": ei, "ar": ar}, oracle=oracle,
                           value_of_predictor={}, settings={"costs": Costs(), "env_id": ID})


def test_the_separation_targets_from_constructed_costs():
    from agents.benchmark.rotorcraft import separation_lines, target_lines
    from agents.benchmark.verdicts import compare_costs

    secured = _rc_point(lambda i: ["secured"])
    aborts = _rc_point(lambda i: ["aborted", "secured"])
    sometimes = _rc_point(lambda i: ["aborted", "secured"] if i % 3 == 0 else ["secured"])
    # the Energy Index aborts every approach once, AR a third of them, the oracle agent never
    bench = _rc_bench(aborts, sometimes, secured)
    lines = separation_lines(bench)
    ei, ar, oa = ("the Energy Index agent (0.050)", "the threshold agent on AR (0.017)",
                  "the oracle agent (0.000)")  # a wave-off (abort) costs 0.05
    d = bench.difference
    assert lines[2:4] == [
        f"- {compare_costs(ar, ei, d(sometimes.episodes, aborts.episodes)).sentence}.",
        f"- {compare_costs(oa, ar, d(secured.episodes, sometimes.episodes)).sentence}."]
    assert lines[2].startswith(f"- {ar} is cheaper than {ei}") and " is cheaper than " in lines[3]
    assert lines[5] == ("Target (carrier recovery issue): every neighbour separated (interval "
                        "excludes 0): **met**.")
    assert lines[6].startswith("Target: the AR threshold agent beats the Energy Index agent: "
                               "**met** (the threshold agent on AR is cheaper than")
    # AR no better than the Energy Index: equal costs tie, so neither target is met
    bench = _rc_bench(aborts, aborts, secured)
    lines = separation_lines(bench)
    assert lines[-2].endswith("excludes 0): **not met**.")
    assert lines[-1].startswith("Target: the AR threshold agent beats the Energy Index agent: "
                                "**not met** (the threshold agent on AR and the Energy Index "
                                "agent tie")
    target = next(x for x in target_lines(bench) if x.startswith("Target (issue 15)"))
    assert "(paired 95 % interval below 0): **not met**. The threshold agent on ar" in target
    bench = _rc_bench(aborts, sometimes, secured)
    target = next(x for x in target_lines(bench) if x.startswith("Target (issue 15)"))
    assert "(paired 95 % interval below 0): **met**. The threshold agent on ar" in target
