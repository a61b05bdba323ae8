"""Paired comparisons of two agents evaluated on the same episodes (common random numbers).

A benchmark that must *resolve* a difference between agents A and B flies both on the same seeds,
so each episode gives a pair ``(a_i, b_i)`` and the per-episode difference ``d_i = a_i - b_i``
removes the sea-state and seed variance the two share. Everything here works on such pairs.

* Design numbers. :func:`min_detectable_difference` is the two-sided minimum detectable
  difference of a paired mean, ``(z_{1-alpha/2} + z_{power}) * sd / sqrt(n)`` (normal
  approximation; ``2.8016 * sd / sqrt(n)`` at alpha 0.05, power 0.8), and
  :func:`n_for_difference` its inverse, the pairs needed to detect ``delta``.
* Means. :func:`cluster_bootstrap_mean` gives a mean with a percentile 95 % interval from a
  cluster bootstrap (clusters with replacement, each with all its units): use it when
  episodes share a cluster (a motion record, a sea state), whose
  episodes are not independent. :func:`paired_difference` returns the mean of ``a - b`` as a
  :class:`PairedDifference` (interval, per-pair SD, pairs, clusters, the design MDD and whether
  the interval excludes 0).
* Ratios "per 1,000 approaches". :func:`paired_ratio_difference` compares
  ``scale * sum(num) / sum(den)`` of two agents (a ratio estimator, e.g. unsafe landings per
  approach flown), resampling episodes once for both (paired); its ``sd`` is the delta-method
  (linearised) per-episode SD, so its MDD reads like a mean's. :func:`ratio_per` is one agent's
  ratio as an :class:`agents.stats.Estimate`.
* Strata. :func:`stratified_mean` and :func:`stratified_difference` post-stratify on a
  label known for every unit (e.g. what always landing would have given the approach) with
  population shares known from outside the sample.
* Binary events. :func:`mcnemar` counts the discordant pairs and gives the exact two-sided
  binomial (McNemar) p-value.
* Costs. :func:`cost_ratio_curve` sweeps the unsafe-to-wave-off cost ratio
  ``r = c_unsafe / c_waveoff`` (``c_waveoff = 1``) and gives the paired cost difference at each
  (:data:`DEFAULT_COST_RATIOS`); :func:`break_even_ratio` is the ratio where the mean costs are
  equal. :func:`matched_safety_waveoffs` reads two trade-off curves at the same unsafe rate.

Intervals are percentile bootstraps at level 0.95, seeded and reproducible bit for bit; the
unit stage (and, with clusters, the cluster stage) draws the resamples of
:func:`predictor._lib.intervals.bootstrap_indices`, and with ``clusters=None`` the interval of
:func:`cluster_bootstrap_mean` equals :func:`predictor._lib.intervals.bootstrap_interval` of the
mean (to rounding). Resamples whose statistic is NaN (a ratio whose resampled denominator is 0)
are dropped, as there. Empty inputs give NaN results (``"n/a"``), as in :mod:`agents.stats`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import stats as _st

from agents.stats import Estimate, check_count
from predictor._lib.intervals import bootstrap_indices
from predictor.base import check_in_range, check_nonneg, check_positive

__all__ = ["DEFAULT_COST_RATIOS", "McNemar", "PairedDifference", "break_even_ratio",
           "cluster_bootstrap_mean", "cost_ratio_curve", "matched_safety_waveoffs", "mcnemar",
           "min_detectable_difference", "n_for_difference", "paired_difference",
           "paired_ratio_difference", "ratio_of_sums", "ratio_per", "stratified_difference",
           "stratified_mean"]

#: Unsafe-to-wave-off cost ratios ``c_unsafe / c_waveoff`` swept by :func:`cost_ratio_curve`.
DEFAULT_COST_RATIOS: tuple[int, ...] = (20, 50, 100, 200, 500, 1000, 2000, 5000)

#: Bootstrap level of every interval here (the bounds are the resamples' quantiles at
#: ``(1 - level) / 2`` and ``1 - (1 - level) / 2``, as ``bootstrap_interval`` computes them).
_LEVEL = 0.95



# --------------------------------------------------------------------------- design numbers


def _z_sum(alpha: float, power: float) -> float:
    check_in_range("alpha", alpha, 0.0, 1.0, low_open=True, high_open=True)
    check_in_range("power", power, 0.0, 1.0, low_open=True, high_open=True)
    return float(_st.norm.ppf(1.0 - alpha / 2.0) + _st.norm.ppf(power))


def min_detectable_difference(sd: float, n: int, alpha: float = 0.05, power: float = 0.8) -> float:
    """Two-sided minimum detectable difference of a paired mean: ``(z_{1-alpha/2} + z_power) *
    sd / sqrt(n)``, for per-pair SD ``sd`` over ``n`` pairs (normal approximation).

    A design number: the true difference a two-sided test at ``alpha`` detects with probability
    ``power``. It ignores clustering (a design effect would enlarge it).

    >>> round(min_detectable_difference(1.0, 1), 4)
    2.8016
    """
    sd = check_nonneg("sd", sd)
    n = check_count("n", n, minimum=1)
    return _z_sum(alpha, power) * sd / math.sqrt(n)


def n_for_difference(sd: float, delta: float, alpha: float = 0.05, power: float = 0.8) -> int:
    """Pairs needed to detect a difference ``delta`` (``> 0``): the least ``n >= 1`` with
    ``min_detectable_difference(sd, n, alpha, power) <= delta``, i.e.
    ``ceil(((z_{1-alpha/2} + z_power) * sd / delta) ** 2)``.

    >>> n_for_difference(1.0, 0.28015852181129683 * 1.0001)
    100
    """
    sd = check_nonneg("sd", sd)
    delta = check_positive("delta", delta)
    n = max(1, math.ceil((_z_sum(alpha, power) * sd / delta) ** 2))
    # Guard the ceiling against rounding: the answer is exact with respect to the MDD.
    while n > 1 and min_detectable_difference(sd, n - 1, alpha, power) <= delta:
        n -= 1
    while min_detectable_difference(sd, n, alpha, power) > delta:
        n += 1
    return n


# --------------------------------------------------------------------------- checks


def _as_vector(name: str, x, n: int | None = None, nonneg: bool = False) -> np.ndarray:
    """``x`` as a 1-D finite float array (of length ``n`` if given), or ``ValueError``."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 1-D array of finite numbers, got {x!r}") from exc
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name} must have the same length as the first array ({n}), "
                         f"got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {int(np.sum(~np.isfinite(arr)))} "
                         "non-finite value(s)")
    if nonneg and np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0, got minimum {arr.min()!r}")
    return arr


