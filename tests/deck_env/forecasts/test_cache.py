"""What the forecast cache key and its code version hold (issue 13): every setting that changes
the tables changes the key, and the code version follows the source files the tables' computation
imports (lazy and ``from package import module`` imports, and a foreign predictor's package).
Each test kills a bug ``scripts/mutation_test.py`` plants that the rest of the suite let survive.

Also here (the aspects marked `pinned` or `hardening`):

* The forecast cache against edited files, unstable keys and unbounded growth (issue 12, items 2 and
  9).
"""

from __future__ import annotations

import dataclasses
import importlib
import logging
import os
import sys

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401
from deck_env import forecasts
from deck_env.forecasts import cache as cache_module
from deck_env.forecasts.cache import table_checksum
from deck_env.forecasts.shrinkage import Shrinkage
from deck_env.forecasts.sources import PredictorForecasts
from deck_env.motion.record import MotionRecord
from predictor import PersistencePredictor

FS = 20.0


def sine_record(duration=150.0, seed=0, amplitude=0.8) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    ph = rng.uniform(0, 6.28, 3)
    return MotionRecord(
        t,
        {"heave": amplitude * np.sin(0.6 * t + ph[0]) + 0.3 * rng.standard_normal(t.size),
         "roll": 1.5 * np.sin(0.5 * t + ph[1]), "pitch": 1.0 * np.sin(0.7 * t + ph[2])},
        metadata={"source": "sine", "condition": "moderate", "realization": seed},
    )


@pytest.fixture(scope="module")
def setting():
    env = gym.make("DeckLanding-v0", records=[sine_record()], predictor="persistence",
                   use_cache=False)
    u = env.unwrapped
    return u.records[0], u.scenario(0).grid, u.forecast_spec


def test_the_update_interval_is_part_of_the_key(tmp_path, setting):
    rec, grid, spec = setting
    cache = forecasts.ForecastCache(tmp_path)
    src = forecasts.forecast_source("persistence")
    p1, _ = cache.key(rec, src, spec, grid)
    p2, _ = cache.key(rec, src, dataclasses.replace(spec, update_every=spec.update_every + 1),
                      grid)
    assert p1 != p2


class FixedShrinkage:
    """Stands in for the env's :class:`Shrinkage`: given weights for every channel."""

    leads_s = (0.0, 10.0)

    def __init__(self, w):
        self.w = w

    def weights(self, *args, **kwargs):
        return {"heave": self.w, "roll": self.w, "pitch": self.w}


def test_the_shrinkage_weights_are_part_of_the_key(tmp_path, setting):
    rec, grid, spec = setting
    cache = forecasts.ForecastCache(tmp_path)
    paths = set()
    for w in ((1.0, 0.5), (1.0, 0.25)):
        src = PredictorForecasts(PersistencePredictor(), name="persistence",
                                 shrinkage=FixedShrinkage(w))
        paths.add(cache.key(rec, src, spec, grid)[0])
    assert len(paths) == 2


def test_the_shrinkage_weights_file_is_keyed_by_the_train_records(tmp_path):
    def fitted(train):
        s = Shrinkage(train_records=lambda condition: train,
                      cache=forecasts.ForecastCache(tmp_path), leads_s=(0.0, 1.0))
        return s.weights(PredictorForecasts(PersistencePredictor(), name="persistence"),
                         lambda r: {"heave": r.displacement("heave")}, FS, 20.0, 0.5,
                         "moderate")

    calm = fitted([sine_record(seed=1, amplitude=0.1)])
    rough = fitted([sine_record(seed=2, amplitude=2.0)])
    assert len(list(tmp_path.glob("shrinkage-*.json"))) == 2
    # the noise dominates the calm record, so persistence is shrunk harder there
    assert calm["heave"][1] < rough["heave"][1]
    assert fitted([sine_record(seed=1, amplitude=0.1)]) == calm  # read back, the same


