"""predictor.multichannel: one predictor per channel."""

from __future__ import annotations

import numpy as np
import pytest

from predictor import (
    ARPredictor,
    MultiChannelPredictor,
    NotFittedError,
    PersistencePredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
)

FS = 20.0


def test_multichannel():
    t = np.arange(1000) / FS
    data = {"heave": np.sin(0.6 * t), "roll": 2 * np.sin(0.5 * t + 1), "pitch": np.cos(0.7 * t)}
    for base in (SineSummationPredictor(n_sines=2), ARPredictor,
                 lambda: WindowMeanPredictor(), lambda name: PersistencePredictor(),
                 {"heave": ARPredictor(), "roll": ARPredictor(), "pitch": WindowMeanPredictor()}):
        mc = MultiChannelPredictor(base).fit(data, FS)
        out = mc.predict([1.0, 2.0])
        assert set(out) == {"heave", "roll", "pitch"}
        assert all(v.shape == (2,) for v in out.values())
        assert set(mc.fit_rmse_) == set(data)
        mc.update({k: v[:10] for k, v in data.items()})
        assert mc.cutoff_ == pytest.approx(999 / FS + 0.5)
        assert mc.predictors_["heave"] is not mc.predictors_["roll"]
        assert not mc.clone().__dict__.get("predictors_")
    sine = MultiChannelPredictor(SineSummationPredictor(n_sines=2)).fit(data, FS)
    np.testing.assert_allclose(sine.predict([1.0])["heave"], np.sin(0.6 * (t[-1] + 1)), atol=1e-3)
    mc = MultiChannelPredictor(WindowMeanPredictor())
    with pytest.raises(NotFittedError):
        mc.predict([1.0])
    with pytest.raises(ValueError, match="missing"):
        mc.fit({"heave": data["heave"]}, FS)
    mc.fit(data, FS)
    with pytest.raises(ValueError, match="extra"):
        mc.update({**{k: v[:5] for k, v in data.items()}, "yaw": np.ones(5)})


# ----------------------------------------------------- predict_many: every channel at once
N_WINDOW = 1000  # 50 s, the paper's window
STEP = 10  # 0.5 s between updates, the env's decision interval


def test_predict_many_equals_predict_along_a_record(ship_record):
    # the env's use: three sine channels tracked in real time, values and rates at the 290
    # evenly spaced leads of the forecast grid (shifted by the forecast origin's offset)
    y = ship_record(0)
    names = ("heave", "roll", "pitch")
    mc = MultiChannelPredictor(SineSummationPredictor(), names).fit(
        {c: y[i, :N_WINDOW] for i, c in enumerate(names)}, FS)
    grid = 0.05 * np.arange(290)
    worst = 0.0
    for k, end in enumerate(range(N_WINDOW + STEP, y.shape[1] + 1, STEP)):
        mc.update({c: y[i, end - STEP : end] for i, c in enumerate(names)})
        if k % 10:
            continue
        leads = grid + 0.025 * (k % 3)
        val, der = mc.predict_many(leads, (0, 1))
        as_dict = mc.predict(leads, 1)
        for i, c in enumerate(names):
            p = mc.predictors_[c]
            scale = y[i].std()
            worst = max(worst, np.max(np.abs(val[i] - p.predict(leads))) / scale,
                        np.max(np.abs(der[i] - p.predict(leads, 1))) / scale,
                        np.max(np.abs(as_dict[c] - p.predict(leads, 1))) / scale)
    assert worst < 1e-10


def test_predict_many_shapes_and_mixed_predictors(ship_record):
    y = ship_record(7, seconds=60.0)
    protos = {"s1": SineSummationPredictor(), "ar": ARPredictor(), "s2": SineSummationPredictor()}
    mc = MultiChannelPredictor(protos, tuple(protos)).fit(
        {c: y[i, :N_WINDOW] for i, c in enumerate(protos)}, FS)
    leads = np.array([[0.0, 1.0], [2.5, 9.0]])
    out = mc.predict_many(leads, (0, 1, 2))
    assert out.shape == (3, 3, 2, 2)
    for j, d in enumerate((0, 1, 2)):
        for i, c in enumerate(protos):
            np.testing.assert_allclose(out[j, i], mc.predictors_[c].predict(leads, d),
                                       rtol=1e-12, atol=1e-12)
    scalar = mc.predict_many(3.0, (0,))
    assert scalar.shape == (1, 3)
    assert mc.predict(3.0)["ar"] == pytest.approx(mc.predictors_["ar"].predict(3.0))
    with pytest.raises(ValueError, match="derivative"):
        mc.predict_many(leads, (3,))
    with pytest.raises(ValueError, match="at least one"):
        mc.predict_many(leads, ())
