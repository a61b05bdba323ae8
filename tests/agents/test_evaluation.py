"""The evaluation harness and sweeps on the real DeckLanding-v0 (cheap predictors, tmp cache),
and in DeckLandingRotorcraft-v0 (the rotorcraft outcomes in the summary, hover contacts, env_id
in worker processes).

Also here (the aspects marked `pinned` or `hardening`):

* Pins of the evaluation summary on constructed episode records (issue 13): the sign of the paired
  cost difference, what counts as a spent approach budget, and the summary's ratios.
  ``scripts/mutation_test.py`` plants mutations in ``agents/evaluation.py`` that these must kill.
* The harness builds each distinct env setting once per run (:class:`agents.evaluation.EnvCache`),
  and sharing an env between evaluations changes no episode.
"""

from __future__ import annotations

import math
import sys

import gymnasium as gym
import numpy as np
import pytest

import deck_env.env as deck_env_module
import deck_env.scenario as scenario_module
from agents import (
    SUMMARY_KEYS,
    TEST_SEEDS,
    AlwaysLand,
    CurrentStateThresholdAgent,
    EnergyIndexAgent,
    OracleAgent,
    RandomAgent,
    ThresholdAgent,
    evaluate,
)
from agents.base import Agent
from agents.benchmark.sweep import threshold_sweep, value_of_predictor
from agents.evaluation import (
    SAFE_LANDING,
    UNSAFE,
    Costs,
    EnvCache,
    EpisodeRecord,
    default_costs,
    paired_cost_difference,
    prepare_envs,
    rotorcraft_costs,
    run_many,
    summarize,
)
from agents.stats import bootstrap_interval
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID
from deck_env import ROTORCRAFT_ENV_ID as ID
from deck_env.rotorcraft import RotorcraftConfig
from deck_env.rotorcraft.physics import TIME_COST_PER_S

N = 40


@pytest.fixture(scope="module")
def env_kwargs(tmp_path_factory):
    return {"cache_dir": str(tmp_path_factory.mktemp("forecast-cache"))}


def test_published_seed_lists_are_disjoint() -> None:
    from agents.evaluation import TRAIN_SEEDS, VALIDATION_SEEDS

    lists = {"train": TRAIN_SEEDS, "validation": VALIDATION_SEEDS, "test": TEST_SEEDS}
    sizes = {"train": 10_000, "validation": 10_000, "test": 100_000}
    for name, seeds in lists.items():
        assert len(seeds) == len(set(seeds)) == sizes[name], name
        assert all(isinstance(s, int) and s >= 0 for s in seeds), name
    assert not set(TRAIN_SEEDS) & set(VALIDATION_SEEDS)
    assert not set(TRAIN_SEEDS) & set(TEST_SEEDS)
    assert not set(VALIDATION_SEEDS) & set(TEST_SEEDS)
    assert VALIDATION_SEEDS[0] == 2_000_000 and TEST_SEEDS[0] == 1_000_000  # published


def test_outcome_names_match_the_env() -> None:
    import deck_env

    assert UNSAFE == frozenset(deck_env.UNSAFE_OUTCOMES)
    assert SAFE_LANDING == frozenset(deck_env.SAFE_LANDING_OUTCOMES)


@pytest.mark.slow
def test_evaluate_summary_and_records(env_kwargs) -> None:
    kw = dict(env_kwargs, predictor="none")
    res = evaluate(AlwaysLand(), kw, n_episodes=N, progress=False)
    assert tuple(res.summary) == SUMMARY_KEYS
    assert [e.seed for e in res.episodes] == list(TEST_SEEDS[:N])
    for e in res.episodes:
        assert e.n_wave_offs == 0 and e.missed_opportunities == 0
        # a landing of the fixed-wing env's (its outcome sets: deck_env.touchdown)
        assert e.outcomes[-1] in SAFE_LANDING | UNSAFE
    s = res.summary
    n_trap = sum(e.recovered for e in res.episodes)
    assert s["safe_recovery_rate"].k == n_trap and s["safe_recovery_rate"].n == N
    assert s["wave_offs_per_recovery"].value == 0
    assert s["missed_opportunity_rate"].value == 0
    total = s["safe_recovery_rate"].value + s["unsafe_landing_rate"].value \
        + s["budget_exhausted_rate"].value + res.details["truncated_rate"].value
    assert total == pytest.approx(1.0)


