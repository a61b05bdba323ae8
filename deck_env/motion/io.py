"""Reading and writing motion records: the project's CSV and NPZ formats, and other people's files.

Project formats (written by :func:`save_motion`, read back by :func:`load_motion` with no other
arguments):

- **CSV**: a first line ``# deck-landing motion record``, a second line ``# {json}`` holding the
  format version, the metadata and which quantities were derived, then a header row
  ``time[s],surge_displacement[m],surge_velocity[m/s],...,yaw_acceleration[deg/s^2]`` and one row
  per sample. Numbers are written with ``%.17g``, which round-trips float64 exactly.
- **NPZ**: arrays ``time`` and ``<dof>_<quantity>`` plus ``metadata``, a one-element string array
  holding the same JSON. Read member by member with :mod:`numpy.lib.format` and
  ``allow_pickle=False``; every member's ``.npy`` header (shape, dtype) is checked before any data
  is decompressed (at most :data:`MAX_NPZ_ELEMENTS` elements in all, real numbers only, no
  objects). Exact round trip.

Both writes are atomic: a temporary file in the target directory, then :func:`os.replace`; a
failure removes the temporary file and leaves any existing target untouched.

Other people's delimited text files (UTF-8 or ASCII):

- **Columns**: a ``columns`` map names which file column is time and which are which DOF and
  quantity, by header name or 0-based index, e.g. ``{"time": "t_s", "roll": "Rolling",
  "pitch.velocity": "PitchRate"}`` or ``{"time": 0, "heave": 2}`` (a bare DOF name means its
  displacement; one file column feeds one key). Without ``columns``, headers named like the
  project's (``heave_displacement[ft]``) or bare DOF names (``heave``, ``Roll``) and
  ``time``/``t`` are recognised. The HAKUSAN file needs :data:`HAKUSAN_COLUMNS` with ``fs=1.0``
  (or just :func:`load_hakusan`).
- **Header**: ``skip_rows`` lines at the top are ignored whatever they hold; then blank lines and
  ``#`` comment lines are skipped; with ``header="auto"`` (default) the first remaining line is
  the column names unless every field of it is a number, in which case it is data. ``header=True``
  insists (a numeric line is then an error), ``header=None`` says there is no header.
  ``names=[...]`` names every column (replacing a header line if there is one). A header whose
  field count differs from the data's is an error suggesting ``skip_rows`` and ``header=None``.
- **Delimiter**: sniffed from the first data line (``,`` ``;`` tab ``|``, else whitespace), or
  ``delimiter=``.
- **Units**: ``units`` (``m``/``ft`` for lengths, ``deg``/``rad`` for angles, ``s``/``ms`` for
  time; one string for everything, or a mapping keyed by column-map key or by kind ``"length"`` /
  ``"angle"`` / ``"time"``; derivative units like ``ft/s`` are accepted where they match the
  quantity), and ``fs`` [Hz] when the file has no time column.
- **Time**: times uniform to :data:`~deck_env.motion.record.UNIFORM_RTOL` are kept as written.
  Otherwise the nominal rate is inferred (the mean interval with gaps left out,
  rounded to a "nice" rate within :data:`RATE_MATCH_RTOL`); timestamps within
  :data:`TIME_JITTER_FRACTION` of the step from that grid are snapped to it (values untouched).
  Anything else is irregular: an error, or with ``resample=True`` linear interpolation onto the
  nominal grid, refusing intervals longer than ``max_gap_s`` (default :data:`MAX_GAP_PERIODS`
  steps). What was inferred is in ``metadata.extra["time_grid"]`` (and logged at INFO).
  :func:`load_motion_segments` returns one record per stretch between gaps and time restarts.

Every error is a ``ValueError`` naming the file, the problem and, for text files, its 1-based
file line (comment, blank, skipped and header lines count).
"""

from __future__ import annotations

import codecs
import contextlib
import csv
import dataclasses
import itertools
import json
import logging
import math
import os
import re
import zipfile
import zlib
from array import array
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from deck_env.motion.record import (
    ANGULAR_DOFS,
    DOF_UNITS,
    DOFS,
    QUANTITIES,
    UNIFORM_RTOL,
    DerivedNotFiniteError,
    MotionMetadata,
    MotionRecord,
)
from predictor._lib.atomic_io import atomic_path

__all__ = [
    "FORMAT_NAME",
    "HAKUSAN_COLUMNS",
    "MAX_GAP_PERIODS",
    "MAX_METADATA_CHARS",
    "MAX_NPZ_ELEMENTS",
    "RATE_MATCH_RTOL",
    "TIME_JITTER_FRACTION",
    "default_hakusan_path",
    "load_hakusan",
    "load_motion",
    "load_motion_segments",
    "save_motion",
]

FORMAT_NAME = "deck-landing-motion"
FORMAT_VERSION = 1
_CSV_MAGIC = "# deck-landing motion record"

#: Column map for ``../shared/data/hakusan/hakusan.csv`` (1 Hz, no time column, degrees by their
#: size per its README). ``YawRate`` is a rate without a yaw angle, so it is not loaded.
HAKUSAN_COLUMNS: Mapping[str, str] = {"roll": "Rolling", "pitch": "Pitching"}

_QUANTITY_SUFFIX = {"displacement": "", "velocity": "/s", "acceleration": "/s^2"}
_LENGTH_TO_M = {"m": 1.0, "ft": 0.3048}  # international foot
_ANGLE_TO_DEG = {"deg": 1.0, "rad": 180.0 / math.pi}
_TIME_TO_S = {"s": 1.0, "ms": 1e-3}
_KIND_UNITS = {"length": _LENGTH_TO_M, "angle": _ANGLE_TO_DEG, "time": _TIME_TO_S}
_KIND_ALIASES = {"length": "length", "linear": "length", "angle": "angle", "angular": "angle",
                 "time": "time"}
_OWN_HEADER = re.compile(r"^\s*([A-Za-z]+)_([A-Za-z]+)\s*\[([^\]]*)\]\s*$")
_TIME_NAMES = ("time", "t", "time_s", "t_s", "time[s]")


# --------------------------------------------------------------------------- units
def _unit_string(dof: str, quantity: str) -> str:
    return DOF_UNITS[dof] + _QUANTITY_SUFFIX[quantity]


