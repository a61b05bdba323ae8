"""``RotorcraftConfig``: every ``gymnasium.make("DeckLandingRotorcraft-v0", **kwargs)`` setting.

The shared settings (records, predictor, decision step, spaces) and their validation are
:class:`deck_env.config.ReplayConfig`'s; this adds the recovery's (sources and assumptions:
:mod:`deck_env.rotorcraft.physics`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, ClassVar

from deck_env.approach import LandingGeometry, WaveOffManoeuvre
from deck_env.config import ReplayConfig, setting_types
from deck_env.rotorcraft.observation import ROTORCRAFT_LEAD_TIMES_S
from deck_env.rotorcraft.physics import (
    HOVER_CLEARANCE_M,
    HOVER_FLOOR_M,
    TIME_COST_PER_S,
    RotorcraftLimits,
    RotorcraftModel,
    RotorcraftRewards,
    sea_hover_height,
)
from deck_env.rotorcraft.tables import RotorcraftSpec
from predictor.base import check_nonneg

__all__ = ["ROTORCRAFT_ENV_ID", "ROTORCRAFT_SETTING_TYPES", "RotorcraftConfig"]

ROTORCRAFT_ENV_ID = "DeckLandingRotorcraft-v0"


@dataclasses.dataclass
class RotorcraftConfig(ReplayConfig):
    """Settings of :class:`deck_env.rotorcraft.env.DeckLandingRotorcraftEnv` (all are
    ``gymnasium.make`` kwargs). The shared ones are documented on
    :class:`deck_env.config.DeckLandingConfig`; the differences and the recovery's:

    Records and forecasts
        :conditions: ``("high",)``, sea state 6 short-crested on the DDG hull (the default
            ``sea="short-crested"``): a condition in which foresight decides. Its deck exceeds
            all three of STANAG 4154's RMS operating limits at the spot (roll 2.8 deg, pitch
            1.6 deg, deck vertical velocity 1.5 m/s RMS against 2.5 deg, 1.5 deg and 1.0 m/s, as
            measured on the test records; facts, "Landing limits and approach parameters"):
            a stress condition at the edge of operations and beyond normal ones, stated. In
            ``"moderate"`` (1.25 m/s RMS, beyond only the velocity limit; roll 0.6, pitch
            1.3 deg RMS) most call times land safely and waiting costs little, so every agent
            does about as well (the task saturates).
        :geometry: ``"ddg51"``: the DDG's own flight deck (``deck_env.approach.
            GEOMETRY_PRESETS``); the landing spot is its target point (60 m aft of the CG on
            the centreline).
        :lead_times_s: ``(1, 2, ..., 10, 12)`` s
            (:data:`deck_env.rotorcraft.observation.ROTORCRAFT_LEAD_TIMES_S`).
    Recovery (:class:`deck_env.rotorcraft.physics.RotorcraftModel`; facts' values, *assumed*)
        approach_time_s 10 s, approach_speed_kn 10 kn, approach_glideslope_deg 3 deg (*assumed*);
        hover_height_m ``None``: set by the sea, per record, ``max(4.5 m, 2 sigma_z +
        hover_clearance_m)`` with ``sigma_z`` the RMS of the *measured* deck height at the spot
        over the record (the significant single amplitude of its heave; 4.5 m: facts "hover
        4-5 m above the spot"; :func:`deck_env.rotorcraft.physics.sea_hover_height`); a
        number fixes it for every record; hover_clearance_m 2 m (*assumed*; unused when
        hover_height_m is a number); hover_budget_s 60 s (*assumed*);
        descent_rate 1.2 m/s (*assumed*: the facts' is about 0.9 m/s; a faster descent
        shortens the exposure to the deck's motion), reaction_latency_s 0.7 s (facts),
        descent_floor_m 10 m (*assumed*); securing_s 2 s (facts);
        abort_delay_s 0.7 s, abort_accel 1.5 m/s^2, abort_climb_rate 2 m/s (*assumed*).
    Limits (:class:`deck_env.rotorcraft.physics.RotorcraftLimits`)
        max_sink_rate 3 m/s relative to the deck, max_roll 5 deg, max_pitch 3 deg (facts);
        secure_max_roll, secure_max_pitch ``None``: the touchdown's (*assumed*).
    Rewards (:class:`deck_env.rotorcraft.physics.RotorcraftRewards`; as the fixed-wing env's)
        reward_secured +1, reward_abort -0.05, reward_unsafe -10, reward_timeout -1,
        reward_per_second -0.01 (a cost of time per second of the episode, so that waiting in
        the hover is not free; *assumed*: ``-deck_env.rotorcraft.physics.TIME_COST_PER_S``,
        which the evaluation's rotorcraft ``c_time`` mirrors, ``agents.evaluation.
        rotorcraft_costs``).
    """

    ENV_ID: ClassVar[str] = ROTORCRAFT_ENV_ID

    conditions: Sequence[str] = ("high",)
    geometry: Any = "ddg51"
    lead_times_s: Sequence[float] = ROTORCRAFT_LEAD_TIMES_S

    approach_time_s: float = 10.0
    approach_speed_kn: float = 10.0
    approach_glideslope_deg: float = 3.0
    hover_height_m: float | None = None
    hover_clearance_m: float = HOVER_CLEARANCE_M
    hover_budget_s: float = 60.0
    descent_rate: float = 1.2
    reaction_latency_s: float = 0.7
    descent_floor_m: float = 10.0
    securing_s: float = 2.0
    abort_delay_s: float = 0.7
    abort_accel: float = 1.5
    abort_climb_rate: float = 2.0

    max_sink_rate: float = 3.0
    max_roll: float = 5.0
    max_pitch: float = 3.0
    secure_max_roll: float | None = None
    secure_max_pitch: float | None = None

    reward_secured: float = 1.0
    reward_abort: float = -0.05
    reward_unsafe: float = -10.0
    reward_timeout: float = -1.0
    reward_per_second: float = -TIME_COST_PER_S

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad setting."""
        self.validate_common()
        check_nonneg("hover_clearance_m", self.hover_clearance_m)
        model = self.model()  # the dataclasses check their own fields, naming them
        limits = self.limits()
        self.rewards()
        self.landing_geometry()
        if model.descent_rate >= limits.max_sink_rate:
            raise ValueError(
                f"descent_rate ({model.descent_rate} m/s) must be below max_sink_rate "
                f"({limits.max_sink_rate} m/s): every landing on a still deck would be hard"
            )
        self.check_recovery_memory(model, limits)

    def check_recovery_memory(self, model: RotorcraftModel, limits: RotorcraftLimits) -> int:
        """:meth:`deck_env.config.ReplayConfig.check_memory_floor` of the recovery: its decision
        steps and forecast leads (:class:`deck_env.rotorcraft.tables.RotorcraftSpec`'s counts,
        at the nominal hover: a lower bound, a sea-set hover is higher), before the env
        allocates its lead grid (``descent_rate=1e-8`` asked for 108 GiB there)."""
        spec = RotorcraftSpec(
            window_s=float(self.predictor_window_s), channels=self.forecast_channels,
            forecast_dt=float(self.forecast_dt), lead_times_s=tuple(self.lead_times_s),
            decision_dt=float(self.decision_dt), geometry=self.landing_geometry(),
            model=model, limits=limits)
        descent = (f"the longest descent {model.search_s:.4g} s = reaction_latency_s "
                   f"{model.reaction_latency_s:g} s + (hover_height_m {model.hover_height_m:g} m"
                   f" + descent_floor_m {model.descent_floor_m:g} m) / descent_rate="
                   f"{model.descent_rate:g} m/s")
        steps_text = (f"approach_time_s={model.approach_time_s:g} s + hover_budget_s="
                      f"{model.hover_budget_s:g} s + {descent} + securing_s="
                      f"{model.securing_s:g} s or the abort's {model.abort_return_s:.4g} s, at "
                      f"decision_dt={float(self.decision_dt):g} s")
        leads_text = (f"the horizon {spec.horizon_s:.4g} s ({descent}, + securing_s; or "
                      f"lead_times_s up to {max(self.lead_times_s):g} s) at forecast_dt="
                      f"{float(self.forecast_dt):g} s")
        n_steps, n_leads = self.episode_counts(
            lambda: (spec.n_steps, int(spec.horizon_s / spec.forecast_dt) + 1), steps_text,
            leads_text)
        return self.check_memory_floor(n_steps, n_leads, steps_text, leads_text)

    # ------------------------------------------------------------------ parts
    @property
    def hover_by_sea(self) -> bool:
        """Whether the hover height is set by each record's sea (``hover_height_m=None``)."""
        return self.hover_height_m is None

    def hover_height(self, deck_z: Any = None) -> float:
        """The hover height [m]: ``hover_height_m`` when it is a number, else the one set by
        the sea of a measured deck-height series at the spot ``deck_z``
        (:func:`deck_env.rotorcraft.physics.sea_hover_height` with ``hover_clearance_m``; no
        series: the calm sea's, 4.5 m)."""
        if self.hover_height_m is not None:
            return float(self.hover_height_m)
        if deck_z is None:
            check_nonneg("hover_clearance_m", self.hover_clearance_m)
            return HOVER_FLOOR_M
        return sea_hover_height(deck_z, self.hover_clearance_m, HOVER_FLOOR_M)

    def model(self, hover_height_m: float | None = None) -> RotorcraftModel:
        """The recovery's parameters, hovering at ``hover_height_m`` (``None``:
        :meth:`hover_height` without a series: the fixed height, or the calm sea's)."""
        try:
            abort = WaveOffManoeuvre(delay_s=self.abort_delay_s, accel=self.abort_accel,
                                     max_climb=self.abort_climb_rate)
        except ValueError as exc:  # name the setting, not the manoeuvre's field
            names = {"delay_s": "abort_delay_s", "accel": "abort_accel",
                     "max_climb": "abort_climb_rate"}
            msg = str(exc)
            for field, setting in names.items():
                msg = msg.replace(f"wave-off {field}", setting)
            raise ValueError(msg) from None
        return RotorcraftModel(
            hover_height_m=(self.hover_height() if hover_height_m is None
                            else float(hover_height_m)), descent_rate=self.descent_rate,
            reaction_latency_s=self.reaction_latency_s, securing_s=self.securing_s,
            descent_floor_m=self.descent_floor_m, approach_time_s=self.approach_time_s,
            approach_speed_kn=self.approach_speed_kn,
            approach_glideslope_deg=self.approach_glideslope_deg,
            hover_budget_s=self.hover_budget_s, abort=abort,
        )

    def limits(self) -> RotorcraftLimits:
        return RotorcraftLimits(max_sink_rate=self.max_sink_rate, max_roll=self.max_roll,
                                max_pitch=self.max_pitch, secure_max_roll=self.secure_max_roll,
                                secure_max_pitch=self.secure_max_pitch)

    def rewards(self) -> RotorcraftRewards:
        return RotorcraftRewards(secured=self.reward_secured, abort=self.reward_abort,
                                 unsafe=self.reward_unsafe, timeout=self.reward_timeout,
                                 per_second=self.reward_per_second)

    def landing_geometry(self) -> LandingGeometry:
        """The deck (its target point is the landing spot)."""
        return LandingGeometry.preset(self.geometry)


#: The type each setting must have (:meth:`RotorcraftConfig.check_types`): the common ones and
#: the recovery's, read from their annotations (:func:`deck_env.config.setting_types`).
ROTORCRAFT_SETTING_TYPES = RotorcraftConfig.SETTING_TYPES = setting_types(RotorcraftConfig)
