"""predictor._lib.plugins: a plug-in name resolves to the object it names, or a clear error."""

from __future__ import annotations

import pytest

from predictor._lib.plugins import load_plugin


def test_module_attribute_names_are_resolved_and_classes_instantiated(tmp_path, monkeypatch):
    (tmp_path / "plug_lib_mod.py").write_text(
        "class A:\n    x = 1\n\n\n"
        "class Needs:\n    def __init__(self, k):\n        self.k = k\n\n\n"
        "def make():\n    return A()\n\n\nclass Outer:\n    class Inner:\n        pass\n\n\n"
        "VALUE = 3\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert type(load_plugin("plug_lib_mod:A", "g", "thing")).__name__ == "A"
    assert type(load_plugin("plug_lib_mod:make", "g", "thing")).__name__ == "A"  # a factory
    assert type(load_plugin("plug_lib_mod:Outer.Inner", "g", "thing")).__name__ == "Inner"
    assert load_plugin("plug_lib_mod:VALUE", "g", "thing") == 3  # an object as it is
    for name, why in (("plug_lib_mod:Nope", "has no 'Nope'"), ("no_mod_here:X", "cannot import"),
                      ("plug_lib_mod:Needs", "needs arguments"), (":X", "write a plug-in as")):
        with pytest.raises(ValueError, match=f"thing '{name}': .*{why}"):
            load_plugin(name, "g", "thing")
    with pytest.raises(LookupError):
        load_plugin("not-an-entry-point", "deck_landing.nothing", "thing")
