"""What the benchmark runs: the budget of windows and fits, the channels, the predictors.

The sections follow the seed paper's Section IV (``../shared/reference/sine-summation-paper.md``):
Fig. 10 (fit RMSE against the number of sines), Fig. 11 (prediction RMSE against the prediction
interval), Table I (best number of sines per DOF), Figs. 12-13 (compute time), then skill against
the window mean (``../shared/reference/ship-and-approach-facts.md``: benchmarks report skill, not
RMSE alone) on the synthetic records and on measured roll and pitch.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from predictor import (
    ARPredictor,
    PersistencePredictor,
    SineSummationPredictor,
    WindowMeanPredictor,
)
from predictor.sine_summation import LONG_WINDOW

__all__ = [
    "BOUND",
    "BOUND_MEMORY_S",
    "CALIBRATED_BASES",
    "CALIBRATION_COVERAGES",
    "CALIBRATION_LEADS",
    "CALIBRATION_SHIFTS",
    "CALIBRATION_TARGET",
    "ADAPTIVE_TARGET",
    "CONDITIONS",
    "DOFS",
    "ENV_WINDOW_S",
    "FULL",
    "HAKUSAN_HISTORY_S",
    "LONG_MEAN",
    "MEASURED_CHANNELS",
    "PART_LABELS",
    "PREDICTABILITY_AR_BAND",
    "PREDICTABILITY_HAKUSAN_TOLERANCE",
    "PREDICTABILITY_MIN_BANDWIDTH",
    "PREDICTABILITY_NU_CHANNELS",
    "QUICK",
    "SKILL_CHANNELS",
    "SHRINK_LEADS",
    "SHRUNK_BASES",
    "SKILL_LEADS",
    "SYNTHETIC_CHANNELS",
    "RELIABILITY_NOMINAL",
    "WINDOWS_S",
    "AR_STEP_AFTER_S",
    "AR_STEP_LIMIT_STD",
    "AR_STEP_SCORE_S",
    "AR_STEP_STD",
    "AR_TREND_LEAD_S",
    "AR_TREND_SCORE_S",
    "AR_TREND_STD_PER_100S",
    "ONLINE_ENV_NAMES",
    "ONLINE_PRIORS",
    "ONLINE_SHRINK_LEADS",
    "ONLINE_SUFFIX",
    "Budget",
    "PredictabilityProtocol",
    "calibration_set",
    "fast",
    "longmem_set",
    "measured_parts",
    "paper",
    "predictor_set",
]

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
CONDITIONS = ("low", "moderate", "high")
SKILL_CHANNELS = ("heave", "roll", "pitch", "deck_z")
SKILL_LEADS = tuple(float(x) for x in range(1, 21))
#: The paper's window lengths for Figs. 10-11 [s].
WINDOWS_S = (50.0, 75.0, 100.0, 125.0)

#: ``(channel, quantity)`` every synthetic record must provide: Table I uses the six DOFs'
#: displacement and acceleration, the skill sections ``deck_z`` (a deck point's height).
SYNTHETIC_CHANNELS: tuple[tuple[str, str], ...] = (
    tuple((d, q) for q in ("displacement", "acceleration") for d in DOFS)
    + (("deck_z", "displacement"),)
)
#: ``(channel, quantity)`` the measured record (HAKUSAN) must provide.
MEASURED_CHANNELS: tuple[tuple[str, str], ...] = (("roll", "displacement"),
                                                   ("pitch", "displacement"))


#: Memory [s] of the best achievable linear predictor (sections 7 and 9): the AR's default
#: ``memory_s`` (``predictor/ar.py``).
BOUND_MEMORY_S = 60.0


@dataclasses.dataclass(frozen=True)
class PredictabilityProtocol:
    """Section 9's one protocol for the synthetic and the measured records (issue 19, item 7).

    Every series is sampled at ``fs_hz`` (every k-th sample; ``fs`` must be a whole multiple);
    forecasts from origins that leave ``history_s`` seconds before them (each predictor is fitted
    on that history only) at ``lead_s``; skill ``1 - MSE / MSE`` of the mean of the
    ``reference_window_s`` window ending at the origin. The best linear predictor has
    ``memory_s`` of memory; the spectral bandwidth uses Welch segments of ``welch_segment_s``
    sharing ``welch_overlap`` (:mod:`predictor.benchmark.bandwidth`).

    Origins are ``stride_s`` apart on the synthetic records and ``measured_stride_s`` apart on
    the measured one: the stride sets only how many of the possible origins are averaged (cost
    against sampling error), not what is measured. A 30 min synthetic record leaves 1290 s of
    origins and each condition has two test records, so one origin per 10 s (about a wave
    period, over which 10 s forecast errors stay correlated) is enough and keeps the section
    cheap (each origin is two fits); HAKUSAN's 999 s leave only 490 s of origins, so all of them
    are used.
    """

    fs_hz: float = 1.0
    history_s: float = 500.0
    lead_s: float = 10.0
    reference_window_s: float = 50.0
    memory_s: float = BOUND_MEMORY_S
    stride_s: float = 10.0
    measured_stride_s: float = 1.0
    welch_segment_s: float = 256.0
    welch_overlap: float = 0.5


@dataclasses.dataclass(frozen=True)
class Budget:
    """How many windows/fits each section uses (``QUICK`` is the < 1 minute smoke run).

    ``conditions`` and ``realizations`` name the synthetic records the budget is meant for (the
    caller loads them); the sections use whatever records they are given.
    """

    conditions: tuple[str, ...]
    realizations: tuple[int, ...]
    fig10_windows: int
    fig10_sines: tuple[int, ...]
    fig11_windows: int
    paper_fig11_windows: int
    table_windows_per_record: int
    table_paper: bool
    timing_sines: tuple[int, ...]
    timing_fast_windows: int
    timing_paper_windows: int
    timing_corrected: bool
    case400_paper: bool
    skill_windows_per_record: int
    skill_paper_windows: int
    skill_corrected_windows: int
    realtime_duration_s: float
    paper_update_count: int
    polish_windows: int
    hakusan_paper_windows: int
    #: Section 7 (long-memory AR, shrinkage, bound): which realizations fit the shrinkage weights
    #: (train) and which are scored (test), seconds of real-time origins per scored series and per
    #: training series (``None``: all), and how many 0.5 s steps the AR's costs are timed over.
    train_realizations: tuple[int, ...] = (0, 1, 2)
    test_realizations: tuple[int, ...] = (3, 4)
    longmem_duration_s: float | None = None
    shrink_fit_duration_s: float | None = None
    longmem_timing_updates: int = 400
    #: Section 8 (calibrated intervals): the realizations the conformal tables are calibrated on
    #: (the validation split, ``deck_env.records.SPLITS``; they are kept out of sections 1-7),
    #: and seconds of real-time origins per calibration and per scored series (``None``: all).
    calibration_realizations: tuple[int, ...] = (5, 6)
    calibration_duration_s: float | None = None
    calibration_test_duration_s: float | None = None
    #: Section 9 (predictability, synthetic test records against HAKUSAN): its protocol.
    predictability: PredictabilityProtocol = PredictabilityProtocol()
    #: Section 8, intervals for each use and across seas (``calibration_use``): seconds between
    #: the origins of the fresh fits (calibration and scoring); seconds of origins per series of
    #: the fresh fits and of the across-seas real-time runs, calibration and scoring (``None``:
    #: all).
    calibration_fresh_step_s: float = 5.0
    calibration_fresh_duration_s: float | None = 900.0
    calibration_shift_duration_s: float | None = 900.0
    #: Section 7's AR step and trend rows: how many TEST series per channel (the first test
    #: records, in the order given) the step and the trend are added to.
    ar_guard_series: int = 3
    #: Section 10 (measured motion): the test realizations the caller measures (through the
    #: env's sensor model) and seconds of real-time origins per series (at most
    #: ``longmem_duration_s`` when that is set; ``None``: all).
    noise_realizations: tuple[int, ...] = (3,)
    noise_duration_s: float | None = 600.0

    @property
    def record_realizations(self) -> tuple[int, ...]:
        """Every realization the benchmark needs records of: ``realizations`` and then the
        calibration (validation) ones (what the script and the CLI synthesise)."""
        return tuple(dict.fromkeys(self.realizations + self.calibration_realizations))


FULL = Budget(
    conditions=CONDITIONS, realizations=(0, 1, 2, 3, 4),
    fig10_windows=30, fig10_sines=tuple(range(1, 16)), fig11_windows=50, paper_fig11_windows=8,
    table_windows_per_record=7, table_paper=True,
    timing_sines=(1, 2, 3, 4, 5, 6, 8, 10, 12, 15), timing_fast_windows=20,
    timing_paper_windows=2, timing_corrected=True, case400_paper=True,
    skill_windows_per_record=14, skill_paper_windows=12, skill_corrected_windows=12,
    realtime_duration_s=1800.0, paper_update_count=60, polish_windows=100,
    hakusan_paper_windows=8,
)
QUICK = Budget(
    conditions=("moderate",), realizations=(0, 3),
    fig10_windows=3, fig10_sines=(1, 5, 10, 15), fig11_windows=4, paper_fig11_windows=0,
    table_windows_per_record=2, table_paper=False,
    timing_sines=(1, 5, 10), timing_fast_windows=3, timing_paper_windows=1,
    timing_corrected=False, case400_paper=False,
    skill_windows_per_record=6, skill_paper_windows=1, skill_corrected_windows=0,
    realtime_duration_s=200.0, paper_update_count=3, polish_windows=5,
    hakusan_paper_windows=0,
    train_realizations=(0,), test_realizations=(3,), longmem_duration_s=150.0,
    shrink_fit_duration_s=150.0, longmem_timing_updates=100,
    calibration_realizations=(5,), calibration_duration_s=300.0,
    calibration_test_duration_s=300.0,
    predictability=PredictabilityProtocol(stride_s=20.0, measured_stride_s=2.0),
    calibration_fresh_duration_s=300.0, calibration_shift_duration_s=300.0,
)


#: Section 7: shrinkage weights are fitted at these leads [s] (constant beyond the last).
SHRINK_LEADS = tuple(float(x) for x in range(0, 21))
#: Section 7: the predictors whose shrunk variants are scored.
SHRUNK_BASES = ("sine fast", "sine long", "AR")
#: Section 7 on HAKUSAN (1000 s at 1 Hz; weights fitted on its first 500 s): the window of a
#: predictor that asks for a longer history (assumed: leaves 230 s of fitting origins).
HAKUSAN_HISTORY_S = 250.0
#: Section 7: the environment's window for predictors without ``history_s`` (the paper's 50 s).
ENV_WINDOW_S = 50.0
#: Section 7's row names of the best achievable line and of the AR's own-window mean.
BOUND = "bound (optimal linear, 60 s memory)"
LONG_MEAN = "window mean, AR's history"
#: Sections 7 and 8's parts, in order, and how the report's sentences name them.
PART_LABELS = {"test": "test split", "hakusan": "HAKUSAN 2nd half"}


#: Section 8: leads [s] calibrated and scored; the coverages reported; the nominal coverages of
#: the reliability diagram; the target (nominal, lowest and highest acceptable coverage at every
#: lead, issue 14); the predictors calibrated (each also shrunk, with section 7's weights).
CALIBRATION_LEADS = tuple(float(x) for x in range(1, 16))
CALIBRATION_COVERAGES = (0.5, 0.8, 0.9, 0.95)
RELIABILITY_NOMINAL = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95)
CALIBRATION_TARGET = (0.9, 0.87, 0.93)
CALIBRATED_BASES = ("sine fast", "AR")


def measured_parts(section: Mapping[str, Any]) -> Iterator[tuple[str, str, Mapping[str, Any]]]:
    """``(key, label, part)`` of each part of section 7's or 8's results that was measured (an
    absent or skipped part is passed over), in :data:`PART_LABELS`' order."""
    for key, label in PART_LABELS.items():
        part = section.get(key, {"skipped": "absent"})
        if "skipped" not in part:
            yield key, label, part


