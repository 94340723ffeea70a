"""Operational-space control compiled: one row's commanded joint acceleration, batched and staged.

With a square Ĵ (:mod:`.osc`), u = RNEÂ(q, q̇, q̈*) with

* ẍ* = ẍ_d − K_v Δẋ − K_p Δx                    (O2)
* q̈* = Ĵ⁻¹ (ẍ* − J̇̂ q̇)                          (O3) with Ĵᵀ Λ̂ = Ĥ Ĵ⁻¹

:func:`_row_acceleration` is q̈*, written once and called by

* :func:`osc_accelerations`, the law of B rows at given measurements (the
  controller's ``torque`` and the Python closed loop), Pinocchio's RNEA of
  the estimate after the call, and
* :func:`osc_stage`, one RK4 stage of B closed loops: the stage's state, the
  plant's measurement (:mod:`cartesian_smc.numerics.kernels.stage_measure`),
  the estimate's Ĵ and J̇̂ at q and q̈*; then Pinocchio's RNEA per row gives u
  (:func:`~cartesian_smc.numerics.kernels.stage_measure.stage_torques`),

so that the law the benchmark times is the law every run uses.  A redundant
arm's or a damped inverse's J̄ ((N5)–(N6)) is NumPy's.
"""

from __future__ import annotations

import numpy as np

from ..numerics.kernels.cache import njit
from ..numerics.kernels.lu import row_factor, row_solve
from ..numerics.kernels.stage_measure import close_row, measure, stage_layouts
from ..numerics.kernels.stages import DONE, ORIENTATION, SINGULAR, offsets, stage_state
from ..numerics.kernels.tasks import row_task, row_task_rate, scratch, unpack

__all__ = ["osc_accelerations", "osc_stage"]


@njit(inline="always")
def _row_acceleration(x, xdot, v, x_d, xdot_d, xddot_d, r, gains, g, angle, max_angle, J, dJ,
                      LU, piv, w, sign, b_task, a, info, s):
    """q̈* = Ĵ⁻¹ (ẍ* − J̇̂ q̇) (O2)–(O3) into a (n,); 1 if refused.

    The references are row r of x_d, xdot_d, xddot_d (m,); ``gains[g : g + 2m + 1]``
    the row's (K_p (1/s²), K_v (1/s), Ĵ's smallest rcond) (a flat array and an
    offset: no view); J, dJ (m, n) the estimate's Ĵ and J̇̂ at (q, q̇), ``angle``
    its rotation angle, refused beyond ``max_angle``; LU, piv, w, sign the LU's
    scratch, b_task (m,) ẍ* − J̇̂ q̇.  info[s : s + 2] gets (DONE, rcond),
    (ORIENTATION, the angle) or (SINGULAR, rcond); a is NaN where refused.
    """
    m, n = x.shape[0], v.shape[0]
    rcond_min = gains[g + 2 * m]
    info[s], info[s + 1] = DONE, angle
    if not angle <= max_angle:
        info[s] = ORIENTATION
    else:
        rcond = row_factor(J, LU, piv, w, sign, rcond_min)
        info[s + 1] = rcond
        if not rcond >= rcond_min:
            info[s] = SINGULAR
    if info[s] != DONE:
        a[:] = np.nan
        return 1
    for i in range(m):
        dot = 0.0
        for j in range(n):
            dot += dJ[i, j] * v[j]
        a_task = (xddot_d[r, i] - gains[g + m + i] * (xdot[i] - xdot_d[r, i])
                  - gains[g + i] * (x[i] - x_d[r, i]))  # (O2)
        b_task[i] = a_task - dot  # ẍ* − J̇̂ q̇
    row_solve(LU, piv, b_task, a)  # (O3): q̈* = Ĵ⁻¹ (ẍ* − J̇̂ q̇)
    return 0


@njit
def _scratch(n, m):
    """LU (n, n), pivots (n,), two vectors (n,), x̂ and b_task (m,), Ĵ and J̇̂ (m, n)."""
    vectors = np.empty(2 * n + 2 * m)
    matrices = np.empty((2, m, n))
    return (np.empty((n, n)), np.empty(n, dtype=np.int64), vectors[:n], vectors[n : 2 * n],
            vectors[2 * n : 2 * n + m], vectors[2 * n + m :], matrices[0], matrices[1])


