"""The ``predictor`` package face: every public name reachable as ``predictor.X``, imported on
first use, so ``import predictor`` pulls in neither numpy nor scipy."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import predictor
import predictor.conformal as conformal

ROOT = Path(__file__).resolve().parents[2]
#: ``predictor.__all__`` before the face became lazy (issue 20), plus nothing removed since.
PUBLIC = {"__version__", "ARPredictor", "BasePredictor", "CalibrationUseWarning",
          "ConformalCalibration",
          "ConformalPredictor", "MultiChannelPredictor", "NotFittedError",
          "PersistencePredictor", "RollingResult", "ShrunkPredictor", "SineSummationPredictor",
          "WindowMeanPredictor", "WrappedPredictor", "clone", "fit_shrinkage",
          "nondimensional_rmse", "preferred_window_s", "rmse", "rolling_origin", "skill"}
CONFORMAL = {"CALIBRATION_FORMAT", "DEFAULT_CALIBRATION_LEADS_S", "DEFAULT_MAX_LEVELS",
             "DEFAULT_SPREAD_FLOOR", "SCALES", "ConformalCalibration", "ConformalPredictor",
             "ResidualSet", "base_description", "calibration_from_residuals", "check_coverage",
             "check_quantile_levels", "collect_residuals", "window_spread",
             # issue 24: the use a calibration holds for, and adaptive intervals
             "DEFAULT_ADAPT_RATE", "USES", "USE_CHECKS", "CalibrationUseWarning"}


def test_every_public_name_is_reachable():
    assert set(predictor.__all__) >= PUBLIC
    for name in predictor.__all__:
        assert getattr(predictor, name) is not None, name
    from predictor import ARPredictor, rolling_origin  # noqa: F401  (from-imports work too)

    with pytest.raises(AttributeError, match="module 'predictor' has no attribute 'nope'"):
        predictor.nope  # noqa: B018


def test_conformal_exports_every_name_it_did():
    assert set(conformal.__all__) == CONFORMAL
    assert all(hasattr(conformal, n) for n in CONFORMAL)
    # the wrapper's class path (part of calibrations' and caches' base descriptions) is unchanged
    assert conformal.ConformalPredictor.__module__ == "predictor.conformal"


def test_import_predictor_imports_no_numpy_or_scipy():
    code = ("import sys, predictor\n"
            "print('numpy' in sys.modules, 'scipy' in sys.modules)\n"
            "import predictor._lib.intervals, predictor._lib.atomic_io, predictor._lib.provenance\n"
            "print('numpy' in sys.modules, 'scipy' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=120)
    assert done.returncode == 0, done.stderr
    # the plumbing needs numpy (intervals, atomic_io); nothing pulls in scipy
    assert done.stdout.split() == ["False", "False", "True", "False"]
