"""The fast fitting engine: the paper's greedy sine summation, engineered for speed and safety.

Same model (eq. 13) and the same greedy structure as the paper (one sine per iteration, the next
frequency taken from the FFT of the residual, stop at ``n_sines`` or when the RMSE stops
improving), but:

* the series is normalised (zero mean, unit standard deviation), time is centred on the window,
  and the window is block-mean decimated to about ``fit_rate_hz`` (the block mean's gain on each
  sinusoid, a Dirichlet kernel, is known and undone exactly), so the numbers are well scaled and
  the matrices small;
* the new frequency is the strongest *local maximum* of the zero-padded FFT of the residual,
  refined by parabolic interpolation of the log magnitude; the initial amplitude is the corrected
  ``2|X|/N`` (``corrected_initial_guess`` gives the corrected sine phase ``angle(X) + pi/2``),
  replacing eq. (8)-(9) as written;
* the model is written ``z + sum a_j sin(w_j t) + b_j cos(w_j t)``, linear in ``z, a, b``: for given
  frequencies all of those come from one (slightly ridged) linear least-squares solve, so every
  amplitude, phase and the offset are re-optimised exactly at every step, and only frequencies
  are iterated, by Levenberg-Marquardt on the variable-projection residual with Kaufman's analytic
  Jacobian (Golub & Pereyra 2003, "Separable nonlinear least squares"). Each greedy step refines
  the new frequency (cheap: two new basis columns per trial); a joint refinement of all
  frequencies follows once the greedy loop ends;
* guards against the failure modes of greedy sine fits: a candidate is rejected (and its
  neighbourhood excluded from later picks) when the refit puts two frequencies closer than
  ``min_separation`` Rayleigh resolutions ``2 pi / T``, moves a frequency outside
  ``[w_lo, w_hi]`` (at least ``min_cycles`` periods in the window, below Nyquist), or produces an
  amplitude larger than ``max_amplitude_ratio`` times the window's largest deviation from its mean
  (the signature of two nearly equal frequencies with huge cancelling amplitudes);
* a sine whose addition improves the RMSE by less than the tolerance is not kept;
* the least-squares fit weights samples by ``exp((t - t_end) / recency_s)`` (default 20 s): a
  forecast depends most on the end of the window (measured on SCONE-like records: skill at 1-10 s
  leads up by 0.05-0.2 over uniform weights); ``recency_s=None`` restores the paper's uniform
  RMSE of eq. (12). ``fit_rmse_`` is always the unweighted full-rate RMS residual.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.fft
from scipy.linalg.lapack import dposv

#: Levenberg-Marquardt stops when the relative decrease of the squared residual is below FTOL or
#: every frequency step is below XTOL Rayleigh resolutions (far below the estimation error).
FTOL = 1e-7
XTOL = 1e-4
#: The greedy start-up gives up after this many rejected candidates.
MAX_REJECTIONS = 8
#: Half-widths (Rayleigh resolutions) of the candidate-search exclusions around accepted sines and
#: around rejected candidates.
EXCLUDE_ACCEPTED = 0.25
EXCLUDE_REJECTED = 0.5


@dataclass
class FastFit:
    """Result of the fast engine, in the units of the data and the window-start time frame."""

    offset: float
    amplitudes: np.ndarray
    frequencies: np.ndarray
    phases: np.ndarray
    rmse: float
    rmse_history: list[float] = field(default_factory=list)
    rejected: list[str] = field(default_factory=list)
    n_iterations: int = 0
    stop_reason: str = ""


@dataclass
class FastSettings:
    """Hyperparameters of the fast engine (see :class:`SineSummationPredictor`)."""

    rmse_tol: float = 1e-3  # relative to the window's std
    min_cycles: float = 1.0
    max_frequency_hz: float | None = None
    min_separation: float = 0.05  # Rayleigh resolutions
    max_amplitude_ratio: float = 2.0
    ridge: float = 1e-8
    zero_pad: int = 4
    max_iter: int = 1  # LM iterations on each new frequency
    final_iter: int = 2  # joint LM iterations after the greedy loop
    fit_rate_hz: float | None = 2.0
    polish: bool = False
    recency_s: float | None = 20.0  # weight exp((t - t_end) / recency_s) on the fitted data


def corrected_initial_guess(x: np.ndarray, fs: float, omega: float) -> tuple[float, float]:
    """Amplitude and sine phase of ``x`` at ``omega`` [rad/s] from its DTFT, ``2|X|/N`` and
    ``angle(X) + pi/2`` (phase relative to the first sample), i.e. eq. (8)-(9) corrected."""
    n = x.size
    t = np.arange(n) / fs
    spec = np.sum(x * np.exp(-1j * omega * t))
    return float(2.0 * np.abs(spec) / n), float(np.angle(spec) + np.pi / 2.0)


def decimation_factor(fs: float, fit_rate_hz: float | None) -> int:
    """Block length of the block-mean decimation to about ``fit_rate_hz`` (1 = none)."""
    if fit_rate_hz is None or fit_rate_hz >= fs:
        return 1
    return max(1, int(np.floor(fs / fit_rate_hz)))


def block_gain(w: np.ndarray, block: int, fs: float) -> np.ndarray:
    """Amplitude gain of a ``block``-sample mean on a sinusoid of frequency ``w`` [rad/s].

    The mean of ``sin(w t_n + p)`` over ``block`` consecutive samples is ``g(w)`` times the
    sinusoid at the block's centre, ``g = sin(block w / 2 fs) / (block sin(w / 2 fs))``
    (the Dirichlet kernel): block means have the same frequencies and phases, with amplitudes
    scaled by ``g``, which the engine undoes.
    """
    w = np.asarray(w, dtype=np.float64)
    if block == 1:
        return np.ones_like(w)
    x = w / (2.0 * fs)
    return np.sin(block * x) / (block * np.sin(x))


def _spd_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``a x = b`` for symmetric positive definite ``a`` (LAPACK posv; least squares if
    the Cholesky factorisation fails)."""
    _, x, info = dposv(a, b)
    if info != 0:
        return np.linalg.lstsq(a, b, rcond=None)[0]
    return x


