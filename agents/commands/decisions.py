"""``deck-landing evaluate | sweep | train | play``: the landing-decision commands (thin).

Each takes ``--env fixed-wing`` (``DeckLanding-v0``, the default) or ``--env rotorcraft``
(``DeckLandingRotorcraft-v0``), or the id itself with ``--env-id``. Heavy imports happen inside
the handlers so ``deck-landing --help`` stays fast.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import math
import os
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

#: Worker processes by default: both cores of a 2-core machine (one on a single core). From a
#: cold cache the forecast tables dominate and are computed one predictor per process
#: (``agents.evaluation.prepare_envs``); docs/benchmarks/cli.md measures the result.
DEFAULT_JOBS: int = min(2, os.cpu_count() or 1)
#: ``deck-landing evaluate`` defaults, ``--quick`` (a smoke run) and ``--full`` (the committed
#: report's design: ``agents.benchmark.decisions``' sample sizes and the paper-mode sine, whose
#: forecasts take the longest to compute). ``episodes`` is per headline row; the curves, the
#: validation sweeps and the confirmation take ``curve``, ``validation`` and ``confirm`` (None:
#: the benchmark's defaults, capped at ``episodes``). Measured times: the README.
#: The defaults are sized to finish within 10 minutes on 2 cores from a cold cache (issue 22;
#: docs/benchmarks/cli.md measures them): the forecast tables take about 4 minutes of it.
EVALUATE_DEFAULTS: dict[str, Any] = {
    "episodes": 1000, "validation": 250, "curve": 200, "confirm": 800,
    "predictors": "sine,ar,persistence,none,oracle",
    "margins": "-0.1,0,0.1,0.2,0.3",
    "windows": "3,4,5,6,8,10",
}
EVALUATE_QUICK: dict[str, Any] = {
    "episodes": 40, "validation": None, "curve": None, "confirm": None,
    "predictors": "sine,persistence,none,oracle",
    "margins": "-0.1,0.1,0.3",
    "windows": "3,5,8",
}
EVALUATE_FULL: dict[str, Any] = {
    **EVALUATE_DEFAULTS, "episodes": 10_000, "validation": None, "curve": None,
    "confirm": None, "predictors": "sine,sine-paper,ar,persistence,none,oracle",
    "margins": "-0.2,-0.1,0,0.1,0.2,0.3,0.45", "windows": "2,3,4,5,6,8,10,12.5",
}
#: The rotorcraft's ``evaluate`` defaults (no decision window; the paper-mode sine left out of
#: the defaults as well).
ROTORCRAFT_EVALUATE_DEFAULTS: dict[str, Any] = {
    **EVALUATE_DEFAULTS, "predictors": "sine,ar,persistence,none,oracle", "windows": "none",
}
ROTORCRAFT_EVALUATE_QUICK: dict[str, Any] = {**EVALUATE_QUICK, "windows": "none"}
ROTORCRAFT_EVALUATE_FULL: dict[str, Any] = {
    **EVALUATE_FULL, "predictors": "sine,ar,persistence,none,oracle", "windows": "none",
}
#: ``--env`` names -> env ids.
ENVS: dict[str, str] = {"fixed-wing": "DeckLanding-v0", "rotorcraft": "DeckLandingRotorcraft-v0"}


def single_threaded(command: Callable[[argparse.Namespace], int]
                    ) -> Callable[[argparse.Namespace], int]:
    """Run ``command`` with single-threaded BLAS (:mod:`predictor._lib.blas`): the forecasts fit
    small matrices, for which OpenBLAS threads only add latency on shared cores."""

    @functools.wraps(command)
    def run(args: argparse.Namespace) -> int:
        from predictor._lib.blas import single_threaded_blas

        with single_threaded_blas():
            return command(args)

    return run


def _numbers(text: str, what: str, kind: type = float) -> list[Any]:
    """Comma-separated numbers (``kind=int``: integers), ``ValueError`` naming ``what``."""
    name = "numbers" if kind is float else "integers"
    try:
        values = [kind(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{what} must be comma-separated {name}, got {text!r}") from None
    if not values:
        raise ValueError(f"{what}: give at least one {name[:-1]}")
    bad = [v for v in values if not math.isfinite(v)]
    if bad:
        raise ValueError(f"{what} must be finite {name}, got {bad}")
    return values


def _predictors(text: str) -> list[str]:
    """Comma-separated predictor names: built-ins, and plug-ins (``package.module:Class`` or an
    installed ``deck_landing.predictors`` entry point), each checked before any work."""
    names = [x.strip() for x in str(text).split(",") if x.strip()]
    if not names:
        raise ValueError("give at least one predictor")
    for n in names:
        _predictor(n)
    return names


def _predictor(name: str) -> str:
    """One predictor name, checked: a built-in, or a plug-in that imports and meets the
    predictor contract (``ValueError`` naming it otherwise)."""
    from deck_env.forecasts.sources import is_builtin_predictor, plugin_predictor

    if not is_builtin_predictor(name):
        plugin_predictor(name)
    return name


def _at_least(value: int | None, what: str, least: int = 1) -> int | None:
    if value is not None and value < least:
        raise ValueError(f"{what} must be >= {least}, got {value}")
    return value


def _jobs(args: argparse.Namespace) -> int:
    """``--jobs`` (at least 1), :data:`DEFAULT_JOBS` when not given."""
    return DEFAULT_JOBS if args.jobs is None else int(_at_least(args.jobs, "--jobs"))


def env_id_of(args: argparse.Namespace) -> str:
    """The env id of ``--env`` / ``--env-id`` (default ``DeckLanding-v0``); ``ValueError`` when
    they disagree or the id is not one of :data:`ENVS`'."""
    name = getattr(args, "env", None)
    given = getattr(args, "env_id", None)
    if given is not None:
        key = str(given).removeprefix("deck_env:")
        if key not in ENVS.values():
            raise ValueError(f"--env-id {given!r} is not one of {sorted(ENVS.values())}")
        if name is not None and ENVS[name] != key:
            raise ValueError(f"--env {name} and --env-id {given} name different envs")
        return key
    return ENVS[name or "fixed-wing"]


