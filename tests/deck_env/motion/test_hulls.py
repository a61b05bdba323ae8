"""deck_env.motion.hulls: the hull presets and their cited particulars."""

from __future__ import annotations

import dataclasses

import pytest

from deck_env.motion import HULLS, Hull, get_hull
from deck_env.motion.hulls import imo_roll_period


def test_hull_presets():
    ddg = get_hull("ddg51")
    assert ddg is HULLS["ddg51"] and get_hull("DDG51") is ddg
    assert (ddg.length, ddg.beam, ddg.draft, ddg.block_coefficient) == (142.18, 19.06, 6.15, 0.506)
    assert ddg.displacement_volume == 8424.0 and ddg.gm == 1.95 and ddg.kg == 7.555
    assert ddg.roll_period == pytest.approx(10.46, abs=0.01)  # IMO estimate, "about 10 s"
    assert ddg.touchdown_x == -60.0 and ddg.ramp_x < ddg.touchdown_x
    cvn = get_hull("cvn")
    assert (cvn.length, cvn.beam, cvn.draft) == (317.0, 41.0, 11.3)
    assert cvn.ramp_x < cvn.touchdown_x < 0
    assert 60 <= cvn.touchdown_x - cvn.ramp_x <= 70
    assert get_hull(cvn) is cvn
    with pytest.raises(ValueError, match="unknown hull"):
        get_hull("trireme")
    custom = dataclasses.replace(ddg, name="mine", roll_period=None, gm=4.0)
    assert custom.roll_period == pytest.approx(imo_roll_period(142.18, 19.06, 6.15, 4.0))
    with pytest.raises(ValueError, match="gm must be positive"):
        dataclasses.replace(ddg, gm=-1.0)
    with pytest.raises(ValueError, match="ramp_x"):
        dataclasses.replace(ddg, ramp_x=0.0)
    with pytest.raises(ValueError, match="damping"):
        Hull("x", 100, 10, 5, 0.5, 2500, 5, 1, -40, 0, -50, roll_damping=1.5)
