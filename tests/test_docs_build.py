"""The API reference site builds with warnings as errors, and its key pages say what they should.

Skipped without the ``[docs]`` extra (sphinx, furo, myst-parser). One build (about 20 s on the
2-core machine) serves every assertion; no network (no intersphinx).
"""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from html import unescape
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("predictor", "deck_env", "agents")
pytestmark = pytest.mark.slow  # the one Sphinx build every test here reads


def _text(path: Path) -> str:
    """A built page's visible text, tags dropped and whitespace collapsed."""
    html = re.sub(r"(?s)<(script|style)\b.*?</\1>", " ", path.read_text(encoding="utf-8"))
    return " ".join(unescape(re.sub(r"<[^>]+>", " ", html)).split())


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    for module in ("sphinx", "furo", "myst_parser"):
        pytest.importorskip(module)
    out = tmp_path_factory.mktemp("docs") / "html"
    doctrees = out.parent / "doctrees"
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         "-d", str(doctrees), str(ROOT / "docs"), str(out)],
        capture_output=True, text=True, cwd=ROOT, timeout=600,
    )
    assert proc.returncode == 0, f"sphinx-build failed:\n{proc.stdout[-4000:]}{proc.stderr[-8000:]}"
    return out


def test_env_pages_show_each_env_manual(site: Path):
    fixed_wing = _text(site / "envs" / "decklanding.html")
    assert "One recovery of a fixed-wing aircraft onto a moving ship deck" in fixed_wing
    assert "deck_env.env.DeckLandingEnv" in fixed_wing
    rotorcraft = _text(site / "envs" / "decklanding_rotorcraft.html")
    assert "One recovery of a helicopter or VTOL UAV onto the DDG-51" in rotorcraft
    assert "deck_env.rotorcraft.env.DeckLandingRotorcraftEnv" in rotorcraft
    # the manuals are Markdown: their tables and headings render, not their pipes and hashes
    page = (site / "envs" / "decklanding.html").read_text(encoding="utf-8")
    assert "<table" in page and '<p class="rubric">Observation Space' in page
    assert "## Action Space" not in fixed_wing and "|---|" not in fixed_wing


@pytest.mark.parametrize("package", PACKAGES)
def test_api_page_documents_every_public_name(site: Path, package: str):
    page = (site / "api" / f"{package}.html").read_text(encoding="utf-8")
    names = importlib.import_module(package).__all__
    missing = [name for name in names if f'id="{package}.{name}"' not in page]
    assert not missing, f"{package}.__all__ names without an entry on api/{package}.html: {missing}"


def test_api_entries_render_their_docstrings(site: Path):
    predictor = _text(site / "api" / "predictor.html")
    assert "predictor.SineSummationPredictor" in predictor
    assert "Greedy sine-summation fit of a window" in predictor
    # "name : description" items read as parameters, not as types
    assert "n_sines – maximum number of sines" in predictor
    agents = _text(site / "api" / "agents.html")
    assert "alpha – the risk level, strictly between 0 and 1" in agents


def test_reports_changelog_and_index_are_pages(site: Path):
    for page in ("benchmarks/predictor", "benchmarks/env", "benchmarks/decisions",
                 "benchmarks/rotorcraft/decisions", "benchmarks/blas", "testing", "changelog"):
        assert (site / f"{page}.html").is_file(), page
    assert "Mutation testing" in _text(site / "testing.html")
    index = _text(site / "index.html")
    for title in ("DeckLanding-v0", "DeckLandingRotorcraft-v0", "API reference", "Changelog"):
        assert title in index
    assert list((site / "_images").glob("*.png")), "the reports' figures are copied"
