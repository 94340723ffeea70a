"""Case 1: the adaptive Cartesian controller of Theorem 1 (eqs. 7–10).

With Δx = x − x_d and Δẋ = ẋ − ẋ_d:

* Ẋ_r1 = ẋ_d − α₁ Δx,  Ẍ_r1 = ẍ_d − α₁ Δẋ          (nominal reference, before Theorem 1)
* q̇_r = J⁻¹ Ẋ_r1                                     (7)
* q̈_r = J⁻¹ (Ẍ_r1 − J̇ q̇_r)                          (time derivative of (7))
* S_r1 = q̇ − q̇_r                                     (4), (8)
* u = −K_d1 S_r1 + Y_r Θ̂                            (9)
* Θ̂̇ = −Γ Y_rᵀ S_r1                                   (10)

It needs the regressor Y_r and the exact J: its ``model`` is a robot with
exact kinematics; its dynamic parameters are the initial estimate Θ̂(0).
State z = Θ̂, shape (p,).

A redundant arm (m < n) takes (N3)–(N4) of :mod:`.nullspace` for (7) and its
derivative; Theorem 1 does not cover it.
"""

from __future__ import annotations

import functools

import numpy as np

from ..model.dynamics import reference_regressors
from ..model.tasks import TaskRows
from ..numerics.batching import Latest, sample, shared, stack
from ..numerics.kernels.stages import carve, stage_constants
from .adaptive_kernels import (
    adaptive_references,
    adaptive_stage,
    adaptive_stage_torques,
    adaptive_torques,
)
from .base import Controller
from .gain_space import Gain
from .gains import diagonal_gain
from .nullspace import NullSpaceRows, redundancy_for, reference_acceleration, reference_velocity
from .stage_rows import reference_table, row_failures

__all__ = ["AdaptiveCartesian"]


