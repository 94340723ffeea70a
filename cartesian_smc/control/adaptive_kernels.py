"""Case 1's law compiled: one row's eqs. (4), (7), its derivative, (9) and (10), batched and staged.

With Δx = x − x_d and Δẋ = ẋ − ẋ_d, the reference of a square J is
:func:`_row_reference`, the torque and the adaptation :func:`_row_torque`;
each is written once and called by

* :func:`adaptive_references` and :func:`adaptive_torques`, the law of B
  rows at given measurements (the controller's ``torque`` and the Python
  closed loop), Pinocchio's regressors between the two calls, and
* :func:`adaptive_stage` and :func:`adaptive_stage_torques`, one RK4 stage of
  B closed loops: the stage's state
  (:mod:`cartesian_smc.numerics.kernels.stages`), the plant's measurement
  x = f(q), ẋ = J q̇ on the true robot, the model's J and J̇, the reference;
  then Pinocchio's regressors Y_r per row; then u and Θ̂̇ into the stage's
  buffer, for Pinocchio's ABA.

so that the law the benchmark times is the law every run uses.  J and J̇ are
the model's task kernels (:mod:`cartesian_smc.numerics.kernels.tasks`), the
solves the checked LU of :mod:`cartesian_smc.numerics.kernels.lu`.  A
redundant arm's (N3)–(N4), and a damped inverse, stay in NumPy
(:mod:`.nullspace`): their rows take the Python loop, and
:func:`adaptive_torques` after it.
"""

from __future__ import annotations

import numpy as np

from ..numerics.kernels.cache import njit
from ..numerics.kernels.lu import row_factor, row_solve
from ..numerics.kernels.stage_measure import measure, stage_layouts
from ..numerics.kernels.stages import (
    DONE,
    ORIENTATION,
    PLANT_ORIENTATION,
    SINGULAR,
    offsets,
    stage_state,
)
from ..numerics.kernels.tasks import row_task, row_task_rate, scratch, unpack

__all__ = ["adaptive_references", "adaptive_torques", "adaptive_stage", "adaptive_stage_torques"]


@njit
def _reference_scratch(n, m):
    """Scratch of :func:`_row_reference`: J's LU (n, n), pivots, two vectors (n,), the
    model's x̂, Ẋ_r1 and Ẍ_r1 (m,), J and J̇ (m, n), each of one of three allocations."""
    vectors = np.empty(2 * n + 3 * m)
    matrices = np.empty((2, m, n))
    return (np.empty((n, n)), np.empty(n, dtype=np.int64), vectors[:n], vectors[n : 2 * n],
            vectors[2 * n : 2 * n + m], vectors[2 * n + m : 2 * n + 2 * m],
            vectors[2 * n + 2 * m :], matrices[0], matrices[1])


