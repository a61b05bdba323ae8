"""DeckLanding-v0: decide, with a deck-motion forecast in the loop, whether to land or wave off."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from gymnasium import spaces

from deck_env.approach import Aircraft
from deck_env.config import DeckLandingConfig
from deck_env.flight import (
    ApproachFlight,
    WaveOffResult,
    fly_approach,
    fly_every_approach,
    wave_off,
)
from deck_env.forecasts import DeckErrorModel, ForecastSpec, RiskSpec
from deck_env.observation import ObservationLayout, build_layout
from deck_env.observer import ApproachView, LiveObserver, TableObserver
from deck_env.rendering import EpisodeSnapshot, Renderer
from deck_env.replay import ReplayEnv
from deck_env.scenario import DeckScenarioBuilder, Scenario
from deck_env.touchdown import (
    BOLTER,
    OUTCOMES,
    TOUCH_AND_GO,
    TRAP,
    UNSAFE_CODES,
    WAVE_OFF,
)

_EPS = 1e-9


def check_action(action: Any) -> int:
    """The agent's action as 0 or 1: a Python ``int`` (not ``bool``), a numpy integer, or a 0-d
    or shape-``(1,)`` integer array (what SB3's ``model.predict`` returns); anything else
    (floats, strings, bools, other shapes or values) is a ``ValueError``."""
    if action.__class__ is int and (action == 0 or action == 1):  # the common case first
        return action
    a = action
    if isinstance(a, np.ndarray) and a.shape in ((), (1,)) and a.dtype.kind in "iu":
        a = a.reshape(()).item()
    elif isinstance(a, np.integer):
        a = int(a)
    if isinstance(a, bool) or not isinstance(a, int) or a not in (0, 1):
        raise ValueError(
            f"action must be 0 (continue) or 1 (wave off) as an int, a numpy integer or a 0-d "
            f"or shape-(1,) integer array, got {action!r} ({type(action).__name__})"
        )
    return a


def approach_rng(stream: int, number: int) -> np.random.Generator:
    """The generator of approach ``number`` (1-based) of an episode whose stream is ``stream``
    (drawn once from the env's ``np_random`` at ``reset``): the approach's aircraft dispersion
    and the pattern time before it come from it alone, so approach ``number`` of a seed meets
    the same deck window with the same tracking error whatever was decided before (common
    random numbers across agents). It is ``np.random.default_rng([stream, number])``, its seed
    sequence given the 32-bit words numpy makes of that list (:func:`_seed_words`), which
    skips numpy's slower conversion of Python integers (the same stream, bit for bit)."""
    words = _seed_words(int(stream), int(number))
    if words is None:
        return np.random.default_rng([int(stream), int(number)])
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(words)))


def _seed_words(*values: int) -> np.ndarray | None:
    """The ``uint32`` entropy numpy's ``SeedSequence`` assembles from a list of non-negative
    integers (each little-endian 32-bit words, ``[0]`` for 0); ``None`` for a negative one
    (numpy's own error then)."""
    words = []
    for v in values:
        if v < 0:
            return None
        if v == 0:
            words.append(0)
        while v > 0:
            words.append(v & 0xFFFFFFFF)
            v >>= 32
    return np.array(words, dtype=np.uint32)


def next_approach_start(k_start: int, groove_steps: int, pattern_steps: int, first_start: int,
                        last_start: int) -> tuple[int, bool]:
    """``(k_next, wrapped)``: the grid index of the next approach's start, a pattern after the
    previous approach's *nominal touchdown* (``k_start + groove_steps + pattern_steps``),
    taken cyclically over the record's approach starts ``first_start ... last_start`` when it
    would run past them (``wrapped`` True): an episode never ends for lack of record."""
    k = int(k_start) + int(groove_steps) + int(pattern_steps)
    if k <= last_start:
        return k, False
    span = int(last_start) - int(first_start) + 1
    return int(first_start) + (k - int(first_start)) % span, True


def make_deck_landing(render_mode: str | None = None, **kwargs: Any) -> DeckLandingEnv:
    """The registered entry point of ``DeckLanding-v0``: :class:`DeckLandingEnv`.

    Its ``metadata`` lists ``"human"`` so that ``gymnasium.make(..., render_mode="human")``
    passes the mode on (instead of wrapping ``HumanRendering`` around ``rgb_array``, which
    fails without pygame) and the env refuses it with a clear message.
    """
    return DeckLandingEnv(render_mode=render_mode, **kwargs)


