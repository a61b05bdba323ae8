"""The project's on-disk cache: every file it writes under the cache directory, by one rule.

Forecast tables (one NPZ file per record, forecast source and settings), the shrinkage weights
of the shrunk predictors (:mod:`deck_env.forecasts.shrinkage`), the forecast calibrations
(:mod:`deck_env.forecasts.calibration`; JSON documents) and the synthesised records
(:mod:`deck_env.records`: the project's motion NPZ with a JSON of its fingerprint) are named
and keyed alike
(:meth:`ForecastCache.path`): ``<label>-<key digest>-<code version>``, the full key with the code
version of the modules that compute them stored in the file; info, clear and eviction cover them
all. The tables' key is described here.

The key is the record's fingerprint, the source's identity (class and hyperparameters), the
forecast settings (the table spec's ``key_dict``, which names the table kind of each env), the
decision grid and a *code version*: a hash of every project source file the tables'
computation imports (derived from the import graph of the spec's ``code_roots``,
:mod:`deck_env.forecasts` and, for the rotorcraft tables, ``deck_env.rotorcraft.tables``; lazy
imports included, not a hand-kept list) and, for predictors from other packages, their
package's files. The file name carries a digest of the key *and* the code version, so two
checkouts sharing a cache do not evict each other. Files load with ``allow_pickle=False``; a
file whose key, checksum, shapes or values do not match is stale or corrupt: it is logged and
rebuilt, never used. Writes are atomic (:mod:`predictor._lib.atomic_io`). Tables with the risk
arrays (``forecast_intervals=True``, :mod:`deck_env.forecasts.uncertainty`) have their own
files: the spec's key then holds the landing limits they depend on and the fingerprint of the
forecast calibration the env pairs them with.

A source whose identity holds a memory address (``<... at 0x7f...>``: a parameter that is a
function, a random generator, an object without a stable description) would get a new key in
every process, so its tables would be written and never found again: such tables are not
cached (logged once). Parameter objects with ``get_params()`` or plain attributes are described
by class and values instead of their repr (:class:`~deck_env.forecasts.sources.PredictorForecasts`).

Location: ``$DECK_LANDING_CACHE``, else ``$XDG_CACHE_HOME/deck-landing`` (an absolute
``XDG_CACHE_HOME`` only, as the XDG spec says), else ``~/.cache/deck-landing``. Size: at most
``$DECK_LANDING_CACHE_MAX_MB`` megabytes (default :data:`DEFAULT_MAX_MB`, 4096); after each
write the least recently used files (by modification time, which a cache hit refreshes) are
deleted until the cache fits. ``deck-landing cache info`` and ``deck-landing cache clear`` show
and empty it (tables, weights and calibrations); only files named like cache files are counted
and deleted.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import hashlib
import inspect
import json
import logging
import os
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from deck_env.forecasts.sources import ForecastSource
from deck_env.forecasts.tables import TABLE_NAMES, compute_tables
from deck_env.grid import DecisionGrid, TableSpec
from deck_env.motion.record import MotionRecord
from predictor._lib.atomic_io import atomic_path, atomic_write_text

log = logging.getLogger(__name__)

__all__ = ["CACHE_ENV_VAR", "CACHE_MAX_ENV_VAR", "DEFAULT_MAX_MB", "FORMAT_VERSION",
           "ForecastCache", "code_version", "default_cache_dir", "source_closure",
           "table_checksum", "tables_for_record"]

#: Bump when the layout of the cached arrays changes.
FORMAT_VERSION = 3
#: Environment variable naming the default cache directory.
CACHE_ENV_VAR = "DECK_LANDING_CACHE"
#: Environment variable bounding the cache's size in megabytes (2**20 bytes).
CACHE_MAX_ENV_VAR = "DECK_LANDING_CACHE_MAX_MB"
#: Default bound of the cache's size [MB]: a few GB, some hundred record/predictor tables of the
#: default settings (about 10 MB each for a 30-minute record).
DEFAULT_MAX_MB = 4096
#: Names of cache files: ``<label>-<key digest>-<code version>.npz`` (forecast tables,
#: synthesised records) and ``<shrinkage|calibration|record>-<label>-<key digest>-<code
#: version>.json`` (shrinkage weights, forecast calibrations, a synthesised record's
#: fingerprint; also their files of earlier versions, without the code version), and
#: of the temporary files of interrupted atomic writes (:func:`predictor._lib.atomic_io.
#: atomic_path`).
_NAME = (r"(?:[A-Za-z0-9_][A-Za-z0-9_.-]*-[0-9a-f]{24}-[0-9a-f]{8}\.npz"
         r"|(?:shrinkage|calibration|record)-[A-Za-z0-9_.-]*-[0-9a-f]{24}(?:-[0-9a-f]{8})?"
         r"\.json)")
_CACHE_FILE = re.compile(rf"^{_NAME}$")
_TEMP_FILE = re.compile(rf"^\.{_NAME}\..+\.(?:npz|json)$")
#: A memory address in a repr: such an identity differs in every process.
_ADDRESS = re.compile(r"0x[0-9a-fA-F]{4,}")
_warned_uncacheable: set[str] = set()
#: The project's top-level packages (their modules are followed in the import graph).
_PROJECT_PACKAGES = ("deck_env", "predictor")
_ROOT = Path(__file__).resolve().parents[2]


def _json_checksum(value: Any) -> str:
    """SHA-256 of a JSON value's canonical text (sorted keys, no spaces)."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


