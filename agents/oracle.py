"""The oracle agent: the upper bound that knows the true outcome of both choices.

EVALUATION ONLY. It does not decide from the observation: at every step it asks the environment
what the current approach ends in if the aircraft continues
(``env.unwrapped.oracle_outcome()``) and what a wave-off called now ends in
(``env.unwrapped.oracle_wave_off_outcome()``: the manoeuvre flown over the true deck, which may
still meet the ramp or the deck), both from the true future of deck and aircraft (documented in
``deck_env``; never part of the observation), and takes the better one. Outcomes rank
trap < wave-off < bolter = touch-and-go < unsafe (``deck_env.touchdown.UNSAFE_OUTCOMES``): a
bolter is safe but a go-around that costs more than a wave-off and uses an approach all the same,
and so is a wave-off that touches the deck (``touch_and_go``: never a trap). Ties continue. A
replayed record makes this oracle free (``../shared/reference/ship-and-approach-facts.md``,
"Evaluating decision policies"). No deployable policy can have this information.

In ``DeckLandingRotorcraft-v0`` it asks ``oracle_outcome()`` (landing now, in the hover; going
on, in the descent) and ``oracle_abort_outcome()`` (aborting now): in the hover it calls "land
now" exactly when that landing would be secured, and holds otherwise (holding is safe until the
budget runs out, which costs less than an unsafe landing); in the descent it aborts when going
on would not be secured and the abort ranks better (secured < aborted < unsafe). It cannot
avoid the deck rising to the hovering aircraft while it waits (an uncommanded contact).
"""

from __future__ import annotations

from typing import Any

from agents.base import CONTINUE, ROTORCRAFT, WAVE_OFF, Agent, env_kind, unwrapped
from deck_env.rotorcraft.physics import UNSAFE_OUTCOMES as ROTORCRAFT_UNSAFE
from deck_env.touchdown import BOLTER_OUTCOMES, UNSAFE_OUTCOMES


class OracleAgent(Agent):
    """Takes the better of continuing and waving off now, on the true future (evaluation only).

    Args:
        env: the environment to query; the evaluation harness hands it over through
            :meth:`bind`, so ``OracleAgent()`` works with :func:`agents.evaluate`.
        wave_off_bolters: rank a bolter below a wave-off (default True: a wave-off costs less
            than a bolter and both use one approach); False ranks it with a trap (the "never
            lands unsafe, otherwise lands" oracle).
    """

    name = "oracle"

    def __init__(self, env: Any | None = None, *, wave_off_bolters: bool = True) -> None:
        self.env = None
        self.rotorcraft = False
        self.wave_off_bolters = bool(wave_off_bolters)
        if env is not None:
            self.bind(env)

    def bind(self, env: Any) -> None:
        base = unwrapped(env)
        rotorcraft = env_kind(env) == ROTORCRAFT
        other = "oracle_abort_outcome" if rotorcraft else "oracle_wave_off_outcome"
        for method in ("oracle_outcome", other):
            if not callable(getattr(base, method, None)):
                raise ValueError(f"OracleAgent needs an env with an {method}() method")
        self.env = base
        self.rotorcraft = rotorcraft

    def rank(self, outcome: str) -> int:
        """Lower is better: trap (secured) 0, wave-off (aborted) 1, bolter and touch-and-go 2
        (0 with ``wave_off_bolters=False``), unsafe 3."""
        if outcome in UNSAFE_OUTCOMES or outcome in ROTORCRAFT_UNSAFE:
            return 3
        if outcome in BOLTER_OUTCOMES:
            return 2 if self.wave_off_bolters else 0
        return 1 if outcome in ("wave_off", "aborted", "timeout") else 0

    def act(self, obs: Any) -> int:
        if self.env is None:
            raise ValueError("OracleAgent is not bound to an env: OracleAgent(env) or bind(env)")
        if self.rotorcraft:
            return self._act_rotorcraft()
        stay = self.rank(self.env.oracle_outcome())
        if stay == 0:
            return CONTINUE
        return WAVE_OFF if self.rank(self.env.oracle_wave_off_outcome()) < stay else CONTINUE

    def _act_rotorcraft(self) -> int:
        env = self.env
        if env.land_allowed():
            return 1 if self.rank(env.oracle_outcome()) == 0 else CONTINUE
        if env.abort_allowed():
            go_on = self.rank(env.oracle_outcome())
            if go_on > 0 and self.rank(env.oracle_abort_outcome()) < go_on:
                return 1
        return CONTINUE

    def __getstate__(self) -> dict:
        # The env is re-bound in the worker process; never pickle it with the agent.
        state = self.__dict__.copy()
        state["env"] = None
        return state

    def __repr__(self) -> str:
        return f"OracleAgent(wave_off_bolters={self.wave_off_bolters})"
