"""The threshold agent of a predictor: ``threshold_agent("ar")``; for ``"none"`` the
current-state variant (the fixed-wing env) or the Energy Index agent (the rotorcraft env)."""

from __future__ import annotations

from typing import Any

from deck_env import ENV_ID, ROTORCRAFT_ENV_ID


def threshold_agent(predictor: str, env_id: str = ENV_ID, **params: Any) -> Any:
    """The threshold agent for a predictor: for ``"none"`` the current-state variant (the
    fixed-wing env) or the Energy Index agent (the rotorcraft env)."""
    from agents.baselines import CurrentStateThresholdAgent, ThresholdAgent
    from agents.energy_index import EnergyIndexAgent
    from agents.evaluation import check_env_id

    if predictor == "none" and check_env_id(env_id) == ROTORCRAFT_ENV_ID:
        bad = sorted(set(params) - {"margin", "max_sink_rate", "max_roll", "max_pitch"})
        if bad:
            raise ValueError(f"the Energy Index agent (predictor 'none' in the rotorcraft env) "
                             f"has no parameter(s) {bad}: it uses no forecast and never aborts")
        return EnergyIndexAgent(**params)
    cls = CurrentStateThresholdAgent if predictor == "none" else ThresholdAgent
    return cls(**params)
