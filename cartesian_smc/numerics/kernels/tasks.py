"""Task coordinates, task Jacobians and their rates for a batch, in one compiled call.

:func:`task_rows` runs :func:`~cartesian_smc.numerics.kernels.kinematics.row_kinematics`
on each row and maps the frame's world-aligned placement, Jacobian J6 = (J_v, J_ω)
and its rate to the task's coordinates (the formulas of
:mod:`cartesian_smc.model.tasks`):

* ``POSITION``: x = A p, J = A J_v, J̇ = A J̇_v, A the task axes (m × 3);
* ``PLANAR_POSE``: x = (A p, bᵀ log₃(R_refᵀ R)), J = (A J_v, nᵀ J_ω),
  J̇ = (A J̇_v, nᵀ J̇_ω), A the plane's axes, n their normal, b = R_refᵀ n;
* ``POSE``: x = (p, φ), φ = log₃(R_e), R_e = R_refᵀ R; with J_b = Rᵀ J_ω,
  J̇_b = Rᵀ (J̇_ω − [ω]× J_ω) and ω_b = Rᵀ ω::

      J = (J_v, Jlog₃ J_b),   J̇ = (J̇_v, Hlog₃(R_e, ω_b) J_b + Jlog₃ J̇_b)

A row whose rotation angle (planar pose and pose) is beyond ``max_angle``, or
not a number, gets NaN everywhere and is counted; its angle is returned for
the error message.
"""

from __future__ import annotations

import numpy as np

from .cache import njit
from .kinematics import row_kinematics, row_rates, workspace
from .rotations import row_jlog3_rate, row_log3_jlog3

__all__ = [
    "task_rows", "row_task", "row_task_rate", "unpack", "scratch", "pack", "POSITION",
    "PLANAR_POSE", "POSE",
]

#: Task kind of :func:`task_rows`: the position of a point along task axes.
POSITION = 0
#: Task kind of :func:`task_rows`: a planar pose (two positions and the angle about the normal).
PLANAR_POSE = 1
#: Task kind of :func:`task_rows`: a 6-D pose (position and rotation vector).
POSE = 2


def pack(kind, m, nv, axes, normal, reference_t, max_angle, joints, axis, placements, frame,
         frame_joint):
    """The arguments of :func:`task_rows` as one int64 and one float64 array.

    numba's dispatch costs about 0.15 µs per array argument: two instead of
    eleven make a batch of one's call cheaper by more than a microsecond.
    """
    nj = joints.shape[1]
    ints = np.concatenate(([kind, m, nv, frame_joint, nj], joints.ravel())).astype(np.int64)
    floats = np.concatenate(
        ([max_angle], axis.ravel(), placements.ravel(), frame.ravel(), axes.ravel(),
         normal.ravel(), reference_t.ravel())
    ).astype(float)
    return ints, floats


@njit
def unpack(ints, floats, B):
    """The views of :func:`pack`'s arrays for B rows: the ``layout`` of :func:`row_task`."""
    kind, m, nv, frame_joint, nj = ints[0], ints[1], ints[2], ints[3], ints[4]
    joints = ints[5 : 5 + 5 * nj].reshape((5, nj))
    e0 = 1
    e1 = e0 + 3 * nj  # offsets by hand: an array of sizes and its cumsum cost two allocations
    e2 = e1 + 12 * nj * B
    e3 = e2 + 12 * B
    e4 = e3 + 9 * B
    e5 = e4 + 6 * B
    max_angle = floats[0]
    axis = floats[e0:e1].reshape((nj, 3))
    placements = floats[e1:e2].reshape((B, nj, 3, 4))
    frame = floats[e2:e3].reshape((B, 3, 4))
    axes = floats[e3:e4].reshape((B, 3, 3))
    normal = floats[e4:e5].reshape((B, 2, 3))
    reference_t = floats[e5 : e5 + 9 * B].reshape((B, 3, 3))
    return (kind, m, nv, frame_joint, joints, max_angle, axis, placements, frame, axes, normal,
            reference_t)


