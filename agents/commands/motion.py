"""``deck-landing synth`` and ``deck-landing info``: make and inspect motion records.

Logic lives in :mod:`deck_env.motion`; this module only parses arguments and calls it.
"""

from __future__ import annotations

import argparse


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--point must be X,Y in metres from the CG (e.g. -60,0), got {text!r}"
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


def _columns(text: str) -> dict[str, str]:
    out = {}
    for part in text.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise argparse.ArgumentTypeError(f"expected KEY=VALUE[,KEY=VALUE...], got {text!r}")
        out[key.strip()] = value.strip()
    return out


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
                        "deck-landing info hakusan.csv --fs 1 --units angle=deg",
                        "deck-landing info other.csv --columns roll=Rolling,pitch=Pitching "
                        "--point=-60,0"),
    )
    q.add_argument("path", help="a .csv or .npz motion record")
    q.add_argument("--point", type=_point, default=None,
                   help="deck point X,Y [m from the CG], e.g. --point=-60,0 (use '=' when X is "
                   "negative); default: the hull's touchdown point")
    q.add_argument("--hull", default=None, choices=sorted(HULLS),
                   help="hull whose touchdown point to use")
    q.add_argument("--columns", type=_columns, default=None,
                   help="column map for other people's files, e.g. roll=Rolling,pitch=Pitching "
                   "or time=t_s,heave=Heave,roll.velocity=RollRate")
    q.add_argument("--units", type=_columns, default=None,
                   help="units, e.g. length=ft,angle=rad or roll=rad (default m, deg, s)")
    q.add_argument("--fs", type=float, default=None,
                   help="sample rate [Hz] of a file without a time column (HAKUSAN: 1)")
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
    from deck_env.motion import load_motion
    from deck_env.motion.summary import format_summary, summarize

    rec = load_motion(args.path, columns=args.columns, units=args.units, fs=args.fs)
    print(format_summary(summarize(rec, point=args.point, hull=args.hull)))
    return 0
