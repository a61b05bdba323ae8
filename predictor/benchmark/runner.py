"""Run the predictor benchmark: measure inside single-threaded BLAS, then write the report.

:func:`measure` computes every section (no files); :func:`write_report` writes
``predictor.md`` and its PNGs atomically; :func:`run` checks the output directory, does both and
returns the measurements.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import predictor.benchmark.compute as m
from predictor._lib.atomic_io import ReportSet, check_writable_dir
from predictor._lib.blas import blas_threads, single_threaded_blas
from predictor._lib.progress import log_steps
from predictor.benchmark.ar_guards import ar_guards_section
from predictor.benchmark.calibration import calibration_section
from predictor.benchmark.longmem import longmem_section
from predictor.benchmark.noise import noise_section
from predictor.benchmark.predictability import predictability_section
from predictor.benchmark.report import render
from predictor.benchmark.series import BenchmarkSeries, SeriesSet
from predictor.benchmark.settings import (
    FULL,
    MEASURED_CHANNELS,
    QUICK,
    SKILL_CHANNELS,
    SYNTHETIC_CHANNELS,
    Budget,
)

__all__ = ["REPORT_NAME", "check_output_dir", "machine_info", "measure", "run",
           "split_validation", "write_report"]

#: The report's file name inside the output directory; its figures go to ``predictor/``.
REPORT_NAME = "predictor.md"
FIG_DIR = "predictor"


def machine_info() -> dict[str, str]:
    """CPU, core count, versions and platform for the report header."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy

    return {"cpu": cpu, "cores": str(os.cpu_count()), "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__,
            "platform": platform.platform()}


def _load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _ar_orders(fs: float) -> dict[str, int]:
    """The default AR's order on a 50 s window and on its own ``history_s`` at ``fs``."""
    from predictor import ARPredictor

    p = ARPredictor()
    return {f"{w:g} s": int(ARPredictor().fit(np.zeros(int(round(w * fs))), fs).order_)
            for w in (50.0, float(p.history_s))}


def _data_info(data: SeriesSet) -> dict[str, Any]:
    durations = [s.duration_s for s in data]
    fs = sorted({data.fs(r) for r in data.records})
    return {"source": ", ".join(data.sources()) or "the given series",
            "conditions": data.conditions(), "realizations": data.realizations(),
            "duration_s": (min(durations), max(durations)),
            "fs": ", ".join(f"{f:g}" for f in fs), "descriptions": data.descriptions(),
            "ar_orders": _ar_orders(fs[0])}


def _as_set(series: SeriesSet | Sequence[BenchmarkSeries], pairs: Sequence[tuple[str, str]],
            what: str) -> SeriesSet:
    data = series if isinstance(series, SeriesSet) else SeriesSet(series)
    data.require(pairs, what)
    return data


def split_validation(data: SeriesSet, budget: Budget) -> tuple[SeriesSet, SeriesSet | None]:
    """``(main, validation)``: the records of the calibration (validation) realizations
    (``budget.calibration_realizations``) go to section 8 only; the others to every section."""
    cal = set(budget.calibration_realizations)
    main = [s for s in data if s.realization not in cal]
    val = [s for s in data if s.realization in cal]
    if not main:
        raise ValueError(f"every synthetic record given is a calibration (validation) record "
                         f"(realizations {sorted(cal)}); sections 1-7 need others")
    return SeriesSet(main), (SeriesSet(val) if val else None)


