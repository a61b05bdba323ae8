"""Immutable six-degree-of-freedom ship motion records.

Coordinates follow the seed paper (``../shared/reference/sine-summation-paper.md``, Section II, and
``ship-and-approach-facts.md``, "Coordinates"): X forward (bow), Y to port, Z up; roll, pitch and
yaw are positive by the right-hand rule about X, Y and Z. Positive pitch therefore puts the bow
down and positive roll raises the port side.

Units inside a record are always SI for translations (m, m/s, m/s^2) and degrees for rotations
(deg, deg/s, deg/s^2), like the SCONE records the paper used; loaders convert on the way in.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, ClassVar, NamedTuple

import numpy as np

LINEAR_DOFS: tuple[str, ...] = ("surge", "sway", "heave")
ANGULAR_DOFS: tuple[str, ...] = ("roll", "pitch", "yaw")
DOFS: tuple[str, ...] = LINEAR_DOFS + ANGULAR_DOFS
QUANTITIES: tuple[str, ...] = ("displacement", "velocity", "acceleration")

#: Units of each DOF's displacement inside a record.
DOF_UNITS: Mapping[str, str] = MappingProxyType(
    {"surge": "m", "sway": "m", "heave": "m", "roll": "deg", "pitch": "deg", "yaw": "deg"}
)

#: Relative tolerance on the sample interval for a time vector to count as uniform. On top of it,
#: :func:`validate_time` allows the float64 resolution of the times themselves
#: (:data:`_TIME_ULPS` units in the last place of the largest ``|t|``): epoch times such as
#: ``1.7e9 + k * 0.1`` cannot be stored more evenly than about 2.4e-7 s.
UNIFORM_RTOL = 1e-6
_TIME_ULPS = 4.0


class PointMotion(NamedTuple):
    """Vertical motion of a deck point: displacement [m], velocity [m/s], acceleration [m/s^2]."""

    z: np.ndarray
    vz: np.ndarray
    az: np.ndarray


@dataclasses.dataclass(frozen=True)
class MotionMetadata:
    """Where a record came from. Every field is optional; ``extra`` holds anything else."""

    source: str = "unknown"
    condition: str | None = None
    realization: int | None = None
    sea_state: int | None = None
    heading_deg: float | None = None
    speed_kn: float | None = None
    hull: str | None = None
    units: Mapping[str, str] = dataclasses.field(default_factory=lambda: dict(DOF_UNITS))
    extra: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    #: The fields that name things (cache files are labelled with them): no path separators,
    #: parent references or control characters, so that no record's metadata can name a path.
    NAME_FIELDS: ClassVar[tuple[str, ...]] = ("condition", "hull")

    def __post_init__(self) -> None:
        for name in self.NAME_FIELDS:
            value = getattr(self, name)
            if value is None:
                continue
            text = str(value)
            if (any(c in text for c in "/\\") or text in (".", "..")
                    or any(ord(c) < 32 for c in text)):
                raise ValueError(f"metadata {name}={text!r} names a path: a {name} may not "
                                 "hold '/', '\\', control characters or be '.' or '..'")

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON-serialisable dictionary (for CSV headers and NPZ files)."""
        d = dataclasses.asdict(self)
        d["units"] = dict(self.units)
        d["extra"] = dict(self.extra)
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> MotionMetadata:
        names = {f.name for f in dataclasses.fields(cls)}
        known = {k: v for k, v in d.items() if k in names}
        extra = dict(known.pop("extra", {}) or {})
        extra.update({k: v for k, v in d.items() if k not in names})
        return cls(**known, extra=extra)


def _readonly(a: np.ndarray) -> np.ndarray:
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


def _as_series(name: str, values: Any, n: int) -> np.ndarray:
    a = np.array(values, dtype=np.float64, copy=True)
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {a.shape}")
    if a.shape[0] != n:
        raise ValueError(f"{name} has {a.shape[0]} samples but time has {n} (mismatched lengths)")
    if not np.all(np.isfinite(a)):
        bad = int(np.flatnonzero(~np.isfinite(a))[0])
        raise ValueError(f"{name} contains NaN or inf (first at sample {bad})")
    return _readonly(a)


def uniform_tolerance(t: np.ndarray, step: float) -> float:
    """Largest deviation [s] of a sample interval from ``step`` for ``t`` to count as uniform.

    :data:`UNIFORM_RTOL` of the step, 1 ns, and the float64 resolution of the times.
    """
    scale = max(abs(float(t[0])), abs(float(t[-1])))
    return UNIFORM_RTOL * step + 1e-9 + _TIME_ULPS * float(np.finfo(np.float64).eps) * scale


