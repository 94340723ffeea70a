"""Redundant arms (m < n) and damped inverses: what every law that inverts Ĵ shares.

A law that inverts the (estimated) task Jacobian takes a :class:`Redundancy`:
a generalised inverse Ĵ^# of Ĵ and its null-space projector N
(:mod:`cartesian_smc.numerics.generalised`, (G1)–(G2)), a joint posture the
null space is steered to, an optional joint-limit avoidance term, and a
damped-least-squares option.  With the notation of (G1)–(G2) (weight W,
damping λ) and q_p the posture, c and h the middle and half-range of each
joint's position limits:

* e = (q ⊖ q_p) + k_lim ∇w(q),   w = ½ Σᵢ ((qᵢ − cᵢ)/hᵢ)²        (N1) posture error (rad)
* ė = q̇ + k_lim q̇ / h²  (per joint)                              (N2)

Laws with a joint-velocity reference q̇_r (Case 1, Case 2 and the TBG, the
boundary-layer SMC, the joint PD's resolved rate), W = I (Case 2 knows no
inertia; Case 1's changes with adaptation):

* q̇_r = Ĵ^# Ẋ_r + N q̇₀,   q̇₀ = −(K_n / D_n) e                   (N3)
* q̈_r = Ĵ^# (Ẍ_r − J̇̂ q̇_r) + N q̈₀,   q̈₀ = −(K_n / D_n) ė          (N4)

(N3) is the first-order posture law a spring K_n behind a damper D_n gives;
the law's own damping on q̇ − q̇_r holds q̇ near it.  (N4) leaves out Ṅ q̇₀.

Operational-space control, W = Ĥ (Ĵ^# is Khatib's J̄ = Ĥ⁻¹Ĵᵀ(ĴĤ⁻¹Ĵᵀ)⁻¹):

* q̈* = J̄ (ẍ* − J̇̂ q̇) + N (−K_n e − D_n q̇)                        (N5)
* u = Ĥ q̈* + ĥ = Ĵᵀ Λ̂ (ẍ* − J̇̂ q̇) + ĥ + Nᵀ Ĥ (−K_n e − D_n q̇)   (N6)

since Ĥ N = Nᵀ Ĥ: the posture torque goes through Khatib's dynamically
consistent projector Nᵀ = I − Ĵᵀ J̄ᵀ.  The Jacobian-transpose PD adds
N (−K_n e − D_n q̇) (W = I) to its torque.

What the theory covers: with the exact model and λ = 0, (N5)–(N6) decouple the
task (Δẍ + K_v Δẋ + K_p Δx = 0, unaffected by the posture); the posture
converges only as far as the task leaves it room.  The paper's Theorems 1
and 2 assume a square, invertible J: for m < n they prove nothing — neither
the task's convergence through Ĵ^# nor the boundedness of the null-space
motion.  The tests and the README's robot table measure them.

For a square Ĵ (m = n) the posture terms are not used (N = 0 when λ = 0):
a :class:`Redundancy` there only switches Ĵ⁻¹ to the damped Ĵᵀ(ĴĴᵀ + λ²I)⁻¹.
A law given no :class:`Redundancy` on a square arm runs exactly as before
(LU solves of :mod:`cartesian_smc.numerics.linalg`).
"""

from __future__ import annotations

import numpy as np

from ..numerics.batching import ExactRepr, stack
from ..numerics.generalised import GeneralisedInverse
from ..numerics.linalg import RowFactors
from .gains import positive_scalar
from .nullspace_kernels import posture_velocities

__all__ = ["Redundancy", "NullSpaceRows", "redundancy_for", "reference_velocity",
           "reference_acceleration"]


