"""Section 9: how predictable the synthetic test seas are against HAKUSAN, one protocol for both.

Issue 19, item 7. Every series, synthetic (the test realizations' heave, roll, pitch and
``deck_z``) or measured (HAKUSAN's roll and pitch), goes through the same
:class:`~predictor.benchmark.settings.PredictabilityProtocol`:

* sampled at ``fs_hz`` (1 Hz): every k-th sample, as a 1 Hz logger would record it (HAKUSAN's
  rate). No filter: the share of the variance above the new Nyquist frequency, from the
  native-rate Welch spectrum, is measured and reported (:func:`power_above`);
* the spectral bandwidth ``nu`` of the 1 Hz series (:mod:`predictor.benchmark.bandwidth`);
* held-out forecasts at ``lead_s`` (10 s) from origins every ``stride_s`` seconds on the
  synthetic records, ``measured_stride_s`` on the measured one, that leave ``history_s``
  (500 s) before them, each predictor fitted on that history only:
  ``best linear``, section 7's bound estimator (least squares of the future on ``memory_s`` of
  block means at the AR's rate, :func:`predictor.benchmark.bound.held_out_linear_errors`), and
  ``AR``, the default :class:`predictor.ARPredictor` refitted at every origin;
* skill ``1 - MSE / MSE(reference)``, the reference the mean of the ``reference_window_s``
  (50 s) window ending at the origin, pooled over a condition's test records; 95 % percentile
  bootstrap over blocks of :data:`~predictor.benchmark.longmem.BLOCK_S` seconds of origins
  (:func:`~predictor.benchmark.longmem.pooled_block_skill`; seed 0 for the synthetic records, 1
  for HAKUSAN, so the two resamplings are independent).

The main protocol's figure the first target asks for (the AR's 10 s skill on ``deck_z`` in the
report's section 7: 20 Hz, real-time updates, the AR's own history) is computed per condition
from section 7's per-record sums (:func:`main_protocol`), not measured again.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from predictor import ARPredictor
from predictor._lib.progress import bar
from predictor._lib.rolling_origin import rolling_origin
from predictor.benchmark.bandwidth import spectral_bandwidth, welch_psd
from predictor.benchmark.bound import held_out_linear_errors
from predictor.benchmark.longmem import BLOCK_S, N_BOOT, block_sums, pooled_block_skill
from predictor.benchmark.series import RecordKey, SeriesSet, record_label
from predictor.benchmark.settings import (
    CONDITIONS,
    SKILL_CHANNELS,
    Budget,
    PredictabilityProtocol,
)
from predictor.benchmark.tuning import mean_reference_errors

__all__ = [
    "MEASURED",
    "ROWS",
    "group_skill",
    "main_protocol",
    "measure_series",
    "power_above",
    "predictability_section",
    "protocol_origins",
    "sample_at",
]

#: The forecasters of section 9, in the report's order.
ROWS = ("best linear", "AR")
#: HAKUSAN's channels in section 9.
MEASURED = ("roll", "pitch")
#: Bootstrap seeds: synthetic records, measured record (independent resamplings).
SEEDS = {"synthetic": 0, "measured": 1}


def sample_at(y: Sequence[float], fs: float, target_fs: float) -> np.ndarray:
    """Every ``fs / target_fs``-th sample of ``y`` from the first (``ValueError`` unless that is a
    whole number >= 1)."""
    ratio = float(fs) / float(target_fs)
    k = int(round(ratio))
    if k < 1 or abs(ratio - k) > 1e-9 * ratio:
        raise ValueError(f"cannot sample a {fs:g} Hz series at {target_fs:g} Hz: the ratio "
                         f"{ratio:g} is not a whole number")
    return np.asarray(y, dtype=np.float64)[::k]


def power_above(y: Sequence[float], fs: float, f_cut: float, segment_s: float,
                overlap: float) -> float:
    """The share of ``y``'s Welch spectrum (above 0 Hz) at frequencies above ``f_cut`` [Hz]."""
    f, s, _ = welch_psd(y, fs, segment_s, overlap)
    total = float(np.sum(s[f > 0]))
    return float(np.sum(s[f > f_cut]) / total) if total > 0 else 0.0


def protocol_origins(n: int, protocol: PredictabilityProtocol, stride_s: float) -> np.ndarray:
    """Origins (sample indices at ``protocol.fs_hz``) of a series of ``n`` samples: every
    ``stride_s`` from the first that leaves ``history_s`` to the last that leaves ``lead_s``."""
    fs = protocol.fs_hz
    first = int(round(protocol.history_s * fs)) - 1
    last = n - 1 - int(round(protocol.lead_s * fs))
    if last < first:
        raise ValueError(f"a series of {n} samples at {fs:g} Hz is too short for a "
                         f"{protocol.history_s:g} s history and a {protocol.lead_s:g} s lead")
    return np.arange(first, last + 1, max(1, int(round(stride_s * fs))))


