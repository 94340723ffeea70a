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

The law is one compiled kernel (:func:`sliding_law`) for every row of a
batch, a single run being a batch of one: the estimate's Ĵ (the task kernel
of :mod:`cartesian_smc.numerics.kernels.tasks`), eqs. (13) and the checked
LU solve q̇_r = Ĵ⁻¹ Ẋ_r2 of (12)/(14) (:mod:`cartesian_smc.numerics.kernels.lu`);
(17) is the one NumPy line after it, u = −K_d2 (q̇ − q̇_r).  At t = t₀ = 0,
S_e = 0 exactly (z(0) holds S_x(t₀), so sgn(S_e(t₀)) = 0 does not hang on
the last bit of S_x).  A sign function other than :class:`ExactSign` and
:class:`SmoothSign` is applied to the kernel's S_e.

A redundant arm (m < n), or a damped inverse, takes Ĵ^# Ẋ_r2 + N q̇₀ for
Ĵ⁻¹ Ẋ_r2 ((N3) of :mod:`.nullspace`, unweighted: the law knows no inertia)
from the kernel's Ẋ_r2 and Ĵ; Theorem 2 does not cover it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import OrientationSingularityError
from ..model.tasks import TaskRows
from ..model.tasks.rotation import MAX_ROTATION_ANGLE
from ..numerics.batching import ExactRepr, shared, stack
from ..numerics.kernels.lu import row_factor, row_solve
from ..numerics.kernels.tasks import row_task, scratch, unpack
from ..numerics.linalg import refusal
from .base import Controller
from .gain_space import Gain
from .gains import check_schedule, damping_gain, diagonal_gain, positive_scalar
from .nullspace import NullSpaceRows, redundancy_for, reference_velocity
from .tbg import ConstantGain, TimeBaseGenerator

__all__ = ["ExactSign", "SmoothSign", "SlidingModeCartesian", "sliding_law", "surfaces"]

# The kernel's statuses per row (its ``info``): computed, Ĵ refused, orientation refused.
_DONE, _SINGULAR, _ORIENTATION = 0.0, 1.0, 2.0


class ExactSign(ExactRepr):
    """sgn(s), as in the paper (sgn(0) = 0)."""

    #: The kernel's sign: width 0 is sgn.
    width = 0.0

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


@njit(cache=True)
def _row_surface(t, x, xdot, z, x_d, xdot_d, alpha, kappa, S_e):
    """S_e = S_x − S_d of eq. (13) for one row into ``S_e`` (m,); 0 at t = 0."""
    m = x.shape[0]
    if t == 0.0:  # S_e(t₀) = S_x(t₀) − S_x(t₀) = 0 by construction, exactly
        S_e[:] = 0.0
        return
    decay = math.exp(-kappa * t)
    for i in range(m):
        S_x = (xdot[i] - xdot_d[i]) + alpha[i] * (x[i] - x_d[i])  # (13): S_x = Δẋ + α₂Δx
        S_e[i] = S_x - z[m + i] * decay  # (13): S_e = S_x − S_x(t₀) e^{−κt}


@njit(cache=True)
def surfaces(t, X, Xdot, Z, x_d, xdot_d, alpha, kappa):
    """S_e = S_x − S_d of eq. (13) per row, shape (N, m); S_e = 0 where t = 0.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Time (s) of each row.
    X, Xdot, x_d, xdot_d : ndarray, shape (N, m)
        Measured and desired task position (m) and velocity (m/s).
    Z : ndarray, shape (N, 2m)
        Controller states (σ, S_x(t₀)).
    alpha : ndarray, shape (N, m)
        α₂(t) (1/s).
    kappa : ndarray, shape (N,)
        κ (1/s).
    """
    out = np.empty(X.shape)
    for r in range(X.shape[0]):
        _row_surface(t[r], X[r], Xdot[r], Z[r], x_d[r], xdot_d[r], alpha[r], kappa[r], out[r])
    return out


