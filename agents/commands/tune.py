"""``deck-landing tune``: the hyperparameter search of a policy variant on the validation split
(:mod:`agents.benchmark.policy_search`), here or on Ray (``--engine ray``, ``--address``).

Only argument parsing lives here; the heavy imports happen inside :func:`cmd_tune`.
"""

from __future__ import annotations

import argparse
from typing import Any

from agents.commands import add_env_kwargs, examples


def register(subparsers: Any) -> None:
    from agents.commands.decisions import ENVS, single_threaded

    p = subparsers.add_parser(
        "tune", help="search a learned policy's hyperparameters on the validation split",
        description="Train a policy variant of agents.benchmark.policies (MaskablePPO, "
        "agents.policy.train_policy) at every point of a fixed grid on every seed with the same "
        "budget, score each run on the validation split (the checkpoint selection's score) and "
        "pick the point with the lowest mean score; print the points and write search.json to "
        "-o DIR. The test split is never looked at. --engine ray runs each (point, seed) as a "
        "Ray Tune trial, with the same results as the local engine.",
        epilog=examples(
            "deck-landing tune --variant residual --timesteps 20000 -o search",
            "deck-landing tune --variant scratch --space learning_rate=1e-4,3e-4,1e-3 "
            "--space ent_coef=0,0.01 --seeds 0,1,2 -o search",
            "deck-landing tune --env rotorcraft --variant history -o search-heli",
            "deck-landing tune --engine ray --address auto -o search",
            "deck-landing tune --engine ray --address ray://HEAD:10001 "
            "--cache-dir /shared/deck-landing-cache -o search"),
    )
    p.add_argument("--variant", default=None,
                   help="policy variant (agents.benchmark.policies.VARIANTS): residual, "
                   "scratch, risk-aware or history; the rotorcraft: scratch or history "
                   "(default: the env's first)")
    p.add_argument("--space", nargs="+", action="extend", default=None, metavar="NAME=V1,V2",
                   help="the grid, one hyperparameter each (e.g. learning_rate=1e-4,3e-4 "
                   "n_steps=256,1024); default the variant's "
                   "(agents.benchmark.policy_search.SEARCH_SPACES)")
    p.add_argument("--seeds", default="0", help="training seeds, comma-separated")
    p.add_argument("--timesteps", type=int, default=50_000,
                   help="training timesteps of every (point, seed) run")
    p.add_argument("--n-envs", type=int, default=None,
                   help="parallel envs per run (default agents.policy.POLICY_HYPERPARAMS')")
    p.add_argument("--predictor", default="ar",
                   help="predictor in the loop (agents.policy.POLICY_SETTINGS')")
    p.add_argument("--eval-freq", type=int, default=None,
                   help="validation checkpoints every this many timesteps (default "
                   "agents.policy.POLICY_SETTINGS')")
    p.add_argument("--eval-episodes", type=int, default=None,
                   help="validation episodes per checkpoint (default "
                   "agents.policy.POLICY_SETTINGS')")
    p.add_argument("-o", "--output", default="policy-search", help="output folder")
    p.add_argument("--conditions", default=None,
                   help="sea conditions, comma-separated (default: the env's)")
    p.add_argument("--cache-dir", default=None,
                   help="forecast cache directory (on a cluster: one every node shares)")
    p.add_argument("--env", choices=sorted(ENVS), default="fixed-wing",
                   help="fixed-wing (DeckLanding-v0) or rotorcraft (DeckLandingRotorcraft-v0)")
    add_env_kwargs(p)
    p.add_argument("--engine", default="local", choices=("local", "ray"),
                   help="local: one run after another here; ray: each (point, seed) as a Ray "
                   "Tune trial, on a local Ray instance or the cluster at --address (needs "
                   'the extra: pip install "deck-landing[ray]")')
    p.add_argument("--address", default=None,
                   help="with --engine ray: the Ray cluster, host:port as printed by "
                   "`ray start --head`, ray://host:port or auto; default a local instance")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=single_threaded(cmd_tune))


