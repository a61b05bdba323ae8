"""The policy's training (:func:`train_policy`, :mod:`agents.policy`): MaskablePPO on the
report's cost (:func:`cost_rewards`) with the SB3 setup of :func:`agents.sb3.train`, its
defaults (:data:`POLICY_HYPERPARAMS`, :data:`POLICY_SETTINGS`) and the checkpoint selection
(:func:`validation_callback`: the policy evaluated by the project's harness on fixed validation
seeds during training, the best checkpoint kept)."""

from __future__ import annotations

import copy
import logging
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from typing import Any

from agents.evaluation import (
    VALIDATION_SEEDS,
    Costs,
    check_env_id,
    default_costs,
    make_env,
    run_episode,
    summarize,
)
from agents.policy_agent import ALGO, PolicyAgent
from agents.policy_input import ObsNormalizer, PolicyInput, PolicyObservation, base_agent
from agents.sb3 import (
    ENV_ID,
    check_log_dir,
    checked_model_path,
    configure_logger,
    make_training_env,
    save_model,
    training_config,
    training_params,
)
from deck_env import ROTORCRAFT_ENV_ID
from predictor._lib.blas import single_threaded_blas
from predictor.base import check_in_range

_log = logging.getLogger("agents.policy")


#: MaskablePPO hyperparameters (rl-zoo3 style; ``agents/hyperparams/ppo_mask.yml`` is the same).
#: ``gamma`` 1: the return is then exactly minus the episode's cost (module docstring); episodes
#: are at most five approaches of about 40 decision steps.
POLICY_HYPERPARAMS: dict[str, Any] = {
    "n_envs": 4,
    "n_timesteps": 150_000,
    "policy": "MlpPolicy",
    "n_steps": 1024,
    "batch_size": 256,
    "n_epochs": 10,
    "gamma": 1.0,
    "gae_lambda": 0.95,
    "learning_rate": 3e-4,
    "ent_coef": 0.0,
    "clip_range": 0.2,
    "policy_kwargs": {"net_arch": {"pi": [64, 64], "vf": [64, 64]}},
}

#: Settings of :func:`train_policy` beyond the algorithm's hyperparameters.
POLICY_SETTINGS: dict[str, Any] = {
    #: predictor in the loop: the one whose selected threshold agent was cheapest on validation
    #: when these defaults were set (agents.benchmark.decisions.run_benchmark, 400 validation
    #: episodes: ar 0.1025, sine 0.1218, none 0.361); scripts/evaluate_decisions.py takes the
    #: benchmark's own choice instead
    "predictor": "ar",
    #: the threshold agent a residual policy departs from (its parameters), or None: a policy
    #: from scratch. AR's setting selected on validation in that run (the script: its own)
    "base": {"margin": 0.1, "decision_window_s": 8.0},
    #: how the residual policy departs from its base (:data:`RESIDUAL_MODES`)
    "residual": "commit",
    "frame_stack": 1,
    "fields": None,
    "normalize": True,
    "norm_reward": True,
    "initial_action_prob": 0.25,
    "eval_freq": 12_500,
    #: the checkpoint rule (:data:`SELECTION_RULES`): the lowest upper 95 % bound of the
    #: validation cost prefers a checkpoint whose low cost does not rest on few episodes (a
    #: single unsafe landing costs as much as 200 wave-offs)
    "select": "upper",
    "n_eval_episodes": 400,
}


