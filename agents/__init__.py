"""agents: landing-decision agents, Stable-Baselines3 policies and the evaluation harness."""
