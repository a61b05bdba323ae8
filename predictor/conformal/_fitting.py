"""Fitting a calibration (:mod:`predictor.conformal`): a predictor's real-time residuals along
series (:func:`collect_residuals`, a :class:`ResidualSet`) and the quantile tables made from them
(:func:`calibration_from_residuals`)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from predictor._lib.jsonable import to_jsonable
from predictor._lib.rolling_origin import check_stepped_runs, rolling_origin, stepped_origins
from predictor.base import check_fs, check_lead_times, check_positive, check_predictor, check_series
from predictor.conformal._tables import (
    DEFAULT_CALIBRATION_LEADS_S,
    DEFAULT_MAX_LEVELS,
    DEFAULT_SPREAD_FLOOR,
    SCALES,
    USES,
    ConformalCalibration,
    window_spread,
)
from predictor.shrinkage import preferred_window_s


def base_description(base: Any) -> dict[str, Any]:
    """JSON-safe class and hyperparameters of a predictor (what the calibration was made for)."""
    cls = type(base)
    params = base.get_params() if callable(getattr(base, "get_params", None)) else {}
    desc = {"class": f"{cls.__module__}.{cls.__qualname__}", "params": to_jsonable(params)}
    return json.loads(json.dumps(desc, sort_keys=True))


# ------------------------------------------------------------------------------- residuals
@dataclasses.dataclass(frozen=True, eq=False)
class ResidualSet:
    """Real-time forecasts of one predictor along some series, pooled over origins.

    Row ``i`` is one origin: ``predictions[i, j]`` the forecast at ``lead_times_s[j]``,
    ``truth[i, j]`` the series there, ``residuals = truth - predictions``; ``spreads[i]`` and
    ``window_means[i]`` the population std and the mean of the window the forecast was made from;
    ``series_index[i]`` which series, ``origins[i]`` the sample index of the window's last sample;
    ``use`` how the forecasts were made (:data:`~predictor.conformal.USES`: ``"realtime"``, fitted
    once and updated every ``step_s``, or ``"fresh"``, a fresh fit at every origin).
    """

    lead_times_s: np.ndarray
    predictions: np.ndarray
    truth: np.ndarray
    spreads: np.ndarray
    window_means: np.ndarray
    series_index: np.ndarray
    origins: np.ndarray
    window_s: float
    step_s: float
    fs: tuple[float, ...]
    base: dict[str, Any]
    fallbacks: int = 0
    use: str = "realtime"

    @property
    def residuals(self) -> np.ndarray:
        return self.truth - self.predictions

    @property
    def n_origins(self) -> int:
        return int(self.predictions.shape[0])

    def subset(self, rows: Any) -> ResidualSet:
        """The same set restricted to ``rows`` (an index or boolean array)."""
        r = np.asarray(rows)
        return dataclasses.replace(
            self, predictions=self.predictions[r], truth=self.truth[r], spreads=self.spreads[r],
            window_means=self.window_means[r], series_index=self.series_index[r],
            origins=self.origins[r])

    def with_predictions(self, predictions: Any, base: Mapping[str, Any]) -> ResidualSet:
        """The same origins with other forecasts (e.g. a shrunk variant computed from these)."""
        p = np.asarray(predictions, dtype=np.float64)
        if p.shape != self.predictions.shape or not np.all(np.isfinite(p)):
            raise ValueError(f"predictions must be finite with shape {self.predictions.shape}, "
                             f"got {p.shape}")
        return dataclasses.replace(self, predictions=p, base=dict(base))


def _check_leads_for_calibration(lead_times_s: Any) -> np.ndarray:
    lt = check_lead_times(lead_times_s).reshape(-1)
    if lt.size == 0:
        raise ValueError("lead_times_s must not be empty")
    if lt[0] < 0 or np.any(np.diff(lt) <= 0):
        raise ValueError(f"calibration lead_times_s must be >= 0 and strictly increasing, got "
                         f"{lt.tolist()}")
    return lt


def collect_residuals(
    base: Any,
    series: Sequence[Any],
    fs: float | Sequence[float],
    lead_times_s: Iterable[float] = DEFAULT_CALIBRATION_LEADS_S,
    *,
    window_s: float | None = None,
    step_s: float = 0.5,
    start_s: float | Sequence[float | None] | None = None,
    max_duration_s: float | None = None,
    seed: int = 0,
    progress: bool = False,
    use: str = "realtime",
) -> ResidualSet:
    """Run ``base`` along each 1-D series the way it will be used and pool its forecasts.

    Per series, ``use="realtime"`` (the default, the environment's use): fitted (a fresh clone)
    on the window of ``window_s`` seconds (default: the base's ``history_s``, else 50 s;
    :func:`predictor.preferred_window_s`) ending at the first origin, then ``update``-d every
    ``step_s`` seconds (``max(1, round(step_s fs))`` samples) with the new samples, forecasting
    ``lead_times_s`` at every origin. ``use="fresh"``: a fresh clone fitted on the window ending
    at each origin (origins ``step_s`` apart). Origins run from the first full window
    (or from ``start_s`` seconds into the series, one value or one per series; the window may
    reach back before it) to the last one whose longest lead is still in the series;
    ``max_duration_s`` keeps that many seconds of them, from an offset drawn from
    ``numpy.random.default_rng(seed)`` (the only random choice). ``fs``: one rate for all series
    or one per series. ``progress`` shows a tqdm bar over the origins (tqdm imported only then).
    """
    lt = _check_leads_for_calibration(lead_times_s)
    check_predictor(base, "base")
    if use not in USES:
        raise ValueError(f"use must be one of {USES}, got {use!r}")
    items, rates, starts, win_s, step_s = check_stepped_runs(
        "collect_residuals", series, fs,
        preferred_window_s(base) if window_s is None else window_s, step_s, start_s)
    rng = np.random.default_rng(seed)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("p", "t", "s", "m", "i", "o")}
    rates_f: list[float] = []
    fallbacks = 0
    for i, item in enumerate(items):
        f_s = check_fs(rates[i])
        rates_f.append(f_s)
        where = f"series[{i}]"
        y = check_series(item, where, 2)
        window = int(round(win_s * f_s))
        step = max(1, int(round(step_s * f_s)))
        org = stepped_origins(y.size, f_s, window, float(lt[-1]), step, start_s=starts[i],
                              max_duration_s=max_duration_s, rng=rng, where=where)
        iterate = None
        if progress:
            from tqdm.auto import tqdm

            def iterate(it, _i=i, _n=org.size):
                return tqdm(it, desc=f"conformal residuals, series {_i + 1}/{len(items)}",
                            total=_n, leave=False)
        r = rolling_origin(base, y, f_s, win_s, lt, origins=org, iterate=iterate,
                           mode="update" if use == "realtime" else "refit")
        parts["p"].append(r.predictions)
        parts["t"].append(r.truth)
        parts["s"].append(np.array([window_spread(y[o - window + 1 : o + 1]) for o in org]))
        parts["m"].append(r.window_mean)
        parts["i"].append(np.full(org.size, i))
        parts["o"].append(org)
        fallbacks += int(r.fallbacks)
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    return ResidualSet(lead_times_s=lt, predictions=cat["p"], truth=cat["t"], spreads=cat["s"],
                       window_means=cat["m"], series_index=cat["i"], origins=cat["o"],
                       window_s=win_s, step_s=step_s, fs=tuple(rates_f),
                       base=base_description(base), fallbacks=fallbacks, use=use)


# ------------------------------------------------------------------------------- tables
def _quantile_table(values: np.ndarray, max_levels: int) -> tuple[np.ndarray, np.ndarray]:
    """Levels and the inverted-CDF quantile function of each column of ``values`` (n, m):
    ``Q(p) = x_(max(1, ceil(n p)))``; every order statistic when ``n <= max_levels``."""
    n = values.shape[0]
    x = np.sort(values, axis=0)
    k = n if n <= max_levels else int(max_levels)
    j = np.arange(k + 1)
    levels = j / k
    ranks = np.maximum(1, -(-n * j // k))  # ceil(n j / k) in integers
    return levels, np.ascontiguousarray(x[ranks - 1].T)


def calibration_from_residuals(
    rs: ResidualSet,
    scale: str | None = "window_std",
    spread_floor: float = DEFAULT_SPREAD_FLOOR,
    max_levels: int = DEFAULT_MAX_LEVELS,
) -> ConformalCalibration:
    """The :class:`ConformalCalibration` of a :class:`ResidualSet` (see the module docstring)."""
    if scale not in SCALES:
        raise ValueError(f"scale must be one of {SCALES}, got {scale!r}")
    floor = check_positive("spread_floor", spread_floor)
    if isinstance(max_levels, bool) or not isinstance(max_levels, (int, np.integer)) \
            or max_levels < 1:
        raise ValueError(f"max_levels must be an integer >= 1, got {max_levels!r}")
    r = rs.residuals
    if r.shape[0] < 1 or not np.all(np.isfinite(r)):
        raise ValueError("calibration needs at least one origin with finite residuals")
    reference = float(np.median(rs.spreads))
    if scale == "window_std":
        if not reference > 0:
            raise ValueError("scale='window_std' needs calibration windows that vary: the median "
                             "window standard deviation is 0 (use scale=None)")
        min_spread = floor * reference
        z = r / np.maximum(rs.spreads, min_spread)[:, None]
    else:
        min_spread = 0.0
        z = r
    levels, abs_q = _quantile_table(np.abs(z), int(max_levels))
    _, signed_q = _quantile_table(z, int(max_levels))
    return ConformalCalibration(
        lead_times_s=rs.lead_times_s, levels=levels, abs_quantiles=abs_q,
        signed_quantiles=signed_q, n_residuals=int(r.shape[0]), scale=scale,
        min_spread=min_spread, reference_spread=reference, window_s=rs.window_s,
        step_s=rs.step_s, fs=tuple(sorted(set(rs.fs))), base=dict(rs.base),
        n_series=int(np.unique(rs.series_index).size), use=rs.use)
