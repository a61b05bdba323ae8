"""The risk-aware agent in the decisions benchmark (issue 14): the same protocol as the threshold
agents (:mod:`agents.benchmark.decisions`), so the two are compared on the same predictor and
episodes.

1. **Selection, on the validation split**: per predictor the
   :class:`~agents.risk_aware.RiskAwareAgent`'s decision window is swept at the default
   ``alpha``, then ``alpha`` at the window found; the cheapest setting is selected.
2. **Report, on the test split**: the selected setting and the ``alpha`` (trade-off) curve at the
   selected window, on the test seeds the threshold rows use.

The env runs with ``forecast_intervals=True``: each predictor's forecast error is calibrated on
the validation records of the condition (``deck_env.forecasts.uncertainty``), which the test
split never touches.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from agents.benchmark.sweep import SweepPoint, cheapest, evaluate_grid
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


def run_risk_aware(predictors: Sequence[str], *, windows: Sequence[float],
                   val_seeds: list[int], test_seeds: list[int],
                   env_kwargs: Mapping[str, Any] | None = None,
                   alphas: Sequence[float] = DEFAULT_ALPHAS, costs: Costs | None = None,
                   n_jobs: int = 1, progress: bool = True, n_boot: int = 1000,
                   envs: EnvCache | None = None) -> dict[str, RiskAwareResult]:
    """Select on validation, report on test (module docstring), per predictor; the envs from
    ``envs`` when given (:class:`agents.evaluation.EnvCache`)."""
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
    selected = {p: {"alpha": float(q.params["alpha"]),
                    "decision_window_s": float(q.params["decision_window_s"])}
                for p, q in sel.items()}
    specs = []
    for p in predictors:
        specs.append((p, "selected", math.nan, dict(selected[p])))
        specs += [(p, "alpha", a, {"alpha": a,
                                   "decision_window_s": selected[p]["decision_window_s"]})
                  for a in alphas]
    pts = grid(specs, "test", test_seeds, "test")
    out = {}
    for p in predictors:
        q = [x for x in pts if x.predictor == p]
        out[p] = RiskAwareResult(p, selected[p], sel[p], val_w[p], val_a[p], q[0], q[1:])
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
