"""Spectral bandwidth of a series: Longuet-Higgins' ``nu`` from a Welch power spectral density.

``nu = sqrt(m0 m2 / m1^2 - 1)`` with the spectral moments ``m_k = sum f^k S(f)`` over the
spectrum's frequencies above zero (Longuet-Higgins 1975, "On the joint distribution of the
periods and amplitudes of sea waves"; the bin width of a uniform grid cancels in the ratio, so a
line spectrum can be given as its lines). It is 0 for a single line, ``|f1 - f2| / (f1 + f2)``
for two lines of equal power and ``(b - a) / (sqrt(3) (a + b))`` for a flat spectrum on
``[a, b]``: ``1 / sqrt(3)`` for white noise up to the Nyquist frequency.

The estimate of a series' spectrum is :func:`welch_psd`: ``scipy.signal.welch`` with a Hann
window of ``segment_s`` seconds (the whole series if shorter), ``overlap`` of it shared by
neighbouring segments, each segment's mean removed, one-sided density scaling. The window's
leakage widens every line by about a bin, so a pure sine's estimated ``nu`` is small, not 0.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.signal import welch

__all__ = ["SEGMENT_S", "OVERLAP", "series_bandwidth", "spectral_bandwidth", "welch_psd"]

#: Welch segment length [s] and the fraction of it neighbouring segments share.
SEGMENT_S = 256.0
OVERLAP = 0.5


def spectral_bandwidth(freqs: Sequence[float], power: Sequence[float]) -> float:
    """``nu`` of a spectrum given on ``freqs`` [any unit] with (one-sided) ``power`` per bin;
    frequencies <= 0 are left out. ``ValueError`` for mismatched, negative or zero power."""
    f = np.asarray(freqs, dtype=np.float64).reshape(-1)
    s = np.asarray(power, dtype=np.float64).reshape(-1)
    if f.shape != s.shape:
        raise ValueError(f"freqs and power must have the same length, got {f.size} and {s.size}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(s))) or np.any(s < 0):
        raise ValueError("freqs and power must be finite and power >= 0")
    keep = f > 0
    f, s = f[keep], s[keep]
    m0, m1, m2 = (float(np.sum(f**k * s)) for k in (0, 1, 2))
    if m0 <= 0:
        raise ValueError("the spectrum has no power above frequency 0")
    return float(np.sqrt(max(m0 * m2 / (m1 * m1) - 1.0, 0.0)))


def welch_psd(y: Sequence[float], fs: float, segment_s: float = SEGMENT_S,
              overlap: float = OVERLAP) -> tuple[np.ndarray, np.ndarray, int]:
    """``(freqs [Hz], PSD, segments averaged)`` of ``y`` sampled at ``fs`` [Hz] (module
    docstring: Hann, ``segment_s`` seconds or the whole series, mean removed per segment)."""
    x = np.asarray(y, dtype=np.float64).reshape(-1)
    if x.size < 4:
        raise ValueError(f"a Welch spectrum needs at least 4 samples, got {x.size}")
    if not 0 <= overlap < 1:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    nper = min(x.size, max(4, int(round(float(segment_s) * float(fs)))))
    nover = int(overlap * nper)
    f, s = welch(x, fs=float(fs), window="hann", nperseg=nper, noverlap=nover,
                 detrend="constant", scaling="density")
    return f, s, (x.size - nper) // (nper - nover) + 1


def series_bandwidth(y: Sequence[float], fs: float, segment_s: float = SEGMENT_S,
                     overlap: float = OVERLAP) -> float:
    """``nu`` of ``y``'s Welch spectrum (:func:`welch_psd`, :func:`spectral_bandwidth`)."""
    f, s, _ = welch_psd(y, fs, segment_s, overlap)
    return spectral_bandwidth(f, s)
