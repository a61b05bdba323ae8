"""The decision grid of a record and the settings the forecast tables depend on.

Decisions fall on a fixed grid ``t_k = t0 + k * decision_dt`` of each record. The grid starts at
the first time the env's history (``history_s``: the longest history any built-in predictor asks
for, so every predictor sees the same approaches) lies behind it; an episode (an approach) may
start at a grid time when all of it (the fixed-wing groove and touchdown search) fits inside the
record. :func:`make_grid` is the one place that checks a record is long enough for that.

A *table spec* is what the forecast machinery (:func:`make_grid`, the tracker, the tables, the
cache) needs to know of an env: :class:`TableSpec` lists it. :class:`ForecastSpec` is the
fixed-wing env's (``DeckLanding-v0``); ``deck_env.rotorcraft.tables.RotorcraftSpec`` the
rotorcraft env's. Each names its own table kind (``tables_type``, ``derive``) and the modules
that compute it (``code_roots``, part of the cache's code version), so both envs share one
tracker, one grid and one cache.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar, Protocol

import numpy as np

from deck_env.approach import ApproachModel, LandingGeometry, WaveOffManoeuvre
from deck_env.forecasts.uncertainty import RiskSpec
from deck_env.motion.record import MotionRecord
from predictor._lib.jsonable import to_jsonable

__all__ = ["MAX_MEMORY_BYTES", "RECORD_VALUES_PER_SAMPLE", "SYNTHESIS_BYTES_PER_SAMPLE",
           "DecisionGrid", "ForecastSpec", "TableSpec", "check_memory", "check_settings_memory",
           "make_grid", "memory_estimate", "settings_memory_floor"]

#: Bound on the memory an env's tables may need (bytes; 4 GiB), checked when the env is made
#: (:func:`check_memory`) so that settings such as ``decision_dt=1e-3`` or
#: ``lead_times_s=[3600]`` fail at once with the figure instead of after minutes of work with a
#: ``MemoryError``. The default settings need about 0.2 GiB for a 30-minute record (a peak
#: RSS increase of 0.12 GiB measured). The configs check a floor of it from the settings alone
#: first (:func:`check_settings_memory`: the synthesised records, the grid, the deck forecasts,
#: the observer's table), before any record or array exists.
MAX_MEMORY_BYTES: int = 4 * 2**30
#: float64 arrays alive at once per row of a touchdown solve (rows, times, intermediates of
#: :func:`deck_env.touchdown.solve_touchdown`); an approximation for :func:`memory_estimate`.
_SOLVE_ARRAYS = 16
#: Decision times per chunk of the derived tables (:func:`deck_env.forecasts.compute_tables`).
_CHUNK = 64


class TableSpec(Protocol):
    """What the shared forecast machinery reads of an env's table spec (duck-typed).

    ``window_s``, ``history`` (the env's history [s]), ``channels`` (``forecast_channels``),
    ``geometry`` (the deck point the channels describe: ``target_x``, ``target_y``),
    ``forecast_dt``, ``lead_times_s``, ``decision_dt``, ``update_every``, ``lead_grid`` (the
    leads the deck forecast is sampled at), ``episode_s`` (record time one episode needs after
    its start), ``n_steps`` (decision steps of one episode), ``episode_text`` (that need in
    words, for the too-short error), ``code_roots`` (modules whose source determines the
    tables), ``tables_type`` (the tables' class: ``NAMES``, ``shapes``, ``problems``,
    ``arrays``), ``derive(deck)`` (the tables but ``fit_rmse`` from deck forecasts
    ``(m, 5, n_f)``), ``key_dict()`` (cache key) and ``memory_estimate(grids, live)``.
    """

    window_s: float
    channels: str
    forecast_dt: float
    lead_times_s: tuple[float, ...]
    decision_dt: float
    update_every: int

    @property
    def history(self) -> float: ...

    @property
    def lead_grid(self) -> np.ndarray: ...

    @property
    def episode_s(self) -> float: ...

    @property
    def n_steps(self) -> int: ...

    def key_dict(self) -> dict[str, Any]: ...

    def derive(self, deck: np.ndarray) -> dict[str, np.ndarray]: ...


@dataclasses.dataclass(frozen=True)
class ForecastSpec:
    """Everything the forecast tables depend on besides the record and the forecast source.

    ``window_s`` is the window of predictors that do not ask for a history of their own (the
    paper's 50 s); ``history_s`` (>= ``window_s``; ``None``: ``window_s``) the record time before
    the first decision, which caps every predictor's window. ``risk`` (``forecast_intervals=True``:
    :class:`~deck_env.forecasts.uncertainty.RiskSpec`, with the calibration's fingerprint for a
    record's tables) adds the risk arrays (:class:`~deck_env.forecasts.tables.RiskForecastTables`)
    and is part of the cache key.
    """

    window_s: float
    channels: str
    forecast_dt: float
    lead_times_s: tuple[float, ...]
    decision_dt: float
    groove_time_s: float
    late_s: float
    approach: ApproachModel
    geometry: LandingGeometry
    update_every: int = 1  # decision steps between predictor updates
    history_s: float | None = None
    manoeuvre: WaveOffManoeuvre = WaveOffManoeuvre()
    risk: RiskSpec | None = None

    @property
    def history(self) -> float:
        """The env's history [s] (``history_s``, or ``window_s`` when not set)."""
        return max(self.window_s, self.history_s or 0.0)

    @property
    def ttg(self) -> np.ndarray:
        """The time-to-go values of the decision steps of an approach [s]."""
        return self.groove_time_s - self.decision_dt * np.arange(self.n_steps)

    @property
    def episode_s(self) -> float:
        """Record time one approach needs after its start [s]: the groove and the search."""
        return self.groove_time_s + self.late_s

    @property
    def n_steps(self) -> int:
        """Decision steps of one approach (``len(ttg)``; counted, nothing allocated): enough
        that the last one is at or past the end of the touchdown search."""
        return int(math.ceil((self.groove_time_s + self.late_s) / self.decision_dt - 1e-9)) + 1

    @property
    def episode_text(self) -> str:
        return (f"one approach ({self.groove_time_s:g} s groove + {self.late_s:g} s touchdown "
                "search)")

    #: Modules whose source determines the tables (the cache's code version).
    code_roots: ClassVar[tuple[str, ...]] = ("deck_env.forecasts",)

    @property
    def tables_type(self) -> type:
        """:class:`deck_env.forecasts.tables.ForecastTables` (``RiskForecastTables`` with
        ``risk``)."""
        from deck_env.forecasts.tables import ForecastTables, RiskForecastTables

        return ForecastTables if self.risk is None else RiskForecastTables

    def derive(self, deck: np.ndarray, steps: np.ndarray | None = None
               ) -> dict[str, np.ndarray]:
        """:func:`deck_env.forecasts.tables.derive_tables` of deck forecasts ``(m, 5, n_f)``
        (every decision step, or only ``steps``; the risk arrays with ``risk``)."""
        from deck_env.forecasts.tables import derive_tables

        return derive_tables(deck, self, steps, risk=self.risk)

    def memory_estimate(self, grids: list[DecisionGrid], live: bool = False) -> int:
        """:func:`memory_estimate` of this spec."""
        return memory_estimate(self, grids, live)

    @property
    def horizon_s(self) -> float:
        """The last lead the forecast is needed at [s]: the end of the touchdown search, or
        the longest of ``lead_times_s``."""
        return max(self.groove_time_s + self.late_s, max(self.lead_times_s, default=0.0))

    @property
    def n_leads(self) -> int:
        """``len(lead_grid)`` (counted, nothing allocated)."""
        return int(math.ceil(self.horizon_s / self.forecast_dt - 1e-9)) + 4

    @property
    def lead_grid(self) -> np.ndarray:
        """Leads at which the forecast is sampled [s]."""
        return self.forecast_dt * np.arange(self.n_leads)

    @property
    def solve_width(self) -> int:
        """``W``, the leads of each row of :meth:`solve_rows` (counted, nothing allocated)."""
        d_r = self.geometry.ramp_dx / self.approach.closure_speed
        return int(math.ceil((self.late_s - d_r) / self.forecast_dt - 1e-9)) + 3

    def solve_rows(self) -> np.ndarray:
        """``(J, W)`` lead-grid indices of the touchdown solve for each time-to-go: from just
        before the ramp pass (no contact can happen earlier) to the end of the search."""
        fdt = self.forecast_dt
        d_r = self.geometry.ramp_dx / self.approach.closure_speed
        l0 = np.maximum(np.floor((self.ttg + d_r) / fdt + 1e-9).astype(np.int64) - 1, 0)
        idx = l0[:, None] + np.arange(self.solve_width)[None, :]
        return np.minimum(idx, self.n_leads - 1)

    def ramp_passed(self) -> np.ndarray:
        """``(J,)``: for each time-to-go, whether the hook has passed the ramp before the first
        sample of its touchdown solve (its predicted clearance is then in the past: NaN in the
        tables)."""
        rows = self.solve_rows()
        d0 = self.lead_grid[rows[:, 0]] - self.ttg
        return (self.geometry.ramp_dx / self.approach.closure_speed - d0) < 0.0

    def key_dict(self) -> dict[str, Any]:
        """The settings as JSON-safe data (part of the forecast cache key)."""
        g = self.geometry
        return {
            "window_s": self.window_s,
            "history_s": self.history,
            "channels": self.channels,
            "forecast_dt": self.forecast_dt,
            "lead_times_s": list(self.lead_times_s),
            "decision_dt": self.decision_dt,
            "groove_time_s": self.groove_time_s,
            "late_s": self.late_s,
            "approach": to_jsonable(self.approach),
            "wave_off": to_jsonable(self.manoeuvre),
            "target": [g.target_x, g.target_y, g.ramp_x],
            "update_every": int(self.update_every),
            **({} if self.risk is None else {"risk": self.risk.key_dict()}),
        }


@dataclasses.dataclass(frozen=True)
class DecisionGrid:
    """Decision times ``t_k = t0 + k dt`` of one record with the env's full history behind them.

    Tables are indexed by ``k - k_first`` for ``k_first <= k < k_first + n_k``. Approaches may
    start at grid indices ``first_start <= k <= last_start``. ``n_history`` samples (the env's
    history) lie at or before ``t_{k_first}``.
    """

    t0: float
    dt: float
    fs: float
    k_first: int
    n_k: int
    n_history: int
    first_start: int
    last_start: int

    def time(self, k: int | np.ndarray) -> Any:
        return self.t0 + self.dt * k

    def last_sample(self, k: int | np.ndarray) -> Any:
        """Index of the last record sample at or before grid time ``k``."""
        return np.floor(np.asarray(k) * self.dt * self.fs + 1e-6).astype(np.int64)

    @property
    def ks(self) -> np.ndarray:
        """Every grid index of the tables, ``k_first ... k_first + n_k - 1``."""
        return np.arange(self.k_first, self.k_first + self.n_k)

    @property
    def starts(self) -> np.ndarray:
        """Every grid index an approach may start at."""
        return np.arange(self.first_start, self.last_start + 1)

    @property
    def n_starts(self) -> int:
        return self.last_start - self.first_start + 1


def make_grid(record: MotionRecord, spec: TableSpec) -> DecisionGrid:
    """The decision grid of a record: from the first time a full window exists to the last time
    a decision of an episode that fits in the record can fall on; and the episode (approach)
    starts (a full predictor window before each; its truth rows, ``spec.episode_s`` long, and
    every decision step inside the record). Raises ``ValueError`` if the record holds no
    episode."""
    fs = record.fs
    history = spec.history
    n_history = int(round(history * fs))
    if n_history < 2:
        raise ValueError(f"predictor_window_s={spec.window_s} holds fewer than two samples")
    dt = spec.decision_dt
    k_first = int(math.ceil((n_history - 1) / (dt * fs) - 1e-9))
    while int(math.floor(k_first * dt * fs + 1e-6)) < n_history - 1:
        k_first += 1
    k_end = int(math.floor(record.duration / dt + 1e-9))  # last grid time inside the record
    n_k = k_end - k_first + 1
    n_steps = spec.n_steps
    n_row = int(math.ceil(spec.episode_s * fs)) + 2
    i_first = int(math.floor(k_first * dt * fs + 1e-6))
    # the record time the first episode needs: its history and episode, its truth rows (one
    # sample beyond the episode) and its decision steps on the grid
    need = max(history + spec.episode_s, (i_first + n_row - 1) / fs,
               (k_first + n_steps - 1) * dt)
    too_short = ValueError(
        f"record is too short: {record.duration:.6g} s, but the history before the first "
        f"decision ({history:g} s) plus {spec.episode_text} needs {need:.6g} s"
    )
    if n_k < n_steps or record.duration < history + spec.episode_s:
        raise too_short
    t0 = float(record.time[0])
    ks = np.arange(k_first, k_first + n_k)
    i_start = np.floor((t0 + dt * ks - t0) * fs + 1e-6).astype(np.int64)
    ok = (i_start + n_row <= record.n_samples) & (ks + n_steps - 1 <= ks[-1])
    if not ok.any():
        raise too_short
    return DecisionGrid(t0, dt, fs, k_first, n_k, n_history, int(ks[0]), int(ks[ok][-1]))


#: float64 arrays per row and sample of the risk tables' computation, and float32 values per
#: decision time and step they keep (:mod:`deck_env.forecasts.uncertainty`); approximations.
_RISK_ARRAYS = 40
_RISK_VALUES = 2 * 4 + 1


def memory_estimate(spec: ForecastSpec, grids: list[DecisionGrid], live: bool = False) -> int:
    """Approximate bytes an env with these grids needs at its peak: the tables every record's
    scenario keeps (float32 forecast tables and their scaled observation copy, unless
    ``live``; the true touchdowns and current state) plus the largest transient of building
    one record (the touchdown solve of every approach start on the record's samples; in cached
    mode the float64 deck forecasts at every decision time and lead, and a chunk of the derived
    tables' touchdown solve); with ``spec.risk`` the half-widths and, cached, the risk arrays
    and a chunk of their computation."""
    intervals = spec.risk is not None
    # sizes counted, not allocated: the estimate must not need what it is there to refuse
    J, L, n_f, W = spec.n_steps, len(spec.lead_times_s), spec.n_leads, spec.solve_width
    resident = peak = 0
    for g in grids:
        n_row = int(math.ceil((spec.groove_time_s + spec.late_s) * g.fs)) + 2
        resident += g.n_k * 4 * 8 + g.n_starts * 10 * 8  # current state, true touchdowns
        transient = g.n_starts * n_row * 8 * _SOLVE_ARRAYS
        if intervals:
            resident += g.n_k * (J + L + 1) * 8
        if not live:
            resident += 2 * g.n_k * (10 * J + L + 1) * 4
            risk = 0
            if intervals:
                resident += g.n_k * J * _RISK_VALUES * 4
                risk = min(_CHUNK, g.n_k) * J * W * 8 * _RISK_ARRAYS
            transient = max(transient, g.n_k * 5 * n_f * 8
                            + min(_CHUNK, g.n_k) * J * W * 8 * _SOLVE_ARRAYS + risk)
        peak = max(peak, transient)
    return resident + peak


def _gib(n: int) -> str:
    """``n`` bytes in GiB (settings such as ``approach_budget=10**300`` give integers no float
    holds)."""
    return f"{n / 2**30:.3g} GiB" if n < 2**1000 else "more than 1e290 GiB"


def check_memory(spec: TableSpec, grids: list[DecisionGrid], live: bool = False,
                 limit: int | None = None) -> int:
    """The spec's ``memory_estimate`` (:func:`memory_estimate` for :class:`ForecastSpec`), or
    ``ValueError`` with the figure if it exceeds ``limit`` (default :data:`MAX_MEMORY_BYTES`)."""
    limit = MAX_MEMORY_BYTES if limit is None else int(limit)
    need = spec.memory_estimate(grids, live)
    if need > limit:
        longest = max(g.n_k * g.dt for g in grids)
        raise ValueError(
            f"these settings need about {need / 2**30:.1f} GiB of tables for {len(grids)} "
            f"record(s) of up to {longest:.0f} s, more than the limit of "
            f"{limit / 2**30:.1f} GiB (deck_env.grid.MAX_MEMORY_BYTES); the tables "
            f"grow with 1/decision_dt (decision_dt={spec.decision_dt:g} s) and with the "
            f"forecast horizon / forecast_dt (lead_times_s up to "
            f"{max(spec.lead_times_s, default=0.0):g} s, forecast_dt={spec.forecast_dt:g} s)"
        )
    return need


#: float64 values a record keeps per sample: the time and the displacement, velocity and
#: acceleration of the six DOFs (:class:`deck_env.motion.record.MotionRecord`).
RECORD_VALUES_PER_SAMPLE = 1 + 3 * 6
#: Peak bytes of synthesising one record, per sample of it, beyond the record itself
#: (:func:`deck_env.motion.synthesize`, tracemalloc on 5400 s records at 20 Hz: about 1030 for
#: the default short-crested sea, 200 for the long-crested one; the floor takes the smaller).
SYNTHESIS_BYTES_PER_SAMPLE = 192


def settings_memory_floor(*, n_steps: int, n_leads: int, live: bool, n_records: int = 1,
                          record_samples: int = 0, n_k: int = 0) -> dict[str, int]:
    """Bytes an env of these sizes needs at the least, by what needs them, from the settings
    alone (before any record is made or array allocated; :func:`check_settings_memory`):

    - ``"records"``: ``n_records`` synthesised records of ``record_samples`` samples each, true
      and measured (:data:`RECORD_VALUES_PER_SAMPLE` float64 each), and the transient of
      synthesising one (:data:`SYNTHESIS_BYTES_PER_SAMPLE`); 0 for records already loaded;
    - ``"grid"``: every record's decision times (at least ``n_steps``, one episode, as
      :func:`make_grid` requires; ``n_k`` where the record length is known), each keeping the
      current state (4 float64, :func:`memory_estimate`'s resident term);
    - ``"forecasts"`` (cached mode): the deck forecasts of one record at every decision time
      and each of the ``n_leads`` leads (5 float64 each, :func:`memory_estimate`'s transient
      term).

    Each is a term of the full :func:`memory_estimate` (which needs the records) or memory the
    env holds besides it, so a setting refused here would need more than the limit anyway.
    """
    n_k = max(int(n_k), int(n_steps))
    out = {"records": n_records * record_samples * (2 * 8 * RECORD_VALUES_PER_SAMPLE)
           + (record_samples * SYNTHESIS_BYTES_PER_SAMPLE if n_records else 0),
           "grid": n_records * n_k * 4 * 8}
    if not live:
        out["forecasts"] = n_k * 5 * int(n_leads) * 8
    return out


def check_settings_memory(terms: dict[str, tuple[int, str]], limit: int | None = None) -> int:
    """The sum of ``terms`` (name -> ``(bytes, what needs them, naming the settings that set
    it)``), or ``ValueError`` if it exceeds ``limit`` (default :data:`MAX_MEMORY_BYTES`),
    listing the terms, largest first, so the message names the setting to change. The configs
    call it when they validate (:meth:`deck_env.config.ReplayConfig.check_memory_floor`), before
    any record or array exists: settings such as ``record_duration_s=1e7``,
    ``approach_budget=10**7`` or ``descent_rate=1e-8`` fail at once instead of allocating
    gigabytes first (the full :func:`check_memory` follows once the records are known)."""
    limit = MAX_MEMORY_BYTES if limit is None else int(limit)
    need = sum(int(b) for b, _ in terms.values())
    if need > limit:
        parts = sorted(((int(b), what) for b, what in terms.values() if b > 0), reverse=True)
        listed = "; ".join(f"{what}: {_gib(b)}" for b, what in parts)
        raise ValueError(
            f"these settings need at least {_gib(need)} before any table is computed, more "
            f"than the limit of {_gib(limit)} (deck_env.grid.MAX_MEMORY_BYTES): "
            f"{listed}"
        )
    return need
