"""Sine-summation predictor: recovery, paper-mode guesses, derivatives, real-time updates.

Also here (the aspects marked `pinned` or `hardening`):

* Pins of the sine-summation engine's real-time path and recency weights (issue 13). Counted through
  the public ``n_full_fits_`` / ``n_warm_updates_`` attributes: a stationary signal is tracked by
  warm updates alone, a signal whose content changes triggers full refits (``refit_rmse_ratio``), as
  do ``refit_interval_s`` and large updates. The recency weights of the fast fit are ``exp((t -
  t_end) / recency_s)`` (checked against a weighted least squares written out here), so a window
  whose frequency switches half-way is forecast with the end's frequency. Also pinned: the
  forecast's time origin after fit and updates, the warm-start repair of a cancelling pair, and
  ``rmse_tol`` under recency weights. ``scripts/mutation_test.py`` plants mutations in
  ``predictor/sine_summation.py`` and ``predictor/_fast_fit.py`` that these must kill.
"""

from __future__ import annotations

import numpy as np
import pytest

from predictor import SineSummationPredictor
from predictor._fast_fit import block_gain, corrected_initial_guess
from predictor._paper_fit import paper_initial_guess, paper_spectra, upfront_w_max
from predictor._sines import canonical, evaluate_many, evaluate_sines
from predictor.sine_summation import MAX_ZERO_PAD

FS = 20.0


N = 1000  # 50 s at 20 Hz, the paper's window


TRUE = {
    "offset": 0.3,
    "amp": np.array([1.0, 0.5, 0.2]),
    "w": np.array([0.6, 1.1, 2.0]),
    "phase": np.array([0.4, -1.0, 2.0]),
}


def _signal(n=N, noise=0.0, seed=0, fs=FS):
    t = np.arange(n) / fs
    y = evaluate_sines(t, TRUE["offset"], TRUE["amp"], TRUE["w"], TRUE["phase"])
    rng = np.random.default_rng(seed)
    return y + noise * rng.standard_normal(n)


def _sorted_params(p):
    order = np.argsort(p.frequencies_)
    return p.amplitudes_[order], p.frequencies_[order], p.phases_[order]


def _phase_err(a, b):
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_fast_recovers_known_sinusoids(noise):
    p = SineSummationPredictor(n_sines=3).fit(_signal(noise=noise), FS)
    amp, w, ph = _sorted_params(p)
    assert p.n_sines_ == 3 and p.fallback_ is None
    # measured errors (frequency, amplitude, phase, offset, fit RMSE - noise): noise-free
    # 5e-6, 9e-7, 2e-4, 7e-7, 2e-5; noise 0.05 (one realisation) 3e-4, 4e-3, 1e-2, 3e-3, 1e-3
    if noise == 0:
        tol_w, tol_a, tol_p, tol_z, tol_r = 5e-5, 1e-5, 2e-3, 1e-5, 1e-4
    else:
        tol_w, tol_a, tol_p, tol_z, tol_r = 3e-3, 1e-2, 5e-2, 1e-2, 4e-3
    np.testing.assert_allclose(w, TRUE["w"], atol=tol_w)
    np.testing.assert_allclose(amp, TRUE["amp"], atol=tol_a)
    assert np.all(_phase_err(ph, TRUE["phase"]) < tol_p)
    assert abs(p.offset_ - TRUE["offset"]) < tol_z
    assert p.fit_rmse_ == pytest.approx(noise, abs=tol_r)


def test_fast_full_rate_matches_decimated():
    y = _signal(noise=0.02)
    a = SineSummationPredictor(n_sines=3).fit(y, FS)
    b = SineSummationPredictor(n_sines=3, fit_rate_hz=None).fit(y, FS)
    # measured 1.5e-4 (frequencies) and 1.6e-3 (forecasts)
    np.testing.assert_allclose(np.sort(a.frequencies_), np.sort(b.frequencies_), atol=5e-4)
    leads = np.linspace(0, 10, 11)
    np.testing.assert_allclose(a.predict(leads), b.predict(leads), atol=5e-3)


