"""Forecast provision for DeckLanding, one job per module:

- :mod:`~deck_env.forecasts.sources`: where forecasts come from (a predictor, the true future,
  none) and the built-in predictor names;
- :mod:`~deck_env.grid`: the decision grid of a record and the forecast settings (a
  table spec per env: :class:`~deck_env.grid.TableSpec`);
- :mod:`~deck_env.forecasts.tables`: tracking a record in real time
  (:class:`~predictor.MultiChannelPredictor`), the derived observation tables, live mode;
- :mod:`~deck_env.forecasts.cache`: the project's on-disk cache (tables, shrinkage weights,
  calibrations);
- :mod:`~deck_env.forecasts.uncertainty`: the calibrated error of the deck-height forecast (on
  the validation split) and the landing risk it implies (``forecast_intervals=True``);
  :mod:`~deck_env.forecasts.calibration` computes and caches that calibration.
"""

from deck_env.forecasts.cache import (
    CACHE_ENV_VAR,
    ForecastCache,
    code_version,
    default_cache_dir,
    tables_for_record,
)
from deck_env.forecasts.calibration import ForecastCalibrator
from deck_env.forecasts.sources import (
    PREDICTOR_NAMES,
    ForecastSource,
    NoForecasts,
    OracleForecasts,
    PredictorForecasts,
    builtin_history_s,
    forecast_source,
)
from deck_env.forecasts.tables import (
    CHANNEL_MODES,
    DeckTracker,
    ForecastTables,
    LiveForecaster,
    channel_names,
    channel_series,
    compute_tables,
    deck_from_channels,
    derive_tables,
    interp_rows,
    true_deck,
)
from deck_env.forecasts.uncertainty import DeckErrorModel, RiskSpec
from deck_env.grid import DecisionGrid, ForecastSpec, TableSpec, make_grid

__all__ = [
    "CACHE_ENV_VAR",
    "CHANNEL_MODES",
    "PREDICTOR_NAMES",
    "DecisionGrid",
    "DeckErrorModel",
    "DeckTracker",
    "ForecastCache",
    "ForecastCalibrator",
    "ForecastSource",
    "ForecastSpec",
    "ForecastTables",
    "LiveForecaster",
    "NoForecasts",
    "OracleForecasts",
    "PredictorForecasts",
    "RiskSpec",
    "TableSpec",
    "builtin_history_s",
    "channel_names",
    "channel_series",
    "code_version",
    "compute_tables",
    "deck_from_channels",
    "default_cache_dir",
    "derive_tables",
    "forecast_source",
    "interp_rows",
    "make_grid",
    "tables_for_record",
    "true_deck",
]