_logged_identity: set[str] = set()


def _log_identity(source: ForecastSource) -> None:
    """One log line per user predictor class: what its cached tables are keyed on."""
    how = foreign_code_identity(source)
    cls = getattr(source, "code_class", None)
    if how is None or how == "the project's code" or cls is None:
        return
    name = f"{cls.__module__}.{cls.__qualname__}"
    if name not in _logged_identity:
        _logged_identity.add(name)
        log.info("forecast tables of predictor %r (class %s) are cached under its attributes "
                 "and %s: an edit of that code recomputes them", source.name, name, how)


def default_cache_dir() -> Path:
    """``$DECK_LANDING_CACHE``, else ``$XDG_CACHE_HOME/deck-landing`` (if absolute), else
    ``~/.cache/deck-landing``."""
    env = os.environ.get(CACHE_ENV_VAR)
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and Path(xdg).is_absolute():
        return Path(xdg) / "deck-landing"
    return Path.home() / ".cache" / "deck-landing"


def max_cache_bytes() -> int:
    """The cache's size bound: ``$DECK_LANDING_CACHE_MAX_MB`` (or :data:`DEFAULT_MAX_MB`)
    megabytes, in bytes; ``ValueError`` naming the variable for a bad value."""
    text = os.environ.get(CACHE_MAX_ENV_VAR)
    if text is None or not text.strip():
        return DEFAULT_MAX_MB * 2**20
    try:
        mb = float(text)
    except ValueError:
        mb = float("nan")
    if not (mb >= 0 and mb < float("inf")):
        raise ValueError(f"{CACHE_MAX_ENV_VAR} must be a size in megabytes >= 0, got {text!r}")
    return int(mb * 2**20)


# ---------------------------------------------------------------------------- code version
def _module_file(name: str) -> Path | None:
    """The source file of a project module name (a module or a package's ``__init__``)."""
    rel = Path(*name.split("."))
    for cand in (_ROOT / rel.with_suffix(".py"), _ROOT / rel / "__init__.py"):
        if cand.is_file():
            return cand
    return None


