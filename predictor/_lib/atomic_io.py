"""Atomic file writes, the one implementation every package uses.

A file is written to a temporary file that :func:`tempfile.mkstemp` creates in the *target
directory* (unique name, so concurrent writers never share it), then moved into place with
:func:`os.replace`, which is atomic on POSIX and Windows within one file system. A reader sees
the old file or the new one, never a half-written one; on any error the temporary file is
removed and the target is untouched.

The temporary name keeps the target's extension as its suffix, so writers that infer the format
from the name (``matplotlib.Figure.savefig``, ``PIL``) write the right format.

Output paths are checked *before* long work: :func:`check_writable_dir` creates the directory and
writes and removes a probe file in it (permission bits say little when running as root, or on a
read-only or virtual file system such as ``/proc``); :func:`check_writable_file` checks a file
target and its directory the same way. Both raise ``ValueError`` naming the path.

A report's *set* of files (markdown, its JSON, its PNGs) is written with :class:`ReportSet`:
every file goes to a temporary directory beside the targets and all are moved into place only
when the whole set is complete; each file carries the set's run id (a markdown footer, a JSON
field, PNG text chunks), so a set mixed from two runs is detectable (:func:`read_run_id`).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import shutil
import struct
import tempfile
import uuid
import zlib
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

#: Permission bits of written files (``mkstemp`` makes 0600; reports and caches are not secret).
FILE_MODE = 0o644

__all__ = ["FILE_MODE", "RUN_ID_KEY", "ReportSet", "atomic_path", "atomic_write_bytes",
           "atomic_write_text", "check_writable_dir", "check_writable_file", "read_run_id"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on normal exit move it onto ``path``.

    The temporary file exists (empty) when the block starts; write it by name or open it.
    Parent directories are created. On an exception the temporary file is deleted and the
    exception propagates.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.name}.", suffix=target.suffix or ".tmp", dir=target.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding=encoding)
    return Path(path)


# ---------------------------------------------------------------------------- output checks
def _output_path(path: str | os.PathLike[str], what: str) -> Path:
    """``path`` as a ``Path``; ``ValueError`` naming ``what`` for an empty (or blank) path,
    which ``Path`` would silently read as the current directory (``-o ''``)."""
    try:
        text = os.fspath(path)
    except TypeError:
        raise ValueError(f"{what} must be a path, got {path!r}") from None
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if not text.strip():
        raise ValueError(f"{what} is empty ({text!r}): give a path (\".\" for the current "
                         "directory)")
    return Path(text)


def check_writable_dir(path: str | os.PathLike[str], what: str = "output directory") -> Path:
    """Create the directory ``path`` (and its parents) and write and delete a probe file in it;
    return it. ``ValueError`` naming the path if it is empty (``""`` is not read as the current
    directory: give ``"."``), exists as something else, cannot be created or cannot take a
    file. Call it before any long work."""
    d = _output_path(path, what)
    if d.exists() and not d.is_dir():
        raise ValueError(f"{what} {d} exists and is not a directory")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"cannot create {what} {d}: {exc.strerror or exc}") from None
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-probe-", dir=d)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{what} {d} is not writable: {exc.strerror or exc}") from None
    return d


def check_writable_file(path: str | os.PathLike[str], what: str = "output file") -> Path:
    """Check that the file ``path`` can be written (atomically, so its directory must take a
    new file): it is not a directory or other non-file, and its directory passes
    :func:`check_writable_dir` (which creates it); an empty path is refused. Returns the
    path."""
    p = _output_path(path, what)
    if p.is_dir():
        raise ValueError(f"{what} {p} is a directory")
    if p.exists() and not p.is_file():
        raise ValueError(f"{what} {p} exists and is not a regular file")
    check_writable_dir(p.parent if str(p.parent) else Path("."),
                       what=f"directory of the {what} {p}:")
    return p


# ---------------------------------------------------------------------------- report sets
#: Key of the run id in a report set's JSON files (``{"run": {"id": ...}}``) and PNG text chunks.
RUN_ID_KEY = "deck_landing_run_id"
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _png_chunks(data: bytes) -> Iterator[tuple[bytes, bytes, int]]:
    """``(type, payload, end offset)`` of each chunk of a PNG file."""
    pos = len(_PNG_SIGNATURE)
    while pos + 8 <= len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        end = pos + 12 + length
        yield kind, data[pos + 8 : pos + 8 + length], end
        pos = end


def _png_text(data: bytes) -> dict[str, str]:
    """The uncompressed text chunks (tEXt, iTXt) of a PNG file."""
    out = {}
    for kind, payload, _ in _png_chunks(data):
        if kind == b"tEXt":
            key, _, value = payload.partition(b"\0")
            out[key.decode("latin-1")] = value.decode("latin-1")
        elif kind == b"iTXt":
            key, _, rest = payload.partition(b"\0")
            if rest[:1] == b"\0":  # not compressed
                _lang, _, rest = rest[2:].partition(b"\0")
                _translated, _, value = rest.partition(b"\0")
                out[key.decode("latin-1")] = value.decode("utf-8")
    return out


def _png_with_text(data: bytes, text: Mapping[str, str]) -> bytes:
    """The PNG ``data`` with tEXt chunks for ``text`` inserted after its header chunk."""
    if not data.startswith(_PNG_SIGNATURE):
        raise ValueError("not a PNG file")
    _, _, ihdr_end = next(_png_chunks(data))
    chunks = b""
    for key, value in text.items():
        payload = key.encode("latin-1") + b"\0" + str(value).encode("latin-1", "replace")
        body = b"tEXt" + payload
        chunks += struct.pack(">I", len(payload)) + body + struct.pack(">I", zlib.crc32(body))
    return data[:ihdr_end] + chunks + data[ihdr_end:]


def read_run_id(path: str | os.PathLike[str]) -> str | None:
    """The run id a file of a :class:`ReportSet` carries (``None`` if it carries none): the
    JSON field ``run.id``, the PNG text chunk :data:`RUN_ID_KEY`, the markdown footer's
    ``run <id>``, or a CSV's ``run_id`` column (also in a gzipped ``.csv.gz``)."""
    p = Path(path)
    data = p.read_bytes()
    suffix = p.suffix.lower()
    if suffix == ".gz" and p.name.lower().endswith(".csv.gz"):  # a gzipped CSV: its head
        import gzip
        import zlib

        try:
            data = zlib.decompressobj(16 + zlib.MAX_WBITS).decompress(data, 1 << 16)
        except (zlib.error, gzip.BadGzipFile):
            return None
        suffix = ".csv"
    if suffix == ".png":
        return _png_text(data).get(RUN_ID_KEY) if data.startswith(_PNG_SIGNATURE) else None
    text = data.decode("utf-8", "replace")
    if suffix == ".json":
        try:
            obj = json.loads(text)
        except ValueError:
            return None
        run = obj.get("run") if isinstance(obj, dict) else None
        return run.get("id") if isinstance(run, dict) else None
    if suffix == ".jsonl":
        first = text.splitlines()[:1]
        try:
            obj = json.loads(first[0]) if first else None
        except ValueError:
            return None
        return obj.get("run_id") if isinstance(obj, dict) else None
    if suffix == ".csv":
        lines = text.splitlines()
        if len(lines) < 2:
            return None
        head, row = lines[0].split(","), lines[1].split(",")
        return row[head.index("run_id")] if "run_id" in head and len(row) == len(head) else None
    marker = "<!-- " + RUN_ID_KEY + ": "
    i = text.rfind(marker)
    if i < 0:
        return None
    return text[i + len(marker) :].split(" ", 1)[0].strip() or None


