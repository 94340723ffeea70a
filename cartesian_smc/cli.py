"""Command-line interface: ``cartesian-smc``.

``cartesian-smc reproduce --out DIR``
    The paper's three experiments: data, figures, summary and report.
``cartesian-smc simulate --controller {case1,case2,tbg} [options] --out DIR``
    One run, with any gain or scenario setting changed.
``cartesian-smc view RESULT.npz [--html FILE | --zmq-url URL] [--speed S]``
    Play a saved result live in meshcat, or write it as a standalone HTML animation.
``cartesian-smc sweep --controller C [C ...] --vary FIELD=START:STOP:COUNT [--seeds N] --out DIR``
    A grid (or, with --sample, a Monte Carlo) over scenario fields, resumable.
``cartesian-smc describe``
    The paper's arm as loaded from its URDF.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from .errors import CartesianSMCError


def _floats(text: str):
    """'60' -> 60.0, '50,20' -> (50.0, 20.0)."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number or comma-separated numbers, got {text!r}"
        ) from None
    return values[0] if len(values) == 1 else values


def _describe(args) -> int:
    from .assets import paper_arm

    arm = paper_arm(gravity=args.gravity)
    print(arm)
    print(f"  URDF: {arm.source}")
    print(f"  theta ({arm.n_parameters} parameters): {arm.theta.round(4).tolist()}")
    return 0


def _reproduce(args) -> int:
    from .reproduce import reproduce

    start = time.perf_counter()
    reproduce(
        args.out,
        ambiguities=args.ambiguities,
        animations=not args.no_animations,
        robustness=not args.no_robustness,
        workers=args.workers,
    )
    print(f"done in {time.perf_counter() - start:.1f} s; open {args.out}/report.md")
    return 0


def _simulate(args) -> int:
    from . import plots
    from .experiments import Scenario, run
    from .files import write_text
    from .metrics import summarize

    gains = {
        k: getattr(args, k)
        for k in ("K_d", "alpha", "Gamma", "gamma_p", "kappa", "t_b")
        if getattr(args, k) is not None
    }
    scenario = Scenario(
        args.controller,
        gains=gains,
        dynamic_error=args.dynamic_error,
        kinematic_error=args.kinematic_error,
        gravity=args.gravity,
        period=args.period,
        q0=tuple(args.q0),
        dt=args.dt,
        duration=args.duration,
        sign=args.sign,
        sign_width=args.sign_width,
        name=args.controller,
    )
    result = run(scenario)
    written = [result.save(args.out / f"{args.controller}.npz")]
    written.append(plots.save(plots.tracking_figure(result), args.out / f"{args.controller}.png"))
    written.append(
        plots.save(plots.inputs_figure([result]), args.out / f"{args.controller}_inputs.png")
    )
    written.append(
        write_text(
            args.out / "summary.json",
            json.dumps({"run": summarize(result), "scenario": scenario.as_dict()}, indent=2),
        )
    )
    for path in written:
        print(f"wrote {path}")
    return 0


def _robot(args):
    from .assets import paper_arm
    from .robot import Robot

    if args.urdf is None:
        return paper_arm()
    return Robot.from_urdf(args.urdf, frame=args.frame)


def _view(args) -> int:
    from .result import Result
    from .view import ResultView, connect

    result = Result.load(args.result)
    ghost = Result.load(args.ghost) if args.ghost else None
    view = ResultView(result, _robot(args), ghost=ghost, fps=args.fps)
    if args.html is not None:
        start = time.perf_counter()
        path = view.write_html(args.html)
        size = path.stat().st_size / 1e6
        print(f"wrote {path} ({size:.1f} MB in {time.perf_counter() - start:.1f} s)")
        return 0
    vis = connect(args.zmq_url)
    print(f"meshcat viewer: {vis.url()}", flush=True)
    if args.zmq_url is None:
        print("waiting for a browser to open that URL ...", flush=True)
        vis.wait()
    view.play(vis, speed=args.speed)
    if args.zmq_url is None and args.keep_open:
        print("played; the scene stays open until Ctrl-C", flush=True)
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0


