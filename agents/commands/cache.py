"""``deck-landing cache info | clear``: show or empty the project's cache (forecast tables,
shrinkage weights, forecast calibrations).

Logic lives in :class:`deck_env.forecasts.ForecastCache`; this module only parses arguments.
"""

from __future__ import annotations

import argparse
import sys

EPILOG = """examples:
  deck-landing cache info
  deck-landing cache clear --cache-dir /tmp/deck-cache

The cache directory is $DECK_LANDING_CACHE, else $XDG_CACHE_HOME/deck-landing, else
~/.cache/deck-landing; its size is bounded by $DECK_LANDING_CACHE_MAX_MB (default 4096 MB,
least recently used files removed first). It holds the forecast tables, the shrinkage weights
and the forecast calibrations; only files named like cache files are counted or deleted."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "cache", help="show or empty the forecast cache",
        description="Show the forecast cache's location, size and bound, or delete its files.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("action", choices=("info", "clear"), help="info: print; clear: delete")
    p.add_argument("--cache-dir", default=None,
                   help="cache directory (default: see below)")
    p.set_defaults(func=_cache)


def _cache(args: argparse.Namespace) -> int:
    from deck_env.forecasts import ForecastCache

    cache = ForecastCache(args.cache_dir)
    if cache.dir.exists() and not cache.dir.is_dir():
        raise ValueError(f"--cache-dir {cache.dir} is a file, not a cache directory")
    if args.action == "clear":
        n = cache.clear()
        print(f"removed {n} cache file(s) from {cache.dir}")
        if cache.not_removed:
            print(f"could not remove {len(cache.not_removed)} file(s) (permissions?): "
                  + ", ".join(p.name for p in cache.not_removed[:5])
                  + (" ..." if len(cache.not_removed) > 5 else ""), file=sys.stderr)
            return 1
        return 0
    info = cache.info()
    print(f"forecast cache: {info['dir']}")
    print(f"  files:  {info['files']}")
    print(f"  size:   {info['bytes'] / 2**20:.1f} MB of at most {info['max_bytes'] / 2**20:.0f} MB")
    if info["temporary"]:
        print(f"  left-over temporary files: {info['temporary']} (removed by 'cache clear')")
    return 0
