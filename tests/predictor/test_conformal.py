"""ConformalPredictor: coverage, the finite-sample rank, scaling, quantiles, storage, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from predictor import (
    ARPredictor,
    ConformalCalibration,
    ConformalPredictor,
    NotFittedError,
    SineSummationPredictor,
    WindowMeanPredictor,
    clone,
)
from predictor.conformal import (
    ResidualSet,
    base_description,
    calibration_from_residuals,
    collect_residuals,
    window_spread,
)

FS = 4.0


def ar2(n: int, seed: int, fs: float = FS, period_s: float = 10.0, r: float = 0.97) -> np.ndarray:
    """A resonant AR(2) process (a narrow-band sea-like signal) of unit innovations."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n + 500)
    w = 2 * np.pi / (period_s * fs)
    a1, a2 = 2 * r * np.cos(w), -r * r
    y = np.zeros(n + 500)
    for i in range(2, y.size):
        y[i] = a1 * y[i - 1] + a2 * y[i - 2] + e[i]
    return y[500:]


def _residual_set(residuals, spreads=None, base=None, window_s=10.0, leads=(1.0,), fs=FS):
    r = np.asarray(residuals, dtype=float)
    r = r.reshape(r.shape[0], -1)
    n = r.shape[0]
    return ResidualSet(
        lead_times_s=np.asarray(leads, dtype=float), predictions=np.zeros_like(r), truth=r,
        spreads=np.ones(n) if spreads is None else np.asarray(spreads, dtype=float),
        window_means=np.zeros(n), series_index=np.zeros(n, dtype=int), origins=np.arange(n),
        window_s=window_s, step_s=0.5, fs=(fs,),
        base=base_description(WindowMeanPredictor() if base is None else base))


# ------------------------------------------------------------------------------- coverage
def test_coverage_on_white_noise_is_the_nominal_one():
    """The window mean of i.i.d. noise: residuals nearly independent, so the tolerance is tight."""
    rng = np.random.default_rng(0)
    cal_y, test_y = rng.standard_normal(24000), rng.standard_normal(24000)
    leads = (1.0, 2.0, 5.0)
    cp = ConformalPredictor(WindowMeanPredictor(), window_s=10.0).calibrate([cal_y], FS, leads)
    rs = collect_residuals(WindowMeanPredictor(), [test_y], FS, leads, window_s=10.0)
    cal = cp.calibration_
    s = np.maximum(rs.spreads, cal.min_spread)[:, None]
    for c in (0.5, 0.8, 0.9, 0.95):
        hw = cal.halfwidth(leads, c)[None, :] * s
        inside = np.abs(rs.truth - rs.predictions) <= hw
        cov = inside.mean(axis=0)
        # ~12000 nearly independent origins: binomial sd <= 0.005
        np.testing.assert_allclose(cov, c, atol=0.02)


@pytest.mark.slow
def test_coverage_of_ar_forecasts_on_an_independent_realization():
    """AR(2) seas, the AR predictor in real-time mode: calibrate on one realization, 90 % of
    the other realization's truths inside the 90 % interval (correlated origins: wider bounds)."""
    leads = tuple(float(x) for x in range(1, 11))
    base = ARPredictor(history_s=100.0)
    cp = ConformalPredictor(base).calibrate([ar2(8000, 1)], FS, leads)
    rs = collect_residuals(base, [ar2(8000, 2)], FS, leads)
    cal = cp.calibration_
    assert cal.n_residuals == rs.n_origins  # same length series: the same origin count
    s = np.maximum(rs.spreads, cal.min_spread)[:, None]
    hw = cal.halfwidth(leads, 0.9)[None, :] * s
    cov = (np.abs(rs.truth - rs.predictions) <= hw).mean(axis=0)
    assert 0.86 <= cov.mean() <= 0.94
    assert np.all((cov > 0.82) & (cov < 0.97))
    # the same check with the interval of the unscaled calibration holds too
    cal_u = calibration_from_residuals(
        collect_residuals(base, [ar2(8000, 1)], FS, leads), scale=None)
    hw_u = cal_u.halfwidth(leads, 0.9)[None, :]
    cov_u = (np.abs(rs.truth - rs.predictions) <= hw_u).mean(axis=0)
    assert 0.86 <= cov_u.mean() <= 0.94


