"""Batch steppers: what one step of a lockstep batch computes, and the paper's ideal one.

The state of a batch is S = (q, q̇, z) per row, shape (B, nq + n + n_z).  At
every RK4 stage each row's task point is measured on its true robot
(x = f(q), ẋ = J q̇), the controllers' batched law
(:mod:`cartesian_smc.numerics.batching`) returns the torques and ż of all rows, and
the true robots' forward dynamics give q̈: Pinocchio's ``abaInParallel`` for
the rows whose plants share one dynamic model, ABA row by row otherwise
(:func:`loop`, :class:`PlantDynamics`).  :func:`ideal` is the paper's
continuous loop integrated by RK4; a law with compiled stages (Case 2's, Case 1's)
is stepped by :func:`staged` instead, one compiled call per stage
(measurement, law and the stage's state) with ABA between two;
:mod:`cartesian_smc.sim.realistic` builds its stepper from the Python parts.
A failing row is noted, not raised, so that
:func:`cartesian_smc.sim.rollouts.simulate_batch` takes it out of the batch.
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin

from ..control.protocol import n_state
from ..model.tasks import TaskRows
from ..numerics.batching import RowLaw
from ..numerics.integrators import rk4_step
from ..numerics.kernels.stages import rk4_sum, stage_buffer

__all__ = [
    "PlantDynamics", "law_of", "loop", "plus_of", "note", "interrupted", "one_row", "staged",
    "ideal",
]


def law_of(controllers):
    """The batched law of controllers of one class: theirs, or :class:`RowLaw`."""
    batch = getattr(type(controllers[0]), "batch", None)
    return batch(controllers) if batch else RowLaw(controllers)


class PlantDynamics:
    """q̈ = ABA(q, q̇, u) of each row's plant: batched where plants share a model."""

    def __init__(self, plants):
        groups = {}
        for row, plant in enumerate(plants):
            groups.setdefault(plant.exact_key(), []).append(row)
        self._groups = [
            (np.array(rows), pin.ModelPool(plants[rows[0]].model, 1)) for rows in groups.values()
        ]
        self._whole = len(self._groups) == 1

    def __call__(self, Q, V, U):
        return self.into(Q, V, U, np.empty(V.shape))

    def bound(self, Q, V, U, A):
        """``aba()``: :meth:`into` of these arrays, bound once (a batch of one's stage pays
        for every attribute and view a call makes)."""
        if self._whole:
            return functools.partial(pin.abaInParallel, 1, self._groups[0][1], Q.T, V.T, U.T, A.T)
        return functools.partial(self.into, Q, V, U, A)

    def into(self, Q, V, U, A):
        """q̈ of every row into A (B, n); Q, V, U and A C-contiguous (B, ·). Returns A."""
        if self._whole:  # (n, B) column-major views of the row-major (B, n) arrays
            pin.abaInParallel(1, self._groups[0][1], Q.T, V.T, U.T, A.T)
            return A
        for rows, pool in self._groups:
            out = np.empty((len(rows), V.shape[1]))
            pin.abaInParallel(1, pool, Q[rows].T, V[rows].T, U[rows].T, out.T)
            A[rows] = out
        return A


def loop(plants, controllers, failed=None, law=None):
    """The batched right-hand side S' = F(t, S) of the closed loops, for :func:`rk4_step`.

    Parameters
    ----------
    plants : list of Robot
        The true robots, one per row (same nq, n and task dimension m).
    controllers : list
        The controllers, one per row, of one class
        (:func:`~cartesian_smc.sim.rollouts.batch_group`).
    failed : dict, optional
        Filled with ``{row: exception}`` for the rows whose law failed at a
        stage (the first failure of a row is kept).
    law : callable, optional
        The controllers' batched law, if already built (:func:`law_of`).

    Returns
    -------
    callable
        ``F(t, S) -> (Sdot, (X, Xdot, U))`` with S of shape (B, nq + n + n_z)
        and Sdot = (q̇, q̈, ż) in the tangent space, shape (B, 2n + n_z).  For a
        single row, S and everything returned are unbatched: s of shape
        (nq + n + n_z,) and so on.
    """
    nq, n = plants[0].nq, plants[0].n
    law = law if law is not None else law_of(controllers)
    failed = {} if failed is None else failed
    if len(plants) == 1:
        measure, aba = plants[0]._position_jacobian, plants[0]._aba  # WORLD, as a batch's

        def f(t, s):
            q, v, z = s[:nq], s[nq : nq + n], s[nq + n :]
            try:
                x, J = measure(q)
                xdot = np.matvec(J, v)
                u, zdot, failures = law(t, q, v, x, xdot, z)
            except Exception as exc:  # noqa: BLE001 - the run stops with its error
                interrupted(exc)
                failures = {0: exc}
            if failures:  # the run stops; NaN carries the step to its end
                failed.setdefault(0, failures[0])
                nan = np.full(n, np.nan)
                return np.full(2 * n + len(z), np.nan), (np.full(plants[0].m, np.nan), nan, nan)
            return np.concatenate((v, aba(q, v, u), zdot)), (x, xdot, u)

        return f

    tasks = TaskRows([p.task for p in plants])
    dynamics = PlantDynamics(plants)

    def F(t, S):
        Q, V, Z = S[:, :nq], S[:, nq : nq + n], S[:, nq + n :]
        X, J, failures = tasks.measure(Q)
        note(failed, failures)
        Xdot = np.matvec(J, V)
        U, Zdot, failures = law(t, Q, V, X, Xdot, Z)
        note(failed, failures)
        return np.concatenate((V, dynamics(Q, V, U), Zdot), axis=1), (X, Xdot, U)

    return F


