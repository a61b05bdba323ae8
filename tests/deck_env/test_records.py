"""The data splits (deck_env.records.SPLITS) and the records= / split= settings: the synthetic
splits, the plain-list pool, the {split: [...]} mapping and their errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import deck_env
from deck_env.config import DeckLandingConfig
from deck_env.motion import save_motion
from deck_env.motion.record import MotionRecord
from deck_env.records import (
    RECORD_SPLITS,
    SPLITS,
    check_records,
    records_for_split,
    resolve_records,
)

FS = 20.0


def sea_record(seed: int, duration: float = 200.0) -> MotionRecord:
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS) + 1) / FS
    w = np.array([0.55, 0.7, 0.9])
    ph = rng.uniform(0, 2 * np.pi, w.size)
    heave = sum(0.4 * np.sin(wi * t + p) for wi, p in zip(w, ph, strict=True))
    pitch = sum(0.5 * np.sin(wi * t + p + 1.0) for wi, p in zip(w, ph, strict=True))
    roll = np.sin(0.6 * t + ph[0])
    return MotionRecord(t, {"heave": heave, "roll": roll, "pitch": pitch},
                        metadata={"source": "test", "realization": seed})


@pytest.fixture(scope="module")
def pools():
    return {"train": [sea_record(0), sea_record(1)], "validation": [sea_record(5)],
            "test": [sea_record(3), sea_record(4)]}


def _realizations(recs):
    return [(r.metadata.condition, r.metadata.realization) for r in recs]


def test_splits_definition():
    assert SPLITS["train"] == (0, 1, 2)
    assert SPLITS["validation"] == (5, 6, 11, 12, 13, 14)
    assert SPLITS["test"] == (3, 4, 7, 8, 9, 10)
    assert SPLITS["all"] == tuple(range(15))
    named = [set(SPLITS[s]) for s in RECORD_SPLITS]
    assert RECORD_SPLITS == ("train", "validation", "test")
    assert sum(len(s) for s in named) == len(set.union(*named)) == len(SPLITS["all"])
    assert set.union(*named) == set(SPLITS["all"])
    with pytest.raises(TypeError):
        SPLITS["train"] = (0,)  # read-only: one definition


@pytest.mark.slow
def test_synthetic_validation_and_test_splits_are_six_realizations_each():
    recs = records_for_split(None, "validation", ("low", "high"), duration_s=30.0)
    val = [5, 6, 11, 12, 13, 14]
    assert _realizations(recs) == [("low", k) for k in val] + [("high", k) for k in val]
    assert all(r.duration == pytest.approx(30.0) for r in recs)
    assert _realizations(records_for_split(None, "test", ("moderate",), duration_s=30.0)) == [
        ("moderate", k) for k in (3, 4, 7, 8, 9, 10)]
    # the env's default stays the train split
    assert _realizations(resolve_records(None, conditions=("moderate",), duration_s=30.0)) == [
        ("moderate", 0), ("moderate", 1), ("moderate", 2)]
    # validation and test records are new records, not copies of each other or of train ones
    every = records_for_split(None, "all", ("moderate",), duration_s=30.0)
    assert [r.metadata.realization for r in every] == list(range(15))
    assert len({r.fingerprint() for r in every}) == 15


@pytest.mark.slow
def test_env_replays_the_validation_split():
    env = gym.make("DeckLanding-v0", split="validation", predictor="oracle", use_cache=False,
                   record_duration_s=300.0)
    assert _realizations(env.unwrapped.records) == [("moderate", k) for k in (5, 6, 11, 12, 13, 14)]
    env.close()
    assert DeckLandingConfig().split == "train"


def test_mapping_selects_the_split(pools):
    for split in RECORD_SPLITS:
        got = records_for_split(pools, split)
        assert len(got) == len(pools[split])
        assert all(a is b for a, b in zip(got, pools[split], strict=True))
    every = records_for_split(pools, "all")
    assert [r.metadata.realization for r in every] == [0, 1, 5, 3, 4]  # train, validation, test
    # the env replays the selected split; its default is train
    env = deck_env.DeckLandingEnv(records=pools, split="test", predictor="oracle",
                                  use_cache=False)
    assert [r.metadata.realization for r in env.records] == [3, 4]
    env = deck_env.DeckLandingEnv(records=pools, predictor="oracle", use_cache=False)
    assert [r.metadata.realization for r in env.records] == [0, 1]
    # a component needing another split of the same setting
    cfg = env.config
    val = records_for_split(cfg.records, "validation", cfg.conditions, cfg.hull,
                            cfg.record_duration_s)
    assert val[0] is pools["validation"][0]


def test_mapping_of_paths_and_partial_mappings(tmp_path, pools):
    paths = []
    for r in pools["test"]:
        paths.append(save_motion(r, tmp_path / f"r{r.metadata.realization}.npz"))
    mapping = {"train": pools["train"], "test": paths}
    got = records_for_split(mapping, "test")
    assert [r.fingerprint() for r in got] == [r.fingerprint() for r in pools["test"]]
    # a single record or path per split is allowed
    assert records_for_split({"test": paths[0]}, "test")[0].fingerprint() == got[0].fingerprint()
    with pytest.raises(ValueError, match="no 'validation' split"):
        records_for_split(mapping, "validation")
    with pytest.raises(ValueError, match=r"split='validation' is not in records"):
        DeckLandingConfig(records=mapping, split="validation")
    with pytest.raises(ValueError, match=r"split='train' is not in records"):
        DeckLandingConfig(records={"test": paths})  # the default split must be present


def test_plain_list_is_one_pool(pools):
    recs = pools["train"] + pools["test"]
    assert resolve_records(recs) == recs
    assert resolve_records(recs, split="all") == recs
    assert records_for_split(recs, "all") == recs
    for split in RECORD_SPLITS:
        with pytest.raises(ValueError, match=r'records=\{"train": \[\.\.\.\], "validation"'):
            records_for_split(recs, split)
    for split in ("validation", "test"):
        with pytest.raises(ValueError, match="does not apply to a plain list"):
            resolve_records(recs, split=split)
        with pytest.raises(ValueError, match="does not apply to a plain list"):
            DeckLandingConfig(records=recs, split=split)
    # the old single-record form still works
    assert resolve_records(recs[0]) == [recs[0]]


@pytest.mark.parametrize("records,split,match", [
    ({"all": []}, "all", "'all' means every split"),
    ({"holdout": []}, "train", "unknown split key 'holdout'"),
    ({}, "train", "empty mapping"),
    ({"train": []}, "train", r"records\['train'\] is empty"),
    ({"train": [1.5]}, "train", r"records\['train'\]\[0\] must be a MotionRecord or a path"),
    ({"train": {"a": 1}}, "train", r"records\['train'\] must be a list"),
    ([], "train", "records is empty"),
    (None, "holdout", "unknown split 'holdout'"),
    (None, None, "unknown split None"),
])
def test_bad_records_settings(records, split, match):
    with pytest.raises(ValueError, match=match):
        check_records(records, split)


def test_a_record_may_not_be_in_two_splits(tmp_path, pools):
    r = pools["train"][0]
    with pytest.raises(ValueError, match=r"records\['test'\]\[1\] is the same record as "
                                         r"records\['train'\]\[0\]"):
        check_records({"train": [r], "test": [pools["test"][0], r]}, "train")
    p = save_motion(r, tmp_path / "r.csv")
    with pytest.raises(ValueError, match="belongs to one split only"):
        check_records({"train": [p], "validation": [str(tmp_path / "." / "r.csv")]}, "train")
    link = tmp_path / "elsewhere" / "link.csv"  # the same file under another name
    link.parent.mkdir()
    link.symlink_to(p)
    with pytest.raises(ValueError, match="belongs to one split only"):
        check_records({"train": [p], "test": [link]}, "train")
    # repeating a record inside one split is the user's choice
    check_records({"train": [r, r]}, "train")


def test_records_missing_dofs_are_named(pools):
    t = np.arange(100) / FS
    bad = MotionRecord(t, {"heave": np.zeros(100)}, metadata={"source": "test"})
    with pytest.raises(ValueError, match=r"records\['validation'\]\[0\] cannot be used"):
        records_for_split({"validation": [bad]}, "validation")


def test_the_sea_setting_reaches_the_synthesis_and_only_it(monkeypatch, pools):
    import deck_env.motion as motion
    from deck_env.records import DEFAULT_SEA, sea_models

    calls = []

    def fake_set(conditions, realizations, **kw):
        calls.append(kw)
        return [sea_record(r, duration=400.0).with_metadata(condition=c)
                for c in conditions for r in realizations]

    monkeypatch.setattr(motion, "scone_like_set", fake_set)
    assert DEFAULT_SEA == "short-crested" == DeckLandingConfig.sea
    assert set(sea_models()) >= {"short-crested", "long-crested"}
    records_for_split(None, "train")
    resolve_records(None, split="test", sea="long-crested")
    records_for_split(None, "validation", ("moderate",), "ddg51", 400.0, sea="short-crested")
    seas = [kw.get("sea") for kw in calls]
    if hasattr(motion.synthesis, "SEA_MODELS"):  # (a synthesis without sea models: no keyword)
        assert seas == ["short-crested", "long-crested", "short-crested"]
    # an env's sea goes to its synthesised records; given records ignore it
    calls.clear()
    env = gym.make("DeckLanding-v0", predictor="none", use_cache=False, sea="long-crested",
                   record_duration_s=400.0)
    assert env.unwrapped.records[0].n_samples == 8001 and len(calls) == 1
    assert calls[0].get("sea", "long-crested") == "long-crested"
    calls.clear()
    gym.make("DeckLanding-v0", records=pools, predictor="none", use_cache=False,
             sea="long-crested")
    assert calls == []
    with pytest.raises(ValueError, match="unknown sea 'choppy'"):
        records_for_split(None, "train", sea="choppy")


@pytest.mark.slow
def test_synthesised_records_are_cached_on_disk_and_checked(tmp_path, monkeypatch, caplog):
    """The first process synthesises and writes each record (NPZ + fingerprint JSON) to the
    cache; the next loads it, the same record bit for bit, without synthesising; an edited
    file is rebuilt (logged), never used; without a cache nothing is written."""
    import logging

    from deck_env.forecasts import ForecastCache
    from deck_env.motion import synthesis
    from deck_env.records import records_for_split

    cache = ForecastCache(tmp_path)

    def fresh(**kw):
        monkeypatch.setattr(synthesis, "_SET_CACHE", {})  # a new process's memory
        return records_for_split(None, "test", ("moderate",), duration_s=120.0, **kw)

    made = fresh(cache=cache)
    npz = sorted(tmp_path.glob("moderate-*-record-*.npz"))
    meta = sorted(tmp_path.glob("record-moderate-*.json"))
    assert len(made) == len(npz) == len(meta) == 6
    assert len(cache.files()) == 12  # counted, cleared and evicted with the rest

    def no_synthesis(*a, **k):
        raise AssertionError("synthesised although cached")

    monkeypatch.setattr(synthesis, "synthesize", no_synthesis)
    again = fresh(cache=cache)
    assert [r.fingerprint() for r in again] == [r.fingerprint() for r in made]
    assert np.array_equal(again[0].get("heave"), made[0].get("heave"))
    monkeypatch.undo()

    # a tampered file (another record under its name) is rebuilt, with a warning naming it
    save_motion(made[1], npz[0])
    with caplog.at_level(logging.WARNING, logger="deck_env.records"):
        rebuilt = fresh(cache=cache)
    assert "is corrupt" in caplog.text and str(npz[0]) in caplog.text
    assert [r.fingerprint() for r in rebuilt] == [r.fingerprint() for r in made]
    before = sorted(p.name for p in tmp_path.iterdir())
    monkeypatch.chdir(tmp_path)
    fresh()  # no cache: memory only, nothing written anywhere here
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_each_sea_model_and_realization_has_its_own_cached_record(tmp_path, monkeypatch):
    from deck_env.forecasts import ForecastCache
    from deck_env.motion import synthesis
    from deck_env.records import records_for_split

    cache = ForecastCache(tmp_path)

    def fresh(sea):
        monkeypatch.setattr(synthesis, "_SET_CACHE", {})  # a new process's memory
        return records_for_split(None, "train", ("moderate",), duration_s=60.0, sea=sea,
                                 cache=cache)

    long_ = fresh("long-crested")
    short = fresh("short-crested")
    assert [r.metadata.realization for r in short] == list(SPLITS["train"])
    prints = [r.fingerprint() for r in long_ + short]
    assert len(set(prints)) == 6  # no record served for another sea or realization
    assert len(sorted(tmp_path.glob("moderate-*-record-*.npz"))) == 6
    # and each loads back as itself
    assert [r.fingerprint() for r in fresh("long-crested")] == prints[:3]
    assert [r.fingerprint() for r in fresh("short-crested")] == prints[3:]