def test_wrapper_intervals_equal_the_vectorised_evaluation_along_a_record():
    """predict_interval of the wrapper run as the env runs it equals forecast -/+ s q computed
    from collect_residuals at the same origins (the benchmark's path)."""
    y = ar2(3000, 3)
    leads = np.array([0.5, 1.0, 2.5, 4.0])
    base = ARPredictor(history_s=60.0)
    cp = ConformalPredictor(base).calibrate([ar2(3000, 4)], FS, (0.0, 1.0, 2.0, 4.0))
    rs = collect_residuals(base, [y], FS, leads, max_duration_s=20.0)
    win, step = int(60 * FS), 2
    o0 = int(rs.origins[0])
    cp.fit(y[o0 - win + 1 : o0 + 1], FS)
    cal = cp.calibration_
    for i, o in enumerate(rs.origins):
        if i:
            cp.update(y[int(rs.origins[i - 1]) + 1 : int(o) + 1])
        low, high = cp.predict_interval(leads, 0.8)
        s = max(rs.spreads[i], cal.min_spread)
        np.testing.assert_allclose(cp.predict(leads), rs.predictions[i], rtol=0, atol=1e-12)
        hw = cal.halfwidth(leads, 0.8) * s
        np.testing.assert_allclose(low, rs.predictions[i] - hw, atol=1e-12)
        np.testing.assert_allclose(high, rs.predictions[i] + hw, atol=1e-12)
        assert cp.spread_ == pytest.approx(window_spread(y[o - win + 1 : o + 1]), rel=1e-12)
    assert np.all(np.diff(rs.origins) == step)


# ------------------------------------------------------------------------------- the rank
def test_finite_sample_correction_uses_rank_ceil_n_plus_1_c():
    cal = calibration_from_residuals(_residual_set(np.arange(1.0, 10.0)), scale=None)
    assert cal.n_residuals == 9
    # k = ceil(10 c): 0.8 -> 8, 0.85 -> 9, 0.9 -> 9; the plain 90 % quantile would be 8.2
    assert cal.halfwidth([1.0], 0.8)[0] == 8.0
    assert cal.halfwidth([1.0], 0.85)[0] == 9.0
    assert cal.halfwidth([1.0], 0.9)[0] == 9.0
    assert cal.halfwidth([1.0], 0.5)[0] == 5.0
    with pytest.raises(ValueError, match="coverage 0.95 needs at least 19 calibration residuals"):
        cal.halfwidth([1.0], 0.95)
    # signed quantiles: ceil((n + 1) q) at q >= 1/2, floor below, clipped to [1, n]
    signed = calibration_from_residuals(_residual_set(np.arange(-4.0, 5.0)), scale=None)
    np.testing.assert_array_equal(signed.quantile_ranks([0.0, 0.05, 0.1, 0.5, 0.9, 1.0]),
                                  [1, 1, 1, 5, 9, 9])
    np.testing.assert_array_equal(signed.quantiles([1.0], [0.1, 0.5, 0.9])[:, 0],
                                  [-4.0, 0.0, 4.0])


def test_compressed_tables_stay_close_to_the_exact_order_statistic():
    rng = np.random.default_rng(5)
    r = rng.standard_normal(5000)
    exact = calibration_from_residuals(_residual_set(r), scale=None, max_levels=10000)
    grid = calibration_from_residuals(_residual_set(r), scale=None, max_levels=200)
    assert exact.levels.size == 5001 and grid.levels.size == 201
    k = math.ceil(5001 * 0.9)
    assert exact.halfwidth([1.0], 0.9)[0] == np.sort(np.abs(r))[k - 1]
    assert grid.halfwidth([1.0], 0.9)[0] == pytest.approx(exact.halfwidth([1.0], 0.9)[0],
                                                          abs=0.02)
    np.testing.assert_allclose(grid.quantiles([1.0], [0.05, 0.5, 0.95])[:, 0],
                               exact.quantiles([1.0], [0.05, 0.5, 0.95])[:, 0], atol=0.03)


