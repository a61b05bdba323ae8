"""The paper's fitting engine, literally (``../shared/reference/sine-summation-paper.md``, III).

Start-up procedure, repeated once per added sine:

* Step I: FFT of the fit residual; power spectrum ``P = |FFT|^2 dt^2`` (eq. 7); the strongest
  non-DC bin gives the initial frequency, with amplitude ``sqrt(2)|FFT|/N`` (eq. 8) and phase
  ``atan2(Im, Re)`` (eq. 9) exactly as written. (As noted in ``ship-and-approach-facts.md``,
  eq. 8 is the RMS value of a sinusoid, not its amplitude, and eq. 9 is the phase of a cosine,
  not a sine; this mode keeps both and lets the optimiser correct them.) The initial offset is the
  mean of the window (Step I, last paragraph).
* Step II: down-sample by plain decimation (no anti-alias filter) to ``points_per_period`` (4)
  points per shortest period ``2 pi / w_max`` (eq. 10). With ``downsample="upfront"`` (default,
  the paper's text: "the set of highest n frequencies will be found according to their influence,
  and the highest frequency ... from that set will be taken as w_max") ``w_max`` is the highest of
  the ``n_sines`` strongest bins of the window's power spectrum, fixed for the whole start-up; with
  ``downsample="so_far"`` it is the highest of the frequencies chosen so far (re-evaluated each
  iteration; the first iterations then decimate heavily and alias the weaker, faster components).
* Step III: ``scipy.optimize.minimize(method="BFGS")`` of the RMSE (eq. 12) of the whole summation
  over all amplitudes, frequencies, phases and the offset, with scipy's finite-difference gradient.
* Step IV: the residual on the full-rate window feeds the next FFT; stop after ``n_sines`` or when
  the full-rate RMSE changes by less than the tolerance.

Real-time implementation: after the window shifts, Step III again, warm-started from the stored
parameters (phases advanced by the shift) with a drastically reduced iteration cap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize


@dataclass
class PaperSpectra:
    """Eq. (7)-(9) on the one-sided FFT of a series."""

    omega: np.ndarray  # bin frequencies [rad/s]
    power: np.ndarray  # eq. (7): |FFT|^2 dt^2
    amplitude: np.ndarray  # eq. (8): sqrt(2) |FFT| / N
    phase: np.ndarray  # eq. (9): atan2(Im, Re), in [-pi, pi]


def paper_spectra(x: np.ndarray, fs: float) -> PaperSpectra:
    """Power, amplitude and phase spectra of ``x`` exactly as eq. (7)-(9) write them."""
    n = x.size
    spec = np.fft.rfft(x)
    dt = 1.0 / fs
    return PaperSpectra(
        omega=2.0 * np.pi * np.fft.rfftfreq(n, dt),
        power=np.abs(spec) ** 2 * dt**2,
        amplitude=np.sqrt(2.0) * np.sqrt(spec.real**2 + spec.imag**2) / n,
        phase=np.arctan2(spec.imag, spec.real),
    )


GUESS_RULES = ("as_written", "corrected")


def paper_initial_guess(
    residual: np.ndarray, fs: float, guess: str = "as_written"
) -> tuple[float, float, float]:
    """(frequency [rad/s], amplitude, phase) of the most influential non-DC bin, eq. (7)-(9).

    ``guess="as_written"`` returns eq. (8) and (9) literally; ``"corrected"`` returns the sine
    amplitude ``2|FFT|/N`` (eq. 8 times ``sqrt 2``) and the sine phase (eq. 9 ``+ pi/2``).
    """
    spectra = paper_spectra(residual, fs)
    k = 1 + int(np.argmax(spectra.power[1:]))
    w, a, p = float(spectra.omega[k]), float(spectra.amplitude[k]), float(spectra.phase[k])
    if guess == "corrected":
        a, p = a * np.sqrt(2.0), p + np.pi / 2.0
    return w, a, p


def _unpack(p: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    return float(p[0]), p[1::3], p[2::3], p[3::3]


def _summation(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    z, a, w, ph = _unpack(p)
    return z + np.sin(np.multiply.outer(t, w) + ph) @ a


def _rmse_objective(p: np.ndarray, t: np.ndarray, y: np.ndarray) -> float:
    """Eq. (12): RMSE between the summation and the (down-sampled) data."""
    r = _summation(p, t) - y
    return float(np.sqrt(np.mean(r * r)))


def _downsample_stride(fs: float, w_max: float, points_per_period: int) -> int:
    """Eq. (10): keep ``points_per_period`` samples per shortest period ``2 pi / w_max``."""
    if not np.isfinite(w_max) or w_max <= 0.0:
        return 1
    t_min = 2.0 * np.pi / w_max
    return max(1, int(np.floor(fs * t_min / points_per_period)))


@dataclass
class PaperFit:
    params: np.ndarray  # [z, A1, w1, phi1, A2, ...]
    rmse: float  # full-rate RMSE on the window
    rmse_history: list[float]  # full-rate RMSE after 0, 1, 2, ... sines
    n_evaluations: int
    stride: int = 1  # down-sampling stride of the last optimisation (reused in real time)


def _bfgs(p0: np.ndarray, t: np.ndarray, y: np.ndarray, max_iter: int | None) -> tuple:
    options: dict = {}
    if max_iter is not None:
        options["maxiter"] = int(max_iter)
    res = minimize(_rmse_objective, p0, args=(t, y), method="BFGS", options=options)
    return res.x, int(res.nfev)


def upfront_w_max(y: np.ndarray, fs: float, n_sines: int) -> float:
    """Highest frequency among the ``n_sines`` strongest non-DC bins of eq. (7) (Step II)."""
    spectra = paper_spectra(y - np.mean(y), fs)
    power = spectra.power[1:]
    k = min(max(int(n_sines), 1), power.size)
    strongest = np.argsort(power, kind="stable")[-k:]
    return float(np.max(spectra.omega[1:][strongest]))


DOWNSAMPLE_RULES = ("upfront", "so_far")


def paper_startup(
    y: np.ndarray,
    fs: float,
    n_sines: int,
    rmse_tol: float,
    points_per_period: int,
    max_iter: int | None,
    downsample: str = "upfront",
    guess: str = "as_written",
) -> PaperFit:
    """Steps I-IV of the start-up procedure; ``rmse_tol`` is absolute (units of ``y``)."""
    if downsample not in DOWNSAMPLE_RULES:
        raise ValueError(f"downsample must be one of {DOWNSAMPLE_RULES}, got {downsample!r}")
    t = np.arange(y.size) / fs
    w_upfront = upfront_w_max(y, fs, n_sines)
    params = np.array([float(np.mean(y))])
    residual = y - params[0]
    rmse = float(np.sqrt(np.mean(residual**2)))
    history = [rmse]
    nfev = 0
    stride = 1
    for _ in range(n_sines):
        w0, a0, ph0 = paper_initial_guess(residual, fs, guess)
        p0 = np.concatenate([params, [a0, w0, ph0]])
        w_max = w_upfront if downsample == "upfront" else float(np.max(np.abs(p0[2::3])))
        stride = _downsample_stride(fs, w_max, points_per_period)
        p, n = _bfgs(p0, t[::stride], y[::stride], max_iter)
        nfev += n
        fit = _summation(p, t)
        residual = y - fit
        new_rmse = float(np.sqrt(np.mean(residual**2)))
        params = p
        history.append(new_rmse)
        converged = abs(rmse - new_rmse) < rmse_tol
        rmse = new_rmse
        if converged:
            break
    return PaperFit(
        params=params, rmse=rmse, rmse_history=history, n_evaluations=nfev, stride=stride
    )


def paper_realtime(
    y: np.ndarray,
    fs: float,
    params: np.ndarray,
    shift_s: float,
    stride: int,
    max_iter: int,
) -> PaperFit:
    """Real-time step: warm-started Step III on the shifted window with a reduced cap, on the
    window down-sampled with the start-up's stride."""
    p0 = np.asarray(params, dtype=np.float64).copy()
    p0[3::3] = p0[3::3] + p0[2::3] * shift_s  # same sinusoids, time origin moved by the shift
    t = np.arange(y.size) / fs
    p, nfev = _bfgs(p0, t[::stride], y[::stride], max_iter)
    residual = y - _summation(p, t)
    rmse = float(np.sqrt(np.mean(residual**2)))
    return PaperFit(params=p, rmse=rmse, rmse_history=[rmse], n_evaluations=nfev, stride=stride)