def _space(items: list[str] | None) -> dict[str, tuple[Any, ...]] | None:
    """``--space NAME=V1,V2`` items as a grid (values as numbers); ``ValueError`` naming the
    item otherwise."""
    if not items:
        return None
    out: dict[str, tuple[Any, ...]] = {}
    for item in items:
        name, sep, values = item.partition("=")
        name = name.strip()
        if not sep or not name or not values.strip():
            raise ValueError(f"--space takes NAME=V1,V2,... items, got {item!r}")
        if name in out:
            raise ValueError(f"--space sets {name!r} twice")
        parsed = []
        for text in values.split(","):
            try:
                number = float(text)
            except ValueError:
                raise ValueError(f"--space {name}: {text.strip()!r} is not a number") from None
            parsed.append(int(number) if number.is_integer() and "." not in text
                          and "e" not in text.lower() else number)
        out[name] = tuple(parsed)
    return out


def _count(value: int | None, flag: str, least: int = 1) -> None:
    if value is not None and value < least:
        raise ValueError(f"{flag} must be >= {least}, got {value}")


def cmd_tune(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from agents.benchmark.policies import variants_for
    from agents.benchmark.policy_search import grid_points, search_policy, search_space
    from agents.benchmark.ray_engine import check_seeds
    from agents.commands import check_env_settings, parse_env_kwargs
    from agents.commands.decisions import ENVS
    from predictor._lib.atomic_io import atomic_write_text, check_writable_dir
    from predictor._lib.jsonable import to_jsonable
    from predictor._lib.provenance import provenance

    env_id = ENVS[args.env]
    _count(args.timesteps, "--timesteps")
    _count(args.n_envs, "--n-envs")
    _count(args.eval_freq, "--eval-freq", 0)
    _count(args.eval_episodes, "--eval-episodes")
    if args.engine == "local" and args.address is not None:
        raise ValueError("--address is the Ray cluster of --engine ray; add --engine ray")
    if args.engine == "ray":
        from agents.commands import check_ray_address

        check_ray_address(args.address)
    try:
        seeds = check_seeds([int(s) for s in args.seeds.split(",") if s.strip()])
    except ValueError as exc:
        raise ValueError(f"--seeds {args.seeds!r}: {exc}") from None
    variant = variants_for(env_id, None if args.variant is None else [args.variant])[0]
    space = _space(args.space) or search_space(variant)
    points = grid_points(space)  # checked before any work
    kw = parse_env_kwargs(args.env_kwargs)
    for name in ("predictor", "split"):
        if name in kw:
            raise ValueError(f"--env-kwargs may not set {name!r}: "
                             + ("use --predictor" if name == "predictor" else
                                "training uses the train split, the search validation"))
    if args.conditions:
        kw["conditions"] = tuple(c.strip() for c in args.conditions.split(",") if c.strip())
    if args.cache_dir:
        kw["cache_dir"] = args.cache_dir
    if args.no_progress and "progress" not in kw:
        kw["progress"] = False
    kw["predictor"] = args.predictor
    check_env_settings(dict(kw, **variant.env_kwargs), [args.predictor], env_id)
    settings = {k: v for k, v in (("eval_freq", args.eval_freq),
                                  ("n_eval_episodes", args.eval_episodes)) if v is not None}
    out = Path(args.output)
    check_writable_dir(out)  # before the work
    result = search_policy(env_id, kw, variant, space=space, seeds=seeds,
                           budget_steps=args.timesteps, engine=args.engine,
                           address=args.address, n_envs=args.n_envs, settings=settings,
                           progress=not args.no_progress)
    print(f"{variant.name} on {env_id}: {len(points)} points x {len(seeds)} seed(s), "
          f"{args.timesteps} timesteps each ({args.engine} engine); validation score "
          "(lower is better), mean over the seeds:")
    best = result.best
    for point, score in result.mean_scores():
        mark = "  <- selected" if point == best else ""
        print(f"  {json.dumps(point)}  {score:.4f}{mark}")
    data = to_jsonable({**result.to_dict(), "env_kwargs": {k: v for k, v in kw.items()
                                                          if k != "records"},
                        "versions": provenance()})
    path = atomic_write_text(out / "search.json", json.dumps(data, indent=1) + "\n")
    print(f"wrote {path}")
    return 0