def _env_kwargs(args: argparse.Namespace, predictors: list[str]) -> dict[str, Any]:
    """The env settings of ``--conditions``, ``--cache-dir`` and ``--env-kwargs``, checked
    (:func:`agents.commands.check_env_settings`) with every predictor the command uses, for the
    env of ``--env`` / ``--env-id``."""
    from agents.commands import check_env_settings, parse_env_kwargs

    kw = parse_env_kwargs(getattr(args, "env_kwargs", None))
    if "predictor" in kw:
        flag = "--predictors" if args.command in ("evaluate", "sweep") else "--predictor"
        raise ValueError(f"set the predictor with {flag}, not --env-kwargs")
    for name, flag in (("conditions", "--conditions"), ("cache_dir", "--cache-dir")):
        value = getattr(args, name, None)
        if value and name in kw:
            raise ValueError(f"{name} is given both by {flag} and by --env-kwargs")
        if value:
            kw[name] = (tuple(c.strip() for c in value.split(",") if c.strip())
                        if name == "conditions" else value)
    if getattr(args, "no_progress", False) and "progress" not in kw:
        kw["progress"] = False  # --no-progress / --quiet: the env's forecast lines too
    check_env_settings(kw, predictors, env_id_of(args))
    return kw


def _add_engine(p: argparse.ArgumentParser, what: str) -> None:
    """``--engine`` and ``--address`` (:mod:`agents.benchmark.ray_engine`)."""
    from agents.benchmark.ray_engine import ENGINES, INSTALL_HINT

    p.add_argument("--engine", default="local", choices=ENGINES,
                   help=f"local: this machine (--jobs processes); ray: {what} as Ray Tune "
                   "trials, on a local Ray instance using every core or on the cluster at "
                   f"--address (needs the extra: {INSTALL_HINT})")
    p.add_argument("--address", default=None,
                   help="with --engine ray: the Ray cluster to run on, host:port as printed by "
                   "`ray start --head` (or ray://host:port, or auto); default: start a local "
                   "Ray instance")


def _check_engine(args: argparse.Namespace) -> bool:
    """Whether the command runs on Ray; checks ``--engine``/``--address``/``--jobs`` and that
    Ray is installed, before any work."""
    if args.engine == "local":
        if args.address is not None:
            raise ValueError("--address is the Ray cluster of --engine ray; add --engine ray")
        return False
    if args.jobs is not None:
        raise ValueError("--jobs sets the local engine's worker processes; with --engine ray "
                         "the trials run on every CPU of the local Ray instance (or of the "
                         "cluster at --address)")
    from agents.commands import check_ray_address

    check_ray_address(args.address)
    return True