def test_block_gain_is_exact_for_block_means():
    fs, block, w = 20.0, 5, 1.7
    t = np.arange(500) / fs
    y = np.sin(w * t + 0.3)
    means = y.reshape(-1, block).mean(axis=1)
    centres = t.reshape(-1, block).mean(axis=1)
    expected = block_gain(np.array([w]), block, fs)[0] * np.sin(w * centres + 0.3)
    np.testing.assert_allclose(means, expected, atol=1e-12)


def test_paper_guesses_follow_eq_8_and_9_as_written():
    # a cosine exactly on FFT bin k: FFT[k] = N A / 2 e^{i theta}
    n, fs, k, amp, theta = 256, 4.0, 10, 2.0, 0.7
    t = np.arange(n) / fs
    w = 2 * np.pi * k * fs / n
    x = amp * np.cos(w * t + theta)
    spectra = paper_spectra(x, fs)
    fft = np.fft.rfft(x)
    np.testing.assert_allclose(spectra.power, np.abs(fft) ** 2 / fs**2)  # eq. (7)
    np.testing.assert_allclose(spectra.amplitude, np.sqrt(2) * np.abs(fft) / n)  # eq. (8)
    np.testing.assert_allclose(spectra.phase, np.arctan2(fft.imag, fft.real))  # eq. (9)
    w0, a0, p0 = paper_initial_guess(x, fs)
    assert w0 == pytest.approx(w)
    assert a0 == pytest.approx(amp / np.sqrt(2))  # the RMS value, not the amplitude
    assert p0 == pytest.approx(theta)  # the cosine phase, no +pi/2
    # the fast mode's corrected guesses: amplitude 2|X|/N and sine phase angle + pi/2
    a1, p1 = corrected_initial_guess(x, fs, w)
    assert a1 == pytest.approx(amp)
    assert _phase_err(p1, theta + np.pi / 2) < 1e-9


def test_upfront_downsampling_frequency():
    y = _signal()
    w_max = upfront_w_max(y, FS, 3)
    assert 0.5 < w_max < 2.2


def _easy_signal():
    t = np.arange(N) / FS
    rng = np.random.default_rng(3)
    return 0.1 + 1.2 * np.sin(0.628 * t + 0.5) + 0.01 * rng.standard_normal(N)


def test_fast_and_paper_agree_on_easy_signal():
    # The paper's procedure (eq. 7-12, down-sampling, BFGS with a numerical gradient) with the
    # corrected initial amplitude and phase; as written, see the next test.
    y = _easy_signal()
    fast = SineSummationPredictor(n_sines=1).fit(y, FS)
    paper = SineSummationPredictor(n_sines=1, mode="paper", paper_guess="corrected").fit(y, FS)
    assert paper.frequencies_[0] == pytest.approx(fast.frequencies_[0], abs=5e-3)
    assert paper.amplitudes_[0] == pytest.approx(fast.amplitudes_[0], abs=2e-2)
    leads = np.linspace(0.5, 10, 20)
    np.testing.assert_allclose(paper.predict(leads), fast.predict(leads), atol=0.05)
    assert paper.fit_rmse_ == pytest.approx(fast.fit_rmse_, abs=5e-3)


def test_paper_as_written_is_not_rescued_by_bfgs():
    # Documents a measured property of the literal recipe: with eq. (8)-(9) as written (RMS value
    # and cosine phase) BFGS's first step moves the frequency far from the FFT peak, and the fit
    # of even one clean sinusoid fails (if this test breaks, paper mode stopped being literal).
    y = _easy_signal()
    literal = SineSummationPredictor(n_sines=1, mode="paper").fit(y, FS)
    corrected = SineSummationPredictor(n_sines=1, mode="paper", paper_guess="corrected").fit(y, FS)
    assert literal.fit_rmse_ > 10 * corrected.fit_rmse_