class Redundancy(ExactRepr):
    """A law's null-space posture, joint-limit avoidance and damped inverse.

    Parameters
    ----------
    posture : array-like, shape (nq,)
        q_p of (N1) (rad, m).
    stiffness : float, optional
        K_n (1/s²), > 0: posture stiffness (default 25).
    damping : float, optional
        D_n (1/s), > 0: posture damping (default 10, critical for K_n = 25).
        The velocity-reference laws use the rate K_n / D_n (1/s) of (N3).
    limit_gain : float, optional
        k_lim of (N1) (rad²), ≥ 0: the weight of the limit-avoidance gradient
        (default 0: off).
    dls : float, optional
        λ of (G1), ≥ 0 (same unit as Ĵ): damped least squares (default 0).
    limits : tuple of ndarray, optional
        (c, 1/h²) of (N1), shape (n,) each; 1/h² = 0 for a joint without limits.
        :func:`redundancy_for` reads them from the robot.
    """

    def __init__(self, posture, stiffness=25.0, damping=10.0, limit_gain=0.0, dls=0.0,
                 limits=None):
        self.posture = np.array(posture, dtype=float)
        if self.posture.ndim != 1 or not np.all(np.isfinite(self.posture)):
            raise ValueError(f"posture must be a finite vector, got {posture!r}")
        self.stiffness = positive_scalar("posture stiffness", stiffness)
        self.damping = positive_scalar("posture damping", damping)
        self.limit_gain = _non_negative("limit_gain", limit_gain)
        self.dls = _non_negative("dls", dls)
        n = len(self.posture)
        centre, inv_h2 = limits if limits is not None else (np.zeros(n), np.zeros(n))
        self.centre = np.asarray(centre, dtype=float)
        self.inv_h2 = np.asarray(inv_h2, dtype=float)
        self.rate = self.stiffness / self.damping

    def __repr__(self) -> str:
        return (
            f"Redundancy(posture={self.posture.tolist()}, stiffness={self.stiffness}, "
            f"damping={self.damping}, limit_gain={self.limit_gain}, dls={self.dls})"
        )


def _non_negative(label: str, value) -> float:
    value = float(value)
    if not value >= 0.0 or not np.isfinite(value):
        raise ValueError(f"{label} must be a finite number ≥ 0, got {value!r}")
    return value


def redundancy_for(robot, given=None, **settings):
    """The :class:`Redundancy` a law on ``robot`` uses: ``given``, or for a redundant robot
    the default (posture :attr:`~cartesian_smc.model.robot.Robot.posture`, ``settings``),
    or None (a square robot: the law's exact inverse).

    ``given`` may also be a dict of :class:`Redundancy`'s keyword arguments
    (``posture`` defaults to the robot's).
    """
    if isinstance(given, Redundancy):
        return given
    if given is None and not robot.redundant and not settings:
        return None
    kwargs = {**settings, **(given or {})}
    kwargs.setdefault("posture", robot.posture)
    return Redundancy(limits=joint_ranges(robot), **kwargs)


def joint_ranges(robot):
    """(c, 1/h²) of (N1) for each joint coordinate of ``robot`` (0 where it has no limits)."""
    model = robot.model
    centre, inv_h2 = np.zeros(robot.n), np.zeros(robot.n)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        low, high = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
        if joint.nq == 1 and low < high:
            centre[joint.idx_v] = 0.5 * (low + high)
            inv_h2[joint.idx_v] = 1.0 / (0.5 * (high - low)) ** 2
    return centre, inv_h2


