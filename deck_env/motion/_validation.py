"""The checks every loaded motion sample passes (:mod:`deck_env.motion.io`): finite values,
strictly increasing time and a uniform time grid (kept as written, snapped within
:data:`TIME_JITTER_FRACTION`, or resampled), each error naming the file, the column and the
line; the warnings about units that look wrong (:func:`_unit_doubts`); and the record built
from the checked series."""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from deck_env.motion.record import (
    ANGULAR_DOFS,
    DOFS,
    UNIFORM_RTOL,
    DerivedNotFiniteError,
    MotionRecord,
)

#: Timestamps that deviate from a uniform grid by at most this fraction of the nominal step load
#: without ``resample``: they are snapped to the grid (values untouched) and the inferred rate is
#: reported. 2 % covers timestamps rounded to 1 ms up to 40 Hz (and at any rate whose step is a
#: whole number of ms), and the float64 resolution of epoch times (2.4e-7 s at 1.7e9 s). Coarser
#: rounding (ms at 60 Hz: up to 3 %) or real jitter needs ``resample=True``. *Assumed* bound, not
#: from a source: half a step would be the limit of "which sample is this"; 2 % keeps the timing
#: error below 2 ms at 10 Hz.
TIME_JITTER_FRACTION = 0.02

#: The nominal rate is the "nice" rate (3 significant figures or fewer, of the rate or of the step)
#: within this relative distance of the measured mean step, else the measured step itself.
RATE_MATCH_RTOL = 1e-3

#: ``resample=True`` interpolates across an interval of at most this many nominal steps unless
#: ``max_gap_s`` says otherwise; a longer gap is an error (or a segment boundary for
#: :func:`load_motion_segments`). Three steps (*assumed*): one or two lost samples are bridged, a
#: dropout is not.
MAX_GAP_PERIODS = 3

#: Angle columns read as degrees only because nothing said otherwise (no unit in ``units=`` or
#: in the header) whose whole-record peak ``|value|`` is below this, in a record at least
#: :data:`RADIAN_CHECK_MIN_S` long, get a warning that they could be radians. 0.35 rad is 20 deg:
#: a ship at sea rarely rolls further, so a record in radians stays below it; a record in
#: degrees stays below 0.35 deg only in calm water (a large ship in harbour or sea state 0-2 can),
#: so the warning says "could" and goes away when the unit is given (``units="deg"``). No rule on
#: amplitudes, rates or spectra tells radians from calm degrees (their ratios are unit-free), so
#: this one cannot be silent on every calm record in degrees whose unit is left unsaid.
RADIAN_LIKE_PEAK = 0.35

#: The shortest record [s] the :data:`RADIAN_LIKE_PEAK` rule looks at: several roll periods
#: (up to 20 s), so a peak below it is the record's, not one quiet stretch's.
RADIAN_CHECK_MIN_S = 60.0

#: A rate column this close (relative) to 180/pi (or 1/0.3048, feet) times, or that many times
#: smaller than, the time derivative of its displacement column, with correlation above
#: :data:`_RATIO_MIN_CORR`, is a unit mix-up (radians and degrees, feet and metres). 25 % leaves
#: room for central differences of a coarsely sampled record (10 % low at 8 samples a period).
_RATIO_RTOL = 0.25
_RATIO_MIN_CORR = 0.9
_MIXUPS = {"angle": (180.0 / math.pi, "radians and degrees"),
           "length": (1.0 / 0.3048, "feet and metres")}

#: The loader's log (the time grid it inferred), named after its public module.
_log = logging.getLogger("deck_env.motion.io")


def _rebuild(t, series: dict[str, np.ndarray], meta, derived=(), fs=None,
             labels: Mapping[str, str] | None = None, path: Path | None = None,
             lines: np.ndarray | None = None) -> MotionRecord:
    """A record from the loaded series; errors name ``path``, the column and the file line."""
    disp = {k: v for k, v in series.items() if "." not in k}
    vel = {k.split(".")[0]: v for k, v in series.items() if k.endswith(".velocity")}
    acc = {k.split(".")[0]: v for k, v in series.items() if k.endswith(".acceleration")}
    try:
        rec = MotionRecord(t, disp, vel, acc, meta, fs=fs)
    except DerivedNotFiniteError as exc:
        key = exc.dof if exc.source == "displacement" else f"{exc.dof}.{exc.source}"
        col = labels.get(key, labels.get(exc.dof)) if labels else None
        origin = f"column {col!r}" if col is not None else f"array '{exc.dof}_{exc.source}'"
        raise ValueError(
            f"{path}: the {exc.dof} {exc.quantity} derived from {origin} is not finite at "
            f"{_where(lines, exc.sample)}: the values are too large to difference in float64 "
            "(overflow); check the column and its units"
        ) from None
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if derived:
        rec = rec.with_derived(derived)
    return rec


