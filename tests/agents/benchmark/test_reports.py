"""agents.benchmark.reports: the fixed-wing foresight target (the AR threshold agent against the
threshold agent on the true future), computed from constructed test episodes."""

from __future__ import annotations

from types import SimpleNamespace

from agents.benchmark.decisions import BenchmarkResult
from agents.benchmark.reports import foresight_lines
from agents.evaluation import Costs, EpisodeRecord
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID


def _episodes(outcomes_of):
    return tuple(EpisodeRecord(seed=i, outcomes=tuple(outcomes_of(i)), oracle_at_wave_offs=(),
                               elapsed_s=20.0, recovery_time_s=None, terminated=True,
                               truncated=False, total_reward=0.0, n_steps=40)
                 for i in range(200))


def _bench(ar, oracle, env_id=ENV_ID):
    preds = {k: SimpleNamespace(test_selected=SimpleNamespace(episodes=v))
             for k, v in (("ar", ar), ("oracle", oracle))}
    return BenchmarkResult(rows=[], predictors=preds, oracle=None, value_of_predictor={},
                           settings={"costs": Costs(), "env_id": env_id})


def test_foresight_target_is_met_when_unsafe_landings_separate():
    # every 10th AR episode lands unsafely, the true-future agent's never: separated
    ar = _episodes(lambda i: ["low_ramp_clearance"] if i % 10 == 0 else ["trap"])
    perfect = _episodes(lambda i: ["trap"])
    lines = foresight_lines(_bench(ar, perfect))
    assert "**met**" in lines[2]
    assert lines[4].startswith("- Cost: the threshold agent on AR") and "costs more" in lines[4]
    assert ": +100.0, 95 % [" in lines[5] and lines[5].endswith("separated.")  # 0.1 per episode


def test_foresight_target_is_a_tie_when_nothing_separates():
    same = _episodes(lambda i: ["wave_off", "trap"] if i % 2 else ["trap"])
    lines = foresight_lines(_bench(same, same))
    assert "**not met**" in lines[2] and "tie" in lines[4] and lines[5].endswith("0).")


def test_foresight_reads_the_resolving_comparison_per_1000_approaches():
    from agents.benchmark.resolution import compare

    # AR: every 10th episode waves off then traps (2 approaches), every 5th lands unsafely
    # (in each of the 4 records, the clusters of the comparison's bootstrap the lines quote)
    def eps(outcomes_of):
        return tuple(EpisodeRecord(seed=i, outcomes=tuple(outcomes_of(i)),
                                   oracle_at_wave_offs=(), elapsed_s=20.0, recovery_time_s=None,
                                   terminated=True, truncated=False, total_reward=0.0,
                                   n_steps=40, record_index=i % 4) for i in range(400))
    ar = eps(lambda i: ["hard_landing"] if i % 5 == 0 else
             ["wave_off", "trap"] if i % 10 == 3 else ["trap"])
    perfect = eps(lambda i: ["trap"])
    bench = _bench(ar, perfect)
    c = compare("AR", ar, "true future", perfect, Costs(), n_boot=200)
    bench.comparisons = {"ar - oracle": c}
    lines = foresight_lines(bench)
    assert "**met**" in lines[2] and "per 1,000 approaches" in lines[2]
    assert "bootstrap over the 4 test records" in lines[2] and f"{c.cost.mdd:.3f}" in lines[2]
    # 80 unsafe in 440 approaches against 0 in 400: +181.8 per 1,000 approaches
    assert f": {c.unsafe_per_1000.mean:+.1f}, 95 % [" in lines[5]
    assert abs(c.unsafe_per_1000.mean - 1000 * 80 / 440) < 0.1 and lines[5].endswith("separated.")


def test_no_foresight_lines_without_both_predictors_or_in_the_rotorcraft_env():
    eps = _episodes(lambda i: ["trap"])
    assert foresight_lines(_bench(eps, eps, env_id=ROTORCRAFT_ENV_ID)) == []
    bench = _bench(eps, eps)
    del bench.predictors["oracle"]
    assert foresight_lines(bench) == []