class _Data:
    """One view of the normalised window: values and centred, uniformly spaced sample times.

    The basis is stored transposed, one row per function (contiguous rows are cheaper to fill),
    interleaved: ``[1, sin(w_1 tau), cos(w_1 tau), sin(w_2 tau), ...]``, so the coefficient vector
    is ``[z, a_1, b_1, a_2, b_2, ...]``.
    """

    def __init__(self, y: np.ndarray, tau: np.ndarray, ridge: float,
                 sqrt_weights: np.ndarray | None = None) -> None:
        self.sw = sqrt_weights
        self.y = y if sqrt_weights is None else y * sqrt_weights
        self.tau = tau
        self.n = y.size
        self.step = float(tau[1] - tau[0]) if y.size > 1 else 1.0
        total = self.n if sqrt_weights is None else float(sqrt_weights @ sqrt_weights)
        self.wsum = float(total)  # sum of the weights: mean square = cost / wsum
        self.sw_mean = 1.0 if sqrt_weights is None else float(np.mean(sqrt_weights))
        self.ridge = ridge * total + 1e-300

    def sincos(self, w: np.ndarray) -> np.ndarray:
        """``(2k, n)`` array of interleaved rows ``sin(w tau), cos(w tau)``, by the recurrence
        ``e^{i w (tau + step)} = e^{i w tau} e^{i w step}`` (half the cost of sin + cos)."""
        k = w.size
        e = np.empty((k, self.n), dtype=np.complex128)
        e[:, 0] = np.exp(1j * w * self.tau[0])
        if self.n > 1:
            e[:, 1:] = np.exp(1j * w * self.step)[:, None]
        np.cumprod(e, axis=1, out=e)
        out = np.empty((2 * k, self.n))
        out[0::2] = e.imag
        out[1::2] = e.real
        return out

    def basis(self, w: np.ndarray) -> np.ndarray:
        phi = np.empty((1 + 2 * w.size, self.n))
        phi[0] = 1.0
        if w.size:
            phi[1:] = self.sincos(w)
        if self.sw is not None:
            phi *= self.sw
        return phi

    def lsq(self, phi: np.ndarray):
        """Ridged least-squares coefficients and residual for the (transposed) basis ``phi``."""
        gram = phi @ phi.T
        gram.flat[:: gram.shape[0] + 1] += self.ridge
        rhs = phi @ self.y
        c = _spd_solve(gram, rhs)
        r = self.y - c @ phi
        return gram, rhs, c, r


