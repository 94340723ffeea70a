"""Forward kinematics, frame Jacobian and classical acceleration of a batch, compiled.

One numba kernel (:func:`frame_kinematics`) walks each row's chain
(:class:`~cartesian_smc.numerics.kernels.chain.Chain`) once from the root to the
task frame, in world-aligned coordinates (Pinocchio's LOCAL_WORLD_ALIGNED):

* placements, joint j with parent p, joint motion R_m(q_j) (Rodrigues about
  the unit axis u_j; for a revolute joint with no translation, for a
  prismatic one no rotation and a slide u_j q_j)::

      ⁰R_j = ⁰R_p ᵖR_j R_m,   ⁰p_j = ⁰p_p + ⁰R_p (ᵖp_j + ᵖR_j u_j q_j [prismatic])

  and the frame ⁰R_f = ⁰R_j ʲR_f, ⁰p_f = ⁰p_j + ⁰R_j ʲp_f;
* the Jacobian's column of joint k (world axis a_k = ⁰R_k u_k): revolute
  (a_k × (⁰p_f − ⁰p_k), a_k), prismatic (a_k, 0); zero off the frame's support;
  with velocities its time derivative, ȧ_k = ω_k × a_k: revolute
  (ȧ_k × (⁰p_f − ⁰p_k) + a_k × (ṗ_f − ṗ_k), ȧ_k), prismatic (ȧ_k, 0);
* with velocities, the angular velocity ω, the origin's velocity ṗ, and at
  q̈ = 0 the angular acceleration α and the origin's classical acceleration
  a, with r = ⁰p_j − ⁰p_p::

      ω_j = ω_p + a_j q̇_j [revolute]         α_j = α_p + ω_p × a_j q̇_j [revolute]
      ṗ_j = ṗ_p + ω_p × r + a_j q̇_j [prismatic]
      a_j = a_p + α_p × r + ω_p × (ω_p × r) + 2 ω_p × a_j q̇_j [prismatic]

  and at the frame (r = ⁰p_f − ⁰p_j): a_f = a_j + α_j × r + ω_j × (ω_j × r),
  α_f = α_j.  (a_f, α_f) is J̇ q̇, Pinocchio's frame classical acceleration at
  q̈ = 0.

An unbounded revolute joint (two coordinates, nq ≠ nv) takes (cos θ, sin θ)
from q as they are, as Pinocchio does.  Compiled once and cached on disk
(``cache=True``); numba is imported with this module.
"""

from __future__ import annotations

import numpy as np

from .cache import njit
from .chain import PRISMATIC, REVOLUTE_UNBOUNDED

__all__ = ["frame_kinematics", "batch_kinematics", "row_kinematics", "row_rates", "workspace"]


@njit(inline="always")
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(inline="always")
def _carry(w, alpha, velocity, acceleration, r, velocity_out, acceleration_out, t1, t2):
    """A point r further on one body: ṗ + ω × r and a + α × r + ω × (ω × r) (t1, t2 scratch)."""
    _cross(w, r, t1)
    _cross(w, t1, t2)
    for i in range(3):
        velocity_out[i] = velocity[i] + t1[i]
    _cross(alpha, r, t1)
    for i in range(3):
        acceleration_out[i] = acceleration[i] + t1[i] + t2[i]