def _cluster_codes(clusters, n: int) -> np.ndarray | None:
    """Integer codes ``0..C-1`` of ``clusters`` (any labels, length ``n``), or None."""
    if clusters is None:
        return None
    arr = np.asarray(clusters)
    if arr.ndim != 1 or arr.size != n:
        raise ValueError(f"clusters must be a 1-D array of length {n} (one label per unit), "
                         f"got shape {arr.shape}")
    if arr.dtype.kind in "fc" and not np.all(np.isfinite(arr)):
        raise ValueError("clusters must not contain NaN or infinite labels")
    _, codes = np.unique(arr, return_inverse=True)
    return codes.reshape(-1).astype(np.intp)


def _check_boot(n_boot: int, seed: int) -> None:
    check_count("n_boot", n_boot, minimum=1)
    check_count("seed", seed, minimum=0)


# --------------------------------------------------------------------------- the bootstrap


def _resample_sums(columns: np.ndarray, codes: np.ndarray | None, n_boot: int, seed: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Column sums ``(n_boot, k)`` and unit counts ``(n_boot,)`` of ``n_boot`` resamples of the
    rows of ``columns`` ``(n, k)``: over the clusters of ``codes`` when given (two or more
    clusters; each drawn cluster brings all its units), else over units (the draws of
    ``bootstrap_indices(n, n_boot, seed)``)."""
    n, k = columns.shape
    n_clusters = 0 if codes is None else int(codes.max()) + 1
    if n_clusters < 2:  # no clusters, or one: the unit bootstrap
        idx = bootstrap_indices(n, n_boot, seed)
        sums = np.stack([columns[:, j][idx].sum(axis=1) for j in range(k)], axis=1)
        return sums, np.full(n_boot, float(n))
    per_cluster = np.zeros((n_clusters, k))
    np.add.at(per_cluster, codes, columns)
    sizes = np.bincount(codes, minlength=n_clusters).astype(float)
    drawn = bootstrap_indices(n_clusters, n_boot, seed)  # (n_boot, C)
    return per_cluster[drawn].sum(axis=1), sizes[drawn].sum(axis=1)


def _percentile(values: np.ndarray) -> tuple[float, float]:
    """The percentile interval of the finite ``values``, as ``bootstrap_interval`` takes it."""
    values = values[np.isfinite(values)]
    if values.size == 0:
        return math.nan, math.nan
    alpha = (1 - _LEVEL) / 2
    low, high = np.quantile(values, [alpha, 1 - alpha])
    return float(low), float(high)


def cluster_bootstrap_mean(values: np.ndarray, clusters: np.ndarray | None = None,
                           n_boot: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """``(mean, low, high)``: the mean of ``values`` and its percentile 95 % interval from a
    cluster bootstrap.

    Each replicate draws the clusters with replacement (as many as there are) and takes the
    mean over all units of the drawn clusters (each drawn cluster brings all its units as they
    are: resampling units again inside the drawn clusters would count the within-cluster
    variance twice; Davison & Hinkley 1997, sec. 3.8). ``clusters`` holds one label per unit
    (any hashable dtype). With ``clusters=None`` it is the ordinary bootstrap over units (the
    draws, and to rounding the interval, of ``bootstrap_interval``); with a single cluster it
    falls back to that unit resampling, so the interval then reflects no between-cluster
    variance. With few clusters (e.g. six records) the interval is itself uncertain and
    somewhat narrow (a bootstrap over C clusters has variance (C - 1) / C of the clusters'),
    but it no longer treats episodes of one record as independent draws of the sea.
    Deterministic given ``seed``. Empty ``values`` give ``(nan, nan, nan)``.
    """
    _check_boot(n_boot, seed)
    x = _as_vector("values", values)
    codes = _cluster_codes(clusters, x.size)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    if codes is None or codes.max() == 0:  # the unit bootstrap, as bootstrap_interval draws it
        boot = x[bootstrap_indices(x.size, n_boot, seed)].mean(axis=1)
    else:
        sums, counts = _resample_sums(x[:, None], codes, n_boot, seed)
        boot = sums[:, 0] / counts
    low, high = _percentile(boot)
    return float(x.mean()), low, high


# --------------------------------------------------------------------------- paired differences


def _signed(x: float) -> str:
    return f"{x:+.3g}"


@dataclass(frozen=True)
class PairedDifference:
    """A paired mean difference ``a - b`` with its 95 % bootstrap interval ``[low, high]``.

    ``sd`` is the per-pair SD of the difference (ddof 1; for a ratio, the delta-method
    per-episode SD), ``n`` the pairs, ``n_clusters`` the clusters resampled (``n`` when unclustered)
    and ``mdd`` the minimum detectable difference at power 0.8, alpha 0.05 from ``sd`` and ``n``
    (a design number: it ignores clustering). NaN fields where undefined (``n < 2`` for
    ``sd``/``mdd``; empty inputs).
    """

    mean: float
    low: float
    high: float
    sd: float
    n: int
    n_clusters: int
    mdd: float

    @property
    def value(self) -> float:
        """The point estimate (``mean``) under :class:`agents.stats.Estimate`'s name, so the
        verdicts (:mod:`agents.benchmark.verdicts`) read either."""
        return self.mean

    @property
    def resolved(self) -> bool:
        """True when the 95 % interval excludes 0 (the difference is resolved)."""
        return bool(self.low > 0 or self.high < 0)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["resolved"] = self.resolved
        return d

    def __str__(self) -> str:
        """``"+0.012 [+0.004, +0.02]"`` (3 significant digits, signed); ``"n/a"`` for NaN."""
        if not math.isfinite(self.mean):
            return "n/a"
        return f"{_signed(self.mean)} [{_signed(self.low)}, {_signed(self.high)}]"


def _sd_and_mdd(d: np.ndarray) -> tuple[float, float]:
    if d.size < 2:
        return math.nan, math.nan
    sd = float(np.std(d, ddof=1))
    return sd, min_detectable_difference(sd, d.size)


def _n_clusters(codes: np.ndarray | None, n: int) -> int:
    return n if codes is None or n == 0 else int(codes.max()) + 1


def paired_difference(a: np.ndarray, b: np.ndarray, clusters: np.ndarray | None = None,
                      n_boot: int = 2000, seed: int = 0) -> PairedDifference:
    """:class:`PairedDifference` of ``mean(a - b)`` over pairs ``(a[i], b[i])`` (the same
    episodes), with the interval of :func:`cluster_bootstrap_mean` on ``a - b``.

    ``a`` and ``b`` must be 1-D, finite and of the same length (``ValueError`` otherwise).
    """
    x = _as_vector("a", a)
    y = _as_vector("b", b, n=x.size)
    d = x - y
    codes = _cluster_codes(clusters, d.size)
    mean, low, high = cluster_bootstrap_mean(d, clusters, n_boot=n_boot, seed=seed)
    sd, mdd = _sd_and_mdd(d)
    return PairedDifference(mean=mean, low=low, high=high, sd=sd, n=int(d.size),
                            n_clusters=_n_clusters(codes, d.size), mdd=mdd)


def stratified_mean(values: np.ndarray, strata: Sequence[Any],
                    weights: Mapping[Any, float]) -> tuple[float, float, int]:
    """``(mean, standard error, units)`` of the post-stratified estimator
    ``sum_h W_h * mean(values | h)`` with the population shares ``weights`` (``{stratum: W_h}``,
    summing to 1, known from outside the sample); the standard error is
    ``sqrt(sum_h W_h^2 s_h^2 / n_h)`` (Cochran 1977, eq. 5.6, without the finite-population
    correction). A stratum with weight but no unit in the sample is a ``ValueError`` (the
    estimator would be biased); one with a single unit contributes no variance term (it is then
    understated: give enough units). Unbiased for the population mean given every stratum is
    sampled; it removes the between-strata part of the variance that the sample's strata shares
    add by chance."""
    x = _as_vector("values", values)
    labels = list(strata)
    if len(labels) != x.size:
        raise ValueError(f"strata holds {len(labels)} labels for {x.size} values")
    total = float(sum(weights.values()))
    if not math.isclose(total, 1.0, rel_tol=0, abs_tol=1e-6) or any(
            w < 0 for w in weights.values()):
        raise ValueError(f"weights must be shares >= 0 summing to 1, got sum {total:.6g}")
    lab = np.array(labels, dtype=object)
    unknown = set(labels) - set(weights)
    if unknown:
        raise ValueError(f"strata {sorted(map(str, unknown))} have no weight")
    mean = var = 0.0
    for h, w in weights.items():
        if w == 0:
            continue
        xs = x[lab == h]
        if xs.size == 0:
            raise ValueError(f"stratum {h!r} (weight {w:.3g}) has no unit in the sample")
        mean += w * float(xs.mean())
        if xs.size > 1:
            var += w * w * float(xs.var(ddof=1)) / xs.size
    return mean, math.sqrt(var), int(x.size)


def stratified_difference(a: np.ndarray, b: np.ndarray, strata: Sequence[Any],
                          weights: Mapping[Any, float], alpha: float = 0.05,
                          power: float = 0.8) -> PairedDifference:
    """:class:`PairedDifference` of the post-stratified mean of ``a - b`` (:func:`stratified_mean`)
    with a normal 95 % interval; ``sd`` is the per-pair SD the design is equivalent to
    (``se * sqrt(n)``), so ``mdd`` (at ``alpha`` and ``power``) reads as for a plain mean."""
    x = _as_vector("a", a)
    y = _as_vector("b", b, n=x.size)
    mean, se, n = stratified_mean(x - y, strata, weights)
    z = float(_st.norm.ppf(1 - alpha / 2))
    sd = se * math.sqrt(n)
    return PairedDifference(mean=mean, low=mean - z * se, high=mean + z * se, sd=sd, n=n,
                            n_clusters=n, mdd=min_detectable_difference(sd, n, alpha, power)
                            if n > 1 else math.nan)


# --------------------------------------------------------------------------- ratios


def _ratio(num_sum, den_sum):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den_sum > 0, num_sum / np.where(den_sum > 0, den_sum, 1.0), np.nan)


def paired_ratio_difference(num_a: np.ndarray, den_a: np.ndarray, num_b: np.ndarray,
                            den_b: np.ndarray, clusters: np.ndarray | None = None,
                            scale: float = 1000.0, n_boot: int = 2000, seed: int = 0
                            ) -> PairedDifference:
    """:class:`PairedDifference` of ``scale * (sum(num_a) / sum(den_a) - sum(num_b) /
    sum(den_b))``: e.g. unsafe landings per 1,000 approaches flown, agent a minus agent b.

    Per episode ``i``: counts ``num_a[i]`` over ``den_a[i]`` for agent a and ``num_b[i]`` over
    ``den_b[i]`` for b on the same episode (all 1-D, finite, the same length; denominators
    ``>= 0``). The interval is the bootstrap of :func:`cluster_bootstrap_mean` over episodes
    (over clusters when given), both ratios recomputed on the same resampled episodes
    (paired); resamples with a zero denominator sum are dropped. ``sd`` is the linearised
    (delta-method) per-episode SD: of ``scale * (z_a - z_b)`` with ``z = (num - R * den) /
    mean(den)``, ``R`` that agent's ratio, so ``sd / sqrt(n)`` is the ratio difference's
    standard error and ``mdd`` reads as for a mean. The mean is NaN when either agent's
    denominators sum to 0.
    """
    na = _as_vector("num_a", num_a)
    n = na.size
    da = _as_vector("den_a", den_a, n=n, nonneg=True)
    nb = _as_vector("num_b", num_b, n=n)
    db = _as_vector("den_b", den_b, n=n, nonneg=True)
    scale = check_positive("scale", scale)
    _check_boot(n_boot, seed)
    codes = _cluster_codes(clusters, n)
    if n == 0 or da.sum() <= 0 or db.sum() <= 0:
        return PairedDifference(mean=math.nan, low=math.nan, high=math.nan, sd=math.nan, n=n,
                                n_clusters=_n_clusters(codes, n), mdd=math.nan)
    ra, rb = na.sum() / da.sum(), nb.sum() / db.sum()
    mean = float(scale * (ra - rb))
    sums, _ = _resample_sums(np.stack([na, da, nb, db], axis=1), codes, n_boot, seed)
    boot = scale * (_ratio(sums[:, 0], sums[:, 1]) - _ratio(sums[:, 2], sums[:, 3]))
    low, high = _percentile(boot)
    z = scale * ((na - ra * da) / da.mean() - (nb - rb * db) / db.mean())
    sd, mdd = _sd_and_mdd(z)
    return PairedDifference(mean=mean, low=low, high=high, sd=sd, n=n,
                            n_clusters=_n_clusters(codes, n), mdd=mdd)


def ratio_per(num: np.ndarray, den: np.ndarray, clusters: np.ndarray | None = None,
              scale: float = 1000.0, n_boot: int = 2000, seed: int = 0) -> Estimate:
    """One agent's ``scale * sum(num) / sum(den)`` (e.g. per 1,000 approaches) as an
    :class:`agents.stats.Estimate` with the bootstrap interval of :func:`cluster_bootstrap_mean`
    (``n`` = episodes). NaN when the denominators sum to 0 or there are no episodes."""
    _as_vector("den", den, nonneg=True)
    return ratio_of_sums(num, den, clusters, scale, n_boot, seed)


def ratio_of_sums(num: np.ndarray, den: np.ndarray, clusters: np.ndarray | None = None,
                  scale: float = 1.0, n_boot: int = 2000, seed: int = 0) -> Estimate:
    """``scale * sum(num) / sum(den)`` for per-unit terms of any sign (e.g. paired cost
    differences: the fraction of a gap closed, :func:`agents.benchmark.resolution.attainable_gap`)
    as an :class:`agents.stats.Estimate`, its percentile 95 % interval from the bootstrap of
    :func:`cluster_bootstrap_mean` resampling numerator and denominator together (over clusters
    when given); resamples whose denominator sum is not positive are dropped. NaN when the
    denominators do not sum to a positive value or there are no units."""
    x = _as_vector("num", num)
    d = _as_vector("den", den, n=x.size)
    scale = check_positive("scale", scale)
    _check_boot(n_boot, seed)
    codes = _cluster_codes(clusters, x.size)
    if x.size == 0 or d.sum() <= 0:
        return Estimate(value=math.nan, low=math.nan, high=math.nan, n=int(x.size))
    sums, _ = _resample_sums(np.stack([x, d], axis=1), codes, n_boot, seed)
    low, high = _percentile(scale * _ratio(sums[:, 0], sums[:, 1]))
    return Estimate(value=float(scale * x.sum() / d.sum()), low=low, high=high, n=int(x.size))


# --------------------------------------------------------------------------- binary events


@dataclass(frozen=True)
class McNemar:
    """Paired binary events: ``a_only`` pairs where only a has the event, ``b_only`` only b,
    ``both``, ``neither``, and the exact two-sided McNemar p-value (binomial test of ``a_only``
    of the ``a_only + b_only`` discordant pairs at 0.5; 1.0 with no discordant pairs)."""

    a_only: int
    b_only: int
    both: int
    neither: int
    p_value: float

    def to_dict(self) -> dict:
        return asdict(self)


def _as_events(name: str, x, n: int | None = None) -> np.ndarray:
    arr = np.asarray(x)
    if arr.dtype != bool:
        v = _as_vector(name, arr, n=n)
        if not np.all((v == 0) | (v == 1)):
            raise ValueError(f"{name} must be boolean (or 0/1) events")
        arr = v.astype(bool)
    elif arr.ndim != 1 or (n is not None and arr.size != n):
        raise ValueError(f"{name} must be a 1-D array of length {n if n is not None else 'n'}, "
                         f"got shape {arr.shape}")
    return arr


def mcnemar(a: np.ndarray, b: np.ndarray) -> McNemar:
    """:class:`McNemar` of paired events ``a[i]``, ``b[i]`` (boolean or 0/1, the same length):
    e.g. an unsafe landing of agent a and of agent b on episode ``i``.

    >>> mcnemar([1] * 8 + [0], [0] * 8 + [1]).p_value
    0.0390625
    """
    x = _as_events("a", a)
    y = _as_events("b", b, n=x.size)
    a_only = int(np.sum(x & ~y))
    b_only = int(np.sum(~x & y))
    k = a_only + b_only
    p = 1.0 if k == 0 else float(min(1.0, _st.binomtest(a_only, k, 0.5).pvalue))
    return McNemar(a_only=a_only, b_only=b_only, both=int(np.sum(x & y)),
                   neither=int(np.sum(~x & ~y)), p_value=p)


# --------------------------------------------------------------------------- costs


def _costs_inputs(unsafe_a, waveoffs_a, unsafe_b, waveoffs_b):
    ua = _as_vector("unsafe_a", unsafe_a)
    n = ua.size
    return (ua, _as_vector("waveoffs_a", waveoffs_a, n=n), _as_vector("unsafe_b", unsafe_b, n=n),
            _as_vector("waveoffs_b", waveoffs_b, n=n))


def cost_ratio_curve(unsafe_a: np.ndarray, waveoffs_a: np.ndarray, unsafe_b: np.ndarray,
                     waveoffs_b: np.ndarray, ratios: Sequence[float] = DEFAULT_COST_RATIOS,
                     clusters: np.ndarray | None = None, n_boot: int = 2000, seed: int = 0
                     ) -> list[dict]:
    """The paired cost difference a - b at each cost ratio ``r = c_unsafe / c_waveoff``
    (``c_waveoff = 1``): ``[{"ratio": r, "difference": PairedDifference}, ...]``.

    Per episode the cost of an agent is ``r * unsafe + waveoffs`` (``unsafe`` its 0/1 unsafe
    outcome, ``waveoffs`` its wave-off count); the difference is :func:`paired_difference` of
    the two costs. Every ratio uses the same seed, hence the same resamples, so the curve is
    smooth in ``r``. Negative differences mean a is cheaper. ``ratios`` must be positive.
    """
    ua, wa, ub, wb = _costs_inputs(unsafe_a, waveoffs_a, unsafe_b, waveoffs_b)
    rs = [check_positive(f"ratios[{i}]", r) for i, r in enumerate(ratios)]
    return [{"ratio": r, "difference": paired_difference(r * ua + wa, r * ub + wb, clusters,
                                                         n_boot=n_boot, seed=seed)}
            for r in rs]


def break_even_ratio(unsafe_a: np.ndarray, waveoffs_a: np.ndarray, unsafe_b: np.ndarray,
                     waveoffs_b: np.ndarray) -> float:
    """The cost ratio ``r*`` at which the two agents' mean costs are equal:
    ``r* = -mean(waveoffs_a - waveoffs_b) / mean(unsafe_a - unsafe_b)``.

    The mean cost difference a - b is ``r * du + dw`` (``du``, ``dw`` the mean unsafe and
    wave-off differences), linear in ``r``: for ``r > r*`` the agent with fewer unsafe outcomes
    is cheaper, for ``0 < r < r*`` the agent with fewer wave-offs. NaN when there is no crossing
    at a positive ratio: when ``du == 0`` (the costs differ by ``dw`` at every ratio), or when
    ``r* <= 0``, i.e. one agent has no more unsafe outcomes *and* no more wave-offs on average
    and is cheaper (or equal) at every positive ratio; the signs of ``du`` and ``dw`` say which.
    """
    ua, wa, ub, wb = _costs_inputs(unsafe_a, waveoffs_a, unsafe_b, waveoffs_b)
    if ua.size == 0:
        return math.nan
    du = float(np.mean(ua - ub))
    dw = float(np.mean(wa - wb))
    if du == 0:
        return math.nan
    r = -dw / du
    return r if r > 0 else math.nan


def _curve(name: str, curve) -> tuple[np.ndarray, np.ndarray]:
    try:
        pts = np.asarray(curve, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a sequence of (unsafe_rate, waveoff_rate) points") \
            from exc
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] == 0:
        raise ValueError(f"{name} must be a non-empty sequence of (unsafe_rate, waveoff_rate) "
                         f"points, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{name} must hold finite points")
    x, inverse = np.unique(pts[:, 0], return_inverse=True)  # sorted; ties averaged
    y = np.bincount(inverse.reshape(-1), weights=pts[:, 1]) / np.bincount(inverse.reshape(-1))
    return x, y


def matched_safety_waveoffs(curve_a: Sequence[tuple[float, float]],
                            curve_b: Sequence[tuple[float, float]],
                            unsafe_level: float) -> tuple[float, float]:
    """``(waveoff_rate_a, waveoff_rate_b)``: each trade-off curve's wave-off rate at the same
    unsafe rate ``unsafe_level``.

    A curve is a sequence of ``(unsafe_rate, waveoff_rate)`` points (e.g. one per threshold
    margin); it is sorted by unsafe rate (points with equal unsafe rates averaged) and
    interpolated linearly along it. NaN for a curve whose unsafe-rate range does not contain
    ``unsafe_level``. A point estimate: no interval.
    """
    level = check_in_range("unsafe_level", unsafe_level)
    out = []
    for name, curve in (("curve_a", curve_a), ("curve_b", curve_b)):
        x, y = _curve(name, curve)
        out.append(float(np.interp(level, x, y)) if x[0] <= level <= x[-1] else math.nan)
    return out[0], out[1]