@pytest.mark.slow
def test_default_seeds_follow_the_split(env_kwargs) -> None:
    from agents.evaluation import TRAIN_SEEDS, VALIDATION_SEEDS, split_seeds

    assert split_seeds("validation") is VALIDATION_SEEDS and split_seeds() is TEST_SEEDS
    assert split_seeds("train") is TRAIN_SEEDS
    with pytest.raises(ValueError, match="split"):
        split_seeds("tset")
    kw = dict(env_kwargs, predictor="none", split="validation")
    res = evaluate(AlwaysLand(), kw, n_episodes=2, progress=False)
    assert [e.seed for e in res.episodes] == list(VALIDATION_SEEDS[:2])
    sw = threshold_sweep(["none"], [0.1], env_kwargs=kw, n_episodes=2, progress=False,
                         include_oracle=False)
    assert sw.seeds == VALIDATION_SEEDS[:2] and sw.split == "validation"
    # explicit seeds win
    res = evaluate(AlwaysLand(), kw, n_episodes=None, seeds=[7, 8], progress=False)
    assert [e.seed for e in res.episodes] == [7, 8]


@pytest.mark.slow
def test_max_approaches_stops_an_episode_after_its_first_approaches(env_kwargs) -> None:
    from agents.evaluation import run_episodes

    kw = dict(env_kwargs, predictor="oracle")
    agent = ThresholdAgent(margin=0.3)
    seeds = list(TEST_SEEDS[:12])
    full = run_episodes(agent, kw, seeds, progress=False)
    first = run_episodes(agent, kw, seeds, progress=False, max_approaches=1)
    assert any(e.n_approaches > 1 for e in full)  # some episodes fly on after a wave-off
    for f, e in zip(full, first, strict=True):
        # common random numbers: the first approach is the whole episode's first approach
        assert f.outcomes[:1] == e.outcomes and f.always_land[:1] == e.always_land
        assert e.stopped_after == (1 if len(f.outcomes) > 1 else None)
        assert e.terminated == (len(f.outcomes) == 1)
        if e.stopped_after is None:
            assert e == f and e.cost(Costs()) == f.cost(Costs())
        else:
            with pytest.raises(ValueError, match="stopped after 1 approach"):
                e.cost(Costs())
    two = run_episodes(agent, kw, seeds, progress=False, max_approaches=2, n_jobs=2)
    assert [e.outcomes for e in two] == [f.outcomes[:2] for f in full]  # in workers too
    for bad in (0, 1.0, True):
        with pytest.raises(ValueError, match="max_approaches"):
            run_episodes(agent, kw, seeds, progress=False, max_approaches=bad, n_jobs=2)


@pytest.mark.slow
def test_parallel_prepare_writes_the_tables_a_serial_prepare_writes(tmp_path) -> None:
    # one group per predictor on 2 processes; the same files, bit for bit, as serially
    from deck_env.motion import synthesize

    recs = {"train": [synthesize("moderate", 0, duration=300.0)],
            "validation": [synthesize("moderate", 5, duration=300.0)],
            "test": [synthesize("moderate", 3, duration=300.0)]}

    def kws(cache):
        return [{"cache_dir": str(cache), "records": recs, "predictor": p, "split": s}
                for p in ("persistence", "none") for s in ("validation", "test")]

    prepare_envs(kws(tmp_path / "par"), n_jobs=2)
    prepare_envs(kws(tmp_path / "ser"))
    par = sorted(p.name for p in (tmp_path / "par").iterdir())
    ser = sorted(p.name for p in (tmp_path / "ser").iterdir())
    assert par == ser and any(n.endswith(".npz") for n in par)
    for name in par:
        assert (tmp_path / "par" / name).read_bytes() == (tmp_path / "ser" / name).read_bytes()


@pytest.mark.slow
def test_oracle_beats_every_agent_on_the_same_seeds(env_kwargs) -> None:
    seeds = TEST_SEEDS[:N]
    jobs = [
        (OracleAgent(), dict(env_kwargs, predictor="none"), seeds),
        (AlwaysLand(), dict(env_kwargs, predictor="none"), seeds),
        (RandomAgent(seed=1, p_wave_off=0.05), dict(env_kwargs, predictor="none"), seeds),
        (CurrentStateThresholdAgent(0.1), dict(env_kwargs, predictor="none"), seeds),
        (ThresholdAgent(0.1), dict(env_kwargs, predictor="persistence"), seeds),
        (ThresholdAgent(0.0), dict(env_kwargs, predictor="oracle"), seeds),
    ]
    results = run_many(jobs, progress=False)

    def safe_landing_rate(eps):  # safe landings / landings
        landings = sum(e.n_landings for e in eps)
        unsafe = sum(e.unsafe for e in eps)
        return 1.0 - unsafe / landings if landings else 1.0

    rates = [safe_landing_rate(eps) for eps in results]
    assert rates[0] == 1.0 and all(rates[0] >= r for r in rates[1:]), rates
    # Recoveries: the oracle agent beats every agent without the true future. (The threshold
    # rule on the true future ties it up to luck: its wave-offs come at other times, so its
    # later approaches meet other deck motion.)
    recovered = [sum(e.recovered for e in eps) for eps in results]
    assert all(recovered[0] >= r for r in recovered[1:5]), recovered
    assert sum(e.missed_opportunities for e in results[0]) == 0


