"""Reading and writing motion records: the project's CSV and NPZ formats, and other people's files.

**Convention** (:mod:`deck_env.motion.record`, the seed paper's Section II): x forward (bow), y to
port, z up, about the ship's centre of gravity; roll, pitch and yaw are positive by the
right-hand rule about x, y and z, so positive roll raises the port side (starboard down),
positive pitch puts the bow down and positive yaw turns the bow to port. Units in a record: m,
m/s, m/s^2 for surge, sway and heave; deg, deg/s, deg/s^2 for roll, pitch and yaw; time in s. A
file in another axis convention loads with ``frame=`` (below).

Project formats (written by :func:`save_motion`, read back by :func:`load_motion` with no other
arguments):

- **CSV**: a first line ``# deck-landing motion record``, a second line ``# {json}`` holding the
  format version, the metadata and which quantities were derived, then a header row
  ``time[s],surge_displacement[m],surge_velocity[m/s],...,yaw_acceleration[deg/s^2]`` and one row
  per sample. Numbers are written with ``%.17g``, which round-trips float64 exactly.
- **NPZ**: arrays ``time`` and ``<dof>_<quantity>`` plus ``metadata``, a one-element string array
  holding the same JSON. Read member by member with :mod:`numpy.lib.format` and
  ``allow_pickle=False``; every member's ``.npy`` header (shape, dtype) is checked before any data
  is decompressed (real numbers only, no objects, and a load whose peak would hold more than
  :data:`MAX_NPZ_ELEMENTS` float64 elements is refused: the arrays, the record's copies and
  what it derives counted; see :data:`MAX_NPZ_ELEMENTS`). Exact round trip.

Both writes are atomic: a temporary file in the target directory, then :func:`os.replace`; a
failure removes the temporary file and leaves any existing target untouched.

Other people's delimited text files (UTF-8 or ASCII):

- **Columns**: a ``columns`` map names which file column is time and which are which DOF and
  quantity, by header name or 0-based index, e.g. ``{"time": "t_s", "roll": "Rolling",
  "pitch.velocity": "PitchRate"}`` or ``{"time": 0, "heave": 2}`` (a bare DOF name means its
  displacement; one file column feeds one key). Without ``columns``, headers named like the
  project's (``heave_displacement[ft]``) or bare DOF names (``heave``, ``Roll``) and
  ``time``/``t`` are recognised, as are a DOF and a quantity word (``roll_velocity``, ``Pitch
  rate``, ``heave acceleration``; ``rate`` means velocity), case and spaces as they come. A header
  may end in its unit: ``Heave [m]``, ``Time (s)``, ``pitch rate (deg/s)``, ``heave_m``,
  ``roll_rad``, ``roll_rate_deg_s``; the values are converted from it (with or without a column
  map). A bracketed text that is no unit the loader knows for the column is an error unless
  ``units`` gives that column's unit. Two columns meaning the same key are an error. Without a
  column map, the columns recognised as neither time nor a DOF are listed in one
  :class:`MotionFileWarning` (and in ``metadata.extra["ignored_columns"]``, as are the columns a
  column map leaves out). The HAKUSAN file needs :data:`HAKUSAN_COLUMNS` with ``fs=1.0`` (or just
  :func:`load_hakusan`).
- **Header**: ``skip_rows`` lines at the top are ignored whatever they hold; then blank lines and
  ``#`` comment lines are skipped; with ``header="auto"`` (default) the first remaining line is
  the column names unless every field of it is a number, in which case it is data. A line of
  numbers but for odd tokens (a missing value ``""``, ``NA``, ``-``; a field that starts like a
  number but is none: ``1.5`` after a Unicode minus (U+2212), ``1 000``, ``0x0``, ``0.0 s``; a
  unit word alone) is data with a bad field, never a header (a row silently lost): an error
  naming its line, the column and the field. ``header=True`` insists (a numeric line is then
  an error), ``header=None`` says there is no header.
  ``names=[...]`` names every column (replacing a header line if there is one). A header whose
  field count differs from the data's is an error suggesting ``skip_rows`` and ``header=None``.
- **Delimiter and decimal separator**: sniffed from the first data line (``,`` ``;`` tab ``|``,
  else whitespace), or ``delimiter=``: one character, or ``"whitespace"`` for any run of spaces
  and tabs (a file mixing them; sniffing would take the tab). ``decimal="auto"`` (default)
  reads a decimal comma where the fields are delimited by ``;``, tab, ``|`` or whitespace and
  numbers look like ``-?digits,digits`` (``1,25;0,37``, ``1,25 0,37``); where the first data
  line has neither ``,`` nor ``.``, the first data line that has one decides. A data line using
  the other separator is then an error naming it (no ``.`` thousands separators either); an
  error on a comma-delimited line that reads as decimal-comma numbers says so. A first data line
  ``digits,digits`` (``0,5``) is two numbers if the header has a ``,`` or the column map or
  ``names`` needs two columns, else an error asking for ``decimal="."`` (``,`` delimits) or
  ``decimal=","``. ``decimal="."`` or ``","`` says it outright (``","`` never with
  ``delimiter=","``). Recorded as ``metadata.extra["decimal"]`` when ``,``.
- **Units**: ``units`` (``m``/``ft`` for lengths, ``deg``/``rad`` for angles, ``s``/``ms`` for
  time; one string for everything, or a mapping keyed by column-map key or by kind ``"length"`` /
  ``"angle"`` / ``"time"``; derivative units like ``ft/s`` are accepted where they match the
  quantity), and ``fs`` [Hz] when the file has no time column. A unit in a column's header and a
  ``units`` entry (or string) covering that column must agree, else an error naming the column
  and both units. ``metadata.extra["unit_sources"]`` says where each column's unit came from
  (``"units"``, ``"header"``, ``"assumed"``: m, deg, s).
- **Unit doubts** (:class:`MotionFileWarning`, also in ``metadata.extra["unit_warnings"]``): an
  angle column read as degrees only by assumption whose name says radians (``RollRad``); all angle
  columns read as degrees by assumption with whole-record peaks below :data:`RADIAN_LIKE_PEAK`
  over at least :data:`RADIAN_CHECK_MIN_S` seconds. That one can fire on a real record in degrees
  from calm water: nothing in the numbers tells radians from calm degrees, so it says "could be"
  and stops once the unit is given (``units="deg"``). And a rate column about 57.3 (or 3.28)
  times, or that many times smaller than, the derivative of its displacement (radians mixed with
  degrees, feet with metres).
- **Frame**: ``frame="project"`` (default) takes the file to be in the convention above.
  ``frame="ned"`` (alias ``"frd"``) reads the marine body frame x forward, y starboard, z down
  (SNAME, Fossen): sway, heave, pitch and yaw change sign, surge and roll do not. Derivation: that
  frame is the project's turned 180 deg about x, ``C = diag(1, -1, -1)``, a proper rotation, so
  positions map as ``p' = C p`` (y and z flip) and angular velocities too, ``w' = C w`` (rates
  about y and z flip). For Euler angles (z-y-x: yaw, pitch, roll) ``R' = C R C^T`` and
  ``C Rx(a) C^T = Rx(a)``, ``C Ry(a) C^T = Ry(-a)``, ``C Rz(a) C^T = Rz(-a)``: roll is kept,
  pitch and yaw flip, exactly, at any angle. Check: positive pitch there is bow up, positive yaw
  bow to starboard, positive roll starboard down. Any other convention: a mapping of per-DOF signs,
  ``frame={"heave": -1}`` (heave positive down), DOFs left out keep their sign. For a
  right-handed frame that is the project's turned 180 deg about one axis, the translations along
  the other two axes and the rotations about them flip (``"ned"``: about x, so sway, heave, pitch
  and yaw); a left-handed frame needs its own rotation signs. Velocities and accelerations (read
  or derived) flip with their displacement. ``metadata.extra["frame"]`` records the name and the
  six signs.
- **Time**: times uniform to :data:`~deck_env.motion.record.UNIFORM_RTOL` are kept as written.
  Otherwise the nominal rate is inferred (the mean interval with gaps left out,
  rounded to a "nice" rate within :data:`RATE_MATCH_RTOL`); timestamps within
  :data:`TIME_JITTER_FRACTION` of the step from that grid are snapped to it (values untouched).
  Anything else is irregular: an error, or with ``resample=True`` linear interpolation onto the
  nominal grid (``t0 + k * step`` up to the last time; each value from the two samples either
  side), refusing any interval longer than ``max_gap_s`` (default :data:`MAX_GAP_PERIODS`
  steps): nothing is silently bridged. What was inferred is in ``metadata.extra["time_grid"]``
  (and logged at INFO).
  :func:`load_motion_segments` returns one record per stretch between gaps and time restarts.

Every error is a ``ValueError`` naming the file, the problem and, for text files, its 1-based
file line (comment, blank, skipped and header lines count). :func:`check_loader_options` checks
the options that need no file (``columns``, ``units``, ``frame``, ``decimal``, ``delimiter``,
``header``, ``skip_rows``, ``resample``, ``max_gap_s``; the CLI's flags use it).
"""

