"""deck_env.motion.spectrum: the JONSWAP spectrum, the Bales sea-state table, cos-2s spreading."""

from __future__ import annotations

import math

import numpy as np
import pytest

from deck_env.motion import SEA_STATES, jonswap
from deck_env.motion.spectrum import cos2s_spreading, get_sea_state, sample_cos2s_directions


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
@pytest.mark.parametrize("ss", [3, 4, 5, 6])
def test_jonswap_normalised_to_hs(ss, gamma):
    s = SEA_STATES[ss]
    w = np.linspace(1e-3, 12.0, 400_001)
    m0 = np.trapezoid(jonswap(w, s.hs_m, s.tp_s, gamma), w)
    assert 4 * math.sqrt(m0) == pytest.approx(s.hs_m, rel=1e-4)
    assert w[np.argmax(jonswap(w, s.hs_m, s.tp_s, gamma))] == pytest.approx(2 * math.pi / s.tp_s,
                                                                           rel=1e-3)


def test_jonswap_peakier_than_pm_and_bad_args():
    wp = 2 * math.pi / 9.7
    assert jonswap([wp], 3.25, 9.7, 3.3)[0] > 1.5 * jonswap([wp], 3.25, 9.7, 1.0)[0]
    for kw in ({"hs": 0.0}, {"tp": -1.0}, {"gamma": 0.5}):
        args = {"hs": 3.0, "tp": 9.0, "gamma": 3.3, **kw}
        with pytest.raises(ValueError):
            jonswap([1.0], **args)


def test_bales_table():
    assert get_sea_state(5).hs_m == 3.25 and get_sea_state(5).tp_s == 9.7
    assert get_sea_state(3).hs_range_m == (0.5, 1.25)
    with pytest.raises(ValueError, match="unknown sea state"):
        get_sea_state(9)


def test_cos2s_integrates_to_one_and_samples():
    th = np.linspace(-math.pi, math.pi, 20001)
    for s in (1.0, 5.0, 30.0):
        assert np.trapezoid(cos2s_spreading(th, s), th) == pytest.approx(1.0, rel=1e-6)
    rng = np.random.default_rng(0)
    d = sample_cos2s_directions(rng, 20000, 10.0)
    pdf = cos2s_spreading(th, 10.0)
    var = np.trapezoid(th**2 * pdf, th)
    assert np.var(d) == pytest.approx(var, rel=0.05)
    assert abs(np.mean(d)) < 0.01
