"""The oracle agent's ranking of outcomes (agents/oracle.py); its episodes are tested with the
harness in test_evaluation.py."""

from __future__ import annotations

import pytest

from agents import OracleAgent
from deck_env import OUTCOMES, UNSAFE_OUTCOMES


def test_a_touch_and_go_ranks_with_a_bolter_never_with_a_trap():
    o = OracleAgent()
    assert o.rank("trap") < o.rank("wave_off") < o.rank("touch_and_go") == o.rank("bolter")
    assert o.rank("touch_and_go") < o.rank("low_ramp_clearance") == o.rank("ramp_strike")
    lenient = OracleAgent(wave_off_bolters=False)
    assert lenient.rank("touch_and_go") == lenient.rank("bolter") == lenient.rank("trap")


@pytest.mark.parametrize("outcome", sorted(UNSAFE_OUTCOMES))
def test_every_unsafe_outcome_ranks_worst(outcome):
    o = OracleAgent()
    assert o.rank(outcome) == max(o.rank(x) for x in OUTCOMES)
