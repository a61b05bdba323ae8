"""The sine-summation model of the paper, eq. (6) and (13), and its analytic time derivatives.

``f(t) = z + sum_j A_j sin(w_j t + phi_j)`` with ``w`` in rad/s and ``t`` in seconds from the
first sample of the window (the paper's "phase shift relative to the start of the time domain",
Step I). The ``d``-th derivative is ``sum_j A_j w_j^d sin(w_j t + phi_j + d pi / 2)``.
"""

from __future__ import annotations

import numpy as np


def evaluate_sines(
    t: np.ndarray,
    offset: float,
    amplitudes: np.ndarray,
    frequencies: np.ndarray,
    phases: np.ndarray,
    derivative: int = 0,
) -> np.ndarray:
    """Evaluate the summation (or its ``derivative``-th time derivative) at times ``t`` [s]."""
    t = np.asarray(t, dtype=np.float64)
    if amplitudes.size == 0:
        return np.full(t.shape, offset if derivative == 0 else 0.0, dtype=np.float64)
    arg = np.multiply.outer(t, frequencies)
    if derivative == 0:
        arg += phases
        weights = amplitudes
    else:
        arg += phases + derivative * (np.pi / 2.0)
        weights = amplitudes * frequencies**derivative
    out = np.sin(arg, out=arg) @ weights
    if derivative == 0:
        out += offset
    return out


def wrap_phase(phi: np.ndarray) -> np.ndarray:
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(phi) + np.pi) % (2.0 * np.pi) - np.pi


def canonical(
    amplitudes: np.ndarray, frequencies: np.ndarray, phases: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Same function written with non-negative amplitudes and frequencies, wrapped phases.

    ``A sin(w t + p)`` with ``A < 0`` equals ``|A| sin(w t + p + pi)``; with ``w < 0`` it equals
    ``A sin(|w| t - p + pi)``.
    """
    a = np.asarray(amplitudes, dtype=np.float64).copy()
    w = np.asarray(frequencies, dtype=np.float64).copy()
    p = np.asarray(phases, dtype=np.float64).copy()
    neg_w = w < 0
    w[neg_w] = -w[neg_w]
    p[neg_w] = np.pi - p[neg_w]
    neg_a = a < 0
    a[neg_a] = -a[neg_a]
    p[neg_a] = p[neg_a] + np.pi
    return a, w, wrap_phase(p)
