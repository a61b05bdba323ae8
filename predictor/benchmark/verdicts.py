"""Statements and target checks computed from the measured numbers (no text is hand-written).

The small functions decide from plain numbers (:func:`band_verdict`, :func:`first_below`,
:func:`startup_targets`, ...); :func:`verdicts` and :func:`targets` apply them to the result of
:func:`predictor.benchmark.runner.measure`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from predictor.benchmark.settings import (
    ADAPTIVE_TARGET,
    AR_STEP_LIMIT_STD,
    BOUND,
    CALIBRATED_BASES,
    CALIBRATION_TARGET,
    LONG_MEAN,
    ONLINE_SUFFIX,
    PREDICTABILITY_AR_BAND,
    PREDICTABILITY_HAKUSAN_TOLERANCE,
    PREDICTABILITY_MIN_BANDWIDTH,
    PREDICTABILITY_NU_CHANNELS,
    SKILL_CHANNELS,
    measured_parts,
)

__all__ = [
    "BANDS_S",
    "BOUND_FRACTION_LEADS",
    "ar_guard_targets",
    "ar_vs_fast",
    "band_status",
    "band_verdict",
    "below_mean_verdict",
    "bound_fractions",
    "calibration_reason",
    "calibration_targets",
    "calibration_verdicts",
    "chance_outside",
    "coverage_outside",
    "first_below",
    "interval",
    "lead_ranges",
    "longmem_targets",
    "longmem_verdicts",
    "noise_verdicts",
    "paper_vs_fast_target",
    "paper_vs_fast_verdicts",
    "predictability_targets",
    "realtime_target",
    "shift_targets",
    "shift_verdicts",
    "startup_targets",
    "targets",
    "tolerance_status",
    "use_targets",
    "use_verdicts",
    "verdicts",
    "worse_than",
]

#: Lead bands [s] over which the verdicts average skill.
BANDS_S = ((1, 4), (5, 9), (10, 14), (15, 20))
HAKUSAN_BANDS_S = ((1, 5), (10, 20))

Target = tuple[str, str, str]  # (target, measured, met / not met)


def first_below(leads: np.ndarray, s: np.ndarray, level: float = 0.0) -> float | None:
    """The first lead at which ``s`` drops below ``level``; ``None`` if it never does."""
    idx = np.flatnonzero(np.asarray(s) < level)
    return float(np.asarray(leads)[idx[0]]) if idx.size else None


def band_verdict(channel: str, lo: float, hi: float, means: Mapping[str, float]) -> str:
    """Who wins a lead band, from each predictor's mean skill there (window mean excluded).

    Skill is relative to the window mean, so a best skill <= 0 means nothing beats it.
    """
    if not means:
        raise ValueError(f"{channel}, {lo}-{hi} s: no predictor skills to compare")
    best = max(means, key=means.get)
    others = ", ".join(f"{n} {v:+.2f}" for n, v in sorted(means.items()) if n != best)
    if means[best] <= 0:
        return (f"{channel}, {lo}-{hi} s: nothing beats the window mean (best {best} "
                f"{means[best]:+.2f}; {others}).")
    return f"{channel}, {lo}-{hi} s: {best} wins (mean skill {means[best]:+.2f}; {others})."


def _skill_verdicts(sk: Mapping[str, Any]) -> list[str]:
    """Per channel: the winner of each lead band, and where sine fast falls below zero skill."""
    out: list[str] = []
    leads = sk["leads"]
    n_full = max(sk["n_windows"].values())
    full = sorted({n for (c, n), k in sk["n_windows"].items() if k == n_full})
    for ch in SKILL_CHANNELS:
        avail = [n for n in full if (ch, n) in sk["skill"] and n != "window mean"]
        for lo, hi in BANDS_S:
            sel = (leads >= lo) & (leads <= hi)
            means = {n: float(np.mean(sk["skill"][(ch, n)][sel])) for n in avail}
            out.append(band_verdict(ch, lo, hi, means))
        s = sk["skill"].get((ch, "sine fast"))
        if s is not None:
            out.append(below_mean_verdict(ch, leads, s))
    return out


def below_mean_verdict(channel: str, leads: np.ndarray, skill: np.ndarray) -> str:
    """From which lead sine fast's skill is below 0 (worse than the window mean; a skill of
    exactly 0 is not worse), by :func:`first_below`."""
    x = first_below(leads, skill)
    return (f"{channel}: sine fast is worse than the window mean from "
            + (f"{x:g} s on." if x is not None else "no lead up to 20 s."))


def ar_vs_fast(sk: Mapping[str, Any]) -> str:
    """At how many (channel, lead) points AR's skill exceeds sine fast's (an equal skill is not
    a win), and on how many windows per channel (the most any row was scored on)."""
    leads = sk["leads"]
    n_full = max(sk["n_windows"].values())
    pairs = [(ch, x) for ch in SKILL_CHANNELS for x in range(leads.size)
             if (ch, "AR") in sk["skill"] and (ch, "sine fast") in sk["skill"]]
    ar_wins = sum(sk["skill"][(ch, "AR")][x] > sk["skill"][(ch, "sine fast")][x] for ch, x in pairs)
    return (f"AR beats sine fast at {ar_wins} of {len(pairs)} (channel, lead) points "
            f"({n_full} windows per channel).")


def paper_vs_fast_verdicts(sk: Mapping[str, Any]) -> list[str]:
    """Per (channel, paper-mode row): is the fast mode's median RMSE lower or higher than the
    row's, on the same windows (``sk["paper_vs_fast"]``: fast median, row median)."""
    out = []
    for (ch, name), (fast_m, paper_m) in sk["paper_vs_fast"].items():
        rel = ("lower than" if fast_m < paper_m else "equal to (a tie with)" if fast_m == paper_m
               else "HIGHER than")
        out.append(f"{ch}: on the same {sk['n_windows'][(ch, name)]} windows the fast mode's "
                   f"median RMSE over 1-15 s ({fast_m:.3g}) is {rel} {name}'s ({paper_m:.3g}).")
    return out


def _warm_vs_fresh(rt: Mapping[str, Any]) -> list[str]:
    out = []
    for ch, (warm, fresh, k) in rt.get("warm_vs_fresh", {}).items():
        d = warm - fresh
        out.append(f"{ch}: sine fast in real time (warm-started updates) minus fresh fits on the "
                   f"same {k} windows, skill at 1/5/10 s: {d[0]:+.2f} / {d[4]:+.2f} / "
                   f"{d[9]:+.2f}.")
    return out