@pytest.mark.slow
def test_serial_and_parallel_give_identical_results(env_kwargs) -> None:
    kw = dict(env_kwargs, predictor="persistence")
    agent = RandomAgent(seed=5, p_wave_off=0.05)
    serial = evaluate(agent, kw, n_episodes=16, progress=False)
    parallel = evaluate(agent, kw, n_episodes=16, n_jobs=2, progress=False)
    assert serial.episodes == parallel.episodes
    assert serial.summary == parallel.summary
    threshold = ThresholdAgent(0.2)
    a = evaluate(threshold, kw, n_episodes=16, progress=False)
    b = evaluate(threshold, kw, n_episodes=16, n_jobs=2, progress=False)
    assert a.episodes == b.episodes


@pytest.mark.slow
def test_dict_observations_give_the_same_decisions(env_kwargs) -> None:
    kw = dict(env_kwargs, predictor="none")
    flat = evaluate(CurrentStateThresholdAgent(0.0), kw, n_episodes=10, progress=False)
    as_dict = evaluate(CurrentStateThresholdAgent(0.0), dict(kw, obs_mode="dict"),
                       n_episodes=10, progress=False)
    assert flat.episodes == as_dict.episodes


@pytest.mark.slow
def test_sweep_wave_offs_monotone_in_margin(env_kwargs) -> None:
    margins = (-0.3, 0.0, 0.3, 0.6)
    sweep = threshold_sweep(("persistence", "none"), margins, env_kwargs=env_kwargs,
                            n_episodes=N, progress=False, n_boot=50)
    for pred in ("persistence", "none"):
        pts = sweep.curve(pred)
        assert [p.value for p in pts] == list(margins)
        first = [p.details["first_approach_wave_off_rate"].value for p in pts]
        overall = [p.details["wave_off_rate"].value for p in pts]
        assert first == sorted(first), (pred, first)  # exact: same first approach per seed
        assert overall == sorted(overall), (pred, overall)
        assert first[-1] > first[0]
    vop = value_of_predictor(sweep, n_boot=100)
    assert vop["none"].value == pytest.approx(0.0)
    assert set(vop) == {"persistence", "none"}
    best = sweep.best("persistence")
    assert best.summary["expected_cost"].value == min(
        p.summary["expected_cost"].value for p in sweep.curve("persistence"))


def test_bad_input(env_kwargs) -> None:
    with pytest.raises(ValueError, match="n_episodes"):
        evaluate(AlwaysLand(), env_kwargs, n_episodes=0)
    with pytest.raises(ValueError, match="predictor"):
        evaluate(AlwaysLand(), dict(env_kwargs, predictor="crystal-ball"), n_episodes=2)
    with pytest.raises(ValueError, match="act"):
        evaluate(object(), env_kwargs, n_episodes=2)

    class ModelLike:  # what an SB3 model looks like to the harness
        policy = None

        def predict(self, obs):
            return 0, None

    with pytest.raises(ValueError, match=r"wrap it as agents\.sb3\.SB3Agent\(model\)"):
        evaluate(ModelLike(), env_kwargs, n_episodes=2)
    with pytest.raises(ValueError, match="sweep parameter"):
        threshold_sweep(("none",), (0.1,), param="colour", env_kwargs=env_kwargs, n_episodes=2)
    with pytest.raises(ValueError, match=r"sweep predictors given more than once: \['none'\]"):
        threshold_sweep(("none", "none"), (0.1,), env_kwargs=env_kwargs, n_episodes=2)
    with pytest.raises(ValueError, match=r"sweep values given more than once: \[0.0\]"):
        threshold_sweep(("none",), (0.0, 0.0, 0.1), env_kwargs=env_kwargs, n_episodes=2)


@pytest.mark.slow
def test_long_evaluations_log_progress_lines_off_a_terminal(env_kwargs, monkeypatch,
                                                            capsys) -> None:
    """Off a terminal (pytest's captured stderr) run_many writes progress lines; here the
    line interval is shrunk so that two episodes are 'long work'."""
    import predictor._lib.progress as progress_mod

    class EveryUnit(progress_mod.Progress):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **{**kwargs, "every_s": 1e-9})

    monkeypatch.setattr(progress_mod, "Progress", EveryUnit)
    run_many([(AlwaysLand(), dict(env_kwargs, predictor="none"), TEST_SEEDS[:2])],
             progress=True, desc="always-land")
    err = capsys.readouterr().err
    assert "always-land: 1/2 episodes" in err and "always-land: 2/2 episodes" in err
    run_many([(AlwaysLand(), dict(env_kwargs, predictor="none"), TEST_SEEDS[:2])],
             progress=False)
    assert capsys.readouterr().err == ""


