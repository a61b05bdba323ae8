"""ARPredictor's long memory: the order rule, stabilisation, real-time state updates, bad input.

Also here:

* ARPredictor on known processes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from predictor import (
    ARPredictor,
    clone,
    rmse,
)
from predictor.ar import HUGE_DATA, MAX_LEAD_S, schur_stable, stabilize

FS = 20.0


def _sea(n, fs=FS, seed=0, k=40):
    """``k`` random swell components of 6-16 s periods plus noise (a stand-in for ship motion)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    periods, amps = rng.uniform(6, 16, k), rng.rayleigh(1, k) / np.sqrt(k)
    y = sum(a * np.sin(2 * np.pi * t / T + rng.uniform(0, 6)) for a, T in zip(amps, periods,
                                                                              strict=True))
    return y + 0.05 * rng.standard_normal(n)


def _coef_from_roots(roots):
    return -np.real(np.poly(roots))[1:]


def _roots(coef):
    return np.roots(np.concatenate([[1.0], -np.asarray(coef)]))


# ------------------------------------------------------------------------------- memory rule
def test_defaults_and_params_are_plain_values():
    p = ARPredictor()
    params = p.get_params()
    assert params["memory_s"] == 60.0 and params["history_s"] == 600.0
    assert params["stable_radius"] == 0.999 and params["stabilize"] == "outside"
    assert params["refit_every_s"] == 10.0
    json.dumps(params)
    assert clone(p).get_params() == params
    assert p.history_s == 600.0  # the attribute the environment reads


@pytest.mark.parametrize(("memory_s", "rate", "d", "order"),
                         [(60.0, 2.5, 8, 150), (30.0, 2.5, 8, 75), (60.0, 2.0, 10, 120)])
def test_order_is_memory_times_decimated_rate(memory_s, rate, d, order):
    p = ARPredictor(memory_s=memory_s, fit_rate_hz=rate).fit(_sea(int(600 * FS)), FS)
    assert p.decimation_ == d and p.order_ == order


@pytest.mark.parametrize("window_s", [50.0, 20.0, 5.0, 1.6])
def test_short_window_caps_the_order_and_still_forecasts(window_s):
    y = _sea(int(window_s * FS))
    p = ARPredictor().fit(y, FS)  # 60 s of memory asked for, never raises
    n_d = y.size // p.decimation_
    assert p.order_ == (n_d - 1) // 3 < 150
    out = p.predict(np.linspace(0, 30, 61))
    assert np.all(np.isfinite(out)) and p.fallback_ is None
    p.update(_sea(30, seed=1))
    assert np.all(np.isfinite(p.predict([1.0, 10.0], derivative=1)))


def test_fixed_order_the_window_cannot_hold_raises():
    with pytest.raises(ValueError, match="order=150 needs at least 451 decimated samples"):
        ARPredictor(order=150).fit(_sea(int(50 * FS)), FS)


def test_long_memory_beats_short_memory_on_a_multi_component_swell():
    y = _sea(int(1000 * FS), seed=3)
    leads = np.arange(1.0, 21.0)
    rel = {}
    for memory in (10.0, 60.0):
        errs = []
        for o in range(int(600 * FS), int(950 * FS), int(35 * FS)):
            p = ARPredictor(memory_s=memory).fit(y[o - int(600 * FS) + 1 : o + 1], FS)
            errs.append(p.predict(leads) - y[o + (leads * FS).astype(int)])
        rel[memory] = np.sqrt(np.mean(np.array(errs) ** 2, axis=0)) / np.std(y)
    assert rel[60.0][9] < 0.75 * rel[10.0][9] and rel[60.0][9] < 0.6  # at 10 s
    assert np.all(rel[60.0][4:] < rel[10.0][4:])  # from 5 s on


# ------------------------------------------------------------------------------- stabilisation
def test_outside_mode_moves_only_the_roots_outside_the_circle():
    inside = [0.9 * np.exp(1j * 1.2), 0.9 * np.exp(-1j * 1.2), 0.5, 0.97 * np.exp(0.4j),
              0.97 * np.exp(-0.4j)]
    outside = [1.05 * np.exp(0.3j), 1.05 * np.exp(-0.3j), -1.02]
    coef = _coef_from_roots(inside + outside)
    new, moved, max_root = stabilize(coef, 0.99, "outside")
    assert moved and max_root == pytest.approx(1.05)
    r = _roots(new)
    expect = np.array(inside + [z * 0.99 / abs(z) for z in outside])
    # every expected root is found, the inside ones untouched, the outside ones at 0.99
    for z in expect:
        assert np.min(np.abs(r - z)) < 1e-9
    assert np.max(np.abs(r)) == pytest.approx(0.99)


