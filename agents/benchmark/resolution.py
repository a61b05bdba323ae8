"""Does the decisions benchmark resolve what it ranks? Power, paired metrics and cost ratios.

The headline comparisons of :mod:`agents.benchmark.decisions` (the selected threshold agents
on two predictors, the best deployable predictor against the current state, the true-future
threshold against the oracle agent) are scored here on the same test episodes, which the env
pairs approach by approach (common random numbers). For each comparison ``a - b``
(:func:`compare`):

* the expected cost per episode, with two paired 95 % intervals: the episode bootstrap and the
  record-level (cluster) bootstrap (:func:`agents.comparison.paired_difference` with the
  episode's ``record_index`` as its cluster: the intervals then speak of the sea, not of the
  six records replayed); the per-episode SD of the difference, the minimum detectable
  difference at 80 % power (alpha 0.05) and the episodes needed to detect 0.01;
* per 1,000 approaches flown: unsafe landings, traps (boarding rate) and wave-offs, paired ratio
  differences (:func:`agents.comparison.paired_ratio_difference`, record clusters); McNemar's
  counts of the episodes only one agent ended unsafely;
* the expected cost across unsafe-to-wave-off cost ratios 20-5,000 and the break-even ratio
  (:func:`agents.comparison.cost_ratio_curve`, :func:`~agents.comparison.break_even_ratio`; the
  cost of a bolter counts as a wave-off's there, the budget term is left out).

:func:`row_metrics` gives one row's rates per 1,000 approaches and its truncated share (0 by
construction since the env never truncates: the field is kept as the check). The value of a
predictor anchored at the true-future threshold agent (what a perfect deck forecast attains with
the same rule) is :func:`attainable_gap`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.comparison import (
    DEFAULT_COST_RATIOS,
    McNemar,
    PairedDifference,
    break_even_ratio,
    cost_ratio_curve,
    mcnemar,
    n_for_difference,
    paired_difference,
    paired_ratio_difference,
    ratio_of_sums,
    ratio_per,
    stratified_difference,
)
from agents.evaluation import ANY_UNSAFE, RECOVERY, WAVE_OFFS, Costs, EpisodeRecord
from deck_env.touchdown import BOLTER_OUTCOMES

__all__ = ["Comparison", "RESOLVE_COST", "always_land_shares", "approach_level",
           "attainable_gap", "compare", "row_metrics", "stratum"]

#: The cost difference the benchmark is sized to resolve (issue 22: "at most 0.01").
RESOLVE_COST = 0.01


def _clusters(episodes: Sequence[EpisodeRecord]) -> np.ndarray | None:
    """The episodes' record indices (None when any is unknown: the episode bootstrap)."""
    idx = np.array([e.record_index for e in episodes])
    return None if idx.size == 0 or (idx < 0).any() else idx


def _counts(episodes: Sequence[EpisodeRecord]) -> dict[str, np.ndarray]:
    return {
        "approaches": np.array([e.n_approaches for e in episodes], dtype=float),
        "unsafe": np.array([sum(o in ANY_UNSAFE for o in e.outcomes) for e in episodes],
                           dtype=float),
        "traps": np.array([sum(o in RECOVERY for o in e.outcomes) for e in episodes],
                          dtype=float),
        "wave_offs": np.array([e.n_wave_offs for e in episodes], dtype=float),
        "bolters": np.array([e.n_bolters for e in episodes], dtype=float),
    }


