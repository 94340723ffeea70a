"""Joint-space PD on a reference resolved by inverse kinematics (what an industrial arm runs).

The Cartesian path is turned into a joint reference q_d(t) by resolved-rate
inverse kinematics on the *estimated* kinematics (the controller's state),

* q̇_d = Ĵ(q_d)⁻¹ (ẋ_d + k_ik (x_d − x̂(q_d)))        (closed-loop inverse kinematics,
                                                     Siciliano, Sciavicco et al., *Robotics*, § 3.7)

and tracked joint by joint with gravity compensation,

* u = K_p (q_d − q) + K_d (q̇_d − q̇) + ĝ(q).

With a wrong Ĵ the joint reference itself is wrong: the arm follows the
estimated robot's inverse kinematics, so the Cartesian error is set by the
kinematic error, not by the gains.  State z = q_d in joint coordinates (one
per joint: for a continuous joint its unwrapped angle, the configuration being
q_d = neutral ⊕ z by Pinocchio's ``integrate`` and q_d − q its ``difference``),
q_d(0) from inverse kinematics of x_d(0) on the estimate, started at the
measured q(0).  When the estimate cannot reach x_d(0) (a shorter estimated
arm, say) z(0) is NaN and the law's first evaluation fails that run with the
inverse kinematics' own error (a :class:`~cartesian_smc.errors.WorkspaceError`):
the run is a failed row with its reason, the other runs of its batch go on.
The PD, and a square Ĵ's resolved rate, are compiled (:mod:`.joint_pd_kernels`)
for the controller's ``torque``, the Python loop and the RK4 stages alike.
"""

from __future__ import annotations

import numpy as np

from ..errors import WorkspaceError
from ..numerics.batching import stack
from ..numerics.kernels.stages import UNREACHED
from .base import Controller, EstimateRows
from .gain_space import Gain
from .gains import diagonal_gain, positive_scalar
from .joint_pd_kernels import joint_pd_torques, joint_stage, joint_torques
from .nullspace import NullSpaceRows, redundancy_for, reference_velocity
from .stage_rows import blocks, by_groups, row_failures

__all__ = ["JointPD"]


class _JointLaw:
    """The closed-loop inverse kinematics and the joint PD for B controllers at once."""

    def __init__(self, controllers):
        self._controllers = controllers
        self._rows = EstimateRows(controllers)
        self._null = NullSpaceRows.of(controllers, self._rows.robots)
        k_ik = stack(controllers, "k_ik")
        self._k_ik = k_ik if len(controllers) == 1 else k_ik[:, None]
        first = controllers[0].estimate
        self._on_group = first.nq != first.n  # continuous joints
        #: per row (K_p, K_d, k_ik, rcond_min) (B, 2n + 2): the kernels' gains
        self._gains = np.array([[*c.K_p, *c.K_d, c.k_ik, c.estimate.rcond_min]
                                for c in controllers])

    def _unreached(self, Q, Z):
        """{row: the IK's error} for rows whose q_d(0) was not found (z NaN), else {}."""
        rows = np.flatnonzero(np.isnan(np.atleast_2d(Z)[:, 0]))
        failures = {}
        for b in rows.tolist():
            controller = self._controllers[b]
            try:
                controller.initial_state(np.atleast_2d(Q)[b], None, None, None, strict=True)
            except WorkspaceError as exc:
                failures[b] = exc
        return failures

    def __call__(self, t, Q, V, X, Xdot, Z):
        if self._null is not None or self._on_group:
            return self._resolved(t, Q, V, Z)
        rows = self._rows
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, Z = Q[None], V[None], Z[None]
        B, n = V.shape
        x_d, xdot_d, _ = rows.reference_rows(t)
        sizes = (n, n, 2)
        out = by_groups(joint_torques, rows.groups, sizes,
                        (np.ascontiguousarray(Q), np.ascontiguousarray(V),
                         np.ascontiguousarray(Z), x_d, xdot_d), self._gains)
        part, qdot_d, info = blocks(out, B, sizes)  # K_p (q_d − q) + K_d (q̇_d − q̇), q̇_d
        failures = self._failures(Q, Z, info) if info[:, 0].any() else {}
        U = part + rows.each("_gravity", Q[0] if one else Q)  # + ĝ(q)
        return (U[0], qdot_d[0], failures) if one else (U, qdot_d, failures)

    def _failures(self, Q, Q_d, info):
        """``{row: exception}`` of the refused rows: unreached q_d(0), or Ĵ at q_d refused."""
        unreached = info[:, 0] == UNREACHED
        failures = self._unreached(Q, Q_d) if unreached.any() else {}
        info = np.where(unreached[:, None], 0.0, info)
        rows = self._rows
        return {**failures, **row_failures(rows.robots, rows.rcond_min, "Ĵ", Q_d, None, info)}

    def _resolved(self, t, Q, V, Z):
        """(U, q̇_d, failures) with q̇_d NumPy's: (N3) at q_d, a damped inverse, q on a group."""
        rows = self._rows
        Q_d = rows.each("configuration", Z) if self._on_group else Z  # q_d = neutral ⊕ z
        x_d, xdot_d, _ = rows.reference(t)
        x_hat, J_hat, failed = rows.measure(Q_d)  # the estimate at q_d
        if np.isnan(Z).any():
            failed = {**self._unreached(Q, Z), **failed}
        X_r = xdot_d + self._k_ik * (x_d - x_hat)
        qdot_d, factors = reference_velocity(  # resolved rate, CLIK
            self._null, J_hat, Q_d, rows.rcond_min, "Ĵ", failed, X_r
        )
        error = rows.each("difference", Q, Q_d) if self._on_group else Z - Q
        one = Q.ndim == 1
        E, Qdot_d, V = (np.ascontiguousarray(np.atleast_2d(a)) for a in (error, qdot_d, V))
        U = joint_pd_torques(E, Qdot_d, V, self._gains) + np.atleast_2d(rows.each("_gravity", Q))
        return (U[0] if one else U), qdot_d, factors.failures  # ż = q̇_d (abelian groups)

    def stages(self, plants):
        """The compiled RK4 stages of these rows, or None (the Python loop then).

        None for a redundant arm or a damped inverse ((N3) is NumPy's), and
        where :meth:`.EstimateRows.stages` gives None (nq ≠ nv, tasks of more
        than one kind and chain structure).  Per stage
        :func:`~.joint_pd_kernels.joint_stage`, Pinocchio's ĝ per row, then ĝ
        added to u.
        """
        if self._null is not None:
            return None
        rows, n = self._rows, self._rows.robots[0].n
        Q_d = np.empty((len(self._controllers), n))  # the stage's q_d, for the errors

        def gravity(Q, V):
            return rows.each("_gravity", Q)  # ĝ(q)

        def failures(Q, info):
            """``{row: exception}`` of the rows the last stage refused."""
            return self._failures(Q, Q_d, info)

        return rows.stages(plants, self._gains, joint_stage, gravity, True, 3 * n, failures,
                           (Q_d,))


