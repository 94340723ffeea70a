"""Lockstep rollouts: B closed-loop runs advanced together, one RK4 step at a time.

The runs of one :func:`batch_group` start from their checked initial states
and are advanced by a stepper (:mod:`cartesian_smc.sim.steppers`; the
paper's ideal loop by default); every row's samples are recorded and each
row ends as its own :class:`~cartesian_smc.io.result.Result`.  A single run
is a batch of one; :func:`cartesian_smc.sim.simulator.simulate` runs the
paper's ideal loop through here.

A row leaves the batch, and the others go on, when

* its (estimated) Jacobian is singular at a stage of a step (its result ends
  at the start of that step, as :func:`~cartesian_smc.sim.simulator.simulate`
  reports it), or its law fails in another way (that error is its outcome);
* its state after a step is not finite or a joint turns faster than
  ``max_speed`` (its result ends at the start of that step).

Each row's arithmetic depends on its own data only, so a row gives the same
numbers whichever batch it runs in.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from ..control.protocol import n_state
from ..errors import RunInterrupted, SimulationError, SingularJacobianError, format_vector
from ..io.result import Result
from ..numerics.batching import key, sample
from ..numerics.kernels.chain import structure
from ..numerics.kernels.stages import record, within
from .steppers import ideal

__all__ = ["Run", "batch_group", "simulate_batch", "MAX_SPEED"]


#: Joint speed (rad/s) beyond which a run is declared diverged.
MAX_SPEED = 1e3


class Run(NamedTuple):
    """One run of a batch: what :func:`~cartesian_smc.sim.simulator.simulate` takes."""

    plant: object
    controller: object
    trajectory: object
    q0: np.ndarray
    v0: np.ndarray
    scenario: dict


def batch_group(plant, controller) -> tuple:
    """Runs with equal keys can share a batch: the same controller class and dimensions.

    And the same task kind and chain structure of the plant and of the
    controller's estimate (if it has one): rows of one structure are stepped by
    the compiled stages where the law has them, so that a run takes the same
    path, and gives the same numbers, alone and in any batch.
    """
    estimate = getattr(controller, "estimate", None)
    return (
        type(controller).__module__,
        type(controller).__qualname__,
        getattr(controller, "name", ""),
        plant.nq,
        plant.n,
        plant.m,
        n_state(controller),
        key(getattr(controller, "sign", None)) if hasattr(controller, "sign") else None,
        _structure(plant),
        _structure(estimate) if hasattr(estimate, "task") else None,
    )


def _structure(robot) -> tuple:
    """A robot's task kind and chain structure (:class:`~cartesian_smc.model.tasks.TaskRows`'
    groups)."""
    task = robot.task
    return task.kind, structure(task.model, task.frame_id)


class _Record:
    """Every row's samples, preallocated: state, measurements and torque per step.

    One array, a sample being (s, x, ẋ, u) side by side, so that a step is
    recorded by one compiled call (:func:`~cartesian_smc.numerics.kernels.stages.record`);
    :meth:`fields` cuts a row's samples apart.
    """

    def __init__(self, runs, states, steps, m):
        rows, width = states.shape
        n = runs[0].plant.n
        self._ends = (width, width + m, width + 2 * m, width + 2 * m + n)
        self.samples = np.full((rows, steps + 1, self._ends[-1]), np.nan)
        self.count = np.zeros(rows, dtype=int)
        #: ``add(k, rows, S, X, Xdot, U)``: sample k of the runs ``rows`` (int64 indices, one
        #: per row of S, X, Xdot and U); the kernel with the arrays bound (no method's frame).
        self.add = functools.partial(record, self.samples, self.count)

    def fields(self, row):
        """(s, x, ẋ, u) of a row's recorded samples, each a copy of shape (count, ·)."""
        samples = self.samples[row, : self.count[row]]
        starts = (0, *self._ends[:-1])
        return tuple(samples[:, a:b].copy() for a, b in zip(starts, self._ends, strict=True))


def _result(run, record, row, dt, desired, status="complete", message=""):
    """The :class:`Result` of one row from what was recorded of it."""
    plant, controller = run.plant, run.controller
    count, nq, n = record.count[row], plant.nq, plant.n
    s, x, xdot, u = record.fields(row)
    x_d, xdot_d = desired(run.trajectory, count)
    return Result(
        t=(np.arange(count) * dt).tolist(),
        q=s[:, :nq],
        v=s[:, nq : nq + n],
        z=s[:, nq + n :],
        x=x,
        xdot=xdot,
        u=u,
        x_d=x_d,
        xdot_d=xdot_d,
        controller=controller.name,
        robot=plant.name,
        robot_fingerprint=plant.fingerprint,
        status=status,
        message=message,
        scenario=dict(run.scenario or {}),
        state_labels=list(controller.state_labels),
        effort_limit=plant.effort_limit.tolist(),
        coordinates=[list(c) for c in plant.task.coordinates],
        reference=getattr(plant.task, "reference", np.empty(0)).tolist(),
    )


def _desired(dt, steps):
    """``desired(trajectory, count)``: (x_d, ẋ_d) at the first ``count`` samples, shape (count, m).

    Each distinct trajectory (by :func:`~cartesian_smc.numerics.batching.key`) is sampled once,
    at the steps' times k dt (:func:`~cartesian_smc.numerics.batching.sample`).
    """
    cache = {}

    def desired(trajectory, count):
        k = key(trajectory)
        if k not in cache:
            cache[k] = sample(trajectory, np.arange(steps + 1) * dt)[:2]
        x_d, xdot_d = cache[k]
        return x_d[:count], xdot_d[:count]

    return desired