# --- pinned: from test_evaluation_pinned.py ----------


COSTS = Costs(c_unsafe=10.0, c_waveoff=0.5, c_bolter=2.0, c_time=0.01, c_budget=3.0)


def _ep(seed, outcomes, oracle=(), elapsed=20.0, rec=None, terminated=True, truncated=False):
    return EpisodeRecord(
        seed=seed, outcomes=tuple(outcomes), oracle_at_wave_offs=tuple(oracle),
        elapsed_s=elapsed, recovery_time_s=rec, terminated=terminated, truncated=truncated,
        total_reward=0.0, n_steps=10,
    )


@pytest.mark.pinned
def test_truncated_episode_is_not_a_spent_budget():
    # the record ran out (truncated) after two wave-offs: the budget was not spent
    truncated = _ep(1, ["wave_off", "wave_off"], terminated=False, truncated=True)
    spent = _ep(2, ["wave_off"] * 4, terminated=True)
    assert not truncated.budget_exhausted
    assert spent.budget_exhausted
    assert truncated.cost(COSTS) == pytest.approx(2 * 0.5 + 0.01 * 20.0)
    assert spent.cost(COSTS) == pytest.approx(4 * 0.5 + 0.01 * 20.0 + 3.0)
    summary, details = summarize([truncated, spent, _ep(3, ["trap"], rec=18.0)], costs=COSTS,
                                 n_boot=50)
    assert (summary["budget_exhausted_rate"].k, summary["budget_exhausted_rate"].n) == (1, 3)
    assert details["truncated_rate"].k == 1


@pytest.mark.pinned
@pytest.mark.parametrize(
    ("outcomes", "terminated", "truncated", "exhausted"),
    [
        (["wave_off", "bolter", "wave_off"], True, False, True),  # bolters spend approaches too
        (["wave_off", "trap"], True, False, False),
        (["wave_off", "hard_landing"], True, False, False),  # ended by the unsafe outcome
        (["bolter"], False, True, False),
        ([], False, True, False),
    ],
)
def test_budget_exhausted_cases(outcomes, terminated, truncated, exhausted):
    e = _ep(0, outcomes, terminated=terminated, truncated=truncated)
    assert e.budget_exhausted is exhausted


def _pair():
    a = [  # the cheaper agent
        _ep(10, ["trap"], rec=18.0),
        _ep(11, ["wave_off", "trap"], rec=80.0, elapsed=80.0),
        _ep(12, ["bolter", "trap"], rec=90.0, elapsed=90.0),
    ]
    b = [
        _ep(10, ["hard_landing"]),
        _ep(11, ["wave_off", "wave_off", "wave_off", "wave_off"], elapsed=200.0),
        _ep(12, ["bolter", "trap"], rec=90.0, elapsed=90.0),
    ]
    return a, b


@pytest.mark.pinned
def test_paired_difference_is_a_minus_b_negative_when_a_is_cheaper():
    a, b = _pair()
    diff = np.array([x.cost(COSTS) - y.cost(COSTS) for x, y in zip(a, b, strict=True)])
    # by hand: episode 10: 0.2 - (10 + 0.2); 11: (0.5 + 0.8) - (2 + 2 + 3); 12: equal
    np.testing.assert_allclose(diff, [-10.0, -5.7, 0.0], atol=1e-12)
    est = paired_cost_difference(a, b, costs=COSTS, n_boot=300, seed=5)
    assert est.value == pytest.approx(diff.mean(), rel=1e-12)
    assert est.value < 0 and est.high <= 0
    assert (est.low, est.high) == bootstrap_interval(lambda i: float(diff[i].mean()), 3,
                                                     n_boot=300, seed=5)
    assert est.n == 3
    swapped = paired_cost_difference(b, a, costs=COSTS, n_boot=300, seed=5)
    assert swapped.value == pytest.approx(-est.value, rel=1e-12)
    assert swapped.low >= 0


@pytest.mark.pinned
def test_paired_difference_needs_the_same_seeds_in_order():
    a, b = _pair()
    with pytest.raises(ValueError, match="same seeds"):
        paired_cost_difference(a, b[::-1])


