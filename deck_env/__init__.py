"""deck_env: six-DOF deck-motion records and the DeckLanding Gymnasium environments.

``import deck_env`` registers ``DeckLanding-v0`` (a fixed-wing aircraft's approach: continue or
wave off) and ``DeckLandingRotorcraft-v0`` (a helicopter's or VTOL UAV's recovery on the DDG:
when to call "land now") with Gymnasium: ``gymnasium.make("DeckLanding-v0")`` or
``gymnasium.make("deck_env:DeckLanding-v0")``, likewise for the rotorcraft. The public names
below are imported on first use, so ``import deck_env`` (and light modules such as
``deck_env.touchdown``) stay cheap.
"""

from __future__ import annotations

import importlib

from gymnasium.envs.registration import register, registry

from predictor._lib.lazy import lazy_attributes

ENV_ID = "DeckLanding-v0"
ROTORCRAFT_ENV_ID = "DeckLandingRotorcraft-v0"
#: Registered id -> ``"module:Config"`` of its settings (for tools that check settings without
#: building an env).
ENV_CONFIGS: dict[str, str] = {
    ENV_ID: "deck_env.config:DeckLandingConfig",
    ROTORCRAFT_ENV_ID: "deck_env.rotorcraft.config:RotorcraftConfig",
}

if ENV_ID not in registry:  # guard against double registration (re-import, reload)
    register(id=ENV_ID, entry_point="deck_env.env:make_deck_landing")
if ROTORCRAFT_ENV_ID not in registry:
    register(id=ROTORCRAFT_ENV_ID,
             entry_point="deck_env.rotorcraft.env:make_deck_landing_rotorcraft")


def config_class(env_id: str) -> type:
    """The settings class of a registered env id (``"deck_env:"`` prefix allowed);
    ``ValueError`` for another id."""
    key = str(env_id).removeprefix("deck_env:")
    if key not in ENV_CONFIGS:
        raise ValueError(f"unknown env id {env_id!r}; known: {sorted(ENV_CONFIGS)}")
    module, name = ENV_CONFIGS[key].split(":")
    return getattr(importlib.import_module(module), name)

#: Public name -> module it lives in.
_EXPORTS: dict[str, str] = {
    "ApproachModel": "deck_env.approach",
    "LandingGeometry": "deck_env.approach",
    "LandingLimits": "deck_env.approach",
    "Rewards": "deck_env.approach",
    "DeckLandingConfig": "deck_env.config",
    "DeckLandingEnv": "deck_env.env",
    "DeckLandingRotorcraftEnv": "deck_env.rotorcraft.env",
    "RotorcraftConfig": "deck_env.rotorcraft.config",
    "ObservationLayout": "deck_env.observation",
    "Scenario": "deck_env.scenario",
    "BOLTER_OUTCOMES": "deck_env.touchdown",
    "OUTCOMES": "deck_env.touchdown",
    "SAFE_LANDING_OUTCOMES": "deck_env.touchdown",
    "UNSAFE_OUTCOMES": "deck_env.touchdown",
}


__getattr__ = lazy_attributes(__name__, _EXPORTS)

__all__ = ["ENV_CONFIGS", "ENV_ID", "ROTORCRAFT_ENV_ID", "__version__", "config_class",
           *sorted(_EXPORTS)]