def _diverged(S, nq: int, n: int, max_speed: float, t: float, dt: float):
    """The rows of S (after the step from t) that are not finite or turn too fast, and why.

    Returns
    -------
    bad : list of int
        The rows, in order (possibly none).
    errors : list of tuple
        Per row of ``bad``: (message, None, its state).
    """
    speed = np.abs(S[:, nq : nq + n]).max(axis=1)
    finite = np.isfinite(S).all(axis=1)
    bad = np.flatnonzero(~(finite & (speed <= max_speed))).tolist()
    t_bad = t + dt
    errors = [
        (
            f"simulation diverged at t = {t_bad:.6g} s: state s = (q, v, z) = "
            f"{format_vector(S[b, : nq + n])} ... (joint speed {speed[b]:.3g} "
            f"rad/s, limit {max_speed:g}); the result up to t = {t:.6g} s is kept",
            None,
            S[b],
        )
        for b in bad
    ]
    return bad, errors


def simulate_batch(
    runs, *, dt: float, steps: int, max_speed: float = MAX_SPEED, stepper=None
) -> list:
    """Advance runs of one :func:`batch_group` in lockstep with classic RK4 at a fixed step.

    The runs' initial states are checked by the caller
    (:func:`cartesian_smc.sim.simulator.simulate_many`).

    Parameters
    ----------
    runs : list of Run
        With q0, v0 checked, of one batch key.
    dt : float
        Step (s).
    steps : int
        Steps to take (the results have ``steps + 1`` samples).
    max_speed : float, optional
        Joint speed (rad/s) beyond which a run is declared diverged.
    stepper : callable, optional
        How one step advances the rows (see :func:`~cartesian_smc.sim.steppers.ideal`, the default).

    Returns
    -------
    list
        Per run, in order: its :class:`Result`, or the :class:`SimulationError`
        that stopped it (``.result`` holds it up to its last good step), or the
        exception its law raised.

    Raises
    ------
    RunInterrupted
        Ctrl-C; ``.result`` is the list of every run's partial result.
    """
    plants = [r.plant for r in runs]
    nq, n = plants[0].nq, plants[0].n
    states = []
    for r in runs:
        x0, J0 = r.plant._position_jacobian(r.q0)
        z0 = np.asarray(r.controller.initial_state(r.q0, r.v0, x0, J0 @ r.v0), dtype=float)
        states.append(np.concatenate((r.q0, r.v0, z0)))
    S = np.array(states)
    record = _Record(runs, S, steps, len(x0))
    desired = _desired(dt, steps)
    outcomes = [None] * len(runs)
    alive = np.arange(len(runs))
    failed = {}

    stepper = stepper or ideal(dt, steps)

    def stepping():
        return stepper(
            [plants[i] for i in alive], [runs[i].controller for i in alive], failed, alive.tolist()
        )

    def stop(rows, t_stop, error):
        """Remove ``rows`` (indices into ``alive``) and keep their partial results."""
        nonlocal alive, step, sample, S, S_next
        for local, (message, cause, state) in zip(rows, error, strict=True):
            row = alive[local]
            result = _result(runs[row], record, row, dt, desired, "stopped", message)
            if cause is not None and not isinstance(cause, SingularJacobianError):
                outcomes[row] = cause
            else:
                outcomes[row] = SimulationError(message, t_stop, state, result)
                outcomes[row].__cause__ = cause
        keep = np.setdiff1d(np.arange(len(alive)), rows)
        alive, S, S_next = alive[keep], S[keep], S_next[keep]
        if len(alive):
            step, sample = stepping()

    step, sample = stepping()
    k, t = 0, 0.0
    try:
        for k in range(steps + 1):
            if not len(alive):
                break
            t = k * dt
            failed.clear()
            if k < steps:
                S_next, (X, Xdot, U) = step(k, t, S)
            else:
                S_next = S
                X, Xdot, U = sample(k, t, S)
            if failed:
                bad = sorted(failed)
                errors = [
                    (f"simulation stopped at t = {t:.6g} s: {failed[b]}", failed[b], S[b])
                    for b in bad
                ]
                good = np.setdiff1d(np.arange(len(alive)), bad)
                record.add(k, alive[good], S[good], X[good], Xdot[good], U[good])
                stop(bad, t, errors)
            else:
                record.add(k, alive, S, X, Xdot, U)
            if k == steps or not len(alive):
                break
            if not within(S_next, nq, n, max_speed):  # then find the rows, and why
                bad, errors = _diverged(S_next, nq, n, max_speed, t, dt)
                if bad:
                    stop(bad, t + dt, errors)
            S = S_next
    except KeyboardInterrupt:
        message = f"interrupted at t = {t:.6g} s (Ctrl-C or SIGTERM)"
        partial = [
            outcomes[i]
            if outcomes[i] is not None
            else _result(runs[i], record, i, dt, desired, "stopped", message)
            for i in range(len(runs))
        ]
        raise RunInterrupted(t, partial) from None
    for row in alive:
        outcomes[row] = _result(runs[row], record, row, dt, desired)
    return outcomes