def _range(text: str):
    """'noise_q=0:0.01' -> ('noise_q', (0.0, 0.01))."""
    name, sep, values = text.partition("=")
    try:
        low, high = (float(v) for v in values.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected FIELD=LOW:HIGH, got {text!r}") from None
    if not sep or not low <= high:
        raise argparse.ArgumentTypeError(f"expected FIELD=LOW:HIGH with LOW ≤ HIGH, got {text!r}")
    return name.strip(), (low, high)


def _sweep(args) -> int:
    from .sweep import grid, monte_carlo, parse_vary, sweep, sweep_figures

    base = {"random_error": args.random_error, "duration": args.duration, "dt": args.dt}
    if args.saturate:
        base["saturate"] = True
    if bool(args.vary) == bool(args.sample):
        raise ValueError("give --vary (a grid) or --sample with --samples (Monte Carlo), not both")
    if args.vary:
        varies = [parse_vary(spec) for spec in args.vary]
        points = grid(args.controller, varies, args.seeds, base)
        fields = [v.field for v in varies]
    else:
        ranges = dict(args.sample)
        points = monte_carlo(args.controller, ranges, args.samples, args.seed, base)
        fields = list(ranges)
    where = args.scheduler or f"{args.workers or 'all'} local worker(s)"
    print(f"{len(points)} points on {where}; rows go to {args.out / 'rows.csv'}", flush=True)
    start = time.perf_counter()
    frame = sweep(
        points, args.out, workers=args.workers, scheduler=args.scheduler, progress=args.progress
    )
    elapsed = time.perf_counter() - start
    figures = sweep_figures(frame, fields, args.out) if args.vary else []
    counts = frame["status"].value_counts().to_dict()
    print(f"done in {elapsed:.1f} s: " + ", ".join(f"{n} {k}" for k, n in counts.items()))
    for path in [args.out / "rows.csv", *figures]:
        print(f"wrote {path}")
    return 0


def _add_timing(parser):
    """The RK4 step and the length of a run, for every command that simulates."""
    parser.add_argument("--dt", type=float, default=1e-3, help="RK4 step, s (default 0.001)")
    parser.add_argument("--duration", type=float, default=3.0, help="s (default 3)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``cartesian-smc``."""
    from pathlib import Path

    parser = argparse.ArgumentParser(
        prog="cartesian-smc",
        description="Cartesian tracking controllers for manipulators with uncertain models "
        "(García-Rodríguez and Zegers), on Pinocchio.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    describe = sub.add_parser("describe", help="print the paper's arm as loaded from its URDF")
    describe.add_argument(
        "--gravity",
        choices=["normal", "in_plane"],
        default="normal",
        help="gravity normal to the plane of motion (default) or in it",
    )
    describe.set_defaults(func=_describe)

    rep = sub.add_parser(
        "reproduce",
        help="run the paper's experiments; write figures, data, summary.json and report.md",
        description="Run the paper's three experiments (Table 2 gains) and "
        "the theory-conforming variants; write the recorded "
        "results (.npz), the figures of Figs. 2-5 (.png), "
        "summary.json and report.md into DIR.",
    )
    rep.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    rep.add_argument(
        "--ambiguities",
        action="store_true",
        help="also rerun under every reading of what the paper leaves open (adds about 20 s)",
    )
    rep.add_argument(
        "--no-animations",
        action="store_true",
        help="skip the standalone HTML animations (one per run, about 1 MB each)",
    )
    rep.add_argument(
        "--no-robustness",
        action="store_true",
        help="skip the parameter-error sweep of every run (45 runs, about 10 s)",
    )
    rep.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    rep.set_defaults(func=_reproduce)

    sim = sub.add_parser(
        "simulate",
        help="one closed-loop run",
        description="One run of one controller; unspecified settings take "
        "the paper's values (Table 2 gains, 95%% error).",
    )
    sim.add_argument("--controller", choices=["case1", "case2", "tbg"], required=True)
    sim.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    for name, unit in (
        ("K_d", "N·m·s/rad"),
        ("alpha", "1/s"),
        ("Gamma", "-"),
        ("gamma_p", "m/s²"),
        ("kappa", "1/s"),
        ("t_b", "s"),
    ):
        sim.add_argument(
            f"--{name}",
            type=_floats,
            metavar="V[,V]",
            help=f"gain {name} ({unit}); one value or one per axis",
        )
    sim.add_argument(
        "--dynamic-error",
        type=float,
        default=0.95,
        help="relative error of the dynamic parameters (default 0.95)",
    )
    sim.add_argument(
        "--kinematic-error",
        type=float,
        default=0.95,
        help="relative error of the link lengths in Ĵ (default 0.95)",
    )
    sim.add_argument("--gravity", choices=["normal", "in_plane"], default="normal")
    sim.add_argument("--period", type=float, default=3.0, help="circle period, s (default 3)")
    sim.add_argument(
        "--q0",
        type=float,
        nargs=2,
        default=(-0.5, 0.9),
        metavar=("Q1", "Q2"),
        help="initial joint position, rad",
    )
    _add_timing(sim)
    sim.add_argument(
        "--sign",
        choices=["exact", "smooth"],
        default="exact",
        help="sgn of eq. (13), or tanh(S/width)",
    )
    sim.add_argument(
        "--sign-width", type=float, default=1e-3, help="boundary layer of the smooth sign, m/s"
    )
    sim.set_defaults(func=_simulate)

    view = sub.add_parser(
        "view",
        help="play a saved result in meshcat, or write it as a standalone HTML animation",
        description="Show RESULT.npz on its robot: the arm, the desired path, the "
        "end-effector trace and the desired point.  With --html, write a "
        "self-contained animation (open FILE#t=1.5 to see t = 1.5 s).  "
        "Otherwise play it live: on the server at --zmq-url, or on a new "
        "server whose URL is printed (playback starts when a browser connects).",
    )
    view.add_argument("result", type=Path, metavar="RESULT.npz")
    view.add_argument("--html", type=Path, metavar="FILE", help="write an HTML animation")
    view.add_argument("--zmq-url", help="ZMQ URL of a running meshcat server")
    view.add_argument("--speed", type=float, default=1.0, help="× real time (default 1)")
    view.add_argument("--fps", type=float, default=30.0, help="frames per simulated second")
    view.add_argument("--ghost", type=Path, metavar="OTHER.npz", help="a second result, ghosted")
    view.add_argument("--urdf", type=Path, help="robot URDF (default: the paper's arm)")
    view.add_argument("--frame", default="ee", help="task frame of --urdf (default ee)")
    view.add_argument(
        "--keep-open",
        action="store_true",
        help="keep the server started for live play running after playback",
    )
    view.set_defaults(func=_view)

    from .sweep import FIELDS

    sw = sub.add_parser(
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
        choices=["case1", "case2", "tbg"],
        default=["case1", "case2", "tbg"],
        help="controllers (default all three)",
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
        type=_range,
        default=[],
        metavar="FIELD=LOW:HIGH",
        help="a Monte Carlo range (with --samples)",
    )
    sw.add_argument("--samples", type=int, default=100, help="Monte Carlo points per controller")
    sw.add_argument(
        "--seeds", type=int, default=1, help="seeds per grid point (random errors, noise)"
    )
    sw.add_argument("--seed", type=int, default=0, help="seed of a Monte Carlo draw")
    sw.add_argument(
        "--random-error",
        action="store_true",
        help="per-parameter random errors within ±|param_error| instead of uniform ones",
    )
    sw.add_argument("--saturate", action="store_true", help="clip torques at the URDF limits")
    _add_timing(sw)
    sw.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786")
    sw.add_argument("--workers", type=int, help="local processes (default: one per core)")
    sw.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    sw.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    sw.set_defaults(func=_sweep)
    return parser


def main(argv=None) -> int:
    """Entry point; returns the exit status (2 for a refused input)."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (CartesianSMCError, ValueError, FileNotFoundError) as exc:
        print(f"cartesian-smc: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
