"""``deck-landing synth`` and ``deck-landing info``: make and inspect motion records.

Logic lives in :mod:`deck_env.motion`; this module only parses arguments and calls it.
:func:`add_loader_flags` and :func:`loader_options` are the motion-file flags (``--columns``,
``--units``, ``--fs``, ``--frame``, ``--decimal``, ``--header``, ``--skip-rows``,
``--delimiter``, ``--resample``, ``--max-gap-s``) for any command that loads a user's file.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import warnings
from collections.abc import Callable
from typing import Any


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        x = y = math.nan
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(
            f"--point must be X,Y, two finite numbers in metres from the CG (e.g. -60,0), got "
            f"{text!r}"
        ) from None
    return x, y


def _runs(values: tuple[int, ...]) -> str:
    """``(5, 6, 11, 12, 13, 14)`` as ``"5-6, 11-14"``."""
    out: list[str] = []
    start = prev = None
    for v in sorted(values):
        if prev is not None and v == prev + 1:
            prev = v
            continue
        if start is not None:
            out.append(f"{start}" if start == prev else f"{start}-{prev}")
        start = prev = v
    if start is not None:
        out.append(f"{start}" if start == prev else f"{start}-{prev}")
    return ", ".join(out)


def _realization(text: str) -> int:
    from deck_env.records import SPLITS

    known = SPLITS["all"]
    try:
        r = int(text)
    except ValueError:
        r = None
    if r not in known:
        raise argparse.ArgumentTypeError(
            f"--realization must be an integer {known[0]}-{known[-1]} (the realizations of the "
            f"splits: {'; '.join(f'{k} {_runs(v)}' for k, v in SPLITS.items() if k != 'all')}"
            f"), got {text!r}; for other sequences use --seed"
        )
    return r


_LOADER_FLAGS = ("columns", "units", "fs", "frame", "decimal", "header", "skip_rows",
                 "delimiter", "resample", "max_gap_s")
#: ``--header`` -> the loader's ``header=``.
_HEADERS = {"auto": "auto", "yes": True, "no": None}
#: ``--delimiter`` words -> the loader's ``delimiter=`` (any other single character is itself).
_DELIMITERS = {"auto": None, "whitespace": "whitespace", "tab": "\t", "\\t": "\t", "comma": ",",
               "semicolon": ";", "pipe": "|"}
#: A ``--columns`` value that is a (0-based) column index rather than a name.
_INDEX = re.compile(r"[+-]?[0-9]+")


def _skip_rows(text: str) -> int:
    """argparse type of ``--skip-rows``: a whole number of lines, 0 or more."""
    if not re.fullmatch(r"\+?[0-9]+", text.strip()):
        raise argparse.ArgumentTypeError(
            f"--skip-rows must be a whole number of lines, 0 or more, got {text!r}")
    return int(text)


def add_loader_flags(parser: argparse.ArgumentParser) -> None:
    """Add the motion-file flags to ``parser`` (``--columns``, ``--units``, ``--fs``,
    ``--frame``, ``--decimal``, ``--header``, ``--skip-rows``, ``--delimiter``, ``--resample``,
    ``--max-gap-s``), read back by :func:`loader_options`."""
    from deck_env.motion.io import DECIMALS, FRAMES, MAX_GAP_PERIODS, TIME_JITTER_FRACTION

    parser.add_argument(
        "--columns", default=None, metavar="KEY=COLUMN,...",
        help="column map for other people's files: KEY is time, a DOF or dof.quantity, COLUMN a "
        "header name or a 0-based column index (digits 0-9: column 0 is the first; the way to "
        "pick the columns of a file without a header line), e.g. time=t,heave=z,roll=3 or "
        "time=0,heave=2 (default: recognise the header's names)")
    parser.add_argument(
        "--units", default=None, metavar="UNIT|KEY=UNIT,...",
        help="units of the file's columns: one for everything (--units rad) or per column or "
        "kind, e.g. heave=ft,roll=rad or length=ft,angle=rad (m/ft, deg/rad, s/ms; default: "
        "the header's units, else m, deg, s)")
    parser.add_argument("--fs", type=float, default=None,
                        help="sample rate [Hz] of a file without a time column (HAKUSAN: 1)")
    parser.add_argument(
        "--frame", default=None, metavar="NAME|DOF=SIGN,...",
        help="the file's axis convention: project (default: x forward, y port, z up; positive "
        "roll port up, pitch bow down, yaw bow to port), ned (alias frd: x forward, y "
        "starboard, z down; sway, heave, pitch and yaw change sign), or per-DOF signs like "
        f"heave=-1,sway=-1 (named conventions: {', '.join(sorted(FRAMES))})")
    parser.add_argument("--decimal", default=None, choices=DECIMALS, metavar="auto|.|,",
                        help="decimal separator of the file's numbers (default auto: a decimal "
                        "comma is recognised in ';', tab or space delimited files)")
    parser.add_argument(
        "--header", default=None, choices=tuple(_HEADERS), metavar="auto|yes|no",
        help="whether the first line (after --skip-rows, blank and # comment lines) holds the "
        "column names: auto (default: yes unless it is numbers; a line of numbers with an odd "
        "field such as NA is an error naming it), yes, or no (then --columns takes 0-based "
        "indices)")
    parser.add_argument(
        "--skip-rows", type=_skip_rows, default=None, metavar="N",
        help="ignore the first N lines of the file whatever they hold (free text above the "
        "data; default 0); error messages still count every line")
    parser.add_argument(
        "--delimiter", default=None, metavar="auto|whitespace|tab|CHAR",
        help="what separates the fields: auto (default: sniffed from the first data line: ',' "
        "';' tab '|', else whitespace), whitespace (any run of spaces and tabs, for files "
        "mixing them), tab, comma, semicolon, pipe, or any single character")
    parser.add_argument(
        "--resample", action="store_true", default=None,
        help="interpolate irregular times linearly onto a uniform grid at the nominal rate "
        f"(times within {TIME_JITTER_FRACTION * 100:g}%% of a step from a uniform grid are "
        "snapped without it); an interval longer "
        f"than --max-gap-s (default {MAX_GAP_PERIODS} nominal steps) is an error, never "
        "bridged; the record notes it in metadata.extra['resampled']")
    parser.add_argument(
        "--max-gap-s", type=float, default=None, metavar="SECONDS",
        help="with --resample: the longest interval [s] it may interpolate across")


def _items(flag: str, text: str, what: str) -> dict[str, str]:
    """``KEY=VALUE,...`` as a dict; a ``ValueError`` names ``flag`` and the bad item."""
    out: dict[str, str] = {}
    seen: set[str] = set()
    for part in text.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ValueError(f"{flag}: item {part!r} of {text!r} is not {what}")
        if key.strip().lower() in seen:
            raise ValueError(f"{flag}: {key.strip()!r} is given twice in {text!r}")
        seen.add(key.strip().lower())
        out[key.strip()] = value.strip()
    return out


def _checked(flag: str, item: str, **option: Any) -> None:
    from deck_env.motion.io import check_loader_options

    try:
        check_loader_options(**option)
    except ValueError as exc:
        raise ValueError(f"{flag}: item {item!r}: {exc}") from None


def _one_or_items(flag: str, text: str, option: str, what: str,
                  value: Callable[[str, str], Any] = lambda key, v: v) -> Any:
    """``text`` of ``flag`` as the loader's ``option``: one value alone (no ``=``), or
    ``KEY=VALUE,...`` as a mapping with each ``VALUE`` turned by ``value(key, VALUE)``; every
    item, then the whole mapping, is checked by the loader's rules."""
    text = text.strip()
    if "=" not in text:
        _checked(flag, text, **{option: text})
        return text
    out: dict[str, Any] = {}
    for key, v in _items(flag, text, what).items():
        out[key] = value(key, v)
        _checked(flag, f"{key}={v}", **{option: {key: out[key]}})
    _checked(flag, text, **{option: out})  # keys repeated in other spellings
    return out


