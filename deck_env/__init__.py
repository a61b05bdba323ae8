"""deck_env: six-DOF deck-motion records and the DeckLanding Gymnasium environment.

``import deck_env`` registers ``DeckLanding-v0`` with Gymnasium:
``gymnasium.make("DeckLanding-v0")`` or ``gymnasium.make("deck_env:DeckLanding-v0")``.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from deck_env.approach import ApproachModel, LandingGeometry, LandingLimits, Rewards
from deck_env.config import DeckLandingConfig
from deck_env.observation import ObservationLayout
from deck_env.touchdown import OUTCOMES, SAFE_LANDING_OUTCOMES, UNSAFE_OUTCOMES

ENV_ID = "DeckLanding-v0"

if ENV_ID not in registry:  # guard against double registration (re-import, reload)
    register(id=ENV_ID, entry_point="deck_env.env:DeckLandingEnv")


def __getattr__(name: str):  # lazy: importing the env module pulls in matplotlib-free gym code
    if name == "DeckLandingEnv":
        from deck_env.env import DeckLandingEnv

        return DeckLandingEnv
    raise AttributeError(f"module 'deck_env' has no attribute {name!r}")


__all__ = [
    "ENV_ID",
    "OUTCOMES",
    "SAFE_LANDING_OUTCOMES",
    "UNSAFE_OUTCOMES",
    "ApproachModel",
    "DeckLandingConfig",
    "DeckLandingEnv",
    "LandingGeometry",
    "LandingLimits",
    "ObservationLayout",
    "Rewards",
]