def _where(lines: np.ndarray | None, i: int) -> str:
    """Where sample ``i`` is: its 1-based file line, or its index in an array file."""
    return f"line {int(lines[i])}" if lines is not None else f"sample {i} (0-based index)"


def _check_finite(a: np.ndarray, name: str, path: Path, lines, stage: str = "") -> np.ndarray:
    """``a`` if every value is finite; else a ``ValueError`` naming the column and the line.

    ``stage`` says which step overflowed (unit conversion, interpolation); empty for the file's
    own values.
    """
    if a.ndim != 1:
        raise ValueError(f"{path}: column {name!r} is not one-dimensional")
    bad = ~np.isfinite(a)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        what = (f"is not finite {stage} (the values are too large for float64)" if stage else
                "has a NaN or inf value (or one too large for float64)")
        raise ValueError(f"{path}: column {name!r} {what} at {_where(lines, i)}")
    return a


def _t(x: float) -> str:
    """A time for a message, exactly as float64 holds it (``repr``, not numpy's ``np.float64``)."""
    return repr(float(x))


def _round_sig(x: float, sig: int) -> float:
    return float(f"{x:.{sig}g}")


def _nominal_step(dt: np.ndarray) -> tuple[float, float | None]:
    """``(step, nice rate or None)`` from positive intervals ``dt``.

    The measured step is the mean of the intervals up to 1.5 times the median (so gaps do not
    count; the median alone is biased for rounded timestamps: 1 ms rounding at 60 Hz gives
    intervals of 16 and 17 ms, median 17). The nice rate is the first of the rate or the step
    rounded to 1, 2, 3 significant figures within :data:`RATE_MATCH_RTOL` of the measured step.
    """
    med = float(np.median(dt))
    core = dt[dt <= 1.5 * med]
    m = float(np.mean(core))
    for sig in (1, 2, 3):
        fs_c = _round_sig(1.0 / m, sig)
        if fs_c > 0 and abs(1.0 / fs_c - m) <= RATE_MATCH_RTOL * m:
            return 1.0 / fs_c, fs_c
        dt_c = _round_sig(m, sig)
        if dt_c > 0 and abs(dt_c - m) <= RATE_MATCH_RTOL * m:
            return dt_c, 1.0 / dt_c
    return m, None


def _repeated_time(path: Path, t: np.ndarray, lines, i: int) -> ValueError:
    """The error for sample ``i`` repeating the time of sample ``i - 1``."""
    return ValueError(f"{path}: time is not strictly increasing: t={_t(t[i])} s is repeated at "
                      f"{_where(lines, i - 1)} and {_where(lines, i)}")


def _check_increasing(t: np.ndarray, path: Path, lines) -> None:
    dt = np.diff(t)
    bad = np.flatnonzero(~(dt > 0))
    if not bad.size:
        return
    i = int(bad[0]) + 1
    if t[i] == t[i - 1]:
        raise _repeated_time(path, t, lines, i)
    raise ValueError(
        f"{path}: time is not strictly increasing: it jumps backwards from t={_t(t[i - 1])} s "
        f"({_where(lines, i - 1)}) to t={_t(t[i])} s ({_where(lines, i)}). If the file holds "
        "several runs one after another (time restarting, e.g. at 0), "
        "load_motion_segments(path, ...) returns one record per run, or split the file."
    )


def _gap_bound(step: float, max_gap_s: float | None) -> float:
    return MAX_GAP_PERIODS * step if max_gap_s is None else float(max_gap_s)