def test_leads_are_interpolated_linearly_and_never_extrapolated():
    r = np.stack([np.arange(1.0, 101.0), 3 * np.arange(1.0, 101.0)], axis=1)
    cal = calibration_from_residuals(_residual_set(r, leads=(2.0, 4.0)), scale=None)
    hw = cal.halfwidth([2.0, 3.0, 4.0], 0.5)
    np.testing.assert_allclose(hw, [51.0, 102.0, 153.0])  # k = ceil(101 / 2) = 51
    with pytest.raises(ValueError, match=r"within the calibrated leads \[2, 4\] s"):
        cal.halfwidth([1.0], 0.5)
    with pytest.raises(ValueError, match="calibrated leads"):
        cal.quantiles([4.5], [0.5])


# ------------------------------------------------------------------------------- scaling
def test_window_std_scaling_widens_intervals_in_rougher_windows():
    y = ar2(4000, 7)
    cp = ConformalPredictor(ARPredictor(history_s=50.0)).calibrate([y], FS, (1.0, 5.0))
    win = y[1000:1200]
    low1, high1 = cp.fit(win, FS).predict_interval([1.0, 5.0])
    low3, high3 = cp.fit(3.0 * win, FS).predict_interval([1.0, 5.0])
    np.testing.assert_allclose(high3 - low3, 3.0 * (high1 - low1), rtol=1e-9)
    assert cp.scale_ == pytest.approx(3.0 * window_spread(win))
    assert cp.calibration_.scale_for(3.0 * win) == cp.scale_
    un = ConformalPredictor(ARPredictor(history_s=50.0), scale=None).calibrate([y], FS,
                                                                              (1.0, 5.0))
    w1 = np.subtract(*un.fit(win, FS).predict_interval([1.0, 5.0])[::-1])
    w3 = np.subtract(*un.fit(3.0 * win, FS).predict_interval([1.0, 5.0])[::-1])
    np.testing.assert_allclose(w1, w3)


def test_a_constant_window_gets_the_floor_spread_not_a_zero_interval():
    y = ar2(3000, 8)
    cp = ConformalPredictor(WindowMeanPredictor(), window_s=20.0).calibrate([y], FS, (1.0,))
    cal = cp.calibration_
    assert cal.min_spread == pytest.approx(0.1 * cal.reference_spread)
    low, high = cp.fit(np.full(80, 2.0), FS).predict_interval([1.0])
    assert cp.spread_ == 0.0 and cp.scale_ == cal.min_spread
    assert low[0] < 2.0 < high[0]


# ------------------------------------------------------------------------------- quantiles
def test_quantiles_are_monotone_and_use_the_signed_residuals():
    rng = np.random.default_rng(2)
    r = rng.uniform(1.0, 2.0, 500)  # the truth is always ABOVE the forecast
    cal = calibration_from_residuals(_residual_set(r), scale=None)
    cp = ConformalPredictor(WindowMeanPredictor(), window_s=10.0, scale=None, calibration=cal)
    cp.fit(np.zeros(40), FS)
    q = np.linspace(0, 1, 21)
    qs = cp.predict_quantiles([1.0], q)[:, 0]
    assert qs.shape == (21,) and np.all(np.diff(qs) >= 0)
    assert qs[0] >= 1.0 and qs[-1] <= 2.0  # asymmetric: all above the point forecast 0
    low, high = cp.predict_interval([1.0], 0.9)
    assert low[0] < 0.0 < high[0] and low[0] == -high[0]  # the interval is symmetric in |r|
    # probabilities from the same residuals: P(y <= 1.5) ~ 1/2, P(y < 0) tiny, P(y > 2) tiny
    assert cp.predict_cdf([1.0], 1.5)[0] == pytest.approx(0.5, abs=0.06)
    p_out = cp.predict_probability_outside([1.0], low=0.0, high=2.0)[0]
    assert p_out == pytest.approx(1.0 / 501)  # half a residual beyond each end
    assert cp.predict_probability_outside([1.0])[0] == 0.0
    assert cp.predict_probability_outside([1.0], high=1.5)[0] == pytest.approx(0.5, abs=0.06)
    shape = cp.predict_quantiles(np.ones((2, 3)), [0.1, 0.9]).shape
    assert shape == (2, 2, 3)


