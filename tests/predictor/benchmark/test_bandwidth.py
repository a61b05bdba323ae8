"""The spectral bandwidth nu (Longuet-Higgins) on spectra with a known value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from predictor.benchmark.bandwidth import series_bandwidth, spectral_bandwidth, welch_psd


def test_line_spectra_have_the_analytic_bandwidth():
    assert spectral_bandwidth([0.1], [2.0]) == 0.0
    # two lines of equal power: |f1 - f2| / (f1 + f2)
    assert spectral_bandwidth([0.1, 0.2], [1.0, 1.0]) == pytest.approx(0.1 / 0.3, rel=1e-12)
    # unequal powers: the moments by hand
    f, s = np.array([0.05, 0.12, 0.3]), np.array([1.0, 3.0, 0.5])
    m0, m1, m2 = s.sum(), (f * s).sum(), (f * f * s).sum()
    assert spectral_bandwidth(f, s) == pytest.approx(math.sqrt(m0 * m2 / m1**2 - 1), rel=1e-12)
    # frequency 0 (the mean) is left out; the unit of frequency does not matter
    assert spectral_bandwidth([0.0, 0.1, 0.2], [9.0, 1.0, 1.0]) == pytest.approx(1 / 3)
    assert spectral_bandwidth([2 * np.pi * 0.1, 2 * np.pi * 0.2], [1.0, 1.0]) \
        == pytest.approx(1 / 3)


def test_flat_band_has_the_analytic_bandwidth():
    a, b = 0.05, 0.15
    f = np.linspace(a, b, 20001)
    exact = (b - a) / (math.sqrt(3) * (a + b))
    assert spectral_bandwidth(f, np.ones_like(f)) == pytest.approx(exact, rel=1e-4)


def test_series_bandwidth_of_a_sine_white_noise_and_band_limited_noise():
    fs = 1.0
    t = np.arange(4096) / fs
    sine = np.sin(2 * np.pi * 0.1 * t + 0.3)
    assert series_bandwidth(sine, fs) < 0.05  # a line, widened only by the window's leakage
    rng = np.random.default_rng(0)
    white = rng.standard_normal(t.size)
    assert series_bandwidth(white, fs) == pytest.approx(1 / math.sqrt(3), abs=0.03)
    x = rng.standard_normal(2**16)
    spec = np.fft.rfft(x)
    freqs = np.fft.rfftfreq(x.size, 1 / fs)
    spec[(freqs < 0.05) | (freqs > 0.15)] = 0
    band = np.fft.irfft(spec, x.size)
    assert series_bandwidth(band, fs) == pytest.approx(0.1 / (math.sqrt(3) * 0.2), abs=0.01)
    # two sines of equal amplitude: |f1 - f2| / (f1 + f2), up to leakage
    two = np.sin(2 * np.pi * 0.08 * t) + np.sin(2 * np.pi * 0.16 * t + 1.0)
    assert series_bandwidth(two, fs) == pytest.approx(1 / 3, abs=0.02)


def test_welch_settings_and_bad_input():
    f, s, n_seg = welch_psd(np.random.default_rng(1).standard_normal(1800), 1.0, 256.0, 0.5)
    assert n_seg == (1800 - 256) // 128 + 1 and f[1] == pytest.approx(1 / 256)
    assert f.size == s.size == 129
    _, _, one = welch_psd(np.arange(100.0), 1.0, 256.0)  # shorter than a segment: one
    assert one == 1
    with pytest.raises(ValueError, match="same length"):
        spectral_bandwidth([0.1, 0.2], [1.0])
    with pytest.raises(ValueError, match="power >= 0"):
        spectral_bandwidth([0.1, 0.2], [1.0, -1.0])
    with pytest.raises(ValueError, match="no power above frequency 0"):
        spectral_bandwidth([0.0, 0.1], [1.0, 0.0])
    with pytest.raises(ValueError, match="at least 4 samples"):
        welch_psd([1.0, 2.0], 1.0)
    with pytest.raises(ValueError, match="overlap"):
        welch_psd(np.zeros(10), 1.0, overlap=1.0)
