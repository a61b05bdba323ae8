"""The evaluation harness: run an agent on fixed, published seeds and summarise the outcomes.

``evaluate(agent, env_kwargs, n_episodes, seeds, env_id="DeckLanding-v0")`` runs one episode
(one recovery) per seed on the *test* split of records (``split="test"`` unless ``env_kwargs``
says otherwise) of ``DeckLanding-v0`` or ``DeckLandingRotorcraft-v0`` and returns an
:class:`EvaluationResult` with the per-episode records and a summary mapping with exactly the
keys of :data:`SUMMARY_KEYS`:

========================== ===============================================================
``safe_recovery_rate``      episodes ending in a trap / episodes (Wilson 95 %)
``unsafe_landing_rate``     episodes ending in an unsafe outcome / episodes (Wilson 95 %);
                            ``.per_landing``: unsafe outcomes / landings (trap, bolter, unsafe)
``wave_offs_per_recovery``  wave-offs / traps (bootstrap 95 %)
``bolters_per_recovery``    bolters / traps (bootstrap 95 %)
``budget_exhausted_rate``   episodes that spent the approach budget / episodes (Wilson 95 %)
``mean_time_to_recovery_s`` mean elapsed time to the trap over recovered episodes (bootstrap)
``missed_opportunity_rate`` wave-offs of approaches the oracle says would have ended in a
                            trap (a recovery thrown away) / approaches flown (Wilson 95 %)
``expected_cost``           mean per-episode cost under :class:`Costs` (bootstrap 95 %)
========================== ===============================================================

Tables, plots and JSON name and show these metrics the same way everywhere
(:mod:`agents.metrics`: one label and display unit per key; stored as fractions, shown in
percent).

The summary reads both envs' outcomes: for the rotorcraft, ``secured`` is the recovery (a
trap's place), ``aborted`` a wave-off (counted in ``wave_offs_per_recovery`` and charged the
wave-off cost), a ``timeout`` (or an abort ending after the hover budget) an exhausted budget,
and its unsafe outcomes (``hard_landing``, ``attitude_exceeded``, ``not_secured``,
``hover_contact``) landings; the rotorcraft has no bolters. Its default costs
(:func:`rotorcraft_costs`, :func:`default_costs`) charge time, ``c_time`` 0.01 per second, as
its env's default ``reward_per_second`` does (one constant,
``deck_env.rotorcraft.physics.TIME_COST_PER_S``); the fixed-wing's do not. The keys are the
same for both envs.

The oracle used for missed opportunities is ``env.unwrapped.oracle_outcome()``, queried just
before a wave-off (or an abort) is executed (evaluation only; the agent never sees it). Waving
off an approach that would have boltered is not a missed opportunity: a bolter is safe but does
not recover the aircraft either (it goes round the pattern like a wave-off, at a higher cost);
such wave-offs are counted in ``details["wave_offs_of_bolters"]``.

Seeds: three fixed, published, disjoint lists, one per data split (``deck_env.records.SPLITS``):
:data:`TRAIN_SEEDS` (``range(0, 10_000)``) for episodes on the train split (fitting, RL
training), :data:`VALIDATION_SEEDS` (``range(2_000_000, 2_010_000)``) for the validation split
(calibration and every selection step: thresholds, windows, models, hyperparameters) and
:data:`TEST_SEEDS` (``range(1_000_000, 1_100_000)``) for the test split (reports only; the
default here). Episodes are independent given their seed (``env.reset(seed=s)``,
``agent.reset(s)``), so running them on ``n_jobs`` processes and merging in seed order gives
results identical to a serial run, and a run may share one env per distinct setting between its
evaluations (:class:`EnvCache`, built once per setting).
"""

from __future__ import annotations

import contextlib
import logging
import math
import multiprocessing
import os
import sys
from collections import OrderedDict
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from agents.base import WAVE_OFF, Agent, env_kind, unwrapped
from agents.stats import Estimate, Rate, UnsafeLandingRate, check_count, estimate, rate
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID
from deck_env.rotorcraft.physics import TIME_COST_PER_S as ROTORCRAFT_TIME_COST_PER_S
from deck_env.rotorcraft.physics import UNSAFE_OUTCOMES as ROTORCRAFT_UNSAFE
from deck_env.touchdown import BOLTER_OUTCOMES, SAFE_LANDING_OUTCOMES, UNSAFE_OUTCOMES
from predictor._lib.jsonable import to_jsonable

_log = logging.getLogger(__name__)