def measure_series(y: Sequence[float], fs: float, protocol: PredictabilityProtocol,
                   stride_s: float) -> dict[str, Any]:
    """One series under the protocol, origins ``stride_s`` apart: ``nu`` (and the Welch
    segments averaged), ``sd`` (the series' standard deviation, its units), the share of the
    native spectrum above the new Nyquist frequency (``None`` at the protocol's rate), and
    per-block sums of squared errors at the lead of each of :data:`ROWS` and of the
    reference."""
    f1 = protocol.fs_hz
    y1 = sample_at(y, fs, f1)
    f, s, n_seg = welch_psd(y1, f1, protocol.welch_segment_s, protocol.welch_overlap)
    org = protocol_origins(y1.size, protocol, stride_s)
    leads = np.array([protocol.lead_s])
    ar = ARPredictor()
    errors = {
        "best linear": held_out_linear_errors(y1, f1, org, leads, protocol.history_s,
                                              protocol.memory_s, ar.fit_rate_hz),
        "AR": rolling_origin(ar, y1, f1, protocol.history_s, leads, origins=org).errors,
        "reference": mean_reference_errors(y1, f1, org, leads, protocol.reference_window_s),
    }
    aliased = (None if float(fs) == f1 else
               power_above(y, fs, f1 / 2, protocol.welch_segment_s, protocol.welch_overlap))
    return {"nu": spectral_bandwidth(f, s), "sd": float(np.std(y1)), "n_segments": int(n_seg),
            "n_origins": int(org.size), "aliased": aliased,
            "sums": {k: block_sums(e, org, f1) for k, e in errors.items()}}


def group_skill(parts: Sequence[Mapping[str, Any]], seed: int,
                n_boot: int = N_BOOT) -> dict[str, Any]:
    """Pooled skill (``1 - MSE / MSE(reference)``) of each of :data:`ROWS` over the series
    measured by :func:`measure_series` and its bootstrap replicates, same resamples per row."""
    ref = np.concatenate([p["sums"]["reference"] for p in parts])
    skill, boot = {}, {}
    for row in ROWS:
        point, reps = pooled_block_skill(np.concatenate([p["sums"][row] for p in parts]), ref,
                                         n_boot, seed, mse=True)
        skill[row], boot[row] = float(point[0]), reps[:, 0]
    return {"nu": [float(p["nu"]) for p in parts], "sd": [float(p["sd"]) for p in parts],
            "skill": skill, "boot": boot,
            "n_origins": int(sum(p["n_origins"] for p in parts)), "n_blocks": int(ref.shape[0])}


def main_protocol(longmem: Mapping[str, Any] | None, groups: Mapping[str, Sequence[str]],
                  lead_s: float) -> dict[str, Any]:
    """The default AR's skill at ``lead_s`` under the report's main protocol (section 7's ``AR``
    row: real-time updates on its own history, ``1 - RMSE / RMSE`` of the 50 s window mean),
    pooled over the records of each group (``name -> record labels`` of section 7's test
    part), per channel, with its bootstrap replicates; section 7's HAKUSAN figure (its second
    half) under the group ``"measured"``; ``{"skipped": reason}`` without section 7."""
    if longmem is None or "skipped" in longmem:
        return {"skipped": (longmem or {}).get("skipped", "section 7 was not measured")}
    part = longmem["test"]
    if "skipped" in part:
        return {"skipped": f"section 7's test part: {part['skipped']}"}
    leads = np.asarray(longmem["leads"])
    hit = np.flatnonzero(np.isclose(leads, lead_s))
    if not hit.size:
        return {"skipped": f"section 7 has no {lead_s:g} s lead"}
    i = int(hit[0])
    out: dict[str, Any] = {"skill": {}, "boot": {}, "window_s": part["windows"]["AR"],
                           "records": {}}
    for name, labels in groups.items():
        for ch in part["channels"]:
            sums = [part["record_sums"][(r, ch)] for r in labels
                    if (r, ch) in part["record_sums"]]
            if not sums:
                continue
            point, boot = pooled_block_skill(np.concatenate([s["AR"] for s in sums]),
                                             np.concatenate([s["reference"] for s in sums]))
            out["skill"][(name, ch)] = float(point[i])
            out["boot"][(name, ch)] = boot[:, i]
            out["records"][name] = [r for r in labels if (r, ch) in part["record_sums"]]
    hk = longmem.get("hakusan", {"skipped": "absent"})
    if "skipped" not in hk:  # section 7's HAKUSAN part as it is (its second half, own history)
        for ch in hk["channels"]:
            out["skill"][("measured", ch)] = float(hk["skill"][(ch, "AR")][i])
            out["boot"][("measured", ch)] = hk["boot"][(ch, "AR")][:, i]
        out["measured"] = {"label": hk["label"], "window_s": hk["windows"]["AR"]}
    return out