@contextlib.contextmanager
def _new_dirs_removed_on_error(paths: Sequence[Any]) -> Iterator[None]:
    """If the block fails or is interrupted (Ctrl-C), remove the folders among ``paths`` it
    created (the output checks create them, and their missing parents) and every folder left
    empty inside them: a failed run (e.g. an unreachable --address) leaves no new empty folder
    behind. A folder that existed before the block, or that holds a file, is never removed
    (nor, then, the folders above it)."""
    new = []
    for p in paths:
        p = Path(p).absolute()
        if p.exists() or p.is_symlink():
            continue
        chain = [p]  # p and its missing parents, up to the highest one the block will create
        while not chain[-1].parent.exists() and chain[-1].parent != chain[-1]:
            chain.append(chain[-1].parent)
        new.append(chain)
    try:
        yield
    except BaseException:
        for chain in new:
            if chain[0].is_dir() and not chain[0].is_symlink():
                # bottom-up: a new folder's subfolders are new too; rmdir takes empty ones only
                for root, _dirs, _files in os.walk(chain[0], topdown=False):
                    with contextlib.suppress(OSError):
                        os.rmdir(root)
            for d in chain:
                if not d.exists():  # removed already (another path's tree), or never made
                    continue
                try:
                    d.rmdir()  # only if empty
                except OSError:
                    break
        raise