#: Published evaluation seeds (test split, reports only): episode ``i`` uses ``TEST_SEEDS[i]``
#: (100,000: the benchmark's first-approach sample takes 70,000).
TEST_SEEDS: tuple[int, ...] = tuple(range(1_000_000, 1_100_000))
#: Seeds for episodes on the train split (fitting, RL training); disjoint from the others.
TRAIN_SEEDS: tuple[int, ...] = tuple(range(0, 10_000))
#: Seeds for episodes on the validation split (calibration, selection of thresholds, windows,
#: models and hyperparameters); disjoint from :data:`TRAIN_SEEDS` and :data:`TEST_SEEDS`.
VALIDATION_SEEDS: tuple[int, ...] = tuple(range(2_000_000, 2_010_000))

SUMMARY_KEYS: tuple[str, ...] = (
    "safe_recovery_rate",
    "unsafe_landing_rate",
    "wave_offs_per_recovery",
    "bolters_per_recovery",
    "budget_exhausted_rate",
    "mean_time_to_recovery_s",
    "missed_opportunity_rate",
    "expected_cost",
)

#: Outcome sets of the fixed-wing env (``deck_env.touchdown``), under the harness's short names.
UNSAFE = UNSAFE_OUTCOMES
SAFE_LANDING = SAFE_LANDING_OUTCOMES
#: Unsafe outcomes of either env (the rotorcraft's ``hard_landing`` and ``attitude_exceeded``
#: share the fixed-wing names; ``not_secured`` and ``hover_contact`` are its own).
ANY_UNSAFE = UNSAFE | ROTORCRAFT_UNSAFE
#: The rotorcraft's landing outcomes the fixed-wing sets do not name.
ROTORCRAFT_ONLY_LANDINGS = (ROTORCRAFT_UNSAFE | {"secured"}) - UNSAFE - SAFE_LANDING
#: Outcomes that recover the aircraft.
RECOVERY = frozenset({"trap", "secured"})
#: Outcomes that count as a wave-off.
WAVE_OFFS = frozenset({"wave_off", "aborted"})
#: The envs the harness runs (``env_id``).
ENV_IDS: tuple[str, ...] = (ENV_ID, ROTORCRAFT_ENV_ID)


@dataclass(frozen=True)
class Costs:
    """Per-episode cost ``c_unsafe * unsafe + c_waveoff * wave-offs + c_bolter * bolters +
    c_time * elapsed_s + c_budget * budget_exhausted``.

    The form is the facts file's expected cost (``c_unsafe P(unsafe) + c_waveoff E[wave-offs] +
    c_time E[time]``, "Evaluating decision policies") plus bolter and budget terms. The default
    values are *assumed* (no source gives cost ratios): they mirror the env's default rewards
    (``deck_env.approach.Rewards``: unsafe -10, wave-off -0.05, bolter -0.1, budget
    exhausted -1) with no
    separate time cost; sweep them for other cost ratios. The rotorcraft's defaults add its
    env's cost of time (:func:`rotorcraft_costs`).
    """

    c_unsafe: float = 10.0
    c_waveoff: float = 0.05
    c_bolter: float = 0.1
    c_time: float = 0.0
    c_budget: float = 1.0

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"cost {name} must be finite and >= 0, got {value}")


def rotorcraft_costs() -> Costs:
    """The rotorcraft's default costs: :class:`Costs`'s with ``c_time`` the cost of time its
    env's default ``reward_per_second`` charges (``deck_env.rotorcraft.physics.
    TIME_COST_PER_S``, 0.01 per second, *assumed*)."""
    return Costs(c_time=ROTORCRAFT_TIME_COST_PER_S)


def default_costs(env_id: str = ENV_ID) -> Costs:
    """The default costs of an env: :func:`rotorcraft_costs` for ``DeckLandingRotorcraft-v0``,
    else :class:`Costs` ``()``."""
    return rotorcraft_costs() if check_env_id(env_id) == ROTORCRAFT_ENV_ID else Costs()