def _time_grid(t: np.ndarray, path: Path, lines, resample: bool, max_gap_s: float | None):
    """Check ``t``; return ``(time, resample_grid or None, info or None)``.

    Exactly uniform times (to :data:`~deck_env.motion.record.UNIFORM_RTOL`) come back unchanged
    with no info. Times within :data:`TIME_JITTER_FRACTION` of a uniform grid at the nominal rate
    come back snapped to that grid. Otherwise, with ``resample``, a uniform grid to interpolate
    onto (after refusing gaps longer than ``max_gap_s``); without it, a ``ValueError``.
    """
    n = t.shape[0]
    if n < 2:
        raise ValueError(f"{path}: fewer than two samples ({n}); a record needs two")
    _check_increasing(t, path, lines)
    dt = np.diff(t)
    step0 = (t[-1] - t[0]) / (n - 1)
    if float(np.max(np.abs(dt - step0))) <= UNIFORM_RTOL * step0 + 1e-9:
        return t, None, None  # uniform as written: kept bit for bit (and fs = 1 / mean step)
    step, nice = _nominal_step(dt)
    k = np.arange(n, dtype=np.float64)
    best = None
    for s, f in ((step, nice), (step0, None)) if nice is not None else ((step, None),):
        resid = t - (t[0] + k * s)
        off = float(np.median(resid))
        jit = float(np.max(np.abs(resid - off)))
        if jit <= TIME_JITTER_FRACTION * s:
            best = (s, f, off, jit)
            break
    bound = _gap_bound(step, max_gap_s)
    fs_nom = nice if nice is not None else 1.0 / step
    info = {
        "nominal_fs": fs_nom,
        "nominal_dt_s": step,
        "nice_rate": nice is not None,
        "jitter_bound_fraction": TIME_JITTER_FRACTION,
    }
    if best is not None:
        s, f, off, jit = best
        grid = (t[0] + off) + k * s
        info.update(nominal_fs=f if f is not None else 1.0 / s, nominal_dt_s=s,
                    nice_rate=f is not None, max_jitter_s=jit, action="snapped")
        _log.info("%s: timestamps deviate up to %.3g s (%.2g%% of the step) from a uniform "
                  "%g Hz grid; snapped to it (within TIME_JITTER_FRACTION = %g)",
                  path, jit, 100 * jit / s, info["nominal_fs"], TIME_JITTER_FRACTION)
        return grid, None, info
    gaps = np.flatnonzero(dt > bound)
    if resample:
        if gaps.size:
            i = int(gaps[0])
            how = ("given" if max_gap_s is not None
                   else f"{MAX_GAP_PERIODS} nominal steps of {step:.6g} s")
            raise ValueError(
                f"{path}: resample=True would interpolate across a gap of {dt[i]:.6g} s from "
                f"t={_t(t[i])} s ({_where(lines, i)}) to t={_t(t[i + 1])} s "
                f"({_where(lines, i + 1)}), longer than max_gap_s = {bound:.6g} s "
                f"({how}); pass a larger max_gap_s to bridge it, or use "
                "load_motion_segments(path, ...) for one record per stretch without gaps"
            )
        m = int(math.floor((t[-1] - t[0]) / step + 1e-9)) + 1
        grid = t[0] + np.arange(m, dtype=np.float64) * step
        info.update(max_jitter_s=None, action="resampled")
        _log.info("%s: irregular timestamps resampled onto a uniform %g Hz grid (%d -> %d "
                  "samples, linear interpolation)", path, fs_nom, n, m)
        return t, grid, info
    fix = (f"pass resample=True to interpolate onto a uniform {fs_nom:g} Hz grid (bridging "
           f"intervals up to max_gap_s, default {MAX_GAP_PERIODS} steps), or "
           "load_motion_segments(path, ...) to split at gaps")
    if gaps.size:
        i = int(gaps[0])
        raise ValueError(
            f"{path}: time is irregularly sampled: a gap of {dt[i]:.6g} s from t={_t(t[i])} s "
            f"({_where(lines, i)}) to t={_t(t[i + 1])} s ({_where(lines, i + 1)}), where the "
            f"nominal step is {step:.6g} s; {fix}"
        )
    off_step = np.flatnonzero(np.abs(dt - step) > TIME_JITTER_FRACTION * step)
    if off_step.size:
        i = int(off_step[0])
        where = (f"the interval from t={_t(t[i])} s ({_where(lines, i)}) to t={_t(t[i + 1])} s "
                 f"({_where(lines, i + 1)}) is {dt[i]:.6g} s")
    else:  # slow drift: no single interval is off, the grid is
        resid = t - (t[0] + k * step)
        resid -= np.median(resid)
        i = int(np.argmax(np.abs(resid)))
        where = f"t={_t(t[i])} s ({_where(lines, i)}) is {resid[i]:.3g} s off the grid"
    raise ValueError(
        f"{path}: time is irregularly sampled: {where}, the nominal step is {step:.6g} s and "
        f"timestamps may deviate from a uniform grid by at most {TIME_JITTER_FRACTION:.0%} of "
        f"it (TIME_JITTER_FRACTION); {fix}"
    )


