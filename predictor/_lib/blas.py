"""Single-threaded BLAS for measurements, through ``threadpoolctl``.

The predictors fit small matrices, for which OpenBLAS threads only add latency (badly so when
other work shares the cores: a 400 s fit ran 10x slower with 2 OpenBLAS threads on this project's
2-core machine). Setting ``OPENBLAS_NUM_THREADS`` has no effect once numpy is imported, which
the ``deck-landing`` command always has; ``threadpoolctl`` changes the live thread pools instead.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

__all__ = ["blas_threads", "single_threaded_blas"]


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Limit every BLAS/OpenMP thread pool to one thread inside the ``with`` block."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        yield


def blas_threads() -> str:
    """The current BLAS thread counts, e.g. ``"openblas 1"`` (for report headers)."""
    from threadpoolctl import threadpool_info

    pools = [f"{p.get('internal_api', '?')} {p.get('num_threads', '?')}"
             for p in threadpool_info() if p.get("user_api") == "blas"]
    return ", ".join(pools) or "no BLAS pool found"
