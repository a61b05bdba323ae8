"""Package faces that import their public names on first use (PEP 562): ``predictor``,
``deck_env`` and ``agents`` set ``__getattr__ = lazy_attributes(__name__, _EXPORTS)``."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_attributes(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """A package's ``__getattr__``: ``name`` imported from the module ``exports[name]`` when
    first asked for; ``__version__`` the installed version, looked up when asked."""

    def __getattr__(name: str) -> Any:
        if name == "__version__":
            from predictor._lib.provenance import package_version

            return package_version()
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(module), name)

    return __getattr__
