"""predictor/conformal/_use.py: a calibration records how its residuals were made, and the
interval methods warn (or refuse) when the predictor is used another way."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from predictor import ARPredictor, ConformalPredictor, PersistencePredictor, rolling_origin
from predictor.conformal import (
    USES,
    CalibrationUseWarning,
    ConformalCalibration,
    collect_residuals,
)

FS = 10.0


def _series(seed: int, n: int = 2400, period_s: float = 8.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return np.sin(2 * np.pi * t / period_s + rng.uniform(0, 6)) + 0.3 * rng.standard_normal(n)


def _calibrated(use: str = "realtime", step_s: float = 0.5, **kw) -> ConformalPredictor:
    cp = ConformalPredictor(PersistencePredictor(), window_s=20.0, **kw)
    return cp.calibrate([_series(1), _series(2)], FS, lead_times_s=[0.0, 1.0, 2.0],
                        step_s=step_s, use=use)


def _no_warning(fn):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn()


def test_the_calibration_records_its_use_and_survives_json():
    for use in USES:
        cal = _calibrated(use, step_s=1.5).calibration_
        assert (cal.use, cal.step_s) == (use, 1.5)
        back = ConformalCalibration.from_dict(cal.to_dict())
        assert back.use == use and back.fingerprint() == cal.fingerprint()
    d = _calibrated().calibration_.to_dict()
    fresh = dict(d, use="fresh")
    assert ConformalCalibration.from_dict(fresh).fingerprint() != \
        ConformalCalibration.from_dict(d).fingerprint()
    del d["use"]  # a calibration stored before the key existed: real-time (what it was)
    assert ConformalCalibration.from_dict(d).use == "realtime"
    with pytest.raises(ValueError, match="use must be one of"):
        ConformalCalibration.from_dict(dict(d, use="online"))


def test_fresh_residuals_are_fresh_fits_and_differ_from_real_time_ones():
    base = ARPredictor(memory_s=4.0, history_s=30.0, refit_every_s=None)
    y = _series(3, n=900)
    rt = collect_residuals(base, [y], FS, [1.0, 3.0], step_s=0.5, use="realtime")
    fr = collect_residuals(base, [y], FS, [1.0, 3.0], step_s=0.5, use="fresh")
    assert rt.use == "realtime" and fr.use == "fresh"
    np.testing.assert_array_equal(rt.origins, fr.origins)
    ref = rolling_origin(base, y, FS, 30.0, [1.0, 3.0], origins=fr.origins, mode="refit")
    np.testing.assert_array_equal(fr.predictions, ref.predictions)
    assert not np.allclose(rt.predictions[1:], fr.predictions[1:])  # never refitted: differ
    np.testing.assert_array_equal(rt.predictions[0], fr.predictions[0])  # the first origin's fit
    with pytest.raises(ValueError, match="use must be one of"):
        collect_residuals(base, [y], FS, [1.0], use="refit")


def test_real_time_use_at_the_calibrated_cadence_is_silent():
    cp = _calibrated()
    y = _series(4)
    cp.fit(y[:200], FS)
    _no_warning(lambda: cp.predict_interval([1.0, 2.0]))  # the first origin
    for k in range(5):
        cp.update(y[200 + 5 * k: 205 + 5 * k])  # 0.5 s at 10 Hz
        _no_warning(lambda: cp.predict_interval([1.0, 2.0]))
        _no_warning(lambda: cp.predict_quantiles([1.0], [0.1, 0.9]))


@pytest.mark.parametrize("n_new", [2, 6, 50])
def test_another_cadence_warns_once_naming_both(n_new):
    cp = _calibrated()
    y = _series(5)
    cp.fit(y[:200], FS).update(y[200:200 + n_new])
    with pytest.warns(CalibrationUseWarning, match=rf"brought {n_new} samples \({n_new / FS:g} "
                                                    r"s.*every 0.5 s \(5 samples\)"):
        cp.predict_interval([1.0])
    _no_warning(lambda: cp.predict_interval([2.0]))  # once per kind
    cp.update(y[300:305])  # back at the calibrated cadence
    _no_warning(lambda: cp.predict_interval([1.0]))


def test_repeated_fresh_fits_on_a_real_time_calibration_warn():
    cp = _calibrated()
    y = _series(6)
    cp.fit(y[:200], FS)
    _no_warning(lambda: cp.predict_interval([1.0]))
    cp.fit(y[100:300], FS)
    with pytest.warns(CalibrationUseWarning, match="fitted afresh.*use='fresh'"):
        cp.predict_interval([1.0])


def test_a_fresh_calibration_warns_after_an_update_not_after_refits():
    cp = _calibrated("fresh")
    y = _series(7)
    for start in (0, 50, 100):
        cp.fit(y[start:start + 200], FS)
        _no_warning(lambda: cp.predict_interval([1.0]))
    cp.update(y[300:305])
    with pytest.warns(CalibrationUseWarning, match="update\\(\\)-d 1 time.*use='realtime'"):
        cp.predict_interval([1.0])


def test_check_use_error_refuses_and_off_is_silent():
    y = _series(8)
    strict = _calibrated(check_use="error")
    strict.fit(y[:200], FS).update(y[200:300])
    with pytest.raises(ValueError, match="brought 100 samples.*check_use='error'"):
        strict.predict_interval([1.0])
    with pytest.raises(ValueError, match="brought 100 samples"):
        strict.predict_cdf([1.0], 0.0)
    quiet = _calibrated(check_use="off")
    quiet.fit(y[:200], FS).update(y[200:300])
    _no_warning(lambda: quiet.predict_interval([1.0]))
    with pytest.raises(ValueError, match="check_use must be one of"):
        ConformalPredictor(PersistencePredictor(), check_use="loud").fit(y[:200], FS)


def test_a_clone_starts_its_own_count():
    cp = _calibrated()
    y = _series(9)
    cp.fit(y[:200], FS).fit(y[50:250], FS)
    twin = ConformalPredictor(PersistencePredictor(), window_s=20.0,
                              calibration=cp.calibration_).clone()
    twin.fit(y[:200], FS)
    _no_warning(lambda: twin.predict_interval([1.0]))
