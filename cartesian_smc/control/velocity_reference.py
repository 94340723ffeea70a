"""The compiled joint-velocity reference of a square Jacobian, and the stages built on it.

Case 1 (:mod:`.adaptive`, eqs. (4), (7)) and the boundary-layer sliding mode
(:mod:`.boundary_layer`, (B1)–(B2)) share one reference: with Δx = x − x_d,
Δẋ = ẋ − ẋ_d and a diagonal rate λ (Case 1's α₁),

* q̇_r = J⁻¹ (ẋ_d − λ Δx),  q̈_r = J⁻¹ (ẍ_d − λ Δẋ − J̇ q̇_r),  s = q̇ − q̇_r,

then Pinocchio's regressors Y_r(q, q̇, q̇_r, q̈_r) and a torque of the law's
from them.  :class:`SquareReference` is that reference of B rows by the row
functions of :mod:`.adaptive_kernels` (its ``adaptive_references`` at given
measurements, its ``adaptive_stage`` per RK4 stage), and builds a law's
compiled stages from it (:meth:`SquareReference.stages`): the reference's
kernel, the regressors, then the law's torque kernel.  A redundant arm's
(N3)–(N4) and a damped inverse are the laws' own (NumPy, :mod:`.nullspace`).
"""

from __future__ import annotations

import functools

import numpy as np

from ..model.dynamics import reference_regressors
from ..model.tasks import TaskRows
from ..numerics.batching import Latest, sample, stack
from ..numerics.kernels.stages import stage_constants
from .adaptive_kernels import adaptive_references, adaptive_stage
from .stage_rows import by_groups, pinocchio_stages, reference_table, row_failures

__all__ = ["SquareReference", "SquareStages"]


class SquareReference:
    """q̇_r, q̈_r and s = q̇ − q̇_r of B rows of a square J (module docstring), compiled.

    Parameters
    ----------
    robots : list of Robot
        The rows' models whose J (J̇) the reference inverts, one per row.
    trajectory : callable
        ``trajectory(t) -> (x_d, ẋ_d, ẍ_d)`` of the rows (one, or a
        :class:`~cartesian_smc.numerics.batching.Shared`).
    rates : list of ndarray, shape (m,) each
        λ (1/s) of each row.
    label : str
        J's name in the errors (``"J"``, ``"Ĵ"``).
    """

    def __init__(self, robots, trajectory, rates, label):
        self.robots, self.label = robots, label
        self._trajectory = trajectory
        self._reference = Latest(trajectory)
        self.rcond_min = stack(robots, "rcond_min")
        self._m, self._n = robots[0].m, robots[0].n
        self.tasks = TaskRows([r.task for r in robots])
        self._groups = self.tasks.groups  # [(rows, the kernel's task arrays)]
        #: per row (λ, rcond_min) (B, m + 1): the kernels' gains
        self.gains = np.array([[*rate, r.rcond_min] for rate, r in zip(rates, robots,
                                                                          strict=True)])

    def references(self, times):
        """(x_d, ẋ_d, ẍ_d) at each of ``times`` (s, shape (N,)): the table of :meth:`stages`.

        Returns
        -------
        ndarray, shape (N, 3, R, m)
            Per time x_d (m), ẋ_d (m/s) and ẍ_d (m/s²), each (R, m): R = 1 when
            the rows share the trajectory, else B.
        """
        return reference_table(self._m, len(times), *sample(self._trajectory, times))

    def __call__(self, t, Q, V, X, Xdot):
        """(q̇_r, q̈_r, s, failures) of a batch at time t (s): (B, n) each, NaN where refused.

        Q (B, nq), V (B, n) are q (rad) and q̇ (rad/s) (nq > n: continuous joints),
        X, Xdot (B, m) the measured x and ẋ.
        """
        m = self._m
        x_d, xdot_d, xddot_d = self._reference(t)
        x_d, xdot_d, xddot_d = x_d.reshape(-1, m), xdot_d.reshape(-1, m), xddot_d.reshape(-1, m)
        Q, V = np.ascontiguousarray(Q), np.ascontiguousarray(V)
        B, n = V.shape  # q may have more coordinates (nq > n: continuous joints)
        e0, e1, e2 = B * n, 2 * B * n, 3 * B * n  # the ends of q̇_r, q̈_r, s; then J, info
        e3 = e2 + B * m * n
        out = by_groups(adaptive_references, self._groups, (n, n, n, m * n, 2),
                        (Q, V, X, Xdot, x_d, xdot_d, xddot_d), self.gains)
        info = out[e3:].reshape(B, 2)
        failures = {}
        if info[:, 0].any():
            J = out[e2:e3].reshape(B, m, n)
            failures = row_failures(self.robots, self.rcond_min, self.label, Q, J, info)
        return (out[:e0].reshape(B, n), out[e0:e1].reshape(B, n), out[e1:e2].reshape(B, n),
                failures)

    def stages(self, plants, second, torques, p=0):
        """A law's compiled RK4 stages on this reference, or None (the Python loop then).

        None for joints with two coordinates (nq ≠ nv), or models or plants
        whose tasks are not of one kind and chain structure.

        Parameters
        ----------
        plants : list of Robot
            The true robots, one per row.
        second : ndarray, shape (B, k)
            The law's own per-row constants, the torque kernel's (its second block
            of :func:`~cartesian_smc.numerics.kernels.stages.stage_constants`).
        torques : callable
            The law's stage torque kernel, ``torques(constants, integers, stage, Y,
            work, rows)``: u (and ż) of every row into ``work`` from Y_r (B, n, p)
            and ``rows`` (:func:`~.adaptive_kernels.adaptive_stage`'s).
        p : int, optional
            The size of the law's state z (Case 1's Θ̂), the state's after (q, q̇).

        Returns
        -------
        callable or None
            ``stages(stage, t, h, S, work, table, index) -> failed``: per stage
            :func:`~.adaptive_kernels.adaptive_stage` at the references of row
            ``index`` of ``table`` (a table of :meth:`references`), Pinocchio's
            Y_r of every row, then ``torques``; with ``stages.references`` that
            method and ``stages.failures(Q, info)`` the ``{row: exception}`` of
            the rows it refused.
        """
        plant_tasks = TaskRows([p.task for p in plants])
        if (plants[0].nq != plants[0].n or len(self._groups) != 1
                or len(plant_tasks.groups) != 1):
            return None
        return _stages(self, plant_tasks, second, torques, p)


