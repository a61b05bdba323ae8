"""The measurements behind :class:`predictor.ARPredictor`'s defaults (run on TRAIN series only).

Selection never looks at the test split (``DEVELOPERS.md``): the caller hands over the train
realizations' series (0-2 of the synthetic records); the tables quoted in ``predictor/ar.py`` come
from these functions. Skill is measured against the window mean of the environment's
``reference_window_s`` (50 s) window at the same origins, the common reference of every
predictor whatever window it is given.

* :func:`variant_sweep`: fresh fits of each variant on ``window_s`` windows spread over every
  series (stabilisation radius and mode, memory);
* :func:`refit_sweep`: the real-time mode (``update`` every ``step_s``) along every series for
  several ``refit_every_s``: skill and CPU time per update;
* :func:`realtime_sweep`: the real-time mode for configurations that each have their own
  window (the long-window sine summation, ``predictor.sine_summation.LONG_WINDOW``, was chosen
  with it on the VALIDATION realizations), all scored at the same origins.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from predictor._lib.progress import Progress, bar
from predictor._lib.rolling_origin import rolling_origin, spread_origins
from predictor.benchmark.series import BenchmarkSeries
from predictor.benchmark.settings import SKILL_LEADS

__all__ = ["mean_reference_errors", "pooled_skill", "realtime_sweep", "refit_sweep",
           "variant_sweep"]


def mean_reference_errors(y: np.ndarray, fs: float, origins: np.ndarray, leads: np.ndarray,
                          window_s: float) -> np.ndarray:
    """``(origins, leads)`` errors of the mean of the ``window_s`` window ending at each origin
    (forecast minus truth, truth linearly interpolated like :func:`predictor.rolling_origin`)."""
    n = int(round(window_s * fs))
    o = np.asarray(origins, dtype=np.int64)
    if o.min() < n - 1:
        raise ValueError(f"origins before sample {n - 1} leave no {window_s:g} s window")
    means = np.array([np.mean(y[i - n + 1 : i + 1]) for i in o])
    t_all = np.arange(y.size) / fs
    truth = np.interp(t_all[o][:, None] + leads[None, :], t_all, y)
    return means[:, None] - truth


def pooled_skill(errors: Sequence[np.ndarray], reference: Sequence[np.ndarray]) -> np.ndarray:
    """``1 - RMSE / RMSE(reference)`` per lead, RMSE pooled over every origin of every series."""
    e = np.concatenate(list(errors))
    r = np.concatenate(list(reference))
    return 1.0 - np.sqrt(np.mean(e**2, axis=0)) / np.sqrt(np.mean(r**2, axis=0))


def _update_costs(cpu: Mapping[Any, Sequence[np.ndarray]]) -> dict[str, dict[Any, Any]]:
    """Mean and median CPU ms per update and the number of updates, per key of ``cpu``
    (each a list of per-series arrays of CPU seconds)."""
    return {"update_ms_mean": {v: float(np.mean(np.concatenate(c))) * 1e3
                               for v, c in cpu.items()},
            "update_ms_median": {v: float(np.median(np.concatenate(c))) * 1e3
                                 for v, c in cpu.items()},
            "n_updates": {v: int(sum(x.size for x in c)) for v, c in cpu.items()}}


def _channels(series: Sequence[BenchmarkSeries]) -> list[str]:
    return list(dict.fromkeys(s.channel for s in series))


def variant_sweep(series: Sequence[BenchmarkSeries], variants: Mapping[str, Callable[[], Any]],
                  *, window_s: float = 600.0, reference_window_s: float = 50.0,
                  leads: Sequence[float] = SKILL_LEADS, windows_per_series: int = 12,
                  progress: bool = False) -> dict[str, Any]:
    """Skill per ``(channel, variant)`` of fresh fits on ``window_s`` windows (the same origins
    for every variant), and the median fit time per variant [ms CPU]."""
    lt = np.asarray(leads, dtype=np.float64)
    errs: dict[tuple[str, str], list[np.ndarray]] = {}
    refs: dict[str, list[np.ndarray]] = {}
    cpu: dict[str, list[float]] = {}
    jobs = [(s, name) for s in series for name in variants]
    for s, name in bar(jobs, "AR variants", len(jobs), progress):
        n_win = int(round(window_s * s.fs))
        org = spread_origins(s.n_samples, n_win, int(math.ceil(lt[-1] * s.fs)),
                             windows_per_series)
        r = rolling_origin(variants[name](), s.values, s.fs, window_s, lt, origins=org)
        errs.setdefault((s.channel, name), []).append(r.errors)
        cpu.setdefault(name, []).extend(r.cpu_time_s.tolist())
        if name == next(iter(variants)):
            refs.setdefault(s.channel, []).append(
                mean_reference_errors(s.values, s.fs, org, lt, reference_window_s))
    return {"leads": lt,
            "skill": {k: pooled_skill(v, refs[k[0]]) for k, v in errs.items()},
            "n_windows": {k: int(sum(e.shape[0] for e in v)) for k, v in errs.items()},
            "fit_ms": {k: float(np.median(v)) * 1e3 for k, v in cpu.items()},
            "channels": _channels(series)}


def refit_sweep(series: Sequence[BenchmarkSeries], factory: Callable[[float | None], Any],
                refit_every_s: Sequence[float | None], *, window_s: float = 600.0,
                reference_window_s: float = 50.0, duration_s: float | None = None,
                step_s: float = 0.5, leads: Sequence[float] = SKILL_LEADS,
                progress: bool = False) -> dict[str, Any]:
    """The real-time mode: ``factory(refit_every_s)`` fitted once on each series' first window,
    then updated every ``step_s`` for ``duration_s`` (``None``: to the series' end); skill per
    ``(channel, refit_every_s)`` and mean / median CPU ms per update over all series."""
    lt = np.asarray(leads, dtype=np.float64)
    errs: dict[tuple[str, Any], list[np.ndarray]] = {}
    refs: dict[str, list[np.ndarray]] = {}
    cpu: dict[Any, list[np.ndarray]] = {}
    jobs = [(s, v) for s in series for v in refit_every_s]
    for s, v in bar(jobs, "AR refit interval", len(jobs), progress):
        n_win = int(round(window_s * s.fs))
        step = max(1, int(round(step_s * s.fs)))
        first, last = n_win - 1, s.n_samples - 1 - int(math.ceil(lt[-1] * s.fs))
        if duration_s is not None:
            last = min(last, first + int(round(duration_s * s.fs)))
        org = np.arange(first, last + 1, step)
        r = rolling_origin(factory(v), s.values, s.fs, window_s, lt, origins=org, mode="update")
        errs.setdefault((s.channel, v), []).append(r.errors)
        cpu.setdefault(v, []).append(r.cpu_time_s[1:])
        if v == refit_every_s[0]:
            refs.setdefault(s.channel, []).append(
                mean_reference_errors(s.values, s.fs, org, lt, reference_window_s))
    return {"leads": lt,
            "skill": {k: pooled_skill(e, refs[k[0]]) for k, e in errs.items()},
            **_update_costs(cpu), "channels": _channels(series)}


def realtime_sweep(series: Sequence[BenchmarkSeries],
                   configs: Mapping[str, tuple[Callable[[], Any], float]], *,
                   reference_window_s: float = 50.0, duration_s: float | None = None,
                   step_s: float = 0.5, leads: Sequence[float] = SKILL_LEADS,
                   progress: bool = False) -> dict[str, Any]:
    """The real-time mode of each ``configs[name] = (factory, window_s)``: fitted on the window
    ending at the first origin, then updated every ``step_s`` for ``duration_s`` (``None``: to
    the series' end). Every configuration is scored at the same origins (the first one leaves
    room for the longest window), so their skills are paired. Returns skill per ``(channel,
    name)``, CPU ms per start-up fit and mean / median CPU ms per update per ``name``."""
    if not configs:
        raise ValueError("configs is empty: give at least one (factory, window_s)")
    lt = np.asarray(leads, dtype=np.float64)
    longest = max(float(w) for _, w in configs.values())
    errs: dict[tuple[str, str], list[np.ndarray]] = {}
    refs: dict[str, list[np.ndarray]] = {}
    cpu: dict[str, list[np.ndarray]] = {}
    fit: dict[str, list[float]] = {}
    with Progress(len(series) * len(configs), "real-time sweep", progress, unit="runs",
                  every_s=30.0) as shown:
        for s in series:
            org = _sweep_origins(s, longest, lt, duration_s, step_s)
            refs.setdefault(s.channel, []).append(
                mean_reference_errors(s.values, s.fs, org, lt, reference_window_s))
            for name, (factory, window_s) in configs.items():
                r = rolling_origin(factory(), s.values, s.fs, float(window_s), lt, origins=org,
                                   mode="update")
                errs.setdefault((s.channel, name), []).append(r.errors)
                fit.setdefault(name, []).append(float(r.cpu_time_s[0]))
                cpu.setdefault(name, []).append(r.cpu_time_s[1:])
                shown.update()
    return {"leads": lt,
            "skill": {k: pooled_skill(e, refs[k[0]]) for k, e in errs.items()},
            "fit_ms_median": {v: float(np.median(c)) * 1e3 for v, c in fit.items()},
            **_update_costs(cpu), "channels": _channels(series)}


def _sweep_origins(s: BenchmarkSeries, window_s: float, lt: np.ndarray,
                   duration_s: float | None, step_s: float) -> np.ndarray:
    """Origins ``step_s`` apart from the end of the first ``window_s`` window of ``s``, for
    ``duration_s`` (``None``: as far as the longest lead allows)."""
    step = max(1, int(round(step_s * s.fs)))
    first = int(round(window_s * s.fs)) - 1
    last = s.n_samples - 1 - int(math.ceil(lt[-1] * s.fs))
    if duration_s is not None:
        last = min(last, first + int(round(duration_s * s.fs)))
    if last < first:
        raise ValueError(f"series {s.condition}/{s.realization}/{s.channel} ({s.n_samples} "
                         f"samples at {s.fs:g} Hz) is too short for a {window_s:g} s window "
                         f"and {lt[-1]:g} s of lead")
    return np.arange(first, last + 1, step)
