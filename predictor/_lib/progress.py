"""Progress display for long loops, shared by every package.

On a terminal: a tqdm bar (tqdm is imported lazily, only when a bar is shown). Elsewhere (a log
file, CI, a pipe): plain lines on stderr, so that long work is never silent:

- :func:`bar` wraps an iterable in a bar (nothing off a terminal: for inner loops);
- :func:`log_steps` yields ``(name, value)`` pairs with one line per finished step;
- :class:`Progress` counts units of work and, off a terminal, writes a line at most every
  ``every_s`` seconds and one when it closes (if it ran for at least ``every_s``).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Iterator
from typing import Any

__all__ = ["Progress", "bar", "log_steps"]


def bar(it: Iterable[Any], desc: str, total: int | None, enabled: bool) -> Iterable[Any]:
    """``it`` wrapped in a tqdm bar when ``enabled`` and stderr is a terminal."""
    if not (enabled and sys.stderr.isatty()):
        return it
    from tqdm.auto import tqdm

    return tqdm(it, desc=desc, total=total, leave=False)


def log_steps(items: Iterable[tuple[str, Any]], desc: str, total: int,
              enabled: bool) -> Iterator[tuple[str, Any]]:
    """Yield ``(name, value)`` pairs: a tqdm bar on a terminal, else one stderr line per step."""
    if enabled and sys.stderr.isatty():
        yield from bar(items, desc, total, True)
        return
    t0 = time.perf_counter()
    for i, item in enumerate(items, 1):
        yield item
        if enabled:
            print(f"{desc}: {item[0]} done ({i}/{total}, {time.perf_counter() - t0:.0f} s)",
                  file=sys.stderr, flush=True)


class Progress:
    """A counter of ``total`` units of work: a tqdm bar on a terminal, else stderr lines
    ``"<desc>: <n>/<total> <unit> (<elapsed> s)"`` at most every ``every_s`` seconds and a last
    one on :meth:`close` when the work took at least ``every_s``; ``announce``: also a line
    ``"<desc>: started (<total> <unit>)"`` at the start (for work a user did not ask for by
    name, e.g. forecasts a first ``reset`` computes). Disabled (``enabled=False``) it shows
    nothing. Use as a context manager or call :meth:`close`."""

    def __init__(self, total: int, desc: str | None, enabled: bool = True, unit: str = "it",
                 every_s: float = 10.0, announce: bool = False) -> None:
        if every_s <= 0:
            raise ValueError(f"every_s must be > 0, got {every_s!r}")
        self.total, self.desc, self.unit, self.every_s = int(total), desc or "progress", unit, \
            float(every_s)
        self.n = 0
        self._bar = None
        self._lines = bool(enabled) and not sys.stderr.isatty()
        if enabled and not self._lines:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=self.total, desc=desc, unit=unit, leave=False)
        self._t0 = self._last = time.perf_counter()
        if self._lines and announce:
            print(f"{self.desc}: started ({self.total} {self.unit})", file=sys.stderr,
                  flush=True)

    def update(self, n: int = 1) -> None:
        """Count ``n`` more units done."""
        self.n += int(n)
        if self._bar is not None:
            self._bar.update(n)
        elif self._lines:
            now = time.perf_counter()
            if now - self._last >= self.every_s:
                self._last = now
                self._line(now)

    def close(self) -> None:
        """End the display (the last line off a terminal, for work of at least ``every_s``)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        elif self._lines:
            now = time.perf_counter()
            if now - self._t0 >= self.every_s:
                self._line(now)
            self._lines = False

    def _line(self, now: float) -> None:
        print(f"{self.desc}: {self.n}/{self.total} {self.unit} ({now - self._t0:.0f} s)",
              file=sys.stderr, flush=True)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