from __future__ import annotations

import dataclasses
import inspect
import itertools
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from deck_env.motion._project_format import (
    _CSV_MAGIC,
    FORMAT_NAME,
    MAX_METADATA_CHARS,
    MAX_NPZ_ELEMENTS,
    _atomic_open,
    _derived_from_info,
    _format_of,
    _header_json,
    _load_npz,
    _metadata_from_info,
)
from deck_env.motion._project_format import FORMAT_VERSION as FORMAT_VERSION
from deck_env.motion._text_table import (
    WHITESPACE,
    _auto_columns,
    _column_unit,
    _read_table,
    _says_radians,
)
from deck_env.motion._units import (
    _check_units_arg,
    _column_name,
    _norm_key,
    _parse_unit,
    _resolve_units,
)
from deck_env.motion._validation import (
    MAX_GAP_PERIODS,
    RADIAN_CHECK_MIN_S,
    RADIAN_LIKE_PEAK,
    RATE_MATCH_RTOL,
    TIME_JITTER_FRACTION,
    _check_finite,
    _gap_bound,
    _nominal_step,
    _rebuild,
    _repeated_time,
    _time_grid,
    _unit_doubts,
    _where,
)
from deck_env.motion.record import DOFS, QUANTITIES, MotionMetadata, MotionRecord
from predictor.base import check_fs, check_positive

