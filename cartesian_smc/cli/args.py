"""Options shared by the subcommands, and how they become scenario fields.

The robot's task (--frame, --offset, --task), the reading of gravity, the
RK4 step and duration, the trajectory and realistic-condition groups of
``simulate`` with the scenario fields they set, and the parsing of numbers,
ranges and scheduler addresses (an unreadable value is refused by argparse:
one line, exit status 2).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

__all__ = [
    "controller_name",
    "floats",
    "floats_or_rows",
    "folder",
    "workers",
    "seed",
    "number_range",
    "scheduler",
    "given",
    "add_task",
    "task_fields",
    "add_gravity",
    "add_timing",
    "add_trajectory",
    "trajectory_fields",
    "add_scenario",
    "scenario_fields",
    "add_conditions",
    "SCENARIO_OPTIONS",
    "CONDITION_OPTIONS",
    "TRAJECTORY_OPTIONS",
]


def floats(text: str):
    """'60' -> 60.0, '50,20' -> (50.0, 20.0)."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number or comma-separated numbers, got {text!r}"
        ) from None
    return values[0] if len(values) == 1 else values


def floats_or_rows(text: str):
    """As :func:`floats`, or a matrix as rows separated by ';': '50,1;1,20' -> ((50.0, 1.0),
    (1.0, 20.0)).  Its shape, symmetry and definiteness are the gain's checks, as in a
    scenario file."""
    if ";" not in text:
        return floats(text)
    try:
        return tuple(tuple(float(v) for v in row.split(",")) for row in text.split(";"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a matrix as rows of comma-separated numbers separated by ';', got {text!r}"
        ) from None


def folder(text: str) -> Path:
    """An output folder's name: not empty (``--out ''`` would write into the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(
            f"expected a folder name, got {text!r} (write '.' for the current folder)"
        )
    return Path(text)


def workers(text: str) -> int:
    """A worker count the machine can hold (:func:`~cartesian_smc.io.processes.check_workers`)."""
    from ..io.processes import check_workers

    try:
        return check_workers(int(text))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc) if text.strip().lstrip("-").isdigit() else
                                         f"expected an integer, got {text!r}") from None


def seed(text: str) -> int:
    """A random seed: an integer ≥ 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 0, got {text!r}")
    return value


def controller_name(text: str) -> str:
    """A built-in controller's name, or a controller of one's own as ``package.module:Class``.

    The module is imported from the Python path with the working folder in front
    of it (so that ``--controller mylaw:MyLaw`` finds ``./mylaw.py``, as ``python -m``
    would); a name that is neither is refused naming the known ones.
    """
    import os
    import sys

    from ..study.scenario import known_gains

    if ":" in text and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        known_gains(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def scheduler(text: str) -> str:
    """A Dask scheduler address, checked (:func:`cartesian_smc.study.sweep.check_scheduler`)."""
    from ..study.sweep import check_scheduler

    try:
        return check_scheduler(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def number_range(text: str):
    """'noise_q=0:0.01' -> ('noise_q', (0.0, 0.01))."""
    name, sep, values = text.partition("=")
    try:
        low, high = (float(v) for v in values.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected FIELD=LOW:HIGH, got {text!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise argparse.ArgumentTypeError(
            f"expected FIELD=LOW:HIGH with finite LOW and HIGH, got {text!r}"
        )
    if not sep or not low <= high:
        raise argparse.ArgumentTypeError(f"expected FIELD=LOW:HIGH with LOW ≤ HIGH, got {text!r}")
    return name.strip(), (low, high)


#: Options of ``simulate`` that set the scenario field of the same name.
SCENARIO_OPTIONS = (
    "robot", "frame", "task", "gravity", "dynamic_error", "kinematic_error", "random_error",
    "seed", "dt", "duration", "sign", "sign_width",
)
#: Options of ``simulate`` that set a realistic condition (:mod:`cartesian_smc.sim.conditions`).
CONDITION_OPTIONS = (
    "noise_q", "noise_v", "saturate", "control_dt", "payload_mass", "payload_time", "viscous",
    "coulomb",
)
#: Trajectory options of ``simulate``: option name to the trajectory field it sets.
TRAJECTORY_OPTIONS = {
    "center": "center", "radius": "radius", "normal": "normal", "size": "size", "end": "end",
    "line_duration": "duration",
}


def given(args, names) -> dict:
    """``{name: value}`` of the options ``names`` that were given (not None)."""
    return {name: getattr(args, name) for name in names if getattr(args, name) is not None}


def add_timing(parser, defaults: bool = True):
    """The RK4 step and the length of a run, for every command that simulates."""
    parser.add_argument(
        "--dt", type=float, default=1e-3 if defaults else None, help="RK4 step, s (default 0.001)"
    )
    parser.add_argument(
        "--duration", type=float, default=3.0 if defaults else None, help="s (default 3)"
    )


def add_task(parser, which: str = "the robot") -> None:
    """--frame, --offset, --task and --lock, for every command that builds a scenario."""
    parser.add_argument("--frame", help=f"task frame of {which} (default: its own)")
    parser.add_argument("--offset", type=float, nargs=3, metavar=("X", "Y", "Z"),
                        help="task point in the frame, m")
    parser.add_argument("--task", choices=["position", "pose", "planar_pose"],
                        help="default: the robot's")
    parser.add_argument("--lock", nargs="+", metavar="JOINT[=VALUE]",
                        help="joints held fixed, at VALUE (rad, m) or at their neutral "
                             "position (default: the robot's own, e.g. panda's fingers)")


def task_fields(args) -> dict:
    """The scenario fields of --frame, --offset, --task and --lock, those given."""
    fields = given(args, ("frame", "task"))
    if args.offset is not None:
        fields["offset"] = tuple(args.offset)
    if args.lock is not None:
        fields["lock"] = tuple(args.lock)
    return fields


def add_gravity(parser, default="paper"):
    """Which reading of gravity, for every command that builds an arm."""
    from ..model.assets import DEFAULT_GRAVITY
    from ..model.robots import GRAVITIES

    parser.add_argument(
        "--gravity",
        choices=list(GRAVITIES),
        default=DEFAULT_GRAVITY if default == "paper" else default,
        help="the paper's arm: in the plane of motion (a vertical arm) or normal to it "
        f"(default {DEFAULT_GRAVITY}); other robots: world (−z, default) or none",
    )


def add_trajectory(parser) -> None:
    """The trajectory group of ``simulate``: path, orientation law and start.

    The scenario fields they set are :data:`TRAJECTORY_OPTIONS` and the orientation
    law's.
    """
    path = parser.add_argument_group("trajectory (cartesian_smc.study.scenario.TRAJECTORIES)")
    path.add_argument("--trajectory", choices=["circle", "line", "figure_eight"])
    path.add_argument("--waypoints", type=Path, metavar="FILE",
                      help="a path through the waypoints of a CSV file with the columns "
                      "t,x,y[,z][,rx,ry,rz] (s, m, rotation vector in rad), C² "
                      "(cartesian_smc.trajectory.waypoints)")
    path.add_argument("--waypoints-bc", choices=["clamped", "natural"],
                      help="end conditions of --waypoints: at rest (clamped, default) or "
                      "no acceleration (natural)")
    path.add_argument("--center", type=float, nargs="+", metavar="C", help="m (2 or 3 values)")
    path.add_argument("--radius", type=float, help="circle radius, m")
    path.add_argument("--normal", type=float, nargs=3, metavar=("NX", "NY", "NZ"),
                      help="normal of the circle's or figure-eight's plane")
    path.add_argument("--period", type=float, help="circle or figure-eight period, s (default 3)")
    path.add_argument("--size", type=float, help="figure-eight half-width, m")
    path.add_argument("--end", type=float, nargs="+", metavar="E", help="line end point, m")
    path.add_argument("--line-duration", type=float, help="line motion time, s (default 2)")
    path.add_argument("--orientation", choices=["constant", "axis", "slerp"],
                      help="orientation law of a pose task (default constant)")
    path.add_argument("--axis", type=float, nargs=3, metavar=("AX", "AY", "AZ"),
                      help="axis of the 'axis' law, in the frame")
    path.add_argument("--amplitude", type=float, help="amplitude of the 'axis' law, rad")
    path.add_argument("--rotation", type=float, nargs=3, metavar=("RX", "RY", "RZ"),
                      help="rotation vector of the 'slerp' law, rad")
    path.add_argument("--start-offset", type=float, nargs="+", metavar="D",
                      help="start q0 (by inverse kinematics) this far from x_d(0), m")


def trajectory_fields(args, trajectory=None) -> dict:
    """The scenario fields the trajectory group sets: trajectory, period, start_offset.

    ``trajectory`` is the one they change (a scenario file's); a path of another kind
    (``--trajectory``, ``--waypoints``) replaces it.  A waypoint file is recorded by its
    absolute path, so that the scenario reopens from any folder.
    """
    if args.trajectory and args.waypoints:
        raise ValueError("give --trajectory or --waypoints, not both")
    trajectory = dict(trajectory or {})
    if args.trajectory:
        trajectory = {"kind": args.trajectory}
    if args.waypoints:
        trajectory = {"kind": "waypoints", "file": str(args.waypoints.resolve())}
    if args.waypoints_bc:
        trajectory["bc"] = args.waypoints_bc
    for option, key in TRAJECTORY_OPTIONS.items():
        if getattr(args, option) is not None:
            value = getattr(args, option)
            trajectory[key] = list(value) if isinstance(value, list) else value
    orientation = dict(trajectory.get("orientation", {}))
    if args.orientation:
        orientation = {"kind": args.orientation}
    for option in ("axis", "amplitude", "rotation"):
        if getattr(args, option) is not None:
            value = getattr(args, option)
            orientation[option] = list(value) if isinstance(value, list) else value
    if orientation:
        orientation.setdefault("kind", "constant")
        trajectory["orientation"] = orientation
    fields = given(args, ("period",))
    if args.start_offset is not None:
        fields["start_offset"] = tuple(args.start_offset)
    if trajectory:
        trajectory.setdefault("kind", "circle")
        fields["trajectory"] = trajectory
    return fields


def add_scenario(parser, what: str) -> None:
    """--scenario FILE: a scenario file (.toml, a run's summary.json or .npz) to start from."""
    parser.add_argument("--scenario", type=Path, metavar="FILE",
                        help=f"start from this scenario file (.toml, a run's summary.json or "
                        f".npz): {what}; options given beside it override it")


def scenario_fields(args, whole: bool = False) -> dict:
    """The scenario fields of --scenario FILE (none without it), for ``compare`` and ``sweep``.

    Its task (:data:`~cartesian_smc.study.scenario.TASK_FIELDS` that differ from the
    defaults: robot, trajectory, start, gravity, ...), step and length; with ``whole``,
    every field but the name (controller, gains, errors, seed, conditions too).
    """
    if args.scenario is None:
        return {}
    from ..study.scenario import task_of
    from ..study.scenario_file import load_scenario

    scenario = load_scenario(args.scenario)
    if whole:
        return {k: getattr(scenario, k) for k in scenario.__dataclass_fields__ if k != "name"}
    return {**task_of(scenario), "dt": scenario.dt, "duration": scenario.duration}


def add_conditions(parser) -> None:
    """The realistic-conditions group of ``simulate`` (:data:`CONDITION_OPTIONS`)."""
    real = parser.add_argument_group("realistic conditions (cartesian_smc.sim.conditions; all off)")
    real.add_argument("--noise-q", type=float, help="std of noise on q, rad")
    real.add_argument("--noise-v", type=float, help="std of noise on q̇, rad/s")
    real.add_argument("--saturate", action="store_const", const=True,
                      help="clip torques at the URDF limits")
    real.add_argument(
        "--control-dt", type=float, help="digital control period, s (a multiple of --dt)"
    )
    real.add_argument("--payload-mass", type=float, help="payload at the tip, kg")
    real.add_argument("--payload-time", type=float, help="when it is added, s")
    real.add_argument(
        "--viscous", type=floats, metavar="V[,V]", help="viscous friction, N·m·s/rad"
    )
    real.add_argument("--coulomb", type=floats, metavar="V[,V]", help="Coulomb friction, N·m")
