"""The ``deck_env`` package face: every name of ``deck_env.__all__`` reachable (imported on first
use), an unknown one an ``AttributeError``."""

from __future__ import annotations

import pytest

import deck_env


def test_package_exports_are_lazy_but_complete():
    for name in deck_env.__all__:
        assert getattr(deck_env, name) is not None
    with pytest.raises(AttributeError):
        deck_env.not_a_name  # noqa: B018
