"""agents: landing-decision agents, Stable-Baselines3 policies and the evaluation harness.

Agents act through ``act(obs) -> int`` (0 continue, 1 wave off; in the rotorcraft env 0 hold or
continue, 1 land now or abort) with ``reset(seed)`` and ``bind(env)`` hooks (:mod:`agents.base`).
``agents.evaluate`` runs one on fixed, published seeds (:data:`agents.evaluation.TEST_SEEDS`) of
the test split of ``DeckLanding-v0`` or, with ``env_id="DeckLandingRotorcraft-v0"``, of the
rotorcraft env, and summarises the outcomes. ``ThresholdAgent``, ``OracleAgent``, ``AlwaysLand``
and ``RandomAgent`` act in both envs; ``EnergyIndexAgent`` (the rotorcraft's fielded
current-state baseline) in the rotorcraft's, ``CurrentStateThresholdAgent`` in the fixed-wing's.
"""

from __future__ import annotations

from predictor._lib.lazy import lazy_attributes

#: Public name -> module it lives in (imported on first use, so ``import agents`` and the
#: ``deck-landing`` command's start-up stay cheap).
_EXPORTS: dict[str, str] = {
    "CONTINUE": "agents.base",
    "WAVE_OFF": "agents.base",
    "Agent": "agents.base",
    "AlwaysLand": "agents.baselines",
    "CurrentStateThresholdAgent": "agents.baselines",
    "RandomAgent": "agents.baselines",
    "ThresholdAgent": "agents.baselines",
    "EnergyIndexAgent": "agents.energy_index",
    "SUMMARY_KEYS": "agents.evaluation",
    "TEST_SEEDS": "agents.evaluation",
    "TRAIN_SEEDS": "agents.evaluation",
    "VALIDATION_SEEDS": "agents.evaluation",
    "Costs": "agents.evaluation",
    "EpisodeRecord": "agents.evaluation",
    "EvaluationResult": "agents.evaluation",
    "evaluate": "agents.evaluation",
    "METRICS": "agents.metrics",
    "Metric": "agents.metrics",
    "OracleAgent": "agents.oracle",
    "RiskAwareAgent": "agents.risk_aware",
}


__getattr__ = lazy_attributes(__name__, _EXPORTS)

__all__ = ["__version__", *sorted(_EXPORTS)]