def test_cdf_matches_the_calibration_residuals():
    r = np.arange(1.0, 100.0)  # 99 residuals 1..99
    cal = calibration_from_residuals(_residual_set(r), scale=None)
    n = 99
    # at the j-th order statistic F = j / n, reported as (n F + 1/2) / (n + 1)
    for j in (1, 10, 50, 99):
        assert cal.cdf([1.0], float(j))[0] == pytest.approx((j + 0.5) / (n + 1))
    assert cal.cdf([1.0], 0.5)[0] == pytest.approx(0.5 / (n + 1))
    assert cal.cdf([1.0], -np.inf)[0] == 0.0 and cal.cdf([1.0], np.inf)[0] == 1.0
    assert cal.cdf([1.0], 10.5)[0] == pytest.approx((10.5 + 0.5) / (n + 1))
    # several thresholds per lead at once; the wrapper's probabilities agree with its cdf
    many = cal.cdf([1.0, 1.0], [[1.0, 50.0], [99.0, -np.inf]])
    np.testing.assert_allclose(many, [[1.5 / 100, 50.5 / 100], [99.5 / 100, 0.0]])
    cp = ConformalPredictor(WindowMeanPredictor(), window_s=10.0, scale=None, calibration=cal)
    cp.fit(np.full(40, 3.0), FS)
    assert cal.scale_for(np.arange(5.0)) == 1.0
    p = cp.predict_probability_outside([1.0, 1.0], low=[4.0, 13.0], high=[53.0, 60.0])
    c = cp.predict_cdf([1.0, 1.0], np.array([[4.0, 13.0], [53.0, 60.0]]))
    assert c.shape == (2, 2)
    np.testing.assert_allclose(p, c[0] + 1 - c[1])
    np.testing.assert_allclose(c[:, 0], [1.5 / 100, 50.5 / 100])  # residuals 1 and 50


# ------------------------------------------------------------------------------- protocol
def test_point_forecasts_are_the_base_and_calibration_survives_fit_but_not_clone():
    y = ar2(3000, 9)
    base = ARPredictor(history_s=50.0)
    cp = ConformalPredictor(base).calibrate([y], FS, (1.0, 2.0))
    assert cp.history_s == 50.0 and cp.get_params()["base"] is base
    win = y[500:700]
    ref = clone(base).fit(win, FS)
    cp.fit(win, FS)
    for d in (0, 1, 2):
        np.testing.assert_array_equal(cp.predict([0.5, 1.5], d), ref.predict([0.5, 1.5], d))
    cp.update(y[700:702])
    ref.update(y[700:702])
    np.testing.assert_array_equal(cp.predict([1.0]), ref.predict([1.0]))
    assert cp.calibration_ is not None and cp.fit_rmse_ == ref.fit_rmse_
    twin = clone(cp)
    assert not hasattr(twin, "calibration_") and twin.get_params()["calibration"] is None
    with pytest.raises(ValueError, match="no calibration data: call calibrate"):
        twin.fit(win, FS).predict_interval([1.0])
    keep = ConformalPredictor(base, calibration=cp.calibration_)
    np.testing.assert_array_equal(clone(keep).fit(win, FS).predict_interval([1.0])[1],
                                  cp.fit(win, FS).predict_interval([1.0])[1])
    assert ConformalPredictor(SineSummationPredictor()).history_s == 50.0  # the env's window
    assert ConformalPredictor(SineSummationPredictor(), window_s=75).history_s == 75.0