def test_gzip_text_is_reproducible_and_readable(tmp_path):
    import gzip

    from agents.benchmark.reports import write_gzip_text

    a, b = tmp_path / "a.csv.gz", tmp_path / "b.csv.gz"
    write_gzip_text(a, "run_id,x\nr1,1\n")
    write_gzip_text(b, "run_id,x\nr1,1\n")
    assert a.read_bytes() == b.read_bytes()  # no time stamp, no file name
    assert gzip.open(a, "rt").read() == "run_id,x\nr1,1\n"


def test_the_sweep_table_uses_the_metric_vocabulary():
    """sweep's terminal table has the labels and units of evaluate's (rates in percent, with
    their intervals), one line per point and the oracle agent."""
    from agents.benchmark.reports import SWEEP_COLUMNS, sweep_text_table, text_table
    from agents.benchmark.sweep import SweepPoint, SweepResult
    from agents.evaluation import summarize
    from agents.metrics import metric

    eps = _episodes(lambda i: ["hard_landing"] if i % 4 == 0 else ["wave_off", "trap"])
    summary, details = summarize(list(eps), n_boot=50)
    pts = [SweepPoint("ar", "margin", m, eps, summary, details, {"margin": m, "window": 6.0})
           for m in (0.0, 0.2)]
    sweep = SweepResult("margin", (0.0, 0.2), pts, pts[0], Costs(), tuple(range(200)))
    lines = sweep_text_table(sweep).splitlines()
    assert len(lines) == 2 + 3  # heading, rule, two points, the oracle agent
    for key in SWEEP_COLUMNS:
        assert metric(key).heading in lines[0]
    unsafe = summary["unsafe_landing_rate"]
    assert f"{100 * unsafe.value:.1f} [{100 * unsafe.low:.1f}, {100 * unsafe.high:.1f}]" in lines[2]
    assert "25.0 [" in lines[2] and "window=6" in lines[2] and "margin=" not in lines[2]
    assert lines[-1].startswith("oracle agent")
    assert "unsafe / episode [%]" in text_table([])  # the same heading in evaluate's table


def test_foresight_target_counts_a_cost_separation_alone():
    # the same unsafe landings (none), but AR waves off every other approach: costlier, met
    ar = _episodes(lambda i: ["wave_off", "trap"] if i % 2 else ["trap"])
    perfect = _episodes(lambda i: ["trap"])
    lines = foresight_lines(_bench(ar, perfect))
    assert "**met**" in lines[2] and "costs more" in lines[4]
    assert lines[5].endswith("a tie (the interval includes 0).")


def test_foresight_an_unsafe_interval_touching_zero_is_a_tie():
    # one unsafe landing in 200 episodes: the bootstrap interval's low end is exactly 0
    ar = _episodes(lambda i: ["low_ramp_clearance"] if i == 7 else ["trap"])
    perfect = _episodes(lambda i: ["trap"])
    lines = foresight_lines(_bench(ar, perfect))
    assert "[+0.0, +" in lines[5] and lines[5].endswith("a tie (the interval includes 0).")
    assert "**not met**" in lines[2] and " tie (" in lines[4]


def _point(episodes):
    from agents.evaluation import summarize

    summary, details = summarize(list(episodes), n_boot=200)
    return SimpleNamespace(episodes=episodes, summary=summary, details=details)


def _policy_bench(policy, tests, validation_costs):
    """A benchmark with a policy row on AR and the selected thresholds of ``tests`` (predictor
    -> test episodes), each with its validation expected cost."""
    from agents.benchmark.decisions import Row

    preds = {}
    for p, eps in tests.items():
        val = SimpleNamespace(summary={"expected_cost": SimpleNamespace(
            value=validation_costs[p])})
        preds[p] = SimpleNamespace(selected={"margin": 0.1, "decision_window_s": 5.0},
                                   test_selected=_point(eps), selected_validation=val)
    row = _point(policy)
    rows = [Row("policy", "ar", {}, row.summary, row.details, policy)]
    return BenchmarkResult(rows=rows, predictors=preds, oracle=_point(tests["oracle"]),
                           value_of_predictor={},
                           settings={"costs": Costs(), "env_id": ENV_ID})