def _sign(key: str, sign: str) -> int:
    if sign not in ("1", "+1", "-1"):
        raise ValueError(f"--frame: item '{key}={sign}': the sign must be +1 or -1")
    return int(sign)


def _delimiter(text: str) -> str | None:
    """``--delimiter`` as the loader's ``delimiter=``: a word of :data:`_DELIMITERS` or one
    character."""
    word = text.strip().lower() if text.strip() else text
    if word in _DELIMITERS:
        return _DELIMITERS[word]
    if len(text) == 1:
        return text
    raise ValueError(f"--delimiter: {text!r} is not one of {', '.join(_DELIMITERS)} or a single "
                     "character")


def loader_options(args: argparse.Namespace) -> dict[str, Any]:
    """The :func:`deck_env.motion.load_motion` keyword arguments the flags of
    :func:`add_loader_flags` give (flags a parser lacks take the loader's defaults).

    ``--columns time=t,heave=z,roll=3`` -> ``{"time": "t", "heave": "z", "roll": 3}`` (all
    digits: a 0-based index); ``--units rad`` -> ``"rad"``, ``--units heave=ft,angle=rad`` -> a
    mapping; ``--frame ned`` -> ``"ned"``, ``--frame heave=-1`` -> ``{"heave": -1}``;
    ``--header yes``/``no`` -> ``header=True``/``None``; ``--delimiter whitespace`` ->
    ``"whitespace"``, ``tab`` -> a tab character. A bad item is a ``ValueError`` naming the
    flag and the item.
    """
    get = {f: getattr(args, f, None) for f in _LOADER_FLAGS}
    columns = units = None
    frame: Any = "project"
    if get["columns"] is not None:
        columns = {}
        for key, col in _items("--columns", get["columns"], "KEY=COLUMN (e.g. heave=z or "
                               "roll=3)").items():
            columns[key] = int(col) if _INDEX.fullmatch(col) else col
            _checked("--columns", f"{key}={col}", columns={key: columns[key]})
        _checked("--columns", get["columns"], columns=columns)  # keys repeated in other spellings
    if get["units"] is not None:
        units = _one_or_items("--units", get["units"], "units", "KEY=UNIT (e.g. heave=ft or "
                              "angle=rad; one unit alone for everything: --units rad)")
    if get["frame"] is not None:
        frame = _one_or_items("--frame", get["frame"], "frame", "DOF=SIGN (e.g. heave=-1)",
                              _sign)
    decimal = get["decimal"] if get["decimal"] is not None else "auto"
    _checked("--decimal", str(decimal), decimal=decimal)
    header = _HEADERS[get["header"]] if get["header"] is not None else "auto"
    skip_rows = get["skip_rows"] if get["skip_rows"] is not None else 0
    _checked("--skip-rows", str(skip_rows), skip_rows=skip_rows)
    delimiter = _delimiter(get["delimiter"]) if get["delimiter"] is not None else None
    _checked("--delimiter", str(get["delimiter"]), delimiter=delimiter, decimal=decimal)
    resample = bool(get["resample"])
    max_gap_s = get["max_gap_s"]
    if max_gap_s is not None:
        if not resample:
            raise ValueError(f"--max-gap-s: {max_gap_s:g} s is given without --resample; it "
                             "bounds the gaps resampling may interpolate across")
        _checked("--max-gap-s", f"{max_gap_s:g}", max_gap_s=max_gap_s)
    return {"columns": columns, "units": units, "fs": get["fs"], "frame": frame,
            "decimal": decimal, "header": header, "skip_rows": skip_rows,
            "delimiter": delimiter, "resample": resample, "max_gap_s": max_gap_s}