def test_json_round_trip_and_fingerprint():
    y = ar2(2000, 10)
    cp = ConformalPredictor(ARPredictor(history_s=40.0)).calibrate([y, y[::-1].copy()], FS,
                                                                   (0.0, 1.0, 3.0))
    cal = cp.calibration_
    text = json.dumps(cal.to_dict(), allow_nan=False)
    back = ConformalCalibration.from_dict(json.loads(text))
    assert back.fingerprint() == cal.fingerprint() and len(cal.fingerprint()) == 64
    for name in ("lead_times_s", "levels", "abs_quantiles", "signed_quantiles"):
        np.testing.assert_array_equal(getattr(back, name), getattr(cal, name))
    assert back.n_series == 2 and back.scale == "window_std" and back.fs == (FS,)
    win = y[100:260]
    a = ConformalPredictor(ARPredictor(history_s=40.0), calibration=json.loads(text)).fit(win, FS)
    np.testing.assert_array_equal(a.predict_interval([2.0])[0],
                                  cp.fit(win, FS).predict_interval([2.0])[0])
    # the fingerprint sees the numbers and the base's parameters
    d = cal.to_dict()
    d["abs_quantiles"][1][-1] += 1e-9
    assert ConformalCalibration.from_dict(d).fingerprint() != cal.fingerprint()
    d = cal.to_dict()
    d["base"]["params"]["memory_s"] = 30.0
    assert ConformalCalibration.from_dict(d).fingerprint() != cal.fingerprint()
    assert "fingerprint" in repr(cal) and len(repr(cal)) < 300


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.pop("levels"), r"lacks the key\(s\) \['levels'\]"),
        (lambda d: d.update(extra=1), r"unknown key\(s\) \['extra'\]"),
        (lambda d: d.update(format=99), "format 99"),
        (lambda d: d["abs_quantiles"][0].reverse(), "non-decreasing along the levels"),
        (lambda d: d.update(scale="iqr"), "scale must be one of"),
        (lambda d: d.update(n_residuals=0), "n_residuals must be an integer >= 1"),
        (lambda d: d["signed_quantiles"].pop(), r"must have shape \(2, "),
        (lambda d: d.update(lead_times_s=[1.0, 1.0]), "strictly increasing"),
        (lambda d: d.update(min_spread=0.0), "needs min_spread > 0"),
        (lambda d: d["abs_quantiles"][0].__setitem__(0, None), "array of numbers|non-finite"),
    ],
)
def test_from_dict_rejects_bad_data(edit, message):
    cal = calibration_from_residuals(
        _residual_set(np.random.default_rng(0).standard_normal((30, 2)), leads=(1.0, 2.0),
                      spreads=np.full(30, 2.0)))
    d = json.loads(json.dumps(cal.to_dict()))
    edit(d)
    with pytest.raises(ValueError, match=message):
        ConformalCalibration.from_dict(d)


# ------------------------------------------------------------------------------- bad input
@pytest.fixture(scope="module")
def calibrated():
    y = ar2(2000, 11)
    cp = ConformalPredictor(WindowMeanPredictor(), window_s=10.0).calibrate([y], FS, (1.0, 5.0))
    return cp.fit(y[:40], FS), y


@pytest.mark.parametrize("coverage", [0, 1, 1.5, -0.1, float("nan"), "high", None])
def test_bad_coverage(calibrated, coverage):
    cp, _ = calibrated
    with pytest.raises(ValueError, match="coverage must"):
        cp.predict_interval([1.0], coverage)


@pytest.mark.parametrize(
    ("q", "message"),
    [([0.1, 1.2], r"in \[0, 1\]"), ([-0.01], r"in \[0, 1\]"), ([0.9, 0.1], "sorted"),
     ([], "non-empty"), ([[0.1, 0.2]], "1-D"), ([float("nan")], r"in \[0, 1\]"),
     (["a"], "quantile levels")],
)
def test_bad_quantile_levels(calibrated, q, message):
    cp, _ = calibrated
    with pytest.raises(ValueError, match=message):
        cp.predict_quantiles([1.0], q)


