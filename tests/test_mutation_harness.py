"""The mutation-testing harness (``scripts/mutation_test.py``): applying a mutation, restoring
the file, verdicts and the report, on a toy repository in tmp_path; and that every mutation of
its list still applies to this repository (a mutated line that was edited must be updated)."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def mt():
    spec = importlib.util.spec_from_file_location("mutation_test",
                                                  ROOT / "scripts" / "mutation_test.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["mutation_test"] = module  # dataclasses look their module up
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop("mutation_test", None)


TOY = "def limit(x):\n    return x > 3\n\n\ndef twice(x):\n    return 2 * x\n"
TOY_TEST = (
    "from toy import limit, twice\n\n\n"
    "def test_limit():\n    assert limit(4) and not limit(3)\n\n\n"
    "def test_twice():\n    assert twice(2) == 4\n"
)


def _toy_repo(root: Path) -> Path:
    (root / "tests").mkdir(parents=True)
    (root / "toy.py").write_text(TOY)
    (root / "tests" / "test_toy.py").write_text(TOY_TEST)
    (root / ".git").mkdir()
    (root / ".git" / "HEAD").write_text("ref: refs/heads/main\n")
    (root / "__pycache__").mkdir()
    return root


def _mut(mt, snippet, replacement, id="m1", file="toy.py"):
    return mt.Mutation(id, file, snippet, replacement, ("tests/test_toy.py",), "toy")


def test_mutated_text_replaces_exactly_one_occurrence(mt):
    assert mt.mutated_text(TOY, _mut(mt, "x > 3", "x >= 3")) == TOY.replace("x > 3", "x >= 3")
    with pytest.raises(ValueError, match=r"'m1'.*not found in toy.py"):
        mt.mutated_text(TOY, _mut(mt, "x < 3", "x <= 3"))
    with pytest.raises(ValueError, match="found 2 times"):
        mt.mutated_text(TOY, _mut(mt, "    return ", "    return -"))
    with pytest.raises(ValueError, match="equals the snippet"):
        mt.mutated_text(TOY, _mut(mt, "x > 3", "x > 3"))


def test_check_mutations_reports_every_problem(mt, tmp_path):
    root = _toy_repo(tmp_path / "repo")
    good = _mut(mt, "x > 3", "x >= 3")
    mt.check_mutations(root, [good])
    bad = [good, _mut(mt, "x > 3", "x < 3"),  # duplicate id
           _mut(mt, "nope", "x", id="m2"),
           _mut(mt, "x", "y", id="m3", file="missing.py"),
           mt.Mutation("m4", "toy.py", "2 * x", "3 * x", ("tests/test_nothing.py",), "toy")]
    with pytest.raises(ValueError) as err:
        mt.check_mutations(root, bad)
    msg = str(err.value)
    for part in ("duplicate mutation id 'm1'", "'m2': snippet not found", "no file missing.py",
                 "tests/test_nothing.py does not exist"):
        assert part in msg


def test_copy_and_mutate_never_touch_the_source(mt, tmp_path):
    src = _toy_repo(tmp_path / "src")
    dst = mt.copy_tree(src, tmp_path / "copy")
    assert (dst / "toy.py").read_text() == TOY
    assert not (dst / ".git").exists() and not (dst / "__pycache__").exists()
    with mt.MutatedFile(dst, _mut(mt, "2 * x", "3 * x")) as path:
        assert path == dst / "toy.py"
        assert "3 * x" in path.read_text()
        assert (src / "toy.py").read_text() == TOY
    assert (dst / "toy.py").read_text() == TOY  # restored
    with pytest.raises(RuntimeError), mt.MutatedFile(dst, _mut(mt, "x > 3", "x >= 3")):
        raise RuntimeError("a failing run restores the file too")
    assert (dst / "toy.py").read_text() == TOY


def test_verdicts(mt):
    assert [mt.verdict(c) for c in (0, 1, 2, 4, 5, None)] == [
        "survived", "killed", "killed", "error", "error", "timeout"]


@pytest.mark.slow
def test_run_all_on_a_toy_repository(mt, tmp_path):
    src = _toy_repo(tmp_path / "src")
    mutations = [
        _mut(mt, "x > 3", "x >= 3", id="boundary"),  # killed by test_limit
        mt.Mutation("equivalent", "toy.py", "2 * x", "x + x", ("tests/test_toy.py",), "toy",
                    note="the same function"),  # survives
        _mut(mt, "2 * x", "2 * x +", id="syntax"),  # the mutant does not import: killed
    ]
    logs: list[str] = []
    outcomes, baseline = mt.run_all(mutations, src, timeout_s=120, log=logs.append)
    assert [o.verdict for o in outcomes] == ["killed", "survived", "killed"]
    assert "test_limit" in outcomes[0].detail
    assert list(baseline) == ["tests/test_toy.py"]
    assert (src / "toy.py").read_text() == TOY
    rates = mt.kill_rates(outcomes)
    assert rates == {"toy.py": (2, 3), "total": (2, 3)}
    report = mt.render_report(outcomes, "python scripts/mutation_test.py", "2000-01-01",
                              "`abc1234`", 12.0)
    assert "**2 of 3 mutations killed (67 %).**" in report
    assert "| `toy.py` | 3 | 2 | 1 | 67 % |" in report
    survivors = report.split("## Survivors")[1].split("## All mutations")[0]
    assert "`equivalent`" in survivors and "`boundary`" not in survivors
    assert "Investigated: the same function." in survivors
    assert "2000-01-01" in report and "`python scripts/mutation_test.py`" in report


@pytest.mark.slow
def test_jobs_run_mutations_on_their_own_copies_with_the_serial_verdicts(mt, tmp_path):
    src = _toy_repo(tmp_path / "src")
    mutations = [
        _mut(mt, "x > 3", "x >= 3", id="boundary"),
        _mut(mt, "2 * x", "x + x", id="equivalent"),
        _mut(mt, "2 * x", "3 * x", id="wrong-factor"),
        _mut(mt, "x > 3", "x > 2", id="threshold"),
    ]
    logs: list[str] = []
    outcomes, baseline = mt.run_all(mutations, src, timeout_s=120, log=logs.append, jobs=2)
    # in the list's order whatever order they finished in; each mutant alone in its copy
    assert [o.mutation.id for o in outcomes] == [m.id for m in mutations]
    assert [o.verdict for o in outcomes] == ["killed", "survived", "killed", "killed"]
    assert list(baseline) == ["tests/test_toy.py"]
    assert sum(line.startswith("[") for line in logs) == 4
    assert (src / "toy.py").read_text() == TOY


def test_run_all_refuses_a_failing_baseline(mt, tmp_path):
    src = _toy_repo(tmp_path / "src")
    (src / "toy.py").write_text(TOY.replace("x > 3", "x > 4"))
    with pytest.raises(RuntimeError, match="unmutated tests fail"):
        mt.run_all([_mut(mt, "2 * x", "3 * x")], src, timeout_s=120, log=lambda s: None)


SLOW_TEST = (
    "import os\n\nimport pytest\n\nfrom toy import limit\n\n\n"
    "@pytest.mark.slow\ndef test_limit_at_the_bound():\n"
    "    assert 'PYTEST_XDIST_WORKER' not in os.environ  # in the one process\n"
    "    assert not limit(3)\n"
)


def _toy_repo_with_this_config(root: Path) -> Path:
    """The toy repository with this repository's pytest configuration and tests/conftest.py
    (which deselects the slow tests by default) and one slow test."""
    import re
    import shutil

    _toy_repo(root)
    ini = re.search(r"(?ms)^\[tool\.pytest\.ini_options\].*?(?=^\[)",
                    (ROOT / "pyproject.toml").read_text()).group(0)
    (root / "pyproject.toml").write_text(ini)
    shutil.copy(ROOT / "tests" / "conftest.py", root / "tests" / "conftest.py")
    (root / "tests" / "test_slow.py").write_text(SLOW_TEST)
    return root


def test_a_selection_runs_its_slow_tests_in_one_process(mt, tmp_path, monkeypatch):
    """The default run deselects a slow test (exit 5 on a selection of only that); the harness
    runs it, and a caller's PYTEST_ADDOPTS (deselecting it, or asking for workers) changes
    nothing: the mutation at its bound is killed, the unmutated test passes."""
    import subprocess

    src = _toy_repo_with_this_config(tmp_path / "src")
    env = {k: v for k, v in os.environ.items()
           if k not in ("DECK_LANDING_RUN_SLOW", "PYTEST_ADDOPTS")}
    default = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                              "tests/test_slow.py"], cwd=src, env=env, capture_output=True,
                             text=True, timeout=120)
    assert default.returncode == 5, default.stdout
    assert "1 slow test deselected" in default.stdout
    monkeypatch.setenv("PYTEST_ADDOPTS", "-m 'not slow' -n 2")
    monkeypatch.delenv("DECK_LANDING_RUN_SLOW", raising=False)
    code, _, out = mt.run_pytest(src, ["tests/test_slow.py"], timeout_s=120)
    assert code == 0 and "1 passed" in out, out
    slow = mt.Mutation("bound", "toy.py", "x > 3", "x >= 3", ("tests/test_slow.py",), "toy")
    assert mt.run_mutation(src, slow, timeout_s=120).verdict == "killed"


def test_every_listed_mutation_applies_to_this_repository(mt):
    mt.check_mutations(ROOT, mt.MUTATIONS)
    assert len(mt.MUTATIONS) >= 25


def test_every_listed_mutant_is_valid_python(mt):
    """A mutant that does not even parse is 'killed' by any test: it would inflate the kill rate
    without testing anything."""
    import ast

    for m in mt.MUTATIONS:
        text = mt.mutated_text((ROOT / m.file).read_text(encoding="utf-8"), m)
        try:
            ast.parse(text, filename=m.file)
        except SyntaxError as exc:  # pragma: no cover - the failure message
            pytest.fail(f"mutation {m.id!r} does not parse: {exc}")
