"""agents.benchmark.cli_timing: cold runs get fresh caches and warm runs reuse them, stage times
come from each run's results.json, the target's verdict, and a failing command's error."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agents.benchmark import cli_timing
from agents.benchmark.cli_timing import TARGET_S, TimedRun, markdown, run, summary, write
from agents.benchmark.reports import REPORT_SUBDIR


def _fake(calls: list[list[str]], walls: list[float]):
    def time_command(argv, log=print):
        calls.append(list(argv))
        out = Path(argv[argv.index("-o") + 1]) / REPORT_SUBDIR
        out.mkdir(parents=True)
        (out / "results.json").write_text(json.dumps({"timings_s": {"prepare": 1.5,
                                                                    "total": 2.0}}))
        return walls[len(calls) - 1], ""
    return time_command


def test_cold_runs_get_fresh_caches_and_warm_runs_reuse_them(tmp_path, monkeypatch):
    calls: list[list[str]] = []
    monkeypatch.setattr(cli_timing, "time_command", _fake(calls, [200.0, 60.0, 700.0]))
    runs = (TimedRun("q cold", ("--quick",), True), TimedRun("q warm", ("--quick",), False),
            TimedRun("evaluate (defaults), cold cache", (), True))
    timings = run(runs, workdir=tmp_path, log=lambda m: None)
    caches = [c[c.index("--cache-dir") + 1] for c in calls]
    assert caches[0] == caches[1] != caches[2]
    assert [t.wall_s for t in timings] == [200.0, 60.0, 700.0]
    assert timings[0].stages_s == {"prepare": 1.5, "total": 2.0}
    assert [t.command for t in timings] == ["deck-landing evaluate --quick"] * 2 + [
        "deck-landing evaluate"]
    data = summary(timings)
    assert data["target_met"] is False and data["target_s"] == TARGET_S  # 700 s > 600 s
    text = markdown(data)  # the verdict's rule: test_the_target_at_its_threshold
    assert text.startswith("# How long `deck-landing evaluate` takes")
    assert "| `deck-landing evaluate` | cold | 700 | 11.7 |" in text
    assert "Target: `deck-landing evaluate` (defaults) within " in text
    paths = write(data, tmp_path / "report")
    stored = json.loads(paths["json"].read_text())
    assert [r["wall_s"] for r in stored["runs"]] == [200.0, 60.0, 700.0]
    assert "run" in stored and paths["markdown"].read_text().startswith("# How long")


def test_a_warm_run_needs_its_cold_run_first(tmp_path):
    with pytest.raises(ValueError, match="warm run needs a cold run"):
        run([TimedRun("warm", ("--quick",), False)], workdir=tmp_path, log=lambda m: None)


@pytest.mark.slow
def test_a_failing_command_raises_with_its_error(tmp_path):
    with pytest.raises(RuntimeError, match=r"(?s)failed \(exit 2\).*--episodes must be >= 1"):
        cli_timing.time_command(["evaluate", "--episodes", "0", "-o", str(tmp_path / "o")],
                                log=lambda m: None)


def _timed(name, wall):
    return cli_timing.Timing(name=name, command="deck-landing evaluate", cold=True,
                             wall_s=wall, stages_s={}, load_before=0.1, load_after=0.2)


def test_the_target_at_its_threshold():
    name = "evaluate (defaults), cold cache"
    for wall, met, said in ((TARGET_S, True, "**met**"), (TARGET_S + 0.5, False, "**not met**")):
        data = summary([_timed(name, wall)])
        assert data["target_met"] is met
        assert (f"Target: `deck-landing evaluate` (defaults) within {TARGET_S:.0f} s from a "
                f"cold cache on this machine: {said}.") in markdown(data).splitlines()
    data = summary([_timed("q cold", 10.0)])  # the defaults not timed: no verdict
    assert data["target_met"] is None and "cache on this machine: not timed." in markdown(data)
