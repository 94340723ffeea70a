"""A robot's dynamics, eq. (1), its parameters Θ and regressors, eq. (2).

:class:`RobotDynamics` holds the dynamic methods of
:class:`~cartesian_smc.model.robot.Robot` (a mixin: one concern of the robot,
on the robot's model and data): H(q) (CRBA), C(q, q̇) in the Christoffel
form (so that Ḣ − 2C is skew-symmetric), g(q), inverse dynamics (RNEA),
forward dynamics (ABA), the regressor Y(q, q̇, q̈) with YΘ = RNEA and the
nominal-reference regressor Y_r(q, q̇, q̇_r, q̈_r) of eq. (2);
:func:`reference_regressors` computes Y_r for a batch's rows.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .checking import checked
from .parameters import dynamic_parameters

__all__ = ["RobotDynamics", "reference_regressors"]

_WORLD = pin.Convention.WORLD


class RobotDynamics:
    """The dynamic methods of :class:`~cartesian_smc.model.robot.Robot`."""

    @property
    def theta(self) -> np.ndarray:
        """Dynamic parameters Θ, shape (p,) with p = 10 per moving body."""
        return dynamic_parameters(self.model)

    @property
    def n_parameters(self) -> int:
        """p, the length of Θ."""
        return 10 * (self.model.njoints - 1)

    @property
    def effort_limit(self) -> np.ndarray:
        """Joint torque limits from the URDF (N·m), shape (n,)."""
        return np.array(self.model.effortLimit, dtype=float)

    # ------------------------------------------------------------------ dynamics
    @checked("q")
    def inertia(self, q) -> np.ndarray:
        """Joint-space inertia matrix H(q), shape (n, n), in kg·m² (CRBA)."""
        return pin.crba(self.model, self.data, q)

    @checked("q", "v")
    def coriolis(self, q, v) -> np.ndarray:
        """Coriolis matrix C(q, q̇) = ½Ḣ + S of eq. (1), shape (n, n).

        The Christoffel-symbol form, for which Ḣ − 2C is skew-symmetric.
        """
        return pin.computeCoriolisMatrix(self.model, self.data, q, v)

    @checked("q")
    def gravity_torque(self, q) -> np.ndarray:
        """Gravity torque g(q) (N·m), shape (n,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q)

    @checked("q", "v", "a")
    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics u = H q̈ + C q̇ + g (N·m), by RNEA."""
        return pin.rnea(self.model, self.data, q, v, a)

    @checked("q", "v", "u")
    def aba(self, q, v, u) -> np.ndarray:
        """Forward dynamics q̈ = H⁻¹(u − C q̇ − g) (rad/s²), by ABA.

        In Pinocchio's WORLD convention, the one its ``abaInParallel`` runs, so that
        one run and a row of a batch (:mod:`cartesian_smc.sim.rollouts`) give the same
        numbers (Python's ``aba`` defaults to LOCAL; the two differ by rounding).
        """
        return self._aba(q, v, u)

    def _aba(self, q, v, u):
        """Unchecked forward dynamics (see :meth:`aba`)."""
        return pin.aba(self.model, self.data, q, v, u, _WORLD)

    def _rnea(self, q, v, a):
        """Unchecked inverse dynamics."""
        return pin.rnea(self.model, self.data, q, v, a)

    def _gravity(self, q):
        """Unchecked g(q)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q)

    # ---------------------------------------------------------------- regressors
    @checked("q", "v", "a")
    def regressor(self, q, v, a) -> np.ndarray:
        """Regressor Y(q, q̇, q̈) with Y Θ = RNEA(q, q̇, q̈), shape (n, p)."""
        return pin.computeJointTorqueRegressor(self.model, self.data, q, v, a)

    def _reference_regressor(self, q, v, v_r, a_r):
        """Unchecked Y_r (see :meth:`reference_regressor`)."""
        return reference_regressors([self], q, v, v_r, a_r)

    @checked("q", "v", "v_r", "a_r")
    def reference_regressor(self, q, v, v_r, a_r) -> np.ndarray:
        """Nominal-reference regressor Y_r of eq. (2), shape (n, p).

        Y_r Θ = H(q) q̈_r + C(q, q̇) q̇_r + g(q).

        With the Christoffel form, h(w) = C(q, w) w is a quadratic form whose
        polarization is C(q, q̇) q̇_r = ¼[h(q̇ + q̇_r) − h(q̇ − q̇_r)], and each
        term is a regressor evaluation: Y_r = Y(q, 0, q̈_r) +
        ¼[Y(q, q̇ + q̇_r, 0) − Y(q, q̇ − q̇_r, 0)] (the gravity columns cancel in
        the difference), evaluated as two regressors (:func:`reference_regressors`).
        """
        return self._reference_regressor(q, v, v_r, a_r)


#: c = 1/√8 of :func:`reference_regressors`: 2 c² = ¼.
_C = 1.0 / np.sqrt(8.0)


def reference_regressors(robots, Q, V, V_r, A_r):
    """Y_r of :meth:`Robot.reference_regressor` for each row: shape (B, n, p).

    Two regressor evaluations per row: Y(q, w, a) = Y_M(a) + Y_C(w) + Y_g with
    Y_C quadratic in w, so that, with c = 1/√8,

        2 Y(q, c (q̇ + q̇_r), q̈_r) − Y(q, ½ (q̇ − q̇_r), q̈_r)
            = Y_M(q̈_r) + Y_g + ¼ [Y_C(q̇ + q̇_r) − Y_C(q̇ − q̇_r)]

    which is the polarisation of :meth:`Robot.reference_regressor`.

    Parameters
    ----------
    robots : list of Robot
        One per row (the same n and p).
    Q, V, V_r, A_r : ndarray, shape (B, n), or (n,) for a single robot
        q, q̇, q̇_r, q̈_r per row.

    Returns
    -------
    ndarray, shape (B, n, p), or (n, p) for unbatched input
    """
    plus, minus = _C * (V + V_r), 0.5 * (V - V_r)
    regressor = pin.computeJointTorqueRegressor
    if Q.ndim == 1:
        model, data = robots[0].model, robots[0].data
        return 2.0 * regressor(model, data, Q, plus, A_r) - regressor(model, data, Q, minus, A_r)
    Y_plus, Y_minus = [], []
    for robot, q, a, v_plus, v_minus in zip(robots, Q, A_r, plus, minus, strict=True):
        model, data = robot.model, robot.threads.data
        Y_plus.append(regressor(model, data, q, v_plus, a))
        Y_minus.append(regressor(model, data, q, v_minus, a))
    return 2.0 * np.array(Y_plus) - np.array(Y_minus)