@dataclass(frozen=True)
class _Geometry:
    """Everything about a window that depends only on its length, rate and the settings."""

    t_c: float
    tau: np.ndarray
    block: int
    s0: int
    tau_dec: np.ndarray
    rayleigh: float
    w_lo: float
    w_hi: float
    nfft: int
    dw: float
    band: np.ndarray


@lru_cache(maxsize=32)
def _geometry_cached(n: int, fs: float, fit_rate_hz: float | None, min_cycles: float,
                     max_frequency_hz: float | None, zero_pad: int) -> _Geometry:
    t_c = (n - 1) / (2.0 * fs)
    tau = np.arange(n) / fs - t_c
    block = decimation_factor(fs, fit_rate_hz)
    n_blocks = n // block
    if block > 1 and n_blocks >= 8:
        s0 = n - n_blocks * block  # blocks end exactly at the window's last sample
        tau_dec = tau[s0:].reshape(n_blocks, block).mean(axis=1)
    else:
        block, s0, tau_dec = 1, 0, tau
    rayleigh = 2.0 * np.pi / (n / fs)
    w_lo = max(min_cycles * rayleigh, 1e-9)
    nyq = np.pi * fs / block
    w_hi = nyq if max_frequency_hz is None else 2 * np.pi * max_frequency_hz
    w_hi = min(w_hi, 0.98 * nyq)
    nfft = scipy.fft.next_fast_len(zero_pad * tau_dec.size, real=True)
    dw = 2.0 * np.pi * (fs / block) / nfft
    omega = np.arange(nfft // 2 + 1) * dw
    band = (omega >= w_lo) & (omega <= w_hi)
    band[0] = band[-1] = False
    for a in (tau, tau_dec, band):
        a.flags.writeable = False
    return _Geometry(t_c, tau, block, s0, tau_dec, rayleigh, w_lo, w_hi, nfft, dw, band)


def _geometry(n: int, fs: float, s: FastSettings) -> _Geometry:
    return _geometry_cached(n, float(fs), s.fit_rate_hz, float(s.min_cycles), s.max_frequency_hz,
                            int(s.zero_pad))


class _Workspace:
    """Normalised window (full rate and block-mean decimated), bounds and the refinements."""

    def __init__(self, y: np.ndarray, fs: float, settings: FastSettings) -> None:
        g = _geometry(y.size, fs, settings)
        self.n = y.size
        self.fs = fs
        self.settings = settings
        self.mu = float(np.mean(y))
        self.sd = float(np.std(y))
        yn = (y - self.mu) / self.sd
        self.t_c = g.t_c
        self.full = _Data(yn, g.tau, settings.ridge)
        self.block = g.block
        sw = None
        if settings.recency_s is not None:
            sw = np.exp((g.tau_dec - g.tau_dec[-1]) / (2.0 * settings.recency_s))
        if g.block > 1:
            yd = yn[g.s0 :].reshape(-1, g.block).mean(axis=1)
            self.dec = _Data(yd, g.tau_dec, settings.ridge, sw)
        elif sw is not None:
            self.dec = _Data(yn, g.tau, settings.ridge, sw)
        else:
            self.dec = self.full
        self.rayleigh = g.rayleigh
        self.w_lo, self.w_hi = g.w_lo, g.w_hi
        self.amp_limit = settings.max_amplitude_ratio * float(np.max(np.abs(yn)))
        self._nfft, self._dw, self._band = g.nfft, g.dw, g.band

    # ------------------------------------------------------------------ joint refinement
    def refine(self, data: _Data, w: np.ndarray, max_iter: int):
        """Levenberg-Marquardt on all frequencies (variable projection, Kaufman Jacobian).

        Returns ``(w, c, r, cost, n_iterations)``.
        """
        w = np.asarray(w, dtype=np.float64).copy()
        phi = data.basis(w)
        gram, _, c, r = data.lsq(phi)
        cost = float(r @ r)
        k = w.size
        lam = 1e-3
        n_it = 0
        for _ in range(max_iter if k else 0):
            n_it += 1
            d = data.tau * (phi[2::2] * c[1::2, None] - phi[1::2] * c[2::2, None])
            bmat = phi @ d.T
            grad = d @ r
            # hess = D_perp D_perp^T with D_perp = D - B^T G^-1 phi, without forming D_perp
            hess = d @ d.T - bmat.T @ _spd_solve(gram, bmat)
            diag = np.diag(hess) + 1e-12
            accepted = False
            for _ in range(5):
                step = np.linalg.solve(hess + np.diag(lam * diag), grad)
                if step @ grad <= FTOL * cost or np.max(np.abs(step)) < XTOL * self.rayleigh:
                    break  # converged: no decrease worth a trial
                w_try = w + step
                phi_t = data.basis(w_try)
                gram_t, _, c_t, r_t = data.lsq(phi_t)
                cost_t = float(r_t @ r_t)
                if cost_t < cost:
                    accepted = True
                    lam = max(lam * 0.1, 1e-9)
                    break
                lam *= 10.0
            if not accepted:
                break
            gain = cost - cost_t
            w, phi, gram, c, r, cost = w_try, phi_t, gram_t, c_t, r_t, cost_t
            if gain <= FTOL * cost or np.max(np.abs(step)) < XTOL * self.rayleigh:
                break
        return w, c, r, cost, n_it

    # ------------------------------------------------------------------ greedy step
    def add_sine(self, data: _Data, w_old: np.ndarray, phi_old: np.ndarray, gram_old: np.ndarray,
                 rhs_old: np.ndarray, w0: float, max_iter: int):
        """Refine a new frequency ``w0`` next to fixed ``w_old`` (all coefficients re-solved).

        Returns ``(w, phi, gram, rhs, c, r, cost)`` for the enlarged set.
        """
        m = phi_old.shape[0]
        pty = rhs_old
        gram = np.empty((m + 2, m + 2))
        gram[:m, :m] = gram_old
        rhs = np.empty(m + 2)
        rhs[:m] = pty

        def evaluate(wn: float):
            q = np.empty((2, data.n))
            arg = data.tau * wn
            np.sin(arg, out=q[0])
            np.cos(arg, out=q[1])
            if data.sw is not None:
                q *= data.sw
            g = gram.copy()
            cross = phi_old @ q.T
            g[:m, m:] = cross
            g[m:, :m] = cross.T
            qq = q @ q.T
            qq.flat[::3] += data.ridge
            g[m:, m:] = qq
            b = rhs.copy()
            b[m:] = q @ data.y
            c = _spd_solve(g, b)
            r = data.y - c[:m] @ phi_old - c[m:] @ q
            return q, g, b, c, r

        wn = float(w0)
        q, g, b, c, r = evaluate(wn)
        cost = float(r @ r)
        lam = 0.0  # plain Gauss-Newton first; damped only after a failed trial
        for _ in range(max_iter):
            a, bc = c[m], c[m + 1]
            d = data.tau * (q[1] * a - q[0] * bc)
            x = _spd_solve(g, np.concatenate([phi_old @ d, q @ d]))
            d_perp = d - x[:m] @ phi_old - x[m:] @ q
            grad = float(d @ r)
            hess = float(d_perp @ d_perp) + 1e-12
            accepted = False
            for _ in range(4):
                step = grad / (hess * (1.0 + lam))
                if step * grad <= FTOL * cost or abs(step) < XTOL * self.rayleigh:
                    break
                trial = evaluate(wn + step)
                cost_t = float(trial[4] @ trial[4])
                if cost_t < cost:
                    accepted = True
                    lam *= 0.1
                    break
                lam = max(lam * 10.0, 1e-2)
            if not accepted:
                break
            gain = cost - cost_t
            wn += step
            q, g, b, c, r = trial
            cost = cost_t
            if gain <= FTOL * cost:
                break
        phi = np.concatenate([phi_old, q], axis=0)
        return np.append(w_old, wn), phi, g, b, c, r, cost

    # ------------------------------------------------------------------ checks
    def guard(self, w: np.ndarray, c: np.ndarray) -> str:
        """Reason the solution is inadmissible, or ``""``."""
        k = w.size
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(c))):
            return "non-finite parameters"
        if np.any(w < self.w_lo) or np.any(w > self.w_hi):
            return "frequency outside the admissible band"
        if k > 1:
            ws = np.sort(w)
            if np.min(np.diff(ws)) < self.settings.min_separation * self.rayleigh:
                return "two frequencies closer than the minimum separation"
        amp = np.hypot(c[1::2], c[2::2]) / block_gain(w, self.block, self.fs)
        if k and np.max(amp) > self.amp_limit:
            return "amplitude blow-up (cancelling near-duplicate sines)"
        return ""

    def guard_new(self, w_old: np.ndarray, wn: float, c: np.ndarray, cost: float) -> str:
        """:meth:`guard` for a greedy step, where only the new frequency ``wn`` moved."""
        if not (np.isfinite(wn) and np.isfinite(cost)):
            return "non-finite parameters"
        if wn < self.w_lo or wn > self.w_hi:
            return "frequency outside the admissible band"
        if w_old.size and np.min(np.abs(w_old - wn)) < self.settings.min_separation * self.rayleigh:
            return "two frequencies closer than the minimum separation"
        w = np.append(w_old, wn)
        amp = np.hypot(c[1::2], c[2::2]) / block_gain(w, self.block, self.fs)
        if np.max(amp) > self.amp_limit:
            return "amplitude blow-up (cancelling near-duplicate sines)"
        return ""

    def merge_candidate(self, w: np.ndarray, c: np.ndarray, why: str) -> int | None:
        """Index of the sine to drop to repair a warm-started solution, or ``None``.

        Two frequencies too close: drop the weaker of the closest pair (a merge); a frequency
        outside the band: drop it. Anything else is not repairable by dropping one sine.
        """
        amp = np.hypot(c[1::2], c[2::2])
        if why.startswith("two frequencies"):
            order = np.argsort(w)
            i = int(np.argmin(np.diff(w[order])))
            pair = order[i : i + 2]
            return int(pair[np.argmin(amp[pair])])
        if why.startswith("frequency outside"):
            return int(np.flatnonzero((w < self.w_lo) | (w > self.w_hi))[0])
        return None

    def candidate(
        self, r: np.ndarray, exclude: list[tuple[float, float]]
    ) -> tuple[float, float] | None:
        """Refined frequency of the strongest admissible local maximum of |FFT(r)| and the
        amplitude ``2|X|/N`` there (the corrected eq. 8), or ``None``."""
        n = r.size
        spec = np.fft.rfft(r, self._nfft)
        mag = spec.real * spec.real + spec.imag * spec.imag  # |X|^2: same peaks, no sqrt
        dw = self._dw
        ok = self._band.copy()
        mid = mag[1:-1]
        ok[1:-1] &= (mid >= mag[:-2]) & (mid >= mag[2:])
        for centre, half in exclude:
            lo = max(int(np.floor((centre - half) / dw)) + 1, 0)
            hi = int(np.ceil((centre + half) / dw))
            if hi > lo:
                ok[lo:hi] = False
        if not np.any(ok):
            return None
        k = int(np.argmax(np.where(ok, mag, -1.0)))
        lm = 0.5 * np.log(mag[k - 1 : k + 2] + 1e-300)  # log |X|
        den = lm[0] - 2.0 * lm[1] + lm[2]
        delta = 0.5 * (lm[0] - lm[2]) / den if den < 0 else 0.0
        amp = 2.0 * float(np.sqrt(mag[k])) / n
        return float((k + float(np.clip(delta, -0.5, 0.5))) * dw), amp

    # ------------------------------------------------------------------ output
    def finish(self, w, c, history, rejected, n_it, reason) -> FastFit:
        """Undo the block gain (optionally polish on the full-rate window) and package."""
        k = w.size
        g = block_gain(w, self.block, self.fs)
        if self.settings.polish and self.block > 1 and k:
            w_p, c_p, _, _, it = self.refine(self.full, w, 2)
            if not self.guard(w_p, c_p * np.concatenate([[1.0], np.repeat(g, 2)])):
                w, c = w_p, c_p
                n_it += it
                g = np.ones(k)
        a = c[1::2] / g
        b = c[2::2] / g
        offset = float(c[0])
        fitted = offset
        if k:
            sc = self.full.sincos(w)
            fitted = offset + a @ sc[0::2] + b @ sc[1::2]
        resid = self.full.y - fitted
        rmse = self.sd * float(np.sqrt(np.mean(resid * resid)))
        amp = np.hypot(a, b) * self.sd
        phase_c = np.arctan2(b, a)
        phase = (phase_c - w * self.t_c + np.pi) % (2.0 * np.pi) - np.pi
        return FastFit(
            offset=self.mu + self.sd * offset,
            amplitudes=amp,
            frequencies=w.copy(),
            phases=phase,
            rmse=rmse,
            rmse_history=[self.sd * h for h in history],
            rejected=rejected,
            n_iterations=n_it,
            stop_reason=reason,
        )


