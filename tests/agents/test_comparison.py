"""Paired comparisons of two agents (``agents.comparison``): design numbers against hand values,
the cluster bootstrap's coverage and width, ratio, McNemar and cost-ratio statistics against
hand computations, and the argument checks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from agents.comparison import (
    DEFAULT_COST_RATIOS,
    McNemar,
    PairedDifference,
    break_even_ratio,
    cluster_bootstrap_mean,
    cost_ratio_curve,
    matched_safety_waveoffs,
    mcnemar,
    min_detectable_difference,
    n_for_difference,
    paired_difference,
    paired_ratio_difference,
    ratio_per,
    stratified_difference,
    stratified_mean,
)
from agents.stats import Estimate
from predictor._lib.intervals import bootstrap_interval

# z_{0.975} + z_{0.8} = 1.959964 + 0.841621 (normal tables)
Z_SUM = 2.8015852


# --------------------------------------------------------------------------- design numbers


@pytest.mark.parametrize(("sd", "n"), [(1.0, 1), (1.0, 100), (2.0, 25), (0.3, 1200)])
def test_mdd_matches_hand_formula(sd, n):
    assert min_detectable_difference(sd, n) == pytest.approx(Z_SUM * sd / math.sqrt(n), rel=1e-7)


def test_mdd_other_alpha_and_power():
    # z_{0.995} = 2.5758293, z_{0.9} = 1.2815516
    assert min_detectable_difference(1.0, 4, alpha=0.01, power=0.9) == pytest.approx(
        (2.5758293 + 1.2815516) / 2, rel=1e-7)


def test_n_for_difference_hand_value():
    # (2.8015852 / 0.28) ** 2 = 100.11 -> 101 pairs
    assert n_for_difference(1.0, 0.28) == 101
    assert n_for_difference(0.0, 0.1) == 1


@pytest.mark.parametrize("sd", [0.05, 0.4, 1.0, 7.5])
@pytest.mark.parametrize("n", [1, 2, 17, 100, 2500])
def test_n_for_difference_inverts_mdd(sd, n):
    delta = min_detectable_difference(sd, n)
    assert n_for_difference(sd, delta) == n
    m = n_for_difference(sd, delta * 0.97)
    assert m > n
    assert min_detectable_difference(sd, m) <= delta * 0.97 < min_detectable_difference(sd, m - 1)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: min_detectable_difference(-1.0, 10), "sd"),
        (lambda: min_detectable_difference(1.0, 0), "n"),
        (lambda: min_detectable_difference(1.0, 2.5), "n"),
        (lambda: min_detectable_difference(1.0, 10, alpha=1.0), "alpha"),
        (lambda: min_detectable_difference(1.0, 10, power=0.0), "power"),
        (lambda: n_for_difference(1.0, 0.0), "delta"),
        (lambda: n_for_difference(math.nan, 0.1), "sd"),
    ],
)
def test_design_numbers_reject_bad_arguments(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# --------------------------------------------------------------------------- the bootstrap


def test_unit_bootstrap_is_the_projects_bootstrap():
    x = np.random.default_rng(1).normal(size=137)
    mean, low, high = cluster_bootstrap_mean(x, n_boot=1000, seed=7)
    ref = bootstrap_interval(lambda i: x[i].mean(), x.size, n_boot=1000, seed=7)
    assert mean == pytest.approx(x.mean(), abs=1e-15)
    assert (low, high) == pytest.approx(ref, abs=1e-12)
    # a single cluster falls back to the within-cluster (unit) resampling
    assert cluster_bootstrap_mean(x, np.zeros(x.size), n_boot=1000, seed=7) == (mean, low, high)


def test_bootstrap_is_seeded():
    rng = np.random.default_rng(2)
    x, cl = rng.normal(size=120), rng.integers(0, 12, size=120)
    assert cluster_bootstrap_mean(x, cl, seed=3) == cluster_bootstrap_mean(x, cl, seed=3)
    assert cluster_bootstrap_mean(x, cl, seed=3) != cluster_bootstrap_mean(x, cl, seed=4)
    # labels of any dtype: the same partition gives the same draws
    labels = np.array([f"record-{c:02d}" for c in cl])
    assert cluster_bootstrap_mean(x, labels, seed=3) == cluster_bootstrap_mean(x, cl, seed=3)


def test_bootstrap_interval_covers_true_mean():
    hits = 0
    for s in range(200):
        x = np.random.default_rng(1000 + s).normal(0.5, 1.0, size=40)
        _, low, high = cluster_bootstrap_mean(x, n_boot=500, seed=s)
        hits += low <= 0.5 <= high
    assert 0.88 <= hits / 200 <= 0.99


def test_two_stage_bootstrap_covers_true_mean_with_cluster_effects():
    cl = np.repeat(np.arange(30), 5)
    hits = 0
    for s in range(200):
        rng = np.random.default_rng(5000 + s)
        x = 0.5 + rng.normal(size=30)[cl] + rng.normal(size=cl.size)
        _, low, high = cluster_bootstrap_mean(x, cl, n_boot=500, seed=s)
        hits += low <= 0.5 <= high
    assert 0.88 <= hits / 200 <= 0.99


def _width(x, cl):
    _, low, high = cluster_bootstrap_mean(x, cl, n_boot=1000, seed=0)
    return high - low


def test_two_stage_is_wider_when_clusters_differ():
    rng = np.random.default_rng(11)
    cl = np.repeat(np.arange(20), 10)
    x = rng.normal(size=20)[cl] + rng.normal(size=cl.size)
    assert _width(x, cl) > 1.8 * _width(x, None)


def test_cluster_width_without_cluster_effect():
    # No cluster effect: resampling whole clusters reproduces the unit bootstrap's variance
    # (a second, within-cluster stage would count it twice: about sqrt(2) times as wide)
    rng = np.random.default_rng(12)
    cl = np.repeat(np.arange(40), 10)
    ratios = [_width(x, cl) / _width(x, None) for x in rng.normal(size=(10, cl.size))]
    assert 0.8 < np.mean(ratios) < 1.15


def test_bootstrap_empty_and_bad_arguments():
    assert all(math.isnan(v) for v in cluster_bootstrap_mean(np.array([])))
    with pytest.raises(ValueError, match="values"):
        cluster_bootstrap_mean(np.array([1.0, math.nan]))
    with pytest.raises(ValueError, match="clusters"):
        cluster_bootstrap_mean(np.ones(5), np.zeros(4))
    with pytest.raises(ValueError, match="n_boot"):
        cluster_bootstrap_mean(np.ones(5), n_boot=0)


# --------------------------------------------------------------------------- paired differences


def test_paired_difference_fields():
    rng = np.random.default_rng(21)
    a = rng.normal(0.3, 1.0, size=200)
    b = a - 0.1 + rng.normal(0, 0.2, size=200)
    cl = np.repeat(np.arange(20), 10)
    d = paired_difference(a, b, cl, n_boot=1000, seed=0)
    assert d.mean == pytest.approx(np.mean(a - b), abs=1e-12)
    assert d.sd == pytest.approx(np.std(a - b, ddof=1), abs=1e-12)
    assert (d.n, d.n_clusters) == (200, 20)
    assert d.mdd == pytest.approx(Z_SUM * d.sd / math.sqrt(200), rel=1e-7)
    assert (d.low, d.high) == cluster_bootstrap_mean(a - b, cl, n_boot=1000, seed=0)[1:]
    assert d.low < d.mean < d.high and d.resolved
    assert d.to_dict()["resolved"] is True and d.to_dict()["mean"] == d.mean
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.mean = 0.0  # type: ignore[misc]
    assert paired_difference(a, b).n_clusters == 200


def test_common_random_numbers_narrow_the_interval():
    rng = np.random.default_rng(22)
    episode = rng.normal(0, 1.0, size=300)  # shared by both agents on the same seeds
    a = episode + 0.05 + rng.normal(0, 0.1, size=300)
    b = episode + rng.normal(0, 0.1, size=300)
    paired = paired_difference(a, b)
    _, la, ha = cluster_bootstrap_mean(a)
    _, lb, hb = cluster_bootstrap_mean(b)
    assert paired.resolved and not (la > hb or lb > ha)  # unpaired intervals overlap


def test_paired_difference_str_and_resolved():
    d = PairedDifference(mean=0.012, low=0.004, high=0.0201, sd=0.1, n=100, n_clusters=100,
                         mdd=0.028)
    assert str(d) == "+0.012 [+0.004, +0.0201]" and d.resolved
    e = PairedDifference(mean=-12.5, low=-30.0, high=4.25, sd=1.0, n=9, n_clusters=3, mdd=0.9)
    assert str(e) == "-12.5 [-30, +4.25]" and not e.resolved
    nan = PairedDifference(math.nan, math.nan, math.nan, math.nan, 0, 0, math.nan)
    assert str(nan) == "n/a" and not nan.resolved


@pytest.mark.parametrize(
    ("a", "b", "clusters", "name"),
    [
        (np.ones(5), np.ones(4), None, "b"),
        (np.array([1.0, math.nan]), np.ones(2), None, "a"),
        (np.ones(3), np.array([1.0, math.inf, 0.0]), None, "b"),
        (np.ones((2, 2)), np.ones((2, 2)), None, "a"),
        (np.ones(4), np.ones(4), np.arange(3), "clusters"),
        (np.ones(4), np.ones(4), np.array([0.0, 1.0, math.nan, 1.0]), "clusters"),
    ],
)
def test_paired_difference_rejects_bad_inputs(a, b, clusters, name):
    with pytest.raises(ValueError, match=name):
        paired_difference(a, b, clusters)


# --------------------------------------------------------------------------- ratios


NUM_A, DEN_A = np.array([1, 0, 2, 0, 0, 1]), np.array([10, 10, 20, 10, 5, 5])
NUM_B, DEN_B = np.array([0, 1, 0, 0, 0, 0]), np.array([10, 10, 10, 10, 10, 10])


def test_paired_ratio_difference_hand_value():
    # a: 4 / 60 per approach, b: 1 / 60 -> 1000 * 3 / 60 = 50 per 1,000 approaches
    d = paired_ratio_difference(NUM_A, DEN_A, NUM_B, DEN_B, n_boot=1000)
    assert d.mean == pytest.approx(50.0, abs=1e-12)
    assert d.low <= d.mean <= d.high
    assert (d.n, d.n_clusters) == (6, 6)
    assert d.mdd == pytest.approx(Z_SUM * d.sd / math.sqrt(6), rel=1e-7)


def test_paired_ratio_difference_resamples_episodes_once_for_both():
    rng = np.random.default_rng(31)
    den_a, den_b = rng.integers(1, 4, size=150), rng.integers(1, 4, size=150)
    num_a, num_b = rng.binomial(den_a, 0.05), rng.binomial(den_b, 0.02)

    def stat(i):
        return 1000 * (num_a[i].sum() / den_a[i].sum() - num_b[i].sum() / den_b[i].sum())

    d = paired_ratio_difference(num_a, den_a, num_b, den_b, n_boot=800, seed=5)
    assert (d.low, d.high) == pytest.approx(bootstrap_interval(stat, 150, n_boot=800, seed=5),
                                            abs=1e-9)


def test_ratio_delta_method_sd_matches_bootstrap_se():
    rng = np.random.default_rng(32)
    n = 400
    den_a, den_b = rng.integers(1, 5, size=n), rng.integers(1, 5, size=n)
    num_a, num_b = rng.binomial(den_a, 0.2), rng.binomial(den_b, 0.1)
    d = paired_ratio_difference(num_a, den_a, num_b, den_b)
    boot = [1000 * (num_a[i].sum() / den_a[i].sum() - num_b[i].sum() / den_b[i].sum())
            for i in rng.integers(0, n, size=(1000, n))]
    assert d.sd / math.sqrt(n) == pytest.approx(np.std(boot), rel=0.1)


def test_ratio_per_hand_value():
    e = ratio_per(NUM_A, DEN_A, n_boot=500)
    assert isinstance(e, Estimate)
    assert (e.value, e.n) == (pytest.approx(1000 * 4 / 60), 6)
    assert e.low <= e.value <= e.high
    assert ratio_per(NUM_A, DEN_A, scale=1.0, n_boot=500).value == pytest.approx(4 / 60)
    clustered = ratio_per(NUM_A, DEN_A, clusters=[0, 0, 1, 1, 2, 2], n_boot=500)
    assert clustered.value == e.value and clustered.low <= clustered.value <= clustered.high


def test_ratio_zero_denominator_and_bad_inputs():
    assert math.isnan(ratio_per([0, 0], [0, 0]).value)
    assert math.isnan(paired_ratio_difference([0], [0], [1], [2]).mean)
    with pytest.raises(ValueError, match="den_a"):
        paired_ratio_difference([1, 0], [1, -1], [0, 0], [1, 1])
    with pytest.raises(ValueError, match="num_b"):
        paired_ratio_difference([1, 0], [1, 1], [0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="scale"):
        ratio_per([1], [1], scale=0.0)


# --------------------------------------------------------------------------- McNemar


def test_mcnemar_hand_case():
    a = np.array([True] * 8 + [False] * 1 + [True] * 3 + [False] * 5)
    b = np.array([False] * 8 + [True] * 1 + [True] * 3 + [False] * 5)
    m = mcnemar(a, b)
    assert (m.a_only, m.b_only, m.both, m.neither) == (8, 1, 3, 5)
    # 2 * P(Bin(9, 1/2) <= 1) = 2 * 10 / 512
    assert m.p_value == pytest.approx(0.0390625, abs=1e-12)
    assert m.to_dict() == dataclasses.asdict(m) and isinstance(m, McNemar)
    assert mcnemar(b, a).p_value == pytest.approx(m.p_value)


def test_mcnemar_no_discordant_pairs_and_inputs():
    assert mcnemar([1, 0, 1], [1, 0, 1]).p_value == 1.0
    assert mcnemar([1, 0], [0, 1]).p_value == 1.0
    with pytest.raises(ValueError, match="a"):
        mcnemar([0, 2], [0, 1])
    with pytest.raises(ValueError, match="b"):
        mcnemar([True, False], [True])


# --------------------------------------------------------------------------- costs


def _costs_case():
    # 100 episodes: a 1 unsafe, 80 wave-offs; b 3 unsafe, 30 wave-offs
    ua, ub = np.zeros(100), np.zeros(100)
    ua[0], ub[[1, 2, 3]] = 1, 1
    wa, wb = np.zeros(100), np.zeros(100)
    wa[:80], wb[50:80] = 1, 1
    return ua, wa, ub, wb


def test_break_even_ratio_hand_case():
    ua, wa, ub, wb = _costs_case()
    # du = -0.02, dw = +0.5 -> r* = 25; above it a (fewer unsafe) is cheaper
    assert break_even_ratio(ua, wa, ub, wb) == pytest.approx(25.0)
    lo, at, hi = cost_ratio_curve(ua, wa, ub, wb, ratios=[10, 25, 100], n_boot=200)
    assert lo["difference"].mean > 0 > hi["difference"].mean
    assert at["difference"].mean == pytest.approx(0.0, abs=1e-12)


def test_break_even_ratio_without_positive_crossing():
    ua, wa, ub, wb = _costs_case()
    assert math.isnan(break_even_ratio(ua, wa, ua, wb))  # no unsafe difference
    assert math.isnan(break_even_ratio(ua, wb, ub, wa))  # a: fewer unsafe and wave-offs
    assert math.isnan(break_even_ratio(ua, wa, ub, wa))  # equal wave-offs: r* = 0


def test_cost_ratio_curve_equals_direct_mean():
    rng = np.random.default_rng(41)
    ua, ub = rng.random(300) < 0.01, rng.random(300) < 0.03
    wa, wb = rng.poisson(0.4, 300), rng.poisson(0.2, 300)
    cl = np.repeat(np.arange(30), 10)
    curve = cost_ratio_curve(ua, wa, ub, wb, clusters=cl, n_boot=300)
    assert [p["ratio"] for p in curve] == list(DEFAULT_COST_RATIOS)
    for p in curve:
        r, d = p["ratio"], p["difference"]
        assert d.mean == pytest.approx(np.mean(r * ua + wa - (r * ub + wb)), abs=1e-9)
        assert d == paired_difference(r * ua + wa, r * ub + wb, cl, n_boot=300)
        assert d.n_clusters == 30


def test_cost_ratio_curve_bad_inputs():
    ua, wa, ub, wb = _costs_case()
    with pytest.raises(ValueError, match="ratios"):
        cost_ratio_curve(ua, wa, ub, wb, ratios=[10, 0])
    with pytest.raises(ValueError, match="waveoffs_b"):
        break_even_ratio(ua, wa, ub, wb[:-1])


def test_matched_safety_waveoffs_interpolates_by_hand():
    curve_a = [(0.03, 0.10), (0.01, 0.30), (0.02, 0.20)]  # unsorted
    curve_b = [(0.0, 0.50), (0.04, 0.10)]
    wa, wb = matched_safety_waveoffs(curve_a, curve_b, 0.015)
    assert wa == pytest.approx(0.25) and wb == pytest.approx(0.35)
    wa, wb = matched_safety_waveoffs(curve_a, curve_b, 0.035)
    assert math.isnan(wa) and wb == pytest.approx(0.15)
    # equal unsafe rates are averaged
    assert matched_safety_waveoffs([(0.0, 0.4), (0.0, 0.2), (0.1, 0.0)], curve_b, 0.05)[0] == (
        pytest.approx(0.15))
    with pytest.raises(ValueError, match="curve_b"):
        matched_safety_waveoffs(curve_a, [(0.0, math.nan)], 0.01)
    with pytest.raises(ValueError, match="curve_a"):
        matched_safety_waveoffs([], curve_b, 0.01)
    with pytest.raises(ValueError, match="unsafe_level"):
        matched_safety_waveoffs(curve_a, curve_b, math.nan)


# --------------------------------------------------------------------------- strata


def _population(rng, n):
    """Three strata with shares 0.7 / 0.2 / 0.1 and means 0 / 1 / 10."""
    h = rng.choice(3, size=n, p=[0.7, 0.2, 0.1])
    x = np.array([0.0, 1.0, 10.0])[h] + rng.normal(size=n)
    return x, h


def test_stratified_mean_is_unbiased_and_its_error_is_right():
    rng = np.random.default_rng(5)
    weights = {0: 0.7, 1: 0.2, 2: 0.1}
    truth = 0.2 * 1.0 + 0.1 * 10.0
    est, ses, plain = [], [], []
    for _ in range(2000):
        x, h = _population(rng, 200)
        m, se, n = stratified_mean(x, h, weights)
        est.append(m)
        ses.append(se)
        plain.append(x.mean())
    est = np.array(est)
    assert abs(est.mean() - truth) < 3 * est.std() / math.sqrt(est.size)  # unbiased
    assert np.mean(ses) == pytest.approx(est.std(), rel=0.1)  # the standard error is right
    assert est.var() < 0.5 * np.var(plain)  # the strata's chance shares are removed


def test_stratified_difference_interval_and_design_sd():
    rng = np.random.default_rng(6)
    x, h = _population(rng, 400)
    y = x - 0.5
    d = stratified_difference(x, y, h, {0: 0.7, 1: 0.2, 2: 0.1})
    assert d.mean == pytest.approx(0.5) and d.low == pytest.approx(0.5)  # no spread
    z = x + rng.normal(size=x.size)
    d = stratified_difference(z, x, h, {0: 0.7, 1: 0.2, 2: 0.1})
    m, se, n = stratified_mean(z - x, h, {0: 0.7, 1: 0.2, 2: 0.1})
    assert d.mean == m and d.high - d.low == pytest.approx(2 * 1.959964 * se)
    assert d.sd == pytest.approx(se * math.sqrt(n))
    assert d.mdd == pytest.approx(min_detectable_difference(d.sd, n))


def test_stratified_mean_refuses_what_would_bias_it():
    x = np.array([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="no unit"):
        stratified_mean(x, ["a", "a", "a"], {"a": 0.5, "b": 0.5})
    with pytest.raises(ValueError, match="no weight"):
        stratified_mean(x, ["a", "b", "c"], {"a": 0.5, "b": 0.5})
    with pytest.raises(ValueError, match="summing to 1"):
        stratified_mean(x, ["a", "a", "b"], {"a": 0.5, "b": 0.6})
    with pytest.raises(ValueError, match="labels"):
        stratified_mean(x, ["a"], {"a": 1.0})


def test_ratio_of_sums_takes_signed_terms_and_resamples_them_together():
    from agents.comparison import ratio_of_sums

    rng = np.random.default_rng(3)
    den = rng.normal(1.0, 2.0, 300)  # signed per-unit terms, a positive sum
    num = 0.4 * den + rng.normal(0.0, 0.1, 300)
    r = ratio_of_sums(num, den, n_boot=400)
    assert r.value == pytest.approx(num.sum() / den.sum()) and r.n == 300
    assert r.low < r.value < r.high and abs(r.value - 0.4) < 0.05
    clusters = np.repeat(np.arange(6), 50)
    assert ratio_of_sums(num, den, clusters, n_boot=400).value == r.value
    assert math.isnan(ratio_of_sums(num, -np.abs(den)).value)  # no positive denominator
    with pytest.raises(ValueError, match="den"):
        ratio_per(num, den)  # counts per unit: a negative denominator is refused
