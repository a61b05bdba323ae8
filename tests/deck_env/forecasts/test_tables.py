"""Forecast provision: the predictor sees only the past, the update schedule, channel modes,
and the on-disk cache (hit, stale, corrupt, atomic writes)."""

from __future__ import annotations

import json
import logging

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401
from deck_env import forecasts
from deck_env.motion.record import MotionRecord

FS = 20.0


class Spy:
    """Persistence forecaster that logs the last sample it saw at every fit and update."""

    log: list[tuple[str, int, float]] = []

    def __init__(self, tag: str = "spy") -> None:
        self.tag = tag

    def get_params(self, deep: bool = True) -> dict:
        return {"tag": self.tag}

    def fit(self, y, fs):
        self.y = np.array(y, dtype=float)
        self.fit_rmse_ = float(np.std(self.y))
        Spy.log.append(("fit", len(y), float(self.y[-1])))
        return self

    def update(self, y_new):
        y_new = np.asarray(y_new, dtype=float)
        self.y = np.concatenate([self.y[len(y_new):], y_new])
        Spy.log.append(("update", len(y_new), float(y_new[-1])))
        return self

    def predict(self, lead_times_s, derivative=0):
        lead = np.asarray(lead_times_s, dtype=float)
        return np.full(lead.shape, self.y[-1] if derivative == 0 else 0.0)


def clock_record(duration=120.0) -> MotionRecord:
    """Heave equal to the time itself, so a predictor's last value says what it has seen."""
    t = np.arange(int(duration * FS) + 1) / FS
    return MotionRecord(
        t, {"heave": t.copy(), "roll": -t / 1000, "pitch": -t / 1000},
        metadata={"source": "clock", "condition": "moderate", "realization": 0},
    )


