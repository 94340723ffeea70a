"""The closed loop: true plant, controller, and fixed-step RK4.

The state integrated is s = (q, q̇, z): joint position (rad), velocity
(rad/s) and the controller's internal state.  At every RK4 stage the plant's
task point is measured (x = f(q), ẋ = J q̇ of the *true* robot), the
controller returns u and ż, and the true robot's forward dynamics (ABA)
gives q̈.  The simulator knows nothing of sliding modes or regressors.

Realistic conditions (:mod:`cartesian_smc.sim.conditions`: sensor noise, torque
saturation, a digital controller with zero-order hold, a payload change,
joint friction) change what one step does, not the loop around it: a
*stepper* advances s by dt and reports what was measured and applied, and the
loop of :func:`cartesian_smc.sim.rollouts.simulate_batch` records, checks and
stops the same way for every stepper.  :func:`simulate` runs one loop (a batch
of one); :func:`simulate_many` advances many loops in lockstep batches (the ideal
stepper is :func:`cartesian_smc.sim.steppers.ideal`, the realistic one
:func:`cartesian_smc.sim.realistic.stepper`).
"""

from __future__ import annotations

import math

import numpy as np

from ..control.protocol import check_controller, check_state
from ..errors import RunInterrupted
from ..io.result import Result
from ..model.robot import Robot
from . import realistic
from .conditions import Conditions
from .rollouts import MAX_SPEED, Run, batch_group, simulate_batch
from .steppers import loop

__all__ = [
    "simulate",
    "simulate_many",
    "closed_loop",
    "check_timing",
    "MAX_SPEED",
    "MAX_STEPS",
    "MIN_DT",
]


#: The most steps a run may take (2000 s at dt = 1 ms): every step is recorded in memory,
#: about 0.5 kB per step for the paper's arm, so the bound keeps a run within about 1 GB.
MAX_STEPS = 2_000_000
#: The smallest step (s): 1 µs, at which MAX_STEPS is 2 s of motion.
MIN_DT = 1e-6


def check_timing(dt, duration, max_steps: int = MAX_STEPS) -> int:
    """Validate the step and the duration; return the number of steps.

    Raises
    ------
    ValueError
        dt < :data:`MIN_DT`, duration ≤ 0, either not finite, more than
        ``max_steps`` steps, or a duration that is not a whole number of steps.
    """
    dt, duration = _number("dt", dt), _number("duration", duration)
    if not (math.isfinite(dt) and dt >= MIN_DT):
        raise ValueError(f"dt must be a finite step ≥ {MIN_DT:g} s (MIN_DT), got {dt!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a finite length > 0 s, got {duration!r}")
    ratio = duration / dt  # finite: duration is finite and dt ≥ 1e-6
    if ratio > max_steps + 0.5:
        raise ValueError(
            f"a run of {duration:g} s at dt = {dt:g} s is {ratio:.6g} steps, more than the "
            f"{max_steps} a run may record (MAX_STEPS, about 0.5 kB each); shorten it or "
            "take a larger dt"
        )
    steps = round(ratio)
    if abs(steps * dt - duration) > 1e-9 * max(1.0, duration):
        raise ValueError(
            f"duration {duration!r} s is not a multiple of dt {dt!r} s "
            f"({ratio:.6g} steps); choose a duration of k·dt"
        )
    return steps


def _number(label: str, value) -> float:
    """``value`` as a float, or a ValueError naming ``label``."""
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be a number, got {value!r}") from None


def _initial(plant, controller, trajectory, q0, v0):
    """The checked initial state of one run; a run whose parts are not what they must be refused.

    Raises
    ------
    ValueError
        ``plant`` is not a :class:`~cartesian_smc.model.robot.Robot`, ``controller``
        does not follow the protocol (:func:`~cartesian_smc.control.protocol.check_controller`),
        ``trajectory`` is not callable, or q0, v0 do not fit the plant.
    """
    if not isinstance(plant, Robot):
        raise ValueError(f"plant must be a Robot (cartesian_smc.model.Robot), got {plant!r}")
    check_controller(controller)
    if not callable(trajectory):
        raise ValueError(f"trajectory must be callable, trajectory(t) -> (x_d, ẋ_d, ẍ_d), "
                         f"got {trajectory!r}")
    q0 = plant._check("q0", q0)
    v0 = np.zeros(plant.n) if v0 is None else plant._check("v0", v0)
    plant.check_limits(q0, "q0")
    x0, J0 = plant._position_jacobian(q0)
    check_state(controller, controller.initial_state(q0, v0, x0, J0 @ v0))
    return q0, v0


def closed_loop(plant, controller):
    """The right-hand side s' = f(t, s) of one closed loop: the batched one with a single row.

    Parameters
    ----------
    plant : Robot
        The true robot: measurements x = f(q), ẋ = J q̇, and q̈ by ABA.
    controller : object
        A controller (see :mod:`cartesian_smc.control`).

    Returns
    -------
    callable
        ``f(t, s) -> (sdot, (x, xdot, u))`` with s = (q, v, z), shape (nq + n + n_z,),
        and sdot = (q̇, q̈, ż) in the tangent space, shape (2n + n_z,).  A failure of
        the controller (a singular Ĵ, say) is raised.
    """
    failed = {}
    F = loop([plant], [controller], failed)

    def f(t, s):
        failed.clear()
        out = F(t, s)
        if failed:
            raise failed[0]
        return out

    return f