def register(subparsers) -> None:
    from agents.commands import examples
    from deck_env.motion.hulls import HULLS
    from deck_env.motion.synthesis import CONDITION_NAMES
    from deck_env.records import SPLITS

    real = SPLITS["all"]
    p = subparsers.add_parser(
        "synth",
        help="synthesise a SCONE-like six-DOF motion record and write it (.csv or .npz)",
        description="Synthesise a SCONE-like record (JONSWAP sea, closed-form ship responses) "
        "and write it; prints its statistics.",
        epilog=examples("deck-landing synth --condition high --realization 3 -o rec.csv",
                        "deck-landing synth --hull cvn --duration 600 --fs 10 -o rec.npz"),
    )
    p.add_argument("--condition", default="moderate", choices=CONDITION_NAMES,
                   help="sea condition")
    p.add_argument("--realization", type=_realization, default=0, metavar="N",
                   help=f"wave realization {real[0]}-{real[-1]} (phases and line spectrum; "
                   "splits: 0-2 train, 5, 6, 11-14 validation, 3, 4, 7-10 test, "
                   "deck_env.records.SPLITS)")
    p.add_argument("--duration", type=float, default=1800.0, help="seconds")
    p.add_argument("--fs", type=float, default=20.0, help="sample rate, Hz")
    p.add_argument("--hull", default="ddg51", choices=sorted(HULLS), help="hull preset")
    p.add_argument("--speed-kn", type=float, default=None, help="override the ship speed")
    p.add_argument("--heading-deg", type=float, default=None,
                   help="override the wave heading (180 = head seas)")
    p.add_argument("--seed", type=int, default=None, help="phase seed instead of the default")
    p.add_argument("--sea", default="short-crested", choices=("short-crested", "long-crested"),
                   help="sea model: short-crested (default: each realization its own sea, "
                        "swell, wander) or long-crested (the first model, bit for bit)")
    p.add_argument("-o", "--output", required=True, help="output file, .csv or .npz")
    p.set_defaults(func=_synth)

    q = subparsers.add_parser(
        "info",
        help="print statistics of a motion record file",
        description="Per-DOF RMS, significant amplitude, dominant period and deck-point figures.",
        epilog=examples("deck-landing info rec.csv",
                        "deck-landing info hakusan.csv --fs 1 --units angle=deg "
                        "--columns roll=Rolling,pitch=Pitching",
                        "deck-landing info other.csv --columns time=t,heave=z,roll=3 "
                        "--units heave=ft,roll=rad --point=-60,0",
                        "deck-landing info ned.csv --frame ned --decimal ,",
                        "deck-landing info sim.out --skip-rows 1 --header no --delimiter "
                        "whitespace --columns time=0,heave=2 --resample"),
    )
    q.add_argument("path", help="a .csv or .npz motion record")
    q.add_argument("--point", type=_point, default=None,
                   help="deck point X,Y [m from the CG], e.g. --point=-60,0 (use '=' when X is "
                   "negative); default: the hull's touchdown point")
    q.add_argument("--hull", default=None, choices=sorted(HULLS),
                   help="hull whose touchdown point to use")
    add_loader_flags(q)
    q.set_defaults(func=_info)


def _synth(args: argparse.Namespace) -> int:
    from deck_env.motion import save_motion, synthesize
    from deck_env.motion.summary import format_summary, summarize
    from predictor._lib.atomic_io import check_writable_file

    check_writable_file(args.output, "output file")  # before the work

    rec = synthesize(
        condition=args.condition,
        realization=args.realization,
        duration=args.duration,
        fs=args.fs,
        hull=args.hull,
        speed_kn=args.speed_kn,
        heading_deg=args.heading_deg,
        seed=args.seed,
        sea=args.sea,
    )
    path = save_motion(rec, args.output)
    print(f"wrote {path}")
    print(format_summary(summarize(rec)))
    return 0


def _info(args: argparse.Namespace) -> int:
    from deck_env.motion import MotionFileWarning, load_motion
    from deck_env.motion.summary import format_summary, summarize

    options = loader_options(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MotionFileWarning)
        rec = load_motion(args.path, **options)
    for w in caught:
        if issubclass(w.category, MotionFileWarning):
            print(f"deck-landing {getattr(args, 'command', 'info')}: warning: {w.message}",
                  file=sys.stderr)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    print(format_summary(summarize(rec, point=args.point, hull=args.hull)))
    return 0