__all__ = [
    "DECIMALS",
    "FORMAT_NAME",
    "FRAMES",
    "HAKUSAN_COLUMNS",
    "MAX_GAP_PERIODS",
    "MAX_METADATA_CHARS",
    "MAX_NPZ_ELEMENTS",
    "RADIAN_CHECK_MIN_S",
    "RADIAN_LIKE_PEAK",
    "RATE_MATCH_RTOL",
    "TIME_JITTER_FRACTION",
    "MotionFileWarning",
    "check_loader_options",
    "default_hakusan_path",
    "load_hakusan",
    "load_motion",
    "load_motion_segments",
    "save_motion",
]

#: Column map for ``../shared/data/hakusan/hakusan.csv`` (1 Hz, no time column, degrees by their
#: size per its README). ``YawRate`` is a rate without a yaw angle, so it is not loaded.
HAKUSAN_COLUMNS: Mapping[str, str] = {"roll": "Rolling", "pitch": "Pitching"}

#: Named axis conventions for ``frame=``: the sign each DOF of such a file is multiplied by to
#: reach the project's convention (module docstring: ``"ned"`` is x forward, y starboard, z down,
#: the project's frame turned 180 deg about x). ``"frd"`` is an alias of ``"ned"``.
FRAMES: Mapping[str, Mapping[str, int]] = MappingProxyType({
    "project": MappingProxyType({d: 1 for d in DOFS}),
    "ned": MappingProxyType({"surge": 1, "sway": -1, "heave": -1, "roll": 1, "pitch": -1,
                             "yaw": -1}),
})
_FRAME_ALIASES = {"frd": "ned"}

