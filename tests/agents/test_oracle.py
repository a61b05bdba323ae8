"""The oracle agent's ranking of outcomes (agents/oracle.py); its episodes are tested with the
harness in test_evaluation.py."""

from __future__ import annotations

import pytest

from agents import OracleAgent
from agents.base import CONTINUE, WAVE_OFF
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


class _Deck:
    """A stand-in env: the outcomes the oracle would see now, and what the env allows."""

    def __init__(self, outcome, other, kind="fixed-wing", land=False, abort=False):
        self.kind, self.outcome, self.other = kind, outcome, other
        self.land, self.abort = land, abort

    def oracle_outcome(self):
        return self.outcome

    def oracle_wave_off_outcome(self):
        return self.other

    def oracle_abort_outcome(self):
        return self.other

    def land_allowed(self):
        return self.land

    def abort_allowed(self):
        return self.abort


def _act(outcome, other, **kw):
    return OracleAgent(_Deck(outcome, other, **kw)).act(None)


def test_the_fixed_wing_oracle_waves_off_only_into_something_better():
    assert _act("trap", "wave_off") == CONTINUE
    assert _act("bolter", "wave_off") == WAVE_OFF
    assert _act("ramp_strike", "wave_off") == WAVE_OFF
    # a wave-off no better than the landing (both unsafe) is not flown
    assert _act("ramp_strike", "ramp_strike") == CONTINUE
    assert OracleAgent(_Deck("bolter", "wave_off"), wave_off_bolters=False).act(None) == CONTINUE


def test_the_rotorcraft_oracle_lands_only_into_a_secured_deck_and_aborts_only_for_better():
    rc = {"kind": "rotorcraft"}
    assert _act("secured", "aborted", land=True, **rc) == 1
    for outcome in ("timeout", "aborted", "hard_landing"):  # landing now would not secure
        assert _act(outcome, "aborted", land=True, **rc) == CONTINUE
    assert _act("hard_landing", "aborted", abort=True, **rc) == 1
    # an abort no better than going on (a timeout either way, or into an unsafe contact)
    assert _act("timeout", "timeout", abort=True, **rc) == CONTINUE
    assert _act("hard_landing", "hard_landing", abort=True, **rc) == CONTINUE
    assert _act("secured", "aborted", abort=True, **rc) == CONTINUE
