"""Calibration of the default physics on the test split, with intervals.

Per condition and hull:

* every possible approach start of the test records flown to touchdown (always land), each with
  its own aircraft dispersion (``approach_outcomes(i, seed=i)``): the rate of every outcome
  class, the unsafe total with a Wilson interval, and the share of passes under the 10 ft
  (3.05 m) minimum ramp clearance (``low_ramp_clearance`` and ``ramp_strike``);
* the deck's vertical motion at the ramp (RMS over the records) and the median realised
  hook-to-ramp clearance on the nominal glideslope;
* the oracle (the true future of deck and aircraft: ``oracle_outcome`` and
  ``oracle_wave_off_outcome``) flown through whole episodes: its landings, the unsafe share of
  them with a Wilson interval, and its wave-offs;
* the latest wave-off that still clears: for approaches that end unsafely if flown on, the
  last time to go at which a wave-off called then climbs away clear of the deck. This is the
  physics that decides which forecast horizon pays: a decision later than that is no decision
  at all.

The targets, for the default hull (``cvn``) in the default condition, are those of the carrier
recovery issue (``tests/deck_env/test_calibration.py`` asserts them on the test split): always
land unsafe on 10-40 % of approaches, 5-35 % of passes under 10 ft, ramp motion 0.5-2.5 m RMS
(fleet-like: several times less than the DDG proxy's), the oracle unsafe on at most 1 % of its
landings; and every deck-contact class on at least 0.5 % of approaches in some condition (the
attitude limits, wingtip and hook geometry, are not expected to bind on a carrier: reported, not
required).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from deck_env.benchmark.common import make_env
from deck_env.touchdown import BOLTER_OUTCOMES, OUTCOMES, UNSAFE_OUTCOMES
from predictor._lib.intervals import wilson_interval

TARGET_ALWAYS_LAND_UNSAFE = (0.10, 0.40)
TARGET_BELOW_10FT = (0.05, 0.35)
TARGET_RAMP_RMS_M = (0.5, 2.5)
TARGET_ORACLE_UNSAFE_MAX = 0.01
TARGET_CLASS_MIN = 0.005
#: Classes an always-land pass can end in that the class target requires.
REQUIRED_CLASSES = ("trap", "bolter", "hard_landing", "ramp_strike", "low_ramp_clearance")


def always_land(u: Any) -> dict[str, Any]:
    """Outcome rates of every approach start flown to touchdown, with dispersion, and the
    deck's motion at the ramp."""
    n_rec = len(u.records)
    codes = np.concatenate([u.approach_outcomes(i, seed=i)[1] for i in range(n_rec)])
    n = len(codes)
    unsafe = int(np.isin(codes, [OUTCOMES.index(o) for o in UNSAFE_OUTCOMES]).sum())
    clearance = np.concatenate([u.scenario(i).truth.ramp_clearance for i in range(n_rec)])
    g = u.config.landing_geometry()
    ramp_z = np.concatenate([u.scenario(i).record.point_motion(g.ramp_x, g.target_y).z
                             for i in range(n_rec)])
    rates = {o: float(np.mean(codes == i)) for i, o in enumerate(OUTCOMES)}
    return {
        "n": n,
        "rates": rates,
        "unsafe": unsafe / n,
        "unsafe_ci": wilson_interval(unsafe, n),
        "below_10ft": rates["low_ramp_clearance"] + rates["ramp_strike"],
        "ramp_rms_m": float(np.std(ramp_z)),
        "median_ramp_clearance_m": float(np.median(clearance)),
    }


