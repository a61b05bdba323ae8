import numpy as np
import pytest

from deck_env.motion import MotionRecord


def _rec(n=201, fs=20.0):
    t = np.arange(n) / fs
    return MotionRecord(
        t,
        {
            "heave": 0.5 * np.sin(0.6 * t),
            "roll": 2.0 * np.sin(0.63 * t + 0.3),
            "pitch": 1.0 * np.cos(0.7 * t),
        },
    )


def test_point_motion_hand_computed():
    t = np.arange(3) / 10.0
    rec = MotionRecord(
        t,
        {"heave": [0.1, 0.2, 0.3], "roll": [0.0, 30.0, 90.0], "pitch": [0.0, -30.0, 0.0]},
    )
    pm = rec.point_motion(x=-10.0, y=2.0)
    # z = heave + y sin(roll) - x sin(pitch)
    np.testing.assert_allclose(pm.z, [0.1, 0.2 + 2 * 0.5 + 10 * (-0.5), 0.3 + 2.0])


def test_point_velocity_matches_numerical_derivative():
    rec = _rec(n=4001, fs=100.0)
    pm = rec.point_motion(-60.0, 5.0)
    num = np.gradient(pm.z, rec.dt)
    np.testing.assert_allclose(pm.vz[2:-2], num[2:-2], atol=2e-4)
    num_a = np.gradient(pm.vz, rec.dt)
    np.testing.assert_allclose(pm.az[2:-2], num_a[2:-2], atol=2e-4)


def test_window_is_view_and_bounds():
    rec = _rec()
    w = rec.window(1.0, 2.0)
    assert w.time[0] == pytest.approx(1.0) and w.time[-1] == pytest.approx(2.0)
    assert np.shares_memory(w.get("heave"), rec.get("heave"))
    with pytest.raises(ValueError, match="at least two"):
        rec.window(1.0, 1.0)


def test_arrays_read_only():
    rec = _rec()
    with pytest.raises(ValueError):
        rec.get("heave")[0] = 1.0


def test_missing_dof_named():
    rec = MotionRecord([0.0, 1.0, 2.0], {"heave": [0, 1, 2]})
    with pytest.raises(ValueError, match="'roll'"):
        rec.point_motion(0.0, 3.0)
    assert "heave.velocity" in rec.derived


@pytest.mark.parametrize(
    "time,disp,match",
    [
        ([0.0, 1.0, 1.0], {"heave": [0, 1, 2]}, "strictly increasing"),
        ([0.0, 1.0, 2.5], {"heave": [0, 1, 2]}, "irregular"),
        ([0.0], {"heave": [0]}, "at least two"),
        ([0.0, 1.0, 2.0], {"heave": [0, np.nan, 2]}, "NaN"),
        ([0.0, 1.0, 2.0], {"heave": [0, 1]}, "mismatched"),
        ([0.0, 1.0, 2.0], {"bogus": [0, 1, 2]}, "unknown DOF"),
    ],
)
def test_bad_input(time, disp, match):
    with pytest.raises(ValueError, match=match):
        MotionRecord(time, disp)