#: Values of ``decimal=``: ``"auto"`` (sniffed from the data lines), ``"."`` or ``","``.
DECIMALS: tuple[str, ...] = ("auto", ".", ",")

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


class MotionFileWarning(UserWarning):
    """A motion file loaded, but something in it may be misread: columns left out, or units
    that look wrong (the module docstring lists the rules)."""


def _warn(message: str) -> None:
    """Warn with the caller of the loader (the first frame outside this package) as the place."""
    here = inspect.currentframe()
    frame = None if here is None else here.f_back
    level = 2
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(
            _PACKAGE_DIR + os.sep):
        frame = frame.f_back
        level += 1
    warnings.warn(message, MotionFileWarning, stacklevel=level)


def _frame_signs(frame: Any) -> tuple[str, dict[str, int]]:
    """``(name, sign per DOF)`` of a ``frame`` argument (see :data:`FRAMES`)."""
    if isinstance(frame, str):
        name = _FRAME_ALIASES.get(frame.strip().lower(), frame.strip().lower())
        if name not in FRAMES:
            raise ValueError(
                f"unknown frame {frame!r}: use {sorted(FRAMES)} ('frd' = 'ned') or a mapping "
                "of DOF -> +1/-1, e.g. frame={'heave': -1}"
            )
        return name, dict(FRAMES[name])
    if not isinstance(frame, Mapping):
        raise ValueError(f"frame must be a name {sorted(FRAMES)} or a mapping of DOF -> +1/-1, "
                         f"got {type(frame).__name__}")
    signs = {d: 1 for d in DOFS}
    seen: set[str] = set()
    for key, sign in frame.items():
        dof = key.strip().lower() if isinstance(key, str) else None
        if dof not in DOFS:
            raise ValueError(
                f"frame: {key!r} is not a DOF {DOFS}; signs are per DOF (its velocity and "
                "acceleration flip with it)"
            )
        if dof in seen:
            raise ValueError(f"frame: the sign for {dof!r} is given twice")
        seen.add(dof)
        if (isinstance(sign, (bool, np.bool_)) or not isinstance(sign, (int, float, np.number))
                or sign not in (1, -1)):
            raise ValueError(f"frame: the sign for {key!r} must be +1 or -1, got {sign!r}")
        signs[dof] = int(sign)
    return "custom", signs


