"""Statistics of a motion record, for ``deck-landing info`` and reports.

Per DOF: mean, RMS (about zero), standard deviation, significant amplitude and dominant period;
plus the vertical motion of a deck point (the hull's target touchdown point by default).

- Significant amplitude is ``2 std``: for a narrow-band Gaussian process the significant
  (mean of the highest third) single amplitude is ``2 sigma`` (so significant height is
  ``4 sigma``, as for waves, facts file "Sea states"); it is only approximate for broad spectra.
- Dominant period is ``1 / f_peak`` of a Welch power spectral density estimate (scipy), with
  segments of about 256 s (or the whole record if shorter), Hann window.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from deck_env.motion.hulls import Hull, get_hull
from deck_env.motion.record import DOF_UNITS, MotionRecord

__all__ = ["DofStats", "PointStats", "RecordSummary", "dominant_period", "format_summary",
           "summarize"]


@dataclasses.dataclass(frozen=True)
class DofStats:
    dof: str
    unit: str
    mean: float
    rms: float
    std: float
    significant_amplitude: float
    dominant_period_s: float
    velocity_rms: float
    acceleration_rms: float


@dataclasses.dataclass(frozen=True)
class PointStats:
    x: float
    y: float
    z_rms: float
    vz_rms: float
    az_rms: float
    z_significant_amplitude: float
    vz_significant_amplitude: float
    z_max: float
    z_min: float


@dataclasses.dataclass(frozen=True)
class RecordSummary:
    description: str
    n_samples: int
    fs: float
    duration_s: float
    dofs: tuple[DofStats, ...]
    point: PointStats | None
    point_note: str | None = None


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a))))


def dominant_period(values: np.ndarray, fs: float, segment_s: float = 256.0) -> float:
    """Period [s] of the Welch PSD peak of ``values`` (``nan`` for a constant signal)."""
    from scipy import signal

    x = np.asarray(values, dtype=np.float64)
    if x.shape[0] < 4 or np.std(x) == 0:
        return math.nan
    nperseg = int(min(x.shape[0], max(8, round(segment_s * fs))))
    f, p = signal.welch(x - x.mean(), fs=fs, nperseg=nperseg, window="hann")
    i = int(np.argmax(p[1:])) + 1  # skip the zero frequency
    return float(1.0 / f[i])


def summarize(
    record: MotionRecord,
    point: tuple[float, float] | None = None,
    hull: str | Hull | None = None,
) -> RecordSummary:
    """Statistics of ``record``; deck point ``point = (x, y)`` [m from the CG] or the target
    touchdown point of ``hull`` (default: the record's hull, else ``ddg51``)."""
    stats = []
    for dof in record.dofs:
        d = record.displacement(dof)
        std = float(np.std(d))
        stats.append(
            DofStats(
                dof=dof,
                unit=DOF_UNITS[dof],
                mean=float(np.mean(d)),
                rms=_rms(d),
                std=std,
                significant_amplitude=2.0 * std,
                dominant_period_s=dominant_period(d, record.fs),
                velocity_rms=_rms(record.velocity(dof)),
                acceleration_rms=_rms(record.acceleration(dof)),
            )
        )
    note = None
    if point is None:
        h = get_hull(hull if hull is not None else (record.metadata.hull or "ddg51"))
        point = (h.touchdown_x, h.touchdown_y)
        note = f"target touchdown point of hull {h.name}"
    x, y = float(point[0]), float(point[1])
    ps = None
    needed = ["heave"] + (["roll"] if y != 0 else []) + (["pitch"] if x != 0 else [])
    missing = [d for d in needed if not record.has(d)]
    if missing:
        note = f"no deck-point figures: the record lacks {missing}"
    else:
        pm = record.point_motion(x, y)
        ps = PointStats(
            x=x,
            y=y,
            z_rms=_rms(pm.z),
            vz_rms=_rms(pm.vz),
            az_rms=_rms(pm.az),
            z_significant_amplitude=2.0 * float(np.std(pm.z)),
            vz_significant_amplitude=2.0 * float(np.std(pm.vz)),
            z_max=float(np.max(pm.z)),
            z_min=float(np.min(pm.z)),
        )
    return RecordSummary(
        description=repr(record),
        n_samples=record.n_samples,
        fs=record.fs,
        duration_s=record.duration,
        dofs=tuple(stats),
        point=ps,
        point_note=note,
    )


def format_summary(s: RecordSummary) -> str:
    """A readable plain-text table of :func:`summarize`'s result."""
    lines = [
        s.description,
        f"{s.n_samples} samples at {s.fs:g} Hz, {s.duration_s:g} s",
        "",
        f"{'DOF':<7}{'unit':>5}{'mean':>11}{'RMS':>10}{'sig.amp':>10}{'period s':>10}"
        f"{'vel RMS':>10}{'acc RMS':>10}",
    ]
    for d in s.dofs:
        lines.append(
            f"{d.dof:<7}{d.unit:>5} {d.mean:>10.3g}{d.rms:>10.4g}{d.significant_amplitude:>10.4g}"
            f"{d.dominant_period_s:>10.3g}{d.velocity_rms:>10.4g}{d.acceleration_rms:>10.4g}"
        )
    lines.append("(sig.amp = 2 std, the significant amplitude of a narrow-band process; "
                 "period = Welch PSD peak; vel/acc units per s, per s^2)")
    lines.append("")
    if s.point is None:
        lines.append(s.point_note or "no deck-point figures")
    else:
        p = s.point
        where = f" ({s.point_note})" if s.point_note else ""
        lines += [
            f"deck point x={p.x:g} m, y={p.y:g} m{where}:",
            f"  z  RMS {p.z_rms:.3f} m   sig.amp {p.z_significant_amplitude:.3f} m   "
            f"range [{p.z_min:.3f}, {p.z_max:.3f}] m",
            f"  vz RMS {p.vz_rms:.3f} m/s sig.amp {p.vz_significant_amplitude:.3f} m/s",
            f"  az RMS {p.az_rms:.3f} m/s^2",
        ]
    return "\n".join(lines)
