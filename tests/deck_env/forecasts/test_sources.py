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


# -- "sine-long" under two OpenBLAS kernels (issue 24 item 3: the same decisions) -------------
_KERNEL_CHILD = """
import json
import numpy as np
from agents.evaluation import EnvCache, evaluate
from agents.thresholds import threshold_agent
from deck_env.motion import synthesize
from predictor._lib.blas import blas_info, single_threaded_blas

with single_threaded_blas(), EnvCache() as envs:
    kwargs = {"records": {"test": [synthesize("moderate", 3, duration=240.0)]},
              "predictor": "sine-long", "history_s": 80.0, "use_cache": False}
    env = envs.get(kwargs)  # the env evaluate() uses: its tables computed once
    tables = {k: np.asarray(v, float).tolist()
              for k, v in env.unwrapped.scenario(0).forecasts.arrays().items()}
    res = evaluate(threshold_agent("sine-long"), kwargs, n_episodes=40, progress=False,
                   envs=envs)
    print(json.dumps({"core": blas_info()["core_type"], "tables": tables,
                      "episodes": [e.to_dict() for e in res.episodes]}))
"""


@pytest.mark.slow
def test_sine_long_decisions_do_not_depend_on_the_blas_kernel():
    """The env's ``"sine-long"`` (``warm_start="last_refit"``): its forecast tables agree under
    two OpenBLAS kernels to far below any decision's resolution, and the same 40 episodes of
    the threshold agent (every decision, outcome and step) are identical. The default
    ``"sine"`` chain splits on the same test (docs/benchmarks/blas.md)."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    from predictor._lib.blas import CORETYPE_VARIABLE, blas_info

    if blas_info()["vendor"] != "openblas":
        pytest.skip("numpy's BLAS is not OpenBLAS: OPENBLAS_CORETYPE does not apply")
    root = Path(__file__).resolve().parents[3]
    procs = {k: subprocess.Popen([sys.executable, "-c", _KERNEL_CHILD], cwd=root, text=True,
                                 env=dict(os.environ, **{CORETYPE_VARIABLE: k}),
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for k in ("Haswell", "Nehalem")}
    runs = {}
    for k, p in procs.items():
        out, err = p.communicate(timeout=600)
        assert p.returncode == 0, f"{CORETYPE_VARIABLE}={k}: {err.strip()[-500:]}"
        runs[k] = json.loads(out)
        if runs[k]["core"] != k:
            pytest.skip(f"{CORETYPE_VARIABLE}={k} not honoured (kernel {runs[k]['core']})")
    a, b = runs["Haswell"], runs["Nehalem"]
    assert a["episodes"] == b["episodes"]
    assert len(a["episodes"]) == 40
    for name, x in a["tables"].items():
        x, y = np.asarray(x, float), np.asarray(b["tables"][name], float)
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y), err_msg=name)
        scale = max(1.0, float(np.nanmax(np.abs(x))))
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-6 * scale, equal_nan=True, err_msg=name)