def _column_name(dof: str, quantity: str) -> str:
    return f"{dof}_{quantity}[{_unit_string(dof, quantity)}]"


def _kind(key: str) -> str:
    if key == "time":
        return "time"
    return "angle" if key.split(".")[0] in ANGULAR_DOFS else "length"


def _parse_unit(unit: Any, key: str) -> float:
    """Factor converting the file's ``unit`` for column-map ``key`` to record units."""
    if not isinstance(unit, str):
        raise ValueError(f"unit for {key!r} must be a string, got {unit!r}")
    kind = _kind(key)
    table = _KIND_UNITS[kind]
    u = unit.strip().lower().replace(" ", "").replace("**", "^").replace("²", "^2")
    quantity = key.split(".")[1] if "." in key else "displacement"
    base = u
    for q, suffix in (("acceleration", "/s^2"), ("acceleration", "/s2"), ("velocity", "/s")):
        if kind != "time" and u.endswith(suffix):
            if q != quantity:
                raise ValueError(
                    f"unit {unit!r} for {key!r} is a {q} unit but the column is a {quantity}"
                )
            base = u[: -len(suffix)]
            break
    base = {"degree": "deg", "degrees": "deg", "radian": "rad", "radians": "rad",
            "meter": "m", "metre": "m", "meters": "m", "metres": "m", "feet": "ft",
            "foot": "ft", "sec": "s"}.get(base, base)
    if base not in table:
        raise ValueError(
            f"unknown unit {unit!r} for {key!r} (a {kind}); known: {sorted(table)}"
        )
    return table[base]


def _resolve_units(keys: list[str], units: Any, header_units: Mapping[str, str]) -> dict:
    """Conversion factor per column-map key from the ``units`` argument (or header units)."""
    spec: dict[str, Any] = {}
    if units is None:
        pass
    elif isinstance(units, str):
        u = units.strip().lower()
        hits = [k for k in _KIND_UNITS if u.split("/")[0] in _KIND_UNITS[k]]
        if not hits:
            known = sorted(set().union(*_KIND_UNITS.values()))
            raise ValueError(f"unknown unit {units!r}; known: {known}")
        base = u.split("/")[0]  # "ft/s" given for everything means feet (and ft/s, ft/s^2)
        for key in keys:
            if _kind(key) in hits:
                spec[key] = base
    elif isinstance(units, Mapping):
        explicit = {}
        for name, u in units.items():  # kinds first, then per-column entries override them
            if not isinstance(name, str):
                raise ValueError(f"units keys must be strings, got {name!r}")
            if name.strip().lower() in _KIND_ALIASES:
                kind = _KIND_ALIASES[name.strip().lower()]
                for key in keys:
                    if _kind(key) == kind:
                        spec[key] = u.split("/")[0] if isinstance(u, str) else u
                continue
            try:
                key = _norm_key(name)
            except ValueError:
                key = None
            if key not in keys:
                raise ValueError(
                    f"units given for {name!r}, which is neither a mapped column {keys} nor a "
                    f"kind {sorted(_KIND_ALIASES)}"
                )
            explicit[key] = u
        spec.update(explicit)
    else:
        raise ValueError(f"units must be a string or a mapping, got {type(units).__name__}")
    factors = {}
    for key in keys:
        if key in spec:
            factors[key] = _parse_unit(spec[key], key)
        elif key in header_units:
            factors[key] = _parse_unit(header_units[key], key)
        else:
            factors[key] = 1.0  # record units (m, deg, s) by default
    return factors


def _norm_key(key: str) -> str:
    """``"roll"`` -> ``"roll"``; ``"pitch.velocity"`` -> ``"pitch.velocity"``, validated."""
    if not isinstance(key, str):
        raise ValueError(f"column-map keys must be strings, got {key!r}")
    k = key.strip().lower()
    if k == "time":
        return k
    dof, _, quantity = k.partition(".")
    if dof not in DOFS:
        raise ValueError(
            f"unknown column-map key {key!r}: use 'time', a DOF {DOFS}, or 'dof.quantity' with "
            f"quantity in {QUANTITIES}"
        )
    if quantity in ("", "displacement"):
        return dof
    if quantity not in QUANTITIES:
        raise ValueError(f"unknown quantity in column-map key {key!r}; known: {QUANTITIES}")
    return f"{dof}.{quantity}"


# --------------------------------------------------------------------------- atomic writes
@contextlib.contextmanager
def _atomic_open(path: Path, mode: str):
    """Open a temporary file beside ``path`` (:func:`predictor._lib.atomic_io.atomic_path`) that
    replaces ``path`` when the block ends without an error."""
    with atomic_path(path) as tmp, open(tmp, mode, **({"newline": ""} if "b" not in mode
                                                         else {})) as fh:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())


def _header_json(record: MotionRecord) -> str:
    return json.dumps(
        {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "fs": record.fs,
            "derived": list(record.derived),
            "metadata": record.metadata.to_dict(),
        },
        sort_keys=True,
        allow_nan=False,
        default=_json_default,
    )


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (tuple, set, frozenset)):
        return list(obj)
    raise TypeError(f"metadata value {obj!r} is not JSON-serialisable")


def _format_of(path: Path, fmt: str | None) -> str:
    f = (fmt or path.suffix.lstrip(".")).lower()
    if f not in ("csv", "npz"):
        raise ValueError(f"unknown motion file format {f!r} for {path}; use .csv or .npz")
    return f


def save_motion(record: MotionRecord, path: str | os.PathLike, fmt: str | None = None) -> Path:
    """Write ``record`` to ``path`` (``.csv`` or ``.npz``, or ``fmt``) atomically; returns it."""
    if not isinstance(record, MotionRecord):
        raise ValueError(f"save_motion needs a MotionRecord, got {type(record).__name__}")
    path = Path(path)
    f = _format_of(path, fmt)
    header = _header_json(record)
    if f == "npz":
        arrays = {"time": np.asarray(record.time)}
        for dof in record.dofs:
            for q in QUANTITIES:
                arrays[f"{dof}_{q}"] = np.asarray(record.get(dof, q))
        arrays["metadata"] = np.array([header])
        with _atomic_open(path, "wb") as fh:
            np.savez(fh, **arrays)
    else:
        names = ["time[s]"]
        cols = [record.time]
        for dof in record.dofs:
            for q in QUANTITIES:
                names.append(_column_name(dof, q))
                cols.append(record.get(dof, q))
        data = np.column_stack(cols)
        with _atomic_open(path, "w") as fh:
            fh.write(_CSV_MAGIC + "\n")
            fh.write("# " + header + "\n")
            fh.write(",".join(names) + "\n")
            np.savetxt(fh, data, fmt="%.17g", delimiter=",")
    return path


