"""The boundary-layer sliding mode's torque compiled: one row's (B3)–(B4), batched and staged.

(B1)–(B2) are Case 1's reference with λ for α₁
(:mod:`.adaptive_kernels`, :class:`~.velocity_reference.SquareReference`);
:func:`_row_torque` is (B3)–(B4) of one row from its Y_r, written once and called by

* :func:`boundary_torques`, the law of B rows at given measurements (the
  controller's ``torque`` and the Python closed loop, redundant arms
  included), and
* :func:`boundary_stage_torques`, one RK4 stage of B closed loops after
  :func:`~.adaptive_kernels.adaptive_stage` and Pinocchio's regressors: u
  into the stage's buffer, for Pinocchio's ABA,

so that the law the benchmark times is the law every run uses.
"""

from __future__ import annotations

import numpy as np

from ..numerics.kernels.cache import njit
from ..numerics.kernels.stages import offsets

__all__ = ["boundary_torques", "boundary_stage_torques"]


@njit
def _row_torque(Y, s, constants, d, u):
    """(B3) u = Ŷ_r Θ̂ − K_D s − k sat(s / Φ) with (B4) k = η + β |Ŷ_r Θ̂| into u (n,).

    Y (n, p) is the row's Y_r (N·m per parameter), s (n,) its sliding
    variable (rad/s), ``constants[d : d + n + p + 3]`` its (K_D (n, N·m·s/rad),
    Θ̂ (p), β, η (N·m), Φ (rad/s)) (a flat array and an offset: no view).
    A call, not inlined: a small function's reference counts on its arrays
    are pruned.
    """
    n, p = Y.shape
    beta, eta, phi = constants[d + n + p], constants[d + n + p + 1], constants[d + n + p + 2]
    for i in range(n):
        model = 0.0
        for j in range(p):
            model += Y[i, j] * constants[d + n + j]  # Ŷ_r Θ̂ = Ĥ q̈_r + Ĉ q̇_r + ĝ
        k = eta + beta * abs(model)  # (B4)
        saturated = min(max(s[i] / phi, -1.0), 1.0)  # sat(s / Φ)
        u[i] = model - constants[d + i] * s[i] - k * saturated  # (B3)


@njit
def boundary_torques(Y, S, constants):
    """(B3)–(B4) of every row: U (B, n, N·m).

    Parameters
    ----------
    Y : ndarray, shape (B, n, p)
        The rows' Ŷ_r (Pinocchio's, :func:`~cartesian_smc.model.dynamics.reference_regressors`).
    S : ndarray, shape (B, n)
        s = q̇ − q̇_r (rad/s), (B2).
    constants : ndarray, shape (B, n + p + 3)
        Per row K_D (N·m·s/rad), Θ̂, β, η (N·m) and Φ (rad/s).
    """
    B, n, p = Y.shape
    U = np.empty((B, n))
    flat = constants.reshape(-1)
    for b in range(B):
        _row_torque(Y[b], S[b], flat, b * (n + p + 3), U[b])
    return U


@njit
def boundary_stage_torques(constants, integers, stage, Y, work, rows):
    """The stage's u (B3)–(B4) of every row into ``work``, after
    :func:`~.adaptive_kernels.adaptive_stage` (no state: its z is empty).

    Parameters
    ----------
    constants, integers : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_constants` of the
        rows' (λ, rcond_min) (B, m + 1), their :func:`boundary_torques`
        constants (B, n + p + 3) and the plants' and the models' task arrays.
    stage : int
        0–3.
    Y : ndarray, shape (B, n, p)
        The rows' Ŷ_r at the stage's (q, q̇, q̇_r, q̈_r), Pinocchio's.
    work : ndarray
        The stage buffer: u goes into its U (for ABA) and, at stage 0, its out.
    rows : ndarray
        :func:`~.adaptive_kernels.adaptive_stage`'s: q̇_r, q̈_r and s (B, n) each.
    """
    B, n, p = Y.shape
    _, _, e_U, _, _, e_out = offsets(B, 2 * n, n)
    size = (work.shape[0] - e_out) // B  # out's row: x, ẋ and u, 2m + n
    S = rows[2 * B * n : 3 * B * n].reshape((B, n))
    U = work[e_U : e_U + B * n].reshape((B, n))
    for b in range(B):
        _row_torque(Y[b], S[b], constants, integers[1] + b * (n + p + 3), U[b])
        if stage == 0:
            o = e_out + (b + 1) * size - n  # out[b]'s u
            for i in range(n):
                work[o + i] = U[b, i]