def _add_common(p: argparse.ArgumentParser, predictors_flag: bool = True) -> None:
    from agents.commands import add_env_kwargs
    from deck_env.motion.synthesis import CONDITION_NAMES

    p.add_argument("--conditions", default=None,
                   help="sea conditions, comma-separated, from "
                   f"{', '.join(CONDITION_NAMES)} (default: the env's, moderate)")
    p.add_argument("--cache-dir", default=None,
                   help="forecast cache directory (default: $DECK_LANDING_CACHE, else "
                   "$XDG_CACHE_HOME/deck-landing, else ~/.cache/deck-landing)")
    p.add_argument("--env", choices=sorted(ENVS), default=None,
                   help="fixed-wing (DeckLanding-v0, the default) or rotorcraft "
                   "(DeckLandingRotorcraft-v0)")
    p.add_argument("--env-id", default=None, metavar="ID",
                   help="the env by its Gymnasium id instead of --env: "
                   + ", ".join(ENVS.values()))
    add_env_kwargs(p)
    if predictors_flag:
        p.add_argument("--jobs", type=int, default=None,
                       help=f"worker processes (default {DEFAULT_JOBS}: min(2, CPU cores))")
        p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _predictor_arg(text: str) -> str:
    """argparse type of ``--predictor``: :func:`_predictor`, its error as argparse's."""
    import argparse

    try:
        return _predictor(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc


def _records(specs: list[str], args: argparse.Namespace) -> dict[str, list[Any]] | None:
    """``--records SPLIT=FILE,...`` read with the loader flags
    (:func:`agents.commands.motion.loader_options`): ``{split: [MotionRecord, ...]}``, or
    ``None`` without ``--records``. Errors name the flag, the split or the file."""
    from agents.commands.motion import loader_options
    from deck_env.motion import load_motion
    from deck_env.records import SPLITS

    if not specs:
        return None
    options = loader_options(args)
    out: dict[str, list[Any]] = {}
    for spec in specs:
        split, sep, files = spec.partition("=")
        split = split.strip()
        if not sep or split not in SPLITS or split == "all":
            raise ValueError(f"--records {spec!r}: write SPLIT=FILE[,FILE...] with SPLIT one of "
                             "train, validation, test")
        if split in out:
            raise ValueError(f"--records: split {split!r} is given twice")
        paths = [f.strip() for f in files.split(",") if f.strip()]
        if not paths:
            raise ValueError(f"--records {spec!r}: name at least one file")
        out[split] = [load_motion(f, **options) for f in paths]
    missing = [s for s in ("validation", "test") if s not in out]
    if missing:
        raise ValueError(f"--records: the benchmark selects on validation and reports on test; "
                         f"give {', '.join(missing)}= files too")
    return out


def register(subparsers: Any) -> None:
    from agents.benchmark.sweep import SWEEP_PARAMS
    from agents.commands import examples
    from agents.commands.motion import add_loader_flags
    from agents.policy import ALGO as POLICY_ALGO
    from agents.registry import AGENT_NAMES
    from agents.sb3 import ALGOS
    from deck_env.forecasts import PREDICTOR_NAMES

    names = ", ".join(PREDICTOR_NAMES)
    p = subparsers.add_parser(
        "evaluate",
        help="benchmark the landing-decision agents with each predictor (the main job)",
        description="Evaluate always-land, random, threshold (per predictor, margin and "
        "decision-window sweeps), current-state threshold and oracle agents on the test split's "
        "published seeds; print a table and write decisions.md, decisions/results.json, "
        "decisions/episodes.csv.gz (every episode) and PNG plots to -o DIR, one run id in "
        "every file. The comparisons are paired (common random numbers) with their minimum "
        "detectable difference; --full runs the committed report's design. The first run also "
        "computes each predictor's forecasts of the validation and test records.",
        epilog=examples("deck-landing evaluate -o results",
                        "deck-landing evaluate --quick -o /tmp/quick --predictors sine,none,oracle",
                        "deck-landing evaluate -o results --conditions low,high "
                        "--env-kwargs decision_dt=0.25",
                        "deck-landing evaluate --env rotorcraft --quick -o /tmp/rotorcraft"),
    )
    p.add_argument("-o", "--output", default="decisions-report", help="output folder")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true",
                      help="a smoke run (its measured time: docs/benchmarks/cli.md), fewer "
                      "episodes, predictors and margins: "
                      + ", ".join(f"{k} {v}" for k, v in EVALUATE_QUICK.items()
                                  if v is not None))
    size.add_argument("--full", action="store_true",
                      help="the committed report's design (its measured time: the Setup of "
                      "docs/benchmarks/decisions.md): "
                      f"{EVALUATE_FULL['episodes']} test episodes per headline row, the "
                      "benchmark's curve, validation and confirmation sizes, predictors "
                      f"{EVALUATE_FULL['predictors']}")
    p.add_argument("--episodes", type=int, default=None,
                   help=f"test episodes per headline row (default "
                   f"{EVALUATE_DEFAULTS['episodes']}; the curves, the validation sweeps and "
                   f"the confirmation use {EVALUATE_DEFAULTS['curve']}, "
                   f"{EVALUATE_DEFAULTS['validation']} and {EVALUATE_DEFAULTS['confirm']}, "
                   "capped at it)")
    p.add_argument("--predictors", default=None,
                   help=f"comma-separated predictor names from {names} or plug-ins "
                   "'package.module:Class' "
                   f"(default {EVALUATE_DEFAULTS['predictors']}; with --env rotorcraft "
                   f"{ROTORCRAFT_EVALUATE_DEFAULTS['predictors']})")
    p.add_argument("--margins", default=None, help="comma-separated threshold margins "
                   f"(default {EVALUATE_DEFAULTS['margins']})")
    p.add_argument("--windows", default=None,
                   help="comma-separated decision windows [s] swept at margin 0.1, in "
                   f"[1, 18], or 'none' to skip (default {EVALUATE_DEFAULTS['windows']}; "
                   "none with --env rotorcraft)")
    p.add_argument("--risk-predictors", default="",
                   help="comma-separated predictors the risk-aware agent (forecast_intervals="
                   "True, alpha selected on validation) runs with, compared with the threshold "
                   "agent on the same predictor (default: none; not 'none', not the rotorcraft)")
    p.add_argument("--alphas", default=None,
                   help="comma-separated risk levels in (0, 1) the risk-aware agent sweeps "
                   "(default agents.risk_aware.DEFAULT_ALPHAS)")
    p.add_argument("--agent", action="append", default=[], metavar="AGENT",
                   help="add your agent as a row on the same test episodes (repeatable): a "
                   "model .zip, a plug-in 'package.module:Class' or a deck_landing.agents entry "
                   f"point, or one of {', '.join(AGENT_NAMES)}; labelled by what you typed")
    p.add_argument("--records", action="append", default=[], metavar="SPLIT=FILE[,FILE...]",
                   help="your own motion files instead of the synthesised set (repeatable, one "
                   "per split: validation=a.csv,b.csv --records test=c.csv; train= fits the "
                   "shrinkage weights, else the predictors run unshrunk), read with the "
                   "loader flags (--columns/--units/--frame/--decimal/--fs/--header/"
                   "--skip-rows/--delimiter/--resample/--max-gap-s) before any work")
    add_loader_flags(p)
    p.add_argument("--agent-predictor", default=None, type=_predictor_arg,
                   help="predictor in the loop of the --agent rows (default: a model's own, "
                   "else ar when it runs, else the first of --predictors)")
    _add_common(p)
    p.set_defaults(func=single_threaded(cmd_evaluate))

    p = subparsers.add_parser(
        "sweep", help="threshold sweep: trade-off curves per predictor",
        description="Sweep a ThresholdAgent parameter (margin or one per-limit threshold) per "
        "predictor; print the points and write sweep.json, episodes.csv and tradeoff.png to "
        "-o DIR (one run id in every file).",
        epilog=examples("deck-landing sweep -o sweep --predictors sine,none --values 0,0.2,0.4",
                        "deck-landing sweep --env rotorcraft -o sweep --predictors ar,none",
                        "deck-landing sweep -o sweep --param max_sink_rate --values 5,6,7",
                        "deck-landing sweep -o sweep --engine ray",
                        "deck-landing sweep -o sweep --engine ray --address 10.0.0.5:6379 "
                        "--cache-dir /shared/deck-landing-cache"),
    )
    p.add_argument("-o", "--output", default="sweep-report", help="output folder")
    p.add_argument("--param", default="margin", choices=SWEEP_PARAMS, help="parameter to sweep")
    p.add_argument("--values", default="-0.2,0,0.2,0.4,0.6", help="comma-separated values")
    p.add_argument("--predictors", default="sine,persistence,none,oracle",
                   help=f"comma-separated predictor names from {names} or plug-ins "
                   "'package.module:Class'")
    p.add_argument("--episodes", type=int, default=200, help="episodes per point")
    _add_common(p)
    _add_engine(p, "each (predictor, value) point")
    p.set_defaults(func=single_threaded(cmd_sweep))

    p = subparsers.add_parser(
        "train", help="train a Stable-Baselines3 policy (PPO, DQN or the MaskablePPO policy)",
        description="Train on the train split with an EvalCallback on the validation split "
        "(model selection never sees the test split); save the "
        "model, its JSON config and, after evaluating it on the test seeds, the evaluation "
        "(<model>.evaluation.json, every episode included). --algo maskable-ppo trains "
        "agents.policy.train_policy's policy: sb3-contrib MaskablePPO on the report's cost, "
        "residual on the threshold agent of agents.policy.POLICY_SETTINGS['base'] (selected "
        "on validation for the ar predictor), the checkpoint cheapest on the validation split.",
        epilog=examples("deck-landing train --algo ppo -o models/ppo.zip",
                        "deck-landing train --env rotorcraft --timesteps 20000 -o models/heli.zip",
                        "deck-landing train --algo dqn --timesteps 50000 --predictor ar "
                        "-o models/dqn.zip",
                        "deck-landing train --engine ray --seeds 0,1,2 -o models/ppo.zip"),
    )
    p.add_argument("--algo", default="ppo", type=str.lower, choices=(*ALGOS, POLICY_ALGO),
                   help="algorithm")
    p.add_argument("--timesteps", type=int, default=None,
                   help="total timesteps (default from agents/hyperparams)")
    p.add_argument("--n-envs", type=int, default=None,
                   help="parallel envs (default from agents/hyperparams)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the envs and the algorithm (default 0)")
    p.add_argument("--seeds", default=None,
                   help="several seeds, comma-separated: one model each, saved as "
                   "<stem>_seed<N>.zip beside -o (with --engine ray, one Ray Tune trial each)")
    p.add_argument("--predictor", default="sine", type=_predictor_arg,
                   help=f"predictor in the loop: {names}, or a plug-in 'package.module:Class' "
                   "(or a deck_landing.predictors entry point)")
    p.add_argument("-o", "--output", default=None,
                   help="model path (.zip; default models/<algo>.zip)")
    p.add_argument("--eval-freq", type=int, default=None,
                   help="evaluate on the validation split every this many timesteps (0: never; "
                   "default 10000, for maskable-ppo agents.policy.POLICY_SETTINGS's)")
    p.add_argument("--eval-episodes", type=int, default=100,
                   help="test episodes to evaluate the trained policy on (0: skip)")
    p.add_argument("--log-dir", default=None, metavar="DIR",
                   help="write SB3's training log here: progress.csv (and TensorBoard event "
                   "files when tensorboard is installed); with --seeds one subfolder seed<N> "
                   "per seed")
    _add_common(p)
    _add_engine(p, "each seed's training run")
    p.set_defaults(func=single_threaded(cmd_train))

    p = subparsers.add_parser(
        "play", help="render one episode of an agent to a GIF, an MP4 or PNG frames",
        description="Run one episode with render_mode='rgb_array'; -o ending in .gif writes an "
        "animated GIF, .mp4 a video (needs ffmpeg), otherwise a folder of PNG frames "
        "(frame_0000.png, ...; an earlier run's frames there are replaced).",
        epilog=examples("deck-landing play --agent threshold -o episode.gif",
                        "deck-landing play --env rotorcraft --agent energy-index -o heli.gif",
                        "deck-landing play --agent models/ppo.zip --seed 1000003 -o frames/"),
    )
    p.add_argument("--agent", default="threshold",
                   help=f"{', '.join(AGENT_NAMES)}, or a model .zip saved by train")
    p.add_argument("--predictor", default="sine", type=_predictor_arg,
                   help=f"predictor in the loop: {names}, or a plug-in 'package.module:Class' "
                   "(or a deck_landing.predictors entry point)")
    p.add_argument("--margin", type=float, default=0.1, help="threshold agents' margin")
    p.add_argument("--seed", type=int, default=None,
                   help="episode seed, >= 0 (default agents.evaluation.TEST_SEEDS[0])")
    p.add_argument("--fps", type=float, default=4.0, help="frames per second of a GIF or MP4")
    p.add_argument("--max-frames", type=int, default=None, help="stop after this many frames")
    p.add_argument("-o", "--output", default="episode.gif", help="GIF/MP4 path or PNG folder")
    _add_common(p, predictors_flag=False)
    p.set_defaults(func=single_threaded(cmd_play))


