"""The AR predictor's guards against running away: a bounded forecast and level-shift location.

Pure functions on de-levelled values (the data minus the fit's level), used by
:class:`predictor.ar.ARPredictor` (its module docstring says when and why; the measurements are
in its measurement comment).

* :func:`bound_deviation`: the forecast nodes' deviation from the level, scaled down from the
  first node whose running largest deviation exceeds ``limit`` by ``(limit / running max)^2``:
  a forecast within the bound is returned unchanged (the same array), one that strays just
  beyond it is pulled back inside it, and one that diverges falls back toward the level (its
  deviation is at most ``limit^2 / running max``). Whole nodes are scaled, so the spline through
  them, its values and its analytic derivatives stay one curve.
* :func:`shift_start`: where a level shift began in a stretch of de-levelled samples (the least
  squares step against a known level of 0: the last ``j`` samples, ``j`` maximising
  ``C_j^2 / j`` with ``C_j`` their sum) and its size, the mean of those ``j`` samples; the
  fallback when no AR model is at hand.
* :func:`shift_start_residuals` (with :func:`step_responses`) / :func:`step_size_ar`: the same
  with the AR model (the generalised
  likelihood ratio of an additive step in the one-step residuals): where the step began and
  how big it is, and the size of a step whose start is known.
"""

from __future__ import annotations

import numpy as np


def bound_deviation(dev: np.ndarray, limit: float) -> tuple[np.ndarray, bool]:
    """``dev`` with every node from the first beyond ``limit`` scaled by ``(limit / m_i)^2``,
    ``m_i`` the largest ``|dev|`` up to node ``i``; and whether any node was scaled.

    Causal (node ``i`` depends on nodes ``0..i`` only), so a longer forecast does not change the
    earlier nodes. ``limit`` must be >= 0; a forecast within it is returned as is."""
    mag = np.abs(dev)
    if mag.max(initial=0.0) <= limit:  # the running max ends at the max (NaN: the rule below)
        return dev, False
    run = np.maximum.accumulate(mag)
    over = run > limit
    if not np.any(over):
        return dev, False
    scale = np.ones_like(dev)
    scale[over] = (limit / run[over]) ** 2
    return dev * scale, True


def shift_start(residual: np.ndarray, min_len: int) -> tuple[int, float]:
    """``(j, h)``: the level shift that best explains the de-levelled ``residual`` (oldest
    first) as a step from 0 to ``h`` over its last ``j`` samples, ``min_len <= j <= size``
    (``min_len`` is clipped to ``[1, size]``)."""
    n = residual.size
    lo = min(max(1, int(min_len)), n)
    tail_sums = np.cumsum(residual[::-1])  # C_j = sum of the last j samples, j = 1..n
    j = np.arange(1, n + 1)
    score = tail_sums[lo - 1 :] ** 2 / j[lo - 1 :]
    best = lo + int(np.argmax(score))
    return best, float(tail_sums[best - 1] / best)


def one_step_residuals(x: np.ndarray, coef: np.ndarray, k: int) -> np.ndarray:
    """One-step residuals ``x_t - sum a_i x_{t-i}`` of the last ``k`` values of ``x``.

    Row by row the same numbers whatever ``k`` (each row is its own sequential dot product;
    measured for every ``k`` up to 80), so the residuals of an earlier call on the same values
    can be reused bit for bit."""
    p, n = coef.size, x.size
    if not 1 <= k <= n - p:
        raise ValueError(f"one-step residuals of the last k={k} of {n} values need k in "
                         f"[1, {n - p}] with {p} coefficients")
    # rows [x_{t-1}, ..., x_{t-p}] for the last k values x_t (the reversed sliding windows of
    # x[:-1], built directly: sliding_window_view's checks cost more than the product)
    s = x.strides[0]
    lagged = np.lib.stride_tricks.as_strided(x[n - k - 1 :], (k, p), (s, -s), writeable=False)
    return x[-k:] - lagged @ coef


def step_responses(coef: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``(g, den)``: row ``s`` of ``g`` is the one-step residual of ``coef`` over ``k`` values
    caused by a unit step starting at value ``s``, ``den`` its squared norm (what
    :func:`shift_start_residuals` needs of the model; fixed between refits)."""
    p = coef.size
    s_cum = np.concatenate([[0.0], np.cumsum(coef)])  # s_cum[i] = a_1 + ... + a_i
    lag = np.arange(k)[None, :] - np.arange(k)[:, None]  # row: step start, column: time
    g = np.where(lag >= 0, 1.0 - s_cum[np.clip(lag, 0, p)], 0.0)
    return g, np.einsum("ij,ij->i", g, g)


def _last_start(k: int, min_len: int) -> int:
    """The latest step start that leaves at least ``min_len`` of ``k`` values after it."""
    return k - min(max(1, int(min_len)), k)


def shift_start_residuals(resid: np.ndarray, responses: tuple[np.ndarray, np.ndarray],
                          min_len: int) -> tuple[int, float]:
    """``(j, h)`` as :func:`shift_start`, located with the AR model from its one-step residuals
    ``resid`` of the last ``k`` values (:func:`one_step_residuals`; ``responses =
    step_responses(coef, k)``): the step over the last ``j`` values that most reduces them (the
    generalised likelihood ratio for an additive step; the model's prediction-error filter turns
    a step into a burst at its start, which places it more sharply than the means of the
    oscillating samples do, and its size needs no averaging over the oscillation).
    ``min_len <= j <= k``."""
    g, den = responses
    k = den.size
    num = g @ resid
    last = _last_start(k, min_len)
    score = num[: last + 1] ** 2 / den[: last + 1]
    start = int(np.argmax(score))
    return k - start, float(num[start] / den[start])


def step_size_ar(x: np.ndarray, step: np.ndarray, coef: np.ndarray, k: int) -> float:
    """The least-squares size of the known step ``step`` (the shape of a unit step on the grid
    of ``x``: 0 before, a fraction in a block it starts inside, 1 after) in ``x``, from the
    one-step residuals of ``coef`` over the last ``k`` values; NaN if the step leaves the
    residuals unchanged."""
    g = one_step_residuals(step, coef, k)
    den = float(np.dot(g, g))
    return float(np.dot(g, one_step_residuals(x, coef, k))) / den if den > 0 else float("nan")


#: Relative margin of :func:`no_step_beyond` for the rounding of both sides of its bound (the
#: rounding of the ``k``-term sums is below ``k x 1.2e-16`` relative: ample for any window).
GATE_MARGIN = 1e-6


def no_step_beyond(resid: np.ndarray, den: np.ndarray, min_len: int, limit: float) -> bool:
    """True if no step :func:`shift_start_residuals` can find in ``resid`` is larger than
    ``limit`` in size (then the test need not run): the size of the step from value ``s`` is
    ``h_s = g_s . r / |g_s|^2``, at most ``|r| / sqrt(den_s)`` by Cauchy-Schwarz, so
    ``|r|^2 < limit^2 min(den)`` (with :data:`GATE_MARGIN`) proves ``|h_s| <= limit`` for every
    start the test may choose. False when it cannot be proved (then run the test)."""
    rr = float(np.dot(resid, resid))  # inf or NaN: not proved
    # den >= 1 (a step's first residual is 1), so a limit whose square overflows exceeds
    # sqrt(rr / den) for every finite rr: inf on the right is then still a proof
    den_min = float(np.min(den[: _last_start(den.size, min_len) + 1]))
    return rr < limit * limit * den_min * (1.0 - GATE_MARGIN)
