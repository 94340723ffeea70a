"""``cartesian-smc simulate``: one closed-loop run of one scenario, its files and metrics."""

from __future__ import annotations

import re

from ..errors import RunInterrupted, SimulationError
from .args import (
    CONDITION_OPTIONS,
    SCENARIO_OPTIONS,
    add_conditions,
    add_gravity,
    add_scenario,
    add_task,
    add_timing,
    add_trajectory,
    controller_name,
    floats,
    floats_or_rows,
    folder,
    given,
    seed,
    trajectory_fields,
)
from .interrupt import Interrupted

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Register ``simulate`` on ``subparsers``."""
    sim = subparsers.add_parser(
        "simulate",
        help="one closed-loop run, on any robot and task",
        description="One run of one controller.  Unspecified settings take the "
        "scenario's defaults: the paper's experiment (Table 2 gains, 95% parameter "
        "error) on its arm, the robot's defaults otherwise (cartesian_smc.model.robots). "
        "--scenario reads a TOML file, a run's summary.json or its .npz; options "
        "given beside it override it.  Writes CONTROLLER.npz (the controller's name), its figures, "
        "scenario.toml and summary.json (last: its presence marks a whole run) into "
        "DIR and prints the run's metrics.  A run that diverges or is interrupted "
        "keeps its partial result (status 'stopped').",
    )
    sim.add_argument(
        "--controller",
        type=controller_name,
        metavar="NAME",
        help="a paper's controller (case1, case2, tbg), a baseline (osc, jt_pd, smc_bl, "
        "adaptive_jacobian, joint_pd) or your own as package.module:Class "
        "(cartesian_smc.control.protocol)",
    )
    sim.add_argument("--out", type=folder, required=True, metavar="DIR", help="output folder")
    add_scenario(sim, "the run")
    arm = sim.add_argument_group("robot and task (cartesian_smc.model.robots)")
    arm.add_argument("--robot", help="paper (default), an example-robot-data name, or a .urdf")
    add_task(arm)
    add_gravity(arm, default=None)
    add_trajectory(sim)
    gains = sim.add_argument_group("gains (default: Table 2, or the robot's default rule)")
    gains.add_argument(
        "--K-d", dest="K_d", type=floats_or_rows, metavar="V[,V][;V,V]",
        help="K_d (N·m·s/rad); one value, one per joint, or (Case 2 and the TBG) a symmetric "
        "positive-definite matrix as rows separated by ';', e.g. '20,1;1,20'",
    )
    for flag, dest, unit, per_axis in (
        ("--alpha", "alpha", "1/s", True),
        ("--Gamma", "Gamma", "-", True),
        ("--gamma-p", "gamma_p", "m/s²", True),
        ("--kappa", "kappa", "1/s", False),
        ("--t-b", "t_b", "s", False),
        ("--posture-stiffness", "posture_stiffness", "1/s², null-space posture K_n", False),
        ("--posture-damping", "posture_damping", "1/s, null-space posture D_n", False),
        ("--limit-gain", "limit_gain", "rad², null-space joint-limit avoidance", False),
        ("--dls", "dls", "damped least squares λ of every inverse of Ĵ", False),
    ):
        gains.add_argument(
            flag,
            dest=dest,
            type=floats if per_axis else float,
            metavar="V[,V]" if per_axis else "V",
            help=f"{dest} ({unit}); " + ("one value or one per axis" if per_axis else "one value"),
        )
    model = sim.add_argument_group("parameter error and initial state")
    model.add_argument("--dynamic-error", type=float, help="relative error of Θ̂ (default 0.95)")
    model.add_argument("--kinematic-error", type=float,
                       help="relative error of the joint placements in Ĵ (default 0.95)")
    model.add_argument("--random-error", action="store_const", const=True,
                       help="per-parameter errors within ±|error| (seeded by --seed)")
    model.add_argument("--seed", type=seed, help="seed of random errors and of noise (default 0)")
    model.add_argument("--q0", type=float, nargs="+", metavar="Q",
                       help="initial joint coordinates, rad (default: the robot's)")
    add_timing(sim, defaults=False)
    sim.add_argument("--sign", choices=["exact", "smooth"], help="sgn of eq. (13), or tanh")
    sim.add_argument("--sign-width", type=float, help="smooth sign's boundary layer, m/s")
    add_conditions(sim)
    sim.add_argument(
        "--export",
        choices=["csv", "parquet"],
        help="also write the time series (Result.to_dataframe) as CSV or Parquet (pyarrow)",
    )
    sim.set_defaults(handler=run)


def _scenario(args):
    """The scenario of ``simulate``: --scenario's (or the defaults), with the options given."""
    from ..study import Scenario
    from ..study.scenario import ALL_CONTROLLERS
    from ..study.scenario_file import load_scenario

    base = load_scenario(args.scenario) if args.scenario else None
    controller = args.controller or (base.controller if base else None)
    if controller is None:
        raise ValueError(f"give --controller ({', '.join(ALL_CONTROLLERS)}, or "
                         "package.module:Class of one's own), or --scenario FILE")
    changes = given(args, SCENARIO_OPTIONS)
    changes.update(
        {k: tuple(getattr(args, k)) for k in ("offset", "q0", "lock")
         if getattr(args, k) is not None}
    )
    if args.seed is not None:
        changes["noise_seed"] = args.seed
    changes.update(given(args, CONDITION_OPTIONS))
    gains = given(args, ("K_d", "alpha", "Gamma", "gamma_p", "kappa", "t_b",
                         "posture_stiffness", "posture_damping", "limit_gain", "dls"))
    changes.update(trajectory_fields(args, base.trajectory if base else None))
    if base is None:
        scenario = Scenario(controller, gains=gains, name=controller)
        return scenario.replace(**changes) if changes else scenario
    if controller != base.controller:  # another controller: the file's gains do not apply
        base = Scenario.from_dict({**base.as_dict(), "controller": controller, "gains": {}})
    return base.replace(gains=gains, **changes)


