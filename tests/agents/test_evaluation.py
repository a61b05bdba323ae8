"""The evaluation harness and sweeps on the real DeckLanding-v0 (cheap predictors, tmp cache)."""

from __future__ import annotations

import pytest

from agents import (
    SUMMARY_KEYS,
    TEST_SEEDS,
    AlwaysLand,
    CurrentStateThresholdAgent,
    OracleAgent,
    RandomAgent,
    ThresholdAgent,
    evaluate,
)
from agents.benchmark.sweep import threshold_sweep, value_of_predictor
from agents.evaluation import SAFE_LANDING, UNSAFE, run_many

N = 40


@pytest.fixture(scope="module")
def env_kwargs(tmp_path_factory):
    return {"cache_dir": str(tmp_path_factory.mktemp("forecast-cache"))}


def test_published_seed_lists_are_disjoint() -> None:
    from agents.evaluation import TRAIN_SEEDS, VALIDATION_SEEDS

    lists = {"train": TRAIN_SEEDS, "validation": VALIDATION_SEEDS, "test": TEST_SEEDS}
    for name, seeds in lists.items():
        assert len(seeds) == len(set(seeds)) == 10_000, name
        assert all(isinstance(s, int) and s >= 0 for s in seeds), name
    assert not set(TRAIN_SEEDS) & set(VALIDATION_SEEDS)
    assert not set(TRAIN_SEEDS) & set(TEST_SEEDS)
    assert not set(VALIDATION_SEEDS) & set(TEST_SEEDS)
    assert VALIDATION_SEEDS[0] == 2_000_000 and TEST_SEEDS[0] == 1_000_000  # published


def test_outcome_names_match_the_env() -> None:
    import deck_env

    assert UNSAFE == frozenset(deck_env.UNSAFE_OUTCOMES)
    assert SAFE_LANDING == frozenset(deck_env.SAFE_LANDING_OUTCOMES)


def test_evaluate_summary_and_records(env_kwargs) -> None:
    kw = dict(env_kwargs, predictor="none")
    res = evaluate(AlwaysLand(), kw, n_episodes=N, progress=False)
    assert tuple(res.summary) == SUMMARY_KEYS
    assert [e.seed for e in res.episodes] == list(TEST_SEEDS[:N])
    for e in res.episodes:
        assert e.n_wave_offs == 0 and e.missed_opportunities == 0
        assert e.outcomes[-1] in {"trap", "hard_landing", "ramp_strike", "attitude_exceeded",
                                  "bolter"}
    s = res.summary
    n_trap = sum(e.recovered for e in res.episodes)
    assert s["safe_recovery_rate"].k == n_trap and s["safe_recovery_rate"].n == N
    assert s["wave_offs_per_recovery"].value == 0
    assert s["missed_opportunity_rate"].value == 0
    total = s["safe_recovery_rate"].value + s["unsafe_landing_rate"].value \
        + s["budget_exhausted_rate"].value + res.details["truncated_rate"].value
    assert total == pytest.approx(1.0)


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


def test_dict_observations_give_the_same_decisions(env_kwargs) -> None:
    kw = dict(env_kwargs, predictor="none")
    flat = evaluate(CurrentStateThresholdAgent(0.0), kw, n_episodes=10, progress=False)
    as_dict = evaluate(CurrentStateThresholdAgent(0.0), dict(kw, obs_mode="dict"),
                       n_episodes=10, progress=False)
    assert flat.episodes == as_dict.episodes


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
    with pytest.raises(ValueError, match="sweep parameter"):
        threshold_sweep(("none",), (0.1,), param="colour", env_kwargs=env_kwargs, n_episodes=2)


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
