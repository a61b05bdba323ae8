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

from agents.base import CONTINUE, WAVE_OFF, Agent
from agents.baselines import AlwaysLand, CurrentStateThresholdAgent, RandomAgent, ThresholdAgent
from agents.energy_index import EnergyIndexAgent
from agents.evaluation import (
    SUMMARY_KEYS,
    TEST_SEEDS,
    TRAIN_SEEDS,
    VALIDATION_SEEDS,
    Costs,
    EpisodeRecord,
    EvaluationResult,
    evaluate,
)
from agents.oracle import OracleAgent
from agents.risk_aware import RiskAwareAgent
from predictor._lib.provenance import package_version

#: The installed ``deck-landing`` version (``"unknown"`` when not installed).
__version__ = package_version()

__all__ = [
    "__version__",
    "CONTINUE",
    "SUMMARY_KEYS",
    "TEST_SEEDS",
    "VALIDATION_SEEDS",
    "TRAIN_SEEDS",
    "WAVE_OFF",
    "Agent",
    "AlwaysLand",
    "Costs",
    "CurrentStateThresholdAgent",
    "EnergyIndexAgent",
    "EpisodeRecord",
    "EvaluationResult",
    "OracleAgent",
    "RandomAgent",
    "RiskAwareAgent",
    "ThresholdAgent",
    "evaluate",
]
