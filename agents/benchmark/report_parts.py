"""What every report section shares (:mod:`agents.benchmark.reports`,
:mod:`agents.benchmark.risk_report`, :mod:`agents.benchmark.resolution_report`): which env a
benchmark ran, the predictors' labels, a threshold setting in words, a point's figures and the
saving of a plot."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from agents.metrics import metric

PREDICTOR_LABELS: dict[str, str] = {
    "sine": "sine (fast, shrunk)",
    "sine-raw": "sine (fast)",
    "sine-paper": "sine (paper, as written)",
    "sine-long": "sine (long window, shrunk)",
    "ar": "AR (shrunk)",
    "ar-raw": "AR",
    "mean": "window mean",
    "persistence": "persistence",
    "none": "none (current state)",
    "oracle": "oracle (true future)",
}


def is_rotorcraft(bench: Any) -> bool:
    """The benchmark ran on the rotorcraft env (no decision window; Energy Index baseline)."""
    from deck_env import ROTORCRAFT_ENV_ID

    return bench.settings.get("env_id") == ROTORCRAFT_ENV_ID


def label(pred: str) -> str:
    """A predictor's name in reports (:data:`PREDICTOR_LABELS`, else the name itself)."""
    return PREDICTOR_LABELS.get(pred, pred)


def setting(params: Mapping[str, Any], window: bool = True) -> str:
    """A threshold setting, e.g. ``"margin 0.1, window 5 s"`` (``window=False``: the margin
    alone, for the rotorcraft env, which has no decision window)."""
    from agents.baselines import DEFAULT_DECISION_WINDOW_S, DEFAULT_MARGIN

    margin = params.get("margin", DEFAULT_MARGIN)
    if not window:
        return f"margin {margin:g}"
    window_s = params.get("decision_window_s", DEFAULT_DECISION_WINDOW_S)
    return f"margin {margin:g}, window {window_s:g} s"


def cost(point: Any) -> Any:
    """A point's expected cost (an :class:`agents.stats.Estimate`)."""
    return point.summary["expected_cost"]


def x_value(point: Any, key: str) -> float:
    """A point's rate on a trade-off plot's axis in its display unit (:mod:`agents.metrics`,
    percent): ``"wave_off_rate"`` (a detail) or a summary key."""
    if key == "wave_off_rate":
        return metric(key).shown(point.details["wave_off_rate"].value)
    return metric(key).shown(point.summary[key].value)


def unsafe_shown(point: Any) -> tuple[float, float, float]:
    """A point's unsafe landings per episode and its 95 % interval in the display unit (the
    trade-off plots' y axis)."""
    m, r = metric("unsafe_landing_rate"), point.summary["unsafe_landing_rate"]
    return m.shown(r.value), m.shown(r.low), m.shown(r.high)


#: The trade-off plots' x axes (keys of :func:`x_value`, :mod:`agents.metrics`).
TRADEOFF_AXES: tuple[str, ...] = ("wave_off_rate", "missed_opportunity_rate")


def subplots(*args: Any, **kwargs: Any) -> tuple[Any, Any]:
    """``matplotlib.pyplot.subplots`` on the Agg backend (files, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def tradeoff_figure(draw: Callable[[Any, str], None], oracle: Any, title: str,
                    path: str | os.PathLike, metadata: Mapping[str, str] | None = None) -> Path:
    """The unsafe-landing rate against each of :data:`TRADEOFF_AXES`, side by side:
    ``draw(ax, key)`` draws a panel's curves, the oracle agent (unless None) is a star."""
    fig, axes = subplots(1, 2, figsize=(12, 4.8), sharey=True)
    for ax, key in zip(axes, TRADEOFF_AXES, strict=True):
        draw(ax, key)
        if oracle is not None:
            ax.plot([x_value(oracle, key)], [unsafe_shown(oracle)[0]], "k*", ms=12,
                    label="oracle agent")
        ax.set_xlabel(metric(key).heading)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(metric("unsafe_landing_rate").heading)
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    return save_figure(fig, path, metadata)


def save_figure(fig: Any, path: str | os.PathLike,
                metadata: Mapping[str, str] | None = None) -> Path:
    """Lay ``fig`` out tight and write it atomically as a PNG (110 dpi, ``metadata`` in its text
    chunks); close it."""
    import matplotlib.pyplot as plt

    from predictor._lib.atomic_io import atomic_path

    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, metadata=dict(metadata or {}))
    plt.close(fig)
    return Path(path)
