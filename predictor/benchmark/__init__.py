"""The predictor benchmark (``scripts/benchmark_predictor.py`` -> ``docs/benchmarks/predictor.md``).

Reproduces, in kind, the seed paper's Section IV (``../shared/reference/sine-summation-paper.md``)
and measures where the sine summation wins and loses against AR, the window mean and persistence
(``../shared/reference/ship-and-approach-facts.md``: benchmarks report skill, not RMSE alone):

1. Fig. 10: fit nondimensional RMSE against the number of sines, 50/75/100/125 s windows;
2. Fig. 11: prediction nondimensional RMSE over the prediction interval against its length;
3. Table I: six DOFs, 50 s window, 15 s horizon, best of 1-10 sines, on acceleration (as the
   paper) and displacement; the paper's protocol (one window) and medians over many windows;
4. Figs. 12-13: start-up and real-time compute time against the number of sines, paper and
   fast mode side by side, and the paper's 400 s / 15 sines / 20 s case;
5. skill ``1 - RMSE / RMSE(window mean)`` against lead (1-20 s) of every predictor on heave,
   roll, pitch and a deck point's height, also in real-time (``update``) operation;
6. the same predictors on measured roll and pitch (HAKUSAN);
7. the long-memory AR, the long-window sine summation (``sine long``,
   ``predictor.sine_summation.LONG_WINDOW``) and per-lead shrinkage (offline weights fitted on
   the train realizations, HAKUSAN: its first half; online weights learned from the scored
   record itself, the env's mode for user records) in real-time mode, scored on the test ones
   (its second half) against the best achievable linear predictor with 60 s of memory, with the
   CPU cost of each; the AR through a level step and under a trend (:mod:`.ar_guards`);
8. calibrated forecast intervals (split conformal, ``predictor.ConformalPredictor``) of sine
   fast and AR (and their shrunk variants) in real-time mode: calibrated on the VALIDATION
   realizations (``Budget.calibration_realizations``, 5-6; kept out of sections 1-7), scored on
   the test ones (HAKUSAN: its first half / second half): coverage of the 50/80/90/95 %
   intervals at leads 1-15 s with Wilson intervals, width, interval score, CRPS, reliability;
   coverage for each supported use (real-time, fresh fits) and the adaptive option across seas
   (calibrated on one condition, used on another; :mod:`.calibration_use`);
9. predictability (issue 19, item 7): the synthetic test records against HAKUSAN under one
   protocol (1 Hz, 500 s history, 10 s lead, held-out origins): spectral bandwidth ``nu``, the
   10 s skill of the best linear predictor and of the default AR, the records' drawn sea, and
   the targets on them;
10. measured (noisy) motion (:mod:`.noise`): section 7's predictors fed the test records as the
   env's sensor model measures them, scored against the true and the measured future.

It takes *series*, never motion records: :class:`BenchmarkSeries` (values, sample rate,
channel, quantity, record) grouped by :class:`SeriesSet`. ``deck_env.motion.benchmark_series``
makes them from motion records; the script composes the two. numpy and scipy only at import;
matplotlib (plots) and tqdm (progress bars) are imported inside the functions that use them.

    from predictor.benchmark import QUICK, BenchmarkSeries, run
    series = [BenchmarkSeries("heave", y, 20.0, "moderate", 0), ...]  # SYNTHETIC_CHANNELS
    res = run(series, budget=QUICK, output_dir="/tmp/bp", hakusan=None,
              hakusan_skipped="no measured data here")

The caller synthesises the records of ``budget.record_realizations`` (the budget's realizations
and the validation ones).

Modules: ``series`` (the input), ``settings`` (budgets, channels, predictors), ``compute`` (the
measurements of sections 1-6), ``longmem`` (section 7), ``calibration`` (section 8),
``predictability`` (section 9), ``bandwidth`` (the spectral bandwidth ``nu``), ``bound`` (the
best achievable linear predictor), ``tuning`` (the train-split measurements behind
``ARPredictor``'s defaults), ``verdicts`` (statements and targets from the numbers), ``plots``
(PNGs), ``report`` (Markdown), ``runner`` (``measure``, ``write_report``, ``run``).

All numbers in the report come from one run; the verdicts are computed from them.
"""

from predictor.benchmark.plots import plot_all
from predictor.benchmark.report import render
from predictor.benchmark.runner import REPORT_NAME, check_output_dir, measure, run, write_report
from predictor.benchmark.series import QUANTITIES, BenchmarkSeries, SeriesSet, record_label
from predictor.benchmark.settings import (
    FULL,
    MEASURED_CHANNELS,
    QUICK,
    SKILL_CHANNELS,
    SKILL_LEADS,
    SYNTHETIC_CHANNELS,
    Budget,
    predictor_set,
)
from predictor.benchmark.verdicts import band_verdict, first_below, targets, verdicts

__all__ = [
    "FULL",
    "MEASURED_CHANNELS",
    "QUANTITIES",
    "QUICK",
    "REPORT_NAME",
    "SKILL_CHANNELS",
    "SKILL_LEADS",
    "SYNTHETIC_CHANNELS",
    "BenchmarkSeries",
    "Budget",
    "SeriesSet",
    "band_verdict",
    "check_output_dir",
    "first_below",
    "measure",
    "plot_all",
    "predictor_set",
    "record_label",
    "render",
    "run",
    "targets",
    "verdicts",
    "write_report",
]
