"""agents.benchmark.policies: the variants differ in what they should (the risk-aware observation
has the interval fields, the from-scratch policy no residual base, the history policy stacked
frames), every (variant, seed) gets the same budget, each variant's seed is selected on the
validation score, and the table's rows and paired differences are on the threshold rows' seeds.

The fast tests replace ``train_policy`` by a recorder that returns agents with a known validation
score (real agents, so they act in the env); one slow test trains every variant for real on both
envs with a tiny budget."""

from __future__ import annotations

import numpy as np
import pytest

from agents.base import Agent
from agents.baselines import AlwaysLand, RandomAgent
from agents.benchmark import policies
from agents.benchmark.policies import (
    HISTORY_FRAMES,
    INTERVAL_FIELDS,
    PolicyVariant,
    policy_table,
    table_markdown,
    train_variants,
    variants_for,
)
from agents.evaluation import Costs, make_env
from agents.policy import POLICY_SETTINGS, PolicyInput, base_agent
from agents.thresholds import threshold_agent
from deck_env import ENV_ID, ROTORCRAFT_ENV_ID


@pytest.fixture(scope="module")
def records(rotorcraft_record):
    """One short sea per split (the fixed-wing env replays them as well)."""
    return {"train": [rotorcraft_record(seed=0)], "validation": [rotorcraft_record(seed=1)],
            "test": [rotorcraft_record(seed=2)]}


@pytest.fixture(scope="module")
def kw(records):
    return {"records": records, "use_cache": False, "history_s": 50.0, "predictor": "none",
            "progress": False}


class _Trained(Agent):
    """What the recorder returns for a run: ``inner`` acts; the config holds the validation
    score the recorder was told to give it."""

    def __init__(self, inner, score, predictor="none"):
        self.inner = inner
        self.predictor = predictor
        self.config = {"validation": {"selected_score": score,
                                      "selected_expected_cost": score - 0.01},
                       "wall_time_s": 10 * score}

    def bind(self, env):
        self.inner.bind(env)

    def reset(self, seed=None):
        self.inner.reset(seed)

    def act(self, obs):
        return self.inner.act(obs)


def _recorder(monkeypatch, make):
    """Replace train_policy in agents.benchmark.policies; ``make(call)`` gives the agent."""
    calls = []

    def train_policy(env_kwargs, total_timesteps=None, n_envs=None, seed=0, **kwargs):
        call = dict(kwargs, env_kwargs=dict(env_kwargs), total_timesteps=total_timesteps,
                    n_envs=n_envs, seed=seed)
        calls.append(call)
        return make(call)

    monkeypatch.setattr(policies, "train_policy", train_policy)
    return calls


def _input(call, env):
    """The policy input train_policy builds from a recorded call (its settings over the
    defaults)."""
    opts = dict(POLICY_SETTINGS, **call["settings"])
    pred = call["env_kwargs"]["predictor"]
    return PolicyInput(env, opts["fields"], opts["frame_stack"], base_agent(pred, opts["base"]),
                       opts["residual"])


