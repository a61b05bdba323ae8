"""``deck-landing cache info | clear`` (issue 12, item 9)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import deck_env  # noqa: F401
from agents.cli import main
from deck_env.motion.record import MotionRecord


def _fill(cache_dir):
    t = np.arange(3001) / 20.0
    rec = MotionRecord(t, {"heave": np.sin(0.6 * t), "roll": np.sin(0.5 * t),
                           "pitch": 0.5 * np.sin(0.7 * t)},
                       metadata={"source": "test", "condition": "moderate", "realization": 0})
    gym.make("DeckLanding-v0", records=[rec], predictor="persistence",
             cache_dir=str(cache_dir)).reset(seed=0)


def test_cache_info_and_clear(tmp_path, capsys, monkeypatch):
    _fill(tmp_path)
    (tmp_path / "keep.npz").write_bytes(b"not ours")
    assert main(["cache", "info", "--cache-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert str(tmp_path) in out and "files:  1" in out and "4096 MB" in out
    monkeypatch.setenv("DECK_LANDING_CACHE", str(tmp_path))  # the default location
    monkeypatch.setenv("DECK_LANDING_CACHE_MAX_MB", "100")
    assert main(["cache", "info"]) == 0
    assert "of at most 100 MB" in capsys.readouterr().out
    assert main(["cache", "clear"]) == 0
    assert "removed 1 cache file(s)" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["keep.npz"]


def test_cache_bad_action_is_a_usage_error(capsys):
    import pytest

    with pytest.raises(SystemExit):
        main(["cache", "purge"])
    assert "invalid choice" in capsys.readouterr().err


def _record(seed, duration=200.0):
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * 20.0) + 1) / 20.0
    ph = rng.uniform(0, 6.28, 3)
    return MotionRecord(t, {"heave": np.sin(0.6 * t + ph[0]), "roll": np.sin(0.5 * t + ph[1]),
                            "pitch": 0.5 * np.sin(0.7 * t + ph[2])},
                        metadata={"source": "test", "condition": "moderate",
                                  "realization": seed})


@pytest.mark.slow
def test_cache_clear_removes_the_shrinkage_weights_and_calibrations_too(tmp_path, capsys):
    """One cache owns every file the project writes: tables, shrinkage weights, calibrations."""
    records = {"train": [_record(0)], "validation": [_record(5)], "test": [_record(3)]}
    env = gym.make("DeckLanding-v0", records=records, split="test", predictor="ar",
                   forecast_intervals=True, cache_dir=str(tmp_path))
    env.reset(seed=0)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert any(n.startswith("shrinkage-ar-") for n in names)
    assert any(n.startswith("calibration-ar-") for n in names)
    assert main(["cache", "info", "--cache-dir", str(tmp_path)]) == 0
    assert f"files:  {len(names)}" in capsys.readouterr().out
    assert main(["cache", "clear", "--cache-dir", str(tmp_path)]) == 0
    assert f"removed {len(names)} cache file(s)" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


@pytest.mark.hardening
def test_cache_commands_refuse_a_file_and_report_what_clear_could_not_remove(
        tmp_path, capsys, monkeypatch):
    f = tmp_path / "not-a-dir"
    f.write_text("x")
    assert main(["cache", "info", "--cache-dir", str(f)]) == 2
    assert "is a file, not a cache directory" in capsys.readouterr().err
    d = tmp_path / "cache"
    d.mkdir()
    name = f"t-{'a' * 24}-{'b' * 8}.npz"
    (d / name).write_bytes(b"x")
    real = type(d).unlink

    def unlink(self, *a, **k):
        if self.name == name:
            raise PermissionError(13, "Permission denied")
        return real(self, *a, **k)

    monkeypatch.setattr(type(d), "unlink", unlink)
    assert main(["cache", "clear", "--cache-dir", str(d)]) == 1
    err = capsys.readouterr().err
    assert "could not remove 1 file(s)" in err and name in err