def test_outside_mode_leaves_roots_between_the_radius_and_the_unit_circle():
    """Only roots on or outside the unit circle move: a stable root above ``stable_radius``
    (here 0.995 > 0.99) is the fit's own and stays where it is."""
    between = [0.995 * np.exp(0.7j), 0.995 * np.exp(-0.7j)]
    outside = [1.04]
    new, moved, _ = stabilize(_coef_from_roots(between + outside), 0.99, "outside")
    r = _roots(new)
    assert moved
    for z in [*between, 0.99]:
        assert np.min(np.abs(r - z)) < 1e-9


def test_outside_mode_leaves_a_stable_fit_alone_and_scale_mode_scales_every_root():
    inside = [0.999 * np.exp(0.5j), 0.999 * np.exp(-0.5j), 0.6]
    coef = _coef_from_roots(inside)
    same, moved, max_root = stabilize(coef, 0.995, "outside")
    assert not moved and np.isnan(max_root)
    np.testing.assert_array_equal(same, coef)
    scaled, moved, max_root = stabilize(coef, 0.995, "scale")
    assert moved and max_root == pytest.approx(0.999)
    np.testing.assert_allclose(np.sort(np.abs(_roots(scaled))),
                               np.sort(np.abs(inside)) * 0.995 / 0.999, atol=1e-12)
    unchanged, moved, _ = stabilize(coef, 0.9995, "scale")
    assert not moved
    np.testing.assert_array_equal(unchanged, coef)


def test_radius_parameter_of_the_predictor():
    y = np.exp(0.01 * np.arange(400))  # explosive growth: the LS root is outside the circle
    for radius in (0.999, 0.98):
        p = ARPredictor(order=3, fit_rate_hz=FS, stable_radius=radius).fit(y, FS)
        assert p.stabilized_ and p.max_root_ > 1.0
        mags = np.abs(_roots(p.coef_))
        assert np.max(mags) < 1.0 and np.min(np.abs(mags - radius)) < 1e-9
        assert np.all(np.isfinite(p.predict([MAX_LEAD_S])))
    with pytest.raises(ValueError, match="stable_radius"):
        ARPredictor(stable_radius=1.2).fit(y, FS)
    with pytest.raises(ValueError, match="stabilize"):
        ARPredictor(stabilize="reflect").fit(y, FS)


def test_schur_test_agrees_with_the_roots():
    rng = np.random.default_rng(5)
    for _ in range(200):
        k = rng.integers(1, 12)
        roots = rng.uniform(0.3, 1.2, k) * np.exp(1j * rng.uniform(0, np.pi, k))
        coef = _coef_from_roots(np.concatenate([roots, roots.conj()]))
        for radius in (1.0, 0.95):
            assert schur_stable(coef, radius) == bool(np.max(np.abs(_roots(coef))) < radius)


# ------------------------------------------------------------------------------- real time
def _manual_forecast(p, window, steps):
    """AR recursion of ``p``'s coefficients on the end-aligned block means of ``window``."""
    d = p.decimation_
    nb = window.size // d
    x = list(window[window.size - nb * d :].reshape(nb, d).mean(axis=1) - p.mean_)
    for _ in range(steps):
        x.append(float(np.dot(p.coef_, x[::-1][: p.order_])))
    return np.array(x[nb:]) + p.mean_


@pytest.mark.parametrize("chunk", [10, 16, 3, 1000])
def test_state_updates_equal_a_from_scratch_decimation(chunk):
    y = _sea(int(600 * FS), seed=2)
    n = int(200 * FS)
    p = ARPredictor(refit_every_s=None).fit(y[:n], FS)
    coef = p.coef_.copy()
    end = n
    for _ in range(7):
        p.update(y[end : end + chunk])
        end += chunk
    np.testing.assert_array_equal(p.coef_, coef)  # no refit
    assert p.n_refits_ == 1
    d = p.decimation_
    lag = (d - 1) / (2 * FS)
    steps = np.arange(1, 40)
    leads = steps * d / FS - lag  # the forecast nodes
    expect = _manual_forecast(p, y[end - n : end], steps.size)
    np.testing.assert_allclose(p.predict(leads), expect, rtol=0, atol=1e-9)