def check_loader_options(*, columns: Any = None, units: Any = None, frame: Any = "project",
                         decimal: Any = "auto", delimiter: Any = None, header: Any = "auto",
                         skip_rows: Any = 0, resample: Any = False,
                         max_gap_s: Any = None) -> None:
    """Check the arguments of :func:`load_motion` that need no file; a ``ValueError`` names the
    bad entry.

    ``columns`` keys must be ``"time"``, a DOF or ``"dof.quantity"`` (once each) and its values
    column names or non-negative 0-based indices; ``units`` as :func:`load_motion` takes them;
    ``frame`` a name in :data:`FRAMES` or a DOF -> +1/-1 mapping; ``decimal`` in
    :data:`DECIMALS`; ``delimiter`` ``None`` (sniffed), ``"whitespace"`` (any run of spaces
    and tabs) or one character, not ``","`` with ``decimal=","``; ``header`` ``"auto"``,
    ``True`` or ``None``; ``skip_rows`` a non-negative integer; ``resample`` a bool;
    ``max_gap_s`` ``None`` or a positive number of seconds.
    """
    if columns is not None:
        if not isinstance(columns, Mapping):
            raise ValueError(f"columns must be a mapping, got {type(columns).__name__}")
        seen: set[str] = set()
        for key, col in columns.items():
            k = _norm_key(key)
            if k in seen:
                raise ValueError(f"column-map key {key!r} given twice")
            seen.add(k)
            if isinstance(col, (bool, np.bool_)) or not isinstance(col, (str, int, np.integer)):
                raise ValueError(f"column for {key!r} must be a column name or a 0-based index, "
                                 f"got {col!r}")
            if not isinstance(col, str) and col < 0:
                raise ValueError(f"column index for {key!r} must be 0 or more, got {col}")
    _check_units_arg(units)
    _frame_signs(frame)
    if not isinstance(decimal, str) or decimal not in DECIMALS:
        raise ValueError(f"decimal must be one of {DECIMALS}, got {decimal!r}")
    if delimiter is not None and not (isinstance(delimiter, str) and (
            len(delimiter) == 1 or delimiter == WHITESPACE)):
        raise ValueError(f"delimiter must be one character, {WHITESPACE!r} (any run of spaces "
                         f"and tabs) or None (sniffed), got {delimiter!r}")
    if delimiter in ('"', "\n", "\r"):
        raise ValueError(f"delimiter {delimiter!r} cannot delimit fields (a quote or a line end)")
    if delimiter == "," and decimal == ",":
        raise ValueError("delimiter=',' and decimal=',' cannot both hold: a comma either "
                         "delimits fields or separates decimals")
    if not (header is True or header is False or header is None
            or (isinstance(header, str) and header == "auto")):
        raise ValueError(f"header must be 'auto', True or None (no header line), got {header!r}")
    if not isinstance(skip_rows, (int, np.integer)) or isinstance(skip_rows, bool) or skip_rows < 0:
        raise ValueError(f"skip_rows must be a non-negative integer (lines), got {skip_rows!r}")
    if max_gap_s is not None:
        check_positive("max_gap_s", max_gap_s, "number of seconds")
    if not isinstance(resample, (bool, np.bool_)):
        raise ValueError(f"resample must be True or False, got {resample!r}")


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


def _check_options(header: Any, skip_rows: Any, names: Any, max_gap_s: Any,
                   resample: Any, columns: Any, units: Any, frame: Any, decimal: Any,
                   delimiter: Any) -> list[str] | None:
    check_loader_options(columns=columns, units=units, frame=frame, decimal=decimal,
                         delimiter=delimiter, header=header, skip_rows=skip_rows,
                         resample=resample, max_gap_s=max_gap_s)
    if names is not None:
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise ValueError(f"names must be a list of column-name strings, got {names!r}")
        names = [n.strip() for n in names]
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


def _min_columns(columns: Any) -> int:
    """How many columns a column map's 0-based indices need (0 for names only)."""
    if not isinstance(columns, Mapping):
        return 0
    idx = [int(c) for c in columns.values()
           if isinstance(c, (int, np.integer)) and not isinstance(c, (bool, np.bool_))]
    return max(idx) + 1 if idx else 0