def test_bad_use_and_settings(calibrated):
    cp, y = calibrated
    with pytest.raises(ValueError, match="calibrated leads"):
        cp.predict_interval([6.0])
    with pytest.raises(ValueError, match="calibrated leads"):
        cp.predict_probability_outside([0.5], high=1.0)
    with pytest.raises(ValueError, match="low must not exceed high"):
        cp.predict_probability_outside([1.0], low=1.0, high=0.0)
    with pytest.raises(NotFittedError):
        ConformalPredictor(WindowMeanPredictor(), window_s=10.0).predict_interval([1.0])
    other = ConformalPredictor(WindowMeanPredictor(), window_s=10.0,
                               calibration=cp.calibration_).fit(y[:60], FS)  # 15 s window
    with pytest.raises(ValueError, match="calibration holds for 10 s windows"):
        other.predict_interval([1.0])
    slow = ConformalPredictor(WindowMeanPredictor(), window_s=10.0,
                              calibration=cp.calibration_).fit(y[:20], 2.0)
    with pytest.raises(ValueError, match="calibration was made at 4 Hz"):
        slow.predict_interval([1.0])
    with pytest.raises(ValueError, match="was made for predictor.naive.WindowMeanPredictor"):
        ConformalPredictor(ARPredictor(), window_s=10.0, calibration=cp.calibration_).fit(
            y[:40], FS)
    with pytest.raises(ValueError, match="made with scale='window_std'"):
        ConformalPredictor(WindowMeanPredictor(), window_s=10.0, scale=None,
                           calibration=cp.calibration_).fit(y[:40], FS)
    with pytest.raises(ValueError, match="made on 10 s windows"):
        ConformalPredictor(WindowMeanPredictor(), window_s=12.0,
                           calibration=cp.calibration_).fit(y[:48], FS)
    with pytest.raises(ValueError, match="scale must be one of"):
        ConformalPredictor(WindowMeanPredictor(), scale="mad").fit(y[:40], FS)
    with pytest.raises(ValueError, match="spread_floor must be"):
        ConformalPredictor(WindowMeanPredictor(), spread_floor=0).fit(y[:40], FS)
    with pytest.raises(ValueError, match="window_s must be a finite number of seconds > 0"):
        ConformalPredictor(WindowMeanPredictor(), window_s=-1).fit(y[:40], FS)
    with pytest.raises(ValueError, match="base .* lacks the predictor method"):
        ConformalPredictor("ar").fit(y[:40], FS)
    with pytest.raises(ValueError, match="a list of 1-D series"):
        ConformalPredictor(WindowMeanPredictor(), window_s=10.0).calibrate(y, FS)
    with pytest.raises(ValueError, match="too short for a 10 s window plus 5 s of lead"):
        ConformalPredictor(WindowMeanPredictor(), window_s=10.0).calibrate([y[:50]], FS,
                                                                           (1.0, 5.0))
    with pytest.raises(ValueError, match="strictly increasing"):
        ConformalPredictor(WindowMeanPredictor(), window_s=10.0).calibrate([y], FS, (2.0, 1.0))
    with pytest.raises(ValueError, match="needs calibration windows that vary"):
        ConformalPredictor(WindowMeanPredictor(), window_s=10.0).calibrate([np.ones(400)], FS,
                                                                           (1.0,))


# ------------------------------------------------------------------------------- properties
WIN_N = 200  # 10 s at 20 Hz


@pytest.fixture(scope="module")
def calibrated_pair():
    rng = np.random.default_rng(12)
    t = np.arange(6000) / 20.0
    y = np.sin(0.7 * t) + 0.5 * np.sin(1.9 * t + 1.0) + 0.2 * rng.standard_normal(t.size)
    leads = (0.0, 1.0, 5.0, 10.0)
    out = []
    for base in (SineSummationPredictor(), ARPredictor()):
        cp = ConformalPredictor(base, window_s=WIN_N / 20.0).calibrate([y], 20.0, leads,
                                                                      max_duration_s=120.0)
        out.append(cp)
    return out


