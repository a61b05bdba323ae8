"""predictor._lib.progress: off a terminal, long work writes throttled lines on stderr."""

from __future__ import annotations

import pytest

from predictor._lib import progress as progress_mod
from predictor._lib.progress import Progress


class _Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def clock(monkeypatch):
    c = _Clock()
    monkeypatch.setattr(progress_mod.time, "perf_counter", c)
    return c


def test_lines_at_most_every_interval_and_a_last_one(clock, capsys):
    with Progress(10, "sweep", enabled=True, unit="episodes", every_s=5.0) as p:
        for _ in range(10):
            clock.t += 2.0  # 2 s per unit: a line after units 3, 6 and 9 (6, 12, 18 s)
            p.update()
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["sweep: 3/10 episodes (6 s)", "sweep: 6/10 episodes (12 s)",
                     "sweep: 9/10 episodes (18 s)", "sweep: 10/10 episodes (20 s)"]


def test_short_work_and_disabled_progress_stay_silent(clock, capsys):
    with Progress(4, "quick", enabled=True, every_s=10.0) as p:
        for _ in range(4):
            clock.t += 1.0
            p.update()
    with Progress(4, "off", enabled=False, every_s=1.0) as p:
        for _ in range(4):
            clock.t += 5.0
            p.update()
    assert capsys.readouterr().err == ""


def test_close_twice_writes_one_last_line(clock, capsys):
    p = Progress(2, "x", every_s=1.0)
    clock.t += 3.0
    p.close()
    p.close()
    assert capsys.readouterr().err.count("\n") == 1


def test_rejects_a_non_positive_interval():
    with pytest.raises(ValueError, match="every_s"):
        Progress(1, "x", every_s=0)


def test_announce_writes_a_start_line_off_a_terminal(clock, capsys):
    with Progress(4, "forecasts (ar, record moderate-3)", unit="steps", announce=True) as p:
        p.update(4)
    with Progress(4, "quiet", enabled=False, announce=True):
        pass
    assert capsys.readouterr().err == "forecasts (ar, record moderate-3): started (4 steps)\n"
