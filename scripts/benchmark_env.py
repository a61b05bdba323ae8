"""Benchmark DeckLanding-v0 and write docs/benchmarks/env.md.

The measurements are :func:`deck_env.benchmark.measure` (Gymnasium only); this script adds
the Stable-Baselines3 vector-env timings of :func:`agents.benchmark.vec_speed.sb3_vector_speeds`
and the ``deck-landing --help`` start-up time to the speed table and writes the report with
:func:`deck_env.benchmark.write_report`.

    python scripts/benchmark_env.py            # the committed report (about 10 minutes, 2 cores)
    python scripts/benchmark_env.py --quick -o /tmp/env.md   # smoke run (about 2 minutes)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=str(REPO / "docs" / "benchmarks" / "env.md"))
    ap.add_argument("--quick", action="store_true", help="moderate only, short runs")
    ap.add_argument("--cache-dir", default=None, help="forecast cache directory")
    args = ap.parse_args(argv)
    from agents.benchmark.vec_speed import run_env_benchmark
    from predictor._lib.atomic_io import check_writable_file

    check_writable_file(args.output, "report path")  # before the work

    res = run_env_benchmark(quick=args.quick, output=args.output, cache_dir=args.cache_dir)
    print(f"wrote {args.output} in {res['run_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