def run(args) -> int:
    """``simulate``: one run; its result and figures in --out, its metrics printed."""
    from ..io.files import output_folder
    from ..io.locks import lock_folder
    from ..study import build, run

    if args.export == "parquet":
        _check_parquet()  # before the run, not after it
    scenario = _scenario(args)
    built = build(scenario)  # every check before a file is touched
    out = output_folder(args.out)
    with lock_folder(out, writer="run"):  # one writer at a time (a run or a sweep)
        (out / "summary.json").unlink(missing_ok=True)  # written last: marks a whole run
        try:
            result = run(scenario, built)
        except SimulationError as exc:
            _write_run(exc.result, scenario, args, built[0])
            raise SimulationError(
                f"{exc}; the partial result (status 'stopped') is in {out}",
                exc.t,
                exc.state,
                exc.result,
            ) from None
        except RunInterrupted as exc:
            _write_run(exc.result, scenario, args, built[0])
            raise Interrupted(
                f"run stopped at t = {exc.t:.6g} s; the partial result (status 'stopped') "
                f"is in {out}"
            ) from None
        _write_run(result, scenario, args, built[0])
    return 0


def _check_parquet() -> None:
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise ImportError(
            "--export parquet needs pyarrow, which is not installed: pip install pyarrow "
            "(or cartesian-smc[parquet]), or use --export csv"
        ) from None


def _write_run(result, scenario, args, robot) -> None:
    """Write a run's files (result, figures, series, summary.json last) and print its metrics,
    with every limit of ``robot`` (the true robot) that the run exceeded.

    Ctrl-C or SIGTERM while writing says which files were written and which not.
    """
    written = []
    try:
        metrics = _write_files(result, scenario, args, robot, written)
    except KeyboardInterrupt:
        kept = ", ".join(p.name for p in written) or "no file"
        raise Interrupted(
            f"stopped while writing the run's files into {args.out}: {kept} written, the rest "
            "not (summary.json, written last, marks a whole run); rerun to write them all"
        ) from None
    for path in written:
        print(f"wrote {path}")
    if len(result.t) >= 2:
        from ..study.limit_metrics import limit_warnings
        from ..study.metrics import format_summary

        print(format_summary(metrics))
        for line in limit_warnings(metrics, robot.joint_names):
            print(line)


def _write_files(result, scenario, args, robot, written: list) -> dict:
    """Write the files of :func:`_write_run`, each path appended to ``written`` once it is.

    Returns the run's metrics (those of ``summary.json``).
    """
    from ..io.files import write_text
    from ..study import Scenario
    from ..study.limit_metrics import limit_summary
    from ..study.metrics import strict_json, summarize
    from ..study.scenario_file import save_scenario
    from ..view import plots

    name = re.sub(r"[^\w.-]", "_", result.controller)  # the controller's own name, file-safe
    written.append(result.save(args.out / f"{name}.npz"))
    recorded = Scenario.from_dict(result.scenario) if result.scenario else scenario
    written.append(save_scenario(recorded, args.out / "scenario.toml"))
    if len(result.t) >= 2:
        written.append(plots.save(plots.tracking_figure(result), args.out / f"{name}.png"))
        written.append(plots.save(plots.inputs_figure([result]), args.out / f"{name}_inputs.png"))
    if args.export == "csv":
        with _atomic(args.out / f"{name}.csv") as tmp:
            result.to_dataframe().to_csv(tmp, index=False)
        written.append(args.out / f"{name}.csv")
    elif args.export == "parquet":
        with _atomic(args.out / f"{name}.parquet") as tmp:
            result.to_dataframe().to_parquet(tmp, index=False)
        written.append(args.out / f"{name}.parquet")
    metrics = summarize(result) if len(result.t) >= 2 else {"status": result.status}
    if len(result.t) >= 2:
        metrics.update(limit_summary(result, robot))
    summary = {"run": metrics, "scenario": result.scenario, "message": result.message}
    written.append(write_text(args.out / "summary.json", strict_json(summary)))
    return metrics


def _atomic(path):
    from ..io.files import atomic_path

    return atomic_path(path, suffix=path.suffix)

