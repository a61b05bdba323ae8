"""The benchmark's input: named, uniformly sampled series (numpy only).

The benchmark never sees motion records: the caller (``scripts/benchmark_predictor.py``, which
uses ``deck_env.motion.benchmark_series``) extracts the channels and hands them over as
:class:`BenchmarkSeries`. :class:`SeriesSet` groups them by the record they came from, keeps the
records in the order first given (the sections pick records by that order) and answers
``get(record, channel, quantity)``.
"""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["QUANTITIES", "BenchmarkSeries", "RecordKey", "SeriesSet", "record_label"]

#: What a series measures; the benchmark's Table I uses displacement and acceleration.
QUANTITIES: tuple[str, ...] = ("displacement", "velocity", "acceleration")

#: ``(condition, realization)``: which record a series came from.
RecordKey = tuple[str, "int | None"]


@dataclasses.dataclass(frozen=True, eq=False)
class BenchmarkSeries:
    """One channel of one record, as the benchmark sees it.

    Attributes
    ----------
    channel:
        Name of the series, e.g. ``"heave"``, ``"roll"`` or ``"deck_z"``.
    values:
        The samples: a 1-D array of at least two finite numbers (stored as a read-only float64
        copy).
    fs:
        Sample rate [Hz], finite and > 0.
    condition:
        The group the record belongs to: a sea condition (``"low"``, ``"moderate"``, ``"high"``)
        or another label (``"hakusan"`` for a measured record).
    realization:
        Which realization of ``condition`` (a non-negative int), or ``None`` for a single record.
    quantity:
        One of :data:`QUANTITIES`.
    source:
        Where the series came from, in words (quoted in the report header).
    description:
        What the channel is, for channels that are not a plain degree of freedom (quoted in the
        report), e.g. ``"the deck height at the hull's touchdown point (x = -60 m)"``.
    parameters:
        How the record was made, quoted in the report (section 9), e.g. a synthetic record's
        drawn sea: ``{"hs_m": 3.25, "tp_s": 9.7, "heading_deg": 135.0}``. Names are non-empty
        strings, values numbers, strings, booleans or ``None``; stored as a read-only mapping.
    """

    channel: str
    values: np.ndarray
    fs: float
    condition: str
    realization: int | None = None
    quantity: str = "displacement"
    source: str = ""
    description: str = ""
    parameters: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        where = f"benchmark series {self.channel!r}"
        for name in ("channel", "condition"):
            v = getattr(self, name)
            if not isinstance(v, str) or not v.strip():
                raise ValueError(f"{where}: {name} must be a non-empty string, got {v!r}")
        for name in ("source", "description"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"{where}: {name} must be a string, got {getattr(self, name)!r}")
        where = f"benchmark series {self.channel!r} ({self.condition} r{self.realization})"
        if self.quantity not in QUANTITIES:
            raise ValueError(f"{where}: unknown quantity {self.quantity!r}; known: {QUANTITIES}")
        r = self.realization
        if r is not None and (isinstance(r, bool) or not isinstance(r, (int, np.integer))
                              or r < 0):
            raise ValueError(f"{where}: realization must be a non-negative int or None, got {r!r}")
        try:
            fs = float(self.fs)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: fs must be a number [Hz], got {self.fs!r}") from None
        if not (math.isfinite(fs) and fs > 0):
            raise ValueError(f"{where}: fs must be finite and > 0 [Hz], got {self.fs!r}")
        object.__setattr__(self, "fs", fs)
        object.__setattr__(self, "realization", None if r is None else int(r))
        object.__setattr__(self, "values", _check_values(self.values, where))
        object.__setattr__(self, "parameters", _check_parameters(self.parameters, where))

    @property
    def record(self) -> RecordKey:
        """``(condition, realization)``: the record this series belongs to."""
        return (self.condition, self.realization)

    @property
    def n_samples(self) -> int:
        return int(self.values.size)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample [s]."""
        return (self.values.size - 1) / self.fs


def _check_values(values: Any, where: str) -> np.ndarray:
    try:
        arr = np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: values must be a 1-D array of numbers ({exc})") from None
    if arr.ndim != 1:
        raise ValueError(f"{where}: values must be one-dimensional, got shape {arr.shape}")
    if arr.size < 2:
        raise ValueError(f"{where}: values need at least 2 samples, got {arr.size}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{where}: values hold {bad.size} non-finite sample(s) (NaN or inf), "
                         f"the first at index {int(bad[0])}")
    arr.setflags(write=False)
    return arr


def _check_parameters(parameters: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(parameters, Mapping):
        raise ValueError(f"{where}: parameters must be a mapping, got "
                         f"{type(parameters).__name__}")
    out: dict[str, Any] = {}
    for k, v in parameters.items():
        if not isinstance(k, str) or not k.strip():
            raise ValueError(f"{where}: parameter names must be non-empty strings, got {k!r}")
        if v is not None and not isinstance(v, (bool, int, float, str, np.integer, np.floating)):
            raise ValueError(f"{where}: parameter {k!r} must be a number, a string, a boolean "
                             f"or None, got {type(v).__name__}")
        out[k] = v.item() if isinstance(v, (np.integer, np.floating)) else v
    return types.MappingProxyType(out)


def record_label(record: RecordKey) -> str:
    """``"moderate r0"``, or just the condition for a record without a realization."""
    condition, realization = record
    return condition if realization is None else f"{condition} r{realization}"


class SeriesSet:
    """Benchmark series grouped by record, in the order the records were first given.

    Raises ``ValueError`` for an empty input, a duplicate ``(record, channel, quantity)`` or a
    record whose series disagree on the sample rate.
    """

    def __init__(self, series: Iterable[BenchmarkSeries]) -> None:
        items = list(series)
        if not items:
            raise ValueError("no benchmark series given")
        self._by_key: dict[tuple[RecordKey, str, str], BenchmarkSeries] = {}
        self._records: dict[RecordKey, float] = {}
        for i, s in enumerate(items):
            if not isinstance(s, BenchmarkSeries):
                raise ValueError(f"item {i} is a {type(s).__name__}, not a BenchmarkSeries")
            key = (s.record, s.channel, s.quantity)
            if key in self._by_key:
                raise ValueError(f"duplicate benchmark series: {s.channel} {s.quantity} of "
                                 f"record {record_label(s.record)}")
            fs = self._records.setdefault(s.record, s.fs)
            if fs != s.fs:
                raise ValueError(f"record {record_label(s.record)}: {s.channel} {s.quantity} is "
                                 f"sampled at {s.fs:g} Hz, its other series at {fs:g} Hz")
            self._by_key[key] = s
        self._items = tuple(items)

    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self):
        return iter(self._items)

    @property
    def records(self) -> tuple[RecordKey, ...]:
        return tuple(self._records)

    def fs(self, record: RecordKey) -> float:
        if record not in self._records:
            raise ValueError(f"no series of record {record_label(record)}")
        return self._records[record]

    def series(self, record: RecordKey, channel: str,
               quantity: str = "displacement") -> BenchmarkSeries:
        try:
            return self._by_key[(record, channel, quantity)]
        except KeyError:
            have = sorted({(c, q) for (r, c, q) in self._by_key if r == record})
            raise ValueError(f"no {channel} {quantity} series for record {record_label(record)} "
                             f"(it has {have})") from None

    def get(self, record: RecordKey, channel: str, quantity: str = "displacement") -> np.ndarray:
        """The samples of ``channel``'s ``quantity`` in ``record``."""
        return self.series(record, channel, quantity).values

    def in_condition(self, condition: str) -> list[RecordKey]:
        """The records of ``condition``, or every record when there is none."""
        return [r for r in self.records if r[0] == condition] or list(self.records)

    def first(self, condition: str, realization: int | None = None) -> RecordKey:
        """The first record of ``condition`` (and ``realization``), else the first record."""
        return next((r for r in self.records if r[0] == condition
                     and (realization is None or r[1] == realization)), self.records[0])

    def require(self, pairs: Sequence[tuple[str, str]], what: str) -> None:
        """Raise ``ValueError`` naming the first record lacking a ``(channel, quantity)``."""
        for record in self.records:
            missing = [f"{c} {q}" for c, q in pairs if (record, c, q) not in self._by_key]
            if missing:
                raise ValueError(f"{what}: record {record_label(record)} lacks the series "
                                 f"{', '.join(missing)}")

    def conditions(self) -> list[str]:
        return list(dict.fromkeys(r[0] for r in self.records))

    def realizations(self) -> list[int]:
        return sorted({r[1] for r in self.records if r[1] is not None})

    def sources(self) -> list[str]:
        return list(dict.fromkeys(s.source for s in self._items if s.source))

    def parameters(self, record: RecordKey) -> dict[str, Any]:
        """How ``record`` was made (:attr:`BenchmarkSeries.parameters`), merged over its series
        in the order given (usually every series of a record carries the same)."""
        self.fs(record)  # ValueError for an unknown record
        out: dict[str, Any] = {}
        for s in self._items:
            if s.record == record:
                out.update(s.parameters)
        return out

    def descriptions(self) -> dict[str, str]:
        """``channel -> description`` for the channels that have one."""
        return {s.channel: s.description for s in self._items if s.description}
