"""The ``deck-landing benchmark-env`` command is registered with its options."""

from __future__ import annotations

from agents.cli import build_parser


def test_benchmark_env_command_parses():
    args = build_parser().parse_args(["benchmark-env", "--quick", "-o", "/tmp/x.md"])
    assert args.quick and args.output == "/tmp/x.md" and callable(args.func)
    args = build_parser().parse_args(["benchmark-env"])
    assert not args.quick and args.output.endswith("env.md")