def _check_windows(windows: list[float]) -> None:
    if any(not 1.0 <= w <= 18.0 for w in windows):
        raise ValueError(f"--windows must lie in [1, 18] s (within the groove): {windows}")


def _extra_agents(specs: list[str], predictor: str | None, predictors: list[str],
                  env_id: str = "DeckLanding-v0",
                  env_kwargs: dict[str, Any] | None = None) -> dict[str, tuple[Any, str]]:
    """``--agent`` rows: name -> (agent, predictor in its loop), each agent made (a model
    loaded: a plain SB3 zip with the run's ``env_id`` and ``env_kwargs``) before any work. The
    predictor: ``--agent-predictor``, else a model config's own (a built-in), else ``ar`` when
    the run has it, else the first of ``--predictors``."""
    from agents.registry import make_agent

    out: dict[str, tuple[Any, str]] = {}
    for spec in specs:
        if spec in out:
            raise ValueError(f"--agent {spec!r} is given twice")
        agent = make_agent(spec, env_id=env_id, env_kwargs=env_kwargs)
        own = ((getattr(agent, "config", None) or {}).get("env_kwargs") or {}).get("predictor")
        pred = predictor or own or ("ar" if "ar" in predictors else predictors[0])
        out[spec] = (agent, _predictor(str(pred)))
    return out