@njit
def osc_accelerations(Q, V, X, Xdot, x_d, xdot_d, xddot_d, gains, ints, floats):
    """q̈* (O3) of every row of a square Ĵ, with Ĵ and each row's status.

    Parameters
    ----------
    Q, V : ndarray, shape (B, nq), (B, n)
        Joint positions (rad) and velocities (rad/s).
    X, Xdot : ndarray, shape (B, m)
        Measured task position (m, rad) and velocity.
    x_d, xdot_d, xddot_d : ndarray, shape (B, m) or (1, m)
        The desired task position, velocity and acceleration, per row or one for all.
    gains : ndarray, shape (B, 2m + 1)
        Per row K_p (1/s²), K_v (1/s) and Ĵ's smallest rcond.
    ints, floats : ndarray
        The estimates' task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).

    Returns
    -------
    ndarray, shape (B (n + m n + 2),)
        q̈* (B, n) (rad/s², NaN where refused), Ĵ (B, m, n) and per row
        (status, value) (B, 2), one after the other.
    """
    B, n = V.shape  # q may have more coordinates (nq > n: continuous joints)
    m = X.shape[1]
    layout = unpack(ints, floats, B)
    out = np.empty(B * (n + m * n + 2))
    A = out[: B * n].reshape((B, n))
    J = out[B * n : B * (n + m * n)].reshape((B, m, n))
    e_info = B * (n + m * n)
    flat = gains.reshape(-1)
    work = scratch(layout[4].shape[1], n)
    LU, piv, w, sign, x_hat, b_task, _, dJ = _scratch(n, m)
    for b in range(B):
        r = b if x_d.shape[0] > 1 else 0
        angle = row_task(b, Q[b], layout, work, x_hat, J[b])
        row_task_rate(b, V[b], layout, work, angle, dJ)
        _row_acceleration(X[b], Xdot[b], V[b], x_d, xdot_d, xddot_d, r, flat, b * (2 * m + 1),
                          angle, layout[5], J[b], dJ, LU, piv, w, sign, b_task, A[b], out,
                          e_info + 2 * b)
    return out


@njit
def osc_stage(constants, integers, shared_scratch, rows, stage, t, h, S, work, references,
              index):
    """One RK4 stage of B closed loops under operational-space control, up to RNEA.

    Parameters
    ----------
    constants, integers : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_constants` of the
        rows' gains (B, 2m + 1) (as :func:`osc_accelerations`'), an empty second
        block, and the plants' and the estimates' task arrays.
    shared_scratch : bool
        The plants' and the estimates' chains have one structure.
    rows : ndarray, shape (B, n)
        Gets the stage's q̈* of every row (RNEA's acceleration).
    stage : int
        0–3 (:func:`~cartesian_smc.numerics.kernels.stages.stage_state`).
    t, h : float
        The stage's time and the step (s); t is unused (the table's row holds its references).
    S : ndarray, shape (B, 2n)
        The rows' states (q, q̇) at the step's start.
    work : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_buffer`'s
        (:func:`~cartesian_smc.numerics.kernels.stage_measure.close_row`).
    references : ndarray, shape (N, 3, R, m)
        A table of x_d (m), ẋ_d (m/s) and ẍ_d (m/s²) (R = B rows, or 1 for all).
    index : int
        The table's row at the stage's time.

    Returns
    -------
    int
        How many rows failed (their info says why).
    """
    B, width = S.shape
    x_d, xdot_d, xddot_d = references[index, 0], references[index, 1], references[index, 2]
    m = x_d.shape[1]
    n = integers[0]
    plant, layout, first, work_p, work_e = stage_layouts(constants, integers, B, shared_scratch)
    e_info = offsets(B, width, n)[4]
    LU, piv, w, sign, x_hat, b_task, J, dJ = _scratch(n, m)
    row = np.empty(width + 2 * m + n)  # a row's state, x, ẋ and u (zero: RNEA's)
    y, x, xdot = row[:width], row[width : width + m], row[width + m : width + 2 * m]
    u = row[width + 2 * m :]
    u[:] = 0.0
    q, v = y[:n], y[n : 2 * n]  # views made once: each costs per row
    failed = 0
    for b in range(B):
        stage_state(stage, h, S, work, b, n, y)
        angle = measure(b, q, v, plant, work_p, x, xdot, J)
        r = b if x_d.shape[0] > 1 else 0
        angle_e = row_task(first + b, q, layout, work_e, x_hat, J)  # the estimate's Ĵ
        row_task_rate(first + b, v, layout, work_e, angle_e, dJ)
        _row_acceleration(x, xdot, v, x_d, xdot_d, xddot_d, r, constants, b * (2 * m + 1),
                          angle_e, layout[5], J, dJ, LU, piv, w, sign, b_task, rows[b], work,
                          e_info + 2 * b)
        failed += close_row(stage, work, B, width, b, q, v, x, xdot, u, angle, plant[5])
    return failed