def row_metrics(episodes: Sequence[EpisodeRecord], n_boot: int = 2000) -> dict[str, Any]:
    """One row's rates per 1,000 approaches flown (unsafe landings, traps, wave-offs,
    bolters; record-cluster bootstrap intervals), budget exhaustions per 1,000 episodes, mean
    approaches and time to recovery, the episodes and the truncated share."""
    c = _counts(episodes)
    cl = _clusters(episodes)
    out: dict[str, Any] = {"n_episodes": len(episodes), "n_approaches": int(c["approaches"].sum()),
                           "n_records": 0 if cl is None else int(np.unique(cl).size)}
    for key in ("unsafe", "traps", "wave_offs", "bolters"):
        out[f"{key}_per_1000_approaches"] = ratio_per(c[key], c["approaches"], cl,
                                                      n_boot=n_boot)
    out["budget_exhausted_per_1000_episodes"] = 1000.0 * float(
        np.mean([e.budget_exhausted for e in episodes]))
    rec = [e.recovery_time_s for e in episodes if e.recovery_time_s is not None]
    out["mean_time_to_recovery_s"] = float(np.mean(rec)) if rec else math.nan
    out["approaches_per_episode"] = float(c["approaches"].mean())
    out["truncated_share"] = float(np.mean([e.truncated for e in episodes]))
    return out


@dataclass(frozen=True)
class Comparison:
    """The paired comparison ``a - b`` of two rows on the same episodes (module docstring)."""

    a: str
    b: str
    n_episodes: int
    #: expected cost per episode; ``cost`` with the record-cluster interval, ``cost_episode``
    #: with the episode bootstrap's
    cost: PairedDifference
    cost_episode: PairedDifference
    #: episodes needed to detect :data:`RESOLVE_COST` at 80 % power (the design SD)
    n_for_resolve: int
    unsafe_per_1000: PairedDifference
    traps_per_1000: PairedDifference
    wave_offs_per_1000: PairedDifference
    unsafe_episodes: McNemar
    cost_ratios: tuple[dict[str, Any], ...]
    break_even_ratio: float
    #: the first approaches, post-stratified (:func:`approach_level`; None without shares)
    approach: dict[str, Any] | None = None

    @property
    def resolved(self) -> bool:
        """The cost or the unsafe rate per 1,000 approaches differs (cluster interval
        excludes 0)."""
        return self.cost.resolved or self.unsafe_per_1000.resolved

    def to_dict(self) -> dict[str, Any]:
        return {
            "a": self.a, "b": self.b, "n_episodes": self.n_episodes,
            "cost": self.cost.to_dict(), "cost_episode_bootstrap": self.cost_episode.to_dict(),
            "mdd_cost": self.cost.mdd, "n_for_difference": {str(RESOLVE_COST):
                                                            self.n_for_resolve},
            "unsafe_per_1000_approaches": self.unsafe_per_1000.to_dict(),
            "traps_per_1000_approaches": self.traps_per_1000.to_dict(),
            "wave_offs_per_1000_approaches": self.wave_offs_per_1000.to_dict(),
            "unsafe_episodes_mcnemar": self.unsafe_episodes.to_dict(),
            "cost_ratios": [{"ratio": r["ratio"], "difference": r["difference"].to_dict()}
                            for r in self.cost_ratios],
            "break_even_ratio": self.break_even_ratio,
            "resolved": self.resolved,
            "first_approach": None if self.approach is None else {
                k: (v.to_dict() if hasattr(v, "to_dict") else v)
                for k, v in self.approach.items()},
        }


