"""Jacobian-transpose PD with gravity compensation (Takegaki and Arimoto 1981).

M. Takegaki and S. Arimoto, "A new feedback method for dynamic control of
manipulators", ASME J. Dyn. Syst. Meas. Control 103, 1981:

* u = −Ĵᵀ (K_p Δx + K_v Δẋ) + ĝ(q)

A regulator: it stabilises a set-point with the exact gravity model and
needs no inverse of J; on a moving x_d it lags (there is no feedforward).
It knows the estimated robot only (Ĵ, ĝ).  No state.  A redundant arm (m < n)
adds the posture torque N(−K_n e − D_n q̇) of :mod:`.nullspace` (W = I, no
inertia: K_n in N·m/rad and D_n in N·m·s/rad here; without it the null-space
motion is undamped).  The term −Ĵᵀ(K_p Δx + K_v Δẋ) is compiled
(:mod:`.transpose_pd_kernels`) for the controller's ``torque``, the Python
loop and the compiled RK4 stages alike; ĝ is Pinocchio's.
"""

from __future__ import annotations

import numpy as np

from .base import TaskPD, TaskPDLaw
from .gain_space import Gain
from .stage_rows import blocks, by_groups, row_failures
from .transpose_pd_kernels import transpose_stage, transpose_torques

__all__ = ["TransposePD"]


class _TransposeLaw(TaskPDLaw):
    """u = −Ĵᵀ(K_p Δx + K_v Δẋ) + ĝ for B controllers at once; also by compiled stages."""

    def __init__(self, controllers):
        super().__init__(controllers)
        #: per row (K_p, K_v) (B, 2m): the kernels' gains
        self._gains = np.array([[*c.K_p, *c.K_v] for c in controllers])

    def __call__(self, t, Q, V, X, Xdot, Z):
        rows, null = self._rows, self._null
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot = Q[None], V[None], X[None], Xdot[None]
        B, n = V.shape
        m = X.shape[1]
        x_d, xdot_d, _ = rows.reference_rows(t)
        sizes = (n, m * n, 2)
        out = by_groups(transpose_torques, rows.groups, sizes,
                        (np.ascontiguousarray(Q), X, Xdot, x_d, xdot_d), self._gains)
        part, J, info = blocks(out, B, sizes)  # −Ĵᵀ(K_p Δx + K_v Δẋ)
        J = J.reshape(B, m, n)
        failures = {}
        if info[:, 0].any():
            failures = row_failures(rows.robots, rows.rcond_min, "Ĵ", Q, J, info)
        U = part + rows.each("_gravity", Q[0] if one else Q)  # + ĝ
        if null is not None and null.redundant:
            solver = null.inverse(J, Q, rows.rcond_min, "Ĵ", failures)
            U = U + solver.project(null.acceleration(Q, V))
            failures = solver.failures
        return (U[0] if one else U), rows.no_state(), failures

    def stages(self, plants):
        """The compiled RK4 stages of these rows, or None (the Python loop then).

        None for a redundant arm (the posture torque is NumPy's) and where
        :meth:`.EstimateRows.stages` gives None (nq ≠ nv, tasks of more than
        one kind and chain structure).  Per stage
        :func:`~.transpose_pd_kernels.transpose_stage`, Pinocchio's ĝ per row,
        then ĝ added to u.
        """
        if self._null is not None and self._null.redundant:
            return None
        rows = self._rows

        def gravity(Q, V):
            return rows.each("_gravity", Q)  # ĝ(q)

        return rows.stages(plants, self._gains, transpose_stage, gravity, True,
                           2 * rows.robots[0].n)


class TransposePD(TaskPD):
    """Jacobian-transpose PD plus estimated gravity (see the module docstring).

    Parameters
    ----------
    estimate : Robot
        The controller's model (Ĵ and ĝ).
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_p : float or array-like, shape (m,)
        Task stiffness (N/m, N·m/rad on orientation rows), > 0.
    K_v : float or array-like, shape (m,)
        Task damping (N·s/m), > 0.
    """

    Law = _TransposeLaw
    gain_space = (
        Gain("K_p", 10.0, 1e4, scale="task", unit="1/s²"),
        Gain("K_v", 1.0, 300.0, scale="task", unit="1/s"),
    )
    knows = "estimated kinematics (Ĵ) and gravity (ĝ); measures q, x, ẋ"

    name = "jt_pd"
