"""agents.benchmark.resolution: the paired comparisons, per-approach rates and the anchored
value, against hand counts on constructed episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.benchmark.resolution import RESOLVE_COST, attainable_gap, compare, row_metrics
from agents.comparison import min_detectable_difference
from agents.evaluation import Costs, EpisodeRecord


def _episodes(outcomes_of, n=600, records=6):
    return tuple(EpisodeRecord(seed=i, outcomes=tuple(outcomes_of(i)), oracle_at_wave_offs=(),
                               elapsed_s=20.0, recovery_time_s=None, terminated=True,
                               truncated=False, total_reward=0.0, n_steps=40,
                               record_index=i % records)
                 for i in range(n))


def test_row_metrics_count_per_1000_approaches():
    # every 3rd episode: wave-off then trap (2 approaches), else a trap; every 10th unsafe
    eps = _episodes(lambda i: ["low_ramp_clearance"] if i % 10 == 0 else
                    (["wave_off", "trap"] if i % 3 == 0 else ["trap"]))
    m = row_metrics(eps, n_boot=200)
    n_app = sum(e.n_approaches for e in eps)
    assert m["n_approaches"] == n_app and m["n_episodes"] == 600 and m["n_records"] == 6
    assert m["unsafe_per_1000_approaches"].value == pytest.approx(1000 * 60 / n_app)
    n_wo = sum(1 for i in range(600) if i % 10 and i % 3 == 0)
    assert m["wave_offs_per_1000_approaches"].value == pytest.approx(1000 * n_wo / n_app)
    assert m["traps_per_1000_approaches"].value == pytest.approx(1000 * 540 / n_app)
    assert m["truncated_share"] == 0.0
    u = m["unsafe_per_1000_approaches"]
    assert u.low <= u.value <= u.high


def test_compare_resolves_a_real_difference_and_ties_identical_agents():
    a = _episodes(lambda i: ["hard_landing"] if i % 8 == 0 else ["trap"])
    b = _episodes(lambda i: ["wave_off", "trap"] if i % 8 == 0 else ["trap"])
    c = compare("a", a, "b", b, Costs(), n_boot=400)
    # a lands unsafely (10) where b waves off (0.05): 75 episodes of 600
    assert c.cost.mean == pytest.approx(75 * (10.0 - 0.05) / 600)
    assert c.cost.resolved and c.resolved and c.cost.low > 0
    assert c.unsafe_episodes.a_only == 75 and c.unsafe_episodes.b_only == 0
    n_app_a, n_app_b = 600, 675
    assert c.unsafe_per_1000.mean == pytest.approx(1000 * 75 / n_app_a)
    assert c.wave_offs_per_1000.mean == pytest.approx(-1000 * 75 / n_app_b)
    assert c.cost.mdd == pytest.approx(min_detectable_difference(c.cost.sd, 600))
    assert c.n_for_resolve >= math.ceil((2.8 * c.cost.sd / RESOLVE_COST) ** 2)
    # break-even: a costs r per unsafe landing, b one wave-off: equal at r = 1 per episode
    # pair (a's 75 unsafe vs b's 75 wave-offs), so no crossing at r > 0 above ...
    assert c.break_even_ratio == pytest.approx(-(-75 / 600) / (75 / 600))
    same = compare("a", a, "a again", a, Costs(), n_boot=200)
    assert same.cost.mean == 0 and not same.resolved
    # the cost-ratio curve: at ratio r the difference is r * 75/600 - 75/600
    for row in c.cost_ratios:
        assert row["difference"].mean == pytest.approx((row["ratio"] - 1) * 75 / 600)


def test_compare_needs_the_same_seeds():
    a = _episodes(lambda i: ["trap"])
    with pytest.raises(ValueError, match="same seeds"):
        compare("a", a, "b", a[::-1], Costs())


def test_record_clusters_widen_the_interval_when_records_differ():
    # the difference lives in record 0 only: over records it is far less certain
    a = _episodes(lambda i: ["hard_landing"] if i % 6 == 0 and i % 12 == 0 else ["trap"])
    b = _episodes(lambda i: ["trap"])
    c = compare("a", a, "b", b, Costs(), n_boot=400)
    width_rec = c.cost.high - c.cost.low
    width_ep = c.cost_episode.high - c.cost_episode.low
    assert width_rec > 1.5 * width_ep


def test_attainable_gap_is_the_fraction_of_the_current_to_true_future_gap():
    current = _episodes(lambda i: ["hard_landing"] if i % 10 == 0 else ["trap"])  # 1.0
    # the true future waves off where the current state lands unsafely: 0.005 per episode
    perfect = _episodes(lambda i: ["wave_off", "trap"] if i % 10 == 0 else ["trap"])
    half = _episodes(lambda i: ["hard_landing"] if i % 20 == 0 else ["trap"])  # 0.5
    g = attainable_gap(current, perfect, {"half": half, "none": current, "perfect": perfect},
                       Costs(), n_boot=300)
    assert g["half"]["value"] == pytest.approx((1.0 - 0.5) / (1.0 - 0.005))
    assert g["none"]["value"] == pytest.approx(0.0)
    assert g["perfect"]["value"] == pytest.approx(1.0)
    # (each record's episodes close the same share, so the resamples agree to rounding)
    assert g["half"]["low"] - 1e-12 <= g["half"]["value"] <= g["half"]["high"] + 1e-12
    # no gap to close: NaN
    flat = attainable_gap(perfect, perfect, {"x": perfect}, Costs(), n_boot=50)
    assert math.isnan(flat["x"]["value"])


def test_row_metrics_without_record_indices_bootstrap_episodes():
    eps = tuple(EpisodeRecord(seed=i, outcomes=("trap",), oracle_at_wave_offs=(),
                              elapsed_s=1.0, recovery_time_s=1.0, terminated=True,
                              truncated=False, total_reward=1.0, n_steps=3) for i in range(50))
    m = row_metrics(eps, n_boot=50)
    assert m["n_records"] == 0 and m["mean_time_to_recovery_s"] == 1.0
    assert np.isclose(m["traps_per_1000_approaches"].value, 1000.0)


def _paired(always, a_first, b_first):
    """Episodes of one approach each: ``always`` what always landing gives it, ``a_first`` and
    ``b_first`` the outcomes of a and b."""
    def eps(first):
        return tuple(EpisodeRecord(seed=i, outcomes=(first[i], "trap") if first[i] == "wave_off"
                                   else (first[i],), oracle_at_wave_offs=(), elapsed_s=1.0,
                                   recovery_time_s=None, terminated=True, truncated=False,
                                   total_reward=0.0, n_steps=3, record_index=0,
                                   always_land=(always[i],)) for i in range(len(always)))
    return eps(a_first), eps(b_first)


def test_first_approach_estimator_by_hand():
    from agents.benchmark.resolution import approach_level

    # 10 approaches: 8 traps, 2 unsafe if landed; a lands all, b waves off the unsafe ones
    always = ["trap"] * 8 + ["hard_landing"] * 2
    a, b = _paired(always, always, ["trap"] * 8 + ["wave_off"] * 2)
    shares = {"trap": 0.9, "bolter": 0.0, "unsafe": 0.1}
    r = approach_level(a, b, shares, Costs())
    # per stratum: trap 0; unsafe 10 - 0.05; weighted by the population shares
    assert r["stratified"] and r["cost"].mean == pytest.approx(0.1 * (10 - 0.05))
    assert r["cost_plain"].mean == pytest.approx(0.2 * (10 - 0.05))  # the sample's 20 %
    assert r["unsafe"].mean == pytest.approx(100.0)
    # a stratum with a share but no approach: no stratified estimate, said so
    r = approach_level(a, b, {"trap": 0.8, "bolter": 0.1, "unsafe": 0.1}, Costs())
    assert not r["stratified"] and r["missing_strata"] == ["bolter"] and "cost" not in r
    # not paired: the strata of the first approaches differ
    c, _ = _paired(["trap"] * 10, always, always)
    with pytest.raises(ValueError, match="not paired"):
        approach_level(a, c, shares, Costs())


@pytest.mark.slow
def test_the_shares_are_the_envs_first_approach_distribution():
    """The population shares from every start (approach_outcomes) match what always landing
    gives the env's first approaches (an unbiasedness check of the strata's weights)."""
    import gymnasium as gym

    from agents.baselines import AlwaysLand
    from agents.benchmark.resolution import always_land_shares, stratum
    from agents.evaluation import run_episodes
    from agents.stats import rate
    from deck_env.motion import scone_like_set

    recs = list(scone_like_set(conditions=("moderate",), realizations=(3, 4), hull="ddg51",
                               duration=600.0))
    kw = {"records": {"test": recs}, "split": "test", "predictor": "none", "use_cache": False}
    env = gym.make("DeckLanding-v0", **kw)
    shares = always_land_shares(env, n_draws=2)
    assert sum(shares.values()) == pytest.approx(1.0)
    eps = run_episodes(AlwaysLand(), kw, range(600), progress=False)
    for h in ("trap", "unsafe"):
        k = sum(stratum(e.always_land[0]) == h for e in eps)
        r = rate(k, len(eps))
        assert r.low <= shares[h] <= r.high, (h, shares[h], r)
    # what always landing gives the first approach is what the always-land agent met
    assert all(e.outcomes[0] == e.always_land[0] for e in eps)
