"""Benchmark the predictors and write docs/benchmarks/predictor.md (deck_env.benchmarks.predictor).

    python scripts/benchmark_predictor.py                      # the committed report (full run)
    python scripts/benchmark_predictor.py --quick -o /tmp/bp   # smoke run (under a minute)
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

# Single-threaded BLAS: the fits use small matrices, for which OpenBLAS threads only add latency
# (badly so when other work shares the cores). Must be set before numpy is imported.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output-dir", default=str(REPO / "docs" / "benchmarks"),
                    help="directory for predictor.md and predictor/*.png")
    ap.add_argument("--quick", action="store_true", help="smoke run with few windows")
    ap.add_argument("--no-progress", action="store_true", help="no progress bars")
    args = ap.parse_args(argv)
    from deck_env.benchmarks.predictor import run

    res = run(quick=args.quick, output_dir=args.output_dir, progress=not args.no_progress)
    print(f"wrote {Path(args.output_dir) / 'predictor.md'} in {res['run_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