def _hakusan(hk: Mapping[str, Any]) -> list[str]:
    out = []
    if "skill" not in hk:
        return out
    for ch in ("roll", "pitch"):
        names = [n for (c, n) in hk["skill"] if c == ch and n != "window mean"]
        for lo, hi in HAKUSAN_BANDS_S:
            m = {n: float(np.mean(hk["skill"][(ch, n)][lo - 1 : hi])) for n in names}
            best = max(m, key=m.get)
            out.append(f"HAKUSAN {ch}, {lo}-{hi} s: best {best} ({m[best]:+.2f}); sine fast "
                       f"{m.get('sine fast', float('nan')):+.2f}, AR "
                       f"{m.get('AR', float('nan')):+.2f}.")
    return out


def verdicts(res: Mapping[str, Any]) -> list[str]:
    """Plain statements computed from the measured numbers."""
    sk = res["skill"]
    return (_skill_verdicts(sk) + [ar_vs_fast(sk)] + paper_vs_fast_verdicts(sk)
            + _warm_vs_fresh(res["realtime"]) + _hakusan(res.get("hakusan", {}))
            + longmem_verdicts(res.get("longmem", {"skipped": "not measured"}))
            + calibration_verdicts(res.get("calibration", {"skipped": "not measured"}))
            + noise_verdicts(res.get("noise", {"skipped": "not measured"})))


# ------------------------------------------------------------------------------- targets
def startup_targets(timing: Mapping[str, Mapping[int, Mapping[str, float]]]) -> list[Target]:
    """Fast start-up < 10 ms at 10 sines, and >= 50x faster than the paper mode."""
    rows: list[Target] = []
    f10 = timing["fast"].get(10)
    p10 = timing["paper"].get(10)
    if f10:
        ms = f10["startup_s"] * 1e3
        cpu = f10["startup_cpu_s"] * 1e3
        rows.append(("fast start-up, 50 s at 20 Hz, 10 sines, < 10 ms",
                     f"{ms:.2f} ms wall, {cpu:.2f} ms CPU (medians)",
                     "met" if ms < 10 else "NOT met (wall clock)" if cpu < 10 else "NOT met"))
    if f10 and p10:
        ratio = p10["startup_s"] / f10["startup_s"]
        rows.append(("start-up >= 50x faster than paper mode (as written)", f"{ratio:.0f}x",
                     "met" if ratio >= 50 else "NOT met"))
        pc = timing.get("paper corrected", {}).get(10)
        if pc:
            r2 = pc["startup_s"] / f10["startup_s"]
            rows.append(("... and than paper mode with corrected guesses", f"{r2:.0f}x",
                         "met" if r2 >= 50 else "NOT met"))
    return rows


def realtime_target(update_ms: Mapping[tuple[str, str], tuple[float, ...]]) -> list[Target]:
    """Fast real-time update < 2 ms (median, worst channel).

    ``update_ms[(channel, predictor)]`` is ``(median, mean, p99, max, median CPU)`` in ms.
    """
    med = [v[0] for (c, n), v in update_ms.items() if n == "sine fast"]
    mean = [v[1] for (c, n), v in update_ms.items() if n == "sine fast"]
    cpu = [v[4] for (c, n), v in update_ms.items() if n == "sine fast"]
    if not med:
        return []
    return [("fast real-time update < 2 ms (0.5 s of new data, along a record)",
             f"median {max(med):.2f} ms wall ({max(cpu):.2f} ms CPU), mean "
             f"{max(mean):.2f} ms wall, worst channel (the mean includes the full refits "
             "that the RMSE trigger starts)",
             "met (median)" if max(med) < 2 else "NOT met")]


def paper_vs_fast_target(pv: Mapping[tuple[str, str], tuple[float, float]]) -> list[Target]:
    """Fast forecast error no worse than the paper mode (as written), on every channel.

    ``pv[(channel, predictor)]`` is ``(fast median RMSE, predictor's median RMSE)``.
    """
    lit = [(f, p) for (c, n), (f, p) in pv.items() if n == "sine paper"]
    if not lit:
        return []
    ok = all(f <= p for f, p in lit)
    return [("fast forecast error no worse than paper mode (median over windows)",
             "; ".join(f"{c}: {f:.3g} vs {p:.3g}" for (c, n), (f, p) in pv.items()
                       if n == "sine paper"), "met" if ok else "NOT met")]


def targets(res: Mapping[str, Any]) -> list[Target]:
    """The issue's targets, each with the measured value and met / not met."""
    return (startup_targets(res["sweep"]["timing"])
            + realtime_target(res["realtime"]["update_ms"])
            + paper_vs_fast_target(res["skill"]["paper_vs_fast"])
            + longmem_targets(res.get("longmem", {"skipped": "not measured"}))
            + ar_guard_targets(res.get("ar_guards", {"skipped": "not measured"}))
            + calibration_targets(res.get("calibration", {"skipped": "not measured"}))
            + predictability_targets(res.get("predictability", {"skipped": "not measured"})))


# ------------------------------------------------------------------------------- section 7
#: Section 7: leads [s] at which the report quotes each method's fraction of the bound.
BOUND_FRACTION_LEADS = (5.0, 10.0)
#: Below this bound skill a fraction of the bound is not quoted (it would divide by ~0).
MIN_BOUND_SKILL = 0.05


