"""Shared test fixtures.

Tests mirror the packages (``tests/predictor``, ``tests/deck_env``, ``tests/agents``); pytest runs
with ``--import-mode=importlib`` so test modules in different folders may share a base name.

The tests marked ``slow`` (``@pytest.mark.slow``: SB3 training, Ray, the docs build, whole CLI
runs, each several seconds on the 2-core machine) are deselected by the default run, which says
how many it left out; ``--run-slow`` runs them too, and so does ``$DECK_LANDING_RUN_SLOW=1`` (the
mutation harness sets it). CI (``.ci/run``) runs ``pytest --run-slow``: every test. A slow test
named by its node id on the command line runs without the option, and a ``-m`` expression that
names ``slow`` decides by itself.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: The real data no one here wrote (``../shared/data`` beside the repository, or
#: ``$DECK_LANDING_SHARED_DATA``).
SHARED_DATA = Path(
    os.environ.get("DECK_LANDING_SHARED_DATA",
                   Path(__file__).resolve().parents[2] / "shared" / "data")
)
HAKUSAN_CSV = SHARED_DATA / "hakusan" / "hakusan.csv"


@pytest.fixture
def hakusan_path() -> Path:
    """Path of the HAKUSAN CSV; skips the test where the shared data are not present."""
    if not HAKUSAN_CSV.is_file():
        pytest.skip(f"HAKUSAN data not found at {HAKUSAN_CSV}")
    return HAKUSAN_CSV


#: Set to ``1`` to run the slow tests, as ``--run-slow`` does (``0`` or unset: the default run).
RUN_SLOW_ENV = "DECK_LANDING_RUN_SLOW"
_DESELECTED_SLOW = pytest.StashKey[int]()


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--run-slow", action="store_true", default=False,
                     help="also run the tests marked slow (the default run deselects them; CI "
                          f"runs every test); ${RUN_SLOW_ENV}=1 does the same")


def run_slow(config: pytest.Config) -> bool:
    """Whether this run includes the slow tests: ``--run-slow`` or ``$DECK_LANDING_RUN_SLOW=1``."""
    if config.getoption("--run-slow"):
        return True
    value = os.environ.get(RUN_SLOW_ENV, "")
    if value not in ("", "0", "1"):
        raise pytest.UsageError(f"${RUN_SLOW_ENV} must be 1 (run the slow tests) or 0, "
                                f"not {value!r}")
    return value == "1"


def _named_node_ids(config: pytest.Config) -> set[str]:
    """The node ids given on the command line (``path::name``), relative to the root."""
    out = set()
    for arg in config.args:
        path, sep, rest = arg.partition("::")
        if not sep:
            continue
        full = (config.invocation_params.dir / path).resolve()
        try:
            rel = full.relative_to(config.rootpath.resolve()).as_posix()
        except ValueError:
            continue
        out.add(f"{rel}::{rest}")
    return out


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if run_slow(config) or "slow" in (config.getoption("-m") or ""):
        return
    named = _named_node_ids(config)
    keep, slow = [], []
    for item in items:
        is_named = item.nodeid in named or item.nodeid.split("[")[0] in named
        (slow if item.get_closest_marker("slow") and not is_named else keep).append(item)
    if slow:
        config.hook.pytest_deselected(items=slow)
        items[:] = keep
    config.stash[_DESELECTED_SLOW] = len(slow)


def pytest_terminal_summary(terminalreporter, exitstatus, config: pytest.Config) -> None:
    n = config.stash.get(_DESELECTED_SLOW, 0)
    if n:
        terminalreporter.write_line(
            f"{n} slow test{'s' if n != 1 else ''} deselected: `python -m pytest --run-slow` runs "
            "every test (as CI does)")
