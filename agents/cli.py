"""The ``deck-landing`` command.

It lives in ``agents/`` because it may import all three packages (``predictor`` <- ``deck_env`` <-
``agents``). Each group of subcommands is a small module under :mod:`agents.commands` with a
``register(subparsers)`` function. :func:`main` registers only the group of the command it runs;
the others are listed by the name and help their ``add_parser`` calls give, read from the group's
source without importing it, so ``deck-landing --help`` imports none of the groups' dependencies
(no numpy, scipy or Gymnasium) and stays fast.

Progress off a terminal: :func:`main` shows the packages' INFO log lines (one per record and
predictor while forecasts are precomputed, one per SB3 evaluation while training) on stderr;
``--quiet`` keeps only warnings. On a terminal the tqdm bars show as well.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import importlib
import importlib.util
import logging
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from agents.commands import HelpFormatter, examples

COMMAND_MODULES: tuple[str, ...] = (
    "agents.commands.motion",
    "agents.commands.predictor",
    "agents.commands.env",
    "agents.commands.decisions",
    "agents.commands.cache",
)
#: The packages whose log lines the command shows.
LOGGERS: tuple[str, ...] = ("agents", "deck_env", "predictor")


class _StderrHandler(logging.StreamHandler):
    """Writes to the *current* ``sys.stderr`` (which tests and callers may swap)."""

    def __init__(self) -> None:
        super().__init__()

    @property
    def stream(self):  # type: ignore[override]
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        pass


_HANDLER = _StderrHandler()
_HANDLER.setFormatter(logging.Formatter("%(asctime)s %(name)s: %(message)s", "%H:%M:%S"))


def configure_logging(quiet: bool = False) -> None:
    """Show the packages' log lines on stderr: INFO and above, or WARNING with ``quiet``."""
    for name in LOGGERS:
        logger = logging.getLogger(name)
        logger.setLevel(logging.WARNING if quiet else logging.INFO)
        if _HANDLER not in logger.handlers:
            logger.addHandler(_HANDLER)


def _version() -> str:
    from predictor._lib.provenance import git_revision, package_version

    rev, dirty = git_revision()
    where = "" if rev is None else f" (git {rev}{', uncommitted changes' if dirty else ''})"
    return f"deck-landing {package_version()}{where}"


class _VersionAction(argparse.Action):
    """``--version``: computed when asked (the git call stays out of ``--help``)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="print the version and git revision and exit"):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(_version())
        parser.exit()


def listed_commands(module: str) -> list[tuple[str, str]] | None:
    """``(name, help)`` of each ``add_parser("name", help="...")`` call in ``module``'s source,
    read without importing it; ``None`` when a name or help is not a literal or the module has
    no source (then it must be imported to be listed)."""
    spec = importlib.util.find_spec(module)
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        return None
    found = []
    for node in ast.walk(ast.parse(Path(spec.origin).read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "add_parser":
            kwargs = {k.arg: k.value for k in node.keywords}
            try:
                found.append((ast.literal_eval(node.args[0]), ast.literal_eval(kwargs["help"])))
            except (IndexError, KeyError, ValueError):
                return None
    return found


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``deck-landing`` parser, every command in full; with ``argv``, only the group of the
    command ``argv`` names (its first positional argument) is imported and registered, the others
    appear by name and help only (:func:`listed_commands`)."""
    parser = argparse.ArgumentParser(
        prog="deck-landing",
        description="Deck-motion prediction and landing-decision research tools.",
        formatter_class=HelpFormatter,
        epilog=examples("deck-landing evaluate --quick -o results",
                        "deck-landing synth --condition high --realization 3 -o rec.csv",
                        "deck-landing play --agent threshold -o episode.gif",
                        "deck-landing COMMAND --help",
                        note="Progress goes to stderr as log lines (and tqdm bars on a "
                        "terminal); --quiet keeps only warnings."),
    )
    parser.add_argument("--version", action=_VersionAction)
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="show only warnings and errors, no progress log lines")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    wanted = None if argv is None else next((a for a in argv if not a.startswith("-")), "")
    for name in COMMAND_MODULES:
        listed = None if wanted is None else listed_commands(name)
        if listed is not None and wanted not in dict(listed):
            for command, text in listed:
                sub.add_parser(command, help=text)
            continue
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a command group not written yet
            if exc.name != name:
                raise
            continue
        module.register(sub)
    for p in sub.choices.values():
        p.formatter_class = HelpFormatter
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    configure_logging(quiet=args.quiet)
    if args.quiet and hasattr(args, "no_progress"):
        args.no_progress = True  # --quiet promises no progress lines, bars or log lines
    try:
        rc = args.func(args)
    except (ValueError, FileNotFoundError) as exc:
        print(f"deck-landing {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C: one line, the shell's code for SIGINT
        print(f"deck-landing {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `deck-landing synth | head -1`: the reader is gone
        with contextlib.suppress(OSError):  # no second error when Python flushes stdout
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
