"""Case 2: the model-free second-order sliding-mode controller of Theorem 2.

With Δx = x − x_d, Δẋ = ẋ − ẋ_d (x and ẋ measured):

* S_x = Δẋ + α₂ Δx                                   (13)
* S_d = S_x(t₀) e^{−κ (t − t₀)},  S_e = S_x − S_d     (13)
* σ̇ = sgn(S_e)                                       (13)
* Ẋ_r2 = ẋ_d − α₂ Δx + S_d − γ_p σ                    (13)
* Ŝ_r2 = q̇ − Ĵ⁻¹ Ẋ_r2                                (12), (14)
* u = −K_d2 Ŝ_r2                                     (17)

It is handed only the measurements, the trajectory and the *estimated*
robot, of which it uses Ĵ alone: it cannot reach the true robot's
parameters.  State z = (σ, S_x(t₀)), shape (2m,); the second half is
constant, kept in the state so that the controller stays immutable.
S_e(t₀) = 0 by construction.

A redundant arm (m < n) takes Ĵ^# Ẋ_r2 + N q̇₀ for Ĵ⁻¹ Ẋ_r2 ((N3) of
:mod:`.nullspace`, unweighted: the law knows no inertia); Theorem 2 does not
cover it.
"""

from __future__ import annotations

import numpy as np

from ..model.tasks import TaskRows
from ..numerics.batching import ExactRepr, key, shared, stack
from .base import Controller
from .gain_space import Gain
from .gains import check_schedule, damping_gain, diagonal_gain, positive_scalar
from .nullspace import NullSpaceRows, redundancy_for, reference_velocity
from .tbg import ConstantGain, TimeBaseGenerator

__all__ = ["ExactSign", "SmoothSign", "SlidingModeCartesian"]


class ExactSign(ExactRepr):
    """sgn(s), as in the paper (sgn(0) = 0)."""

    def __call__(self, s):
        return np.sign(s)

    def __repr__(self) -> str:
        return "ExactSign()"


class SmoothSign(ExactRepr):
    """tanh(s / w), a smooth sign with boundary-layer width w (same unit as s, m/s).

    Parameters
    ----------
    width : float
        Boundary-layer width w > 0.
    """

    def __init__(self, width: float):
        self.width = positive_scalar("sign width", width)

    def __call__(self, s):
        return np.tanh(s / self.width)

    def __repr__(self) -> str:
        return f"SmoothSign({self.width})"


class _SlidingLaw:
    """Eqs. (12), (13) and (17) for B controllers at once (rows may differ in every gain)."""

    def __init__(self, controllers):
        self._estimates = [c.estimate for c in controllers]
        self._reference = shared([c.trajectory for c in controllers])
        self._alpha = shared([c.alpha for c in controllers])
        self._minus_K_d, self._full_K_d = _damping_rows(controllers)
        self._gamma_p = stack(controllers, "gamma_p")
        kappa = stack(controllers, "kappa")
        self._kappa = kappa if len(controllers) == 1 else kappa[:, None]
        self._zero = np.zeros_like(self._gamma_p)  # Ṡ_x(t₀) = 0
        self._rcond_min = stack(self._estimates, "rcond_min")
        self._tasks = TaskRows([e.task for e in self._estimates])
        self._jacobian = self._estimates[0]._jacobian
        self._null = NullSpaceRows.of(controllers, self._estimates)
        signs = [c.sign for c in controllers]
        self._signs = None if len({key(s) for s in signs}) == 1 else signs
        self._sign = signs[0]

    def __call__(self, t, Q, V, X, Xdot, Z):
        m = X.shape[-1]
        x_d, xdot_d, _ = self._reference(t)
        S_e = surfaces(t, X, Xdot, Z, x_d, xdot_d, self._alpha(t), self._kappa)
        # (13): Ẋ_r2 = ẋ_d − α₂Δx + S_d − γ_p σ, which is ẋ − S_e − γ_p σ since
        # S_e = ẋ − ẋ_d + α₂Δx − S_d (two operations fewer on the hot path)
        X_r = Xdot - S_e - self._gamma_p * Z[..., :m]
        J_hat, failed = (self._jacobian(Q), {}) if Q.ndim == 1 else self._tasks.jacobian(Q)
        v_r, factors = reference_velocity(self._null, J_hat, Q, self._rcond_min, "Ĵ", failed, X_r)
        S_r = V - v_r  # (12), (14): Ŝ_r2 = q̇ − Ĵ⁻¹ Ẋ_r2
        if self._signs is None:
            sigma_dot = self._sign(S_e)  # (13): σ̇ = sgn(S_e)
        else:
            sigma_dot = np.array([s(S_e[b]) for b, s in enumerate(self._signs)])
        zdot = np.concatenate((sigma_dot, self._zero), axis=-1)
        U = np.matvec(self._minus_K_d, S_r) if self._full_K_d else self._minus_K_d * S_r
        return U, zdot, factors.failures  # (17)


def _damping_rows(controllers):
    """(−K_d of every row, stacked; whether any is a full matrix, then all are (B, n, n))."""
    gains = [c._minus_K_d for c in controllers]
    if all(g.ndim == 1 for g in gains):
        return stack(controllers, "_minus_K_d"), False
    full = [g if g.ndim == 2 else np.diag(g) for g in gains]
    return (full[0] if len(full) == 1 else np.array(full)), True


