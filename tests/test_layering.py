"""The house's import direction (DEVELOPERS.md): predictor <- deck_env <- agents.

Checked on the source, lazy imports inside functions included, so a convenience import that
bends the layering fails here rather than in review. ``predictor/`` depends on numpy and scipy
only: at module level it may import nothing else (the standard library and itself aside);
matplotlib, for its own benchmark report, only lazily, inside functions."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Never imported by the package, not even lazily.
FORBIDDEN = {
    "predictor": {"gymnasium", "deck_env", "agents", "stable_baselines3", "torch"},
    "deck_env": {"agents", "stable_baselines3", "torch", "rl_zoo3"},
}
#: Imported by the package only inside functions (never at module or class level).
LAZY_ONLY = {"predictor": {"matplotlib"}}
#: What ``predictor`` may import at module level besides the standard library.
PREDICTOR_MODULE_LEVEL = {"numpy", "scipy", "predictor"}


def _imports(path: Path) -> list[tuple[str, bool]]:
    """``(root module, lazy)`` for every absolute import; lazy = inside a function body."""
    found: list[tuple[str, bool]] = []

    def visit(node: ast.AST, lazy: bool) -> None:
        if isinstance(node, ast.Import):
            found.extend((a.name.split(".")[0], lazy) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.module.split(".")[0], lazy))
        inner = lazy or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        for child in ast.iter_child_nodes(node):
            visit(child, inner)

    visit(ast.parse(path.read_text(), filename=str(path)), False)
    return found


def _imported_roots(path: Path) -> set[str]:
    return {root for root, _ in _imports(path)}


def _module_level_roots(path: Path) -> set[str]:
    return {root for root, lazy in _imports(path) if not lazy}


def _sources(package: str) -> list[Path]:
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, f"no sources found for {package}"
    return files


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_package_imports_only_downstream_layers(package):
    bad = {
        str(f.relative_to(ROOT)): sorted(_imported_roots(f) & FORBIDDEN[package])
        for f in _sources(package)
    }
    assert not {k: v for k, v in bad.items() if v}


@pytest.mark.parametrize("package", sorted(LAZY_ONLY))
def test_lazy_only_imports_stay_inside_functions(package):
    bad = {
        str(f.relative_to(ROOT)): sorted(_module_level_roots(f) & LAZY_ONLY[package])
        for f in _sources(package)
    }
    assert not {k: v for k, v in bad.items() if v}


def test_predictor_module_level_imports_are_numpy_scipy_and_stdlib():
    allowed = PREDICTOR_MODULE_LEVEL | set(sys.stdlib_module_names) | {"__future__"}
    bad = {
        str(f.relative_to(ROOT)): sorted(_module_level_roots(f) - allowed)
        for f in _sources("predictor")
    }
    assert not {k: v for k, v in bad.items() if v}


def test_checker_sees_lazy_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from stable_baselines3.common import env_util\n")
    assert "stable_baselines3" in _imported_roots(f)
    assert _module_level_roots(f) == set()


def test_checker_tells_module_level_from_lazy(tmp_path):
    top = tmp_path / "top.py"
    top.write_text("import matplotlib.pyplot as plt\n")
    in_class = tmp_path / "cls.py"
    in_class.write_text("class A:\n    import matplotlib\n")
    guarded = tmp_path / "guarded.py"
    guarded.write_text("try:\n    from matplotlib import pyplot\nexcept ImportError:\n    pass\n")
    lazy = tmp_path / "lazy.py"
    lazy.write_text("def plot():\n    import matplotlib\n    matplotlib.use('Agg')\n")
    for f in (top, in_class, guarded):
        assert "matplotlib" in _module_level_roots(f), f.name
    assert "matplotlib" not in _module_level_roots(lazy)
    assert "matplotlib" in _imported_roots(lazy)


def _private_reads(path: Path, root: Path = ROOT) -> list[str]:
    """``obj._name`` accesses where ``obj`` is not ``self``/``cls`` (reads of another object's
    privates), and ``from x import _name`` of another module's private names."""
    out = []
    tree = ast.parse(path.read_text(), filename=str(path))
    # private names this file defines (methods, class attributes, self._x = ...): a class's
    # code may use them on other instances of itself
    own = {n.name for n in ast.walk(tree)
           if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
    own |= {t.attr for n in ast.walk(tree) if isinstance(n, (ast.Assign, ast.AnnAssign))
            for t in (n.targets if isinstance(n, ast.Assign) else [n.target])
            if isinstance(t, ast.Attribute)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") \
                and not node.attr.startswith("__"):
            if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
                continue
            if node.attr in own:
                continue
            if isinstance(node.value, ast.Call) and getattr(node.value.func, "id", "") == "super":
                continue  # the class's own hierarchy
            out.append(f"{path.relative_to(root)}:{node.lineno} {ast.unparse(node)}")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            top = node.module.split(".")[0]
            if top in ("predictor", "deck_env", "agents"):
                package = ".".join(path.relative_to(root).with_suffix("").parts[:-1])
                # a package may use its own private modules; other packages may not
                # ``predictor._lib`` is the project's shared plumbing (the scipy._lib pattern)
                parts = node.module.split(".")
                plumbing = parts[:2] == ["predictor", "_lib"] and not any(
                    part.startswith("_") for part in parts[2:])
                if not package.startswith(top) and not plumbing and (
                        any(part.startswith("_") for part in parts)
                        or any(a.name.startswith("_") for a in node.names)):
                    out.append(f"{path.relative_to(root)}:{node.lineno} from {node.module}")
    return out


def test_no_module_reads_another_modules_private_attributes():
    files = [f for pkg in ("predictor", "deck_env", "agents", "scripts")
             for f in sorted((ROOT / pkg).rglob("*.py"))]
    # record.py's own private constructor, used inside its own module, is fine
    bad = [r for f in files for r in _private_reads(f)
           if not r.startswith("deck_env/motion/record.py")]
    assert not bad, bad


def test_private_read_checker_sees_cross_object_access(tmp_path):
    f = tmp_path / "agents" / "m.py"
    f.parent.mkdir()
    f.write_text("from predictor._fast_fit import x\n\ndef g(env):\n    return env._data\n")
    assert len(_private_reads(f, tmp_path)) == 2
