"""Calibrated forecast intervals in the env (``forecast_intervals=True``): the unsafe set against
Monte Carlo through the touchdown solver, the CDF against the conformal calibration's, the
calibration on the validation split and its JSON cache, live == cached, and bad settings."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from scipy.stats import norm

import deck_env  # noqa: F401
from deck_env.forecasts import ForecastCache, RiskSpec, derive_tables, true_deck
from deck_env.forecasts.uncertainty import DeckErrorModel, calibration_leads, residual_set
from deck_env.motion import synthesize
from deck_env.motion.record import MotionRecord
from deck_env.touchdown import UNSAFE_CODES, classify, solve_touchdown
from predictor._lib.calibration_stats import interval_coverage
from predictor.conformal import calibration_from_residuals

FS = 20.0


def sea_record(duration=260.0, seed=0, condition="moderate", amp=1.0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    w = np.array([0.55, 0.7, 0.9, 1.1])
    ph = rng.uniform(0, 2 * np.pi, w.size)
    heave = amp * sum(a * np.sin(wi * t + p) for a, wi, p in
                      zip([0.6, 0.9, 0.5, 0.2], w, ph, strict=True))
    pitch = amp * sum(a * np.sin(wi * t + p + 1.0) for a, wi, p in
                      zip([0.4, 0.8, 0.5, 0.2], w, ph, strict=True))
    roll = 2.0 * amp * np.sin(0.6 * t + ph[0])
    return MotionRecord(t, {"heave": heave, "roll": roll, "pitch": pitch},
                        metadata={"source": "test", "condition": condition,
                                  "realization": seed})


def split_records(duration=260.0):
    return {"train": [sea_record(duration, 0)], "validation": [sea_record(duration, 5)],
            "test": [sea_record(duration, 3)]}


def _deck_forecasts(env, k_idx):
    """The true future of the deck (the oracle's forecast) on the lead grid at grid indices."""
    u = env.unwrapped
    s = u.scenario(0)
    t = s.grid.time(s.grid.ks[k_idx])[:, None] + u.forecast_spec.lead_grid[None, :]
    deck = np.stack([np.interp(t, s.record.time, s.deck[i]) for i in range(5)], axis=1)
    return deck  # (m, 5, n_f)


@pytest.mark.slow
def test_unsafe_set_matches_monte_carlo_through_the_touchdown_solver():
    """The unsafe set and wave-off threshold in the deck offset x, integrated against a normal
    error, equal the fraction of seeded Monte Carlo offsets for which the solver (run on the
    raised deck) classifies the landing unsafe / the wave-off meets the deck."""
    rec = synthesize("high", 1, duration=900.0)
    # strikes only and no wave-off margin: "meets" is then the wave-off table's clearance <= 0
    # (the defaults' thresholds are checked below)
    env = gym.make("DeckLanding-v0", records=[rec], predictor="none", use_cache=False,
                   min_ramp_clearance=0.0, wave_off_margin_m=0.0)
    u = env.unwrapped
    spec, limits = u.forecast_spec, u.limits
    risk = RiskSpec.from_limits(limits)
    k_idx = np.arange(0, 600, 20)  # 30 decision times
    deck = _deck_forecasts(env, k_idx)
    t = derive_tables(deck, spec, risk=risk)
    sd, n = 0.4, 400
    e = np.random.default_rng(7).normal(0.0, sd, n)
    shifted = np.repeat(deck, n, axis=0)
    shifted[:, 0, :] += np.tile(e, deck.shape[0])[:, None]
    unsafe = np.zeros((deck.shape[0], len(spec.ttg)))
    meets = np.zeros_like(unsafe)
    idx = spec.solve_rows()
    dd = spec.lead_grid[idx] - spec.ttg[:, None]
    for c in range(0, shifted.shape[0], 2000):
        chunk = shifted[c:c + 2000]
        m = chunk.shape[0]
        rows = [chunk[:, i, :][:, idx].reshape(m * len(spec.ttg), -1) for i in range(5)]
        d = np.broadcast_to(dd[None], (m,) + dd.shape).reshape(m * len(spec.ttg), -1)
        td = solve_touchdown(d, *rows, approach=spec.approach, ramp_dx=spec.geometry.ramp_dx,
                             d_max=spec.late_s)
        bad = np.isin(classify(td, limits), UNSAFE_CODES).reshape(m, -1)
        wo = derive_tables(chunk, spec)["wave_off"]
        which = np.arange(c, c + m) // n
        np.add.at(unsafe, which, bad / n)
        np.add.at(meets, which, (wo <= 0.0) / n)
    p = np.clip(np.sum(norm.cdf(t["unsafe_hi"] / sd) - norm.cdf(t["unsafe_lo"] / sd), axis=-1),
                0, 1)
    allowed = np.isfinite(t["wave_off_x"])
    p_wo = np.where(allowed, 1.0 - norm.cdf(t["wave_off_x"] / sd), 1.0)
    # a bolter's "no contact" is safe in both; MC standard error <= 0.025 per row
    assert p.max() > 0.3 and p.min() < 0.05  # the rows span safe and unsafe forecasts
    assert np.abs(p - unsafe).max() < 0.09, np.abs(p - unsafe).max()
    assert np.abs(p - unsafe).mean() < 0.01
    # and, without sampling noise, against the solver on a fine grid of offsets
    xs = np.linspace(-2.5, 2.5, 2501)
    for r in np.random.default_rng(1).choice(p.size, 25, replace=False):
        k, j = divmod(int(r), len(spec.ttg))
        rows = [np.repeat(deck[k, i, :][idx[j]][None], xs.size, 0) for i in range(5)]
        rows[0] = rows[0] + xs[:, None]
        td = solve_touchdown(np.repeat(dd[j][None], xs.size, 0), *rows, approach=spec.approach,
                             ramp_dx=spec.geometry.ramp_dx, d_max=spec.late_s)
        bad = np.isin(classify(td, limits), UNSAFE_CODES)
        exact = np.sum(bad * norm.pdf(xs / sd) / sd) * (xs[1] - xs[0])
        assert abs(exact - p[k, j]) < 0.005, (k, j, exact, p[k, j])
    ok = allowed  # where no wave-off can be called the env's table says 0 (meets)
    # MC standard error <= 0.025 per row: the largest of ~1000 rows stays within 4 of them
    assert np.abs(p_wo[ok] - meets[ok]).max() < 0.1
    assert np.abs(p_wo[ok] - meets[ok]).mean() < 0.01
    # the default limits: a wave-off fails to clear when its least clearance is under the 1 m
    # margin or it passes the ramp under 10 ft; the unsafe set grows with the 10 ft rule
    d = gym.make("DeckLanding-v0", records=[rec], predictor="none", use_cache=False).unwrapped
    t_def = derive_tables(deck, spec, risk=RiskSpec.from_limits(d.limits, d.manoeuvre))
    shift = t_def["wave_off_x"][ok] - t["wave_off_x"][ok]
    assert np.all(shift <= -min(d.manoeuvre.margin_m, d.limits.min_ramp_clearance) + 1e-9)
    p_def = np.clip(np.sum(norm.cdf(t_def["unsafe_hi"] / sd) - norm.cdf(t_def["unsafe_lo"] / sd),
                           axis=-1), 0, 1)
    assert np.all(p_def >= p - 1e-9) and p_def.mean() > p.mean()


def test_error_model_cdf_is_the_calibration_cdf():
    rng = np.random.default_rng(0)
    env = gym.make("DeckLanding-v0", records=[sea_record()], predictor="none", use_cache=False)
    spec = env.unwrapped.forecast_spec
    leads = calibration_leads(spec)
    from predictor.conformal import ResidualSet

    n = 300
    pred = rng.normal(size=(n, leads.size))
    truth = pred + rng.standard_t(4, size=(n, leads.size)) * (0.1 + 0.05 * leads)
    rs = ResidualSet(leads, pred, truth, rng.uniform(0.5, 1.5, n), np.zeros(n),
                     np.zeros(n, int), np.arange(n), 50.0, 0.5, (20.0,), {"class": "x"})
    cal = calibration_from_residuals(rs)
    model = DeckErrorModel(cal, spec, 0.9)
    steps = np.maximum(spec.ttg, 0.0)
    for j in (0, 10, 30, len(steps) - 1):
        z = rng.normal(0, 1.5, 50)
        np.testing.assert_allclose(model.cdf(j, z), cal.cdf(np.full(z.size, steps[j]), z),
                                   atol=1e-12)
        np.testing.assert_allclose([model.cdf_scalar(j, float(x)) for x in z], model.cdf(j, z),
                                   atol=1e-12)
    assert model.cdf(0, np.array([np.inf]))[0] == 1.0
    assert model.cdf(0, np.array([-np.inf]))[0] == 0.0
    np.testing.assert_allclose(model.halfwidth_steps, cal.halfwidth(steps, 0.9))


@pytest.fixture(scope="module")
def interval_env(tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    env = gym.make("DeckLanding-v0", records=split_records(), split="test", predictor="ar",
                   forecast_intervals=True, cache_dir=str(cache))
    env.unwrapped.prepare()
    return env, cache


@pytest.mark.slow
def test_interval_fields_are_finite_ordered_and_in_the_layout(interval_env):
    env, _ = interval_env
    u = env.unwrapped
    lay = u.layout
    assert lay.names[-4:] == ("fc_z_lead_halfwidth", "fc_td_z_halfwidth", "p_unsafe",
                              "p_wave_off_contact")
    base = gym.make("DeckLanding-v0", records=split_records(), split="test", predictor="ar",
                    use_cache=False)
    assert lay.size == base.unwrapped.layout.size + len(lay.lead_times_s) + 3
    assert env.observation_space.shape == (lay.size,)
    seen_p = []
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            assert env.observation_space.contains(obs)
            f = lay.decode(obs)
            hw = f["fc_z_lead_halfwidth"]
            assert np.all(np.isfinite(hw)) and np.all(hw >= 0)
            low, high = f["fc_z_lead"] - hw, f["fc_z_lead"] + hw
            assert np.all(low <= high)
            assert 0.0 <= f["p_unsafe"] <= 1.0 and 0.0 <= f["p_wave_off_contact"] <= 1.0
            if not env.unwrapped.wave_off_allowed():
                assert f["p_wave_off_contact"] == 1.0
            seen_p.append(f["p_unsafe"])
            obs, _, term, trunc, _ = env.step(0)
            done = term or trunc
    assert len(set(np.round(seen_p, 6))) > 5  # not a constant


@pytest.mark.slow
def test_calibration_is_on_validation_cached_as_json_and_keys_the_tables(interval_env):
    env, cache = interval_env
    u = env.unwrapped
    cal = u.forecast_calibration("moderate")
    files = sorted(cache.glob("calibration-ar-moderate-*.json"))
    assert len(files) == 1
    data = json.loads(files[0].read_text())
    # the key holds the validation record as measured (the forecast is made on it)
    val = split_records()["validation"][0]
    assert u.measured(val) is not val
    assert data["key"]["validation"] == [u.measured(val).fingerprint()]
    from predictor.conformal import ConformalCalibration

    assert ConformalCalibration.from_dict(data["calibration"]).fingerprint() == cal.fingerprint()
    # the calibration is that of the env's own forecast on the validation record: forecast
    # on the measured record, residuals against the true deck, scaled by the measured spread
    venv = gym.make("DeckLanding-v0", records=split_records(), split="validation",
                    predictor="ar", cache_dir=str(cache))
    s = venv.unwrapped.scenario(0)
    assert s.record.fingerprint() == val.fingerprint()
    assert s.measured.fingerprint() == u.measured(val).fingerprint()
    seen_z = true_deck(s.measured, u.geometry)[0]
    rs = residual_set(val, s.forecasts, s.deck[0], u.forecast_spec, s.grid,
                      u.forecast_source.window_samples(u.forecast_spec, FS),
                      {"class": "deck_env.forecasts fc_z_lead",
                       "params": data["key"]["source"]}, seen_z=seen_z)
    assert calibration_from_residuals(rs).fingerprint() == cal.fingerprint()
    # split-conformal: in-sample coverage of the 90 % interval is at least 90 % at every lead
    hw = cal.halfwidth(rs.lead_times_s, 0.9) * np.maximum(rs.spreads, cal.min_spread)[:, None]
    cov = interval_coverage(rs.truth, rs.predictions - hw, rs.predictions + hw)
    assert np.all(cov.rate >= 0.9)
    # the test tables' cache key holds the fingerprint; a second env loads the JSON, not refits
    import dataclasses

    spec = dataclasses.replace(u.forecast_spec, risk=dataclasses.replace(
        u.forecast_spec.risk, calibration=cal.fingerprint()))
    path, ckey = ForecastCache(cache).key(u.scenario(0).measured, u.forecast_source, spec,
                                          u.scenario(0).grid)
    assert cal.fingerprint() in ckey and path.is_file() and "-risk-" in path.name
    again = gym.make("DeckLanding-v0", records=split_records(), split="test", predictor="ar",
                     forecast_intervals=True, cache_dir=str(cache)).unwrapped
    assert again.forecast_calibration("moderate").fingerprint() == cal.fingerprint()


@pytest.mark.parametrize("predictor", ["ar", "persistence"])
@pytest.mark.slow
def test_live_interval_fields_equal_cached_ones_exactly(predictor):
    kw = dict(records=split_records(), split="test", predictor=predictor, use_cache=False,
              forecast_intervals=True, pattern_time_s=(20.0, 30.0))
    envs = [gym.make("DeckLanding-v0", forecast_mode=m, **kw) for m in ("cached", "live")]
    rng = np.random.default_rng(0)
    n_obs = 0
    for seed in (5, 1, 9):
        obs = [e.reset(seed=seed)[0] for e in envs]
        while True:
            np.testing.assert_array_equal(obs[0], obs[1])
            n_obs += 1
            a = int(rng.random() < 0.15)
            out = [e.step(a) for e in envs]
            obs = [o[0] for o in out]
            if out[0][2] or out[0][3]:
                np.testing.assert_array_equal(obs[0], obs[1])
                break
    assert n_obs > 30


def test_oracle_intervals_are_zero_width_and_probabilities_certain():
    env = gym.make("DeckLanding-v0", records=[sea_record(amp=1.6)], predictor="oracle",
                   use_cache=False, forecast_intervals=True)
    lay = env.unwrapped.layout
    ps = set()
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            f = lay.decode(obs)
            assert np.all(f["fc_z_lead_halfwidth"] == 0.0) and f["fc_td_z_halfwidth"] == 0.0
            ps |= {f["p_unsafe"], f["p_wave_off_contact"]}
            obs, _, term, trunc, _ = env.step(0)
            done = term or trunc
    assert ps <= {0.0, 1.0} and ps == {0.0, 1.0}
    assert env.unwrapped.forecast_calibration() is None


@pytest.mark.parametrize("kw, match", [
    (dict(predictor="none", forecast_intervals=True), "predictor='none'"),
    (dict(predictor="sine", forecast_intervals=True, records=[sea_record()]), "'validation'"),
    (dict(predictor="sine", forecast_intervals=True,
          records={"train": [sea_record()], "test": [sea_record(seed=3)]}, split="test"),
     "'validation' split"),
    (dict(forecast_interval_coverage=1.0), "forecast_interval_coverage"),
    (dict(forecast_interval_coverage=0.0), "forecast_interval_coverage"),
    (dict(forecast_intervals="yes"), "forecast_intervals"),
])
def test_bad_interval_settings_raise_at_construction(kw, match):
    with pytest.raises(ValueError, match=match):
        gym.make("DeckLanding-v0", use_cache=False, **kw)


def test_error_model_without_intervals_is_an_error():
    env = gym.make("DeckLanding-v0", records=[sea_record()], predictor="none", use_cache=False)
    with pytest.raises(ValueError, match="forecast_intervals=True"):
        env.unwrapped.forecast_calibration()


def test_env_docstring_lists_the_interval_fields():
    from deck_env.env import DeckLandingEnv

    env = gym.make("DeckLanding-v0", records=split_records(), split="test", predictor="ar",
                   forecast_intervals=True, use_cache=False)
    lay = env.unwrapped.layout
    rows = lay.markdown_table().splitlines()[-4:]
    doc = [line.strip() for line in DeckLandingEnv.__doc__.splitlines()]
    start = doc.index(rows[0])
    assert doc[start:start + 4] == rows


def test_interval_env_pickles_and_its_memory_estimate_counts_the_fields():
    import pickle

    from deck_env.grid import memory_estimate

    env = gym.make("DeckLanding-v0", records=split_records(), split="test",
                   predictor="persistence", forecast_intervals=True, use_cache=False)
    env.reset(seed=0)
    again = pickle.loads(pickle.dumps(env.unwrapped))
    assert again.layout.names == env.unwrapped.layout.names
    u = env.unwrapped
    grids = [u.scenario(0).grid]
    assert memory_estimate(u.forecast_spec, grids) > memory_estimate(u.plain_spec, grids)