@pytest.mark.pinned
def test_summary_ratios_on_constructed_records():
    eps = [
        _ep(0, ["wave_off", "bolter", "trap"], oracle=["bolter"], rec=100.0, elapsed=100.0),
        _ep(1, ["wave_off", "wave_off", "trap"], oracle=["trap", "ramp_strike"], rec=140.0,
            elapsed=140.0),
        _ep(2, ["ramp_strike"]),
        _ep(3, ["bolter", "wave_off", "wave_off", "wave_off"], oracle=["trap", "trap", "bolter"]),
        _ep(4, ["wave_off"], oracle=["hard_landing"], terminated=False, truncated=True),
    ]
    s, d = summarize(eps, costs=COSTS, n_boot=50)
    # traps 2 of 5; unsafe 1 of 5 episodes, 1 of 5 landings (bolter, trap, trap, strike, bolter)
    assert (s["safe_recovery_rate"].k, s["safe_recovery_rate"].n) == (2, 5)
    assert (s["unsafe_landing_rate"].k, s["unsafe_landing_rate"].n) == (1, 5)
    per_landing = s["unsafe_landing_rate"].per_landing
    assert (per_landing.k, per_landing.n) == (1, 5)
    # per recovery: wave-offs 7 / 2 traps, bolters 2 / 2
    assert s["wave_offs_per_recovery"].value == pytest.approx(7 / 2)
    assert s["bolters_per_recovery"].value == pytest.approx(2 / 2)
    assert s["mean_time_to_recovery_s"].value == pytest.approx(120.0)
    # missed: would-be traps waved off (ep 1 once, ep 3 twice) of 12 approaches flown
    assert (s["missed_opportunity_rate"].k, s["missed_opportunity_rate"].n) == (3, 12)
    assert (d["missed_per_wave_off"].k, d["missed_per_wave_off"].n) == (3, 7)
    assert d["wave_offs_of_bolters"] == 2 and d["wave_offs_of_unsafe"] == 2
    assert (s["budget_exhausted_rate"].k, d["truncated_rate"].k) == (1, 1)
    costs = [e.cost(COSTS) for e in eps]
    np.testing.assert_allclose(costs, [0.5 + 2 + 1.0, 1.0 + 1.4, 10 + 0.2, 2 + 1.5 + 0.2 + 3,
                                       0.5 + 0.2], atol=1e-12)
    assert s["expected_cost"].value == pytest.approx(np.mean(costs))
    assert d["first_approach_wave_off_rate"].k == 3
    assert d["n_approaches"] == 12 and d["n_landings"] == 5 and d["n_wave_offs"] == 7
    assert d["outcome_counts"] == {"bolter": 2, "ramp_strike": 1, "trap": 2, "wave_off": 7}


@pytest.mark.pinned
def test_per_recovery_ratio_of_sums_and_its_interval():
    # ratio of sums over the resample (not a mean of per-episode ratios), NaN-free interval
    eps = [_ep(0, ["wave_off", "wave_off", "trap"], rec=50.0), _ep(1, ["trap"], rec=20.0),
           _ep(2, ["wave_off"] * 4), _ep(3, ["trap"], rec=20.0)]
    s, _ = summarize(eps, costs=COSTS, n_boot=400)
    est = s["wave_offs_per_recovery"]
    assert est.value == pytest.approx(6 / 3)
    assert all(math.isfinite(v) for v in (est.low, est.high))
    assert est.low <= est.value <= est.high


@pytest.fixture
def builds(monkeypatch):
    """Every DeckLandingEnv and every Scenario built while the test runs."""
    made: dict[str, list] = {"envs": [], "scenarios": []}
    for cls, key in ((deck_env_module.DeckLandingEnv, "envs"),
                     (scenario_module.Scenario, "scenarios")):
        def init(self, *args, __orig=cls.__init__, __key=key, **kwargs):
            made[__key].append(self)
            __orig(self, *args, **kwargs)

        monkeypatch.setattr(cls, "__init__", init)
    return made


@pytest.mark.slow
def test_env_cache_keeps_one_env_per_setting(env_kwargs, builds) -> None:
    kw = dict(env_kwargs, predictor="none")
    with EnvCache() as envs:
        env = envs.get(kw)
        assert envs.get(dict(kw, split="test")) is env  # the default split is the same env
        assert envs.get(kw, env_id="deck_env:DeckLanding-v0") is env
        other = envs.get(dict(kw, split="validation"))
        assert other is not env and len(envs.envs) == 2
    assert not envs.envs and len(builds["envs"]) == 2
    small = EnvCache(max_envs=1)
    first = small.get(kw)
    small.get(dict(kw, split="validation"))  # the least recently used is closed and dropped
    assert len(small.envs) == 1 and small.get(kw) is not first
    small.close()


