"""Delimited text files as tables of numbers (:mod:`deck_env.motion.io`): refusing what is not
UTF-8 text, sniffing the delimiter, telling a header line from data, spotting the project's own
CSV header, and recognising project-style and bare-DOF column names; every error names the file
and its 1-based line."""

from __future__ import annotations

import codecs
import csv
import re
from array import array
from pathlib import Path
from typing import Any

import numpy as np

from deck_env.motion._project_format import _CSV_MAGIC, _parse_header_json
from deck_env.motion.record import DOFS, QUANTITIES

_OWN_HEADER = re.compile(r"^\s*([A-Za-z]+)_([A-Za-z]+)\s*\[([^\]]*)\]\s*$")
_TIME_NAMES = ("time", "t", "time_s", "t_s", "time[s]")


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
