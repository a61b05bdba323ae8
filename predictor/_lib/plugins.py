"""Plug-ins by name, for every package: ``"package.module:Attr"`` or an entry point's name.

:func:`load_plugin` resolves a name a *user* gives (a command-line flag, a Python argument) to
the object it names, instantiating a class or calling a factory function with no arguments.
Importing the module runs its code, so a name read from a data or model file must never reach
it (those loaders refuse plug-in names).
"""

from __future__ import annotations

import importlib
import inspect
from importlib.metadata import entry_points
from typing import Any

__all__ = ["load_plugin"]


def load_plugin(name: str, group: str, what: str) -> Any:
    """The object ``name`` stands for: ``"package.module:Attr"`` (dotted attributes allowed),
    else the entry point ``name`` of ``group``; a class or a function is called with no
    arguments. ``ValueError`` naming ``what`` and ``name`` for a module that does not import, a
    missing attribute or a class that needs arguments; ``LookupError`` for a name that is no
    entry point of ``group`` (the caller says what is known instead)."""
    if ":" in name:
        module, _, attr = name.partition(":")
        if not module or not attr:
            raise ValueError(f"{what} {name!r}: write a plug-in as 'package.module:Class'")
        try:
            obj: Any = importlib.import_module(module)
        except ImportError as exc:
            raise ValueError(f"{what} {name!r}: cannot import module {module!r} ({exc})") \
                from exc
        for part in attr.split("."):
            if not hasattr(obj, part):
                raise ValueError(f"{what} {name!r}: module {module!r} has no {attr!r}")
            obj = getattr(obj, part)
    else:
        found = [ep for ep in entry_points(group=group) if ep.name == name]
        if not found:
            raise LookupError(name)
        obj = found[0].load()
    if inspect.isclass(obj) or inspect.isfunction(obj):
        try:
            obj = obj()
        except TypeError as exc:
            raise ValueError(f"{what} {name!r}: {getattr(obj, '__name__', obj)}() needs "
                             f"arguments ({exc}); give it defaults or a factory function") \
                from exc
    return obj