def note(failed: dict, failures: dict) -> None:
    """Add ``failures`` ``{row: exception}`` to ``failed``, keeping each row's first failure."""
    for row, exc in failures.items():
        failed.setdefault(row, exc)


def interrupted(exc: Exception) -> None:
    """Raise KeyboardInterrupt if ``exc`` is a Ctrl-C in disguise, else nothing.

    A SIGINT that lands while numba boxes a kernel's result comes out of the
    call as a ``SystemError`` caused by the KeyboardInterrupt; a run's error
    handler must not take it for the run's own failure.
    """
    if isinstance(exc.__cause__, KeyboardInterrupt):
        raise KeyboardInterrupt from exc


def one_row(step, sample, failed, plant):
    """A single run's unbatched ``step(k, t, s)`` and ``sample`` as a stepper's batch of one.

    An error of the run (a singular Ĵ, say) is noted in ``failed`` as row 0 and
    the step gives NaN, so that :func:`~cartesian_smc.sim.rollouts.simulate_batch`
    stops the run with it.
    """

    def nan_outputs():
        m, n = plant.m, plant.n
        return np.full((1, m), np.nan), np.full((1, m), np.nan), np.full((1, n), np.nan)

    def one_step(k, t, S):
        try:
            s_next, outputs = step(k, t, S[0])
        except Exception as exc:  # noqa: BLE001 - the run stops with its error
            interrupted(exc)
            failed.setdefault(0, exc)
            return np.full(S.shape, np.nan), nan_outputs()
        x, xdot, u = outputs
        return s_next[None], (x[None], xdot[None], u[None])

    def one_sample(k, t, S):
        try:
            outputs = sample(k, t, S[0])
        except Exception as exc:  # noqa: BLE001 - the run stops with its error
            interrupted(exc)
            failed.setdefault(0, exc)
            return nan_outputs()
        x, xdot, u = outputs
        return x[None], xdot[None], u[None]

    return one_step, one_sample


def plus_of(plants):
    """``plus(S, dS)`` for rows whose q lives on a group (nq ≠ nv), else None.

    For a single plant, ``plus(s, ds)`` on the unbatched state.
    """
    nq, n = plants[0].nq, plants[0].n
    if nq == n:
        return None
    if len(plants) == 1:
        plant = plants[0]
        return lambda s, ds: np.concatenate((plant.integrate(s[:nq], ds[:n]), s[nq:] + ds[n:]))

    def plus(S, dS):
        out = np.empty(S.shape)
        for row, plant in enumerate(plants):
            out[row, :nq] = plant.integrate(S[row, :nq], dS[row, :n])
        out[:, nq:] = S[:, nq:] + dS[:, n:]
        return out

    return plus


#: Steps whose references a compiled stage's table holds (:func:`staged`), for a batch
#: whose rows share them: sampled at once, about 40 µs for the paper's circle (0.15 µs a
#: step; a Python call of ``_at`` was 2 µs), 0.15 ms in the TBG's ramp.
CHUNK = 256


