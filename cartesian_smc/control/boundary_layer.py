"""First-order Cartesian sliding mode with a boundary layer (Slotine and Li 1991).

J.-J. E. Slotine and W. Li, *Applied Nonlinear Control*, Prentice Hall 1991:
sliding control with boundary layers (ch. 7) applied to a manipulator through
the reference velocity q̇_r of its adaptive manipulator controllers (ch. 9),
here with a Cartesian reference; numbered here (B1)–(B4):

* q̇_r = Ĵ⁻¹(ẋ_d − λ Δx),  q̈_r = Ĵ⁻¹(ẍ_d − λ Δẋ − J̇̂ q̇_r)   (B1)
* s = q̇ − q̇_r                                         (B2) the sliding variable (rad/s)
* u = Ĥ q̈_r + Ĉ q̇_r + ĝ − K_D s − k sat(s / Φ)         (B3)
* k_i = η + β |(Ĥ q̈_r + Ĉ q̇_r + ĝ)_i|                 (B4) the robust gain

β is the stated bound of the model's relative error: |Ỹ_r Θ| ≤ β |Ŷ_r Θ̂| per
joint (β = 1: the model term may be wrong by 100%); η > 0 (N·m) the margin.
Inside the boundary layer |s| < Φ the switching is replaced by its linear
interpolation, trading a tracking band for a continuous torque.  It knows
the estimated robot only (Ĥ, Ĉ, ĝ, Ĵ, J̇̂).  No state.  A redundant arm (m < n)
takes (N3)–(N4) of :mod:`.nullspace` for (B1).  A square one's (B1)–(B2) are
compiled (:class:`~.velocity_reference.SquareReference`, Case 1's reference
with λ for α₁), (B3)–(B4) too (:mod:`.boundary_layer_kernels`), for the
controller's ``torque``, the Python loop and the compiled RK4 stages alike.
"""

from __future__ import annotations

import numpy as np

from ..model.dynamics import reference_regressors
from ..numerics.batching import shared, stack
from .base import Controller, EstimateRows
from .boundary_layer_kernels import boundary_stage_torques, boundary_torques
from .gain_space import Gain
from .gains import diagonal_gain, positive_scalar
from .nullspace import NullSpaceRows, redundancy_for, reference_acceleration, reference_velocity
from .velocity_reference import SquareReference, SquareStages

__all__ = ["BoundaryLayerSMC"]


class _BoundaryLayerLaw(SquareStages):
    """(B1)–(B4) for B controllers at once; a square Ĵ's rows also by compiled stages."""

    _stage_torques = staticmethod(boundary_stage_torques)  # (B3)-(B4) of a stage

    def __init__(self, controllers):
        self._rows = rows = EstimateRows(controllers)
        self._null = NullSpaceRows.of(controllers, rows.robots)
        self._lam = stack(controllers, "lam")
        #: (B1)-(B2) of a square Ĵ, compiled
        self._square = SquareReference(rows.robots, shared([c.trajectory for c in controllers]),
                                       [c.lam for c in controllers], "Ĵ")
        #: per row (K_D, Θ̂, β, η, Φ) (B, n + p + 3): the torque kernels' constants
        self._constants = np.array([[*c.K_D, *c._theta, c.beta, c.eta, c.phi]
                                    for c in controllers])

    def _redundant(self, t, Q, V, X, Xdot):
        """(q̇_r, q̈_r, s, failures) by (N3)–(N4), or the damped inverse (:mod:`.nullspace`)."""
        rows = self._rows
        x_d, xdot_d, xddot_d = rows.reference(t)
        J_hat, J_hat_dot, failed = rows.kinematics(Q, V)
        X_r = xdot_d - self._lam * (X - x_d)
        v_r, factors = reference_velocity(self._null, J_hat, Q, rows.rcond_min, "Ĵ", failed, X_r)
        b = xddot_d - self._lam * (Xdot - xdot_d) - np.matvec(J_hat_dot, v_r)
        a_r = reference_acceleration(self._null, factors, b, V)  # (B1)
        return v_r, a_r, V - v_r, factors.failures  # (B2)

    def __call__(self, t, Q, V, X, Xdot, Z):
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot = Q[None], V[None], X[None], Xdot[None]
        method = self._square if self._null is None else self._redundant
        v_r, a_r, s, failures = method(t, Q, V, X, Xdot)  # (B1), (B2)
        Y_r = reference_regressors(self._rows.robots, Q, V, v_r, a_r)
        U = boundary_torques(Y_r, np.ascontiguousarray(s), self._constants)  # (B3), (B4)
        return (U[0] if one else U), self._rows.no_state(), failures


class BoundaryLayerSMC(Controller):
    """Cartesian sliding mode with a boundary layer (see the module docstring).

    Parameters
    ----------
    estimate : Robot
        The controller's model.
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    lam : float or array-like, shape (m,)
        λ (1/s), > 0: the sliding surface's bandwidth.
    K_D : float or array-like, shape (n,)
        Linear damping on s (N·m·s/rad), ≥ 0.
    beta : float
        Relative bound β of the model error, > 0.
    eta : float
        Margin η (N·m), > 0.
    phi : float
        Boundary-layer width Φ (rad/s), > 0.
    redundancy : Redundancy or dict, optional
        Generalised inverse, null-space posture and damped least squares
        (:mod:`.nullspace`); default: for a redundant robot (m < n) its
        posture at the default gains, for a square one none (the exact inverse).
    """

    Law = _BoundaryLayerLaw
    gain_space = (
        Gain("lam", 1.0, 100.0, unit="1/s"),
        Gain("K_D", 0.1, 300.0, scale="joint", unit="1/s"),
        Gain("beta", 0.01, 3.0),
        Gain("eta", 0.01, 10.0, unit="N·m"),
        Gain("phi", 1e-3, 1.0, unit="rad/s"),
    )
    knows = "estimated kinematics and dynamics (Ĵ, J̇̂, Ĥ, Ĉ, ĝ); measures q, q̇, x, ẋ"

    name = "smc_bl"

    def __init__(self, estimate, trajectory, lam, K_D, beta, eta, phi, redundancy=None):
        self.estimate, self.trajectory = estimate, trajectory
        self.redundancy = redundancy_for(estimate, redundancy)
        self.lam = diagonal_gain("lam", lam, estimate.m)
        self.K_D = diagonal_gain("K_D", K_D, estimate.n, allow_zero=True)
        self.beta = positive_scalar("beta", beta)
        self.eta = positive_scalar("eta", eta)
        self.phi = positive_scalar("phi", phi)
        self._theta = estimate.theta  # Θ̂, fixed: this controller does not adapt
        self._law = self.batch([self])