@pytest.mark.slow
def test_shared_envs_give_the_same_episodes(env_kwargs, builds) -> None:
    kw = dict(env_kwargs, predictor="persistence")
    jobs = [(ThresholdAgent(margin=0.1), kw, TEST_SEEDS[:4]),
            (AlwaysLand(), dict(kw, split="test"), TEST_SEEDS[:4])]
    alone = [run_many(jobs[i:i + 1], progress=False)[0] for i in range(2)]
    assert len(builds["envs"]) == 2
    with EnvCache() as envs:
        prepare_envs([kw], envs=envs)
        shared = [run_many(jobs[i:i + 1], progress=False, envs=envs)[0] for i in range(2)]
        assert len(envs.envs) == 1
    assert len(builds["envs"]) == 3
    assert shared == alone


@pytest.mark.slow
def test_benchmark_builds_each_distinct_setting_once(env_kwargs, builds) -> None:
    from agents.benchmark.decisions import run_benchmark

    bench = run_benchmark(["persistence", "none"], [0.1], windows=[5.0], n_episodes=3,
                          env_kwargs=env_kwargs, progress=False, n_boot=20,
                          risk_predictors=["persistence"])
    settings = {(e.config.predictor, e.config.split, e.config.forecast_intervals)
                for e in builds["envs"]}
    # two predictors and the risk-aware agent's persistence, each on validation and test
    assert len(settings) == 6
    assert len(builds["envs"]) == len(settings)
    assert len(builds["scenarios"]) == sum(len(e.records) for e in builds["envs"])
    assert bench.rows and bench.risk_aware


def test_the_rotorcraft_default_costs_charge_the_envs_time_cost():
    """One source: the env's default reward per second is minus the evaluation's c_time; the
    fixed-wing defaults are unchanged (no time cost)."""
    assert TIME_COST_PER_S == 0.01
    assert rotorcraft_costs() == Costs(c_time=0.01) == default_costs(ROTORCRAFT_ENV_ID)
    assert default_costs(f"deck_env:{ROTORCRAFT_ENV_ID}") == rotorcraft_costs()
    assert -RotorcraftConfig().reward_per_second == rotorcraft_costs().c_time
    assert default_costs(ENV_ID) == Costs() and Costs().c_time == 0.0
    fixed = rotorcraft_costs()
    assert (fixed.c_unsafe, fixed.c_waveoff, fixed.c_bolter, fixed.c_budget) == (
        Costs().c_unsafe, Costs().c_waveoff, Costs().c_bolter, Costs().c_budget)
    with pytest.raises(ValueError, match="unknown env_id"):
        default_costs("CartPole-v1")


# --- the harness in DeckLandingRotorcraft-v0: always-land-now and the oracle on a constructed
# deck, the summary of the rotorcraft outcomes, agents with a forecast, env_id in workers ------


#: The hand-computed cases' recovery: the facts' fixed 4.5 m hover and 0.9 m/s descent, no
#: reward for time (the defaults hover by the sea at 1.2 m/s and charge 0.01/s).
FACTS = dict(hover_height_m=4.5, descent_rate=0.9, reward_per_second=0.0)


def facts(kw):
    """``kw`` with :data:`FACTS` (a setting given to the result wins)."""
    return lambda rec, **extra: kw(rec, **{**FACTS, **extra})


def one_start_record(record, kw, **deck):
    """A record just long enough for one recovery (10 s hover budget): every seed starts the
    episode at the same time; returns it and its hover's start."""
    for duration in np.arange(95.0, 110.0, 0.05):
        try:
            env = gym.make(ID, **kw(record(duration=duration), hover_budget_s=10.0))
        except ValueError:
            continue
        g = env.unwrapped.scenario(0).grid
        assert g.first_start == g.last_start
        t_hover = float(g.time(g.first_start)) + 10.0
        heave = deck["heave"](t_hover)
        return record(duration=duration, heave=heave), t_hover
    raise AssertionError("no duration fits one recovery")


def test_always_land_now_and_the_oracle_on_a_constructed_deck(rotorcraft_record, rotorcraft_kw):
    kw = facts(rotorcraft_kw)
    # a deck ramp rising at 2.5 m/s through the first landing's touchdown: hard (0.9 + 2.5 m/s);
    # the oracle waits until a landing meets the deck after the ramp, at rest 3 m up: secured
    def heave(t_hover):
        t0 = t_hover + 0.7 + 3.0
        return lambda t: np.clip(2.5 * (t - t0), -2.0, 3.0)

    rec, _ = one_start_record(rotorcraft_record, kw, heave=heave)
    env_kw = kw(rec, hover_budget_s=10.0)
    opts = dict(n_episodes=None, seeds=[1, 2], progress=False, env_id=ID)
    first = evaluate(AlwaysLand(), env_kw, **opts)
    oracle = evaluate(OracleAgent(), env_kw, **opts)
    assert first.episodes[0].outcomes == ("hard_landing",)
    assert oracle.episodes[0].outcomes == ("secured",)
    assert oracle.episodes[0].recovery_time_s > first.episodes[0].elapsed_s