def cmd_evaluate(args: argparse.Namespace) -> int:
    from agents.benchmark.decisions import run_benchmark
    from agents.benchmark.reports import REPORT_SUBDIR, text_table, write_report
    from agents.commands import check_env_settings
    from predictor._lib.atomic_io import check_writable_dir

    env_id = env_id_of(args)
    rotorcraft = env_id == ENVS["rotorcraft"]
    if rotorcraft:
        defaults = (ROTORCRAFT_EVALUATE_QUICK if args.quick else ROTORCRAFT_EVALUATE_FULL
                    if args.full else ROTORCRAFT_EVALUATE_DEFAULTS)
    else:
        defaults = (EVALUATE_QUICK if args.quick else EVALUATE_FULL if args.full
                    else EVALUATE_DEFAULTS)
    episodes = _at_least(args.episodes, "--episodes") or defaults["episodes"]
    sizes = {k: (None if defaults[k] is None else min(defaults[k], episodes))
             for k in ("validation", "curve", "confirm")}
    predictors = _predictors(args.predictors or defaults["predictors"])
    margins = _numbers(args.margins or defaults["margins"], "--margins")
    windows_text = args.windows or defaults["windows"]
    if rotorcraft and windows_text != "none":
        raise ValueError("--windows does not apply to the rotorcraft env (it has no decision "
                         "window); leave it out")
    windows = [] if windows_text == "none" else _numbers(windows_text, "--windows")
    _check_windows(windows)
    _jobs(args)
    risk = _predictors(args.risk_predictors) if args.risk_predictors.strip() else []
    if risk and (rotorcraft or "none" in risk):
        raise ValueError("--risk-predictors: the risk-aware agent needs DeckLanding-v0 and a "
                         "forecast (not 'none')")
    alphas = None if args.alphas is None else _numbers(args.alphas, "--alphas")
    if alphas is not None and not all(0.0 < a < 1.0 for a in alphas):
        raise ValueError(f"--alphas must lie strictly between 0 and 1, got {alphas}")
    kw = _env_kwargs(args, predictors + ["none"])
    records = _records(args.records, args)
    if records is not None:
        for name in ("records", "conditions"):
            if name in kw:
                raise ValueError(f"--records replaces the synthesised set: drop {name} from "
                                 "--env-kwargs / --conditions")
        kw["records"] = records
        check_env_settings(dict(kw, split="test"), predictors + ["none"], env_id)
    extra = _extra_agents(args.agent, args.agent_predictor, predictors, env_id,
                          kw)  # loaded before any work
    report_dir = os.path.join(args.output, REPORT_SUBDIR)
    with _new_dirs_removed_on_error([args.output, report_dir]):  # a failed run leaves none
        check_writable_dir(args.output)  # before the work
        check_writable_dir(report_dir)
        bench = run_benchmark(predictors, margins, windows=windows or [], n_episodes=episodes,
                              n_validation=sizes["validation"], n_curve=sizes["curve"],
                              n_confirm=sizes["confirm"],
                              env_kwargs=kw, n_jobs=_jobs(args), progress=not args.no_progress,
                              env_id=env_id, risk_predictors=risk, alphas=alphas,
                              extra_agents=extra)
        print(text_table(bench.rows))
        title = "Rotorcraft recovery benchmark" if rotorcraft else "Landing-decision benchmark"
        paths = write_report(bench, args.output, title=title)
    print(f"\n{len(bench.rows)} rows, {episodes} test episodes each, "
          f"{bench.timings_s['total']:g} s; "
          f"wrote {paths['markdown']} and {paths['markdown'].parent / REPORT_SUBDIR}/")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from agents.benchmark.reports import sweep_text_table, write_sweep
    from agents.benchmark.sweep import threshold_sweep
    from predictor._lib.atomic_io import check_writable_dir

    on_ray = _check_engine(args)
    predictors = _predictors(args.predictors)
    values = _numbers(args.values, "--values")
    _at_least(args.episodes, "--episodes")
    _jobs(args)
    kw = _env_kwargs(args, predictors + ["none"])
    with _new_dirs_removed_on_error([args.output]):
        check_writable_dir(args.output)  # before the work
        sweep_args = dict(param=args.param, env_kwargs=kw, n_episodes=args.episodes,
                          progress=not args.no_progress, env_id=env_id_of(args))
        if on_ray:
            from agents.benchmark.ray_engine import RayEngine, RaySession

            with RaySession(address=args.address):  # connected before any work
                sweep = threshold_sweep(predictors, values, engine=RayEngine(args.address),
                                        **sweep_args)
        else:
            sweep = threshold_sweep(predictors, values, n_jobs=_jobs(args), **sweep_args)
    print(sweep_text_table(sweep))
    paths = write_sweep(sweep, args.output)
    print(f"wrote {paths['tradeoff']}, {paths['json']} and {paths['episodes']}")
    return 0


