"""The project's own motion file formats (:mod:`deck_env.motion.io`): the CSV's first lines and
the JSON header both formats carry, the metadata read back from it field by field, atomic
writes, and the NPZ reader (member by member, every ``.npy`` header checked before its data,
without pickle)."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import tokenize
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from deck_env.motion._validation import _check_finite, _rebuild, _time_grid
from deck_env.motion.record import DOFS, QUANTITIES, MotionMetadata, MotionRecord
from predictor._lib.atomic_io import atomic_path

FORMAT_NAME = "deck-landing-motion"
FORMAT_VERSION = 1
_CSV_MAGIC = "# deck-landing motion record"

#: The most float64 elements (2**28: 2 GiB) loading an NPZ may hold at once; a file whose
#: ``.npy`` headers imply more is refused before anything is decompressed. The count is the
#: load's peak, not the file's size (:func:`_npz_peak_elements`): with ``n`` samples, each array
#: as read (converted to float64), the record's own copies of time and of every quantity of its
#: DOFs (``1 + 3 * dofs`` arrays, the velocities and accelerations it derives included) and
#: :data:`_NPZ_TEMPORARY_ARRAYS` arrays of temporaries. A full six-DOF record as
#: :func:`save_motion` writes it (19 arrays) may have up to 2**28 // 42 = 6.39 million samples
#: (89 hours at 20 Hz); time and one DOF's displacement, up to 2**28 // 10 = 26.8 million. Peak
#: memory is then at most about 2 GiB (plus the metadata string, at most
#: :data:`MAX_METADATA_CHARS` characters, and the interpreter); measured by
#: ``tests/deck_env/motion/test_project_format.py``.
MAX_NPZ_ELEMENTS = 2**28
#: Arrays of ``n`` float64 the load holds beside the arrays and the record at its peak: a member
#: before its float64 conversion, the time checks' differences, a derivative's intermediate.
_NPZ_TEMPORARY_ARRAYS = 4
#: Longest metadata JSON string accepted from an NPZ (characters).
MAX_METADATA_CHARS = 2**20

_KINDS: dict[str, tuple[str, Any]] = {  # a metadata field's kind -> (its words, its test)
    "str": ("a string", lambda v: isinstance(v, str)),
    "int": ("an integer", lambda v: isinstance(v, int) and not isinstance(v, bool)),
    "number": ("a finite number", lambda v: isinstance(v, (int, float))
               and not isinstance(v, bool) and math.isfinite(v)),
    "str map": ("an object of strings", lambda v: isinstance(v, dict) and all(
        isinstance(a, str) and isinstance(b, str) for a, b in v.items())),
    "map": ("an object", lambda v: isinstance(v, dict)),
}
#: What :func:`_npz_header` and :func:`_npz_read` report as an unreadable member.
_NPZ_ERRORS = (ValueError, zipfile.BadZipFile, EOFError, zlib.error, OSError,
               NotImplementedError, RuntimeError)
#: What numpy's ``.npy`` header parser raises on a malformed header besides ``ValueError``
#: (``ast.literal_eval`` and the ``tokenize`` pass for old headers).
_NPY_HEADER_ERRORS = (SyntaxError, tokenize.TokenError, RecursionError, TypeError)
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
        words, test = _KINDS[kind]
        if not test(v):
            raise ValueError(
                f"{path}: malformed metadata: field {name!r} must be {words}"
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
    except _NPY_HEADER_ERRORS as exc:
        raise _npz_header_error(path, info, exc) from None
    except _NPZ_ERRORS as exc:
        raise _npz_error(path, f"member {info.filename!r} is not a readable .npy array "
                               f"({exc})") from None
    if any(d < 0 for d in shape):
        raise _npz_error(path, f"member {info.filename!r} declares a negative dimension "
                               f"(shape {shape})")
    return shape, dtype, offset


def _npz_header_error(path: Path, info: zipfile.ZipInfo, exc: BaseException) -> ValueError:
    return _npz_error(path, f"member {info.filename!r} has a malformed .npy header "
                            f"({type(exc).__name__}: {exc})")


def _npz_peak_elements(n: int, arrays: int, dofs: int) -> int:
    """The most float64 elements a load of ``arrays`` members of ``n`` samples (time included)
    holding ``dofs`` DOFs keeps at once (:data:`MAX_NPZ_ELEMENTS`): the members as read, the
    record's ``1 + 3 * dofs`` arrays (copies and derivatives) and the temporaries."""
    return n * (arrays + 1 + 3 * dofs + _NPZ_TEMPORARY_ARRAYS)


def _npz_read(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path) -> np.ndarray:
    try:
        with zf.open(info) as fh:
            a = np.lib.format.read_array(fh, allow_pickle=False)
            fh.read()  # drain: the CRC is checked at the end of the member
    except _NPY_HEADER_ERRORS as exc:
        raise _npz_header_error(path, info, exc) from None
    except _NPZ_ERRORS as exc:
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
        if n is not None:
            arrays_n = len(members) - 1  # time and the quantities
            dofs = sum(1 for k in members if k.endswith("_displacement"))
            peak = _npz_peak_elements(n, arrays_n, dofs)
            if peak > MAX_NPZ_ELEMENTS:
                raise _npz_error(
                    path, f"loading it would hold up to {peak} float64 elements at once ("
                    f"{arrays_n} arrays of {n} samples as read, the record's {1 + 3 * dofs} "
                    f"arrays for time and {dofs} DOF(s), {_NPZ_TEMPORARY_ARRAYS} of "
                    f"temporaries), more than MAX_NPZ_ELEMENTS = {MAX_NPZ_ELEMENTS} "
                    f"({MAX_NPZ_ELEMENTS * 8 / 2**30:g} GiB); refused before loading"
                )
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
