"""The forecast part of rotorcraft observations: from the scenario's scaled tables (cached mode)
or forecast step by step by the shared :class:`deck_env.forecasts.LiveForecaster` (live mode,
the same arithmetic on the same measured record, ``scenario.measured``, so both give identical
observations)."""

from __future__ import annotations

import numpy as np

from deck_env.forecasts import LiveForecaster, PredictorForecasts
from deck_env.observation import ObservationLayout
from deck_env.rotorcraft.scenario import RotorcraftScenario, record_spec
from deck_env.rotorcraft.tables import RotorcraftSpec

__all__ = ["ForecastRows", "RotorcraftObserver"]

#: ``(fc_lead (4 L,), pred (J, 6), abort (J, 1), quiescent (2,), fit_rmse (1,))``, scaled.
ForecastRows = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class RotorcraftObserver:
    """Scaled forecast rows of a decision time (:meth:`rows`)."""

    def __init__(self, layout: ObservationLayout, spec: RotorcraftSpec,
                 source: PredictorForecasts | None = None) -> None:
        self.layout, self.spec, self.source = layout, spec, source
        self.forecaster: LiveForecaster | None = None
        lay = layout
        self._blocks = (lay.block("fc_z_lead", "fc_pitch_lead"),
                        lay.block("pred_time_to_touchdown", "pred_secure_pitch"),
                        lay.slices["pred_abort_clearance"],
                        lay.block("fc_quiescent_s", "fc_next_quiescent_s"),
                        lay.slices["fit_rmse"])

    def start(self, scenario: RotorcraftScenario) -> None:
        """Called when an episode starts on ``scenario``."""
        if self.source is None:
            return
        f = self.forecaster
        if f is None or f.record is not scenario.measured:  # the predictor sees the sensor
            # the tables of the record's own hover (its scenario's model)
            spec = record_spec(self.spec, scenario.hover_height_m)
            self.forecaster = LiveForecaster(scenario.measured, self.source, spec,
                                             scenario.grid)

    def rows(self, scenario: RotorcraftScenario, k: int) -> ForecastRows:
        """The scaled forecast rows at grid index ``k``."""
        if self.source is None:
            t = scenario.observed
            i = k - scenario.grid.k_first
            return t.fc_lead[i], t.pred[i], t.abort[i], t.quiescent[i], t.fit_rmse[i]
        assert self.forecaster is not None, "start() first"
        row = self.forecaster.row(k)
        b, lay = self._blocks, self.layout
        return (lay.scale_clip(row.fc_lead.reshape(-1), b[0]), lay.scale_clip(row.pred, b[1]),
                lay.scale_clip(row.abort[:, None], b[2]), lay.scale_clip(row.quiescent, b[3]),
                lay.scale_clip(np.reshape(row.fit_rmse, 1), b[4]))