# --------------------------------------------------------------------------- limits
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

#: An NPZ whose array headers declare more elements than this in total (2**28: 2 GiB of float64,
#: 14 million samples of a six-DOF record) is refused before anything is decompressed.
MAX_NPZ_ELEMENTS = 2**28
#: Longest metadata JSON string accepted from an NPZ (characters).
MAX_METADATA_CHARS = 2**20

_log = logging.getLogger(__name__)

_KIND_WORDS = {"str": "a string", "int": "an integer", "number": "a finite number",
               "str map": "an object of strings", "map": "an object"}
_META_FIELDS: dict[str, tuple[str, bool]] = {  # field -> (kind, may be null)
    "source": ("str", False),
    "condition": ("str", True),
    "realization": ("int", True),
    "sea_state": ("int", True),
    "heading_deg": ("number", True),
    "speed_kn": ("number", True),
    "hull": ("str", True),
    "units": ("str map", False),
    "extra": ("map", True),
}


# --------------------------------------------------------------------------- metadata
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


def _parse_header_json(text: str, path: Path) -> dict:
    try:
        info = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"{path}: the metadata header is not valid JSON ({exc})") from None
    if not isinstance(info, dict) or info.get("format") != FORMAT_NAME:
        raise ValueError(f"{path}: not a {FORMAT_NAME} file (metadata header lacks the format)")
    version = info.get("version", 0)
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise ValueError(f"{path}: malformed metadata: format version {version!r} is not a "
                         "positive integer")
    if version > FORMAT_VERSION:
        raise ValueError(f"{path}: format version {version} is newer than this reader")
    return info


def _metadata_from_info(info: Mapping[str, Any], path: Path) -> MotionMetadata:
    """The header's ``metadata`` object, type-checked field by field."""
    d = info.get("metadata")
    if not isinstance(d, dict):
        raise ValueError(
            f"{path}: malformed metadata: the header's 'metadata' must be a JSON object, got "
            f"{type(d).__name__ if d is not None else 'nothing'}"
        )
    for name, (kind, nullable) in _META_FIELDS.items():
        if name not in d:
            continue
        v = d[name]
        if v is None and nullable:
            continue
        if kind == "str":
            ok = isinstance(v, str)
        elif kind == "int":
            ok = isinstance(v, int) and not isinstance(v, bool)
        elif kind == "number":
            ok = (isinstance(v, (int, float)) and not isinstance(v, bool)
                  and math.isfinite(v))
        elif kind == "str map":
            ok = isinstance(v, dict) and all(
                isinstance(a, str) and isinstance(b, str) for a, b in v.items())
        else:
            ok = isinstance(v, dict)
        if not ok:
            raise ValueError(
                f"{path}: malformed metadata: field {name!r} must be {_KIND_WORDS[kind]}"
                f"{' or null' if nullable else ''}, got {v!r:.80}"
            )
    try:
        return MotionMetadata.from_dict(d)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: malformed metadata ({exc})") from None


def _derived_from_info(info: Mapping[str, Any], keys, path: Path) -> tuple[str, ...]:
    derived = info.get("derived", [])
    ok = isinstance(derived, list) and all(isinstance(d, str) for d in derived)
    if ok:
        present = set(keys)
        for d in derived:
            dof, _, q = d.partition(".")
            if q not in ("velocity", "acceleration") or dof not in DOFS or d not in present:
                ok = False
                break
    if not ok:
        raise ValueError(
            f"{path}: malformed metadata: 'derived' must be a list of 'dof.velocity' / "
            f"'dof.acceleration' entries for columns the file has, got {derived!r:.120}"
        )
    return tuple(derived)


# --------------------------------------------------------------------------- NPZ
def _npz_error(path: Path, what: str) -> ValueError:
    return ValueError(f"{path}: {what}")


def _npz_member_key(name: str, path: Path) -> str:
    if not name.endswith(".npy") or "/" in name:
        raise _npz_error(path, f"not a {FORMAT_NAME} NPZ: unexpected member {name!r}")
    key = name[:-4]
    if key in ("time", "metadata"):
        return key
    dof, _, q = key.partition("_")
    if dof not in DOFS or q not in QUANTITIES:
        raise _npz_error(
            path, f"not a {FORMAT_NAME} NPZ: unexpected array {key!r} (expected 'time', "
            f"'metadata' and '<dof>_<quantity>' with dof in {DOFS}, quantity in {QUANTITIES})"
        )
    return key


def _npz_header(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path):
    """Shape and dtype from a member's ``.npy`` header, read without loading its data."""
    try:
        with zf.open(info) as fh:
            version = np.lib.format.read_magic(fh)
            if version == (1, 0):
                shape, _fortran, dtype = np.lib.format.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, _fortran, dtype = np.lib.format.read_array_header_2_0(fh)
            else:
                raise ValueError(f".npy format version {version} is not supported")
            offset = fh.tell()
    except (ValueError, zipfile.BadZipFile, EOFError, zlib.error, OSError,
            NotImplementedError, RuntimeError) as exc:
        raise _npz_error(path, f"member {info.filename!r} is not a readable .npy array "
                               f"({exc})") from None
    return shape, dtype, offset


def _npz_read(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path) -> np.ndarray:
    try:
        with zf.open(info) as fh:
            a = np.lib.format.read_array(fh, allow_pickle=False)
            fh.read()  # drain: the CRC is checked at the end of the member
    except (ValueError, zipfile.BadZipFile, EOFError, zlib.error, OSError,
            NotImplementedError, RuntimeError) as exc:
        raise _npz_error(path, f"member {info.filename!r} is truncated or corrupt ({exc})"
                         ) from None
    return a


