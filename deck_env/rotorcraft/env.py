"""DeckLandingRotorcraft-v0: time a helicopter's or VTOL UAV's "land now" call on a moving deck."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from gymnasium import spaces

from deck_env.env import check_action
from deck_env.motion.sensor import measure
from deck_env.observation import ObservationLayout
from deck_env.replay import ReplayEnv
from deck_env.rotorcraft.config import ROTORCRAFT_ENV_ID, RotorcraftConfig
from deck_env.rotorcraft.observation import build_rotorcraft_layout
from deck_env.rotorcraft.observer import RotorcraftObserver
from deck_env.rotorcraft.physics import (
    NO_CONTACT,
    OUTCOMES,
    PHASES,
    SECURED,
    UNSAFE_CODES,
    ContactBatch,
    abort_path,
    descent_path,
)
from deck_env.rotorcraft.rendering import RotorcraftRenderer, RotorcraftSnapshot
from deck_env.rotorcraft.scenario import (
    RotorcraftScenario,
    abort_outcome,
    build_rotorcraft_scenario,
    hover_contact,
    record_hover_height,
)
from deck_env.rotorcraft.tables import RotorcraftSpec
from deck_env.scenario import ScenarioBuilder

__all__ = ["DeckLandingRotorcraftEnv", "make_deck_landing_rotorcraft"]

_EPS = 1e-9
#: ``mode`` -> index into :data:`PHASES` (an abort in progress is part of the descent phase).
_PHASE_OF_MODE = {"approach": 0, "hover": 1, "descent": 2, "abort": 2, "securing": 3}


def make_deck_landing_rotorcraft(render_mode: str | None = None,
                                 **kwargs: Any) -> DeckLandingRotorcraftEnv:
    """The registered entry point of ``DeckLandingRotorcraft-v0`` (its metadata lists
    ``"human"`` so that the env itself refuses it with a clear message, as
    ``DeckLanding-v0``'s does)."""
    return DeckLandingRotorcraftEnv(render_mode=render_mode, **kwargs)


@dataclasses.dataclass
class _Touchdown:
    """A contact that has happened or will happen: its quantities, class, when (record time)
    and when the class is known, and whether the deck rose to a hovering aircraft."""

    contact: ContactBatch
    code: int
    t_td: float
    t_resolved: float
    uncommanded: bool = False


@dataclasses.dataclass
class _Recovery:
    """Where the current episode is (see the env docstring's phases)."""

    scenario: RotorcraftScenario
    k0: int
    t_start: float
    t_hover: float
    j: int = 0
    mode: str = "approach"  # approach, hover, descent, abort, securing
    k_call: int | None = None
    t_call: float = math.nan
    touchdown: _Touchdown | None = None  # of the descent, the abort or the hover
    t_abort: float = math.nan
    t_back: float = math.nan
    abort_path: tuple[np.ndarray, np.ndarray] | None = None  # (d from t_abort, height)
    hover_from: float = math.nan
    aborts: int = 0
    done: bool = False
    last_outcome: str | None = None
    last_obs: np.ndarray | None = None


class DeckLandingRotorcraftEnv(ReplayEnv):
    """
    ## Description

    One recovery of a helicopter or VTOL UAV onto the DDG-51's stern flight deck, the
    destroyer's real recoveries (``../shared/reference/ship-and-approach-facts.md``, "Rotorcraft
    and VTOL-UAV recovery on a small ship"). The env replays a six-DOF ship-motion record (by
    default the synthesised SCONE-like DDG-51 set on the DDG's own deck geometry: the landing
    spot is `GEOMETRY_PRESETS["ddg51"]`'s target point, 60 m aft of the CG). The aircraft flies
    a short, deterministic approach to a hover over the spot, then waits in the hover; the agent
    calls "land now", timed with a quiescent deck. After a reaction latency the aircraft descends
    at a set rate; its touchdown is the first time its wheels meet the moving deck (solved on
    the record's samples), and a securing window follows during which the deck must stay
    within the limits. From the call to touchdown takes several seconds (3-7.5 s with the
    facts' illustrative parameters; 4.5-6 s on a still deck with the defaults' 4.5-6.3 m hovers
    and 1.2 m/s), so the decision needs forecasts 5-10 s ahead: every `decision_dt` seconds the
    agent sees the current deck state, a forecast by the predictor in the loop (which has seen
    only the past) to at least 10 s ahead, what the touchdown model says a landing now (or the
    descent in progress) ends in on that forecast, and the forecast quiescent period.

    Truth and measurement, as in `DeckLanding-v0`: every contact, outcome and reward and the
    oracle are solved on the record's *true* motion; the deck state "now" (`deck_z` ...
    `deck_pitch_rate`), the forecasts and `fit_rmse` come from the motion as the ship's motion
    reference unit measures it (`sensor_noise="mru"` by default: 0.02 deg in roll and pitch,
    5 cm or 5 % in heave, coloured, *assumed*; `deck_env.motion.sensor`). `sensor_noise=0` turns
    it off; `sensor_seed` draws another realisation. The aircraft's own `height` is its true
    height (on the deck while securing: the true deck's).

    Phases (`info["phase"]`):

    1. `"approach"` (`approach_time_s`, 10 s): along a 3 deg path to the hover point; actions
       are ignored (`info["action_ignored"]`).
    2. `"hover"`: at the record's hover height above the spot's *mean* height, held in the
       ship's mean frame (the aircraft does not chase the deck's heave), for at most
       `hover_budget_s` (60 s of fuel, from the first hover moment); still hovering after it is
       a `timeout`. The hover height is set by the sea (`hover_height_m=None`, the default):
       `max(4.5 m, 2 sigma_z + hover_clearance_m)` (2 m), `sigma_z` the RMS of the *measured*
       deck height at the spot over the record (2 sigma: the significant single amplitude of
       its heave), computed once per record (`env.unwrapped.hover_heights`,
       `scenario(i).hover_height_m`); a number fixes it. The deck rising to the hovering
       aircraft is its own unsafe outcome, `hover_contact` (`info["uncommanded_contact"]`
       True; known at contact).
    3. `"descent"`: after a land-now call, `reaction_latency_s` (0.7 s) in the hover, then down
       at `descent_rate` (1.2 m/s). An abort climbs back to the hover: on the descent path for
       `abort_delay_s` (0.7 s), then up at `abort_accel` (1.5 m/s^2) to `abort_climb_rate`
       (2 m/s) until back at the hover height (`info["abort_in_progress"]`; the observation's
       `climbing`); a contact before that is the abort's outcome (an abort too late still
       touches down), otherwise the outcome is `aborted` and the hover goes on.
    4. `"securing"`: from touchdown for `securing_s` (2 s); actions are ignored.

    ## Action Space

    `Discrete(2)`: in the hover 0 = hold, 1 = land now; in the descent 0 = continue,
    1 = abort. In the approach, during an abort and while securing the action is ignored
    (`info["action_ignored"]` True for a 1 there). Actions are checked as in
    `DeckLanding-v0` (`deck_env.env.check_action`: an int, a numpy integer or a 0-d/shape-(1,)
    integer array, else a `ValueError`).

    ## Observation Space

    A flat `Box(float32)` of shape `(70,)` with the default 11 lead times (or, with
    `obs_mode="dict"`, a `Dict` with one 1-D `Box` per field, in this order). Each element is
    the physical value clipped to its range and divided by its scale;
    `env.unwrapped.layout.decode(obs)` gives physical units back.

    | Index | Name | Unit | Scale | Clip range | Description |
    |---|---|---|---|---|---|
    | 0-3 | `phase` | - | 1 | [0, 1] | one-hot: approach, hover, descent, securing |
    | 4 | `time_to_hover` | s | 10 | [0, 10] | approach: time to the hover |
    | 5 | `hover_time_left` | s | 100 | [0, 60] | hover (fuel) budget left |
    | 6 | `descent_time` | s | 10 | [0, 22.86] | since the land-now call (0 in the hover) |
    | 7 | `height` | m | 5 | [-20, 20] | aircraft wheel height above the spot's mean |
    | 8 | `aborts` | count | 1 | [0, 10] | aborts so far |
    | 9 | `climbing` | - | 1 | [0, 1] | 1 while an abort climbs back to the hover |
    | 10 | `deck_z` | m | 1 | [-20, 20] | deck height at the spot, now |
    | 11 | `deck_vz` | m/s | 1 | [-20, 20] | deck vertical velocity (+ up), now |
    | 12 | `deck_roll` | deg | 2 | [-45, 45] | deck roll, now |
    | 13 | `deck_pitch` | deg | 1 | [-20, 20] | deck pitch (+ bow down), now |
    | 14 | `deck_roll_rate` | deg/s | 2 | [-45, 45] | deck roll rate, now |
    | 15 | `deck_pitch_rate` | deg/s | 1 | [-20, 20] | deck pitch rate, now |
    | 16-26 | `fc_z_lead` | m | 1 | [-20, 20] | forecast deck z at `layout.lead_times_s` |
    | 27-37 | `fc_vz_lead` | m/s | 1 | [-20, 20] | forecast deck vz at them |
    | 38-48 | `fc_roll_lead` | deg | 2 | [-45, 45] | forecast roll at them |
    | 49-59 | `fc_pitch_lead` | deg | 1 | [-20, 20] | forecast pitch at them |
    | 60 | `pred_time_to_touchdown` | s | 10 | [0, 12.78] | forecast: touchdown in (land/continue) |
    | 61 | `pred_sink_rate` | m/s | 2 | [-20, 20] | forecast relative sink at it (+ closing) |
    | 62 | `pred_roll` | deg | 2 | [-45, 45] | forecast roll at it |
    | 63 | `pred_pitch` | deg | 1 | [-20, 20] | forecast pitch at it |
    | 64 | `pred_secure_roll` | deg | 2 | [0, 45] | forecast max abs roll while securing |
    | 65 | `pred_secure_pitch` | deg | 1 | [0, 20] | forecast max abs pitch while securing |
    | 66 | `pred_abort_clearance` | m | 2 | [-20, 20] | abort now: forecast least clearance |
    | 67 | `fc_quiescent_s` | s | 10 | [0, 14.9] | forecast time the deck stays within limits |
    | 68 | `fc_next_quiescent_s` | s | 10 | [0, 14.9] | forecast time until it is next within them |
    | 69 | `fit_rmse` | m | 0.005 | [0, 20] | predictor's fit RMSE of the deck height |

    The table is `env.unwrapped.layout.markdown_table()` for the defaults (a test keeps the two
    equal). The `pred_*` fields are the contact model (`deck_env.rotorcraft.physics`) run on the
    forecast: in the hover (and the approach) for a land-now call now from the hover height, in
    the descent for continuing it; `pred_secure_*` are the largest |roll| and |pitch| over the
    securing window after that touchdown; without a forecast contact within the descent's search
    they hold the values at its end. `pred_abort_clearance` is the least clearance over the deck
    of an abort called now until the aircraft is back in the hover (<= 0: the forecast says it
    touches down; 0 in the hover). While an abort climbs and while securing, the `pred_*`
    fields are 0. `fc_quiescent_s` is the quiescent-period estimate: the forecast time from now
    for which a contact at the descent rate would stay within the touchdown limits (deck
    `vz <= max_sink_rate - descent_rate`, |roll| and |pitch| within theirs; 0 if not now);
    `fc_next_quiescent_s` the forecast time until it next is (0 if now); both capped at the
    tables' horizon. With `predictor="none"` every forecast slot is 0. The clip ranges of
    `descent_time`, `pred_time_to_touchdown` and the quiescent fields are those of the nominal
    hover (`hover_height_m`, or 4.5 m when the sea sets it: the same observation space for every
    set of records); a higher hover's longer values are clipped.

    ## Rewards

    As `DeckLanding-v0`'s: `secured` +1; `aborted` -0.05 (a wave-off); unsafe (`hard_landing`,
    `attitude_exceeded`, `not_secured`, `hover_contact`) -10; `timeout` -1 (an exhausted budget;
    added to the abort's reward when an abort gets back to the hover after the budget); 0 on
    steps where nothing ends, plus `reward_per_second` (default -0.01, *assumed*: a cost of
    time, so waiting is not free; `agents.evaluation.rotorcraft_costs` charges the same
    `c_time`) for every second of the episode (`decision_dt` times it per step).
    `info["cost"]` is 1.0 on an unsafe outcome, else 0.0.

    ## Starting State

    A record drawn uniformly from the env's records and an episode start uniformly from its
    decision grid (from `np_random`), with the env's history before it; the aircraft is at the
    start of its approach, `approach_time_s` before the hover. `reset(options={"record": i,
    "start_time": t})` fixes record and start. The aircraft itself is deterministic (no
    dispersion).

    ## Episode End

    1. Termination: `secured`, an unsafe outcome, a `timeout`, or an abort that ends after the
       hover budget.
    2. Truncation: the record runs out (the decision grid leaves room for a whole recovery, so
       only an abort at the very end of the longest recovery can meet it).

    Outcomes (`info["outcome"]`, None while nothing ends): `secured` (recovered, safe),
    `hard_landing` (relative sink above `max_sink_rate`, 3 m/s), `attitude_exceeded` (|roll|
    above `max_roll`, 5 deg, or |pitch| above `max_pitch`, 3 deg, at touchdown), `not_secured`
    (the securing limits broken within `securing_s` of touchdown), `hover_contact` (the deck
    rose to the hovering aircraft, before any call or back in the hover after an abort; unsafe
    whatever its sink and attitude), `aborted` (safe, costs time), `timeout` (budget spent). The
    four unsafe ones each count as a landing in the per-landing rates.

    ## Calibration

    Measured on realizations 3-4 (the first two of the test split, 30 minutes each, per condition;
    `predictor="none"`), 300 episodes on `agents.evaluation.TEST_SEEDS[:300]`, Wilson 95 %
    intervals; `tests/deck_env/rotorcraft/test_calibration.py` checks the bands. The parameters
    are the facts' illustrative ones (hover 4.5 m, descent 0.9 m/s, 120 s budget, no cost of
    time; long-crested sea, noise-free), not tuned to the bands; the defaults differ (below).

    Unsafe share of: a land-now call at each of the 4726 decision times (hard landing / not
    secured / attitude exceeded), landing at the first hover moment, the oracle's landings:

    | condition | every decision time | first hover moment | oracle |
    |---|---|---|---|
    | `low` | 0.0 % | 0.0 % [0.0, 1.3] | 0.0 % [0.0, 1.3] |
    | `moderate` | 16.0 % (14.1 / 1.6 / 0.3) | 18.3 % [14.4, 23.1] | 0.0 % [0.0, 1.3] |
    | `high` | 40.6 % (25.3 / 8.6 / 6.7) | 42.0 % [36.6, 47.7] | 17.0 % [13.2, 21.7] |

    (The oracle lands exactly when the true future says the landing will be secured; its rate
    is per landing.) Most unsafe landings are hard: contact comes preferentially while the deck
    rises (the gap closes faster then), so 14 % of the moderate-sea landings meet a deck rising
    faster than 2.1 m/s, which it does 4.7 % of the time. In `moderate` landing at the first
    hover moment is unsafe on 10-40 % of attempts; its deck vertical velocity at the spot
    (1.25 m/s RMS) already exceeds STANAG 4154's 1.0 m/s RMS operating limit (its roll and
    pitch, 0.6 and 1.3 deg RMS, are within 2.5 and 1.5 deg): at the edge of normal operations.
    `high` exceeds all three (2.8 deg, 1.6 deg, 1.5 m/s RMS), outside normal operations; there
    the deck at the spot is at or above the 4.5 m hover 1.5 % of the time, and all 51 of the
    oracle's unsafe outcomes are such contacts while it waits: hence the hover set by the sea.

    With the defaults (`high`, short-crested, MRU noise, the hover set by the sea, 1.2 m/s,
    60 s, -0.01 per second; the default condition is a stress condition at the edge of
    operations, chosen because there foresight decides: in `moderate` most call times land
    safely and every agent does about as well), measured on realizations 5-6 (the first two
    of the validation split, `predictor="none"`, 300 episodes on
    `agents.evaluation.VALIDATION_SEEDS[:300]`, Wilson 95 % intervals): the hovers set by the
    sea are 5.4 and 6.2 m (sigma_z 1.7 and 2.1 m; 5.5-5.8 m on the train records, 6.3-7.3 m on
    the test ones); a land-now call is secured at 72.1 % of the 4737 decision times (hard
    23.0 %, not secured 2.9 %, attitude 2.0 %); the oracle agent is unsafe in 3.0 % [1.6, 5.6]
    of its episodes, every one a `hover_contact` (it cannot foresee and avoid the deck rising
    to it while it waits); holding to the budget meets a `hover_contact` in 8.7 % [6.0, 12.4]
    of the episodes (56 % [50, 62] with the old fixed 4.5 m hover and 120 s budget, whose
    oracle is unsafe in 5.7 % [3.6, 8.9]).

    ## Arguments

    Every field of `deck_env.rotorcraft.RotorcraftConfig` is a `gymnasium.make` keyword (its
    docstring gives every default and its source; the facts' illustrative values are all
    *assumed*, and none was tuned to the calibration bands). The shared ones (`records`,
    `split`, `conditions` (default `("high",)`), `hull`, `geometry` (default `"ddg51"`),
    `sea` (default `"short-crested"`), `sensor_noise` (default `"mru"`), `sensor_seed` (0),
    `predictor`, `predictor_window_s`, `history_s`, `forecast_channels`, `forecast_mode`,
    `forecast_dt`, `forecast_update_s`, `lead_times_s`, `cache_dir`, `use_cache`, `decision_dt`,
    `obs_mode`, `render_mode`, `progress`) mean what they mean for `DeckLanding-v0`; the
    recovery's:

    | Parameter | Default | Description |
    |---|---|---|
    | `approach_time_s`, `approach_speed_kn` | 10 s, 10 kn | approach (assumed) |
    | `approach_glideslope_deg` | 3 deg | its path (assumed) |
    | `hover_height_m` | `None` | `None`: set by the sea (above); a number fixes it |
    | `hover_clearance_m`, `hover_budget_s` | 2 m, 60 s | hover over the sea, budget (assumed) |
    | `descent_rate`, `reaction_latency_s` | 1.2 m/s, 0.7 s | descent (assumed; facts 0.9, 0.7) |
    | `descent_floor_m` | 10 m | the descent's search ends there below the mean (assumed) |
    | `securing_s` | 2 s | securing window (facts, assumed) |
    | `abort_delay_s`, `abort_accel` | 0.7 s, 1.5 m/s^2 | abort (assumed) |
    | `abort_climb_rate` | 2 m/s | its climb back to the hover (assumed) |
    | `max_sink_rate`, `max_roll`, `max_pitch` | 3 m/s, 5 deg, 3 deg | touchdown limits (facts) |
    | `secure_max_roll`, `secure_max_pitch` | `None` | securing limits (`None`: the touchdown's) |
    | `reward_secured`, `reward_abort`, `reward_unsafe` | 1, -0.05, -10 | rewards |
    | `reward_timeout`, `reward_per_second` | -1, -0.01 | per second: a cost of time (assumed) |

    Settings are checked at construction (`ValueError` naming the setting), e.g. a
    `descent_rate` at or above `max_sink_rate`.

    `info` after every step: `outcome`, `phase`, `cost`, `touchdown` (sink_rate, roll, pitch,
    secure_roll, secure_pitch, time_s, contact at the step a landing outcome is known; else an
    empty dict), `action_ignored`, `abort_in_progress`, `uncommanded_contact`, `aborts`,
    `hover_time_left`, `time_s` (record time), `elapsed_s` (since the episode start),
    `record_index`, `condition`. Evaluation only (the true future, never part of the
    observation): `env.unwrapped.oracle_outcome()` is the outcome of landing as soon as
    possible from now (a land-now call now in the hover, at the first hover decision in the
    approach; the descent, abort or securing in progress), `oracle_abort_outcome()` that of an
    abort called now (the other choice in the descent; where no abort can be called, as
    `oracle_outcome()`); in the hover the other choice is to hold. `phase`, `land_allowed()`,
    `abort_allowed()`, `scenario(i)`, `prepare()`, `snapshot()` and `land_now_outcomes(i)` are
    public too.

    ## Vectorized environment

    `gymnasium.make_vec("deck_env:DeckLandingRotorcraft-v0", num_envs=n, ...)` and SB3's
    `make_vec_env` with `DummyVecEnv` or `SubprocVecEnv` work, as for `DeckLanding-v0`.

    ## Version History

    * v0: initial version (issue 15). Truth and measured motion (issue 19): the observation
      and the forecasts come from the MRU-measured record (`sensor_noise="mru"` by default;
      `sensor_noise=0`: the earlier noise-free observations exactly); `sea="short-crested"` is
      the synthesised set's default sea. Defaults where foresight decides: the `high` sea, the
      hover set by the sea (`hover_height_m=None`, `hover_clearance_m`), 1.2 m/s descent, 60 s
      budget, a cost of time (-0.01/s), and the deck rising to the hovering aircraft as its own
      unsafe outcome, `hover_contact`.
    """

    ENV_ID = ROTORCRAFT_ENV_ID
    kind = "rotorcraft"
    renderer_class = RotorcraftRenderer

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        cfg: RotorcraftConfig = self._init_config(RotorcraftConfig, render_mode, kwargs)
        self.limits = cfg.limits()
        self.rewards = cfg.rewards()
        self.geometry = cfg.landing_geometry()
        self._init_records()
        #: each record's hover height [m] (:func:`deck_env.rotorcraft.scenario.
        #: record_hover_height`, once per record: the episode's length depends on it, so it
        #: is needed before the grids; its scenario gets it)
        self.hover_heights: tuple[float, ...] = self._hover_heights()
        #: the recovery's parameters at the nominal hover (``hover_height_m``, or 4.5 m, the
        #: calm sea's, when set by the sea): the observation's ranges are sized for it, the
        #: same for every set of records (values beyond are clipped); each scenario's
        #: ``model`` hovers at its record's height
        self.model = cfg.model()
        #: the tables' spec: its model hovers at the highest of the records' hovers, so that
        #: every record's grid holds a whole recovery at its own hover
        sizing = cfg.model(max(self.hover_heights))
        spec = RotorcraftSpec(
            window_s=float(cfg.predictor_window_s),
            channels=cfg.forecast_channels,
            forecast_dt=float(cfg.forecast_dt),
            lead_times_s=tuple(cfg.lead_times_s),
            decision_dt=float(cfg.decision_dt),
            geometry=self.geometry,
            model=sizing,
            limits=self.limits,
            update_every=cfg.update_every(),
            history_s=cfg.env_history_s(min(r.duration for r in self.records)),
        )
        m = self.model
        nominal = dataclasses.replace(spec, model=m)
        self.layout: ObservationLayout = build_rotorcraft_layout(
            approach_time_s=m.approach_time_s, hover_budget_s=m.hover_budget_s,
            search_s=m.search_s, abort_return_s=m.abort_return_s, horizon_s=float(
                nominal.forecast_dt * (nominal.n_leads - 1)), lead_times_s=cfg.lead_times_s,
            max_height_m=float(m.approach_height(m.approach_time_s)),
        )
        self.action_space = spaces.Discrete(2)
        self.observation_space = (
            self.layout.box() if cfg.obs_mode == "flat" else self.layout.dict_space()
        )
        self._init_grids(spec, ScenarioBuilder, build=build_rotorcraft_scenario,
                         layout=self.layout)
        self._dt = float(cfg.decision_dt)
        self._n_app = spec.n_approach_steps
        source = self.forecast_source if self._live else None  # the config checks it is live
        self._observer = RotorcraftObserver(self.layout, spec, source)
        self._head = self.layout.block("phase", "climbing")
        self._zeros_pred = np.zeros(self.layout.block("pred_time_to_touchdown",
                                                      "pred_abort_clearance").stop
                                    - self.layout.slices["pred_time_to_touchdown"].start,
                                    dtype=np.float32)
        self._ep: _Recovery | None = None
        self._renderer: RotorcraftRenderer | None = None

    def _hover_heights(self) -> tuple[float, ...]:
        """Each record's hover height: the fixed ``hover_height_m``, or the one set by its
        measured sea (the record as :meth:`measured` gives it: the same sensor model, noise
        settings and seed, deterministic)."""
        cfg = self.config
        if not cfg.hover_by_sea:
            return (cfg.hover_height(),) * len(self.records)
        noise = cfg.sensor()
        return tuple(record_hover_height(measure(r, noise, cfg.sensor_seed), self.geometry,
                                         None, cfg.hover_clearance_m) for r in self.records)

    def _build_scenario(self, index: int) -> RotorcraftScenario:
        record = self.records[index]
        return self._builder.build(index, record, self._grids[index], self.measured(record),
                                   hover_height_m=self.hover_heights[index])

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        scenario, k0 = self._choose_start(dict(options or {}))
        self._observer.start(scenario)
        t0 = float(scenario.grid.time(k0))
        self._ep = _Recovery(scenario, k0, t0, t0 + self.model.approach_time_s)
        return self._observe(), self._info(None, {}, 0.0, False)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        ep = self._ep
        if ep is None or ep.done:
            raise RuntimeError("step() called after the episode ended; call reset()")
        a = check_action(action)
        t = self._time(ep.j)
        ignored = False
        truncated = False
        if a == 1:
            if ep.mode == "hover":
                self._call_land(ep.k0 + ep.j, t)
            elif ep.mode == "descent":
                truncated = not self._call_abort(t)
            else:
                ignored = True
        ep.j += 1
        if ep.k0 + ep.j > ep.scenario.grid.k_first + ep.scenario.grid.n_k - 1:
            truncated = True
        reward = self.rewards.per_second * self._dt
        outcome, touchdown, terminated, extra = None, {}, False, 0.0
        if not truncated:
            outcome, touchdown, terminated, extra = self._advance(t + self._dt)
        reward += extra
        cost = 1.0 if outcome is not None and outcome in _UNSAFE else 0.0
        if outcome is not None:
            ep.last_outcome = outcome
        ep.done = terminated or truncated
        if truncated and not terminated:
            ep.j = min(ep.j, ep.scenario.grid.k_first + ep.scenario.grid.n_k - 1 - ep.k0)
        obs = self._observe()
        info = self._info(outcome, touchdown, cost, ignored)
        return obs, float(reward), bool(terminated), bool(truncated and not terminated), info

    # ------------------------------------------------------------------ dynamics
    def _time(self, j: int) -> float:
        ep = self._ep
        return float(ep.scenario.grid.time(ep.k0 + j))

    def _call_land(self, k: int, t: float) -> None:
        """A land-now call at grid index ``k`` (record time ``t``): the land-now truth."""
        ep, sc = self._ep, self._ep.scenario
        i = sc.row_index(k)
        ep.mode, ep.k_call, ep.t_call = "descent", k, t
        ep.touchdown = _Touchdown(sc.land.row(i), int(sc.land_codes[i]), t + float(sc.land.d[i]),
                                  t + float(sc.land_resolved[i]))

    def _call_abort(self, t: float) -> bool:
        """An abort called at record time ``t`` of the descent in progress (False when the
        record ends first)."""
        ep = self._ep
        model = ep.scenario.model
        res = abort_outcome(ep.scenario, ep.t_call, t, model, self.limits)
        if res is None:
            return False
        contact, code, t_resolved, t_back = res
        ep.mode, ep.t_abort = "abort", t
        ep.touchdown = None
        if code != NO_CONTACT:
            ep.touchdown = _Touchdown(contact, code, t + float(contact.d[0]), t_resolved)
            ep.t_back = math.inf
        else:
            ep.t_back = t_back
        d = np.linspace(0.0, model.abort_return_s + model.securing_s, 400)
        h, s = descent_path(d, model, t - ep.t_call)
        h_ab, _, _ = abort_path(d[None], h[None], s[None], model)
        ep.abort_path = (d, h_ab[0])
        return True

    def _advance(self, t1: float) -> tuple[str | None, dict[str, Any], bool, float]:
        """Resolve what happens up to record time ``t1``: ``(outcome, touchdown info,
        terminated, reward)``."""
        ep, rw = self._ep, self.rewards
        model = ep.scenario.model
        budget_end = ep.t_hover + model.hover_budget_s
        while True:
            if ep.mode == "approach":
                if t1 < ep.t_hover - _EPS:
                    return None, {}, False, 0.0
                ep.mode, ep.hover_from = "hover", ep.t_hover
            elif ep.mode == "hover":
                hc = hover_contact(ep.scenario, ep.hover_from, t1, model, self.limits)
                if hc is not None:
                    contact, code, t_resolved = hc
                    ep.touchdown = _Touchdown(contact, code, ep.hover_from + float(contact.d[0]),
                                              t_resolved, uncommanded=True)
                    ep.mode = "securing"
                    continue
                ep.hover_from = t1
                if t1 >= budget_end - _EPS:
                    return "timeout", {}, True, rw.timeout
                return None, {}, False, 0.0
            elif ep.mode == "descent":
                if ep.touchdown.t_td > t1 + _EPS:
                    return None, {}, False, 0.0
                ep.mode = "securing"
            elif ep.mode == "abort":
                if ep.touchdown is not None:
                    if ep.touchdown.t_td > t1 + _EPS:
                        return None, {}, False, 0.0
                    ep.mode = "securing"
                    continue
                if ep.t_back > t1 + _EPS:
                    return None, {}, False, 0.0
                ep.mode, ep.hover_from = "hover", ep.t_back
                ep.aborts += 1
                ep.k_call, ep.t_call, ep.abort_path = None, math.nan, None
                if t1 >= budget_end - _EPS:
                    return "aborted", {}, True, rw.abort + rw.timeout
                return "aborted", {}, False, rw.abort
            else:  # securing
                td = ep.touchdown
                if td.t_resolved > t1 + _EPS:
                    return None, {}, False, 0.0
                name = OUTCOMES[td.code]
                info = td.contact.as_dict(0, td.t_td - float(td.contact.d[0]))
                reward = rw.secured if td.code == SECURED else rw.unsafe
                return name, info, True, reward

    # ------------------------------------------------------------------ observation
    def _height(self, t: float) -> float:
        """The aircraft's wheel height [m above the spot's mean] at record time ``t``."""
        ep = self._ep
        m = ep.scenario.model
        if ep.mode == "approach":
            return float(m.approach_height(ep.t_hover - t))
        if ep.mode == "hover":
            return m.hover_height_m
        if ep.mode == "descent":
            return float(descent_path(np.array([t - ep.t_call]), m)[0][0])
        if ep.mode == "abort":
            d, h = ep.abort_path
            return float(np.interp(t - ep.t_abort, d, h))
        sc = ep.scenario  # securing: on the (true) deck
        return float(sc.true_z[sc.row_index(ep.k0 + ep.j)])

    def _observe(self) -> np.ndarray | dict[str, np.ndarray]:
        ep, m = self._ep, self.model
        sc = ep.scenario
        k = ep.k0 + ep.j
        t = float(sc.grid.time(k))
        phase = np.zeros(len(PHASES))
        phase[_PHASE_OF_MODE[ep.mode]] = 1.0
        in_descent = ep.mode in ("descent", "abort") or (
            ep.mode == "securing" and ep.k_call is not None)
        head = np.concatenate([phase, [
            max(ep.t_hover - t, 0.0),
            min(max(ep.t_hover + m.hover_budget_s - t, 0.0), m.hover_budget_s),
            t - ep.t_call if in_descent else 0.0,
            self._height(t),
            float(ep.aborts),
            1.0 if ep.mode == "abort" else 0.0,
        ]])
        fc_lead, pred, abort, quiescent, rmse = self._observer.rows(sc, k)
        if ep.mode in ("approach", "hover"):
            tail = np.concatenate([pred[0], abort[0]])
        elif ep.mode == "descent":
            j = min(k - ep.k_call, pred.shape[0] - 1)  # the record's descent steps
            tail = np.concatenate([pred[j], abort[j]])
        else:
            tail = self._zeros_pred
        obs = np.concatenate([self.layout.scale_clip(head, self._head),
                              sc.observed.current[sc.row_index(k)], fc_lead, tail, quiescent,
                              rmse]).astype(np.float32)
        ep.last_obs = obs
        if self.config.obs_mode == "dict":
            return self.layout.to_dict(obs)
        return obs

    def _info(self, outcome: str | None, touchdown: dict[str, Any], cost: float,
              ignored: bool) -> dict[str, Any]:
        ep, m = self._ep, self.model
        t = self._time(ep.j)
        uncommanded = bool(ep.touchdown is not None and ep.touchdown.uncommanded
                           and ep.mode == "securing")
        return {
            "outcome": outcome,
            "phase": self.phase,
            "cost": float(cost),
            "touchdown": touchdown,
            "action_ignored": bool(ignored),
            "abort_in_progress": ep.mode == "abort" and outcome is None,
            "uncommanded_contact": uncommanded,
            "aborts": int(ep.aborts),
            "hover_time_left": float(min(max(ep.t_hover + m.hover_budget_s - t, 0.0),
                                         m.hover_budget_s)),
            "time_s": t,
            "elapsed_s": t - ep.t_start,
            "record_index": int(ep.scenario.index),
            "condition": ep.scenario.condition,
        }

    # ------------------------------------------------------------------ state and oracle
    @property
    def phase(self) -> str:
        """The current phase: ``"approach"``, ``"hover"``, ``"descent"`` (an abort in
        progress included) or ``"securing"``."""
        if self._ep is None:
            raise RuntimeError("call reset() first")
        return PHASES[_PHASE_OF_MODE[self._ep.mode]]

    def land_allowed(self) -> bool:
        """Whether a 1 now is a land-now call (in the hover)."""
        return self._ep is not None and not self._ep.done and self._ep.mode == "hover"

    def abort_allowed(self) -> bool:
        """Whether a 1 now is an abort (in the descent, before touchdown, no abort yet)."""
        return self._ep is not None and not self._ep.done and self._ep.mode == "descent"

    def oracle_outcome(self) -> str:
        """The outcome of landing as soon as possible from now, on the true future (evaluation
        only; never part of the observation): a land-now call now (hover), at the first hover
        decision (approach; or the deck's contact with the hovering aircraft before it), or
        the descent, abort or securing in progress."""
        ep = self._ep
        if ep is None:
            raise RuntimeError("call reset() first")
        if ep.done and ep.last_outcome is not None:
            return ep.last_outcome
        sc = ep.scenario
        if ep.mode == "approach":
            k_h = ep.k0 + max(self._n_app, ep.j)
            hc = hover_contact(sc, ep.t_hover, float(sc.grid.time(k_h)), sc.model,
                               self.limits)
            if hc is not None:
                return OUTCOMES[hc[1]]
            return OUTCOMES[int(sc.land_codes[sc.row_index(k_h)])]
        if ep.mode == "hover":
            return OUTCOMES[int(sc.land_codes[sc.row_index(ep.k0 + ep.j)])]
        if ep.mode == "abort" and ep.touchdown is None:
            return "aborted"
        return OUTCOMES[ep.touchdown.code]

    def oracle_abort_outcome(self) -> str:
        """The outcome of an abort called now, on the true future (evaluation only):
        ``"aborted"`` when it gets back to the hover, else its contact's class; where no abort
        can be called now, :meth:`oracle_outcome`."""
        if self._ep is None:
            raise RuntimeError("call reset() first")
        if not self.abort_allowed():
            return self.oracle_outcome()
        ep = self._ep
        res = abort_outcome(ep.scenario, ep.t_call, self._time(ep.j), ep.scenario.model,
                            self.limits)
        if res is None:
            return self.oracle_outcome()
        return "aborted" if res[1] == NO_CONTACT else OUTCOMES[res[1]]

    def land_now_outcomes(self, record: int) -> tuple[np.ndarray, np.ndarray]:
        """``(call_times_s, outcome_codes)`` of a land-now call at every decision time of a
        record whose descent fits in it (indices into :data:`deck_env.rotorcraft.OUTCOMES`;
        for calibration statistics)."""
        s = self.scenario(record)
        ok = s.land_codes != NO_CONTACT
        return s.grid.time(s.grid.ks)[ok], s.land_codes[ok].copy()

    def snapshot(self) -> RotorcraftSnapshot:
        """The current state of the episode, read-only (for rendering and inspection)."""
        ep = self._ep
        if ep is None:
            raise RuntimeError("call reset() first")
        t = self._time(ep.j)
        return RotorcraftSnapshot(
            scenario=ep.scenario, time_s=t, phase=self.phase, height=self._height(t),
            observation=self.layout.decode(ep.last_obs), predictor=self.predictor_name,
            lead_times_s=self.layout.lead_times_s, last_outcome=ep.last_outcome,
            aborts=ep.aborts, model=ep.scenario.model,
        )



_UNSAFE = frozenset(OUTCOMES[c] for c in UNSAFE_CODES)

make_deck_landing_rotorcraft.metadata = {  # type: ignore[attr-defined]
    "render_modes": [*DeckLandingRotorcraftEnv.metadata["render_modes"], "human"],
    "render_fps": DeckLandingRotorcraftEnv.metadata["render_fps"],
}
