"""Ship response per unit wave amplitude (complex transfer functions) for all six DOFs.

Heave and pitch: Jensen, Mansour & Olsen (2004), "Estimation of ship motions using closed-form
expressions", Ocean Engineering 31, 61-85, as written in
``../shared/reference/ship-and-approach-facts.md`` ("Ship responses"). Roll: the simplified
one-degree-of-freedom oscillator given there. Surge, sway and yaw: a simpler, physically signed
model written here (see :func:`transfer_functions`).

Wave model in the ship frame (X forward, Y port, Z up; the ship moves at speed U along X). A wave
component of amplitude ``a``, frequency ``omega`` and heading ``beta`` (180 deg = head seas, 90 deg
= waves from starboard travelling to port) has elevation

    zeta(x, y, t) = Re{ a exp(i (omega_e t - k x cos(beta) - k y sin(beta) + phi)) }

with ``k = omega^2 / g`` (deep water) and encounter frequency ``omega_e = omega - k U cos(beta)``.
Every response is ``Re{ H a exp(i (omega_e t + phi)) }``, so all DOFs share each component's phase
(heave is coherent with the elevation at the CG, pitch with its slope along X, roll with its slope
along Y), as the facts file requires.

Phases (JMO give amplitudes only): heave is ``eta F`` times the elevation at the CG and pitch is
``-eta G / k_e`` times the slope ``d zeta / dx`` (positive pitch = bow down, so in long waves the
hull follows the surface: pitch -> -slope, heave -> elevation); ``eta`` is taken as the complex
``1 / ((1 - 2 k T alpha^2) + i A^2 / (k B alpha^2))`` whose modulus is JMO's eta, which adds the
resonance phase lag of a damped oscillator without changing any amplitude.
"""

from __future__ import annotations

import math

import numpy as np

from deck_env.motion.hulls import Hull

__all__ = ["G", "RHO", "KNOT", "equivalent_roll_damping", "transfer_functions"]

G = 9.81  # gravity [m/s^2]
RHO = 1025.0  # sea water density [kg/m^3]
KNOT = 1852.0 / 3600.0  # [m/s]

_SMALL = 1e-4


def _sinc_half(x: np.ndarray) -> np.ndarray:
    """``sin(x) / x`` with the limit 1 at 0 (``x = k_e L / 2``)."""
    out = np.ones_like(x)
    big = np.abs(x) > _SMALL
    out[big] = np.sin(x[big]) / x[big]
    out[~big] = 1.0 - x[~big] ** 2 / 6.0
    return out


def _pitch_shape(x: np.ndarray) -> np.ndarray:
    """``3 (sin x - x cos x) / x^3`` with the limit 1 at 0 (so ``G = kappa f k_e`` times this)."""
    out = np.ones_like(x)
    big = np.abs(x) > 1e-2
    xb = x[big]
    out[big] = 3.0 * (np.sin(xb) - xb * np.cos(xb)) / xb**3
    xs = x[~big] ** 2
    out[~big] = 1.0 - xs / 10.0 + xs**2 / 280.0
    return out