def evaluation_path(model_path: Any) -> Any:
    """Where ``train`` saves the trained policy's evaluation: ``m.zip`` -> ``m.evaluation.json``."""
    from agents.sb3 import config_path

    cfg = config_path(model_path)
    return cfg.with_name(cfg.stem + ".evaluation.json")


def _report_trained(agent: Any) -> None:
    cfg = agent.config
    print(f"trained {cfg['algo']} for {cfg['total_timesteps']} timesteps (seed {cfg['seed']}) in "
          f"{cfg['wall_time_s']:g} s ({cfg['timesteps_per_s']:g} steps/s); saved {agent.path}")


def _save_evaluation(agent: Any, res: Any, target: Any) -> None:
    """Print the evaluation's summary and save it (every episode) to ``target``."""
    import json

    from agents.metrics import metric
    from predictor._lib.atomic_io import atomic_write_text
    from predictor._lib.jsonable import to_jsonable
    from predictor._lib.provenance import provenance

    for key, value in res.summary.items():  # the tables' labels and units (agents.metrics)
        m = metric(key)
        print(f"  {m.heading:30s} {m.format(value.value, value.low, value.high)}")
    data = to_jsonable({"model": str(agent.path), "n_episodes": len(res.episodes),
                        **res.to_dict(episodes=True), "versions": provenance()})
    path = atomic_write_text(target, json.dumps(data, indent=1) + "\n")
    print(f"saved the evaluation to {path}")