def _conditions(records: Sequence[RecordKey]) -> list[str]:
    present = list(dict.fromkeys(r[0] for r in records))
    return [c for c in CONDITIONS if c in present] + [c for c in present if c not in CONDITIONS]


def predictability_section(data: SeriesSet, budget: Budget, progress: bool,
                           measured: SeriesSet | None = None,
                           measured_skipped: str | None = None,
                           longmem: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Section 9's measurements: ``synthetic`` (condition -> group: records, per channel ``nu``
    per record, pooled skills and replicates), ``measured`` (HAKUSAN's group), the test
    records' drawn sea (``parameters``), the largest share of a synthetic spectrum above the
    protocol's Nyquist frequency (``aliased``) and the main protocol's AR skill (``main``, from
    section 7's results ``longmem``). A part is ``{"skipped": reason}`` when it cannot be
    measured."""
    pr = budget.predictability
    out: dict[str, Any] = {"protocol": pr, "channels": list(SKILL_CHANNELS),
                           "measured_channels": list(MEASURED), "block_s": BLOCK_S,
                           "n_boot": N_BOOT, "test_realizations": list(budget.test_realizations)}
    test = [r for r in data.records if r[1] in budget.test_realizations]
    jobs: list[tuple[str, RecordKey, str]] = [("synthetic", r, ch) for r in test
                                              for ch in SKILL_CHANNELS]
    if measured is not None:
        jobs += [("measured", measured.records[0], ch) for ch in MEASURED]
    per: dict[tuple[str, RecordKey, str], dict[str, Any]] = {}
    failed: dict[str, str] = {}
    for kind, rec, ch in bar(jobs, "section 9 predictability", len(jobs), progress):
        if kind in failed:
            continue
        src = data if kind == "synthetic" else measured
        assert src is not None
        stride = pr.stride_s if kind == "synthetic" else pr.measured_stride_s
        try:
            per[(kind, rec, ch)] = measure_series(src.get(rec, ch), src.fs(rec), pr, stride)
        except ValueError as exc:
            failed[kind] = f"record {record_label(rec)}, {ch}: {exc}"
    by_condition = {c: [r for r in test if r[0] == c] for c in _conditions(test)}
    if not test:
        out["synthetic"] = {"skipped": f"the series hold no test records (realizations "
                                       f"{budget.test_realizations})"}
    elif "synthetic" in failed:
        out["synthetic"] = {"skipped": failed["synthetic"]}
    else:
        out["synthetic"] = {
            c: {"records": [record_label(r) for r in recs],
                "rows": {ch: group_skill([per[("synthetic", r, ch)] for r in recs],
                                         SEEDS["synthetic"]) for ch in SKILL_CHANNELS}}
            for c, recs in by_condition.items()}
        al = [v["aliased"] for k, v in per.items() if k[0] == "synthetic"
              and v["aliased"] is not None]
        out["aliased"] = max(al) if al else None
        out["n_segments"] = {"synthetic": sorted({v["n_segments"] for k, v in per.items()
                                                  if k[0] == "synthetic"})}
    out["parameters"] = {record_label(r): data.parameters(r) for r in test}
    if measured is None:
        out["measured"] = {"skipped": measured_skipped or "no HAKUSAN series were given"}
    elif "measured" in failed:
        out["measured"] = {"skipped": failed["measured"]}
    else:
        rec = measured.records[0]
        parts = {ch: per[("measured", rec, ch)] for ch in MEASURED}
        out["measured"] = {"records": [record_label(rec)], "fs": measured.fs(rec),
                           "rows": {ch: group_skill([p], SEEDS["measured"])
                                    for ch, p in parts.items()}}
        out.setdefault("n_segments", {})["measured"] = sorted({p["n_segments"]
                                                               for p in parts.values()})
    out["main"] = main_protocol(longmem, {c: [record_label(r) for r in recs]
                                          for c, recs in by_condition.items()}, pr.lead_s)
    return out