@njit(inline="always")
def _row_reference(x, xdot, v, x_d, xdot_d, xddot_d, r, gains, g, angle, max_angle, J, dJ,
                   LU, piv, u, sign, X_r, b, v_r, a_r, S_r, info, s):
    """A row's q̇_r (7), q̈_r (its derivative) and S_r (4) into v_r, a_r, S_r (n,).

    The references are row r of x_d, xdot_d, xddot_d (m,); the gains
    gains[g : g + m + 1] = (α₁ (m entries), rcond_min) (a flat array and an
    offset: no view); J, dJ (m, n) the model's J and J̇ at the row's (q, q̇)
    and ``angle`` its rotation angle, refused beyond ``max_angle``; LU, piv,
    u, sign are the LU's scratch, X_r and b (m,) Ẋ_r1 and Ẍ_r1 − J̇ q̇_r.
    info[s : s + 2] gets (status, value): DONE and J's rcond, SINGULAR and
    its rcond, or ORIENTATION and the angle; v_r, a_r and S_r are NaN where
    refused.
    """
    m = x.shape[0]
    for i in range(m):
        alpha = gains[g + i]
        X_r[i] = xdot_d[r, i] - alpha * (x[i] - x_d[r, i])  # Ẋ_r1 = ẋ_d − α₁Δx
        b[i] = xddot_d[r, i] - alpha * (xdot[i] - xdot_d[r, i])  # Ẍ_r1 = ẍ_d − α₁Δẋ
    info[s], info[s + 1] = DONE, angle
    if not angle <= max_angle:
        info[s] = ORIENTATION
    else:
        rcond = row_factor(J, LU, piv, u, sign, gains[g + m])
        info[s + 1] = rcond
        if not rcond >= gains[g + m]:
            info[s] = SINGULAR
    if info[s] != DONE:
        v_r[:] = np.nan
        a_r[:] = np.nan
        S_r[:] = np.nan
        return
    n = v.shape[0]
    row_solve(LU, piv, X_r, v_r)  # (7): q̇_r = J⁻¹ Ẋ_r1
    for i in range(m):  # Ẍ_r1 − J̇ q̇_r
        dot = 0.0
        for j in range(n):
            dot += dJ[i, j] * v_r[j]
        b[i] -= dot
    row_solve(LU, piv, b, a_r)  # derivative of (7): q̈_r = J⁻¹ (Ẍ_r1 − J̇ q̇_r)
    for i in range(n):
        S_r[i] = v[i] - v_r[i]  # (4): S_r1 = q̇ − q̇_r


@njit
def _row_torque(Y, theta, S_r, damping, d, u, zdot):
    """(9) u = Y_r Θ̂ − K_d1 S_r1 into u (n,) and (10) Θ̂̇ = −Γ Y_rᵀ S_r1 into zdot (p,).

    Y (n, p) is the row's Y_r, ``damping[d : d + n + p]`` its (−K_d1, −Γ)
    diagonals (a flat array and an offset).  A call, not inlined: a small
    function's reference counts on its arrays are pruned.
    """
    n, p = Y.shape
    for i in range(n):
        dot = 0.0
        for j in range(p):
            dot += Y[i, j] * theta[j]
        u[i] = dot + damping[d + i] * S_r[i]  # (9)
    for j in range(p):
        dot = 0.0
        for i in range(n):
            dot += S_r[i] * Y[i, j]
        zdot[j] = damping[d + n + j] * dot  # (10)


@njit
def adaptive_references(Q, V, X, Xdot, x_d, xdot_d, xddot_d, gains, ints, floats):
    """q̇_r (7), q̈_r and S_r (4) of every row of a square J, with J and each row's status.

    Parameters
    ----------
    Q, V : ndarray, shape (B, nq), (B, n)
        Joint positions (rad) and velocities (rad/s).
    X, Xdot : ndarray, shape (B, m)
        Measured task position (m, rad) and velocity.
    x_d, xdot_d, xddot_d : ndarray, shape (B, m) or (1, m)
        The desired task position, velocity and acceleration, per row or one for all.
    gains : ndarray, shape (B, m + 1)
        Per row α₁ (1/s, m entries) and the smallest accepted rcond of J.
    ints, floats : ndarray
        The models' task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).

    Returns
    -------
    ndarray, shape (B (3n + m n + 2),)
        q̇_r, q̈_r, S_r (B, n) each (NaN where refused), J (B, m, n) and per row
        (status, value) (B, 2) as :func:`_row_reference` gives them; one after
        the other.
    """
    B, n, m = Q.shape[0], V.shape[1], X.shape[1]
    layout = unpack(ints, floats, B)
    out = np.empty(B * (3 * n + m * n + 2))
    e0, e1, e2 = B * n, 2 * B * n, 3 * B * n
    e3 = e2 + B * m * n
    V_r, A_r, S_r = out[:e0].reshape((B, n)), out[e0:e1].reshape((B, n)), out[e1:e2].reshape((B, n))
    J = out[e2:e3].reshape((B, m, n))
    flat = gains.reshape(-1)
    work = scratch(layout[4].shape[1], n)
    LU, piv, u, sign, x_hat, X_r, b_r, _, dJ = _reference_scratch(n, m)
    for b in range(B):
        r = b if x_d.shape[0] > 1 else 0
        angle = row_task(b, Q[b], layout, work, x_hat, J[b])
        row_task_rate(b, V[b], layout, work, angle, dJ)
        _row_reference(X[b], Xdot[b], V[b], x_d, xdot_d, xddot_d, r, flat, b * (m + 1), angle,
                       layout[5], J[b], dJ, LU, piv, u, sign, X_r, b_r, V_r[b], A_r[b], S_r[b],
                       out, e3 + 2 * b)
    return out