def cmd_train(args: argparse.Namespace) -> int:
    from agents.benchmark.ray_engine import check_seeds, eval_dir, seed_paths
    from agents.evaluation import evaluate
    from agents.policy import ALGO as POLICY_ALGO
    from agents.sb3 import config_path, train
    from predictor._lib.atomic_io import check_writable_dir, check_writable_file

    on_ray = _check_engine(args)
    _at_least(args.timesteps, "--timesteps")
    _at_least(args.n_envs, "--n-envs")
    _at_least(args.eval_freq, "--eval-freq", 0)
    _at_least(args.eval_episodes, "--eval-episodes", 0)
    if args.seeds is not None and args.seed is not None:
        raise ValueError("give --seed or --seeds, not both")
    if args.seeds is not None:
        try:
            seeds = check_seeds(_numbers(args.seeds, "--seeds", int))
        except ValueError as exc:
            raise ValueError(f"--seeds: {exc}") from None
    else:
        seeds = [0 if args.seed is None else args.seed]
    kw = dict(_env_kwargs(args, [args.predictor]), predictor=args.predictor)
    output = args.output or f"models/{args.algo}.zip"
    env_id = env_id_of(args)
    is_policy = args.algo == POLICY_ALGO
    if is_policy and on_ray:
        raise ValueError(f"--algo {POLICY_ALGO} trains on the local engine only; leave out "
                         "--engine ray")
    if is_policy and env_id != ENVS["fixed-wing"]:
        raise ValueError(f"--algo {POLICY_ALGO} is the DeckLanding-v0 policy (its base is the "
                         "fixed-wing threshold agent); use ppo or dqn for the rotorcraft")
    eval_freq = 10_000 if args.eval_freq is None else args.eval_freq
    paths = seed_paths(output, seeds)
    folders = {p.parent for p in paths}
    if eval_freq > 0:
        folders |= {eval_dir(p) for p in paths}
    if args.log_dir is not None and on_ray:
        raise ValueError("--log-dir is not available with --engine ray (each trial logs to "
                         "its Ray Tune trial folder)")
    log_dirs = {s: None if args.log_dir is None else
                (Path(args.log_dir) if len(seeds) == 1 else Path(args.log_dir) / f"seed{s}")
                for s in seeds}
    folders |= {d for d in log_dirs.values() if d is not None}
    with _new_dirs_removed_on_error(sorted(folders)):
        for d in log_dirs.values():
            if d is not None:
                check_writable_dir(d, "log directory")
        check_writable_file(output, "model output")  # -o itself: not a folder, say
        for target in paths:  # before the work
            for f in (target, config_path(target), evaluation_path(target)):
                check_writable_file(f, "model output")
            if eval_freq > 0:
                check_writable_dir(eval_dir(target), "evaluation log directory")
        if on_ray:
            from agents.benchmark.ray_engine import RaySession, train_seeds_ray

            with RaySession(address=args.address):  # connected before any work
                runs = train_seeds_ray(
                    args.algo, seeds, kw, path=output, total_timesteps=args.timesteps,
                    n_envs=args.n_envs, eval_freq=eval_freq,
                    eval_episodes=args.eval_episodes, address=args.address,
                    progress=not args.no_progress, env_id=env_id)
            for run, target in zip(runs, paths, strict=True):
                _report_trained(run.agent)
                if run.evaluation is not None:
                    _save_evaluation(run.agent, run.evaluation, evaluation_path(target))
            return 0
        for seed, target in zip(seeds, paths, strict=True):  # the local engine, inside too
            if is_policy:
                from agents.policy import train_policy

                settings = {} if args.eval_freq is None else {"eval_freq": args.eval_freq}
                agent = train_policy(kw, total_timesteps=args.timesteps, n_envs=args.n_envs,
                                     seed=seed, path=target, settings=settings,
                                     progress=not args.no_progress, log_dir=log_dirs[seed])
            else:
                agent = train(args.algo, env_kwargs=kw, total_timesteps=args.timesteps,
                              n_envs=args.n_envs, seed=seed, path=target,
                              progress=not args.no_progress, eval_freq=eval_freq,
                              env_id=env_id, log_dir=log_dirs[seed])
            _report_trained(agent)
            if args.eval_episodes > 0:
                res = evaluate(agent, kw, n_episodes=args.eval_episodes, n_jobs=_jobs(args),
                               progress=not args.no_progress, env_id=env_id)
                _save_evaluation(agent, res, evaluation_path(target))
    return 0


def cmd_play(args: argparse.Namespace) -> int:
    from agents.benchmark.play import VIDEO_SUFFIXES, check_fps, check_output, play
    from agents.evaluation import TEST_SEEDS
    from agents.registry import make_agent

    _at_least(args.seed, "--seed", 0)
    check_fps(args.fps, "--fps")
    _at_least(args.max_frames, "--max-frames")
    kw = _env_kwargs(args, [args.predictor])
    if "render_mode" in kw:
        raise ValueError("play renders render_mode='rgb_array' frames; do not set render_mode "
                         "in --env-kwargs")
    out = Path(args.output)  # a video file, or a folder of PNG frames
    folder = out.parent if out.suffix.lower() in VIDEO_SUFFIXES else out
    with _new_dirs_removed_on_error([folder]):  # a failed or interrupted run leaves none
        check_output(args.output)  # before the work
        kw["predictor"] = args.predictor
        agent = make_agent(args.agent, margin=args.margin, env_id=env_id_of(args),
                           env_kwargs=kw)
        seed = TEST_SEEDS[0] if args.seed is None else args.seed
        record, paths = play(agent, args.output, kw, seed=seed, fps=args.fps,
                             max_frames=args.max_frames, env_id=env_id_of(args))
    print(f"episode seed {seed}: outcomes {', '.join(record.outcomes)}; "
          f"{record.n_steps} steps; wrote {paths[0] if len(paths) == 1 else paths[0].parent}")
    return 0