@pytest.mark.parametrize("mode", ["fast", "paper"])
def test_analytic_derivatives_match_numerical(mode):
    p = SineSummationPredictor(n_sines=3, mode=mode, max_iter=30).fit(_signal(noise=0.01), FS)
    h = 1e-4
    lt = np.linspace(h, 12.0, 25)  # central differences need lead - h >= 0 (the lead rule)
    d1 = (p.predict(lt + h) - p.predict(lt - h)) / (2 * h)
    d2 = (p.predict(lt + h) - 2 * p.predict(lt) + p.predict(lt - h)) / h**2
    np.testing.assert_allclose(p.predict(lt, derivative=1), d1, atol=1e-6)
    np.testing.assert_allclose(p.predict(lt, derivative=2), d2, atol=1e-4)


def test_update_matches_fresh_fit_on_shifted_window():
    y = _signal(n=N + 40, noise=0.02, seed=5)
    p = SineSummationPredictor(n_sines=3).fit(y[:N], FS)
    for k in range(4):
        p.update(y[N + 10 * k : N + 10 * (k + 1)])
    fresh = SineSummationPredictor(n_sines=3).fit(y[40:], FS)
    assert p.n_warm_updates_ >= 1
    assert p.cutoff_ == pytest.approx(fresh.cutoff_ + 40 / FS)
    np.testing.assert_array_equal(p.window_, y[40:])
    leads = np.linspace(0, 15, 16)
    # measured 1.4e-5
    np.testing.assert_allclose(p.predict(leads), fresh.predict(leads), atol=1e-4)


def test_paper_update_is_warm_started_and_close():
    y = _signal(n=N + 10, noise=0.02, seed=6)
    p = SineSummationPredictor(n_sines=3, mode="paper", paper_guess="corrected").fit(y[:N], FS)
    before = p.predict(np.linspace(0.5, 2.5, 5))
    p.update(y[N:])
    assert p.n_warm_updates_ == 1 and p.n_full_fits_ == 1
    # the same sinusoids, re-optimised a little, projected to the same absolute times
    np.testing.assert_allclose(p.predict(np.linspace(0.0, 2.0, 5)), before, atol=0.05)
    fresh = SineSummationPredictor(n_sines=3, mode="paper", paper_guess="corrected").fit(y[10:], FS)
    np.testing.assert_allclose(p.predict([1.0, 5.0]), fresh.predict([1.0, 5.0]), atol=0.05)


def test_constant_and_zero_windows_give_flat_forecasts():
    for mode in ("fast", "paper"):
        for value in (0.0, 3.5):
            p = SineSummationPredictor(mode=mode).fit(np.full(200, value), FS)
            out = p.predict(np.linspace(0, 20, 21))
            np.testing.assert_array_equal(out, value)
            np.testing.assert_array_equal(p.predict([1.0, 2.0], derivative=1), 0.0)
            assert p.fit_rmse_ == 0.0 and p.n_sines_ == 0


def test_fallback_on_engine_failure(monkeypatch):
    import predictor.sine_summation as ss

    def boom(*args, **kwargs):
        raise np.linalg.LinAlgError("forced failure")

    monkeypatch.setattr(ss, "fast_startup", boom)
    y = _signal(noise=0.1)
    p = SineSummationPredictor().fit(y, FS)
    assert p.fallback_ is not None and "forced failure" in p.fallback_
    out = p.predict(np.linspace(0, 20, 5))
    np.testing.assert_allclose(out, np.mean(y))
    assert p.fit_rmse_ == pytest.approx(np.std(y))


def test_fallback_on_exploding_fit(monkeypatch):
    import predictor.sine_summation as ss
    from predictor._fast_fit import FastFit

    def explode(y, fs, n, settings):
        return FastFit(0.0, np.array([1e9, 1e9]), np.array([0.5, 0.51]), np.zeros(2), 0.1)

    monkeypatch.setattr(ss, "fast_startup", explode)
    p = SineSummationPredictor().fit(_signal(), FS)
    assert p.fallback_ is not None and "explode" in p.fallback_
    assert np.all(np.abs(p.predict(np.linspace(0, 50, 11))) < 10)


