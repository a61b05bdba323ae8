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
