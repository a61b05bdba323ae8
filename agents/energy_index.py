"""The Energy Index agent: the fielded current-state baseline of a rotorcraft's land-now call.

Practice (``../shared/reference/ship-and-approach-facts.md``, "Rotorcraft and VTOL-UAV recovery
on a small ship"): the Energy Index of Ferrier's Landing Period Designator (LPD) flags quiescent
periods from the ship's *measured* motion against the aircraft's deck limits and has been used
to signal the start of a UAV's descent (Ferrier, Ouellette, Duncan, "The Use of Manned Flight
Simulation and an Active Quiescent Ship Motion Monitor to Better Define NATOPS/SHOL All Weather
Shipboard Helicopter Deck Safety Limits": "The Energy Index identifies quiescent periods to
initiate aircraft descent based on aircraft deck limit definitions"; Ferrier, Duncan, "UAV
Deck Recovery Stability Analysis", DTIC ADA557352; Sherman, Virginia Tech MS thesis, 2007). The
index combines deck motion amplitudes and rates (potential- and kinetic-energy-like terms)
relative to the aircraft's deck limits. No public source states its exact terms or weights
(the facts file; we found none either), so the formulation here is *assumed*, of that shape:

For each channel ``c`` with value ``x``, rate ``x'``, limit ``L`` and a characteristic angular
frequency ``w = 2 pi / T``, the energy of a harmonic oscillator through the current state,
normalised by the energy it has at the limit::

    E_c = (x / L)^2 + (x' / (w L))^2          (potential-like + kinetic-like)

which is the squared amplitude, relative to the limit, of the sinusoid at ``w`` that has the
current value and rate: ``E_c <= 1`` says the oscillation, if it keeps its amplitude, stays
within the limit. The channels are the rotorcraft env's limits:

- roll (``deck_roll``, ``deck_roll_rate``; ``L`` = ``max_roll``) and pitch (``deck_pitch``,
  ``deck_pitch_rate``; ``L`` = ``max_pitch``);
- heave at the spot, for the sink limit: ``x = vz`` with ``L = max_sink_rate - descent_rate``
  (the deck's upward speed at which a contact at the descent rate reaches the sink limit),
  its terms written with the deck height ``z`` and ``vz`` (``vz' / w`` replaced by the
  equivalent ``w z`` of the same sinusoid): ``E = ((w z)^2 + vz^2) / L^2``.

``EI = max_c E_c`` (``combine="max"``, the default: below ``(1 - margin)^2`` every channel's
amplitude is within its limit shrunk by the margin, as the threshold agents' margin shrinks
limits) or ``sum_c w_c E_c`` (``combine="sum"``, the "total energy", weights default 1). The
periods ``T`` default to the mean zero-crossing periods measured on the *train* split in the
default condition (moderate, realizations 0-2; ``2 pi sd(x) / sd(x')``): deck height at the
spot 7.2 s, roll 9.1 s (the facts' IMO estimate of the DDG's natural roll period is about
10 s), pitch 7.2 s. The agent calls "land now" in the hover once the index has stayed at or
below its threshold for ``dwell_s`` (it watches the index from the approach on, as the LPD
monitors continuously); it never aborts (the LPD signals the start of the descent only).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from agents.base import CONTINUE, ROTORCRAFT, Agent, ObservationDecoder, env_kind, phase_of
from agents.base import unwrapped as _unwrapped
from predictor.base import check_in_range, check_nonneg, check_positive

__all__ = ["DEFAULT_DWELL_S", "DEFAULT_PERIODS_S", "EnergyIndexAgent"]

#: Characteristic periods [s] (module docstring: measured on the train split, moderate).
DEFAULT_PERIODS_S: dict[str, float] = {"heave": 7.2, "roll": 9.1, "pitch": 7.2}
#: Time the index must have stayed below its threshold before the call [s] (*assumed*: two
#: decision steps at the default 0.5 s; "stays below a threshold").
DEFAULT_DWELL_S: float = 1.0
#: Default margin, as the threshold agents' (*assumed*; the sweeps measure others).
DEFAULT_MARGIN: float = 0.1
COMBINE = ("max", "sum")


class EnergyIndexAgent(Agent):
    """Land now when the current-state Energy Index has stayed below ``(1 - margin)^2`` for
    ``dwell_s`` (module docstring). ``DeckLandingRotorcraft-v0`` only.

    Args:
        margin: the limits are shrunk by this fraction (the threshold is ``(1 - margin)^2``);
            < 1; negative loosens them.
        dwell_s: how long the index must have stayed at or below the threshold [s] (0: now).
        periods_s: characteristic periods per channel (``heave``, ``roll``, ``pitch``) [s].
        combine: ``"max"`` (default) or ``"sum"`` of the channels' terms.
        weights: per-channel weights of ``"sum"`` (default 1 each).
        max_sink_rate, max_roll, max_pitch: limits overriding the env's (``None``: the env's).
        descent_rate: the aircraft's descent rate [m/s] (``None``: the env's).
        decision_dt: the env's decision step [s] (``None``: the env's; 0.5 s while unbound; for
            the dwell).
        layout: the env's observation layout (``None``: from the env at :meth:`bind`).
    """

    name = "energy-index"
    FIELDS: tuple[str, ...] = ("deck_z", "deck_vz", "deck_roll", "deck_pitch", "deck_roll_rate",
                               "deck_pitch_rate")

    def __init__(
        self,
        margin: float = DEFAULT_MARGIN,
        *,
        dwell_s: float = DEFAULT_DWELL_S,
        periods_s: Mapping[str, float] | None = None,
        combine: str = "max",
        weights: Mapping[str, float] | None = None,
        max_sink_rate: float | None = None,
        max_roll: float | None = None,
        max_pitch: float | None = None,
        descent_rate: float | None = None,
        decision_dt: float | None = None,
        layout: Any | None = None,
    ) -> None:
        margin = check_in_range("margin", margin, high=1.0, high_open=True)
        check_nonneg("dwell_s", dwell_s)
        if combine not in COMBINE:
            raise ValueError(f"combine must be one of {COMBINE}, got {combine!r}")
        periods = dict(DEFAULT_PERIODS_S, **dict(periods_s or {}))
        weights = dict(dict.fromkeys(DEFAULT_PERIODS_S, 1.0), **dict(weights or {}))
        for what, d in (("periods_s", periods), ("weights", weights)):
            unknown = sorted(set(d) - set(DEFAULT_PERIODS_S))
            if unknown:
                raise ValueError(f"{what} has unknown channel(s) {unknown}; channels: "
                                 f"{sorted(DEFAULT_PERIODS_S)}")
        for c, v in periods.items():
            check_positive(f"periods_s[{c!r}]", v)
        for c, v in weights.items():
            check_nonneg(f"weights[{c!r}]", v)
        self.margin = margin
        self.dwell_s = float(dwell_s)
        self.periods_s = periods
        self.combine = combine
        self.weights = weights
        self.overrides = {"max_sink_rate": max_sink_rate, "max_roll": max_roll,
                          "max_pitch": max_pitch, "descent_rate": descent_rate,
                          "decision_dt": decision_dt}
        self.decoder = ObservationDecoder(layout)
        self._layout_given = layout is not None
        self.limits: dict[str, float] = {}
        self.decision_dt = decision_dt
        self._run = 0
        self._set_limits({})

    # -- configuration -------------------------------------------------------------------------
    def bind(self, env: Any) -> None:
        if env_kind(env) != ROTORCRAFT:
            raise ValueError("EnergyIndexAgent times a rotorcraft's land-now call: bind it to "
                             "DeckLandingRotorcraft-v0")
        base = _unwrapped(env)
        if not self._layout_given:
            self.decoder.layout = base.layout
        lim, model = base.limits, base.model
        self._set_limits({"max_sink_rate": lim.max_sink_rate, "max_roll": lim.max_roll,
                          "max_pitch": lim.max_pitch, "descent_rate": model.descent_rate,
                          "decision_dt": base.config.decision_dt})

    def _set_limits(self, from_env: dict[str, float]) -> None:
        v = {k: (o if o is not None else from_env.get(k)) for k, o in self.overrides.items()}
        self.limits = {k: float(x) for k, x in v.items() if x is not None}
        self.decision_dt = self.limits.get("decision_dt")
        sink, rate = self.limits.get("max_sink_rate"), self.limits.get("descent_rate")
        if sink is not None and rate is not None and sink <= rate:
            raise ValueError(f"max_sink_rate ({sink}) must exceed descent_rate ({rate})")

    @property
    def threshold(self) -> float:
        """The index's threshold, ``(1 - margin)^2``."""
        return (1.0 - self.margin) ** 2

    def params(self) -> dict[str, Any]:
        out: dict[str, Any] = {"margin": self.margin}
        if self.dwell_s != DEFAULT_DWELL_S:
            out["dwell_s"] = self.dwell_s
        if self.combine != "max":
            out["combine"] = self.combine
        if self.periods_s != DEFAULT_PERIODS_S:
            out["periods_s"] = dict(self.periods_s)
        return out

    def reset(self, seed: int | None = None) -> None:
        self._run = 0

    # -- the index -----------------------------------------------------------------------------
    def terms(self, fields: Mapping[str, float]) -> dict[str, float]:
        """Each channel's energy term ``E_c`` (module docstring) from current-state fields in
        physical units."""
        lim = self.limits
        missing = [k for k in ("max_sink_rate", "max_roll", "max_pitch", "descent_rate")
                   if k not in lim]
        if missing:
            raise ValueError(f"EnergyIndexAgent needs the limits {missing}: pass them or "
                             "bind(env)")
        w = {c: 2.0 * math.pi / t for c, t in self.periods_s.items()}
        l_vz = lim["max_sink_rate"] - lim["descent_rate"]
        return {
            "heave": ((w["heave"] * fields["deck_z"]) ** 2 + fields["deck_vz"] ** 2) / l_vz**2,
            "roll": (fields["deck_roll"] / lim["max_roll"]) ** 2
            + (fields["deck_roll_rate"] / (w["roll"] * lim["max_roll"])) ** 2,
            "pitch": (fields["deck_pitch"] / lim["max_pitch"]) ** 2
            + (fields["deck_pitch_rate"] / (w["pitch"] * lim["max_pitch"])) ** 2,
        }

    def index(self, obs: Any) -> float:
        """The Energy Index of an observation."""
        e = self.terms(self.decoder.scalars(obs, self.FIELDS))
        if self.combine == "max":
            return max(e.values())
        return sum(self.weights[c] * v for c, v in e.items())

    def act(self, obs: Any) -> int:
        below = self.index(obs) <= self.threshold
        self._run = self._run + 1 if below else 0
        if phase_of(obs, self.decoder.layout) != "hover":
            return CONTINUE
        dt = self.decision_dt or 0.5
        need = int(math.floor(self.dwell_s / dt + 1e-9)) + 1  # this step and dwell_s before
        return 1 if self._run >= need else CONTINUE

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params().items())
        return f"EnergyIndexAgent({args})"
