"""Observation layout of DeckLanding: field names, index slices, scales and physical bounds.

Each field has a physical unit, a physical clip range ``[low, high]`` and a ``scale``; the flat
observation holds ``clip(value, low, high) / scale`` as float32, so typical values are of order
one and the ``Box`` bounds ``low / scale``, ``high / scale`` are finite and honest (values outside
the clip range are clipped, never wrapped). :meth:`ObservationLayout.decode` undoes the scaling,
so agents work in physical units.
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

#: Default lead times of the ``fc_z_lead`` vector [s]: across the 1.5-12.5 s decision window of
#: automatic carrier landing (facts, "Automatic carrier landing timing") and out to 15 s.
DEFAULT_LEAD_TIMES_S: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0)


@dataclasses.dataclass(frozen=True)
class ObsField:
    """One named block of the observation (``size`` 1 for scalars)."""

    name: str
    size: int
    scale: float
    low: float
    high: float
    unit: str
    description: str


class ObservationLayout:
    """Ordered fields of the flat observation vector.

    Attributes: ``names`` (ordered), ``fields``, ``slices`` (name -> slice), ``size``, ``scales``
    (per-element float64 array), ``low``/``high`` (per-element physical clip range),
    ``lead_times_s`` (lead times of ``fc_z_lead``).
    """

    def __init__(self, fields: Sequence[ObsField], lead_times_s: Sequence[float]) -> None:
        names = [f.name for f in fields]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate observation field names in {names}")
        self.fields: tuple[ObsField, ...] = tuple(fields)
        self.names: tuple[str, ...] = tuple(names)
        self.lead_times_s: np.ndarray = np.asarray(lead_times_s, dtype=np.float64)
        self.slices: dict[str, slice] = {}
        start = 0
        for f in self.fields:
            self.slices[f.name] = slice(start, start + f.size)
            start += f.size
        self.size: int = start
        self.scales = np.concatenate([np.full(f.size, f.scale) for f in self.fields])
        self.low = np.concatenate([np.full(f.size, f.low) for f in self.fields])
        self.high = np.concatenate([np.full(f.size, f.high) for f in self.fields])
        self._by_name = {f.name: f for f in self.fields}
        #: (low, high, scales) of the blocks :meth:`scale_clip` has been asked for
        self._bounds: dict[tuple[Any, Any, Any] | None, tuple[np.ndarray, ...]] = {}

    def __repr__(self) -> str:
        return f"ObservationLayout(size={self.size}, names={self.names})"

    def field(self, name: str) -> ObsField:
        try:
            return self._by_name[name]
        except KeyError:
            raise ValueError(f"unknown observation field {name!r}; known: {self.names}") from None

    def block(self, first: str, last: str | None = None) -> slice:
        """The slice spanning the fields ``first`` to ``last`` (inclusive, in layout order)."""
        a, b = self.slices[self.field(first).name], self.slices[self.field(last or first).name]
        if b.stop < a.start:
            raise ValueError(f"field {last!r} comes before {first!r} in the layout")
        return slice(a.start, b.stop)

    def index(self, name: str) -> int | slice:
        """Index of a scalar field (an ``int``) or the slice of a vector field."""
        f = self.field(name)
        s = self.slices[name]
        return s.start if f.size == 1 else s

    # ------------------------------------------------------------------ spaces
    def box(self) -> spaces.Box:
        """The flat ``Box(float32)`` space."""
        return spaces.Box(
            low=(self.low / self.scales).astype(np.float32),
            high=(self.high / self.scales).astype(np.float32),
            dtype=np.float32,
        )

    def dict_space(self) -> spaces.Dict:
        """A ``Dict`` space with one 1-D ``Box(float32)`` per field (scalars have shape (1,)),
        in the layout's order (an ``OrderedDict``: a plain dict would be sorted by Gymnasium),
        so ``gymnasium.wrappers.FlattenObservation`` gives exactly the flat observation."""
        out: OrderedDict[str, spaces.Box] = OrderedDict()
        for f in self.fields:
            s = self.slices[f.name]
            out[f.name] = spaces.Box(
                low=(self.low[s] / self.scales[s]).astype(np.float32),
                high=(self.high[s] / self.scales[s]).astype(np.float32),
                dtype=np.float32,
            )
        return spaces.Dict(out)

    # ------------------------------------------------------------------ conversion
    def scale_clip(self, physical: np.ndarray, sl: slice | None = None) -> np.ndarray:
        """Physical flat vector (or batch of them) -> clipped, scaled float32 observation.

        With ``sl`` (e.g. :meth:`block`), ``physical`` holds only those elements (last axis).
        """
        key = None if sl is None else (sl.start, sl.stop, sl.step)
        bounds = self._bounds.get(key)
        if bounds is None:  # the bounds of a block, sliced once
            sl = slice(None) if sl is None else sl
            bounds = self._bounds[key] = (self.low[sl], self.high[sl], self.scales[sl])
        low, high, scales = bounds
        return (np.minimum(np.maximum(physical, low), high) / scales).astype(np.float32)

    def encode(self, values: Mapping[str, Any]) -> np.ndarray:
        """Dictionary of physical values (every field) -> flat float32 observation."""
        missing = [n for n in self.names if n not in values]
        if missing:
            raise ValueError(f"missing observation fields {missing}")
        flat = np.empty(self.size, dtype=np.float64)
        for name in self.names:
            flat[self.slices[name]] = values[name]
        return self.scale_clip(flat)

    def to_dict(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """Flat (scaled) observation -> ``Dict``-space observation (scaled float32 arrays)."""
        obs = np.asarray(obs, dtype=np.float32)
        return {n: obs[..., self.slices[n]].copy() for n in self.names}

    def decode(self, obs: np.ndarray | Mapping[str, Any]) -> dict[str, float | np.ndarray]:
        """Scaled observation (flat, a batch ``(..., size)``, or dict) -> physical values.

        Scalar fields of a single flat observation decode to Python floats, vector fields (and
        everything in a batch) to float64 arrays.
        """
        if isinstance(obs, Mapping):
            parts = [np.asarray(obs[n], dtype=np.float64) for n in self.names]
            flat = np.concatenate([p.reshape(p.shape[:-1] + (-1,)) for p in parts], axis=-1)
        else:
            flat = np.asarray(obs, dtype=np.float64)
        if flat.shape[-1] != self.size:
            raise ValueError(
                f"observation has {flat.shape[-1]} elements, the layout has {self.size}"
            )
        phys = flat * self.scales
        out: dict[str, float | np.ndarray] = {}
        for f in self.fields:
            v = phys[..., self.slices[f.name]]
            if f.size == 1:
                v = v[..., 0]
                out[f.name] = float(v) if v.ndim == 0 else v
            else:
                out[f.name] = v
        return out

    def markdown_table(self) -> str:
        """The index layout as a Markdown table (for docs)."""
        rows = [
            "| Index | Name | Unit | Scale | Clip range | Description |",
            "|---|---|---|---|---|---|",
        ]
        for f in self.fields:
            s = self.slices[f.name]
            idx = str(s.start) if f.size == 1 else f"{s.start}-{s.stop - 1}"
            rows.append(
                f"| {idx} | `{f.name}` | {f.unit} | {f.scale:g} | [{f.low:.4g}, {f.high:.4g}] | "
                f"{f.description} |"
            )
        return "\n".join(rows)


def build_layout(
    *,
    groove_time_s: float,
    late_s: float,
    approach_budget: int,
    lead_times_s: Sequence[float],
    closure_speed: float,
    intervals: bool = False,
    coverage: float = 0.9,
) -> ObservationLayout:
    """The DeckLanding layout (field order and names: the env's observation table); with
    ``intervals`` (``forecast_intervals=True``) four fields follow ``fit_rmse``: the half-widths
    of the calibrated ``coverage`` intervals of the deck-height forecast and the two risk
    probabilities (:mod:`deck_env.forecasts.uncertainty`)."""
    x_lo = -closure_speed * groove_time_s
    x_hi = closure_speed * late_s
    n_lead = len(lead_times_s)
    F = ObsField
    fields = [
        F("time_to_go", 1, 10.0, -late_s - 1.0, groove_time_s, "s",
          "time to the nominal touchdown"),
        F("approaches_used", 1, 1.0, 0.0, float(approach_budget), "count",
          "approaches ended (wave-offs, bolters)"),
        F("deck_z", 1, 1.0, -20.0, 20.0, "m", "deck height at the target point, now"),
        F("deck_vz", 1, 1.0, -20.0, 20.0, "m/s", "deck vertical velocity (+ up), now"),
        F("deck_roll", 1, 2.0, -45.0, 45.0, "deg", "deck roll, now"),
        F("deck_pitch", 1, 1.0, -20.0, 20.0, "deg", "deck pitch (+ bow down), now"),
        F("glidepath_dev", 1, 1.0, -20.0, 20.0, "m", "aircraft above its glideslope, now"),
        F("glidepath_dev_rate", 1, 1.0, -20.0, 20.0, "m/s", "rate of that deviation (+ up)"),
        F("fc_td_z", 1, 1.0, -20.0, 20.0, "m", "forecast deck height at the nominal touchdown"),
        F("fc_td_vz", 1, 1.0, -20.0, 20.0, "m/s", "forecast deck vertical velocity at it"),
        F("fc_td_roll", 1, 2.0, -45.0, 45.0, "deg", "forecast roll at it"),
        F("fc_td_pitch", 1, 1.0, -20.0, 20.0, "deg", "forecast pitch at it"),
        F("fc_z_lead", n_lead, 1.0, -20.0, 20.0, "m",
          "forecast deck z at `layout.lead_times_s` ahead"),
        F("pred_sink_rate", 1, 4.0, -20.0, 30.0, "m/s",
          "predicted sink rate at touchdown (+ closing)"),
        F("pred_touchdown_x", 1, 20.0, x_lo, x_hi, "m",
          "predicted touchdown x from target (+ fwd)"),
        F("pred_ramp_clearance", 1, 2.0, -20.0, 20.0, "m", "predicted hook-to-ramp clearance"),
        F("pred_roll", 1, 2.0, -45.0, 45.0, "deg", "predicted deck roll at touchdown"),
        F("pred_pitch", 1, 1.0, -20.0, 20.0, "deg", "predicted deck pitch at touchdown"),
        F("pred_wave_off_clearance", 1, 5.0, -20.0, 20.0, "m",
          "wave-off now: least hook clearance"),
        # scale for the default fast sine, whose in-sample fit RMSE of the deck height is a few
        # mm (median 2.3 mm, 99th percentile 10 mm in "moderate"); the window mean and
        # persistence report the window's standard deviation (~1 m) instead
        F("fit_rmse", 1, 0.005, 0.0, 20.0, "m",
          "predictor's fit RMSE of the deck height"),
    ]
    if intervals:
        pct = f"{100 * coverage:g} %"
        fields += [
            F("fc_z_lead_halfwidth", n_lead, 1.0, 0.0, 20.0, "m",
              f"{pct} interval half-width of `fc_z_lead`"),
            F("fc_td_z_halfwidth", 1, 1.0, 0.0, 20.0, "m",
              "half-width of that interval of `fc_td_z`"),
            F("p_unsafe", 1, 1.0, 0.0, 1.0, "1",
              "P(landing now is unsafe)"),
            F("p_wave_off_contact", 1, 1.0, 0.0, 1.0, "1",
              "P(a wave-off now meets the deck); 1: none"),
        ]
    return ObservationLayout(fields, lead_times_s)
