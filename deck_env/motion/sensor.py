"""The measurement model of a ship's motion reference unit (MRU): truth in, measured motion out.

A record holds the ship's *true* motion: what the aircraft meets. What an on-board predictor
and an observer of the deck "now" get is the motion as an MRU measures it, the truth plus the
unit's error. :func:`measure` makes that measured record from a true one; :class:`SensorNoise`
says how large the error is.

The error model, per DOF and per quantity (displacement and velocity), added to the truth::

    measured(t) = truth(t) + bias + e(t)

- ``bias``: a constant offset drawn once per record, ``N(0, bias_sd)`` (angles: a small
  mounting / alignment error; none for heave and the other linear DOFs by default; none for
  the velocities).
- ``e(t)``: *coloured* noise, not white: a first-order Gauss-Markov process (a discrete AR(1)
  ``e[n] = phi e[n-1] + sqrt(1 - phi^2) sd w[n]`` with ``phi = exp(-dt / correlation_time_s)``,
  ``w`` standard normal), started in its stationary distribution, so its standard deviation is
  ``sd`` at every sample and its autocorrelation ``exp(-lag / correlation_time_s)``. An MRU's
  error wanders slowly (its filters and the integration of its rate sensors colour it); white
  noise at 20 Hz would be averaged away by any predictor's fit and understate the effect.
- The displacement and the velocity of a DOF get independent errors (the measured velocity is
  not the derivative of the measured displacement, as an MRU's rate outputs are not).
- Accelerations are left as the truth (no figures for an MRU's accelerometer outputs here, and
  no part of the envs reads them): the measured record's accelerations are the true record's.

Defaults (:class:`SensorNoise`, the ``"mru"`` preset): ``../shared/reference/ship-and-approach-
facts.md``, section "Realistic seas": "a marine motion reference unit is of the order of
0.01-0.03 deg in roll and pitch and 5 cm or 5 % in heave (*recalled* typical vendor figures;
assumed values, configurable)". So: 0.02 deg in roll, pitch and yaw; in heave (and surge, sway)
``max(5 cm, 5 % of the channel's RMS)``, "whichever is larger" as vendors state it, the RMS
being the channel's standard deviation over the record. The bias (0.01 deg on the angles), the
rate errors (0.02 deg/s, 0.02 m/s) and the correlation time (2 s) have no source: *assumed*.
All are configurable.

Determinism: the error of a record is a pure function of the record's content, the noise
settings and an integer ``seed``: a ``numpy.random.SeedSequence`` of :data:`SENSOR_SEED_TAG`,
the record's :func:`noise_identity` (SHA-256 of the time vector, the metadata and every channel
rounded to 1e-6 of its RMS, so that the last-bit rounding of another BLAS kernel or thread
count does not draw another noise) and ``seed``, with one independent child stream per ``(DOF,
quantity)`` (spawn key: the DOF's position in :data:`~deck_env.motion.record.DOFS` and the
quantity's), so every channel's error is independent of the others'. Never Python's ``hash()``:
the same inputs give the same measured record bit for bit in every process. Zero noise returns
the record itself.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np
from scipy.signal import lfilter

from deck_env.motion.record import ANGULAR_DOFS, DOFS, MotionRecord
from predictor.base import check_nonneg

__all__ = ["SENSOR_NOISE_PRESETS", "SENSOR_SEED_TAG", "SensorNoise", "get_sensor_noise",
           "measure", "noise_identity"]

#: A fixed project tag mixed into every sensor-noise seed (keeps these streams apart from the
#: synthesis', which uses its own tag).
SENSOR_SEED_TAG = 20_240_519
#: Spawn key of each quantity's stream (after the DOF's index).
_QUANTITY_KEYS = {"displacement": 0, "velocity": 1}


@dataclasses.dataclass(frozen=True)
class SensorNoise:
    """How large an MRU's measurement error is (module docstring; every default *assumed*).

    Angles (roll, pitch, yaw) [deg]
        angle_sd_deg: 0.02, the noise's standard deviation (facts: 0.01-0.03 deg).
        angle_bias_sd_deg: 0.01, the standard deviation of the constant per-record bias.
        angle_rate_sd_deg_s: 0.02 deg/s, the noise of the angular rates (no bias).
    Linear DOFs (surge, sway, heave) [m]
        linear_sd_m: 0.05, and linear_sd_fraction: 0.05: the noise's standard deviation is
            ``max(linear_sd_m, linear_sd_fraction * RMS)`` of the channel (facts: "5 cm or
            5 %"; the RMS is the standard deviation of the record's displacement).
        linear_bias_sd_m: 0, the per-record bias (none by default).
        linear_rate_sd_m_s: 0.02 m/s, the noise of the linear velocities (no bias).
    Colour
        correlation_time_s: 2 s, the correlation time of the Gauss-Markov noise (0: white).

    Every field must be a finite number >= 0 (``ValueError`` naming it).
    """

    angle_sd_deg: float = 0.02
    angle_bias_sd_deg: float = 0.01
    angle_rate_sd_deg_s: float = 0.02
    linear_sd_m: float = 0.05
    linear_sd_fraction: float = 0.05
    linear_bias_sd_m: float = 0.0
    linear_rate_sd_m_s: float = 0.02
    correlation_time_s: float = 2.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer,
                                                                      np.floating)):
                raise ValueError(f"sensor noise {f.name} must be a number, got {v!r}")
            object.__setattr__(self, f.name, check_nonneg(f"sensor noise {f.name}", v))

    @classmethod
    def zero(cls) -> SensorNoise:
        """No error at all (:func:`measure` then returns the record itself)."""
        return cls(**dict.fromkeys((f.name for f in dataclasses.fields(cls)), 0.0))

    @property
    def is_zero(self) -> bool:
        """Whether this adds no error to any channel."""
        return (self.angle_sd_deg == self.angle_bias_sd_deg == self.angle_rate_sd_deg_s == 0.0
                and self.linear_sd_m == self.linear_sd_fraction == self.linear_bias_sd_m
                == self.linear_rate_sd_m_s == 0.0)

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

    def displacement_sd(self, dof: str, values: np.ndarray) -> float:
        """The noise's standard deviation on ``dof``'s displacement ``values``."""
        if dof in ANGULAR_DOFS:
            return self.angle_sd_deg
        rms = float(np.std(values)) if values.size else 0.0
        return max(self.linear_sd_m, self.linear_sd_fraction * rms)

    def bias_sd(self, dof: str) -> float:
        return self.angle_bias_sd_deg if dof in ANGULAR_DOFS else self.linear_bias_sd_m

    def rate_sd(self, dof: str) -> float:
        return self.angle_rate_sd_deg_s if dof in ANGULAR_DOFS else self.linear_rate_sd_m_s


#: Named noise settings: ``"mru"`` (the defaults, :class:`SensorNoise`) and ``"none"``.
SENSOR_NOISE_PRESETS: Mapping[str, SensorNoise] = MappingProxyType(
    {"mru": SensorNoise(), "none": SensorNoise.zero()})

_ACCEPTS = ("a preset name (" + ", ".join(repr(k) for k in SENSOR_NOISE_PRESETS) + "), a "
            "SensorNoise, a mapping of its fields, or 0 / None (no noise)")


def get_sensor_noise(value: Any) -> SensorNoise:
    """A :class:`SensorNoise` from an env's ``sensor_noise`` setting: a preset name of
    :data:`SENSOR_NOISE_PRESETS`, a ``SensorNoise``, a mapping of its fields (the others keep
    the ``"mru"`` defaults; what JSON, ``gymnasium.make`` kwargs and the command line pass), or
    ``0`` / ``0.0`` / ``None`` for no noise. ``ValueError`` for anything else."""
    if value is None:
        return SENSOR_NOISE_PRESETS["none"]
    if isinstance(value, SensorNoise):
        return value
    if isinstance(value, str):
        if value not in SENSOR_NOISE_PRESETS:
            raise ValueError(f"unknown sensor_noise preset {value!r}; known: "
                             f"{tuple(SENSOR_NOISE_PRESETS)}")
        return SENSOR_NOISE_PRESETS[value]
    if isinstance(value, Mapping):
        names = [f.name for f in dataclasses.fields(SensorNoise)]
        unknown = sorted(str(k) for k in value if k not in names)
        if unknown:
            raise ValueError(f"unknown sensor_noise field(s) {unknown}; known: {names}")
        return SensorNoise(**value)
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
            value, (bool, np.bool_)) and value == 0:
        return SENSOR_NOISE_PRESETS["none"]
    raise ValueError(f"sensor_noise must be {_ACCEPTS}; got {value!r}")


def _check_seed(seed: Any) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"sensor seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def _gauss_markov(rng: np.random.Generator, n: int, sd: float, phi: float) -> np.ndarray:
    """``n`` samples of a stationary AR(1) with standard deviation ``sd`` and coefficient
    ``phi`` (module docstring)."""
    w = rng.standard_normal(n)
    x = w * (sd * math.sqrt(1.0 - phi * phi))
    x[0] = sd * w[0]  # the stationary distribution at the first sample
    if phi == 0.0:
        return x
    return lfilter([1.0], [1.0, -phi], x)


#: Resolution of the channels in :func:`noise_identity`, relative to each channel's RMS.
IDENTITY_RESOLUTION = 1e-6


def noise_identity(record: MotionRecord) -> str:
    """SHA-256 of what identifies a record to its noise: the time vector, the metadata, the
    DOFs and every displacement rounded to :data:`IDENTITY_RESOLUTION` of its RMS.

    Not :meth:`MotionRecord.fingerprint`: the synthesis' sums are matrix products, and another
    BLAS kernel or thread count rounds their last bits differently (one and two threads
    differ in the last bits of the same record). A digest of the exact bytes would then draw a
    different noise realisation for the same record in another process or on another machine;
    rounded,
    a last-bit difference moves the digest only when a value sits within one ulp of a rounding
    boundary (about 1e-10 per value at this resolution)."""
    import hashlib
    import json

    h = hashlib.sha256()
    h.update(np.ascontiguousarray(record.time).tobytes())
    h.update(json.dumps(record.metadata.to_dict(), sort_keys=True, default=str).encode())
    for dof in record.dofs:
        x = record.displacement(dof)
        sd = float(np.std(x))
        # a constant channel's std is rounding noise (1e-16 of its value): x / q would overflow
        # the int64 cast (a platform-dependent digest); such a channel is digested in metres
        q = IDENTITY_RESOLUTION * (sd if sd > 1e-9 * (1.0 + float(np.max(np.abs(x)))) else 1.0)
        h.update(dof.encode())
        h.update(np.round(x / q).astype(np.int64).tobytes())
    return h.hexdigest()


def measure(record: MotionRecord, noise: Any = "mru", seed: int = 0) -> MotionRecord:
    """The record as the MRU measures it (module docstring): a new :class:`MotionRecord` with
    the same time vector, sample rate and metadata, whose displacements and velocities are the
    truth plus bias plus coloured noise (accelerations: the truth), and
    ``metadata.extra["sensor_noise"]`` describing the error applied (the settings, the seed,
    the true record's fingerprint, each DOF's noise level and drawn bias). ``noise`` is
    anything :func:`get_sensor_noise` accepts; with no noise the record itself is returned
    (the same object). Deterministic in (record content, noise, ``seed``)."""
    noise = get_sensor_noise(noise)
    seed = _check_seed(seed)
    if noise.is_zero:
        return record
    digest = record.fingerprint()
    ident = noise_identity(record)
    entropy = [SENSOR_SEED_TAG, *(int(ident[i:i + 8], 16) for i in range(0, 64, 8)), seed]
    dt = record.dt
    tau = noise.correlation_time_s
    phi = math.exp(-dt / tau) if tau > 0 else 0.0
    n = record.n_samples
    displacement, velocity, acceleration = {}, {}, {}
    levels: dict[str, dict[str, float]] = {}
    for dof in record.dofs:
        i = DOFS.index(dof)
        truth = record.displacement(dof)
        sd = noise.displacement_sd(dof, truth)
        rng = np.random.default_rng(np.random.SeedSequence(
            entropy, spawn_key=(i, _QUANTITY_KEYS["displacement"])))
        bias = noise.bias_sd(dof) * float(rng.standard_normal())
        err = _gauss_markov(rng, n, sd, phi) if sd > 0 else np.zeros(n)
        displacement[dof] = truth + (err + bias)
        rate_sd = noise.rate_sd(dof)
        vel = record.velocity(dof)
        if rate_sd > 0:
            rng_v = np.random.default_rng(np.random.SeedSequence(
                entropy, spawn_key=(i, _QUANTITY_KEYS["velocity"])))
            vel = vel + _gauss_markov(rng_v, n, rate_sd, phi)
        velocity[dof] = vel
        acceleration[dof] = record.acceleration(dof)
        levels[dof] = {"sd": sd, "bias": bias, "rate_sd": rate_sd}
    meta = record.metadata
    extra = dict(meta.extra)
    extra["sensor_noise"] = {"model": "gauss-markov", **noise.to_dict(), "seed": seed,
                             "truth_fingerprint": digest, "channels": levels}
    out = MotionRecord(record.time, displacement, velocity, acceleration,
                       metadata=dataclasses.replace(meta, extra=extra), fs=record.fs)
    return out.with_derived(record.derived)
