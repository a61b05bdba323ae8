"""Benchmark of DeckLanding-v0 (``scripts/benchmark_env.py`` -> ``docs/benchmarks/env.md``).

Measures, in one run on this machine, through the env's public API only:

1. speed (:mod:`.speed`): precomputing one 30-minute record's forecast tables, steps per second
   of a single env with cached and with live forecasts, and vectorised throughput
   (``gymnasium.make_vec`` here; the SB3 DummyVecEnv and SubprocVecEnv rows are measured by
   :mod:`agents.benchmark.vec_speed`, which adds them to the results of :func:`measure` before
   :func:`write_report`: ``deck_env`` does not depend on SB3), each against its target;
2. forecast quality in the env (:mod:`.forecasts`): RMSE of the deck height at the target per
   predictor (shrunk and unshrunk sine and AR, the paper's sine, the baselines), per-DOF against
   deck-point channels, update interval; which predictor is best at the leads the decision needs,
   and where the sine summation loses;
3. calibration of the default physics (:mod:`.calibration`): always-land outcome rates, the
   oracle's unsafe share, the latest clearing wave-off, per condition and hull;
4. the deck-height intervals in the env (:mod:`.intervals`, ``forecast_intervals=True``):
   coverage, width and proper scores on the test split, the calibration of ``p_unsafe``
   (reliability, with a PNG beside the report) and what the fields cost.

The report is rendered by :mod:`.report`.
"""

from __future__ import annotations

import os
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from deck_env.benchmark.calibration import calibration_section, rotorcraft_calibration
from deck_env.benchmark.common import record_sets
from deck_env.benchmark.forecasts import forecast_section, update_interval_section
from deck_env.benchmark.intervals import intervals_section, plot_reliability
from deck_env.benchmark.report import render
from deck_env.benchmark.speed import (
    VECTOR_N_ENVS,
    speed_records,
    speed_section,
    vector_env_kwargs,
    vector_n_steps,
    vector_steps_per_s,
)
from deck_env.motion import CONDITION_NAMES
from predictor._lib.atomic_io import ReportSet, check_writable_file
from predictor._lib.blas import single_threaded_blas

__all__ = [
    "VECTOR_N_ENVS", "default_cache_dir", "measure", "render", "run", "speed_records",
    "vector_env_kwargs", "vector_n_steps", "vector_steps_per_s", "write_report",
]

#: Leads [s] at which the report names the best predictor: about the latest clearing wave-off
#: call (measured in the calibration section) and an earlier call.
DECISION_LEADS = (3.0, 5.0)


def default_cache_dir() -> str:
    """The benchmark's own forecast cache (in the system temp directory)."""
    return os.path.join(tempfile.gettempdir(), "deck-landing-bench-cache")


_T0 = [time.perf_counter()]


def _log(msg: str) -> None:
    """One progress line on stderr (the sections are minutes long; their loops are short)."""
    print(f"env benchmark: {msg} ({time.perf_counter() - _T0[0]:.0f} s)", file=sys.stderr,
          flush=True)


def measure(quick: bool = False, cache_dir: str | None = None) -> dict[str, Any]:
    """Run every measurement (single-threaded BLAS) and return the results."""
    t_start = _T0[0] = time.perf_counter()
    conditions = ("moderate",) if quick else CONDITION_NAMES
    cache_dir = cache_dir or default_cache_dir()
    res: dict[str, Any] = {"quick": quick, "conditions": list(conditions)}
    with single_threaded_blas():
        _log("synthesising records")
        sets = record_sets(conditions, quick)
        _log("speed")
        res["speed"] = speed_section(speed_records(quick), cache_dir, quick)
        predictors = ("sine", "sine-raw", "ar", "mean", "persistence", "none") if quick else (
            "sine", "sine-raw", "ar", "ar-raw", "mean", "persistence", "none")
        _log("forecast quality")
        res["forecast"] = forecast_section(sets, cache_dir, predictors, paper=not quick,
                                           deck_point=("sine-raw",) if quick
                                           else ("sine-raw", "ar-raw"))
        res["update_interval"] = update_interval_section(sets["moderate"], cache_dir,
                                                         "moderate")
        _log("calibration")
        cvn = record_sets(conditions, quick, hull="cvn")
        res["calibration"] = calibration_section(cvn, "cvn", quick)
        res["calibration_ddg51"] = calibration_section(sets, "ddg51", quick)
        res["calibration_rotorcraft"] = {c: rotorcraft_calibration(s["test"], 60 if quick else 300)
                                         for c, s in sets.items()}
        _log("deck-height intervals")
        res["intervals"] = intervals_section(conditions, quick, cache_dir)
    res["decision_lead_s"] = res["calibration"]["moderate"]["latest_wave_off"][
        "latest_ttg_q10_50_90"][1]
    res["decision_leads"] = DECISION_LEADS
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    res["machine"] = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                      f"Python {sys.version.split()[0]}, load average {load:.1f} at the end")
    res["date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    res["run_time_s"] = time.perf_counter() - t_start
    return res


def write_report(res: dict[str, Any], output: str | os.PathLike[str]) -> Path:
    """Write the Markdown report of ``res`` (from :func:`measure`, optionally with more
    ``res["speed"]["vector"]`` rows added by the caller) to ``output``, atomically, with a
    footer giving the run id, version and git revision
    (:class:`predictor._lib.atomic_io.ReportSet`)."""
    out = check_writable_file(output, "report path")
    plot = f"{out.stem}/intervals_reliability.png"
    with ReportSet(out.parent) as rs:
        if "intervals" in res:
            plot_reliability(res["intervals"], rs.path(plot), rs.png_metadata)
        rs.path(out.name).write_text(render(res, plot) + rs.footer(), encoding="utf-8")
    return out


def run(quick: bool = False, output: str | os.PathLike[str] | None = None,
        cache_dir: str | None = None) -> dict[str, Any]:
    """:func:`measure`, then :func:`write_report` to ``output`` (if given; checked first)."""
    if output is not None:
        check_writable_file(output, "report path")
    res = measure(quick=quick, cache_dir=cache_dir)
    if output is not None:
        write_report(res, output)
    return res
