"""The calibration of a forecast source's deck-height error on validation records (split
conformal, :mod:`deck_env.forecasts.uncertainty`, part 1).

:class:`ForecastCalibrator` keeps one calibration per (forecast source, settings, condition,
validation records, code version): in this process, and as JSON in the project's cache
(:class:`~deck_env.forecasts.cache.ForecastCache`; no pickle, atomic writes); its
:meth:`~predictor.conformal.ConformalCalibration.fingerprint` is part of the key of the forecast
tables that carry the risk arrays. The scenario builder (:mod:`deck_env.scenario`) gives it the
validation records, true and as measured.
"""

from __future__ import annotations

import json
import logging
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

from deck_env.forecasts.cache import ForecastCache, code_version, tables_for_record
from deck_env.forecasts.tables import true_deck
from deck_env.forecasts.uncertainty import CALIBRATION_SCALE, pool_residuals, residual_set
from deck_env.grid import make_grid
from deck_env.motion.record import MotionRecord
from predictor._lib.jsonable import to_jsonable
from predictor.conformal import ConformalCalibration, calibration_from_residuals

log = logging.getLogger(__name__)

__all__ = ["ForecastCalibrator"]

_FORMAT = 1
_MEMO: OrderedDict[str, ConformalCalibration] = OrderedDict()
_MEMO_SIZE = 16


class ForecastCalibrator:
    """The forecast calibrations of an env, cached in ``cache`` (``None``: in this process
    only; the validation records' tables then are computed, not cached)."""

    def __init__(self, cache: ForecastCache | None = None) -> None:
        self.cache = cache

    def calibration(self, source: Any, spec: Any, condition: str | None,
                    records: Sequence[MotionRecord], measured: Sequence[MotionRecord],
                    progress: bool | None = None) -> ConformalCalibration:
        """The calibration of ``source``'s forecast on the validation ``records`` of
        ``condition`` (``measured``: the same records as the ship's sensor measures them, what
        the forecast is made on; the key holds their fingerprints, which are the true ones'
        without sensor noise), computed or loaded from the cache. ``spec``: the table spec
        without risk arrays."""
        if not records:
            raise ValueError(f"no validation records of condition {condition!r} to calibrate "
                             f"the forecast intervals on (the 'validation' split)")
        ident = {"source": source.identity(measured[0], spec), "spec": spec.key_dict(),
                 "condition": condition, "validation": [r.fingerprint() for r in measured],
                 "scale": CALIBRATION_SCALE, "format": _FORMAT}
        what = json.loads(json.dumps(to_jsonable(ident), sort_keys=True))
        memo = json.dumps(dict(what, code=code_version(source, spec.code_roots)),
                          sort_keys=True)
        if memo in _MEMO:
            _MEMO.move_to_end(memo)
            return _MEMO[memo]
        path = key_json = None
        if self.cache is not None:
            path, key_json = self.cache.path(f"calibration-{source.name}-{condition or 'pooled'}",
                                             what, source, spec.code_roots, ".json")
        stored = None if path is None else self.cache.load_json(path, key_json, "calibration")
        try:
            cal = None if stored is None else ConformalCalibration.from_dict(stored)
        except (ValueError, KeyError, TypeError) as exc:
            log.warning("forecast calibration %s is unreadable (%s); recalibrating", path, exc)
            cal = None
        if cal is None:
            log.info("calibrating the %s forecast intervals on %d validation record(s) of %s",
                     source.name, len(records), condition or "every condition")
            sets = []
            for i, (r, m) in enumerate(zip(records, measured, strict=True)):
                grid = make_grid(r, spec)
                tables = tables_for_record(m, source, spec, grid, self.cache, progress)
                deck_z = true_deck(r, spec.geometry)[0]
                sets.append(residual_set(
                    r, tables, deck_z, spec, grid, source.window_samples(spec, grid.fs),
                    {"class": "deck_env.forecasts fc_z_lead", "params": what["source"]},
                    index=i, seen_z=None if m is r else true_deck(m, spec.geometry)[0]))
            cal = calibration_from_residuals(pool_residuals(sets), scale=CALIBRATION_SCALE)
            if path is not None:
                self.cache.save_json(path, key_json, "calibration", cal.to_dict())
        _MEMO[memo] = cal
        while len(_MEMO) > _MEMO_SIZE:
            _MEMO.popitem(last=False)
        return cal

