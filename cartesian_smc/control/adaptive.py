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

import numpy as np

from ..model.dynamics import reference_regressors
from ..model.tasks import TaskRows
from ..numerics.batching import Latest, shared, stack
from .adaptive_kernels import adaptive_stage_torques, adaptive_torques
from .base import Controller
from .gain_space import Gain
from .gains import diagonal_gain
from .nullspace import NullSpaceRows, redundancy_for, reference_acceleration, reference_velocity
from .velocity_reference import SquareReference, SquareStages

__all__ = ["AdaptiveCartesian"]


class _AdaptiveLaw(SquareStages):
    """Eqs. (4), (7)–(10) for B controllers at once (rows may differ in gains and Θ̂(0));
    a square J's rows also by compiled stages."""

    _stage_torques = staticmethod(adaptive_stage_torques)  # (9)-(10) of a stage

    def __init__(self, controllers):
        models = [c.model for c in controllers]
        trajectory = shared([c.trajectory for c in controllers])
        self._reference = Latest(trajectory)
        self._alpha = stack(controllers, "alpha")
        self._rcond_min = stack(models, "rcond_min")
        self._models = models
        self._tasks = TaskRows([m.task for m in models])
        self._null = NullSpaceRows.of(controllers, models)
        #: (7), its derivative and (4) of a square J, compiled (α₁ its rate)
        self._square = SquareReference(models, trajectory, [c.alpha for c in controllers], "J")
        #: per row (−K_d1, −Γ) (B, n + p): the torque kernels' gains
        self._constants = np.array([[*-c.K_d, *c._minus_Gamma] for c in controllers])
        self._state_size = models[0].n_parameters  # Θ̂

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
        return method(t, Q, V, X, Xdot)  # the compiled (7), (4) of a square J, or (N3)-(N4)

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
                               self._constants)  # (9), (10)
        B, n = V.shape
        U, Zdot = out[: B * n].reshape(B, n), out[B * n :].reshape(B, -1)
        return (U[0], Zdot[0], failures) if one else (U, Zdot, failures)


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