def _read_source(path: Path, columns, units, fs, delimiter, header, skip_rows,
                 names, decimal="auto", frame="project") -> _Source:
    tab = _read_table(path, delimiter, header, int(skip_rows), names, decimal,
                      _min_columns(columns))
    own = tab.own
    if own is not None and (names is not None or not (header is True or header == "auto")):
        raise ValueError(f"{path}: is a {FORMAT_NAME} file; load it without names or header")
    frame_name, signs = _frame_signs(frame)
    if own is not None and any(v != 1 for v in signs.values()):
        raise ValueError(f"{path}: is a {FORMAT_NAME} file, in the project's frame already; do "
                         "not pass frame")
    auto = columns is None
    if columns is None:
        if tab.names is None:
            first = f"line {int(tab.lines[0])}" if tab.lines.size else "the first line"
            raise ValueError(
                f"{path}: no motion columns recognised: the file has no header ({first} is "
                "numeric data); pass a column map with 0-based column indices, e.g. "
                "columns={'time': 0, 'heave': 1}, or names=[...] naming every column"
            )
        columns, _ = _auto_columns(tab.names, path)
        orphans = [k for k in columns if "." in k and k.split(".")[0] not in columns]
        for k in orphans:  # a rate without its displacement: left out, named in the warning
            del columns[k]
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
    labels = {k: tab.labels[c] for k, c in cmap.items()}
    header_units: dict[str, str] = {}
    unknown: dict[str, str] = {}
    if tab.names is not None:
        for k, c in cmap.items():
            unit, bad = _column_unit(tab.names[c], k)
            if unit is not None:
                header_units[k] = unit
            elif bad is not None:
                unknown[k] = bad
    try:
        factors, sources = _resolve_units(keys, units, header_units, labels)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    for k, bad in unknown.items():
        if sources[k] == "assumed":
            try:
                _parse_unit(bad, k)
            except ValueError as exc:
                raise ValueError(
                    f"{path}: column {labels[k]!r} ({k}): its header ends in ({bad}), and {exc}; "
                    f"if that is no unit, give the column's unit with units={{{k!r}: ...}}"
                ) from None
    unused = [tab.labels[c] for c in range(ncols) if c not in owner]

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
        if k != "time" and signs[k.split(".")[0]] == -1:
            v = -v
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
        try:
            fs = check_fs(fs)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        t = np.arange(n, dtype=np.float64) / fs
        extra["time_from_fs"] = fs
    if own is None:
        radian_names = {k for k in series if _says_radians(labels[k])}
        doubts = _unit_doubts(t, series, labels, sources, radian_names)
        extra.update({
            "path": str(path),
            "columns": {k: (tab.names[c] if tab.names is not None else c)
                        for k, c in cmap.items()},
            "unit_factors": factors,
            "unit_sources": sources,
            "header_line": tab.header_line,
            "frame": {"name": frame_name, "signs": signs},
        })
        if header_units:
            extra["header_units"] = header_units
        if tab.decimal == ",":
            extra["decimal"] = ","
        if unused:
            extra["ignored_columns"] = unused
        if doubts:
            extra["unit_warnings"] = doubts
        if skip_rows:
            extra["skip_rows"] = int(skip_rows)
        if auto and unused:
            where = ("names=" if names is not None else f"the header (line {tab.header_line})")
            rates = [tab.names[c] for c in range(ncols) if c not in owner
                     and _auto_columns([tab.names[c]])[0]]
            other = [u for u in unused if u not in rates]
            what = []
            if other:
                what.append(f"recognised as neither time nor a motion DOF: {other}")
            if rates:
                what.append(f"rates or accelerations without their DOF's displacement column "
                            f"(a record needs it): {rates}")
            _warn(
                f"{path}: {len(unused)} column(s) of {where} not loaded, {'; '.join(what)}; to "
                "load one, pass a column map naming every column to load, e.g. "
                f"columns={{'time': ..., 'roll': {unused[-1]!r}}}"
            )
        for message in doubts:
            _warn(f"{path}: {message}")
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