def validate_time(time: Any) -> np.ndarray:
    """Check that ``time`` is a finite, strictly increasing, uniformly sampled 1-D vector."""
    t = np.array(time, dtype=np.float64, copy=True)
    if t.ndim != 1:
        raise ValueError(f"time must be one-dimensional, got shape {t.shape}")
    if t.shape[0] < 2:
        raise ValueError(f"a motion record needs at least two samples, got {t.shape[0]}")
    if not np.all(np.isfinite(t)):
        raise ValueError("time contains NaN or inf")
    dt = np.diff(t)
    if np.any(dt <= 0):
        bad = int(np.flatnonzero(dt <= 0)[0])
        raise ValueError(
            f"time is not strictly increasing (at sample {bad + 1}: {float(t[bad + 1])!r})"
        )
    step = (t[-1] - t[0]) / (t.shape[0] - 1)
    dev = np.max(np.abs(dt - step))
    if dev > uniform_tolerance(t, step):
        raise ValueError(
            f"time is irregularly sampled (interval deviates by up to {dev:.3g} s from the mean "
            f"{step:.6g} s); resample to a uniform grid first (loaders: resample=True)"
        )
    return _readonly(t)


def derivative(values: np.ndarray, dt: float) -> np.ndarray:
    """Time derivative of uniformly sampled ``values``.

    Second-order central differences inside, second-order one-sided differences at the two ends
    (``numpy.gradient`` with ``edge_order=2``). Used when a record lacks velocity or acceleration.
    """
    if values.shape[0] < 3:
        return np.full_like(values, (values[-1] - values[0]) / (dt * (values.shape[0] - 1)))
    return np.gradient(values, dt, edge_order=2)


class DerivedNotFiniteError(ValueError):
    """A derived velocity or acceleration overflowed float64 (``dof``, ``quantity``, ``sample``).

    Raised by :class:`MotionRecord` for finite but huge inputs (``1e308`` one sample, ``-1e308``
    the next); a ``ValueError``, with the attributes loaders use to name the file line.
    """

    def __init__(self, message: str, dof: str, quantity: str, source: str, sample: int):
        super().__init__(message)
        self.dof = dof
        self.quantity = quantity
        self.source = source
        self.sample = sample


def _finite_derivative(values: np.ndarray, dt: float, dof: str, what: str, of: str) -> np.ndarray:
    """:func:`derivative`, refusing a result that overflowed (finite input, infinite slope)."""
    with np.errstate(over="ignore", invalid="ignore"):
        out = derivative(values, dt)
    if not np.all(np.isfinite(out)):
        bad = int(np.flatnonzero(~np.isfinite(out))[0])
        raise DerivedNotFiniteError(
            f"{dof} {what} derived from the {of} is not finite (first at sample {bad}): the "
            f"{of} values are too large to difference in float64 (up to "
            f"{float(np.max(np.abs(values))):.3g})",
            dof, what, of, bad,
        )
    return out


