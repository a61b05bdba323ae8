"""Records handed to the predictor benchmark (:func:`benchmark_series`).

Kept apart from :mod:`deck_env.motion.series` (which the forecast tables import) so that the
forecast cache's code version (:func:`deck_env.forecasts.cache.code_version`, the source files
the tables' code imports) does not hold the benchmark package: editing the benchmark keeps the
cached forecasts.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from deck_env.motion.record import MotionMetadata, MotionRecord
from deck_env.motion.series import DECK_Z, deck_point, record_series

if TYPE_CHECKING:
    from predictor.benchmark import BenchmarkSeries

__all__ = ["SEA_PARAMETER_KEYS", "SEA_PARAMETER_PREFIXES", "benchmark_series", "sea_parameters"]

#: The metadata a record's sea is described by (fields of :class:`MotionMetadata` or keys of its
#: ``extra``), and the prefixes of further ``extra`` keys that describe it (a spreading, a swell).
SEA_PARAMETER_KEYS = ("sea_state", "hs_m", "tp_s", "gamma", "heading_deg", "speed_kn")
SEA_PARAMETER_PREFIXES = ("spreading", "swell_")


def _deck_z_description(x: float, y: float, default: bool) -> str:
    where = f"x = {x:g} m" + (f", y = {y:g} m" if y != 0 else "")
    what = "the hull's touchdown point" if default else "the deck point"
    return f"the deck height at {what} ({where})"


def sea_parameters(meta: MotionMetadata) -> dict[str, Any]:
    """The record's sea as drawn (what :data:`SEA_PARAMETER_KEYS` and
    :data:`SEA_PARAMETER_PREFIXES` name and the metadata holds; ``extra`` wins over a field of
    the same name): scalars only, ``None`` where the metadata says so (e.g. no spreading)."""
    fields = {k: getattr(meta, k) for k in SEA_PARAMETER_KEYS
              if hasattr(meta, k) and getattr(meta, k) is not None}
    extra = {k: v for k, v in meta.extra.items()
             if k in SEA_PARAMETER_KEYS or k.startswith(SEA_PARAMETER_PREFIXES)}
    return {k: v for k, v in {**fields, **extra}.items()
            if v is None or isinstance(v, (bool, int, float, str, np.integer, np.floating))}


def benchmark_series(
    records: Iterable[MotionRecord],
    channels: Sequence[str],
    quantities: Sequence[str] = ("displacement",),
    point: tuple[float, float] | None = None,
    source: str | None = None,
) -> list[BenchmarkSeries]:
    """Every ``channel x quantity`` of every record as predictor-benchmark series.

    Each series is labelled with its record's condition (or, for a record without one, its
    source, e.g. ``"hakusan"``) and realization; ``source`` (default: the record's metadata
    source) is the words the report quotes for where the data came from. ``point`` is passed to
    :func:`record_series` for ``"deck_z"``. Each series carries its record's drawn sea
    (:func:`sea_parameters`) as ``parameters``.
    """
    from predictor.benchmark import BenchmarkSeries

    out = []
    for rec in records:
        meta = rec.metadata
        sea = sea_parameters(meta)
        for q in quantities:
            for ch in channels:
                desc = ""
                if ch == DECK_Z:
                    xy = deck_point(rec) if point is None else point
                    desc = _deck_z_description(float(xy[0]), float(xy[1]), point is None)
                out.append(BenchmarkSeries(
                    channel=ch, values=record_series(rec, ch, q, point if ch == DECK_Z else None),
                    fs=rec.fs, condition=meta.condition or meta.source,
                    realization=meta.realization, quantity=q,
                    source=meta.source if source is None else source, description=desc,
                    parameters=sea,
                ))
    return out
