"""deck_env.forecasts.sources: the forecast source of each setting (oracle, none, the built-in
predictors, a custom predictor instance), what each says it is (sees the truth, exact, has a
forecast, shrunk), immutability, and the built-ins' history known without an instance."""

from __future__ import annotations

import numpy as np
import pytest

import deck_env
from deck_env.forecasts import NoForecasts, OracleForecasts, PredictorForecasts, forecast_source
from predictor import ARPredictor


def test_forecast_sources_from_settings():
    assert isinstance(forecast_source("oracle"), OracleForecasts)
    assert isinstance(forecast_source("none"), NoForecasts)
    s = forecast_source("sine")
    assert isinstance(s, PredictorForecasts) and s.name == "sine" and s.live and s.cached
    assert s.predictor.mode == "fast"
    assert forecast_source("sine-paper").predictor.mode == "paper"
    custom = forecast_source(ARPredictor(order=30))
    assert custom.name == "custom" and custom.identity()["params"]["order"] == 30
    assert forecast_source(custom) is custom
    assert not OracleForecasts().live and not OracleForecasts().cached
    with pytest.raises(ValueError, match="unknown predictor"):
        forecast_source("crystal-ball")
    with pytest.raises(ValueError, match="instantiate it"):
        forecast_source(ARPredictor)


def test_forecast_sources_say_what_they_are_and_are_immutable(monkeypatch):
    oracle, none, ar = (forecast_source(n) for n in ("oracle", "none", "ar"))
    assert oracle.sees_truth and oracle.exact and oracle.has_forecast
    assert not none.has_forecast and not none.sees_truth and not none.exact
    assert not (ar.sees_truth or ar.exact) and ar.has_forecast and ar.shrink
    assert ar.history_s == 600.0 and ar.code_class is ARPredictor
    assert not forecast_source("ar-raw").shrink
    with pytest.raises(AttributeError, match="immutable"):
        ar.shrinkage = object()
    shrunk = ar.with_shrinkage("weights")
    assert shrunk is not ar and shrunk.shrinkage == "weights" and ar.shrinkage is None
    assert forecast_source("mean").with_shrinkage("weights").shrinkage is None  # not shrunk
    # a config builds its source once; the built-ins' history needs no predictor instance
    cfg = deck_env.DeckLandingConfig(predictor="ar")
    assert cfg.forecast_source() is cfg.forecast_source()
    import functools

    from deck_env.forecasts import sources

    built, init = [], ARPredictor.__init__

    @functools.wraps(init)
    def counting(self, *args, **kwargs):
        built.append(self)
        init(self, *args, **kwargs)

    monkeypatch.setattr(ARPredictor, "__init__", counting)
    sources._named_history_s.cache_clear()
    assert sources.builtin_history_s(50.0) == 600.0 and not built


def _user_class():
    class Level:
        def __init__(self, k=1):
            self.k = k

        def fit(self, y, fs):
            self.y_ = float(y[-1])
            return self

        def update(self, y):
            self.y_ = float(y[-1])
            return self

        def predict(self, lead_times_s, derivative=0):
            return np.full(np.shape(lead_times_s), self.y_)

    return Level


def test_a_user_predictors_identity_holds_its_class_and_parameters():
    level = _user_class()
    ia = forecast_source(level()).identity()
    assert ia == {"name": "custom", "class": f"{__name__}._user_class.<locals>.Level",
                  "params": {"k": 1}, "attributes": {"k": 1}}
    assert forecast_source(level(k=2)).identity()["params"] == {"k": 2}
    # a subclass with the same name ("custom") and parameters: told apart by its class alone
    io = forecast_source(type("Other", (level,), {})()).identity()
    assert io["class"] == f"{__name__}.Other" and io != ia
    assert {k: v for k, v in io.items() if k != "class"} == {
        k: v for k, v in ia.items() if k != "class"}