def compare(a_name: str, a: Sequence[EpisodeRecord], b_name: str, b: Sequence[EpisodeRecord],
            costs: Costs, ratios: Sequence[float] = DEFAULT_COST_RATIOS,
            n_boot: int = 2000, shares: Mapping[str, float] | None = None,
            first: tuple[Sequence[EpisodeRecord], Sequence[EpisodeRecord]] | None = None,
            ) -> Comparison:
    """:class:`Comparison` of ``a - b`` (the same seeds in the same order, else
    ``ValueError``); with the strata ``shares`` (:func:`always_land_shares`) also the
    first-approach estimator (:func:`approach_level`) on ``first`` (``(a's, b's)`` records
    whose first approaches are scored, e.g. more seeds than the episodes' and stopped after
    their first approach; default ``a``, ``b``)."""
    if [e.seed for e in a] != [e.seed for e in b]:
        raise ValueError(f"paired comparison {a_name} - {b_name} needs the same seeds in the "
                         "same order")
    fa, fb = (a, b) if first is None else first
    cl = _clusters(a)
    cost_a = np.array([e.cost(costs) for e in a])
    cost_b = np.array([e.cost(costs) for e in b])
    cost = paired_difference(cost_a, cost_b, cl, n_boot=n_boot)
    ca, cb = _counts(a), _counts(b)

    def per_1000(key: str) -> PairedDifference:
        return paired_ratio_difference(ca[key], ca["approaches"], cb[key], cb["approaches"],
                                       cl, n_boot=n_boot)

    unsafe_a = np.array([e.unsafe for e in a], dtype=float)
    unsafe_b = np.array([e.unsafe for e in b], dtype=float)
    # a bolter goes round like a wave-off: counted with the wave-offs in the cost-ratio sweep
    wo_a, wo_b = ca["wave_offs"] + ca["bolters"], cb["wave_offs"] + cb["bolters"]
    return Comparison(
        a=a_name, b=b_name, n_episodes=len(a), cost=cost,
        cost_episode=paired_difference(cost_a, cost_b, None, n_boot=n_boot),
        n_for_resolve=(n_for_difference(cost.sd, RESOLVE_COST) if math.isfinite(cost.sd)
                       and cost.sd > 0 else 0),
        unsafe_per_1000=per_1000("unsafe"), traps_per_1000=per_1000("traps"),
        wave_offs_per_1000=per_1000("wave_offs"),
        unsafe_episodes=mcnemar(unsafe_a.astype(bool), unsafe_b.astype(bool)),
        cost_ratios=tuple(cost_ratio_curve(unsafe_a, wo_a, unsafe_b, wo_b, ratios, cl,
                                           n_boot=n_boot)),
        break_even_ratio=break_even_ratio(unsafe_a, wo_a, unsafe_b, wo_b),
        approach=(None if shares is None or not all(e.always_land for e in fa)
                  else approach_level(fa, fb, shares, costs)),
    )


def attainable_gap(current: Sequence[EpisodeRecord], true_future: Sequence[EpisodeRecord],
                   candidates: Mapping[str, Sequence[EpisodeRecord]], costs: Costs,
                   n_boot: int = 2000, seed: int = 0) -> dict[str, dict[str, float]]:
    """Fraction of the attainable gap each candidate closes: ``(C_current - C_candidate) /
    (C_current - C_true_future)``, the true-future threshold agent (the same rule on a perfect
    deck forecast) being what a deck forecast can attain; 1 = as good as a perfect forecast,
    0 = no better than the current state. Ratio of paired means, with a percentile 95 %
    interval from a bootstrap over the record clusters (episodes when unknown) that resamples
    numerator and denominator together. NaN when the gap is not positive."""
    cl = _clusters(current)
    c0 = np.array([e.cost(costs) for e in current])
    ct = np.array([e.cost(costs) for e in true_future])
    n = c0.size
    out = {}
    for name, eps in candidates.items():
        cc = np.array([e.cost(costs) for e in eps])
        if cc.size != n:
            raise ValueError(f"{name}: {cc.size} episodes, the current state has {n}")
        r = ratio_of_sums(c0 - cc, c0 - ct, cl, n_boot=n_boot, seed=seed)
        out[name] = {"value": r.value, "low": r.low, "high": r.high, "n": n}
    return out


# -- the first approach, post-stratified on what always landing would give it ----------------


def stratum(always_land_outcome: str) -> str:
    """The stratum of an approach: ``"unsafe"``, ``"bolter"`` or ``"trap"``, from the outcome
    always landing would give it."""
    if always_land_outcome in ANY_UNSAFE:
        return "unsafe"
    return "bolter" if always_land_outcome in BOLTER_OUTCOMES else "trap"


