"""The house's import direction (DEVELOPERS.md): predictor <- deck_env <- agents.

Checked on the source, lazy imports inside functions included, so a convenience import that
bends the layering fails here rather than in review."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {
    "predictor": {"gymnasium", "deck_env", "agents", "stable_baselines3", "torch", "matplotlib"},
    "deck_env": {"agents", "stable_baselines3", "torch", "rl_zoo3"},
}


def _imported_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
    return roots


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_package_imports_only_downstream_layers(package):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, f"no sources found for {package}"
    bad = {
        str(f.relative_to(ROOT)): sorted(_imported_roots(f) & FORBIDDEN[package]) for f in files
    }
    assert not {k: v for k, v in bad.items() if v}


def test_checker_sees_lazy_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from stable_baselines3.common import env_util\n")
    assert "stable_baselines3" in _imported_roots(f)