@njit(inline="always")
def row_kinematics(q, joints, axis, placements, frame, b, frame_joint, work, P, R, J):
    """Row b's placements of :func:`frame_kinematics`: P, R and J written in place.

    ``placements`` (B, nj, 3, 4) and ``frame`` (B, 3, 4) are the batch's, read
    at row ``b``; ``work`` is :func:`workspace`'s scratch.  J must hold zeros
    off the frame's support (a new zero array, or one this function wrote for
    the same chain).  The rates are a second pass, :func:`row_rates`, called
    by the caller when it needs them: the placements alone then carry none of
    their code (a branch to them here costs a third of a row's time even when
    not taken).  No array view is made per joint: each costs two atomic
    reference counts.  The joint motion is R_m = c I + s [u]× + (1 − c) u uᵀ
    (a unit diagonal entry kept exactly 1).
    """
    nj = joints.shape[1]
    oR, per_joint, rotations, vectors = work
    for j in range(1, nj):
        p, kind, i_q = joints[1, j], joints[0, j], joints[2, j]
        u0, u1, u2 = axis[j, 0], axis[j, 1], axis[j, 2]
        qj = q[i_q]
        if kind == PRISMATIC:
            c, s = 1.0, 0.0
        elif kind == REVOLUTE_UNBOUNDED:
            c, s = qj, q[i_q + 1]
        else:
            c, s = np.cos(qj), np.sin(qj)
        vers = 1.0 - c  # R_m, entry by entry
        m00 = 1.0 if u0 * u0 == 1.0 else c + vers * u0 * u0
        m11 = 1.0 if u1 * u1 == 1.0 else c + vers * u1 * u1
        m22 = 1.0 if u2 * u2 == 1.0 else c + vers * u2 * u2
        m01, m02 = vers * u0 * u1 - s * u2, vers * u0 * u2 + s * u1
        m10, m12 = vers * u1 * u0 + s * u2, vers * u1 * u2 - s * u0
        m20, m21 = vers * u2 * u0 - s * u1, vers * u2 * u1 + s * u0
        for i in range(3):  # ᵖR_j R_m into rotations[0], the placement's translation vectors[0]
            a0, a1, a2 = placements[b, j, i, 0], placements[b, j, i, 1], placements[b, j, i, 2]
            rotations[0, i, 0] = a0 * m00 + a1 * m10 + a2 * m20
            rotations[0, i, 1] = a0 * m01 + a1 * m11 + a2 * m21
            rotations[0, i, 2] = a0 * m02 + a1 * m12 + a2 * m22
            vectors[0, i] = placements[b, j, i, 3]
            if kind == PRISMATIC:
                vectors[0, i] += (a0 * u0 + a1 * u1 + a2 * u2) * qj
        for i in range(3):
            for k in range(3):
                oR[j, i, k] = (
                    oR[p, i, 0] * rotations[0, 0, k] + oR[p, i, 1] * rotations[0, 1, k]
                    + oR[p, i, 2] * rotations[0, 2, k]
                )
            per_joint[0, j, i] = per_joint[0, p, i] + (
                oR[p, i, 0] * vectors[0, 0] + oR[p, i, 1] * vectors[0, 1]
                + oR[p, i, 2] * vectors[0, 2]
            )
            per_joint[1, j, i] = oR[j, i, 0] * u0 + oR[j, i, 1] * u1 + oR[j, i, 2] * u2
    f = frame_joint
    for i in range(3):
        for k in range(3):
            R[i, k] = (
                oR[f, i, 0] * frame[b, 0, k] + oR[f, i, 1] * frame[b, 1, k]
                + oR[f, i, 2] * frame[b, 2, k]
            )
        P[i] = per_joint[0, f, i] + oR[f, i, 0] * frame[b, 0, 3] + oR[f, i, 1] * frame[b, 1, 3] + (
            oR[f, i, 2] * frame[b, 2, 3]
        )
    for j in range(1, nj):
        if not joints[4, j]:
            continue
        c0 = joints[3, j]
        a0, a1, a2 = per_joint[1, j, 0], per_joint[1, j, 1], per_joint[1, j, 2]
        if joints[0, j] == PRISMATIC:
            J[0, c0], J[1, c0], J[2, c0] = a0, a1, a2
            continue
        r0, r1, r2 = P[0] - per_joint[0, j, 0], P[1] - per_joint[0, j, 1], P[2] - per_joint[0, j, 2]
        J[0, c0] = a1 * r2 - a2 * r1  # a_j × (⁰p_f − ⁰p_j)
        J[1, c0] = a2 * r0 - a0 * r2
        J[2, c0] = a0 * r1 - a1 * r0
        J[3, c0], J[4, c0], J[5, c0] = a0, a1, a2


@njit
def row_rates(v, joints, frame_joint, work, P, dJ, W, A):
    """One row's rates of :func:`frame_kinematics` after :func:`row_kinematics`: dJ, W, A.

    ω, ṗ, α and the classical acceleration per joint into ``work``, then the
    frame's W and A and J̇; dJ must hold zeros off the frame's support.
    """
    kind, parent, idx_v, support = joints[0], joints[1], joints[3], joints[4]
    nj = kind.shape[0]
    per_joint, vectors = work[1], work[3]
    op, oa, w, pd, alpha, acc = (
        per_joint[0], per_joint[1], per_joint[2], per_joint[3], per_joint[4], per_joint[5]
    )
    r, t1, t2 = vectors[0], vectors[1], vectors[2]
    for j in range(1, nj):
        p = parent[j]
        vj = v[idx_v[j]]
        for i in range(3):
            r[i] = op[j, i] - op[p, i]
        _carry(w[p], alpha[p], pd[p], acc[p], r, pd[j], acc[j], t1, t2)
        _cross(w[p], oa[j], t1)  # ω_p × a_j
        if kind[j] == PRISMATIC:
            for i in range(3):
                w[j, i] = w[p, i]
                alpha[j, i] = alpha[p, i]
                pd[j, i] += oa[j, i] * vj
                acc[j, i] += 2.0 * t1[i] * vj
        else:
            for i in range(3):
                w[j, i] = w[p, i] + oa[j, i] * vj
                alpha[j, i] = alpha[p, i] + t1[i] * vj
    f = frame_joint
    for i in range(3):
        r[i] = P[i] - op[f, i]
    _carry(w[f], alpha[f], pd[f], acc[f], r, W[:3], A[:3], t1, t2)
    for i in range(3):
        W[3 + i] = w[f, i]
        A[3 + i] = alpha[f, i]
    for j in range(1, nj):
        if not support[j]:
            continue
        c0 = idx_v[j]
        _cross(w[j], oa[j], t2)  # ȧ_j = ω_j × a_j
        if kind[j] == PRISMATIC:
            for i in range(3):
                dJ[i, c0] = t2[i]
            continue
        for i in range(3):  # ȧ_j × r + a_j × (ṗ_f − ṗ_j), ȧ_j
            r[i] = P[i] - op[j, i]
        _cross(t2, r, t1)
        for i in range(3):
            dJ[3 + i, c0] = t2[i]
            r[i] = W[i] - pd[j, i]
        _cross(oa[j], r, t2)
        for i in range(3):
            dJ[i, c0] = t1[i] + t2[i]


