"""predictor.base: the validation vocabulary every package uses (``check_positive``,
``check_nonneg``, ``check_finite``, ``check_in_range``) refuses what ``float()`` would silently
take and names the setting, the bound and the value; the shared behaviour of every predictor
(flat forecasts of a constant window, common errors, ``clone``), and a property test:
every predictor gives finite forecasts and derivatives on arbitrary windows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from predictor import (
    ARPredictor,
    NotFittedError,
    PersistencePredictor,
    ShrunkPredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
    clone,
)
from predictor.base import (
    MAX_LEAD_S,
    check_finite,
    check_in_range,
    check_lead_times,
    check_nonneg,
    check_positive,
)
from predictor.sine_summation import EXPLOSION_RATIO


@pytest.mark.parametrize("value", [True, False, np.bool_(True), "2", b"2", None, [1.0], "nan"])
def test_checks_refuse_non_numbers_naming_the_setting(value):
    for check in (check_positive, check_nonneg, check_finite):
        with pytest.raises(ValueError, match=r"^speed_kn must be a number"):
            check("speed_kn", value)
    with pytest.raises(ValueError, match=r"^speed_kn must be a number in \(0, 1\)"):
        check_in_range("speed_kn", value, 0, 1, low_open=True, high_open=True)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, -1.0, -1e-300])
def test_checks_refuse_non_finite_and_negative_values(value):
    for check in (check_positive, check_nonneg):
        with pytest.raises(ValueError, match="speed_kn must be a finite number"):
            check("speed_kn", value)


def test_zero_is_non_negative_but_not_positive():
    assert check_nonneg("x", 0) == 0.0
    with pytest.raises(ValueError, match="x must be a finite number > 0, got 0"):
        check_positive("x", 0)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_check_finite_refuses_only_non_finite_values(value):
    with pytest.raises(ValueError, match=r"^speed_kn must be a finite number, got"):
        check_finite("speed_kn", value)
    for fine in (-1e300, -1, 0, 2.5, np.float32(-0.5)):
        assert check_finite("x", fine) == float(fine)


@pytest.mark.parametrize("low_open, high_open, bound, inside, outside", [
    (False, False, r"in \[0, 1\]", [0, 0.5, 1], [-1e-12, 1 + 1e-12]),
    (True, True, r"in \(0, 1\)", [1e-12, 0.5, 1 - 1e-12], [0, 1]),
    (True, False, r"in \(0, 1\]", [1e-12, 1], [0, 1.5]),
    (False, True, r"in \[0, 1\)", [0, 1 - 1e-12], [-0.5, 1]),
])
def test_check_in_range_honours_each_bound(low_open, high_open, bound, inside, outside):
    for v in inside:
        assert check_in_range("c", v, 0, 1, low_open=low_open, high_open=high_open) == v
    for v in [*outside, math.nan, math.inf]:
        with pytest.raises(ValueError, match=rf"^c must be a finite number {bound}, got"):
            check_in_range("c", v, 0, 1, low_open=low_open, high_open=high_open)


def test_check_in_range_one_sided_bounds_read_as_comparisons():
    assert check_in_range("m", -5.0, high=1.0, high_open=True) == -5.0
    with pytest.raises(ValueError, match=r"^m must be a finite number < 1, got 1.0"):
        check_in_range("m", 1.0, high=1.0, high_open=True)
    with pytest.raises(ValueError, match=r"^m must be a finite number < 1, got -inf"):
        check_in_range("m", -math.inf, high=1.0, high_open=True)
    with pytest.raises(ValueError, match=r"^f must be a finite rate >= 2, got 1.5"):
        check_in_range("f", 1.5, low=2, what="rate")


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


def _every_builtin_predictor():
    return [ARPredictor(), WindowMeanPredictor(), PersistencePredictor(),
            SineSummationPredictor(), SineSummationPredictor(mode="paper", n_sines=2),
            ShrunkPredictor(PersistencePredictor(), (0.0, 10.0), (1.0, 0.5))]


@pytest.mark.parametrize("bad", [[-1e-9], [-5.0, 1.0], [1e300], [MAX_LEAD_S * (1 + 1e-12)],
                                 [0.0, 7200.0], -0.25, [[1.0], [-1.0]]])
def test_one_lead_rule_for_every_predictor(bad):
    # the AR's [0, MAX_LEAD_S], now every built-in predictor's (sine and persistence took
    # negative and 1e300 s leads)
    y = np.sin(np.arange(600) / 7.0)
    for p in _every_builtin_predictor():
        p.fit(y, FS)
        with pytest.raises(ValueError, match=r"lead_times_s must lie in \[0, MAX_LEAD_S=3600\]"):
            p.predict(bad)
        out = p.predict([0.0, 12.5, MAX_LEAD_S], derivative=1)
        assert out.shape == (3,) and np.all(np.isfinite(out))
    with pytest.raises(ValueError, match="MAX_LEAD_S"):
        check_lead_times(bad)
    np.testing.assert_array_equal(check_lead_times([[0.0, MAX_LEAD_S]]), [[0.0, MAX_LEAD_S]])
    assert check_lead_times(np.empty(0)).shape == (0,)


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


@st.composite
def windows(draw):
    n = draw(st.integers(min_value=80, max_value=400))
    seed = draw(st.integers(min_value=0, max_value=2**31 - 1))
    kind = draw(st.sampled_from(["noise", "sines", "steps", "spiky", "tiny", "huge"]))
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 20.0
    if kind == "noise":
        y = rng.standard_normal(n)
    elif kind == "sines":
        y = sum(rng.uniform(0.1, 3) * np.sin(rng.uniform(0.2, 5) * t + rng.uniform(0, 6))
                for _ in range(rng.integers(1, 6)))
    elif kind == "steps":
        y = np.repeat(rng.standard_normal(8), n // 8 + 1)[:n]
    elif kind == "spiky":
        y = np.zeros(n)
        y[rng.integers(0, n, 3)] = rng.uniform(-50, 50, 3)
    elif kind == "tiny":
        y = 1e-9 * rng.standard_normal(n) + 5.0
    else:
        y = 1e6 * rng.standard_normal(n)
    return np.asarray(y, dtype=np.float64)


@settings(max_examples=25, deadline=None)
@given(windows())
def test_forecasts_always_finite(y):
    leads = np.linspace(0.0, 30.0, 31)
    for p in (SineSummationPredictor(), SineSummationPredictor(n_sines=3, mode="paper",
                                                               max_iter=20),
              ARPredictor(), WindowMeanPredictor(), PersistencePredictor(),
              ShrunkPredictor(ARPredictor(), (0.0, 10.0), (1.0, 0.3))):
        p.fit(y, 20.0)
        for d in (0, 1, 2):
            out = p.predict(leads, derivative=d)
            assert np.all(np.isfinite(out))
        assert np.isfinite(p.fit_rmse_)
        p.update(y[:10])
        assert np.all(np.isfinite(p.predict(leads)))
    # the no-explosion guarantee: summed amplitude within EXPLOSION_RATIO x the largest deviation
    sine = SineSummationPredictor().fit(y, 20.0)
    dev = np.max(np.abs(y - y.mean()))
    assert np.sum(sine.amplitudes_) <= EXPLOSION_RATIO * dev + 1e-12
    assert np.all(np.abs(sine.predict(leads) - sine.offset_) <= np.sum(sine.amplitudes_) + 1e-9)


def test_check_predictor_names_what_the_contract_misses():
    from predictor.base import check_predictor

    class NoUpdate:
        def fit(self, y, fs):
            return self

        def predict(self, lead_times_s, derivative=0):
            return np.zeros(np.shape(lead_times_s))

    class NoDerivative(NoUpdate):
        def update(self, y_new):
            return self

        def predict(self, lead_times_s):
            return np.zeros(np.shape(lead_times_s))

    class Kwargs(NoDerivative):
        def predict(self, lead_times_s, **kw):
            return np.zeros(np.shape(lead_times_s))

    with pytest.raises(ValueError, match=r"predictor \(NoUpdate\) lacks the predictor "
                                         r"method\(s\) update"):
        check_predictor(NoUpdate())
    with pytest.raises(ValueError, match=r"predictor \(NoDerivative\)\.predict must take "
                                         r"derivative=0\|1"):
        check_predictor(NoDerivative())
    k = Kwargs()
    assert check_predictor(k) is k  # **kwargs can take derivative
    with pytest.raises(ValueError, match="base .* lacks the predictor method"):
        check_predictor(object(), "base")