def test_variants_differ_in_what_they_should(monkeypatch, kw):
    calls = _recorder(monkeypatch, lambda c: _Trained(AlwaysLand(), 1.0))
    variants = variants_for(ENV_ID)
    assert [v.name for v in variants] == ["residual", "scratch", "risk-aware", "history"]
    res = train_variants(ENV_ID, dict(kw, predictor="persistence"), variants, seeds=(3, 4),
                         budget_steps=96, settings={"n_eval_episodes": 5})
    assert [(c["env_kwargs"].get("forecast_intervals", False), c["seed"]) for c in calls] == [
        (False, 3), (False, 4), (False, 3), (False, 4), (True, 3), (True, 4), (False, 3),
        (False, 4)]
    # the same budget and shared settings for every run, on the run's env
    assert {c["total_timesteps"] for c in calls} == {96}
    assert all(c["settings"]["n_eval_episodes"] == 5 and c["env_id"] == ENV_ID for c in calls)
    assert res.budget_steps == 96 and set(res.variants) == {v.name for v in variants}
    by_name = dict(zip([v.name for v in variants], calls[::2], strict=True))
    inputs = {}
    for name, call in by_name.items():
        env = make_env(call["env_kwargs"], split="train")
        layout = env.unwrapped.layout
        inputs[name] = (_input(call, env), layout)
        env.close()
    plain = inputs["residual"][0]
    # the residual policy: the base agent and its two commit flags
    assert plain.base is not None and plain.n_flags == 2
    # from scratch: no base, no flags; the same view
    assert inputs["scratch"][0].base is None and inputs["scratch"][0].n_flags == 0
    assert inputs["scratch"][0].view.size == plain.view.size
    # risk-aware: the interval and risk fields in its observation, in no other variant's
    for name, (_, layout) in inputs.items():
        assert set(INTERVAL_FIELDS) <= set(layout.names) if name == "risk-aware" \
            else not set(INTERVAL_FIELDS) & set(layout.names)
    risky = inputs["risk-aware"][1].slices
    extra = sum(risky[f].stop - risky[f].start for f in INTERVAL_FIELDS)
    assert inputs["risk-aware"][0].view.size == plain.view.size + extra
    # history: the last frames stacked, the flags once
    hist = inputs["history"][0]
    assert hist.view.frame_stack == HISTORY_FRAMES > 1 == plain.view.frame_stack
    assert hist.size == HISTORY_FRAMES * plain.view.size + 2


def test_rotorcraft_variants_have_no_residual_base(monkeypatch, kw):
    variants = variants_for(ROTORCRAFT_ENV_ID)
    assert [v.name for v in variants] == ["scratch", "history"]
    assert all(v.settings["base"] is None for v in variants)
    calls = _recorder(monkeypatch, lambda c: _Trained(AlwaysLand(), 1.0))
    train_variants(ROTORCRAFT_ENV_ID, kw, variants, seeds=(0,), budget_steps=64)
    assert [c["env_id"] for c in calls] == [ROTORCRAFT_ENV_ID] * 2
    # a fixed-wing residual variant is refused before any training
    with pytest.raises(ValueError, match="'residual': on DeckLandingRotorcraft-v0 give settings"):
        train_variants(ROTORCRAFT_ENV_ID, kw, variants_for(ENV_ID, ["residual"]), seeds=(0,),
                       budget_steps=64)
    assert len(calls) == 2
    with pytest.raises(ValueError, match="unknown policy variant 'residual'"):
        variants_for(ROTORCRAFT_ENV_ID, ["residual"])
    with pytest.raises(ValueError, match="names must be distinct"):
        train_variants(ENV_ID, kw, [variants[0], variants[0]], seeds=(0,), budget_steps=64)
    with pytest.raises(ValueError, match="budget"):
        PolicyVariant("x", "y", hyperparams={"n_timesteps": 10})


def test_each_variants_seed_is_selected_on_validation(monkeypatch, kw):
    """The validation scores rank the seeds 0, 1, 2; on the test split's episodes seed 0's
    agent (the current-state threshold agent) is the most expensive there and seed 2's (which
    waves off at random, never landing unsafely) the cheapest, so a selection that looked at
    the test split would pick another seed."""
    agents = {0: threshold_agent("none", margin=0.1), 1: AlwaysLand(),
              2: RandomAgent(seed=0, p_wave_off=0.3)}
    scores = {0: 0.2, 1: 0.5, 2: 0.9}
    _recorder(monkeypatch, lambda c: _Trained(agents[c["seed"]], scores[c["seed"]]))
    res = train_variants(ENV_ID, kw, variants_for(ENV_ID, ["scratch"]), seeds=(0, 1, 2),
                         budget_steps=64)
    vr = res.variants["scratch"]
    assert vr.validation_scores == scores
    assert vr.selected_seed == 0 and vr.selected.agent.inner is agents[0]
    assert all(r.train_s >= 0 for r in vr.runs)
    # a tie goes to the earlier seed in the list
    scores.update({1: 0.2})
    res = train_variants(ENV_ID, kw, variants_for(ENV_ID, ["scratch"]), seeds=(1, 0, 2),
                         budget_steps=64)
    assert res.variants["scratch"].selected_seed == 1