class _AdaptiveLaw:
    """Eqs. (4), (7)–(10) for B controllers at once (rows may differ in gains and Θ̂(0))."""

    def __init__(self, controllers):
        models = [c.model for c in controllers]
        self._trajectory = shared([c.trajectory for c in controllers])
        self._reference = Latest(self._trajectory)
        self._alpha = stack(controllers, "alpha")
        self._rcond_min = stack(models, "rcond_min")
        self._models = models
        self._m, self._n = models[0].m, models[0].n
        self._tasks = TaskRows([m.task for m in models])
        self._groups = self._tasks.groups  # [(rows, the kernel's task arrays)]
        self._null = NullSpaceRows.of(controllers, models)
        #: per row (α₁, rcond_min) (B, m + 1) and (−K_d1, −Γ) (B, n + p): the kernels' gains
        self._gains = np.array([[*c.alpha, c.model.rcond_min] for c in controllers])
        self._damping = np.array([[*-c.K_d, *c._minus_Gamma] for c in controllers])

    def references(self, times):
        """(x_d, ẋ_d, ẍ_d) at each of ``times`` (s, shape (N,)): the table of :meth:`stages`.

        Returns
        -------
        ndarray, shape (N, 3, R, m)
            Per time x_d (m), ẋ_d (m/s) and ẍ_d (m/s²), each (R, m): R = 1 when
            the rows share the trajectory, else B.
        """
        return reference_table(self._m, len(times), *sample(self._trajectory, times))

    def _square(self, t, Q, V, X, Xdot):
        """(q̇_r, q̈_r, S_r1, failures) of a square J, (B, n) each: the compiled reference."""
        m = self._m
        x_d, xdot_d, xddot_d = self._reference(t)
        x_d, xdot_d, xddot_d = x_d.reshape(-1, m), xdot_d.reshape(-1, m), xddot_d.reshape(-1, m)
        Q, V = np.ascontiguousarray(Q), np.ascontiguousarray(V)
        B, n = V.shape  # q may have more coordinates (nq > n: continuous joints)
        e0, e1, e2 = B * n, 2 * B * n, 3 * B * n  # the ends of q̇_r, q̈_r, S_r1; then J, info
        e3 = e2 + B * m * n
        if len(self._groups) == 1:
            out = adaptive_references(Q, V, X, Xdot, x_d, xdot_d, xddot_d, self._gains,
                                      *self._groups[0][1])
        else:  # one call per task group, each block of its buffer into its rows of the batch's
            out = np.empty(B * (3 * n + m * n + 2))
            for rows, arguments in self._groups:
                def pick(a, rows=rows):
                    return a if len(a) == 1 else np.ascontiguousarray(a[rows])

                part = adaptive_references(pick(Q), pick(V), pick(X), pick(Xdot), pick(x_d),
                                           pick(xdot_d), pick(xddot_d), self._gains[rows],
                                           *arguments)
                start, k = 0, len(rows)
                for size in (n, n, n, m * n, 2):
                    block = out[start * B : (start + size) * B].reshape(B, size)
                    block[rows] = part[start * k : (start + size) * k].reshape(k, size)
                    start += size
        info = out[e3:].reshape(B, 2)
        failures = {}
        if info[:, 0].any():
            J = out[e2:e3].reshape(B, m, n)
            failures = row_failures(self._models, self._rcond_min, "J", Q, J, info)
        return (out[:e0].reshape(B, n), out[e0:e1].reshape(B, n), out[e1:e2].reshape(B, n),
                failures)

    def _redundant(self, t, Q, V, X, Xdot):
        """(q̇_r, q̈_r, S_r1, failures) by (N3)–(N4), or the damped inverse (:mod:`.nullspace`)."""
        x_d, xdot_d, xddot_d = self._reference(t)
        X_r = xdot_d - self._alpha * (X - x_d)  # Ẋ_r1
        X_r_dot = xddot_d - self._alpha * (Xdot - xdot_d)  # Ẍ_r1
        J, J_dot, failed = self._tasks.kinematics(Q, V)
        null = self._null
        v_r, factors = reference_velocity(null, J, Q, self._rcond_min, "J", failed, X_r)  # (7)
        b = X_r_dot - np.matvec(J_dot, v_r)
        a_r = reference_acceleration(null, factors, b, V)  # time derivative of (7)
        return v_r, a_r, V - v_r, factors.failures  # (4)

    def _rows(self, t, Q, V, X, Xdot):
        """(q̇_r, q̈_r, S_r1, failures) of a batch, (B, n) each."""
        method = self._square if self._null is None else self._redundant
        return method(t, Q, V, X, Xdot)

    def reference(self, t, Q, V, X, Xdot):
        """(q̇_r, q̈_r, failures): the nominal reference of eq. (7) and its derivative."""
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot = Q[None], V[None], X[None], Xdot[None]
        v_r, a_r, _, failures = self._rows(t, Q, V, X, Xdot)
        return (v_r[0], a_r[0], failures) if one else (v_r, a_r, failures)

    def __call__(self, t, Q, V, X, Xdot, Z):
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot, Z = Q[None], V[None], X[None], Xdot[None], Z[None]
        v_r, a_r, S_r, failures = self._rows(t, Q, V, X, Xdot)
        Y_r = reference_regressors(self._models, Q, V, v_r, a_r)
        out = adaptive_torques(Y_r, np.ascontiguousarray(Z), np.ascontiguousarray(S_r),
                               self._damping)  # (9), (10)
        B, n = V.shape
        U, Zdot = out[: B * n].reshape(B, n), out[B * n :].reshape(B, -1)
        return (U[0], Zdot[0], failures) if one else (U, Zdot, failures)

    def stages(self, plants):
        """The compiled RK4 stages of these rows on their true robots, or None.

        None (the rows then take the Python loop of
        :func:`~cartesian_smc.sim.steppers.loop`) for a redundant arm or a
        damped inverse ((N3)–(N4) are NumPy's here), joints with two
        coordinates (nq ≠ nv), or models or plants whose tasks are not of one
        kind and chain structure.

        Parameters
        ----------
        plants : list of Robot
            The true robots, one per row.

        Returns
        -------
        callable or None
            ``stages(stage, t, h, S, work, table, index) -> failed``: per stage
            :func:`~.adaptive_kernels.adaptive_stage` at the references of row
            ``index`` of ``table`` (a table of :meth:`references`), Pinocchio's
            Y_r of every row, then :func:`~.adaptive_kernels.adaptive_stage_torques`;
            with ``stages.references`` that method and ``stages.failures(Q, info)``
            the ``{row: exception}`` of the rows it refused.
        """
        plant_tasks = TaskRows([p.task for p in plants])
        if (self._null is not None or plants[0].nq != plants[0].n
                or len(self._groups) != 1 or len(plant_tasks.groups) != 1):
            return None
        return _adaptive_stages(self, plant_tasks, plant_tasks.same_structure(self._tasks))