def interval(boot: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The 95 % percentile interval of bootstrap replicates (along ``axis``)."""
    lo, hi = np.quantile(boot, [0.025, 0.975], axis=axis)
    return lo, hi


def lead_ranges(leads: np.ndarray) -> str:
    """``"1-3, 7 s"`` for leads 1, 2, 3, 7 (runs of consecutive whole seconds joined)."""
    xs = [float(x) for x in leads]
    if not xs:
        return "no lead"
    runs: list[list[float]] = [[xs[0], xs[0]]]
    for x in xs[1:]:
        if x - runs[-1][1] == 1.0:
            runs[-1][1] = x
        else:
            runs.append([x, x])
    return ", ".join(f"{a:g}" if a == b else f"{a:g}-{b:g}" for a, b in runs) + " s"


def _longmem_bands(part: Mapping[str, Any], ch: str, names: list[str], leads: np.ndarray,
                   label: str) -> list[str]:
    out = []
    for lo, hi in BANDS_S:
        sel = (leads >= lo) & (leads <= hi)
        means = {n: float(np.mean(part["skill"][(ch, n)][sel])) for n in names}
        boots = {n: part["boot"][(ch, n)][:, sel].mean(axis=1) for n in names}
        best = max(means, key=means.get)
        b_lo, b_hi = interval(boots[best])
        where = f"{ch} ({label}), {lo}-{hi} s"
        if b_hi < 0:
            out.append(f"{where}: nothing beats the window mean (best {best} "
                       f"{means[best]:+.2f}, interval [{b_lo:+.2f}, {b_hi:+.2f}]).")
            continue
        if b_lo <= 0:
            out.append(f"{where}: nothing is distinguishable from the window mean (best {best} "
                       f"{means[best]:+.2f}, interval [{b_lo:+.2f}, {b_hi:+.2f}]).")
            continue
        tied = [n for n in names if n != best and interval(boots[best] - boots[n])[0] <= 0]
        if tied:
            out.append(f"{where}: tie between {best} ({means[best]:+.2f}) and "
                       + ", ".join(f"{n} ({means[n]:+.2f})" for n in tied)
                       + " (the 95 % interval of each difference includes 0).")
        else:
            nxt = max((n for n in names if n != best), key=means.get)
            d_lo, d_hi = interval(boots[best] - boots[nxt])
            out.append(f"{where}: {best} wins ({means[best]:+.2f}; next {nxt} "
                       f"{means[nxt]:+.2f}, difference interval [{d_lo:+.2f}, {d_hi:+.2f}]).")
    return out


def worse_than(skill_boot: np.ndarray, point: np.ndarray,
               leads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leads where a skill (or skill difference) is significantly below 0 (its interval's upper
    end < 0), and where it is below 0 only within the interval (a tie)."""
    _, hi = interval(skill_boot)
    worse = hi < 0
    return leads[worse], leads[(point < 0) & ~worse]


def _longmem_losses(part: Mapping[str, Any], ch: str, names: list[str], leads: np.ndarray,
                    label: str) -> list[str]:
    """One line per channel: where each row is worse than the 50 s window mean (and where it is
    below it only within the interval), and the shrunk AR against its own window's mean."""
    worse_parts, tie_parts = [], []
    for n in names:
        if n == LONG_MEAN:
            continue
        worse, tie = worse_than(part["boot"][(ch, n)], part["skill"][(ch, n)], leads)
        worse_parts.append(f"{n} at {lead_ranges(worse)}")
        if tie.size:
            tie_parts.append(f"{n} at {lead_ranges(tie)}")
    text = (f"{ch} ({label}): worse than the 50 s window mean: " + "; ".join(worse_parts)
            + ". Below it only within the interval (ties): "
            + ("; ".join(tie_parts) if tie_parts else "none") + ".")
    if (ch, "shrunk AR") in part["skill"] and (ch, LONG_MEAN) in part["skill"]:
        d = part["skill"][(ch, "shrunk AR")] - part["skill"][(ch, LONG_MEAN)]
        db = part["boot"][(ch, "shrunk AR")] - part["boot"][(ch, LONG_MEAN)]
        worse, tie = worse_than(db, d, leads)
        text += (f" Shrunk AR against the mean of its own window: worse at {lead_ranges(worse)}"
                 + (f", a tie below it at {lead_ranges(tie)}" if tie.size else "") + ".")
    return [text]


def bound_fractions(part: Mapping[str, Any], ch: str, names: list[str],
                    leads: np.ndarray) -> dict[str, list[float]]:
    """``skill / bound skill`` of each method at :data:`BOUND_FRACTION_LEADS` (NaN where the
    bound's skill is below :data:`MIN_BOUND_SKILL`)."""
    bound = part["skill"][(ch, BOUND)]
    idx = [int(np.argmin(np.abs(leads - x))) for x in BOUND_FRACTION_LEADS]
    return {n: [float(part["skill"][(ch, n)][i] / bound[i]) if bound[i] >= MIN_BOUND_SKILL
                else float("nan") for i in idx] for n in names}


def longmem_verdicts(lm: Mapping[str, Any]) -> list[str]:
    """Section 7's statements: band winners (ties by interval), losses to the window mean, and
    each method's fraction of the bound."""
    if "skipped" in lm:
        return []
    out: list[str] = []
    leads = np.asarray(lm["leads"])
    for _, label, part in measured_parts(lm):
        for ch in part["channels"]:
            names = [n for n in lm["methods"] if n != BOUND and (ch, n) in part["skill"]]
            out += _longmem_bands(part, ch, names, leads, label)
            out += _longmem_losses(part, ch, names, leads, label)
            fr = bound_fractions(part, ch, names, leads)
            cells = "; ".join(f"{n} " + " / ".join("n/a" if not np.isfinite(v) else f"{v:.2f}"
                                                   for v in vals) for n, vals in fr.items())
            out.append(f"{ch} ({label}): fraction of the bound's skill at "
                       f"{' / '.join(f'{x:g}' for x in BOUND_FRACTION_LEADS)} s: {cells}.")
    return out


def longmem_targets(lm: Mapping[str, Any]) -> list[Target]:
    """No shrunk predictor significantly worse than the window mean at any lead, those with
    train-split weights and (a row of their own, where measured) those with online weights; the
    AR's forecast request under 0.2 ms CPU per channel."""
    if "skipped" in lm:
        return []
    rows: list[Target] = []
    leads = np.asarray(lm["leads"])
    for online, what, how in ((False, "shrunk predictor", "train-split weights; "),
                              (True, "shrunk predictor with online weights", "the env's "
                               "weights for records without a train split; ")):
        worst, n_sig, n_pts, parts = None, 0, 0, []
        for key, label, part in measured_parts(lm):
            parts.append(label)
            for (ch, n), s in part["skill"].items():
                if not n.startswith("shrunk ") or n.endswith(ONLINE_SUFFIX) != online:
                    continue
                worse, _ = worse_than(part["boot"][(ch, n)], s, leads)
                n_sig += int(worse.size)
                n_pts += int(s.size)
                i = int(np.argmin(s))
                if worst is None or s[i] < worst[0]:
                    worst = (float(s[i]), key, ch, n, float(leads[i]))
        if worst is not None:
            rows.append((f"no {what} worse than the 50 s window mean at any lead ({how}"
                         + " and ".join(parts)
                         + "; worse = the 95 % interval of skill below 0)",
                         f"{n_sig} of {n_pts} (predictor, channel, lead) points worse; lowest "
                         f"skill {worst[0]:+.3f} ({worst[3]}, {worst[2]}, {worst[1]}, "
                         f"{worst[4]:g} s)", "met" if n_sig == 0 else "NOT met"))
    rows += sine_long_target(lm)
    tm = lm.get("timing") or {}
    if tm:
        ms = max(v["predict_median"] for v in tm.values())
        rows.append(("AR forecast request (300 leads, values + first derivative in one "
                     "`predict_many`, as the env asks) after each 0.5 s update < 0.2 ms CPU per "
                     "channel",
                     f"median {ms:.3f} ms CPU, worst channel",
                     "met" if ms < 0.2 else "NOT met"))
    return rows


#: Issue 24's target for the best sine summation: within this much of the AR's 5 s skill.
SINE_LONG_GAP = 0.1


def sine_long_target(lm: Mapping[str, Any], lead: float = 5.0) -> list[Target]:
    """The long-window sine summation within :data:`SINE_LONG_GAP` of the AR's skill at
    ``lead`` on the test split (each channel, section 7's real-time rows); when it falls short,
    by how much, with the 95 % interval of the paired difference (the block bootstrap's
    resamples are the same blocks for every row) and each one's fraction of the linear bound."""
    part = lm.get("test") or {}
    if "skipped" in part or "skill" not in part:
        return []
    names = {n for _, n in part["skill"]}
    if not {"sine long", "AR"} <= names:
        return []
    leads = np.asarray(lm["leads"])
    i = int(np.flatnonzero(np.isclose(leads, lead))[0])
    cells, short = [], []
    for ch in part["channels"]:
        s, a = part["skill"][(ch, "sine long")][i], part["skill"][(ch, "AR")][i]
        d = part["boot"][(ch, "sine long")][:, i] - part["boot"][(ch, "AR")][:, i]
        lo, hi = np.percentile(d, [2.5, 97.5])
        cell = f"{ch} {s:+.2f} vs {a:+.2f} (difference {s - a:+.2f} [{lo:+.2f}, {hi:+.2f}])"
        cells.append(cell)
        if a - s > SINE_LONG_GAP:
            short.append(f"{ch} by {a - s - SINE_LONG_GAP:.2f}")
    status = "met" if not short else ("NOT met (short of AR - 0.1 at " + ", ".join(short)
                                      + "; why: section 7's text)")
    return [(f"best sine summation (`sine long`) within {SINE_LONG_GAP:g} of the AR's "
             f"{lead:g} s skill, test split (section 7, real time, each on its own history)",
             "; ".join(cells), status)]


def ar_guard_targets(ag: Mapping[str, Any]) -> list[Target]:
    """Issue 24's item-1 targets from section 7's step and trend rows: after the level step the
    default AR's RMS error stays under :data:`AR_STEP_LIMIT_STD` standard deviations at every
    lead (worst over series and signs, every channel); under the trend its skill at the trend's
    lead is at least 0 on every channel (pooled over the channel's series). Deterministic figures
    of the stated runs (no interval); ``"not decided"`` rows when the rows were skipped."""
    step_text = (f"after a {ag.get('step_std', 2.0):g}-std level step (both signs) the default "
                 f"AR's forecast error stays under {AR_STEP_LIMIT_STD:g} std at every lead "
                 "1-20 s (RMS over the "
                 f"{ag.get('step_score_s', 50.0):g} s after it, real time, test records)")
    trend_text = (f"under a {ag.get('trend_std_per_100s', 1.0):g} std / 100 s trend the "
                  f"default AR's {ag.get('trend_lead_s', 10.0):g} s skill is at least 0 (real "
                  "time, test records, each channel)")
    if "skipped" in ag:
        why = f"not measured: {ag['skipped']}"
        return [(step_text, why, "not decided"), (trend_text, why, "not decided")]
    step = ag["step"]
    worst_ch = max(step, key=lambda c: step[c]["worst"])
    w = step[worst_ch]
    cells = "; ".join(f"{c} {v['worst']:.2f}" for c, v in step.items())
    rows: list[Target] = [(
        step_text,
        f"worst {w['worst']:.2f} std ({worst_ch}, {w['worst_lead']:g} s lead, step "
        f"{w['worst_size']:+g} std, {w['worst_record']}); worst per channel: {cells}",
        "met" if w["worst"] < AR_STEP_LIMIT_STD else "NOT met")]
    tr = ag["trend"]
    low = min(tr, key=lambda c: tr[c]["skill"])
    cells = "; ".join(f"{c} {v['skill']:+.2f} (without the trend {v['skill_no_trend']:+.2f})"
                      for c, v in tr.items())
    rows.append((trend_text, f"{cells}; lowest {low} {tr[low]['skill']:+.2f}",
                 "met" if tr[low]["skill"] >= 0 else "NOT met"))
    return rows


# ------------------------------------------------------------------------------- section 8
def _pct(x: float, nd: int = 1) -> str:
    return f"{100 * x:.{nd}f} %"


def calibration_reason(row: Mapping[str, Any], spread_ratio: float, lo: float,
                       hi: float) -> str:
    """Why a row's 90 % coverage leaves ``[lo, hi]``, from its numbers: within sampling error
    (every off-target lead's Wilson interval, on the effective origins, reaches the band), a
    different spread of the scored seas (median window spread more than 10 % off the
    calibration seas'), or neither (another change of the error distribution)."""
    cov = row["coverage"][0.9]
    rate = np.asarray(cov["rate"])
    off = (rate < lo) | (rate > hi)
    if not np.any(off):
        return "on target"
    w_lo, w_hi = np.asarray(cov["low"])[off], np.asarray(cov["high"])[off]
    if np.all((w_hi >= lo) & (w_lo <= hi)):
        return ("within sampling error: at every lead off target the Wilson interval on the "
                f"effective independent origins ({np.min(np.asarray(cov['n_eff'])[off]):.0f}-"
                f"{np.max(np.asarray(cov['n_eff'])[off]):.0f} of {row['n_origins']}) reaches "
                "the band")
    if abs(spread_ratio - 1.0) > 0.1:
        return (f"the scored seas' median window spread is {spread_ratio:.2f}x the calibration "
                "seas' (the scaling follows the spread only window by window)")
    return ("beyond sampling error with a similar spread (median window spread ratio "
            f"{spread_ratio:.2f}): the error distribution differs between the calibration and "
            "the scored series")


def chance_outside(n_eff: float, nominal: float, lo: float, hi: float) -> float:
    """Probability that a perfectly calibrated ``nominal`` interval's coverage, estimated from
    ``n_eff`` independent origins (normal approximation), falls outside ``[lo, hi]``."""
    sd = math.sqrt(nominal * (1 - nominal) / max(n_eff, 1.0))
    return 0.5 * (math.erfc((nominal - lo) / (sd * math.sqrt(2)))
                  + math.erfc((hi - nominal) / (sd * math.sqrt(2))))


def _chance_line(part: Mapping[str, Any], label: str, nominal: float, lo: float,
                 hi: float) -> str | None:
    rows = [part["rows"][(ch, b)] for ch in part["channels"] for b in CALIBRATED_BASES
            if (ch, b) in part["rows"]]
    if not rows:
        return None
    n_eff = float(np.median(np.concatenate([np.asarray(r["coverage"][nominal]["n_eff"])
                                            for r in rows])))
    sd = math.sqrt(nominal * (1 - nominal) / n_eff)
    p = chance_outside(n_eff, nominal, lo, hi)
    n_pts = len(rows) * len(rows[0]["coverage"][nominal]["rate"])
    seen = sum(int(np.sum((np.asarray(r["coverage"][nominal]["rate"]) < lo)
                          | (np.asarray(r["coverage"][nominal]["rate"]) > hi))) for r in rows)
    return (f"{label}: sampling error alone (of the scored origins; the calibration sample adds "
            f"to it): with a median of {n_eff:.0f} effective independent origins per lead, a "
            f"perfectly calibrated {_pct(nominal, 0)} interval's coverage has a standard "
            f"deviation of {100 * sd:.1f} points, so a (channel, lead) point falls outside "
            f"{_pct(lo, 0)}-{_pct(hi, 0)} with probability {p:.2f}: {p * n_pts:.1f} of the "
            f"{n_pts} points of {' and '.join(CALIBRATED_BASES)} expected by chance, {seen} "
            "observed.")


def calibration_verdicts(cs: Mapping[str, Any]) -> list[str]:
    """Section 8's statements: per part, channel and calibrated predictor, the 90 % coverage
    range over the leads, where it leaves the target band and the reason from the numbers; and
    which row has the lowest mean interval score and CRPS per channel."""
    if "skipped" in cs:
        return []
    nominal, lo, hi = CALIBRATION_TARGET
    leads = np.asarray(cs["leads"])
    out: list[str] = []
    for _, label, part in measured_parts(cs):
        chance = _chance_line(part, label, nominal, lo, hi)
        if chance:
            out.append(chance)
        for ch in part["channels"]:
            for name in [n for n in cs["methods"] if (ch, n) in part["rows"]]:
                row = part["rows"][(ch, name)]
                base = name.removeprefix("shrunk ").split(",")[0]
                rate = np.asarray(row["coverage"][nominal]["rate"])
                unscaled = part["rows"].get((ch, f"{base}, unscaled"))
                text = (f"{ch} ({label}) {name}: {_pct(nominal, 0)} coverage "
                        f"{_pct(rate.min())}-{_pct(rate.max())} over leads "
                        f"{leads[0]:g}-{leads[-1]:g} s")
                below, above = leads[rate < lo], leads[rate > hi]
                if below.size:
                    text += f", below {_pct(lo, 0)} at {lead_ranges(below)}"
                if above.size:
                    text += f", above {_pct(hi, 0)} at {lead_ranges(above)}"
                if not below.size and not above.size:
                    text += f", inside {_pct(lo, 0)}-{_pct(hi, 0)} at every lead"
                else:
                    text += ("; reason: " + calibration_reason(
                        row, part["spread_ratio"][(ch, base)], lo, hi))
                run = row.get("miss_run", float("nan"))
                text += (f"; misses at {cs['run_lead_s']:g} s come in runs of {run:.1f} s on "
                         "average" if np.isfinite(run) else
                         f"; no miss at {cs['run_lead_s']:g} s")
                if unscaled is not None and name == base:
                    ur = np.asarray(unscaled["coverage"][nominal]["rate"])
                    text += f"; unscaled {_pct(ur.min())}-{_pct(ur.max())}"
                out.append(text + ".")
            names = [n for n in cs["methods"] if (ch, n) in part["rows"]]
            for what, label2 in (("score", f"{_pct(nominal, 0)} interval score"),
                                 ("crps", "CRPS")):
                vals = {n: float(np.mean(part["rows"][(ch, n)]["coverage"][nominal]["score"]
                                         if what == "score" else part["rows"][(ch, n)]["crps"]))
                        for n in names}
                best = min(vals, key=vals.get)
                out.append(f"{ch} ({label}): lowest mean {label2} over "
                           f"{leads[0]:g}-{leads[-1]:g} s: {best} ({vals[best]:.3g}; "
                           + ", ".join(f"{n} {v:.3g}" for n, v in vals.items() if n != best)
                           + ").")
    return out + use_verdicts(cs) + shift_verdicts(cs)


def calibration_targets(cs: Mapping[str, Any]) -> list[Target]:
    """The 90 % interval's coverage within 87-93 % at every lead 1-15 s on the test split, for
    each calibrated base predictor (window-std scaled)."""
    part = cs.get("test", {"skipped": "absent"}) if "skipped" not in cs else cs
    if "skipped" in part:
        return []
    nominal, lo, hi = CALIBRATION_TARGET
    leads = np.asarray(cs["leads"])
    rows: list[Target] = []
    for base in CALIBRATED_BASES:
        rates = {ch: np.asarray(part["rows"][(ch, base)]["coverage"][nominal]["rate"])
                 for ch in part["channels"] if (ch, base) in part["rows"]}
        if not rates:
            continue
        allr = np.concatenate(list(rates.values()))
        off = {ch: leads[(r < lo) | (r > hi)] for ch, r in rates.items()}
        n_off = sum(v.size for v in off.values())
        where = "; ".join(f"{ch} {lead_ranges(v)}" for ch, v in off.items() if v.size)
        rows.append((f"{_pct(nominal, 0)} interval coverage within {_pct(lo, 0)}-{_pct(hi, 0)} "
                     "at every lead "
                     f"{leads[0]:g}-{leads[-1]:g} s, test split, {base} (split conformal, "
                     "calibrated on the validation split)",
                     f"{_pct(allr.min())}-{_pct(allr.max())} over {len(rates)} channels x "
                     f"{leads.size} leads; outside at {n_off} of {allr.size} points"
                     + (f" ({where})" if where else ""),
                     "met" if n_off == 0 else "NOT met"))
    return rows + use_targets(cs) + shift_targets(cs)


def coverage_outside(rates: Mapping[str, Any], leads: np.ndarray, lo: float,
                     hi: float) -> tuple[int, int, str]:
    """``(points outside [lo, hi], points, where)`` of coverage rates per lead, one array per
    name (e.g. a channel); ``where`` names each name's leads outside (``"roll 1-3 s; pitch
    7 s"``, empty when none)."""
    off = {k: leads[(np.asarray(r) < lo) | (np.asarray(r) > hi)] for k, r in rates.items()}
    n = sum(np.asarray(r).size for r in rates.values())
    return (sum(v.size for v in off.values()), n,
            "; ".join(f"{k} {lead_ranges(v)}" for k, v in off.items() if v.size))


def _range(rates: Mapping[str, Any]) -> str:
    allr = np.concatenate([np.asarray(r) for r in rates.values()])
    return f"{_pct(allr.min())}-{_pct(allr.max())}"


def _use_rates(uses: Mapping[str, Any], base: str, use: str) -> dict[str, np.ndarray]:
    """The 90 % coverage per lead of ``base``'s ``use`` row on each channel measured."""
    return {ch: np.asarray(uses["rows"][(ch, base, use)]["coverage"][0.9]["rate"])
            for ch in uses["channels"] if (ch, base, use) in uses["rows"]}


def _use_names(uses: Mapping[str, Any]) -> dict[str, str]:
    return {"real-time": f"real-time (updated every {uses['realtime_step_s']:g} s)",
            "fresh": f"fresh fits ({uses['fresh_step_s']:g} s apart)",
            "real-time on fresh": "a real-time calibration used on fresh fits"}


def use_targets(cs: Mapping[str, Any]) -> list[Target]:
    """Issue 24: the 90 % interval's coverage within 87-93 % at every lead for each supported
    use (real-time at its cadence, fresh fits, each calibrated its own way), test split, per
    calibrated base; the mismatched use is not a supported one and is not judged."""
    uses = cs.get("uses", {"skipped": "absent"})
    if "skipped" in uses:
        return []
    nominal, lo, hi = CALIBRATION_TARGET
    leads = np.asarray(cs["leads"])
    names = _use_names(uses)
    rows: list[Target] = []
    for base in CALIBRATED_BASES:
        per = {u: _use_rates(uses, base, u) for u in ("real-time", "fresh")}
        if not all(per.values()):
            continue
        n_off, n, where = 0, 0, []
        for u, rates in per.items():
            a, b, w = coverage_outside(rates, leads, lo, hi)
            n_off, n = n_off + a, n + b
            if w:
                where.append(f"{u}: {w}")
        rows.append((f"{_pct(nominal, 0)} coverage {_pct(lo, 0)}-{_pct(hi, 0)} at every lead "
                     f"{leads[0]:g}-{leads[-1]:g} s for each supported use ({names['real-time']}"
                     f", {names['fresh']}; each calibrated its own way on the validation "
                     f"split), test split, {base}",
                     "; ".join(f"{u} {_range(r)}" for u, r in per.items())
                     + f" over {len(per['fresh'])} channels x {leads.size} leads each; outside "
                     f"at {n_off} of {n} points" + (f" ({'; '.join(where)})" if where else ""),
                     "met" if n_off == 0 else "NOT met"))
    return rows


def use_verdicts(cs: Mapping[str, Any]) -> list[str]:
    """Per calibrated base and use, the 90 % coverage range on the test split and where it
    leaves 87-93 %; the mismatched row against the fresh calibration, with what the interval
    methods say about the mismatch."""
    uses = cs.get("uses", {"skipped": "absent"})
    if "skipped" in uses:
        return []
    nominal, lo, hi = CALIBRATION_TARGET
    leads = np.asarray(cs["leads"])
    names = _use_names(uses)
    out: list[str] = []
    for base in CALIBRATED_BASES:
        for u in ("real-time", "fresh"):
            rates = _use_rates(uses, base, u)
            if not rates:
                continue
            n_off, n, where = coverage_outside(rates, leads, lo, hi)
            out.append(f"{base}, {names[u]}, calibrated the same way (test split): "
                       f"{_pct(nominal, 0)} coverage {_range(rates)} over {len(rates)} channels "
                       f"x {leads.size} leads; "
                       + (f"outside {_pct(lo, 0)}-{_pct(hi, 0)} at {n_off} of {n} points "
                          f"({where})." if n_off else
                          f"inside {_pct(lo, 0)}-{_pct(hi, 0)} at every point."))
        bad = _use_rates(uses, base, "real-time on fresh")
        if not bad:
            continue
        fresh = _use_rates(uses, base, "fresh")
        n_off, n, where = coverage_outside(bad, leads, lo, hi)
        msg = uses["warnings"].get(base, "")
        out.append(f"{base}: {names['real-time on fresh']} covers {_range(bad)} "
                   f"(outside {_pct(lo, 0)}-{_pct(hi, 0)} at {n_off} of {n} points; the fresh "
                   f"calibration on the same fits: {_range(fresh)}); "
                   + (f"asked for an interval after a fresh fit, the predictor warns "
                      f"(CalibrationUseWarning): \"{msg}\"" if msg else
                      "asked for an interval after a fresh fit, the predictor gave NO warning")
                   + ".")
    return out


def _shift_rates(part: Mapping[str, Any], base: str, method: str) -> dict[str, np.ndarray]:
    return {ch: np.asarray(part["rows"][(ch, base, method)]["coverage"][0.9]["rate"])
            for ch in part["channels"] if (ch, base, method) in part["rows"]}


def shift_targets(cs: Mapping[str, Any]) -> list[Target]:
    """Issue 24: adaptive 90 % intervals within 85-95 % at every lead when calibrated on one
    condition and used on another (every shift measured, HAKUSAN included), per calibrated base;
    the split-conformal range on the same forecasts is quoted beside it."""
    sh = cs.get("shifts", {"skipped": "absent"})
    if "skipped" in sh or not sh["parts"]:
        return []
    nominal, lo, hi = ADAPTIVE_TARGET
    leads = np.asarray(cs["leads"])
    labels = [p["label"] for p in sh["parts"]]
    missing = "; ".join(sh["not_measured"])
    rows: list[Target] = []
    for base in CALIBRATED_BASES:
        adaptive = {f"{p['label']} {ch}": r for p in sh["parts"]
                    for ch, r in _shift_rates(p, base, "adaptive").items()}
        split = {f"{p['label']} {ch}": r for p in sh["parts"]
                 for ch, r in _shift_rates(p, base, "split").items()}
        if not adaptive:
            continue
        n_off, n, where = coverage_outside(adaptive, leads, lo, hi)
        s_off, _, _ = coverage_outside(split, leads, lo, hi)
        rows.append((f"adaptive intervals (adapt_rate {sh['adapt_rate']:g}) "
                     f"{_pct(lo, 0)}-{_pct(hi, 0)} {_pct(nominal, 0)} coverage at every lead "
                     f"{leads[0]:g}-{leads[-1]:g} s when calibrated on one condition and used on "
                     f"another ({', '.join(labels)}), {base}",
                     f"adaptive {_range(adaptive)} (split conformal {_range(split)}, outside at "
                     f"{s_off} of {n}) over {len(adaptive)} (shift, channel) pairs x "
                     f"{leads.size} leads; outside at {n_off} of {n} points"
                     + (f" ({where})" if where else "")
                     + (f"; not measured: {missing}" if missing else ""),
                     "met" if n_off == 0 else "NOT met"))
    return rows


def shift_verdicts(cs: Mapping[str, Any]) -> list[str]:
    """Per shift and calibrated base: the split-conformal and the adaptive 90 % coverage range,
    where each leaves 85-95 %, and the adaptive intervals' width against the split ones."""
    sh = cs.get("shifts", {"skipped": "absent"})
    if "skipped" in sh:
        return []
    nominal, lo, hi = ADAPTIVE_TARGET
    leads = np.asarray(cs["leads"])
    out: list[str] = []
    for part in sh["parts"]:
        for base in CALIBRATED_BASES:
            split, adaptive = (_shift_rates(part, base, m) for m in ("split", "adaptive"))
            if not split or not adaptive:
                continue
            text = f"{part['label']} ({base}, calibrated on {part['calibrated_on']}): "
            for name, rates in (("split conformal", split),
                                (f"adaptive (adapt_rate {sh['adapt_rate']:g})", adaptive)):
                n_off, n, where = coverage_outside(rates, leads, lo, hi)
                text += (f"{name} {_pct(nominal, 0)} coverage {_range(rates)}, "
                         + (f"outside {_pct(lo, 0)}-{_pct(hi, 0)} at {n_off} of {n} points "
                            f"({where}); " if n_off else
                            f"inside {_pct(lo, 0)}-{_pct(hi, 0)} at every point; "))
            w = {m: np.mean([np.mean(part["rows"][(ch, base, m)]["coverage"][0.9]["width"])
                             for ch in part["channels"]]) for m in ("split", "adaptive")}
            out.append(text + f"adaptive intervals {w['adaptive'] / w['split']:.2f}x as wide "
                       "as the split ones (mean over channels and leads).")
    return out


# ------------------------------------------------------------------------------- section 9
def band_status(value: float, lo: float, hi: float,
                ci: tuple[float, float] | None = None) -> str:
    """``"met"`` when ``lo <= value <= hi``, else ``"NOT met"``; with a 95 % interval ``ci``, a
    note when the interval does not agree (it reaches across an edge of the band: the decision
    is within sampling error of that edge)."""
    ok = lo <= value <= hi
    status = "met" if ok else "NOT met"
    if ci is not None:
        agrees = (lo <= ci[0] and ci[1] <= hi) if ok else (ci[1] < lo or ci[0] > hi)
        if not agrees:
            status += " (the 95 % interval crosses the band's edge)"
    return status


def tolerance_status(diffs: Mapping[str, float], tol: float,
                     cis: Mapping[str, tuple[float, float]] | None = None) -> str:
    """``"met"`` when every ``|diff| <= tol``, else ``"NOT met"`` and by how much beyond ``tol``
    where not; with 95 % intervals ``cis``, the names whose interval reaches across ``+-tol``."""
    over = {k: abs(d) - tol for k, d in diffs.items() if abs(d) > tol}
    status = ("met" if not over else f"NOT met (beyond +-{tol:g} by " + ", ".join(
        f"{v:.2f} at {k}" for k, v in over.items()) + ")")
    if cis:
        edge = [k for k, (a, b) in cis.items()
                if not ((-tol <= a and b <= tol) if abs(diffs[k]) <= tol
                        else (a > tol or b < -tol))]
        if edge:
            status += (f"; within sampling error of +-{tol:g} at {', '.join(edge)} (the 95 % "
                       "interval of the difference crosses it)")
    return status


def _skill_ci(value: float, boot: np.ndarray) -> str:
    lo, hi = interval(np.asarray(boot))
    return f"{value:+.2f} [{lo:+.2f}, {hi:+.2f}]"


def _ar_band_target(pr: Mapping[str, Any]) -> list[Target]:
    """Target (1): the default AR's 10 s skill on ``deck_z`` in the moderate and high test
    records within :data:`PREDICTABILITY_AR_BAND`, main protocol; the 1 Hz figure alongside."""
    lo, hi = PREDICTABILITY_AR_BAND
    lead = pr["protocol"].lead_s
    main = pr["main"]
    want = ("moderate", "high")
    text = (f"default AR {lead:g} s skill on deck_z within {lo:.2f}-{hi:.2f}, moderate and high "
            "test records (main protocol: section 7, real-time, the AR's own history, "
            "1 - RMSE / RMSE of the 50 s window mean; section 9's 1 Hz protocol alongside)")
    if "skipped" in main:
        return [(text, f"not measured: {main['skipped']}", "not decided")]
    cells, status, missing = [], {}, []
    syn = pr["synthetic"] if "skipped" not in pr["synthetic"] else {}
    for c in want:
        key = (c, "deck_z")
        if key not in main["skill"]:
            missing.append(c)
            continue
        v, boot = main["skill"][key], main["boot"][key]
        ci = interval(boot)
        st = band_status(v, lo, hi, (float(ci[0]), float(ci[1])))
        good, crosses = st.startswith("met"), "interval" in st
        note = [] if good else ["above the band" if v > hi else "below the band"]
        note += ["its 95 % interval crosses the band's edge"] if crosses else []
        status[c] = (good, f"{c} {', '.join(note)}" if note else "")
        cell = f"{c} {_skill_ci(v, boot)}"
        if c in syn:
            m = syn[c]["rows"]["deck_z"]["skill"]["AR"]
            cell += (f" (1 Hz protocol, 1 - MSE / MSE: {m:+.2f}, i.e. "
                     f"{1 - math.sqrt(max(1 - m, 0.0)):+.2f} as 1 - RMSE / RMSE)")
        cells.append(cell)
    measured = "; ".join(cells) if cells else "no moderate or high test record"
    if missing:
        measured += f"; no {' or '.join(missing)} test record in this run"
    if not status:
        return [(text, measured, "not decided")]
    ok = all(v[0] for v in status.values())
    verdict = ("met" if ok else "NOT met") + (" where measured" if missing else "")
    notes = [note for _, note in status.values() if note]
    return [(text, measured, verdict + (f" ({'; '.join(notes)})" if notes else ""))]


def _bandwidth_targets(pr: Mapping[str, Any]) -> list[Target]:
    """Target (2): ``nu >= PREDICTABILITY_MIN_BANDWIDTH`` for the channels of
    :data:`PREDICTABILITY_NU_CHANNELS` in every test record, one row per condition."""
    syn = pr["synthetic"]
    thr = PREDICTABILITY_MIN_BANDWIDTH
    chans = ", ".join(PREDICTABILITY_NU_CHANNELS)
    if "skipped" in syn:
        return [(f"spectral bandwidth nu >= {thr:g} for {chans}", f"not measured: "
                 f"{syn['skipped']}", "not decided")]
    rows: list[Target] = []
    for c, g in syn.items():
        recs = g["records"]
        cells, low = [], []
        for ch in PREDICTABILITY_NU_CHANNELS:
            nus = g["rows"][ch]["nu"]
            cells.append(f"{ch} " + " / ".join(f"{v:.2f}" for v in nus))
            low += [f"{ch} {r} {v:.2f}" for r, v in zip(recs, nus, strict=True) if v < thr]
        rows.append((f"spectral bandwidth nu >= {thr:g} for {chans}, {c} test records "
                     "(Welch, 1 Hz)", "; ".join(cells) + f" ({' / '.join(recs)})",
                     "met" if not low else f"NOT met (below at {', '.join(low)})"))
    return rows


def _hakusan_targets(pr: Mapping[str, Any]) -> list[Target]:
    """Target (3): the best linear 10 s skill of every condition within
    :data:`PREDICTABILITY_HAKUSAN_TOLERANCE` of HAKUSAN's, per measured channel."""
    tol = PREDICTABILITY_HAKUSAN_TOLERANCE
    syn, hk = pr["synthetic"], pr["measured"]
    lead = pr["protocol"].lead_s
    rows: list[Target] = []
    for ch in pr["measured_channels"]:
        text = (f"best linear {lead:g} s skill of the synthetic test records within {tol:g} of "
                f"HAKUSAN's, {ch} (section 9's 1 Hz protocol, each condition)")
        if "skipped" in syn or "skipped" in hk:
            why = syn.get("skipped") or hk.get("skipped")
            rows.append((text, f"not measured: {why}", "not decided"))
            continue
        h = hk["rows"][ch]
        hv, hb = h["skill"]["best linear"], h["boot"]["best linear"]
        diffs, cis, cells = {}, {}, [f"HAKUSAN {_skill_ci(hv, hb)}"]
        for c, g in syn.items():
            v = g["rows"][ch]["skill"]["best linear"]
            d = v - hv
            lo_d, hi_d = interval(g["rows"][ch]["boot"]["best linear"] - hb)
            diffs[c], cis[c] = d, (float(lo_d), float(hi_d))
            cells.append(f"{c} {v:+.2f} (difference {d:+.2f} [{lo_d:+.2f}, {hi_d:+.2f}])")
        rows.append((text, "; ".join(cells), tolerance_status(diffs, tol, cis)))
    return rows


def predictability_targets(pr: Mapping[str, Any]) -> list[Target]:
    """Section 9's targets (issue 19, item 7), each with the numbers and met / not met."""
    if "skipped" in pr:
        return []
    return _ar_band_target(pr) + _bandwidth_targets(pr) + _hakusan_targets(pr)


# ------------------------------------------------------------------------------- section 10
def noise_verdicts(nz: Mapping[str, Any]) -> list[str]:
    """Section 10's statements, per channel: which rows are worse than the measured window's
    mean against the TRUE future (the interval of skill below 0) and at which leads, and how far
    the skill against the true future falls from the noise-free run's at 5 and 10 s (the largest
    loss over the rows)."""
    if "skipped" in nz:
        return []
    leads = np.asarray(nz["leads"])
    idx = [int(np.argmin(np.abs(leads - x))) for x in BOUND_FRACTION_LEADS]
    out: list[str] = []
    for ch in nz["channels"]:
        parts, losses = [], {}
        for n in nz["methods"]:
            key = (ch, n, "true")
            worse, _ = worse_than(nz["boot"][key], nz["skill"][key], leads)
            if worse.size:
                parts.append(f"{n} at {lead_ranges(worse)}")
            d = nz["skill"][(ch, n, "noise-free")] - nz["skill"][key]
            losses[n] = [float(d[i]) for i in idx]
        big = max(losses, key=lambda n: max(losses[n]))
        out.append(f"{ch} (measured motion, {', '.join(nz['records'])}): worse than the "
                   "measured 50 s window mean against the true future: "
                   + ("; ".join(parts) if parts else "no row at any lead")
                   + f". Largest loss of skill against the noise-free run at "
                   f"{' / '.join(f'{leads[i]:g}' for i in idx)} s: {big} "
                   + " / ".join(f"{v:+.2f}" for v in losses[big]) + ".")
    return out