class NullSpaceRows:
    """The :class:`Redundancy` of every row of a batch, stacked.

    Parameters
    ----------
    redundancies : list of Redundancy
        One per row.
    robots : list of Robot
        The rows' (estimated) robots: their task dimension and the posture difference.
    """

    def __init__(self, redundancies, robots):
        self.redundant = robots[0].redundant
        one = len(redundancies) == 1
        column = (lambda a: a) if one else (lambda a: a[:, None])
        self.dls = stack(redundancies, "dls")
        self._posture = stack(redundancies, "posture")
        self._stiffness = column(stack(redundancies, "stiffness"))
        self._damping = column(stack(redundancies, "damping"))
        self._rate = column(stack(redundancies, "rate"))
        self._limit = column(stack(redundancies, "limit_gain")) * stack(redundancies, "inv_h2")
        self._centre = stack(redundancies, "centre")
        self._robots = robots
        self._on_group = robots[0].nq != robots[0].n
        rows = [np.atleast_2d(a) for a in (self._posture, self._limit, self._centre)]
        #: (q_p, ℓ = k_lim / h², c) (B, n) and K_n / D_n (B,) of the rows, the arguments of
        #: :func:`~.nullspace_kernels.posture_velocities`
        self.rows = (*rows, np.reshape(stack(redundancies, "rate"), -1))

    @classmethod
    def of(cls, controllers, robots):
        """The rows of ``controllers`` (their ``redundancy``), or None when none has one."""
        given = [c.redundancy for c in controllers]
        if all(r is None for r in given):
            return None
        if any(r is None for r in given):
            raise ValueError("a batch mixes laws with and without a Redundancy")
        return cls(given, robots)

    def inverse(self, J, Q, rcond_min, label, failed, weight=None):
        """Ĵ^# and N of (G1)–(G2) at Q, with this batch's damping λ."""
        return GeneralisedInverse(J, Q, rcond_min, label, failed, weight, self.dls)

    def error(self, Q):
        """e of (N1), shape (B, n) or (n,)."""
        if self._on_group:  # continuous joints: on the configuration group
            rows = zip(self._robots, np.atleast_2d(self._posture), np.atleast_2d(Q), strict=True)
            offset = np.array([r.difference(p, q) for r, p, q in rows])
            at = zip(self._robots, np.atleast_2d(Q), strict=True)
            angles = np.array([r.angles(q) for r, q in at])
            if Q.ndim == 1:
                offset, angles = offset[0], angles[0]
        else:
            offset, angles = Q - self._posture, Q
        return offset + self._limit * (angles - self._centre)  # (N1)

    def velocity(self, Q):
        """q̇₀ of (N3), rad/s: compiled (:mod:`.nullspace_kernels`) unless q lives on a group."""
        if self._on_group:
            return -self._rate * self.error(Q)
        Q = np.ascontiguousarray(Q, dtype=float)
        return posture_velocities(Q.reshape(-1, Q.shape[-1]), *self.rows).reshape(Q.shape)

    def velocity_dot(self, V):
        """q̈₀ of (N4), rad/s²: −(K_n/D_n) ė of (N2)."""
        return -self._rate * (V + self._limit * V)

    def acceleration(self, Q, V):
        """The posture acceleration −K_n e − D_n q̇ of (N5), rad/s²."""
        return -self._stiffness * self.error(Q) - self._damping * V


def reference_velocity(rows, J, Q, rcond_min, label, failed, X_r):
    """(q̇_r, solver): q̇_r = Ĵ⁻¹ Ẋ_r (square, ``rows`` None), else (N3); the solver for (N4).

    Parameters
    ----------
    rows : NullSpaceRows or None
    J : ndarray, shape (B, m, n) or (m, n)
        Ĵ at Q.
    Q : ndarray, shape (B, nq) or (nq,)
    rcond_min : ndarray or float
    label : str
    failed : dict
        Rows that failed before.
    X_r : ndarray, shape (B, m) or (m,)
        The task-velocity reference Ẋ_r (m/s, rad/s).
    """
    if rows is None:
        solver = RowFactors(J, Q, rcond_min, label, failed)
        return solver.solve(X_r), solver
    solver = rows.inverse(J, Q, rcond_min, label, failed)
    if rows.redundant:  # (N3): Ĵ^# Ẋ_r + N q̇₀, one compiled pass
        return solver.reference(X_r, rows.velocity(Q)), solver
    return solver.solve(X_r), solver


def reference_acceleration(rows, solver, b, V):
    """q̈_r = Ĵ⁻¹ b (square), else (N4): Ĵ^# b + N q̈₀, with b = Ẍ_r − J̇̂ q̇_r."""
    if rows is not None and rows.redundant:
        return solver.reference(b, rows.velocity_dot(V))  # (N4)
    return solver.solve(b)
