"""The agents' experiment wing: the decision benchmarks and their reports, sweeps, the risk-aware
and rotorcraft benchmarks, the Ray engine, the vector-env speed rows and episode playback.

The library part of :mod:`agents` (agents, the evaluation harness, SB3) never imports this
package (``tests/test_layering.py``); the CLI and ``scripts/`` do."""