class ReportSet:
    """Write a report's files as one set: all or nothing, each carrying one run id.

    ``with ReportSet(root) as rs:`` checks ``root`` (:func:`check_writable_dir`) and makes a
    temporary directory (:func:`tempfile.mkdtemp`) inside it, beside the targets, so the final
    moves stay on one file system. ``rs.path("sub/plot.png")`` is where to write a member (its
    final place is ``root/sub/plot.png``); ``rs.remove(rel)`` deletes a stale member of an
    earlier set at the end. When the block ends normally every member is stamped with the run
    id where it lacks it (markdown: :meth:`footer` appended; JSON objects: a ``"run"`` field,
    :meth:`stamp`; PNG: text chunks, :attr:`png_metadata`, which ``savefig(metadata=...)`` may
    also write directly); a member that still carries no run id (another format the writer did
    not stamp itself) is an error. Then the members are moved into place (``os.replace`` each,
    markdown last, so a reader following the report's links finds the new files) and the
    temporary directory is removed. On an exception nothing is moved and the temporary
    directory is removed: the previous set stays as it was.

    Attributes: ``run_id`` (uuid4 hex), ``created_utc`` (ISO 8601), ``provenance``
    (:func:`predictor._lib.provenance.provenance`).
    """

    def __init__(self, root: str | os.PathLike[str],
                 provenance: Mapping[str, Any] | None = None) -> None:
        from predictor._lib.provenance import provenance as _provenance

        self.root = Path(root)
        self.run_id = uuid.uuid4().hex
        self.created_utc = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        self.provenance = dict(_provenance() if provenance is None else provenance)
        self._staging: Path | None = None
        self._members: dict[str, Path] = {}
        self._remove: list[str] = []

    # -- stamps
    def stamp(self) -> dict[str, Any]:
        """The ``"run"`` field of the set's JSON files."""
        return {"id": self.run_id, "created_utc": self.created_utc,
                "provenance": dict(self.provenance)}

    @property
    def png_metadata(self) -> dict[str, str]:
        """PNG text chunks for ``savefig(metadata=...)``."""
        p = self.provenance
        return {RUN_ID_KEY: self.run_id, "deck_landing_created_utc": self.created_utc,
                "deck_landing_version": str(p.get("deck_landing")),
                "deck_landing_git_revision": str(p.get("git_revision")),
                "Software": f"deck-landing {p.get('deck_landing')}"}

    def footer(self) -> str:
        """The markdown footer: run id, time, version and git revision."""
        p = self.provenance
        rev = p.get("git_revision") or "unknown"
        if p.get("git_dirty"):
            rev += " (with uncommitted changes)"
        blas = ""
        if isinstance(p.get("blas"), dict):
            from predictor._lib.blas import blas_line

            blas = f", BLAS {blas_line(p['blas'])}"
        cpu = f", CPU {p['cpu']}" if p.get("cpu") else ""
        return (f"\n---\n\nRun `{self.run_id}`, {self.created_utc}; deck-landing "
                f"{p.get('deck_landing') or 'unknown'}, git revision {rev}, Python "
                f"{p.get('python')}{blas}{cpu}.\n\n<!-- {RUN_ID_KEY}: {self.run_id} -->\n")

    # -- members
    def path(self, rel: str | os.PathLike[str]) -> Path:
        """The temporary path to write the member ``rel`` (relative to the root) to."""
        if self._staging is None:
            raise RuntimeError("use ReportSet as a context manager: with ReportSet(root) as rs")
        key = self._relative(rel)
        tmp = self._staging / key
        tmp.parent.mkdir(parents=True, exist_ok=True)
        self._members[key] = tmp
        return tmp

    def dir(self, rel: str | os.PathLike[str]) -> Path:
        """A temporary directory for members under ``rel``: every file written in it becomes a
        member (``root/rel/<name>``)."""
        if self._staging is None:
            raise RuntimeError("use ReportSet as a context manager: with ReportSet(root) as rs")
        d = self._staging / self._relative(rel)
        d.mkdir(parents=True, exist_ok=True)
        return d

    def target(self, rel: str | os.PathLike[str]) -> Path:
        """Where the member ``rel`` ends up."""
        return self.root / self._relative(rel)

    def remove(self, rel: str | os.PathLike[str]) -> None:
        """Delete ``root/rel`` (a stale member of an earlier set) when the set is committed."""
        self._remove.append(self._relative(rel))

    def _relative(self, rel: str | os.PathLike[str]) -> str:
        r = Path(rel)
        if r.is_absolute() or ".." in r.parts or not r.parts:
            raise ValueError(f"report file {rel!s} must be a relative path inside {self.root}")
        return r.as_posix()

    # -- context
    def __enter__(self) -> ReportSet:
        check_writable_dir(self.root, "report directory")
        self._staging = Path(tempfile.mkdtemp(prefix=".report-set-", dir=self.root))
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        staging = self._staging
        try:
            if exc_type is None:
                self._commit()
        finally:
            self._staging = None
            if staging is not None:
                shutil.rmtree(staging, ignore_errors=True)

    def _stamp_file(self, key: str, tmp: Path) -> None:
        suffix = tmp.suffix.lower()
        data = tmp.read_bytes()
        if suffix == ".md" and self.run_id.encode() not in data:
            text = data.decode("utf-8")
            tmp.write_text(text.rstrip("\n") + "\n" + self.footer(), encoding="utf-8")
        elif suffix == ".json" and read_run_id(tmp) != self.run_id:
            obj = json.loads(data.decode("utf-8"))
            if isinstance(obj, dict):
                obj["run"] = self.stamp()
                tmp.write_text(json.dumps(obj, indent=1) + "\n", encoding="utf-8")
        elif suffix == ".png" and data.startswith(_PNG_SIGNATURE) and \
                _png_text(data).get(RUN_ID_KEY) != self.run_id:
            tmp.write_bytes(_png_with_text(data, self.png_metadata))
        if read_run_id(tmp) != self.run_id:
            raise ValueError(f"report file {key} carries no run id of this set ({self.run_id}); "
                             "write it with the set's stamp")

    def _commit(self) -> None:
        assert self._staging is not None
        members = {p.relative_to(self._staging).as_posix(): p
                   for p in self._staging.rglob("*") if p.is_file()}
        for key in self._members:
            if key not in members:
                raise ValueError(f"report file {key} was never written")
        for key, tmp in members.items():
            self._stamp_file(key, tmp)
        for key in sorted(members, key=lambda k: (k.endswith(".md"), k)):
            target = self.root / key
            target.parent.mkdir(parents=True, exist_ok=True)
            os.chmod(members[key], FILE_MODE)
            os.replace(members[key], target)
        for key in self._remove:
            if key not in members:
                (self.root / key).unlink(missing_ok=True)
