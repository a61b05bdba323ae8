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
from deck_env.rotorcraft.physics import RotorcraftLimits, RotorcraftModel, RotorcraftRewards

__all__ = ["ROTORCRAFT_ENV_ID", "ROTORCRAFT_SETTING_TYPES", "RotorcraftConfig"]

ROTORCRAFT_ENV_ID = "DeckLandingRotorcraft-v0"


@dataclasses.dataclass
class RotorcraftConfig(ReplayConfig):
    """Settings of :class:`deck_env.rotorcraft.env.DeckLandingRotorcraftEnv` (all are
    ``gymnasium.make`` kwargs). The shared ones are documented on
    :class:`deck_env.config.DeckLandingConfig`; the differences and the recovery's:

    Records and forecasts
        conditions: ``("moderate",)``, as for the fixed-wing env: the condition in which
            landing at the first hover moment is unsafe on 10-40 % of attempts with the facts'
            illustrative parameters (measured: the env docstring's "Calibration"; nothing was
            tuned to it). Its deck vertical velocity at the spot, 1.25 m/s RMS on the test
            records, exceeds STANAG 4154's 1.0 m/s RMS operating limit (its roll, 0.6 deg RMS,
            and pitch, 1.3 deg RMS, are within the 2.5 and 1.5 deg): a condition at the edge of
            normal operations, stated. ``"high"`` exceeds all three (2.8 deg, 1.6 deg, 1.5 m/s
            RMS), and its deck rises to the 4.5 m hover often (2.0 m RMS at the spot).
        geometry: ``"ddg51"``: the DDG's own flight deck (``deck_env.approach.
            GEOMETRY_PRESETS``); the landing spot is its target point (60 m aft of the CG on
            the centreline).
        lead_times_s: ``(1, 2, ..., 10, 12)`` s
            (:data:`deck_env.rotorcraft.observation.ROTORCRAFT_LEAD_TIMES_S`).
    Recovery (:class:`deck_env.rotorcraft.physics.RotorcraftModel`; facts' illustrative values,
    all *assumed*)
        approach_time_s 10 s, approach_speed_kn 10 kn, approach_glideslope_deg 3 deg (*assumed*);
        hover_height_m 4.5 m (facts 4-5 m), hover_budget_s 120 s (*assumed*);
        descent_rate 0.9 m/s (facts), reaction_latency_s 0.7 s (facts), descent_floor_m 10 m
        (*assumed*); securing_s 2 s (facts);
        abort_delay_s 0.7 s, abort_accel 1.5 m/s^2, abort_climb_rate 2 m/s (*assumed*).
    Limits (:class:`deck_env.rotorcraft.physics.RotorcraftLimits`)
        max_sink_rate 3 m/s relative to the deck, max_roll 5 deg, max_pitch 3 deg (facts);
        secure_max_roll, secure_max_pitch ``None``: the touchdown's (*assumed*).
    Rewards (:class:`deck_env.rotorcraft.physics.RotorcraftRewards`; as the fixed-wing env's)
        reward_secured +1, reward_abort -0.05, reward_unsafe -10, reward_timeout -1,
        reward_per_second 0 (an optional cost of time, per second of the episode).
    """

    ENV_ID: ClassVar[str] = ROTORCRAFT_ENV_ID

    conditions: Sequence[str] = ("moderate",)
    geometry: Any = "ddg51"
    lead_times_s: Sequence[float] = ROTORCRAFT_LEAD_TIMES_S

    approach_time_s: float = 10.0
    approach_speed_kn: float = 10.0
    approach_glideslope_deg: float = 3.0
    hover_height_m: float = 4.5
    hover_budget_s: float = 120.0
    descent_rate: float = 0.9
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
    reward_per_second: float = 0.0

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad setting."""
        self.validate_common()
        model = self.model()  # the dataclasses check their own fields, naming them
        limits = self.limits()
        self.rewards()
        self.landing_geometry()
        if model.descent_rate >= limits.max_sink_rate:
            raise ValueError(
                f"descent_rate ({model.descent_rate} m/s) must be below max_sink_rate "
                f"({limits.max_sink_rate} m/s): every landing on a still deck would be hard"
            )

    # ------------------------------------------------------------------ parts
    def model(self) -> RotorcraftModel:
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
            hover_height_m=self.hover_height_m, descent_rate=self.descent_rate,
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