#: Section 9's targets (issue 19, item 7): the default AR's 10 s skill on ``deck_z`` in the
#: moderate and high test records within this band (the report's main protocol, section 7); the
#: spectral bandwidth of these channels at least this in every test record; the best linear 10 s
#: skill of every condition within this of HAKUSAN's, per measured channel.
PREDICTABILITY_AR_BAND = (0.30, 0.65)
PREDICTABILITY_NU_CHANNELS = ("heave", "pitch", "deck_z")
PREDICTABILITY_MIN_BANDWIDTH = 0.25
PREDICTABILITY_HAKUSAN_TOLERANCE = 0.2


def calibration_set() -> dict[str, tuple[Callable[[], Any], float | None]]:
    """Section 8's predictors and the window each gets [s] (``None``: its ``history_s``)."""
    return {
        "sine fast": (lambda: SineSummationPredictor(), ENV_WINDOW_S),
        "AR": (lambda: ARPredictor(), None),
    }


def longmem_set() -> dict[str, tuple[Callable[[], Any], float | None]]:
    """Section 7's predictors and the window each gets [s] (``None``: its ``history_s``)."""
    return {
        "sine fast": (lambda: SineSummationPredictor(), ENV_WINDOW_S),
        # the long-window configuration on its own history (issue 24 item 3; env "sine-long")
        "sine long": (lambda: SineSummationPredictor(**LONG_WINDOW), None),
        "AR, 50 s window": (lambda: ARPredictor(), ENV_WINDOW_S),
        "AR": (lambda: ARPredictor(), None),
    }


