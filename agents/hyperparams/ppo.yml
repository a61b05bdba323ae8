# rl-zoo3 hyperparameters for DeckLanding-v0 (PPO). Same values as agents.sb3.HYPERPARAMS["ppo"]
# (tests/test_agents_sb3.py keeps them equal). Usage, from a checkout with rl_zoo3 installed:
#   python -m rl_zoo3.train --algo ppo --env DeckLanding-v0 --gym-packages deck_env \
#       --conf-file agents/hyperparams/ppo.yml
DeckLanding-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]))"
