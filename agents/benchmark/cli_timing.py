"""How long the command-line's main job takes: ``deck-landing evaluate`` timed as a user runs it.

:func:`run` times each of :data:`RUNS` in a subprocess (``python -m agents.cli evaluate ...``,
single-threaded BLAS as every CLI command), from a *cold* cache (a fresh temporary cache
directory: every forecast table and shrinkage weight computed) or a *warm* one (the cache the
previous cold run of the same command filled), and reads each run's stage times from the
``results.json`` it writes (under its report folder). :func:`write` turns the measurements into
``docs/benchmarks/cli.md`` and ``cli.json``; the README quotes its times from that JSON
(``tests/test_readme.py`` checks that it does).

The target (issue 22): the defaults within :data:`TARGET_S` on this 2-core machine from a cold
cache. The load average before and after each run is recorded: a time measured beside other
work is not the command's.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

#: The defaults of ``deck-landing evaluate`` from a cold cache must finish within this [s].
TARGET_S = 600.0


@dataclass(frozen=True)
class TimedRun:
    """One command to time: its ``name``, the ``evaluate`` arguments after ``-o`` and
    ``--cache-dir``, and whether it starts from a ``cold`` cache (else it reuses the cache of
    the previous cold run of the same arguments)."""

    name: str
    args: tuple[str, ...]
    cold: bool


#: What is timed, in order (each warm run follows the cold run it reuses).
RUNS: tuple[TimedRun, ...] = (
    TimedRun("evaluate --quick, cold cache", ("--quick",), True),
    TimedRun("evaluate --quick, warm cache", ("--quick",), False),
    TimedRun("evaluate (defaults), cold cache", (), True),
)


@dataclass
class Timing:
    """A run's measured wall time [s], its stage times (``results.json`` ``timings_s``) and the
    1-minute load average before and after."""

    name: str
    command: str
    cold: bool
    wall_s: float
    stages_s: dict[str, float] = field(default_factory=dict)
    load_before: float = float("nan")
    load_after: float = float("nan")


def _load() -> float:
    try:
        return float(os.getloadavg()[0])
    except OSError:  # pragma: no cover - not on this platform
        return float("nan")


def time_command(argv: Sequence[str], log: Callable[[str], None] = print) -> tuple[float, str]:
    """Run ``python -m agents.cli *argv`` and return (wall time [s], its stderr tail); a
    ``RuntimeError`` with that tail when it fails."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "agents.cli", *argv], capture_output=True,
                          text=True, check=False)
    wall = time.perf_counter() - t0
    tail = "\n".join((proc.stderr or "").strip().splitlines()[-5:])
    if proc.returncode != 0:
        raise RuntimeError(f"`deck-landing {' '.join(argv)}` failed (exit {proc.returncode}):\n"
                           f"{tail}")
    log(f"`deck-landing {' '.join(argv)}`: {wall:.0f} s")
    return wall, tail


def run(runs: Sequence[TimedRun] = RUNS, *, workdir: str | os.PathLike[str] | None = None,
        log: Callable[[str], None] = print) -> list[Timing]:
    """Time each of ``runs`` (module docstring) in ``workdir`` (default: a temporary directory,
    removed after)."""
    from agents.benchmark.reports import REPORT_SUBDIR

    with tempfile.TemporaryDirectory(prefix="deck-landing-cli-timing-") as tmp:
        root = Path(workdir) if workdir is not None else Path(tmp)
        caches: dict[tuple[str, ...], Path] = {}
        out: list[Timing] = []
        for i, r in enumerate(runs):
            if r.cold:
                caches[r.args] = root / f"cache-{i}"
            elif r.args not in caches:
                raise ValueError(f"{r.name!r}: a warm run needs a cold run of the same "
                                 "arguments before it")
            output = root / f"out-{i}"
            argv = ["evaluate", *r.args, "-o", str(output), "--cache-dir", str(caches[r.args])]
            log(f"timing {r.name} ...")
            before = _load()
            wall, _ = time_command(argv, log)
            results = json.loads((output / REPORT_SUBDIR / "results.json").read_text())
            stages = {k: float(v) for k, v in (results.get("timings_s") or {}).items()}
            out.append(Timing(r.name, "deck-landing " + " ".join(["evaluate", *r.args]),
                              r.cold, wall, stages, before, _load()))
        return out


def summary(timings: Sequence[Timing]) -> dict[str, Any]:
    """The measurements as plain data, with the target's verdict: ``target_met`` when the
    defaults' cold run finished within :data:`TARGET_S` (``None`` when it was not timed)."""
    from predictor._lib.provenance import provenance

    by_name = {t.name: t for t in timings}
    default = by_name.get("evaluate (defaults), cold cache")
    return {"target_s": TARGET_S,
            "target_met": None if default is None else default.wall_s <= TARGET_S,
            "runs": [asdict(t) for t in timings],
            "cpu_count": os.cpu_count(),
            "provenance": provenance()}


def markdown(data: dict[str, Any]) -> str:
    """The report (``docs/benchmarks/cli.md``) from :func:`summary`'s data."""
    from predictor._lib.blas import blas_line

    lines = ["# How long `deck-landing evaluate` takes", "",
             "Generated by `python scripts/time_cli.py` (do not edit by hand): each command run "
             "as a user runs it, in a subprocess, from a cold cache (a fresh cache directory: "
             "every forecast table computed) or a warm one (the previous run's).", "",
             f"Machine: {data['cpu_count']} cores, {data['provenance'].get('cpu')}, Python "
             f"{data['provenance'].get('python')}, BLAS {blas_line()}, revision "
             f"{data['provenance'].get('git_revision')}"
             + (" (with uncommitted changes)" if data["provenance"].get("git_dirty") else "")
             + ".", "",
             "| command | cache | wall time [s] | wall time [min] | stages [s] | load before "
             "/ after |", "|---|---|---|---|---|---|"]
    for t in data["runs"]:
        stages = ", ".join(f"{k} {v:.0f}" for k, v in t["stages_s"].items()) or "-"
        lines.append(f"| `{t['command']}` | {'cold' if t['cold'] else 'warm'} | "
                     f"{t['wall_s']:.0f} | {t['wall_s'] / 60:.1f} | {stages} | "
                     f"{t['load_before']:.2f} / {t['load_after']:.2f} |")
    met = data["target_met"]
    verdict = ("not timed" if met is None else "**met**" if met else "**not met**")
    lines += ["", f"Target: `deck-landing evaluate` (defaults) within {data['target_s']:.0f} s "
              f"from a cold cache on this machine: {verdict}.", "",
              "A load average above the core count before or after a run means other work "
              "shared the machine, and the time is not the command's alone.", ""]
    return "\n".join(lines)


def write(data: dict[str, Any], output_dir: str | os.PathLike[str]) -> dict[str, Path]:
    """Write ``cli.md`` and ``cli.json`` into ``output_dir`` as one report set."""
    from predictor._lib.atomic_io import ReportSet
    from predictor._lib.jsonable import to_jsonable

    with ReportSet(output_dir) as rs:
        rs.path("cli.md").write_text(markdown(data), encoding="utf-8")
        rs.path("cli.json").write_text(json.dumps(to_jsonable(data), indent=1) + "\n",
                                       encoding="utf-8")
    return {"markdown": rs.target("cli.md"), "json": rs.target("cli.json")}
