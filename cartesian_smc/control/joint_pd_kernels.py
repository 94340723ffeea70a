"""The joint PD on its IK-resolved reference compiled: one row's q̇_d and u, batched and staged.

With q_d the controller's state (:mod:`.joint_pd`), a square Ĵ and x̂ = f̂(q_d):

* q̇_d = Ĵ(q_d)⁻¹ (ẋ_d + k_ik (x_d − x̂))        (closed-loop inverse kinematics) :func:`_row_rate`
* u = K_p (q_d − q) + K_d (q̇_d − q̇) + ĝ(q)     (the PD without ĝ: :func:`_row_pd`)

each written once and called by

* :func:`joint_torques`, the law of B rows at given measurements (the
  controller's ``torque`` and the Python closed loop), ĝ added by Pinocchio
  after the call; :func:`joint_pd_torques` the PD alone, for the rows whose
  q̇_d is NumPy's (redundant arms, damped inverses, continuous joints);
* :func:`joint_stage`, one RK4 stage of B closed loops: the stage's state,
  the plant's measurement (:mod:`cartesian_smc.numerics.kernels.stage_measure`),
  the estimate at q_d, q̇_d (ż) and the PD; then Pinocchio's ĝ per row and
  :func:`~cartesian_smc.numerics.kernels.stage_measure.stage_torques` add ĝ,

so that the law the benchmark times is the law every run uses.
"""

from __future__ import annotations

import numpy as np

from ..numerics.kernels.cache import njit
from ..numerics.kernels.lu import row_factor, row_solve
from ..numerics.kernels.stage_measure import close_row, measure, stage_layouts
from ..numerics.kernels.stages import (
    DONE,
    ORIENTATION,
    SINGULAR,
    UNREACHED,
    offsets,
    stage_state,
)
from ..numerics.kernels.tasks import row_task, scratch, unpack

__all__ = ["joint_torques", "joint_pd_torques", "joint_stage"]


@njit
def _row_pd(error, qdot_d, v, gains, g, u):
    """u = K_p (q_d − q) + K_d (q̇_d − q̇) into u (n,), from error = q_d − q (rad).

    ``gains[g : g + 2n]`` is the row's (K_p (N·m/rad), K_d (N·m·s/rad)) (a flat
    array and an offset: no view).
    """
    n = u.shape[0]
    for i in range(n):
        u[i] = gains[g + i] * error[i] + gains[g + n + i] * (qdot_d[i] - v[i])


@njit(inline="always")
def _row_rate(q_d, x_hat, J, angle, max_angle, x_d, xdot_d, r, k_ik, rcond_min, LU, piv, w,
              sign, X_r, qdot_d, info, s):
    """q̇_d = Ĵ⁻¹ (ẋ_d + k_ik (x_d − x̂)) into qdot_d (n,); 1 if refused.

    x̂ (m,) and J (m, n) are the estimate's at q_d, ``angle`` its rotation
    angle, refused beyond ``max_angle``; the references row r of x_d and
    xdot_d; LU, piv, w, sign the LU's scratch, X_r (m,) the resolved rate's
    right-hand side.  info[s : s + 2] gets (DONE, rcond), (UNREACHED, NaN)
    where q_d is NaN (:mod:`.joint_pd`), (ORIENTATION, the angle) or
    (SINGULAR, rcond); qdot_d is NaN where refused.
    """
    info[s], info[s + 1] = DONE, angle
    if not q_d[0] == q_d[0]:  # no q_d(0): the estimate did not reach x_d(0)
        info[s], info[s + 1] = UNREACHED, np.nan
    elif not angle <= max_angle:
        info[s] = ORIENTATION
    else:
        rcond = row_factor(J, LU, piv, w, sign, rcond_min)
        info[s + 1] = rcond
        if not rcond >= rcond_min:
            info[s] = SINGULAR
    if info[s] != DONE:
        qdot_d[:] = np.nan
        return 1
    for i in range(x_hat.shape[0]):
        X_r[i] = xdot_d[r, i] + k_ik * (x_d[r, i] - x_hat[i])
    row_solve(LU, piv, X_r, qdot_d)  # resolved rate (CLIK)
    return 0


@njit
def _scratch(n, m):
    """LU (n, n), pivots (n,), three vectors (n,) and three (m,) and Ĵ (m, n)."""
    vectors = np.empty(3 * n + 3 * m)
    return (np.empty((n, n)), np.empty(n, dtype=np.int64), vectors[:n], vectors[n : 2 * n],
            vectors[2 * n : 3 * n], vectors[3 * n : 3 * n + m],
            vectors[3 * n + m : 3 * n + 2 * m], vectors[3 * n + 2 * m :], np.empty((m, n)))


