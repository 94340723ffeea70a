"""The null-space posture of (N1) and (N3) compiled, one row at a time and for a batch.

For joints whose coordinates are their velocities' (nq = nv), with q_p the
posture, ℓ = k_lim / h² per joint and c the middle of its range
(:mod:`.nullspace`):

* e = (q − q_p) + ℓ (q − c)          (N1)
* q̇₀ = −(K_n / D_n) e                (N3)

:func:`row_posture_velocity` is called by :func:`posture_velocities` (the
:class:`~.nullspace.NullSpaceRows` of every law) and by the stage kernels
(:func:`~.sliding_kernels.sliding_stage`), so that a row's q̇₀ is one function's.
"""

from __future__ import annotations

import numpy as np

from ..numerics.kernels.cache import njit

__all__ = ["row_posture_velocity", "posture_velocities"]


@njit
def row_posture_velocity(q, posture, limit, centre, rate, out):
    """q̇₀ of (N3) (rad/s) into ``out`` (n,), from q, q_p, ℓ and c (n,) and K_n / D_n (1/s)."""
    for i in range(q.shape[0]):
        e = (q[i] - posture[i]) + limit[i] * (q[i] - centre[i])  # (N1)
        out[i] = -rate * e  # (N3): q̇₀ = −(K_n / D_n) e


@njit
def posture_velocities(Q, posture, limit, centre, rate):
    """q̇₀ of (N3) per row, shape (B, n).

    Parameters
    ----------
    Q : ndarray, shape (B, n)
        Joint positions (rad, m).
    posture, limit, centre : ndarray, shape (B, n) or (1, n)
        q_p (rad, m), ℓ = k_lim / h² (dimensionless) and c (rad, m), per row or
        one for all rows.
    rate : ndarray, shape (B,) or (1,)
        K_n / D_n (1/s).
    """
    out = np.empty(Q.shape)
    for b in range(Q.shape[0]):
        r = b if posture.shape[0] > 1 else 0
        row_posture_velocity(Q[b], posture[r], limit[r], centre[r], rate[r], out[b])
    return out
