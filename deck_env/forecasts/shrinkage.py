"""Per-lead shrinkage weights of the env's predictors, fitted on the train split and cached.

The built-in ``"sine"`` and ``"ar"`` forecast ``m + w(L) (f(L) - m)`` per channel
(:class:`predictor.ShrunkPredictor`): the base forecast ``f`` blended toward the window mean
``m`` with a weight per lead ``L`` fitted by least squares, clipped to ``[0, 1]``
(:func:`predictor.fit_shrinkage`), on the *train* split's records of the same sea condition, the
base run in real time exactly as the env runs it (fitted once, updated every decision step). A
weight never looks at the validation or test split. Weights are fitted once per (predictor,
channel, condition, train records, settings) and cached as JSON beside the forecast tables (no
pickle; atomic writes), so the env's forecast cache key holds the weights themselves.

Where no train records exist (a plain ``records=[...]`` list has no splits) the predictors run
unshrunk and the env logs it; pass ``records={"train": [...], ...}`` to fit weights on your own
train records.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from deck_env.motion.record import MotionRecord
from predictor import fit_shrinkage
from predictor._lib.atomic_io import atomic_write_text
from predictor._lib.jsonable import to_jsonable

log = logging.getLogger(__name__)

__all__ = ["SHRINK_LEADS_S", "Shrinkage"]

#: Leads [s] at which the weights are fitted (linear in between, constant beyond 20 s): the
#: observation's leads and the touchdown horizon of the groove.
SHRINK_LEADS_S: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0,
                                     20.0)


@dataclasses.dataclass
class Shrinkage:
    """Shrinkage weights for a source's channels, from the train records of each condition.

    ``train_records(condition)`` gives the train split's records of a sea condition (empty when
    there are none); ``cache_dir`` (``None``: in memory only) holds the fitted weights.
    """

    train_records: Callable[[str | None], Sequence[MotionRecord]]
    cache_dir: str | os.PathLike[str] | None = None
    leads_s: tuple[float, ...] = SHRINK_LEADS_S
    _memo: dict[str, dict[str, tuple[float, ...]] | None] = dataclasses.field(
        default_factory=dict, repr=False)

    def weights(self, base: Any, base_identity: dict[str, Any], series_of: Callable[
            [MotionRecord], dict[str, Any]], fs: float, window_s: float, step_s: float,
            condition: str | None) -> dict[str, tuple[float, ...]] | None:
        """``{channel: weights at leads_s}`` for ``base`` on records of ``condition``, or
        ``None`` without train records. ``series_of(record)`` gives the channels' series."""
        train = list(self.train_records(condition))
        if not train:
            return None
        key = {"base": base_identity, "condition": condition, "leads_s": list(self.leads_s),
               "window_s": window_s, "step_s": step_s, "fs": fs,
               "train": [r.fingerprint() for r in train], "format": 1}
        digest = hashlib.sha256(json.dumps(to_jsonable(key), sort_keys=True).encode()
                                ).hexdigest()[:24]
        if digest in self._memo:
            return self._memo[digest]
        path = None if self.cache_dir is None else (
            Path(self.cache_dir) / f"shrinkage-{base_identity.get('name', 'custom')}-"
            f"{condition or 'pooled'}-{digest}.json")
        found = self._load(path, key)
        if found is None:
            log.info("fitting shrinkage weights of %s on %d train record(s) of %s",
                     base_identity.get("name"), len(train), condition or "every condition")
            per_record = [series_of(r) for r in train]
            found = {c: fit_shrinkage(base, [s[c] for s in per_record], fs, self.leads_s,
                                      window_s=window_s, step_s=step_s)
                     for c in per_record[0]}
            if path is not None:
                try:
                    atomic_write_text(path, json.dumps(
                        {"key": to_jsonable(key), "weights": found}, sort_keys=True, indent=1))
                except OSError as exc:
                    log.warning("could not write shrinkage weights %s: %s", path, exc)
        self._memo[digest] = found
        return found

    @staticmethod
    def _load(path: Path | None, key: dict[str, Any]) -> dict[str, tuple[float, ...]] | None:
        if path is None or not path.exists():
            return None
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if data["key"] != to_jsonable(key):
                return None
            weights = {str(c): tuple(float(x) for x in w) for c, w in data["weights"].items()}
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            log.warning("shrinkage weights %s are unreadable (%s); refitting", path, exc)
            return None
        if any(len(w) != len(key["leads_s"]) or not all(0.0 <= x <= 1.0 for x in w)
               for w in weights.values()):
            log.warning("shrinkage weights %s are invalid; refitting", path)
            return None
        return weights
