"""Generate docs/benchmarks/cli.md: how long ``deck-landing evaluate`` takes, cold and warm.

Runs :func:`agents.benchmark.cli_timing.run` (each command in a subprocess, as a user runs it)
and writes the report and its JSON. Run it on an otherwise idle machine: the report records the
load average beside each time.

    python scripts/time_cli.py                   # the committed report (about 15 minutes)
    python scripts/time_cli.py -o /tmp/cli --quick-only
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    from agents.benchmark.cli_timing import RUNS, run, summary, write
    from predictor._lib.atomic_io import check_writable_dir

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=str(REPO / "docs" / "benchmarks"))
    ap.add_argument("--quick-only", action="store_true", help="time only the --quick runs")
    args = ap.parse_args(argv)
    check_writable_dir(args.output)  # before the work
    runs = [r for r in RUNS if not args.quick_only or "--quick" in r.args]

    def log(msg: str) -> None:
        print(f"[time_cli {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)

    paths = write(summary(run(runs, log=log)), args.output)
    print(f"wrote {paths['markdown']} and {paths['json']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
