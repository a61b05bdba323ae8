"""``predictor._lib.atomic_io``: output checks before the work, and report sets written as a whole
with one run id in every file (issue 12, items 7 and 8)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from predictor._lib.atomic_io import (
    ReportSet,
    check_writable_dir,
    check_writable_file,
    read_run_id,
)


def test_check_writable_dir_creates_and_probes(tmp_path):
    d = tmp_path / "a" / "b"
    assert check_writable_dir(d) == d
    assert d.is_dir() and list(d.iterdir()) == []  # the probe file is gone


@pytest.mark.parametrize("where", ["proc", "file", "under_file"])
def test_check_writable_dir_refuses_what_cannot_hold_files(tmp_path, where):
    blocker = tmp_path / "blocker"
    blocker.write_text("x")
    target = {"proc": "/proc/deck-landing-x", "file": blocker,
              "under_file": blocker / "sub"}[where]
    with pytest.raises(ValueError, match=str(target)):
        check_writable_dir(target)


def test_check_writable_dir_refuses_a_read_only_file_system(tmp_path):
    # /proc/self is a directory whose permission bits say little: only a probe tells
    with pytest.raises(ValueError, match="not writable|cannot create"):
        check_writable_dir("/proc/self")


def test_check_writable_file(tmp_path):
    f = tmp_path / "new" / "model.zip"
    assert check_writable_file(f) == f
    assert f.parent.is_dir() and not f.exists()
    with pytest.raises(ValueError, match="is a directory"):
        check_writable_file(tmp_path)
    with pytest.raises(ValueError, match="/proc"):
        check_writable_file("/proc/x.gif")


@pytest.mark.parametrize("empty", ["", "   ", b"", "\t"])
@pytest.mark.parametrize("check", [check_writable_dir, check_writable_file])
def test_an_empty_output_path_is_refused_not_read_as_the_current_directory(
        tmp_path, monkeypatch, check, empty):
    # `-o ''` must not write into the current directory (Path("") is Path("."))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match=r"my output is empty .*give a path"):
        check(empty, "my output")
    assert list(tmp_path.iterdir()) == []  # nothing created, no probe left
    if check is check_writable_dir:  # "." still names the current directory
        assert check(".", "my output").resolve() == tmp_path.resolve()
    else:
        assert check("out.txt", "my output").name == "out.txt"


def _png(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1])
    fig.savefig(path)
    plt.close(fig)


def test_report_set_stamps_every_file_with_one_run_id(tmp_path):
    out = tmp_path / "report"
    with ReportSet(out) as rs:
        rs.path("sub/results.json").write_text(json.dumps({"a": 1}))
        _png(rs.path("sub/plot.png"))
        rs.path("report.md").write_text("# Report\n")
        # nothing is in place before the set is complete
        assert not (out / "report.md").exists()
    ids = {read_run_id(out / p) for p in ("report.md", "sub/results.json", "sub/plot.png")}
    assert ids == {rs.run_id} and len(rs.run_id) == 32
    data = json.loads((out / "sub/results.json").read_text())
    assert data["a"] == 1 and data["run"]["id"] == rs.run_id
    assert "git_revision" in data["run"]["provenance"]
    md = (out / "report.md").read_text()
    assert rs.run_id in md and rs.created_utc in md
    from PIL import Image

    with Image.open(out / "sub/plot.png") as im:
        im.load()
        assert im.text["deck_landing_run_id"] == rs.run_id
        assert np.asarray(im).shape[:2] == (100, 100)
    # no temporary directory left behind, files readable by others
    assert sorted(p.name for p in out.iterdir()) == ["report.md", "sub"]
    assert os.stat(out / "report.md").st_mode & 0o777 == 0o644


def test_report_set_failure_leaves_the_old_set_untouched(tmp_path):
    out = tmp_path / "report"
    with ReportSet(out) as first:
        first.path("report.md").write_text("# first\n")
        first.path("data.json").write_text("{}")
    before = {p: (out / p).read_bytes() for p in ("report.md", "data.json")}
    with pytest.raises(RuntimeError), ReportSet(out) as rs:
        rs.path("data.json").write_text('{"new": true}')
        raise RuntimeError("plotting failed")
    assert {p: (out / p).read_bytes() for p in before} == before
    assert sorted(p.name for p in out.iterdir()) == ["data.json", "report.md"]


def test_report_set_removes_stale_members_and_detects_mixed_sets(tmp_path):
    out = tmp_path / "r"
    with ReportSet(out) as a:
        a.path("x.md").write_text("x\n")
        _png(a.path("old.png"))
    assert read_run_id(out / "old.png") == a.run_id
    with ReportSet(out) as b:
        b.path("x.md").write_text("x\n")
        b.remove("old.png")  # this run makes no such plot: the old one must not linger
    assert not (out / "old.png").exists()
    assert read_run_id(out / "x.md") == b.run_id != a.run_id
    (out / "foreign.png").write_bytes(b"")
    assert read_run_id(out / "foreign.png") is None


def test_report_set_refuses_a_member_it_cannot_stamp(tmp_path):
    with pytest.raises(ValueError, match="carries no run id"), ReportSet(tmp_path) as rs:
        rs.path("notes.txt").write_text("no id here")
    assert not (tmp_path / "notes.txt").exists()


def test_report_set_refuses_paths_outside_its_root(tmp_path):
    with pytest.raises(ValueError, match="inside"), ReportSet(tmp_path / "r") as rs:
        rs.path("../escape.md")


def test_report_set_checks_its_root_first(tmp_path):
    blocker = tmp_path / "f"
    blocker.write_text("")
    with pytest.raises(ValueError, match="not a directory"):
        ReportSet(blocker).__enter__()


def test_a_gzipped_csv_member_carries_its_run_id(tmp_path):
    import gzip

    out = tmp_path / "r"
    with ReportSet(out) as rs:
        with gzip.open(rs.path("sub/episodes.csv.gz"), "wt") as f:
            f.write(f"run_id,seed\n{rs.run_id},1\n")
    assert read_run_id(out / "sub" / "episodes.csv.gz") == rs.run_id
    (out / "bad.csv.gz").write_bytes(b"not gzip")
    assert read_run_id(out / "bad.csv.gz") is None
