"""``DeckLandingConfig``: every ``gymnasium.make("DeckLanding-v0", **kwargs)`` setting.

:class:`ReplayConfig` holds (and validates) the settings every env of this package shares: the
records, the predictor in the loop and its forecasts, the decision step, the spaces and
rendering. :class:`DeckLandingConfig` adds the fixed-wing approach; the rotorcraft env's
``deck_env.rotorcraft.config.RotorcraftConfig`` its own recovery.

Physical defaults cite ``../shared/reference/ship-and-approach-facts.md`` (*facts*); values the
facts file marks as assumed, or that have no source, say *assumed*.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
import numbers
import os
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from deck_env.approach import (
    AircraftDispersion,
    ApproachModel,
    LandingGeometry,
    LandingLimits,
    Rewards,
    WaveOffManoeuvre,
)
from deck_env.forecasts import (
    CHANNEL_MODES,
    ForecastSource,
    builtin_history_s,
    forecast_source,
)
from deck_env.grid import ForecastSpec, check_settings_memory, settings_memory_floor
from deck_env.motion.hulls import get_hull
from deck_env.motion.sensor import SensorNoise, get_sensor_noise
from deck_env.motion.synthesis import synthesize
from deck_env.observation import DEFAULT_LEAD_TIMES_S
from deck_env.records import (
    DEFAULT_SEA,
    DEFAULT_SPLIT,
    SPLITS,
    check_records,
    check_sea,
    check_split_and_conditions,
)
from predictor.base import MAX_LEAD_S

#: Peak bytes per (decision step, approach count) of building the observer's table of the
#: scaled ``time_to_go`` and ``approaches_used`` fields (``deck_env.observer.TableObserver``:
#: the ``np.meshgrid`` grids, their stack and its scaled copy; 64 measured with tracemalloc at
#: ``approach_budget=50000``, 8 of them kept).
_HEAD_BYTES = 64

OBS_MODES = ("flat", "dict")
FORECAST_MODES = ("cached", "live")
RENDER_MODES = ("rgb_array", "ansi")

#: A setting's annotation, as written (``from __future__ import annotations``) -> the type
#: :meth:`ReplayConfig.check_types` checks. "real": a finite real number (int, float or numpy
#: scalar; not bool). A field whose annotation says too little (``Any``) names its type in its
#: metadata (``kind``), or has none: ``records``, ``split``, ``conditions``, ``hull``,
#: ``geometry`` and ``predictor`` are checked where they are resolved.
_ANNOTATION_TYPES = {
    "float": "real", "float | None": "real or None", "int": "int", "bool": "bool",
    "bool | None": "bool or None", "str": "str", "str | None": "str or None",
    "Sequence[float]": "reals", "float | Sequence[float]": "real or (low, high)",
    "str | os.PathLike[str] | None": "path or None",
}
_RESOLVED_SETTINGS = ("records", "split", "conditions", "hull", "geometry", "predictor")


def _count(n: int) -> str:
    """A count for an error message: digits with thousands separators up to a billion, else
    three significant digits (a setting such as ``descent_rate=1e-300`` gives a 300-digit count)."""
    return f"{n:,}" if abs(n) < 10**9 else f"{float(n):.3g}"


def setting_types(config: type) -> dict[str, str]:
    """The type each setting of the config dataclass ``config`` must have, read from its
    fields' annotations (:data:`_ANNOTATION_TYPES`) or their metadata's ``kind``; the one list
    :meth:`ReplayConfig.check_types` follows. ``TypeError`` for a field with neither."""
    out = {}
    for f in dataclasses.fields(config):
        if f.name in _RESOLVED_SETTINGS:
            continue
        kind = f.metadata.get("kind") or _ANNOTATION_TYPES.get(str(f.type))
        if kind is None:
            raise TypeError(f"setting {f.name} of {config.__name__}: no type check for its "
                            f"annotation {f.type!r}")
        out[f.name] = kind
    return out


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _is_reals(v: Any) -> bool:
    return (isinstance(v, (Sequence, np.ndarray)) and not isinstance(v, (str, bytes))
            and all(_is_real(x) for x in v))


def _type_ok(kind: str, v: Any) -> bool:
    if kind.endswith(" or None") and v is None:
        return True
    base = kind.removesuffix(" or None")
    if base == "real":
        return _is_real(v) and math.isfinite(v)
    if base == "int":
        return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))
    if base == "bool":
        return isinstance(v, (bool, np.bool_))
    if base == "str":
        return isinstance(v, str)
    if base == "path":
        return isinstance(v, (str, os.PathLike))
    if base == "reals":
        return _is_reals(v) and len(v) > 0 and all(math.isfinite(x) for x in v)
    if base == "real or (low, high)":
        return (_is_real(v) and math.isfinite(v)) or (
            _is_reals(v) and len(v) == 2 and all(math.isfinite(x) for x in v))
    if base == "sensor noise":  # its values are checked by get_sensor_noise
        return (v is None or isinstance(v, (str, Mapping, SensorNoise))
                or (_is_real(v) and v == 0))
    raise AssertionError(kind)


def _plain_value(kind: str, v: Any) -> Any:
    """A checked value as a plain Python value (numpy scalars become int/float/bool)."""
    if v is None:
        return None
    base = kind.removesuffix(" or None")
    if base == "real":
        return float(v)
    if base == "int":
        return int(v)
    if base == "bool":
        return bool(v)
    if base == "reals":
        return tuple(float(x) for x in v)
    if base == "real or (low, high)":
        return float(v) if _is_real(v) else (float(v[0]), float(v[1]))
    return v


def check_setting_names(kwargs: Mapping[str, Any], config: type | None = None,
                        env_id: str | None = None) -> None:
    """``ValueError`` for a keyword that is not a setting of ``config`` (default
    :class:`DeckLandingConfig`), naming the closest valid one (:mod:`difflib`) or listing them
    all."""
    config = config or DeckLandingConfig
    env_id = env_id or getattr(config, "ENV_ID", "DeckLanding-v0")
    valid = [f.name for f in dataclasses.fields(config)]
    for name in kwargs:
        if name in valid:
            continue
        close = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
        hint = f"did you mean {close[0]!r}?" if close else f"valid settings: {', '.join(valid)}"
        raise ValueError(f"unknown setting {name!r} of {env_id}; {hint}")


@dataclasses.dataclass
class ReplayConfig:
    """The settings every env of this package shares (records, predictor in the loop, decision
    step, spaces, rendering) and their validation; :class:`DeckLandingConfig` documents each.
    Subclasses add their own settings, override defaults by redeclaring a field, list their
    types by ``SETTING_TYPES = setting_types(cls)`` after the class (from the annotations)
    and their positive times in ``POSITIVE_TIMES``, and extend
    :meth:`validate` (calling :meth:`validate_common` first)."""

    #: The env these settings belong to (error messages).
    ENV_ID: ClassVar[str] = "DeckLanding-v0"
    #: Settings' types (:meth:`check_types`; :func:`setting_types` of the class).
    SETTING_TYPES: ClassVar[dict[str, str]]
    #: Settings that must be positive numbers of seconds.
    POSITIVE_TIMES: ClassVar[tuple[str, ...]] = ("record_duration_s", "predictor_window_s",
                                                 "forecast_dt", "decision_dt")

    records: Sequence[Any] | Mapping[str, Any] | None = None
    split: str = DEFAULT_SPLIT
    conditions: Sequence[str] = ("moderate",)
    hull: Any = "ddg51"
    geometry: Any = "carrier"
    record_duration_s: float = 1800.0
    sea: str = DEFAULT_SEA

    sensor_noise: Any = dataclasses.field(default="mru", metadata={"kind": "sensor noise"})
    sensor_seed: int = 0

    predictor: Any = "sine"
    predictor_window_s: float = 50.0
    history_s: float | None = None
    forecast_channels: str = "dof"
    forecast_mode: str = "cached"
    forecast_dt: float = 0.1
    forecast_update_s: float | None = None
    lead_times_s: Sequence[float] = DEFAULT_LEAD_TIMES_S
    cache_dir: str | os.PathLike[str] | None = None
    use_cache: bool = True

    decision_dt: float = 0.5

    obs_mode: str = "flat"
    render_mode: str | None = None
    progress: bool | None = None

    def __post_init__(self) -> None:
        self.validate()

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad setting."""
        self.validate_common()

    def validate_common(self) -> None:
        """Check the shared settings (``ValueError`` naming the first bad one)."""
        check_records(self.records, self.split)
        get_hull(self.hull)  # a bad hull is an error even where the records are given
        self.check_types()
        check_sea(self.sea)  # an error even where the records are given (it then has no effect)
        self.sensor()
        if self.sensor_seed < 0:
            raise ValueError(f"setting sensor_seed must be an integer >= 0, got "
                             f"{self.sensor_seed!r}")
        if self.records is None:
            self.conditions = check_split_and_conditions(self.split, self.conditions)
        source = self.forecast_source()
        if self.forecast_channels not in CHANNEL_MODES:
            raise ValueError(
                f"unknown forecast_channels {self.forecast_channels!r}; known: {CHANNEL_MODES}"
            )
        if self.forecast_mode not in FORECAST_MODES:
            raise ValueError(
                f"unknown forecast_mode {self.forecast_mode!r}; known: {FORECAST_MODES}"
            )
        if self.forecast_mode == "live" and not source.live:
            raise ValueError(
                f"forecast_mode='live' needs a predictor that forecasts in real time; "
                f"predictor={source.name!r} has none (its forecasts are exact and cheap: use "
                "forecast_mode='cached')"
            )
        if self.obs_mode not in OBS_MODES:
            raise ValueError(f"unknown obs_mode {self.obs_mode!r}; known: {OBS_MODES}")
        if self.render_mode is not None and self.render_mode not in RENDER_MODES:
            raise ValueError(f"unknown render_mode {self.render_mode!r}; known: {RENDER_MODES}")
        if self.history_s is not None and not (
                isinstance(self.history_s, (int, float)) and not isinstance(self.history_s, bool)
                and math.isfinite(self.history_s) and self.history_s >= self.predictor_window_s):
            raise ValueError(
                f"history_s must be None or a number of seconds >= predictor_window_s "
                f"({self.predictor_window_s}), got {self.history_s!r}"
            )
        for name in self.POSITIVE_TIMES:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive number of seconds, got {v!r}")
        self.update_every()
        leads = tuple(float(x) for x in self.lead_times_s)
        if not leads or any(not (math.isfinite(x) and 0 <= x <= MAX_LEAD_S) for x in leads):
            raise ValueError(f"lead_times_s must be non-negative times of at most "
                             f"MAX_LEAD_S={MAX_LEAD_S:g} s (every predictor's longest lead, "
                             f"predictor.base.MAX_LEAD_S), got {self.lead_times_s!r}")
        self.lead_times_s = leads

    def check_types(self) -> None:
        """Check every setting's type (``SETTING_TYPES``) and store numbers as plain Python
        numbers; ``ValueError`` naming the setting, the type it needs and the value."""
        for name, kind in self.SETTING_TYPES.items():
            v = getattr(self, name)
            if not _type_ok(kind, v):
                what = {"real": "a finite number", "int": "an integer", "bool": "True or False",
                        "str": "a string", "path": "a path", "reals": "a non-empty sequence of "
                        "finite numbers", "real or (low, high)": "a finite number or a (low, "
                        "high) pair of finite numbers", "sensor noise": "a preset name "
                        "('mru', 'none'), a SensorNoise, a mapping of its fields, or 0 / None "
                        "(no noise)"}[kind.removesuffix(" or None")]
                if kind.endswith(" or None"):
                    what += " or None"
                raise ValueError(f"setting {name} must be {what}, got {v!r} "
                                 f"({type(v).__name__})")
            setattr(self, name, _plain_value(kind, v))

    def update_every(self) -> int:
        """Decision steps between predictor updates (from ``forecast_update_s``)."""
        u = self.forecast_update_s
        if u is None:
            return 1
        if not (isinstance(u, (int, float)) and math.isfinite(u) and u > 0):
            raise ValueError(f"forecast_update_s must be a positive time or None, got {u!r}")
        n = u / self.decision_dt
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            raise ValueError(
                f"forecast_update_s ({u}) must be a whole multiple of decision_dt "
                f"({self.decision_dt})"
            )
        return int(round(n))

    def synthesised_records(self, splits: Sequence[str] = ()) -> tuple[int, int]:
        """``(count, samples each)`` of the synthesised records the env makes (``records=None``:
        the replayed split's, plus those of ``splits``, e.g. the validation split an interval
        calibration needs); ``(0, 0)`` when the records are given."""
        if self.records is not None:
            return 0, 0
        fs = float(inspect.signature(synthesize).parameters["fs"].default)
        realizations = {r for name in (self.split, *splits) for r in SPLITS[name]}
        conditions = (self.conditions,) if isinstance(self.conditions, str) else self.conditions
        return (len(tuple(conditions)) * len(realizations),
                int(math.floor(float(self.record_duration_s) * fs + 1e-9)) + 1)

    @staticmethod
    def episode_counts(count: Any, steps_text: str, leads_text: str) -> tuple[int, int]:
        """``count()``, an env's ``(decision steps of one episode, forecast leads)`` counted
        from its table spec, or ``ValueError`` quoting both texts (the settings that set them)
        when the settings make either infinite (e.g. ``groove_time_s=1e308``)."""
        try:
            return count()
        except (OverflowError, ValueError):  # math.ceil / int of an infinite or NaN time
            raise ValueError(f"these settings give no finite episode: one needs {steps_text}; "
                             f"the forecast needs {leads_text}") from None

    def check_memory_floor(self, n_steps: int, n_leads: int, steps_text: str, leads_text: str,
                           extra: Mapping[str, tuple[int, str]] | None = None,
                           splits: Sequence[str] = ()) -> int:
        """Refuse settings whose env would need more memory than ``deck_env.grid.
        MAX_MEMORY_BYTES`` before anything is allocated (``ValueError`` naming the settings,
        :func:`deck_env.grid.check_settings_memory`): the synthesised records
        (:meth:`synthesised_records`; ``record_duration_s``), the decision grid (``n_steps``
        decision steps of one episode, ``steps_text`` saying which settings set them; the
        record's whole length at ``decision_dt``) and, cached, the deck forecasts at its
        ``n_leads`` leads (``leads_text``), plus a subclass's ``extra`` terms. Subclasses call it
        last in :meth:`validate`. Returns the bytes."""
        n_rec, samples = self.synthesised_records(splits)
        n_k = int(float(self.record_duration_s) / float(self.decision_dt)) + 1 if n_rec else 0
        live = self.forecast_mode == "live"
        floor = settings_memory_floor(n_steps=n_steps, n_leads=n_leads, live=live,
                                      n_records=max(n_rec, 1), record_samples=samples, n_k=n_k)
        n_k = max(n_k, int(n_steps))
        terms = {
            "records": (floor["records"], f"{n_rec} synthesised records of record_duration_s="
                        f"{float(self.record_duration_s):g} s ({_count(samples)} samples each, "
                        "true and measured)"),
            "grid": (floor["grid"], f"the decision times of {max(n_rec, 1)} record(s) "
                     f"({_count(n_k)} each at decision_dt={float(self.decision_dt):g} s; one "
                     f"episode needs {_count(n_steps)}: {steps_text})"),
        }
        if not live:
            terms["forecasts"] = (floor["forecasts"], f"the deck forecasts of one record "
                                  f"({_count(n_k)} decision times x {_count(n_leads)} leads: "
                                  f"{leads_text})")
        terms.update(extra or {})
        return check_settings_memory(terms)

    # ------------------------------------------------------------------ shared parts
    def env_history_s(self, shortest_record_s: float | None = None) -> float:
        """The env's history [s]: ``history_s``; or the built-in predictors' longest, capped at
        a third of the shortest record (so two thirds remain for approaches; never below
        ``predictor_window_s``)."""
        if self.history_s is not None:
            return float(self.history_s)
        longest = builtin_history_s(float(self.predictor_window_s))
        if shortest_record_s is None:
            return longest
        return max(float(self.predictor_window_s), min(longest, shortest_record_s / 3.0))

    def forecast_source(self) -> ForecastSource:
        """The forecast source of the ``predictor`` setting (made once per setting value:
        sources are immutable)."""
        if self.__dict__.get("_source", (None,))[0] is not self.predictor:
            self.__dict__["_source"] = (self.predictor, forecast_source(self.predictor))
        return self.__dict__["_source"][1]

    def sensor(self) -> SensorNoise:
        """The motion reference unit's error (the ``sensor_noise`` setting resolved,
        :func:`deck_env.motion.sensor.get_sensor_noise`); ``ValueError`` naming the setting."""
        try:
            return get_sensor_noise(self.sensor_noise)
        except ValueError as exc:
            raise ValueError(f"setting sensor_noise: {exc}") from None