def simulate(
    plant,
    controller,
    trajectory,
    q0,
    v0=None,
    *,
    dt=1e-3,
    duration=3.0,
    scenario=None,
    max_speed: float = MAX_SPEED,
    conditions: Conditions | None = None,
) -> Result:
    """Run the closed loop with classic RK4 at a fixed step.

    Parameters
    ----------
    plant : Robot
        The true robot.
    controller : object
        A controller (see :mod:`cartesian_smc.control`).
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``, recorded beside the motion.
    q0, v0 : array-like, shape (n,)
        Initial joint position (rad) and velocity (rad/s, default zero).
    dt : float, optional
        Step (s), > 0.
    duration : float, optional
        Length (s), a whole number of steps.
    scenario : dict, optional
        Settings recorded in the result.
    max_speed : float, optional
        Joint speed (rad/s) beyond which the run is declared diverged.
    conditions : Conditions, optional
        Realistic conditions (noise, saturation, digital control, payload,
        friction); default none, the paper's ideal loop.

    Returns
    -------
    Result
        N = duration/dt + 1 samples, u[k] being the torque held on the step
        that starts at t[k] (the last one is evaluated at the final state).

    Raises
    ------
    SimulationError
        A non-finite state, a joint speed above ``max_speed``, or a singular
        (estimated) Jacobian on the way; ``.result`` holds the run up to the
        last good step.
    RunInterrupted
        Ctrl-C during the run (a ``KeyboardInterrupt``); ``.result`` holds the
        run so far.
    """
    run = Run(plant, controller, trajectory, q0, v0, scenario)
    try:
        (outcome,) = simulate_many(
            [run], dt=dt, duration=duration, max_speed=max_speed,
            conditions=[conditions or Conditions()],
        )
    except RunInterrupted as exc:
        raise RunInterrupted(exc.t, exc.result[0]) from None
    if isinstance(outcome, Exception):
        raise outcome
    return outcome


def simulate_many(
    runs, *, dt, duration, max_speed: float = MAX_SPEED, batch_size: int = 64, conditions=None
):
    """Simulate many closed loops, batched in lockstep where they can share a batch.

    Parameters
    ----------
    runs : list of Run
        (plant, controller, trajectory, q0, v0, scenario) per run.
    dt, duration : float
        Step and length (s), common to the runs.
    max_speed : float, optional
        Joint speed (rad/s) beyond which a run is declared diverged.
    batch_size : int, optional
        Most runs advanced together.
    conditions : list of Conditions, optional
        Realistic conditions per run (default: none, the paper's ideal loop).
        Runs share a batch when they share a controller class and dimensions
        (:func:`~cartesian_smc.sim.rollouts.batch_group`) and, under realistic
        conditions, their control timing (:func:`~cartesian_smc.sim.realistic.timing`) and
        whether saturation is their only condition
        (:func:`~cartesian_smc.sim.realistic.saturated_only`: those take a law's compiled
        stages, so a run's path does not depend on its batch).

    Returns
    -------
    list
        Per run, in order: its :class:`Result`, the :class:`SimulationError` that
        stopped it (with its partial ``.result``), or the exception that refused it.
        Each run's numbers are those :func:`simulate` gives it alone.  A
        controller that lacks a part of :class:`~cartesian_smc.control.protocol.ControllerProtocol`
        is refused with a :class:`~cartesian_smc.control.protocol.ControllerProtocolError`
        naming it.
    """
    steps = check_timing(dt, duration)
    max_speed = _number("max_speed", max_speed)
    if not max_speed > 0:  # NaN included
        raise ValueError(f"max_speed must be > 0 rad/s, got {max_speed!r}")
    conditions = list(conditions) if conditions is not None else [Conditions()] * len(runs)
    if len(conditions) != len(runs):
        raise ValueError(f"conditions: one per run ({len(runs)}), got {len(conditions)}")
    outcomes = [None] * len(runs)
    groups = {}
    for i, (r, c) in enumerate(zip(runs, conditions, strict=True)):
        try:
            q0, v0 = _initial(r.plant, r.controller, r.trajectory, r.q0, r.v0)
            state = None if c.ideal else realistic.RunConditions(r.plant, c)
            kind = "ideal" if c.ideal else (
                "realistic", realistic.timing(c, dt), realistic.saturated_only(c))
        except ValueError as exc:
            outcomes[i] = exc
            continue
        groups.setdefault((batch_group(r.plant, r.controller), kind), []).append(
            (i, r._replace(q0=q0, v0=v0), state)
        )
    for (_, kind), members in groups.items():
        for start in range(0, len(members), batch_size):
            chunk = members[start : start + batch_size]
            stepper = (
                None if kind == "ideal" else realistic.stepper(dt, [m[2] for m in chunk], steps)
            )
            done = simulate_batch(
                [r for _, r, _ in chunk], dt=dt, steps=steps, max_speed=max_speed, stepper=stepper
            )
            for (i, _, _), outcome in zip(chunk, done, strict=True):
                outcomes[i] = outcome
    return outcomes
