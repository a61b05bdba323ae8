"""Section 10: section 7's predictors on measured (noisy) motion (issue 24, item 5).

The caller gives the test records' series as the ship's motion reference unit measures them
(``agents.commands.predictor`` measures the records with the environment's sensor model,
``deck_env.motion.measure``), paired by ``(record, channel)`` with the true series of the main
input. Every row of section 7 (but the AR's long-window mean) runs as there (real time, fitted
once then updated every 0.5 s, the windows section 7 used; the ``shrunk X`` rows with section
7's weights, fitted on TRUE train motion; the ``shrunk X, online`` rows learning from the
measured record as the environment's would) on the MEASURED series, and is scored twice:

* against the **true** future (what the aircraft meets): ``1 - RMSE(f - y_true) /
  RMSE(m - y_true)``;
* against the **measured** future (what the predictor's own error looks like on board):
  ``1 - RMSE(f - y_meas) / RMSE(m - y_meas)``;

``m`` the mean of the 50 s window of the MEASURED series (the reference forecast on board). The
same rows on the true series at the same origins (``noise-free``) are the comparison. Intervals:
section 7's block bootstrap (:func:`~predictor.benchmark.longmem.pooled_block_skill`, the same
resamples for every row and both futures).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from predictor._lib.progress import bar
from predictor.benchmark.longmem import (
    BLOCK_S,
    N_BOOT,
    block_sums,
    pooled_block_skill,
    scoring_origins,
    section_forecasts,
)
from predictor.benchmark.series import SeriesSet, record_label
from predictor.benchmark.settings import (
    ENV_WINDOW_S,
    LONG_MEAN,
    SHRUNK_BASES,
    SKILL_CHANNELS,
    SKILL_LEADS,
    Budget,
)
from predictor.benchmark.tuning import mean_reference_errors

__all__ = ["FUTURES", "measured_errors", "noise_section"]

#: The futures every row is scored against, in the report's order.
FUTURES = ("true", "measured", "noise-free")


def _future(y: np.ndarray, fs: float, origins: np.ndarray, leads: np.ndarray) -> np.ndarray:
    t_all = np.arange(y.size) / fs
    return np.interp(t_all[origins][:, None] + leads[None, :], t_all, y)


def measured_errors(forecasts: dict[str, np.ndarray], y_true: np.ndarray,
                    y_meas: np.ndarray, fs: float, origins: np.ndarray
                    ) -> dict[str, dict[str, np.ndarray]]:
    """``{"true" | "measured": {row: errors (origins, SKILL_LEADS)}}`` of forecasts made from
    the measured series ``y_meas``, against the true and the measured future (truth linearly
    interpolated, as :func:`predictor.rolling_origin`); the 50 s window mean of ``y_meas``
    under ``"reference"`` in both."""
    leads = np.asarray(SKILL_LEADS)
    fut_t = _future(y_true, fs, origins, leads)
    fut_m = _future(y_meas, fs, origins, leads)
    ref_m = mean_reference_errors(y_meas, fs, origins, leads, ENV_WINDOW_S)
    out: dict[str, dict[str, np.ndarray]] = {
        "true": {n: f - fut_t for n, f in forecasts.items()},
        "measured": {n: f - fut_m for n, f in forecasts.items()},
    }
    out["true"]["reference"] = ref_m + (fut_m - fut_t)  # the measured window's mean - truth
    out["measured"]["reference"] = ref_m
    return out


def _pairs(noisy: SeriesSet, truth: SeriesSet, budget: Budget) -> list[Any]:
    """The measured test records (in ``budget.noise_realizations`` and the test split) with
    their true series; ``ValueError`` naming a record or channel that does not pair up."""
    keep = [r for r in noisy.records if r[1] in budget.noise_realizations
            and r[1] in budget.test_realizations]
    for r in keep:
        if r not in truth.records:
            raise ValueError(f"measured series of record {record_label(r)} have no true "
                             "series in the benchmark input")
        for ch in SKILL_CHANNELS:
            a, b = noisy.series(r, ch), truth.series(r, ch)
            if a.fs != b.fs or a.n_samples != b.n_samples:
                raise ValueError(f"record {record_label(r)} {ch}: the measured series has "
                                 f"{a.n_samples} samples at {a.fs:g} Hz, the true one "
                                 f"{b.n_samples} at {b.fs:g} Hz")
    return keep


def noise_section(noisy: SeriesSet | None, truth: SeriesSet, budget: Budget, progress: bool,
                  longmem: dict[str, Any] | None, noisy_skipped: str | None = None
                  ) -> dict[str, Any]:
    """Section 10's measurements (module docstring), or ``{"skipped": reason}``: per channel and
    row, ``skill[(channel, row, future)]`` and ``boot[...]`` for the :data:`FUTURES`; measured
    records outside ``budget.noise_realizations`` and the test split are listed in
    ``not_scored`` (the report names them)."""
    if noisy is None:
        return {"skipped": noisy_skipped or "no measured (noisy) series were given"}
    lm = (longmem or {}).get("test", {"skipped": "section 7 was not measured"})
    if "skipped" in lm:
        return {"skipped": f"section 7's test part (its windows and weights): {lm['skipped']}"}
    records = _pairs(noisy, truth, budget)
    if not records:
        return {"skipped": f"no measured series of the test realizations "
                f"{budget.noise_realizations} (records given: "
                f"{', '.join(record_label(r) for r in noisy.records)})"}
    duration = budget.noise_duration_s
    if budget.longmem_duration_s is not None:
        duration = (budget.longmem_duration_s if duration is None
                    else min(duration, budget.longmem_duration_s))
    windows = dict(lm["windows"])
    w_max = max(windows.values())
    out: dict[str, Any] = {"records": [record_label(r) for r in records],
                           "not_scored": [record_label(r) for r in noisy.records
                                          if r not in records],
                           "sources": noisy.sources(), "channels": list(SKILL_CHANNELS),
                           "windows": windows, "duration_s": duration, "leads": np.asarray(
                               SKILL_LEADS), "block_s": BLOCK_S, "n_boot": N_BOOT,
                           "futures": FUTURES, "skill": {}, "boot": {}, "n_origins": {},
                           "methods": [], "noise_rms": {}}
    jobs = [(ch, r) for ch in SKILL_CHANNELS for r in records]
    sums: dict[tuple[str, str, str], list[np.ndarray]] = {}
    for ch, r in bar(jobs, "section 10: measured motion", len(jobs), progress):
        fs = truth.fs(r)
        y_t, y_m = truth.get(r, ch), noisy.get(r, ch)
        org = scoring_origins(y_t.size, fs, w_max, None, duration)
        weights = {b: lm["weights"][(ch, b)] for b in SHRUNK_BASES}
        noisy_f, _ = section_forecasts(y_m, fs, org, windows, weights)
        clean_f, _ = section_forecasts(y_t, fs, org, windows, weights)
        errs = measured_errors(noisy_f, y_t, y_m, fs, org)
        errs["noise-free"] = measured_errors(clean_f, y_t, y_t, fs, org)["true"]
        for fut, rows in errs.items():
            for name, e in rows.items():
                sums.setdefault((ch, name, fut), []).append(block_sums(e, org, fs))
        out["n_origins"][ch] = out["n_origins"].get(ch, 0) + int(org.size)
        out["noise_rms"][(record_label(r), ch)] = float(np.sqrt(np.mean((y_m - y_t) ** 2)))
        if not out["methods"]:  # section 7's rows but the AR's long-window mean
            out["methods"] = [n for n in noisy_f if n != LONG_MEAN]
    for ch in SKILL_CHANNELS:
        for fut in FUTURES:
            ref = np.concatenate(sums[(ch, "reference", fut)])
            for name in out["methods"]:
                point, boot = pooled_block_skill(np.concatenate(sums[(ch, name, fut)]), ref)
                out["skill"][(ch, name, fut)] = point
                out["boot"][(ch, name, fut)] = boot
    return out