def test_shifted_and_recomputed_states_are_bit_identical():
    y = _sea(int(300 * FS), seed=4)
    n = int(200 * FS)
    a = ARPredictor(refit_every_s=None).fit(y[:n], FS)
    b = ARPredictor(refit_every_s=None).fit(y[:n], FS)
    a.update(y[n : n + 16])  # a multiple of the decimation: block means shift
    b.update(y[n : n + 10]).update(y[n + 10 : n + 16])  # not: the tail is recomputed
    leads = np.linspace(0, 30, 301)
    for deriv in (0, 1, 2):
        np.testing.assert_array_equal(a.predict(leads, deriv), b.predict(leads, deriv))


def test_refits_follow_refit_every_s_and_equal_fresh_fits():
    y = _sea(int(300 * FS), seed=6)
    n = int(200 * FS)
    p = ARPredictor(refit_every_s=5.0).fit(y[:n], FS)
    step = int(0.5 * FS)
    for k in range(25):  # 12.5 s of updates: refits after 5 s and 10 s
        p.update(y[n + k * step : n + (k + 1) * step])
    assert p.n_refits_ == 3
    # right after a refit the forecast is a fresh fit's on the same window
    q = ARPredictor(refit_every_s=5.0).fit(y[:n], FS)
    for k in range(20):
        q.update(y[n + k * step : n + (k + 1) * step])
    fresh = ARPredictor().fit(q.window_, FS)
    leads = np.linspace(0, 20, 41)
    np.testing.assert_array_equal(q.predict(leads), fresh.predict(leads))


def test_same_calls_give_bit_identical_forecasts():
    y = _sea(int(400 * FS), seed=7)
    runs = []
    for _ in range(2):
        p = ARPredictor(refit_every_s=3.0).fit(y[: int(200 * FS)], FS)
        out = []
        for k, size in enumerate([10, 7, 13, 10, 40, 1, 200] * 6):
            start = int(200 * FS) + 300 * k
            p.update(y[start : start + size])
            out.append(p.predict(np.linspace(0, 25, 51), k % 3))
        runs.append(np.concatenate(out))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_derivatives_are_those_of_the_forecast_curve():
    p = ARPredictor().fit(_sea(int(600 * FS), seed=8), FS)
    lt = np.linspace(0.3, 25, 40)
    h = 1e-4
    d1 = (p.predict(lt + h) - p.predict(lt - h)) / (2 * h)
    d2 = (p.predict(lt + h, 1) - p.predict(lt - h, 1)) / (2 * h)
    np.testing.assert_allclose(p.predict(lt, 1), d1, atol=1e-6)
    np.testing.assert_allclose(p.predict(lt, 2), d2, atol=1e-5)


def test_a_longer_request_does_not_change_earlier_leads():
    p = ARPredictor().fit(_sea(int(600 * FS), seed=9), FS)
    short = p.predict(np.linspace(0, 10, 21))
    p.predict([3000.0])
    np.testing.assert_allclose(p.predict(np.linspace(0, 10, 21)), short, rtol=0, atol=1e-12)


# ------------------------------------------------------------------------------- bad input
def test_lead_times_outside_the_bound_raise():
    p = ARPredictor().fit(_sea(int(100 * FS)), FS)
    for bad in ([-0.1], [MAX_LEAD_S + 1.0], [1e7], [1.0, -3.0]):
        with pytest.raises(ValueError, match="MAX_LEAD_S"):
            p.predict(bad)
    out = p.predict([0.0, MAX_LEAD_S])
    assert np.all(np.isfinite(out))
    assert p.predict(np.empty(0)).shape == (0,)


@pytest.mark.parametrize("scale", [1e155, 1e300, 1.7e308])
def test_huge_data_falls_back_to_the_window_mean(scale):
    rng = np.random.default_rng(0)
    y = scale * rng.uniform(-1, 1, 2000)
    p = ARPredictor().fit(y, FS)
    assert p.fallback_ is not None and "HUGE_DATA" in p.fallback_
    out = p.predict(np.linspace(0, 30, 31))
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(out, np.mean(y / scale) * scale, rtol=1e-12)
    np.testing.assert_array_equal(p.predict([1.0, 5.0], derivative=1), 0.0)
    assert np.isfinite(p.fit_rmse_)
    # normal data again: the next update refits and leaves the fallback
    p.update(_sea(2000))
    assert p.fallback_ is None and np.all(np.isfinite(p.predict([1.0])))