@njit
def workspace(nj):
    """Scratch of :func:`row_kinematics` for a chain of ``nj`` joints (the universe included)."""
    oR = np.zeros((nj, 3, 3))
    for i in range(3):  # the universe: identity placement, at rest
        oR[0, i, i] = 1.0
    rotations = np.empty((3, 3, 3))  # the last two parts: one allocation
    # per joint: origin ⁰p, world axis a, ω, ṗ, α, classical acceleration
    return oR, np.zeros((6, nj, 3)), rotations[:2], rotations[2]


@njit
def frame_kinematics(Q, V, with_velocity, nv, joints, axis, placements, frame, frame_joint):
    """Frame placement, LOCAL_WORLD_ALIGNED Jacobian and J̇ q̇ of every row (module docstring).

    Parameters
    ----------
    Q : ndarray, shape (B, nq)
    V : ndarray, shape (B, nv)
        Configurations and velocities (rad, m; rad/s, m/s); V is read only
        ``with_velocity`` (any array otherwise).
    with_velocity : bool
        Also compute the frame's velocity, J̇ and J̇ q̇.
    nv : int
        Number of velocity coordinates (the Jacobian's columns).
    joints, axis, placements, frame, frame_joint
        :meth:`Chain.arrays`.

    Returns
    -------
    ndarray, shape (B (24 + 12 nv),)
        P, R, J, dJ, W, A one after the other, each C-ordered
        (:func:`batch_kinematics` gives them as arrays):

        * P (B, 3): frame origin in the world (m);
        * R (B, 3, 3): frame orientation in the world;
        * J (B, 6, nv): world-aligned frame Jacobian, linear rows (m/rad),
          angular rows (rad/rad);
        * dJ (B, 6, nv): its time derivative J̇; zeros without velocity;
        * W (B, 6): frame velocity (ṗ_f, ω_f) in world axes (m/s, rad/s);
          zeros without velocity;
        * A (B, 6): J̇ q̇ = (a_f, α_f) at q̈ = 0 (m/s², rad/s²); zeros without
          velocity.
    """
    B, nj = Q.shape[0], joints.shape[1]
    # one buffer returned (numba boxes each returned array at about 0.8 µs)
    out = np.zeros(B * (24 + 12 * nv))
    end = np.cumsum(np.array([3, 9, 6 * nv, 6 * nv, 6, 6]) * B)
    P = out[: end[0]].reshape((B, 3))
    R = out[end[0] : end[1]].reshape((B, 3, 3))
    J = out[end[1] : end[2]].reshape((B, 6, nv))
    dJ = out[end[2] : end[3]].reshape((B, 6, nv))
    W = out[end[3] : end[4]].reshape((B, 6))
    A = out[end[4] :].reshape((B, 6))
    work = workspace(nj)
    for b in range(B):
        row_kinematics(Q[b], joints, axis, placements, frame, b, frame_joint, work, P[b], R[b],
                       J[b])
        if with_velocity:
            row_rates(V[b], joints, frame_joint, work, P[b], dJ[b], W[b], A[b])
    return out


def batch_kinematics(chain, Q, V=None):
    """:func:`frame_kinematics` of ``chain``'s rows at Q (and V): (P, R, J, dJ, W, A).

    Parameters
    ----------
    chain : Chain
        The batch's chains (B rows).
    Q : ndarray, shape (B, nq)
    V : ndarray, shape (B, nv), optional
        Without it dJ, W and A are zeros.

    Returns
    -------
    P, R, J, dJ, W, A : ndarray
        Shapes (B, 3), (B, 3, 3), (B, 6, nv), (B, 6, nv), (B, 6), (B, 6): views
        of one buffer (:func:`frame_kinematics`).
    """
    Q = np.ascontiguousarray(Q, dtype=float)
    with_velocity = V is not None
    V = np.ascontiguousarray(V, dtype=float) if with_velocity else Q
    B, nv = len(Q), chain.nv
    out = frame_kinematics(Q, V, with_velocity, nv, *chain.arrays())
    e0, e1 = 3 * B, 12 * B
    e2 = e1 + 6 * nv * B
    e3 = e2 + 6 * nv * B
    e4 = e3 + 6 * B
    return (
        out[:e0].reshape(B, 3), out[e0:e1].reshape(B, 3, 3), out[e1:e2].reshape(B, 6, nv),
        out[e2:e3].reshape(B, 6, nv), out[e3:e4].reshape(B, 6), out[e4:].reshape(B, 6),
    )