class SlidingModeCartesian(Controller):
    """Model-free Cartesian second-order sliding-mode controller (Case 2).

    Parameters
    ----------
    estimate : Robot
        The estimated robot; only its Jacobian Ĵ is used.
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_d : float or array-like, shape (n,) or (n, n)
        K_d2 (N·m·s/rad), positive definite: its diagonal (Table 2: 50, 20),
        or a full symmetric matrix (the default rule on other robots,
        :func:`~cartesian_smc.control.gain_rules.default_gains`).
    alpha : float, array-like of shape (m,), or callable
        α₂ (1/s): a constant diagonal gain, or a schedule ``alpha(t) -> (m,)``
        such as :class:`~cartesian_smc.control.TimeBaseGenerator`.
        Table 2: 30, 30.
    gamma_p : float or array-like, shape (m,)
        Diagonal of γ_p (m/s²), ≥ 0.  Table 2: 0.01, 0.01.
    kappa : float
        κ (1/s), > 0, the decay rate of S_d.  Table 2 (column "k_p"): 20.
    sign : callable, optional
        The sign function; default :class:`ExactSign`.
    redundancy : Redundancy or dict, optional
        Generalised inverse, null-space posture and damped least squares
        (:mod:`.nullspace`); default: for a redundant robot (m < n) its
        posture at the default gains, for a square one none (the exact inverse).
    """

    Law = _SlidingLaw
    gain_space = (
        Gain("K_d", 1.0, 300.0, scale="joint", unit="1/s"),
        Gain("alpha", 1.0, 100.0, unit="1/s"),
        Gain("gamma_p", 1e-3, 100.0, unit="m/s²"),
        Gain("kappa", 1.0, 100.0, unit="1/s"),
    )
    knows = "estimated kinematics (Ĵ only); no dynamics; measures q, q̇, x, ẋ"

    def __init__(
        self, estimate, trajectory, K_d, alpha, gamma_p, kappa, sign=None, redundancy=None
    ):
        self.estimate, self.trajectory = estimate, trajectory
        self.redundancy = redundancy_for(estimate, redundancy)
        m = estimate.m
        self.K_d = damping_gain("K_d", K_d, estimate.n)
        self.alpha = alpha if callable(alpha) else ConstantGain(alpha, m)
        # ≥ 0: the TBG term alone (after="switch") vanishes at t = 0 (ζ̇(0) = 0, eq. 32)
        check_schedule("alpha", self.alpha, m, (0.0,), allow_zero=True)
        #: "tbg" when α₂ is shaped by a time base generator, else "case2".
        self.name = "tbg" if isinstance(alpha, TimeBaseGenerator) else "case2"
        self.gamma_p = diagonal_gain("gamma_p", gamma_p, m, allow_zero=True)
        self.kappa = positive_scalar("kappa", kappa)
        self.sign = sign or ExactSign()
        self._minus_K_d = -self.K_d
        self.n_state = 2 * m
        self.state_labels = [f"sigma[{i}]" for i in range(m)] + [f"S_x0[{i}]" for i in range(m)]
        self._law = self.batch([self])

    def initial_state(self, q, v, x, xdot) -> np.ndarray:
        """z(0) = (σ(0) = 0, S_x(t₀)), shape (2m,)."""
        x_d, xdot_d, _ = self.trajectory(0.0)
        S_x0 = xdot - xdot_d + self.alpha(0.0) * (x - x_d)
        return np.concatenate([np.zeros_like(S_x0), S_x0])

    def sliding_surface(self, t, x, xdot, z) -> np.ndarray:
        """S_e = S_x − S_d of eq. (13) at one time, shape (m,)."""
        x_d, xdot_d, _ = self.trajectory(t)
        return surfaces(t, x, xdot, z, x_d, xdot_d, self.alpha(t), self.kappa)

    def sliding_error(self, result) -> np.ndarray:
        """S_e over a recorded run, shape (N, m): zero while the sliding mode holds."""
        t = np.asarray(result.t, dtype=float)
        references = [self.trajectory(tk)[:2] for tk in t]
        x_d = np.array([r[0] for r in references])
        xdot_d = np.array([r[1] for r in references])
        alpha = np.array([self.alpha(tk) for tk in t])
        kappa = np.full((len(t), 1), self.kappa)
        return surfaces(t[:, None], result.x, result.xdot, result.z, x_d, xdot_d, alpha, kappa)


def surfaces(t, X, Xdot, Z, x_d, xdot_d, alpha, kappa):
    """S_e = S_x − S_d of eq. (13), per row, shape (B, m).

    Parameters
    ----------
    t : float or ndarray, shape (B, 1)
        Time (s).
    X, Xdot, x_d, xdot_d : ndarray, shape (B, m) or (m,)
        Measured and desired task position (m) and velocity (m/s).
    Z : ndarray, shape (B, 2m) or (2m,)
        Controller states (σ, S_x(t₀)).
    alpha : ndarray, shape (B, m) or (m,)
        α₂(t) (1/s).
    kappa : ndarray, shape (B, 1), or float
        κ (1/s).
    """
    m = X.shape[-1]
    S_x = Xdot - xdot_d + alpha * (X - x_d)  # (13)
    return S_x - Z[..., m:] * np.exp(-kappa * t)  # (13): S_e = S_x − S_x(t₀) e^{−κt}