class SquareStages:
    """A law whose square rows step through :meth:`SquareReference.stages` (a mixin).

    The law holds ``_square`` (its :class:`SquareReference`), ``_null`` (its
    :class:`~.nullspace.NullSpaceRows`, None for a square arm's exact inverse),
    ``_constants`` (B, k) (its torque kernel's per-row constants) and
    ``_state_size`` (p, its state z's size); its class names the torque kernel
    ``_stage_torques`` (a ``staticmethod``).
    """

    _state_size = 0

    def stages(self, plants):
        """The compiled RK4 stages of these rows on their true robots, or None.

        None (the rows then take the Python loop of
        :func:`~cartesian_smc.sim.steppers.loop`) for a redundant arm or a
        damped inverse ((N3)–(N4) are NumPy's here), and where
        :meth:`SquareReference.stages` gives None (nq ≠ nv, tasks of more
        than one kind and chain structure).

        Parameters
        ----------
        plants : list of Robot
            The true robots, one per row.

        Returns
        -------
        callable or None
            :meth:`SquareReference.stages`' with the law's ``_stage_torques``.
        """
        if self._null is not None:
            return None
        return self._square.stages(plants, self._constants, self._stage_torques,
                                   self._state_size)


def _stages(reference, plant_tasks, second, torques, p):
    """The stages of :meth:`SquareReference.stages`: two kernels, Pinocchio's regressors between.

    The kernels with the batch's constants bound (``functools.partial``);
    q̇_r, q̈_r, s and the stage's z (p) in one buffer of the batch's
    (:func:`~.adaptive_kernels.adaptive_stage`'s ``rows``).
    """
    B, n = reference.gains.shape[0], reference._n
    constants = stage_constants(n, reference.gains, second, *plant_tasks.groups[0][1],
                                *reference._groups[0][1])
    rows = np.empty(B * (3 * n + p))
    V_r, A_r = rows[: B * n].reshape(B, n), rows[B * n : 2 * B * n].reshape(B, n)
    kernel = functools.partial(adaptive_stage, *constants,
                               plant_tasks.same_structure(reference.tasks))
    torque = functools.partial(torques, *constants)
    robots = reference.robots

    def stage_rows(stage, t, h, S, work, table, index):
        return kernel(stage, t, h, S, work, rows, table, index)

    def regressors(Q, V):
        return reference_regressors(robots, Q, V, V_r, A_r)

    def finish(stage, Y, work):
        torque(stage, Y, work, rows)

    def failures(Q, info):
        """``{row: exception}`` of the rows the last stage refused, at its Q."""
        return row_failures(robots, reference.rcond_min, reference.label, Q, None, info)

    return pinocchio_stages(B, n, stage_rows, regressors, finish, failures,
                            reference.references)
