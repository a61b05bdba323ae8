"""The decisions report's computed targets (issue 22), each at its threshold, on constructed
numbers (no benchmark run): :func:`agents.benchmark.resolution_report.targets` and the sentence
:func:`~agents.benchmark.resolution_report.target_lines` writes from it."""

from __future__ import annotations

from types import SimpleNamespace

from agents.benchmark.decisions import HEADLINE_EPISODES
from agents.benchmark.resolution import RESOLVE_COST
from agents.benchmark.resolution_report import target_lines, targets


def _bench(n_episodes=(HEADLINE_EPISODES,), truncated=(0.0,), mdd=None, approach_mdd=None,
           identical=None):
    rows = {f"row{i}": {"n_episodes": n, "truncated_share": t}
            for i, (n, t) in enumerate(zip(n_episodes, truncated, strict=True))}
    comps = {}
    if mdd is not None:
        ap = (None if approach_mdd is None else
              {"cost_plain": SimpleNamespace(mdd=approach_mdd, sd=0.2, n=40)})
        comps["ar - oracle"] = SimpleNamespace(cost=SimpleNamespace(mdd=mdd, sd=0.3),
                                               n_episodes=16, approach=ap)
    extra = {} if identical is None else {"determinism": {"identical": identical,
                                                          "detail": "5 episodes rerun"}}
    return SimpleNamespace(row_metrics=rows, comparisons=comps, extra=extra)


def test_episode_count_target_is_met_at_the_headline_count():
    t = targets(_bench(n_episodes=(HEADLINE_EPISODES, HEADLINE_EPISODES + 5),
                       truncated=(0.0, 0.0)))["n_episodes"]
    assert t == {"met": True, "detail": f"fewest test episodes in a headline row: "
                 f"{HEADLINE_EPISODES} (target >= {HEADLINE_EPISODES})"}
    # the fewest row decides
    t = targets(_bench(n_episodes=(HEADLINE_EPISODES + 5, HEADLINE_EPISODES - 1),
                       truncated=(0.0, 0.0)))["n_episodes"]
    assert t["met"] is False and f"row: {HEADLINE_EPISODES - 1} (target" in t["detail"]


def test_truncated_share_target_allows_no_truncation_at_all():
    assert targets(_bench(truncated=(0.0,)))["truncated_share"] == {
        "met": True, "detail": "largest truncated share: 0.0 %"}
    t = targets(_bench(n_episodes=(1, 1), truncated=(0.0, 1e-4)))["truncated_share"]
    assert t == {"met": False, "detail": "largest truncated share: 0.0 %"}  # the largest decides


def test_mdd_target_at_its_limit_and_from_the_approach_level_comparison():
    assert targets(_bench(mdd=RESOLVE_COST))["mdd_ar_vs_true_future"]["met"] is True
    assert targets(_bench(mdd=RESOLVE_COST + 1e-6))["mdd_ar_vs_true_future"]["met"] is False
    # with an approach-level comparison, its MDD decides, not the per-episode one
    t = targets(_bench(mdd=1.0, approach_mdd=RESOLVE_COST))["mdd_ar_vs_true_future"]
    assert t["met"] is True
    assert t["detail"] == ("MDD of AR - true future per episode: 1.0000 (per-episode SD 0.300, "
                           "16 episodes); per first approach: 0.0100 (SD 0.200, 40 first "
                           f"approaches, the approach-level equivalent); target <= "
                           f"{RESOLVE_COST:g}")
    t = targets(_bench(mdd=0.0, approach_mdd=RESOLVE_COST + 1e-6))["mdd_ar_vs_true_future"]
    assert t["met"] is False
    assert "mdd_ar_vs_true_future" not in targets(_bench())  # not compared: no target row


def test_determinism_target_follows_the_rerun():
    assert targets(_bench(identical=True))["determinism"] == {"met": True,
                                                              "detail": "5 episodes rerun"}
    assert targets(_bench(identical=False))["determinism"]["met"] is False
    assert "determinism" not in targets(_bench())


def test_target_lines_state_each_verdict():
    lines = target_lines(_bench(n_episodes=(16,), truncated=(0.0,), identical=False))
    assert lines == ["### Targets (issue 22, computed)", "",
                     f"- `n_episodes`: **not met**: fewest test episodes in a headline row: 16 "
                     f"(target >= {HEADLINE_EPISODES}).",
                     "- `truncated_share`: **met**: largest truncated share: 0.0 %.",
                     "- `determinism`: **not met**: 5 episodes rerun.", ""]
