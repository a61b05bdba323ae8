"""The learned landing-decision policy: MaskablePPO on the report's cost, selected on validation.

:func:`train_policy` trains sb3-contrib's ``MaskablePPO`` on ``DeckLanding-v0`` and returns a
:class:`PolicyAgent`; :func:`load_policy` reads a saved one back without unpickling anything.
What it does, and why:

* **Action masks.** A wave-off is only accepted while the hook has not reached the ramp and no
  wave-off is in progress (``DeckLandingEnv.wave_off_allowed()``); otherwise the env ignores it.
  ``DeckLandingEnv.action_masks()`` says so, and ``MaskablePPO`` samples and learns only the
  actions that have an effect, so no capacity is spent on ignored ones. In evaluation a masked
  action would be ignored by the env anyway, so the masks change no outcome there (a test checks
  it); the agent still applies them when its bound env has them.
* **The reward is the negative of the report's cost.** :func:`cost_rewards` sets the env's
  ``reward_*`` settings from :class:`agents.evaluation.Costs` (no reward for a trap, ``-c`` for
  each costed event), so an episode's return is exactly ``-cost`` and the discount ``gamma`` is 1
  by default: the objective trained is the expected cost the report measures. The env's default
  rewards (trap +1) would instead put a price on not recovering that the cost model does not have.
* **Normalised observations.** SB3's ``VecNormalize`` (observations; returns scaled for the value
  function) during training; its statistics are frozen in the saved config as JSON numbers (never
  a pickle) and applied by :class:`ObsNormalizer`, bit for bit as ``VecNormalize`` does.
* **The policy's view** (:class:`ObservationView`): the env's flat observation, optionally only
  some fields and the last ``frame_stack`` observations stacked (history), with the same code in
  training (:class:`PolicyObservation`) and in the agent.
* **A residual policy** (default, :class:`PolicyInput`): the policy starts as a threshold agent
  (``settings["base"]``: the setting selected on validation) and learns where to depart from
  it; in ``"commit"`` mode it decides, at each wave-off the threshold agent calls, whether to
  wave off or to commit to landing that approach. The threshold agent's calls are exact (a
  function of the observation), so the learned part only has to find the calls that are not
  worth their cost, e.g. a last approach where a wave-off exhausts the budget.
* **The initial policy** takes action 1 (a wave-off, or a departure from the base) with
  probability ``initial_action_prob`` (the action head's bias; weights only, saved as usual), so
  early rollouts explore without waving off at every step; the deterministic initial policy is
  the base agent itself.
* **Model selection on the validation split**: every ``eval_freq`` timesteps the current policy
  is evaluated with the project's harness on the first ``n_eval_episodes`` of
  :data:`agents.evaluation.VALIDATION_SEEDS` (``split="validation"``, fixed seeds, so every
  checkpoint sees the same episodes) and the checkpoint with the lowest upper end of the
  bootstrap 95 % interval of the expected cost (``select="upper"``; ``"mean"``: the lowest
  cost) is the one returned and saved. The learning curve (validation cost against training
  steps) is kept in the config. Nothing here looks at the test split.

The jobs live in :mod:`agents.policy_input` (the view, the residual input, the wrapper, the
normalisation), :mod:`agents.policy_agent` (the agent, loading) and :mod:`agents.policy_training`
(defaults, training, the checkpoint selection); every name is importable from here.

CPU, one torch thread and single-threaded BLAS (:mod:`predictor._lib.blas`; the MLP is small and the
machine's two cores are shared with the env). Defaults: :data:`POLICY_HYPERPARAMS` and
:data:`POLICY_SETTINGS`; the rl-zoo3 file ``agents/hyperparams/ppo_mask.yml`` holds the same
hyperparameters (a test keeps them equal).
"""

from __future__ import annotations

from agents.policy_agent import ALGO, PolicyAgent, is_policy_config, load_policy
from agents.policy_input import (
    BASE_PARAMS,
    MAX_FRAME_STACK,
    RESIDUAL_MODES,
    ObservationView,
    ObsNormalizer,
    PolicyInput,
    PolicyObservation,
    base_agent,
)
from agents.policy_training import (
    ENV_ID,
    POLICY_HYPERPARAMS,
    POLICY_SETTINGS,
    SELECTION_RULES,
    cost_rewards,
    train_policy,
)

__all__ = [
    "ALGO", "BASE_PARAMS", "ENV_ID", "MAX_FRAME_STACK", "POLICY_HYPERPARAMS", "POLICY_SETTINGS",
    "RESIDUAL_MODES", "SELECTION_RULES", "ObsNormalizer", "ObservationView", "PolicyAgent",
    "PolicyInput", "PolicyObservation", "base_agent", "cost_rewards", "is_policy_config",
    "load_policy", "train_policy",
]