class JointPD(Controller):
    """Joint PD with gravity compensation on an IK-resolved reference (module docstring).

    Parameters
    ----------
    estimate : Robot
        The controller's model (x̂, Ĵ, ĝ).
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_p : float or array-like, shape (n,)
        Joint stiffness (N·m/rad), > 0.
    K_d : float or array-like, shape (n,)
        Joint damping (N·m·s/rad), > 0.
    k_ik : float
        Gain (1/s) of the closed-loop inverse kinematics, > 0.
    redundancy : Redundancy or dict, optional
        Generalised inverse, null-space posture and damped least squares
        (:mod:`.nullspace`); default: for a redundant robot (m < n) its
        posture at the default gains ((N3) of :mod:`.nullspace` at q_d: the
        resolved rate's null space), for a square one none (the exact inverse).
    """

    Law = _JointLaw
    gain_space = (
        Gain("K_p", 10.0, 1e4, scale="joint", unit="1/s²"),
        Gain("K_d", 1.0, 300.0, scale="joint", unit="1/s"),
        Gain("k_ik", 1.0, 1000.0, unit="1/s"),
    )
    knows = "estimated kinematics (x̂, Ĵ for its IK) and gravity (ĝ); measures q, q̇ only"

    name = "joint_pd"

    def __init__(self, estimate, trajectory, K_p, K_d, k_ik, redundancy=None):
        self.estimate, self.trajectory = estimate, trajectory
        self.redundancy = redundancy_for(estimate, redundancy)
        self.K_p = diagonal_gain("K_p", K_p, estimate.n)
        self.K_d = diagonal_gain("K_d", K_d, estimate.n)
        self.k_ik = positive_scalar("k_ik", k_ik)
        self.n_state = estimate.n
        self.state_labels = [f"q_d[{i}]" for i in range(estimate.n)]
        self._law = self.batch([self])

    def initial_state(self, q, v, x, xdot, strict: bool = False) -> np.ndarray:
        """q_d(0): inverse kinematics of x_d(0) on the estimated robot, from q(0) (shape (n,)).

        NaN where the estimate cannot reach x_d(0) (module docstring); ``strict``
        raises the inverse kinematics' :class:`~cartesian_smc.errors.WorkspaceError` instead.
        """
        from ..trajectory.workspace import solve_ik

        try:
            q_d = solve_ik(self.estimate, self.trajectory(0.0)[0], q)
        except WorkspaceError:
            if strict:
                raise
            return np.full(self.estimate.n, np.nan)
        return q_d if self.estimate.nq == self.estimate.n else self.estimate.angles(q_d)