def _flat(y: np.ndarray, reason: str) -> FastFit:
    e = np.empty(0)
    sd = float(np.std(y))
    return FastFit(float(np.mean(y)), e, e.copy(), e.copy(), sd, [sd], [], 0, reason)


def is_constant(y: np.ndarray) -> bool:
    """True if ``y`` has no variation worth fitting (relative to its magnitude)."""
    sd = float(np.std(y))
    return sd <= 1e-12 * max(1.0, float(np.max(np.abs(y))))


def _greedy(ws: _Workspace, data: _Data, w: np.ndarray, n_sines: int):
    """Add sines one at a time (from the residual's FFT) to the set ``w`` until ``n_sines``.

    Returns ``(w, c, cost, history, rejected, stop_reason)``.
    """
    settings = ws.settings
    phi = data.basis(w)
    gram, rhs, c, r = data.lsq(phi)
    cost = float(r @ r)
    history = [float(np.sqrt(cost / data.wsum))]
    rejected: list[str] = []
    exclude: list[tuple[float, float]] = []
    # Search exclusions: around accepted sines (leakage, not new components) and around rejected
    # candidates, at least a fraction of the Rayleigh resolution whatever min_separation is.
    keep_out = max(settings.min_separation, EXCLUDE_ACCEPTED) * ws.rayleigh
    reject_out = max(settings.min_separation, EXCLUDE_REJECTED) * ws.rayleigh
    reason = f"reached n_sines={n_sines}"
    for _ in range(n_sines - w.size + MAX_REJECTIONS):
        if w.size >= n_sines:
            break
        found = ws.candidate(r, exclude + [(wj, keep_out) for wj in w])
        if found is None:
            reason = "no admissible spectral peak left"
            break
        cand, amp0 = found
        amp0 /= data.sw_mean  # the FFT of the weighted residual sees A times the mean weight
        rmse_old = np.sqrt(cost / data.wsum)
        # A sine of amplitude A removes at most about A^2 / 2 of the residual's mean square.
        if rmse_old - np.sqrt(max(rmse_old**2 - 0.5 * amp0**2, 0.0)) < settings.rmse_tol:
            reason = "no spectral peak can improve the RMSE by rmse_tol"
            break
        step = ws.add_sine(data, w, phi, gram, rhs, cand, settings.max_iter)
        why = ws.guard_new(w, step[0][-1], step[4], step[6])
        if why and settings.max_iter > 0:
            # the refinement may have drifted; the unrefined FFT peak may still be admissible
            step = ws.add_sine(data, w, phi, gram, rhs, cand, 0)
            why = ws.guard_new(w, step[0][-1], step[4], step[6])
        if why:
            rejected.append(f"{cand:.5g} rad/s: {why}")
            exclude.append((cand, reject_out))
            continue
        cost_new = step[6]
        rmse_new = np.sqrt(cost_new / data.wsum)
        if rmse_old - rmse_new < settings.rmse_tol:
            reason = f"RMSE improved by less than rmse_tol={settings.rmse_tol:g} (relative)"
            break
        w, phi, gram, rhs, c, r, cost = step
        history.append(float(rmse_new))
    else:
        if w.size < n_sines:
            reason = f"{MAX_REJECTIONS} candidates rejected"
    return w, c, cost, history, rejected, reason