@dataclass(frozen=True)
class EpisodeRecord:
    """What happened in one episode (one recovery attempt)."""

    seed: int
    outcomes: tuple[str, ...]
    #: ``oracle_outcome()`` just before each executed wave-off, in order.
    oracle_at_wave_offs: tuple[str, ...]
    elapsed_s: float
    #: elapsed time at the trap, or None when the episode did not recover.
    recovery_time_s: float | None
    terminated: bool
    truncated: bool
    total_reward: float
    n_steps: int
    #: the replayed record's index in the env (``info["record_index"]``): the cluster of the
    #: record-level bootstrap (-1: unknown, e.g. an episode saved before it was recorded)
    record_index: int = -1
    #: what always landing would give each approach flown, in order (``oracle_outcome()`` at
    #: the approach's first decision; fixed-wing only, empty for the rotorcraft): the stratum
    #: of the approach-level estimator (common random numbers make it the same for every agent)
    always_land: tuple[str, ...] = ()
    #: the harness stopped the episode after this many approaches (``run_episode``'s
    #: ``max_approaches``: a first-approach sample) before it ended; ``None``: it ran to its end.
    #: A stopped record has no episode cost (:meth:`cost` refuses it)
    stopped_after: int | None = None

    @property
    def n_approaches(self) -> int:
        """Approaches flown (the rotorcraft's attempts: aborts and landings; its hover's
        ``timeout`` is none)."""
        return len(self.outcomes) - self.outcomes.count("timeout")

    @property
    def n_wave_offs(self) -> int:
        """Wave-offs (the rotorcraft's aborts included)."""
        return self.outcomes.count("wave_off") + self.outcomes.count("aborted")

    @property
    def n_bolters(self) -> int:
        """Bolters, and touch-and-goes (wave-offs that met the deck: costed as bolters)."""
        return sum(o in BOLTER_OUTCOMES for o in self.outcomes)

    @property
    def n_landings(self) -> int:
        return sum(o in SAFE_LANDING or o in UNSAFE for o in self.outcomes) + self._rc_landings

    @property
    def _rc_landings(self) -> int:
        """Landings the fixed-wing sets do not name (the rotorcraft's secured, not secured)."""
        return sum(o in ROTORCRAFT_ONLY_LANDINGS for o in self.outcomes)

    @property
    def recovered(self) -> bool:
        return any(o in RECOVERY for o in self.outcomes)

    @property
    def unsafe(self) -> bool:
        return any(o in ANY_UNSAFE for o in self.outcomes)

    @property
    def budget_exhausted(self) -> bool:
        """Terminated without a trap or unsafe outcome: the approach budget ran out."""
        return self.terminated and not self.recovered and not self.unsafe

    @property
    def missed_opportunities(self) -> int:
        """Wave-offs of approaches that would have ended in a trap (aborts of descents that
        would have been secured)."""
        return self.oracle_at_wave_offs.count("trap") + self.oracle_at_wave_offs.count("secured")

    @property
    def first_approach_wave_off(self) -> bool:
        return bool(self.outcomes) and (self.outcomes[0] == "wave_off"
                                        or self.outcomes[0] == "aborted")

    def cost(self, costs: Costs) -> float:
        """The episode's cost; ``ValueError`` for a record the harness stopped early
        (:attr:`stopped_after`): its later approaches and budget are unknown."""
        if self.stopped_after is not None:
            raise ValueError(f"episode of seed {self.seed} was stopped after "
                             f"{self.stopped_after} approach(es) (max_approaches): it has no "
                             "episode cost; score its approaches instead")
        return (
            costs.c_unsafe * self.unsafe
            + costs.c_waveoff * self.n_wave_offs
            + costs.c_bolter * self.n_bolters
            + costs.c_time * self.elapsed_s
            + costs.c_budget * self.budget_exhausted
        )

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class EvaluationResult:
    """Per-episode records, the summary mapping (:data:`SUMMARY_KEYS`) and further details."""

    episodes: tuple[EpisodeRecord, ...]
    summary: dict[str, Rate | Estimate]
    details: dict[str, Any] = field(default_factory=dict)

    def to_dict(self, episodes: bool = False) -> dict:
        out: dict[str, Any] = {
            "summary": {k: v.to_dict() for k, v in self.summary.items()},
            "details": {
                k: (v.to_dict() if hasattr(v, "to_dict") else v) for k, v in self.details.items()
            },
        }
        if episodes:
            out["episodes"] = [e.to_dict() for e in self.episodes]
        return out


# -- summary ---------------------------------------------------------------------------------