def staged(stages, plants, width, h, failed, limit=None, steps=None):
    """``(step, sample)`` of RK4 whose stages are compiled calls, Pinocchio's ABA between them.

    ``stages(stage, t, h, S, work, table, index) -> failed`` is a law's
    compiled stage (such as :meth:`~cartesian_smc.control.sliding._SlidingLaw.stages`'s)
    over :func:`~cartesian_smc.numerics.kernels.stages.stage_buffer`'s ``work``,
    for rows of state width ``width``, at the references of ``table[index]``;
    ``stages.references(times)`` gives such a table, one row per time;
    :func:`~cartesian_smc.numerics.kernels.stages.rk4_sum` ends the step.
    The stages' times are (t, t + h/2, t + h/2, (k + 1) h) for step k from
    t = k h: the last is the next step's first (``t + h`` may differ from it
    in the last bit).  The references are sampled for :data:`CHUNK` steps at
    once (fewer beyond 16 rows of their own), rows 2j and 2j + 1 of a table
    at (k₀ + j) h and (k₀ + j) h + h/2, so that a stage reads its row.  The
    stages' states and the step's sum are
    :func:`~cartesian_smc.numerics.integrators.rk4_step`'s.  A batch of one is
    stepped by the same calls (the four stages written out: a loop over them
    costs a batch of one more than its arithmetic).  The outputs (X, Xdot, U)
    are views of one buffer, overwritten by the next step or sample.  With
    ``limit`` (the effort limits, (n,) or (B, n)) each stage's u is clipped at
    ±limit before ABA and recorded so: saturated actuators
    (:mod:`cartesian_smc.sim.realistic`).  With ``steps`` (the run's number of
    steps) no table holds a time beyond the run's end, ``steps`` h: a
    trajectory need not be defined past it.
    """
    B, n, m = len(plants), plants[0].n, plants[0].m
    work, (_, Q, V, U, A, info, out) = stage_buffer(B, width, n, m)
    aba = PlantDynamics(plants).bound(Q, V, U, A)
    outputs = out[:, :m], out[:, m : 2 * m], out[:, 2 * m :]
    if limit is not None:  # the torque the actuators deliver: clipped before each ABA
        free = aba

        def aba():
            np.clip(U, -limit, limit, out=U)
            free()

        def delivered():  # and recorded so (stage 0's u, clipped as its ABA's)
            np.clip(outputs[2], -limit, limit, out=outputs[2])
    chunk = CHUNK
    table, first = stages.references(np.zeros(1)), -chunk  # no step's rows yet
    if table.shape[2] > 1:  # rows of their own: a table (2 chunk + 1, 3, B, m) of 16 rows' size
        chunk = max(16, min(CHUNK, 16 * CHUNK // B))

    def rows(k, reach):
        """The table and the row of step k's start, with ``reach`` rows after it (sampled
        anew from step k, for ``chunk`` steps or up to the run's end, if it has not)."""
        nonlocal table, first
        index = 2 * (k - first)
        if 0 <= index and index + reach < len(table):
            return table, index
        count = chunk if steps is None else max(0, min(chunk, steps - k))
        times = np.empty(2 * count + 1)
        times[::2] = np.arange(k, k + count + 1) * h  # t = k h, as the steps' own
        times[1::2] = times[:-1:2] + 0.5 * h  # t + h/2
        table, first = stages.references(times), k
        return table, 0

    def step(k, t, S):
        i = 2 * (k - first)
        references = table
        if not 0 <= i < len(table) - 2:  # (a call of rows(k) per step costs 0.1 µs)
            references, i = rows(k, 2)
        half = t + 0.5 * h
        if stages(0, t, h, S, work, references, i):
            note(failed, stages.failures(Q, info))
        aba()
        if stages(1, half, h, S, work, references, i + 1):
            note(failed, stages.failures(Q, info))
        aba()
        if stages(2, half, h, S, work, references, i + 1):
            note(failed, stages.failures(Q, info))
        aba()
        if stages(3, (k + 1) * h, h, S, work, references, i + 2):
            note(failed, stages.failures(Q, info))
        aba()
        S_next = np.empty(S.shape)
        rk4_sum(h, S, work, n, S_next)
        if limit is not None:
            delivered()
        return S_next, outputs

    def sample(k, t, S):
        if stages(0, t, h, S, work, *rows(k, 0)):
            note(failed, stages.failures(Q, info))
        if limit is not None:
            delivered()
        return outputs

    return step, sample


def ideal(dt, steps=None):
    """The paper's continuous closed loop as a batch stepper: RK4 over :func:`loop`.

    A stepper is ``stepper(plants, controllers, failed, rows) -> (step, sample)``,
    with ``step(k, t, S) -> (S_next, (X, Xdot, U))`` advancing the rows by one step
    and ``sample(k, t, S) -> (X, Xdot, U)`` the outputs at the final state; ``rows``
    are the runs of the batch still in it (their indices in
    :func:`~cartesian_smc.sim.rollouts.simulate_batch`'s ``runs``), for steppers
    that keep something per run (:mod:`cartesian_smc.sim.realistic`).  A law
    with compiled stages (a ``stages(plants)`` method that does not return
    None) is stepped by :func:`staged`, whose references stop at ``steps`` (the
    run's number of steps; None: no end).
    """

    def stepper(plants, controllers, failed, rows=None):  # rows: unused here
        law = law_of(controllers)
        stages = law.stages(plants) if hasattr(law, "stages") else None
        if stages is not None:
            width = plants[0].nq + plants[0].n + n_state(controllers[0])
            return staged(stages, plants, width, dt, failed, steps=steps)
        F, plus = loop(plants, controllers, failed, law), plus_of(plants)

        def step(k, t, S):
            return rk4_step(F, t, S, dt, plus)

        def sample(k, t, S):
            return F(t, S)[1]

        # one run: unbatched inside the step (its F notes its own errors and gives NaN)
        return (step, sample) if len(plants) > 1 else one_row(step, sample, failed, plants[0])

    return stepper
