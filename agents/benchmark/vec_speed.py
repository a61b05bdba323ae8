"""Throughput of DeckLanding-v0 under Stable-Baselines3's vector envs, and the env benchmark
with those rows added.

Lives in ``agents`` because ``deck_env`` does not depend on Stable-Baselines3: the env benchmark
(:mod:`deck_env.benchmark`) measures Gymnasium's vector envs, and :func:`run_env_benchmark`
adds the SB3 rows and the ``deck-landing --help`` start-up time
(:func:`agents.benchmark.startup.cli_startup_seconds`) to its results before writing the report.
"""

from __future__ import annotations

import os
from typing import Any

from agents.benchmark.startup import cli_startup_seconds
from deck_env.benchmark import (
    VECTOR_N_ENVS,
    default_cache_dir,
    measure,
    speed_records,
    vector_env_kwargs,
    vector_n_steps,
    vector_steps_per_s,
    write_report,
)
from predictor._lib.atomic_io import check_writable_file
from predictor._lib.blas import single_threaded_blas


def sb3_vector_speeds(records: dict[str, list[Any]], cache_dir: str, quick: bool
                      ) -> dict[str, float]:
    """Steps per second (all sub-envs) of SB3 ``DummyVecEnv`` and ``SubprocVecEnv``
    (forkserver), cached fast-sine forecasts, the same policy as the Gymnasium timings."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    kw = vector_env_kwargs(records, cache_dir)
    n = vector_n_steps(quick)
    res: dict[str, float] = {}
    for name, cls, vkw in (("DummyVecEnv", DummyVecEnv, {}),
                           ("SubprocVecEnv forkserver", SubprocVecEnv,
                            {"start_method": "forkserver"})):
        venv = make_vec_env("deck_env:DeckLanding-v0", n_envs=VECTOR_N_ENVS, vec_env_cls=cls,
                            vec_env_kwargs=vkw, env_kwargs=kw)
        res[f"SB3 {name} ({VECTOR_N_ENVS} envs)"] = vector_steps_per_s(venv, n)
    return res


def run_env_benchmark(quick: bool = False, output: str | os.PathLike[str] | None = None,
                      cache_dir: str | None = None) -> dict[str, Any]:
    """The env benchmark (:func:`deck_env.benchmark.measure`) plus the SB3 vector-env
    rows; writes the report to ``output`` if given."""
    if output is not None:
        check_writable_file(output, "report path")  # before the work
    cache_dir = cache_dir or default_cache_dir()
    res = measure(quick=quick, cache_dir=cache_dir)
    with single_threaded_blas():
        res["speed"]["vector"].update(sb3_vector_speeds(speed_records(quick), cache_dir, quick))
    res["speed"]["cli_startup_s"] = cli_startup_seconds(repeats=3 if quick else 5)
    if output is not None:
        write_report(res, output)
    return res
