"""The data splits, and the env's ``records=`` / ``split=`` / ``conditions=`` settings resolved to
motion records.

:data:`SPLITS` is the project's one definition of the splits (docstring there). Two functions
turn the settings into records: :func:`resolve_records` gives the records an env replays,
:func:`records_for_split` the records of any named split, for components that need another split
than the one replayed (fitting on train, calibrating and selecting on validation).

The ``records`` setting is one of

- ``None``: the synthesised SCONE-like set (:func:`deck_env.motion.scone_like_set`) of
  ``conditions``, each split its realizations in :data:`SPLITS`, synthesised with the sea model
  ``sea`` (:data:`DEFAULT_SEA`, ``"short-crested"``; ``"long-crested"`` is the earlier
  synthesis; :func:`sea_models`). ``sea`` applies to this case only;
- a list of :class:`MotionRecord` s or paths (loaded with :func:`deck_env.motion.load_motion`):
  one pool without splits. The env replays all of them; ``split`` must stay at its default
  (``"train"``) or be ``"all"``, and asking for a named split of it is an error;
- a mapping ``{split: [records or paths]}`` with keys from :data:`RECORD_SPLITS`
  (``"train"``, ``"validation"``, ``"test"``; not every key is needed): ``split`` selects which
  the env replays (``"all"``: every split given, in the order of :data:`RECORD_SPLITS`). A
  record (the same object or the same path) may not be in two splits.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

from deck_env.motion import synthesis
from deck_env.motion.record import MotionRecord
from deck_env.motion.synthesis import CONDITION_NAMES

#: The data splits: the wave-phase realizations of each split of the synthesised SCONE-like set,
#: the same for every condition (each realization has its own phases and line spectrum,
#: :mod:`deck_env.motion.synthesis`, "Determinism"):
#:
#: - ``"train"`` = realizations 0-2: fitting (predictor-side learned values such as shrink
#:   weights, RL training).
#: - ``"validation"`` = realizations 5, 6 and 11-14: conformal calibration and every selection
#:   step (thresholds, decision windows, models, hyperparameters, early stopping).
#: - ``"test"`` = realizations 3, 4 and 7-10: reports only; nothing is fitted or selected on it.
#: - ``"all"`` = realizations 0-14: every record (statistics of the whole set, not for fitting).
#:
#: Train and the first two test realizations follow the facts file's example ("Evaluating
#: decision policies": realizations 0-2 for training, 3-4 for testing; the seed paper's SCONE
#: data have five realizations, 0-4). The validation realizations and the test realizations
#: beyond 3-4 are this project's addition (*assumed*: six realizations of 30 minutes each per
#: split and condition, so that an interval over records, the record-level bootstrap of the
#: decision benchmark, rests on more than two records of a sea; 3 hours of motion per split).
#: Episode seeds have the matching published lists ``agents.evaluation.TRAIN_SEEDS``,
#: ``VALIDATION_SEEDS`` and ``TEST_SEEDS``.
SPLITS: Mapping[str, tuple[int, ...]] = MappingProxyType(
    {
        "train": (0, 1, 2),
        "validation": (5, 6, 11, 12, 13, 14),
        "test": (3, 4, 7, 8, 9, 10),
        "all": tuple(range(15)),
    }
)
#: The splits a ``records`` mapping may name (every split but ``"all"``), in order.
RECORD_SPLITS: tuple[str, ...] = tuple(s for s in SPLITS if s != "all")
#: The split the env replays when ``split`` is not given (``DeckLandingConfig.split``).
DEFAULT_SPLIT = "train"
#: DOFs the touchdown model needs.
REQUIRED_DOFS: tuple[str, ...] = ("heave", "roll", "pitch")
#: The sea model of the synthesised set when ``sea`` is not given (the env's ``sea`` setting).
DEFAULT_SEA = "short-crested"

_NAMING_HINT = (
    'name each record\'s split: records={"train": [...], "validation": [...], "test": [...]} '
    "(any of these keys)"
)


def check_split(split: Any) -> str:
    """Validate a split name (a key of :data:`SPLITS`); return it."""
    if not isinstance(split, str) or split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; known: {tuple(SPLITS)}")
    return split


def check_split_and_conditions(split: str, conditions: Sequence[str]) -> tuple[str, ...]:
    """Validate ``split`` and ``conditions``; return the conditions as a tuple."""
    check_split(split)
    if isinstance(conditions, str):
        conditions = (conditions,)
    conds = tuple(conditions)
    if not conds:
        raise ValueError("conditions must name at least one condition")
    for c in conds:
        if c not in CONDITION_NAMES:
            raise ValueError(f"unknown condition {c!r}; known: {CONDITION_NAMES}")
    return conds


def sea_models() -> tuple[str, ...]:
    """The sea models the synthesis knows (``deck_env.motion.synthesis.SEA_MODELS``:
    ``"short-crested"``, ``"long-crested"``)."""
    return tuple(synthesis.SEA_MODELS)


def check_sea(sea: Any) -> str:
    """Validate a sea model name (:func:`sea_models`); return it."""
    known = sea_models()
    if not isinstance(sea, str) or sea not in known:
        raise ValueError(f"unknown sea {sea!r}; known: {known}")
    return sea


def _is_one(r: Any) -> bool:
    return isinstance(r, (MotionRecord, str, os.PathLike))


def _entries(value: Any, where: str) -> list[Any]:
    """The records or paths of one pool (a list, or a single record or path), type-checked."""
    if _is_one(value):
        return [value]
    if isinstance(value, Mapping) or not isinstance(value, Sequence):
        raise ValueError(
            f"{where} must be a list of MotionRecords or paths, got {type(value).__name__}"
        )
    items = list(value)
    if not items:
        raise ValueError(f"{where} is empty")
    for i, r in enumerate(items):
        if not _is_one(r):
            raise ValueError(
                f"{where}[{i}] must be a MotionRecord or a path, got {type(r).__name__}"
            )
    return items


def _identity(r: Any) -> tuple:
    if isinstance(r, MotionRecord):
        return ("record", id(r))
    return ("path", os.path.realpath(os.fspath(r)))


def _split_entries(records: Mapping[Any, Any]) -> dict[str, list[Any]]:
    """A ``{split: [...]}`` mapping checked (keys, entries, no record in two splits)."""
    if not records:
        raise ValueError(f"records is an empty mapping; {_NAMING_HINT}")
    out: dict[str, list[Any]] = {}
    for key in records:
        if key not in RECORD_SPLITS:
            extra = " ('all' means every split: it is not a key)" if key == "all" else ""
            raise ValueError(
                f"records has an unknown split key {key!r}{extra}; keys: {RECORD_SPLITS}"
            )
        out[key] = _entries(records[key], f"records[{key!r}]")
    seen: dict[tuple, str] = {}
    for key in RECORD_SPLITS:
        for i, r in enumerate(out.get(key, ())):
            ident = _identity(r)
            where = f"records[{key!r}][{i}]"
            first = seen.setdefault(ident, where)
            if first != where and not first.startswith(f"records[{key!r}]"):
                raise ValueError(
                    f"{where} is the same record as {first}: a record belongs to one split only"
                )
    return {key: out[key] for key in RECORD_SPLITS if key in out}


def check_records(records: Any, split: str = DEFAULT_SPLIT) -> None:
    """Validate the ``records`` setting together with ``split`` (without loading any file).

    ``ValueError`` for a bad split, an empty or mistyped pool, an unknown mapping key, a record
    in two splits, a mapping without the requested split, or a named split (other than the
    default, or ``"all"``) asked of a plain list.
    """
    check_split(split)
    if records is None:
        return
    if isinstance(records, Mapping):
        pools = _split_entries(records)
        if split != "all" and split not in pools:
            raise ValueError(
                f"split={split!r} is not in records (its splits: {tuple(pools)}); give "
                f"records[{split!r}] or choose split from {(*pools, 'all')}"
            )
        return
    _entries(records, "records")
    if split not in (DEFAULT_SPLIT, "all"):
        raise ValueError(
            f"split={split!r} does not apply to a plain list of records (one pool: the env "
            f"replays all of them); leave split at its default or use 'all', or "
            f"{_NAMING_HINT}"
        )


def _load(entries: list[Any], where: str) -> list[MotionRecord]:
    out = []
    for i, r in enumerate(entries):
        if isinstance(r, MotionRecord):
            out.append(r)
        else:
            from deck_env.motion import load_motion

            try:
                out.append(load_motion(r))
            except ValueError as exc:
                raise ValueError(f"{where}[{i}] ({os.fspath(r)}): {exc}") from None
    return out


def _disk_store(cache: Any, settings: Mapping[str, Any]) -> Any:
    """``scone_like_set``'s ``store``: a synthesised record from the disk cache ``cache`` (a
    :class:`deck_env.forecasts.cache.ForecastCache`), else made and written there. The record is
    the project's motion NPZ (:func:`deck_env.motion.save_motion`, loaded without pickle) keyed
    by its condition, realization, the synthesis ``settings`` and the synthesis code's version;
    a JSON beside it holds its fingerprint, so an edited or truncated file is rebuilt (logged),
    never used."""
    import contextlib
    import dataclasses
    import logging

    from deck_env.motion import load_motion, save_motion
    from predictor._lib.jsonable import to_jsonable

    log = logging.getLogger("deck_env.records")
    hull = settings.get("hull")
    what_settings = dict(settings, hull=hull if isinstance(hull, str)
                         else to_jsonable(dataclasses.asdict(hull)))

    def store(condition: str, realization: int, make: Any) -> MotionRecord:
        what = {"condition": condition, "realization": int(realization), **what_settings}
        path, key = cache.path(f"{condition}-{realization}-record", what, None,
                               ("deck_env.motion.synthesis",))
        meta = path.with_name(f"record-{path.stem}.json")
        fingerprint = cache.load_json(meta, key, "fingerprint")
        if fingerprint is not None and path.exists():
            try:
                rec = load_motion(path)
            except (OSError, ValueError) as exc:
                rec, why = None, str(exc)
            else:
                why = "its fingerprint does not match"
            if rec is not None and rec.fingerprint() == fingerprint:
                with contextlib.suppress(OSError):
                    os.utime(path)  # recently used (the eviction order)
                return rec
            log.warning("cached record %s is corrupt (%s); synthesising it again", path, why)
        rec = make()
        try:
            save_motion(rec, path, fmt="npz")  # atomic
        except OSError as exc:
            log.warning("could not write cache file %s: %s", path, exc)
        else:
            cache.save_json(meta, key, "fingerprint", rec.fingerprint())
        return rec

    return store


def _require_dofs(records: list[MotionRecord], labels: list[str]) -> None:
    for r, label in zip(records, labels, strict=True):
        try:
            r.require(*REQUIRED_DOFS)
        except ValueError as exc:
            raise ValueError(f"{label} cannot be used by DeckLanding: {exc}") from None


def records_for_split(
    records: Sequence[Any] | Mapping[str, Any] | None,
    split: str,
    conditions: Sequence[str] = ("moderate",),
    hull: Any = "ddg51",
    duration_s: float = 1800.0,
    sea: str = DEFAULT_SEA,
    cache: Any = None,
) -> list[MotionRecord]:
    """The records of the named ``split`` (a key of :data:`SPLITS`) of a ``records`` setting.

    Use it with an env's own settings to get another split than the one the env replays, e.g.
    ``records_for_split(cfg.records, "train", cfg.conditions, cfg.hull, cfg.record_duration_s,
    sea=cfg.sea)`` to fit on train, ``"validation"`` to calibrate or select.

    - ``records=None``: the synthesised set of ``conditions`` (``hull``, ``duration_s``, the sea
      model ``sea``) for the realizations ``SPLITS[split]``, condition-major; memoised in
      memory, and on disk in ``cache`` when given (a
      :class:`deck_env.forecasts.cache.ForecastCache`: a record loads in a tenth of a second
      where it takes seconds to synthesise).
    - a mapping ``{split: [...]}``: the records of that key (``"all"``: of every key given, in
      the order of :data:`RECORD_SPLITS`); ``ValueError`` when the key is missing.
    - a plain list: one pool without splits, so only ``split="all"`` (the whole list) is
      answered; any other split raises a ``ValueError`` saying how to name each record's split.

    Paths are loaded with :func:`deck_env.motion.load_motion`. Every record must have heave, roll
    and pitch (``ValueError`` otherwise).
    """
    check_split(split)
    check_sea(sea)
    if records is None:
        conds = check_split_and_conditions(split, conditions)
        from deck_env.motion import scone_like_set

        out = list(
            scone_like_set(
                conditions=conds, realizations=SPLITS[split], duration=duration_s, hull=hull,
                sea=sea, store=None if cache is None else _disk_store(
                    cache, {"duration_s": float(duration_s), "hull": hull, "sea": sea}),
            )
        )
        labels = [
            f"synthetic record ({r.metadata.condition}, realization {r.metadata.realization})"
            for r in out
        ]
    elif isinstance(records, Mapping):
        pools = _split_entries(records)
        keys = tuple(pools) if split == "all" else (split,)
        if split != "all" and split not in pools:
            raise ValueError(
                f"records has no {split!r} split (its splits: {tuple(pools)}); give "
                f"records[{split!r}]"
            )
        out, labels = [], []
        for key in keys:
            loaded = _load(pools[key], f"records[{key!r}]")
            out += loaded
            labels += [f"records[{key!r}][{i}]" for i in range(len(loaded))]
    else:
        entries = _entries(records, "records")
        if split != "all":
            raise ValueError(
                f"records is a plain list (one pool, no splits), so its {split!r} split is "
                f"unknown; {_NAMING_HINT}"
            )
        out = _load(entries, "records")
        labels = [f"record {i}" for i in range(len(out))]
    _require_dofs(out, labels)
    return out


def resolve_records(
    records: Sequence[Any] | Mapping[str, Any] | None,
    *,
    split: str = DEFAULT_SPLIT,
    conditions: Sequence[str] = ("moderate",),
    hull: Any = "ddg51",
    duration_s: float = 1800.0,
    sea: str = DEFAULT_SEA,
    cache: Any = None,
) -> list[MotionRecord]:
    """The records an env replays: those of ``split`` (:func:`records_for_split`, ``cache`` its
    disk cache of synthesised records); for a plain list, all of them (``split`` must then be
    the default or ``"all"``, :func:`check_records`). ``sea`` applies to the synthesised set
    (``records=None``) only.
    """
    check_records(records, split)
    if records is not None and not isinstance(records, Mapping):
        split = "all"  # a plain list is one pool
    return records_for_split(records, split, conditions, hull, duration_s, sea=sea, cache=cache)