def test_guard_rejects_near_duplicates_and_forecast_stays_bounded():
    # two sines 0.3 Rayleigh resolutions apart: an invitation to cancelling amplitudes
    t = np.arange(N) / FS
    rayleigh = 2 * np.pi / (N / FS)
    y = np.sin(0.7 * t) + np.sin((0.7 + 0.3 * rayleigh) * t + 1.0)
    y += 0.05 * np.random.default_rng(1).standard_normal(N)
    p = SineSummationPredictor(n_sines=10, min_separation=0.5).fit(y, FS)
    assert np.all(np.diff(np.sort(p.frequencies_)) >= 0.5 * rayleigh)
    assert np.all(p.amplitudes_ <= 2.0 * np.max(np.abs(y - y.mean())) + 1e-9)
    assert np.all(np.abs(p.predict(np.linspace(0, 60, 61))) < 3 * np.max(np.abs(y)))


def test_frequencies_inside_band():
    y = _signal(noise=0.3, seed=2)
    p = SineSummationPredictor(n_sines=10, min_cycles=2.0).fit(y, FS)
    assert np.all(p.frequencies_ >= 2.0 * 2 * np.pi / (N / FS))
    assert np.all(p.frequencies_ < np.pi * 4.0)  # below the 4 Hz fit rate's Nyquist


def test_canonical_form_preserves_function():
    t = np.linspace(0, 30, 301)
    a, w, p = np.array([-1.0, 0.5]), np.array([0.7, -1.3]), np.array([0.2, 2.9])
    a2, w2, p2 = canonical(a, w, p)
    assert np.all(a2 >= 0) and np.all(w2 >= 0)
    np.testing.assert_allclose(evaluate_sines(t, 0, a, w, p), evaluate_sines(t, 0, a2, w2, p2),
                               atol=1e-12)


def test_bad_input_raises_value_error():
    p = SineSummationPredictor(n_sines=10)
    with pytest.raises(ValueError, match="non-finite"):
        p.fit(np.array([1.0, np.nan] * 100), FS)
    with pytest.raises(ValueError, match="at least 32"):
        p.fit(np.ones(20), FS)
    with pytest.raises(ValueError, match="fs"):
        p.fit(np.ones(200), 0.0)
    with pytest.raises(ValueError, match="fs"):
        p.fit(np.ones(200), -5.0)
    with pytest.raises(ValueError, match="one-dimensional"):
        p.fit(np.ones((100, 3)), FS)
    p.fit(_signal(), FS)
    with pytest.raises(ValueError, match="finite"):
        p.predict([1.0, np.inf])
    with pytest.raises(ValueError, match="derivative"):
        p.predict([1.0], derivative=3)
    with pytest.raises(ValueError, match="mode"):
        SineSummationPredictor(mode="slow").fit(_signal(), FS)


def test_predict_before_fit_raises():
    from predictor import NotFittedError

    with pytest.raises(NotFittedError, match="not fitted"):
        SineSummationPredictor().predict([1.0])
    with pytest.raises(ValueError):
        SineSummationPredictor().update([1.0])


def test_predict_keeps_shape():
    p = SineSummationPredictor(n_sines=2).fit(_signal(), FS)
    assert p.predict(3.0).shape == ()
    assert p.predict(np.ones((2, 3))).shape == (2, 3)


def test_recency_weighting_keeps_clean_recovery_and_unweighted_fit_rmse():
    y = _signal(noise=0.02, seed=9)
    uniform = SineSummationPredictor(n_sines=3, recency_s=None).fit(y, FS)
    weighted = SineSummationPredictor(n_sines=3, recency_s=10.0).fit(y, FS)
    # measured 3e-4 from the true frequencies, fit RMSEs 0.7 % apart
    np.testing.assert_allclose(np.sort(weighted.frequencies_), TRUE["w"], atol=1e-3)
    # fit_rmse_ is the unweighted full-rate residual in both cases
    assert weighted.fit_rmse_ == pytest.approx(uniform.fit_rmse_, rel=0.03)
    with pytest.raises(ValueError, match="recency_s"):
        SineSummationPredictor(recency_s=0.0).fit(y, FS)


# --- pinned: from test_sine_update_pinned.py ----------


T = np.arange(N + 400) / FS


_RNG = np.random.default_rng(0)