def oracle_episodes(env: Any, n_episodes: int) -> dict[str, Any]:
    """The oracle through ``n_episodes`` episodes (seeds 0..n-1): it waves off when continuing
    ends in a bolter or worse and the wave-off called now is not unsafe (its touch-and-goes
    count with the wave-offs, not the landings); the latest clearing wave-off
    of every approach that would end unsafely is recorded separately (:func:`latest_wave_off`)."""
    u = env.unwrapped
    bad = UNSAFE_OUTCOMES | BOLTER_OUTCOMES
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
            if out == "wave_off" or out == "touch_and_go":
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
    end unsafely: the last time to go [s] at which a wave-off called then clears the deck (an
    outcome ``wave_off``: by the manoeuvre's margin)."""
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

    def band(what: str, value: float, target: tuple[float, float], fmt: str = ".1%") -> str:
        ok = target[0] <= value <= target[1]
        return (f"{what} in {default_condition}: {value:{fmt}}; target "
                f"{target[0]:{fmt}}-{target[1]:{fmt}}: {'met' if ok else 'NOT met'}")

    if default_condition in cal:
        c = cal[default_condition]
        lo, hi = TARGET_ALWAYS_LAND_UNSAFE
        ok = lo <= c["unsafe"] <= hi
        out.append(f"always land in {default_condition}: unsafe on {c['unsafe']:.1%} "
                   f"({c['unsafe_ci'][0]:.1%}-{c['unsafe_ci'][1]:.1%}) of approaches; target "
                   f"{lo:.0%}-{hi:.0%}: {'met' if ok else 'NOT met'}")
        out.append(band("passes under 10 ft", c["below_10ft"], TARGET_BELOW_10FT))
        out.append(band("ramp motion RMS [m]", c["ramp_rms_m"], TARGET_RAMP_RMS_M, ".2f"))
        o = c["oracle"]
        ok = o["unsafe"] <= TARGET_ORACLE_UNSAFE_MAX
        out.append(f"oracle in {default_condition}: unsafe on {o['unsafe']:.2%} "
                   f"({o['unsafe_ci'][0]:.2%}-{o['unsafe_ci'][1]:.2%}) of {o['landings']} "
                   f"landings; target at most {TARGET_ORACLE_UNSAFE_MAX:.0%}: "
                   f"{'met' if ok else 'NOT met'}")
    if len(cal) > 1:
        missing = [o for o in REQUIRED_CLASSES
                   if max(c["rates"][o] for c in cal.values()) < TARGET_CLASS_MIN]
        out.append("every deck-contact class (" + ", ".join(REQUIRED_CLASSES) + ") on at least "
                   "0.5 % of approaches in some condition: "
                   + ("met" if not missing else f"NOT met ({', '.join(missing)})"))
    return out


def rotorcraft_calibration(records: list[Any], n_episodes: int) -> dict[str, Any]:
    """``DeckLandingRotorcraft-v0`` with its defaults on ``records`` (one condition's test
    records): the hover height set by each record's sea, the outcome of landing now at every
    call time (the share that lands safely), and the oracle (the true future of both choices:
    it lands exactly when the landing would be secured, aborts a descent that would not be when
    the abort ranks better) through ``n_episodes`` episodes: its unsafe share with a Wilson
    interval and the share of its episodes the deck meets in the hover (``hover_contact``, which
    waiting cannot avoid)."""
    import gymnasium as gym

    from deck_env.rotorcraft.physics import OUTCOMES as RC_OUTCOMES
    from deck_env.rotorcraft.physics import UNSAFE_OUTCOMES as RC_UNSAFE

    env = gym.make("DeckLandingRotorcraft-v0", records=list(records), predictor="none",
                   use_cache=False, progress=False)
    u = env.unwrapped
    codes = np.concatenate([u.land_now_outcomes(i)[1] for i in range(len(u.records))])
    rank = {"secured": 0, "aborted": 1, "timeout": 1}
    unsafe = contact = 0
    for seed in range(n_episodes):
        env.reset(seed=seed)
        done, outcomes = False, []
        while not done:
            a = 0
            if u.land_allowed():
                a = int(u.oracle_outcome() == "secured")
            elif u.abort_allowed():
                go_on = rank.get(u.oracle_outcome(), 3)
                a = int(go_on > 0 and rank.get(u.oracle_abort_outcome(), 3) < go_on)
            _, _, term, trunc, info = env.step(a)
            done = term or trunc
            if info["outcome"] is not None:
                outcomes.append(info["outcome"])
        unsafe += any(o in RC_UNSAFE for o in outcomes)
        contact += "hover_contact" in outcomes
    return {
        "hover_heights_m": [float(h) for h in u.hover_heights],
        "n_calls": int(codes.size),
        "land_now_rates": {o: float(np.mean(codes == i)) for i, o in enumerate(RC_OUTCOMES)},
        "oracle_episodes": n_episodes,
        "oracle_unsafe": unsafe / n_episodes,
        "oracle_unsafe_ci": wilson_interval(unsafe, n_episodes),
        "oracle_hover_contact": contact / n_episodes,
    }
