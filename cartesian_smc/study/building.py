"""Building and running a scenario: robot, trajectory, gains and controller, then the simulation.

:func:`build` turns a :class:`~cartesian_smc.study.scenario.Scenario` into the
true robot, the controller on the estimated robot and the trajectory
(:func:`make_trajectory`), all checked before anything runs; :func:`run`
simulates one scenario and :func:`run_batch` many, in lockstep where they can
be, each with the numbers it would have alone.  Gains missing from a scenario
come from :mod:`cartesian_smc.control.gain_rules`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from ..control import (
    AdaptiveCartesian,
    AdaptiveJacobian,
    BoundaryLayerSMC,
    JointPD,
    OperationalSpace,
    SlidingModeCartesian,
    SmoothSign,
    TimeBaseGenerator,
    TransposePD,
)
from ..control.gain_rules import PAPER_GAINS, baseline_gains, default_gains
from ..control.gains import positive_scalar
from ..control.protocol import (
    ControllerProtocolError,
    check_controller,
    controller_class,
    is_custom,
)
from ..model.assets import DEFAULT_GRAVITY
from ..model.robots import PAPER_Q0, home_configuration, load_robot
from ..sim.rollouts import Run
from ..sim.simulator import simulate, simulate_many
from ..trajectory import (
    AxisRotation,
    Circle,
    ConstantOrientation,
    FigureEight,
    Line,
    PlanarPoseTrajectory,
    PoseTrajectory,
    Slerp,
    check_workspace,
    solve_ik,
)
from ..trajectory.waypoints import WaypointOrientation, WaypointPath, read_waypoints
from .scenario import BASELINES, Scenario, located

__all__ = ["Built", "make_trajectory", "build", "check_deadline", "run", "run_batch"]

class Built(tuple):
    """``(true robot, controller, trajectory)`` of a scenario, with what was resolved.

    Attributes
    ----------
    q0, v0 : ndarray
        Initial configuration (shape (nq,)) and velocity (shape (n,)).
    gains : dict
        The gains used (the scenario's, over the robot's defaults).
    gravity : str
        The gravity reading used.
    """

    def __new__(cls, true, controller, trajectory, q0, v0, gains, gravity):
        built = super().__new__(cls, (true, controller, trajectory))
        built.q0, built.v0, built.gains, built.gravity = q0, v0, gains, gravity
        return built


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


def build(scenario: Scenario) -> Built:
    """The (true robot, controller, trajectory) of a scenario, checked before anything runs.

    The trajectory is checked against the true robot's workspace from q0
    (:func:`~cartesian_smc.trajectory.check_workspace`); q0 is solved by inverse
    kinematics when the scenario asks for it (``start_offset``).
    """
    s = scenario
    paper = s.robot == "paper"
    gravity = s.gravity or (DEFAULT_GRAVITY if paper else "world")
    true = load_robot(
        s.robot,
        frame=s.frame or None,
        task=s.task or None,
        offset=s.offset or None,
        gravity=gravity,
        lock=s.lock or None,
    )
    home = home_configuration(s.robot, true)
    if paper and not s.trajectory:
        trajectory = Circle(period=s.period)  # the paper's circle
    else:
        trajectory = make_trajectory(s.trajectory, true, home, s.period, paper)
    if true.task.kind != "position":  # orientations measured about the desired one at t = 0
        true = true.with_reference(trajectory.reference)
    if s.q0 or (paper and not s.start_offset):
        q0 = true.configuration(s.q0 or PAPER_Q0)
    elif s.start_offset:
        target = trajectory(0.0)[0].copy()
        offset = np.zeros(len(target))
        if len(s.start_offset) > len(target):
            raise ValueError(f"start_offset has more entries than the task's {len(target)}")
        offset[: len(s.start_offset)] = s.start_offset
        q0 = solve_ik(true, target + offset, home)
    else:
        q0 = home
    true.check_limits(true._check("q0", q0), "q0")
    v0 = np.zeros(true.n) if not s.v0 else true._check("v0", s.v0)
    kinematic = 0.0 if s.controller == "case1" else s.kinematic_error
    estimate = true.with_parameter_error(
        s.dynamic_error, kinematic, random=s.random_error, seed=s.seed
    )
    if is_custom(s.controller):
        defaults = {}  # a controller of one's own: its own __init__'s defaults
    elif s.controller in BASELINES:
        case2_K_d = PAPER_GAINS["case2"]["K_d"] if paper else None
        defaults = baseline_gains(s.controller, estimate, q0, case2_K_d)
    elif paper:
        defaults = PAPER_GAINS[s.controller]
    else:
        defaults = default_gains(s.controller, estimate, q0)  # what the controller may know
    g = {**defaults, **s.gains}
    redundancy = None if is_custom(s.controller) else _redundancy(g, estimate)
    if s.controller == "tbg":
        check_deadline(g["t_b"], s.dt, s.duration)
    check_workspace(true, trajectory, s.duration, q0)
    if is_custom(s.controller):
        controller = _custom(s.controller, estimate, trajectory, g)
    elif s.controller in BASELINES:
        controller = _baseline(s.controller, estimate, trajectory, g, redundancy)
    elif s.controller == "case1":
        controller = AdaptiveCartesian(
            estimate, trajectory, g["K_d"], g["alpha"], g["Gamma"], redundancy=redundancy
        )
    else:
        if s.controller == "tbg":
            tbg = {k: g[k] for k in ("epsilon", "delta", "after") if k in g}
            alpha = TimeBaseGenerator(g["t_b"], g["alpha"], true.m, **tbg)
        else:
            alpha = g["alpha"]
        sign = SmoothSign(s.sign_width) if s.sign == "smooth" else None
        controller = SlidingModeCartesian(
            estimate, trajectory, g["K_d"], alpha, g["gamma_p"], g["kappa"], sign=sign,
            redundancy=redundancy,
        )
    return Built(true, controller, trajectory, q0, v0, g, gravity)


def _custom(spec: str, estimate, trajectory, g):
    """A controller of one's own: ``Class(estimate, trajectory, **gains)``, checked."""
    cls = controller_class(spec)
    try:
        controller = cls(estimate, trajectory, **g)
    except TypeError as exc:
        raise ControllerProtocolError(
            f"controller {spec!r} cannot be built as {cls.__name__}(estimate, trajectory, "
            f"**gains) with gains {sorted(g)}: {exc}"
        ) from None
    check_controller(controller)
    return controller