CLEAN = evaluate_sines(T, 0.3, np.array([1.0, 0.5, 0.2]), np.array([0.6, 1.1, 2.0]),
                       np.array([0.4, -1.0, 2.0]))


STATIONARY = CLEAN + 0.02 * _RNG.standard_normal(T.size)


#: the same record, replaced after the first window by one strong sine at a new frequency
CHANGED = STATIONARY.copy()


CHANGED[N:] = 0.3 + 3.0 * np.sin(1.6 * T[N:]) + 0.02 * _RNG.standard_normal(T.size - N)


def _run(y: np.ndarray, n_updates: int, step: int = 10, **kw) -> SineSummationPredictor:
    p = SineSummationPredictor(n_sines=3, **kw).fit(y[:N], FS)
    assert (p.n_full_fits_, p.n_warm_updates_) == (1, 0)
    for k in range(n_updates):
        p.update(y[N + step * k : N + step * (k + 1)])
    return p


@pytest.mark.pinned
def test_stationary_signal_is_tracked_by_warm_updates_only():
    p = _run(STATIONARY, 20)
    assert p.n_full_fits_ == 1
    assert p.n_warm_updates_ == 20
    np.testing.assert_allclose(np.sort(p.frequencies_), [0.6, 1.1, 2.0], atol=5e-3)


@pytest.mark.pinned
def test_changed_content_triggers_full_refits():
    p = _run(CHANGED, 1)
    # the warm update ran, its RMSE exceeded refit_rmse_ratio x the last full fit's: refit
    assert (p.n_full_fits_, p.n_warm_updates_) == (2, 1)
    p = _run(CHANGED, 20)
    # measured 4: the window's content keeps changing as the new signal fills it
    assert 3 <= p.n_full_fits_ <= 6
    assert p.n_warm_updates_ == 20


@pytest.mark.pinned
def test_refit_ratio_is_the_threshold():
    # an enormous ratio never refits on content; a tiny one refits at every update
    lax = _run(CHANGED, 5, refit_rmse_ratio=1e6)
    assert (lax.n_full_fits_, lax.n_warm_updates_) == (1, 5)
    strict = _run(STATIONARY, 5, refit_rmse_ratio=1e-6)
    assert (strict.n_full_fits_, strict.n_warm_updates_) == (6, 5)


@pytest.mark.pinned
def test_refit_interval_counts_new_samples():
    # refit every 1 s = 20 samples of new data: with 10-sample updates, every second update
    p = _run(STATIONARY, 10, refit_interval_s=1.0)
    assert p.n_full_fits_ == 1 + 5
    assert p.n_warm_updates_ == 5
    p = _run(STATIONARY, 10, refit_interval_s=1.05)  # 21 samples: due after 3 updates
    assert p.n_full_fits_ == 1 + 3  # after updates 3, 6 and 9


@pytest.mark.pinned
@pytest.mark.parametrize("warm_start", ["previous", "last_refit"])
def test_updates_start_from_the_last_refit_only_when_asked(warm_start):
    # from the last full fit, an update is a function of its window and that fit alone: two
    # updates of 10 samples end where one of 20 does; the default chain starts the second update
    # from the first's frequencies, which moves the result
    two = _run(STATIONARY, 2, warm_start=warm_start)
    one = _run(STATIONARY, 1, step=20, warm_start=warm_start)
    assert (two.n_full_fits_, one.n_full_fits_) == (1, 1)
    lead = np.linspace(0.0, 10.0, 21)
    diff = np.abs(two.predict(lead) - one.predict(lead)).max()
    if warm_start == "last_refit":
        assert diff < 1e-12
        np.testing.assert_array_equal(two.frequencies_, one.frequencies_)
    else:
        assert diff > 1e-9


def test_warm_start_is_validated():
    with pytest.raises(ValueError, match="warm_start must be one of"):
        SineSummationPredictor(warm_start="chain").fit(STATIONARY[:N], FS)


