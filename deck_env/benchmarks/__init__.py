"""Benchmarks that measure predictors and the environment on deck-motion records.

They live in ``deck_env`` because they need both the motion records (``deck_env.motion``) and the
predictors (``predictor``), and ``predictor`` may not import ``deck_env``. The scripts in
``scripts/`` only parse arguments and call these modules.
"""
