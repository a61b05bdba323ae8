"""What every env of this package shares: replaying motion records with a forecast in the loop.

:class:`ReplayEnv` is the base of ``DeckLanding-v0`` (:class:`deck_env.env.DeckLandingEnv`) and
``DeckLandingRotorcraft-v0`` (:class:`deck_env.rotorcraft.env.DeckLandingRotorcraftEnv`). It
turns a config (:class:`deck_env.config.ReplayConfig` or a subclass) into the records
(:func:`deck_env.records.resolve_records`), the forecast source, each record's decision grid
(:func:`deck_env.forecasts.make_grid`, checked for length and memory at construction) and the
disk cache, and keeps one scenario per record, built on first use by the subclass's
:meth:`ReplayEnv._build_scenario` (:meth:`scenario`, :meth:`prepare`). It also draws an
episode's record and start (:meth:`_choose_start`) and owns the renderer.

Truth and measurement: ``records`` are the ship's *true* motion (what the aircraft meets: the
outcomes, the touchdown solve, the oracle). :meth:`measured` gives a record as the ship's motion
reference unit measures it (:func:`deck_env.motion.sensor.measure` with the ``sensor_noise`` and
``sensor_seed`` settings): what the predictors fit and update on and what the observation's
deck state "now" shows. Each scenario holds both (``record``, ``measured``; the same object
when the noise is off). The predictors' own train-split fitting (shrinkage weights) runs on
measured records too, as it would on board.
"""

from __future__ import annotations

import logging
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from deck_env.config import ReplayConfig, check_setting_names
from deck_env.forecasts import ForecastCache, PredictorForecasts, default_cache_dir, make_grid
from deck_env.forecasts.shrinkage import Shrinkage
from deck_env.grid import check_memory
from deck_env.motion.record import MotionRecord
from deck_env.motion.sensor import measure
from deck_env.records import records_for_split, resolve_records

_log = logging.getLogger("deck_env.replay")
#: How many measured records an env keeps in memory besides its scenarios' (train and
#: validation records are measured again when evicted: the result is the same).
MEASURED_MEMO = 32

__all__ = ["ReplayEnv"]