def summarize(
    episodes: Sequence[EpisodeRecord],
    costs: Costs | None = None,
    n_boot: int = 1000,
    boot_seed: int = 0,
) -> tuple[dict[str, Rate | Estimate], dict[str, Any]]:
    """Summary mapping (exactly :data:`SUMMARY_KEYS`) and details from per-episode records."""
    costs = costs or Costs()
    eps = list(episodes)
    n = len(eps)
    if n == 0:
        raise ValueError("cannot summarise zero episodes")
    recovered = np.array([e.recovered for e in eps], dtype=float)
    unsafe = np.array([e.unsafe for e in eps], dtype=float)
    wave_offs = np.array([e.n_wave_offs for e in eps], dtype=float)
    bolters = np.array([e.n_bolters for e in eps], dtype=float)
    rec_time = np.array(
        [e.recovery_time_s if e.recovery_time_s is not None else np.nan for e in eps]
    )
    cost = np.array([e.cost(costs) for e in eps])
    n_approaches = sum(e.n_approaches for e in eps)
    n_landings = sum(e.n_landings for e in eps)
    n_unsafe_landings = sum(sum(o in ANY_UNSAFE for o in e.outcomes) for e in eps)
    n_missed = sum(e.missed_opportunities for e in eps)
    n_wave_offs = int(wave_offs.sum())

    def per_recovery(counts: np.ndarray):
        def stat(idx: np.ndarray) -> float:
            r = recovered[idx].sum()
            return float(counts[idx].sum() / r) if r > 0 else math.nan

        return stat

    def mean_time(idx: np.ndarray) -> float:
        t = rec_time[idx]
        t = t[np.isfinite(t)]
        return float(t.mean()) if t.size else math.nan

    per_episode_unsafe = rate(int(unsafe.sum()), n)
    summary: dict[str, Rate | Estimate] = {
        "safe_recovery_rate": rate(int(recovered.sum()), n),
        "unsafe_landing_rate": UnsafeLandingRate(
            **per_episode_unsafe.to_dict(), per_landing=rate(n_unsafe_landings, n_landings)
        ),
        "wave_offs_per_recovery": estimate(per_recovery(wave_offs), n, n_boot, boot_seed),
        "bolters_per_recovery": estimate(per_recovery(bolters), n, n_boot, boot_seed),
        "budget_exhausted_rate": rate(sum(e.budget_exhausted for e in eps), n),
        "mean_time_to_recovery_s": estimate(mean_time, n, n_boot, boot_seed),
        "missed_opportunity_rate": rate(n_missed, n_approaches),
        "expected_cost": estimate(lambda idx: float(cost[idx].mean()), n, n_boot, boot_seed),
    }
    outcome_counts: dict[str, int] = {}
    for e in eps:
        for o in e.outcomes:
            outcome_counts[o] = outcome_counts.get(o, 0) + 1
    details: dict[str, Any] = {
        "n_episodes": n,
        "n_approaches": n_approaches,
        "n_landings": n_landings,
        "n_wave_offs": n_wave_offs,
        "wave_off_rate": rate(n_wave_offs, n_approaches),
        "first_approach_wave_off_rate": rate(sum(e.first_approach_wave_off for e in eps), n),
        "missed_per_wave_off": rate(n_missed, n_wave_offs),
        "wave_offs_of_bolters": sum(e.oracle_at_wave_offs.count("bolter") for e in eps),
        "wave_offs_of_unsafe": sum(sum(o in ANY_UNSAFE for o in e.oracle_at_wave_offs)
                                   for e in eps),
        "truncated_rate": rate(sum(e.truncated for e in eps), n),
        "outcome_counts": dict(sorted(outcome_counts.items())),
        "mean_return": float(np.mean([e.total_reward for e in eps])),
        "costs": asdict(costs),
    }
    return summary, details


# -- running episodes ------------------------------------------------------------------------


def check_env_id(env_id: str) -> str:
    """``env_id`` without a ``"deck_env:"`` prefix, one of :data:`ENV_IDS`, else
    ``ValueError``."""
    key = str(env_id).removeprefix("deck_env:")
    if key not in ENV_IDS:
        raise ValueError(f"unknown env_id {env_id!r}; the harness runs {list(ENV_IDS)}")
    return key


def make_env(env_kwargs: Mapping[str, Any] | None = None, split: str = "test",
             env_id: str = ENV_ID) -> Any:
    """``gymnasium.make(env_id, split=split, **env_kwargs)`` (``env_kwargs`` wins)."""
    import gymnasium

    import deck_env  # noqa: F401  (registers the envs)

    kwargs = {"split": split}
    kwargs.update(dict(env_kwargs or {}))
    return gymnasium.make(check_env_id(env_id), **kwargs)


def run_episode(
    env: Any, agent: Agent, seed: int, on_step: Callable[[Any], None] | None = None,
    max_approaches: int | None = None,
) -> EpisodeRecord:
    """Run one episode of ``agent`` in ``env`` (already bound) from ``env.reset(seed=seed)``.

    ``on_step(env)`` is called after the reset and after every step (e.g. to render frames).
    The oracle outcome before a wave-off (a rotorcraft's accepted abort) is kept until the
    outcome it precedes: an abort resolves some steps after its call. ``max_approaches``: stop
    once that many approaches have ended (the record's ``stopped_after``; common random
    numbers make its approaches those of the whole episode), e.g. 1 for a first-approach
    sample at the cost of one approach.
    """
    if max_approaches is not None:
        max_approaches = check_count("max_approaches", max_approaches, minimum=1)
    base = unwrapped(env)
    rotorcraft = env_kind(env) == "rotorcraft"
    obs, info = env.reset(seed=int(seed))
    agent.reset(int(seed))
    if on_step is not None:
        on_step(env)
    always = [] if rotorcraft else [base.oracle_outcome()]
    outcomes: list[str] = []
    oracle_at: list[str] = []
    total = 0.0
    steps = 0
    recovery_time = None
    terminated = truncated = False
    oracle = None
    stopped = None
    while True:
        action = int(agent.act(obs))
        if action == WAVE_OFF and (not rotorcraft or base.abort_allowed()):
            oracle = base.oracle_outcome()
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        steps += 1
        if on_step is not None:
            on_step(env)
        outcome = info.get("outcome")
        if outcome is not None:
            outcomes.append(str(outcome))
            if outcome in WAVE_OFFS and oracle is not None:
                oracle_at.append(str(oracle))
            oracle = None
            if outcome in RECOVERY:
                recovery_time = float(info["elapsed_s"])
            flown = len(outcomes) - outcomes.count("timeout")
            if (max_approaches is not None and flown >= max_approaches
                    and not (terminated or truncated)):
                stopped = flown
                break
            if not (rotorcraft or terminated or truncated):  # the next approach has begun
                always.append(base.oracle_outcome())
        if terminated or truncated:
            break
    return EpisodeRecord(
        seed=int(seed),
        outcomes=tuple(outcomes),
        oracle_at_wave_offs=tuple(oracle_at),
        elapsed_s=float(info["elapsed_s"]),
        recovery_time_s=recovery_time,
        terminated=bool(terminated),
        truncated=bool(truncated),
        total_reward=total,
        n_steps=steps,
        record_index=int(info.get("record_index", -1)),
        always_land=tuple(always),
        stopped_after=stopped,
    )