class MotionRecord:
    """A uniformly sampled, immutable record of ship motion in up to six degrees of freedom.

    Parameters
    ----------
    time:
        Sample times [s], strictly increasing and uniform.
    displacement:
        Mapping from DOF name (a subset of :data:`DOFS`) to displacement samples
        (m for surge, sway, heave; deg for roll, pitch, yaw).
    velocity, acceleration:
        Optional mappings of the same DOFs. A DOF whose velocity (acceleration) is missing gets it
        from :func:`derivative` of its displacement (velocity); ``derived`` says which were derived.
    metadata:
        :class:`MotionMetadata` (or a mapping of its fields).
    fs:
        Nominal sample rate [Hz], for times that are uniform only to float resolution (epoch
        times); it must agree with the mean interval of ``time`` to the uniformity tolerance.
        Default ``1 / mean interval``. Derivatives use ``1 / fs``.

    Arrays are read-only; :meth:`window` returns views, not copies.
    """

    __slots__ = ("_time", "_data", "_metadata", "_derived", "_fs")

    def __init__(
        self,
        time: Any,
        displacement: Mapping[str, Any],
        velocity: Mapping[str, Any] | None = None,
        acceleration: Mapping[str, Any] | None = None,
        metadata: MotionMetadata | Mapping[str, Any] | None = None,
        *,
        fs: float | None = None,
    ) -> None:
        t = validate_time(time)
        n = t.shape[0]
        dt = (t[-1] - t[0]) / (n - 1)
        if fs is not None:
            if not (isinstance(fs, (int, float, np.floating, np.integer))
                    and not isinstance(fs, bool) and np.isfinite(fs) and fs > 0):
                raise ValueError(f"sample rate fs must be a positive number, got {fs!r}")
            # the grid t0 + k / fs may drift from the times by at most the tolerance of one step
            if abs(1.0 / float(fs) - dt) * (n - 1) > uniform_tolerance(t, dt):
                raise ValueError(
                    f"fs={fs!r} Hz does not match the time vector (mean interval {float(dt)!r} s)"
                )
            dt = 1.0 / float(fs)
        velocity = dict(velocity or {})
        acceleration = dict(acceleration or {})
        if not displacement:
            raise ValueError("a motion record needs at least one DOF's displacement")
        for group_name, group in (
            ("displacement", displacement),
            ("velocity", velocity),
            ("acceleration", acceleration),
        ):
            unknown = sorted(set(group) - set(DOFS))
            if unknown:
                raise ValueError(f"unknown DOF name(s) in {group_name}: {unknown}; known: {DOFS}")
        extra_dofs = sorted((set(velocity) | set(acceleration)) - set(displacement))
        if extra_dofs:
            raise ValueError(
                f"velocity or acceleration given without displacement for {extra_dofs}"
            )
        data: dict[tuple[str, str], np.ndarray] = {}
        derived: list[str] = []
        for dof in DOFS:
            if dof not in displacement:
                continue
            d = _as_series(f"{dof} displacement", displacement[dof], n)
            if dof in velocity:
                v = _as_series(f"{dof} velocity", velocity[dof], n)
            else:
                v = _readonly(_finite_derivative(d, dt, dof, "velocity", "displacement"))
                derived.append(f"{dof}.velocity")
            if dof in acceleration:
                a = _as_series(f"{dof} acceleration", acceleration[dof], n)
            else:
                a = _readonly(_finite_derivative(v, dt, dof, "acceleration", "velocity"))
                derived.append(f"{dof}.acceleration")
            data[(dof, "displacement")] = d
            data[(dof, "velocity")] = v
            data[(dof, "acceleration")] = a
        if metadata is None:
            metadata = MotionMetadata()
        elif not isinstance(metadata, MotionMetadata):
            metadata = MotionMetadata.from_dict(metadata)
        self._init(t, data, metadata, tuple(derived), 1.0 / dt)

    def _init(self, t, data, metadata, derived, fs) -> None:
        self._time = t
        self._data = data
        self._metadata = metadata
        self._derived = derived
        self._fs = fs

    @classmethod
    def _from_validated(cls, t, data, metadata, derived, fs) -> MotionRecord:
        obj = cls.__new__(cls)
        obj._init(t, data, metadata, derived, fs)
        return obj

    # ----------------------------------------------------------------- properties
    @property
    def time(self) -> np.ndarray:
        """Sample times [s] (read-only)."""
        return self._time

    @property
    def fs(self) -> float:
        """Sample rate [Hz]."""
        return self._fs

    @property
    def dt(self) -> float:
        """Sample interval [s]."""
        return 1.0 / self._fs

    @property
    def n_samples(self) -> int:
        return int(self._time.shape[0])

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self._time[-1] - self._time[0])

    @property
    def dofs(self) -> tuple[str, ...]:
        """DOFs present, in the order of :data:`DOFS`."""
        return tuple(d for d in DOFS if (d, "displacement") in self._data)

    @property
    def metadata(self) -> MotionMetadata:
        return self._metadata

    @property
    def derived(self) -> tuple[str, ...]:
        """``"dof.quantity"`` entries that were derived numerically rather than given."""
        return self._derived

    def __len__(self) -> int:
        return self.n_samples

    def __repr__(self) -> str:
        m = self._metadata
        return (
            f"MotionRecord(source={m.source!r}, condition={m.condition!r}, "
            f"realization={m.realization!r}, dofs={self.dofs}, n={self.n_samples}, "
            f"fs={self.fs:g} Hz)"
        )

    # ----------------------------------------------------------------- access
    def has(self, dof: str) -> bool:
        return (dof, "displacement") in self._data

    def require(self, *dofs: str) -> None:
        """Raise ``ValueError`` naming the first of ``dofs`` that this record lacks."""
        for dof in dofs:
            if dof not in DOFS:
                raise ValueError(f"unknown DOF {dof!r}; known: {DOFS}")
            if not self.has(dof):
                raise ValueError(
                    f"this motion record has no {dof!r} data (it has {self.dofs}); "
                    f"source: {self._metadata.source}"
                )

    def get(self, dof: str, quantity: str = "displacement") -> np.ndarray:
        """One DOF's ``quantity`` (``displacement``, ``velocity`` or ``acceleration``)."""
        if quantity not in QUANTITIES:
            raise ValueError(f"unknown quantity {quantity!r}; known: {QUANTITIES}")
        self.require(dof)
        return self._data[(dof, quantity)]

    def displacement(self, dof: str) -> np.ndarray:
        return self.get(dof, "displacement")

    def velocity(self, dof: str) -> np.ndarray:
        return self.get(dof, "velocity")

    def acceleration(self, dof: str) -> np.ndarray:
        return self.get(dof, "acceleration")

    # ----------------------------------------------------------------- derived motion
    def point_motion(self, x: float, y: float = 0.0) -> PointMotion:
        """Vertical motion of the deck point at ``(x, y)`` [m] from the centre of gravity.

        ``z = heave + y sin(roll) - x sin(pitch)`` (facts file, "Coordinates"), with its exact time
        derivatives by the chain rule::

            vz = heave' + y cos(roll) roll' - x cos(pitch) pitch'
            az = heave'' + y (cos(roll) roll'' - sin(roll) roll'^2)
                         - x (cos(pitch) pitch'' - sin(pitch) pitch'^2)

        A missing heave, roll or pitch counts as zero only when its lever arm makes it irrelevant
        (roll with ``y == 0``, pitch with ``x == 0``); heave is always required.
        """
        self.require("heave")
        z = np.array(self.get("heave"), copy=True)
        vz = np.array(self.get("heave", "velocity"), copy=True)
        az = np.array(self.get("heave", "acceleration"), copy=True)
        for dof, arm in (("roll", float(y)), ("pitch", -float(x))):
            if arm == 0.0:
                continue
            self.require(dof)
            ang = np.deg2rad(self.get(dof))
            rate = np.deg2rad(self.get(dof, "velocity"))
            accel = np.deg2rad(self.get(dof, "acceleration"))
            s, c = np.sin(ang), np.cos(ang)
            z += arm * s
            vz += arm * c * rate
            az += arm * (c * accel - s * rate * rate)
        return PointMotion(z, vz, az)

    def window(self, t0: float, t1: float) -> MotionRecord:
        """The samples with ``t0 <= time <= t1``, as a record sharing this record's arrays."""
        if not (np.isfinite(t0) and np.isfinite(t1)):
            raise ValueError("window bounds must be finite")
        if t1 < t0:
            raise ValueError(f"window end {t1} is before its start {t0}")
        eps = 1e-9 * max(1.0, abs(t1))
        i0 = int(np.searchsorted(self._time, t0 - eps, side="left"))
        i1 = int(np.searchsorted(self._time, t1 + eps, side="right"))
        return self.isel(i0, i1)

    def isel(self, i0: int, i1: int) -> MotionRecord:
        """Samples ``i0`` (inclusive) to ``i1`` (exclusive) by index, as views."""
        n = self.n_samples
        i0, i1, _ = slice(i0, i1).indices(n)
        if i1 - i0 < 2:
            raise ValueError(
                f"window [{i0}, {i1}) holds {max(i1 - i0, 0)} samples; a record needs at least two"
            )
        data = {k: v[i0:i1] for k, v in self._data.items()}
        return MotionRecord._from_validated(
            self._time[i0:i1], data, self._metadata, self._derived, self._fs
        )

    def with_derived(self, derived: Sequence[str]) -> MotionRecord:
        """A copy (sharing the arrays) that records ``derived`` (``"dof.quantity"`` entries the
        record holds) as derived numerically, e.g. by a loader that differentiated a column."""
        names = tuple(derived)
        for name in names:
            dof, _, quantity = name.partition(".")
            if (dof, quantity) not in self._data:
                raise ValueError(f"derived entry {name!r} is not a quantity of this record")
        return MotionRecord._from_validated(self._time, self._data, self._metadata, names,
                                            self._fs)

    def with_metadata(self, **changes: Any) -> MotionRecord:
        """A record sharing these arrays with some metadata fields replaced."""
        meta = dataclasses.replace(self._metadata, **changes)
        return MotionRecord._from_validated(self._time, self._data, meta, self._derived, self._fs)

    def fingerprint(self) -> str:
        """SHA-256 of the time vector, every array and the metadata: a cache key for the record."""
        import hashlib
        import json

        h = hashlib.sha256()
        h.update(np.ascontiguousarray(self._time).tobytes())
        for key in sorted(self._data):
            h.update(repr(key).encode())
            h.update(np.ascontiguousarray(self._data[key]).tobytes())
        h.update(json.dumps(self._metadata.to_dict(), sort_keys=True, default=str).encode())
        return h.hexdigest()