@njit
def adaptive_torques(Y, Z, S_r, damping):
    """(9) and (10) of every row: U (B, n) and Θ̂̇ (B, p) one after the other, flat.

    Parameters
    ----------
    Y : ndarray, shape (B, n, p)
        The rows' Y_r (Pinocchio's, :func:`~cartesian_smc.model.dynamics.reference_regressors`).
    Z : ndarray, shape (B, p)
        Θ̂ of every row.
    S_r : ndarray, shape (B, n)
        S_r1 = q̇ − q̇_r (rad/s).
    damping : ndarray, shape (B, n + p)
        Per row the diagonals of −K_d1 (N·m·s/rad) and −Γ.
    """
    B, n, p = Y.shape
    out = np.empty(B * (n + p))
    U, Zdot = out[: B * n].reshape((B, n)), out[B * n :].reshape((B, p))
    flat = damping.reshape(-1)
    for b in range(B):
        _row_torque(Y[b], Z[b], S_r[b], flat, b * (n + p), U[b], Zdot[b])
    return out


@njit
def adaptive_stage(constants, integers, shared_scratch, stage, t, h, S, work, rows, references,
                   index):
    """One RK4 stage of B closed loops under Case 1's law, up to the regressors (module docstring).

    The batch's constants come first, so that a stage's call binds them once
    (``functools.partial``).

    Parameters
    ----------
    constants, integers : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_constants` of the
        rows' gains (B, m + 1) (as :func:`adaptive_references`'), their
        (−K_d1, −Γ) (B, n + p) and the plants' and the models' task arrays.
    shared_scratch : bool
        The plants' and the models' chains have one structure (one scratch serves both).
    stage : int
        0–3 (:func:`~cartesian_smc.numerics.kernels.stages.stage_state`).
    t, h : float
        The stage's time and the step (s); t is unused (the table's row holds its references).
    S : ndarray, shape (B, 2n + p)
        The rows' states (q, q̇, Θ̂) at the step's start.
    work : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_buffer`'s: the
        stage's q̇ goes into its K[stage], its q and q̇ into Q and V (the
        regressors' and ABA's), each row's (status, value) into its info and,
        at stage 0, the step's x and ẋ into its out.
    rows : ndarray, shape (B (3n + p),)
        q̇_r, q̈_r, S_r1 (B, n) and the stage's Θ̂ (B, p), one after the other:
        what the regressors and :func:`adaptive_stage_torques` read.
    references : ndarray, shape (N, 3, R, m)
        A table of x_d (m), ẋ_d (m/s) and ẍ_d (m/s²) (R = B rows, or 1 for all),
        such as :meth:`~.velocity_reference.SquareReference.references`'.
    index : int
        The table's row at the stage's time.

    Returns
    -------
    int
        How many rows failed (their info says why: PLANT_ORIENTATION and the
        angle where the plant's orientation was refused); their q̇_r, q̈_r and
        S_r1 are NaN.
    """
    B, width = S.shape
    x_d, xdot_d, xddot_d = references[index, 0], references[index, 1], references[index, 2]
    m = x_d.shape[1]
    n = integers[0]
    p = width - 2 * n
    e_Q, e_V, _, _, e_info, e_out = offsets(B, width, n)  # work read flat: no views
    plant, layout, first, work_p, work_e = stage_layouts(constants, integers, B, shared_scratch)
    LU, piv, u_lu, sign, x_hat, X_r, b_r, J, dJ = _reference_scratch(n, m)
    row = np.empty(width + 2 * m)  # a row's state, x and ẋ
    y, x, xdot = row[:width], row[width : width + m], row[width + m :]
    q, v, z = y[:n], y[n : 2 * n], y[2 * n :]  # views made once: each costs per row
    V_r = rows[: B * n].reshape((B, n))
    A_r = rows[B * n : 2 * B * n].reshape((B, n))
    S_r = rows[2 * B * n : 3 * B * n].reshape((B, n))
    e_Z = 3 * B * n
    failed = 0
    for b in range(B):
        stage_state(stage, h, S, work, b, n, y)
        angle = measure(b, q, v, plant, work_p, x, xdot, J)  # x = f(q), ẋ = J q̇ on the plant
        r = b if x_d.shape[0] > 1 else 0
        angle_e = row_task(first + b, q, layout, work_e, x_hat, J)  # the model's J replaces J
        row_task_rate(first + b, v, layout, work_e, angle_e, dJ)
        s = e_info + 2 * b  # the row's (status, value)
        _row_reference(x, xdot, v, x_d, xdot_d, xddot_d, r, constants, b * (m + 1), angle_e,
                       layout[5], J, dJ, LU, piv, u_lu, sign, X_r, b_r, V_r[b], A_r[b], S_r[b],
                       work, s)
        if not angle <= plant[5]:  # the plant's refusal is the row's (its x is NaN)
            work[s], work[s + 1] = PLANT_ORIENTATION, angle
        if work[s] != DONE:
            failed += 1
        k = (stage * B + b) * width  # K[stage, b]
        for i in range(n):
            work[e_Q + b * n + i], work[e_V + b * n + i] = q[i], v[i]
            work[k + i] = v[i]
        for i in range(p):
            rows[e_Z + b * p + i] = z[i]
        if stage == 0:
            o = e_out + b * (2 * m + n)  # out[b]
            for i in range(m):
                work[o + i], work[o + m + i] = x[i], xdot[i]
    return failed


