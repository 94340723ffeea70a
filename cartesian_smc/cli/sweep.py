"""``cartesian-smc sweep``: a grid or Monte Carlo over scenario fields, resumable."""

from __future__ import annotations

import time

from .args import (
    add_gravity,
    add_scenario,
    add_task,
    add_timing,
    add_trajectory,
    controller_name,
    folder,
    given,
    number_range,
    scenario_fields,
    scheduler,
    seed,
    task_fields,
    trajectory_fields,
    workers,
)
from .interrupt import Interrupted, rows_kept

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Register ``sweep`` on ``subparsers``."""
    from ..study.sweep import FIELDS

    sw = subparsers.add_parser(
        "sweep",
        help="a grid or Monte Carlo over scenario fields, in parallel, resumable",
        description="Run the paper's experiments over a grid of scenario fields "
        "(--vary, repeatable: their product) or a seeded Monte Carlo "
        "(--sample FIELD=LOW:HIGH ... --samples N).  Rows (metrics, or a "
        "status and reason for a failed run) are appended to DIR/rows.csv "
        "as points finish; rerun with the same DIR to resume.  Writes the "
        "error against each varied field, and a heat map for two.  Fields: "
        + ", ".join(f"{k} ({u})" for k, u in FIELDS.items()),
    )
    sw.add_argument(
        "--controller",
        nargs="+",
        type=controller_name,
        metavar="NAME",
        help="controllers (default the paper's three, or the --scenario file's; baselines "
        "too, and your own as package.module:Class)",
    )
    sw.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="FIELD=START:STOP:COUNT",
        help="a grid axis, e.g. param_error=-0.95:0.95:21 or K_d=20,40,60",
    )
    sw.add_argument(
        "--sample",
        action="append",
        type=number_range,
        default=[],
        metavar="FIELD=LOW:HIGH",
        help="a Monte Carlo range (with --samples)",
    )
    sw.add_argument("--samples", type=int, default=100, help="Monte Carlo points per controller")
    sw.add_argument(
        "--seeds", type=int, default=1, help="seeds per grid point (random errors, noise)"
    )
    sw.add_argument("--seed", type=seed, default=0, help="seed of a Monte Carlo draw")
    sw.add_argument(
        "--random-error",
        action="store_true",
        help="per-parameter random errors within ±|param_error| instead of uniform ones",
    )
    sw.add_argument("--saturate", action="store_true", help="clip torques at the URDF limits")
    sw.add_argument("--robot",
                    help="paper (default), an example-robot-data name, or a .urdf; its "
                    "default scenario")
    add_scenario(sw, "the base of every point (robot, task, trajectory, errors, conditions; "
                 "its gains when only its controller is swept)")
    add_task(sw)
    add_gravity(sw, default=None)
    add_trajectory(sw)
    add_timing(sw, defaults=False)
    sw.add_argument(
        "--scheduler",
        type=scheduler,
        metavar="ADDRESS",
        help="Dask scheduler, e.g. tcp://host:8786",
    )
    sw.add_argument("--workers", type=workers, help="local processes (default: one per core)")
    sw.add_argument("--out", type=folder, required=True, metavar="DIR", help="output folder")
    sw.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    sw.set_defaults(handler=run)


def run(args) -> int:
    """``sweep``: a grid or Monte Carlo over scenario fields, resumable, its table in --out."""
    from ..io.files import output_folder
    from ..io.processes import default_workers
    from ..model.assets import DEFAULT_GRAVITY
    from ..study.sweep import grid, monte_carlo, parse_vary, sweep, sweep_figures

    base = {"duration": 3.0, "dt": 1e-3, "robot": "paper", **scenario_fields(args, whole=True)}
    own = base.pop("controller", None)
    gains = base.pop("gains", {})
    controllers = args.controller or ([own] if own else ["case1", "case2", "tbg"])
    if gains and set(controllers) == {own}:
        base["gains"] = gains
    base.update(given(args, ("robot", "duration", "dt")))
    base["gravity"] = args.gravity or base.get("gravity") or (
        DEFAULT_GRAVITY if base["robot"] == "paper" else "")
    base.update(task_fields(args))
    base.update(trajectory_fields(args, base.get("trajectory")))
    if args.random_error:
        base["random_error"] = True
    if args.saturate:
        base["saturate"] = True
    if bool(args.vary) == bool(args.sample):
        raise ValueError("give --vary (a grid) or --sample with --samples (Monte Carlo), not both")
    if args.vary:
        varies = [parse_vary(spec) for spec in args.vary]
        points = grid(controllers, varies, args.seeds, base)
        fields = [v.field for v in varies]
    else:
        ranges = dict(args.sample)
        points = monte_carlo(controllers, ranges, args.samples, args.seed, base)
        fields = list(ranges)
    count = args.workers or default_workers()
    where = args.scheduler or f"{count} local worker{'s' if count > 1 else ''}"
    many = f"{len(points)} point{'s' if len(points) > 1 else ''}"
    print(f"{many} on {where}; rows go to {args.out / 'rows.csv'}", flush=True)
    output_folder(args.out)
    start = time.perf_counter()
    try:
        frame = sweep(
            points, args.out, workers=args.workers, scheduler=args.scheduler, progress=args.progress
        )
        elapsed = time.perf_counter() - start
        figures = sweep_figures(frame, fields, args.out) if args.vary else []
    except KeyboardInterrupt:  # in the runs or in the figures: the rows say what was kept
        raise Interrupted(rows_kept(args.out / "rows.csv", len(points))) from None
    counts = frame["status"].value_counts().to_dict()
    print(f"done in {elapsed:.1f} s: " + ", ".join(f"{n} {k}" for k, n in counts.items()))
    for path in [args.out / "rows.csv", *figures]:
        print(f"wrote {path}")
    return 0
