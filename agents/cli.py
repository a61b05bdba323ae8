"""The ``deck-landing`` command.

It lives in ``agents/`` because it may import all three packages (``predictor`` <- ``deck_env`` <-
``agents``). Each group of subcommands is a small module under :mod:`agents.commands` with a
``register(subparsers)`` function. :func:`main` registers only the group of the command it runs;
the others are listed by the name and help their ``add_parser`` calls give, read from the group's
source without importing it, so ``deck-landing --help`` imports none of the groups' dependencies
(no numpy, scipy or Gymnasium) and stays fast.

Errors: bad input (``ValueError``, a missing file) is one ``error:`` line and exit code 2; a
file-system failure (``OSError``: a full disk, ``ENOSPC``, a quota, ``EDQUOT``, a permission),
mostly while writing outputs, one ``error:`` line naming the problem and the file, saying that the
previous files were left as they were (:func:`os_error_line`), and exit code 1; so is a Ray trial
that failed on every attempt (its trial and last error).

Progress off a terminal: :func:`main` shows the packages' INFO log lines (one per record and
predictor while forecasts are precomputed, one per SB3 evaluation while training) on stderr;
``--quiet`` keeps only warnings. On a terminal the tqdm bars show as well.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import errno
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
    "agents.commands.tune",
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


#: Exit code of a command the machine failed (the file system: a full disk, a quota, a
#: permission; a Ray trial failed on every attempt), not its input (2: bad input or usage, as
#: argparse's).
FAILURE_EXIT = 1


def _failures() -> tuple[type[BaseException], ...]:
    """Errors besides ``OSError`` that :func:`main` reports as one ``error:`` line with
    :data:`FAILURE_EXIT`: a Ray trial's final failure
    (``agents.benchmark.ray_trials.TrialFailedError``, its message one line), when that module
    is loaded (only the Ray engine loads it; ``--help`` imports nothing more)."""
    trials = sys.modules.get("agents.benchmark.ray_trials")
    error = getattr(trials, "TrialFailedError", None)
    return (error,) if isinstance(error, type) else ()
_OS_ERROR_PROBLEMS = {code: text for code, text in (
    (errno.ENOSPC, "the disk is full"),
    (getattr(errno, "EDQUOT", None), "the disk quota is exceeded")) if code is not None}


def _path_text(p: object) -> str | None:
    if p is None or p == "":
        return None
    return os.fsdecode(p) if isinstance(p, (str, bytes, os.PathLike)) else str(p)


def os_error_line(exc: OSError, output: object = None) -> str:
    """The one line :func:`main` prints for an ``OSError`` of a command (mostly while writing its
    outputs: ``ENOSPC``, ``EDQUOT``, a permission): the problem with its errno name, the file
    (the error's, else the command's ``output``) and that the previous files were left as they
    were (every output is written to a temporary file and renamed into place only when whole,
    :mod:`predictor._lib.atomic_io`)."""
    known = isinstance(exc.errno, int)
    code = errno.errorcode.get(exc.errno, "") if known else ""
    reason = exc.strerror or (os.strerror(exc.errno) if known else str(exc) or
                              type(exc).__name__)
    problem = _OS_ERROR_PROBLEMS.get(exc.errno)
    what = f"{problem} ({code}: {reason})" if problem else f"{reason} ({code})" if code else reason
    path, target = _path_text(exc.filename), _path_text(output)
    verb = "writing"
    if path is None:
        path, target = target, None
    elif target is not None:
        beside = os.path.dirname(os.path.abspath(target))
        if path.startswith(target) or os.path.dirname(os.path.abspath(path)) == beside:
            target = None  # the file is the output, lies in it or beside it (its temporary)
        else:
            verb = "at"  # another file (an input, say): the output is named too
    at = "" if path is None else f" {verb} {path}"
    also = "" if target is None else f" (output {target})"
    line = (f"{what}{at}{also}; the previous files were left as they were (nothing is "
            "replaced until it is written whole)")
    return " ".join(line.split())  # one line


def _output_of(args: argparse.Namespace) -> object:
    """The command's output option (``-o``), if it has one."""
    return next((getattr(args, k) for k in ("output", "output_dir")
                 if getattr(args, k, None) is not None), None)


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
    except _failures() as exc:  # the machine failed the run (a Ray trial failed every attempt)
        print(f"deck-landing {args.command}: error: {exc}", file=sys.stderr)
        return FAILURE_EXIT
    except KeyboardInterrupt:  # Ctrl-C: one line, the shell's code for SIGINT
        print(f"deck-landing {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `deck-landing synth | head -1`: the reader is gone
        with contextlib.suppress(OSError):  # no second error when Python flushes stdout
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:  # the file system failed it, mostly writing an output (disk full)
        print(f"deck-landing {args.command}: error: {os_error_line(exc, _output_of(args))}",
              file=sys.stderr)
        return FAILURE_EXIT
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
