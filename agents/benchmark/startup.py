"""Start-up time of the ``deck-landing`` command: ``deck-landing --help`` in fresh processes."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def cli_startup_seconds(repeats: int = 5) -> float:
    """Median wall time [s] of ``python -m agents.cli --help`` over ``repeats`` fresh
    interpreters (the interpreter's own start-up included), run from the repository."""
    if int(repeats) < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    times = []
    for _ in range(int(repeats)):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "agents.cli", "--help"], cwd=REPO, check=True,
                       stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)
