"""``cartesian-smc benchmark``: every controller tuned by one search, scored on held-out errors."""

from __future__ import annotations

from pathlib import Path

from .args import add_scenario, add_task, scenario_fields, scheduler, task_fields
from .interrupt import Interrupted

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Register ``benchmark`` on ``subparsers``."""
    bench = subparsers.add_parser(
        "benchmark",
        help="tune every controller by the same search, score it on held-out errors",
        description="Search each controller's gains with Optuna's TPE (same seed, same budget "
        "of closed-loop runs, tuning seeds disjoint from the held-out ones), then run every "
        "controller on held-out per-parameter errors, the uniform ±95 % error and one "
        "perturbation family at a time, with the actuators saturated; write leaderboard.md, "
        "leaderboard.csv, runs.csv, gains.json, benchmark.json and figures into DIR. "
        "Resumable: rerun the same command.",
    )
    bench.add_argument("--robot", nargs="+", default=["paper"], help="robots (default paper)")
    add_task(bench, "every --robot")
    bench.add_argument(
        "--controllers", nargs="+", default=["all"], metavar="NAME",
        help="controllers, or all (default): case1 case2 tbg osc jt_pd smc_bl "
        "adaptive_jacobian joint_pd; a controller of your own as package.module:Class, "
        "tuned from the gain_space its class declares",
    )
    add_scenario(bench, "its task (robot, trajectory, start, gravity, ...), step and length; "
                 "its controller, gains, errors and conditions are the benchmark's")
    bench.add_argument("--quick", action="store_true",
                       help="the quick protocol (budget 16, 3 seeds, levels 0, 50, 95 %%): "
                       "minutes, for CI and a first look")
    bench.add_argument("--budget", type=int, help="closed-loop runs of the search per "
                       "controller and robot (default 256; quick 16)")
    bench.add_argument("--seeds", type=int, help="held-out seeds per level and family "
                       "(default 20; quick 3)")
    bench.add_argument("--levels", help="per-parameter error levels, e.g. 0,0.25,0.5,0.95")
    bench.add_argument("--success-mm", type=float, help="success threshold on the RMS error "
                       "over the last third, mm (default 5)")
    bench.add_argument("--search-seed", type=int, help="seed of the search (default 0)")
    bench.add_argument("--workers", type=int, help="local processes (default: one per core)")
    bench.add_argument("--scheduler", type=scheduler, metavar="ADDRESS", help="Dask scheduler")
    bench.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    bench.add_argument("--no-progress", dest="progress", action="store_false")
    bench.set_defaults(handler=run)


def protocol_of(args):
    """The :class:`~cartesian_smc.study.benchmark.protocol.Protocol` of the options."""
    from ..study.benchmark.protocol import Protocol
    from ..study.scenario import ALL_CONTROLLERS

    controllers = tuple(dict.fromkeys(
        c for name in args.controllers for c in (ALL_CONTROLLERS if name == "all" else (name,))
    ))
    settings = {"controllers": controllers, "robots": tuple(args.robot)}
    base = task_fields(args)
    fields = scenario_fields(args)
    if fields:
        settings.update(robots=(fields.get("robot", "paper"),), dt=fields.pop("dt"),
                        duration=fields.pop("duration"))
        base = {**fields, **base}
    base.pop("robot", None)
    settings["base"] = base
    for option, name in (("budget", "budget"), ("seeds", "seeds"),
                         ("search_seed", "search_seed")):
        if getattr(args, option) is not None:
            settings[name] = getattr(args, option)
    if args.success_mm is not None:
        settings["success_m"] = args.success_mm * 1e-3
    if args.levels is not None:
        try:
            settings["levels"] = tuple(float(e) for e in args.levels.split(","))
        except ValueError:
            raise ValueError(f"--levels {args.levels!r}: give numbers, e.g. 0,0.5,0.95") from None
    return Protocol.quick(**settings) if args.quick else Protocol(**settings)


def run(args) -> int:
    """``benchmark``: tune, evaluate and rank; the leaderboard and its files in --out."""
    from ..io.files import output_folder
    from ..study.benchmark.runner import figure_paths, run_benchmark

    protocol = protocol_of(args)
    output_folder(args.out)
    runs = len(protocol.robots) * len(protocol.controllers) * protocol.trials * \
        protocol.tuning_cases
    print(f"{runs} tuning runs, then the held-out cases; sweeps go to {args.out / 'work'}",
          flush=True)
    try:
        run_benchmark(protocol, args.out, workers=args.workers, scheduler=args.scheduler,
                      progress=args.progress)
    except KeyboardInterrupt:
        raise Interrupted(
            f"the runs done are kept in {args.out / 'work'}; rerun the same command to resume"
        ) from None
    names = ("leaderboard.md", "leaderboard.csv", "runs.csv", "gains.json", "benchmark.json")
    figures = [path for robot in protocol.robots for path in figure_paths(args.out, robot)]
    for path in [*(args.out / name for name in names), *figures]:
        print(f"wrote {path}")
    return 0
