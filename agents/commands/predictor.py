"""``deck-landing benchmark-predictor``: measure the predictors and write their benchmark report.

Logic lives in :mod:`deck_env.benchmarks.predictor`; this module only parses arguments and calls it.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "benchmark-predictor",
        help="benchmark the deck-motion predictors (paper Figs. 10-13, Table I, skill)",
        description="Reproduce the sine-summation paper's results in kind on SCONE-like records, "
        "time paper and fast modes, and measure the skill of every predictor against the window "
        "mean; write predictor.md and PNG plots.",
    )
    p.add_argument("--quick", action="store_true", help="smoke run (under a minute)")
    p.add_argument("-o", "--output-dir", default="docs/benchmarks",
                   help="directory for predictor.md and predictor/*.png (default docs/benchmarks)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=_benchmark_predictor)


def _benchmark_predictor(args: argparse.Namespace) -> int:
    import os
    import sys

    if "numpy" not in sys.modules:  # single-threaded BLAS, as scripts/benchmark_predictor.py
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
    from deck_env.benchmarks.predictor import run

    res = run(quick=args.quick, output_dir=args.output_dir, progress=not args.no_progress)
    print(f"wrote {Path(args.output_dir) / 'predictor.md'} in {res['run_time_s']:.0f} s")
    return 0