@njit(cache=True)
def sliding_law(t, Q, V, X, Xdot, Z, x_d, xdot_d, alpha, gains, square, ints, floats):
    """Eqs. (13), (12) and (14) of every row: σ̇, S_e, Ẋ_r2, Ĵ and Ŝ_r2's q̇_r = Ĵ⁻¹ Ẋ_r2.

    Parameters
    ----------
    t : float
        Time (s).
    Q, V : ndarray, shape (B, nq), (B, n)
        Joint positions (rad) and velocities (rad/s).
    X, Xdot : ndarray, shape (B, m)
        Measured task position (m, rad) and velocity.
    Z : ndarray, shape (B, 2m)
        Controller states (σ, S_x(t₀)).
    x_d, xdot_d, alpha : ndarray, shape (B, m) or (1, m)
        The desired task position and velocity and α₂(t) (1/s), per row or
        one for all rows.
    gains : ndarray, shape (B, m + 3)
        Per row γ_p (m/s², m entries), κ (1/s), the sign's width (0: sgn,
        > 0: tanh(s / width)) and the smallest accepted rcond of Ĵ.
    square : bool
        Solve Ĵ q̇_r = Ẋ_r2 (a square Ĵ without redundancy); else q̇_r is
        left to the caller (the (N3) of :mod:`.nullspace`).
    ints, floats : ndarray
        The estimates' task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).

    Returns
    -------
    ndarray, shape (B (4m + n + m n + 2),)
        ż = (σ̇, 0) (B, 2m), S_e (B, m), Ẋ_r2 (B, m), q̇_r (B, n; NaN where
        refused or not ``square``), Ĵ (B, m, n) and per row (status, value)
        (B, 2): 0 and Ĵ's rcond, 1 (Ĵ refused) and its rcond, or 2 (the
        orientation refused) and the rotation angle; one after the other.
    """
    B, n, m = Q.shape[0], V.shape[1], X.shape[1]
    layout = unpack(ints, floats, B)
    max_angle, nj = layout[5], layout[4].shape[1]
    out = np.empty(B * (4 * m + n + m * n + 2))
    e = np.cumsum(np.array([2 * m, m, m, n, m * n, 2]) * B)
    Zdot = out[: e[0]].reshape((B, 2 * m))
    S_e = out[e[0] : e[1]].reshape((B, m))
    X_r = out[e[1] : e[2]].reshape((B, m))
    V_r = out[e[2] : e[3]].reshape((B, n))
    J = out[e[3] : e[4]].reshape((B, m, n))
    info = out[e[4] :].reshape((B, 2))
    work = scratch(nj, n)
    x_hat = np.empty(m)
    LU, piv, x, sign = np.empty((n, n)), np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
    for b in range(B):
        r = b if x_d.shape[0] > 1 else 0
        a = b if alpha.shape[0] > 1 else 0
        g = gains[b]
        _row_surface(t, X[b], Xdot[b], Z[b], x_d[r], xdot_d[r], alpha[a], g[m], S_e[b])
        width = g[m + 1]
        for i in range(m):
            s = S_e[b, i]
            Zdot[b, i] = np.sign(s) if width == 0.0 else math.tanh(s / width)  # (13): σ̇
            Zdot[b, m + i] = 0.0  # Ṡ_x(t₀) = 0
            # (13): Ẋ_r2 = ẋ_d − α₂Δx + S_d − γ_p σ, which is ẋ − S_e − γ_p σ since
            # S_e = ẋ − ẋ_d + α₂Δx − S_d
            X_r[b, i] = Xdot[b, i] - s - g[i] * Z[b, i]
        V_r[b] = np.nan
        angle = row_task(b, Q[b], layout, work, x_hat, J[b])
        info[b, 0], info[b, 1] = _DONE, angle
        if not angle <= max_angle:
            info[b, 0] = _ORIENTATION
            continue
        if not square:
            continue
        rcond = row_factor(J[b], LU, piv, x, sign, g[m + 2])
        info[b, 1] = rcond
        if not rcond >= g[m + 2]:
            info[b, 0] = _SINGULAR
            continue
        row_solve(LU, piv, X_r[b], V_r[b])  # (12), (14): q̇_r = Ĵ⁻¹ Ẋ_r2
    return out


