"""Section 8's scores (predictor.benchmark.calibration)."""

from __future__ import annotations

import numpy as np
import pytest

from predictor.benchmark.calibration import evaluate
from predictor.conformal import ResidualSet, calibration_from_residuals


def _residuals(r, fs, step_s=0.5):
    r = np.asarray(r, dtype=float)[:, None]
    n = r.shape[0]
    return ResidualSet(lead_times_s=np.array([10.0]), predictions=np.zeros((n, 1)), truth=r,
                       spreads=np.ones(n), window_means=np.zeros(n),
                       series_index=np.zeros(n, dtype=int), origins=np.arange(n),
                       window_s=50.0, step_s=step_s, fs=(fs,), base={"class": "x", "params": {}})


@pytest.mark.parametrize(("fs", "run_s"), [(1.0, 2.0), (20.0, 1.0), (4.0, 1.0)])
def test_miss_runs_are_measured_in_seconds_of_the_origins_spacing(fs, run_s):
    # calibration residuals within +-1; scored misses come in runs of two origins, which are
    # one sample (1 s) apart at 1 Hz (0.5 s rounds to no sample) and 0.5 s apart at 4 and 20 Hz
    cal = calibration_from_residuals(_residuals(np.linspace(-1, 1, 99), fs), scale=None)
    scored = _residuals([0, 0, 5, 5, 0, 0, -5, 5, 0, 0.5] * 4, fs)
    row = evaluate(cal, scored)
    assert row["coverage"][0.9]["rate"][0] == pytest.approx(0.6)
    assert row["miss_run"] == pytest.approx(run_s)