#: The null-space gains of a redundant arm's default :class:`Redundancy` (recorded in its
#: result): K_n = 25 s⁻², D_n = 10 s⁻¹ (critical damping).
NULL_SPACE_DEFAULTS = {"posture_stiffness": 25.0, "posture_damping": 10.0}

_REDUNDANCY_KEYS = {"posture_stiffness": "stiffness", "posture_damping": "damping",
                    "limit_gain": "limit_gain", "dls": "dls"}


def _redundancy(g: dict, estimate):
    """The ``redundancy`` argument of the controller from gains ``g`` (None: the law's own).

    A redundant estimate gets :data:`NULL_SPACE_DEFAULTS` for the gains not given,
    written into ``g`` so that the result records them.
    """
    if estimate.redundant:
        for key, value in NULL_SPACE_DEFAULTS.items():
            g.setdefault(key, value)
    settings = {new: float(g[old]) for old, new in _REDUNDANCY_KEYS.items() if old in g}
    return settings or None


def _baseline(name: str, estimate, trajectory, g, redundancy=None):
    """The baseline controller ``name`` on the estimated robot, with gains ``g``."""
    r = {"redundancy": redundancy}
    if name == "osc":
        return OperationalSpace(estimate, trajectory, g["K_p"], g["K_v"], **r)
    if name == "jt_pd":
        return TransposePD(estimate, trajectory, g["K_p"], g["K_v"], **r)
    if name == "smc_bl":
        return BoundaryLayerSMC(
            estimate, trajectory, g["lam"], g["K_D"], g["beta"], g["eta"], g["phi"], **r
        )
    if name == "adaptive_jacobian":
        return AdaptiveJacobian(
            estimate, trajectory, g["alpha"], g["K"], g["K_p"], g["K_v"], g["L_d"], g["L_k"], **r
        )
    return JointPD(estimate, trajectory, g["K_p"], g["K_d"], g["k_ik"], **r)