def _open_npz(path: Path) -> zipfile.ZipFile:
    with open(path, "rb") as fh:
        head = fh.read(8)
    if not head:
        raise _npz_error(path, "the file is empty (0 bytes), not an NPZ archive")
    if head.startswith(b"\x93NUMPY"):
        raise _npz_error(path, "is a single .npy array (renamed to .npz?), not an NPZ archive "
                               "of a motion record; write records with save_motion")
    try:
        return zipfile.ZipFile(path)
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, NotImplementedError) as exc:
        raise _npz_error(path, f"not a readable NPZ (ZIP) archive: truncated or corrupt "
                               f"({exc})") from None


def _load_npz(path: Path) -> MotionRecord:
    """Read the project's NPZ without pickle, checking every member's header before its data."""
    with _open_npz(path) as zf:
        members: dict[str, zipfile.ZipInfo] = {}
        for info in zf.infolist():
            key = _npz_member_key(info.filename, path)
            if key in members:
                raise _npz_error(path, f"member {info.filename!r} appears twice")
            members[key] = info
        if "metadata" not in members or "time" not in members:
            raise _npz_error(path, f"not a {FORMAT_NAME} NPZ (needs 'time' and 'metadata')")
        total = 0
        n = None
        for key, info in members.items():
            shape, dtype, offset = _npz_header(zf, info, path)
            count = math.prod(shape)
            total += count
            if total > MAX_NPZ_ELEMENTS:
                raise _npz_error(
                    path, f"its arrays declare more than MAX_NPZ_ELEMENTS = {MAX_NPZ_ELEMENTS} "
                    f"elements ({key!r} alone declares shape {shape}); refused before loading"
                )
            if dtype.hasobject:
                raise _npz_error(path, f"array {key!r} holds Python objects, which would need "
                                       "pickle to load; refused")
            if offset + count * dtype.itemsize > info.file_size:
                raise _npz_error(path, f"array {key!r} declares shape {shape} but its member "
                                       f"holds only {info.file_size} bytes (truncated)")
            if key == "metadata":
                if dtype.kind != "U" or count != 1:
                    raise _npz_error(path, "malformed metadata: 'metadata' must hold one string "
                                           f"(got dtype {dtype}, shape {shape})")
                if dtype.itemsize // 4 > MAX_METADATA_CHARS:
                    raise _npz_error(path, f"metadata string longer than {MAX_METADATA_CHARS} "
                                           "characters; refused")
                continue
            if dtype.kind == "c":
                raise _npz_error(path, f"array {key!r} holds complex values; motion is real")
            if dtype.kind not in "fiu":
                raise _npz_error(path, f"array {key!r} is not numeric (dtype {dtype})")
            if len(shape) != 1:
                raise _npz_error(path, f"array {key!r} is not one-dimensional (shape {shape})")
            if n is None:
                n = shape[0]
            elif shape[0] != n:
                raise _npz_error(path, f"mismatched lengths: array {key!r} has {shape[0]} "
                                       f"samples, others {n}")
        meta_text = str(_npz_read(zf, members["metadata"], path).reshape(-1)[0])
        info = _parse_header_json(meta_text, path)
        meta = _metadata_from_info(info, path)
        arrays = {}
        for key, member in members.items():
            if key != "metadata":
                arrays[key] = np.asarray(_npz_read(zf, member, path), dtype=np.float64)
    series = {}
    for name, a in arrays.items():
        if name == "time":
            continue
        dof, _, q = name.partition("_")
        key = dof if q == "displacement" else f"{dof}.{q}"
        series[key] = _check_finite(a, name, path, None)
    t = _check_finite(arrays["time"], "time", path, None)
    derived = _derived_from_info(info, series, path)
    t, _, grid_info = _time_grid(t, path, None, resample=False, max_gap_s=None)
    fs = None
    if grid_info is not None:  # not written by save_motion, whose times are uniform
        meta = dataclasses.replace(meta, extra={**meta.extra, "time_grid": grid_info})
        fs = grid_info["nominal_fs"]
    return _rebuild(t, series, meta, derived, fs=fs, path=path)


# --------------------------------------------------------------------------- checks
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


def _check_increasing(t: np.ndarray, path: Path, lines) -> None:
    dt = np.diff(t)
    bad = np.flatnonzero(~(dt > 0))
    if not bad.size:
        return
    i = int(bad[0]) + 1
    if t[i] == t[i - 1]:
        a, b = _where(lines, i - 1), _where(lines, i)
        raise ValueError(
            f"{path}: time is not strictly increasing: t={_t(t[i])} s is repeated at {a} and {b}"
        )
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


# --------------------------------------------------------------------------- text files
def _sniff_delimiter(line: str) -> str | None:
    for d in (",", ";", "\t", "|"):
        if d in line:
            return d
    return None  # whitespace


def _split(line: str, delimiter: str | None) -> list[str]:
    line = line.rstrip("\r\n")
    if delimiter is None:
        return line.split()
    return next(csv.reader([line], delimiter=delimiter))


def _is_number(s: str) -> bool:
    try:
        float(s.strip().strip('"').strip("'"))
    except ValueError:
        return False
    return True


def _encoding_error(path: Path) -> ValueError:
    """A ``ValueError`` naming the first line of ``path`` that is not UTF-8."""
    with open(path, "rb") as fh:
        for lineno, raw in enumerate(fh, start=1):
            if lineno == 1 and raw.startswith(codecs.BOM_UTF8):
                raw = raw[3:]
            try:
                raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                return ValueError(
                    f"{path}: line {lineno} is not UTF-8 text (byte 0x{raw[exc.start]:02x} at "
                    f"column {exc.start + 1}); the loader reads UTF-8 (or ASCII): re-save the "
                    "file as UTF-8, e.g. `iconv -f latin1 -t utf-8`"
                )
    return ValueError(f"{path}: is not UTF-8 text; re-save it as UTF-8")


def _check_text_bytes(path: Path) -> None:
    """Refuse UTF-16/32, binary and archive files before parsing them as text."""
    with open(path, "rb") as fh:
        head = fh.read(1 << 16)
    for boms, name in (((codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE), "UTF-32"),
                       ((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE), "UTF-16")):
        if head.startswith(boms):
            raise ValueError(f"{path}: is {name} text; the loader reads UTF-8 (or ASCII): "
                             f"re-save it as UTF-8, e.g. `iconv -f {name} -t utf-8`")
    if head.startswith(b"PK\x03\x04"):
        raise ValueError(f"{path}: is a ZIP archive (an NPZ?), not delimited text; an NPZ "
                         "motion record must be named .npz")
    if head.startswith(b"\x93NUMPY"):
        raise ValueError(f"{path}: is a binary .npy array, not delimited text")
    if b"\x00" in head:
        line = head[: head.index(b"\x00")].count(b"\n") + 1
        raise ValueError(f"{path}: contains NUL bytes (first on line {line}): binary data or "
                         "UTF-16 without a byte-order mark, not UTF-8 text")


