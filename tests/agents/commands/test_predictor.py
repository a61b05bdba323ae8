"""The ``deck-landing benchmark-predictor`` command: options, and the output check up front."""

from agents.cli import build_parser, main


def test_benchmark_predictor_command_parses():
    args = build_parser().parse_args(
        ["benchmark-predictor", "--quick", "-o", "/tmp/bp", "--hakusan", "/data/h.csv",
         "--no-progress"])
    assert args.quick and args.output_dir == "/tmp/bp" and args.hakusan == "/data/h.csv"
    assert args.no_progress
    args = build_parser().parse_args(["benchmark-predictor"])
    assert not args.quick and args.output_dir == "docs/benchmarks" and args.hakusan is None


def test_benchmark_predictor_rejects_a_bad_output_dir_before_work(tmp_path, capsys):
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("x")
    rc = main(["benchmark-predictor", "--quick", "-o", str(blocker), "--no-progress"])
    assert rc == 2
    assert "exists and is not a directory" in capsys.readouterr().err


def test_benchmark_gets_measured_copies_of_the_noise_test_records(tmp_path, monkeypatch):
    """Section 10's input: the test records of ``noise_realizations`` as the env's sensor model
    measures them (its defaults), the same records and channels as their true series."""
    import numpy as np

    import deck_env.motion as motion
    import predictor.benchmark as bench
    from agents.commands.predictor import SENSOR_NOISE, SENSOR_SEED, run_predictor_benchmark

    made = {}

    def small_set(conditions, realizations, progress=False):
        made["recs"] = [motion.synthesize(c, r, duration=60.0, fs=4.0)
                        for c in conditions for r in realizations]
        return made["recs"]

    seen = {}
    monkeypatch.setattr(motion, "scone_like_set", small_set)
    monkeypatch.setattr(bench, "run", lambda series, **kw: seen.update(kw, series=series) or kw)
    run_predictor_benchmark(tmp_path, quick=True, hakusan=tmp_path / "none.csv", progress=False)
    assert SENSOR_NOISE == "mru" and SENSOR_SEED == 0
    from deck_env.config import ReplayConfig  # the env's defaults

    assert (ReplayConfig.sensor_noise, ReplayConfig.sensor_seed) == (SENSOR_NOISE, SENSOR_SEED)
    noisy = seen["noisy"]
    assert seen["noisy_skipped"] is None
    assert {(s.record, s.channel) for s in noisy} == {
        (("moderate", 3), ch) for ch in bench.SKILL_CHANNELS}
    rec3 = next(r for r in made["recs"] if r.metadata.realization == 3)
    expect = motion.benchmark_series([motion.measure(rec3, "mru", 0)], bench.SKILL_CHANNELS)
    truth = {(s.record, s.channel, s.quantity): s.values for s in seen["series"]}
    for s, e in zip(noisy, expect, strict=True):
        np.testing.assert_array_equal(s.values, e.values)
        assert not np.array_equal(s.values, truth[(s.record, s.channel, "displacement")])
