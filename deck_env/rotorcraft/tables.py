"""The rotorcraft env's table spec and forecast tables.

The shared machinery (:mod:`deck_env.forecasts`: the tracker, :func:`~deck_env.forecasts.
compute_tables`, live mode and the disk cache) forecasts the deck at the landing spot at every
decision time ``t_k`` on the leads of :attr:`RotorcraftSpec.lead_grid` (0 to the longest descent
and its securing window) and calls :meth:`RotorcraftSpec.derive`, which gives, per decision
time (and, where the aircraft's own state matters, per descent step ``j``: the land-now call
``j`` decision steps ago; ``j = 0`` is a call now, from the hover):

- ``fc_lead[k]`` ``(4, L)``: forecast deck z, vz, roll, pitch at the layout's lead times;
- ``pred[k, j]`` ``(6,)``: the contact model (:func:`deck_env.rotorcraft.physics.
  solve_contact`) on the forecast for continuing the descent (for ``j = 0``: a call now):
  time to touchdown from now [s], relative sink rate [m/s], roll and pitch at touchdown [deg],
  largest ``|roll|`` and ``|pitch|`` over the securing window after it [deg]; without a
  forecast contact within the search, the values at its end;
- ``abort[k, j]``: an abort called now, on the forecast: the least clearance of the aircraft
  over the deck until it is back at the hover height [m] (<= 0: the forecast says it touches
  down); 0 for ``j = 0`` (no descent to abort);
- ``quiescent[k]`` ``(2,)``: the forecast time the deck stays within the touchdown limits
  from now (a contact at the descent rate would be within them:
  :func:`~deck_env.rotorcraft.physics.within_limits`; 0 if it is not now), and the forecast
  time until it is next within them (0 if it is now); both capped at the lead grid's end;
- ``fit_rmse[k]``: the predictor's fit RMSE of the deck height.

The table kind and its parameters are part of the cache key (:meth:`RotorcraftSpec.key_dict`),
and this module is a code root of the cache's code version (:attr:`RotorcraftSpec.code_roots`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from deck_env.approach import LandingGeometry
from deck_env.forecasts.tables import TableSet, interp_rows
from deck_env.grid import DecisionGrid
from deck_env.rotorcraft.physics import (
    RotorcraftLimits,
    RotorcraftModel,
    abort_path,
    descent_path,
    solve_contact,
    within_limits,
)
from predictor._lib.jsonable import to_jsonable

__all__ = ["PRED_NAMES", "ROTORCRAFT_TABLE_NAMES", "RotorcraftSpec", "RotorcraftTables"]

#: The arrays of :class:`RotorcraftTables`, in order.
ROTORCRAFT_TABLE_NAMES: tuple[str, ...] = ("fc_lead", "pred", "abort", "quiescent", "fit_rmse")
#: The quantities of ``pred[k, j]``, in order.
PRED_NAMES: tuple[str, ...] = ("time_to_touchdown", "sink_rate", "roll", "pitch", "secure_roll",
                               "secure_pitch")
#: float64 arrays alive at once per element of a derived chunk (an approximation for
#: :meth:`RotorcraftSpec.memory_estimate`).
_SOLVE_ARRAYS = 24
_CHUNK = 64


@dataclasses.dataclass(frozen=True)
class RotorcraftSpec:
    """Everything the rotorcraft tables depend on besides the record and the forecast source
    (a :class:`deck_env.grid.TableSpec`)."""

    window_s: float
    channels: str
    forecast_dt: float
    lead_times_s: tuple[float, ...]
    decision_dt: float
    geometry: LandingGeometry
    model: RotorcraftModel
    limits: RotorcraftLimits
    update_every: int = 1
    history_s: float | None = None

    code_roots: ClassVar[tuple[str, ...]] = ("deck_env.forecasts", "deck_env.rotorcraft.tables")

    @property
    def history(self) -> float:
        return max(self.window_s, self.history_s or 0.0)

    @property
    def n_approach_steps(self) -> int:
        """Decision steps of the approach: the first hover decision is at this step."""
        return int(math.ceil(self.model.approach_time_s / self.decision_dt - 1e-9))

    @property
    def episode_s(self) -> float:
        """Record time one recovery needs after its start [s]: the approach, the hover budget,
        the longest descent and the longer of its securing window and the longest abort."""
        m = self.model
        return (self.n_approach_steps * self.decision_dt + m.hover_budget_s + m.search_s
                + max(m.securing_s, m.abort_return_s) + self.decision_dt)

    @property
    def n_steps(self) -> int:
        return int(math.ceil(self.episode_s / self.decision_dt - 1e-9)) + 1

    @property
    def episode_text(self) -> str:
        m = self.model
        return (f"one recovery ({m.approach_time_s:g} s approach + {m.hover_budget_s:g} s "
                f"hover budget + {m.search_s:.1f} s longest descent + "
                f"{max(m.securing_s, m.abort_return_s):.1f} s securing or abort)")

    @property
    def n_descent_steps(self) -> int:
        """``J``: descent steps of the tables (``j = 0`` the call, to the end of the search)."""
        return int(math.ceil(self.model.search_s / self.decision_dt - 1e-9)) + 1

    @property
    def horizon_s(self) -> float:
        """The last lead the tables need [s]: the search, its securing window, the lead times."""
        m = self.model
        return max(m.search_s + m.securing_s, max(self.lead_times_s, default=0.0))

    @property
    def n_leads(self) -> int:
        """``len(lead_grid)`` (counted, nothing allocated)."""
        return int(math.ceil(self.horizon_s / self.forecast_dt - 1e-9)) + 2

    @property
    def lead_grid(self) -> np.ndarray:
        return self.forecast_dt * np.arange(self.n_leads)

    @property
    def tables_type(self) -> type:
        return RotorcraftTables

    def key_dict(self) -> dict[str, Any]:
        g = self.geometry
        return {
            "kind": "rotorcraft",
            "window_s": self.window_s,
            "history_s": self.history,
            "channels": self.channels,
            "forecast_dt": self.forecast_dt,
            "lead_times_s": list(self.lead_times_s),
            "decision_dt": self.decision_dt,
            "spot": [g.target_x, g.target_y],
            "model": to_jsonable(self.model),
            "limits": to_jsonable(self.limits),
            "update_every": int(self.update_every),
        }

    def derive(self, deck: np.ndarray) -> dict[str, np.ndarray]:
        """The tables but ``fit_rmse`` from deck forecasts ``deck[m, 5, n_f]`` (z, vz, roll,
        pitch, pitch rate at the spot, on :attr:`lead_grid`)."""
        return derive_rotorcraft_tables(deck, self)

    def memory_estimate(self, grids: list[DecisionGrid], live: bool = False) -> int:
        """Approximate peak bytes: the scenario's resident tables (current state, land-now
        truth, float32 tables and their scaled copy unless ``live``) plus the larger transient
        of the truth solve (in chunks) and, unless ``live``, the deck forecasts and a derived
        chunk."""
        J, L, n_f = self.n_descent_steps, len(self.lead_times_s), self.n_leads
        resident = peak = 0
        for g in grids:
            n_row = int(math.ceil((self.model.search_s + self.model.securing_s) * g.fs)) + 2
            resident += g.n_k * (6 + 12) * 8
            transient = min(512, g.n_k) * n_row * 8 * _SOLVE_ARRAYS
            if not live:
                resident += 2 * g.n_k * (4 * L + 7 * J + 3) * 4
                transient = max(transient, g.n_k * 5 * n_f * 8
                                + min(_CHUNK, g.n_k) * J * n_f * 8 * _SOLVE_ARRAYS)
            peak = max(peak, transient)
        return resident + peak


@dataclasses.dataclass(frozen=True)
class RotorcraftTables(TableSet):
    """The rotorcraft forecast tables of one record (float32, physical units): ``fc_lead (n_k,
    4, L)``, ``pred (n_k, J, 6)``, ``abort (n_k, J)``, ``quiescent (n_k, 2)``, ``fit_rmse
    (n_k,)`` (module docstring)."""

    fc_lead: np.ndarray
    pred: np.ndarray
    abort: np.ndarray
    quiescent: np.ndarray
    fit_rmse: np.ndarray

    NAMES: ClassVar[tuple[str, ...]] = ROTORCRAFT_TABLE_NAMES

    @staticmethod
    def shapes(spec: RotorcraftSpec, grid: DecisionGrid) -> dict[str, tuple[int, ...]]:
        J, L = spec.n_descent_steps, len(spec.lead_times_s)
        return {"fc_lead": (grid.n_k, 4, L), "pred": (grid.n_k, J, len(PRED_NAMES)),
                "abort": (grid.n_k, J), "quiescent": (grid.n_k, 2), "fit_rmse": (grid.n_k,)}


def _first_time(flags: np.ndarray, leads: np.ndarray) -> np.ndarray:
    """The lead of each row's first True (the last lead if none)."""
    has = flags.any(axis=1)
    return np.where(has, leads[np.argmax(flags, axis=1)], leads[-1])


