"""DeckLanding-v0: decide, with a deck-motion forecast in the loop, whether to land or wave off."""

from __future__ import annotations

import dataclasses
import logging
import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from deck_env.config import DeckLandingConfig
from deck_env.forecasts import (
    DecisionGrid,
    ForecastCache,
    ForecastSpec,
    LiveForecaster,
    load_or_compute_tables,
    make_grid,
    make_predictor,
    true_deck,
)
from deck_env.motion.record import MotionRecord
from deck_env.observation import ObservationLayout, build_layout
from deck_env.records import resolve_records
from deck_env.touchdown import (
    BOLTER,
    OUTCOMES,
    TRAP,
    UNSAFE_CODES,
    WAVE_OFF,
    TouchdownBatch,
    solve_on_samples,
)

_EPS = 1e-9
_log = logging.getLogger("deck_env.env")


@dataclasses.dataclass
class _RecordData:
    """Everything an episode on one record looks up."""

    record: MotionRecord
    grid: DecisionGrid
    deck: np.ndarray  # (5, n) true deck at the target point
    start_lo: int  # first/last grid index (absolute k) an approach may start at
    start_hi: int
    truth: TouchdownBatch  # true touchdown of the approach starting at each k in [lo, hi]
    codes: np.ndarray  # its outcome codes
    cur: np.ndarray  # (n_k, 4) scaled current deck state at each grid time
    cur_phys: np.ndarray  # (n_k, 4) the same in physical units
    tables: dict[str, np.ndarray] | None = None  # scaled forecast tables (cached mode)
    phys: dict[str, np.ndarray] | None = None  # physical forecast tables (cached mode)