@njit
def scratch(nj, nv):
    """Scratch of :func:`row_task` for a chain of ``nj`` joints and ``nv`` velocities.

    Four allocations besides the chain's :func:`workspace`: the 3 × 3 matrices,
    the vectors, (J6, J̇6) and (J_b, J̇_b) are each one array's leading indices
    or slices (an allocation costs a call about 28 ns, such a view nothing).
    """
    matrices = np.empty((4, 3, 3))  # R, R_e, Jlog₃, Hlog₃
    vectors = np.zeros(24)  # p, W, A (6 each), φ, ω_b, rate
    J6 = np.zeros((2, 6, nv))
    J_b = np.empty((2, 3, nv))
    return (
        workspace(nj), vectors[:3], matrices[0], J6[0], J6[1], vectors[3:9], vectors[9:15],
        matrices[1], vectors[15:18], matrices[2], matrices[3], vectors[18:21], vectors[21:24],
        J_b[0], J_b[1],
    )


@njit(inline="always")
def row_task(b, q, layout, work, X, J):
    """Row b of :func:`task_rows` without velocity: its x and J into X (m,), J (m, nv); its angle.

    ``layout`` is :func:`unpack`'s, ``work`` :func:`scratch`'s.  The angle is
    the rotation angle of a planar pose or a pose (0 for a position); beyond
    ``max_angle``, or not a number, X and J are NaN.  :func:`row_task_rate`
    then gives J̇ (a second pass, so that the placements carry none of its code).
    """
    (kind, m, nv, frame_joint, joints, max_angle, axis, placements, frame, axes, normal,
     reference_t) = layout
    kin, P, R, J6, dJ6, W, A, R_e, phi, jlog, H, w_b, rate, J_b, dJ_b = work
    row_kinematics(q, joints, axis, placements, frame, b, frame_joint, kin, P, R, J6)
    plane = 2 if kind == PLANAR_POSE else (m if kind == POSITION else 3)
    for i in range(plane):  # the position rows
        if kind == POSE:
            X[i] = P[i]
            for c in range(nv):
                J[i, c] = J6[i, c]
            continue
        a0, a1, a2 = axes[b, i, 0], axes[b, i, 1], axes[b, i, 2]  # no view: a view costs
        X[i] = a0 * P[0] + a1 * P[1] + a2 * P[2]
        for c in range(nv):
            J[i, c] = a0 * J6[0, c] + a1 * J6[1, c] + a2 * J6[2, c]
    if kind == POSITION:
        return 0.0
    for i in range(3):
        for k in range(3):
            R_e[i, k] = (
                reference_t[b, i, 0] * R[0, k] + reference_t[b, i, 1] * R[1, k]
                + reference_t[b, i, 2] * R[2, k]
            )
    theta = row_log3_jlog3(R_e, phi, jlog)
    if not theta <= max_angle:
        X[:] = np.nan
        J[:] = np.nan
        return theta
    if kind == PLANAR_POSE:
        X[2] = normal[b, 1, 0] * phi[0] + normal[b, 1, 1] * phi[1] + normal[b, 1, 2] * phi[2]
        for c in range(nv):
            J[2, c] = (
                normal[b, 0, 0] * J6[3, c] + normal[b, 0, 1] * J6[4, c]
                + normal[b, 0, 2] * J6[5, c]
            )
        return theta
    for i in range(3):
        X[3 + i] = phi[i]
    for i in range(3):  # J_b = Rᵀ J_ω
        for c in range(nv):
            J_b[i, c] = R[0, i] * J6[3, c] + R[1, i] * J6[4, c] + R[2, i] * J6[5, c]
    for i in range(3):
        for c in range(nv):
            J[3 + i, c] = jlog[i, 0] * J_b[0, c] + jlog[i, 1] * J_b[1, c] + (
                jlog[i, 2] * J_b[2, c]
            )
    return theta


