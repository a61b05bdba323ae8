"""What every env of this package shares: replaying motion records with a forecast in the loop.

:class:`ReplayEnv` is the base of ``DeckLanding-v0`` (:class:`deck_env.env.DeckLandingEnv`) and
``DeckLandingRotorcraft-v0`` (:class:`deck_env.rotorcraft.env.DeckLandingRotorcraftEnv`). It
turns a config (:class:`deck_env.config.ReplayConfig` or a subclass) into the records
(:func:`deck_env.records.resolve_records`), each record's decision grid
(:func:`deck_env.forecasts.make_grid`, checked for length and memory at construction) and the
disk cache, and keeps one scenario per record, built on first use by the subclass's scenario
builder (:class:`deck_env.scenario.ScenarioBuilder`, which prepares the data: the forecast
source with its shrinkage weights, the measured records, the interval calibration;
:meth:`scenario`, :meth:`prepare`). It also draws an episode's record and start
(:meth:`_choose_start`) and owns the renderer.

Truth and measurement: ``records`` are the ship's *true* motion (what the aircraft meets: the
outcomes, the touchdown solve, the oracle). :meth:`measured` gives a record as the ship's motion
reference unit measures it (:func:`deck_env.motion.sensor.measure` with the ``sensor_noise`` and
``sensor_seed`` settings): what the predictors fit and update on and what the observation's
deck state "now" shows. Each scenario holds both (``record``, ``measured``; the same object
when the noise is off). The predictors' own train-split fitting (shrinkage weights) runs on
measured records too, as it would on board.
"""

from __future__ import annotations

from typing import Any, Self

import gymnasium as gym
import numpy as np

from deck_env.config import ReplayConfig, check_setting_names
from deck_env.forecasts import ForecastCache, make_grid
from deck_env.grid import check_memory
from deck_env.motion.record import MotionRecord
from deck_env.records import resolve_records
from predictor.base import check_finite

__all__ = ["ReplayEnv"]


class ReplayEnv(gym.Env):
    """Base class: config, records, forecast source, grids, cache and scenarios (module doc).

    Subclasses call, in ``__init__``, :meth:`_init_config`, then :meth:`_init_records`, build
    their table spec, then :meth:`_init_grids` with their scenario builder's class.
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
        """The predictor's name (``predictor_name``) and the replayed records (``records``)."""
        cfg = self.config
        self.predictor_name = cfg.forecast_source().name
        self.records: list[MotionRecord] = resolve_records(
            cfg.records, split=cfg.split, conditions=cfg.conditions, hull=cfg.hull,
            duration_s=cfg.record_duration_s, sea=cfg.sea,
            cache=ForecastCache(cfg.cache_dir) if cfg.use_cache else None,
        )

    def measured(self, record: MotionRecord) -> MotionRecord:
        """``record`` (true motion) as the env's motion reference unit measures it (``record``
        itself when ``sensor_noise`` is off): :meth:`deck_env.scenario.ScenarioBuilder.
        measured`."""
        return self._builder.measured(record)

    def _init_grids(self, spec: Any, builder: type, **kwargs: Any) -> None:
        """``forecast_spec``, every record's decision grid (a record too short for one episode
        is an error naming it), the memory check, the scenario slots, the cache and the
        scenario builder (``builder(config, spec, cache, **kwargs)``, a
        :class:`deck_env.scenario.ScenarioBuilder`: it prepares the data, and gives the
        forecast source with its shrinkage weights and the resolved ``sensor_noise``)."""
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
        self._builder = builder(cfg, spec, self._cache, **kwargs)
        self.forecast_source = self._builder.source
        #: the motion reference unit's error (``sensor_noise``, resolved)
        self.sensor_noise = self._builder.sensor_noise
        self._live = cfg.forecast_mode == "live"
        self._renderer: Any = None

    # ------------------------------------------------------------------ scenarios
    def _build_scenario(self, index: int) -> Any:
        record = self.records[index]
        return self._builder.build(index, record, self._grids[index], self.measured(record))

    def scenario(self, index: int) -> Any:
        """The (read-only) scenario of record ``index``, built on first use."""
        s = self._scenarios[index]
        if s is None:
            s = self._build_scenario(index)
            self._scenarios[index] = s
        return s

    def prepare(self, progress: bool | None = None) -> Self:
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
        elif (isinstance(r, (bool, np.bool_)) or not isinstance(r, (int, np.integer))
              or not 0 <= int(r) < len(self.records)):  # 0.7, True, "1" are no record index
            raise ValueError(f"options['record'] must be an integer in [0, {len(self.records)}),"
                             f" got {r!r}")
        scenario = self.scenario(int(r))
        g = scenario.grid
        if options.get("start_time") is not None:
            t = check_finite("options['start_time']", options["start_time"], "time [s]")
            return scenario, scenario.start_at(t)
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
