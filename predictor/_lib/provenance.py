"""Where a result came from: package version, git revision, library versions, BLAS and CPU.

:func:`provenance` is the one record of this that model configs, results files and reports of all
three packages store (so it lives in the lowest package, ``predictor``), so a saved model or a
report says which code produced it, and on what: the BLAS kernel changes the sine engine's fits
(``docs/benchmarks/blas.md``), so the record names it (:func:`predictor._lib.blas.blas_info`) and
the CPU. The library versions come from the installed distributions' metadata
(:mod:`importlib.metadata`), not from importing torch; the BLAS record imports numpy (which loads
its BLAS) and ``threadpoolctl``, nothing heavier. :func:`package_version` is every package's
``__version__``.
"""

from __future__ import annotations

import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = ["DISTRIBUTION", "LIBRARIES", "cpu_model", "git_revision", "package_version",
           "provenance"]

#: The distribution that ships ``predictor``, ``deck_env`` and ``agents``.
DISTRIBUTION = "deck-landing"

#: Report key -> distribution name of the libraries whose versions are recorded.
LIBRARIES: dict[str, str] = {
    "numpy": "numpy",
    "scipy": "scipy",
    "gymnasium": "gymnasium",
    "stable_baselines3": "stable-baselines3",
    "torch": "torch",
}

#: The repository root when the packages run from a checkout (``predictor/`` sits at its top;
#: this file is ``predictor/_lib/provenance.py``).
_ROOT = Path(__file__).resolve().parents[2]


def _version(distribution: str) -> str | None:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def package_version() -> str:
    """The installed ``deck-landing`` version, ``"unknown"`` when the distribution is not
    installed (e.g. the sources put on ``PYTHONPATH``)."""
    return _version(DISTRIBUTION) or "unknown"


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True,
                             timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def git_revision() -> tuple[str | None, bool | None]:
    """``(short commit hash, dirty)`` of the checkout the code runs from; ``(None, None)`` when
    it does not run from a deck-landing git checkout (an installed wheel, no ``git``).

    *dirty* is True when tracked files differ from the commit (untracked files are ignored).
    """
    if not ((_ROOT / ".git").exists() and (_ROOT / "pyproject.toml").is_file()):
        return None, None
    top = _git("rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != _ROOT:  # e.g. site-packages inside another repo
        return None, None
    rev = _git("rev-parse", "--short", "HEAD")
    if not rev:
        return None, None
    status = _git("status", "--porcelain", "--untracked-files=no")
    return rev, (None if status is None else bool(status))


def cpu_model() -> str | None:
    """The CPU's model name (the first ``model name`` line of ``/proc/cpuinfo``, e.g.
    ``"AMD EPYC 7B13"``); ``None`` where there is no such file or line (macOS, Windows)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                key, sep, value = line.partition(":")
                if sep and key.strip() == "model name":
                    return value.strip() or None
    except OSError:
        return None
    return None


def provenance() -> dict[str, Any]:
    """The versions behind a result, JSON-ready.

    Keys: ``deck_landing`` (the installed package version, ``None`` if not installed),
    ``git_revision`` (short hash or ``None``, see :func:`git_revision`), ``git_dirty``,
    ``python``, one key per :data:`LIBRARIES` entry (``None`` if not installed), ``blas``
    (the dict of :func:`predictor._lib.blas.blas_info`: vendor, version, kernel ``core_type``,
    ``threads``, the ``OPENBLAS_CORETYPE`` override, library file, every pool under ``pools``;
    the thread count is the pools' size when called) and ``cpu`` (:func:`cpu_model`).
    """
    from predictor._lib.blas import blas_info

    rev, dirty = git_revision()
    out: dict[str, Any] = {
        "deck_landing": _version(DISTRIBUTION),
        "git_revision": rev,
        "git_dirty": dirty,
        "python": platform.python_version(),
    }
    out.update({key: _version(dist) for key, dist in LIBRARIES.items()})
    out["blas"] = blas_info()
    out["cpu"] = cpu_model()
    return out