@njit(inline="always")
def row_task_rate(b, v, layout, work, angle, dJ):
    """J̇ of row b into dJ (m, nv), after :func:`row_task` gave it ``angle`` (NaN beyond)."""
    (kind, m, nv, frame_joint, joints, max_angle, axis, placements, frame, axes, normal,
     reference_t) = layout
    kin, P, R, J6, dJ6, W, A, R_e, phi, jlog, H, w_b, rate, J_b, dJ_b = work
    if not angle <= max_angle:
        dJ[:] = np.nan
        return
    row_rates(v, joints, frame_joint, kin, P, dJ6, W, A)
    plane = 2 if kind == PLANAR_POSE else (m if kind == POSITION else 3)
    for i in range(plane):  # the position rows
        if kind == POSE:
            for c in range(nv):
                dJ[i, c] = dJ6[i, c]
            continue
        a = axes[b, i]
        for c in range(nv):
            dJ[i, c] = a[0] * dJ6[0, c] + a[1] * dJ6[1, c] + a[2] * dJ6[2, c]
    if kind == POSITION:
        return
    if kind == PLANAR_POSE:
        n = normal[b, 0]
        for c in range(nv):
            dJ[2, c] = n[0] * dJ6[3, c] + n[1] * dJ6[4, c] + n[2] * dJ6[5, c]
        return
    for i in range(3):  # J̇_b = Rᵀ (J̇_ω − ω × J_ω), ω_b = Rᵀ ω
        w_b[i] = R[0, i] * W[3] + R[1, i] * W[4] + R[2, i] * W[5]
    for c in range(nv):
        x0 = dJ6[3, c] - (W[4] * J6[5, c] - W[5] * J6[4, c])
        x1 = dJ6[4, c] - (W[5] * J6[3, c] - W[3] * J6[5, c])
        x2 = dJ6[5, c] - (W[3] * J6[4, c] - W[4] * J6[3, c])
        for i in range(3):
            dJ_b[i, c] = R[0, i] * x0 + R[1, i] * x1 + R[2, i] * x2
    row_jlog3_rate(phi, jlog, angle, w_b, H, rate)
    for i in range(3):
        for c in range(nv):
            dJ[3 + i, c] = (
                H[i, 0] * J_b[0, c] + H[i, 1] * J_b[1, c] + H[i, 2] * J_b[2, c]
                + jlog[i, 0] * dJ_b[0, c] + jlog[i, 1] * dJ_b[1, c]
                + jlog[i, 2] * dJ_b[2, c]
            )


@njit
def task_rows(Q, V, with_velocity, ints, floats):
    """x, J (and J̇) of every row's task (module docstring), and the rows refused.

    Parameters
    ----------
    Q : ndarray, shape (B, nq)
    V : ndarray, shape (B, nv)
        Configurations and velocities; V is read only ``with_velocity``.
    with_velocity : bool
        Also compute J̇.
    ints, floats : ndarray
        :func:`pack` of the following, in this order: ``kind``, ``m``, ``nv``
        (``POSITION``, ``PLANAR_POSE`` or ``POSE``, the task
        dimension, the velocity coordinates); ``axes``, shape (B, 3, 3), each
        row's task axes (position: the first m rows; planar pose: the two axes
        of the plane; unused for a pose); ``normal``, shape (B, 2, 3), a planar
        pose's plane normal n and b = R_refᵀ n; ``reference_t``, shape
        (B, 3, 3), R_refᵀ of each row (planar pose and pose); ``max_angle``, the
        largest accepted rotation angle (rad); and ``joints``, ``axis``,
        ``placements``, ``frame``, ``frame_joint`` of
        :meth:`~cartesian_smc.numerics.kernels.chain.Chain.arrays`.

    Returns
    -------
    out : ndarray, shape (B (m + 2 m nv + 1),)
        X (B, m), J (B, m, nv), J̇ (B, m, nv; zeros without velocity) and each
        row's rotation angle (B,; zeros for a position task), one after the other.
    refused : int
        How many rows are beyond ``max_angle`` (their X, J, J̇ are NaN).
    """
    B = Q.shape[0]
    layout = unpack(ints, floats, B)
    m, nv, max_angle, nj = layout[1], layout[2], layout[5], layout[4].shape[1]
    out = np.zeros(B * (m + 2 * m * nv + 1))
    X = out[: B * m].reshape((B, m))
    J = out[B * m : B * m * (1 + nv)].reshape((B, m, nv))
    dJ = out[B * m * (1 + nv) : B * m * (1 + 2 * nv)].reshape((B, m, nv))
    angle = out[B * m * (1 + 2 * nv) :]
    work = scratch(nj, nv)
    refused = 0
    for b in range(B):
        angle[b] = row_task(b, Q[b], layout, work, X[b], J[b])
        if with_velocity:
            row_task_rate(b, V[b], layout, work, angle[b], dJ[b])
        elif not angle[b] <= max_angle:  # J̇ of a refused row is NaN as its x and J
            dJ[b] = np.nan
        if not angle[b] <= max_angle:
            refused += 1
    return out, refused
