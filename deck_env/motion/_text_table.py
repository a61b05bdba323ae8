"""Delimited text files as tables of numbers (:mod:`deck_env.motion.io`): refusing what is not
UTF-8 text, sniffing the delimiter and the decimal separator, telling a header line from data,
spotting the project's own CSV header, and recognising column names (``heave``, ``Roll rate``,
``pitch_displacement[deg]``) with the unit they carry (``Heave [m]``, ``Time (s)``,
``roll_rad``); every error names the file and its 1-based line."""

from __future__ import annotations

import codecs
import contextlib
import csv
import re
from array import array
from pathlib import Path
from typing import Any

import numpy as np

from deck_env.motion._project_format import _CSV_MAGIC, _parse_header_json
from deck_env.motion._units import _parse_unit
from deck_env.motion.record import DOFS

#: A header's unit in brackets or parentheses at its end: ``Heave [m]``, ``pitch rate (deg/s)``.
_UNIT_BRACKET = re.compile(r"^(?P<name>.*?)\s*(?:\[(?P<b>[^\[\]]*)\]|\((?P<p>[^()]*)\))$")
_UNIT_WORD = (r"(?:m|metres?|meters?|ft|feet|foot|deg|degs|degrees?|rad|rads|radians?|s|sec|"
              r"ms)")
#: A unit after the last underscores of a (normalised) name: ``heave_m``, ``roll_rate_deg_s``.
_UNIT_SUFFIX = re.compile(rf"^(?P<name>.+?)_(?P<unit>{_UNIT_WORD}(?:(?:/|_per_|_)s(?:\^?2)?)?)$")
#: The quantity words after a DOF name: ``heave``, ``heave_velocity``, ``roll rate``.
_QUANTITY_WORDS = {"": "displacement", "displacement": "displacement", "disp": "displacement",
                   "velocity": "velocity", "vel": "velocity", "rate": "velocity",
                   "acceleration": "acceleration", "accel": "acceleration",
                   "acc": "acceleration"}
_TIME_WORDS = ("time", "t")
_RADIAN_WORDS = frozenset({"rad", "rads", "radian", "radians"})
#: A number written with a decimal comma: ``1,25``, ``-0,5e-3``.
_DEC_COMMA = re.compile(r"^[-+]?\d+,\d+(?:[eE][-+]?\d+)?$")
_OTHER_DELIMITERS = (";", "\t", "|")
_DELIMITER_WORDS = {",": "','", ";": "';'", "\t": "tab", "|": "'|'", None: "whitespace"}
#: ``delimiter=WHITESPACE``: fields are split at any run of spaces and tabs, never sniffed (a
#: file mixing spaces and tabs; sniffing would take the tab as the delimiter).
WHITESPACE = "whitespace"
#: Spellings of a missing value. In a first line whose other fields are numbers such a field
#: makes the line data with a bad field, never a header (:func:`_odd_first_line`).
_MISSING_WORDS = frozenset({"", "na", "n/a", "#n/a", "n.a.", "null", "none", "nil", "missing",
                            "-", "--", "?", ".", "*"})
#: A field that starts like a number but is none (``1.5`` after a Unicode minus U+2212,
#: ``1 000``, ``0x0``, ``0.0 s``, ``1.5m``): odd in a line of numbers, never a column name there.
_NUMBER_LIKE = re.compile(r"^[-+\u2212\u2013]?\.?\d")
#: A unit word alone, the field after a number in a whitespace-delimited line (``0.0 s 1.2``).
_UNIT_ALONE = re.compile(rf"^{_UNIT_WORD}(?:/s(?:\^?2)?)?$", re.IGNORECASE)


def _sniff_delimiter(line: str) -> str | None:
    for d in (",", ";", "\t", "|"):
        if d in line:
            return d
    return None  # whitespace


def _unquote(s: str) -> str:
    return s.strip().strip('"').strip("'")


def _is_value(s: str, mark: str) -> bool:
    """Whether field ``s`` is a number with decimal separator ``mark``."""
    s = _unquote(s)
    if mark == ",":
        if "." in s:
            return False
        s = s.replace(",", ".")
    try:
        float(s)
    except ValueError:
        return False
    return True


def _comma_fields(fields: list[str]) -> bool:
    """Whether ``fields`` are numbers with a decimal comma, at least one of them with a comma."""
    return (any(_DEC_COMMA.match(_unquote(f)) for f in fields)
            and all(_is_value(f, ",") for f in fields))


