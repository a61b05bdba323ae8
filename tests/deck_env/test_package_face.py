"""The ``deck_env`` package face: every name of ``deck_env.__all__`` reachable (imported on first
use), an unknown one an ``AttributeError``."""

from __future__ import annotations

import pytest

import deck_env


def test_package_exports_are_lazy_but_complete():
    import importlib

    homes = {"ApproachModel": "deck_env.approach", "LandingGeometry": "deck_env.approach",
             "LandingLimits": "deck_env.approach", "Rewards": "deck_env.approach",
             "DeckLandingConfig": "deck_env.config", "DeckLandingEnv": "deck_env.env",
             "DeckLandingRotorcraftEnv": "deck_env.rotorcraft.env",
             "RotorcraftConfig": "deck_env.rotorcraft.config",
             "ObservationLayout": "deck_env.observation", "Scenario": "deck_env.scenario",
             "BOLTER_OUTCOMES": "deck_env.touchdown", "OUTCOMES": "deck_env.touchdown",
             "SAFE_LANDING_OUTCOMES": "deck_env.touchdown",
             "UNSAFE_OUTCOMES": "deck_env.touchdown"}
    eager = {"ENV_CONFIGS", "ENV_ID", "ROTORCRAFT_ENV_ID", "__version__", "config_class"}
    assert set(deck_env.__all__) == set(homes) | eager
    for name, home in homes.items():  # each lazy name is the object of its home module
        assert getattr(deck_env, name) is getattr(importlib.import_module(home), name), name
    assert deck_env.ENV_ID == "DeckLanding-v0"
    assert deck_env.ROTORCRAFT_ENV_ID == "DeckLandingRotorcraft-v0"
    assert isinstance(deck_env.__version__, str) and deck_env.__version__
    assert deck_env.config_class("deck_env:DeckLanding-v0") is deck_env.DeckLandingConfig
    with pytest.raises(AttributeError):
        deck_env.not_a_name  # noqa: B018