#: The type of each setting every env shares (:class:`ReplayConfig`).
COMMON_SETTING_TYPES = ReplayConfig.SETTING_TYPES = setting_types(ReplayConfig)


@dataclasses.dataclass
class DeckLandingConfig(ReplayConfig):
    """Settings of :class:`deck_env.env.DeckLandingEnv` (all are ``gymnasium.make`` kwargs).

    Records
        :records: ``None`` (the synthesised SCONE-like set); a list of ``MotionRecord`` s/paths
            (one pool: the env replays all of them, ``split`` stays ``"train"`` or is ``"all"``);
            or a mapping ``{"train": [...], "validation": [...], "test": [...]}`` (any of these
            keys) naming each record's split, of which ``split`` selects the replayed one
            (:mod:`deck_env.records`; ``deck_env.records.records_for_split`` gives another split
            of the same setting).
        :split: the split replayed (``deck_env.records.SPLITS``): ``"train"`` (realizations 0-2:
            fitting), ``"validation"`` (5, 6, 11-14: calibration and every selection step),
            ``"test"`` (3, 4, 7-10: reports only) or ``"all"`` (0-14). Train and test 3-4 follow
            the facts file ("Evaluating decision policies"); the others are ours (*assumed*).
        :conditions: sea conditions of the synthesised set, from ``("low", "moderate", "high")``:
            on the ``cvn`` hull Bales sea states 5, 6, 7 with 12-16 s peak periods, head to bow
            seas (:data:`deck_env.motion.CARRIER_CONDITIONS`); on the ``ddg51`` sea states 4, 5,
            6 (:data:`deck_env.motion.CONDITIONS`).
        :hull: hull preset name (or ``Hull``) of the synthesised records: ``"cvn"`` (default),
            the carrier-size hull the ``"carrier"`` geometry lies on, in its own long-period
            conditions (:data:`deck_env.motion.CARRIER_CONDITIONS`). ``"ddg51"``, the seed
            paper's SCONE-like DDG-51 motion, replayed on the carrier geometry is a *labelled
            stress test*, as the seed paper's proxy (facts: no fixed-wing aircraft lands on a
            DDG; its ramp then sits 79 m beyond the DDG's stern and moves several times more
            than a carrier's: docs/benchmarks/env.md measures both).
        :geometry: the landing deck (:data:`deck_env.approach.GEOMETRY_PRESETS`): ``"carrier"``
            (target 70 m past the ramp, 4.3 m nominal hook-to-ramp clearance, four wires; its
            target and ramp are the ``cvn`` hull's) or a ``LandingGeometry``.
        :record_duration_s: 1800 s, the paper's 30-minute records (facts, "The seed paper").
        :sea: ``"short-crested"`` (default) or ``"long-crested"`` (the earlier synthesis): the
            sea model of the synthesised set (``deck_env.motion.synthesis.SEA_MODELS``; facts,
            "Realistic seas": real seas are short-crested). Only used with ``records=None``.
    Measurement (:mod:`deck_env.motion.sensor`)
        :sensor_noise: the error of the ship's motion reference unit, which turns the true record
            (what the aircraft meets: outcomes, rewards, the oracle) into the measured one (what
            the predictors and the observation's deck state see). ``"mru"`` (default): 0.02 deg
            in roll, pitch and yaw, ``max(5 cm, 5 % of the channel's RMS)`` in heave, surge and
            sway (facts, "Realistic seas": "0.01-0.03 deg in roll and pitch and 5 cm or 5 % in
            heave", *recalled* vendor figures, *assumed*), a per-record angle bias of 0.01 deg,
            rate errors of 0.02 deg/s and 0.02 m/s, coloured with a 2 s correlation time (no
            source: *assumed*). ``"none"``, ``0`` or ``None``: no noise (the observations are
            then the truth's, bit for bit); a :class:`deck_env.motion.SensorNoise` or a mapping
            of its fields (the others keep the ``"mru"`` values) for other figures.
        :sensor_seed: 0, the integer seed of the noise (mixed with a digest of each record's
            content, so every record has its own noise and the same settings give the same
            measured record bit for bit).
    Predictor in the loop
        :predictor: ``"sine"`` (fast sine summation), ``"sine-long"`` (its long-window
            configuration), ``"sine-paper"``, ``"ar"``, ``"mean"``,
            ``"persistence"``, ``"oracle"`` (true future), ``"none"`` (zeros), or an object with
            the predictor interface (cloned per record and channel).
        :predictor_window_s: 50 s (the paper's window, facts "The seed paper"): the window of
            predictors that do not ask for a history of their own (``history_s`` attribute).
        :history_s: record time before the first decision [s]; ``None``: the longest history any
            built-in predictor asks for (:func:`deck_env.forecasts.builtin_history_s`: the AR's
            600 s), capped at a third of the shortest record, so that every predictor sees the
            same approaches and seeded comparisons stay paired. It caps every predictor's
            window.
        :forecast_channels: ``"dof"`` (heave, roll, pitch each forecast, the paper's way) or
            ``"deck_point"`` (the deck height at the target point forecast directly, plus roll
            and pitch); see docs/benchmarks/env.md for the measurement behind the default.
        :forecast_mode: ``"cached"`` (precompute per record on the decision grid, cached on
            disk) or ``"live"`` (forecast step by step; needs a predictor, not ``"oracle"`` or
            ``"none"``, which have no real-time computation).
        :forecast_dt: 0.1 s resolution of the forecast the touchdown model runs on.
        :forecast_update_s: interval between predictor updates (a multiple of ``decision_dt``;
            ``None``: every decision step). In between, the latest fit is projected from its
            window end, as in the paper's real-time mode (which shifts the fit by the time the
            computation took).
        :lead_times_s: lead times of the ``fc_z_lead`` observation [s].
        :cache_dir: cache directory (default ``$DECK_LANDING_CACHE``, else
            ``$XDG_CACHE_HOME/deck-landing``, else ``~/.cache/deck-landing``; at most
            ``$DECK_LANDING_CACHE_MAX_MB`` MB, default 4096, least recently used files evicted;
            ``deck-landing cache info|clear``).
        :use_cache: False disables the on-disk cache (tables are still computed once per env).
        :forecast_intervals: False (default): the observation has no uncertainty fields. True adds
            ``fc_z_lead_halfwidth``, ``fc_td_z_halfwidth``, ``p_unsafe`` and
            ``p_wave_off_contact`` (:mod:`deck_env.forecasts.uncertainty`): the forecast's error
            is calibrated on the *validation* split of the same condition (split conformal), so
            the records must have one (``records=None`` or a mapping with a ``"validation"``
            key; a ``ValueError`` names the split otherwise); ``"none"`` is refused (no forecast
            to put an interval on; ``"mean"`` is the window mean, calibrated like any
            predictor); ``"oracle"`` gets zero-width intervals and probabilities 0 or 1. Off by
            default because the calibration needs those validation records and a precompute of
            them (then cached), and the fields change the observation size.
        :forecast_interval_coverage: 0.9, the coverage of the observed half-widths (*assumed*;
            the env benchmark reports 50/80/90/95 %; any value in (0, 1) the calibration's
            residual count supports).
    Decision process
        :decision_dt: 0.5 s between decisions (issue 4).
        :groove_time_s: 18 s from the start of the groove to nominal touchdown (facts).
        :wave_off_cutoff_s: ``None`` (default): a wave-off may be called until the hook is over
            the ramp, and the manoeuvre's physics decides whether it clears; a number: a command
            limit, the last time-to-go [s] at which a wave-off is accepted (it must not be later
            than the ramp crossing). 1.5 s is where ACLS's *automatic* checks stop (facts), not
            a permission window.
        :touchdown_search_s: 2.0 s after the nominal touchdown the hook has passed every wire
            (108 m past the target); no contact by then is a bolter (*assumed*).
        :pattern_time_s: time round the pattern after a wave-off or bolter: a ``(low, high)``
            range drawn uniformly from ``np_random`` (default 60-90 s, issue 4, *assumed*) or a
            fixed number; rounded to the decision grid.
        :approach_budget: 5 approaches (fuel) per episode (*assumed*).
    Approach (facts, "Landing limits and approach parameters")
        glideslope_deg 3.5, approach_speed_kn 130, wind_over_deck_kn 25.
    Wave-off manoeuvre (:class:`deck_env.approach.WaveOffManoeuvre`; facts, all *assumed* there)
        wave_off_delay_s 1.0 s on the path after the call (reaction and spool-up; facts 0.5-1.5),
        wave_off_accel 2.0 m/s^2 upward (facts 1-3), wave_off_max_climb 5 m/s (facts about 5);
        wave_off_margin_m 1.0 m: a wave-off clears only when its hook stays this far above the
        ramp, the deck and the wires (*assumed*, about 1-1.5 m: closer risks an in-flight
        engagement); a wave-off that meets the deck or comes closer is a ``touch_and_go``
        (costed as a bolter, never a trap; unsafe where its contact exceeds a limit).
    Aircraft dispersion (:class:`deck_env.approach.AircraftDispersion`, *assumed*)
        glidepath_sd_m 0.5 m tracking error (facts: order 0.5 m at the ramp; 0 turns it off),
        glidepath_period_s 4 s (facts: a few seconds' correlation), which gives the touchdown
        sink rate a spread of 0.79 m/s (sd) on a still deck: carrier sink-speed surveys report
        roughly 2.5 ft/s (0.8 m/s), *recalled*, not checked against a source.
    Limits (:class:`deck_env.approach.LandingLimits`: fixed-wing limits, their sources there)
        max_sink_rate 7.3 m/s relative to the deck (gear limit 24 ft/s), max_roll 10 deg of
        relative roll and max_pitch 10 deg of deck pitch (wingtip and hook geometry,
        *assumed*), min_ramp_clearance 3.05 m (the 10 ft rule: a pass below it is
        ``low_ramp_clearance``, unsafe; below 0 it is a ``ramp_strike``; 0 counts strikes
        only), zone_x_min/zone_x_max: the first and last wire [m from the target],
        ``None`` for the geometry's (*assumed* 40 ft wire spacing,
        :data:`deck_env.approach.GEOMETRY_PRESETS`): beyond the last is a bolter, short of the
        first (the hook above the ramp) a 1-wire trap.
    Rewards (:class:`deck_env.approach.Rewards`)
        reward_trap +1, reward_wave_off -0.05, reward_bolter -0.1, reward_unsafe -10,
        reward_budget_exhausted -1.
    Spaces and rendering
        :obs_mode: ``"flat"`` (``Box``) or ``"dict"`` (``Dict`` with the layout's names).
        :render_mode: ``None``, ``"rgb_array"`` or ``"ansi"``.
        :progress: tqdm bar while precomputing forecasts (``None``: only on a terminal).
    """

    POSITIVE_TIMES: ClassVar[tuple[str, ...]] = (*ReplayConfig.POSITIVE_TIMES, "groove_time_s",
                                                 "touchdown_search_s")

    hull: Any = "cvn"

    groove_time_s: float = 18.0
    wave_off_cutoff_s: float | None = None
    touchdown_search_s: float = 2.0
    pattern_time_s: float | Sequence[float] = (60.0, 90.0)
    approach_budget: int = 5

    glideslope_deg: float = 3.5
    approach_speed_kn: float = 130.0
    wind_over_deck_kn: float = 25.0

    wave_off_delay_s: float = 1.0
    wave_off_accel: float = 2.0
    wave_off_max_climb: float = 5.0
    wave_off_margin_m: float = 1.0
    glidepath_sd_m: float = 0.5
    glidepath_period_s: float = 4.0

    max_sink_rate: float = 7.3
    max_roll: float = 10.0
    max_pitch: float = 10.0
    min_ramp_clearance: float = 3.05
    zone_x_min: float | None = None
    zone_x_max: float | None = None

    reward_trap: float = 1.0
    reward_wave_off: float = -0.05
    reward_bolter: float = -0.1
    reward_unsafe: float = -10.0
    reward_budget_exhausted: float = -1.0

    forecast_intervals: bool = False
    forecast_interval_coverage: float = 0.9

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad setting."""
        self.validate_common()
        self.check_intervals(self.forecast_source())
        c = self.wave_off_cutoff_s
        if c is not None:
            if isinstance(c, bool) or not (isinstance(c, (int, float)) and math.isfinite(c)
                                           and c >= 0):
                raise ValueError(f"wave_off_cutoff_s must be None or a time >= 0 s, got {c!r}")
            if c > self.groove_time_s:
                raise ValueError(f"wave_off_cutoff_s ({c}) exceeds groove_time_s "
                                 f"({self.groove_time_s})")
        lo, hi = self.pattern_range
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
            raise ValueError(
                f"pattern_time_s must be a positive time or a (low, high) range with "
                f"0 < low <= high, got {self.pattern_time_s!r}"
            )
        if isinstance(self.approach_budget, bool) or not isinstance(self.approach_budget, int):
            raise ValueError(f"approach_budget must be an int, got {self.approach_budget!r}")
        if self.approach_budget < 1:
            raise ValueError(f"approach_budget must be >= 1, got {self.approach_budget}")
        # the dataclasses check their own fields
        approach = self.approach_model()
        self.rewards()
        self.wave_off_manoeuvre()
        self.dispersion()
        for name in ("zone_x_min", "zone_x_max"):
            v = getattr(self, name)
            if v is not None and not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v!r}")
        geometry = self.landing_geometry()
        ramp_ttg = -geometry.ramp_dx / approach.closure_speed
        if c is not None and c < ramp_ttg:
            raise ValueError(
                f"wave_off_cutoff_s ({c} s) is later than the ramp crossing ({ramp_ttg:.2f} s "
                "before the nominal touchdown): a wave-off can be called only until the hook is "
                "over the ramp"
            )
        self.check_approach_memory(approach, geometry)

    def check_approach_memory(self, approach: ApproachModel, geometry: LandingGeometry) -> int:
        """:meth:`check_memory_floor` of the fixed-wing env: an approach's decision steps and
        forecast leads (:class:`deck_env.grid.ForecastSpec`'s counts) and the observer's table
        of every decision step and approach count (``approach_budget``), before any of them is
        allocated."""
        spec = ForecastSpec(
            window_s=float(self.predictor_window_s), channels=self.forecast_channels,
            forecast_dt=float(self.forecast_dt), lead_times_s=tuple(self.lead_times_s),
            decision_dt=float(self.decision_dt), groove_time_s=float(self.groove_time_s),
            late_s=float(self.touchdown_search_s), approach=approach, geometry=geometry)
        steps_text = (f"groove_time_s={float(self.groove_time_s):g} s + touchdown_search_s="
                      f"{float(self.touchdown_search_s):g} s at decision_dt="
                      f"{float(self.decision_dt):g} s")
        leads_text = (f"the horizon {spec.horizon_s:g} s (groove_time_s + touchdown_search_s, or "
                      f"lead_times_s up to {max(self.lead_times_s):g} s) at forecast_dt="
                      f"{float(self.forecast_dt):g} s")
        n_steps, n_leads = self.episode_counts(lambda: (spec.n_steps, spec.n_leads), steps_text,
                                               leads_text)
        budget = int(self.approach_budget)
        head = (n_steps * (budget + 1) * _HEAD_BYTES,
                f"the observer's table of every decision step and approach count ({n_steps} "
                f"steps x {budget + 1} counts: approach_budget={budget}, "
                "deck_env.observer.TableObserver)")
        return self.check_memory_floor(
            n_steps, n_leads, steps_text, leads_text, extra={"head": head},
            splits=("validation",) if self.forecast_intervals else ())

    def check_intervals(self, source: ForecastSource) -> None:
        """``ValueError`` for interval settings that cannot work: a coverage outside (0, 1),
        ``predictor="none"``, or records without a validation split to calibrate on."""
        c = self.forecast_interval_coverage
        if not 0.0 < c < 1.0:
            raise ValueError(f"forecast_interval_coverage must lie strictly between 0 and 1, "
                             f"got {c!r}")
        if not self.forecast_intervals:
            return
        if not source.has_forecast:
            raise ValueError("forecast_intervals=True needs a forecast to put an interval on; "
                             "predictor='none' has none (predictor='mean', the window mean, is "
                             "calibrated like any predictor)")
        if source.exact or self.records is None:
            return
        if not (isinstance(self.records, Mapping) and "validation" in self.records):
            raise ValueError(
                "forecast_intervals=True calibrates the forecast on the 'validation' split, but "
                "records has no 'validation' split; pass records={'train': [...], "
                "'validation': [...], 'test': [...]} (deck_env.records.SPLITS)")

    @property
    def pattern_range(self) -> tuple[float, float]:
        p = self.pattern_time_s
        if _is_real(p):
            return float(p), float(p)
        if isinstance(p, (str, bytes)) or not _is_reals(p):
            raise ValueError(f"pattern_time_s must be a number or (low, high), got {p!r}")
        p = tuple(p)
        if len(p) != 2:
            raise ValueError(f"pattern_time_s must be a number or (low, high), got {p!r}")
        return float(p[0]), float(p[1])

    # ------------------------------------------------------------------ parts
    def approach_model(self) -> ApproachModel:
        return ApproachModel(
            glideslope_deg=self.glideslope_deg,
            approach_speed_kn=self.approach_speed_kn,
            wind_over_deck_kn=self.wind_over_deck_kn,
            groove_time_s=self.groove_time_s,
        )

    def landing_geometry(self) -> LandingGeometry:
        """The landing deck: the ``geometry`` preset with ``zone_x_min``/``zone_x_max``."""
        return LandingGeometry.preset(self.geometry, self.zone_x_min, self.zone_x_max)

    def wave_off_manoeuvre(self) -> WaveOffManoeuvre:
        return WaveOffManoeuvre(delay_s=self.wave_off_delay_s, accel=self.wave_off_accel,
                                max_climb=self.wave_off_max_climb,
                                margin_m=self.wave_off_margin_m)

    def dispersion(self) -> AircraftDispersion:
        return AircraftDispersion(glidepath_sd_m=self.glidepath_sd_m,
                                  period_s=self.glidepath_period_s)

    def limits(self, geometry: LandingGeometry | None = None) -> LandingLimits:
        g = geometry or self.landing_geometry()
        return LandingLimits(
            max_sink_rate=self.max_sink_rate,
            zone_x_max=g.zone_x_max,
            min_ramp_clearance=self.min_ramp_clearance,
            max_roll=self.max_roll,
            max_pitch=self.max_pitch,
        )

    def rewards(self) -> Rewards:
        return Rewards(
            trap=self.reward_trap,
            wave_off=self.reward_wave_off,
            bolter=self.reward_bolter,
            unsafe=self.reward_unsafe,
            budget_exhausted=self.reward_budget_exhausted,
        )


#: The type each setting of ``DeckLanding-v0`` must have (checked first by
#: :meth:`DeckLandingConfig.validate`): the common ones and the fixed-wing approach's.
SETTING_TYPES = DeckLandingConfig.SETTING_TYPES = setting_types(DeckLandingConfig)