def cost_rewards(costs: Costs | None = None, env_id: str = ENV_ID) -> dict[str, float]:
    """The env's ``reward_*`` settings for which an episode's return is ``-cost`` under
    ``costs`` (:meth:`agents.evaluation.EpisodeRecord.cost`): trap 0, wave-off ``-c_waveoff``,
    bolter ``-c_bolter``, unsafe ``-c_unsafe``, budget exhausted ``-c_budget``. For
    ``DeckLandingRotorcraft-v0``: secured 0, abort ``-c_waveoff``, unsafe ``-c_unsafe``,
    timeout ``-c_budget`` and ``-c_time`` per second (``costs`` default: the env's
    :func:`agents.evaluation.default_costs`).

    Raises ``ValueError`` for ``c_time > 0`` on ``DeckLanding-v0``: that env has no per-second
    reward to mirror it.
    """
    if check_env_id(env_id) == ROTORCRAFT_ENV_ID:
        costs = costs or default_costs(env_id)
        return {"reward_secured": 0.0, "reward_abort": -costs.c_waveoff,
                "reward_unsafe": -costs.c_unsafe, "reward_timeout": -costs.c_budget,
                "reward_per_second": -costs.c_time}
    costs = costs or Costs()
    if costs.c_time != 0:
        raise ValueError(f"cost c_time={costs.c_time} has no env reward to mirror it (the env "
                         "rewards outcomes only); train with c_time=0")
    return {"reward_trap": 0.0, "reward_wave_off": -costs.c_waveoff,
            "reward_bolter": -costs.c_bolter, "reward_unsafe": -costs.c_unsafe,
            "reward_budget_exhausted": -costs.c_budget}


#: Checkpoint selection rules (:data:`POLICY_SETTINGS` ``"select"``): ``"upper"``, the lowest
#: upper end of the bootstrap 95 % interval of the validation expected cost; ``"mean"``, the
#: lowest point estimate.
SELECTION_RULES: tuple[str, ...] = ("upper", "mean")


