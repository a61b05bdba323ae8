"""Per-lead shrinkage of any predictor toward the window mean, and its least-squares fit.

A forecast that is noisy at long leads loses to the window mean there (skill < 0: the sine
summation from about 5 s on wave data, ``predictor.benchmark``); blending it toward the mean with
a weight per lead bounds that loss. For a forecast ``f``, the window mean ``m`` and the truth
``y``, the weight minimising ``E[(m + w (f - m) - y)^2]`` is ``<f - m, y - m> / <f - m, f - m>``;
with the weight clipped to ``[0, 1]`` the blend is, in expectation over the data the weight was
fitted on, never worse than the mean (``w = 0``) nor than the base (``w = 1``).

* :class:`ShrunkPredictor` forecasts ``m + w(L) (f(L) - m)`` with ``w`` linear in the lead ``L``
  between given points;
* :func:`fit_shrinkage` fits the weights from the base predictor run in real-time mode along
  training series (offline: the weights come from records other than the one forecast, and
  transfer only as far as those records resemble it);
* ``ShrunkPredictor(..., online=True)`` learns the weights from the record's own past forecasts
  as it goes by (no training records): every fit or update is an origin whose forecast at the
  weight points is kept until the truth at each point has arrived; the matured pairs give the
  same least-squares estimate as :func:`fit_shrinkage`, averaged with the given weights (the
  prior) by evidence, ``w = (n w_ls + n0 w_prior) / (n + n0)``, clipped to ``[0, 1]``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from predictor._lib.rolling_origin import check_stepped_runs, rolling_origin, stepped_origins
from predictor.base import (
    NotFittedError,
    WrappedPredictor,
    check_derivatives,
    check_fs,
    check_lead_times,
    check_nonneg,
    check_positive,
    check_predictor,
    check_series,
)

__all__ = ["DEFAULT_WINDOW_S", "ShrunkPredictor", "decaying_prior", "fit_shrinkage",
           "preferred_window_s"]

#: Window given to a predictor without ``history_s`` (the environment's 50 s window, the seed
#: paper's, ``../shared/reference/sine-summation-paper.md``).
DEFAULT_WINDOW_S = 50.0


def decaying_prior(lead_times_s: Iterable[float], decay_s: float | None) -> tuple[float, ...]:
    """Prior weights ``exp(-L / decay_s)`` at the leads ``L`` for ``ShrunkPredictor(...,
    online=True)``: a forecast trusted at short leads and shrunk toward the mean at long ones
    until the record's own errors say otherwise (``None``: 1 at every lead, the unshrunk base).

    With a flat prior of 1 the first minutes of a record carry the base's long-lead errors in
    full (issue 24: the sine's online rows worse than the mean at 15-20 s); a decaying prior
    starts where a forecast's skill typically is."""
    leads = check_lead_times(np.asarray(tuple(lead_times_s), dtype=np.float64))
    if decay_s is None:
        return tuple(1.0 for _ in leads)
    d = check_positive("decay_s", decay_s)
    return tuple(float(math.exp(-x / d)) for x in leads)


def preferred_window_s(predictor: Any, default: float = DEFAULT_WINDOW_S) -> float:
    """The window a predictor asks for: ``history_s`` if it has one (not ``None``), else
    ``default`` (what the environment does)."""
    h = getattr(predictor, "history_s", None)
    return float(default) if h is None else float(h)


def _float_tuple(values: Any) -> Any:
    """``values`` as a tuple of floats if it converts, else unchanged (``fit`` then raises)."""
    try:
        return tuple(float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1))
    except (TypeError, ValueError):
        return values


