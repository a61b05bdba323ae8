"""Forecast quality in the env: RMSE of the forecast deck height at the target per predictor,
forecast channels and update interval, and the verdicts drawn from them."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from deck_env.benchmark.common import make_env
from predictor._lib.verdicts import compare_deterministic

#: Leads [s] of the RMSE table.
LEADS = (3.0, 5.0, 8.0, 10.0)


@dataclasses.dataclass
class ForecastResult:
    predictor: str
    channels: str
    condition: str
    rmse: dict[float, float]  # lead -> RMSE of deck z at the target [m]


def rmse_of(u: Any, leads: Sequence[float] = LEADS) -> dict[float, float]:
    """RMSE [m] of the forecast deck height at the target (``fc_z_lead``) at those of ``leads``
    that the env's layout has (its own tables: no recomputation), over every decision time of
    the env's records whose future lies inside them."""
    lay = list(u.layout.lead_times_s)
    leads = [x for x in leads if x in lay]
    err2: dict[float, list[np.ndarray]] = {x: [] for x in leads}
    for r in range(len(u.records)):
        s = u.scenario(r)
        t = s.grid.time(s.grid.ks)
        for x in leads:
            ok = t + x <= s.record.time[-1]
            truth = np.interp(t[ok] + x, s.record.time, s.deck[0])
            err2[x].append((s.forecasts.fc_lead[ok, lay.index(x)] - truth) ** 2)
    return {x: float(np.sqrt(np.mean(np.concatenate(v)))) for x, v in err2.items()}


def forecast_section(sets: dict[str, dict[str, list[Any]]], cache_dir: str,
                     predictors: tuple[str, ...], paper: bool, deck_point: tuple[str, ...]
                     ) -> list[ForecastResult]:
    """Per-DOF forecasts of every predictor in every condition, the deck-point channel for
    ``deck_point`` predictors, and ``sine-paper`` in moderate if ``paper``."""
    out = []
    for cond, s in sets.items():
        preds = list(predictors) + (["sine-paper"] if paper and cond == "moderate" else [])
        for pred in preds:
            for ch in ("dof", "deck_point") if pred in deck_point else ("dof",):
                env = make_env(records={"test": s["test"], "train": s["train"]}, split="test",
                               predictor=pred, forecast_channels=ch, cache_dir=cache_dir,
                               progress=False)
                out.append(ForecastResult(pred, ch, cond, rmse_of(env.unwrapped.prepare())))
    return out


def update_interval_section(s: dict[str, list[Any]], cache_dir: str, cond: str
                            ) -> list[ForecastResult]:
    out = []
    for update in (1.0, 2.0):
        env = make_env(records={"test": s["test"], "train": s["train"]}, split="test",
                       predictor="sine", cache_dir=cache_dir, progress=False,
                       forecast_update_s=update)
        out.append(ForecastResult(f"sine, update every {update:g} s", "dof", cond,
                                  rmse_of(env.unwrapped.prepare())))
    return out


def _by(results: list[ForecastResult]) -> dict[tuple[str, str, str], ForecastResult]:
    return {(r.condition, r.predictor, r.channels): r for r in results}


def channel_verdicts(results: list[ForecastResult]) -> list[str]:
    """Per-DOF against deck-point forecasts, per (condition, predictor, lead), within the
    deterministic tolerance."""
    by = _by(results)
    out = []
    for (cond, pred, ch), r in sorted(by.items()):
        q = by.get((cond, pred, "deck_point"))
        if ch != "dof" or q is None:
            continue
        vs = [compare_deterministic("per DOF", "deck point", r.rmse[x], q.rmse[x],
                                    f"RMSE at {x:g} s") for x in LEADS]
        tally = {k: sum(v.outcome == k for v in vs) for k in ("lower", "tie", "higher")}
        out.append(f"{cond}, {pred}: per-DOF RMSE lower at {tally['lower']}, tied at "
                   f"{tally['tie']}, higher at {tally['higher']} of {len(LEADS)} leads ("
                   + "; ".join(f"{x:g} s {r.rmse[x]:.3f} vs {q.rmse[x]:.3f} m" for x in LEADS)
                   + ")")
    return out


def shrinkage_verdicts(results: list[ForecastResult]) -> list[str]:
    """Shrunk against unshrunk (``sine`` vs ``sine-raw``, ``ar`` vs ``ar-raw``), per lead."""
    by = _by(results)
    out = []
    for (cond, pred, ch), r in sorted(by.items()):
        raw = by.get((cond, f"{pred}-raw", ch))
        if raw is None or pred.endswith("-raw"):
            continue
        vs = [compare_deterministic("shrunk", "unshrunk", r.rmse[x], raw.rmse[x],
                                    f"RMSE at {x:g} s") for x in LEADS]
        tally = {k: [f"{x:g} s" for x, v in zip(LEADS, vs, strict=True) if v.outcome == k]
                 for k in ("lower", "tie", "higher")}
        out.append(f"{cond}, {pred} ({ch}): shrinking lowers the RMSE at "
                   f"{', '.join(tally['lower']) or 'no lead'}, ties at "
                   f"{', '.join(tally['tie']) or 'no lead'}, raises it at "
                   f"{', '.join(tally['higher']) or 'no lead'}")
    return out


def loss_verdicts(results: list[ForecastResult], baselines: tuple[str, ...] = (
        "ar", "mean", "persistence")) -> list[str]:
    """Where the sine-summation forecasts (every sine variant, per DOF) lose to a baseline."""
    by = _by(results)
    out = []
    for (cond, pred, ch), r in sorted(by.items()):
        if ch != "dof" or not pred.startswith("sine"):
            continue
        losses = []
        for base in baselines:
            b = by.get((cond, base, "dof"))
            if b is None:
                continue
            leads = [f"{x:g} s" for x in LEADS if compare_deterministic(
                base, pred, b.rmse[x], r.rmse[x], "RMSE").outcome == "lower"]
            if leads:
                losses.append(f"{base} at {', '.join(leads)}")
        out.append(f"{cond}, {pred}: " + ("loses to " + "; ".join(losses) if losses
                                          else "beats or ties every baseline measured"))
    return out


def best_at(results: list[ForecastResult], lead: float, deployable: bool = True) -> list[str]:
    """Per condition, the predictor (per DOF) with the lowest RMSE at ``lead`` and those tied
    with it (oracle and none excluded when ``deployable``)."""
    out = []
    for cond in sorted({r.condition for r in results}):
        rs = [r for r in results if r.condition == cond and r.channels == "dof"
              and not (deployable and r.predictor in ("oracle", "none"))]
        if not rs:
            continue
        best = min(rs, key=lambda r: r.rmse[lead])
        tied = [r.predictor for r in rs if r is not best and compare_deterministic(
            r.predictor, best.predictor, r.rmse[lead], best.rmse[lead], "RMSE").outcome == "tie"]
        out.append(f"{cond}: {best.predictor} ({best.rmse[lead]:.3f} m)"
                   + (f", tied with {', '.join(tied)}" if tied else ""))
    return out