def _env_key(env_kwargs: Mapping[str, Any], env_id: str = ENV_ID) -> str:
    """One key per distinct env: its id and its ``gymnasium.make`` kwargs (the split too)."""
    kw = {"split": "test", **env_kwargs}
    return repr((check_env_id(env_id), sorted((k, repr(v)) for k, v in kw.items())))


class EnvCache(contextlib.AbstractContextManager):
    """One env per distinct setting (env id and ``gymnasium.make`` kwargs, :func:`make_env`),
    built on first use and kept until :meth:`close` (or the end of a ``with`` block). Give one to
    :func:`run_many`, :func:`prepare_envs` and :func:`evaluate` and a run builds each setting
    once; each episode depends only on its seed, so sharing an env changes no result.
    ``max_envs``: keep at most this many, the least recently used closed first.

    With ``n_jobs > 1`` the cache also keeps the run's worker processes (:meth:`workers`), each
    with its own envs, so that every call of a run that shares the cache starts them once: a
    benchmark's many :func:`run_many` calls pay the spawn, the imports and the env builds once,
    not once per call."""

    def __init__(self, max_envs: int | None = None) -> None:
        self.max_envs = max_envs
        self.envs: OrderedDict[str, Any] = OrderedDict()
        self._pool: ProcessPoolExecutor | None = None
        self._pool_size = 0

    def workers(self, n_jobs: int) -> ProcessPoolExecutor:
        """``n_jobs`` spawned worker processes, kept until :meth:`close` (a new set when
        ``n_jobs`` changes)."""
        if self._pool is None or self._pool_size != n_jobs:
            self._close_workers()
            self._pool = spawned_pool(n_jobs)
            self._pool_size = n_jobs
        return self._pool

    def _close_workers(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool, self._pool_size = None, 0

    def get(self, env_kwargs: Mapping[str, Any] | None = None, env_id: str = ENV_ID) -> Any:
        """The env of these settings, built now if it is new."""
        kw = dict(env_kwargs or {})
        key = _env_key(kw, env_id)
        if key not in self.envs:
            self.envs[key] = make_env(kw, env_id=env_id)
        self.envs.move_to_end(key)
        while self.max_envs is not None and len(self.envs) > self.max_envs:
            self.envs.popitem(last=False)[1].close()
        return self.envs[key]

    @staticmethod
    def scope(envs: EnvCache | None) -> contextlib.AbstractContextManager[EnvCache]:
        """``envs`` for a ``with`` block (left open at its end), or a new cache closed then."""
        return contextlib.nullcontext(envs) if envs is not None else EnvCache()

    def close(self) -> None:
        self._close_workers()
        for env in self.envs.values():
            env.close()
        self.envs.clear()

    def __exit__(self, *exc: Any) -> None:
        self.close()


#: A worker process's envs (each built once per process).
_WORKER_ENVS = EnvCache()


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """One BLAS thread, and one torch thread if torch is loaded already (an SB3 agent was
    unpickled; threshold agents never import it): for worker processes, the parallelism."""
    from predictor._lib.blas import single_threaded_blas

    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)
    with single_threaded_blas():
        yield


def run_job(agent: Agent, env_kwargs: Mapping[str, Any], seeds: Sequence[int],
            env_id: str = ENV_ID, envs: EnvCache | None = None,
            max_approaches: int | None = None) -> list[EpisodeRecord]:
    """One job in a worker process, as the serial engine runs it: the agent bound to the env of
    ``envs`` (default: this process's), one episode per seed in order, one thread."""
    with one_thread():
        env = (_WORKER_ENVS if envs is None else envs).get(env_kwargs, env_id)
        agent.bind(env)
        return [run_episode(env, agent, int(s), max_approaches=max_approaches) for s in seeds]


