"""Sphinx configuration of the deck-landing API reference.

Build it with ``python -m sphinx -W -b html docs docs/_build/html`` (``pip install -e ".[docs]"``).
The stack is Gymnasium's: Sphinx, the furo theme, myst-parser for the Markdown pages (the
generated benchmark reports, docs/testing.md) and napoleon for the docstrings, which mix the
numpy (``Parameters`` / ``----------``) and Google (``Args:``) section styles; numpydoc would read
only the first.

Local machinery, all below (each piece says why it is there):

* ``.. package-api:: predictor`` writes a package's reference page from its ``__all__``: the
  packages import their public names on first use (PEP 562, ``predictor._lib.lazy``), so the
  names are not in ``dir(package)`` and ``automodule :members:`` would find none of them. The
  directive asks for each name (which imports it), then emits ``autoclass`` /
  ``autofunction`` / ``autoexception`` for it under the package's name (autodoc adds the
  defining module as ``:canonical:``, so references to ``predictor.base.BasePredictor`` resolve
  too) and ``py:data`` for constants, described by their ``#:`` comment in the defining module.
* The two environments' class docstrings are their manuals, written in Markdown (Gymnasium's
  convention: ``## Description``, pipe tables, single backticks). An ``autodoc-process-docstring``
  hook hands them to MyST (``.. markdown::``) instead of reading them as reStructuredText; their
  ``##`` headings become rubrics, since sections cannot live inside a class description.
* Docstring shims, all ``autodoc-process-docstring`` hooks: the house's numpy-style sections
  (``name : description``, no type) are handed to napoleon as Google sections; a method that
  only inherits a docstring from outside the project (gymnasium's ``Env.step``) says so instead
  of showing it.

Nothing is suppressed (no ``suppress_warnings``), and there is no intersphinx: the build needs
no network.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

from docutils import nodes
from sphinx.pycode import ModuleAnalyzer
from sphinx.util.docutils import SphinxDirective

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the project is installed editable; this also covers a bare clone

project = "deck-landing"
author = "deck-landing contributors"
copyright = "2026, deck-landing contributors"
try:
    from importlib.metadata import version as _version

    release = _version("deck-landing")
except Exception:  # not installed: the source tree is on sys.path all the same
    release = "0.1.0"
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
templates_path: list[str] = []

# -- HTML ------------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"deck-landing {release}"
html_static_path: list[str] = []
html_show_sourcelink = False  # the sources are in the repository
html_copy_source = False

# -- MyST ------------------------------------------------------------------------------------
# GitHub-style slug anchors on the Markdown pages' headings (to ###), so a link into a report
# section reads the same here as on the repository page (benchmarks/predictor.html#8-...).
# The reports link to no anchors today; nothing needed suppressing for them.
myst_heading_anchors = 3

# -- autodoc / autosummary / napoleon ---------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"show-inheritance": True}
autodoc_preserve_defaults = True  # a default such as DEFAULT_MARGIN shows as written
autosummary_generate = False  # one page per package (package-api below), not a page per name
napoleon_google_docstring = True  # agents.* use "Args:"
napoleon_numpy_docstring = True  # other numpy sections; Parameters/Attributes: see below
napoleon_use_rtype = False
napoleon_attr_annotations = True
napoleon_use_ivar = True  # "Attributes:" as :ivar: fields, not attribute objects autodoc also
# documents (a dataclass field with a #: comment would be described twice)

#: The classes whose docstring is a Markdown manual -> the page that shows it.
ENV_PAGES = {
    "deck_env.env.DeckLandingEnv": "envs/decklanding",
    "deck_env.rotorcraft.env.DeckLandingRotorcraftEnv": "envs/decklanding_rotorcraft",
}


#: Our packages: a docstring inherited from elsewhere (gymnasium's ``Env.step``, about CartPole
#: and in another section style) is not this project's documentation.
OWN_PACKAGES = ("predictor", "deck_env", "agents")

_NUMPY_HEADERS = {"Parameters": "Args:", "Attributes": "Attributes:"}
_ITEM = re.compile(r"^(\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*:(?!:)(?:\s+(.*))?$")


def _numpyish_sections(app, what, name, obj, options, lines):
    """The house's numpy-style sections list ``name : description`` (no type), end where a
    paragraph at the margin follows a blank line, and sometimes write ``name:`` with the text on
    the next lines. Napoleon's numpy reader would take the description for a type and the
    following prose for more parameters, so they become Google sections (``Args:``), which
    napoleon reads right and which end at the dedent. (A true numpy item, ``name : type`` with
    the text indented below, would read its type as the text's first words: the house has none.)"""
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        header = _NUMPY_HEADERS.get(line.strip())
        underline = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if not (header and line == line.lstrip() and underline and set(underline) == {"-"}):
            out.append(line)
            i += 1
            continue
        out.append(header)
        i += 2
        while i < len(lines):
            line = lines[i]
            if not line.strip():
                following = next((x for x in lines[i + 1:] if x.strip()), "")
                if following == following.lstrip() and not _ITEM.match(following):
                    break  # prose at the margin: the section is over
                out.append("")
            elif line == line.lstrip():
                match = _ITEM.match(line)
                if not match:
                    break
                out.append(f"    {match.group(1)}: {match.group(2) or ''}".rstrip())
            else:
                out.append(f"    {line}")
            i += 1
        out.append("")
    lines[:] = out


def _own(module: object) -> bool:
    return str(module).split(".")[0] in OWN_PACKAGES


def _foreign_docstring(app, what, name, obj, options, lines):
    """A method of ours without a docstring of its own: no docstring inherited from a class
    outside this project (autodoc would show gymnasium's CartPole text under ``step``)."""
    if what not in ("method", "attribute", "property") or getattr(obj, "__doc__", None):
        return
    owner_path, _, attr = name.rpartition(".")
    owner = _resolve(owner_path)
    if owner is None or not inspect.isclass(owner):
        return
    for klass in owner.__mro__:
        member = vars(klass).get(attr)
        if member is not None and getattr(member, "__doc__", None):
            if not _own(klass.__module__):
                base = f"{klass.__module__}.{klass.__qualname__}.{attr}"
                lines[:] = [f"Implements ``{base}`` (whose generic docstring is not repeated).", ""]
            return


def _resolve(path: str) -> object | None:
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for part in parts[cut:]:
                obj = getattr(obj, part)
        except AttributeError:
            return None
        return obj
    return None


def _qualified(obj: object) -> str:
    return f"{getattr(obj, '__module__', '')}.{getattr(obj, '__qualname__', '')}"


def _markdown_docstring(app, what, name, obj, options, lines):
    """The environments' Markdown manuals go to MyST (after napoleon, from the raw docstring)."""
    if what != "class" or _qualified(obj) not in ENV_PAGES or not obj.__doc__:
        return
    text = inspect.cleandoc(obj.__doc__)
    lines[:] = [".. markdown::", ""] + [f"   {line}" if line else "" for line in text.splitlines()]
    lines.append("")


class MarkdownDirective(SphinxDirective):
    """``.. markdown::`` parses its content as MyST Markdown; headings become rubrics."""

    has_content = True

    def run(self) -> list[nodes.Node]:
        from docutils.utils import new_document
        from myst_parser.mdit_to_docutils.sphinx_ import SphinxRenderer
        from myst_parser.parsers.mdit import create_md_parser

        text = "\n".join(_headings_from_h1(list(self.content)))
        source, _line = self.get_source_info()
        document = new_document(source, self.state.document.settings)
        document.reporter = self.state.document.reporter  # warnings count as Sphinx's
        parser = create_md_parser(self.env.myst_config, SphinxRenderer)
        parser.options["document"] = document
        parser.render(text)
        return _rubrics(document.children)


def _headings_from_h1(lines: list[str]) -> list[str]:
    """The manuals' headings start at ``##`` (under the page's title); MyST wants the first
    heading to be H1, so every heading outside code fences moves up by the difference."""
    heading = re.compile(r"^(#+) ")
    levels, inside = [], False
    for line in lines:
        if line.lstrip().startswith("```"):
            inside = not inside
        elif not inside and (match := heading.match(line)):
            levels.append(len(match.group(1)))
    shift = min(levels, default=1) - 1
    out, inside = [], False
    for line in lines:
        if line.lstrip().startswith("```"):
            inside = not inside
        elif shift and not inside and heading.match(line):
            line = line[shift:]
        out.append(line)
    return out


def _rubrics(children: list[nodes.Node]) -> list[nodes.Node]:
    out: list[nodes.Node] = []
    for child in children:
        if isinstance(child, nodes.section):
            title = child.next_node(nodes.title)
            rubric = nodes.rubric(title.rawsource, "", *title.children)
            out.append(rubric)
            out.extend(_rubrics([c for c in child.children if c is not title]))
        else:
            out.append(child)
    return out


def _comment(module: str, name: str) -> list[str]:
    """The ``#:`` comment above ``name`` in ``module`` (empty if none)."""
    try:
        docs = ModuleAnalyzer.for_module(module).find_attr_docs()
    except Exception:
        return []
    return list(docs.get(("", name), []))


class PackageApiDirective(SphinxDirective):
    """``.. package-api:: predictor``: the reference of every name in the package's ``__all__``."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        package = self.arguments[0]
        module = importlib.import_module(package)
        exports = getattr(module, "_EXPORTS", {})
        classes, functions, data = [], [], []
        for name in module.__all__:
            obj = getattr(module, name)  # the lazy import happens here
            if inspect.isclass(obj):
                classes.append((name, obj))
            elif inspect.isroutine(obj):
                functions.append((name, obj))
            else:
                data.append((name, obj))

        # the environments' manuals have pages of their own (and no one-line rst summary)
        envs = [(name, ENV_PAGES[_qualified(obj)]) for name, obj in classes
                if _qualified(obj) in ENV_PAGES]
        listed = [name for name, _ in classes + functions if name not in dict(envs)]
        rst: list[str] = [f".. currentmodule:: {package}", ""]
        if listed:
            rst += [".. autosummary::", "   :nosignatures:", ""]
            rst += [f"   {name}" for name in listed] + [""]
        if envs:
            rst += ["Environments: " + ", ".join(f":py:class:`{n}` (:doc:`manual </{page}>`)"
                                                 for n, page in envs) + ".", ""]
        if data:
            rst += ["Constants: " + ", ".join(f":py:data:`{n}`" for n, _ in data) + ".", ""]

        def section(title: str) -> None:
            rst.extend([title, "-" * len(title), ""])

        if classes:
            section("Classes")
            for name, obj in classes:
                page = ENV_PAGES.get(_qualified(obj))
                if page:  # its manual has a page of its own; one copy of it is enough
                    rst += [f".. py:class:: {name}", f"   :module: {package}",
                            f"   :canonical: {_qualified(obj)}",
                            "", f"   The environment documented in :doc:`/{page}`.", ""]
                    continue
                kind = "autoexception" if issubclass(obj, BaseException) else "autoclass"
                rst += [f".. {kind}:: {package}.{name}", "   :members:", ""]
        if functions:
            section("Functions")
            for name, _ in functions:
                rst += [f".. autofunction:: {package}.{name}", ""]
        if data:
            section("Constants")
            for name, obj in data:
                rst += [f".. py:data:: {name}", f"   :module: {package}"]
                text = repr(obj)
                if len(text) <= 80:
                    rst += [f"   :value: {text}"]
                else:
                    rst += [f"   :type: {type(obj).__name__}"]
                rst += [""]
                if name == "__version__":
                    doc = ["The installed distribution's version (looked up when asked)."]
                else:
                    doc = _comment(exports.get(name, package), name)
                if len(text) > 80 and hasattr(obj, "__len__"):
                    doc = [*doc, "", f"{len(obj):,} items."]
                rst += [f"   {line}" if line else "" for line in doc] + [""]
        self.state_machine.insert_input(rst, f"<package-api {package}>")
        return []


def setup(app):
    app.add_directive("markdown", MarkdownDirective)
    app.add_directive("package-api", PackageApiDirective)
    app.connect("autodoc-process-docstring", _numpyish_sections, priority=400)  # napoleon: 500
    app.connect("autodoc-process-docstring", _foreign_docstring, priority=400)
    app.connect("autodoc-process-docstring", _markdown_docstring, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
