"""predictor: deck-motion predictors (numpy and scipy only).

All predictors share the scikit-learn / sktime shape of :class:`predictor.base.BasePredictor`:
``fit(y, fs) -> self``, ``predict(lead_times_s, derivative=0)``, ``update(y_new) -> self``,
``fit_rmse_`` and ``cutoff_``; ``clone(p)`` returns an unfitted copy. A predictor that wants a
longer window than the environment's 50 s says so in ``history_s`` (``ARPredictor``: 600 s;
``preferred_window_s(p)`` reads it). ``ShrunkPredictor(base, lead_times_s, weights)`` blends any
predictor toward the window mean per lead; ``fit_shrinkage`` fits those weights.
``ConformalPredictor(base)`` adds calibrated (split-conformal) intervals, quantiles and
exceedance probabilities per lead to any predictor (``calibrate`` on validation series; the
tables are a JSON-safe ``ConformalCalibration``); ``predictor._lib.calibration_stats`` scores them
(coverage with Wilson intervals, interval score, CRPS, reliability-diagram data).
"""

from predictor._lib.metrics import nondimensional_rmse, rmse, skill
from predictor._lib.provenance import package_version
from predictor._lib.rolling_origin import RollingResult, rolling_origin
from predictor.ar import ARPredictor
from predictor.base import BasePredictor, NotFittedError, WrappedPredictor, clone
from predictor.conformal import ConformalCalibration, ConformalPredictor
from predictor.multichannel import MultiChannelPredictor
from predictor.naive import PersistencePredictor, WindowMeanPredictor
from predictor.shrinkage import ShrunkPredictor, fit_shrinkage, preferred_window_s
from predictor.sine_summation import SineSummationPredictor

#: The installed ``deck-landing`` version (``"unknown"`` when not installed).
__version__ = package_version()

__all__ = [
    "__version__",
    "ARPredictor",
    "BasePredictor",
    "ConformalCalibration",
    "ConformalPredictor",
    "MultiChannelPredictor",
    "NotFittedError",
    "PersistencePredictor",
    "RollingResult",
    "ShrunkPredictor",
    "SineSummationPredictor",
    "WindowMeanPredictor",
    "WrappedPredictor",
    "clone",
    "fit_shrinkage",
    "nondimensional_rmse",
    "preferred_window_s",
    "rmse",
    "rolling_origin",
    "skill",
]
