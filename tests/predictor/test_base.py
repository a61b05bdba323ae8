"""predictor.base: the validation vocabulary every package uses (``check_positive``,
``check_nonneg``) refuses what ``float()`` would silently take.

Also here:

* The shared behaviour of every predictor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from predictor import (
    ARPredictor,
    NotFittedError,
    PersistencePredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
    clone,
)
from predictor.base import check_nonneg, check_positive


@pytest.mark.parametrize("value", [True, False, np.bool_(True), "2", b"2", None, [1.0], "nan"])
def test_checks_refuse_non_numbers_naming_the_setting(value):
    for check in (check_positive, check_nonneg):
        with pytest.raises(ValueError, match=r"^speed_kn must be a number"):
            check("speed_kn", value)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, -1.0, -1e-300])
def test_checks_refuse_non_finite_and_negative_values(value):
    for check in (check_positive, check_nonneg):
        with pytest.raises(ValueError, match="speed_kn must be a finite number"):
            check("speed_kn", value)


def test_zero_is_non_negative_but_not_positive():
    assert check_nonneg("x", 0) == 0.0
    with pytest.raises(ValueError, match="x must be a finite number > 0, got 0"):
        check_positive("x", 0)


def test_numbers_come_back_as_floats():
    for value in (2, 2.5, np.float32(0.5), np.int64(3)):
        out = check_positive("x", value)
        assert type(out) is float and out == float(value)


FS = 20.0


@pytest.mark.parametrize("cls", [ARPredictor, WindowMeanPredictor, PersistencePredictor,
                                 SineSummationPredictor])
def test_constant_window_is_flat_and_finite(cls):
    for value in (0.0, -2.0):
        p = cls().fit(np.full(400, value), FS)
        out = p.predict(np.linspace(0, 20, 11))
        assert np.all(np.isfinite(out))
        np.testing.assert_allclose(out, value, atol=1e-9)
        assert np.isfinite(p.fit_rmse_)


@pytest.mark.parametrize("cls", [ARPredictor, WindowMeanPredictor, PersistencePredictor,
                                 SineSummationPredictor])
def test_common_errors(cls):
    with pytest.raises(NotFittedError):
        cls().predict([1.0])
    p = cls().fit(np.sin(np.arange(1000) / 5.0), FS)
    with pytest.raises(ValueError):
        p.predict([np.nan])
    with pytest.raises(ValueError):
        p.update([1.0, np.inf])
    with pytest.raises(ValueError):
        p.update(np.ones((2, 2)))
    with pytest.raises(ValueError):
        cls().fit(np.ones(100), float("nan"))


def test_clone_gives_unfitted_copy_with_same_params():
    p = SineSummationPredictor(n_sines=7, mode="paper", rmse_tol=0.01)
    p.fit(np.sin(np.arange(400) / 5.0), FS)
    q = clone(p)
    assert q.get_params() == p.get_params()
    assert not q.is_fitted and p.is_fitted
    assert p.clone().get_params()["n_sines"] == 7
    with pytest.raises(ValueError):
        p.set_params(bogus=1)
    with pytest.raises(ValueError):
        clone(object())