@pytest.fixture(scope="module")
def bench(kw):
    from agents.benchmark.decisions import run_benchmark

    return run_benchmark(["none", "persistence"], [0.1], windows=[8.0], n_episodes=8,
                         n_validation=6, n_confirm=6, n_first=8, env_kwargs=kw,
                         progress=False, n_boot=50)


def test_table_rows_and_differences_are_on_the_threshold_rows_seeds(monkeypatch, kw, bench):
    from agents.benchmark.decisions import best_deployable

    best = best_deployable(bench)
    sel = bench.predictors[best].selected
    same = threshold_agent(best, **sel)  # the best threshold agent itself, as a "policy"
    made = {"residual": _Trained(same, 0.3, best), "scratch": _Trained(AlwaysLand(), 0.2)}

    def make(call):
        name = "residual" if call["settings"].get("base", "x") is not None else "scratch"
        return made[name]

    _recorder(monkeypatch, make)
    res = train_variants(ENV_ID, kw, variants_for(ENV_ID, ["residual", "scratch"]),
                         seeds=(0,), budget_steps=64)
    table = policy_table(bench, res, progress=False, n_boot=50)
    seeds = [e.seed for e in bench.oracle.episodes]
    comp_eps = bench.predictors[best].test_selected.episodes
    assert table.seeds == tuple(seeds) and table.best == f"best threshold ({best})"
    assert [r.variant for r in table.rows] == ["residual", "scratch"]  # the loser stays
    for r in table.rows:
        assert [e.seed for e in r.episodes] == seeds
        costs = Costs()
        by_hand = np.mean([a.cost(costs) - b.cost(costs)
                           for a, b in zip(r.episodes, comp_eps, strict=True)])
        assert r.comparisons[table.best].cost.mean == pytest.approx(by_hand)
        assert r.summary["expected_cost"].n == len(seeds)
        assert r.train_s == r.mean_train_s == pytest.approx(10 * r.validation_scores[0])
    # the threshold agent as a policy flies exactly the comparator's episodes: difference 0
    twin = table.row("residual")
    assert twin.episodes == tuple(comp_eps)
    assert twin.comparisons[table.best].cost.mean == 0.0
    lines = table_markdown(table)
    assert any(line.startswith("| scratch |") for line in lines)
    assert sum(line.startswith("| ") for line in lines) == 3  # the header and two rows


def test_table_refuses_policies_trained_on_other_settings(monkeypatch, kw, bench):
    _recorder(monkeypatch, lambda c: _Trained(AlwaysLand(), 0.2))
    res = train_variants(ENV_ID, dict(kw, conditions=("high",)),
                         variants_for(ENV_ID, ["scratch"]), seeds=(0,), budget_steps=64)
    with pytest.raises(ValueError, match=r"other env settings .*\['conditions'\]"):
        policy_table(bench, res, progress=False)