class AbortOnce(Agent):
    """Land at once, abort 2 s into the first descent, land again at once."""

    name = "abort-once"

    def bind(self, env):
        self.env = env.unwrapped

    def reset(self, seed=None):
        self.calls, self.steps = 0, 0

    def act(self, obs):
        u = self.env
        if u.land_allowed():
            self.calls += 1
            self.steps = 0
            return 1
        if u.abort_allowed():
            self.steps += 1
            return int(self.calls == 1 and self.steps == 5)
        return 0


class Hold(Agent):
    name = "hold"

    def act(self, obs):
        return 0


def test_the_summary_reads_the_rotorcraft_outcomes(rotorcraft_record, rotorcraft_kw):
    record, kw = rotorcraft_record, facts(rotorcraft_kw)
    env_kw = kw(record(), hover_budget_s=20.0)
    opts = dict(n_episodes=None, seeds=[1, 2], progress=False, env_id=ID)
    res = evaluate(AbortOnce(), env_kw, **opts)
    assert set(res.summary) == set(SUMMARY_KEYS)
    e = res.episodes[0]
    assert e.outcomes == ("aborted", "secured") and e.recovered and e.n_wave_offs == 1
    assert e.missed_opportunities == 1  # the aborted descent would have been secured
    assert e.n_landings == 1 and e.n_approaches == 2 and not e.budget_exhausted
    s = res.summary
    assert s["safe_recovery_rate"].value == 1.0
    assert s["wave_offs_per_recovery"].value == pytest.approx(1.0)
    assert s["missed_opportunity_rate"].value == pytest.approx(0.5)
    assert s["unsafe_landing_rate"].per_landing.value == 0.0
    assert s["mean_time_to_recovery_s"].value == pytest.approx(e.recovery_time_s)
    # the rotorcraft's default costs: one wave-off's and 0.01 per second of the episode
    assert res.details["costs"]["c_time"] == 0.01
    assert s["expected_cost"].value == pytest.approx(
        0.05 + 0.01 * np.mean([x.elapsed_s for x in res.episodes]))
    free = evaluate(AbortOnce(), env_kw, **opts, costs=Costs())
    assert free.summary["expected_cost"].value == pytest.approx(0.05)  # without the time cost
    hold = evaluate(Hold(), env_kw, **opts)
    assert hold.episodes[0].outcomes == ("timeout",) and hold.episodes[0].budget_exhausted
    assert hold.summary["budget_exhausted_rate"].value == 1.0
    assert hold.episodes[0].elapsed_s == pytest.approx(30.0)  # 10 s approach + 20 s budget
    assert hold.summary["expected_cost"].value == pytest.approx(1.0 + 0.01 * 30.0)
    assert hold.details["n_approaches"] == 0 and hold.details["env_id"] == ID
    unsafe = evaluate(AlwaysLand(), kw(record(roll=6.0)), **opts)
    assert unsafe.episodes[0].outcomes == ("attitude_exceeded",)
    assert unsafe.summary["unsafe_landing_rate"].per_landing.value == 1.0


def test_agents_in_the_rotorcraft_env_with_a_forecast(rotorcraft_sea, rotorcraft_kw):
    sea, kw = rotorcraft_sea, rotorcraft_kw
    opts = dict(n_episodes=None, seeds=list(range(1_000_000, 1_000_012)), progress=False,
                env_id=ID)
    oracle = evaluate(OracleAgent(), kw(sea), **opts)
    assert oracle.summary["unsafe_landing_rate"].value == 0.0
    assert oracle.summary["safe_recovery_rate"].value == 1.0
    thr = evaluate(ThresholdAgent(margin=0.1), kw(sea, predictor="oracle"), **opts)
    assert thr.summary["unsafe_landing_rate"].value == 0.0  # the true future, shrunk limits
    ei = evaluate(EnergyIndexAgent(), kw(sea), **opts)
    rnd = evaluate(RandomAgent(seed=0, p_wave_off=0.2), kw(sea), **opts)
    for r in (thr, ei, rnd):
        assert all(e.outcomes and e.terminated for e in r.episodes)