@njit
def adaptive_stage_torques(constants, integers, stage, Y, work, rows):
    """The stage's u (9) and Θ̂̇ (10) of every row into ``work``, after :func:`adaptive_stage`.

    Parameters
    ----------
    constants, integers : ndarray
        :func:`adaptive_stage`'s.
    stage : int
        0–3.
    Y : ndarray, shape (B, n, p)
        The rows' Y_r at the stage's (q, q̇, q̇_r, q̈_r), Pinocchio's.
    work : ndarray
        :func:`adaptive_stage`'s buffer: u goes into its U (for ABA), Θ̂̇ into
        K[stage] and, at stage 0, u into its out.
    rows : ndarray
        :func:`adaptive_stage`'s: S_r1 and the stage's Θ̂.
    """
    B, n, p = Y.shape
    width = 2 * n + p
    e_damping = integers[1]
    _, _, e_U, _, _, e_out = offsets(B, width, n)
    size = (work.shape[0] - e_out) // B  # out's row: x, ẋ and u, 2m + n
    S_r = rows[2 * B * n : 3 * B * n].reshape((B, n))
    Z = rows[3 * B * n :].reshape((B, p))
    K = work[: 4 * B * width].reshape((4, B, width))
    U = work[e_U : e_U + B * n].reshape((B, n))
    for b in range(B):
        _row_torque(Y[b], Z[b], S_r[b], constants, e_damping + b * (n + p), U[b],
                    K[stage, b, 2 * n :])
        if stage == 0:
            o = e_out + (b + 1) * size - n  # out[b]'s u
            for i in range(n):
                work[o + i] = U[b, i]