def derive_rotorcraft_tables(deck: np.ndarray, spec: RotorcraftSpec) -> dict[str, np.ndarray]:
    """See :meth:`RotorcraftSpec.derive` and the module docstring."""
    model, limits = spec.model, spec.limits
    m = deck.shape[0]
    leads = spec.lead_grid
    n_f = leads.shape[0]
    fdt = spec.forecast_dt
    fc_lead = interp_rows(deck[:, :4, :], fdt, np.asarray(spec.lead_times_s))  # (m, 4, L)

    J = spec.n_descent_steps
    elapsed = spec.decision_dt * np.arange(J)  # (J,)
    rows = m * J
    d = np.broadcast_to(leads[None, :], (rows, n_f))
    e = np.broadcast_to(elapsed[None, :], (m, J)).reshape(rows, 1)
    height, sink = descent_path(d, model, e)
    z, vz, roll, pitch = (np.broadcast_to(deck[:, i, None, :], (m, J, n_f)).reshape(rows, n_f)
                          for i in range(4))
    d_max = np.maximum(model.search_s - e[:, 0], 0.0)
    td = solve_contact(d, z, vz, roll, pitch, height, sink, d_min=0.0, d_max=d_max,
                       securing_s=model.securing_s, clearance=False)
    pred = np.stack([td.d, td.sink_rate, td.roll, td.pitch, td.secure_roll, td.secure_pitch],
                    axis=-1).reshape(m, J, len(PRED_NAMES))

    # an abort called now at descent steps j >= 1, on the leads it can last
    n_ab = min(n_f, int(math.ceil(model.abort_return_s / fdt - 1e-9)) + 3)
    sub = (slice(None), slice(1, None), slice(0, n_ab))

    def part(a: np.ndarray) -> np.ndarray:
        return a.reshape(m, J, n_f)[sub].reshape(m * (J - 1), n_ab)

    d_ab = part(d)
    h_ab, s_ab, d_back = abort_path(d_ab, part(height), part(sink), model)
    ab = solve_contact(d_ab, part(z), part(vz), part(roll), part(pitch), h_ab, s_ab, d_min=0.0,
                       d_max=np.minimum(d_back, leads[n_ab - 1]))
    abort = np.zeros((m, J))
    abort[:, 1:] = ab.min_clearance.reshape(m, J - 1)

    ok = within_limits(deck[:, 1, :], deck[:, 2, :], deck[:, 3, :], limits, model.descent_rate)
    stays = np.where(ok[:, 0], _first_time(~ok, leads), 0.0)
    next_in = np.where(ok[:, 0], 0.0, _first_time(ok, leads))
    return {"fc_lead": fc_lead, "pred": pred, "abort": abort,
            "quiescent": np.stack([stays, next_in], axis=-1)}