def _sniff(line: str, delimiter: str | None, decimal: str) -> tuple[str | None, str | None]:
    """``(delimiter, decimal mark)`` of data line ``line``, given the caller's options.

    ``delimiter`` is ``None`` (sniffed), :data:`WHITESPACE` or one character; the delimiter
    returned is ``None`` for whitespace. The mark is ``"."``, ``","``, ``None``
    (``decimal="auto"``, a delimiter other than ``,`` and no ``,`` or ``.`` on this line: the
    first data line that has one decides) or ``"?"`` (ambiguous: the line is
    ``digits,digits``, two numbers or one with a decimal comma).
    """
    if delimiter == WHITESPACE:  # said outright: None is whitespace from here on
        if decimal in (".", ","):
            return None, decimal
        return None, "," if _comma_fields(line.split()) else ("." if "." in line or "," in line
                                                              else None)
    if decimal == ".":
        return (delimiter if delimiter is not None else _sniff_delimiter(line)), "."
    if decimal == ",":
        if delimiter is None:
            delimiter = next((d for d in _OTHER_DELIMITERS if d in line), None)
        return delimiter, ","
    if delimiter == ",":
        return ",", "."
    if delimiter is not None:
        fields = _split(line, delimiter)
        return delimiter, "," if _comma_fields(fields) else ("." if "." in line or "," in line
                                                            else None)
    if "," not in line:
        d = _sniff_delimiter(line)
        return d, "." if "." in line else None
    other = next((d for d in _OTHER_DELIMITERS if d in line), None)
    comma_delimited = all(_is_value(f, ".") for f in _split(line, ","))
    if other is not None:
        if _comma_fields(_split(line, other)):
            return other, ","
        return (",", ".") if comma_delimited else (other, None)
    if not _comma_fields(line.split()):
        return ",", "."
    return (",", "?") if comma_delimited else (None, ",")


class _Decimal:
    """The decimal separator of a file's data lines, checked line by line.

    ``mark`` is ``"."``, ``","`` or ``None`` (not decided yet: the first data line with a ``,``
    or a ``.`` decides). With ``,`` as the delimiter there is nothing to check. A line using the
    other separator than the file's is an error naming both lines.
    """

    def __init__(self, path: Path, mark: str | None, delimiter: str | None, origin: str):
        self.path = path
        self.mark = mark
        self.delimiter = delimiter
        self.origin = origin  # where the mark was decided ("line 3", "decimal=','")

    def copy(self) -> _Decimal:
        return _Decimal(self.path, self.mark, self.delimiter, self.origin)

    def convert(self, line: str, lineno: int) -> str:
        """``line`` with decimal commas turned into points; ``ValueError`` if it mixes them."""
        if self.delimiter == ",":
            return line
        comma, dot = "," in line, "." in line
        if self.mark is None:
            if comma and dot:
                raise ValueError(
                    f"{self.path}: line {lineno} has both ',' and '.' in its numbers; pass "
                    "decimal=',' or decimal='.' to say which is the decimal separator"
                )
            if comma or dot:
                self.mark, self.origin = ("," if comma else "."), f"line {lineno}"
        if self.mark == ",":
            if dot:
                raise ValueError(
                    f"{self.path}: line {lineno} has a '.' but the file's numbers use a decimal "
                    f"comma ({self.origin}); pass decimal='.' if '.' is the decimal separator "
                    "(thousands separators are not read)"
                )
            return line.replace(",", ".")
        if comma:
            raise ValueError(
                f"{self.path}: line {lineno} has a ',' but the file's numbers use a decimal point "
                f"({self.origin}) and {_DELIMITER_WORDS[self.delimiter]} delimits its fields; "
                "pass decimal=',' if ',' is the decimal separator"
            )
        return line


def _split(line: str, delimiter: str | None) -> list[str]:
    line = line.rstrip("\r\n")
    if delimiter is None:
        return line.split()
    return next(csv.reader([line], delimiter=delimiter))


@contextlib.contextmanager
def _fields_of(path: Path, lineno: int):
    """Turn the ``csv`` module's error splitting file line ``lineno`` into a ``ValueError``."""
    try:
        yield
    except csv.Error as exc:
        limit = csv.field_size_limit()
        what = (f"has a field longer than {limit} characters (csv.field_size_limit)"
                if "field larger than field limit" in str(exc) else
                f"cannot be split into fields ({exc})")
        raise ValueError(
            f"{path}: line {lineno} {what}; a motion file's fields are numbers: check that "
            "line (an unclosed quote?) and the delimiter (delimiter=...)"
        ) from None


def _is_number(s: str) -> bool:
    """Whether field ``s`` is a number (decimal point, or a decimal comma like ``1,25``)."""
    return _is_value(s, ".") or bool(_DEC_COMMA.match(_unquote(s)))


