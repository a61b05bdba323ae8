"""How a :class:`~predictor.conformal.ConformalPredictor` is used, against how its calibration
was made (:data:`~predictor.conformal.USES`): intervals hold for forecasts made the way the
calibration residuals were made, so a different use gets a :class:`CalibrationUseWarning` (or a
``ValueError`` with ``check_use="error"``).

What is detected (on the predictor object itself; a clone starts afresh):

* a ``"realtime"`` calibration (fitted once, then updated every ``step_s``) asked for intervals
  after an ``update`` that brought another number of samples than ``round(step_s fs)`` (another
  cadence: issue 24 measured 69-89 % coverage at 90 % for updates every 5 s on a 0.5 s
  calibration), or right after a second ``fit`` with no update since (fresh fits on each window:
  79-84 % for the sine summation);
* a ``"fresh"`` calibration asked for intervals after an ``update``.

Not detectable: fresh fits made on a new clone for every window look like the first origin of a
real-time run (one fit, no update yet); calibrate with ``use="fresh"`` for that use.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any

#: What a predictor does when it is used another way than its calibration was made.
USE_CHECKS: tuple[str, ...] = ("warn", "error", "off")


class CalibrationUseWarning(UserWarning):
    """Intervals asked of a predictor used another way than its calibration was made."""


@dataclasses.dataclass
class UseTracker:
    """Counts a predictor's fits and updates since its last fit (module docstring)."""

    fits: int = 0
    updates_since_fit: int = 0
    last_update: int | None = None  # samples brought by the last update
    reported: set[str] = dataclasses.field(default_factory=set)

    def fitted(self) -> None:
        self.fits += 1
        self.updates_since_fit = 0
        self.last_update = None

    def updated(self, n_new: int) -> None:
        self.updates_since_fit += 1
        self.last_update = int(n_new)

    def mismatch(self, use: str, step_s: float, fs: float) -> tuple[str, str] | None:
        """``(kind, message)`` when the use so far differs from a calibration made with ``use``
        and ``step_s`` at ``fs`` Hz; else ``None``."""
        if use == "fresh":
            if self.updates_since_fit:
                return "updated", (
                    f"this predictor was update()-d {self.updates_since_fit} time(s) since its "
                    "fit, but its calibration was made from fresh fits on each window "
                    "(use='fresh'): the intervals need not cover; calibrate with "
                    "use='realtime' (and the update's step_s) for real-time use")
            return None
        step = max(1, int(round(step_s * fs)))
        if self.updates_since_fit == 0:
            if self.fits > 1:
                return "refit", (
                    f"this predictor was fitted afresh (fit number {self.fits}, no update since), "
                    f"but its calibration was made in real time (fitted once, then updated every "
                    f"{step_s:g} s): the intervals need not cover fresh fits; calibrate with "
                    "use='fresh' for that use")
            return None
        n = self.last_update
        if n != step:
            return "cadence", (
                f"the last update brought {n} samples ({n / fs:g} s at {fs:g} Hz), but the "
                f"calibration was made updating every {step_s:g} s ({step} samples): the "
                f"intervals need not cover at this cadence; calibrate with step_s={n / fs:g}")
        return None

    def check(self, use: str, step_s: float, fs: float, check_use: str, owner: Any) -> None:
        """Warn (once per kind), raise, or do nothing about a mismatch, per ``check_use``."""
        if check_use == "off":
            return
        found = self.mismatch(use, step_s, fs)
        if found is None:
            return
        kind, message = found
        message = f"{type(owner).__name__}: {message}"
        if check_use == "error":
            raise ValueError(message + " (check_use='error')")
        if kind not in self.reported:
            self.reported.add(kind)
            warnings.warn(message, CalibrationUseWarning, stacklevel=4)