class _Table:
    """A parsed delimited text file: column labels, the numbers, each row's file line."""

    def __init__(self, names, header_line, data, lines, own):
        self.names: list[str] | None = names  # column names (header or names=), or None
        self.header_line: int | None = header_line
        self.data: np.ndarray = data  # (rows, columns) float64
        self.lines: np.ndarray = lines  # (rows,) 1-based file line of each row
        self.own: dict | None = own
        ncols = data.shape[1]
        self.labels = list(names) if names is not None else [f"column {c}" for c in range(ncols)]


def _mismatch(path: Path, lineno: int, got: int, want: int, ref: str) -> ValueError:
    return ValueError(
        f"{path}: mismatched lengths: line {lineno} has {got} fields but {ref} has {want}"
    )


def _slow_parse(path: Path, start: int, delimiter: str | None, ncols: int, labels: list[str],
                ref: str) -> tuple[np.ndarray, np.ndarray]:
    """Line-by-line parse from line ``start``: the first bad line raises, naming its file line.

    Only used when the one-pass numpy parse fails (to locate the problem) or rejects a number
    Python's ``float`` accepts (``1_000``); rows are collected as Python floats.
    """
    rows: list[list[float]] = []
    lines = array("q")
    try:
        with open(path, encoding="utf-8-sig", newline=None) as fh:
            for lineno, line in enumerate(fh, start=1):
                if lineno < start:
                    continue
                s = line.strip()
                if not s or s.startswith("#"):
                    continue
                fields = _split(line, delimiter)
                if len(fields) != ncols:
                    raise _mismatch(path, lineno, len(fields), ncols, ref)
                vals = []
                for c, v in enumerate(fields):
                    try:
                        vals.append(float(v))
                    except ValueError:
                        raise ValueError(
                            f"{path}: column {labels[c]!r} has a non-numeric or missing value "
                            f"{v!r} at line {lineno}"
                        ) from None
                rows.append(vals)
                lines.append(lineno)
    except UnicodeDecodeError:
        raise _encoding_error(path) from None
    data = np.array(rows, dtype=np.float64).reshape(len(rows), ncols)
    return data, np.frombuffer(lines, dtype=np.int64) if len(lines) else np.empty(0, np.int64)


class _Lines:
    """Reads a text file line by line, counting file lines; spots the project's CSV header."""

    def __init__(self, fh, path: Path):
        self.fh = fh
        self.path = path
        self.lineno = 0
        self.own: dict | None = None
        self._magic = False

    def skip(self, k: int) -> None:
        for _ in range(k):
            if not self.fh.readline():
                return
            self.lineno += 1

    def next_content(self) -> tuple[int, str] | None:
        """The next line that is neither blank nor a ``#`` comment, with its line number."""
        while True:
            line = self.fh.readline()
            if not line:
                return None
            self.lineno += 1
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                if self.lineno == 1 and s == _CSV_MAGIC:
                    self._magic = True
                elif self.lineno == 2 and self._magic:
                    self.own = _parse_header_json(s[1:].strip(), self.path)
                continue
            return self.lineno, line

    def body(self, first: tuple[int, str], lines: array):
        """``first`` and every later content line, appending each one's line number."""
        lines.append(first[0])
        yield first[1]
        for line in self.fh:
            self.lineno += 1
            s = line.strip()
            if not s or s[0] == "#":
                continue
            lines.append(self.lineno)
            yield line


def _clean_names(fields: list[str]) -> list[str]:
    return [h.strip().strip('"').strip("'") for h in fields]


def _read_table(path: Path, delimiter: str | None, header: Any, skip_rows: int,
                names: list[str] | None) -> _Table:
    """Parse ``path``: skip ``skip_rows`` lines, comments and blanks, a header, then the numbers."""
    _check_text_bytes(path)
    try:
        fh = open(path, encoding="utf-8-sig", newline=None)
    except OSError as exc:
        raise ValueError(f"{path}: cannot be read ({exc})") from None
    with fh:
        try:
            return _parse_text(_Lines(fh, path), path, delimiter, header, skip_rows, names)
        except UnicodeDecodeError:
            raise _encoding_error(path) from None