@pytest.mark.slow
def test_every_variant_trains_and_is_reported_on_both_envs(kw, bench):
    """Tiny real training: every fixed-wing variant against the best threshold agent, the
    rotorcraft's against the best threshold agent and the Energy Index agent."""
    from agents.benchmark.rotorcraft import run

    tiny = dict(hyperparams={"n_steps": 64, "batch_size": 64, "n_epochs": 1},
                settings={"eval_freq": 64, "n_eval_episodes": 3}, n_envs=1, progress=False)
    fw = train_variants(ENV_ID, dict(kw, predictor="persistence"), variants_for(ENV_ID),
                        seeds=(0, 1), budget_steps=128, **tiny)
    agents = {n: v.selected.agent for n, v in fw.variants.items()}
    assert agents["scratch"].base is None and agents["residual"].base is not None
    assert agents["history"].frame_stack == HISTORY_FRAMES
    assert agents["risk-aware"].config["env_kwargs"]["forecast_intervals"] is True
    size = {n: a.model.observation_space.shape[0] for n, a in agents.items()}
    assert size["risk-aware"] > size["residual"] == size["scratch"] + 2
    assert size["history"] == HISTORY_FRAMES * (size["residual"] - 2) + 2
    assert all(len(v.runs) == 2 for v in fw.variants.values())
    table = policy_table(bench, fw, progress=False, n_boot=50)
    assert [r.variant for r in table.rows] == ["residual", "scratch", "risk-aware", "history"]

    heli_bench = run(["persistence", "none"], [0.1], n_episodes=6, n_validation=4,
                     n_confirm=4, env_kwargs=kw, progress=False, n_boot=50)
    heli = train_variants(ROTORCRAFT_ENV_ID, dict(kw, predictor="persistence"),
                          variants_for(ROTORCRAFT_ENV_ID), seeds=(0,), budget_steps=128, **tiny)
    table = policy_table(heli_bench, heli, progress=False, n_boot=50)
    assert set(table.comparators) == {"best threshold (persistence)", "energy index"}
    for r in table.rows:
        assert set(r.comparisons) == set(table.comparators)
        assert [e.seed for e in r.episodes] == list(table.seeds)


@pytest.mark.slow
def test_training_in_worker_processes_equals_training_here(kw):
    """``n_jobs=2``: the same runs (validation scores, selected seeds, network weights) as one
    process, each agent loaded back from its worker's file."""
    import torch

    tiny = dict(hyperparams={"n_steps": 64, "batch_size": 64, "n_epochs": 1},
                settings={"eval_freq": 64, "n_eval_episodes": 3}, n_envs=1, progress=False)
    args = (ENV_ID, dict(kw, predictor="persistence"), variants_for(ENV_ID, ["scratch", "history"]))
    here = train_variants(*args, seeds=(0, 1), budget_steps=128, **tiny)
    there = train_variants(*args, seeds=(0, 1), budget_steps=128, n_jobs=2, **tiny)
    for name in ("scratch", "history"):
        a, b = here.variants[name], there.variants[name]
        assert [r.seed for r in b.runs] == [0, 1] and a.selected_seed == b.selected_seed
        assert [r.validation_score for r in a.runs] == [r.validation_score for r in b.runs]
        for ra, rb in zip(a.runs, b.runs, strict=True):
            sa, sb = ra.agent.model.policy.state_dict(), rb.agent.model.policy.state_dict()
            assert sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)
            assert rb.agent.path is None and rb.agent.frame_stack == ra.agent.frame_stack
    # two different seeds did train differently (the comparison above can fail)
    w0, w1 = (r.agent.model.policy.state_dict() for r in here.variants["scratch"].runs)
    assert not all(torch.equal(w0[k], w1[k]) for k in w0)


def test_n_jobs_is_checked_before_any_training(monkeypatch, kw):
    calls = _recorder(monkeypatch, lambda call: _Trained(AlwaysLand(), 1.0))
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="n_jobs"):
            train_variants(ENV_ID, kw, variants_for(ENV_ID, ["scratch"]), seeds=(0,),
                           budget_steps=64, n_jobs=bad)
    assert calls == []


@pytest.mark.slow
def test_a_run_failing_in_a_worker_is_an_error_naming_its_variant_and_seed(kw):
    with pytest.raises(RuntimeError, match=r"variant 'scratch', seed 5: training failed: "
                                           r"unknown policy settings \['nope'\]"):
        train_variants(ENV_ID, kw, variants_for(ENV_ID, ["scratch"]), seeds=(5, 6),
                       budget_steps=64, settings={"nope": 1}, n_jobs=2, progress=False)
