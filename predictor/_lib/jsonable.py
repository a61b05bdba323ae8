"""Conversion of results to JSON-safe data, the one converter every package uses.

:func:`to_jsonable` maps what reports, caches and model configs hold onto JSON types:

* objects with ``to_dict()`` and dataclass instances -> their dictionaries (recursively);
* mappings -> ``dict`` with ``str`` keys; lists, tuples, sets (sorted) and numpy arrays -> lists;
* numpy scalars -> Python scalars; ``Path`` -> ``str``;
* floats: finite ones unchanged (``json.dumps`` writes the shortest repr that reads back to the
  same double, so cache keys stay exact); NaN and infinities -> ``None`` (strict JSON has no
  such numbers);
* anything else -> ``repr(obj)``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["to_jsonable"]


def to_jsonable(obj: Any) -> Any:
    """``obj`` as JSON-safe data (see the module docstring for the rules)."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, np.ndarray):
        return [to_jsonable(x) for x in obj.tolist()]
    if callable(getattr(obj, "to_dict", None)) and not isinstance(obj, type):
        return to_jsonable(obj.to_dict())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable({f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)})
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, (set, frozenset)):
        return [to_jsonable(v) for v in sorted(obj, key=repr)]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return repr(obj)