def _parse_text(src: _Lines, path: Path, delimiter: str | None, header: Any, skip_rows: int,
                names: list[str] | None) -> _Table:
    src.skip(skip_rows)
    first = src.next_content()
    if first is None:
        raise ValueError(f"{path}: no header row and no data (fewer than two samples)")
    d0 = delimiter if delimiter is not None else _sniff_delimiter(first[1])
    numeric = all(_is_number(f) for f in _split(first[1], d0))
    if header is True and numeric:
        raise ValueError(
            f"{path}: line {first[0]} is all numbers, so it is data, not a header "
            "(header=True); pass header=None (or the default header='auto', which treats it as "
            "data) with 0-based column indices or names=[...]"
        )
    head = first if header is True or (header == "auto" and not numeric) else None
    data_first = src.next_content() if head is not None else first
    if data_first is None:  # a header and nothing else
        hnames = list(names) if names is not None else _clean_names(_split(head[1], d0))
        return _Table(hnames, head[0], np.empty((0, len(hnames))), np.empty(0, np.int64),
                      src.own)
    if delimiter is None:
        delimiter = _sniff_delimiter(data_first[1])
    ncols = len(_split(data_first[1], delimiter))
    hnames = None
    if head is not None:
        hnames = _clean_names(_split(head[1], delimiter))
        if names is None and len(hnames) != ncols:
            raise ValueError(
                f"{path}: mismatched lengths: line {data_first[0]} has {ncols} fields but the "
                f"header (line {head[0]}) has {len(hnames)}. If line {head[0]} is free text "
                f"rather than column names, pass skip_rows={head[0]}, header=None and 0-based "
                "column indices (e.g. columns={'time': 0, 'heave': 2}) or names=[...] for the "
                f"{ncols} columns"
            )
    if names is not None:
        if len(names) != ncols:
            raise ValueError(f"{path}: names has {len(names)} entries but the data (line "
                             f"{data_first[0]}) has {ncols} columns")
        hnames = list(names)
    if hnames is not None and len(set(hnames)) != len(hnames):
        dup = sorted({h for h in hnames if hnames.count(h) > 1})
        raise ValueError(f"{path}: duplicate column names {dup}")
    labels = hnames if hnames is not None else [f"column {c}" for c in range(ncols)]
    ref = (f"the header (line {head[0]})" if head is not None and names is None
           else f"line {data_first[0]}")
    # One pass: numpy parses the body lines as they stream from the file; Python only skips
    # blank and comment lines and keeps each row's line number (8 bytes a row). Peak memory
    # loading a 1e6-row CSV of time + six DOFs (137 MB, %.17g): before (whole text, a list of
    # lines, a list of lists of strings) 1061 MiB traced by tracemalloc, 1.25 GB max RSS, 6.5 s;
    # after 214 MiB traced (the record's 19 float64 arrays are 145 MiB of it), 0.30 GB max RSS
    # (0.08 GB of it the interpreter and imports), 3.3 s.
    lines = array("q")
    try:
        data = np.loadtxt(src.body(data_first, lines), delimiter=delimiter, comments=None,
                          quotechar='"' if delimiter is not None else None, dtype=np.float64,
                          ndmin=2)
        row_lines = np.frombuffer(lines, dtype=np.int64)
        ok = data.shape == (row_lines.shape[0], ncols)
    except UnicodeDecodeError:
        raise
    except ValueError:
        ok = False
    if not ok:  # locate the bad line (or parse what float() accepts and numpy does not)
        data, row_lines = _slow_parse(path, data_first[0], delimiter, ncols, labels, ref)
    return _Table(hnames, head[0] if head is not None else None, data, row_lines, src.own)


# --------------------------------------------------------------------------- loading
def _auto_columns(header: list[str]) -> tuple[dict[str, str], dict[str, str]]:
    """Recognise project-style and bare-DOF headers: ``(column map, header units)``."""
    columns: dict[str, str] = {}
    units: dict[str, str] = {}
    for name in header:
        low = name.strip().lower()
        if low in _TIME_NAMES and "time" not in columns:
            columns["time"] = name
            continue
        m = _OWN_HEADER.match(name)
        if m and m.group(1).lower() in DOFS and m.group(2).lower() in QUANTITIES:
            dof, q, u = m.group(1).lower(), m.group(2).lower(), m.group(3)
            key = dof if q == "displacement" else f"{dof}.{q}"
            columns[key] = name
            units[key] = u
        elif m and m.group(1).lower() == "time":
            columns["time"] = name
            units["time"] = m.group(3)
        elif low in DOFS:
            columns[low] = name
    return columns, units


def _check_options(header: Any, skip_rows: Any, names: Any, max_gap_s: Any,
                   resample: Any) -> list[str] | None:
    if not (header is True or header is False or header is None
            or (isinstance(header, str) and header == "auto")):
        raise ValueError(f"header must be 'auto', True or None (no header line), got {header!r}")
    if not isinstance(skip_rows, (int, np.integer)) or isinstance(skip_rows, bool) or skip_rows < 0:
        raise ValueError(f"skip_rows must be a non-negative integer (lines), got {skip_rows!r}")
    if names is not None:
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise ValueError(f"names must be a list of column-name strings, got {names!r}")
        names = [n.strip() for n in names]
    if max_gap_s is not None and not (
        isinstance(max_gap_s, (int, float, np.integer, np.floating))
        and not isinstance(max_gap_s, bool) and math.isfinite(max_gap_s) and max_gap_s > 0
    ):
        raise ValueError(f"max_gap_s must be a positive number of seconds, got {max_gap_s!r}")
    if not isinstance(resample, (bool, np.bool_)):
        raise ValueError(f"resample must be True or False, got {resample!r}")
    return names


class _Source:
    """A text file's columns in record units, before the time checks."""

    def __init__(self, path, t, series, lines, labels, extra, own):
        self.path: Path = path
        self.t: np.ndarray = t
        self.series: dict[str, np.ndarray] = series
        self.lines: np.ndarray = lines
        self.labels: dict[str, str] = labels  # column-map key -> file column label
        self.extra: dict[str, Any] = extra
        self.own: dict | None = own