def validation_callback(agent_at: Any, env_kwargs: Mapping[str, Any], seeds: Sequence[int],
                         eval_freq: int, costs: Costs, report: str | None,
                         select: str = "upper", env_id: str = ENV_ID) -> Any:
    """An SB3 callback: every ``eval_freq`` calls (and at the start and the end of training) the
    policy of ``agent_at()`` on the validation ``seeds``; keeps the curve and the best
    checkpoint by ``select`` (:data:`SELECTION_RULES`; ties: the earlier), its policy weights
    and normaliser. ``report``: ``"print"`` one line per evaluation on stderr, ``"log"`` as a
    logging INFO line, ``None`` neither."""
    from stable_baselines3.common.callbacks import BaseCallback

    class ValidationCost(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.curve: list[dict[str, Any]] = []
            #: (score, timesteps, policy state, normaliser, expected cost) of the best
            self.best: tuple[float, int, dict, ObsNormalizer | None, float] | None = None
            self.env = None

        def _on_training_start(self) -> None:
            self.env = make_env(env_kwargs, env_id=env_id)
            self._evaluate()

        def _on_step(self) -> bool:
            if eval_freq > 0 and self.n_calls % eval_freq == 0:
                self._evaluate()
            return True

        def _on_training_end(self) -> None:
            if not self.curve or self.curve[-1]["timesteps"] != self.num_timesteps:
                self._evaluate()
            self.env.close()

        def _evaluate(self) -> None:
            t0 = time.perf_counter()
            agent = agent_at()
            agent.bind(self.env)
            episodes = []
            for s in seeds:
                episodes.append(run_episode(self.env, agent, s))
            summary, details = summarize(episodes, costs=costs, n_boot=1000)
            cost = summary["expected_cost"]
            point = {
                "timesteps": int(self.num_timesteps),
                "expected_cost": cost.value, "ci95": [cost.low, cost.high],
                "unsafe_landing_rate": summary["unsafe_landing_rate"].value,
                "budget_exhausted_rate": summary["budget_exhausted_rate"].value,
                "wave_offs_per_episode": details["n_wave_offs"] / len(episodes),
                "action1_per_episode": agent.n_action1 / len(episodes),
                "eval_s": round(time.perf_counter() - t0, 2),
            }
            self.curve.append(point)
            score = cost.high if select == "upper" else cost.value
            if self.best is None or score < self.best[0]:
                self.best = (score, int(self.num_timesteps),
                             copy.deepcopy(agent.model.policy.state_dict()),
                             copy.deepcopy(agent.normalizer), cost.value)
            msg = ("validation at %d timesteps: expected cost %.4f [%.4f, %.4f] over %d "
                   "episodes (selected so far: %d timesteps, %s %.4f)")
            args = (point["timesteps"], cost.value, cost.low, cost.high, len(seeds),
                    self.best[1], "upper bound" if select == "upper" else "cost", self.best[0])
            if report == "print":
                print(msg % args, file=sys.stderr)
            elif report == "log":
                _log.info(msg, *args)

    return ValidationCost()


def _set_initial_action_prob(model: Any, p: float | None) -> None:
    """Bias the action head so the initial policy takes action 1 with probability ``p`` (its
    weights start at SB3's small orthogonal initialisation, gain 0.01, so the bias decides)."""
    import torch

    if p is None:
        return
    check_in_range("initial_action_prob", p, 0.0, 1.0, low_open=True, high_open=True)
    with torch.no_grad():
        bias = model.policy.action_net.bias
        bias.zero_()
        bias[1] = math.log(p / (1 - p))


def train_policy(
    env_kwargs: Mapping[str, Any] | None = None,
    total_timesteps: int | None = None,
    n_envs: int | None = None,
    seed: int = 0,
    path: str | os.PathLike | None = None,
    *,
    hyperparams: Mapping[str, Any] | None = None,
    settings: Mapping[str, Any] | None = None,
    costs: Costs | None = None,
    progress: bool = True,
    torch_threads: int = 1,
    verbose: int = 0,
    log_dir: str | os.PathLike | None = None,
    env_id: str = ENV_ID,
) -> PolicyAgent:
    """Train ``MaskablePPO`` on the train split and return the validation-selected checkpoint.

    Args:
        env_kwargs: ``gymnasium.make`` kwargs of ``DeckLanding-v0`` (``split`` and ``reward_*``
            are this function's: training on ``"train"``, selection on ``"validation"``,
            rewards from ``costs``); ``predictor`` defaults to :data:`POLICY_SETTINGS`'s.
        total_timesteps, n_envs: default from :data:`POLICY_HYPERPARAMS`.
        seed: seeds the vector env and the algorithm (the validation episodes have fixed seeds).
        path: where to save the model (``.zip`` added if missing) and its ``.json`` config
            (hyperparameters, settings, observation statistics, learning curve, provenance),
            each written atomically; checked before training. ``None``: not saved.
        hyperparams: overrides of :data:`POLICY_HYPERPARAMS`.
        settings: overrides of :data:`POLICY_SETTINGS` (``predictor``, ``base`` and
            ``residual``, ``frame_stack``, ``fields``, ``normalize``, ``norm_reward``,
            ``initial_action_prob``, ``eval_freq``, ``n_eval_episodes``, ``select``).
        costs: the cost model the reward mirrors and the selection minimises.
        progress: one line per validation evaluation (stderr on a terminal, else logging).
        log_dir: SB3's training log (``progress.csv``, TensorBoard files when tensorboard is
            installed), as :func:`agents.sb3.train`'s; checked before training.
        env_id: ``"DeckLandingRotorcraft-v0"`` trains there (rewards from the rotorcraft's
            costs, :func:`cost_rewards`); its env has no action masks (trained unmasked) and no
            threshold base here: give ``settings={"base": None}`` (a policy from scratch).
    """
    import torch
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.vec_env import VecNormalize

    env_id = check_env_id(env_id)
    costs = costs or default_costs(env_id)
    opts = dict(POLICY_SETTINGS)
    unknown = sorted(set(settings or {}) - set(opts))
    if unknown:
        raise ValueError(f"unknown policy settings {unknown}; known: {sorted(opts)}")
    opts.update(dict(settings or {}))
    params, total, n_envs = training_params(POLICY_HYPERPARAMS, hyperparams, total_timesteps,
                                            n_envs, rollout=True)
    if total < 1 or n_envs < 1 or torch_threads < 1:
        raise ValueError(f"total_timesteps, n_envs and torch_threads must be >= 1, got {total}, "
                         f"{n_envs}, {torch_threads}")
    policy = params.pop("policy")
    eval_freq = int(opts["eval_freq"])
    n_eval = int(opts["n_eval_episodes"])
    select = opts["select"]
    if select not in SELECTION_RULES:
        raise ValueError(f"settings['select'] must be one of {SELECTION_RULES}, got {select!r}")
    if eval_freq < 0 or n_eval < 1:
        raise ValueError(f"eval_freq must be >= 0 and n_eval_episodes >= 1, got {eval_freq}, "
                         f"{n_eval}")

    env_kwargs = dict(env_kwargs or {})
    reward_kw = cost_rewards(costs, env_id)
    clash = sorted(k for k in env_kwargs if k == "split" or k.startswith("reward_"))
    if clash:
        raise ValueError(f"env_kwargs {clash} are set by train_policy (train split for "
                         "training, validation for selection, rewards from the costs)")
    env_kwargs.setdefault("predictor", opts["predictor"])
    predictor = env_kwargs["predictor"]
    if not isinstance(predictor, str):
        raise ValueError("train_policy needs a predictor name (env_kwargs['predictor']), not an "
                         "object: the saved config names it")
    base, mode = opts["base"], opts["residual"]
    if base is not None and env_id == ROTORCRAFT_ENV_ID:
        raise ValueError("settings['base']: a residual policy's base is the DeckLanding-v0 "
                         f"threshold agent; on {env_id} give settings={{'base': None}}")
    obs_kwargs = dict(env_kwargs, split="train")
    val_kwargs = dict(env_kwargs, split="validation")
    fields, stack = opts["fields"], opts["frame_stack"]
    probe = make_env(obs_kwargs, env_id=env_id)  # settings, view and base checked first
    try:
        PolicyInput(probe, fields, stack, base_agent(predictor, base, "settings['base']"), mode)
        masked = callable(getattr(probe.unwrapped, "action_masks", None))
    finally:
        probe.close()

    zip_path = checked_model_path(path)
    log_folder = check_log_dir(log_dir)

    torch.set_num_threads(int(torch_threads))
    venv = make_training_env(env_id, dict(obs_kwargs, **reward_kw), n_envs, seed,
                             wrapper_class=PolicyObservation,
                             wrapper_kwargs={"fields": fields, "frame_stack": stack, "base": base,
                                             "predictor": predictor, "mode": mode})
    norm = None
    if opts["normalize"]:
        venv = norm = VecNormalize(venv, norm_obs=True, norm_reward=bool(opts["norm_reward"]),
                                   gamma=float(params.get("gamma", 0.99)))
    model = MaskablePPO(policy, venv, seed=seed, device="cpu", verbose=verbose, **params)
    _set_initial_action_prob(model, opts["initial_action_prob"])
    configure_logger(model, log_folder)

    def agent_at() -> PolicyAgent:
        normalizer = None if norm is None else ObsNormalizer.from_vec_normalize(norm)
        return PolicyAgent(model, normalizer=normalizer, fields=fields, frame_stack=stack,
                           base=base, predictor=predictor, mode=mode)

    report = None if not progress else ("print" if sys.stderr.isatty() else "log")
    seeds = list(VALIDATION_SEEDS[:n_eval])
    callback = validation_callback(agent_at, val_kwargs, seeds, max(0, eval_freq // n_envs),
                                   costs, report, select, env_id)
    t0 = time.perf_counter()
    with single_threaded_blas():
        model.learn(total_timesteps=total, callback=callback, use_masking=masked)
    wall = time.perf_counter() - t0
    best_score, best_steps, best_state, best_norm, best_cost = callback.best
    model.policy.load_state_dict(best_state)
    venv.close()
    config = training_config(
        ALGO, env_id, obs_kwargs, total=total, n_envs=n_envs, seed=seed, policy=policy,
        params=params, torch_threads=torch_threads, wall=wall,
        env={"reward_kwargs": reward_kw, "costs": costs},
        setup={
            "settings": opts,
            "observation": {"fields": None if fields is None else list(fields),
                            "frame_stack": int(stack)},
            "base": None if base is None else {"agent": "threshold", "predictor": predictor,
                                               "params": dict(base), "mode": mode},
            "obs_normalization": None if best_norm is None else best_norm.to_dict(),
            "validation": {
                "split": "validation", "seeds": f"agents.evaluation.VALIDATION_SEEDS[:{n_eval}]",
                "n_episodes": n_eval, "curve": callback.curve,
                "select": select, "selected_timesteps": best_steps,
                "selected_expected_cost": best_cost, "selected_score": best_score,
            },
        })
    agent = PolicyAgent(model, config, normalizer=best_norm, fields=fields, frame_stack=stack,
                        base=base, predictor=predictor, mode=mode, path=zip_path)
    if zip_path is not None:
        save_model(model, zip_path, config)
    return agent
