"""ShrunkPredictor's algebra, its parameters, and fit_shrinkage on constructed cases."""

from __future__ import annotations

import json

import numpy as np
import pytest

from predictor import (
    ARPredictor,
    BasePredictor,
    MultiChannelPredictor,
    ShrunkPredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
    clone,
    decaying_prior,
    fit_shrinkage,
    preferred_window_s,
)

FS = 20.0


def _signal(n, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return (np.sin(2 * np.pi * t / 9.0 + 1.0) + 0.5 * np.sin(2 * np.pi * t / 13.0)
            + 0.3 + 0.05 * rng.standard_normal(n))


# ------------------------------------------------------------------------------- algebra
def test_weight_one_is_the_base_and_zero_the_mean():
    y = _signal(2000)
    base = ARPredictor(history_s=None)
    leads = np.linspace(0, 25, 51)
    ref = clone(base).fit(y, FS)
    one = ShrunkPredictor(base, (0.0, 10.0), (1.0, 1.0)).fit(y, FS)
    zero = ShrunkPredictor(base, (0.0,), (0.0,)).fit(y, FS)
    for d in (0, 1, 2):
        np.testing.assert_allclose(one.predict(leads, d), ref.predict(leads, d), rtol=0,
                                   atol=1e-12)
    np.testing.assert_allclose(zero.predict(leads), np.mean(y), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(zero.predict(leads, 1), 0.0)
    np.testing.assert_array_equal(zero.predict(leads, 2), 0.0)


def test_blend_and_weight_interpolation():
    y = _signal(2000, seed=1)
    base = SineSummationPredictor(n_sines=3)
    p = ShrunkPredictor(base, [2.0, 5.0, 10.0], [0.8, 0.5, 0.2]).fit(y, FS)
    leads = np.array([0.0, 1.0, 2.0, 3.5, 5.0, 7.5, 10.0, 30.0])
    w = p.weight(leads)
    np.testing.assert_allclose(w, [0.8, 0.8, 0.8, 0.65, 0.5, 0.35, 0.2, 0.2])
    np.testing.assert_allclose(p.weight(leads, 1), [0, 0, -0.1, -0.1, -0.06, -0.06, 0, 0])
    f = clone(base).fit(y, FS).predict(leads)
    m = np.mean(y)
    np.testing.assert_allclose(p.predict(leads), m + w * (f - m), rtol=0, atol=1e-12)
    assert p.mean_ == pytest.approx(m)


@pytest.mark.parametrize("base", [ARPredictor(history_s=None), SineSummationPredictor()])
def test_derivatives_are_those_of_the_blended_trajectory(base):
    y = _signal(3000, seed=2)
    p = ShrunkPredictor(base, (0.0, 4.0, 12.0), (1.0, 0.6, 0.1)).fit(y, FS)
    lt = np.array([0.5, 1.7, 3.3, 5.2, 8.8, 11.1, 15.0, 20.0])  # away from the kinks
    h = 1e-4
    d1 = (p.predict(lt + h) - p.predict(lt - h)) / (2 * h)
    d2 = (p.predict(lt + h, 1) - p.predict(lt - h, 1)) / (2 * h)
    np.testing.assert_allclose(p.predict(lt, 1), d1, atol=1e-6)
    np.testing.assert_allclose(p.predict(lt, 2), d2, atol=1e-4)
    # and they are not the blend of the base's derivatives where the weight changes
    b = clone(base).fit(y, FS)
    naive = p.weight(lt) * b.predict(lt, 1)
    assert np.max(np.abs(naive - p.predict(lt, 1))) > 1e-3


def test_updates_follow_the_base_and_the_window_mean():
    y = _signal(4000, seed=3)
    base = ARPredictor(history_s=None, refit_every_s=2.0)
    p = ShrunkPredictor(base, (0.0, 10.0), (0.9, 0.3)).fit(y[:2000], FS)
    b = clone(base).fit(y[:2000], FS)
    for k in range(30):
        chunk = y[2000 + 13 * k : 2000 + 13 * (k + 1)]
        p.update(chunk)
        b.update(chunk)
    leads = np.linspace(0, 20, 41)
    m = np.mean(p.window_)
    np.testing.assert_array_equal(p.window_, b.window_)
    assert p.cutoff_ == pytest.approx(b.cutoff_)
    np.testing.assert_allclose(p.predict(leads), m + p.weight(leads) * (b.predict(leads) - m),
                               rtol=0, atol=1e-12)
    assert p.fit_rmse_ == b.fit_rmse_


def test_params_clone_and_history_pass_through():
    p = ShrunkPredictor(ARPredictor(history_s=300.0), np.array([0, 5, 10]), np.array([1, .5, 0]))
    params = p.get_params()
    assert params["lead_times_s"] == (0.0, 5.0, 10.0) and params["weights"] == (1.0, 0.5, 0.0)
    hash((params["lead_times_s"], params["weights"]))
    json.dumps({k: v for k, v in params.items() if k != "base"})
    assert p.history_s == 300.0
    assert ShrunkPredictor(SineSummationPredictor()).history_s is None
    fitted = p.fit(_signal(1000), FS)
    c = clone(fitted)
    assert not c.is_fitted and c.get_params()["weights"] == (1.0, 0.5, 0.0)
    assert c.base is not fitted.base and c.base.get_params() == fitted.base.get_params()
    assert isinstance(c, BasePredictor)
    assert "base_" not in c.__dict__


def test_bad_parameters_raise_at_fit():
    y = _signal(500)
    for kw, match in (({"lead_times_s": (0.0, 1.0), "weights": (1.0,)}, "same length"),
                      ({"lead_times_s": (2.0, 1.0), "weights": (1.0, 0.5)}, "increasing"),
                      ({"lead_times_s": (-1.0,), "weights": (1.0,)}, ">= 0"),
                      ({"lead_times_s": (), "weights": ()}, "non-empty"),
                      ({"lead_times_s": (1.0,), "weights": (float("nan"),)}, "finite"),
                      ({"lead_times_s": "soon", "weights": (1.0,)}, "lead_times_s")):
        with pytest.raises(ValueError, match=match):
            ShrunkPredictor(WindowMeanPredictor(), **kw).fit(y, FS)
    with pytest.raises(ValueError, match="base .* lacks the predictor method"):
        ShrunkPredictor(object()).fit(y, FS)


def test_fallback_of_the_base_is_reported():
    y = 1e160 * np.random.default_rng(0).standard_normal(500)
    p = ShrunkPredictor(ARPredictor(), (0.0,), (0.5,)).fit(y, FS)
    assert p.fallback_ is not None and "HUGE_DATA" in p.fallback_
    assert np.all(np.isfinite(p.predict([0.0, 5.0])))


# ------------------------------------------------------------------------------- fitting
class _NoisyOracle(BasePredictor):
    """Forecasts ``m + scale * (y(t + L) - m + noise)``: the future of a known series, blown up by
    ``scale`` and blurred by noise of standard deviation ``noise``; so the least-squares weight is
    ``var / (scale * (var + noise**2))`` with ``var`` the truth's variance about ``m``.

    It finds its place in ``series`` from the number of samples it has seen (fitted on the first
    window, as ``fit_shrinkage`` does).
    """

    def __init__(self, series=None, scale=2.0, noise=1.0, seed=0):
        self.series, self.scale, self.noise, self.seed = series, scale, noise, seed

    def _fit(self, y, fs):
        self._end = y.size - 1
        self._mean = float(np.mean(y))
        self.fit_rmse_ = 0.0

    def _update(self, y, n_new):
        self._end += n_new
        self._mean = float(np.mean(y))

    def _predict(self, lead_times_s, derivative):
        idx = self._end + np.rint(lead_times_s * self.fs_).astype(int)
        rng = np.random.default_rng([self.seed, self._end])
        e = self.noise * rng.standard_normal(lead_times_s.size)
        return self._mean + self.scale * (self.series[idx] - self._mean + e)


def test_fit_shrinkage_recovers_a_known_weight():
    rng = np.random.default_rng(1)
    series = [rng.standard_normal(4000) for _ in range(3)]
    leads = (0.0, 1.0, 5.0)
    w = [fit_shrinkage(_NoisyOracle(s, scale=2.0, noise=1.0), [s], FS, leads, window_s=20.0)
         for s in series]
    # var about the window mean ~ 1 (+1/400), so w = 1 / (2 * 2) = 0.25
    for weights in w:
        np.testing.assert_allclose(weights, 0.25, atol=0.02)
    pooled = fit_shrinkage(_NoisyOracle(series[0], scale=2.0, noise=1.0), [series[0]] * 2,
                           [FS, FS], leads, window_s=20.0, details=True)
    assert pooled["weights"] == w[0]
    assert pooled["n_origins"] == 2 * len(np.arange(399, 4000 - 100, 10))


def test_fit_shrinkage_clips_and_handles_a_flat_base():
    s = np.random.default_rng(2).standard_normal(3000)
    neg = fit_shrinkage(_NoisyOracle(s, scale=-1.0, noise=0.1), [s], FS, (1.0, 2.0),
                        window_s=10.0, details=True)
    assert neg["weights"] == (0.0, 0.0) and all(r < -0.5 for r in neg["raw_weights"])
    big = fit_shrinkage(_NoisyOracle(s, scale=0.5, noise=0.0), [s], FS, (1.0,), window_s=10.0,
                        details=True)
    assert big["weights"] == (1.0,) and big["raw_weights"][0] == pytest.approx(2.0, rel=1e-9)
    flat = fit_shrinkage(WindowMeanPredictor(), [s], FS, (1.0, 2.0), window_s=10.0)
    assert flat == (0.0, 0.0)


def test_fit_shrinkage_is_seeded_and_uses_the_base_window():
    s = _signal(int(300 * FS), seed=4)
    base = ARPredictor(history_s=60.0)
    assert preferred_window_s(base) == 60.0 and preferred_window_s(SineSummationPredictor()) == 50
    kw = {"max_duration_s": 20.0, "details": True}
    a = fit_shrinkage(base, [s], FS, (0.0, 5.0, 10.0), seed=3, **kw)
    b = fit_shrinkage(base, [s], FS, (0.0, 5.0, 10.0), seed=3, progress=True, **kw)
    c = fit_shrinkage(base, [s], FS, (0.0, 5.0, 10.0), seed=4, **kw)
    assert a == b and a["raw_weights"] != c["raw_weights"]
    assert a["n_origins"] == 41  # 20 s of origins every 0.5 s
    assert all(0.0 <= w <= 1.0 for w in a["weights"]) and a["weights"][0] > 0.9
    with pytest.raises(ValueError, match=r"series\[0\]: 1000 samples"):
        fit_shrinkage(base, [s[:1000]], FS, (0.0, 10.0))
    with pytest.raises(ValueError, match="fs gives 2 sample rates for 1 series"):
        fit_shrinkage(base, [s], [FS, FS], (1.0,))
    with pytest.raises(ValueError, match="lead_times_s"):
        fit_shrinkage(base, [s], FS, (-1.0,))


def test_shrunk_run_equals_the_blend_of_the_base_run():
    """The benchmark scores the shrunk rows from the base's run: this is why that is exact."""
    from predictor import rolling_origin

    y = _signal(int(200 * FS), seed=5)
    base = ARPredictor(history_s=None, refit_every_s=3.0)
    leads = np.arange(0.0, 21.0)
    w = np.linspace(1.0, 0.2, leads.size)
    kw = {"origins": np.arange(int(60 * FS) - 1, int(150 * FS), 10), "mode": "update"}
    rb = rolling_origin(base, y, FS, 60.0, leads, **kw)
    rs = rolling_origin(ShrunkPredictor(base, leads, w), y, FS, 60.0, leads, **kw)
    m = rb.window_mean[:, None]
    np.testing.assert_allclose(rs.predictions, m + w * (rb.predictions - m), rtol=0, atol=1e-12)


# ------------------------------------------------- predict_many: every shrunk predictor at once
N_WINDOW = 1000  # 50 s, the paper's window
STEP = 10  # 0.5 s between updates, the env's decision interval


def test_shrunk_predict_many_equals_predict_along_a_record(ship_record):
    # the env's "sine": three shrunk sine channels tracked in real time, every derivative order
    y = ship_record(9)
    names = ("heave", "roll", "pitch")
    proto = ShrunkPredictor(SineSummationPredictor(), (0.0, 5.0, 12.0), (0.95, 0.6, 0.2))
    mc = MultiChannelPredictor(proto, names).fit(
        {c: y[i, :N_WINDOW] for i, c in enumerate(names)}, FS)
    grid = 0.05 * np.arange(290)
    worst = 0.0
    for k, end in enumerate(range(N_WINDOW + STEP, N_WINDOW + 40 * STEP + 1, STEP)):
        mc.update({c: y[i, end - STEP : end] for i, c in enumerate(names)})
        if k % 10:
            continue
        leads = grid + 0.025 * (k % 3)
        out = mc.predict_many(leads, (0, 1, 2))
        for i, c in enumerate(names):
            p, scale = mc.predictors_[c], y[i].std()
            for j in range(3):
                worst = max(worst, np.max(np.abs(out[j, i] - p.predict(leads, j))) / scale)
    assert 0 < worst < 1e-9  # rounding only (the bases are evaluated together)


def test_shrunk_predict_many_other_bases_subclasses_and_errors(ship_record):
    class Shifted(ShrunkPredictor):
        def _predict(self, lead_times_s, derivative):
            return super()._predict(lead_times_s, derivative) + (1.0 if derivative == 0 else 0.0)

    y = ship_record(10, seconds=60.0, n_channels=3)
    lt, w = (0.0, 8.0), (0.9, 0.3)
    ps = [ShrunkPredictor(ARPredictor(), lt, w).fit(y[0, :N_WINDOW], FS),
          Shifted(SineSummationPredictor(), lt, w).fit(y[1, :N_WINDOW], FS),
          ShrunkPredictor(ARPredictor(), lt, w).fit(y[2, :N_WINDOW], FS)]
    leads = np.array([[0.0, 1.0], [2.5, 9.0]])
    out = ShrunkPredictor.predict_many(ps, leads, (1, 0))
    assert out.shape == (2, 3, 2, 2)
    for i, p in enumerate(ps):  # AR bases have no predict_many: their predict, exactly
        assert np.array_equal(out[0, i], p.predict(leads, 1))
        assert np.array_equal(out[1, i], p.predict(leads, 0))
    with pytest.raises(ValueError, match="not fitted"):
        ShrunkPredictor.predict_many([ShrunkPredictor(ARPredictor())], leads)
    with pytest.raises(ValueError, match="at least one"):
        ShrunkPredictor.predict_many(ps, leads, ())


# ------------------------------------------------------------------------------- online
def _run_online(p, s, win, step):
    """Fit ``p`` on the first ``win`` samples of ``s``, then update every ``step`` samples to
    the end; returns ``p``."""
    p.fit(s[:win], FS)
    for a in range(win, s.size - step + 1, step):
        p.update(s[a : a + step])
    return p


def test_online_weights_equal_the_offline_fit_on_the_same_origins():
    """Without a prior the online weight at the longest lead is fit_shrinkage's on the
    record's own origins (the same pairs, summed in another order)."""
    s = np.random.default_rng(5).standard_normal(3000)
    leads = (0.0, 1.0, 5.0)
    win, step = 400, 10
    offline = fit_shrinkage(_NoisyOracle(s, scale=2.0, noise=1.0), [s], FS, leads,
                            window_s=win / FS, step_s=step / FS, details=True)
    padded = np.concatenate([s, np.zeros(200)])  # the oracle forecasts past the record's end
    p = _run_online(ShrunkPredictor(_NoisyOracle(padded, scale=2.0, noise=1.0), leads,
                                    (1.0,) * 3, online=True, prior_origins=0.0), s, win, step)
    n_org = offline["n_origins"]  # origins whose 5 s truth lies inside the series
    assert p.n_matured_[2] == n_org
    # shorter leads mature later origins too: every origin whose truth had arrived when the
    # last origin's weights were computed (the evidence behind weights_)
    earlier = np.arange(win - 1, s.size, step)[:-1]
    for j, lead in enumerate(leads):
        assert p.n_matured_[j] == np.sum(earlier + round(lead * FS) <= s.size - 1)
    assert p.weights_[2] == pytest.approx(offline["weights"][2], rel=1e-12, abs=1e-15)
    assert p.weights_[2] == pytest.approx(0.25, abs=0.03)


def test_online_weights_start_at_the_prior_and_move_by_evidence():
    s = np.random.default_rng(6).standard_normal(2000)
    leads, prior = (1.0, 2.0), (0.9, 0.8)
    base = _NoisyOracle(s, scale=0.5, noise=0.0)  # least-squares weight exactly 2 -> clipped 1
    p = ShrunkPredictor(base, leads, prior, online=True, prior_origins=30.0).fit(s[:400], FS)
    assert p.weights_ == prior and p.n_matured_ == (0.0, 0.0)
    for a in range(400, 400 + 10 * 60, 10):  # 30 s of updates every 0.5 s
        p.update(s[a : a + 10])
    n = np.array(p.n_matured_)
    np.testing.assert_array_equal(n, [60 - 2 + 1, 60 - 4 + 1])
    np.testing.assert_allclose(p.weights_, np.minimum(1.0, (n * 2.0 + 30.0 * np.array(prior))
                                                      / (n + 30.0)), rtol=1e-12)
    # the forecast blends with the learned weights, not the prior
    g = p.base_.predict([1.0, 2.0]) - p.mean_
    np.testing.assert_allclose(p.predict([1.0, 2.0]), p.mean_ + np.array(p.weights_) * g,
                               rtol=1e-12)
    offline = ShrunkPredictor(base, leads, prior).fit(p.window_, FS)
    assert not hasattr(offline, "weights_")


def test_online_forgetting_bounds_the_evidence():
    s = np.random.default_rng(7).standard_normal(6000)
    padded = np.concatenate([s, np.zeros(100)])

    def mk(mem):
        return ShrunkPredictor(_NoisyOracle(padded, scale=2.0, noise=1.0), (1.0,), (1.0,),
                               online=True, online_memory_s=mem)

    kept = _run_online(mk(None), s, 400, 10)
    short = _run_online(mk(10.0), s, 400, 10)
    assert kept.n_matured_[0] == (6000 - 400) // 10 - 2 + 1
    # geometric sum of one origin per 0.5 s with a 10 s memory: 1 / (1 - exp(-0.05)) ~ 20.5
    assert short.n_matured_[0] == pytest.approx(1.0 / (1.0 - np.exp(-0.05)), rel=0.01)


def test_online_parameters_are_validated():
    s = _signal(1000)
    for kw, match in [({"online": "yes"}, "online must be True or False"),
                      ({"online": True, "weights": (1.5,)}, r"weights must lie in \[0, 1\]"),
                      ({"online": True, "prior_origins": -1.0}, "prior_origins"),
                      ({"online": True, "online_memory_s": 0.0}, "online_memory_s")]:
        with pytest.raises(ValueError, match=match):
            ShrunkPredictor(ARPredictor(history_s=None), (1.0,), **{"weights": (1.0,), **kw}
                            ).fit(s, FS)
    # offline weights outside [0, 1] stay allowed (an explicit extrapolating blend)
    ShrunkPredictor(ARPredictor(history_s=None), (1.0,), (1.5,)).fit(s, FS)


def test_decaying_prior_is_exp_of_minus_lead_over_decay_and_flat_without_one():
    leads = (0.0, 2.0, 8.0, 20.0)
    assert decaying_prior(leads, 8.0) == pytest.approx(
        (1.0, np.exp(-0.25), np.exp(-1.0), np.exp(-2.5)), rel=1e-15)
    assert decaying_prior(leads, None) == (1.0, 1.0, 1.0, 1.0)
    w = decaying_prior(leads, 4.0)
    assert all(isinstance(x, float) for x in w) and w[1] < decaying_prior(leads, 8.0)[1]
    # a usable online prior: the predictor accepts it as is
    ShrunkPredictor(WindowMeanPredictor(), leads, w, online=True)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="decay_s"):
            decaying_prior(leads, bad)
    with pytest.raises(ValueError, match="lead"):
        decaying_prior((-1.0, 2.0), 8.0)
