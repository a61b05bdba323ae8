"""``deck-landing benchmark-env``: measure DeckLanding-v0 and write its benchmark report.

Logic lives in :mod:`deck_env.benchmark` (and :mod:`agents.benchmark.vec_speed` for the SB3 rows);
this module only parses arguments and calls it.
"""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    from agents.commands import examples

    p = subparsers.add_parser(
        "benchmark-env",
        help="benchmark the DeckLanding-v0 environment (speed, forecast channels, calibration)",
        description="Measure steps/s (cached, live, vectorised), forecast precompute time, the "
        "per-DOF vs deck-point forecast choice and the calibration of the default limits; "
        "write a Markdown report.",
        epilog=examples("deck-landing benchmark-env",
                        "deck-landing benchmark-env --quick -o /tmp/env.md"),
    )
    p.add_argument("--quick", action="store_true", help="moderate condition only, short runs")
    p.add_argument("-o", "--output", default="docs/benchmarks/env.md", help="report path")
    p.add_argument("--cache-dir", default=None,
                   help="forecast cache directory (default: the benchmark's own, in the system "
                   "temporary directory)")
    p.set_defaults(func=_benchmark_env)


def _benchmark_env(args: argparse.Namespace) -> int:
    from agents.benchmark.vec_speed import run_env_benchmark

    res = run_env_benchmark(quick=args.quick, output=args.output, cache_dir=args.cache_dir)
    print(f"wrote {args.output} in {res['run_time_s']:.0f} s")
    return 0
