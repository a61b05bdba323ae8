"""No-skill reference forecasts: the window mean and persistence of the last sample.

Skill scores (``predictor._lib.metrics.skill``) are measured against the window mean, because on
continuous-spectrum seas a sine summation falls behind it beyond about 10 s
(``../shared/reference/ship-and-approach-facts.md``, "The seed paper").
"""

from __future__ import annotations

import numpy as np

from predictor.base import BasePredictor


class WindowMeanPredictor(BasePredictor):
    """Forecast the mean of the window at every lead time; all derivatives are zero.

    Fitted attributes: ``offset_`` (the mean), ``fit_rmse_`` (the window's standard deviation, the
    RMS residual of this flat fit), ``cutoff_``.
    """

    def __init__(self) -> None:
        pass

    def _fit(self, y: np.ndarray, fs: float) -> None:
        self.offset_ = float(np.mean(y))
        self.fit_rmse_ = float(np.std(y))

    def _update(self, y: np.ndarray, n_new: int) -> None:
        self._fit(y, self.fs_)

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        value = self.offset_ if derivative == 0 else 0.0
        return np.full(lead_times_s.shape, value, dtype=np.float64)


class PersistencePredictor(BasePredictor):
    """Forecast the last sample of the window at every lead time; all derivatives are zero.

    Fitted attributes: ``last_value_``, ``fit_rmse_`` (the window's standard deviation, as the
    contract fixes for the no-skill references), ``cutoff_``.
    """

    def __init__(self) -> None:
        pass

    def _fit(self, y: np.ndarray, fs: float) -> None:
        self.last_value_ = float(y[-1])
        self.fit_rmse_ = float(np.std(y))

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        value = self.last_value_ if derivative == 0 else 0.0
        return np.full(lead_times_s.shape, value, dtype=np.float64)