@pytest.mark.slow
def test_env_id_reaches_the_worker_processes(rotorcraft_sea, rotorcraft_kw):
    sea, kw = rotorcraft_sea, rotorcraft_kw
    seeds = [1_000_000, 1_000_001, 1_000_002]
    jobs = [(ThresholdAgent(), kw(sea, predictor="persistence"), seeds),
            (EnergyIndexAgent(), kw(sea), seeds)]
    serial = run_many(jobs, n_jobs=1, progress=False, env_id=ID)
    parallel = run_many(jobs, n_jobs=2, progress=False, env_id=ID)
    assert serial == parallel
    with pytest.raises(ValueError, match="unknown env_id"):
        run_many(jobs, progress=False, env_id="CartPole-v1")


def test_a_hover_contact_is_an_unsafe_episode_in_the_summary(rotorcraft_record, rotorcraft_kw):
    # the deck stands 5 m up, above the 4.5 m hover: it meets the aircraft as it arrives in
    # the hover, whatever the agent does; unsafe, a landing in the per-landing rate, not a
    # recovery, and the oracle cannot avoid it
    kw = facts(rotorcraft_kw)
    env_kw = kw(rotorcraft_record(heave=5.0))
    opts = dict(n_episodes=None, seeds=[1, 2], progress=False, env_id=ID, costs=Costs())
    for agent in (Hold(), OracleAgent()):
        res = evaluate(agent, env_kw, **opts)
        for e in res.episodes:
            assert e.outcomes == ("hover_contact",)
            assert e.unsafe and not e.recovered and not e.budget_exhausted and e.n_landings == 1
        assert res.summary["unsafe_landing_rate"].per_landing.value == 1.0
        assert res.summary["expected_cost"].value == pytest.approx(10.0)
        assert res.details["outcome_counts"] == {"hover_contact": 2}


def test_work_defined_in_an_interactive_main_stays_in_this_process(monkeypatch, caplog):
    import logging
    import types

    from agents.evaluation import _jobs_for, in_process_reason

    Agent = type("Agent", (), {"__module__": "__main__"})
    jobs = [(object(), {"predictor": "ar"}), (None, {"predictor": "__main__:Level"})]
    script = types.ModuleType("__main__")
    script.__file__ = "/tmp/script.py"
    monkeypatch.setitem(sys.modules, "__main__", script)  # a script: workers import its file
    assert in_process_reason(jobs) is None and _jobs_for(2, jobs) == 2
    monkeypatch.setitem(sys.modules, "__main__", types.ModuleType("__main__"))  # python -c
    assert in_process_reason([(object(), {"predictor": "ar"})]) is None
    assert "'__main__:Level'" in in_process_reason(jobs)
    assert "agent Agent" in in_process_reason([(Agent(), {"predictor": "ar"})])
    with caplog.at_level(logging.INFO, logger="agents.evaluation"):
        assert _jobs_for(2, jobs) == 1
    assert "running in this process, not on 2 workers" in caplog.text


def test_an_env_cache_keeps_its_worker_processes_for_the_run():
    """One set of workers for every call that shares the cache (a new set when the count
    changes), shut down by close(): a benchmark pays the spawn and the env builds once."""
    import os

    from agents.evaluation import EnvCache

    with EnvCache() as envs:
        pool = envs.workers(2)
        pids = {pool.submit(os.getpid).result() for _ in range(6)}
        assert envs.workers(2) is pool and len(pids) <= 2 and os.getpid() not in pids
        other = envs.workers(1)
        assert other is not pool
    with pytest.raises(RuntimeError):  # closed with the cache
        other.submit(os.getpid)


def _record(seed: int, outcome: str) -> EpisodeRecord:
    return EpisodeRecord(seed=seed, outcomes=(outcome,), oracle_at_wave_offs=(), elapsed_s=60.0,
                         recovery_time_s=60.0 if outcome == "trap" else None, terminated=True,
                         truncated=False, total_reward=0.0, n_steps=10)


def test_a_paired_difference_needs_the_same_seeds() -> None:
    a = [_record(1, "trap"), _record(2, "trap")]
    b = [_record(1, "trap"), _record(2, "ramp_strike")]
    d = paired_cost_difference(a, b, n_boot=200)
    assert d.value == pytest.approx(-Costs().c_unsafe / 2)
    for other in ([_record(2, "trap"), _record(1, "ramp_strike")],  # same seeds, other order
                  [_record(1, "trap"), _record(3, "ramp_strike")]):
        with pytest.raises(ValueError, match="same seeds in the same order"):
            paired_cost_difference(a, other, n_boot=200)


def test_n_episodes_never_exceeds_the_seeds_given() -> None:
    from agents.evaluation import resolve_seeds

    assert resolve_seeds(3, [5, 6, 7]) == [5, 6, 7]
    for n in (4, 5):
        with pytest.raises(ValueError, match=f"n_episodes={n} exceeds the 3 seeds given"):
            resolve_seeds(n, [5, 6, 7])