def test_the_policy_target_is_met_only_when_cheaper_than_the_best_threshold_on_validation():
    from agents.benchmark.reports import policy_comparison

    trap = _episodes(lambda i: ["trap"])
    waves = _episodes(lambda i: ["wave_off", "trap"] if i % 2 else ["trap"])
    # sine is the best deployable threshold on validation (the oracle is not deployable, AR is
    # cheaper on test, which never chooses): the target is judged against sine
    validation = {"ar": 0.3, "sine": 0.2, "oracle": 0.0}
    for policy, sine, met, outcome in ((trap, waves, True, "cheaper"),
                                       (waves, waves, False, "tie"),
                                       (waves, trap, False, "costlier")):
        bench = _policy_bench(policy, {"ar": trap, "sine": sine, "oracle": trap}, validation)
        text = policy_comparison(bench, "policy")
        got = bench.extra["policy_vs_best_threshold"]
        assert got["threshold"] == "sine (margin 0.1, window 5 s)"
        assert bench.extra["policy_verdict"]["target_met"] is met
        assert bench.extra["policy_verdict"]["outcome"] == outcome
        assert f"**{'met' if met else 'not met'}** (policy " in text


def _curve_point(timesteps, cost):
    return {"timesteps": timesteps, "expected_cost": cost, "ci95": [cost - 0.01, cost + 0.01],
            "unsafe_landing_rate": 0.0, "wave_offs_per_episode": 1.0,
            "budget_exhausted_rate": 0.0, "action1_per_episode": 0.5}


def test_a_missed_target_says_why_from_the_learning_curve():
    from agents.benchmark.reports import POLICY_BUDGET_S, policy_comparison
    from agents.evaluation import VALIDATION_SEEDS

    trap = _episodes(lambda i: ["trap"])
    waves = _episodes(lambda i: ["wave_off", "trap"] if i % 2 else ["trap"])
    bench = _policy_bench(waves, {"ar": trap, "sine": waves, "oracle": trap},
                          {"ar": 0.3, "sine": 0.2, "oracle": 0.0})
    # the best threshold's validation episodes: a wave-off in each, 0.05 per episode
    val_eps = tuple(EpisodeRecord(seed=s, outcomes=("wave_off", "trap"), oracle_at_wave_offs=(),
                                  elapsed_s=20.0, recovery_time_s=None, terminated=True,
                                  truncated=False, total_reward=0.0, n_steps=40)
                    for s in VALIDATION_SEEDS[:4])
    bench.predictors["sine"].selected_validation.episodes = val_eps

    def config(costs, wall):
        curve = [_curve_point(256 * i, c) for i, c in enumerate(costs)]
        return {"algo": "maskable-ppo", "wall_time_s": wall, "settings": {},
                "validation": {"n_episodes": 4, "seeds": "VALIDATION_SEEDS[:4]",
                               "curve": curve, "select": "upper", "selected_timesteps": 256,
                               "selected_expected_cost": costs[1]}}

    # one checkpoint below the threshold's 0.05, one equal to it (not below), one above
    text = policy_comparison(bench, "policy", config([0.06, 0.04, 0.05], POLICY_BUDGET_S))
    assert bench.extra["policy_verdict"]["target_met"] is False  # a tie on the test episodes
    why = next(x for x in text.splitlines() if x.startswith("Why the target was missed"))
    assert why.startswith("Why the target was missed, from the numbers: 1 of 3 checkpoints "
                          "cost less than the best threshold on the validation episodes (the "
                          "selected one 0.0400 against 0.0500), but on the test episodes the "
                          "difference is +0.0000 with a paired 95 % interval [+0.0000, "
                          "+0.0000] that does not lie below 0.")
    assert f"Training wall time {POLICY_BUDGET_S:g} s, within the" in text
    text = policy_comparison(bench, "policy", config([0.06, 0.05, 0.07], POLICY_BUDGET_S + 1))
    why = next(x for x in text.splitlines() if x.startswith("Why the target was missed"))
    assert why.startswith("Why the target was missed, from the numbers: 0 of 3 checkpoints "
                          "cost less than the best threshold on the validation episodes: "
                          "training never improved on the threshold agent there.")
    assert f"Training wall time {POLICY_BUDGET_S + 1:g} s, over the" in text