def fast_startup(y: np.ndarray, fs: float, n_sines: int, settings: FastSettings) -> FastFit:
    """Greedy start-up fit of up to ``n_sines`` sines, then a joint refinement."""
    if is_constant(y):
        return _flat(y, "constant window")
    ws = _Workspace(y, fs, settings)
    data = ws.dec
    w, c, cost, history, rejected, reason = _greedy(ws, data, np.empty(0), n_sines)
    n_it = 0
    if w.size and settings.final_iter:
        w_f, c_f, _, cost_f, n_it = ws.refine(data, w, settings.final_iter)
        if not ws.guard(w_f, c_f) and cost_f <= cost:
            w, c = w_f, c_f
            history[-1] = float(np.sqrt(cost_f / data.wsum))
    return ws.finish(w, c, history, rejected, n_it, reason)


def fast_realtime(
    y: np.ndarray,
    fs: float,
    frequencies: np.ndarray,
    settings: FastSettings,
    max_iter: int,
    n_sines: int,
) -> FastFit | None:
    """Warm-started refit of the given frequencies (real-time mode).

    ``max_iter`` joint Levenberg-Marquardt iterations from the previous frequencies; sines that
    drift into a near-duplicate pair or out of the band are merged/dropped, and the set is topped
    up greedily to ``n_sines`` from the residual. Returns ``None`` if the result is inadmissible
    (the caller then runs the full start-up).
    """
    if is_constant(y):
        return _flat(y, "constant window")
    ws = _Workspace(y, fs, settings)
    data = ws.dec
    w, c, r, cost, n_it = ws.refine(data, np.asarray(frequencies, dtype=np.float64), max_iter)
    notes: list[str] = []
    for _ in range(w.size + 1):
        why = ws.guard(w, c)
        if not why:
            break
        drop = ws.merge_candidate(w, c, why)
        if drop is None:
            return None
        notes.append(f"{w[drop]:.5g} rad/s dropped: {why}")
        w, c, r, cost, it = ws.refine(data, np.delete(w, drop), 1)
        n_it += it
    history = [float(np.sqrt(cost / data.wsum))]
    reason = "real-time update"
    if w.size < n_sines:
        w, c, cost, history, rejected, why = _greedy(ws, data, w, n_sines)
        notes += rejected
        reason = f"real-time update, topped up ({why})"
    return ws.finish(w, c, history, notes, n_it, reason)
