"""agents.registry: the threshold agent of each predictor (in the rotorcraft env the Energy Index
is the "none" baseline, in the fixed-wing env the current-state agent)."""

from __future__ import annotations

import deck_env
from agents import CurrentStateThresholdAgent, EnergyIndexAgent, ThresholdAgent

ID = "DeckLandingRotorcraft-v0"


def test_the_energy_index_is_the_rotorcraft_sweeps_none_baseline():
    from agents.registry import threshold_agent

    assert isinstance(threshold_agent("none", ID, margin=0.2), EnergyIndexAgent)
    assert isinstance(threshold_agent("none", margin=0.2), CurrentStateThresholdAgent)
    assert type(threshold_agent("sine", ID)) is ThresholdAgent
    assert deck_env.ROTORCRAFT_ENV_ID == ID
