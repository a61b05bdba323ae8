"""The risk-aware agent in the decisions benchmark (issue 14): the same protocol as the threshold
agents (:mod:`agents.benchmark.decisions`), so the two are compared on the same predictor and
episodes.

1. **Selection, on the validation split**: per predictor the
   :class:`~agents.risk_aware.RiskAwareAgent`'s decision window is swept at the default
   ``alpha``, then ``alpha`` at the window found; the cheapest setting replaces the default
   only when it is significantly cheaper on more validation episodes (the threshold agents'
   confirmation, :func:`agents.benchmark.sweep.confirm_selections`).
2. **Report, on the test split**: the selected setting on the headline test seeds and the
   ``alpha`` (trade-off) curve at the selected window on the curve seeds the threshold rows
   use.

The env runs with ``forecast_intervals=True``: each predictor's forecast error is calibrated on
the validation records of the condition (``deck_env.forecasts.uncertainty``), which the test
split never touches.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from agents.baselines import DEFAULT_DECISION_WINDOW_S
from agents.benchmark.sweep import (
    Confirmation,
    SweepPoint,
    cheapest,
    confirm_selections,
    evaluate_grid,
)
from agents.evaluation import Costs, EnvCache, EpisodeRecord, prepare_envs
from agents.risk_aware import DEFAULT_ALPHA, DEFAULT_ALPHAS, RiskAwareAgent

__all__ = ["RISK_ENV_KWARGS", "RiskAwareResult", "cost_components", "run_risk_aware"]

#: The env settings the risk-aware agent needs on top of the benchmark's.
RISK_ENV_KWARGS: dict[str, Any] = {"forecast_intervals": True}


@dataclass
class RiskAwareResult:
    """The risk-aware agent on one predictor: the selected setting (on validation), the
    validation sweeps, the test evaluation of the selection and the test ``alpha`` curve."""

    predictor: str
    selected: dict[str, float]
    selected_validation: SweepPoint
    validation_windows: list[SweepPoint]
    validation_alphas: list[SweepPoint]
    test_selected: SweepPoint
    test_alphas: list[SweepPoint]
    #: the sweep's pick checked against the default on more validation episodes
    confirmation: Confirmation | None = None


def run_risk_aware(predictors: Sequence[str], *, windows: Sequence[float],
                   val_seeds: list[int], test_seeds: list[int],
                   curve_seeds: list[int] | None = None, confirm_seeds: list[int] | None = None,
                   env_kwargs: Mapping[str, Any] | None = None,
                   alphas: Sequence[float] = DEFAULT_ALPHAS, costs: Costs | None = None,
                   n_jobs: int = 1, progress: bool = True, n_boot: int = 1000,
                   envs: EnvCache | None = None) -> dict[str, RiskAwareResult]:
    """Select on validation, report on test (module docstring), per predictor; the envs from
    ``envs`` when given (:class:`agents.evaluation.EnvCache`). The selected setting on
    ``test_seeds``, the ``alpha`` curve on ``curve_seeds`` (default ``test_seeds``); the sweep's
    pick replaces the default (``alpha`` :data:`agents.risk_aware.DEFAULT_ALPHA` at the default
    window) only when significantly cheaper on ``confirm_seeds`` (default ``val_seeds``;
    :func:`agents.benchmark.sweep.confirm_selections`)."""
    costs = costs or Costs()
    env_kwargs = {k: v for k, v in dict(env_kwargs or {}).items() if k != "split"}
    alphas = sorted({float(a) for a in alphas} | {DEFAULT_ALPHA})
    windows = sorted({float(w) for w in windows})
    predictors = list(predictors)
    risk_kw = dict(env_kwargs, **RISK_ENV_KWARGS)
    prepare_envs([dict(risk_kw, predictor=p, split=s)
                  for p in predictors for s in ("validation", "test")], progress=progress,
                 envs=envs)

    def grid(specs: list, split: str, seeds: list[int], desc: str) -> list[SweepPoint]:
        return evaluate_grid(specs, lambda pred, params: RiskAwareAgent(**params), risk_kw,
                             split, seeds, costs, n_jobs, progress, n_boot, f"risk-aware {desc}",
                             envs=envs)

    specs = [(p, "decision_window_s", w, {"alpha": DEFAULT_ALPHA, "decision_window_s": w})
             for p in predictors for w in windows]
    pts = grid(specs, "validation", val_seeds, "validation windows")
    val_w = {p: [q for q in pts if q.predictor == p] for p in predictors}
    best_w = {p: cheapest(val_w[p]).value for p in predictors}
    specs = [(p, "alpha", a, {"alpha": a, "decision_window_s": best_w[p]})
             for p in predictors for a in alphas]
    pts = grid(specs, "validation", val_seeds, "validation alphas")
    val_a = {p: [q for q in pts if q.predictor == p] for p in predictors}
    sel = {p: cheapest(val_w[p] + val_a[p]) for p in predictors}
    picked = {p: {"alpha": float(q.params["alpha"]),
                  "decision_window_s": float(q.params["decision_window_s"])}
              for p, q in sel.items()}
    default = {"alpha": DEFAULT_ALPHA, "decision_window_s": DEFAULT_DECISION_WINDOW_S}
    confirmed = confirm_selections(
        {p: (default, picked[p]) for p in predictors},
        lambda pred, params: RiskAwareAgent(**params), risk_kw,
        val_seeds if confirm_seeds is None else confirm_seeds, costs, n_jobs, progress,
        n_boot, "risk-aware validation confirm", envs=envs)
    selected = {p: confirmed[p].selected for p in predictors}
    for p in predictors:
        c = confirmed[p]
        if c.candidate_point is not None:
            sel[p] = c.candidate_point if c.replaced else c.default_point
    pts = grid([(p, "selected", math.nan, dict(selected[p])) for p in predictors], "test",
               test_seeds, "test")
    specs = [(p, "alpha", a, {"alpha": a, "decision_window_s": selected[p]["decision_window_s"]})
             for p in predictors for a in alphas]
    pts += grid(specs, "test", test_seeds if curve_seeds is None else curve_seeds,
                "test curves")
    out = {}
    for p in predictors:
        q = [x for x in pts if x.predictor == p]
        out[p] = RiskAwareResult(p, selected[p], sel[p], val_w[p], val_a[p], q[0], q[1:],
                                 confirmed[p])
    return out


def cost_components(a: Sequence[EpisodeRecord], b: Sequence[EpisodeRecord],
                    costs: Costs) -> dict[str, float]:
    """The mean per-episode cost difference ``a - b`` split into its terms (unsafe outcomes,
    wave-offs, bolters, time, exhausted budgets); they add up to the expected-cost difference."""
    n = len(a)
    if n == 0 or len(b) != n:
        raise ValueError("cost_components needs two equally long, non-empty episode lists")

    def mean(f: Any, eps: Sequence[EpisodeRecord]) -> float:
        return sum(f(e) for e in eps) / n

    terms = {
        "unsafe": (costs.c_unsafe, lambda e: float(e.unsafe)),
        "wave-offs": (costs.c_waveoff, lambda e: float(e.n_wave_offs)),
        "bolters": (costs.c_bolter, lambda e: float(e.n_bolters)),
        "time": (costs.c_time, lambda e: float(e.elapsed_s)),
        "budget exhausted": (costs.c_budget, lambda e: float(e.budget_exhausted)),
    }
    return {k: c * (mean(f, a) - mean(f, b)) for k, (c, f) in terms.items()}
