"""The risk-aware landing-decision agent: wave off when the calibrated probability of an unsafe
landing exceeds ``alpha``.

It reads the env's risk fields (``forecast_intervals=True``: :mod:`deck_env.forecasts.
uncertainty`): ``p_unsafe``, the probability that landing is unsafe given the calibrated error
of the deck-height forecast and the aircraft's observed glidepath deviation, and
``p_wave_off_contact``, the probability that a wave-off called now meets the ramp or the deck.
Once ``time_to_go <= decision_window_s`` it waves off when

    ``p_unsafe > alpha``  and  ``p_wave_off_contact < p_unsafe``

(the wave-off must be the lesser risk: a wave-off into the deck is no better than the landing it
avoids, and the env flies it). Like :class:`~agents.baselines.ThresholdAgent` it also waves off a
predicted bolter (``wave_off_long``: the forecast touchdown, corrected for the glidepath
deviation, past the last wire) when ``p_wave_off_contact < 1/2``: a bolter costs a go-around like
a wave-off. ``alpha`` is swept and selected on the validation split like the threshold margins
(:mod:`agents.benchmark.risk`); the default decision window is the threshold agent's.
"""

from __future__ import annotations

import math
from typing import Any

from agents.base import CONTINUE, WAVE_OFF, Agent, ObservationDecoder, unwrapped
from agents.baselines import DEFAULT_DECISION_WINDOW_S, approach_geometry
from predictor.base import check_in_range, check_positive

__all__ = ["DEFAULT_ALPHA", "DEFAULT_ALPHAS", "RiskAwareAgent"]

#: Default risk level (*assumed*; the decisions benchmark selects it on validation).
DEFAULT_ALPHA: float = 0.05
#: Risk levels swept by the decisions benchmark.
DEFAULT_ALPHAS: tuple[float, ...] = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5)


class RiskAwareAgent(Agent):
    """Wave off when ``P(unsafe landing) > alpha`` (module docstring).

    Args:
        alpha: the risk level, strictly between 0 and 1.
        decision_window_s: only wave off when ``time_to_go`` is at most this [s].
        wave_off_long: also wave off a predicted bolter (module docstring).
        layout, zone_x_max: the env's ``ObservationLayout`` and last wire [m from the target];
            taken from the env by :meth:`bind` when not given.

    Needs an env made with ``forecast_intervals=True`` (:meth:`bind` raises a ``ValueError``
    naming the setting otherwise).
    """

    name = "risk-aware"
    FIELDS: tuple[str, ...] = ("time_to_go", "p_unsafe", "p_wave_off_contact",
                               "pred_touchdown_x", "glidepath_dev")

    def __init__(self, alpha: float = DEFAULT_ALPHA, *,
                 decision_window_s: float = DEFAULT_DECISION_WINDOW_S,
                 wave_off_long: bool = True, layout: Any | None = None,
                 zone_x_max: float | None = None, glideslope_deg: float = 3.5) -> None:
        self.alpha = check_in_range("alpha", alpha, 0.0, 1.0, low_open=True, high_open=True)
        self.decision_window_s = check_positive("decision_window_s", decision_window_s)
        self.wave_off_long = bool(wave_off_long)
        self.decoder = ObservationDecoder(layout)
        if layout is not None:
            self._check_layout(layout)
        self.zone_x_max = None if zone_x_max is None else float(zone_x_max)
        self.tan_gs = math.tan(math.radians(glideslope_deg))

    @staticmethod
    def _check_layout(layout: Any) -> None:
        missing = [n for n in ("p_unsafe", "p_wave_off_contact") if n not in layout.names]
        if missing:
            raise ValueError(f"RiskAwareAgent needs the observation fields {missing}: make the "
                             "env with forecast_intervals=True")

    def bind(self, env: Any) -> None:
        base = unwrapped(env)
        self._check_layout(base.layout)
        self.decoder.layout = base.layout
        if self.zone_x_max is None:
            self.zone_x_max = float(base.limits.zone_x_max)
        gs = approach_geometry(env).get("glideslope_deg")
        if gs is not None:
            self.tan_gs = math.tan(math.radians(gs))

    def params(self) -> dict[str, Any]:
        out: dict[str, Any] = {"alpha": self.alpha}
        if self.decision_window_s != DEFAULT_DECISION_WINDOW_S:
            out["decision_window_s"] = self.decision_window_s
        if not self.wave_off_long:
            out["wave_off_long"] = False
        return out

    def act(self, obs: Any) -> int:
        f = self.decoder.scalars(obs, self.FIELDS)
        if f["time_to_go"] > self.decision_window_s:
            return CONTINUE
        p, p_wo = f["p_unsafe"], f["p_wave_off_contact"]
        if p > self.alpha and p_wo < p:
            return WAVE_OFF
        if self.wave_off_long and self.zone_x_max is not None and p_wo < 0.5:
            x = f["pred_touchdown_x"] + f["glidepath_dev"] / self.tan_gs
            if x > self.zone_x_max:
                return WAVE_OFF
        return CONTINUE

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params().items())
        return f"RiskAwareAgent({args})"
