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
The public names below are imported on first use (PEP 562), so ``import predictor`` and light
modules such as ``predictor._lib.atomic_io`` stay cheap (no scipy).
"""

from __future__ import annotations

from predictor._lib.lazy import lazy_attributes

#: Public name -> module it lives in.
_EXPORTS: dict[str, str] = {
    "nondimensional_rmse": "predictor._lib.metrics",
    "rmse": "predictor._lib.metrics",
    "skill": "predictor._lib.metrics",
    "RollingResult": "predictor._lib.rolling_origin",
    "rolling_origin": "predictor._lib.rolling_origin",
    "ARPredictor": "predictor.ar",
    "BasePredictor": "predictor.base",
    "NotFittedError": "predictor.base",
    "WrappedPredictor": "predictor.base",
    "clone": "predictor.base",
    "CalibrationUseWarning": "predictor.conformal",
    "ConformalCalibration": "predictor.conformal",
    "ConformalPredictor": "predictor.conformal",
    "MultiChannelPredictor": "predictor.multichannel",
    "PersistencePredictor": "predictor.naive",
    "WindowMeanPredictor": "predictor.naive",
    "ShrunkPredictor": "predictor.shrinkage",
    "decaying_prior": "predictor.shrinkage",
    "fit_shrinkage": "predictor.shrinkage",
    "preferred_window_s": "predictor.shrinkage",
    "SineSummationPredictor": "predictor.sine_summation",
}

__getattr__ = lazy_attributes(__name__, _EXPORTS)

__all__ = ["__version__", *sorted(_EXPORTS)]
