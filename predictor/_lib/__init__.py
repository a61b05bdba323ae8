"""The project's shared plumbing (the ``scipy._lib`` pattern): atomic writes and report sets,
provenance, JSON-safe conversion, intervals, single-threaded BLAS, progress, and the scoring
functions the predictors are fitted and judged by (metrics, rolling-origin evaluation,
calibration statistics). Private to the project: users reach the public names through
:mod:`predictor`; the project's own packages may import these modules directly."""
