"""deck_env.motion.response: the transfer functions against closed forms (heave and pitch in
head and oblique seas, the beam-sea limits and the roll formula)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from deck_env.motion import HULLS
from deck_env.motion.response import G, transfer_functions


def _jmo_reference(omega, beta, U, h):
    # Direct transcription of the facts-file formulas (amplitudes), away from k_e -> 0.
    L, B0, T, Cb = h.length, h.beam, h.draft, h.block_coefficient
    k = omega**2 / G
    Fn = U / math.sqrt(G * L)
    alpha = 1 - Fn * math.sqrt(k * L) * math.cos(beta)
    we = omega - k * U * math.cos(beta)
    B = B0 * Cb
    A = 2 * math.sin(we**2 * B / (2 * G)) * math.exp(-(we**2) * T / G)
    f = math.sqrt((1 - k * T) ** 2 + (A**2 / (k * B * alpha**3)) ** 2)
    kappa = math.exp(-k * T)
    ke = abs(k * math.cos(beta))
    F = kappa * f * (2 / (ke * L)) * math.sin(ke * L / 2)
    Gp = kappa * f * (24 / ((ke * L) ** 2 * L)) * (
        math.sin(ke * L / 2) - (ke * L / 2) * math.cos(ke * L / 2))
    eta = 1 / math.sqrt((1 - 2 * k * T * alpha**2) ** 2 + (A**2 / (k * B * alpha**2)) ** 2)
    return eta * abs(F), eta * abs(Gp), we


@pytest.mark.parametrize("omega", [0.3, 0.6, 0.9, 1.4])
@pytest.mark.parametrize("beta_deg", [180.0, 135.0, 100.0, 60.0])
def test_heave_pitch_match_closed_form(omega, beta_deg):
    h = HULLS["ddg51"]
    U = 15 * 1852 / 3600
    beta = math.radians(beta_deg)
    ref_h, ref_p, we = _jmo_reference(omega, beta, U, h)
    if we <= 0:
        pytest.skip("following-sea component")
    H = transfer_functions(np.array([omega]), np.array([beta]), U, h)
    assert abs(H["heave"][0]) == pytest.approx(ref_h, rel=1e-9)
    assert abs(H["pitch"][0]) == pytest.approx(ref_p, rel=1e-9)
    assert H["omega_e"][0] == pytest.approx(we)


def test_beam_sea_limits_and_roll_formula():
    h = HULLS["ddg51"]
    omega = np.array([0.5, 0.8])
    H = transfer_functions(omega, np.full(2, math.pi / 2), 0.0, h)
    k = omega**2 / G
    # k_e -> 0: F -> kappa f, G -> 0
    kappa = np.exp(-k * h.draft)
    B = h.beam * h.block_coefficient
    A = 2 * np.sin(omega**2 * B / (2 * G)) * np.exp(-(omega**2) * h.draft / G)
    f = np.sqrt((1 - k * h.draft) ** 2 + (A**2 / (k * B)) ** 2)
    eta = 1 / np.sqrt((1 - 2 * k * h.draft) ** 2 + (A**2 / (k * B)) ** 2)
    np.testing.assert_allclose(np.abs(H["heave"]), eta * kappa * f, rtol=1e-12)
    np.testing.assert_allclose(np.abs(H["pitch"]), 0.0, atol=1e-15)
    # roll (facts file): excitation / |C44 - M44 we^2 + i we B44|
    rho = 1025.0
    C44 = rho * G * h.displacement_volume * h.gm
    w4 = 2 * math.pi / h.roll_period
    M44 = C44 / w4**2
    B44 = 2 * h.roll_damping * w4 * M44
    ref = np.sqrt(rho * G**2 * B44 / omega) / np.abs(C44 - M44 * omega**2 + 1j * omega * B44)
    np.testing.assert_allclose(np.abs(H["roll"]), ref, rtol=1e-12)
    with pytest.raises(ValueError, match="omega_e"):
        transfer_functions(np.array([2.0]), np.array([0.0]), 10.0, h)
