"""Single-threaded BLAS for measurements, and the BLAS a result was computed with, through
``threadpoolctl``.

The predictors fit small matrices, for which OpenBLAS threads only add latency (badly so when
other work shares the cores: a 400 s fit ran 10x slower with 2 OpenBLAS threads on this project's
2-core machine). Setting ``OPENBLAS_NUM_THREADS`` has no effect once numpy is imported, which
the ``deck-landing`` command always has; ``threadpoolctl`` changes the live thread pools instead.

The BLAS kernel matters for reproducibility: OpenBLAS picks its kernels by CPU (``core_type``,
overridable with ``OPENBLAS_CORETYPE``), and kernels round matrix products differently, so the
same code and seeds can give different fits on two machines. :func:`blas_info` records which
library, kernel and thread count a result came from (every report's provenance stores it).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import Any

__all__ = ["CORETYPE_VARIABLE", "blas_info", "blas_line", "blas_threads", "single_threaded_blas"]

#: The environment variable that forces OpenBLAS's kernel (read once, when OpenBLAS loads).
CORETYPE_VARIABLE = "OPENBLAS_CORETYPE"


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Limit every BLAS/OpenMP thread pool to one thread inside the ``with`` block.

    threadpoolctl limits only the libraries loaded when the block is entered, so numpy and
    scipy's linear algebra (each may bring its own OpenBLAS) are imported first: a block entered
    before them (a script's ``main``) would otherwise leave their pools at the core count, and
    the BLAS thread count changes the last bits of matrix products (the synthesised records',
    hence the forecast cache's keys)."""
    import numpy  # noqa: F401  (loads numpy's BLAS so that the limit reaches it)
    import scipy.linalg  # noqa: F401  (and scipy's)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        yield


def _blas_pools() -> list[dict[str, Any]]:
    """threadpoolctl's records of the loaded BLAS libraries, numpy's first (importing numpy
    loads it: a library not yet loaded has no pool to report). threadpoolctl lists them in the
    dynamic loader's order, in which scipy's own OpenBLAS can precede numpy's; numpy's is the
    one in numpy's package directory or its wheel's ``numpy.libs`` next to it."""
    import numpy
    from threadpoolctl import threadpool_info

    pools = [p for p in threadpool_info() if p.get("user_api") == "blas"]
    home = os.path.dirname(os.path.abspath(numpy.__file__))
    mine = (home + os.sep, home + ".libs" + os.sep)
    pools.sort(key=lambda p: not os.path.abspath(str(p.get("filepath", ""))).startswith(mine))
    return pools


def _pool_record(pool: dict[str, Any]) -> dict[str, Any]:
    path = pool.get("filepath")
    threads = pool.get("num_threads")
    return {
        "vendor": pool.get("internal_api"),
        "version": pool.get("version"),
        "core_type": pool.get("architecture"),
        "threads": None if threads is None else int(threads),
        "filepath": None if path is None else os.path.basename(str(path)),
    }


def blas_info() -> dict[str, Any]:
    """The BLAS behind numpy's matrix products now, JSON-ready.

    Keys: ``vendor`` (threadpoolctl's ``internal_api``, e.g. ``"openblas"``, ``"mkl"``),
    ``version``, ``core_type`` (the kernel in use, threadpoolctl's ``architecture``, e.g.
    ``"Haswell"``, ``"SkylakeX"``, ``"Zen"``; ``None`` where the library does not say),
    ``threads`` (its thread pool's size now: :func:`single_threaded_blas` makes it 1),
    ``coretype_override`` (the ``OPENBLAS_CORETYPE`` environment variable, ``None`` when unset)
    and ``filepath`` (the library file's name, without its directory) of numpy's BLAS (the first
    loaded library if none is numpy's), all ``None`` when none is found; and ``pools``: the same
    fields (all but ``coretype_override``) for every loaded BLAS library, numpy's first (several
    when, e.g., scipy or torch brings its own: scipy's wheels do, and the sine predictor's
    Cholesky solves run in it).
    """
    pools = [_pool_record(p) for p in _blas_pools()]
    first = pools[0] if pools else dict.fromkeys(("vendor", "version", "core_type", "threads",
                                                  "filepath"))
    return {
        "vendor": first["vendor"],
        "version": first["version"],
        "core_type": first["core_type"],
        "threads": first["threads"],
        "coretype_override": os.environ.get(CORETYPE_VARIABLE),
        "filepath": first["filepath"],
        "pools": pools,
    }


def blas_line(info: dict[str, Any] | None = None) -> str:
    """:func:`blas_info` (or ``info``) in words for report headers, e.g. ``"openblas 0.3.31,
    Haswell kernel, 1 thread"`` (the override noted when ``OPENBLAS_CORETYPE`` is set)."""
    b = blas_info() if info is None else info
    if not b.get("vendor"):
        return "no BLAS found"
    threads = b.get("threads")
    out = (f"{b['vendor']} {b.get('version') or '?'}, {b.get('core_type') or '?'} kernel, "
           f"{threads} thread{'' if threads == 1 else 's'}")
    if b.get("coretype_override"):
        out += f" ({CORETYPE_VARIABLE}={b['coretype_override']})"
    return out


def blas_threads() -> str:
    """The current BLAS thread counts, e.g. ``"openblas 1"`` (for report headers)."""
    from threadpoolctl import threadpool_info

    pools = [f"{p.get('internal_api', '?')} {p.get('num_threads', '?')}"
             for p in threadpool_info() if p.get("user_api") == "blas"]
    return ", ".join(pools) or "no BLAS pool found"