@njit
def joint_torques(Q, V, Z, x_d, xdot_d, gains, ints, floats):
    """The PD without ĝ and q̇_d of every row of a square Ĵ, with each row's status.

    Parameters
    ----------
    Q, V : ndarray, shape (B, n)
        Joint positions (rad) and velocities (rad/s).
    Z : ndarray, shape (B, n)
        q_d of every row (rad; NaN where unreached).
    x_d, xdot_d : ndarray, shape (B, m) or (1, m)
        The desired task position and velocity, per row or one for all.
    gains : ndarray, shape (B, 2n + 2)
        Per row K_p (N·m/rad), K_d (N·m·s/rad), k_ik (1/s) and Ĵ's smallest rcond.
    ints, floats : ndarray
        The estimates' task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).

    Returns
    -------
    ndarray, shape (B (2n + 2),)
        The torques without ĝ (B, n) (N·m), q̇_d (B, n) (rad/s; both NaN where
        refused) and per row (status, value) (B, 2), one after the other.
    """
    B, n = Q.shape
    m = x_d.shape[1]
    layout = unpack(ints, floats, B)
    out = np.empty(B * (2 * n + 2))
    U, Qdot_d = out[: B * n].reshape((B, n)), out[B * n : 2 * B * n].reshape((B, n))
    flat = gains.reshape(-1)
    work = scratch(layout[4].shape[1], n)
    LU, piv, w, sign, error, x_hat, X_r, _, J = _scratch(n, m)
    for b in range(B):
        r = b if x_d.shape[0] > 1 else 0
        g = b * (2 * n + 2)
        angle = row_task(b, Z[b], layout, work, x_hat, J)  # the estimate at q_d
        _row_rate(Z[b], x_hat, J, angle, layout[5], x_d, xdot_d, r, flat[g + 2 * n],
                  flat[g + 2 * n + 1], LU, piv, w, sign, X_r, Qdot_d[b], out, 2 * B * n + 2 * b)
        for i in range(n):
            error[i] = Z[b, i] - Q[b, i]
        _row_pd(error, Qdot_d[b], V[b], flat, g, U[b])
    return out


@njit
def joint_pd_torques(E, Qdot_d, V, gains):
    """The PD without ĝ of every row from its error E = q_d ⊖ q (B, n, rad) and q̇_d (B, n).

    ``gains`` (B, 2n + 2) as :func:`joint_torques`'; returns U (B, n) (N·m).
    """
    B, n = V.shape
    U = np.empty((B, n))
    flat = gains.reshape(-1)
    for b in range(B):
        _row_pd(E[b], Qdot_d[b], V[b], flat, b * (2 * n + 2), U[b])
    return U


@njit
def joint_stage(constants, integers, shared_scratch, rows, stage, t, h, S, work, references,
                index):
    """One RK4 stage of B closed loops under the joint PD, up to ĝ (module docstring).

    Parameters
    ----------
    constants, integers : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_constants` of the
        rows' gains (B, 2n + 2) (as :func:`joint_torques`'), an empty second
        block, and the plants' and the estimates' task arrays.
    shared_scratch : bool
        The plants' and the estimates' chains have one structure.
    rows : ndarray, shape (B, n)
        Gets the stage's q_d of every row (the errors' configuration).
    stage : int
        0–3 (:func:`~cartesian_smc.numerics.kernels.stages.stage_state`).
    t, h : float
        The stage's time and the step (s); t is unused (the table's row holds its references).
    S : ndarray, shape (B, 3n)
        The rows' states (q, q̇, q_d) at the step's start.
    work : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_buffer`'s
        (:func:`~cartesian_smc.numerics.kernels.stage_measure.close_row`):
        the torques without ĝ go into its U, q̇_d into K[stage]'s ż.
    references : ndarray, shape (N, 3, R, m)
        A table of x_d (m), ẋ_d (m/s) and ẍ_d (R = B rows, or 1 for all).
    index : int
        The table's row at the stage's time.

    Returns
    -------
    int
        How many rows failed (their info says why).
    """
    B, width = S.shape
    x_d, xdot_d = references[index, 0], references[index, 1]
    m = x_d.shape[1]
    n = integers[0]
    plant, layout, first, work_p, work_e = stage_layouts(constants, integers, B, shared_scratch)
    e_info = offsets(B, width, n)[4]
    LU, piv, w, sign, error, x_hat, X_r, xdot, J = _scratch(n, m)
    row = np.empty(width + m + n)  # a row's state, x and u
    y, x, u = row[:width], row[width : width + m], row[width + m :]
    q, v, q_d = y[:n], y[n : 2 * n], y[2 * n :]  # views made once: each costs per row
    failed = 0
    for b in range(B):
        stage_state(stage, h, S, work, b, n, y)
        angle = measure(b, q, v, plant, work_p, x, xdot, J)
        r = b if x_d.shape[0] > 1 else 0
        g = b * (2 * n + 2)
        angle_e = row_task(first + b, q_d, layout, work_e, x_hat, J)  # the estimate at q_d
        k = (stage * B + b) * width + 2 * n  # K[stage, b]'s ż = q̇_d
        s = e_info + 2 * b
        _row_rate(q_d, x_hat, J, angle_e, layout[5], x_d, xdot_d, r, constants[g + 2 * n],
                  constants[g + 2 * n + 1], LU, piv, w, sign, X_r, work[k : k + n], work, s)
        for i in range(n):
            error[i] = q_d[i] - q[i]
            rows[b, i] = q_d[i]
        _row_pd(error, work[k : k + n], v, constants, g, u)
        failed += close_row(stage, work, B, width, b, q, v, x, xdot, u, angle, plant[5])
    return failed
