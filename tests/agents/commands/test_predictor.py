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