def split_seeds(split: str = "test") -> tuple[int, ...]:
    """The published seeds of a split: :data:`TRAIN_SEEDS`, :data:`VALIDATION_SEEDS` or
    :data:`TEST_SEEDS` (``ValueError`` for another name)."""
    from deck_env.records import check_split

    return {"train": TRAIN_SEEDS, "validation": VALIDATION_SEEDS,
            "test": TEST_SEEDS}[check_split(split)]


def resolve_seeds(n_episodes: int | None, seeds: Sequence[int] | None,
                  split: str = "test") -> list[int]:
    """The seed list: ``seeds[:n_episodes]``, defaulting to the published seeds of ``split``
    (:func:`split_seeds`: validation seeds on the validation split)."""
    if seeds is None:
        if n_episodes is None:
            raise ValueError("give n_episodes or seeds")
        seeds = split_seeds(split)
    seeds = [int(s) for s in seeds]
    if n_episodes is not None:
        n_episodes = int(n_episodes)
        if n_episodes < 1:
            raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
        if n_episodes > len(seeds):
            raise ValueError(f"n_episodes={n_episodes} exceeds the {len(seeds)} seeds given")
        seeds = seeds[:n_episodes]
    if not seeds:
        raise ValueError("no seeds to evaluate (empty seed list)")
    return seeds


#: One evaluation job: (agent, env kwargs, seeds).
Job = tuple[Agent, Mapping[str, Any], Sequence[int]]


def run_many(
    jobs: Sequence[Job],
    n_jobs: int = 1,
    progress: bool = True,
    desc: str = "evaluate",
    env_id: str = ENV_ID,
    envs: EnvCache | None = None,
    max_approaches: int | None = None,
) -> list[list[EpisodeRecord]]:
    """Run several (agent, env_kwargs, seeds) jobs in ``env_id``'s env; one list of records per
    job, in seed order (``max_approaches``: each episode stopped after that many approaches,
    :func:`run_episode`).

    Serially the jobs take their envs from ``envs`` (an :class:`EnvCache` the caller keeps for
    the run; default: one for this call). With ``n_jobs > 1`` all jobs share one pool of
    ``n_jobs`` spawned processes (each builds an env per distinct ``env_kwargs`` once); each
    episode depends only on its seed, so the result is identical to the serial run.
    """
    from predictor._lib.progress import Progress

    env_id = check_env_id(env_id)
    if max_approaches is not None:  # checked before any work (not in a worker)
        max_approaches = check_count("max_approaches", max_approaches, minimum=1)
    jobs = [(agent, dict(kw or {}), [int(s) for s in seeds]) for agent, kw, seeds in jobs]
    n_jobs = _jobs_for(resolve_jobs(n_jobs), [(agent, kw) for agent, kw, _ in jobs])
    total = sum(len(s) for _, _, s in jobs)
    bar = Progress(total, desc or "episodes", enabled=progress, unit="episodes")
    try:
        if n_jobs == 1 or total < 2:
            with EnvCache.scope(envs) as cache:
                out = []
                for agent, kw, seeds in jobs:
                    env = cache.get(kw, env_id)
                    agent.bind(env)
                    records = []
                    for s in seeds:
                        records.append(run_episode(env, agent, s, max_approaches=max_approaches))
                        bar.update(1)
                    out.append(records)
            return out
        tasks = []  # (job index, chunk index, agent, kwargs, seeds)
        for j, (agent, kw, seeds) in enumerate(jobs):
            n_chunks = max(1, min(len(seeds), 2 * n_jobs))
            bounds = np.linspace(0, len(seeds), n_chunks + 1).astype(int)
            for c, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
                if b > a:
                    tasks.append((j, c, agent, kw, seeds[a:b]))
        prepare_envs([kw for _, kw, _ in jobs], progress=progress, env_id=env_id, envs=envs)
        results: dict[tuple[int, int], list[EpisodeRecord]] = {}
        with _pool(envs, n_jobs) as pool:
            futures = {
                pool.submit(run_job, agent, kw, seeds, env_id, None, max_approaches):
                    (j, c, len(seeds))
                for j, c, agent, kw, seeds in tasks
            }
            for fut in as_completed(futures):
                j, c, n = futures[fut]
                results[(j, c)] = fut.result()
                bar.update(n)
        out = [[] for _ in jobs]
        for key in sorted(results):
            out[key[0]].extend(results[key])
        return out
    finally:
        bar.close()


def _pool(envs: EnvCache | None, n_jobs: int) -> contextlib.AbstractContextManager[Any]:
    """The worker processes of a call: ``envs``' kept ones (left running), else a pool of
    ``n_jobs`` for this call alone."""
    if envs is not None:
        return contextlib.nullcontext(envs.workers(n_jobs))
    return spawned_pool(n_jobs)