@st.composite
def windows(draw):
    seed = draw(st.integers(min_value=0, max_value=2**31 - 1))
    kind = draw(st.sampled_from(["noise", "sines", "constant", "steps", "spiky", "tiny",
                                 "huge", "ar_fallback"]))
    rng = np.random.default_rng(seed)
    t = np.arange(WIN_N) / 20.0
    if kind == "noise":
        y = rng.standard_normal(WIN_N)
    elif kind == "sines":
        y = sum(rng.uniform(0.1, 3) * np.sin(rng.uniform(0.2, 5) * t + rng.uniform(0, 6))
                for _ in range(rng.integers(1, 6)))
    elif kind == "constant":
        y = np.full(WIN_N, rng.uniform(-1e3, 1e3))
    elif kind == "steps":
        y = np.repeat(rng.standard_normal(8), WIN_N // 8 + 1)[:WIN_N]
    elif kind == "spiky":
        y = np.zeros(WIN_N)
        y[rng.integers(0, WIN_N, 3)] = rng.uniform(-50, 50, 3)
    elif kind == "tiny":
        y = 1e-9 * rng.standard_normal(WIN_N) + 5.0
    elif kind == "huge":
        y = 1e6 * rng.standard_normal(WIN_N)
    else:  # beyond the AR's HUGE_DATA: the window-mean fallback
        y = 1e160 * rng.standard_normal(WIN_N)
    return np.asarray(y, dtype=np.float64)


@settings(max_examples=30, deadline=None)
@given(windows(), st.floats(min_value=0.01, max_value=0.95))
def test_intervals_finite_and_ordered_for_every_window(calibrated_pair, y, coverage):
    leads = np.linspace(0.0, 10.0, 11)
    for cp in calibrated_pair:
        cp.fit(y, 20.0)
        for _ in range(2):
            low, high = cp.predict_interval(leads, coverage)
            point = cp.predict(leads)
            assert np.all(np.isfinite(low)) and np.all(np.isfinite(high))
            assert np.all(low <= point) and np.all(point <= high)
            qs = cp.predict_quantiles(leads, [0.0, 0.05, 0.5, 0.95, 1.0])
            assert np.all(np.isfinite(qs)) and np.all(np.diff(qs, axis=0) >= 0)
            p = cp.predict_probability_outside(leads, low, high)
            assert np.all((p >= 0) & (p <= 1))
            cp.update(y[:10])


# ------------------------------------------------------------------------------- pins (issue 13)
def test_a_compressed_table_holds_the_inverted_cdf_order_statistics():
    # Q(p) = x_(max(1, ceil(n p))) at the stored levels j / k: n = 10, k = 4 -> ranks 1, 3, 5, 8, 10
    cal = calibration_from_residuals(_residual_set(np.arange(1.0, 11.0)), scale=None,
                                     max_levels=4)
    np.testing.assert_array_equal(cal.levels, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_array_equal(cal.abs_quantiles[0], [1.0, 3.0, 5.0, 8.0, 10.0])
    np.testing.assert_array_equal(cal.signed_quantiles[0], [1.0, 3.0, 5.0, 8.0, 10.0])


def test_the_spread_floor_applies_to_the_calibration_windows_too():
    # nine windows of spread 1 and one nearly constant one (spread 1e-3), every residual 1:
    # the calm window's residual is scaled by the floor 0.1 x median spread, not by its 1e-3
    spreads = np.r_[np.ones(9), 1e-3]
    cal = calibration_from_residuals(_residual_set(np.ones(10), spreads=spreads),
                                     spread_floor=0.1)
    assert cal.min_spread == pytest.approx(0.1)
    assert cal.abs_quantiles.max() == pytest.approx(10.0)


def test_the_median_rank_rounds_up():
    # q >= 1/2 uses ceil((n + 1) q): n = 10 -> 5.5 -> rank 6 (the one-sided bound's side)
    cal = calibration_from_residuals(_residual_set(np.arange(1.0, 11.0)), scale=None)
    np.testing.assert_array_equal(cal.quantile_ranks([0.45, 0.5, 0.55]), [4, 6, 7])
    assert cal.quantiles([1.0], [0.5])[0, 0] == 6.0