def _npz_options(path: Path, columns, units, fs, header, skip_rows, names, decimal="auto",
                 frame="project", delimiter=None) -> None:
    if columns is not None or units is not None or fs is not None:
        raise ValueError(f"{path}: NPZ files are the project's own format; no column map")
    if any(v != 1 for v in _frame_signs(frame)[1].values()):
        raise ValueError(f"{path}: NPZ files are the project's own format, in the project's "
                         "frame already; do not pass frame")
    if decimal != "auto" or delimiter is not None:
        raise ValueError(f"{path}: NPZ files are the project's own format; decimal and "
                         "delimiter are for text files")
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
    decimal: str = "auto",
    frame: str | Mapping[str, int] = "project",
) -> MotionRecord:
    """Read a motion record from ``path`` (see the module docstring for the formats and rules).

    ``columns`` maps ``"time"`` / DOF / ``"dof.quantity"`` to file column names or 0-based
    indices; ``units`` converts to m and deg; ``fs`` [Hz] gives the sample rate of a file with no
    time column; ``delimiter`` overrides the one sniffed from the first data line (``,`` ``;``
    tab ``|``, else whitespace): one character, or ``"whitespace"`` (any run of spaces and
    tabs). ``skip_rows`` lines at the top are ignored whatever they hold;
    ``header='auto'`` takes the first remaining non-comment line as column names unless it is all
    numbers (then it is data), ``header=True`` insists on a header, ``header=None`` says there is
    none (use indices, or ``names=[...]`` to name every column; ``names`` also replaces a header).
    Timestamps within :data:`TIME_JITTER_FRACTION` of a uniform grid are snapped to it;
    ``resample=True`` interpolates other irregular times onto a uniform grid at the nominal rate,
    refusing gaps longer than ``max_gap_s`` (default :data:`MAX_GAP_PERIODS` steps); both note
    what they inferred in ``metadata.extra["time_grid"]``. ``decimal`` is ``"auto"`` (a decimal
    comma is sniffed from the data lines), ``"."`` or ``","``. ``frame`` is the file's axis
    convention: ``"project"`` (x forward, y port, z up; positive pitch bow down), ``"ned"`` (x
    forward, y starboard, z down: sway, heave, pitch and yaw flip) or a mapping of per-DOF signs
    like ``{"heave": -1}``; velocities and accelerations flip with their displacement, and
    ``metadata.extra["frame"]`` records it. Header units (``Heave [m]``, ``roll_rad``) convert
    the values; a ``units`` entry contradicting one is an error. Columns left out and units that
    look wrong give a :class:`MotionFileWarning`. ``metadata`` fields override what is read.
    Raises ``FileNotFoundError``, or ``ValueError`` naming the file, the problem and its 1-based
    file line (or the bad argument).
    """
    path = _open_path(path)
    names = _check_options(header, skip_rows, names, max_gap_s, resample, columns, units, frame,
                           decimal, delimiter)
    if path.suffix.lower() == ".npz":
        _npz_options(path, columns, units, fs, header, skip_rows, names, decimal, frame,
                     delimiter)
        rec = _load_npz(path)
        return rec if metadata is None else _with_meta(rec, metadata)
    src = _read_source(path, columns, units, fs, delimiter, header, skip_rows, names, decimal,
                       frame)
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
    decimal: str = "auto",
    frame: str | Mapping[str, int] = "project",
) -> list[MotionRecord]:
    """Like :func:`load_motion`, but one record per stretch of the file without a break.

    A new segment starts wherever time jumps backwards (runs concatenated one after another,
    ``reason`` ``"time restart"``) or an interval exceeds ``max_gap_s`` (default
    :data:`MAX_GAP_PERIODS` nominal steps; ``reason`` ``"gap"``). Each segment is checked like a
    whole file (snapped, resampled with ``resample=True``, or refused if irregular) and notes
    ``metadata.extra["segment"]``: its ``index``, ``first_line`` / ``last_line`` in the file,
    ``reason`` and ``break_s`` (the interval before it). A repeated time, or a segment of a single
    sample, is an error naming its line; nothing is dropped. ``decimal`` and ``frame`` as for
    :func:`load_motion`; the unit warnings look at the whole file once.
    """
    path = _open_path(path)
    names = _check_options(header, skip_rows, names, max_gap_s, resample, columns, units, frame,
                           decimal, delimiter)
    if path.suffix.lower() == ".npz":
        _npz_options(path, columns, units, fs, header, skip_rows, names, decimal, frame,
                     delimiter)
        return [load_motion(path, metadata=metadata)]
    src = _read_source(path, columns, units, fs, delimiter, header, skip_rows, names, decimal,
                       frame)
    t, lines = src.t, src.lines
    n = t.shape[0]
    dt = np.diff(t)
    rep = np.flatnonzero(dt == 0)
    if rep.size:
        raise _repeated_time(path, t, lines, int(rep[0]) + 1)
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