@dataclasses.dataclass
class _Approach:
    """Where the current episode is: the record, the approach's start on its decision grid and
    its flight, the episode's stream of approach draws, the decision step within the approach,
    a wave-off in progress, and the episode's counters."""

    scenario: Scenario
    k_start: int
    flight: ApproachFlight
    view: ApproachView
    #: the episode's stream of approach draws (:func:`approach_rng`)
    stream: int = 0
    j: int = 0
    number: int = 1  # 1-based index of the current approach
    used: int = 0  # approaches ended (wave-offs, bolters)
    #: decision steps from the episode's start to the current approach's start (unwrapped)
    k_elapsed: int = 0
    done: bool = False
    wave_off: WaveOffResult | None = None  # a wave-off in progress that meets the deck
    last_outcome: str | None = None
    last_obs: np.ndarray | None = None


class DeckLandingEnv(ReplayEnv):
    """
    ## Description

    One recovery of a fixed-wing aircraft onto a moving ship deck. The env replays a six-DOF
    ship-motion record (by default the synthesised SCONE-like set of the carrier-size `cvn`
    hull in its long-period seas, `deck_env.motion.scone_like_set`, on the carrier geometry;
    `hull="ddg51"`, the seed paper's proxy, is a labelled stress test; `hull` and `geometry`
    choose) and flies the aircraft down a 3.5 deg glideslope fixed in the ship's *mean* frame, with
    its own seeded glidepath-tracking error (order 0.5 m): the hook aims at the target point, 70 m
    past the ramp between the 2nd and 3rd of four wires, and does not track the deck's motion.
    Touchdown is the first time the hook meets the moving deck after passing the ramp
    (`deck_env.touchdown`, solved on the record's samples): a hook below the ramp when passing it is
    a ramp strike, one less than 10 ft (3.05 m) above it a `low_ramp_clearance` (unsafe: the LSO
    minimum); a touchdown past the ramp engages the next wire ahead (a short one is a 1-wire trap);
    past the last wire, or no contact, is a bolter; limits exceeded at contact are unsafe. Every
    `decision_dt` seconds the agent sees the current deck state, the aircraft's current deviation,
    and a forecast by the predictor in the loop (which has seen only the past), and decides to
    continue or to wave off.

    Truth and measurement: the record is the ship's *true* motion, which the aircraft meets (the
    touchdown, every outcome and reward, the realised ramp clearance, the oracle). What the agent
    and the predictor see is the motion as the ship's motion reference unit (MRU) *measures* it
    (`deck_env.motion.sensor`, `sensor_noise="mru"` by default): the truth plus a per-record
    bias and coloured Gauss-Markov noise of the order of the facts' vendor figures, 0.02 deg in
    roll and pitch and 5 cm or 5 % in heave (*assumed*, configurable). The observation's deck
    state "now" (`deck_z` ... `deck_pitch`), every forecast field and `fit_rmse` come from the
    measured record; the predictors fit and update on it in both forecast modes (and the
    shrinkage weights and interval calibration are fitted on measured train / validation
    records). `sensor_noise=0` turns the noise off (observations then equal the truth's, bit for
    bit); `sensor_seed` draws another noise realisation. `env.unwrapped.scenario(i).record` is
    the truth and `.measured` the measurement.

    A wave-off is a manoeuvre, not a teleport (`deck_env.approach.WaveOffManoeuvre`): after the
    call the aircraft keeps its path for `wave_off_delay_s` (1 s), then accelerates upward at
    `wave_off_accel` (2 m/s^2) up to `wave_off_max_climb` (5 m/s), losing about `w0 tau + w0^2 / (2
    a)` = 6 m below its path first. The same solver runs it against the true deck: a late call in a
    rising deck still meets the ramp or the deck. It clears only with `wave_off_margin_m` (1 m,
    assumed) above the ramp, the deck and the wires; a wave-off whose hook meets the deck, or comes
    closer, is a `touch_and_go` (costed as a bolter, never a trap), or unsafe where its pass or
    contact breaks a limit. The physics, not a cut-off, decides which forecast horizon pays.

    ## Action Space

    `Discrete(2)`:

    - 0: continue the approach
    - 1: wave off, accepted while the hook has not reached the ramp (time-to-go above 1.3 s
      with the carrier geometry; `wave_off_cutoff_s` may set an earlier command limit) and no
      wave-off is in progress; otherwise the action is ignored and `info["wave_off_ignored"]` is
      True. A wave-off that clears the ramp and the deck ends the approach at once
      (`"wave_off"`); one that meets them flies on (`info["wave_off_in_progress"]`, actions
      ignored) to the step of the contact, whose class ends the approach
      (`info["wave_off_touched_deck"]`). `env.unwrapped.action_masks()` says which actions
      have an effect now (`[True, wave_off_allowed()]`, sb3-contrib's `MaskablePPO` convention).

    An action is a Python `int` (not `bool`), a numpy integer, or a 0-d or shape-`(1,)` integer
    array (what SB3's `model.predict` returns); floats, strings, bools and other values raise a
    `ValueError` (`deck_env.env.check_action`).

    ## Observation Space

    A flat `Box(float32)` of shape `(29,)` with the default 10 lead times (or, with
    `obs_mode="dict"`, a `Dict` with one 1-D `Box` per field name, in this order, so
    `gymnasium.wrappers.FlattenObservation` gives the flat vector). Each element is the physical
    value clipped to its range and divided by its scale, so typical values are of order one;
    `env.unwrapped.layout.decode(obs)` gives physical units back.

    | Index | Name | Unit | Scale | Clip range | Description |
    |---|---|---|---|---|---|
    | 0 | `time_to_go` | s | 10 | [-3, 18] | time to the nominal touchdown |
    | 1 | `approaches_used` | count | 1 | [0, 5] | approaches ended (wave-offs, bolters) |
    | 2 | `deck_z` | m | 1 | [-20, 20] | deck height at the target point, now |
    | 3 | `deck_vz` | m/s | 1 | [-20, 20] | deck vertical velocity (+ up), now |
    | 4 | `deck_roll` | deg | 2 | [-45, 45] | deck roll, now |
    | 5 | `deck_pitch` | deg | 1 | [-20, 20] | deck pitch (+ bow down), now |
    | 6 | `glidepath_dev` | m | 1 | [-20, 20] | aircraft above its glideslope, now |
    | 7 | `glidepath_dev_rate` | m/s | 1 | [-20, 20] | rate of that deviation (+ up) |
    | 8 | `fc_td_z` | m | 1 | [-20, 20] | forecast deck height at the nominal touchdown |
    | 9 | `fc_td_vz` | m/s | 1 | [-20, 20] | forecast deck vertical velocity at it |
    | 10 | `fc_td_roll` | deg | 2 | [-45, 45] | forecast roll at it |
    | 11 | `fc_td_pitch` | deg | 1 | [-20, 20] | forecast pitch at it |
    | 12-21 | `fc_z_lead` | m | 1 | [-20, 20] | forecast deck z at `layout.lead_times_s` ahead |
    | 22 | `pred_sink_rate` | m/s | 4 | [-20, 30] | predicted sink rate at touchdown (+ closing) |
    | 23 | `pred_touchdown_x` | m | 20 | [-972.3, 108] | predicted touchdown x from target (+ fwd) |
    | 24 | `pred_ramp_clearance` | m | 2 | [-20, 20] | predicted hook-to-ramp clearance |
    | 25 | `pred_roll` | deg | 2 | [-45, 45] | predicted deck roll at touchdown |
    | 26 | `pred_pitch` | deg | 1 | [-20, 20] | predicted deck pitch at touchdown |
    | 27 | `pred_wave_off_clearance` | m | 5 | [-20, 20] | wave-off now: least hook clearance |
    | 28 | `fit_rmse` | m | 0.005 | [0, 20] | predictor's fit RMSE of the deck height |

    The table is `env.unwrapped.layout.markdown_table()` for the defaults (a test keeps the two
    equal); the clip ranges of `time_to_go` and `pred_touchdown_x` follow `groove_time_s`,
    `touchdown_search_s` and the closure speed, the size of `fc_z_lead` follows `lead_times_s`.

    With `forecast_intervals=True` (off by default) four fields follow, shape `(42,)` with the
    default lead times (`forecast_interval_coverage` sets the coverage, 90 % by default):

    | Index | Name | Unit | Scale | Clip range | Description |
    |---|---|---|---|---|---|
    | 29-38 | `fc_z_lead_halfwidth` | m | 1 | [0, 20] | 90 % interval half-width of `fc_z_lead` |
    | 39 | `fc_td_z_halfwidth` | m | 1 | [0, 20] | half-width of that interval of `fc_td_z` |
    | 40 | `p_unsafe` | 1 | 1 | [0, 1] | P(landing now is unsafe) |
    | 41 | `p_wave_off_contact` | 1 | 1 | [0, 1] | P(a wave-off now meets the deck); 1: none |

    The forecast's error is calibrated by split conformal prediction
    (`predictor.conformal.calibration_from_residuals`) on the residuals of the env's own
    deck-height forecast on the *validation* records of the same condition (never the train
    split of the shrinkage weights, nor the test split), scaled by the deck height's standard
    deviation over the predictor's window; `env.unwrapped.forecast_calibration(condition)` returns
    it (cached as JSON beside the forecast tables; its fingerprint is part of their key). The
    half-widths are of the symmetric split-conformal interval (it always contains the forecast).
    `p_unsafe` runs that error, as one offset of the deck height over the touchdown solve, through
    the touchdown model on the nominal glideslope with the hook at its current `glidepath_dev`
    (assumed to persist; its rate is not included): ramp strike, hard landing or attitude exceeded
    (and, with the default limits, a pass under 10 ft). `p_wave_off_contact` is the probability that
    a wave-off called now meets the ramp or the deck, 1 where none can be called
    (`deck_env.forecasts.uncertainty`). With `predictor="oracle"` the intervals have zero width and
    the probabilities are 0 or 1;
    `predictor="none"` is refused (no forecast), and so are records without a validation split.

    The `pred_*` fields are the touchdown model run on the forecast deck for the *nominal*
    glideslope: the aircraft's own deviation is observed now (`glidepath_dev`, `_rate`, as an LSO
    sees it), not forecast. `pred_wave_off_clearance` is the least clearance of the hook over the
    ramp and the deck if a wave-off were called now (<= 0: the forecast says it meets them; 0 once
    no wave-off can be called). With `predictor="none"` the `fc_*`, `pred_*` and `fit_rmse` slots
    are 0. Once the aircraft has passed the ramp, `pred_ramp_clearance` is the approach's realised
    clearance (it is in the past). After the nominal touchdown time (deck low, still flying)
    `fc_td_*` is the forecast at lead 0.

    ## Rewards

    Per approach outcome (`info["outcome"]`): trap +1; wave-off -0.05; bolter and `touch_and_go`
    -0.1; unsafe (`hard_landing`, `ramp_strike`, `low_ramp_clearance`, `attitude_exceeded`) -10; and
    -1 more when the approach budget is exhausted without a trap. A wave-off is never a trap: one
    that meets the deck safely is a `touch_and_go`. 0 on steps where nothing ends. `info["cost"]` is
    1.0 on an unsafe outcome (for constrained RL), else 0.0.

    ## Starting State

    A record drawn uniformly from the env's records and an approach start drawn uniformly from
    the record's decision grid (from `np_random`), with the env's history (`history_s`) before it
    and room for the approach after it; the aircraft is at the start of the groove, 18 s before
    the nominal touchdown, with a glidepath-tracking error drawn from its stationary
    distribution. `reset(options={"record": i, "start_time": t})` fixes record and start.

    Common random numbers: `reset` also draws the episode's stream (one integer from
    `np_random`); approach `n` of the episode takes its pattern time and its aircraft
    dispersion from the generator of `(stream, n)` alone (`deck_env.env.approach_rng`), and it
    starts a pattern time (`pattern_time_s`, 60-90 s) after the previous approach's *nominal
    touchdown* (`deck_env.env.next_approach_start`), not after the step the previous approach
    ended at. So approach `n` of a seed meets the same deck window with the same tracking error
    whatever an agent decided before: two agents on the same seeds are paired approach by
    approach. (*Assumed*: the time round the pattern does not depend on when the wave-off was
    called; an earlier call flies a longer downwind leg. The 18 s groove is shorter than the
    pattern's spread.)

    ## Episode End

    1. Termination: a trap, an unsafe outcome, or the approach budget (5) spent on wave-offs,
       bolters and touch-and-goes.
    2. Truncation: never. When the next approach would start past the record's last approach
       start, the starts are taken cyclically (the approach starts that many steps after the
       record's first start: another stretch of the same sea, with its own history before it),
       so no episode ends for lack of record and no outcome goes uncounted. `info["elapsed_s"]`
       counts the time flown, not the record time.

    ## Arguments

    Every field of `deck_env.DeckLandingConfig` is a `gymnasium.make` keyword; its docstring
    gives every default and its source. The main ones:

    | Parameter | Default | Description |
    |---|---|---|
    | `records` | `None` | `MotionRecord`s/paths, or `{split: [...]}`; `None`: SCONE-like set |
    | `split`, `conditions` | `"train"`, `("moderate",)` | split (`deck_env.records.SPLITS`), seas |
    | `hull` | `"cvn"` | hull of the synthesised records (`"ddg51"`: the stress test) |
    | `sea` | `"short-crested"` | sea model of the synthesised records (or `"long-crested"`) |
    | `sensor_noise` | `"mru"` | MRU error of what is seen (`"none"`/0: off; a mapping) |
    | `sensor_seed` | 0 | seed of the sensor noise (mixed with each record's content) |
    | `geometry` | `"carrier"` | landing deck preset (`"carrier"`, `"ddg51"`) |
    | `predictor` | `"sine"` | `sine`, `sine-long`, `sine-paper`, `ar`, `mean`, `persistence`, |
    |  |  | `oracle`, `none`, or a predictor object |
    | `predictor_window_s` | 50 | the window of predictors without their own (the paper's) |
    | `history_s` | `None` | record time before the first decision (built-ins' longest) |
    | `forecast_channels` | `"dof"` | `dof` (heave, roll, pitch) or `deck_point` |
    | `forecast_mode` | `"cached"` | `cached` (precomputed, on-disk cache) or `live` |
    | `forecast_update_s` | `None` | predictor update interval (`None`: every decision step) |
    | `cache_dir`, `use_cache` | `None`, `True` | `$DECK_LANDING_CACHE` or `~/.cache/deck-landing` |
    | `forecast_intervals` | `False` | add the calibrated interval and risk fields (above) |
    | `forecast_interval_coverage` | 0.9 | coverage of the observed half-widths |
    | `decision_dt` | 0.5 s | time between decisions |
    | `groove_time_s` | 18 s | groove start to nominal touchdown |
    | `wave_off_cutoff_s` | `None` | a command limit on wave-off calls (`None`: the ramp) |
    | `wave_off_delay_s`, `wave_off_accel` | 1 s, 2 m/s^2 | wave-off manoeuvre (assumed) |
    | `wave_off_max_climb`, `wave_off_margin_m` | 5 m/s, 1 m | climb cap, clearing margin |
    | `glidepath_sd_m`, `glidepath_period_s` | 0.5 m, 4 s | aircraft dispersion (assumed) |
    | `pattern_time_s` | (60, 90) s | round the pattern, drawn from `np_random` (or fixed) |
    | `approach_budget` | 5 | approaches per episode (fuel) |
    | `glideslope_deg`, `approach_speed_kn`, `wind_over_deck_kn` | 3.5, 130, 25 | approach |
    | `max_sink_rate`, `max_roll`, `max_pitch` | 7.3 m/s, 10 deg, 10 deg | landing limits |
    | `min_ramp_clearance`, `zone_x_min`, `zone_x_max` | 3.05 m, wires 1 and 4 | ramp, wires |
    | `reward_trap`, `reward_wave_off`, `reward_bolter` | 1, -0.05, -0.1 | rewards |
    | `reward_unsafe`, `reward_budget_exhausted` | -10, -1 | |
    | `obs_mode` | `"flat"` | `flat` (`Box`) or `dict` (`Dict`) |
    | `render_mode` | `None` | `rgb_array` or `ansi`; `human` is refused with a `ValueError` |

    `env.unwrapped.prepare()` builds every record's scenario (truth, touchdown tables and forecast
    tables, from the disk cache when warm) at once; otherwise a record's scenario is built on its
    first use (precompute times: docs/benchmarks/env.md). `env.unwrapped.scenario(i)` returns the
    read-only `deck_env.scenario.Scenario` of record `i` and `env.unwrapped.snapshot()` the current
    episode state (what the renderer draws): benchmarks and tests use these, not env internals.
    `forecast_mode="live"` forecasts step by step instead, with the same arithmetic; it needs a
    predictor (`"oracle"` and `"none"` have no real-time computation: a `ValueError` says so).

    Every setting's type is checked (`deck_env.config.SETTING_TYPES`; numbers must be finite),
    an unknown keyword names the closest valid setting, and settings whose tables would need
    more than `deck_env.grid.MAX_MEMORY_BYTES` (4 GiB; e.g. `decision_dt=1e-3`) are
    refused at construction with the estimate in the message. `render_mode="human"` is refused
    (no window; Gymnasium would otherwise wrap `rgb_array` in `HumanRendering`, which needs
    pygame): render `rgb_array` frames instead (`deck-landing play` writes a GIF).

    ```python
    >>> import deck_env, gymnasium as gym
    >>> env = gym.make("DeckLanding-v0", predictor="sine", split="test")
    >>> obs, info = env.reset(seed=0)
    >>> env.unwrapped.layout.decode(obs)["pred_sink_rate"]  # doctest: +SKIP
    ```

    `info` after every step: `outcome` (str, or None while flying), `approach` (1-based index of
    the approach that ended at this step, else of the current one), `approaches_used`, `cost`,
    `touchdown` (dict with sink_rate, touchdown_x, ramp_clearance, roll, pitch, time_s, contact;
    an empty dict when no touchdown happened at this step -- not None, because Gymnasium's vector
    envs cannot merge None with a dict across sub-envs), `wave_off_ignored`,
    `wave_off_in_progress`, `wave_off_touched_deck`, and for the state shown in the observation
    `time_s` (record time), `elapsed_s` (since the episode start) and `time_to_go`; also
    `record_index` and `condition`. Evaluation only (the true future of deck and aircraft, never
    part of the observation): `env.unwrapped.oracle_outcome()` is the outcome the current
    approach will have if the aircraft continues, `oracle_wave_off_outcome()` that of a wave-off
    called now.

    ## Vectorized environment

    `gymnasium.make_vec("deck_env:DeckLanding-v0", num_envs=n, vectorization_mode="sync" or
    "async", **kwargs)` and SB3's `make_vec_env("deck_env:DeckLanding-v0", ...)` with
    `DummyVecEnv` or `SubprocVecEnv` (`start_method` "spawn" or "forkserver") work; the
    `"deck_env:"` prefix makes fresh worker processes import (and so register) the env. With a
    warm disk cache every worker loads the forecast tables instead of recomputing them.

    ## Version History

    * v0: initial version; before its first release the wave-off became a manoeuvre, the
      geometry the carrier's (DDG-51 motion as a proxy), short touchdowns 1-wire traps, and the
      aircraft got its own dispersion (observation fields `glidepath_dev`, `glidepath_dev_rate`,
      `pred_wave_off_clearance`).
      `forecast_intervals=True` (optional fields `fc_z_lead_halfwidth`, `fc_td_z_halfwidth`,
      `p_unsafe`, `p_wave_off_contact`; the default observation is unchanged).
      Truth and measured motion (issue 19): the observation and the forecasts now come from the
      MRU-measured record (`sensor_noise="mru"` by default; `sensor_noise=0` gives the earlier
      noise-free observations exactly); the synthesised set's sea is `sea="short-crested"` by
      default (`"long-crested"`: the earlier synthesis).
    """

    ENV_ID = "DeckLanding-v0"
    kind = "fixed-wing"
    renderer_class = Renderer

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        cfg: DeckLandingConfig = self._init_config(DeckLandingConfig, render_mode, kwargs)
        self.approach = cfg.approach_model()
        self.geometry = cfg.landing_geometry()
        self.limits = cfg.limits(self.geometry)
        self.rewards = cfg.rewards()
        self.manoeuvre = cfg.wave_off_manoeuvre()
        self.dispersion = cfg.dispersion()
        self.aircraft = Aircraft(self.approach, self.geometry.ramp_dx, self.limits,
                                 self.manoeuvre, self.dispersion, cfg.touchdown_search_s)
        #: time-to-go [s] at which the hook crosses the ramp (no wave-off after it)
        self.ramp_time_to_go = -self.geometry.ramp_dx / self.approach.closure_speed
        speed = self.approach.closure_speed
        if speed * cfg.touchdown_search_s <= self.geometry.zone_x_max:
            raise ValueError(
                f"touchdown_search_s={cfg.touchdown_search_s} s ends "
                f"{speed * cfg.touchdown_search_s:.1f} m past the target, inside the landing zone "
                f"(zone_x_max={self.geometry.zone_x_max} m); increase it"
            )
        self._init_records()
        spec = ForecastSpec(
            window_s=float(cfg.predictor_window_s),
            channels=cfg.forecast_channels,
            forecast_dt=float(cfg.forecast_dt),
            lead_times_s=tuple(cfg.lead_times_s),
            decision_dt=float(cfg.decision_dt),
            groove_time_s=float(cfg.groove_time_s),
            late_s=float(cfg.touchdown_search_s),
            approach=self.approach,
            geometry=self.geometry,
            update_every=cfg.update_every(),
            history_s=cfg.env_history_s(min(r.duration for r in self.records)),
            manoeuvre=self.manoeuvre,
            risk=(RiskSpec.from_limits(self.limits, self.manoeuvre) if cfg.forecast_intervals
                  else None),
        )
        self._ttg = spec.ttg
        self._ttg_floats: list[float] = self._ttg.tolist()  # the same values, for the infos
        self.layout: ObservationLayout = build_layout(
            groove_time_s=cfg.groove_time_s,
            late_s=cfg.touchdown_search_s,
            approach_budget=cfg.approach_budget,
            lead_times_s=cfg.lead_times_s,
            closure_speed=speed,
            intervals=cfg.forecast_intervals,
            coverage=cfg.forecast_interval_coverage,
        )
        self.action_space = spaces.Discrete(2)
        self.observation_space = (
            self.layout.box() if cfg.obs_mode == "flat" else self.layout.dict_space()
        )
        self._init_grids(spec, DeckScenarioBuilder, limits=self.limits, layout=self.layout)
        if self._live:  # the config checks the source runs live
            self._observer: TableObserver = LiveObserver(self.layout, self.forecast_spec,
                                                         self.forecast_source)
        else:
            self._observer = TableObserver(self.layout, self.forecast_spec,
                                           intervals=cfg.forecast_intervals)
        self._ep: _Approach | None = None
        self._renderer: Renderer | None = None

    # ------------------------------------------------------------------ intervals
    @property
    def plain_spec(self) -> ForecastSpec:
        """The forecast spec without the risk arrays (the calibration's tables)."""
        return self._builder.plain_spec

    def forecast_calibration(self, condition: str | None = None) -> Any:
        """The split-conformal calibration of the env's deck-height forecast on the validation
        records of ``condition`` (default: the first replayed record's), a
        :class:`predictor.conformal.ConformalCalibration`; ``None`` for the oracle (exact).
        ``ValueError`` without ``forecast_intervals=True``."""
        return self.error_model(condition).calibration

    def error_model(self, condition: str | None = None) -> DeckErrorModel:
        """The error model behind the interval and risk fields for records of ``condition``
        (default: the first replayed record's; :meth:`deck_env.scenario.DeckScenarioBuilder.
        error_model`); ``ValueError`` without ``forecast_intervals=True``."""
        if not self.config.forecast_intervals:
            raise ValueError("the env has no forecast intervals: make it with "
                             "forecast_intervals=True")
        if condition is None:
            condition = self.records[0].metadata.condition
        return self._builder.error_model(condition)

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        scenario, k_start = self._choose_start(dict(options or {}))
        stream = int(self.np_random.integers(2**63))
        self._observer.start(scenario)
        flight = self._fly(scenario, k_start, approach_rng(stream, 1))
        self._ep = _Approach(scenario, k_start, flight, self._observer.view(flight), stream)
        return self._observe(), self._info(None, {}, 0.0, False)

    def _fly(self, scenario: Scenario, k_start: int, rng: np.random.Generator) -> ApproachFlight:
        """The aircraft's path and true touchdown for an approach (dispersion from ``rng``)."""
        return fly_approach(scenario, k_start, self.aircraft, rng)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        ep = self._ep
        if ep is None or ep.done:
            raise RuntimeError("step() called after the episode ended; call reset()")
        call, ignored = self._decide(action)
        if call:
            code = self._call_wave_off()
        else:
            code = self._fly_one_step()
        if code < 0:
            return self._observe(), 0.0, False, False, self._info(None, {}, 0.0, ignored)
        return self._end_approach(code, ignored)

    def _decide(self, action: Any) -> tuple[bool, bool]:
        """``(call a wave-off now, action ignored)`` for the agent's action."""
        a = check_action(action)
        if a == 0:
            return False, False
        if self._ep.wave_off is None and self.wave_off_allowed():
            return True, False
        return False, True

    def wave_off_allowed(self) -> bool:
        """Whether a wave-off called now is accepted: the hook has not reached the ramp (and
        ``wave_off_cutoff_s``, when set, has not passed); not during a wave-off."""
        ep = self._ep
        if ep is None or ep.wave_off is not None:
            return False
        ttg = self._ttg[ep.j]
        cutoff = self.config.wave_off_cutoff_s
        return ttg > self.ramp_time_to_go + _EPS and (cutoff is None or ttg >= cutoff - _EPS)

    def action_masks(self) -> np.ndarray:
        """Which actions have an effect now, as ``[continue, wave off]`` booleans: continue
        always; a wave-off exactly when :meth:`wave_off_allowed` (otherwise the env ignores it
        and reports ``info["wave_off_ignored"]``). The method name is sb3-contrib's convention
        for ``MaskablePPO`` (``sb3_contrib.common.maskable.utils.get_action_masks``)."""
        return np.array([True, self.wave_off_allowed()], dtype=bool)

    def _wave_off_now(self) -> WaveOffResult:
        """What a wave-off called at the current decision step ends in (the true future)."""
        ep = self._ep
        return wave_off(ep.flight, -float(self._ttg[ep.j]), self.aircraft)

    def _call_wave_off(self) -> int:
        """Start a wave-off: ``WAVE_OFF`` if it clears the ramp and the deck, else -1 (it flies
        on until it meets them: :meth:`_fly_one_step` reports that at its step)."""
        res = self._wave_off_now()
        if res.code == WAVE_OFF:
            return WAVE_OFF
        self._ep.wave_off = res
        return self._fly_one_step()

    def _fly_one_step(self) -> int:
        """Advance one decision step; the outcome code if the hook met the ramp or the deck (or
        flew past the wires) by then, on the approach's path or in a wave-off in progress;
        else -1."""
        ep = self._ep
        ep.j += 1
        d_now = -self._ttg[ep.j] + _EPS
        if ep.wave_off is not None:
            return ep.wave_off.code if ep.wave_off.d_resolved <= d_now else -1
        if ep.flight.touchdown.d[0] <= d_now:  # touchdown by the new step time
            return ep.flight.code
        return -1

    def _end_approach(self, code: int, ignored: bool
                      ) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Reward, termination and the next approach (after the pattern) for an outcome."""
        ep = self._ep
        ended = ep.number
        rw = self.rewards
        touched = ep.wave_off is not None and ep.wave_off.touched
        touchdown: dict[str, Any] = {}
        if code != WAVE_OFF:
            td = ep.flight.touchdown if ep.wave_off is None else ep.wave_off.touchdown
            touchdown = td.as_dict(0, ep.flight.t_nominal)
        terminated = False
        cost = 0.0
        if code == TRAP:
            reward, terminated = rw.trap, True
        elif code in UNSAFE_CODES:
            reward, terminated, cost = rw.unsafe, True, 1.0
        else:
            assert code in (WAVE_OFF, BOLTER, TOUCH_AND_GO)
            reward = rw.wave_off if code == WAVE_OFF else rw.bolter
            ep.used += 1
            if ep.used >= self.config.approach_budget:
                reward += rw.budget_exhausted
                terminated = True
            else:
                self._next_approach()
        ep.last_outcome = OUTCOMES[code]
        ep.done = terminated
        obs = self._observe()
        info = self._info(ep.last_outcome, touchdown, cost, ignored, approach=ended,
                          touched=touched)
        return obs, float(reward), bool(terminated), False, info

    def _next_approach(self) -> None:
        """Fly the pattern and start the next approach: a pattern time after the current
        approach's nominal touchdown, on the record's approach starts taken cyclically
        (:func:`next_approach_start`), with the pattern time and the dispersion drawn from the
        new approach's own generator (:func:`approach_rng`)."""
        ep = self._ep
        g = ep.scenario.grid
        rng = approach_rng(ep.stream, ep.number + 1)
        lo, hi = self.config.pattern_range
        p = float(rng.uniform(lo, hi)) if hi > lo else lo
        groove = int(round(self.config.groove_time_s / g.dt))
        pattern = max(1, int(round(p / g.dt)))
        k_next, _ = next_approach_start(ep.k_start, groove, pattern, g.first_start, g.last_start)
        ep.flight = self._fly(ep.scenario, k_next, rng)
        ep.view = self._observer.view(ep.flight)
        ep.k_elapsed += groove + pattern
        ep.k_start, ep.j, ep.wave_off = k_next, 0, None
        ep.number += 1

    def _observe(self) -> np.ndarray | dict[str, np.ndarray]:
        ep = self._ep
        obs = self._observer.observe(ep.scenario, ep.k_start, ep.j, ep.used, ep.view)
        ep.last_obs = obs
        if self.config.obs_mode == "dict":
            return self.layout.to_dict(obs)
        return obs

    def _info(
        self, outcome: str | None, touchdown: dict[str, Any], cost: float,
        ignored: bool, approach: int | None = None, touched: bool = False,
    ) -> dict[str, Any]:
        ep = self._ep
        t = float(ep.scenario.grid.time(ep.k_start + ep.j))
        elapsed = (ep.k_elapsed + ep.j) * float(ep.scenario.grid.dt)
        return {
            "outcome": outcome,
            "approach": int(ep.number if approach is None else approach),
            "approaches_used": int(ep.used),
            "cost": float(cost),
            "touchdown": touchdown,
            "wave_off_ignored": bool(ignored),
            "wave_off_in_progress": ep.wave_off is not None and outcome is None,
            "wave_off_touched_deck": bool(touched),
            "time_s": t,
            "elapsed_s": elapsed,
            "time_to_go": self._ttg_floats[ep.j],
            "record_index": int(ep.scenario.index),
            "condition": ep.scenario.condition,
        }

    # ------------------------------------------------------------------ evaluation
    def oracle_outcome(self) -> str:
        """Outcome of the current approach if the aircraft continues from now (evaluation only;
        never part of the observation): its touchdown, or the wave-off in progress."""
        ep = self._ep
        if ep is None:
            raise RuntimeError("call reset() first")
        if ep.wave_off is not None:
            return OUTCOMES[ep.wave_off.code]
        return OUTCOMES[ep.flight.code]

    def oracle_wave_off_outcome(self) -> str:
        """Outcome of a wave-off called now, on the true future of deck and aircraft
        (evaluation only): ``"wave_off"`` when it clears, else the contact's class; the
        outcome of continuing where no wave-off can be called now."""
        if self._ep is None:
            raise RuntimeError("call reset() first")
        if not self.wave_off_allowed():
            return self.oracle_outcome()
        return OUTCOMES[self._wave_off_now().code]

    def approach_outcomes(self, record: int, seed: int | None = 0
                          ) -> tuple[np.ndarray, np.ndarray]:
        """``(start_times_s, outcome_codes)`` of every possible approach start of a record if
        flown to touchdown (for calibration statistics), each with its own aircraft dispersion
        drawn from ``seed`` (``None``: the nominal glideslope, no dispersion)."""
        s = self.scenario(record)
        codes = fly_every_approach(s, self.aircraft,
                                   None if seed is None else np.random.default_rng(seed))
        return s.grid.time(s.grid.starts), codes

    def snapshot(self) -> EpisodeSnapshot:
        """The current state of the episode, read-only (for rendering and inspection)."""
        ep = self._ep
        if ep is None:
            raise RuntimeError("call reset() first")
        return EpisodeSnapshot(
            scenario=ep.scenario, k_start=ep.k_start, step=ep.j, approach=ep.number,
            approach_budget=self.config.approach_budget, last_outcome=ep.last_outcome,
            observation=self.layout.decode(ep.last_obs), predictor=self.predictor_name,
            approach_model=self.approach, lead_times_s=self.layout.lead_times_s,
        )



# gymnasium.make reads the entry point's metadata: "human" is listed there (not on the env) so
# that it reaches DeckLandingEnv, which refuses it with a clear message.
make_deck_landing.metadata = {  # type: ignore[attr-defined]
    "render_modes": [*DeckLandingEnv.metadata["render_modes"], "human"],
    "render_fps": DeckLandingEnv.metadata["render_fps"],
}
