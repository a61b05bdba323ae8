"""Units and column names of motion files (:mod:`deck_env.motion.io`): the unit each DOF and
quantity is written in, the column-map keys (``"heave"``, ``"pitch.velocity"``) and the factors
converting a file's units (from ``units=`` or from the column headers, which must agree) to the
record's (m, deg, s)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from deck_env.motion.record import ANGULAR_DOFS, DOF_UNITS, DOFS, QUANTITIES

_QUANTITY_SUFFIX = {"displacement": "", "velocity": "/s", "acceleration": "/s^2"}
_LENGTH_TO_M = {"m": 1.0, "ft": 0.3048}  # international foot
_ANGLE_TO_DEG = {"deg": 1.0, "rad": 180.0 / math.pi}
_TIME_TO_S = {"s": 1.0, "ms": 1e-3}
_KIND_UNITS = {"length": _LENGTH_TO_M, "angle": _ANGLE_TO_DEG, "time": _TIME_TO_S}
_KIND_ALIASES = {"length": "length", "linear": "length", "angle": "angle", "angular": "angle",
                 "time": "time"}


def _unit_string(dof: str, quantity: str) -> str:
    return DOF_UNITS[dof] + _QUANTITY_SUFFIX[quantity]


def _column_name(dof: str, quantity: str) -> str:
    return f"{dof}_{quantity}[{_unit_string(dof, quantity)}]"


def _kind(key: str) -> str:
    if key == "time":
        return "time"
    return "angle" if key.split(".")[0] in ANGULAR_DOFS else "length"


def _parse_unit(unit: Any, key: str) -> float:
    """Factor converting the file's ``unit`` for column-map ``key`` to record units."""
    if not isinstance(unit, str):
        raise ValueError(f"unit for {key!r} must be a string, got {unit!r}")
    kind = _kind(key)
    table = _KIND_UNITS[kind]
    u = (unit.strip().lower().replace(" ", "").replace("**", "^").replace("²", "^2")
         .replace("/sec", "/s"))
    quantity = key.split(".")[1] if "." in key else "displacement"
    base = u
    for q, suffix in (("acceleration", "/s^2"), ("acceleration", "/s2"), ("velocity", "/s")):
        if kind != "time" and u.endswith(suffix):
            if q != quantity:
                raise ValueError(
                    f"unit {unit!r} for {key!r} is a {q} unit but the column is a {quantity}"
                )
            base = u[: -len(suffix)]
            break
    base = {"degree": "deg", "degrees": "deg", "radian": "rad", "radians": "rad",
            "meter": "m", "metre": "m", "meters": "m", "metres": "m", "feet": "ft",
            "foot": "ft", "sec": "s", "°": "deg", "degs": "deg", "rads": "rad"}.get(base, base)
    if base not in table:
        raise ValueError(
            f"unknown unit {unit!r} for {key!r} (a {kind}); known: {sorted(table)}"
        )
    return table[base]


def _kind_key(kind: str) -> str:
    """A column-map key of ``kind``, to check a unit given for a whole kind."""
    return {"time": "time", "length": "heave", "angle": "roll"}[kind]


def _check_units_arg(units: Any) -> None:
    """Check a ``units`` argument before the file is read (keys, unit strings)."""
    if units is None:
        return
    if isinstance(units, str):
        u = units.strip().lower()
        if not any(u.split("/")[0] in _KIND_UNITS[k] for k in _KIND_UNITS):
            known = sorted(set().union(*_KIND_UNITS.values()))
            raise ValueError(f"unknown unit {units!r}; known: {known}")
        return
    if not isinstance(units, Mapping):
        raise ValueError(f"units must be a string or a mapping, got {type(units).__name__}")
    seen: dict[str, str] = {}
    for name, u in units.items():
        if not isinstance(name, str):
            raise ValueError(f"units keys must be strings, got {name!r}")
        low = name.strip().lower()
        if low in _KIND_ALIASES:
            kind = _KIND_ALIASES[low]
            if not isinstance(u, str):
                raise ValueError(f"unit for {name!r} must be a string, got {u!r}")
            _parse_unit(u.split("/")[0], _kind_key(kind))
            key = f"kind {kind}"
        else:
            try:
                key = _norm_key(name)
            except ValueError:
                raise ValueError(
                    f"units given for {name!r}, which is neither a column-map key ('time', a DOF "
                    f"{DOFS} or 'dof.quantity') nor a kind {sorted(_KIND_ALIASES)}"
                ) from None
            _parse_unit(u, key)
        if key in seen:
            raise ValueError(f"units given twice for {key!r} ({seen[key]!r} and {name!r})")
        seen[key] = name


