"""Building and running a scenario: robot, trajectory, gains and controller, then the simulation.

:func:`build` turns a :class:`~cartesian_smc.study.scenario.Scenario` into the
true robot, the controller on the estimated robot
(:mod:`.scenario_controller`) and the trajectory (:mod:`.scenario_trajectory`),
all checked before anything runs; :func:`run` simulates one scenario and
:func:`run_batch` many, in lockstep where they can be, each with the numbers it
would have alone.  Gains missing from a scenario come from
:mod:`cartesian_smc.control.gain_rules`.
"""

from __future__ import annotations

import threading
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..control.protocol import is_custom
from ..model.assets import DEFAULT_GRAVITY
from ..model.robots import PAPER_Q0, home_configuration, load_robot
from ..sim.rollouts import Run
from ..sim.simulator import simulate, simulate_many
from ..trajectory import Circle, check_workspace, solve_ik
from .scenario import Scenario, located
from .scenario_controller import (
    check_deadline,
    make_controller,
    redundancy_settings,
    scenario_gains,
)
from .scenario_trajectory import make_trajectory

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


def build(scenario: Scenario) -> Built:
    """The (true robot, controller, trajectory) of a scenario, checked before anything runs.

    The trajectory is checked against the true robot's workspace from q0
    (:func:`~cartesian_smc.trajectory.check_workspace`); q0 is solved by inverse
    kinematics when the scenario asks for it (``start_offset``).
    """
    s = scenario
    paper = s.robot == "paper"
    gravity = s.gravity or (DEFAULT_GRAVITY if paper else "world")
    true, home = _true_robot(s, gravity)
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
    g = scenario_gains(s, estimate, q0)
    redundancy = None if is_custom(s.controller) else redundancy_settings(g)
    if s.controller == "tbg":
        check_deadline(g["t_b"], s.dt, s.duration)
    check_workspace(true, trajectory, s.duration, q0)
    controller = make_controller(s, estimate, trajectory, g, redundancy)
    return Built(true, controller, trajectory, q0, v0, g, gravity)


#: Most true robots :func:`_true_robot` keeps (the oldest goes first).
TRUE_ROBOTS = 32
_TRUE = {}
_TRUE_LOCK = threading.Lock()  # a Dask worker's threads build at once


def _true_robot(scenario: Scenario, gravity: str) -> tuple:
    """(true robot, home) of a scenario, built once per process for each robot definition.

    The robot (name or URDF file, frame, task, offset, gravity, locks) is built
    by :func:`~cartesian_smc.model.robots.load_robot` the first time and shared
    by the scenarios that define it alike after that (a sweep's points differ in
    their estimates, not their plant): nothing changes a built robot (its
    variants are new robots), and rows that share a plant share its Pinocchio
    work in a batch anyway (:meth:`~cartesian_smc.model.robot.Robot.exact_key`).
    A URDF file is built again when it changes (its path, size and time are in
    the key).  The home is a copy: a caller may change it.
    """
    s = scenario
    key = (s.robot, s.frame, s.task, s.offset, gravity, s.lock)
    if s.robot.endswith(".urdf"):
        path = Path(s.robot)
        stat = path.stat() if path.is_file() else None  # load_robot names a missing file
        key += (str(path.resolve()), stat and (stat.st_mtime_ns, stat.st_size))
    with _TRUE_LOCK:
        built = _TRUE.get(key)
    if built is None:
        true = load_robot(
            s.robot,
            frame=s.frame or None,
            task=s.task or None,
            offset=s.offset or None,
            gravity=gravity,
            lock=s.lock or None,
        )
        built = true, home_configuration(s.robot, true)
        with _TRUE_LOCK:
            if len(_TRUE) >= TRUE_ROBOTS:
                del _TRUE[next(iter(_TRUE))]
            _TRUE[key] = built
    true, home = built
    return true, home.copy()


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
    (under realistic conditions) the control timing and whether saturation is the only
    condition; a batch's rows give the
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
