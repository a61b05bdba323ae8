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
* :func:`shift_start_ar` (with :func:`step_responses`) / :func:`step_size_ar`: the same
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
    run = np.maximum.accumulate(np.abs(dev))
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


def _residuals(x: np.ndarray, coef: np.ndarray, k: int) -> np.ndarray:
    """One-step residuals ``x_t - sum a_i x_{t-i}`` of the last ``k`` values of ``x``."""
    lagged = np.lib.stride_tricks.sliding_window_view(x[:-1], coef.size)[-k:, ::-1]
    return x[-k:] - lagged @ coef


def step_responses(coef: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``(g, den)``: row ``s`` of ``g`` is the one-step residual of ``coef`` over ``k`` values
    caused by a unit step starting at value ``s``, ``den`` its squared norm (what
    :func:`shift_start_ar` needs of the model; fixed between refits)."""
    p = coef.size
    s_cum = np.concatenate([[0.0], np.cumsum(coef)])  # s_cum[i] = a_1 + ... + a_i
    lag = np.arange(k)[None, :] - np.arange(k)[:, None]  # row: step start, column: time
    g = np.where(lag >= 0, 1.0 - s_cum[np.clip(lag, 0, p)], 0.0)
    return g, np.einsum("ij,ij->i", g, g)


def shift_start_ar(x: np.ndarray, coef: np.ndarray, responses: tuple[np.ndarray, np.ndarray],
                   min_len: int) -> tuple[int, float]:
    """``(j, h)`` as :func:`shift_start`, located with the AR model: the step over the last
    ``j`` of the last ``k`` values of ``x`` (de-levelled, oldest first, at least
    ``coef.size + k`` values; ``responses = step_responses(coef, k)``) that most reduces the
    one-step residuals of ``coef`` (the generalised likelihood ratio for an additive step; the
    model's prediction-error filter turns a step into a burst at its start, which places it
    more sharply than the means of the oscillating samples do, and its size needs no averaging
    over the oscillation). ``min_len <= j <= k``."""
    g, den = responses
    k = den.size
    num = g @ _residuals(x, coef, k)
    last = k - min(max(1, int(min_len)), k)  # starts leaving at least min_len values after
    score = num[: last + 1] ** 2 / den[: last + 1]
    start = int(np.argmax(score))
    return k - start, float(num[start] / den[start])


def step_size_ar(x: np.ndarray, step: np.ndarray, coef: np.ndarray, k: int) -> float:
    """The least-squares size of the known step ``step`` (the shape of a unit step on the grid
    of ``x``: 0 before, a fraction in a block it starts inside, 1 after) in ``x``, from the
    one-step residuals of ``coef`` over the last ``k`` values; NaN if the step leaves the
    residuals unchanged."""
    g = _residuals(step, coef, k)
    den = float(np.dot(g, g))
    return float(np.dot(g, _residuals(x, coef, k))) / den if den > 0 else float("nan")