def _resolve_units(keys: list[str], units: Any, header_units: Mapping[str, str],
                   labels: Mapping[str, str] | None = None) -> tuple[dict, dict]:
    """``(factor, source)`` per column-map key from ``units`` and the header units.

    ``source`` is ``"units"`` (the argument), ``"header"`` (the column's header) or
    ``"assumed"`` (neither: record units, m, deg, s). A header unit and a ``units`` entry for the
    same column must convert alike, else a ``ValueError`` names the column and both units.
    """
    _check_units_arg(units)
    spec: dict[str, Any] = {}
    if units is None:
        pass
    elif isinstance(units, str):
        u = units.strip().lower()
        hits = [k for k in _KIND_UNITS if u.split("/")[0] in _KIND_UNITS[k]]
        base = u.split("/")[0]  # "ft/s" given for everything means feet (and ft/s, ft/s^2)
        for key in keys:
            if _kind(key) in hits:
                spec[key] = base
    else:
        explicit = {}
        for name, u in units.items():  # kinds first, then per-column entries override them
            if name.strip().lower() in _KIND_ALIASES:
                kind = _KIND_ALIASES[name.strip().lower()]
                for key in keys:
                    if _kind(key) == kind:
                        spec[key] = u.split("/")[0]
                continue
            key = _norm_key(name)
            if key not in keys:
                raise ValueError(
                    f"units given for {name!r}, which is neither a mapped column {keys} nor a "
                    f"kind {sorted(_KIND_ALIASES)}"
                )
            explicit[key] = u
        spec.update(explicit)
    factors: dict[str, float] = {}
    sources: dict[str, str] = {}
    for key in keys:
        if key in spec:
            factors[key] = _parse_unit(spec[key], key)
            sources[key] = "units"
            if key in header_units:
                hf = _parse_unit(header_units[key], key)
                if not math.isclose(hf, factors[key], rel_tol=1e-12):
                    col = labels.get(key, key) if labels else key
                    raise ValueError(
                        f"column {col!r} ({key}): its header gives the unit "
                        f"{header_units[key]!r} but units= gives {spec[key]!r}; drop the units= "
                        "entry, or rename the column (names=[...]) if the header is wrong"
                    )
        elif key in header_units:
            factors[key] = _parse_unit(header_units[key], key)
            sources[key] = "header"
        else:
            factors[key] = 1.0  # record units (m, deg, s) by default
            sources[key] = "assumed"
    return factors, sources


def _norm_key(key: str) -> str:
    """``"roll"`` -> ``"roll"``; ``"pitch.velocity"`` -> ``"pitch.velocity"``, validated."""
    if not isinstance(key, str):
        raise ValueError(f"column-map keys must be strings, got {key!r}")
    k = key.strip().lower()
    if k == "time":
        return k
    dof, _, quantity = k.partition(".")
    if dof not in DOFS:
        raise ValueError(
            f"unknown column-map key {key!r}: use 'time', a DOF {DOFS}, or 'dof.quantity' with "
            f"quantity in {QUANTITIES}"
        )
    if quantity in ("", "displacement"):
        return dof
    if quantity not in QUANTITIES:
        raise ValueError(f"unknown quantity in column-map key {key!r}; known: {QUANTITIES}")
    return f"{dof}.{quantity}"