def _odd_hint(raw: str) -> str:
    """Why field ``raw``, which is no number, may look like one: ``""`` or a ``"; ..."`` clause."""
    s = _unquote(raw)
    if s.lower() in _MISSING_WORDS:
        return "; it is a missing value, and the loader fills no gaps: remove or fill that row"
    if "\u2212" in s or "\u2013" in s:
        return "; it has a Unicode minus or dash (U+2212, U+2013): write '-' (ASCII) instead"
    if re.match(r"^[-+]?0[xX][0-9a-fA-F]", s):
        return "; hexadecimal numbers are not read"
    if re.search(r"\d[ \u00a0\u202f'_]\d{3}(?!\d)", s):
        return "; thousands separators (spaces, apostrophes) are not read"
    if re.match(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*[^\d\s.,]", s) \
            or _UNIT_ALONE.match(s):
        return ("; a unit beside the number is not read: give it in the header (e.g. "
                "'time [s]') or with units=")
    return ""


def _decimal_comma_hint(line: str, delimiter: str | None, head: str | None = None) -> str:
    """A sentence for an error on ``line``, split at ``","``: that it reads as numbers with a
    decimal comma (delimited otherwise, with as many fields as ``head`` then has), else ``""``."""
    if delimiter != ",":
        return ""
    try:
        for d in (*_OTHER_DELIMITERS, None):
            fields = _split(line, d)
            if (len(fields) > 1 or d is None) and _comma_fields(fields) and (
                    head is None or len(_split(head, d)) == len(fields)):
                return (f" The line reads as numbers with a decimal comma and "
                        f"{_DELIMITER_WORDS[d]} between them: pass decimal=',' (or leave the "
                        "default decimal='auto').")
        pairs = re.fullmatch(r"[-+]?\d+,\d+(?:,[-+]?\d+,\d+)*", line.strip().replace(" ", ""))
        if head is not None and pairs and len(_split(line, ",")) == 2 * len(_split(head, ",")):
            return (" The line looks like numbers with a decimal comma in a comma-delimited "
                    "file, which cannot be read: re-save the file with ';' between the fields "
                    "(then decimal=',' or the default 'auto').")
    except csv.Error:  # a field too long for another delimiter: no such reading
        pass
    return ""


def _odd_first_line(fields: list[str]) -> int | None:
    """The column of the first bad field if ``fields``, a first line, is data with bad fields.

    The rule: at least one field is a number and every other one is an odd token (a missing
    value like ``""``, ``NA`` or ``-``; something that starts like a number, such as ``1``
    after a Unicode minus (U+2212), ``1 000``, ``0x0`` or ``0.0 s``; a unit word alone). No
    header looks like that (a column name neither starts with a digit nor spells a missing
    value), so such a line is data with a bad field, never a header. ``None`` when the line is
    all numbers or not of that kind.
    """
    odd = [c for c, f in enumerate(fields) if not _is_number(f)]
    if not odd or len(odd) == len(fields):
        return None
    for c in odd:
        s = _unquote(fields[c])
        if not (s.lower() in _MISSING_WORDS or _NUMBER_LIKE.match(s) or _UNIT_ALONE.match(s)):
            return None
    return odd[0]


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

    def __init__(self, names, header_line, data, lines, own, decimal="."):
        self.names: list[str] | None = names  # column names (header or names=), or None
        self.header_line: int | None = header_line
        self.data: np.ndarray = data  # (rows, columns) float64
        self.lines: np.ndarray = lines  # (rows,) 1-based file line of each row
        self.own: dict | None = own
        self.decimal: str = decimal  # the decimal separator the numbers were read with
        ncols = data.shape[1]
        self.labels = list(names) if names is not None else [f"column {c}" for c in range(ncols)]


def _mismatch(path: Path, lineno: int, got: int, want: int, ref: str) -> ValueError:
    return ValueError(
        f"{path}: mismatched lengths: line {lineno} has {got} fields but {ref} has {want}"
    )


def _slow_parse(path: Path, start: int, delimiter: str | None, ncols: int, labels: list[str],
                ref: str, dec: _Decimal) -> tuple[np.ndarray, np.ndarray]:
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
                with _fields_of(path, lineno):
                    fields = _split(dec.convert(line, lineno), delimiter)
                if len(fields) != ncols:
                    raise _mismatch(path, lineno, len(fields), ncols, ref)
                vals = []
                for c, v in enumerate(fields):
                    try:
                        vals.append(float(v))
                    except ValueError:
                        raw = _split(line, delimiter)[c]
                        hint = _odd_hint(raw)
                        if delimiter == "," and _DEC_COMMA.match(_unquote(raw)):
                            hint = ("; a quoted decimal comma in a comma-delimited file is not "
                                    "read: re-save the file with ';' between the fields")
                        raise ValueError(
                            f"{path}: column {labels[c]!r} has a non-numeric or missing value "
                            f"{raw!r} at line {lineno}{hint}"
                            f"{_decimal_comma_hint(line, delimiter) if not hint else ''}"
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
                names: list[str] | None, decimal: str = "auto", min_cols: int = 0) -> _Table:
    """Parse ``path``: skip ``skip_rows`` lines, comments and blanks, a header, then the numbers.

    ``decimal`` is ``"auto"``, ``"."`` or ``","``; ``min_cols`` is how many columns the caller's
    column map needs (it settles a first data line like ``0,5``: two numbers or one).
    """
    _check_text_bytes(path)
    try:
        fh = open(path, encoding="utf-8-sig", newline=None)
    except OSError as exc:
        raise ValueError(f"{path}: cannot be read ({exc})") from None
    with fh:
        try:
            return _parse_text(_Lines(fh, path), path, delimiter, header, skip_rows, names,
                               decimal, min_cols)
        except UnicodeDecodeError:
            raise _encoding_error(path) from None


def _ambiguous(path: Path, line: tuple[int, str], head: tuple[int, str] | None,
               names: list[str] | None, min_cols: int) -> tuple[str | None, str]:
    """Settle a data line ``digits,digits``: ``(",", ".")`` (two columns) or ``(d, ",")``."""
    if head is not None and names is None:
        if "," in head[1]:
            return ",", "."
        return next((d for d in _OTHER_DELIMITERS if d in head[1]), None), ","
    if names is not None:
        return (",", ".") if len(names) > 1 else (None, ",")
    if min_cols > 1:
        return ",", "."
    raise ValueError(
        f"{path}: line {line[0]} ({line[1].strip()!r}) is ambiguous: two numbers with ',' "
        "delimiting them, or one number with a decimal comma; pass decimal='.' (',' delimits "
        "the fields) or decimal=',' (',' is the decimal separator)"
    )


def _parse_text(src: _Lines, path: Path, delimiter: str | None, header: Any, skip_rows: int,
                names: list[str] | None, decimal: str = "auto", min_cols: int = 0) -> _Table:
    src.skip(skip_rows)
    first = src.next_content()
    if first is None:
        raise ValueError(f"{path}: no header row and no data (fewer than two samples)")
    if src.own is not None and decimal == ",":
        raise ValueError(f"{path}: is a deck-landing-motion file (comma-delimited, decimal "
                         "point); do not pass decimal=','")
    with _fields_of(path, first[0]):
        d0, mark0 = _sniff(first[1], delimiter, decimal)
        fields0 = _split(first[1], d0)
    numeric = all(_is_number(f) for f in fields0)
    if header == "auto":
        bad = _odd_first_line(fields0)
        if bad is not None:
            raise ValueError(
                f"{path}: line {first[0]} is data, not a header: its other fields are numbers, "
                f"but column {bad} (0-based) holds {fields0[bad]!r}, which is not a number"
                f"{_odd_hint(fields0[bad])}. If line {first[0]} really is a header, pass "
                "header=True"
            )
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
    if head is None:
        delimiter, mark = d0, mark0
    else:
        with _fields_of(path, data_first[0]):
            delimiter, mark = _sniff(data_first[1], delimiter, decimal)
    if mark == "?":
        delimiter, mark = _ambiguous(path, data_first, head, names, min_cols)
    origin = f"decimal={decimal!r}" if decimal != "auto" else f"line {data_first[0]}"
    dec = _Decimal(path, mark, delimiter, origin)
    with _fields_of(path, data_first[0]):
        ncols = len(_split(dec.copy().convert(data_first[1], data_first[0]), delimiter))
    hnames = None
    if head is not None:
        with _fields_of(path, head[0]):
            hnames = _clean_names(_split(head[1], delimiter))
        if names is None and len(hnames) != ncols:
            comma = _decimal_comma_hint(data_first[1], delimiter, head[1])
            raise ValueError(
                f"{path}: mismatched lengths: line {data_first[0]} has {ncols} fields but the "
                f"header (line {head[0]}) has {len(hnames)}.{comma} If line {head[0]} is free "
                f"text rather than column names, pass skip_rows={head[0]}, header=None and 0-based "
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
    fast = dec.copy()
    body = src.body(data_first, lines)
    if delimiter != ",":
        body = (fast.convert(line, lines[-1]) for line in body)
    try:
        data = np.loadtxt(body, delimiter=delimiter, comments=None,
                          quotechar='"' if delimiter is not None else None, dtype=np.float64,
                          ndmin=2)
        row_lines = np.frombuffer(lines, dtype=np.int64)
        ok = data.shape == (row_lines.shape[0], ncols)
    except UnicodeDecodeError:
        raise
    except ValueError:
        ok = False
    if not ok:  # locate the bad line (or parse what float() accepts and numpy does not)
        fast = dec.copy()  # the slow parse settles the mark again, line by line
        data, row_lines = _slow_parse(path, data_first[0], delimiter, ncols, labels, ref, fast)
    return _Table(hnames, head[0] if head is not None else None, data, row_lines, src.own,
                  decimal=fast.mark or ".")


def _norm_name(name: str) -> str:
    """``" Pitch  Rate "`` -> ``"pitch_rate"``: lower case, runs of spaces ``_ - .`` as ``_``."""
    return re.sub(r"[\s_\-.]+", "_", name.strip().lower()).strip("_")


def _name_key(name: str) -> str | None:
    """The column-map key a column name means (``"Heave"`` -> ``"heave"``, ``"roll rate"`` ->
    ``"roll.velocity"``, ``"t"`` -> ``"time"``), or ``None``."""
    low = _norm_name(name)
    if low in _TIME_WORDS:
        return "time"
    dof, _, q = low.partition("_")
    if dof not in DOFS or q not in _QUANTITY_WORDS:
        return None
    q = _QUANTITY_WORDS[q]
    return dof if q == "displacement" else f"{dof}.{q}"


def _split_unit(name: str) -> tuple[str, str, bool] | None:
    """``(name, unit, bracketed)`` of a header that ends in a unit, else ``None``.

    ``Heave [m]`` and ``Time (s)`` (any text in the brackets; ``bracketed``), or a known unit word
    after an underscore or space: ``heave_m``, ``roll rad``, ``roll_rate_deg_s`` (``deg/s``).
    """
    s = name.strip()
    m = _UNIT_BRACKET.match(s)
    if m and m["name"].strip():
        unit = m["b"] if m["b"] is not None else m["p"]
        return m["name"].strip(), unit.strip(), True
    m = _UNIT_SUFFIX.match(_norm_name(s))
    if m:
        return m["name"], re.sub(r"(?:_per_|_)s", "/s", m["unit"]), False
    return None


def _unit_fits(unit: str, key: str) -> bool:
    try:
        _parse_unit(unit, key)
    except ValueError:
        return False
    return True


def _column_unit(name: str, key: str) -> tuple[str | None, str | None]:
    """``(unit, unknown)`` the header ``name`` gives column-map ``key``.

    ``unit`` is a unit the loader converts for ``key`` (or ``None``); ``unknown`` is bracketed
    text that is not one (``Roll (port up)``: the caller must then give the unit).
    """
    parts = _split_unit(name)
    if parts is None or not parts[1]:
        return None, None
    _, unit, bracketed = parts
    if _unit_fits(unit, key):
        return unit, None
    return None, (unit if bracketed else None)


def _says_radians(name: str) -> bool:
    """Whether a column name has the word rad(ians) in it: ``RollRad``, ``phi_rad_filt``."""
    words = re.findall(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])", name)
    return any(w.lower() in _RADIAN_WORDS for w in words)


def _auto_columns(header: list[str], path: Path | None = None
                  ) -> tuple[dict[str, str], list[str]]:
    """Recognise time and DOF columns by name: ``(column map, unrecognised column names)``.

    A name is ``time``/``t``, a DOF (``heave``, ``Roll``), or a DOF and a quantity word
    (``pitch_velocity``, ``roll rate``, ``heave acceleration``), optionally followed by its unit
    (``Heave [m]``, ``Time (s)``, ``roll_rad``; see :func:`_split_unit`). Two columns meaning the
    same key are an error.
    """
    columns: dict[str, str] = {}
    ignored: list[str] = []
    for name in header:
        key = None
        parts = _split_unit(name)
        if parts is not None:
            k = _name_key(parts[0])
            if k is not None and (parts[2] or _unit_fits(parts[1], k)):
                key = k
        if key is None:
            key = _name_key(name)
        if key is None:
            ignored.append(name)
            continue
        if key in columns:
            raise ValueError(
                f"{path}: columns {columns[key]!r} and {name!r} both look like {key!r}; pass a "
                f"column map naming the one to load, e.g. columns={{{key!r}: {name!r}, ...}}"
            )
        columns[key] = name
    return columns, ignored