def paper(n: int, corrected: bool = False) -> SineSummationPredictor:
    """Paper mode with a fixed number of sines (the paper's Figs. 10-13 and Table I vary n)."""
    return SineSummationPredictor(
        n_sines=n, mode="paper", rmse_tol=0.0,
        paper_guess="corrected" if corrected else "as_written",
    )


def fast(n: int = 10, **kw: Any) -> SineSummationPredictor:
    """Fast mode with a fixed number of sines (``rmse_tol=0``: no early stop)."""
    return SineSummationPredictor(n_sines=n, mode="fast", rmse_tol=0.0, **kw)


def predictor_set() -> dict[str, Callable[[], Any]]:
    """The predictors compared by skill (the env's names where they exist)."""
    return {
        "sine fast": lambda: SineSummationPredictor(),
        "sine paper": lambda: paper(10),
        "sine paper (corrected guesses)": lambda: paper(10, corrected=True),
        "AR": lambda: ARPredictor(),
        "window mean": lambda: WindowMeanPredictor(),
        "persistence": lambda: PersistencePredictor(),
    }


#: Section 7's online shrinkage rows (``shrunk X, online``): ``ShrunkPredictor(X, leads,
#: decaying_prior(leads, decay_s), online=True, prior_origins=n0)`` as the environment
#: configures it for records without a train split (``deck_env/forecasts/shrinkage.py``:
#: ``SHRINK_LEADS_S``, ``ONLINE_PRIORS``, keyed there by the env's names, ``ONLINE_ENV_NAMES``;
#: ``Shrinkage.online``). ``predictor/`` does not import ``deck_env``, so the numbers are
#: repeated here; a test checks they agree.
ONLINE_SHRINK_LEADS = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0)
ONLINE_PRIORS: dict[str, tuple[float | None, float]] = {
    "sine fast": (8.0, 20.0), "sine long": (8.0, 120.0), "AR": (None, 120.0)}