@pytest.mark.pinned
def test_large_update_is_a_full_fit():
    # a quarter of the window or more of new data: start up again (no warm start)
    p = _run(STATIONARY, 1, step=N // 4)
    assert (p.n_full_fits_, p.n_warm_updates_) == (2, 0)
    p = _run(STATIONARY, 1, step=N // 4 - 1)
    assert (p.n_full_fits_, p.n_warm_updates_) == (1, 1)


@pytest.mark.pinned
def test_update_after_a_fallback_is_a_full_fit():
    p = SineSummationPredictor(n_sines=3).fit(np.full(N, 2.0), FS)  # constant: no sines
    assert p.n_sines_ == 0
    p.update(STATIONARY[:10])
    assert (p.n_full_fits_, p.n_warm_updates_) == (2, 0)


@pytest.mark.pinned
def test_forecast_origin_is_the_last_sample_after_fit_and_updates():
    # noise-free: the forecast at lead L is the signal L seconds after the window's last sample
    # (measured error 4e-5 after the fit, 3e-5 after five warm updates; one sample of offset
    # would be 0.05)
    truth = CLEAN
    p = SineSummationPredictor(n_sines=3).fit(truth[:N], FS)
    leads = np.arange(0, 101) / FS
    np.testing.assert_allclose(p.predict(leads), truth[N - 1 : N + 100], atol=2e-4)
    assert p.predict(0.0) == pytest.approx(p.fitted_values()[-1], abs=1e-12)
    for k in range(5):
        p.update(truth[N + 10 * k : N + 10 * (k + 1)])
    assert p.n_warm_updates_ == 5
    end = N + 50 - 1
    np.testing.assert_allclose(p.predict(leads), truth[end : end + 101], atol=2e-4)
    assert p.predict(0.0) == pytest.approx(p.fitted_values()[-1], abs=1e-12)


def _weighted_amplitude(y: np.ndarray, w: float, recency_s: float | None) -> float:
    """Amplitude of the weighted least-squares fit ``c + a sin(w t) + b cos(w t)`` with weights
    ``exp((t - t_end) / recency_s)`` (uniform for ``None``) on the full-rate window."""
    t = np.arange(y.size) / FS
    weight = np.ones(y.size) if recency_s is None else np.exp((t - t[-1]) / recency_s)
    basis = np.stack([np.ones(y.size), np.sin(w * t), np.cos(w * t)], axis=1)
    sw = np.sqrt(weight)
    c = np.linalg.lstsq(basis * sw[:, None], y * sw, rcond=None)[0]
    return float(np.hypot(c[1], c[2]))


@pytest.mark.pinned
@pytest.mark.parametrize("recency_s", [20.0, 5.0, None])
def test_recency_weights_are_exp_of_time_before_the_end(recency_s):
    # amplitude growing from 1 to 2 over the window: each weighting sees its own amplitude
    # (measured: 1.69 at 20 s, 1.90 at 5 s, 1.50 uniform; the engine's block-mean decimated fit
    # matches the full-rate weighted least squares to 2e-4 relative)
    t = np.arange(N) / FS
    y = (1.0 + 0.02 * t) * np.sin(0.8 * t + 0.3)
    p = SineSummationPredictor(n_sines=1, recency_s=recency_s).fit(y, FS)
    assert p.frequencies_[0] == pytest.approx(0.8, abs=3e-3)
    expect = _weighted_amplitude(y, float(p.frequencies_[0]), recency_s)
    assert p.amplitudes_[0] == pytest.approx(expect, rel=1e-3)


def _switching(w1: float, w2: float) -> np.ndarray:
    """``sin(w1 t)`` for the first half of the window, then (phase-continuous) ``w2``."""
    t_sw = N / FS / 2
    return np.where(T < t_sw, np.sin(w1 * T), np.sin(w2 * (T - t_sw) + w1 * t_sw))


@pytest.mark.pinned
@pytest.mark.parametrize(("w1", "w2"), [(0.6, 1.1), (1.1, 0.6), (0.8, 1.3), (1.3, 0.8)])
def test_frequency_switch_is_forecast_with_the_end_frequency(w1, w2):
    y = _switching(w1, w2)
    p = SineSummationPredictor(n_sines=1).fit(y[:N], FS)  # default recency_s = 20 s
    assert p.frequencies_[0] == pytest.approx(w2, abs=0.01)
    leads = np.arange(1, 101) / FS  # the next 5 s
    forecast = p.predict(leads)
    err_end = np.sqrt(np.mean((forecast - y[N : N + 100]) ** 2))  # the second half, continued
    err_start = np.sqrt(np.mean((forecast - np.sin(w1 * T[N : N + 100])) ** 2))
    # measured: 0.15 against the continuation, 0.67-0.83 against the first half's sine
    assert err_end < 0.2
    assert err_end < 0.3 * err_start


@pytest.mark.pinned
def test_repair_of_a_cancelling_pair_drops_one_of_the_pair_not_a_real_sine():
    # previous frequencies: a real weaker sine (1.5 rad/s) and a pair 0.3 and 0.4 Rayleigh
    # resolutions above the strong one (0.8 rad/s), which the least squares reaches only with
    # huge cancelling amplitudes; the repair drops the largest sine (of the pair), so the real
    # 1.5 rad/s component survives the update
    from predictor._fast_fit import FastSettings, fast_realtime

    t = np.arange(N) / FS
    y = (np.sin(0.8 * t + 0.3) + 0.3 * np.sin(1.5 * t + 1.0)
         + 0.01 * np.random.default_rng(1).standard_normal(N))
    rayleigh = 2 * np.pi / (N / FS)
    w0 = np.array([1.5, 0.8 + 0.3 * rayleigh, 0.8 + 0.4 * rayleigh])
    ff = fast_realtime(y, FS, w0, FastSettings(), 0, 2)
    dropped = [note for note in ff.rejected if "dropped" in note]
    assert len(dropped) == 1 and "amplitude blow-up" in dropped[0]
    assert abs(float(dropped[0].split()[0]) - 0.8) < 0.5 * rayleigh  # one of the pair
    order = np.argsort(ff.frequencies)
    np.testing.assert_allclose(ff.frequencies[order], [0.8, 1.5], atol=0.01)
    np.testing.assert_allclose(ff.amplitudes[order], [1.0, 0.3], atol=0.01)


@pytest.mark.pinned
@pytest.mark.parametrize("recency_s", [20.0, None])
def test_rmse_tol_keeps_a_component_worth_more_than_it(recency_s):
    # a weak second sine improves the relative RMSE by 0.048 (amplitude 0.05) or 0.0096
    # (amplitude 0.01): kept against rmse_tol = 0.02 in the first case only. The pre-check
    # "can any spectral peak improve the RMSE by rmse_tol" must correct the FFT amplitude of
    # the weighted residual for the mean weight (0.57 with recency_s = 20 s on 50 s), or it
    # stops before the 0.05 sine
    t = np.arange(N) / FS
    for a2, kept in ((0.05, 2), (0.01, 1)):
        y = np.sin(0.8 * t + 0.3) + a2 * np.sin(1.7 * t + 1.0)
        p = SineSummationPredictor(n_sines=3, rmse_tol=0.02, recency_s=recency_s).fit(y, FS)
        assert p.n_sines_ == kept, (a2, p.rmse_history_, p.stop_reason_)
        if kept == 2:
            np.testing.assert_allclose(np.sort(p.frequencies_), [0.8, 1.7], atol=1e-3)


# ------------------------------------ predict_many and evaluate_many: every predictor at once
N_WINDOW = N


@pytest.mark.parametrize("leads", [
    np.linspace(0.0, 14.45, 290),  # evenly spaced (the env's lead grid): phasor tables
    np.array([0.0, 0.3, 2.0, 7.5, 12.25]),  # a few leads: direct evaluation
    np.sort(np.random.default_rng(5).uniform(0, 20, 40)),  # uneven
])
def test_evaluate_many_equals_evaluate_sines(leads):
    rng = np.random.default_rng(6)
    sizes = [10, 0, 7]
    amps = [rng.uniform(0, 1, k) for k in sizes]
    freqs = [rng.uniform(0.2, 2.0, k) for k in sizes]
    phases = [rng.uniform(-np.pi, np.pi, k) for k in sizes]
    origins, offsets = [49.95, 49.95, 12.0], [0.3, -1.0, 2.0]
    ds = [0, 1, 2]
    out = evaluate_many(leads, origins, offsets, amps, freqs, phases, ds)
    assert out.shape == (3, 3, leads.size)
    for j, d in enumerate(ds):
        for i in range(3):
            ref = evaluate_sines(origins[i] + leads, offsets[i], amps[i], freqs[i], phases[i], d)
            np.testing.assert_allclose(out[j, i], ref, rtol=0, atol=1e-12 * (1 + 4**d))


def test_predict_many_asks_a_subclass_with_its_own_forecast(ship_record):
    class Shifted(SineSummationPredictor):
        def _predict(self, lead_times_s, derivative):
            return super()._predict(lead_times_s, derivative) + (1.0 if derivative == 0 else 0.0)

    y = ship_record(8, seconds=60.0, n_channels=2)
    ps = [SineSummationPredictor().fit(y[0, :N_WINDOW], FS), Shifted().fit(y[1, :N_WINDOW], FS)]
    leads = np.linspace(0.0, 10.0, 30)
    out = SineSummationPredictor.predict_many(ps, leads, (0,))
    np.testing.assert_allclose(out[0, 1], ps[1].predict(leads), rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[0, 0], ps[0].predict(leads), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="not fitted"):
        SineSummationPredictor.predict_many([SineSummationPredictor()], leads)


@pytest.mark.parametrize(("params", "name"), [
    (dict(zero_pad=10**7), r"zero_pad must be an integer in \[1, 64\], got 10000000"),
    (dict(zero_pad=MAX_ZERO_PAD + 1), r"zero_pad must be an integer in \[1, 64\]"),
    (dict(zero_pad=0), "zero_pad"), (dict(zero_pad=2.5), "zero_pad"),
    (dict(zero_pad="4"), "zero_pad"), (dict(zero_pad=True), "zero_pad"),
    (dict(n_sines=10**6), r"n_sines must be an integer in \[0, 100\], got 1000000"),
    (dict(n_sines=3.7), "n_sines"), (dict(n_sines=-1), "n_sines"),
    (dict(points_per_period=2.9), "points_per_period"),
    (dict(points_per_period=None), "points_per_period"),
    (dict(max_iter=1.5), "max_iter must be None or an integer >= 0"),
    (dict(max_update_iter="3"), "max_update_iter must be None or an integer >= 0"),
])
def test_size_like_hyperparameters_are_bounded_and_named(params, name):
    # zero_pad=10**7 asked the FFT for terabytes (MemoryError); 10**6 sines asked fit for a
    # 3e6-sample window instead of naming n_sines; floats were truncated silently
    with pytest.raises(ValueError, match=name):
        SineSummationPredictor(**params).fit(_signal(), FS)


def test_size_like_hyperparameters_at_their_bounds_fit():
    y = _signal(400)
    p = SineSummationPredictor(zero_pad=MAX_ZERO_PAD, n_sines=np.int64(3)).fit(y, FS)
    assert p.n_sines_ <= 3 and np.all(np.isfinite(p.predict([0.0, 5.0])))
    assert SineSummationPredictor(zero_pad=1, n_sines=0).fit(y, FS).n_sines_ == 0


@pytest.mark.parametrize("bad", [[-0.5], [1e300], [3600.5, 1.0]])
def test_sine_leads_follow_the_one_lead_rule(bad):
    # the sine summation took negative leads (the fit's past) and 1e300 s (a phase without a
    # significant digit); the rule is the AR's: [0, MAX_LEAD_S]
    p = SineSummationPredictor().fit(_signal(), FS)
    with pytest.raises(ValueError, match=r"lead_times_s must lie in \[0, MAX_LEAD_S=3600\]"):
        p.predict(bad)
    with pytest.raises(ValueError, match="MAX_LEAD_S"):
        SineSummationPredictor.predict_many([p], bad, (0, 1))
    assert np.isfinite(p.predict([0.0, 3600.0])).all()