def _read_source(path: Path, columns, units, fs, delimiter, header, skip_rows,
                 names) -> _Source:
    tab = _read_table(path, delimiter, header, int(skip_rows), names)
    own = tab.own
    if own is not None and (names is not None or not (header is True or header == "auto")):
        raise ValueError(f"{path}: is a {FORMAT_NAME} file; load it without names or header")
    header_units: dict[str, str] = {}
    if columns is None:
        if tab.names is None:
            first = f"line {int(tab.lines[0])}" if tab.lines.size else "the first line"
            raise ValueError(
                f"{path}: no motion columns recognised: the file has no header ({first} is "
                "numeric data); pass a column map with 0-based column indices, e.g. "
                "columns={'time': 0, 'heave': 1}, or names=[...] naming every column"
            )
        columns, header_units = _auto_columns(tab.names)
        if not any(k != "time" for k in columns):
            raise ValueError(
                f"{path}: no motion columns recognised in header {tab.names}; pass a column "
                "map, e.g. columns={'time': 't', 'heave': 'Heave', 'roll.velocity': 'RollRate'}"
            )
    elif own is not None:
        raise ValueError(f"{path}: is a {FORMAT_NAME} file; load it without a column map")
    if own is not None and (units is not None or fs is not None):
        raise ValueError(f"{path}: is a {FORMAT_NAME} file (m, deg, s); do not pass units or fs")
    if not isinstance(columns, Mapping):
        raise ValueError(f"columns must be a mapping, got {type(columns).__name__}")
    ncols = tab.data.shape[1]
    cmap: dict[str, int] = {}
    owner: dict[int, str] = {}
    for key, col in columns.items():
        k = _norm_key(key)
        if k in cmap:
            raise ValueError(f"column-map key {key!r} given twice")
        if isinstance(col, (int, np.integer)) and not isinstance(col, bool):
            if not 0 <= int(col) < ncols:
                raise ValueError(f"{path}: column index {col} out of range (0-{ncols - 1})")
            c = int(col)
        elif isinstance(col, str) and tab.names is None:
            first = f"line {int(tab.lines[0])}" if tab.lines.size else "the first line"
            raise ValueError(
                f"{path}: column name {col!r} (for {key!r}) needs a header line or names=[...], "
                f"but the file has no header ({first} is numeric data); use 0-based column "
                "indices, e.g. columns={'time': 0, 'heave': 1}"
            )
        elif isinstance(col, str) and col in tab.names:
            c = tab.names.index(col)
        else:
            raise ValueError(
                f"{path}: unknown column name {col!r} (for {key!r}); the file has {tab.names}"
            )
        if c in owner:
            raise ValueError(
                f"{path}: column-map keys {owner[c]!r} and {k!r} both map to file column "
                f"{tab.labels[c]!r}; each file column holds one quantity"
            )
        owner[c] = k
        cmap[k] = c
    if not any(k != "time" for k in cmap):
        raise ValueError("the column map names no DOF column")
    keys = list(cmap)
    if own is not None:
        header_units = _auto_columns(tab.names)[1]
    factors = _resolve_units(keys, units, header_units)

    lines = tab.lines
    series: dict[str, np.ndarray] = {}
    for k, c in cmap.items():
        label = tab.labels[c]
        v = _check_finite(tab.data[:, c], label, path, lines)
        if factors[k] != 1.0:
            with np.errstate(over="ignore", invalid="ignore"):
                v = v * factors[k]
            _check_finite(v, label, path, lines,
                          stage=f"after unit conversion (factor {factors[k]:g})")
        series[k] = v
    n = tab.data.shape[0]
    if n < 2:
        raise ValueError(f"{path}: fewer than two samples ({n}); a record needs two")
    extra: dict[str, Any] = {}
    if "time" in series:
        t = series.pop("time")
        if fs is not None:
            raise ValueError(f"{path}: give fs only for a file without a time column")
    else:
        if fs is None:
            raise ValueError(f"{path}: the file has no time column; pass fs= (sample rate, Hz)")
        if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
            raise ValueError(f"sample rate fs must be positive, got {fs!r}")
        t = np.arange(n, dtype=np.float64) / float(fs)
        extra["time_from_fs"] = float(fs)
    if own is None:
        extra.update({
            "path": str(path),
            "columns": {k: (tab.names[c] if tab.names is not None else c)
                        for k, c in cmap.items()},
            "unit_factors": factors,
            "header_line": tab.header_line,
        })
        if skip_rows:
            extra["skip_rows"] = int(skip_rows)
    labels = {k: tab.labels[c] for k, c in cmap.items()}
    return _Source(path, t, series, lines, labels, extra, own)


def _finish(src: _Source, a: int, b: int, resample: bool, max_gap_s: float | None,
            metadata, segment: dict | None = None) -> MotionRecord:
    """Samples ``a:b`` of ``src`` as a record: time checks, snapping or resampling, metadata."""
    path = src.path
    t = src.t[a:b]
    lines = src.lines[a:b]
    series = {k: v[a:b] for k, v in src.series.items()}
    t, grid, info = _time_grid(t, path, lines, resample, max_gap_s)
    extra = dict(src.extra)
    fs_nominal = None
    if info is not None:
        extra["time_grid"] = info
        fs_nominal = info["nominal_fs"]
    if grid is not None:
        extra["resampled"] = {
            "method": "linear interpolation",
            "original_samples": int(b - a),
            "dt": float(grid[1] - grid[0]),
            "fs": info["nominal_fs"],
            "max_gap_s": _gap_bound(info["nominal_dt_s"], max_gap_s),
        }
        series = {k: _check_finite(np.interp(grid, t, v), src.labels[k], path, None,
                                   stage="after interpolation onto the uniform grid")
                  for k, v in series.items()}
        t = grid
    row_lines = lines if grid is None else None  # resampled samples have no file line
    if segment is not None:
        extra["segment"] = segment
    if src.own is not None:
        meta = _metadata_from_info(src.own, path)
        if extra:  # a segment of the project's own file: keep its metadata, note the rest
            meta = dataclasses.replace(meta, extra={**meta.extra, **extra})
        derived = _derived_from_info(src.own, series, path)
        rec = _rebuild(t, series, meta, derived, fs=fs_nominal, labels=src.labels, path=path,
                       lines=row_lines)
    else:
        meta = MotionMetadata.from_dict({"source": f"file:{path.name}", "extra": extra})
        rec = _rebuild(t, series, meta, fs=fs_nominal, labels=src.labels, path=path,
                       lines=row_lines)
    return rec if metadata is None else _with_meta(rec, metadata)


def _open_path(path: str | os.PathLike) -> Path:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such motion file: {path}")
    return path


def _npz_options(path: Path, columns, units, fs, header, skip_rows, names) -> None:
    if columns is not None or units is not None or fs is not None:
        raise ValueError(f"{path}: NPZ files are the project's own format; no column map")
    if names is not None or skip_rows or not (isinstance(header, str) and header == "auto"):
        raise ValueError(f"{path}: NPZ files are the project's own format; header, skip_rows "
                         "and names are for text files")