ONLINE_ENV_NAMES = {"sine fast": "sine", "sine long": "sine-long", "AR": "ar"}
#: How section 7 names a shrunk row with online weights: ``f"shrunk {base}{ONLINE_SUFFIX}"``.
ONLINE_SUFFIX = ", online"

#: Section 7's AR step and trend rows (issue 24, item 1): a level step of ``AR_STEP_STD`` pre-step
#: standard deviations (both signs) ``AR_STEP_AFTER_S`` after the fit window ends, the forecast
#: error scored over the ``AR_STEP_SCORE_S`` seconds of origins from the step on, the target
#: ``AR_STEP_LIMIT_STD`` at every lead; a trend of ``AR_TREND_STD_PER_100S`` standard deviations
#: per 100 s, the skill at ``AR_TREND_LEAD_S`` over ``AR_TREND_SCORE_S`` seconds of origins after
#: the fit window (the issue's targets; the scored spans are *assumed*, as in
#: ``tests/predictor/test_ar.py``).
AR_STEP_STD = 2.0
AR_STEP_AFTER_S = 20.0
AR_STEP_SCORE_S = 50.0
AR_STEP_LIMIT_STD = 3.0
AR_TREND_STD_PER_100S = 1.0
AR_TREND_LEAD_S = 10.0
AR_TREND_SCORE_S = 100.0


#: Section 8, adaptive intervals across seas (issue 24): ``(calibrated on, used on)`` conditions
#: (a calibration on the first's validation records used on the second's test records), and the
#: target (nominal, lowest and highest acceptable coverage at every lead).
CALIBRATION_SHIFTS: tuple[tuple[str, str], ...] = (("low", "high"), ("high", "low"))
ADAPTIVE_TARGET = (0.9, 0.85, 0.95)
