"""Generate docs/benchmarks/decisions.md: landing-decision agents with each predictor in the loop.

Runs ``agents.benchmark.decisions.run_benchmark`` (selection on the validation split, report on
the test split: baselines, threshold sweeps per predictor, oracle agent), then trains the learned
policies (``agents.benchmark.policies``: the variants of ``--policy-variants``, each on every
seed of ``--policy-seeds`` with the same budget, MaskablePPO residual on the threshold setting
the benchmark selected on validation for the best deployable predictor unless the variant says
otherwise, checkpoint and seed selection on validation), evaluates them on the same test
episodes and writes the report, JSON and plots (the learning curve among them).

    python scripts/evaluate_decisions.py                 # the committed report (2 cores)
    python scripts/evaluate_decisions.py --episodes 50 --timesteps 5000 -o /tmp/dec   # smoke
    python scripts/evaluate_decisions.py --episodes 20 --no-policy --predictors sine,none \
        --margins 0,0.2 --risk-predictors sine --alphas 0.02,0.1 -o /tmp/dec        # quicker
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """Single-threaded BLAS (:mod:`predictor._lib.blas`) around :func:`run`: the forecast fits use
    small matrices, for which OpenBLAS threads only add latency on shared cores."""
    from predictor._lib.blas import single_threaded_blas

    with single_threaded_blas():
        return run(argv)


def run(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=str(REPO / "docs" / "benchmarks"))
    ap.add_argument("--episodes", type=int, default=None,
                    help="test episodes per headline row (default "
                    "agents.benchmark.decisions.HEADLINE_EPISODES)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--predictors",
                    default="sine,sine-long,sine-paper,ar,persistence,none,oracle")
    ap.add_argument("--margins", default="-0.2,-0.1,0,0.1,0.2,0.3,0.45")
    ap.add_argument("--validation-episodes", type=int, default=None,
                    help="validation episodes per sweep point (default "
                    "agents.benchmark.decisions.VALIDATION_EPISODES, capped at --episodes)")
    ap.add_argument("--curve-episodes", type=int, default=None,
                    help="test episodes per curve point (default CURVE_EPISODES)")
    ap.add_argument("--confirm-episodes", type=int, default=None,
                    help="validation episodes of each confirmation (default CONFIRM_EPISODES)")
    ap.add_argument("--risk-predictors", default="sine,ar",
                    help="predictors the risk-aware agent runs with ('' to skip it)")
    ap.add_argument("--alphas", default=None,
                    help="risk levels swept (default agents.risk_aware.DEFAULT_ALPHAS)")
    ap.add_argument("--timesteps", type=int, default=None,
                    help="policy timesteps per run (default: the variants' "
                    "agents.benchmark.policies.REPORT_BUDGET_STEPS; the residual policy alone: "
                    "agents.policy.POLICY_HYPERPARAMS)")
    ap.add_argument("--no-policy", "--no-ppo", dest="no_policy", action="store_true",
                    help="skip training the learned policy")
    ap.add_argument("--model-dir", default=None,
                    help="where to save the policy model (default tmp)")
    ap.add_argument("--policy-variants", default="residual,scratch,risk-aware,history",
                    help="policy variants trained with the same budget and seeds "
                    "(agents.benchmark.policies.VARIANTS; '' = the residual policy alone, "
                    "seed 0)")
    ap.add_argument("--policy-seeds", default="0,1,2",
                    help="training seeds of every variant (each variant's seed selected on "
                    "validation)")
    ap.add_argument("--cache-dir", default=None, help="forecast cache directory")
    args = ap.parse_args(argv)

    from agents.benchmark.decisions import HEADLINE_EPISODES, add_agent, rerun_check, run_benchmark
    from agents.benchmark.reports import (
        REPORT_SUBDIR,
        best_deployable,
        policy_comparison,
        text_table,
        write_report,
    )
    from deck_env import ENV_ID
    from predictor._lib.atomic_io import check_writable_dir
    from predictor._lib.blas import blas_line

    check_writable_dir(args.output)  # before the work
    check_writable_dir(Path(args.output) / REPORT_SUBDIR)
    if args.model_dir is not None and not args.no_policy:
        check_writable_dir(args.model_dir, "model directory")

    env_kwargs = {} if args.cache_dir is None else {"cache_dir": args.cache_dir}
    predictors = [p.strip() for p in args.predictors.split(",") if p.strip()]
    margins = [float(m) for m in args.margins.split(",") if m.strip()]
    t_start = time.perf_counter()
    appendix = ""
    risk = [p.strip() for p in args.risk_predictors.split(",") if p.strip()]
    variants = [v.strip() for v in args.policy_variants.split(",") if v.strip()]
    seeds = [int(x) for x in args.policy_seeds.split(",") if x.strip()]
    if not args.no_policy and variants:  # names and seeds checked before the work
        from agents.benchmark.policies import variants_for
        from agents.benchmark.ray_engine import check_seeds

        variants_for(ENV_ID, variants)
        check_seeds(seeds)
    alphas = None if args.alphas is None else [float(a) for a in args.alphas.split(",")
                                                if a.strip()]
    bench = run_benchmark(predictors, margins, n_episodes=args.episodes or HEADLINE_EPISODES,
                          n_validation=args.validation_episodes, n_curve=args.curve_episodes,
                          n_confirm=args.confirm_episodes, env_kwargs=env_kwargs,
                          n_jobs=args.jobs, risk_predictors=risk, alphas=alphas)
    rerun_check(bench, n=1000)  # determinism: the report's target
    if not args.no_policy:
        from agents.policy import POLICY_SETTINGS, train_policy

        # the policy's predictor and base: the best deployable predictor on validation and the
        # threshold setting selected there for it (the test split chooses nothing)
        pred = best_deployable(bench)
        policy_kw = dict(env_kwargs, predictor=pred)
        settings = {"base": dict(bench.predictors[pred].selected),
                    # validation episodes the threshold ran too
                    "n_eval_episodes": min(POLICY_SETTINGS["n_eval_episodes"],
                                           bench.settings["n_validation"])}
        if variants:
            from agents.benchmark.policies import (
                REPORT_BUDGET_STEPS,
                policy_table,
                table_markdown,
                train_variants,
                variants_for,
            )

            steps = args.timesteps or REPORT_BUDGET_STEPS
            trained = train_variants(ENV_ID, policy_kw, variants_for(ENV_ID, variants),
                                     seeds, steps, settings=settings, costs=bench.costs,
                                     n_jobs=args.jobs)
            table = policy_table(bench, trained, n_jobs=args.jobs)
            # the decisions table's "policy" row: the residual variant's selected seed
            lead = "residual" if "residual" in trained.variants else variants[0]
            agent = trained.variants[lead].selected.agent
            variants_section = [
                "## Policy variants (issue 27)", "",
                f"Each variant trained with the same budget on seeds "
                f"{', '.join(map(str, seeds))}, its seed selected on validation, then scored "
                "on the test episodes of the rows above; the `policy` row is the "
                f"`{lead}` variant's selected seed. Variants that lose stay in the table.", "",
                *table_markdown(table), ""]
        else:
            model_dir = Path(args.model_dir or tempfile.mkdtemp(prefix="deck-landing-policy-"))
            agent = train_policy(policy_kw, total_timesteps=args.timesteps, seed=0,
                                 path=model_dir / "policy.zip", settings=settings,
                                 costs=bench.costs)
            variants_section = []
        cfg = agent.config
        print(f"policy: {cfg['total_timesteps']} steps in {cfg['wall_time_s']} s",
              file=sys.stderr)
        add_agent(bench, "policy", agent, pred, n_jobs=args.jobs)
        appendix = policy_comparison(bench, "policy", cfg)
        if variants_section:
            appendix += "\n\n" + "\n".join(variants_section)
    total = time.perf_counter() - t_start
    preamble = (
        "Generated by `python scripts/evaluate_decisions.py` (do not edit by hand). Every agent "
        "decides from observations of `DeckLanding-v0` only, except the oracle agent, which "
        "queries the true future of both choices (`env.unwrapped.oracle_outcome()` and "
        "`oracle_wave_off_outcome()`; evaluation only). "
        + ("The `sine-paper` rows are the paper's procedure as written (eq. 8-9 literally, "
           "`SineSummationPredictor(mode=\"paper\")`), run in the env's real-time mode "
           "(fitted once, then warm-started BFGS updates every 0.5 s). "
           if "sine-paper" in predictors else
           "This run leaves out the paper-mode sine (`--predictors "
           f"{','.join(predictors)}`); [predictor.md](predictor.md) compares the paper and "
           "fast modes' forecasts. ")
        + "The `sine` and `sine-paper` rows depend on the machine's BLAS kernel: their "
        "warm-started updates carry rounding differences into other fits "
        "([blas.md](blas.md), `python scripts/blas_stability.py`, measures how far); "
        "`sine-long` starts every update from its last full fit and makes the same decisions "
        "under two OpenBLAS kernels (`tests/deck_env/forecasts/test_sources.py`).\n\n"
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, BLAS {blas_line()}; whole run {total:.0f} s including "
        "the policy's "
        "training. "
        "Timings (s): " + ", ".join(f"{k} {v:g}" for k, v in bench.timings_s.items())
        + " ('prepare' = forecast tables built or loaded from the disk cache: large when the "
        "cache was cold)."
    )
    paths = write_report(bench, args.output, title="Landing decisions: agents x predictors",
                         preamble=preamble, appendix=appendix)
    print(text_table(bench.rows))
    print(f"wrote {paths['markdown']} ({total:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
