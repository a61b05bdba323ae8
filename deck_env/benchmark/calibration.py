"""Calibration of the default physics on the test split, with intervals.

Per condition and hull:

* every possible approach start of the test records flown to touchdown (always land), each with
  its own aircraft dispersion (``approach_outcomes(i, seed=i)``): the rate of every outcome
  class and the unsafe total with a Wilson interval;
* the median realised hook-to-ramp clearance on the nominal glideslope;
* the oracle (the true future of deck and aircraft: ``oracle_outcome`` and
  ``oracle_wave_off_outcome``) flown through whole episodes: its landings, the unsafe share of
  them with a Wilson interval, and its wave-offs;
* the latest wave-off that still clears: for approaches that end unsafely if flown on, the
  last time to go at which a wave-off called then climbs away without touching the deck. This
  is the physics that decides which forecast horizon pays: a decision later than that is no
  decision at all.

The targets are those of the issue 11 calibration (``tests/deck_env/test_calibration.py``
asserts them on the full test split): always land unsafe on 10-40 % of approaches in the default
condition, the oracle unsafe on at most 2 % of its landings, every outcome class on at least
0.5 % of approaches in some condition, the median clearance in low seas at least 3 m.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from deck_env.benchmark.common import make_env
from deck_env.touchdown import OUTCOMES, UNSAFE_OUTCOMES
from predictor._lib.intervals import wilson_interval

TARGET_ALWAYS_LAND_UNSAFE = (0.10, 0.40)
TARGET_ORACLE_UNSAFE_MAX = 0.02
TARGET_CLASS_MIN = 0.005
TARGET_LOW_CLEARANCE_M = 3.0


def always_land(u: Any) -> dict[str, Any]:
    """Outcome rates of every approach start flown to touchdown, with dispersion."""
    codes = np.concatenate([u.approach_outcomes(i, seed=i)[1] for i in range(len(u.records))])
    n = len(codes)
    unsafe = int(np.isin(codes, [OUTCOMES.index(o) for o in UNSAFE_OUTCOMES]).sum())
    clearance = np.concatenate([u.scenario(i).truth.ramp_clearance
                                for i in range(len(u.records))])
    return {
        "n": n,
        "rates": {o: float(np.mean(codes == i)) for i, o in enumerate(OUTCOMES)},
        "unsafe": unsafe / n,
        "unsafe_ci": wilson_interval(unsafe, n),
        "median_ramp_clearance_m": float(np.median(clearance)),
    }


def oracle_episodes(env: Any, n_episodes: int) -> dict[str, Any]:
    """The oracle through ``n_episodes`` episodes (seeds 0..n-1): it waves off when continuing
    ends in a bolter or worse and the wave-off called now clears; the latest clearing wave-off
    of every approach that would end unsafely is recorded separately (:func:`latest_wave_off`)."""
    u = env.unwrapped
    bad = UNSAFE_OUTCOMES | {"bolter"}
    landings = unsafe = wave_offs = 0
    for seed in range(n_episodes):
        env.reset(seed=seed)
        done = False
        while not done:
            a = int(u.oracle_outcome() in bad
                    and u.oracle_wave_off_outcome() not in UNSAFE_OUTCOMES)
            _, _, term, trunc, info = env.step(a)
            done = term or trunc
            out = info["outcome"]
            if out == "wave_off":
                wave_offs += 1
            elif out is not None:
                landings += 1
                unsafe += out in UNSAFE_OUTCOMES
    return {
        "episodes": n_episodes, "landings": landings, "wave_offs": wave_offs,
        "unsafe": unsafe / landings if landings else float("nan"),
        "unsafe_ci": wilson_interval(unsafe, landings),
        "unsafe_n": unsafe,
    }


def latest_wave_off(env: Any, n_approaches: int) -> dict[str, Any]:
    """Among ``n_approaches`` approaches flown on (seeds 0..n-1, one approach each), those that
    end unsafely: the last time to go [s] at which a wave-off called then clears the deck."""
    u = env.unwrapped
    latest: list[float] = []
    never = 0
    n_unsafe = 0
    for seed in range(n_approaches):
        _, info = env.reset(seed=seed)
        if u.oracle_outcome() not in UNSAFE_OUTCOMES:
            continue
        n_unsafe += 1
        last = None
        while True:
            if u.wave_off_allowed() and u.oracle_wave_off_outcome() == "wave_off":
                last = info["time_to_go"]
            _, _, term, trunc, info = env.step(0)
            if info["outcome"] is not None or term or trunc:
                break
        if last is None:
            never += 1
        else:
            latest.append(last)
    arr = np.asarray(latest)
    q = (np.quantile(arr, [0.1, 0.5, 0.9]).tolist() if len(arr) else [float("nan")] * 3)
    return {"approaches": n_approaches, "unsafe": n_unsafe, "never_clears": never,
            "latest_ttg_q10_50_90": q}


def calibration_section(sets: dict[str, dict[str, list[Any]]], hull: str, quick: bool
                        ) -> dict[str, dict[str, Any]]:
    """Every statistic of the module docstring per condition of ``sets`` (test records)."""
    out = {}
    for cond, s in sets.items():
        env = make_env(records=list(s["test"]), predictor="none", use_cache=False, hull=hull,
                       progress=False)
        u = env.unwrapped
        res = always_land(u)
        res["oracle"] = oracle_episodes(env, 40 if quick else 200)
        res["latest_wave_off"] = latest_wave_off(env, 100 if quick else 600)
        out[cond] = res
    return out


def calibration_verdicts(cal: dict[str, dict[str, Any]], default_condition: str = "moderate"
                         ) -> list[str]:
    """Met / not met against the targets of the module docstring, from the numbers."""
    out = []
    if default_condition in cal:
        c = cal[default_condition]
        lo, hi = TARGET_ALWAYS_LAND_UNSAFE
        ok = lo <= c["unsafe"] <= hi
        out.append(f"always land in {default_condition}: unsafe on {c['unsafe']:.1%} "
                   f"({c['unsafe_ci'][0]:.1%}-{c['unsafe_ci'][1]:.1%}) of approaches; target "
                   f"{lo:.0%}-{hi:.0%}: {'met' if ok else 'NOT met'}")
        o = c["oracle"]
        ok = o["unsafe"] <= TARGET_ORACLE_UNSAFE_MAX
        out.append(f"oracle in {default_condition}: unsafe on {o['unsafe']:.2%} "
                   f"({o['unsafe_ci'][0]:.2%}-{o['unsafe_ci'][1]:.2%}) of {o['landings']} "
                   f"landings; target at most {TARGET_ORACLE_UNSAFE_MAX:.0%}: "
                   f"{'met' if ok else 'NOT met'}")
    if len(cal) > 1:
        missing = [o for o in OUTCOMES if o != "wave_off"
                   and max(c["rates"][o] for c in cal.values()) < TARGET_CLASS_MIN]
        out.append("every outcome class on at least 0.5 % of approaches in some condition: "
                   + ("met" if not missing else f"NOT met ({', '.join(missing)})"))
    if "low" in cal:
        m = cal["low"]["median_ramp_clearance_m"]
        out.append(f"median realised ramp clearance in low seas {m:.2f} m; target at least "
                   f"{TARGET_LOW_CLEARANCE_M:g} m: "
                   f"{'met' if m >= TARGET_LOW_CLEARANCE_M else 'NOT met'}")
    return out
