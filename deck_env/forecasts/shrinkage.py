"""Per-lead shrinkage weights of the env's predictors, fitted on the train split and cached.

The built-in ``"sine"`` and ``"ar"`` forecast ``m + w(L) (f(L) - m)`` per channel
(:class:`predictor.ShrunkPredictor`): the base forecast ``f`` blended toward the window mean
``m`` with a weight per lead ``L`` fitted by least squares, clipped to ``[0, 1]``
(:func:`predictor.fit_shrinkage`), on the *train* split's records of the same sea condition, the
base run in real time exactly as the env runs it (fitted once, updated every decision step). A
weight never looks at the validation or test split. Weights are fitted once per (predictor,
channel, condition, train records, settings, code version) and cached as JSON in the project's
cache (:class:`~deck_env.forecasts.cache.ForecastCache`: no pickle, atomic writes, ``deck-landing
cache clear``), so the env's forecast cache key holds the weights themselves.

Where no train records exist (a plain ``records=[...]`` list of the user's has no splits) the
predictors learn their weights *online* from each record's own matured forecasts as the record
goes by (``ShrunkPredictor(..., online=True)``), starting from a prior per predictor
(:data:`ONLINE_PRIORS`: a weight decaying with the lead for the sine summations, the unshrunk
forecast for the AR), and the env logs it;
pass ``records={"train": [...], ...}`` to fit weights on your own train records instead.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from deck_env.motion.record import MotionRecord
from predictor._lib.jsonable import to_jsonable
from predictor._lib.progress import log_steps
from predictor.shrinkage import ShrunkPredictor, decaying_prior, fit_shrinkage

log = logging.getLogger(__name__)

__all__ = ["CODE_ROOTS", "ONLINE_PRIORS", "ONLINE_PRIOR_DEFAULT", "SHRINK_LEADS_S", "Shrinkage",
           "online_prior"]

#: Leads [s] at which the weights are fitted (linear in between, constant beyond 20 s): the
#: observation's leads and the touchdown horizon of the groove.
SHRINK_LEADS_S: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0,
                                     20.0)


#: Online weights (records without a train split) start from a prior per built-in predictor:
#: ``(decay_s, prior_origins)``, the prior weight ``exp(-L / decay_s)`` at lead ``L``
#: (:func:`predictor.decaying_prior`; ``None``: 1, the unshrunk forecast) worth
#: ``prior_origins`` matured origins (``predictor.ShrunkPredictor``). Chosen on the VALIDATION
#: split (realizations 5-6, low / moderate / high, heave / roll / pitch, 600 s of real-time
#: origins each; decay 4, 6, 8, 12, 20 s or flat x 20, 60, 120 origins): the fewest (series,
#: lead) points whose 95 % skill interval lies below the 50 s window mean's, then the highest
#: mean skill 1-20 s. sine: flat/20 15 such points (mean skill .201), 8 s/20 2 (.230); sine-long:
#: flat/20 11 (.277), 8 s/120 5 (.276); ar: flat/120 0 (.438; 8 s/20 1, .429).
ONLINE_PRIORS: dict[str, tuple[float | None, float]] = {
    "sine": (8.0, 20.0), "sine-long": (8.0, 120.0), "ar": (None, 120.0)}
#: The prior of any other predictor (a user's): the sine's, the cautious one (*assumed*).
ONLINE_PRIOR_DEFAULT: tuple[float | None, float] = (8.0, 20.0)


def online_prior(name: str | None) -> tuple[float | None, float]:
    """``(decay_s, prior_origins)`` of the online weights of the predictor called ``name``."""
    return ONLINE_PRIORS.get(name or "", ONLINE_PRIOR_DEFAULT)

#: Modules whose source decides the weights (with the base predictor's: the cache's code
#: version, :meth:`deck_env.forecasts.cache.ForecastCache.path`).
CODE_ROOTS: tuple[str, ...] = ("deck_env.forecasts", "deck_env.forecasts.shrinkage")


@dataclasses.dataclass
class Shrinkage:
    """Shrinkage weights for a source's channels, from the train records of each condition.

    ``train_records(condition)`` gives the train split's records of a sea condition (empty when
    there are none); ``cache`` (a :class:`~deck_env.forecasts.cache.ForecastCache`; ``None``: in
    memory only) holds the fitted weights.
    """

    train_records: Callable[[str | None], Sequence[MotionRecord]]
    cache: Any = None
    leads_s: tuple[float, ...] = SHRINK_LEADS_S
    _memo: dict[str, dict[str, tuple[float, ...]] | None] = dataclasses.field(
        default_factory=dict, repr=False)

    def weights(self, source: Any, series_of: Callable[[MotionRecord], dict[str, Any]],
                fs: float, window_s: float, step_s: float, condition: str | None,
                channels: str | None = None) -> dict[str, tuple[float, ...]] | None:
        """``{channel: weights at leads_s}`` for the (unshrunk) predictor of ``source`` (a
        :class:`~deck_env.forecasts.sources.PredictorForecasts`) on records of ``condition``,
        or ``None`` without train records. ``series_of(record)`` gives the series of the
        ``channels`` (the ``forecast_channels`` mode, part of the key)."""
        train = list(self.train_records(condition))
        if not train:
            return None
        base_identity = source.base_identity()
        key = {"base": base_identity, "condition": condition, "channels": channels,
               "leads_s": list(self.leads_s), "window_s": window_s, "step_s": step_s, "fs": fs,
               "train": [r.fingerprint() for r in train], "format": 1}
        what = to_jsonable(key)
        memo = json.dumps(what, sort_keys=True)
        if memo in self._memo:
            return self._memo[memo]
        path = key_json = None
        if self.cache is not None:
            path, key_json = self.cache.path(
                f"shrinkage-{base_identity.get('name', 'custom')}-{condition or 'pooled'}",
                what, source, CODE_ROOTS, ".json")
        found = None if path is None else self._valid(
            path, self.cache.load_json(path, key_json, "weights"), len(self.leads_s))
        if found is None:
            log.info("fitting shrinkage weights of %s on %d train record(s) of %s",
                     base_identity.get("name"), len(train), condition or "every condition")
            per_record = [series_of(r) for r in train]
            channels = list(per_record[0])
            # one line per channel off a terminal (a bar on one): minutes of work, never silent
            steps = log_steps(((c, c) for c in channels),
                              f"shrinkage weights of {base_identity.get('name')} "
                              f"({len(train)} train records)", len(channels), True)
            found = {c: fit_shrinkage(source.predictor, [s[c] for s in per_record], fs,
                                      self.leads_s, window_s=window_s, step_s=step_s)
                     for c, _ in steps}
            if path is not None:
                self.cache.save_json(path, key_json, "weights", found)
        self._memo[memo] = found
        return found

    def online(self, base: Any, name: str | None = None) -> ShrunkPredictor:
        """``base`` shrunk with weights learned online from the record it follows (no train
        records), from the prior of the predictor called ``name`` (:data:`ONLINE_PRIORS`)."""
        decay_s, n0 = online_prior(name)
        return ShrunkPredictor(base, self.leads_s, decaying_prior(self.leads_s, decay_s),
                               online=True, prior_origins=n0)

    def online_identity(self, name: str | None = None) -> dict[str, Any]:
        """What determines online weights of the predictor called ``name`` (part of the
        tables' key)."""
        decay_s, n0 = online_prior(name)
        return {"leads_s": list(self.leads_s), "online": {
            "prior_decay_s": decay_s, "prior_origins": n0}}

    @staticmethod
    def _valid(path: Path | None, stored: Any, n_leads: int
               ) -> dict[str, tuple[float, ...]] | None:
        """Stored weights as ``{channel: weights}``, or ``None`` if missing or invalid
        (logged)."""
        if stored is None:
            return None
        try:
            weights = {str(c): tuple(float(x) for x in w) for c, w in stored.items()}
        except (ValueError, TypeError, AttributeError) as exc:
            log.warning("shrinkage weights %s are unreadable (%s); refitting", path, exc)
            return None
        if any(len(w) != n_leads or not all(0.0 <= x <= 1.0 for x in w)
               for w in weights.values()):
            log.warning("shrinkage weights %s are invalid; refitting", path)
            return None
        return weights
