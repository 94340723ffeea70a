"""Adaptive Jacobian tracking (Cheah, Liu and Slotine 2006): kinematics and dynamics adapted online.

C. C. Cheah, C. Liu and J.-J. E. Slotine, "Adaptive Jacobian tracking control
of robots with uncertainties in kinematic, dynamic and actuator models",
IEEE Trans. Automatic Control 51(6), 2006 — the closest competitor
of the paper's Case 2: both face an uncertain Jacobian, this one by adapting
it.  In our notation (square Jacobian, no actuator model), numbered here
(A1)–(A5), with Δx = x − x_d, Δẋ = ẋ − ẋ_d (x, ẋ measured) and the task
velocity *estimated* from the adapted kinematics:

* ẋ̂ = Ĵ(q, θ̂_k) q̇ = Y_k(q, q̇) θ̂_k,   Δẋ̂ = ẋ̂ − ẋ_d          (A1) kinematic regressor Y_k
* ẋ_r = ẋ_d − α Δx,  ẍ_r = ẍ_d − α Δẋ                         (A2)
* q̇_r = Ĵ⁻¹ ẋ_r,  q̈_r = Ĵ⁻¹ (ẍ_r − (d/dt Ĵ) q̇_r),  s = q̇ − q̇_r   (A3)
* u = −Ĵᵀ (K_v Δẋ̂ + K_p Δx) − K s + Y_d(q, q̇, q̇_r, q̈_r) θ̂_d   (A4)
* θ̂̇_d = −L_d Y_dᵀ s,   θ̂̇_k = L_k Y_kᵀ (K_p + α K_v) Δx        (A5)

q̈_r is the exact time derivative of q̇_r (d/dt Ĵ = Σ_j (θ̂̇_j J_j + θ̂_j J̇_j)
includes the adaptation), so that s is what the derivation below needs.

**Derivation of (A5) from the Lyapunov function.**  Let the true robot be
H(q) q̈ + C(q, q̇) q̇ + g(q) = u with C = ½Ḣ + S (S skew), its kinematics
ẋ = Y_k θ_k and its dynamics H q̈_r + C q̇_r + g = Y_d θ_d for constant
θ_k, θ_d (the *ideal* case: both regressors can represent the true robot).
Write Δθ_d = θ_d − θ̂_d, Δθ_k = θ_k − θ̂_k (so Δθ̇ = −θ̂̇).  Then

* H ṡ + C s = u − Y_d θ_d, and with (A4): H ṡ + (C + K) s = −Ĵᵀ(K_v Δẋ̂ + K_p Δx) − Y_d Δθ_d;
* Ĵ s = ẋ̂ − ẋ_r = Δẋ̂ + α Δx, and Δẋ̂ = Δẋ − Y_k Δθ_k.

Take V = ½ sᵀH s + ½ Δθ_dᵀ L_d⁻¹ Δθ_d + ½ Δθ_kᵀ L_k⁻¹ Δθ_k + ½ Δxᵀ(K_p + αK_v)Δx
(diagonal gains).  By the skew symmetry of Ḣ − 2C,

    V̇ = −sᵀK s − (Ĵ s)ᵀ(K_v Δẋ̂ + K_p Δx) − sᵀY_d Δθ_d − Δθ_dᵀL_d⁻¹θ̂̇_d
        − Δθ_kᵀL_k⁻¹θ̂̇_k + Δxᵀ(K_p + αK_v)Δẋ,

    (Ĵ s)ᵀ(K_v Δẋ̂ + K_p Δx) = Δẋ̂ᵀK_vΔẋ̂ + αΔxᵀK_pΔx + Δxᵀ(K_p + αK_v)(Δẋ − Y_k Δθ_k).

The Δxᵀ(K_p + αK_v)Δẋ terms cancel; θ̂̇_d = −L_d Y_dᵀ s cancels the Δθ_d
terms and θ̂̇_k = L_k Y_kᵀ(K_p + αK_v)Δx the Δθ_k terms, leaving

    V̇ = −sᵀK s − Δẋ̂ᵀK_v Δẋ̂ − α ΔxᵀK_p Δx ≤ 0,

so V does not increase along the ideal closed loop (``tests/test_adaptive_jacobian.py``
checks it on a simulated run).  The kinematic update is driven by the position
error alone, weighted by K_p + αK_v (an update on K_v(Δẋ̂ + αΔx), as this
module had before, leaves the cross term K_v Δẋ̂ᵀ Y_k Δθ_k uncancelled).

Kinematic parameters (our choice of the linear parametrisation the method
needs): one length scale per joint placement (and the task offset) of the
*estimated* robot.  The task point is p(q) = Σ_j R_{parent(j)}(q) t_j, linear
in the translations t_j, so with t_j = θ_j t̂_j (t̂_j the estimate's) ẋ is
linear in θ: column j of Y_k is A (ω_{parent(j)} × R_{parent(j)} t̂_j), A the
task axes, and Ĵ = Σ_j θ_j J_j with J_j = −A [R_{parent(j)} t̂_j]× J_ω,parent(j).
θ̂_k(0) = 1 (the estimate as it is); the true arm has θ_j = 1/(1 + e).
Placements of joints attached to the base are constant offsets of x that
ẋ does not see; they are not adapted.  Y_d is the estimated robot's
nominal-reference regressor (its kinematics fixed at θ̂_k(0)): when the
estimated lengths are wrong it may not represent the true dynamics exactly,
and the residual acts as a disturbance outside the derivation above.

It knows the estimated robot (kinematic structure, Θ̂ as θ̂_d(0)) and measures
q, q̇, x and ẋ (ẋ only in ẍ_r; the feedback uses the estimate ẋ̂).  Position
tasks on arms of revolute joints only: the sum holds when every joint rotates
(a prismatic joint adds its displacement, which no length scale carries).
State z = (θ̂_d, θ̂_k).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..model.dynamics import reference_regressors
from ..model.tasks import along_axes, skew
from ..numerics.batching import Latest, shared, stack
from .base import Controller
from .gain_space import Gain
from .gains import diagonal_gain
from .nullspace import NullSpaceRows, redundancy_for, reference_acceleration, reference_velocity

__all__ = ["AdaptiveJacobian", "LinkScales", "LinkRows"]


class LinkScales:
    """The link-length-scale parametrisation of a robot's task kinematics (module docstring).

    Parameters
    ----------
    robot : Robot
        The (estimated) robot; its joint placements and task offset are t̂_j.
    """

    def __init__(self, robot):
        if robot.task.kind != "position":
            raise ValueError("the adaptive Jacobian controller is implemented for position tasks")
        model = robot.model
        sliding = [
            f"{model.names[j]} ({model.joints[j].shortname()})"
            for j in range(1, model.njoints)
            if not model.joints[j].shortname().startswith("JointModelR")  # revolute, any axis
        ]
        if sliding:
            raise ValueError(
                "the adaptive Jacobian controller's link-scale kinematics needs revolute joints; "
                f"{robot.name!r} has {', '.join(sliding)}"
            )
        self.robot = robot
        terms = [
            (int(model.parents[j]), model.jointPlacements[j].translation.copy(), model.names[j])
            for j in range(1, model.njoints)
            if model.parents[j] != 0 and np.any(model.jointPlacements[j].translation != 0)
        ]
        frame = model.frames[robot.frame_id]
        if np.any(frame.placement.translation != 0):
            terms.append((int(frame.parentJoint), frame.placement.translation.copy(), "task"))
        self.parents = [t[0] for t in terms]
        self.translations = [t[1] for t in terms]
        #: per parameter, the velocity columns of the joints supporting its parent, (p, n):
        #: its parent's J_ω and J̇_ω are those of the whole chain's there, zero elsewhere
        self.columns = np.zeros((len(terms), robot.n), dtype=bool)
        for j, parent in enumerate(self.parents):
            for joint in model.supports[parent][1:]:  # the universe's first
                self.columns[j, model.joints[joint].idx_v] = True
        self._translations = np.array(self.translations).reshape(-1, 3)
        self.labels = [f"scale[{t[2]}]" for t in terms]
        self.p = len(terms)

    def terms(self, q, v):
        """Per parameter j: (A ċ_j, J_j, J̇_j) with c_j = R_parent t̂_j, after one kinematics pass.

        Returns
        -------
        Y_k : ndarray, shape (m, p)
            Kinematic regressor: ẋ = Y_k θ.
        J_terms, J_dot_terms : ndarray, shape (p, m, n)
            J = Σ θ_j J_terms[j];  d/dt J at fixed θ = Σ θ_j J_dot_terms[j].
        """
        return tuple(a[0] for a in LinkRows([self]).terms(q[None], v[None]))


class LinkRows:
    """The :class:`LinkScales` of every row of a batch (one row each).

    Parameters
    ----------
    scales : list of LinkScales
        One per row, with the same p, on robots of the same nv and task axes.
    """

    def __init__(self, scales):
        self._calls = [(s.robot.model, s.robot.threads, s.parents) for s in scales]
        self._translations = np.array([s._translations for s in scales])  # t̂_j, (B, p, 3)
        self._columns = np.array([s.columns for s in scales])[:, :, None, None]  # (B, p, 1, 1, n)
        self._task = scales[0].robot.task
        self._p, self._n = scales[0].p, scales[0].robot.n

    def terms(self, Q, V):
        """:meth:`LinkScales.terms` of every row, from one kinematics pass of each.

        Parameters
        ----------
        Q, V : ndarray, shape (B, n)
            q (rad), q̇ (rad/s) per row.

        Returns
        -------
        Y_k : ndarray, shape (B, m, p)
        J_terms, J_dot_terms : ndarray, shape (B, p, m, n)
        """
        B, p, n = len(Q), self._p, self._n
        R = np.empty((B, p, 3, 3))  # per parent: R
        chain = np.empty((B, 1, 2, 3, n))  # the chain's J_ω and its time variation
        for b, (model, threads, parents) in enumerate(self._calls):
            data = threads.data  # this thread's
            pin.computeJointJacobiansTimeVariation(model, data, Q[b], V[b])
            oMi, Rb = data.oMi, R[b]
            for j, k in enumerate(parents):
                Rb[j] = oMi[k].rotation
            chain[b, 0, 0], chain[b, 0, 1] = data.J[3:], data.dJ[3:]
        # each parent's LOCAL_WORLD_ALIGNED J_ω, J̇_ω (Pinocchio's getJointJacobian's values)
        W = np.where(self._columns, chain, 0.0)
        Jw, dJw = W[:, :, 0], W[:, :, 1]
        c = np.matvec(R, self._translations)  # c_j = R_parent t̂_j, shape (B, p, 3)
        S = skew(c)
        c_dot = -np.matvec(S, np.matvec(Jw, V[:, None]))  # ċ_j = ω_parent × c_j
        J_terms = -S @ Jw  # ∂ẋ/∂q̇ of parameter j: −[c_j]× J_ω
        dJ_terms = -skew(c_dot) @ Jw - S @ dJw
        task = self._task
        return (
            along_axes(task, np.swapaxes(c_dot, 1, 2)),
            along_axes(task, J_terms),
            along_axes(task, dJ_terms),
        )


class _AdaptiveJacobianLaw:
    """(A1)–(A5) for B controllers at once (rows may differ in every gain and estimate)."""

    def __init__(self, controllers):
        self._estimates = [c.estimate for c in controllers]
        self._links = LinkRows([c.scales for c in controllers])
        self._reference = Latest(shared([c.trajectory for c in controllers]))
        self._p = controllers[0]._p
        self._alpha, self._K = stack(controllers, "alpha"), stack(controllers, "K")
        self._K_p, self._K_v = stack(controllers, "K_p"), stack(controllers, "K_v")
        self._L_d, self._L_k = stack(controllers, "L_d"), stack(controllers, "L_k")
        self._K_pv = self._K_p + self._alpha * self._K_v  # K_p + α K_v of (A5)
        self._minus_L_d = -self._L_d  # −L_d of (A5)
        self._rcond_min = stack(self._estimates, "rcond_min")
        self._null = NullSpaceRows.of(controllers, self._estimates)

    def _terms(self, Q, V):
        """(Y_k, J_terms, J̇_terms) of the rows; unbatched for a single run."""
        if Q.ndim == 1:
            return tuple(a[0] for a in self._links.terms(Q[None], V[None]))
        return self._links.terms(Q, V)

    def __call__(self, t, Q, V, X, Xdot, Z):
        p = self._p
        theta_d, theta_k = Z[..., :p], Z[..., p:]
        x_d, xdot_d, xddot_d = self._reference(t)
        Y_k, J_terms, dJ_terms = self._terms(Q, V)
        dx = X - x_d
        dxdot_hat = np.matvec(Y_k, theta_k) - xdot_d  # (A1)
        alpha, K_v, K_p = self._alpha, self._K_v, self._K_p
        theta_k_dot = self._L_k * np.vecmat(self._K_pv * dx, Y_k)  # (A5)
        J_terms, dJ_terms, shape = _flat(J_terms), _flat(dJ_terms), J_terms.shape[-2:]
        J_hat = _combine(theta_k, J_terms, shape)  # Ĵ = Σ θ̂_j J_j
        J_hat_dot = _combine(theta_k_dot, J_terms, shape) + _combine(theta_k, dJ_terms, shape)
        X_r = xdot_d - alpha * dx
        v_r, factors = reference_velocity(self._null, J_hat, Q, self._rcond_min, "Ĵ", {}, X_r)
        b = xddot_d - alpha * (Xdot - xdot_d) - np.matvec(J_hat_dot, v_r)
        a_r = reference_acceleration(self._null, factors, b, V)  # (A2), (A3)
        s = V - v_r  # (A3)
        Y_d = reference_regressors(self._estimates, Q, V, v_r, a_r)
        feedback = np.vecmat(K_v * dxdot_hat + K_p * dx, J_hat)  # Ĵᵀ(K_v Δẋ̂ + K_p Δx)
        U = np.matvec(Y_d, theta_d) - self._K * s - feedback  # (A4)
        Zdot = np.concatenate((self._minus_L_d * np.vecmat(s, Y_d), theta_k_dot), axis=-1)  # (A5)
        return U, Zdot, factors.failures


class AdaptiveJacobian(Controller):
    """Adaptive Jacobian tracking control (Cheah, Liu and Slotine 2006; module docstring).

    Parameters
    ----------
    estimate : Robot
        The controller's model: its kinematics are the starting point θ̂_k(0) = 1,
        its dynamic parameters Θ̂ the starting point θ̂_d(0).
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    alpha : float or array-like, shape (m,)
        α (1/s), > 0.
    K : float or array-like, shape (n,)
        Damping on s (N·m·s/rad), > 0.
    K_p, K_v : float or array-like, shape (m,)
        Task stiffness (N/m) and damping (N·s/m), > 0.
    L_d : float
        Dynamic adaptation gain, > 0.
    L_k : float
        Kinematic adaptation gain (1/(N·m·s) per unit scale: θ̂̇_k in 1/s), > 0.
    redundancy : Redundancy or dict, optional
        Generalised inverse, null-space posture and damped least squares
        (:mod:`.nullspace`); default: for a redundant robot (m < n) its
        posture at the default gains, for a square one none (the exact inverse).
    """

    Law = _AdaptiveJacobianLaw
    gain_space = (
        Gain("alpha", 1.0, 100.0, unit="1/s"),
        Gain("K", 1.0, 300.0, scale="joint", unit="1/s"),
        Gain("K_p", 10.0, 1e4, scale="task", unit="1/s²"),
        Gain("K_v", 1.0, 300.0, scale="task", unit="1/s"),
        Gain("L_d", 1e-4, 1.0),
        Gain("L_k", 1e-6, 1e-2, unit="1/(N·m·s)"),
    )
    knows = ("estimated kinematic structure (link scales adapted) and dynamics (Θ̂ adapted); "
             "measures q, q̇, x, ẋ")

    name = "adaptive_jacobian"

    def __init__(self, estimate, trajectory, alpha, K, K_p, K_v, L_d, L_k, redundancy=None):
        self.estimate, self.trajectory = estimate, trajectory
        self.redundancy = redundancy_for(estimate, redundancy)
        self.scales = LinkScales(estimate)
        m, n = estimate.m, estimate.n
        self.alpha = diagonal_gain("alpha", alpha, m)
        self.K = diagonal_gain("K", K, n)
        self.K_p = diagonal_gain("K_p", K_p, m)
        self.K_v = diagonal_gain("K_v", K_v, m)
        self.L_d = diagonal_gain("L_d", L_d, estimate.n_parameters)
        self.L_k = diagonal_gain("L_k", L_k, self.scales.p)
        self._p = estimate.n_parameters
        self.n_state = self._p + self.scales.p
        self.state_labels = [f"theta_hat[{i}]" for i in range(self._p)] + self.scales.labels
        self._law = self.batch([self])

    def initial_state(self, q, v, x, xdot) -> np.ndarray:
        """z(0) = (Θ̂ of the estimate, θ̂_k = 1)."""
        return np.concatenate((self.estimate.theta, np.ones(self.scales.p)))


def _flat(terms):
    """terms (..., p, m, n) as (..., p, m·n), for :func:`_combine`."""
    shape = terms.shape
    return terms.reshape(*shape[:-2], shape[-2] * shape[-1])


def _combine(theta, flat, shape):
    """Σ_j θ_j terms[j] per row: theta (..., p), flat terms (..., p, m·n) -> (..., m, n)."""
    return np.vecmat(theta, flat).reshape(*flat.shape[:-2], *shape)