def test_the_shrinkage_weights_file_is_keyed_by_the_forecast_channels(tmp_path):
    """Weights of the "dof" channels are not reused for "deck_point" (other channels)."""
    train = [sine_record(seed=1)]
    s = Shrinkage(train_records=lambda condition: train, cache=forecasts.ForecastCache(tmp_path),
                  leads_s=(0.0, 1.0))
    src = PredictorForecasts(PersistencePredictor(), name="persistence")
    for channels, name in (("dof", "heave"), ("deck_point", "deck_z")):
        w = s.weights(src, lambda r, n=name: {n: r.displacement("heave")}, FS, 20.0, 0.5,
                      "moderate", channels)
        assert set(w) == {name}
    assert len(list(tmp_path.glob("shrinkage-*.json"))) == 2


def test_the_code_version_hashes_the_contents_of_the_files(tmp_path, monkeypatch):
    f = tmp_path / "numerics.py"
    monkeypatch.setattr(cache_module, "source_closure", lambda roots: (f,))
    f.write_text("GAIN = 1.0\n")
    v1 = forecasts.code_version()
    f.write_text("GAIN = 2.0\n")  # the same file name, other contents
    assert forecasts.code_version() != v1


@pytest.fixture
def toy_root(tmp_path, monkeypatch):
    """A toy project tree in tmp_path: ``deck_env.forecasts`` imports its ``tables`` module as
    ``from deck_env.forecasts import tables``; that module imports ``predictor.lazy`` inside a
    function, ``predictor.top`` at module level."""
    files = {
        "deck_env/__init__.py": "",
        "deck_env/forecasts/__init__.py": "from deck_env.forecasts import tables\n",
        "deck_env/forecasts/tables.py": ("import predictor.top\n\n\ndef compute():\n"
                                         "    from predictor.lazy import solve\n"
                                         "    return solve()\n"),
        "predictor/__init__.py": "",
        "predictor/top.py": "",
        "predictor/lazy.py": "def solve():\n    return 1\n",
        "predictor/unused.py": "",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    monkeypatch.setattr(cache_module, "_ROOT", tmp_path)
    cache_module.source_closure.cache_clear()
    yield tmp_path
    cache_module.source_closure.cache_clear()


def test_the_closure_follows_lazy_and_submodule_imports(toy_root):
    got = {p.relative_to(toy_root).as_posix()
           for p in cache_module.source_closure(("deck_env.forecasts",))}
    assert got == {"deck_env/forecasts/__init__.py", "deck_env/forecasts/tables.py",
                   "predictor/top.py", "predictor/lazy.py"}


def test_a_foreign_predictor_package_is_hashed_by_its_files(tmp_path, monkeypatch):
    pkg = tmp_path / "extpred_mutation_pin"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(
        "import numpy as np\n\n\nclass Pred:\n"
        "    def get_params(self, deep=True):\n        return {}\n\n"
        "    def fit(self, y, fs):\n        self.y = float(y[-1])\n        return self\n\n"
        "    def update(self, y):\n        self.y = float(y[-1])\n        return self\n\n"
        "    def predict(self, lead_times_s, derivative=0):\n"
        "        return np.full(np.shape(lead_times_s), self.y)\n")
    helper = pkg / "numerics.py"
    helper.write_text("GAIN = 1.0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        mod = importlib.import_module("extpred_mutation_pin")
        src = forecasts.forecast_source(mod.Pred())
        v1 = forecasts.code_version(src)
        assert forecasts.code_version(src) == v1  # stable
        helper.write_text("GAIN = 2.0\n")  # a file of the foreign package changes
        assert forecasts.code_version(src) != v1
    finally:
        sys.modules.pop("extpred_mutation_pin", None)


def test_the_code_version_does_not_hold_the_benchmarks():
    """Editing a benchmark must not throw the cached forecast tables away."""
    from deck_env.forecasts.cache import source_closure

    files = [str(f) for f in source_closure(("deck_env.forecasts",))]
    assert any(f.endswith("deck_env/forecasts/tables.py") for f in files)
    assert not [f for f in files if "/benchmark" in f], files


def test_the_key_follows_the_measured_record_noise_settings_and_seed(tmp_path):
    rec = sine_record()
    kw = dict(records=[rec], predictor="persistence", cache_dir=str(tmp_path))

    def key_of(**settings):
        u = gym.make("DeckLanding-v0", **kw, **settings).unwrapped
        sc = u.scenario(0)  # computes and stores the tables
        path, _ = forecasts.ForecastCache(tmp_path).key(sc.measured, u.forecast_source,
                                                        u.forecast_spec, sc.grid)
        assert path.is_file()  # the tables were stored under the measured record's key
        return path, u

    off, u_off = key_of(sensor_noise=0)
    # without noise: the key of the true record itself (what it was before measurement existed)
    sc = u_off.scenario(0)
    truth_key, _ = forecasts.ForecastCache(tmp_path).key(rec, u_off.forecast_source,
                                                         u_off.forecast_spec, sc.grid)
    assert off == truth_key and key_of(sensor_noise=None)[0] == off
    mru, _ = key_of()
    other_seed, _ = key_of(sensor_seed=1)
    other_noise, _ = key_of(sensor_noise={"angle_sd_deg": 0.03})
    assert len({off, mru, other_seed, other_noise}) == 4
    assert key_of()[0] == mru  # deterministic: the same settings find the same file
    assert len(list(tmp_path.glob("*.npz"))) == 4


# --- hardening: from test_cache_hardening.py ----------


class Spy:
    """Persistence forecaster counting its fits (a recompute shows as new calls)."""

    calls = 0

    def __init__(self, tag="spy", helper=None) -> None:
        self.tag = tag
        self.helper = helper

    def get_params(self, deep: bool = True) -> dict:
        return {"tag": self.tag, "helper": self.helper}

    def fit(self, y, fs):
        Spy.calls += 1
        self.y = np.array(y, dtype=float)
        self.fit_rmse_ = float(np.std(self.y))
        return self

    def update(self, y_new):
        Spy.calls += 1
        y_new = np.asarray(y_new, dtype=float)
        self.y = np.concatenate([self.y[len(y_new):], y_new])
        return self

    def predict(self, lead_times_s, derivative=0):
        lead = np.asarray(lead_times_s, dtype=float)
        return np.full(lead.shape, self.y[-1] if derivative == 0 else 0.0)


class Settings:
    """A plain parameter object without a repr of its own (its default repr has an address)."""

    def __init__(self, gain=1.0) -> None:
        self.gain = gain


def record(duration=150.0, seed=0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    ph = rng.uniform(0, 6.28, 3)
    return MotionRecord(
        t, {"heave": np.sin(0.6 * t + ph[0]), "roll": np.sin(0.5 * t + ph[1]),
            "pitch": 0.5 * np.sin(0.7 * t + ph[2])},
        metadata={"source": "test", "condition": "moderate", "realization": seed},
    )


def first_obs(cache_dir, predictor):
    env = gym.make("DeckLanding-v0", records=[record()], predictor=predictor,
                   cache_dir=str(cache_dir))
    return env.reset(seed=3, options={"record": 0})[0]


# ------------------------------------------------------------------ edited files (item 2)
def _edit(path, change):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    change(arrays)
    tables = {k: arrays[k] for k in forecasts.tables.TABLE_NAMES}
    arrays["checksum"] = np.array(table_checksum(tables))  # an attacker recomputes it
    np.savez(path, **arrays)


EDITS = {
    "shape": (lambda a: a.update(fc_lead=a["fc_lead"][:-1]), "shape"),
    "nan": (lambda a: a["pred"].__setitem__((5, 3, 0), np.nan), "non-finite"),
    "inf": (lambda a: a["fit_rmse"].__setitem__(0, np.inf), "non-finite"),
    "dtype": (lambda a: a.update(fc_td=a["fc_td"].astype(np.float64)), "dtype"),
    "columns": (lambda a: a.update(pred=a["pred"][..., :4]), "shape"),
}


@pytest.mark.hardening
@pytest.mark.parametrize("edit", sorted(EDITS))
def test_an_edited_file_with_a_recomputed_checksum_is_rejected_and_rebuilt(tmp_path, caplog,
                                                                           edit):
    change, problem = EDITS[edit]
    o1 = first_obs(tmp_path, Spy("edit"))
    (f,) = tmp_path.glob("*.npz")
    _edit(f, change)
    Spy.calls = 0
    with caplog.at_level(logging.WARNING, logger="deck_env.forecasts"):
        o2 = first_obs(tmp_path, Spy("edit"))
    assert "corrupt" in caplog.text and problem in caplog.text and str(f) in caplog.text
    assert Spy.calls > 0  # rebuilt, not used
    np.testing.assert_array_equal(o1, o2)
    # and the rebuilt file is valid again: the next env loads it without recomputing
    Spy.calls = 0
    np.testing.assert_array_equal(first_obs(tmp_path, Spy("edit")), o1)
    assert Spy.calls == 0


@pytest.mark.hardening
# ------------------------------------------------------------------ unstable keys (item 9)
def test_a_parameter_object_without_a_repr_gets_a_stable_key(tmp_path):
    Spy.calls = 0
    first_obs(tmp_path, Spy("obj", helper=Settings(2.0)))
    assert len(list(tmp_path.glob("*.npz"))) == 1
    n = Spy.calls
    first_obs(tmp_path, Spy("obj", helper=Settings(2.0)))  # a new object, the same values
    assert Spy.calls == n and len(list(tmp_path.glob("*.npz"))) == 1
    first_obs(tmp_path, Spy("obj", helper=Settings(3.0)))  # other values: another key
    assert len(list(tmp_path.glob("*.npz"))) == 2


@pytest.mark.hardening
@pytest.mark.parametrize("helper", [lambda x: x, np.random.default_rng(0)],
                         ids=["function", "generator"])
def test_a_key_holding_a_memory_address_is_not_cached(tmp_path, caplog, helper):
    with caplog.at_level(logging.INFO, logger="deck_env.forecasts"):
        first_obs(tmp_path, Spy("addr", helper=helper))
        first_obs(tmp_path, Spy("addr", helper=helper))
    assert list(tmp_path.glob("*.npz")) == []  # never written: it could never be found again
    assert "memory address" in caplog.text and "not cached" in caplog.text


# ------------------------------------------------------------------ size bound (item 9)
def _sizes(d):
    return {p.name: p.stat().st_size for p in d.glob("*.npz")}


@pytest.mark.hardening
def test_the_cache_evicts_least_recently_used_files_beyond_its_bound(tmp_path, monkeypatch):
    files = {}
    for tag in ("a", "b"):
        before = set(tmp_path.glob("*.npz"))
        first_obs(tmp_path, Spy(tag))
        (files[tag],) = set(tmp_path.glob("*.npz")) - before
    size = max(_sizes(tmp_path).values())
    os.utime(files["a"], (1_000, 1_000))
    os.utime(files["b"], (2_000, 2_000))
    first_obs(tmp_path, Spy("a"))  # a hit: "a" is now the most recently used
    monkeypatch.setenv("DECK_LANDING_CACHE_MAX_MB", str(2.5 * size / 2**20))
    first_obs(tmp_path, Spy("c"))  # three files do not fit: the least recently used goes
    left = set(tmp_path.glob("*.npz"))
    assert files["a"] in left and files["b"] not in left and len(left) == 2
    assert sum(_sizes(tmp_path).values()) <= 2.5 * size


@pytest.mark.hardening
def test_cache_limit_setting_is_validated(monkeypatch, tmp_path):
    monkeypatch.setenv("DECK_LANDING_CACHE_MAX_MB", "lots")
    with pytest.raises(ValueError, match="DECK_LANDING_CACHE_MAX_MB"):
        forecasts.ForecastCache(tmp_path)
    monkeypatch.setenv("DECK_LANDING_CACHE_MAX_MB", "-1")
    with pytest.raises(ValueError, match="DECK_LANDING_CACHE_MAX_MB"):
        forecasts.ForecastCache(tmp_path)
    monkeypatch.delenv("DECK_LANDING_CACHE_MAX_MB")
    assert forecasts.ForecastCache(tmp_path).max_bytes == \
        forecasts.cache.DEFAULT_MAX_MB * 2**20


@pytest.mark.hardening
def test_clear_removes_only_cache_files(tmp_path):
    first_obs(tmp_path, Spy("x"))
    (tmp_path / "my-data.npz").write_bytes(b"user data")
    (tmp_path / "notes.txt").write_text("keep")
    cache = forecasts.ForecastCache(tmp_path)
    info = cache.info()
    assert info["files"] == 1 and info["bytes"] > 0
    assert cache.clear() == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my-data.npz", "notes.txt"]


@pytest.mark.hardening
# ------------------------------------------------------------------ location (item 9)
def test_cache_location_order(monkeypatch, tmp_path):
    monkeypatch.setenv("DECK_LANDING_CACHE", str(tmp_path / "explicit"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert forecasts.default_cache_dir() == tmp_path / "explicit"
    monkeypatch.delenv("DECK_LANDING_CACHE")
    assert forecasts.default_cache_dir() == tmp_path / "xdg" / "deck-landing"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/path")  # the XDG spec says: ignore it
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert forecasts.default_cache_dir() == tmp_path / "home" / ".cache" / "deck-landing"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert forecasts.default_cache_dir() == tmp_path / "home" / ".cache" / "deck-landing"


@pytest.mark.hardening
@pytest.mark.parametrize("condition", ["../../../../outside/escaped", "..", "a/../../b",
                                       "/abs/path", "..\\..\\win", "x\x00y"])
def test_a_condition_naming_a_path_writes_nothing_outside_the_cache(tmp_path, condition):
    cache_dir = tmp_path / "a" / "b" / "cache"
    s = Shrinkage(train_records=lambda c: [sine_record(seed=1)],
                  cache=forecasts.ForecastCache(cache_dir), leads_s=(0.0, 1.0))
    s.weights(PredictorForecasts(PersistencePredictor(), name="persistence"),
              lambda r: {"heave": r.displacement("heave")}, FS, 20.0, 0.5, condition)
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    # every file (the weights JSON) lies in the cache directory itself, named without a
    # separator or a parent reference
    assert written and all(p.parent == cache_dir for p in written), written
    assert all("\\" not in p.name and not p.name.startswith(".") for p in written), written


def test_two_plain_parameter_values_of_one_predictor_get_their_own_cache_files(tmp_path):
    from predictor import ARPredictor

    def obs(order):
        env = gym.make("DeckLanding-v0", records=[sine_record(duration=200.0)],
                       predictor=ARPredictor(order=order, history_s=60.0, memory_s=20.0),
                       cache_dir=str(tmp_path), progress=False)
        return env.reset(seed=3, options={"record": 0})[0]

    o4, o8 = obs(4), obs(8)
    assert len(list(tmp_path.glob("*.npz"))) == 2  # one file per parameter value
    assert not np.array_equal(o4, o8)  # and each its own forecasts
    np.testing.assert_array_equal(obs(4), o4)  # read back, not recomputed differently
    assert len(list(tmp_path.glob("*.npz"))) == 2


def test_each_envs_code_version_covers_its_physics():
    from deck_env.grid import ForecastSpec
    from deck_env.rotorcraft.tables import RotorcraftSpec

    def files(spec):
        root = cache_module._ROOT
        return {p.relative_to(root).as_posix() for p in cache_module.source_closure(
            spec.code_roots)}

    fixed, rotor = files(ForecastSpec), files(RotorcraftSpec)
    assert {"deck_env/touchdown.py", "deck_env/approach.py"} <= fixed
    assert {"deck_env/rotorcraft/physics.py", "deck_env/rotorcraft/tables.py",
            "deck_env/touchdown.py"} <= rotor
    assert not any(f.startswith("deck_env/rotorcraft/") for f in fixed)


class PrivateLevel:
    """A user predictor without get_params() whose setting is a private attribute."""

    def __init__(self, level: float) -> None:
        self._level = level

    def fit(self, y, fs):
        return self

    def update(self, y_new):
        return self

    def predict(self, lead_times_s, derivative=0):
        lead = np.asarray(lead_times_s, dtype=float)
        return np.full(lead.shape, self._level if derivative == 0 else 0.0)


def test_two_instances_differing_in_a_private_attribute_get_their_own_tables(tmp_path, caplog):
    with caplog.at_level(logging.INFO, logger="deck_env.forecasts"):
        lo, hi = first_obs(tmp_path, PrivateLevel(0.1)), first_obs(tmp_path, PrivateLevel(0.9))
    assert len(list(tmp_path.glob("*.npz"))) == 2 and not np.array_equal(lo, hi)
    np.testing.assert_array_equal(first_obs(tmp_path, PrivateLevel(0.1)), lo)  # found again
    assert len(list(tmp_path.glob("*.npz"))) == 2
    # one log line says what a user class's tables are keyed on
    assert caplog.text.count("PrivateLevel) are cached under its attributes and its ") == 1


@pytest.mark.slow
def test_a_predictor_defined_in_python_c_runs_uncached_and_says_so(tmp_path):
    import subprocess
    import textwrap

    code = textwrap.dedent(f"""
        import logging, numpy as np, gymnasium as gym
        import deck_env
        from deck_env.motion import synthesize
        logging.basicConfig(level=logging.INFO, format="%(message)s")

        class Level:
            def get_params(self, deep=True):
                return {{}}
            def fit(self, y, fs):
                self.y = float(np.mean(y)); return self
            def update(self, y):
                return self
            def predict(self, lead_times_s, derivative=0):
                return np.full(np.shape(lead_times_s), self.y if derivative == 0 else 0.0)

        rec = synthesize("moderate", 3, duration=200.0)
        env = gym.make("DeckLanding-v0", records=[rec], predictor=Level(),
                       cache_dir={str(tmp_path)!r}, progress=False)
        obs, _ = env.reset(seed=1)
        print("obs", obs.shape)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert "obs (" in out.stdout
    assert "not cached: its class __main__.Level has no source file or text" in out.stderr
    assert list(tmp_path.glob("*.npz")) == []


@pytest.mark.hardening
def test_a_file_the_user_cannot_delete_is_skipped_with_a_warning(tmp_path, caplog, monkeypatch):
    cache = forecasts.ForecastCache(tmp_path, max_bytes=10)
    names = [f"t-{'a' * 24}-{'b' * 8}.npz", f"u-{'c' * 24}-{'d' * 8}.npz"]
    for n in names:
        (tmp_path / n).write_bytes(b"x" * 100)
    real = type(tmp_path).unlink

    def unlink(self, *a, **k):
        if self.name == names[0]:
            raise PermissionError(13, "Permission denied")
        return real(self, *a, **k)

    monkeypatch.setattr(type(tmp_path), "unlink", unlink)
    with caplog.at_level(logging.WARNING, logger="deck_env.forecasts"):
        gone = cache.evict()
    assert [p.name for p in gone] == [names[1]] and "cannot remove" in caplog.text
    (tmp_path / names[1]).write_bytes(b"x")
    assert cache.clear() == 1 and [p.name for p in cache.not_removed] == [names[0]]
    assert (tmp_path / names[0]).exists()


@pytest.mark.hardening
@pytest.mark.parametrize("edit", ["reverse rows", "truncate", "drop checksum"])
def test_an_edited_json_cache_file_is_rebuilt_not_used(tmp_path, caplog, edit):
    import json

    cache = forecasts.ForecastCache(tmp_path)
    path, key = cache.path("calibration-x-moderate", {"a": 1}, None, ("deck_env.forecasts",),
                           ".json")
    rows = [[0.0, 0.1, 0.2], [0.0, 0.3, 0.6]]
    cache.save_json(path, key, "calibration", {"abs_quantiles": rows})
    assert cache.load_json(path, key, "calibration") == {"abs_quantiles": rows}
    data = json.loads(path.read_text())
    if edit == "reverse rows":  # still a valid calibration, but not the one computed
        data["calibration"]["abs_quantiles"] = rows[::-1]
        path.write_text(json.dumps(data))
    elif edit == "truncate":
        path.write_text(path.read_text()[:40])
    else:
        del data["checksum"]
        path.write_text(json.dumps(data))
    with caplog.at_level(logging.WARNING, logger="deck_env.forecasts"):
        assert cache.load_json(path, key, "calibration") is None
    assert "rebuilding" in caplog.text