def sine_record(duration=150.0, seed=0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    ph = rng.uniform(0, 6.28, 3)
    return MotionRecord(
        t,
        {"heave": 0.8 * np.sin(0.6 * t + ph[0]), "roll": 1.5 * np.sin(0.5 * t + ph[1]),
         "pitch": 1.0 * np.sin(0.7 * t + ph[2])},
        metadata={"source": "sine", "condition": "moderate", "realization": seed},
    )


def heave_log():
    return [e for e in Spy.log if e[2] > 0]


def test_predictor_sees_only_the_past_cached():
    Spy.log.clear()
    # the clock's exact values say what was seen: no sensor noise
    env = gym.make("DeckLanding-v0", records=[clock_record()], predictor=Spy(), use_cache=False,
                   sensor_noise=0)
    env.reset(seed=0)
    log = heave_log()
    u = env.unwrapped
    grid = u.scenario(0).grid
    assert log[0][0] == "fit" and log[0][1] == u.forecast_source.window_samples(
        u.forecast_spec, grid.fs) == 1000  # the env's 50 s window at 20 Hz
    assert all(e[0] == "update" and e[1] == 10 for e in log[1:])  # 0.5 s of 20 Hz samples
    seen = np.array([e[2] for e in log])
    np.testing.assert_allclose(seen, grid.time(np.arange(grid.k_first, grid.k_first + grid.n_k)))
    assert len(Spy.log) == 3 * grid.n_k  # one clone per channel


def test_predictor_sees_only_the_past_live():
    Spy.log.clear()
    env = gym.make("DeckLanding-v0", records=[clock_record()], predictor=Spy(), use_cache=False,
                   forecast_mode="live", sensor_noise=0)
    obs, info = env.reset(seed=0)
    for _ in range(10):
        seen = [e[2] for e in heave_log()]
        # the on-board predictor has tracked the record from the first decision time up to now,
        # and never further
        assert seen[-1] == pytest.approx(info["time_s"]) and max(seen) <= info["time_s"] + 1e-9
        assert seen[0] == pytest.approx(env.unwrapped.scenario(0).grid.time(
            env.unwrapped.scenario(0).grid.k_first))
        np.testing.assert_allclose(np.diff(seen), 0.5)  # every 0.5 s update, in order
        obs, r, term, trunc, info = env.step(0)
    # persistence: the forecast is the last value, the current deck height
    v = env.unwrapped.layout.decode(obs)
    assert v["fc_td_z"] == pytest.approx(v["deck_z"], rel=1e-5)


def test_update_schedule():
    Spy.log.clear()
    env = gym.make("DeckLanding-v0", records=[clock_record()], predictor=Spy(), use_cache=False,
                   forecast_update_s=2.0, sensor_noise=0)
    env.reset(seed=0)
    log = heave_log()
    grid = env.unwrapped.scenario(0).grid
    assert all(e[1] == 40 for e in log[1:])  # 2 s of samples per update
    seen = np.array([e[2] for e in log])
    assert np.all(np.round(seen[1:] / 2.0, 9) % 1 == 0)  # on the absolute 2 s grid
    assert len(log) == len(np.unique(grid.time(np.arange(grid.k_first, grid.k_first + grid.n_k))
                                     // 2.0))
    with pytest.raises(ValueError, match="multiple of decision_dt"):
        gym.make("DeckLanding-v0", records=[clock_record()], forecast_update_s=0.7)


@pytest.mark.parametrize("mode", ["cached", "live"])
def test_predictor_sees_the_measured_record_not_the_truth(mode):
    # with sensor noise (the default) the predictor fits and updates on the measured channels:
    # at every update it has seen the measured clock up to the window end, never the true one
    Spy.log.clear()
    env = gym.make("DeckLanding-v0", records=[clock_record()], predictor=Spy(), use_cache=False,
                   forecast_mode=mode)
    env.reset(seed=0)
    for _ in range(5):
        env.step(0)
    sc = env.unwrapped.scenario(0)
    assert sc.measured is not sc.record
    seen = np.array([e[2] for e in Spy.log[0::3]])  # the heave clone (channels in order)
    g = sc.grid
    ends = g.last_sample(g.k_first + np.arange(seen.size))
    assert seen.size > 5
    np.testing.assert_array_equal(seen, sc.measured.displacement("heave")[ends])
    assert np.all(seen != sc.record.displacement("heave")[ends])


@pytest.mark.parametrize("channels", ["dof", "deck_point"])
def test_channel_modes_agree_for_persistence(channels):
    env = gym.make("DeckLanding-v0", records=[sine_record()], predictor="persistence",
                   use_cache=False, forecast_channels=channels)
    obs, _ = env.reset(seed=0)
    v = env.unwrapped.layout.decode(obs)
    assert v["fc_z_lead"] == pytest.approx(np.full(10, v["deck_z"]), rel=1e-5, abs=1e-6)
    assert v["fc_td_roll"] == pytest.approx(v["deck_roll"], abs=1e-5)


def test_oracle_predicted_touchdown_matches_the_true_outcome():
    from deck_env.touchdown import OUTCOMES, TouchdownBatch, classify

    env = gym.make("DeckLanding-v0", records=[sine_record(duration=400.0)], predictor="oracle",
                   use_cache=False, glidepath_sd_m=0.0, history_s=50.0)
    u = env.unwrapped
    agree = n = 0
    for seed in range(60):
        obs, info = env.reset(seed=seed)
        v = u.layout.decode(obs)
        td = TouchdownBatch(**{k: np.array([v[f]]) for k, f in [
            ("sink_rate", "pred_sink_rate"), ("touchdown_x", "pred_touchdown_x"),
            ("ramp_clearance", "pred_ramp_clearance"), ("roll", "pred_roll"),
            ("pitch", "pred_pitch")]}, d=np.array([0.0]), contact=np.array([True]),
            min_clearance=np.array([0.0]))
        predicted = OUTCOMES[int(classify(td, u.limits)[0])]
        agree += predicted == u.oracle_outcome()
        n += 1
    assert agree / n >= 0.95


# ------------------------------------------------------------------------------- cache
@pytest.fixture()
def cache_env(tmp_path):
    def make():
        return gym.make("DeckLanding-v0", records=[sine_record()], predictor=Spy("cache"),
                        cache_dir=str(tmp_path))

    return make, tmp_path


def first_obs(env):
    return env.reset(seed=3, options={"record": 0})[0]


def test_cache_hit(cache_env):
    make, path = cache_env
    Spy.log.clear()
    o1 = first_obs(make())
    files = list(path.glob("*.npz"))
    assert len(files) == 1 and not list(path.glob("*.tmp"))
    n_calls = len(Spy.log)
    assert n_calls > 0
    o2 = first_obs(make())
    assert len(Spy.log) == n_calls  # loaded, not recomputed
    np.testing.assert_array_equal(o1, o2)


def test_cache_stale_is_rebuilt(cache_env, caplog):
    make, path = cache_env
    o1 = first_obs(make())
    (f,) = path.glob("*.npz")
    with np.load(f, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["key"] = np.array(str(arrays["key"]).replace('"code": "', '"code": "old-'))
    np.savez(f, **arrays)
    Spy.log.clear()
    with caplog.at_level(logging.WARNING, logger="deck_env.forecasts"):
        o2 = first_obs(make())
    assert "stale" in caplog.text
    assert len(Spy.log) > 0  # recomputed
    np.testing.assert_array_equal(o1, o2)
    with np.load(f, allow_pickle=False) as z:
        assert '"code": "old-' not in str(z["key"])  # rewritten


@pytest.mark.parametrize("damage", ["garbage", "truncate", "values"])
def test_cache_corrupt_is_rebuilt(cache_env, caplog, damage):
    make, path = cache_env
    o1 = first_obs(make())
    (f,) = path.glob("*.npz")
    if damage == "garbage":
        f.write_bytes(b"not an npz file at all")
    elif damage == "truncate":
        f.write_bytes(f.read_bytes()[:200])
    else:  # valid file, same key, tampered numbers: the checksum catches it
        with np.load(f, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["fc_lead"] = arrays["fc_lead"] + 1.0
        np.savez(f, **arrays)
    Spy.log.clear()
    with caplog.at_level(logging.WARNING, logger="deck_env.forecasts"):
        o2 = first_obs(make())
    assert "corrupt" in caplog.text
    assert len(Spy.log) > 0
    np.testing.assert_array_equal(o1, o2)


def test_cache_key_depends_on_record_predictor_and_settings(tmp_path):
    cache = forecasts.ForecastCache(tmp_path)
    env = gym.make("DeckLanding-v0", records=[sine_record()], predictor="persistence",
                   use_cache=False)
    u = env.unwrapped
    rec, grid, src = u.records[0], u.scenario(0).grid, u.forecast_source
    p1, k1 = cache.key(rec, src, u.forecast_spec, grid)
    p2, _ = cache.key(sine_record(seed=1), src, u.forecast_spec, grid)
    p3, _ = cache.key(rec, forecasts.forecast_source(Spy()), u.forecast_spec, grid)
    import dataclasses

    spec2 = dataclasses.replace(u.forecast_spec, window_s=40.0)
    p4, _ = cache.key(rec, src, spec2, grid)
    assert len({p1, p2, p3, p4}) == 4
    assert '"code"' in k1 and rec.fingerprint() in k1
    # the code version is part of the file name: two checkouts sharing a cache coexist
    assert forecasts.code_version(src).split("-")[-1][:8] in p1.name


def test_default_cache_dir(monkeypatch, tmp_path):
    monkeypatch.setenv("DECK_LANDING_CACHE", str(tmp_path / "c"))
    assert forecasts.default_cache_dir() == tmp_path / "c"
    monkeypatch.delenv("DECK_LANDING_CACHE")
    assert forecasts.default_cache_dir().name == "deck-landing"


@pytest.mark.parametrize("predictor", ["sine", "ar"])
def test_real_predictor_tables_are_reproducible_bit_for_bit(predictor):
    from deck_env.motion import synthesize

    rec = synthesize("moderate", 3, duration=110.0)
    envs = [gym.make("DeckLanding-v0", records=[rec], predictor=predictor, use_cache=False)
            for _ in range(2)]
    t1, t2 = (e.unwrapped.prepare().scenario(0).forecasts.arrays() for e in envs)
    for k in t1:
        np.testing.assert_array_equal(t1[k], t2[k])
    # forecasts of a real predictor beat the window mean at 2 s in this sea
    d = envs[0].unwrapped.scenario(0)
    t = d.grid.time(d.grid.ks) + 2.0
    ok = t <= rec.time[-1]
    truth = np.interp(t[ok], rec.time, d.deck[0])
    err = t1["fc_lead"][ok, 1] - truth
    assert np.sqrt(np.mean(err**2)) < np.std(d.deck[0])


class Broken(Spy):
    def predict(self, lead_times_s, derivative=0):
        return np.full(np.shape(lead_times_s), np.nan)


def test_non_finite_forecasts_are_an_error_naming_the_predictor():
    env = gym.make("DeckLanding-v0", records=[sine_record()], predictor=Broken(), use_cache=False)
    with pytest.raises(ValueError, match="non-finite"):
        env.reset(seed=0)


def test_code_version_covers_every_module_the_tables_import():
    from pathlib import Path

    from deck_env.forecasts.cache import source_closure

    root = Path(deck_env.__file__).resolve().parents[1]
    files = {f.relative_to(root).as_posix() for f in source_closure(("deck_env.forecasts",))}
    # the predictor's numerics live in private helper modules; the touchdown solver, the
    # approach constants and the record's point motion determine the tables too
    assert {"predictor/sine_summation.py", "predictor/_fast_fit.py", "predictor/base.py",
            "deck_env/touchdown.py", "deck_env/approach.py", "deck_env/motion/record.py",
            "deck_env/forecasts/tables.py"} <= files
    # nothing outside the computation (the env, its config, the agents)
    assert not {"deck_env/env.py", "deck_env/config.py"} & files
    assert not any(f.startswith("agents/") for f in files)
    assert forecasts.code_version(forecasts.forecast_source("sine")).startswith(
        f"{forecasts.cache.FORMAT_VERSION}-")


@pytest.mark.parametrize("predictor", ["sine", "ar", "persistence"])
@pytest.mark.parametrize("update", [None, 1.0])
@pytest.mark.slow
def test_live_observations_equal_cached_ones_exactly(predictor, update):
    """The on-board predictor tracks the record continuously in both modes: same seeds and
    actions give identical observations, across resets (back in time: snapshots) and pattern
    jumps (forward: replayed updates)."""
    rec = sine_record(duration=260.0, seed=4)
    kw = dict(records=[rec], predictor=predictor, use_cache=False, forecast_update_s=update,
              pattern_time_s=(20.0, 30.0))
    assert_live_equals_cached(kw)


def assert_live_equals_cached(kw, seeds=(5, 1, 9, 2), min_obs=40):
    """Same seeds and actions in a cached and a live env of settings ``kw``: identical
    observations, rewards and ends; returns the cached env's observations."""
    envs = [gym.make("DeckLanding-v0", forecast_mode=m, **kw) for m in ("cached", "live")]
    rng = np.random.default_rng(0)
    seen = []
    for seed in seeds:  # random starts: forward and backward moves of the live tracker
        obs = [e.reset(seed=seed)[0] for e in envs]
        while True:
            np.testing.assert_array_equal(obs[0], obs[1])
            seen.append(obs[0])
            a = int(rng.random() < 0.15)
            out = [e.step(a) for e in envs]
            obs = [o[0] for o in out]
            assert out[0][1:4] == out[1][1:4]
            if out[0][2] or out[0][3]:
                np.testing.assert_array_equal(obs[0], obs[1])
                break
    assert len(seen) > min_obs
    return np.stack(seen)


@pytest.mark.slow
def test_live_observations_equal_cached_ones_with_sensor_noise():
    """Live mode forecasts from the measured record as the tables do, whatever the noise."""
    rec = sine_record(duration=260.0, seed=4)
    kw = dict(records=[rec], predictor="ar", use_cache=False, pattern_time_s=(20.0, 30.0))
    loud = {"angle_sd_deg": 0.2, "linear_sd_m": 0.2, "correlation_time_s": 0.5}
    noisy = assert_live_equals_cached(dict(kw, sensor_noise=loud, sensor_seed=7), seeds=(5, 1),
                                      min_obs=15)
    u = gym.make("DeckLanding-v0", sensor_noise=loud, sensor_seed=7, **kw).unwrapped
    assert u.scenario(0).measured is not u.scenario(0).record
    clean = assert_live_equals_cached(dict(kw, sensor_noise=0), seeds=(5, 1), min_obs=15)
    assert noisy.shape == clean.shape and not np.array_equal(noisy, clean)


@pytest.mark.slow
def test_live_snapshots_stay_bounded_and_restores_are_exact():
    """Live mode keeps its tracker snapshots at fixed grid indices (every ``snapshot_every``-th
    update): jumping around the record many times adds none beyond those, and every row, reached
    by restores and replays, equals the row of a tracker that only went forward."""
    from deck_env.forecasts import LiveForecaster

    rec = sine_record(duration=260.0, seed=4)
    u = gym.make("DeckLanding-v0", records=[rec], predictor="sine", use_cache=False).unwrapped
    grid = u.scenario(0).grid
    args = (rec, u.forecast_source, u.forecast_spec, grid)
    forward = LiveForecaster(*args, snapshot_every=4)
    ks = list(range(grid.k_first, grid.k_first + grid.n_k))
    reference = {k: forward.row(k) for k in ks}
    jumper = LiveForecaster(*args, snapshot_every=4)
    rng = np.random.default_rng(2)
    sizes = []
    for _ in range(6):
        for k in rng.permutation(ks)[:60]:  # back and forth across the record
            row = jumper.row(int(k))
            for name in ("fc_td", "fc_lead", "pred", "wave_off", "fit_rmse"):
                np.testing.assert_array_equal(getattr(row, name), getattr(reference[k], name))
        sizes.append(len(jumper.snapshot_indices))
    assert all((k // u.forecast_spec.update_every) % 4 == 0 for k in jumper.snapshot_indices)
    assert sizes[-1] <= grid.n_k // 4 + 1 and forward.snapshot_indices


class LongSpy(Spy):
    """A Spy that asks for 120 s of history."""

    history_s = 120.0


def test_each_predictor_gets_the_history_it_asks_for_and_the_same_approaches():
    Spy.log.clear()
    rec = clock_record(duration=400.0)
    kw = dict(records=[rec], use_cache=False, history_s=150.0, sensor_noise=0)
    long_env = gym.make("DeckLanding-v0", predictor=LongSpy(), **kw)
    long_env.reset(seed=0)
    fit = heave_log()[0]
    assert fit[0] == "fit" and fit[1] == 120 * 20  # its own history, not the env's 50 s window
    assert fit[2] == pytest.approx(150.0)  # fitted at the first decision time, after 150 s
    short = gym.make("DeckLanding-v0", predictor=Spy(), **kw)
    none = gym.make("DeckLanding-v0", predictor="none", **kw)
    for seed in range(20):  # the same seed starts the same approach whatever the predictor
        t = {e.reset(seed=seed)[1]["time_s"] for e in (long_env, short, none)}
        assert len(t) == 1 and t.pop() >= 150.0
    # a predictor cannot see more than the env's history
    capped = gym.make("DeckLanding-v0", predictor=LongSpy(), records=[rec], use_cache=False,
                      history_s=100.0)
    assert capped.unwrapped.forecast_source.window_s(capped.unwrapped.forecast_spec) == 100.0
    with pytest.raises(ValueError, match="history_s"):
        gym.make("DeckLanding-v0", records=[rec], history_s=20.0)


def test_default_history_is_the_longest_builtin_one():
    from deck_env.forecasts import builtin_history_s

    env = gym.make("DeckLanding-v0", records=[clock_record(duration=1900.0)], predictor="none",
                   use_cache=False)
    u = env.unwrapped
    assert u.forecast_spec.history == builtin_history_s(50.0) == 600.0  # the AR's history_s
    assert u.scenario(0).grid.time(u.scenario(0).grid.first_start) >= builtin_history_s(50.0)
    # a short record keeps two thirds for approaches
    short = gym.make("DeckLanding-v0", records=[clock_record(duration=300.0)],
                     predictor="none", use_cache=False)
    assert short.unwrapped.forecast_spec.history == pytest.approx(100.0)


@pytest.mark.slow
def test_builtin_sine_and_ar_are_shrunk_with_weights_from_the_train_split(tmp_path, caplog):
    from predictor import (
        ShrunkPredictor,
        SineSummationPredictor,
        WindowMeanPredictor,
        decaying_prior,
    )

    train = [sine_record(duration=330.0, seed=s) for s in (11, 12)]
    test = [sine_record(duration=330.0, seed=13)]
    recs = {"train": train, "test": test}
    env = gym.make("DeckLanding-v0", records=recs, split="test", predictor="ar",
                   cache_dir=str(tmp_path))
    u = env.unwrapped
    src = u.forecast_source
    assert src.shrink and src.name == "ar"
    w = src.channel_weights(test[0], u.forecast_spec)
    assert set(w) == {"heave", "roll", "pitch"}
    assert all(len(v) == len(src.shrinkage.leads_s) and all(0 <= x <= 1 for x in v)
               for v in w.values())
    models = src.channel_predictors(test[0], u.forecast_spec, ("heave", "roll", "pitch"))
    assert all(isinstance(m, ShrunkPredictor) for m in models.values())
    # the weights are cached as JSON beside the tables, and are part of the tables' key
    (f,) = tmp_path.glob("shrinkage-ar-moderate-*.json")
    assert set(json.loads(f.read_text())["weights"]) == {"heave", "roll", "pitch"}
    # fitted on the train records as the ship's sensor measures them (what the predictor sees)
    key_train = json.loads(f.read_text())["key"]["train"]
    assert key_train == [u.measured(r).fingerprint() for r in train]
    assert key_train != [r.fingerprint() for r in train]
    assert "shrinkage" in src.identity(test[0], u.forecast_spec)
    env.reset(seed=0)
    # a second env loads the weights instead of fitting them again
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="deck_env.forecasts.shrinkage"):
        again = gym.make("DeckLanding-v0", records=recs, split="test", predictor="ar",
                         cache_dir=str(tmp_path))
        assert again.unwrapped.forecast_source.channel_weights(
            test[0], again.unwrapped.forecast_spec) == w
    assert "fitting shrinkage" not in caplog.text
    # "ar-raw" is the same AR unshrunk; a plain list has no train split: unshrunk too
    raw = gym.make("DeckLanding-v0", records=recs, split="test", predictor="ar-raw",
                   cache_dir=str(tmp_path)).unwrapped
    assert raw.forecast_source.channel_weights(test[0], raw.forecast_spec) is None
    plain = gym.make("DeckLanding-v0", records=test, predictor="ar", cache_dir=str(tmp_path))
    pu = plain.unwrapped
    assert pu.forecast_source.channel_weights(test[0], pu.forecast_spec) is None
    # ... so its channels learn their weights online from the record itself, and say so
    online = pu.forecast_source.channel_predictors(test[0], pu.forecast_spec,
                                                   ("heave", "roll", "pitch"))
    assert all(isinstance(m, ShrunkPredictor) and m.online for m in online.values())
    ident = pu.forecast_source.identity(test[0], pu.forecast_spec)["shrinkage"]
    assert ident["online"] == {"prior_decay_s": None, "prior_origins": 120.0}
    assert "weights" not in ident
    # the AR starts from its unshrunk forecast, the sine (and a user's predictor) from a prior
    # that decays with the lead (deck_env.forecasts.shrinkage.ONLINE_PRIORS)
    assert all(m.weights == (1.0,) * len(m.weights) for m in online.values())
    shrink = pu.forecast_source.shrinkage
    sine = shrink.online(SineSummationPredictor(), "sine")
    assert sine.weights == decaying_prior(shrink.leads_s, 8.0) and sine.prior_origins == 20.0
    mine = shrink.online(WindowMeanPredictor(), "custom")
    assert mine.weights == sine.weights and shrink.online_identity("custom")["online"] == {
        "prior_decay_s": 8.0, "prior_origins": 20.0}
    assert raw.forecast_source.channel_predictors(test[0], raw.forecast_spec,
                                                  ("heave",)).__class__ is not dict


def test_a_first_reset_that_computes_says_what_off_a_terminal(tmp_path, capfd):
    # the Python API with progress unset (None): a line names the predictor and the record
    import gymnasium as gym

    from deck_env.motion import synthesize

    recs = {"train": [synthesize("moderate", 0, duration=200.0)],
            "test": [synthesize("moderate", 3, duration=200.0)]}
    env = gym.make("DeckLanding-v0", records=recs, predictor="ar", cache_dir=str(tmp_path))
    env.reset(seed=0)
    err = capfd.readouterr().err
    assert "shrinkage weights of ar (1 train records): heave done (1/" in err
    assert "forecasts (ar, record moderate-0): started (" in err  # the default split: train
    env.reset(seed=1)  # the tables are cached: nothing more to say
    assert "started" not in capfd.readouterr().err


def synthetic_decks(spec, n=6, seed=3):
    """``(n, 5, n_f)`` smooth deck forecasts on the spec's lead grid (z, vz, roll, pitch, pitch
    rate), amplitudes from calm to ramp strikes and early contacts."""
    rng = np.random.default_rng(seed)
    t = spec.lead_grid
    out = []
    for a in np.linspace(0.2, 3.0, n):
        w, ph = rng.uniform(0.4, 0.9, 3), rng.uniform(0, 6.28, 3)
        z, vz = a * np.sin(w[0] * t + ph[0]), a * w[0] * np.cos(w[0] * t + ph[0])
        roll = 2 * a * np.sin(w[1] * t + ph[1])
        pitch = a * np.sin(w[2] * t + ph[2])
        out.append(np.stack([z, vz, roll, pitch, a * w[2] * np.cos(w[2] * t + ph[2])]))
    return np.stack(out)


@pytest.mark.parametrize("intervals", [False, True])
def test_one_row_derive_equals_the_batch_rows_bit_for_bit(intervals):
    """Live mode derives one decision step of one forecast (the one-row path, with what does
    not depend on the forecast computed once per spec and step): every array equals that step
    of the batch path's tables, bit for bit, with and without the risk arrays."""
    import dataclasses

    from deck_env.forecasts.tables import derive_tables
    from deck_env.forecasts.uncertainty import RiskSpec

    u = gym.make("DeckLanding-v0", records=[sine_record()], predictor="persistence",
                 forecast_mode="live", use_cache=False).unwrapped
    spec = u.forecast_spec
    if intervals:
        spec = dataclasses.replace(spec, risk=RiskSpec(3.9, 10.0, 8.0, 3.05, 0.5))
    decks = synthetic_decks(spec)
    batch = derive_tables(decks, spec, risk=spec.risk)
    assert np.isnan(batch["pred"][..., 2]).any() and (batch["wave_off"] < 0).any()
    for i, deck in enumerate(decks):
        for j in range(len(spec.ttg)):
            for _ in range(2):  # the step's plan computed, then reused
                one = derive_tables(deck[None], spec, steps=np.array([j]), risk=spec.risk)
                assert sorted(one) == sorted(batch)
                for name, v in one.items():
                    ref = batch[name][i : i + 1, j : j + 1]
                    if name == "fc_lead":
                        ref = batch[name][i : i + 1]
                    assert v.dtype == ref.dtype and v.shape == ref.shape, name
                    np.testing.assert_array_equal(v, ref, err_msg=f"{name} step {j}")
    # another spec (another approach speed) gets its own plans, not the first one's
    slow = dataclasses.replace(spec, approach=dataclasses.replace(
        spec.approach, approach_speed_kn=110.0))
    j = len(spec.ttg) // 2
    one = derive_tables(decks[:1], slow, steps=np.array([j]), risk=slow.risk)
    ref = derive_tables(decks[:1], slow, risk=slow.risk)
    np.testing.assert_array_equal(one["pred"][0, 0], ref["pred"][0, j])


@pytest.mark.parametrize("channels", ["dof", "deck_point"])
def test_deck_from_channels_in_place_equals_the_whole_array_formulas(channels):
    """The deck quantities are evaluated into the output rows (live mode's per-step cost): the
    same doubles as the whole-array expressions, and other dtypes or shapes take those."""
    from deck_env.approach import LandingGeometry
    from deck_env.forecasts.tables import _deck_from_channels_any, deck_from_channels

    geometry = LandingGeometry(-4.5, 1.3, -60.0, -5.0, 20.0)
    rng = np.random.default_rng(5)
    for n in (2, 7, 204, 1001):
        val = rng.normal(size=(3, n)) * np.array([[1.5], [4.0], [2.0]])
        der = rng.normal(size=(3, n))
        got, ref = deck_from_channels(channels, geometry, val, der), \
            _deck_from_channels_any(channels, geometry, val, der)
        assert got.dtype == ref.dtype == np.float64 and got.shape == ref.shape == (5, n)
        assert got.tobytes() == ref.tobytes()
        if channels == "dof":
            z = val[0] + 1.3 * np.sin(np.deg2rad(val[1])) + 4.5 * np.sin(np.deg2rad(val[2]))
            np.testing.assert_allclose(got[0], z, rtol=1e-12, atol=1e-12)
    f32 = deck_from_channels(channels, geometry, val.astype(np.float32), der.astype(np.float32))
    assert f32.dtype == np.float32
    one = deck_from_channels(channels, geometry, val[:, 0], der[:, 0])  # one lead
    assert one.shape == (5,)
    np.testing.assert_allclose(one, ref[:, 0], rtol=1e-14, atol=1e-14)


def test_live_seek_restores_the_latest_snapshot_at_or_before_the_target():
    """Live mode moves its tracker from the latest snapshot at or before the target whenever
    one lies ahead of the tracker (a restore costs less than an update), replaying only the
    updates after it: counted with the Spy's log."""
    from deck_env.forecasts import LiveForecaster

    rec = clock_record()
    u = gym.make("DeckLanding-v0", records=[rec], predictor=Spy(), use_cache=False,
                 forecast_mode="live", sensor_noise=0).unwrapped
    grid = u.scenario(0).grid
    f = LiveForecaster(rec, u.forecast_source, u.forecast_spec, grid, snapshot_every=4)
    k0 = grid.k_first
    Spy.log.clear()
    for k in range(k0, k0 + 30):  # the first pass: one fit, one update per step
        f.row(k, 0)
    assert [e[0] for e in heave_log()] == ["fit"] + ["update"] * 29
    snaps = f.snapshot_indices
    assert list(snaps) == sorted(snaps) and len(snaps) >= 6

    def updates(k):
        Spy.log.clear()
        f.row(k, 0)
        return len(heave_log())

    s = snaps[3]
    assert updates(s) == 0  # back onto a snapshot: restored, nothing replayed
    assert updates(s + 2) == 2  # forward, no snapshot between: replayed
    assert updates(snaps[4]) == 0  # forward onto the next snapshot: restored
    assert updates(snaps[2] + 3) == 3  # back: the latest snapshot before it, not an earlier one
    assert updates(snaps[-1] + 1) == 1  # far ahead: from the latest snapshot, not replaying all
    assert f.snapshot_indices == snaps  # revisits add none
