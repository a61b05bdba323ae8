"""Throughput of DeckLanding-v0 under Stable-Baselines3's vector envs (for the env benchmark).

Lives in ``agents`` because ``deck_env`` does not depend on Stable-Baselines3;
``scripts/benchmark_env.py`` hands :func:`sb3_vector_speeds` to
:func:`deck_env.benchmarks.env.run` as ``vector_extra``.
"""

from __future__ import annotations

from typing import Any

from deck_env.benchmarks.env import (
    VECTOR_N_ENVS,
    vector_env_kwargs,
    vector_n_steps,
    vector_steps_per_s,
)


def sb3_vector_speeds(record: Any, cache_dir: str, quick: bool) -> dict[str, float]:
    """Steps per second (all sub-envs) of SB3 ``DummyVecEnv`` and ``SubprocVecEnv``
    (forkserver), cached fast-sine forecasts, the same policy as the Gymnasium timings."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    kw = vector_env_kwargs(record, cache_dir)
    n = vector_n_steps(quick)
    res: dict[str, float] = {}
    for name, cls, vkw in (("DummyVecEnv", DummyVecEnv, {}),
                           ("SubprocVecEnv forkserver", SubprocVecEnv,
                            {"start_method": "forkserver"})):
        venv = make_vec_env("deck_env:DeckLanding-v0", n_envs=VECTOR_N_ENVS, vec_env_cls=cls,
                            vec_env_kwargs=vkw, env_kwargs=kw)
        res[f"SB3 {name} ({VECTOR_N_ENVS} envs)"] = vector_steps_per_s(venv, n)
    return res
