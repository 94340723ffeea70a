"""The trajectory of a scenario: its table made a path and, for a pose task, an orientation law.

:func:`make_trajectory` reads a scenario's ``trajectory`` table (the kinds of
:data:`~cartesian_smc.study.scenario.TRAJECTORIES`: circle, line,
figure-eight, waypoints, each with its orientation law) and makes the
:mod:`cartesian_smc.trajectory` object the task follows, its defaults about the
task point at the robot's reference configuration.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..trajectory import (
    AxisRotation,
    Circle,
    ConstantOrientation,
    FigureEight,
    Line,
    PlanarPoseTrajectory,
    PoseTrajectory,
    Slerp,
)
from ..trajectory.waypoints import WaypointOrientation, WaypointPath, read_waypoints

__all__ = ["make_trajectory"]


def _vector(spec: dict, key: str, default, size: int) -> np.ndarray:
    value = np.array(spec.get(key, default), dtype=float)
    if value.shape != (size,) or not np.all(np.isfinite(value)):
        raise ValueError(f"trajectory {key} must be {size} finite numbers, got {value.tolist()}")
    return value


def make_trajectory(spec: dict, robot, home, period: float, paper: bool):
    """The trajectory of a specification (:data:`~.scenario.TRAJECTORIES`) for ``robot``.

    Defaults: the paper's circle for its arm (centre (0.55, 0) m, radius 0.1 m);
    otherwise a 5 cm circle, line or figure-eight about (or from) the task
    point's position at the reference configuration ``home``, in the horizontal
    plane (normal z) for 3-D tasks; the period is the scenario's ``period``.
    Pose tasks: the orientation law starts at the frame's orientation at
    ``home`` (constant by default), which is also the task's R_ref.  Planar
    pose tasks: the same, in the plane, the law turning about its normal.
    """
    pose = robot.task.kind == "pose"
    planar_pose = robot.task.kind == "planar_pose"
    m = 3 if pose else 2 if planar_pose else robot.m
    placement = robot.placement(home)
    position = placement.translation if pose else robot.position(home)[:m]
    kind = spec.get("kind", "circle")
    if kind == "circle":
        radius = float(spec.get("radius", 0.1 if paper else 0.05))
        center = (0.55, 0.0) if paper else position
        trajectory = Circle(
            _vector(spec, "center", center, m),
            radius,
            float(spec.get("period", period)),
            float(spec.get("phase", 0.0)),
            **({"normal": _vector(spec, "normal", (0, 0, 1), 3)} if m == 3 else {}),
        )
    elif kind == "line":
        start = _vector(spec, "start", position, m)
        if "end" in spec and "displacement" in spec:
            raise ValueError("give a line's end or its displacement, not both")
        step = np.zeros(m)
        step[0] = 0.1
        end = _vector(spec, "end", start + _vector(spec, "displacement", step, m), m)
        trajectory = Line(start, end, float(spec.get("duration", 2.0)))
    elif kind == "waypoints":
        trajectory, rotations = _waypoints(spec, m)
    else:
        trajectory = FigureEight(
            _vector(spec, "center", position, m),
            float(spec.get("size", 0.05)),
            float(spec.get("period", period)),
            **({"normal": _vector(spec, "normal", (0, 0, 1), 3)} if m == 3 else {}),
        )
    law = WaypointOrientation(trajectory.times, rotations) if kind == "waypoints" and (
        rotations is not None) else None
    if not (pose or planar_pose):
        if "orientation" in spec or law is not None:
            raise ValueError(
                "an orientation law (or waypoint rotations) needs a pose task (task = 'pose' "
                "or 'planar_pose')"
            )
        return trajectory
    if law is not None and "orientation" in spec:
        raise ValueError("give the waypoints' rotations or an orientation law, not both")
    R = placement.rotation
    if planar_pose:  # the law turns about the normal, in the frame's axes b = Rᵀ n
        normal = robot.task.normal
        law = law or _orientation(spec.get("orientation", {}), R, period, R.T @ normal)
        return PlanarPoseTrajectory(trajectory, law, normal)
    law = law or _orientation(spec.get("orientation", {}), R, period, np.array([0.0, 0.0, 1.0]))
    return PoseTrajectory(trajectory, law)


def _waypoints(spec: dict, m: int):
    """The path of a ``waypoints`` specification (its ``file``, or ``times`` and ``positions``)
    and its rotation vectors (or None)."""
    if "file" in spec:
        if {"times", "positions", "rotations"} & set(spec):
            raise ValueError("give waypoints as a file or as times and positions, not both")
        times, positions, rotations = read_waypoints(spec["file"])
        where = f"waypoint file {spec['file']!r}"
    else:
        missing = [k for k in ("times", "positions") if k not in spec]
        if missing:
            raise ValueError(f"waypoints need {' and '.join(missing)} (or a file)")
        times, positions, rotations = spec["times"], spec["positions"], spec.get("rotations")
        where = "waypoints"
    path = WaypointPath(times, positions, spec.get("bc", "clamped"))
    if path.m != m:
        raise ValueError(f"{where}: positions of {path.m} coordinates; the task's position has {m}")
    return path, rotations


def _orientation(spec: dict, home_R, period: float, axis):
    """The orientation law of ``spec`` from ``home_R``; ``axis`` (frame axes) is the default."""
    kind = spec.get("kind", "constant")
    if kind == "constant":
        return ConstantOrientation(home_R)
    if kind == "axis":
        return AxisRotation(
            home_R,
            _vector(spec, "axis", axis, 3),
            float(spec.get("amplitude", 0.3)),
            float(spec.get("period", period)),
        )
    rotation = _vector(spec, "rotation", 0.5 * np.asarray(axis), 3)
    return Slerp(home_R, home_R @ pin.exp3(rotation), float(spec.get("duration", 2.0)))