def measure(series: SeriesSet | Sequence[BenchmarkSeries], budget: Budget = QUICK, *,
            hakusan: SeriesSet | Sequence[BenchmarkSeries] | None = None,
            hakusan_skipped: str | None = None, progress: bool = True,
            noisy: SeriesSet | Sequence[BenchmarkSeries] | None = None,
            noisy_skipped: str | None = None) -> dict[str, Any]:
    """Every section's measurements, under single-threaded BLAS (``run_time_s``: how long).

    ``series`` are the synthetic records' series (every record must provide
    :data:`~predictor.benchmark.settings.SYNTHETIC_CHANNELS`); those of the calibration
    (validation) realizations, ``budget.calibration_realizations``, are used by section 8 only
    (:func:`split_validation`; without them section 8's synthetic part says it was skipped);
    ``hakusan`` the measured record's
    (:data:`~predictor.benchmark.settings.MEASURED_CHANNELS`), or ``None`` with the reason in
    ``hakusan_skipped`` (the report says the section was skipped and why). ``noisy``: test
    records' series as the ship's sensor measures them (the same records, channels
    :data:`~predictor.benchmark.settings.SKILL_CHANNELS`, samples and rates as their true
    series in ``series``; section 10), or ``None`` with the reason in ``noisy_skipped``.
    """
    t0 = time.perf_counter()
    data, validation = split_validation(
        _as_set(series, SYNTHETIC_CHANNELS, "synthetic benchmark series"), budget)
    measured = None if hakusan is None else _as_set(hakusan, MEASURED_CHANNELS,
                                                    "HAKUSAN benchmark series")
    if measured is not None and len(measured.records) != 1:
        raise ValueError(f"HAKUSAN benchmark series must come from one record, got "
                         f"{len(measured.records)}")
    if measured is None and not hakusan_skipped:
        hakusan_skipped = "no HAKUSAN series were given"
    sensor = None if noisy is None else _as_set(
        noisy, [(ch, "displacement") for ch in SKILL_CHANNELS], "measured (noisy) series")
    res: dict[str, Any] = {"quick": budget != FULL, "budget": budget, "machine": machine_info(),
                           "data": {**_data_info(data), "validation_realizations": (
                               [] if validation is None else validation.realizations())},
                           "load_start": _load_average(),
                           "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M")}
    sections: list[tuple[str, Callable[[], Any]]] = [
        ("sweep", lambda: m.sines_sweep(data, budget, progress)),
        ("case400", lambda: m.case_400(data, budget)),
        ("fig11", lambda: m.fig11(data, budget, progress)),
        ("table1", lambda: m.table1(data, budget, progress)),
        ("skill", lambda: m.skill_section(data, budget, progress)),
        ("realtime", lambda: m.realtime_section(data, budget, progress)),
        ("polish", lambda: m.polish_section(data, budget)),
        ("hakusan", lambda: ({"skipped": hakusan_skipped} if measured is None
                             else m.hakusan_section(measured, budget, progress))),
        ("longmem", lambda: longmem_section(data, budget, progress, measured, hakusan_skipped)),
        ("calibration", lambda: calibration_section(data, validation, budget, progress, measured,
                                                    hakusan_skipped, res.get("longmem"))),
        ("predictability", lambda: predictability_section(data, budget, progress, measured,
                                                          hakusan_skipped, res.get("longmem"))),
        ("ar_guards", lambda: ar_guards_section(data, budget, progress)),
        ("noise", lambda: noise_section(sensor, data, budget, progress, res.get("longmem"),
                                        noisy_skipped)),
    ]
    with single_threaded_blas():
        res["machine"]["blas_threads"] = blas_threads()
        for name, fn in log_steps(sections, "predictor benchmark", len(sections), progress):
            res[name] = fn()
    res["load_end"] = _load_average()
    res["run_time_s"] = time.perf_counter() - t0
    return res


def write_report(res: Mapping[str, Any], output_dir: str | os.PathLike[str]) -> Path:
    """Write ``<output_dir>/predictor.md`` and its PNGs (``<output_dir>/predictor/``) as one
    :class:`~predictor._lib.atomic_io.ReportSet`: nothing is replaced until every file is complete,
    and the report's footer and every PNG carry one run id (with the version and git
    revision)."""
    from predictor.benchmark.plots import plot_all

    out_dir = Path(output_dir)
    with ReportSet(out_dir) as rs:
        plot_all(res, rs.dir(FIG_DIR))
        rs.path(REPORT_NAME).write_text(render(res, FIG_DIR) + rs.footer(), encoding="utf-8")
    return out_dir / REPORT_NAME


def check_output_dir(output_dir: str | os.PathLike[str]) -> Path:
    """Create ``output_dir`` (and its figure directory) and check both take a file
    (:func:`predictor._lib.atomic_io.check_writable_dir`), before any long work; ``ValueError``
    naming the directory otherwise."""
    out = Path(output_dir)
    for d in (out, out / FIG_DIR):
        check_writable_dir(d)
    report = out / REPORT_NAME
    if report.exists() and not report.is_file():
        raise ValueError(f"report path {report} exists and is not a file")
    return out


def run(series: SeriesSet | Sequence[BenchmarkSeries], *, quick: bool = False,
        budget: Budget | None = None, output_dir: str | os.PathLike[str] = "docs/benchmarks",
        hakusan: SeriesSet | Sequence[BenchmarkSeries] | None = None,
        hakusan_skipped: str | None = None, progress: bool = True,
        noisy: SeriesSet | Sequence[BenchmarkSeries] | None = None,
        noisy_skipped: str | None = None) -> dict[str, Any]:
    """Measure (``budget``, default ``QUICK`` if ``quick`` else ``FULL``) and write the report.

    Returns the measurements (:func:`measure`) with ``report``, the Markdown path, added.
    """
    out = check_output_dir(output_dir)
    budget = budget if budget is not None else (QUICK if quick else FULL)
    res = measure(series, budget, hakusan=hakusan, hakusan_skipped=hakusan_skipped,
                  progress=progress, noisy=noisy, noisy_skipped=noisy_skipped)
    res["report"] = write_report(res, out)
    return res