def _adaptive_stages(law, plant_tasks, shared_scratch):
    """The stages of :meth:`_AdaptiveLaw.stages`: two kernels, Pinocchio's regressors between.

    The kernels with the batch's constants bound (``functools.partial``);
    q̇_r, q̈_r, S_r1 and the stage's Θ̂ in one buffer of the batch's
    (:func:`~.adaptive_kernels.adaptive_stage`'s ``rows``).
    """
    B, n = law._gains.shape[0], law._n
    p = law._damping.shape[1] - n
    constants = stage_constants(n, law._gains, law._damping, *plant_tasks.groups[0][1],
                                *law._groups[0][1])
    rows = np.empty(B * (3 * n + p))
    V_r, A_r = rows[: B * n].reshape(B, n), rows[B * n : 2 * B * n].reshape(B, n)
    kernel = functools.partial(adaptive_stage, *constants, shared_scratch)
    torques = functools.partial(adaptive_stage_torques, *constants)
    models, views = law._models, [None, None]  # the buffer's (Q, V), carved at its first stage

    def stages(stage, t, h, S, work, table, index):
        failed = kernel(stage, t, h, S, work, rows, table, index)
        if views[0] is not work:
            views[:] = work, carve(work, B, S.shape[1], n)[1:3]
        Q, V = views[1]
        torques(stage, reference_regressors(models, Q, V, V_r, A_r), work, rows)  # (9), (10)
        return failed

    def failures(Q, info):
        """``{row: exception}`` of the rows the last stage refused, at its Q."""
        return row_failures(models, law._rcond_min, "J", Q, None, info)

    stages.failures, stages.references = failures, law.references
    return stages


class AdaptiveCartesian(Controller):
    """Adaptive Slotine–Li Cartesian controller (Case 1, Theorem 1).

    Parameters
    ----------
    model : Robot
        The controller's model: exact kinematics (J, J̇ and the regressor's
        structure), dynamic parameters used as Θ̂(0).
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_d : float or array-like, shape (n,)
        Diagonal of K_d1 (N·m·s/rad), > 0.  Table 2: 60, 60.
    alpha : float or array-like, shape (m,)
        Diagonal of α₁ (1/s), > 0.  Table 2: 25, 25.
    Gamma : float or array-like, shape (p,)
        Diagonal of the adaptation gain Γ, ≥ 0 (0: no adaptation, Θ̂ stays Θ̂(0)).  Table 2: 0.01.
    redundancy : Redundancy or dict, optional
        Generalised inverse, null-space posture and damped least squares
        (:mod:`.nullspace`); default: for a redundant robot (m < n) its
        posture at the default gains, for a square one none (the exact inverse).
    """

    Law = _AdaptiveLaw
    gain_space = (
        Gain("K_d", 1.0, 300.0, scale="joint", unit="1/s"),
        Gain("alpha", 1.0, 100.0, unit="1/s"),
        Gain("Gamma", 1e-4, 10.0),
    )
    knows = "exact kinematics (J, J̇); dynamics adapted from Θ̂(0) (Y_r); measures q, q̇, x, ẋ"

    name = "case1"

    def __init__(self, model, trajectory, K_d, alpha, Gamma, redundancy=None):
        self.model, self.trajectory = model, trajectory
        self.redundancy = redundancy_for(model, redundancy)
        self.K_d = diagonal_gain("K_d", K_d, model.n)
        self.alpha = diagonal_gain("alpha", alpha, model.m)
        self.Gamma = diagonal_gain("Gamma", Gamma, model.n_parameters, allow_zero=True)
        self._minus_Gamma = -self.Gamma
        self.n_state = model.n_parameters
        self.state_labels = [f"theta_hat[{i}]" for i in range(self.n_state)]
        self._law = self.batch([self])

    def initial_state(self, q, v, x, xdot) -> np.ndarray:
        """Θ̂(0): the model's dynamic parameters, shape (p,)."""
        return self.model.theta

    def reference(self, t, q, v, x, xdot):
        """Nominal reference (q̇_r, q̈_r) of eq. (7) and its derivative, each of shape (n,)."""
        v_r, a_r, failures = self._law.reference(t, q, v, x, xdot)
        if failures:
            raise failures[0]
        return v_r, a_r