def spawned_pool(n_jobs: int) -> ProcessPoolExecutor:
    """``n_jobs`` worker processes started with ``spawn`` (no inherited state: each imports the
    packages afresh)."""
    return ProcessPoolExecutor(max_workers=n_jobs, mp_context=multiprocessing.get_context("spawn"))


def _build_env(env_kwargs: Mapping[str, Any], env_id: str) -> None:
    """In a worker process: build the env (fitting and caching its shrinkage weights on the
    way) and keep it among the worker's envs."""
    with one_thread():
        _WORKER_ENVS.get(env_kwargs, env_id)


def _prepare_env(env_kwargs: Mapping[str, Any], env_id: str) -> None:
    """In a worker process: compute (or load) the env's forecast tables into the disk cache,
    the env kept among the worker's envs for the episodes that follow."""
    with one_thread():
        prepare = getattr(unwrapped(_WORKER_ENVS.get(env_kwargs, env_id)), "prepare", None)
        if callable(prepare):
            prepare(progress=False)


def prepare_envs(env_kwargs_list: Sequence[Mapping[str, Any]], progress: bool = False,
                 env_id: str = ENV_ID, envs: EnvCache | None = None, n_jobs: int = 1) -> None:
    """Build each distinct env once and precompute its forecast tables (``env.prepare()``), so
    worker processes load them from the disk cache instead of all computing them at once
    (``progress``: a bar on a terminal, log lines elsewhere). ``envs``: keep the envs there for
    the run (default: each closed once prepared). ``n_jobs > 1``: the tables are computed on
    that many spawned processes first, in two waves: one env per predictor (the settings but
    the split), which fits the shrinkage weights its splits share, then every setting's tables
    (a predictor's splits in parallel, reading those weights from the disk cache); then they
    are loaded here from the disk cache. The tables are the same as serially (each depends
    only on its record, predictor and settings)."""
    distinct = list({_env_key(kw, env_id): dict(kw) for kw in env_kwargs_list}.values())
    n_jobs = _jobs_for(resolve_jobs(n_jobs), [(None, kw) for kw in distinct])
    groups: dict[str, list[dict[str, Any]]] = {}
    for kw in distinct:
        groups.setdefault(_env_key({k: v for k, v in kw.items() if k != "split"}, env_id),
                          []).append(kw)
    # (an env without the disk cache would compute its tables twice: here and in a worker)
    if n_jobs > 1 and len(groups) > 1 and all(kw.get("use_cache", True) for kw in distinct):
        from predictor._lib.progress import Progress

        bar = Progress(len(distinct), "forecast tables", enabled=progress, unit="settings")
        try:
            with _pool(envs, n_jobs) as pool:
                for fut in as_completed([pool.submit(_build_env, g[0], env_id)
                                         for g in groups.values() if len(g) > 1]):
                    fut.result()  # the shared weights are on disk before their splits start
                for fut in as_completed([pool.submit(_prepare_env, kw, env_id)
                                         for g in groups.values() for kw in g]):
                    fut.result()
                    bar.update(1)
        finally:
            bar.close()
        progress = False  # the tables are on disk now: loading them needs no bar
    for kw in distinct:
        env = make_env(kw, env_id=env_id) if envs is None else envs.get(kw, env_id)
        try:
            prepare = getattr(unwrapped(env), "prepare", None)
            if callable(prepare):
                prepare(progress=progress)
        finally:
            if envs is None:
                env.close()


def run_episodes(
    agent: Agent,
    env_kwargs: Mapping[str, Any] | None,
    seeds: Sequence[int],
    n_jobs: int = 1,
    progress: bool = True,
    desc: str | None = None,
    env_id: str = ENV_ID,
    envs: EnvCache | None = None,
    max_approaches: int | None = None,
) -> list[EpisodeRecord]:
    """Run one episode per seed, serially or on ``n_jobs`` processes, results in seed order
    (``max_approaches``: :func:`run_episode`)."""
    return run_many([(agent, env_kwargs or {}, seeds)], n_jobs=n_jobs, progress=progress,
                    desc=desc or getattr(agent, "name", "evaluate"), env_id=env_id, envs=envs,
                    max_approaches=max_approaches)[0]


def _interactive_main() -> bool:
    """Whether ``__main__`` is an interactive session (``python -c``, a notebook, a REPL): no
    file a spawned worker could import it from."""
    main = sys.modules.get("__main__")
    return main is None or not getattr(main, "__file__", None)