class DeckLandingEnv(gym.Env):
    """
    ## Description

    One recovery of an aircraft onto a moving ship deck. The env replays a six-DOF ship-motion
    record (by default the synthesised SCONE-like set, `deck_env.motion.scone_like_set`) and flies
    the aircraft down a 3.5 deg glideslope that is fixed in the ship's *mean* frame: the hook
    reaches the touchdown target point at mean deck height exactly at the nominal touchdown time
    and does not track the deck's motion (a simple model, by design). Touchdown is the first time
    the hook meets the moving deck under it after passing the ramp, solved on the record's samples
    (`deck_env.touchdown`). Every `decision_dt` seconds the agent sees the current deck state and
    a forecast of it by the predictor in the loop (which has seen only the past) and decides to
    continue or to wave off.

    ## Action Space

    `Discrete(2)`:

    - 0: continue the approach
    - 1: wave off (only while time-to-go >= `wave_off_cutoff_s` = 1.5 s; later the action is
      ignored and `info["wave_off_ignored"]` is True)

    ## Observation Space

    A flat `Box(float32)` of shape `(26,)` with the default 10 lead times (or, with
    `obs_mode="dict"`, a `Dict` with one 1-D `Box` per field name). Each element is the physical
    value clipped to its range and divided by its scale, so typical values are of order one;
    `env.unwrapped.layout.decode(obs)` gives physical units back.

    | Index | Name | Unit | Scale | Clip range | Description |
    |---|---|---|---|---|---|
    | 0 | `time_to_go` | s | 10 | [-late - 1, groove] | time to the nominal touchdown |
    | 1 | `approaches_used` | count | 1 | [0, budget] | approaches ended (wave-offs, bolters) |
    | 2 | `deck_z` | m | 1 | [-20, 20] | deck height at the target point, now |
    | 3 | `deck_vz` | m/s | 1 | [-20, 20] | deck vertical velocity (+ up), now |
    | 4 | `deck_roll` | deg | 2 | [-45, 45] | deck roll, now |
    | 5 | `deck_pitch` | deg | 1 | [-20, 20] | deck pitch (+ bow down), now |
    | 6-9 | `fc_td_z`, `fc_td_vz`, `fc_td_roll`, `fc_td_pitch` | as 2-5 | | | forecast at the |
    |  |  |  |  |  | nominal touchdown time |
    | 10-19 | `fc_z_lead` | m | 1 | [-20, 20] | forecast deck z at `layout.lead_times_s` |
    |  |  |  |  |  | (1, 2, 3, 4, 5, 6, 8, 10, 12, 15 s ahead) |
    | 20 | `pred_sink_rate` | m/s | 4 | [-20, 30] | touchdown model on the forecast: sink rate |
    | 21 | `pred_touchdown_x` | m | 20 | [-V groove, V late] | ... touchdown x from the target |
    | 22 | `pred_ramp_clearance` | m | 2 | [-20, 20] | ... hook-to-ramp clearance |
    | 23 | `pred_roll` | deg | 2 | [-45, 45] | ... roll at touchdown |
    | 24 | `pred_pitch` | deg | 1 | [-20, 20] | ... pitch at touchdown |
    | 25 | `fit_rmse` | m | 0.005 | [0, 20] | predictor's fit RMSE of the deck height |

    With `predictor="none"` the `fc_*`, `pred_*` and `fit_rmse` slots are 0. Once the aircraft has
    passed the ramp, `pred_ramp_clearance` is the realised clearance (it is in the past). After
    the nominal touchdown time (deck low, still flying) `fc_td_*` is the forecast at lead 0.

    ## Rewards

    Per approach outcome (`info["outcome"]`): trap +1; wave-off -0.05; bolter -0.1; unsafe
    (`hard_landing`, `ramp_strike`, `attitude_exceeded`) -10; and -1 more when the approach
    budget is exhausted without a trap. 0 on steps where nothing ends. `info["cost"]` is 1.0 on
    an unsafe outcome (for constrained RL), else 0.0.

    ## Starting State

    A record drawn uniformly from the env's records and an approach start drawn uniformly from
    the record's decision grid (from `np_random`), with a full predictor window before it and room
    for the approach after it; the aircraft is at the start of the groove, 18 s before the nominal
    touchdown. `reset(options={"record": i, "start_time": t})` fixes either.

    ## Episode End

    1. Termination: a trap, an unsafe outcome, or the approach budget (5) spent on wave-offs and
       bolters.
    2. Truncation: the record runs out before the next approach (after the pattern time, 60-90 s
       after a wave-off or bolter) could be flown.

    ## Arguments

    Every field of `deck_env.DeckLandingConfig` is a `gymnasium.make` keyword; its docstring
    gives every default and its source. The main ones:

    | Parameter | Default | Description |
    |---|---|---|
    | `records` | `None` | `MotionRecord`s or paths; `None`: the SCONE-like set |
    | `split`, `conditions` | `"train"`, `("moderate",)` | realizations 0-2 / 3-4; sea conditions |
    | `hull` | `"ddg51"` | geometry preset (`"cvn"`: carrier) |
    | `predictor` | `"sine"` | `sine`, `sine-paper`, `ar`, `mean`, `persistence`, `oracle`, |
    |  |  | `none`, or a predictor object |
    | `predictor_window_s` | 50 | the predictor's window (the paper's) |
    | `forecast_channels` | `"dof"` | `dof` (heave, roll, pitch) or `deck_point` |
    | `forecast_mode` | `"cached"` | `cached` (precomputed, on-disk cache) or `live` |
    | `forecast_update_s` | `None` | predictor update interval (`None`: every decision step) |
    | `cache_dir`, `use_cache` | `None`, `True` | `$DECK_LANDING_CACHE` or `~/.cache/deck-landing` |
    | `decision_dt` | 0.5 s | time between decisions |
    | `groove_time_s` | 18 s | groove start to nominal touchdown |
    | `wave_off_cutoff_s` | 1.5 s | last time-to-go at which a wave-off is possible |
    | `pattern_time_s` | (60, 90) s | round the pattern, drawn from `np_random` (or fixed) |
    | `approach_budget` | 5 | approaches per episode (fuel) |
    | `glideslope_deg`, `approach_speed_kn`, `wind_over_deck_kn` | 3.5, 130, 25 | approach |
    | `max_sink_rate`, `max_roll`, `max_pitch` | 7.3 m/s, 5 deg, 3 deg | landing limits |
    | `min_ramp_clearance`, `zone_x_min`, `zone_x_max` | 0 m, hull default | ramp and zone |
    | `reward_trap`, `reward_wave_off`, `reward_bolter` | 1, -0.05, -0.1 | rewards |
    | `reward_unsafe`, `reward_budget_exhausted` | -10, -1 | |
    | `obs_mode` | `"flat"` | `flat` (`Box`) or `dict` (`Dict`) |
    | `render_mode` | `None` | `rgb_array` or `ansi` |

    `env.unwrapped.prepare()` builds (or loads) every record's forecast tables at once; otherwise
    a record's tables are built on its first use (precomputing a 30-minute record with the fast
    sine predictor takes about 20 s, once; see docs/benchmarks/env.md).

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
    envs cannot merge None with a dict across sub-envs), `wave_off_ignored`, and for the state
    shown in the observation `time_s` (record time), `elapsed_s` (since the episode start) and
    `time_to_go`; also `record_index` and `condition`. `env.unwrapped.oracle_outcome()`
    (evaluation only) is the outcome the current approach will have if the aircraft continues
    to touchdown.

    ## Vectorized environment

    `gymnasium.make_vec("deck_env:DeckLanding-v0", num_envs=n, vectorization_mode="sync" or
    "async", **kwargs)` and SB3's `make_vec_env("deck_env:DeckLanding-v0", ...)` with
    `DummyVecEnv` or `SubprocVecEnv` (`start_method` "spawn" or "forkserver") work; the
    `"deck_env:"` prefix makes fresh worker processes import (and so register) the env. With a
    warm disk cache every worker loads the forecast tables instead of recomputing them.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 2}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        cfg = DeckLandingConfig(render_mode=render_mode, **kwargs)
        self.config = cfg
        self.render_mode = cfg.render_mode
        self.metadata = dict(self.metadata, render_fps=1.0 / cfg.decision_dt)
        self.approach = cfg.approach_model()
        self.geometry = cfg.geometry()
        self.limits = cfg.limits(self.geometry)
        self.rewards = cfg.rewards()
        speed = self.approach.closure_speed
        if speed * cfg.touchdown_search_s <= self.geometry.zone_x_max:
            raise ValueError(
                f"touchdown_search_s={cfg.touchdown_search_s} s ends "
                f"{speed * cfg.touchdown_search_s:.1f} m past the target, inside the landing zone "
                f"(zone_x_max="
                f"{self.geometry.zone_x_max} m); increase it"
            )
        self.forecast_spec = ForecastSpec(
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
        )
        self._ttg = self.forecast_spec.ttg
        self._J = len(self._ttg)
        self.layout: ObservationLayout = build_layout(
            groove_time_s=cfg.groove_time_s,
            late_s=cfg.touchdown_search_s,
            approach_budget=cfg.approach_budget,
            lead_times_s=cfg.lead_times_s,
            closure_speed=speed,
        )
        self.action_space = spaces.Discrete(2)
        self.observation_space = (
            self.layout.box() if cfg.obs_mode == "flat" else self.layout.dict_space()
        )
        self._proto = make_predictor(cfg.predictor)
        self.predictor_name = cfg.predictor if isinstance(cfg.predictor, str) else "custom"
        self.records: list[MotionRecord] = resolve_records(
            cfg.records,
            split=cfg.split,
            conditions=cfg.conditions,
            hull=cfg.hull,
            duration_s=cfg.record_duration_s,
        )
        for i, r in enumerate(self.records):
            h = r.metadata.hull
            if h is not None and str(h) != self.geometry.hull:
                _log.warning("record %d was made for hull %r but the env's geometry is %r", i,
                             h, self.geometry.hull)
        self._grids = [make_grid(r, self.forecast_spec) for r in self.records]
        self._data: list[_RecordData | None] = [None] * len(self.records)
        for i in range(len(self.records)):  # every record must hold an approach: fail now
            self._start_range(i)
        self._cache = ForecastCache(cfg.cache_dir) if cfg.use_cache else None
        s = self.layout.slices
        self._s_cur = slice(s["deck_z"].start, s["deck_pitch"].stop)
        self._s_fctd = slice(s["fc_td_z"].start, s["fc_td_pitch"].stop)
        self._s_lead = s["fc_z_lead"]
        self._s_pred = slice(s["pred_sink_rate"].start, s["pred_pitch"].stop)
        self._s_rmse = s["fit_rmse"]
        self._head_scale = self.layout.scales[:2]
        self._head_lo = self.layout.low[:2]
        self._head_hi = self.layout.high[:2]
        self._live: LiveForecaster | None = None
        self._d: _RecordData | None = None
        self._rec = 0
        self._k_s = 0
        self._j = 0
        self._approach = 1
        self._used = 0
        self._t_start = 0.0
        self._done = True
        self._last_outcome: str | None = None
        self._last_obs: np.ndarray | None = None
        self._fig = None

    # ------------------------------------------------------------------ record data
    def _record_data(self, i: int, forecasts: bool = True) -> _RecordData:
        d = self._data[i]
        if d is None:
            d = self._build_record(i)
            self._data[i] = d
        live = self.config.forecast_mode == "live" and self._proto is not None
        if forecasts and d.tables is None and not live:
            phys = load_or_compute_tables(
                d.record, self._proto, self.predictor_name, self.forecast_spec, d.grid, self._cache,
                progress=self.config.progress,
            )
            d.phys = phys
            d.tables = self._scale_tables(d, phys)
        return d

    def _start_range(self, i: int) -> tuple[int, int]:
        """First and last grid index an approach may start at on record ``i`` (a full predictor
        window before it; its truth rows and all its decision steps inside the record)."""
        rec, grid, spec = self.records[i], self._grids[i], self.forecast_spec
        ks = np.arange(grid.k_first, grid.k_first + grid.n_k)
        n_row = int(math.ceil((spec.groove_time_s + spec.late_s) * rec.fs)) + 2
        i_start = np.floor((grid.time(ks) - grid.t0) * rec.fs + 1e-6).astype(np.int64)
        ok = (i_start + n_row <= rec.n_samples) & (ks + self._J - 1 <= ks[-1])
        if not ok.any():
            raise ValueError(
                f"record {i} is too short: {rec.duration:.1f} s holds no approach after the "
                f"predictor window ({spec.window_s:g} s + {spec.groove_time_s:g} s groove + "
                f"{spec.late_s:g} s touchdown search)"
            )
        return int(ks[0]), int(ks[ok][-1])

    def _build_record(self, i: int) -> _RecordData:
        rec, grid, spec = self.records[i], self._grids[i], self.forecast_spec
        deck = true_deck(rec, self.geometry)
        n_samples = rec.n_samples
        fs = rec.fs
        ks = np.arange(grid.k_first, grid.k_first + grid.n_k)
        lo, hi = self._start_range(i)
        starts = np.arange(lo, hi + 1)
        truth = solve_on_samples(
            deck, grid.t0, fs, grid.time(starts) + spec.groove_time_s, spec.groove_time_s,
            spec.late_s, self.approach, self.geometry.ramp_dx,
        )
        from deck_env.touchdown import classify

        codes = classify(truth, self.limits)
        # current deck state at each grid time (interpolated between samples)
        f = np.clip((grid.time(ks) - grid.t0) * fs, 0, n_samples - 1)
        i0 = np.minimum(np.floor(f + 1e-9).astype(np.int64), n_samples - 2)
        w = np.clip(f - i0, 0.0, 1.0)
        cur_phys = (deck[:4, i0] * (1 - w) + deck[:4, i0 + 1] * w).T
        cur = self._scale(cur_phys, self._s_cur)
        return _RecordData(rec, grid, deck, lo, hi, truth, codes, cur, cur_phys)

    def _scale(self, a: np.ndarray, sl: slice) -> np.ndarray:
        lay = self.layout
        clipped = np.minimum(np.maximum(a, lay.low[sl]), lay.high[sl])  # np.clip, less overhead
        return (clipped / lay.scales[sl]).astype(np.float32)

    def _fill_clearance(self, d: _RecordData, pred: np.ndarray) -> np.ndarray:
        """Replace NaN predicted clearances (ramp already passed) by the realised ones."""
        pred = np.array(pred, dtype=np.float64, copy=True)
        clr = pred[..., 2]
        nan = np.isnan(clr)
        if nan.any():
            kk, jj = np.nonzero(nan)
            start = d.grid.k_first + kk - jj
            valid = (start >= d.start_lo) & (start <= d.start_hi)
            vals = np.zeros(len(kk))
            vals[valid] = d.truth.ramp_clearance[start[valid] - d.start_lo]
            clr[kk, jj] = vals
        return pred

    def _scale_tables(self, d: _RecordData, phys: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        if self.predictor_name == "none":
            pred = np.asarray(phys["pred"], dtype=np.float64)
        else:
            pred = self._fill_clearance(d, phys["pred"])
        return {
            "fc_td": self._scale(phys["fc_td"], self._s_fctd),
            "fc_lead": self._scale(phys["fc_lead"], self._s_lead),
            "pred": self._scale(pred, self._s_pred),
            "fit_rmse": self._scale(phys["fit_rmse"][:, None], self._s_rmse),
        }

    def prepare(self, progress: bool | None = None) -> DeckLandingEnv:
        """Build (or load from the cache) every record's tables now rather than on first use."""
        if progress is not None:
            self.config.progress = progress
        for i in range(len(self.records)):
            self._record_data(i)
        return self

    # ------------------------------------------------------------------ observation
    def _head(self) -> np.ndarray:
        h = np.array([self._ttg[self._j], float(self._used)])
        return (np.clip(h, self._head_lo, self._head_hi) / self._head_scale).astype(np.float32)

    def _observe(self) -> np.ndarray | dict[str, np.ndarray]:
        d = self._d
        assert d is not None
        i = self._k_s + self._j - d.grid.k_first
        j = self._j
        if self._live is None:
            t = d.tables
            assert t is not None
            obs = np.concatenate(
                (self._head(), d.cur[i], t["fc_td"][i, j], t["fc_lead"][i], t["pred"][i, j],
                 t["fit_rmse"][i])
            )
        else:
            fc_td, fc_lead, pred, rmse = self._live.at(self._k_s + self._j, j)
            if math.isnan(pred[2]):
                pred[2] = d.truth.ramp_clearance[self._k_s - d.start_lo]
            obs = np.concatenate(
                (self._head(), d.cur[i], self._scale(fc_td, self._s_fctd),
                 self._scale(fc_lead, self._s_lead), self._scale(pred, self._s_pred),
                 self._scale(np.array([rmse]), self._s_rmse))
            )
        self._last_obs = obs
        if self.config.obs_mode == "dict":
            return self.layout.to_dict(obs)
        return obs

    # ------------------------------------------------------------------ gym API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"record", "start_time"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; known: record, start_time")
        if "record" in options and options["record"] is not None:
            r = int(options["record"])
            if not 0 <= r < len(self.records):
                raise ValueError(f"options['record']={r} out of range [0, {len(self.records)})")
        else:
            r = int(self.np_random.integers(len(self.records)))
        d = self._record_data(r)
        if options.get("start_time") is not None:
            t = float(options["start_time"])
            k = int(round((t - d.grid.t0) / d.grid.dt))
            if not d.start_lo <= k <= d.start_hi:
                raise ValueError(
                    f"options['start_time']={t} s is outside the valid approach starts "
                    f"[{d.grid.time(d.start_lo):.1f}, {d.grid.time(d.start_hi):.1f}] s"
                )
        else:
            k = int(self.np_random.integers(d.start_lo, d.start_hi + 1))
        self._rec, self._d = r, d
        if self.config.forecast_mode == "live":
            if self._live is None or self._live.record is not d.record:
                self._live = LiveForecaster(d.record, self._proto, self.forecast_spec, d.grid) \
                    if self._proto is not None else None
            if self._live is not None:
                self._live.reset()
        self._k_s, self._j = k, 0
        self._approach, self._used = 1, 0
        self._t_start = float(d.grid.time(k))
        self._done = False
        self._last_outcome = None
        obs = self._observe()
        return obs, self._info(None, {}, 0.0, False)

    def _info(
        self, outcome: str | None, touchdown: dict[str, Any], cost: float,
        ignored: bool, approach: int | None = None,
    ) -> dict[str, Any]:
        d = self._d
        assert d is not None
        t = float(d.grid.time(self._k_s + self._j))
        return {
            "outcome": outcome,
            "approach": int(self._approach if approach is None else approach),
            "approaches_used": int(self._used),
            "cost": float(cost),
            "touchdown": touchdown,
            "wave_off_ignored": bool(ignored),
            "time_s": t,
            "elapsed_s": t - self._t_start,
            "time_to_go": float(self._ttg[self._j]),
            "record_index": int(self._rec),
            "condition": str(d.record.metadata.condition or ""),
        }

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        if self._done:
            raise RuntimeError("step() called after the episode ended; call reset()")
        a = int(action)
        if a not in (0, 1):
            raise ValueError(f"action must be 0 (continue) or 1 (wave off), got {action!r}")
        d = self._d
        assert d is not None
        ignored = False
        code = -1
        ttg = self._ttg[self._j]
        if a == 1:
            if ttg >= self.config.wave_off_cutoff_s - _EPS:
                code = WAVE_OFF
            else:
                ignored = True
        if code < 0:
            self._j += 1
            i_s = self._k_s - d.start_lo
            if d.truth.d[i_s] <= -self._ttg[self._j] + _EPS:  # touchdown by the new step time
                code = int(d.codes[i_s])
        if code < 0:
            return self._observe(), 0.0, False, False, self._info(None, {}, 0.0, ignored)

        ended = self._approach
        outcome = OUTCOMES[code]
        rw = self.rewards
        touchdown: dict[str, Any] = {}
        if code != WAVE_OFF:
            i_s = self._k_s - d.start_lo
            t_nom = float(d.grid.time(self._k_s)) + self.config.groove_time_s
            touchdown = d.truth.as_dict(i_s, t_nom)
        terminated = truncated = False
        cost = 0.0
        if code == TRAP:
            reward, terminated = rw.trap, True
        elif code in UNSAFE_CODES:
            reward, terminated, cost = rw.unsafe, True, 1.0
        else:
            reward = rw.wave_off if code == WAVE_OFF else rw.bolter
            assert code in (WAVE_OFF, BOLTER)
            self._used += 1
            if self._used >= self.config.approach_budget:
                reward += rw.budget_exhausted
                terminated = True
            else:
                lo, hi = self.config.pattern_range
                p = float(self.np_random.uniform(lo, hi)) if hi > lo else lo
                k_next = self._k_s + self._j + max(1, int(round(p / d.grid.dt)))
                if k_next > d.start_hi:
                    truncated = True
                else:
                    self._k_s, self._j = k_next, 0
                    self._approach += 1
        self._last_outcome = outcome
        self._done = terminated or truncated
        obs = self._observe()
        info = self._info(outcome, touchdown, cost, ignored, approach=ended)
        return obs, float(reward), bool(terminated), bool(truncated), info

    # ------------------------------------------------------------------ evaluation
    def oracle_outcome(self) -> str:
        """Outcome of the current approach if the aircraft continues to touchdown from now
        (evaluation only; never part of the observation)."""
        d = self._d
        if d is None:
            raise RuntimeError("call reset() first")
        return OUTCOMES[int(d.codes[self._k_s - d.start_lo])]

    def approach_outcomes(self, record: int) -> tuple[np.ndarray, np.ndarray]:
        """``(start_times_s, outcome_codes)`` of every possible approach start of a record if
        flown to touchdown (for calibration statistics)."""
        d = self._record_data(record, forecasts=False)
        ks = np.arange(d.start_lo, d.start_hi + 1)
        return d.grid.time(ks), d.codes.copy()

    # ------------------------------------------------------------------ rendering
    def render(self) -> Any:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode in make()")
            return None
        if self._d is None:
            raise RuntimeError("call reset() before render()")
        from deck_env import rendering

        if self.render_mode == "ansi":
            return rendering.ansi_status(self)
        return rendering.rgb_frame(self)

    def close(self) -> None:
        if self._fig is not None:
            from deck_env import rendering

            rendering.close(self)
        super().close()