def transfer_functions(
    omega: np.ndarray, beta: np.ndarray, speed: float, hull: Hull,
    roll_damping: float | None = None,
) -> dict[str, np.ndarray]:
    """Complex responses per unit wave amplitude at the CG for each wave component.

    ``omega`` [rad/s] and ``beta`` [rad] (arrays of equal shape), ``speed`` [m/s]. Returns
    ``{"omega_e": ..., "k": ..., dof: H}`` with ``H`` in m/m (surge, sway, heave) and rad/m (roll,
    pitch, yaw). Components must have ``omega_e > 0`` (the caller excludes the others).

    Surge and sway follow the length-averaged horizontal water-particle displacement in the wave
    (``a sin`` of the phase, projected on X and Y), attenuated by ``exp(-k T)`` and by the same
    ``sin(x)/x`` length factor as JMO's heave; yaw is the least-squares rotation that fits the
    lateral particle displacement along the hull (the same shape function as JMO's pitch). These
    have no restoring force, so a quasi-static "follow the water" model is the simple signed choice.

    ``roll_damping`` is the roll damping ratio of the response (``None``: the hull's linear
    ``roll_damping``); the wave excitation always uses the hull's linear (wave-radiation) ratio.
    An equivalent ratio from stochastic linearisation of a quadratic damping term
    (:func:`equivalent_roll_damping`) goes here: more damping lowers and broadens the roll
    response, the excitation stays what the waves give.
    """
    omega = np.asarray(omega, dtype=np.float64)
    beta = np.asarray(beta, dtype=np.float64)
    L, B0, T, Cb = hull.length, hull.beam, hull.draft, hull.block_coefficient
    k = omega**2 / G
    cb, sb = np.cos(beta), np.sin(beta)
    omega_e = omega - k * speed * cb
    if np.any(omega_e <= 0):
        raise ValueError("transfer_functions needs omega_e > 0 for every component")
    fn = speed / math.sqrt(G * L)
    alpha = 1.0 - fn * np.sqrt(k * L) * cb  # = omega_e / omega
    Beq = B0 * Cb  # beam of the equivalent box (JMO)
    A = 2.0 * np.sin(omega_e**2 * Beq / (2.0 * G)) * np.exp(-(omega_e**2) * T / G)
    f = np.sqrt((1.0 - k * T) ** 2 + (A**2 / (k * Beq * alpha**3)) ** 2)
    kappa = np.exp(-k * T)
    ke = np.abs(k * cb)
    x = ke * L / 2.0
    F = kappa * f * _sinc_half(x)  # heave excitation; -> kappa f as k_e -> 0 (beam seas)
    Gk = kappa * f * _pitch_shape(x)  # G / k_e; G -> 0 as k_e -> 0
    eta = 1.0 / ((1.0 - 2.0 * k * T * alpha**2) + 1j * (A**2 / (k * Beq * alpha**2)))

    heave = eta * F
    # slope d zeta/dx = Re{-i k cos(beta) a e^{i theta}}; pitch = -(eta G / k_e) * slope.
    pitch = eta * Gk * (1j * k * cb)

    # Roll (facts file): C44 = rho g V GM, M44 = C44 / w4^2, B44 = 2 zeta w4 M44,
    # excitation per unit amplitude sin(beta) sqrt(rho g^2 B44 / omega_e), in phase with the slope
    # d zeta/dy = Re{-i k sin(beta) a e^{i theta}} (positive slope to port raises port = + roll).
    w4 = hull.roll_omega
    C44 = RHO * G * hull.displacement_volume * hull.gm
    M44 = C44 / w4**2
    B44 = 2.0 * hull.roll_damping * w4 * M44
    excitation = np.sqrt(RHO * G**2 * B44 / omega_e)
    B44_response = B44 if roll_damping is None else 2.0 * float(roll_damping) * w4 * M44
    roll = (-1j * sb) * excitation / (C44 - M44 * omega_e**2 + 1j * omega_e * B44_response)

    # Horizontal particle displacement along the propagation direction: Re{-i a e^{i theta}}.
    horiz = -1j * kappa * _sinc_half(x)
    surge = horiz * cb
    sway = horiz * sb
    # Lateral displacement at x: Re{-i sin(beta) a e^{i(theta - k x cos beta)}}; its least-squares
    # slope over the length is Re{-k cos(beta) sin(beta) shape(x) a e^{i theta}}. Yaw (+ = bow to
    # port) equals that slope.
    yaw = -(k * cb) * sb * kappa * _pitch_shape(x) + 0j
    return {
        "omega_e": omega_e,
        "k": k,
        "surge": surge,
        "sway": sway,
        "heave": heave,
        "roll": roll,
        "pitch": pitch,
        "yaw": yaw,
    }


def equivalent_roll_damping(zeta_linear: float, quadratic: float, roll_rate_rms: float,
                            roll_omega: float) -> float:
    """The equivalent linear roll damping ratio of ``B1 phi' + B2 phi'|phi'|`` in a Gaussian sea.

    Stochastic linearisation (Roberts & Spanos, *Random Vibration and Statistical
    Linearization*): for a zero-mean Gaussian roll rate of RMS ``sigma``, the quadratic term
    is replaced by ``sqrt(8/pi) sigma B2``. With ``quadratic = B2 / M44`` [1/rad] and the
    roll rate RMS in rad/s this is ``zeta = zeta_linear + sqrt(8/pi) sigma quadratic /
    (2 omega_4)``.
    """
    return float(zeta_linear + math.sqrt(8.0 / math.pi) * roll_rate_rms * quadratic
                 / (2.0 * roll_omega))