def test_data_just_below_the_huge_bound_fits_normally():
    y = HUGE_DATA / 10 * _sea(4000)
    p = ARPredictor().fit(y, FS)
    assert p.fallback_ is None
    assert np.all(np.isfinite(p.predict(np.linspace(0, 30, 31), derivative=2)))


def test_invalid_hyperparameters_name_themselves():
    y = _sea(2000)
    for kw, name in (({"memory_s": 0}, "memory_s"), ({"history_s": -1.0}, "history_s"),
                     ({"refit_every_s": -1.0}, "refit_every_s"),
                     ({"fit_rate_hz": float("nan")}, "fit_rate_hz"), ({"ridge": -1}, "ridge")):
        with pytest.raises(ValueError, match=name):
            ARPredictor(**kw).fit(y, FS)


def _ar2(n, a1, a2, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros(n + 200)
    e = rng.standard_normal(n + 200)
    for t in range(2, n + 200):
        x[t] = a1 * x[t - 1] + a2 * x[t - 2] + e[t]
    return x[200:]


def test_ar_recovers_known_process():
    x = _ar2(4000, 1.5, -0.8, seed=1)
    p = ARPredictor(order=2, fit_rate_hz=1.0).fit(x, 1.0)
    np.testing.assert_allclose(p.coef_, [1.5, -0.8], atol=0.03)
    assert p.fit_rmse_ == pytest.approx(1.0, abs=0.05)
    assert p.decimation_ == 1 and not p.stabilized_


def test_ar_forecast_of_noise_free_recursion_is_exact():
    x = _ar2(500, 1.5, -0.8, seed=2)
    p = ARPredictor(order=2, fit_rate_hz=1.0).fit(x[:400], 1.0)
    # one step ahead on the decimated grid: a1 x_{t-1} + a2 x_{t-2} (spline passes through nodes)
    expect = p.mean_ + p.coef_ @ (x[399:397:-1] - p.mean_)
    assert p.predict([1.0])[0] == pytest.approx(expect, rel=1e-9)


def test_ar_derivatives_match_numerical():
    t = np.arange(1000) / FS
    y = np.sin(0.6 * t) + 0.4 * np.sin(1.1 * t + 1)
    p = ARPredictor().fit(y, FS)
    lt = np.linspace(0.5, 15, 30)
    h = 1e-4
    d1 = (p.predict(lt + h) - p.predict(lt - h)) / (2 * h)
    np.testing.assert_allclose(p.predict(lt, derivative=1), d1, atol=1e-5)
    # forecast of a clean two-sine signal is good
    truth = np.sin(0.6 * (t[-1] + lt)) + 0.4 * np.sin(1.1 * (t[-1] + lt) + 1)
    assert rmse(p.predict(lt), truth) < 0.2


def test_ar_update_with_refit_at_every_step_matches_fresh_fit():
    t = np.arange(1100) / FS
    y = np.sin(0.6 * t) + 0.2 * np.random.default_rng(4).standard_normal(t.size)
    p = ARPredictor(order=25, refit_every_s=0.0).fit(y[:1000], FS)
    for k in range(10):
        p.update(y[1000 + 10 * k : 1010 + 10 * k])
    fresh = ARPredictor(order=25, refit_every_s=0.0).fit(y[100:], FS)
    lt = np.linspace(0, 20, 21)
    np.testing.assert_array_equal(p.predict(lt), fresh.predict(lt))
    assert p.n_refits_ == 11


def test_ar_unstable_fit_is_stabilized():
    y = np.exp(0.01 * np.arange(400))  # explosive growth
    p = ARPredictor(order=3, fit_rate_hz=FS).fit(y, FS)
    assert np.all(np.abs(np.roots(np.concatenate([[1], -p.coef_]))) < 1.0)
    assert np.all(np.isfinite(p.predict(np.linspace(0, 100, 11))))


def test_ar_bad_input():
    with pytest.raises(ValueError, match="order"):
        ARPredictor(order=50).fit(np.random.default_rng(0).standard_normal(100), FS)
    with pytest.raises(ValueError, match="samples"):
        ARPredictor().fit(np.ones(10), FS)
    with pytest.raises(ValueError, match="one-dimensional"):
        ARPredictor().fit(np.ones((10, 10)), FS)
