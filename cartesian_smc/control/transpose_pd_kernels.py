"""The Jacobian-transpose PD compiled: one row's −Ĵᵀ (K_p Δx + K_v Δẋ), batched and staged.

u = −Ĵᵀ (K_p Δx + K_v Δẋ) + ĝ(q) (:mod:`.transpose_pd`): :func:`_row_torque`
is its first term, written once and called by

* :func:`transpose_torques`, the law of B rows at given measurements (the
  controller's ``torque`` and the Python closed loop, redundant arms
  included), ĝ added by Pinocchio after the call, and
* :func:`transpose_stage`, one RK4 stage of B closed loops: the stage's state,
  the plant's measurement (:mod:`cartesian_smc.numerics.kernels.stage_measure`),
  the model's Ĵ and the term; then Pinocchio's ĝ per row and
  :func:`~cartesian_smc.numerics.kernels.stage_measure.stage_torques` add ĝ,

so that the law the benchmark times is the law every run uses.
"""

from __future__ import annotations

import numpy as np

from ..numerics.kernels.cache import njit
from ..numerics.kernels.stage_measure import close_row, measure, stage_layouts
from ..numerics.kernels.stages import DONE, ORIENTATION, offsets, stage_state
from ..numerics.kernels.tasks import row_task, scratch, unpack

__all__ = ["transpose_torques", "transpose_stage"]


@njit(inline="always")
def _row_torque(x, xdot, x_d, xdot_d, r, gains, g, angle, max_angle, J, force, u, info, s):
    """u = −Ĵᵀ (K_p Δx + K_v Δẋ) into u (n,): the torque without ĝ.

    The references are row r of x_d, xdot_d (m,); ``gains[g : g + 2m]`` the
    row's (K_p, K_v) (a flat array and an offset: no view); J (m, n) the
    model's Ĵ at q, ``angle`` its rotation angle, refused beyond
    ``max_angle``; ``force`` (m,) scratch.  info[s : s + 2] gets (DONE, 0) or
    (ORIENTATION, the angle); u is NaN where refused.
    """
    m, n = x.shape[0], u.shape[0]
    info[s], info[s + 1] = DONE, 0.0
    if not angle <= max_angle:
        info[s], info[s + 1] = ORIENTATION, angle
        u[:] = np.nan
        return
    for i in range(m):  # K_p Δx + K_v Δẋ
        force[i] = (gains[g + i] * (x[i] - x_d[r, i])
                    + gains[g + m + i] * (xdot[i] - xdot_d[r, i]))
    for j in range(n):
        dot = 0.0
        for i in range(m):
            dot += force[i] * J[i, j]
        u[j] = -dot  # −Ĵᵀ (K_p Δx + K_v Δẋ)


@njit
def transpose_torques(Q, X, Xdot, x_d, xdot_d, gains, ints, floats):
    """−Ĵᵀ (K_p Δx + K_v Δẋ) of every row, with Ĵ and each row's status.

    Parameters
    ----------
    Q : ndarray, shape (B, nq)
        Joint positions (rad) (nq > n: continuous joints).
    X, Xdot : ndarray, shape (B, m)
        Measured task position (m, rad) and velocity.
    x_d, xdot_d : ndarray, shape (B, m) or (1, m)
        The desired task position and velocity, per row or one for all.
    gains : ndarray, shape (B, 2m)
        Per row K_p (N/m, N·m/rad) and K_v (N·s/m, N·m·s/rad).
    ints, floats : ndarray
        The models' task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).

    Returns
    -------
    ndarray, shape (B (n + m n + 2),)
        The torques without ĝ (B, n) (N·m, NaN where refused), Ĵ (B, m, n) and
        per row (status, value) (B, 2), one after the other.
    """
    B, m = X.shape
    layout = unpack(ints, floats, B)
    n = layout[2]
    out = np.empty(B * (n + m * n + 2))
    U = out[: B * n].reshape((B, n))
    J = out[B * n : B * (n + m * n)].reshape((B, m, n))
    e_info = B * (n + m * n)
    flat = gains.reshape(-1)
    work = scratch(layout[4].shape[1], n)
    x_hat, force = np.empty(m), np.empty(m)
    for b in range(B):
        r = b if x_d.shape[0] > 1 else 0
        angle = row_task(b, Q[b], layout, work, x_hat, J[b])
        _row_torque(X[b], Xdot[b], x_d, xdot_d, r, flat, b * 2 * m, angle, layout[5], J[b],
                    force, U[b], out, e_info + 2 * b)
    return out


@njit
def transpose_stage(constants, integers, shared_scratch, stage, t, h, S, work, references,
                    index):
    """One RK4 stage of B closed loops under the transpose PD, up to ĝ (module docstring).

    Parameters
    ----------
    constants, integers : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_constants` of the
        rows' gains (B, 2m) (as :func:`transpose_torques`'), an empty second
        block, and the plants' and the models' task arrays.
    shared_scratch : bool
        The plants' and the models' chains have one structure (one scratch serves both).
    stage : int
        0–3 (:func:`~cartesian_smc.numerics.kernels.stages.stage_state`).
    t, h : float
        The stage's time and the step (s); t is unused (the table's row holds its references).
    S : ndarray, shape (B, 2n)
        The rows' states (q, q̇) at the step's start.
    work : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_buffer`'s
        (:func:`~cartesian_smc.numerics.kernels.stage_measure.close_row`):
        the torques without ĝ go into its U.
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
    row = np.empty(width + 4 * m + n + m * n)  # a row's state, x, ẋ, x̂, force, u and J
    y, x, xdot = row[:width], row[width : width + m], row[width + m : width + 2 * m]
    x_hat, force = row[width + 2 * m : width + 3 * m], row[width + 3 * m : width + 4 * m]
    u = row[width + 4 * m : width + 4 * m + n]
    J = row[width + 4 * m + n :].reshape((m, n))
    q, v = y[:n], y[n : 2 * n]  # views made once: each costs per row
    failed = 0
    for b in range(B):
        stage_state(stage, h, S, work, b, n, y)
        angle = measure(b, q, v, plant, work_p, x, xdot, J)
        r = b if x_d.shape[0] > 1 else 0
        angle_e = row_task(first + b, q, layout, work_e, x_hat, J)  # the model's Ĵ replaces J
        _row_torque(x, xdot, x_d, xdot_d, r, constants, b * 2 * m, angle_e, layout[5], J, force,
                    u, work, e_info + 2 * b)
        failed += close_row(stage, work, B, width, b, q, v, x, xdot, u, angle, plant[5])
    return failed
