# rl-zoo3 hyperparameters for DeckLanding-v0 (DQN). Same values as agents.sb3.HYPERPARAMS["dqn"]
# (tests/test_agents_sb3.py keeps them equal). Usage, from a checkout with rl_zoo3 installed:
#   python -m rl_zoo3.train --algo dqn --env DeckLanding-v0 --gym-packages deck_env \
#       --conf-file agents/hyperparams/dqn.yml
DeckLanding-v0:
  n_envs: 1
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 64
  gamma: 0.99
  train_freq: 4
  gradient_steps: 1
  target_update_interval: 1000
  exploration_fraction: 0.2
  exploration_final_eps: 0.02
  policy_kwargs: "dict(net_arch=[64, 64])"