def _unit_doubts(t: np.ndarray, series: Mapping[str, np.ndarray], labels: Mapping[str, str],
                 sources: Mapping[str, str], radian_names: set[str]) -> list[str]:
    """Messages about units that look wrong in loaded ``series`` (record units, key -> values).

    ``sources`` says where each key's unit came from (``"units"``, ``"header"``, ``"assumed"``);
    ``radian_names`` are the keys whose column name has the word rad(ians). Three rules:

    - an angle column read as degrees by assumption whose name says radians (peak
      ``|value|`` at most 2 pi);
    - every angle displacement column read as degrees by assumption (and not constant) has a
      peak ``|value|`` below :data:`RADIAN_LIKE_PEAK` and the record spans at least
      :data:`RADIAN_CHECK_MIN_S` (could be radians: see there for why it can fire on calm water);
    - a velocity (acceleration) column that is about 180/pi (1/0.3048) times, or that many times
      smaller than, the time derivative of the same DOF's displacement (velocity) column, whatever
      their units' sources (one is in radians or feet, the other in degrees or metres). Skipped
      where time is not strictly increasing.
    """
    out: list[str] = []
    angles = [k for k in series if k.split(".")[0] in ANGULAR_DOFS]
    for k in angles:
        if sources.get(k) == "assumed" and k in radian_names:
            peak = float(np.max(np.abs(series[k])))
            if peak <= 2 * math.pi:
                out.append(
                    f"column {labels[k]!r} ({k}) is read as degrees (no unit given in units= or "
                    f"its header) but its name says radians (peak |value| {peak:.3g}); pass "
                    f"units={{{k!r}: 'rad'}} if it is in radians, units={{{k!r}: 'deg'}} if not"
                )
    quiet = [k for k in angles if "." not in k and sources.get(k) == "assumed"
             and k not in radian_names and np.ptp(series[k]) > 0]
    span = float(t[-1] - t[0]) if t.size else 0.0
    if quiet and span >= RADIAN_CHECK_MIN_S:
        peaks = {k: float(np.max(np.abs(series[k]))) for k in quiet}
        if max(peaks.values()) < RADIAN_LIKE_PEAK:
            cols = ", ".join(f"{labels[k]!r} ({k}) {v:.3g}" for k, v in peaks.items())
            out.append(
                f"angle columns read as degrees (no unit given in units= or the header) could be "
                f"radians: their peak |values| over {span:.0f} s are all below "
                f"{RADIAN_LIKE_PEAK} ({cols}). In radians that is a ship at sea (0.35 rad = "
                "20 deg); in degrees, calm water. Pass units={'angle': 'rad'} if they are "
                "radians, or units={'angle': 'deg'} to say they are degrees"
            )
    dt = np.diff(t)
    if t.size < 3 or not np.all(dt > 0):
        return out
    for dof in DOFS:
        kind = "angle" if dof in ANGULAR_DOFS else "length"
        factor, pair = _MIXUPS[kind]
        for lo, hi in ((dof, f"{dof}.velocity"), (f"{dof}.velocity", f"{dof}.acceleration")):
            if lo not in series or hi not in series:
                continue
            d = np.gradient(series[lo], t, edge_order=2)
            y = series[hi]
            d0, y0 = d - d.mean(), y - y.mean()
            dd, yy = float(np.dot(d0, d0)), float(np.dot(y0, y0))
            if dd == 0.0 or yy == 0.0:
                continue
            gain = float(np.dot(d0, y0)) / dd
            corr = float(np.dot(d0, y0)) / math.sqrt(dd * yy)
            if corr < _RATIO_MIN_CORR or gain <= 0:
                continue
            if min(abs(math.log(gain / factor)), abs(math.log(gain * factor))) < math.log1p(
                    _RATIO_RTOL):
                out.append(
                    f"column {labels[hi]!r} ({hi}) is {gain:.3g} times the time derivative of "
                    f"column {labels[lo]!r} ({lo}) (correlation {corr:.2f}), where one unit for "
                    f"both would give 1: their units look mixed up ({pair}, a factor "
                    f"{factor:.4g}); check each column's unit (units= or its header)"
                )
    return out
