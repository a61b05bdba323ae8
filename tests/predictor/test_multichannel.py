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