class ReplayEnv(gym.Env):
    """Base class: config, records, forecast source, grids, cache and scenarios (module doc).

    Subclasses call, in ``__init__``, :meth:`_init_config`, then :meth:`_init_records`, build
    their table spec, then :meth:`_init_grids`; and implement :meth:`_build_scenario`.
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 2}
    #: The registered id (error messages).
    ENV_ID: str = "DeckLanding-v0"
    #: Which recovery the env models (agents read it to act in either env).
    kind: str = "fixed-wing"
    _renderer: Any = None

    # ------------------------------------------------------------------ construction
    def _init_config(self, config_cls: type[ReplayConfig], render_mode: str | None,
                     kwargs: dict[str, Any]) -> Any:
        """Validate the settings into ``self.config`` (refusing ``render_mode="human"`` and
        unknown keywords first) and set ``render_mode`` and the render frame rate."""
        if render_mode == "human":
            raise ValueError(
                f"render_mode='human' is not supported ({self.ENV_ID} opens no window); use "
                "render_mode='rgb_array' and show or save the frames (deck-landing play writes "
                "a GIF), or 'ansi' for a text line per step"
            )
        check_setting_names(kwargs, config_cls, self.ENV_ID)
        cfg = config_cls(render_mode=render_mode, **kwargs)
        self.config = cfg
        self.render_mode = cfg.render_mode
        self.metadata = dict(self.metadata, render_fps=1.0 / cfg.decision_dt)
        return cfg

    def _init_records(self) -> None:
        """The forecast source (``forecast_source``, ``predictor_name``) and the replayed
        records (``records``)."""
        cfg = self.config
        self.forecast_source = cfg.forecast_source()
        self.predictor_name = self.forecast_source.name
        self.records: list[MotionRecord] = resolve_records(
            cfg.records, split=cfg.split, conditions=cfg.conditions, hull=cfg.hull,
            duration_s=cfg.record_duration_s, sea=cfg.sea,
        )
        #: the motion reference unit's error (``sensor_noise``, resolved)
        self.sensor_noise = cfg.sensor()
        #: id(true record) -> (true record, measured record): the latest records measured
        self._measured_memo: OrderedDict[int, tuple[MotionRecord, MotionRecord]] = OrderedDict()

    def measured(self, record: MotionRecord) -> MotionRecord:
        """``record`` (true motion) as the env's motion reference unit measures it (``record``
        itself when ``sensor_noise`` is off): :func:`deck_env.motion.sensor.measure` with the
        ``sensor_noise`` and ``sensor_seed`` settings; the latest :data:`MEASURED_MEMO` record
        objects are memoised, and a record is measured the same however often)."""
        memo = self._measured_memo
        hit = memo.get(id(record))
        if hit is None or hit[0] is not record:
            hit = (record, measure(record, self.sensor_noise, self.config.sensor_seed))
            memo[id(record)] = hit
            while len(memo) > MEASURED_MEMO:
                memo.popitem(last=False)
        memo.move_to_end(id(record))
        return hit[1]

    def _init_grids(self, spec: Any) -> None:
        """``forecast_spec``, every record's decision grid (a record too short for one episode
        is an error naming it), the memory check, the scenario slots, the cache and, for a
        shrunk built-in predictor, its shrinkage weights' source (the train split)."""
        cfg = self.config
        self.forecast_spec = spec
        self._grids = []
        for i, r in enumerate(self.records):  # every record must hold an episode: fail now
            try:
                self._grids.append(make_grid(r, spec))
            except ValueError as exc:
                raise ValueError(f"record {i}: {exc}") from None
        check_memory(spec, self._grids, live=cfg.forecast_mode == "live")
        self._scenarios: list[Any] = [None] * len(self.records)
        self._cache = ForecastCache(cfg.cache_dir) if cfg.use_cache else None
        if isinstance(self.forecast_source, PredictorForecasts) and self.forecast_source.shrink:
            self.forecast_source.shrinkage = Shrinkage(
                self._train_records, cfg.cache_dir or default_cache_dir())
        self._live = cfg.forecast_mode == "live"
        self._renderer: Any = None

    def _train_records(self, condition: str | None) -> list[MotionRecord]:
        """The train split's records of a sea condition (for fitting shrinkage weights): the
        synthesised set's, or those of a ``records={"train": [...]}`` mapping (all of them
        when none has that condition); none for a plain list (logged once). As measured
        (:meth:`measured`): the predictors are fitted on what the ship's sensor gives."""
        return [self.measured(r) for r in self._true_train_records(condition)]

    def _true_train_records(self, condition: str | None) -> list[MotionRecord]:
        cfg = self.config
        if cfg.records is None:
            if condition is None:
                return []
            return records_for_split(None, "train", (condition,), cfg.hull,
                                     cfg.record_duration_s, sea=cfg.sea)
        if not (isinstance(cfg.records, Mapping) and "train" in cfg.records):
            if not getattr(self, "_told_unshrunk", False):
                _log.info("predictor %r runs unshrunk: the records have no train split "
                          "(pass records={'train': [...], ...} to fit shrinkage weights)",
                          self.predictor_name)
                self._told_unshrunk = True
            return []
        train = records_for_split(cfg.records, "train")
        same = [r for r in train if r.metadata.condition == condition]
        return same or train

    # ------------------------------------------------------------------ scenarios
    def _build_scenario(self, index: int) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def scenario(self, index: int) -> Any:
        """The (read-only) scenario of record ``index``, built on first use."""
        s = self._scenarios[index]
        if s is None:
            s = self._build_scenario(index)
            self._scenarios[index] = s
        return s

    def prepare(self, progress: bool | None = None) -> ReplayEnv:
        """Build (or load from the cache) every record's scenario now rather than on first use."""
        if progress is not None:
            self.config.progress = progress
        for i in range(len(self.records)):
            self.scenario(i)
        return self

    # ------------------------------------------------------------------ episodes
    def _choose_start(self, options: dict[str, Any]) -> tuple[Any, int]:
        """The record and start (grid index) of a new episode: from ``options`` (``record``,
        ``start_time``) or ``np_random``."""
        unknown = sorted(set(options) - {"record", "start_time"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; known: record, start_time")
        r = options.get("record")
        if r is None:
            r = int(self.np_random.integers(len(self.records)))
        elif not 0 <= int(r) < len(self.records):
            raise ValueError(f"options['record']={r} out of range [0, {len(self.records)})")
        scenario = self.scenario(int(r))
        g = scenario.grid
        if options.get("start_time") is not None:
            return scenario, scenario.start_at(float(options["start_time"]))
        return scenario, int(self.np_random.integers(g.first_start, g.last_start + 1))

    # ------------------------------------------------------------------ rendering
    #: The renderer (a :class:`deck_env.rendering.FigureRenderer` with ``ansi``), made on the
    #: first ``render()``; it draws :meth:`snapshot`'s result.
    renderer_class: Any = None

    def snapshot(self) -> Any:  # pragma: no cover - abstract
        raise NotImplementedError

    def render(self) -> Any:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode in make()")
            return None
        snap = self.snapshot()
        if self._renderer is None:
            self._renderer = self.renderer_class()
        if self.render_mode == "ansi":
            return self._renderer.ansi(snap)
        return self._renderer.rgb(snap)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()