def always_land_shares(env: Any, n_draws: int = 4, seed: int = 0) -> dict[str, float]:
    """The population share of each :func:`stratum` among first approaches of ``env``'s
    records: every approach start of every record flown to touchdown
    (``env.unwrapped.approach_outcomes``) with ``n_draws`` independent tracking-error draws
    each, the records weighted equally (an episode draws its record, then its start,
    uniformly). Known to a few parts in 10,000 (about 20,000 starts per record-draw set), far
    beyond the episodes' sampling error, so the post-stratified estimator treats them as
    known."""
    from deck_env.touchdown import OUTCOMES

    names = ("trap", "bolter", "unsafe")
    # outcome code -> stratum index, once; then each record's codes are counted with bincount
    to_stratum = np.array([names.index(stratum(o)) for o in OUTCOMES])
    base = env.unwrapped
    per_record = []
    for i in range(len(base.records)):
        codes = np.concatenate([base.approach_outcomes(i, seed=int(seed) * 1000 + k)[1]
                                for k in range(n_draws)]).astype(np.int64)
        per_record.append(np.bincount(to_stratum[codes], minlength=3) / codes.size)
    return {h: float(np.mean([r[j] for r in per_record])) for j, h in enumerate(names)}


def _first_cost(e: EpisodeRecord, costs: Costs) -> float:
    o = e.outcomes[0]
    if o in ANY_UNSAFE:
        return costs.c_unsafe
    if o in BOLTER_OUTCOMES:
        return costs.c_bolter
    return costs.c_waveoff if o in WAVE_OFFS else 0.0


def approach_level(a: Sequence[EpisodeRecord], b: Sequence[EpisodeRecord],
                   shares: Mapping[str, float], costs: Costs) -> dict[str, Any]:
    """The first approach of every episode, ``a - b``: its cost (``c_unsafe``, ``c_waveoff``
    or ``c_bolter`` by its outcome, 0 for a trap) and unsafe outcomes per 1,000 first
    approaches, each as the plain paired mean (``"cost_plain"``, ``"unsafe_plain"``) and
    post-stratified on what always landing would give the approach (``"cost"``,
    ``"unsafe"``; :func:`agents.comparison.stratified_difference` with ``shares`` from
    :func:`always_land_shares`); ``"stratified"`` False (and no ``"cost"``/``"unsafe"``) when a
    stratum with a population share never occurs among the episodes (``"missing_strata"``):
    the stratified estimate would then be biased.

    Estimand: the expected cost (and unsafe rate) of one approach of a fresh aircraft (the
    first of its episode: budget full, nothing learnt), drawn as the env draws it. It holds
    for every agent, whatever its memory (for each, the first approach meets nothing it did
    before), and it is not the episode's cost, which adds later approaches and the budget. The
    stratum comes from the episode records (``always_land``, the same for both agents by
    common random numbers: a ``ValueError`` otherwise)."""
    if [e.seed for e in a] != [e.seed for e in b]:
        raise ValueError("approach-level comparison needs the same seeds in the same order")
    if any(not e.always_land for e in a) or any(
            x.always_land[:1] != y.always_land[:1] for x, y in zip(a, b, strict=True)):
        raise ValueError("the first approaches differ in what always landing gives them (or "
                         "an episode has no always_land record): not paired")
    strata = [stratum(e.always_land[0]) for e in a]
    ca = np.array([_first_cost(e, costs) for e in a])
    cb = np.array([_first_cost(e, costs) for e in b])
    ua = 1000.0 * np.array([e.outcomes[0] in ANY_UNSAFE for e in a], dtype=float)
    ub = 1000.0 * np.array([e.outcomes[0] in ANY_UNSAFE for e in b], dtype=float)
    plain = {"cost_plain": paired_difference(ca, cb, None, n_boot=1000),
             "unsafe_plain": paired_difference(ua, ub, None, n_boot=1000)}
    missing = sorted(h for h, w in shares.items() if w > 0 and h not in set(strata))
    if missing:  # a stratum the sample never met: no unbiased stratified estimate
        return {**plain, "stratified": False, "missing_strata": missing}
    weights = {h: w for h, w in shares.items() if w > 0}
    return {"cost": stratified_difference(ca, cb, strata, weights),
            "unsafe": stratified_difference(ua, ub, strata, weights),
            **plain, "stratified": True, "missing_strata": []}
