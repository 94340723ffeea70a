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
Nᵀ = I − Ĵᵀ J̄ᵀ on the posture torque).
"""

from __future__ import annotations

import numpy as np

from ..numerics.linalg import RowFactors
from .base import TaskPD, TaskPDLaw
from .gain_space import Gain

__all__ = ["OperationalSpace"]


class _OperationalLaw(TaskPDLaw):
    """(O1)–(O3) for B controllers at once."""

    def __call__(self, t, Q, V, X, Xdot, Z):
        rows, null = self._rows, self._null
        x_d, xdot_d, xddot_d = rows.reference(t)
        a_task = xddot_d - self._K_v * (Xdot - xdot_d) - self._K_p * (X - x_d)  # (O2)
        J_hat, J_hat_dot, failed = rows.kinematics(Q, V)
        b = a_task - np.matvec(J_hat_dot, V)
        if null is None:
            factors = RowFactors(J_hat, Q, rows.rcond_min, "Ĵ", failed)
        else:  # J̄ = Ĥ⁻¹Ĵᵀ(ĴĤ⁻¹Ĵᵀ + λ²I)⁻¹
            factors = null.inverse(J_hat, Q, rows.rcond_min, "Ĵ", failed, rows.each("inertia", Q))
        if null is not None and null.redundant:
            A = factors.reference(b, null.acceleration(Q, V))  # (N5): J̄ b + N q̈₀, one pass
        else:
            A = factors.solve(b)
        U = rows.each("_rnea", Q, V, A)  # (O1), (O3): Ĥ a + Ĉ q̇ + ĝ; (N6)
        return U, rows.no_state(), factors.failures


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