def in_process_reason(jobs: Sequence[tuple[Any, Mapping[str, Any]]]) -> str | None:
    """Why ``(agent, env_kwargs)`` pairs cannot run in spawned worker processes (``None`` when
    they can): an agent, a predictor object or a ``"__main__:Name"`` predictor defined in an
    interactive ``__main__`` (``python -c``, a notebook), which a worker cannot import."""
    if not _interactive_main():
        return None
    for agent, kw in jobs:
        pred = dict(kw or {}).get("predictor")
        if isinstance(pred, str) and pred.split(":", 1)[0] == "__main__":
            return f"predictor {pred!r} is defined in an interactive __main__"
        for what, obj in (("predictor", pred), ("agent", agent)):
            if obj is not None and not isinstance(obj, str) and \
                    type(obj).__module__ == "__main__":
                return (f"{what} {type(obj).__qualname__} is defined in an interactive "
                        "__main__")
    return None


def _jobs_for(n_jobs: int, jobs: Sequence[tuple[Any, Mapping[str, Any]]]) -> int:
    """``n_jobs``, or 1 (with a log line) when :func:`in_process_reason` says the work cannot
    leave this process."""
    if n_jobs > 1:
        why = in_process_reason(jobs)
        if why is not None:
            _log.info("running in this process, not on %d workers: %s, which worker processes "
                      "cannot import", n_jobs, why)
            return 1
    return n_jobs


def resolve_jobs(n_jobs: int | None) -> int:
    """``n_jobs`` as a positive count (``-1`` or ``None``: all cores)."""
    if n_jobs is None or n_jobs == -1:
        return max(1, os.cpu_count() or 1)
    n_jobs = int(n_jobs)
    if n_jobs < 1:
        raise ValueError(f"n_jobs must be >= 1 (or -1 for all cores), got {n_jobs}")
    return n_jobs


def evaluate(
    agent: Agent,
    env_kwargs: Mapping[str, Any] | None = None,
    n_episodes: int | None = 200,
    seeds: Sequence[int] | None = None,
    *,
    env_id: str = ENV_ID,
    n_jobs: int = 1,
    costs: Costs | None = None,
    progress: bool = True,
    n_boot: int = 1000,
    envs: EnvCache | None = None,
) -> EvaluationResult:
    """Evaluate ``agent`` on ``n_episodes`` episodes with the given seeds (default: the
    published seeds of the env's split, :func:`split_seeds`; the split defaults to test).

    ``env_id``: ``"DeckLanding-v0"`` (default) or ``"DeckLandingRotorcraft-v0"``;
    ``env_kwargs`` are its ``gymnasium.make`` kwargs; the split defaults to ``"test"``.
    ``n_jobs > 1`` runs episodes on that many spawned processes (the agent must
    pickle; in a script, call it under ``if __name__ == "__main__":`` as multiprocessing
    requires); the result is identical to ``n_jobs=1``. ``envs``: an :class:`EnvCache` to take
    the env from (and keep it in) for a run of several evaluations. ``costs``: ``None`` is the
    env's :func:`default_costs`.
    """
    if not hasattr(agent, "act"):
        hint = (" (an SB3 model: wrap it as agents.sb3.SB3Agent(model), or load a saved one "
                "with agents.sb3.load)" if callable(getattr(agent, "predict", None))
                and hasattr(agent, "policy") else "")
        raise ValueError(f"agent must have an act(obs) method, got {type(agent).__name__}"
                         + hint)
    seed_list = resolve_seeds(n_episodes, seeds, dict(env_kwargs or {}).get("split", "test"))
    env_id = check_env_id(env_id)
    episodes = run_episodes(agent, env_kwargs, seed_list, n_jobs=n_jobs, progress=progress,
                            env_id=env_id, envs=envs)
    summary, details = summarize(episodes, costs=costs or default_costs(env_id), n_boot=n_boot)
    details["env_id"] = env_id
    details["agent"] = repr(agent)
    details["env_kwargs"] = to_jsonable(dict(env_kwargs or {}))
    details["seeds"] = f"{seed_list[0]}..{seed_list[-1]} ({len(seed_list)})"
    return EvaluationResult(episodes=tuple(episodes), summary=summary, details=details)


def paired_cost_difference(
    a: Sequence[EpisodeRecord],
    b: Sequence[EpisodeRecord],
    costs: Costs | None = None,
    n_boot: int = 1000,
    seed: int = 0,
) -> Estimate:
    """Mean per-episode cost of ``a`` minus that of ``b`` on the same seeds, with a paired
    bootstrap 95 % interval (negative: ``a`` is cheaper)."""
    costs = costs or Costs()
    if [e.seed for e in a] != [e.seed for e in b]:
        raise ValueError("paired comparison needs the same seeds in the same order")
    diff = np.array([x.cost(costs) - y.cost(costs) for x, y in zip(a, b, strict=True)])
    return estimate(lambda idx: float(diff[idx].mean()), len(diff), n_boot, seed)

