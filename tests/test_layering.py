"""The house's import direction (DEVELOPERS.md): predictor <- deck_env <- agents; no import circle
inside a package; no library module imports its package's experiment wing (``agents.benchmark``,
``deck_env.benchmark``, ``predictor.benchmark``); ``predictor/`` modules are predictors.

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


# ------------------------------------------------------------------ no import circles
def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_modules(path: Path, modules: set[str]) -> set[str]:
    """The modules among ``modules`` that ``path`` imports (lazy imports included; ``from a
    import b`` imports ``a`` and, when it is a module, ``a.b``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
        for target in targets:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target:
                found.add(target)
    return found


def _import_graph(package: str) -> dict[str, set[str]]:
    """Module -> the other modules of ``package`` it imports (a submodule importing its own
    package's ``__init__`` is an edge too)."""
    files = {_module_name(f): f for f in _sources(package)}
    return {m: _imported_modules(f, set(files)) - {m} for m, f in files.items()}


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp: list[str] = []
            while not comp or comp[-1] != v:
                comp.append(stack.pop())
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


@pytest.mark.parametrize("package", ["predictor", "deck_env", "agents"])
def test_no_import_circle_inside_a_package(package):
    assert _circles(_import_graph(package)) == []


def test_circle_checker_sees_lazy_and_package_init_edges(tmp_path, monkeypatch):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from pkg.a import f\n")
    (pkg / "a.py").write_text("def f():\n    from pkg import b\n")
    (pkg / "b.py").write_text("import pkg.c\n")
    (pkg / "c.py").write_text("X = 1\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    graph = _import_graph("pkg")
    assert graph["pkg.a"] == {"pkg", "pkg.b"} and graph["pkg.b"] == {"pkg.c"}
    assert _circles(graph) == [["pkg", "pkg.a"]]


# ------------------------------------------------------------------ libraries never import wings
#: package -> (its wing, library files that may import the wing: the command line's)
WINGS = {
    "agents": ("agents.benchmark", ("agents/cli.py", "agents/commands/")),
    "deck_env": ("deck_env.benchmark", ()),
    "predictor": ("predictor.benchmark", ()),
}


def _dotted(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_names(path: Path, root: Path = ROOT) -> set[str]:
    """Every module name an import statement of ``path`` names, lazy ones included (``from a
    import b`` names ``a`` and ``a.b``; relative imports resolved)."""
    package = _dotted(path, root).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([base] if base else []))
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)
    return out


def _wing_imports(package: str, root: Path = ROOT) -> dict[str, list[str]]:
    wing, allowed = WINGS[package]
    wing_dir = wing.replace(".", "/")
    bad = {}
    for f in sorted((root / package).rglob("*.py")):
        rel = f.relative_to(root).as_posix()
        if rel.startswith((wing_dir + "/", *allowed)) or rel == wing_dir + ".py":
            continue
        hits = sorted(m for m in _imported_names(f, root) if m == wing or m.startswith(wing + "."))
        if hits:
            bad[rel] = hits
    return bad


@pytest.mark.parametrize("package", sorted(WINGS))
def test_library_never_imports_its_wing(package):
    assert not _wing_imports(package)


def test_wing_checker_sees_lazy_and_relative_imports(tmp_path):
    lib = tmp_path / "agents"
    (lib / "benchmark").mkdir(parents=True)
    (lib / "commands").mkdir()
    (lib / "lazy.py").write_text("def f():\n    from agents.benchmark.sweep import x\n")
    (lib / "rel.py").write_text("from . import benchmark\n")
    (lib / "ok.py").write_text("import agents.evaluation\n")
    (lib / "commands" / "run.py").write_text("from agents.benchmark import decisions\n")
    (lib / "benchmark" / "inner.py").write_text("from agents.benchmark import sweep\n")
    assert set(_wing_imports("agents", tmp_path)) == {"agents/lazy.py", "agents/rel.py"}


# ------------------------------------------------------------------ predictor/ holds predictors
def _defines_a_predictor(module: str) -> bool:
    """Whether ``module`` defines a class with ``fit``, ``predict`` and ``update``."""
    import importlib
    import inspect

    mod = importlib.import_module(module)
    return any(cls.__module__ == module and all(callable(getattr(cls, m, None))
                                                for m in ("fit", "predict", "update"))
               for _, cls in inspect.getmembers(mod, inspect.isclass))


def _predictor_own(module: str) -> bool:
    """Inside ``predictor/`` but outside its plumbing (``_lib``) and benchmark."""
    parts = module.split(".")
    return parts[0] == "predictor" and (len(parts) == 1 or parts[1] not in ("_lib", "benchmark"))


def test_predictor_modules_outside_lib_and_benchmark_are_predictors():
    """Each module of ``predictor/`` outside ``_lib`` and ``benchmark`` (package ``__init__``
    faces and ``base.py``, the interface, aside) defines a predictor or a predictor wrapper, or
    is private (``_name.py``, or inside a private subpackage) and imported only by modules of
    that same part of ``predictor/`` (the tests aside)."""
    files = {_module_name(f): f for f in _sources("predictor")}
    faces = {_module_name(f) for f in files.values() if f.name == "__init__.py"}
    modules = {m for m in files if _predictor_own(m)}
    outside: dict[str, set[str]] = {m: set() for m in modules}
    for package in ("predictor", "deck_env", "agents", "scripts"):
        for f in sorted((ROOT / package).rglob("*.py")):
            importer = _module_name(f)
            for dep in _imported_modules(f, modules) - {importer}:
                if not _predictor_own(importer):
                    outside[dep].add(importer)
    bad = {}
    for m in sorted(modules - faces - {"predictor.base"}):
        if any(part.startswith("_") for part in m.split(".")[1:]):
            if outside[m]:
                bad[m] = f"private, imported by {sorted(outside[m])}"
        elif not _defines_a_predictor(m):
            bad[m] = "defines no class with fit, predict and update"
    assert not bad, bad
