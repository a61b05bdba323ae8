"""Shared fixtures of the agents' tests: DeckLandingRotorcraft-v0 settings over constructed
records (the Energy Index, the evaluation harness and the rotorcraft benchmark use them)."""

from __future__ import annotations

import numpy as np
import pytest

from deck_env.motion.record import MotionRecord

FS = 20.0


def _record(duration=320.0, heave=0.0, roll=0.0, pitch=0.0, seed=None) -> MotionRecord:
    t = np.arange(int(round(duration * FS)) + 1) / FS
    if seed is not None:  # a sea: a few coherent sines
        rng = np.random.default_rng(seed)
        ph = rng.uniform(0, 2 * np.pi, 4)
        w = np.array([0.55, 0.7, 0.9, 1.1])
        heave = sum(a * np.sin(wi * t + p) for a, wi, p in zip([0.3, 0.5, 0.3, 0.1], w, ph,
                                                               strict=True))
        pitch = sum(a * np.sin(wi * t + p + 1) for a, wi, p in zip([0.4, 0.8, 0.5, 0.2], w, ph,
                                                                   strict=True))
        roll = 3.0 * np.sin(0.6 * t + ph[0])

    def f(v):
        if isinstance(v, np.ndarray):
            return v
        return np.asarray(v(t), dtype=float) if callable(v) else np.full(t.shape, float(v))

    return MotionRecord(t, {"heave": f(heave), "roll": f(roll), "pitch": f(pitch)},
                        metadata={"source": "test", "condition": "moderate",
                                  "realization": seed or 0})


def _kw(rec, **extra):
    recs = [rec] if isinstance(rec, MotionRecord) else list(rec)
    return dict(dict(records={"test": recs}, split="test", predictor="none", use_cache=False,
                     history_s=50.0), **extra)


@pytest.fixture(scope="session")
def rotorcraft_record():
    """``record(duration=320, heave=0, roll=0, pitch=0, seed=None)``: a 20 Hz record of constant
    (or callable, or array) heave, roll and pitch, or with ``seed`` a sea of a few sines."""
    return _record


@pytest.fixture(scope="session")
def rotorcraft_kw():
    """``kw(rec, **extra)``: env settings replaying ``rec`` (a record or a list) as the test
    split, no predictor, no cache."""
    return _kw


@pytest.fixture(scope="session")
def rotorcraft_sea():
    """Two seas (seeds 0 and 1) of :func:`rotorcraft_record`."""
    return [_record(seed=0), _record(seed=1)]