def load_motion(
    path: str | os.PathLike,
    columns: Mapping[str, str | int] | None = None,
    units: str | Mapping[str, str] | None = None,
    fs: float | None = None,
    delimiter: str | None = None,
    resample: bool = False,
    metadata: MotionMetadata | Mapping[str, Any] | None = None,
    *,
    header: bool | str | None = "auto",
    skip_rows: int = 0,
    names: list[str] | None = None,
    max_gap_s: float | None = None,
) -> MotionRecord:
    """Read a motion record from ``path`` (see the module docstring for the formats and rules).

    ``columns`` maps ``"time"`` / DOF / ``"dof.quantity"`` to file column names or 0-based
    indices; ``units`` converts to m and deg; ``fs`` [Hz] gives the sample rate of a file with no
    time column; ``delimiter`` overrides the one sniffed from the first data line (``,`` ``;``
    tab ``|``, else whitespace). ``skip_rows`` lines at the top are ignored whatever they hold;
    ``header='auto'`` takes the first remaining non-comment line as column names unless it is all
    numbers (then it is data), ``header=True`` insists on a header, ``header=None`` says there is
    none (use indices, or ``names=[...]`` to name every column; ``names`` also replaces a header).
    Timestamps within :data:`TIME_JITTER_FRACTION` of a uniform grid are snapped to it;
    ``resample=True`` interpolates other irregular times onto a uniform grid at the nominal rate,
    refusing gaps longer than ``max_gap_s`` (default :data:`MAX_GAP_PERIODS` steps); both note
    what they inferred in ``metadata.extra["time_grid"]``. ``metadata`` fields override what is
    read. Raises ``FileNotFoundError``, or ``ValueError`` naming the file, the problem and its
    1-based file line.
    """
    path = _open_path(path)
    names = _check_options(header, skip_rows, names, max_gap_s, resample)
    if path.suffix.lower() == ".npz":
        _npz_options(path, columns, units, fs, header, skip_rows, names)
        rec = _load_npz(path)
        return rec if metadata is None else _with_meta(rec, metadata)
    src = _read_source(path, columns, units, fs, delimiter, header, skip_rows, names)
    return _finish(src, 0, src.t.shape[0], bool(resample), max_gap_s, metadata)


def load_motion_segments(
    path: str | os.PathLike,
    columns: Mapping[str, str | int] | None = None,
    units: str | Mapping[str, str] | None = None,
    fs: float | None = None,
    delimiter: str | None = None,
    resample: bool = False,
    metadata: MotionMetadata | Mapping[str, Any] | None = None,
    *,
    header: bool | str | None = "auto",
    skip_rows: int = 0,
    names: list[str] | None = None,
    max_gap_s: float | None = None,
) -> list[MotionRecord]:
    """Like :func:`load_motion`, but one record per stretch of the file without a break.

    A new segment starts wherever time jumps backwards (runs concatenated one after another,
    ``reason`` ``"time restart"``) or an interval exceeds ``max_gap_s`` (default
    :data:`MAX_GAP_PERIODS` nominal steps; ``reason`` ``"gap"``). Each segment is checked like a
    whole file (snapped, resampled with ``resample=True``, or refused if irregular) and notes
    ``metadata.extra["segment"]``: its ``index``, ``first_line`` / ``last_line`` in the file,
    ``reason`` and ``break_s`` (the interval before it). A repeated time, or a segment of a single
    sample, is an error naming its line; nothing is dropped.
    """
    path = _open_path(path)
    names = _check_options(header, skip_rows, names, max_gap_s, resample)
    if path.suffix.lower() == ".npz":
        _npz_options(path, columns, units, fs, header, skip_rows, names)
        return [load_motion(path, metadata=metadata)]
    src = _read_source(path, columns, units, fs, delimiter, header, skip_rows, names)
    t, lines = src.t, src.lines
    n = t.shape[0]
    dt = np.diff(t)
    rep = np.flatnonzero(dt == 0)
    if rep.size:
        i = int(rep[0]) + 1
        raise ValueError(f"{path}: time is not strictly increasing: t={_t(t[i])} s is repeated at "
                         f"{_where(lines, i - 1)} and {_where(lines, i)}")
    forward = dt[dt > 0]
    if not forward.size:
        raise ValueError(f"{path}: time never increases; no segment has two samples")
    bound = _gap_bound(_nominal_step(forward)[0], max_gap_s)
    cuts = (np.flatnonzero((dt < 0) | (dt > bound)) + 1).tolist()
    edges = [0, *cuts, n]
    out = []
    for j, (a, b) in enumerate(itertools.pairwise(edges)):
        reason = "file start" if a == 0 else ("time restart" if dt[a - 1] < 0 else "gap")
        if b - a < 2:
            raise ValueError(
                f"{path}: segment {j} ({_where(lines, a)}, after a {reason}) holds a single "
                f"sample; a record needs two (gaps above max_gap_s = {bound:.6g} s and "
                "backward jumps in time split segments)"
            )
        seg = {"index": j, "first_line": int(lines[a]), "last_line": int(lines[b - 1]),
               "reason": reason, "break_s": None if a == 0 else float(dt[a - 1])}
        out.append(_finish(src, a, b, bool(resample), bound, metadata, segment=seg))
    return out


def _with_meta(rec: MotionRecord, metadata: MotionMetadata | Mapping[str, Any]) -> MotionRecord:
    if isinstance(metadata, MotionMetadata):
        return rec.with_metadata(**{f: getattr(metadata, f) for f in metadata.__dataclass_fields__})
    if not isinstance(metadata, Mapping):
        raise ValueError(f"metadata must be a mapping or MotionMetadata, got {metadata!r}")
    names = set(MotionMetadata.__dataclass_fields__)
    changes = {k: v for k, v in metadata.items() if k in names and k != "extra"}
    extra = dict(rec.metadata.extra)
    extra.update(metadata.get("extra", {}) or {})
    extra.update({k: v for k, v in metadata.items() if k not in names})
    return rec.with_metadata(**changes, extra=extra)


def default_hakusan_path() -> Path:
    """Where the HAKUSAN file is expected: ``$DECK_LANDING_SHARED_DATA/hakusan/hakusan.csv``
    if that variable is set, else ``../shared/data/hakusan/hakusan.csv`` next to the repository
    (the checkout this package is imported from). The file may not exist."""
    shared = os.environ.get("DECK_LANDING_SHARED_DATA")
    root = Path(shared) if shared else Path(__file__).resolve().parents[3] / "shared" / "data"
    return root / "hakusan" / "hakusan.csv"


def load_hakusan(path: str | os.PathLike, **kw: Any) -> MotionRecord:
    """Load the HAKUSAN navigation data (roll and pitch, degrees, 1 Hz, no time column).

    The file is ``../shared/data/hakusan/hakusan.csv`` relative to the repository; this is
    ``load_motion(path, columns=HAKUSAN_COLUMNS, units="deg", fs=1.0)`` with a source label.
    """
    meta = {"source": "hakusan", "extra": {"description": "HAKUSAN ship navigation data, 1 Hz"}}
    meta.update(kw.pop("metadata", None) or {})
    return load_motion(path, columns=HAKUSAN_COLUMNS, units="deg", fs=1.0, metadata=meta, **kw)
