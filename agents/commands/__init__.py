"""Subcommand groups of the ``deck-landing`` command (see :mod:`agents.cli`), and what they
share: the help formatter (defaults shown, examples kept as written) and ``--env-kwargs``."""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = ["HelpFormatter", "add_env_kwargs", "check_env_settings", "examples",
           "parse_env_kwargs"]


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps descriptions and epilogs as written (the examples) and appends ``(default: X)``
    to every option that has a default other than ``None`` or ``False``."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if ("%(default)" in text or not action.option_strings or action.default is None
                or action.default is False or action.default == argparse.SUPPRESS):
            return text
        return f"{text} (default: %(default)s)"


def examples(*lines: str, note: str = "") -> str:
    """An epilog: ``examples:`` and one command per line (and an optional note)."""
    out = "examples:\n" + "\n".join(f"  {line}" for line in lines)
    return out + (f"\n\n{note}" if note else "")


def parse_env_kwargs(items: Iterable[str] | None) -> dict[str, Any]:
    """``KEY=VALUE`` strings as env settings: each value parsed as JSON where it parses
    (numbers, ``true``/``false``, ``null``, lists), else kept as the string."""
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, value = str(item).partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--env-kwargs takes KEY=VALUE items, got {item!r}")
        if key in out:
            raise ValueError(f"--env-kwargs sets {key!r} twice")
        try:
            out[key] = json.loads(value)
        except RecursionError:
            raise ValueError(f"--env-kwargs {key}: the value is nested too deeply to be a "
                             "setting") from None
        except ValueError:
            out[key] = value
    return out


def add_env_kwargs(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--env-kwargs", nargs="+", action="extend", default=None, metavar="KEY=VALUE",
        help="any setting of the env (deck_env.DeckLandingConfig, or deck_env.RotorcraftConfig "
        "with --env rotorcraft), e.g. decision_dt=0.25 "
        "'pattern_time_s=[60,90]' use_cache=false; values are parsed as JSON where possible, "
        "else taken as strings, and checked by the env's config before any work",
    )


def check_env_settings(kwargs: Mapping[str, Any], predictors: Sequence[str],
                       env_id: str = "DeckLanding-v0") -> None:
    """Validate settings of the env ``env_id`` with each predictor the command will use
    (``ValueError`` naming the setting), without building records or forecasts."""
    from deck_env import config_class
    from deck_env.config import check_setting_names

    config = config_class(env_id)
    check_setting_names(kwargs, config)
    for pred in dict.fromkeys(predictors):
        config(**dict(kwargs, predictor=pred))


def check_ray_address(address: str | None) -> None:
    """``--engine ray``'s checks before any work: Ray installed, ``--address`` parsable;
    ``ValueError`` naming the option otherwise."""
    from agents.benchmark.ray_engine import RayNotInstalledError, parse_address, require_ray

    try:
        require_ray()
    except RayNotInstalledError as exc:
        raise ValueError(str(exc)) from None
    if address is not None:
        try:
            parse_address(address)
        except ValueError as exc:
            raise ValueError(f"--address: {exc}") from None
