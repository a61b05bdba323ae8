"""Late decisions are no longer free (issue 11): with the true future in the loop, a threshold
agent that may wave off only in the last 2 s lands unsafely more often than one with 5 s, because
a wave-off called that late does not clear the ramp and the deck."""

from __future__ import annotations

from agents import ThresholdAgent, evaluate
from predictor._lib.verdicts import compare_rates


def test_a_2_s_decision_window_lands_unsafely_more_often_than_5_s():
    kw = {"predictor": "oracle", "split": "validation"}
    res = {w: evaluate(ThresholdAgent(margin=0.1, decision_window_s=w), kw, n_episodes=120,
                       progress=False, n_boot=50).summary["unsafe_landing_rate"]
           for w in (2.0, 5.0)}
    late, early = res[2.0], res[5.0]
    v = compare_rates("2 s", "5 s", late.k, late.n, early.k, early.n, "unsafe-landing rate")
    assert v.outcome == "higher", v.sentence