#: Fewest steps of the time base: ζ(t) must be resolved by the fixed RK4 step.
MIN_TBG_STEPS = 10


def check_deadline(t_b, dt: float, duration: float) -> None:
    """Refuse a TBG deadline t_b (s) the run cannot show: beyond its end, or under 10 steps.

    Raises
    ------
    ValueError
        ``t_b ≥ duration`` (the claim at t_b could not be checked), or
        ``t_b < MIN_TBG_STEPS · dt`` (the time base would not be resolved).
    """
    t_b = positive_scalar("t_b", t_b)
    if t_b >= duration:
        raise ValueError(
            f"t_b = {t_b:g} s is not before the end of the run ({duration:g} s): the deadline "
            "could not be observed; lengthen the run or shorten t_b"
        )
    if t_b < MIN_TBG_STEPS * dt:
        raise ValueError(
            f"t_b = {t_b:g} s is shorter than {MIN_TBG_STEPS} steps of dt = {dt:g} s: the time "
            "base generator would not be resolved by the fixed step; take a smaller dt"
        )


def _runnable(scenario: Scenario, built) -> Run:
    """The :class:`~cartesian_smc.sim.rollouts.Run` of a built scenario, recording it resolved
    (its files by absolute paths, :func:`~.scenario.located`)."""
    recorded = replace(
        located(scenario),
        gains={k: tuple(v) if isinstance(v, list) else v for k, v in built.gains.items()},
        q0=tuple(built.q0.tolist()),
        v0=tuple(built.v0.tolist()),
        gravity=built.gravity,
        lock=tuple(f"{name}={value!r}" for name, value in built[0].locked.items()),
    )
    return Run(built[0], built[1], built[2], built.q0, built.v0, recorded.as_dict())


def run(scenario: Scenario, built=None):
    """Simulate a scenario; return its :class:`~cartesian_smc.io.result.Result`.

    ``built`` is what :func:`build` returned for it, when the caller already
    built (and so checked) the scenario.  The result records the scenario with
    its gains and q0 resolved, so that :meth:`Scenario.from_dict` of it repeats
    the run exactly.
    """
    r = _runnable(scenario, built or build(scenario))
    return simulate(
        r.plant,
        r.controller,
        r.trajectory,
        r.q0,
        r.v0,
        dt=scenario.dt,
        duration=scenario.duration,
        scenario=r.scenario,
        conditions=scenario.conditions,
    )


def run_batch(scenarios, batch_size: int = 64, *, with_plants: bool = False) -> list:
    """Simulate many scenarios, batched in lockstep where they can be; outcomes in order.

    Each outcome is what :func:`run` would return or raise for that scenario
    alone: its :class:`~cartesian_smc.io.result.Result`, or the exception (a
    :class:`~cartesian_smc.errors.SimulationError` with its partial result, a
    refused setting, an unreachable path).  Scenarios share a batch when they
    share the step, the length, the controller class and the dimensions, and
    (under realistic conditions) the control timing; a batch's rows give the
    numbers of the unbatched runs (``tests/test_rollouts.py``).  With
    ``with_plants``, each outcome comes as ``(outcome, plant)``, the true robot it
    ran on (None for a scenario that could not be built).
    """
    scenarios = list(scenarios)
    outcomes = [None] * len(scenarios)
    plants = [None] * len(scenarios)
    groups = {}
    for i, scenario in enumerate(scenarios):
        try:
            runnable = _runnable(scenario, build(scenario))
        except Exception as exc:  # noqa: BLE001 - this scenario's outcome, not the batch's
            outcomes[i] = exc
            continue
        plants[i] = runnable.plant
        groups.setdefault((scenario.dt, scenario.duration), []).append((i, runnable, scenario))
    for (dt, duration), members in groups.items():
        done = simulate_many(
            [r for _, r, _ in members],
            dt=dt,
            duration=duration,
            batch_size=batch_size,
            conditions=[s.conditions for _, _, s in members],
        )
        for (i, _, _), outcome in zip(members, done, strict=True):
            outcomes[i] = outcome
    return list(zip(outcomes, plants, strict=True)) if with_plants else outcomes
