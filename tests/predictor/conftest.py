"""Shared fixtures of the predictors' tests."""

from __future__ import annotations

import numpy as np
import pytest

FS = 20.0


def _ship_record(seed: int, seconds: float = 300.0, n_channels: int = 3) -> np.ndarray:
    """``(n_channels, n)``: each a sum of 30 random sines (periods 4-20 s, ship-motion-like)
    plus white noise, at 20 Hz."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS) + 1) / FS
    out = []
    for _ in range(n_channels):
        w = rng.uniform(2 * np.pi / 20, 2 * np.pi / 4, 30)
        a = rng.uniform(0.05, 1.0, 30) / np.sqrt(30)
        p = rng.uniform(0, 2 * np.pi, 30)
        y = np.sin(np.multiply.outer(t, w) + p) @ a
        out.append(y + 0.05 * rng.standard_normal(t.size))
    return np.array(out)


@pytest.fixture(scope="session")
def ship_record():
    """``ship_record(seed, seconds=300, n_channels=3)``: ``(n_channels, n)`` ship-motion-like
    channels at 20 Hz (each 30 random sines plus white noise), for the ``predict_many`` tests."""
    return _ship_record