class _SlidingLaw:
    """Eqs. (12), (13) and (17) for B controllers at once (rows may differ in every gain)."""

    def __init__(self, controllers):
        estimates = [c.estimate for c in controllers]
        self._reference = shared([c.trajectory for c in controllers])
        self._alpha = shared([c.alpha for c in controllers])
        self._minus_K_d, self._full_K_d = _damping_rows(controllers)
        self._rcond_min = stack(estimates, "rcond_min")
        self._m, self._n = estimates[0].m, estimates[0].n
        signs = [c.sign for c in controllers]
        widths = [getattr(s, "width", np.nan) for s in signs]
        #: rows whose sign is neither sgn nor tanh: applied to the kernel's S_e in Python
        self._custom = [(b, s) for b, s in enumerate(signs)
                        if not isinstance(s, ExactSign | SmoothSign)]
        self._gains = np.array(
            [[*c.gamma_p, c.kappa, w if np.isfinite(w) else 0.0, e.rcond_min]
             for c, w, e in zip(controllers, widths, estimates, strict=True)]
        )
        self._null = NullSpaceRows.of(controllers, estimates)
        self._last = (None, None)
        groups = TaskRows([e.task for e in estimates])._groups
        self._groups = [
            (None if len(groups) == 1 else rows, self._gains[rows], group._arguments)
            for rows, group in groups
        ]

    def _at(self, t):
        """(x_d, ẋ_d, α₂) at t, each (B, m) or (1, m): evaluated once per distinct t.

        RK4's second and third stages share a time, and a step's first stage
        is the previous step's last: the last time's values are kept (one
        tuple, replaced whole, so that a thread reading it sees one time's).
        """
        last = self._last
        if last[0] == t:
            return last[1]
        m = self._m
        x_d, xdot_d, _ = self._reference(t)
        values = x_d.reshape(-1, m), xdot_d.reshape(-1, m), self._alpha(t).reshape(-1, m)
        self._last = (t, values)
        return values

    def _kernel(self, t, Q, V, X, Xdot, Z):
        """:func:`sliding_law`'s buffer for every row: one call per task group."""
        m = self._m
        x_d, xdot_d, alpha = self._at(t)
        square = self._null is None
        if len(self._groups) == 1:
            return sliding_law(t, Q, V, X, Xdot, Z, x_d, xdot_d, alpha, self._gains, square,
                               *self._groups[0][2])
        B, n = len(Q), self._n
        sizes = (2 * m, m, m, n, m * n, 2)
        out = np.empty(B * sum(sizes))
        for rows, gains, arguments in self._groups:
            def pick(a, rows=rows):
                return a if len(a) == 1 else np.ascontiguousarray(a[rows])

            part = sliding_law(t, pick(Q), pick(V), pick(X), pick(Xdot), pick(Z), pick(x_d),
                               pick(xdot_d), pick(alpha), gains, square, *arguments)
            start, k = 0, len(rows)
            for size in sizes:  # each block of the group's buffer into its rows of the batch's
                block = out[start * B : (start + size) * B].reshape(B, size)
                block[rows] = part[start * k : (start + size) * k].reshape(k, size)
                start += size
        return out

    def __call__(self, t, Q, V, X, Xdot, Z):
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot, Z = Q[None], V[None], X[None], Xdot[None], Z[None]
        Q, V, Z = (np.ascontiguousarray(a) for a in (Q, V, Z))
        B, m, n = len(Q), self._m, self._n
        out = self._kernel(float(t), Q, V, X, Xdot, Z)
        e0, e1, e2, e3 = 2 * m * B, 3 * m * B, 4 * m * B, (4 * m + n) * B
        e4 = e3 + m * n * B
        Zdot, info = out[:e0].reshape(B, 2 * m), out[e4:].reshape(B, 2)
        failures = {}
        if info[:, 0].any():
            failures = self._failures(Q, out[e3:e4].reshape(B, m, n), info)
        if self._null is None:
            v_r = out[e2:e3].reshape(B, n)
        else:  # (N3): Ĵ^# Ẋ_r2 + N q̇₀, or the damped inverse
            v_r, solver = reference_velocity(
                self._null, out[e3:e4].reshape(B, m, n), Q, self._rcond_min, "Ĵ", failures,
                out[e1:e2].reshape(B, m),
            )
            failures = solver.failures
        for b, sign in self._custom:
            Zdot[b, :m] = sign(out[e0:e1].reshape(B, m)[b])  # (13): σ̇ = sgn(S_e)
        S_r = V - v_r  # (12): Ŝ_r2 = q̇ − q̇_r
        # (17): u = −K_d2 Ŝ_r2, K_d2 diagonal (Table 2) or a full matrix (the default rule)
        U = np.matvec(self._minus_K_d, S_r) if self._full_K_d else self._minus_K_d * S_r
        return (U[0], Zdot[0], failures) if one else (U, Zdot, failures)

    def _failures(self, Q, J, info):
        """``{row: exception}`` of the rows the kernel refused."""
        limits = np.broadcast_to(self._rcond_min, (len(Q),))
        failures = {}
        for b in np.flatnonzero(info[:, 0]).tolist():
            status, value = info[b]
            if status == _ORIENTATION:
                failures[b] = OrientationSingularityError(value, MAX_ROTATION_ANGLE)
            else:
                failures[b] = refusal(J[b], Q[b], value, float(limits[b]), "Ĵ")
        return failures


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
        rows = (np.atleast_2d(np.asarray(a, dtype=float)) for a in
                (x, xdot, z, x_d, xdot_d, self.alpha(t)))
        return surfaces(np.array([float(t)]), *rows, np.array([self.kappa]))[0]

    def sliding_error(self, result) -> np.ndarray:
        """S_e over a recorded run, shape (N, m): zero while the sliding mode holds."""
        t = np.asarray(result.t, dtype=float)
        references = [self.trajectory(tk)[:2] for tk in t]
        x_d = np.array([r[0] for r in references], dtype=float)
        xdot_d = np.array([r[1] for r in references], dtype=float)
        alpha = np.array([self.alpha(tk) for tk in t], dtype=float)
        kappa = np.full(len(t), self.kappa)
        rows = (np.ascontiguousarray(a, dtype=float) for a in (result.x, result.xdot, result.z))
        return surfaces(t, *rows, x_d, xdot_d, alpha, kappa)
