"""ARPredictor's long memory: the order rule, stabilisation, real-time state updates, bad input,
and its guards (issue 24): the bounded forecast, level shifts, detrending.

Also here:

* ARPredictor on known processes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import predictor.ar as ar_module
from predictor import (
    ARPredictor,
    NotFittedError,
    WindowMeanPredictor,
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
    assert params["bound_factor"] == 1.5 and params["shift_threshold"] == 1.0
    assert params["shift_window_s"] == 20.0 and params["detrend"] is False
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
    assert p.order_ == max(1, n_d // 8) < 150  # one coefficient per 8 decimated samples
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


# ------------------------------------------------------------------------------- guards (issue 24)
def _swell(n, seed=0, k=8, noise=0.05):
    """``k`` sines of 8-14 s periods (Rayleigh amplitudes) plus seeded noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    periods, amps = rng.uniform(8, 14, k), rng.rayleigh(1, k)
    y = sum(a * np.sin(2 * np.pi * t / T + rng.uniform(0, 6)) for a, T in zip(amps, periods,
                                                                              strict=True))
    return y + noise * rng.standard_normal(n)


def _resonant(n, seed=0, period=10.0, zeta=0.05):
    """White noise through a resonance of ``period`` and damping ``zeta`` (a continuous
    spectrum, unlike the sums of sines), unit variance."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    w = 2 * np.pi / period / FS
    r = np.exp(-zeta * w)
    den = [1.0, -2 * r * np.cos(w * np.sqrt(1 - zeta**2)), r * r]
    x = lfilter([1.0], den, rng.standard_normal(n + 4000))[4000:]
    return x / np.std(x)


def _skill_10s(make, y, window_s, origins_s):
    """10 s skill of fresh fits against the 50 s window mean at the same origins."""
    w, err, ref = int(window_s * FS), [], []
    for o in (origins_s * FS).astype(int):
        truth = y[o + int(10 * FS)]
        err.append(make().fit(y[o - w + 1 : o + 1], FS).predict([10.0])[0] - truth)
        ref.append(np.mean(y[o - int(50 * FS) + 1 : o + 1]) - truth)
    return 1.0 - rmse(np.array(err), 0.0) / rmse(np.array(ref), 0.0)


def _through_a_step(make, step_s=620.0, size=2.0, after_s=50.0, seed=0):
    """Fit on 600 s, then ``update`` every 0.5 s through a ``size``-std level step at
    ``step_s`` and ``after_s`` beyond: RMS error / std per lead 1..20 s over the origins after
    the step, whether every forecast was finite, the predictor and the pre-step std."""
    n = int((step_s + after_s + 21) * FS)
    y = _swell(n, seed)
    sig = np.std(y[: int(step_s * FS)])
    y = y + size * sig * (np.arange(n) / FS >= step_s)
    leads = np.arange(1.0, 21.0)
    end = int(600 * FS)
    p = make().fit(y[:end], FS)
    errs, finite = [], True
    while end <= int((step_s + after_s) * FS):
        p.update(y[end : end + 10])
        end += 10
        if end - 1 >= step_s * FS:
            f = p.predict(leads)
            finite &= bool(np.all(np.isfinite(f)) and np.all(np.isfinite(p.predict(leads, 1))))
            errs.append(f - y[end - 1 + (leads * FS).astype(int)])
    return np.sqrt(np.mean(np.array(errs) ** 2, axis=0)) / sig, finite, p, sig


@pytest.mark.parametrize("step", [2.0, -2.0])
def test_forecast_error_stays_bounded_through_a_level_step(step):
    rel, finite, p, sig = _through_a_step(ARPredictor, size=step)
    assert finite
    assert np.all(rel < 3.0), rel  # at every lead 1..20 s (without the guards: up to 9 std)
    assert rel[0] < 0.5  # found within about 2 s, so the 1 s lead is soon right again
    ((t_shift, size),) = p.level_shifts_  # one shift, found where it was, of about its size
    assert 619.0 <= t_shift <= 620.5 and size == pytest.approx(step * sig, rel=0.2)


def test_forecasts_after_a_shift_are_damped_toward_the_level_until_it_settles():
    rel, _, _, _ = _through_a_step(ARPredictor, size=-2.0, seed=3)
    free, _, _, _ = _through_a_step(lambda: ARPredictor(shift_settle_s=None), size=-2.0, seed=3)
    assert rel.max() < 0.8 * free.max(), (rel, free)  # the damping is what brings it down
    y = _swell(int(700 * FS), seed=4)
    y = y + 2.0 * np.std(y) * (np.arange(y.size) / FS >= 610.0)
    n = int(600 * FS)
    p = ARPredictor(shift_settle_s=10.0).fit(y[:n], FS)
    q = ARPredictor(shift_settle_s=None).fit(y[:n], FS)
    end, leads, seen = n, np.array([1.0, 5.0, 20.0]), []
    while end < int(640 * FS):
        p.update(y[end : end + 10])
        q.update(y[end : end + 10])
        end += 10
        if p.level_shifts_:
            age = p.cutoff_ - p.level_shifts_[0][0]
            dp, dq = np.abs(p.predict(leads) - p.mean_), np.abs(q.predict(leads) - q.mean_)
            seen.append(age)
            if age < 5.0:  # young: the long leads fall back to the level, the short ones less
                assert dp[2] <= 1e-3 * dq[2] + 1e-12 and dp[0] > 0.05 * dq[0]
            elif age > 10.5:  # settled: the state was never touched, the forecasts are q's
                np.testing.assert_array_equal(p.predict(leads), q.predict(leads))
                np.testing.assert_array_equal(p.predict(leads, 1), q.predict(leads, 1))
    assert min(seen) < 5.0 and max(seen) > 10.5 and len(p.level_shifts_) == 1
    with pytest.raises(ValueError, match="shift_settle_s"):
        ARPredictor(shift_settle_s=0.0).fit(y[:n], FS)


def test_refit_after_a_level_shift_equals_a_fresh_fit_on_the_part_after_it():
    y = _swell(int(700 * FS), seed=1)
    y = y + 2.0 * np.std(y) * (np.arange(y.size) / FS >= 610.0)
    p = ARPredictor().fit(y[: int(600 * FS)], FS)
    end, refits = int(600 * FS), p.n_refits_
    while p.order_ == 150 and end < int(680 * FS):  # to the refit on the part after the shift
        refits = p.n_refits_
        p.update(y[end : end + 10])
        end += 10
    assert p.order_ < 150 and p.n_refits_ == refits + 1 and len(p.level_shifts_) == 1
    since = int(round((p.cutoff_ - p.level_shifts_[0][0]) * FS)) + 1
    assert since >= ar_module.SHIFT_REFIT_MIN_S * FS
    fresh = ARPredictor().fit(p.window_[-since:], FS)
    assert fresh.order_ == p.order_ == (since // 8) // 8
    leads = np.linspace(0, 20, 41)
    for deriv in (0, 1):
        np.testing.assert_array_equal(p.predict(leads, deriv), fresh.predict(leads, deriv))


def test_stationary_motion_in_real_time_detects_no_shift_and_is_unbounded():
    y = _sea(int(700 * FS), seed=11)
    n = int(600 * FS)
    a = ARPredictor(refit_every_s=25.0).fit(y[:n], FS)
    b = ARPredictor(refit_every_s=25.0, bound_factor=None, shift_threshold=None).fit(y[:n], FS)
    leads = np.linspace(0, 30, 61)
    for k in range(0, int(100 * FS), 10):
        a.update(y[n + k : n + k + 10])
        b.update(y[n + k : n + k + 10])
        if k % 100 == 0:
            np.testing.assert_array_equal(a.predict(leads), b.predict(leads))
    assert a.level_shifts_ == [] and a.n_refits_ == b.n_refits_


def test_a_runaway_forecast_falls_back_toward_the_level_on_one_smooth_curve():
    n = int(600 * FS)
    y = _swell(n + int(6 * FS), seed=2)
    y[n:] += 2.0 * np.std(y[:n])  # a step the coefficients never saw, 6 s before the cutoff
    free = ARPredictor(refit_every_s=None, bound_factor=None, shift_threshold=None).fit(y[:n], FS)
    p = ARPredictor(refit_every_s=None, shift_threshold=None).fit(y[:n], FS)
    free.update(y[n:])
    p.update(y[n:])
    assert p.bound_ == pytest.approx(1.5 * np.max(np.abs(y[:n] - np.mean(y[:n]))))
    lt = np.linspace(0.0, 200.0, 2001)
    dev_free = np.abs(free.predict(lt) - free.mean_)
    dev = np.abs(p.predict(lt) - p.mean_)
    assert dev_free.max() > 3.0 * p.bound_  # the runaway the bound is for
    assert dev.max() <= 1.02 * p.bound_  # within the bound (up to the spline between nodes)
    assert dev[lt > 100.0].max() < 0.25 * p.bound_  # and back toward the level
    h, mid = 1e-4, np.linspace(0.3, 150.0, 200)
    np.testing.assert_allclose(p.predict(mid, 1),
                               (p.predict(mid + h) - p.predict(mid - h)) / (2 * h), atol=1e-5)


def test_short_window_order_keeps_skill_on_a_continuous_spectrum():
    y = _resonant(int(400 * FS), seed=3)
    org = np.arange(60.0, 380.0, 4.0)
    assert _skill_10s(ARPredictor, y, 50.0, org) >= 0.0  # +0.12; order (n_d - 1) // 3: -0.08


def test_trend_keeps_the_skill_positive_on_a_short_window():
    y = _resonant(int(400 * FS), seed=3)
    y = y + np.std(y) * np.arange(y.size) / FS / 100.0  # 1 std per 100 s
    org = np.arange(60.0, 380.0, 4.0)
    assert _skill_10s(ARPredictor, y, 50.0, org) >= 0.0  # default: +0.17; was -0.06
    assert _skill_10s(lambda: ARPredictor(detrend=True), y, 50.0, org) >= 0.0


def test_detrend_extrapolates_the_line_with_consistent_derivatives():
    t = np.arange(int(600 * FS)) / FS
    line = 0.02 * t - 3.0
    y = _swell(t.size, seed=4) + line
    p = ARPredictor(detrend=True, refit_every_s=None).fit(y, FS)
    assert p.slope_ == pytest.approx(0.02, abs=2e-3)
    assert p.mean_ == pytest.approx(line[-1], abs=0.3)  # the line's value at the cutoff
    lt = np.linspace(0.5, 25.0, 40)
    h = 1e-4
    np.testing.assert_allclose(p.predict(lt, 1), (p.predict(lt + h) - p.predict(lt - h)) / (2 * h),
                               atol=1e-5)
    np.testing.assert_allclose(p.predict(lt, 2),
                               (p.predict(lt + h, 1) - p.predict(lt - h, 1)) / (2 * h), atol=1e-4)
    # real time: shifted and recomputed states agree bit for bit, the line moves with the cutoff
    q = ARPredictor(detrend=True, refit_every_s=None).fit(y, FS)
    extra = _swell(32, seed=5) + 0.02 * (t[-1] + np.arange(1, 33) / FS) - 3.0
    p.update(extra[:16]).update(extra[16:])
    q.update(extra[:10]).update(extra[10:])
    np.testing.assert_array_equal(p.predict(lt), q.predict(lt))
    assert p.predict([0.0])[0] == pytest.approx(extra[-1], abs=0.3)


def test_guard_hyperparameters_are_validated():
    y = _sea(2000)
    for kw, name in (({"bound_factor": 0.0}, "bound_factor"),
                     ({"bound_factor": "big"}, "bound_factor"),
                     ({"shift_threshold": -1.0}, "shift_threshold"),
                     ({"shift_threshold": float("inf")}, "shift_threshold"),
                     ({"shift_window_s": 0}, "shift_window_s"),
                     ({"detrend": "yes"}, "detrend"), ({"detrend": 1}, "detrend")):
        with pytest.raises(ValueError, match=name):
            ARPredictor(**kw).fit(y, FS)
    p = ARPredictor(bound_factor=None, shift_threshold=None).fit(y, FS)
    assert p.bound_ == np.inf and p.level_shifts_ == [] and p.slope_ == 0.0


# ------------------------------------------------------------------- cheaper updates, same bits
def test_step_gate_proves_no_step_beyond_the_limit_and_is_tight():
    from predictor._ar_guard import no_step_beyond, shift_start_residuals, step_responses

    rng = np.random.default_rng(5)
    for _ in range(60):
        p, k = int(rng.integers(1, 30)), int(rng.integers(2, 60))
        coef = rng.normal(0, 0.3, p) / np.sqrt(p)
        g, den = step_responses(coef, k)
        min_len = int(rng.integers(1, k + 1))
        last = k - min_len
        r = rng.standard_normal(k) * 10.0 ** rng.uniform(-3, 3)  # limits below and above 1
        r[rng.integers(0, last + 1) :] += rng.normal(0, 5) * float(np.std(r))  # a step
        sizes = np.abs(g @ r)[: last + 1] / den[: last + 1]
        bound = float(np.sqrt(r @ r / den[: last + 1].min()))
        assert sizes.max() <= bound * (1 + 1e-12)  # Cauchy-Schwarz
        for limit in (0.5 * sizes.max(), 0.999 * sizes.max(), sizes.max(), 0.999 * bound):
            if no_step_beyond(r, den, min_len, limit):  # never claims what the test disproves
                assert not abs(shift_start_residuals(r, (g, den), min_len)[1]) > limit
        # tight: proved just above the bound (the min over the starts the test may choose)
        assert no_step_beyond(r, den, min_len, 1.001 * bound)
        assert not no_step_beyond(r, den, min_len, 0.999 * bound)


def test_the_gate_skips_the_step_test_on_stationary_motion_but_not_through_a_step(monkeypatch):
    calls = []
    real = ar_module.shift_start_residuals
    monkeypatch.setattr(ar_module, "shift_start_residuals",
                        lambda *a: calls.append(1) or real(*a))
    y = _swell(int(300 * FS), seed=3)
    n = int(200 * FS)
    p = ARPredictor(history_s=200.0).fit(y[:n], FS)
    for end in range(n, n + int(30 * FS), 10):
        p.update(y[end : end + 10])
    assert calls == [] and p.level_shifts_ == []  # 60 updates, each proved step-free
    y = y + 2.0 * np.std(y[:n]) * (np.arange(y.size) / FS >= 240.0)
    for end in range(n + int(30 * FS), n + int(50 * FS), 10):
        p.update(y[end : end + 10])
    assert calls and len(p.level_shifts_) == 1  # the step reached the test and was found


def _scratch_blocks(self, y, nb):
    d = self.decimation_
    return y[y.size - nb * d :].reshape(nb, d).mean(axis=1)


def _scratch_residuals(self, x, k):
    from predictor._ar_guard import one_step_residuals

    return one_step_residuals(x, self.coef_, k)


@pytest.mark.parametrize("params", [{"refit_every_s": 2.0, "history_s": 200.0},
                                    {"detrend": True, "history_s": 200.0},
                                    {"history_s": 50.0}])
def test_reused_blocks_and_residuals_equal_from_scratch_ones_bit_for_bit(params, monkeypatch):
    y = _swell(int(700 * FS), seed=4)
    y = y + 2.0 * np.std(y) * (np.arange(y.size) / FS >= 625.0)  # shift tests, corrections
    n = int(params.get("history_s", 600.0) * FS)
    sizes = [10, 10, 7, 8, 16, 10, 3, 10, 24, 1]
    leads = np.linspace(0, 20, 41)

    def run():
        start = int(600 * FS) - n  # every window ends at 600 s: forecasts over 600-640 s
        p = ARPredictor(**params).fit(y[start : start + n], FS)
        out, end = [], start + n
        for i in range(int(40 * FS) // 10):
            m = sizes[i % len(sizes)]
            p.update(y[end : end + m])
            end += m
            out += [p.predict(leads, 0), p.predict(leads, 1)]
        return np.concatenate(out), p.level_shifts_

    seen = []  # every residual vector the step test is given
    real = ar_module.no_step_beyond
    monkeypatch.setattr(ar_module, "no_step_beyond", lambda r, *a: seen.append(r.copy())
                        or real(r, *a))
    memo_out, memo_shifts = run()
    memo_seen, seen[:] = list(seen), []
    monkeypatch.setattr(ARPredictor, "_raw_blocks", _scratch_blocks)
    monkeypatch.setattr(ARPredictor, "_step_residuals", _scratch_residuals)
    scratch_out, scratch_shifts = run()
    np.testing.assert_array_equal(memo_out, scratch_out)
    assert memo_shifts == scratch_shifts and len(memo_shifts) == 1
    assert len(memo_seen) == len(seen) > 20
    for a, b in zip(memo_seen, seen, strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_bound_scales_a_forecast_just_beyond_it_and_leaves_one_within_it():
    from predictor._ar_guard import bound_deviation

    dev = np.array([0.5, -1.2, 0.3, 2.0])
    out, moved = bound_deviation(dev, 1.0)
    assert moved and out[0] == 0.5
    np.testing.assert_allclose(out[1:], dev[1:] * np.array([1 / 1.44, 1 / 1.44, 1 / 4.0]))
    out, moved = bound_deviation(dev, 2.0)  # within the bound (at it): returned as is
    assert out is dev and not moved


def test_the_spline_between_the_nodes_is_the_natural_cubic_spline_through_them():
    from scipy.interpolate import CubicSpline

    y = _sea(int(200 * FS), seed=12)
    p = ARPredictor(history_s=200.0).fit(y, FS)
    d, dt = p.decimation_, p.decimation_ / FS
    lag = (d - 1) / (2 * FS)
    hist = y[y.size - 16 * d :].reshape(16, d).mean(axis=1)  # the history nodes
    j = np.arange(1, 40)
    leads = np.concatenate([j * dt - lag, [20.0]])  # the forecast nodes (one call: one curve)
    nodes = np.concatenate([hist, p.predict(leads)[:-1]])
    t = np.concatenate([(np.arange(16) - 15) * dt - lag, j * dt - lag])
    mid = (j[:30] - 0.37) * dt - lag
    spline = CubicSpline(t, nodes, bc_type="natural")
    # the model's curve continues beyond the 39 nodes used here; the natural end's influence
    # decays by 0.268 per node, so 9 nodes from the end it is below 1e-5 of the curve
    for deriv in (0, 1):
        np.testing.assert_allclose(p.predict(np.concatenate([mid, [20.0]]), deriv)[:-1],
                                   spline(mid, deriv), rtol=0, atol=1e-4 * np.std(y))


def test_predict_many_equals_each_predictors_predict_bit_for_bit():
    y = _sea(int(700 * FS), seed=21)
    n = int(600 * FS)
    plain = ARPredictor().fit(y[:n], FS)
    trend = ARPredictor(detrend=True).fit(y[:n] + 0.01 * np.arange(n) / FS, FS)
    short = ARPredictor().fit(np.full(40, 2.0), FS)  # a fallback: the window mean
    mean = WindowMeanPredictor().fit(y[:n], FS)  # another class: its own predict
    preds = [plain, trend, short, mean]
    leads = np.linspace(0.0, 30.0, 301).reshape(7, 43)
    for k in range(3):
        out = ARPredictor.predict_many(preds, leads, (0, 1, 2))
        assert out.shape == (3, 4, 7, 43)
        for i, p in enumerate(preds):
            for j, d in enumerate((0, 1, 2)):
                np.testing.assert_array_equal(out[j, i], p.predict(leads, d))
        assert np.ptp(out[0, 0]) > 0.1 and np.all(out[0, 2] == 2.0) and np.all(out[1, 2] == 0)
        for p in (plain, trend):
            p.update(y[n + 10 * k : n + 10 * (k + 1)])
    assert ARPredictor.predict_many([plain], [], (0, 1)).shape == (2, 1, 0)
    with pytest.raises(NotFittedError, match="predictor 1"):
        ARPredictor.predict_many([plain, ARPredictor()], [1.0])
    with pytest.raises(ValueError, match="lead_times_s"):
        ARPredictor.predict_many([plain], [-1.0])
    with pytest.raises(ValueError, match="derivative"):
        ARPredictor.predict_many([plain], [1.0], (3,))