class ShrunkPredictor(WrappedPredictor):
    """``base``'s forecast blended toward the window mean with a weight per lead.

    ``forecast(L) = m + w(L) (base(L) - m)``, ``m`` the mean of the current window (the window
    this predictor, and so its base, was given). ``w`` is linear in ``L`` between the points
    ``(lead_times_s[i], weights[i])``, constant beyond the last point and, before the first,
    equal to the first weight (so ``w(0) = weights[0]`` unless a point at 0 is given).

    Derivatives are the exact time derivatives of that blended trajectory: with ``g = base - m``,
    ``d/dL = w' g + w g'`` and ``d2/dL2 = 2 w' g' + w g''`` (``w'' = 0`` between the points;
    at a point, where ``w`` has a kink, ``w'`` is the slope of the segment to its right). They are
    not the blend of the base's derivatives: a lead-dependent weight changes the slope.

    Parameters
    ----------
    base : the predictor to shrink (cloned, unfitted, at ``fit``).
    lead_times_s : strictly increasing leads [s] >= 0 of the weights (stored as a tuple).
    weights : one finite weight per lead (stored as a tuple; 1 = the base, 0 = the mean); with
        ``online=True`` the prior the learned weights start from, in ``[0, 1]``.
    online : learn the weights from this record's own matured forecasts (module docstring).
        Each origin (``fit``, every ``update``) records the base's forecast at
        ``lead_times_s``; when the truth at ``origin + L`` has arrived (the nearest sample),
        ``(f - m)(y - m)`` and ``(f - m)^2`` join the sums of lead ``L`` (``m``: that origin's
        window mean); every forecast is scored, however long the updates.
    prior_origins : with ``online``, how many matured origins the prior ``weights`` are worth
        (20: 10 s of evidence at 0.5 s updates; *assumed*, large values trust the prior longer).
    online_memory_s : with ``online``, time constant [s] of exponential forgetting of the sums
        (``None``: no forgetting; a sea that changes is followed by a finite memory).

    ``history_s`` is the base's (the window the caller should give ``fit``). Fitted attributes:
    ``base_`` (the fitted clone), ``mean_`` (the window mean), ``fit_rmse_`` (the base's),
    ``fallback_`` (the base's, if it has one), ``cutoff_``; with ``online``: ``weights_`` (the
    weights in use since the last origin) and ``n_matured_`` (matured origins per lead, after
    forgetting).
    """

    def __init__(self, base: Any, lead_times_s: Iterable[float] = (0.0,),
                 weights: Iterable[float] = (1.0,), online: bool = False,
                 prior_origins: float = 20.0, online_memory_s: float | None = None) -> None:
        self.base = base
        self.lead_times_s = _float_tuple(lead_times_s)
        self.weights = _float_tuple(weights)
        self.online = online
        self.prior_origins = prior_origins
        self.online_memory_s = online_memory_s

    @property
    def history_s(self) -> float | None:
        """The base's preferred window [s] (``None`` if it has none)."""
        return getattr(self.base, "history_s", None)

    def _validate_params(self) -> None:
        check_predictor(self.base, "base")
        for name in ("lead_times_s", "weights"):
            v = getattr(self, name)
            if not isinstance(v, tuple) or not v:
                raise ValueError(f"{name} must be a non-empty sequence of numbers, got {v!r}")
            if not all(math.isfinite(x) for x in v):
                raise ValueError(f"{name} must be finite, got {v!r}")
        lt, w = self.lead_times_s, self.weights
        if len(lt) != len(w):
            raise ValueError(f"lead_times_s and weights must have the same length, got "
                             f"{len(lt)} and {len(w)}")
        if lt[0] < 0 or any(b <= a for a, b in zip(lt, lt[1:], strict=False)):
            raise ValueError(f"lead_times_s must be >= 0 and strictly increasing, got {lt!r}")
        if not isinstance(self.online, bool | np.bool_):
            raise ValueError(f"online must be True or False, got {self.online!r}")
        if not self.online:
            return
        if not all(0.0 <= x <= 1.0 for x in w):
            raise ValueError(f"weights must lie in [0, 1] with online=True (the prior of the "
                             f"learned weights), got {w!r}")
        check_nonneg("prior_origins", self.prior_origins)
        if self.online_memory_s is not None:
            check_positive("online_memory_s", self.online_memory_s)

    # ----------------------------------------------------------------------------- protocol
    def _fit(self, y: np.ndarray, fs: float) -> None:
        self._lt = np.asarray(self.lead_times_s, dtype=np.float64)
        self._w = np.asarray(self.weights, dtype=np.float64)
        self._slope = _slopes(self._lt, self._w)
        self._weights_at = None  # (leads, w, w') of the last predict_many
        if self.online:
            self._learner = _OnlineWeights(self._lt, self._w, fs, float(self.prior_origins),
                                           self.online_memory_s)
        super()._fit(y, fs)

    def update(self, y_new: Any) -> ShrunkPredictor:
        """Pass ``y_new`` to the base and append it to the window; online, first score the
        forecasts whose truth it brings."""
        if self.online and self.is_fitted:
            new = check_series(y_new, "y_new", 0)
            if new.size:
                self._learner.mature(new)
            y_new = new
        super().update(y_new)
        return self

    def _refresh(self, y: np.ndarray) -> None:
        self._last = None  # (leads, base forecast) of the last request since the last change
        self.mean_ = float(np.mean(y))
        super()._refresh(y)
        if self.online:
            self._w = self._learner.weights()
            self._slope = _slopes(self._lt, self._w)
            self._weights_at = None
            self.weights_ = tuple(float(x) for x in self._w)
            self.n_matured_ = tuple(float(x) for x in self._learner.n)
            self._learner.record(y, self.mean_, self.base_.predict(self._lt, 0) - self.mean_)

    # ----------------------------------------------------------------------------- forecasting
    def weight(self, lead_times_s: Any, derivative: int = 0) -> np.ndarray:
        """``w(L)`` (``derivative=0``) or its slope ``w'(L)`` (1; right-hand at the points) of the
        ``weights`` hyperparameter (with ``online``, the prior; the learned weights are
        ``weights_``)."""
        self._validate_params()
        lt = np.asarray(self.lead_times_s, dtype=np.float64)
        w = np.asarray(self.weights, dtype=np.float64)
        return _weight(lt, w, _slopes(lt, w),
                       np.asarray(lead_times_s, dtype=np.float64), derivative)

    def _base_values(self, lead_times_s: np.ndarray) -> np.ndarray:
        """The base's forecast at ``lead_times_s``; a derivative request right after a value
        request at the same leads (what the environment does) reuses it."""
        last = self._last
        if last is not None and np.array_equal(last[0], lead_times_s):
            return last[1]
        f = self.base_.predict(lead_times_s, 0)
        self._last = (lead_times_s.copy(), f)
        return f

    def _predict(self, lead_times_s: np.ndarray, derivative: int) -> np.ndarray:
        w = _weight(self._lt, self._w, self._slope, lead_times_s, 0)
        g = self._base_values(lead_times_s) - self.mean_
        if derivative == 0:
            return self.mean_ + w * g
        w1 = _weight(self._lt, self._w, self._slope, lead_times_s, 1)
        g1 = self.base_.predict(lead_times_s, 1)
        if derivative == 1:
            return w1 * g + w * g1
        return 2.0 * w1 * g1 + w * self.base_.predict(lead_times_s, 2)


    @classmethod
    def predict_many(cls, predictors: Sequence[Any], lead_times_s: Any,
                     derivatives: Sequence[int] = (0,)) -> np.ndarray:
        """Forecasts of several shrunk predictors at the same leads, for several derivative
        orders: ``out[d, i]`` is ``predictors[i].predict(lead_times_s, derivatives[d])``, shape
        ``(len(derivatives), len(predictors), *np.shape(lead_times_s))``.

        The bases' forecasts (every order up to the highest asked for) come from one call of
        their class's ``predict_many`` where they share a class that has one
        (:meth:`predictor.SineSummationPredictor.predict_many`: equal to their ``predict`` up
        to floating-point rounding), else from their ``predict``; the blend is
        :meth:`_predict`'s.
        """
        preds = list(predictors)
        lt = check_lead_times(lead_times_s)
        ds = check_derivatives(derivatives)
        q = lt.reshape(-1)
        out = np.empty((len(ds), len(preds), q.size))
        # plain shrunk predictors (a subclass with its own _predict is asked for its predict)
        plain = [i for i, p in enumerate(preds) if isinstance(p, ShrunkPredictor)
                 and type(p)._predict is ShrunkPredictor._predict]
        for i in (i for i in range(len(preds)) if i not in plain):
            for j, d in enumerate(ds):
                out[j, i] = preds[i].predict(q, d)
        for i in plain:
            if not preds[i].is_fitted:
                raise NotFittedError(f"predictor {i} ({type(preds[i]).__name__}) is not fitted "
                                     "yet; call fit(y, fs) before predict_many()")
        orders = tuple(range(max(ds) + 1))
        bases = [preds[i].base_ for i in plain]
        many = getattr(type(bases[0]), "predict_many", None) if bases else None
        if callable(many) and len({type(b) for b in bases}) == 1:
            g_all = np.asarray(many(bases, q, orders), dtype=np.float64)  # (orders, P, n)
        else:
            g_all = np.array([[b.predict(q, d) for b in bases] for d in orders])
        for k, i in enumerate(plain):
            p = preds[i]
            w, w1 = p._weights_on(q)
            g = g_all[0, k] - p.mean_
            for j, d in enumerate(ds):
                if d == 0:
                    out[j, i] = p.mean_ + w * g
                elif d == 1:
                    out[j, i] = w1 * g + w * g_all[1, k]
                else:
                    out[j, i] = 2.0 * w1 * g_all[1, k] + w * g_all[2, k]
        return out.reshape((len(ds), len(preds), *lt.shape))


    def _weights_on(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(w(q), w'(q))``, reused while the leads stay the same (the env asks every
        decision step at the same few lead grids)."""
        last = self._weights_at
        if last is not None and np.array_equal(last[0], q):
            return last[1], last[2]
        w = _weight(self._lt, self._w, self._slope, q, 0)
        w1 = _weight(self._lt, self._w, self._slope, q, 1)
        self._weights_at = (q.copy(), w, w1)
        return w, w1


class _OnlineWeights:
    """The sums behind online weights: pending forecasts at the weight points and, per lead,
    ``sum (f - m)(y - m)``, ``sum (f - m)^2`` and the number of matured origins."""

    def __init__(self, leads: np.ndarray, prior: np.ndarray, fs: float, prior_origins: float,
                 memory_s: float | None) -> None:
        self.offsets = np.rint(leads * fs).astype(np.int64)  # samples after the origin
        self.prior = prior.copy()
        self.prior_origins = prior_origins
        self.decay_per_sample = 0.0 if memory_s is None else 1.0 / (float(memory_s) * fs)
        self.num = np.zeros(leads.size)
        self.den = np.zeros(leads.size)
        self.n = np.zeros(leads.size)
        self.end = -1  # absolute index of the last sample seen
        #: pending origins, one row each: absolute index of the origin, window mean, ``f - m``
        #: at the leads, which leads are still to mature
        self.origin = np.empty(0, dtype=np.int64)
        self.mean = np.empty(0)
        self.g = np.empty((0, leads.size))
        self.todo = np.empty((0, leads.size), dtype=bool)

    def record(self, window: np.ndarray, mean: float, g: np.ndarray) -> None:
        """An origin at the end of ``window`` (its forecast ``g = f - m`` at the leads); a lead
        that rounds to no sample is scored at once on the window's last sample."""
        if self.end < 0:
            self.end = window.size - 1
        g = np.asarray(g, dtype=np.float64)
        now = self.offsets == 0
        if np.any(now):
            self._add(now[None, :], g[None, :], float(window[-1]) - mean)
        if not np.all(now):
            self.origin = np.append(self.origin, self.end)
            self.mean = np.append(self.mean, mean)
            self.g = np.vstack([self.g, g])
            self.todo = np.vstack([self.todo, ~now])

    def _add(self, ready: np.ndarray, g: np.ndarray, dev: Any) -> None:
        """Add the matured pairs ``ready`` (a ``(origins, leads)`` mask) of the forecasts ``g``
        and the truth's deviations ``dev`` from their window means (broadcast to ``g``)."""
        self.num += np.sum(np.where(ready, g * dev, 0.0), axis=0)
        self.den += np.sum(np.where(ready, g * g, 0.0), axis=0)
        self.n += np.sum(ready, axis=0)

    def mature(self, new: np.ndarray) -> None:
        """Score the pending forecasts whose truth the samples ``new`` bring (a pending target
        lies after the last sample seen, so its truth is always in ``new``); forget by the
        time they span."""
        before = self.end
        self.end += new.size
        if self.decay_per_sample:
            f = math.exp(-self.decay_per_sample * new.size)
            self.num *= f
            self.den *= f
            self.n *= f
        if not self.origin.size:
            return
        target = self.origin[:, None] + self.offsets[None, :]
        ready = self.todo & (target <= self.end)
        if np.any(ready):
            truth = new[np.where(ready, target - before - 1, 0)]
            self._add(ready, self.g, truth - self.mean[:, None])
            self.todo = self.todo & ~ready
            live = np.any(self.todo, axis=1)
            self.origin, self.mean = self.origin[live], self.mean[live]
            self.g, self.todo = self.g[live], self.todo[live]

    def weights(self) -> np.ndarray:
        """``(n w_ls + n0 w_prior) / (n + n0)`` per lead, clipped to ``[0, 1]`` (the prior
        where nothing has matured or the base never left the mean)."""
        n, n0 = self.n, self.prior_origins
        ls = np.divide(self.num, self.den, out=self.prior.copy(), where=self.den > 0)
        total = n + n0
        w = np.divide(n * ls + n0 * self.prior, total, out=self.prior.copy(), where=total > 0)
        return np.clip(w, 0.0, 1.0)


def _slopes(lt: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The slope of each segment of the weights ``w`` at the points ``lt``."""
    return np.diff(w) / np.diff(lt) if lt.size > 1 else np.empty(0)


def _weight(lt: np.ndarray, w: np.ndarray, slope: np.ndarray, x: np.ndarray,
            derivative: int) -> np.ndarray:
    if derivative == 0:
        return np.interp(x, lt, w)
    if lt.size < 2:
        return np.zeros(x.shape)
    i = np.searchsorted(lt, x, side="right") - 1  # segment to the right of a point
    inside = (i >= 0) & (i < lt.size - 1)
    return np.where(inside, slope[np.clip(i, 0, slope.size - 1)], 0.0)


# ------------------------------------------------------------------------------------ fitting
def fit_shrinkage(
    base: Any,
    series: Sequence[Any],
    fs: float | Sequence[float],
    lead_times_s: Iterable[float],
    *,
    window_s: float | None = None,
    step_s: float = 0.5,
    max_duration_s: float | None = None,
    seed: int = 0,
    progress: bool = False,
    details: bool = False,
) -> tuple[float, ...] | dict[str, Any]:
    """Least-squares shrinkage weights of ``base`` at ``lead_times_s``, clipped to ``[0, 1]``.

    ``base`` runs in real-time mode along each 1-D series (one sample rate ``fs`` for all, or one
    per series): fitted once on a window of ``window_s`` seconds (default: the base's
    ``history_s``, else :data:`DEFAULT_WINDOW_S`), then ``update``-d every ``step_s`` seconds
    (the environment's 0.5 s) with the new samples, forecasting at every origin. With ``f`` the
    forecast, ``m`` the mean of the base's window and ``y`` the truth at each origin and lead,
    ``w = sum (f - m)(y - m) / sum (f - m)^2`` over every origin of every series (0 where the
    base never leaves the mean). Give it training series only.

    ``max_duration_s`` limits each series' run to that many seconds of origins, starting at an
    offset drawn from ``numpy.random.default_rng(seed)`` (the only random choice; with
    ``max_duration_s=None`` every admissible origin is used and ``seed`` changes nothing).
    ``progress`` shows a tqdm bar over the series (tqdm imported only then). Returns the weights as
    a tuple of floats, or with ``details=True`` a dict with ``weights``, the unclipped
    ``raw_weights``, ``n_origins`` and ``lead_times_s``.
    """
    leads = _float_tuple(lead_times_s)
    if not isinstance(leads, tuple) or not leads or not all(math.isfinite(x) and x >= 0
                                                             for x in leads):
        raise ValueError(f"lead_times_s must be finite numbers >= 0, got {lead_times_s!r}")
    lt = np.asarray(leads)
    items, rates, _, win_s, step_s = check_stepped_runs(
        "fit_shrinkage", series, fs, preferred_window_s(base) if window_s is None else window_s,
        step_s)
    rng = np.random.default_rng(seed)
    num = np.zeros(lt.size)
    den = np.zeros(lt.size)
    n_org = 0
    loop: Iterable[int] = range(len(items))
    if progress:
        from tqdm.auto import tqdm

        loop = tqdm(loop, desc="fit_shrinkage", unit="series")
    for i in loop:
        f_s = check_fs(rates[i])
        y = check_series(items[i], f"series[{i}]", 2)
        org = stepped_origins(y.size, f_s, int(round(win_s * f_s)), float(lt.max()),
                              max(1, int(round(step_s * f_s))),
                              max_duration_s=max_duration_s, rng=rng, where=f"series[{i}]")
        r = rolling_origin(base, y, f_s, win_s, lt, origins=org, mode="update")
        g = r.predictions - r.window_mean[:, None]
        num += np.sum(g * (r.truth - r.window_mean[:, None]), axis=0)
        den += np.sum(g * g, axis=0)
        n_org += int(org.size)
    raw = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    weights = tuple(float(x) for x in np.clip(raw, 0.0, 1.0))
    if not details:
        return weights
    return {"weights": weights, "raw_weights": tuple(float(x) for x in raw),
            "n_origins": n_org, "lead_times_s": leads}
