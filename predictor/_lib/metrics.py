"""Forecast error metrics: RMSE, the paper's nondimensional RMSE, and skill against the mean.

* ``rmse``: eq. (12) of ``../shared/reference/sine-summation-paper.md``.
* ``nondimensional_rmse``: the RMSE divided by the maximum absolute value of the original window
  (Step V: "normalizes the prediction RMSE by the maximum value in the original dataset").
* ``skill = 1 - RMSE / RMSE(window mean)``: 0 = no better than forecasting the window mean,
  1 = perfect, negative = worse than the mean (``ship-and-approach-facts.md`` asks benchmarks to
  report skill against the window mean, not RMSE alone).
"""

from __future__ import annotations

from typing import Any

import numpy as np


def rmse(a: Any, b: Any = None, axis: int | tuple[int, ...] | None = None) -> np.ndarray | float:
    """Root mean square of ``a - b`` (or of ``a`` if ``b`` is None) over ``axis``."""
    err = np.asarray(a, dtype=np.float64)
    if b is not None:
        err = err - np.asarray(b, dtype=np.float64)
    if err.size == 0:
        raise ValueError("rmse of an empty array")
    out = np.sqrt(np.mean(err * err, axis=axis))
    return float(out) if np.ndim(out) == 0 else out


def nondimensional_rmse(err_or_pred: Any, truth: Any = None, window: Any = None,
                        axis: int | tuple[int, ...] | None = None) -> np.ndarray | float:
    """RMSE of ``err_or_pred - truth`` (or of the errors ``err_or_pred`` if ``truth`` is None)
    divided by ``max |window|``, the paper's normalisation."""
    if window is None:
        raise ValueError("nondimensional_rmse needs the original window (its max |value|)")
    scale = float(np.max(np.abs(np.asarray(window, dtype=np.float64))))
    if not np.isfinite(scale) or scale <= 0:
        raise ValueError("the window's maximum absolute value must be finite and > 0")
    return rmse(err_or_pred, truth, axis=axis) / scale


def skill(model_rmse: Any, reference_rmse: Any) -> np.ndarray | float:
    """``1 - model_rmse / reference_rmse`` (the reference is normally the window mean).

    Where the reference RMSE is 0 the skill is 0 if the model's is 0 too, else ``-inf``.
    """
    m = np.asarray(model_rmse, dtype=np.float64)
    r = np.asarray(reference_rmse, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = 1.0 - m / r
    out = np.where(r > 0, out, np.where(m > 0, -np.inf, 0.0))
    return float(out) if out.ndim == 0 else out
