"""Operational-space (Cartesian computed-torque) control with the estimated model (Khatib 1987).

O. Khatib, "A unified approach for motion and force control of robot
manipulators: the operational space formulation", IEEE J. Robot. Autom. 3(1),
1987 (its equations of motion in operational space and their decoupling
control), in our notation, numbered here (O1)–(O3):

* Λ̂ = (Ĵ Ĥ⁻¹ Ĵᵀ)⁻¹                                   (O1) task-space inertia
* ẍ* = ẍ_d − K_v Δẋ − K_p Δx                          (O2) commanded task acceleration
* u = Ĵᵀ Λ̂ (ẍ* − J̇̂ q̇) + ĥ,   ĥ = Ĉ(q, q̇) q̇ + ĝ(q)   (O3)

For a square, invertible Ĵ (m = n, as here) Ĵᵀ Λ̂ = Ĥ Ĵ⁻¹, so
u = Ĥ Ĵ⁻¹(ẍ* − J̇̂ q̇) + ĥ = RNEÂ(q, q̇, Ĵ⁻¹(ẍ* − J̇̂ q̇)): one solve and one
inverse-dynamics call of the estimated robot, the same law.

It knows the *estimated* robot only (dynamics and kinematics: Ĥ, ĥ, Ĵ, J̇̂);
with the exact model the closed loop is Δẍ + K_v Δẋ + K_p Δx = 0.  No state.

A redundant arm (m < n), or a damped inverse: Ĵ⁻¹ becomes Khatib's
inertia-weighted J̄ and the posture acceleration enters through its null
space, (N5)–(N6) of :mod:`.nullspace` (the dynamically consistent projector
Nᵀ = I − Ĵᵀ J̄ᵀ on the posture torque).  A square Ĵ's q̈* is compiled
(:mod:`.osc_kernels`) for the controller's ``torque``, the Python loop and the
RK4 stages alike; RNEÂ is Pinocchio's.
"""

from __future__ import annotations

import numpy as np

from .base import TaskPD, TaskPDLaw
from .gain_space import Gain
from .osc_kernels import osc_accelerations, osc_stage
from .stage_rows import blocks, by_groups, row_failures

__all__ = ["OperationalSpace"]


class _OperationalLaw(TaskPDLaw):
    """(O1)–(O3) for B controllers at once; a square Ĵ's rows also by compiled stages."""

    def __init__(self, controllers):
        super().__init__(controllers)
        #: per row (K_p, K_v, rcond_min) (B, 2m + 1): the kernels' gains
        self._gains = np.array([[*c.K_p, *c.K_v, c.estimate.rcond_min] for c in controllers])

    def __call__(self, t, Q, V, X, Xdot, Z):
        if self._null is not None:
            return self._weighted(t, Q, V, X, Xdot)
        rows = self._rows
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot = Q[None], V[None], X[None], Xdot[None]
        B, n = V.shape
        m = X.shape[1]
        x_d, xdot_d, xddot_d = rows.reference_rows(t)
        sizes = (n, m * n, 2)
        out = by_groups(osc_accelerations, rows.groups, sizes,
                        (np.ascontiguousarray(Q), np.ascontiguousarray(V), X, Xdot, x_d, xdot_d,
                         xddot_d), self._gains)
        A, J, info = blocks(out, B, sizes)  # (O2), Ĵ⁻¹ (ẍ* − J̇̂ q̇)
        failures = {}
        if info[:, 0].any():
            failures = row_failures(rows.robots, rows.rcond_min, "Ĵ", Q, J.reshape(B, m, n),
                                    info)
        if one:
            return rows.each("_rnea", Q[0], V[0], A[0]), rows.no_state(), failures
        return rows.each("_rnea", Q, V, A), rows.no_state(), failures  # (O1), (O3): Ĥq̈* + Ĉq̇ + ĝ

    def _weighted(self, t, Q, V, X, Xdot):
        """(U, ż, failures) by Khatib's J̄ (N5)–(N6): a redundant arm or a damped inverse."""
        rows, null = self._rows, self._null
        x_d, xdot_d, xddot_d = rows.reference(t)
        a_task = xddot_d - self._K_v * (Xdot - xdot_d) - self._K_p * (X - x_d)  # (O2)
        J_hat, J_hat_dot, failed = rows.kinematics(Q, V)
        b = a_task - np.matvec(J_hat_dot, V)
        # J̄ = Ĥ⁻¹Ĵᵀ(ĴĤ⁻¹Ĵᵀ + λ²I)⁻¹
        factors = null.inverse(J_hat, Q, rows.rcond_min, "Ĵ", failed, rows.each("inertia", Q))
        if null.redundant:
            A = factors.reference(b, null.acceleration(Q, V))  # (N5): J̄ b + N q̈₀, one pass
        else:
            A = factors.solve(b)
        U = rows.each("_rnea", Q, V, A)  # (O1), (O3): Ĥ a + Ĉ q̇ + ĝ; (N6)
        return U, rows.no_state(), factors.failures

    def stages(self, plants):
        """The compiled RK4 stages of these rows, or None (the Python loop then).

        None for a redundant arm or a damped inverse (J̄ is NumPy's), and where
        :meth:`.EstimateRows.stages` gives None (nq ≠ nv, tasks of more than
        one kind and chain structure).  Per stage
        :func:`~.osc_kernels.osc_stage`, then Pinocchio's RNEA of each row's
        estimate at its q̈* gives u.
        """
        if self._null is not None:
            return None
        rows, n = self._rows, self._rows.robots[0].n
        A = np.empty((len(self._gains), n))  # the stage's q̈*

        def rnea(Q, V):
            return rows.each("_rnea", Q, V, A)  # (O1), (O3)

        return rows.stages(plants, self._gains, osc_stage, rnea, False, 2 * n, bound=(A,))


class OperationalSpace(TaskPD):
    """Operational-space control on the estimated model (see the module docstring).

    Parameters
    ----------
    estimate : Robot
        The controller's model (Ĥ, ĥ, Ĵ, J̇̂).
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_p : float or array-like, shape (m,)
        Task stiffness (1/s²), > 0.
    K_v : float or array-like, shape (m,)
        Task damping (1/s), > 0.
    """

    Law = _OperationalLaw
    gain_space = (
        Gain("K_p", 10.0, 1e4, unit="1/s²"),
        Gain("K_v", 1.0, 300.0, unit="1/s"),
    )
    knows = "estimated kinematics and dynamics (Ĵ, J̇̂, Ĥ, Ĉ, ĝ); measures q, q̇, x, ẋ"

    name = "osc"
