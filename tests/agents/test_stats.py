"""Wilson intervals, bootstraps and the evaluation summary from constructed episode records.

Also here (the aspects marked `pinned` or `hardening`):

* Pins of ``agents.stats`` (issue 13): the result objects carry exactly the numbers of
  ``predictor._lib.intervals``, with the seed and bootstrap size they were asked for.
  ``scripts/mutation_test.py`` plants mutations in ``agents/stats.py`` that these must kill.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.evaluation import SUMMARY_KEYS, Costs, EpisodeRecord, resolve_seeds, summarize
from agents.stats import (
    Estimate,
    Rate,
    UnsafeLandingRate,
    bootstrap_interval,
    estimate,
    format_interval,
    rate,
    wilson_interval,
)


@pytest.mark.parametrize(
    ("k", "n", "low", "high", "tol"),
    [
        # Wilson score intervals (z = 1.959964), e.g. Newcombe (1998) Table I / Wikipedia,
        # checked to half a unit of the last printed digit
        (0, 10, 0.0, 0.27753, 5e-6),
        (5, 10, 0.23659, 0.76341, 5e-6),
        (10, 10, 0.72247, 1.0, 5e-6),
        (1, 10, 0.01788, 0.40415, 5e-6),
        (81, 263, 0.2553, 0.3662, 5e-5),  # Newcombe (1998), Table II: 81/263
    ],
)
def test_wilson_known_values(k: int, n: int, low: float, high: float, tol: float) -> None:
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=tol)
    assert hi == pytest.approx(high, abs=tol)


def test_wilson_edge_cases_and_bad_input() -> None:
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert math.isnan(rate(0, 0).value)
    for k, n in [(-1, 10), (11, 10), (1, -1)]:
        with pytest.raises(ValueError, match="k <= n"):
            wilson_interval(k, n)


def test_bootstrap_is_seeded_and_covers_the_mean() -> None:
    x = np.random.default_rng(1).normal(size=200)
    a = bootstrap_interval(lambda i: float(x[i].mean()), 200, seed=3)
    b = bootstrap_interval(lambda i: float(x[i].mean()), 200, seed=3)
    assert a == b
    assert a[0] < x.mean() < a[1]
    half = 1.96 * x.std() / math.sqrt(200)
    # measured 1.005 x the normal-theory width (0.98-1.05 over seeds 3-7 with 1000 resamples);
    # a 90 % interval would be 0.84 x
    assert a[1] - a[0] == pytest.approx(2 * half, rel=0.06)


def _ep(seed, outcomes, oracle=(), elapsed=20.0, rec=None, terminated=True, truncated=False):
    return EpisodeRecord(
        seed=seed,
        outcomes=tuple(outcomes),
        oracle_at_wave_offs=tuple(oracle),
        elapsed_s=elapsed,
        recovery_time_s=rec,
        terminated=terminated,
        truncated=truncated,
        total_reward=0.0,
        n_steps=10,
    )


def test_summary_from_constructed_records() -> None:
    eps = [
        _ep(0, ["trap"], rec=18.0),
        _ep(1, ["wave_off", "trap"], oracle=["trap"], rec=100.0),  # a missed opportunity
        _ep(2, ["wave_off", "bolter", "hard_landing"], oracle=["ramp_strike"]),
        _ep(3, ["wave_off", "wave_off", "wave_off"], oracle=["bolter", "hard_landing", "trap"]),
    ]
    summary, details = summarize(eps, costs=Costs(c_unsafe=10, c_waveoff=1, c_bolter=2,
                                                  c_time=0.0, c_budget=5))
    assert tuple(summary) == SUMMARY_KEYS
    assert summary["safe_recovery_rate"].value == 0.5
    assert summary["unsafe_landing_rate"].value == 0.25
    # landings: trap, trap, bolter, hard_landing -> 1 unsafe of 4
    assert summary["unsafe_landing_rate"].per_landing.k == 1
    assert summary["unsafe_landing_rate"].per_landing.n == 4
    assert summary["wave_offs_per_recovery"].value == pytest.approx(5 / 2)
    assert summary["bolters_per_recovery"].value == pytest.approx(1 / 2)
    assert summary["budget_exhausted_rate"].k == 1
    assert summary["mean_time_to_recovery_s"].value == pytest.approx(59.0)
    # missed (would-be traps): ep1, ep3 = 2 of 9 approaches; a would-be bolter is not missed
    assert (summary["missed_opportunity_rate"].k, summary["missed_opportunity_rate"].n) == (2, 9)
    assert details["missed_per_wave_off"].k == 2 and details["missed_per_wave_off"].n == 5
    assert details["wave_offs_of_bolters"] == 1 and details["wave_offs_of_unsafe"] == 2
    # costs: 0; 1; 10 + 1 + 2; 3 + 5  -> mean 22 / 4
    assert summary["expected_cost"].value == pytest.approx(22 / 4)
    for key in ("safe_recovery_rate", "budget_exhausted_rate", "missed_opportunity_rate"):
        r = summary[key]
        assert r.low <= r.value <= r.high
    assert details["outcome_counts"]["wave_off"] == 5


def test_summary_and_seed_errors() -> None:
    with pytest.raises(ValueError, match="zero episodes"):
        summarize([])
    with pytest.raises(ValueError, match="n_episodes must be >= 1"):
        resolve_seeds(0, None)
    with pytest.raises(ValueError, match="exceeds"):
        resolve_seeds(5, [1, 2])
    with pytest.raises(ValueError, match="c_unsafe"):
        Costs(c_unsafe=-1.0)
    assert resolve_seeds(3, [7, 8, 9, 10]) == [7, 8, 9]


@pytest.mark.parametrize(("n", "seed"), [(40, 0), (300, 3), (7, 12)])
def test_bootstrap_at_literal_quantiles_is_the_value_of_predictor_twins_bit_for_bit(n, seed):
    """``bootstrap_interval(..., quantiles=(0.025, 0.975))`` gives the numbers of the two
    hand-written paired bootstraps of the decision benchmarks' ``value_of_predictor``
    (:mod:`agents.benchmark.decisions` and :mod:`agents.benchmark.sweep`), so they can use it
    (the same draws: :func:`predictor._lib.intervals.bootstrap_indices`)."""
    rng = np.random.default_rng(n)
    base, orc = rng.exponential(2.0, n), rng.exponential(0.5, n)
    pred = rng.exponential(1.0, (3, n))  # a predictor's cost per threshold and episode
    base_m = np.vstack([base, base * 1.1])

    def closed(rows):  # decisions.py's twin
        gap = base[rows].mean() - orc[rows].mean()
        return float((base[rows].mean() - pred[0][rows].mean()) / gap) if gap > 1e-12 else math.nan

    def gap_closed(rows):  # sweep.py's twin (the best threshold re-selected per resample)
        c_base = base_m[:, rows].mean(axis=1).min()
        gap = c_base - orc[rows].mean()
        c_pred = pred[:, rows].mean(axis=1).min()
        return float((c_base - c_pred) / gap) if gap > 1e-12 else math.nan

    idx = np.random.default_rng(seed).integers(0, n, size=(1000, n))
    for stat in (closed, gap_closed):
        boots = np.array([stat(r) for r in idx])
        boots = boots[np.isfinite(boots)]
        twin = tuple(float(x) for x in np.quantile(boots, [0.025, 0.975]))
        assert bootstrap_interval(stat, n, 1000, seed, quantiles=(0.025, 0.975)) == twin


# --- pinned: from test_stats_pinned.py ----------


X = np.random.default_rng(2).exponential(size=60)


def _mean(idx: np.ndarray) -> float:
    return float(X[idx].mean())


@pytest.mark.pinned
def test_estimate_is_the_statistic_on_all_units_with_the_seeded_bootstrap():
    e = estimate(_mean, X.size, n_boot=250, seed=9)
    assert isinstance(e, Estimate)
    assert e.value == pytest.approx(X.mean(), rel=1e-15)
    assert (e.low, e.high) == bootstrap_interval(_mean, X.size, n_boot=250, seed=9)
    assert (e.low, e.high) != bootstrap_interval(_mean, X.size, n_boot=250, seed=0)
    assert e.n == X.size
    empty = estimate(_mean, 0)
    assert math.isnan(empty.value) and math.isnan(empty.low) and empty.n == 0


@pytest.mark.pinned
@pytest.mark.parametrize(("k", "n"), [(0, 12), (3, 12), (12, 12), (7, 1000)])
def test_rate_is_k_over_n_with_the_wilson_interval(k, n):
    r = rate(k, n)
    assert isinstance(r, Rate)
    assert r.value == k / n
    assert (r.low, r.high) == wilson_interval(k, n)
    assert (r.k, r.n) == (k, n)
    assert r.to_dict() == {"value": k / n, "low": r.low, "high": r.high, "k": k, "n": n}


@pytest.mark.pinned
def test_unsafe_rate_dict_nests_the_per_landing_rate():
    per = rate(2, 9)
    u = UnsafeLandingRate(**rate(2, 30).to_dict(), per_landing=per)
    d = u.to_dict()
    assert d["k"] == 2 and d["n"] == 30 and d["value"] == 2 / 30
    assert d["per_landing"] == per.to_dict()


@pytest.mark.pinned
def test_format_interval():
    assert format_interval(0.123, 0.101, 0.148, percent=True) == "12.3 % [10.1, 14.8]"
    assert format_interval(0.412, 0.38, 0.45) == "0.412 [0.38, 0.45]"
    assert format_interval(math.nan, 0.0, 1.0) == "n/a"
    assert str(rate(1, 4)) == "25.0 % [{:.1f}, {:.1f}]".format(
        *(100 * v for v in wilson_interval(1, 4)))


def test_check_count_takes_integers_at_or_above_the_minimum_and_names_the_setting():
    from agents.stats import check_count

    assert check_count("n", 3) == 3 and type(check_count("n", np.int64(3))) is int
    assert check_count("n", 0) == 0
    for bad in (True, 2.0, "2", None, -1):
        with pytest.raises(ValueError, match="n_boot must be an integer >= 0"):
            check_count("n_boot", bad)
    with pytest.raises(ValueError, match="max_approaches must be an integer >= 1, got 0"):
        check_count("max_approaches", 0, minimum=1)
