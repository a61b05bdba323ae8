"""``deck-landing benchmark-predictor``: measure the predictors and write their benchmark report.

The benchmark lives in :mod:`predictor.benchmark` and takes series; this module parses the
arguments, loads the records with :mod:`deck_env.motion` (SCONE-like synthetic set, HAKUSAN),
turns them into series (:func:`deck_env.motion.benchmark_series`) and hands them over, as
``scripts/benchmark_predictor.py`` does; section 10's measured (noisy) copies of test records
come from the environment's sensor model (:func:`deck_env.motion.measure`, :data:`SENSOR_NOISE`,
:data:`SENSOR_SEED`).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
#: Section 10's sensor model: the environment's defaults (``deck_env.config``: ``sensor_noise``
#: ``"mru"``, ``sensor_seed`` 0).
SENSOR_NOISE = "mru"
SENSOR_SEED = 0


def register(subparsers) -> None:
    from agents.commands import examples

    p = subparsers.add_parser(
        "benchmark-predictor",
        help="benchmark the deck-motion predictors (paper Figs. 10-13, Table I, skill)",
        description="Reproduce the sine-summation paper's results in kind on SCONE-like records, "
        "time paper and fast modes, and measure the skill of every predictor against the window "
        "mean; write predictor.md and PNG plots.",
        epilog=examples("deck-landing benchmark-predictor",
                        "deck-landing benchmark-predictor --quick -o /tmp/bp"),
    )
    p.add_argument("--quick", action="store_true", help="smoke run (under a minute)")
    p.add_argument("-o", "--output-dir", default="docs/benchmarks",
                   help="directory for predictor.md and predictor/*.png")
    p.add_argument("--hakusan", default=None, metavar="PATH",
                   help="HAKUSAN CSV (default: $DECK_LANDING_SHARED_DATA/hakusan/hakusan.csv, "
                   "else ../shared/data/hakusan/hakusan.csv next to the repository)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=_benchmark_predictor)


def _shown(path: Path) -> str:
    """``path`` relative to the repository where possible (as the report quotes it)."""
    try:
        return os.path.relpath(path, REPO)
    except ValueError:  # another drive on Windows
        return str(path)


def run_predictor_benchmark(output_dir: str | os.PathLike[str], quick: bool = False,
                            hakusan: str | os.PathLike[str] | None = None,
                            progress: bool = True) -> dict:
    """Make the records, turn them into series and run :func:`predictor.benchmark.run` (the
    output directory is checked before the records are made); returns its results."""
    from deck_env.motion import (
        DECK_Z,
        DOFS,
        benchmark_series,
        default_hakusan_path,
        load_hakusan,
        measure,
        scone_like_set,
    )
    from predictor.benchmark import FULL, QUICK, SKILL_CHANNELS, check_output_dir, run

    budget = QUICK if quick else FULL
    check_output_dir(output_dir)  # before the records are made
    # sections 1-7: budget.realizations; section 8 calibrates on the validation split too
    records = scone_like_set(budget.conditions, budget.record_realizations, progress=False)
    series = benchmark_series(records, DOFS + (DECK_Z,), ("displacement", "acceleration"),
                              source="SCONE-like synthetic (`deck_env.motion.synthesize`)")
    # section 10: the test records of budget.noise_realizations as the env's sensor measures them
    noisy_records = [measure(r, SENSOR_NOISE, SENSOR_SEED) for r in records
                     if r.metadata.realization in budget.noise_realizations
                     and r.metadata.realization in budget.test_realizations]
    noisy = benchmark_series(noisy_records, SKILL_CHANNELS, ("displacement",),
                             source=f"`deck_env.motion.measure(record, {SENSOR_NOISE!r}, "
                             f"seed={SENSOR_SEED})` of the synthetic test records") or None
    noisy_skipped = None if noisy else (f"no test record of the realizations "
                                        f"{budget.noise_realizations} was made")
    path = Path(hakusan) if hakusan else default_hakusan_path()
    hak, skipped = None, None
    if path.is_file():
        hak = benchmark_series([load_hakusan(path)], ("roll", "pitch"),
                               source=f"`{_shown(path)}` via `deck_env.motion.load_hakusan`")
    else:
        skipped = (f"the HAKUSAN file {path} was not found (pass --hakusan PATH or set "
                   "$DECK_LANDING_SHARED_DATA)")
    return run(series, budget=budget, output_dir=output_dir, hakusan=hak,
               hakusan_skipped=skipped, progress=progress, noisy=noisy,
               noisy_skipped=noisy_skipped)


def _benchmark_predictor(args: argparse.Namespace) -> int:
    res = run_predictor_benchmark(args.output_dir, quick=args.quick, hakusan=args.hakusan,
                                  progress=not args.no_progress)
    print(f"wrote {res['report']} in {res['run_time_s']:.0f} s")
    return 0