def _imports(path: Path, package: str) -> set[str]:
    """Project modules imported by the file (absolute and relative imports, lazy ones too)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out |= {f"{mod}.{a.name}" for a in node.names}  # "from pkg import submodule"
    return {m for m in out if m.split(".")[0] in _PROJECT_PACKAGES}


@functools.lru_cache(maxsize=8)
def source_closure(roots: tuple[str, ...]) -> tuple[Path, ...]:
    """Every project source file the modules ``roots`` import, transitively (sorted)."""
    seen: dict[str, Path] = {}
    todo = list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        f = _module_file(name)
        if f is None:
            continue
        seen[name] = f
        package = name if f.name == "__init__.py" else name.rpartition(".")[0]
        todo.extend(_imports(f, package) - set(seen))
    return tuple(sorted(set(seen.values())))


def _foreign_files(predictor: Any) -> list[Path]:
    """Source files of a predictor class from outside this project (its whole package; none
    for a class defined in a notebook or ``python -c``)."""
    top = type(predictor).__module__.split(".")[0]
    if top in _PROJECT_PACKAGES:
        return []
    mod = sys.modules.get(top)
    paths = list(getattr(mod, "__path__", []) or [])
    if paths:
        return sorted(f for d in paths for f in Path(d).rglob("*.py"))
    try:
        src = inspect.getsourcefile(type(predictor))
    except (TypeError, OSError):  # a built-in, or a class with no source file (``python -c``)
        src = None
    return [Path(src)] if src and Path(src).is_file() else []


def _class_source_text(cls: type) -> str | None:
    """The source text of a class with no source file when Python still has it (a Jupyter
    cell's, through ``linecache``), else ``None``."""
    try:
        return inspect.getsource(cls)
    except (TypeError, OSError):
        return None


def foreign_code_identity(source: ForecastSource) -> str | None:
    """How a predictor class from outside the project enters the code version, in words for
    the log: ``"its package's files"``, ``"its source file <path>"``, ``"its source text"``
    (a notebook cell), or ``None`` when there is nothing to hash (no file, no text: its
    tables are then not cached, :meth:`ForecastCache.uncacheable`). Project classes give
    ``"the project's code"``."""
    cls = getattr(source, "code_class", None)
    if cls is None or cls.__module__.split(".")[0] in _PROJECT_PACKAGES:
        return "the project's code"
    files = _foreign_files(source.predictor)
    if len(files) > 1 or (files and files[0].name == "__init__.py"):
        return "its package's files"
    if files:
        return f"its source file {files[0]}"
    return "its source text" if _class_source_text(cls) is not None else None


def code_version(source: ForecastSource | None = None,
                 roots: tuple[str, ...] = ("deck_env.forecasts",)) -> str:
    """Hash of the code that determines the cached numbers (see the module docstring): the
    modules ``roots`` import (a table spec's ``code_roots``) and a foreign predictor's
    package."""
    files = list(source_closure(tuple(roots)))
    cls = None if source is None else source.code_class
    extra: list[Path] = []
    if cls is not None:
        extra = _foreign_files(source.predictor)
    h = hashlib.sha256()
    for f in files + extra:
        h.update(str(f.relative_to(_ROOT) if f.is_relative_to(_ROOT) else f.name).encode())
        h.update(f.read_bytes())
    if cls is not None and not extra and cls.__module__.split(".")[0] not in _PROJECT_PACKAGES:
        h.update(repr(cls).encode())
        text = _class_source_text(cls)  # a notebook cell's class: its text is its code
        if text is not None:
            h.update(text.encode())
    return f"{FORMAT_VERSION}-{h.hexdigest()[:16]}"


# ---------------------------------------------------------------------------- the cache
def table_checksum(arrays: dict[str, np.ndarray],
                   names: tuple[str, ...] = TABLE_NAMES) -> str:
    """SHA-256 of the named arrays (dtype, shape and bytes; default the fixed-wing tables')."""
    h = hashlib.sha256()
    for k in names:
        a = np.ascontiguousarray(arrays[k])
        h.update(k.encode())
        h.update(str(a.dtype).encode())
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


class ForecastCache:
    """The project's on-disk cache: every file it writes under the cache directory, forecast
    tables (:class:`~deck_env.forecasts.tables.ForecastTables` or another table spec's
    ``tables_type``), shrinkage weights and forecast calibrations (JSON documents:
    :meth:`load_json`, :meth:`save_json`), named and keyed by one rule (:meth:`path`); see the
    module docstring."""

    def __init__(self, cache_dir: str | os.PathLike[str] | None = None,
                 max_bytes: int | None = None) -> None:
        self.dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()
        self.max_bytes = max_cache_bytes() if max_bytes is None else int(max_bytes)
        #: files the last :meth:`clear` or :meth:`evict` could not delete (permissions)
        self.not_removed: list[Path] = []

    # ------------------------------------------------------------------ housekeeping
    def files(self) -> list[Path]:
        """The cache files in the directory, least recently used first."""
        if not self.dir.is_dir():
            return []
        found = []
        for p in self.dir.iterdir():
            if _CACHE_FILE.match(p.name) and p.is_file():
                try:
                    found.append((p.stat().st_mtime, p.name, p))
                except OSError:  # removed meanwhile
                    continue
        return [p for _, _, p in sorted(found)]

    def info(self) -> dict[str, Any]:
        """``dir``, ``files`` (count), ``bytes`` (total), ``max_bytes``, ``temporary``
        (left-over temporary files of interrupted writes)."""
        files = self.files()
        size = 0
        for p in files:
            with contextlib.suppress(OSError):
                size += p.stat().st_size
        temp = [p for p in self.dir.iterdir() if _TEMP_FILE.match(p.name)] \
            if self.dir.is_dir() else []
        return {"dir": str(self.dir), "files": len(files), "bytes": size,
                "max_bytes": self.max_bytes, "temporary": len(temp)}

    def clear(self) -> int:
        """Delete every cache file (and left-over temporary file); return how many cache
        files were deleted. Other files in the directory are left alone; a file that cannot be
        deleted (a shared cache: another user's file) is skipped with a warning and listed in
        :attr:`not_removed`."""
        n = 0
        self.not_removed = []
        for p in self.files():
            if self._unlink(p):
                n += 1
        if self.dir.is_dir():
            for p in self.dir.iterdir():
                if _TEMP_FILE.match(p.name):
                    self._unlink(p)
        return n

    def _unlink(self, p: Path) -> bool:
        """Delete ``p``: True if it is gone now; False (logged, kept in :attr:`not_removed`)
        when the file system refuses (permissions, a read-only mount)."""
        try:
            p.unlink()
        except FileNotFoundError:
            return False
        except OSError as exc:
            log.warning("forecast cache %s: cannot remove %s (%s); skipped", self.dir, p.name,
                        exc.strerror or exc)
            self.not_removed.append(p)
            return False
        return True

    def evict(self, keep: Path | None = None) -> list[Path]:
        """Delete the least recently used files until the cache fits :attr:`max_bytes`
        (never ``keep``); return the deleted paths (logged)."""
        files = self.files()
        sizes = {}
        for p in files:
            with contextlib.suppress(OSError):
                sizes[p] = p.stat().st_size
        total = sum(sizes.values())
        gone = []
        for p in files:
            if total <= self.max_bytes:
                break
            if keep is not None and p == keep:
                continue
            if not self._unlink(p) and p.exists():
                continue  # not ours to remove (logged): it still counts toward the bound
            total -= sizes.get(p, 0)
            gone.append(p)
        if gone:
            log.info("forecast cache %s: removed %d least recently used file(s) to stay within "
                     "%.0f MB (%s)", self.dir, len(gone), self.max_bytes / 2**20,
                     CACHE_MAX_ENV_VAR)
        return gone

    def uncacheable(self, source: ForecastSource) -> str | None:
        """Why ``source``'s tables cannot be cached (``None`` if they can), as advice for the
        log: an identity that holds a memory address would differ in every process; a class
        with neither a source file nor source text (``python -c``) could change without the
        key seeing it."""
        ident = json.dumps(source.identity(), sort_keys=True)
        m = _ADDRESS.search(ident)
        if m is not None:
            i = m.start()
            return (f"its identity holds a memory address ({ident[max(0, i - 40): i + 16]}...), "
                    "so its key would differ in every process; give its parameters "
                    "get_params() or a repr without an address")
        if foreign_code_identity(source) is None:
            cls = source.code_class
            return (f"its class {cls.__module__}.{cls.__qualname__} has no source file or text "
                    "(defined in python -c?), so an edit of its code could not be seen; define "
                    "it in a module to have its forecasts cached")
        return None

    def path(self, label: str, what: dict[str, Any], source: ForecastSource | None,
             roots: tuple[str, ...], suffix: str = ".npz") -> tuple[Path, str]:
        """``(path, full_key_json)`` of a cache file, the one rule of every file: the key is
        ``what`` (JSON-safe) and the code version of ``roots`` and ``source``
        (:func:`code_version`); the name is ``label``, a digest of ``what`` and the code
        version."""
        code = code_version(source, roots)
        full = json.dumps(dict(what, code=code), sort_keys=True)
        digest = hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:24]
        label = re.sub(r"[^A-Za-z0-9_.-]+", "_", label)[:60]
        return self.dir / f"{label}-{digest}-{code.split('-')[-1][:8]}{suffix}", full

    def key(self, record: MotionRecord, source: ForecastSource, spec: TableSpec,
            grid: DecisionGrid) -> tuple[Path, str]:
        """``(path, full_key_json)`` of a record's tables."""
        what = {
            "record": record.fingerprint(),
            "predictor": source.identity(record, spec),
            "spec": spec.key_dict(),
            "grid": [grid.t0, grid.dt, grid.k_first, grid.n_k, grid.n_history,
                     grid.first_start, grid.last_start],
        }
        m = record.metadata
        label = f"{m.condition or m.source}-{m.realization}-{source.name}"
        if getattr(spec, "risk", None) is not None:  # forecast_intervals=True: other tables
            label += "-risk"
        return self.path(label, what, source, spec.code_roots)

    def load_json(self, path: Path, key_json: str, field: str) -> Any:
        """The ``field`` of the JSON document ``path`` (:meth:`save_json`), or ``None`` if it is
        missing, stale (another key) or unreadable (logged)."""
        if not path.exists():
            return None
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if data["key"] != json.loads(key_json):
                return None
            value = data[field]
            if data.get("checksum") != _json_checksum(value):
                log.warning("cache file %s was edited or is corrupt (its checksum does not "
                            "match its %s); rebuilding", path, field)
                return None
        except (OSError, ValueError, KeyError, TypeError, RecursionError) as exc:
            log.warning("cache file %s is unreadable (%s); rebuilding", path, exc)
            return None
        with contextlib.suppress(OSError):
            os.utime(path)  # recently used (the eviction order)
        return value

    def save_json(self, path: Path, key_json: str, field: str, value: Any) -> None:
        """Write ``{"key": ..., field: value, "checksum": ...}`` atomically (a failed write is
        logged); the checksum (:func:`_json_checksum` of the value) lets :meth:`load_json`
        refuse an edited or truncated file, as the tables' checksum does."""
        try:
            atomic_write_text(path, json.dumps({"key": json.loads(key_json), field: value,
                                                "checksum": _json_checksum(value)},
                                               sort_keys=True, indent=1))
        except OSError as exc:
            log.warning("could not write cache file %s: %s", path, exc)
        else:
            self.evict(keep=path)

    def load(self, path: Path, key_json: str, spec: TableSpec,
             grid: DecisionGrid) -> Any:
        """The cached tables (``spec.tables_type``), or ``None`` if missing, stale or corrupt
        (logged)."""
        kind = spec.tables_type
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                stored_key = str(z["key"][()])
                if stored_key != key_json:
                    log.warning("forecast cache %s is stale (other key or code version); "
                                "rebuilding", path)
                    return None
                arrays = {k: np.array(z[k]) for k in kind.NAMES}
                checksum = str(z["checksum"][()])
        except Exception as exc:  # noqa: BLE001 - any unreadable file is corrupt
            log.warning("forecast cache %s is corrupt (%s); rebuilding", path, exc)
            return None
        if table_checksum(arrays, kind.NAMES) != checksum:
            log.warning("forecast cache %s is corrupt (checksum mismatch); rebuilding", path)
            return None
        tables = kind(**arrays)
        problems = tables.problems(spec, grid)
        if problems:
            log.warning("forecast cache %s is corrupt (%s); rebuilding", path,
                        "; ".join(problems))
            return None
        return tables

    def save(self, path: Path, key_json: str, tables: Any) -> None:
        """Write atomically (temporary file in the same directory, then rename)."""
        arrays = tables.arrays()
        checksum = table_checksum(arrays, type(tables).NAMES)
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            np.savez(f, key=np.array(key_json), checksum=np.array(checksum), **arrays)

    def load_or_compute(self, record: MotionRecord, source: ForecastSource, spec: TableSpec,
                        grid: DecisionGrid, progress: bool | None = None) -> Any:
        """The tables from the cache if valid, else computed and cached (a failed write is
        logged, not raised)."""
        why = self.uncacheable(source)
        if why is not None:
            if why not in _warned_uncacheable:
                _warned_uncacheable.add(why)
                log.warning("forecast tables of predictor %r are not cached: %s",
                            source.name, why)
            return compute_tables(record, source, spec, grid, progress)
        _log_identity(source)
        path, key_json = self.key(record, source, spec, grid)
        tables = self.load(path, key_json, spec, grid)
        if tables is not None:
            with contextlib.suppress(OSError):
                os.utime(path)  # recently used (the eviction order)
            return tables
        tables = compute_tables(record, source, spec, grid, progress)
        try:
            self.save(path, key_json, tables)
        except OSError as exc:
            log.warning("could not write forecast cache %s: %s", path, exc)
        else:
            self.evict(keep=path)
        return tables


def tables_for_record(record: MotionRecord, source: ForecastSource, spec: TableSpec,
                      grid: DecisionGrid, cache: ForecastCache | None = None,
                      progress: bool | None = None) -> Any:
    """A record's forecast tables: from ``cache`` (loaded, or computed and stored) when given
    and the source is worth caching, else computed (:func:`~deck_env.forecasts.tables.
    compute_tables`). What every env's scenario builder calls."""
    if cache is not None and source.cached:
        return cache.load_or_compute(record, source, spec, grid, progress)
    return compute_tables(record, source, spec, grid, progress)
