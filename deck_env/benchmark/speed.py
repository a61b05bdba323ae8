"""Speed of DeckLanding-v0: precompute, cached and live steps per second, vector envs."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from deck_env.benchmark.common import make_env

#: Targets (issue 10): precompute of one 30-minute record with a default predictor [s], cached
#: steps per second through ``gymnasium.make``, live steps per second.
TARGET_PRECOMPUTE_S = 3.0
TARGET_CACHED_STEPS_S = 100_000.0
TARGET_LIVE_STEPS_S = 1_000.0
#: Target (issue 19): synthesis of one 30-minute 20 Hz record, short-crested default [s].
TARGET_SYNTHESIS_S = 1.0
VECTOR_N_ENVS = 2


#: Step rates are the median over this many consecutive chunks of a run (a transient slowdown
#: of this shared machine moves one chunk, not the figure).
STEP_CHUNKS = 3


def run_steps(env: Any, n_steps: int, p_wave: float, seed: int = 0,
              chunks: int = STEP_CHUNKS) -> tuple[float, float]:
    """Steps per second of a policy waving off at random on ``p_wave`` of steps, resets
    included: ``(per wall-clock second, per CPU second of this process)``, each the median
    over ``chunks`` consecutive equal chunks of the ``n_steps``."""
    rng = np.random.default_rng(seed)
    actions = (rng.random(n_steps) < p_wave).astype(np.int64)
    env.reset(seed=seed)
    walls, cpus = [], []
    for part in np.array_split(actions, max(1, int(chunks))):
        t0, c0 = time.perf_counter(), time.process_time()
        for a in part:
            _, _, term, trunc, _ = env.step(int(a))
            if term or trunc:
                env.reset()
        walls.append(part.size / (time.perf_counter() - t0))
        cpus.append(part.size / max(time.process_time() - c0, 1e-9))
    return float(np.median(walls)), float(np.median(cpus))


#: Precompute timings are the median of this many runs (single runs of a few seconds vary
#: from run to run on a shared machine).
PRECOMPUTE_REPEATS = 3


def synthesis_time(sea: str, repeats: int = PRECOMPUTE_REPEATS, duration: float = 1800.0
                   ) -> tuple[float, float]:
    """``(wall, CPU)`` seconds to synthesise one ``duration``-second moderate record of the sea
    model ``sea`` (20 Hz, six DOFs with velocities and accelerations): medians of ``repeats``
    runs, each a different realization (no memo: :func:`deck_env.motion.synthesize`)."""
    from deck_env.motion import synthesize

    walls, cpus = [], []
    for r in range(max(1, int(repeats))):
        t0, c0 = time.perf_counter(), time.process_time()
        synthesize("moderate", r, duration=duration, sea=sea)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return float(np.median(walls)), float(np.median(cpus))


def precompute_time(record: Any, predictor: str, repeats: int = PRECOMPUTE_REPEATS,
                    **kw: Any) -> tuple[float, float]:
    """``(wall, CPU)`` seconds to compute one record's forecast tables (no table cache; the
    shrinkage weights, fitted once per condition, come from the cache directory): the medians
    of ``repeats`` runs, each on a fresh env."""
    train = kw.pop("train", [])
    walls, cpus = [], []
    for _ in range(max(1, int(repeats))):
        env = make_env(records={"test": [record], "train": train}, split="test",
                       predictor=predictor, use_cache=False, progress=False, **kw)
        u = env.unwrapped
        u.forecast_source.channel_weights(record, u.forecast_spec)  # fit or load them first
        t0, c0 = time.perf_counter(), time.process_time()
        u.prepare()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        env.close()
    return float(np.median(walls)), float(np.median(cpus))


def weight_fit_time(record: Any, train: list[Any], predictor: str, cache_dir: str
                    ) -> tuple[float, float]:
    """``(wall, CPU)`` seconds to fit a shrunk predictor's weights on the train records (an
    empty cache directory: once per condition, then cached)."""
    env = make_env(records={"test": [record], "train": train}, split="test", predictor=predictor,
                   use_cache=False, cache_dir=cache_dir, progress=False)
    u = env.unwrapped
    t0, c0 = time.perf_counter(), time.process_time()
    u.forecast_source.channel_weights(record, u.forecast_spec)
    return time.perf_counter() - t0, time.process_time() - c0


def speed_records(quick: bool) -> dict[str, list[Any]]:
    """The records the speed section measures on: ``{"test": [moderate realization 3, 30
    minutes], "train": [the moderate train records]}`` (quick: one 20-minute train record)."""
    from deck_env.motion import scone_like_set
    from deck_env.records import SPLITS

    test = scone_like_set(conditions=("moderate",), realizations=(SPLITS["test"][0],))
    train = scone_like_set(conditions=("moderate",), realizations=SPLITS["train"])
    if quick:
        train = [r.window(r.time[0], r.time[0] + 1200.0) for r in train[:1]]
    return {"test": test, "train": train}


def speed_section(records: dict[str, list[Any]], cache_dir: str, quick: bool
                  ) -> dict[str, Any]:
    """Every speed figure of the report (see the module docstring) on ``records`` (from
    :func:`speed_records`)."""
    import tempfile

    record, train = records["test"][0], list(records["train"])

    out: dict[str, Any] = {"record_duration_s": record.duration}
    for sea in ("short-crested", "long-crested"):
        out[f"synthesis_{sea}_s"] = synthesis_time(sea, 1 if quick else 5, record.duration)
    with tempfile.TemporaryDirectory() as empty:
        out["weights_sine_s"] = weight_fit_time(record, train, "sine", empty)
    reps = 1 if quick else PRECOMPUTE_REPEATS
    out["precompute_repeats"] = reps
    for pred in ("sine", "ar", "sine-raw"):
        out[f"precompute_{pred}_s"] = precompute_time(record, pred, reps, train=train,
                                                      cache_dir=cache_dir)
    out["precompute_sine_update_2s_s"] = precompute_time(record, "sine", reps, train=train,
                                                         cache_dir=cache_dir,
                                                         forecast_update_s=2.0)
    # paper mode: on a 5-minute slice (quick: 2.5 min), scaled to the 30-minute record
    sl = record.window(record.time[0], record.time[0] + (150.0 if quick else 300.0))
    t = precompute_time(sl, "sine-paper", repeats=1, history_s=50.0)  # 3-4 s, once
    n_sl = make_env(records=[sl], predictor="none", use_cache=False,
                    history_s=50.0).unwrapped.scenario(0).grid.n_k
    n_full = make_env(records=[record], predictor="none", use_cache=False,
                      history_s=50.0).unwrapped.scenario(0).grid.n_k
    out["precompute_paper_slice_s"] = t
    out["precompute_paper_slice_duration_s"] = sl.duration
    out["precompute_paper_est_s"] = (t[0] * n_full / n_sl, t[1] * n_full / n_sl)

    n = 20_000 if quick else 100_000
    kw = dict(records={"test": [record], "train": train}, split="test", cache_dir=cache_dir,
              progress=False)
    env = make_env(predictor="sine", **kw)
    env.unwrapped.prepare()
    for p in (0.05, 0.0):
        out[f"cached_steps_s_p{p:g}"] = run_steps(env, n, p)
        out[f"cached_steps_s_unwrapped_p{p:g}"] = run_steps(env.unwrapped, n, p)
    n_live = 1_000 if quick else 12_000
    for p in (0.0, 0.05):
        env = make_env(predictor="sine", forecast_mode="live", **kw)
        run_steps(env, n_live, p, seed=1)  # the first visit of the record (its precompute)
        out[f"live_steps_s_p{p:g}"] = run_steps(env, n_live, p)
    out["vector"] = vector_speeds(records, cache_dir, quick)
    return out


def vector_steps_per_s(envs: Any, n_steps: int, n_envs: int = VECTOR_N_ENVS) -> float:
    """Environment steps per second (all sub-envs) of a Gymnasium or SB3 vector env driven by a
    policy waving off at random (5 % of steps); closes ``envs``."""
    if hasattr(envs, "seed") and not hasattr(envs, "single_observation_space"):
        envs.seed(0)  # SB3 VecEnv
        envs.reset()
    else:
        envs.reset(seed=0)
    rng = np.random.default_rng(0)
    acts = (rng.random((n_steps, n_envs)) < 0.05).astype(np.int64)
    t0 = time.perf_counter()
    for a in acts:
        envs.step(a)
    dt = time.perf_counter() - t0
    envs.close()
    return n_steps * n_envs / dt


def vector_env_kwargs(records: dict[str, list[Any]], cache_dir: str) -> dict[str, Any]:
    """``gymnasium.make`` kwargs of the vector-env timings (cached shrunk-sine forecasts) on
    ``records`` (from :func:`speed_records`)."""
    return dict(records={"test": list(records["test"]), "train": list(records["train"])},
                split="test", predictor="sine", cache_dir=cache_dir, progress=False)


def vector_n_steps(quick: bool) -> int:
    return 2_000 if quick else 10_000


def vector_speeds(records: dict[str, list[Any]], cache_dir: str, quick: bool
                  ) -> dict[str, float]:
    """Steps per second (all sub-envs) of ``gymnasium.make_vec``, sync and async, cached sine.

    (The SB3 vector envs are timed by :func:`agents.benchmark.vec_speed.sb3_vector_speeds`, which
    adds them to the results: ``deck_env`` does not depend on Stable-Baselines3.)"""
    import gymnasium as gym

    kw = vector_env_kwargs(records, cache_dir)
    n = vector_n_steps(quick)
    res: dict[str, float] = {}
    for mode in ("sync", "async"):
        envs = gym.make_vec("deck_env:DeckLanding-v0", num_envs=VECTOR_N_ENVS,
                            vectorization_mode=mode, **kw)
        res[f"gymnasium make_vec {mode} ({VECTOR_N_ENVS} envs)"] = vector_steps_per_s(envs, n)
    return res
