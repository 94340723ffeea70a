"""Case 2's law compiled: one row's eqs. (12)–(14) and (17), for a batch and for an RK4 stage.

With Δx = x − x_d, Δẋ = ẋ − ẋ_d (x and ẋ measured), eq. (13) and the solve of
(12)/(14) are :func:`_row_law`, (17) is :func:`_row_damping`; each is written
once and called by

* :func:`sliding_law`, the law of B rows at given measurements (the
  controller's ``torque`` and the Python closed loop), and
* :func:`sliding_stage`, one RK4 stage of B closed loops: the stage's state
  (:mod:`cartesian_smc.numerics.kernels.stages`), the plant's measurement
  x = f(q), ẋ = J q̇ on the true robot, then the same two functions; Pinocchio's
  ABA gives q̈ between two stages.

so that the law the benchmark times is the law every run uses.  Ĵ is the
estimate's task kernel (:mod:`cartesian_smc.numerics.kernels.tasks`), the
solve the checked LU of :mod:`cartesian_smc.numerics.kernels.lu`.  A
redundant arm's (N3) q̇_r = Ĵ^# Ẋ_r2 + N q̇₀, or a damped Ĵ^# Ẋ_r2, is
:func:`_row_reference` in a stage, with the row functions of
:mod:`cartesian_smc.numerics.kernels.generalised` and
:mod:`.nullspace_kernels` that :func:`~.nullspace.reference_velocity` runs
on :func:`sliding_law`'s Ẋ_r2 and Ĵ; a row whose rank bound does not decide
is left UNDECIDED for the SVD.  At
t = t₀ = 0, S_e = 0 exactly (z(0) holds S_x(t₀), so sgn(S_e(t₀)) = 0 does
not hang on the last bit of S_x).
"""

from __future__ import annotations

import math

import numpy as np

from ..numerics.kernels.cache import njit
from ..numerics.kernels.generalised import accepted, generalised_scratch, row_apply
from ..numerics.kernels.generalised import row_factor as generalised_factor
from ..numerics.kernels.lu import row_factor, row_solve
from ..numerics.kernels.stage_measure import measure, stage_layouts
from ..numerics.kernels.stages import (
    DONE,
    ORIENTATION,
    PLANT_ORIENTATION,
    SINGULAR,
    UNDECIDED,
    offsets,
    stage_state,
)
from ..numerics.kernels.tasks import row_task, scratch, unpack
from .nullspace_kernels import row_posture_velocity

__all__ = [
    "surfaces", "sliding_law", "damping_rows", "sliding_stage", "DONE",
    "SINGULAR", "ORIENTATION", "PLANT_ORIENTATION", "UNDECIDED", "null_rows",
    "undecided_jacobians",
]

@njit(inline="always")
def _row_surface(t, x, xdot, z, x_d, xdot_d, r, alpha, a, kappa, S_e):
    """S_e = S_x − S_d of eq. (13) for one row into ``S_e`` (m,); 0 at t = 0.

    The references are row r of x_d, xdot_d and row a of alpha (indices, not
    views: a view costs two atomic reference counts per row).
    """
    m = x.shape[0]
    if t == 0.0:  # S_e(t₀) = S_x(t₀) − S_x(t₀) = 0 by construction, exactly
        S_e[:] = 0.0
        return
    decay = math.exp(-kappa * t)
    for i in range(m):
        # (13): S_x = Δẋ + α₂Δx
        S_x = (xdot[i] - xdot_d[r, i]) + alpha[a, i] * (x[i] - x_d[r, i])
        S_e[i] = S_x - z[m + i] * decay  # (13): S_e = S_x − S_x(t₀) e^{−κt}


@njit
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
        _row_surface(t[r], X[r], Xdot[r], Z[r], x_d, xdot_d, r, alpha, r, kappa[r], out[r])
    return out


@njit
def _lu_scratch(n, m):
    """Scratch of :func:`_row_law` (Ĵ's LU factors, pivots, two vectors) and the estimate's x̂.

    The three vectors are slices of one allocation (about 28 ns each saved).
    """
    vectors = np.empty(2 * n + m)
    return (np.empty((n, n)), np.empty(n, dtype=np.int64), vectors[:n], vectors[n : 2 * n],
            vectors[2 * n :])


@njit(inline="always")
def _row_law(t, x, xdot, z, x_d, xdot_d, r, alpha, a, gains, g, square, angle, max_angle, LU,
             piv, u, sign, zdot, S_e, X_r, v_r, J, info, s):
    """A row's σ̇ (into zdot (2m,)), S_e, Ẋ_r2 and q̇_r = Ĵ⁻¹ Ẋ_r2 (eqs. 12–14).

    The references are :func:`_row_surface`'s (rows r and a), the gains
    gains[g : g + m + 3] = (γ_p (m entries), κ, the sign's width, rcond_min)
    (flat arrays and offsets, here and in ``info``: no view, no reshape); J
    holds Ĵ and ``angle`` its rotation angle, from the estimate's
    :func:`~cartesian_smc.numerics.kernels.tasks.row_task` called by the
    caller (its tuples of arrays passed on through an inlined function would
    cost two atomic reference counts per array and row), refused beyond
    ``max_angle``; LU, piv, u, sign are :func:`_lu_scratch`'s.  info[s : s + 2]
    gets (status, value): DONE and Ĵ's rcond, SINGULAR and its rcond, or
    ORIENTATION and the rotation angle.  v_r is NaN where refused or not
    ``square``.
    """
    m = x.shape[0]
    _row_surface(t, x, xdot, z, x_d, xdot_d, r, alpha, a, gains[g + m], S_e)
    width = gains[g + m + 1]
    for i in range(m):
        e = S_e[i]
        zdot[i] = np.sign(e) if width == 0.0 else math.tanh(e / width)  # (13): σ̇
        zdot[m + i] = 0.0  # Ṡ_x(t₀) = 0
        # (13): Ẋ_r2 = ẋ_d − α₂Δx + S_d − γ_p σ, which is ẋ − S_e − γ_p σ since
        # S_e = ẋ − ẋ_d + α₂Δx − S_d
        X_r[i] = xdot[i] - e - gains[g + i] * z[i]
    v_r[:] = np.nan
    info[s], info[s + 1] = DONE, angle
    if not angle <= max_angle:
        info[s] = ORIENTATION
        return
    if not square:
        return
    rcond = row_factor(J, LU, piv, u, sign, gains[g + m + 2])
    info[s + 1] = rcond
    if not rcond >= gains[g + m + 2]:
        info[s] = SINGULAR
        return
    row_solve(LU, piv, X_r, v_r)  # (12), (14): q̇_r = Ĵ⁻¹ Ẋ_r2


@njit
def _reference_scratch(n, m):
    """Scratch of :func:`_row_reference`: W⁻¹Ĵᵀ (n, m), G_λ's factor (m, m), q̇₀ (n,), (m,)
    (views of one allocation) and :func:`generalised_scratch`'s."""
    e0 = n * m
    e1 = e0 + m * m
    e2 = e1 + n
    buffer = np.empty(e2 + m)
    return (buffer[:e0].reshape((n, m)), buffer[e0:e1].reshape((m, m)), buffer[e1:e2],
            buffer[e2:], generalised_scratch(m, n))


def null_rows(posture, limit, centre, rate, dls, m):
    """The ``null`` array of :func:`sliding_stage`, shape (B, 3n + 2 + m n).

    Per row q_p, ℓ = k_lim / h², c (n each, from (B, n) arrays), K_n / D_n and
    λ (from (B,) arrays), then room for Ĵ (m, n) of a row left UNDECIDED
    (:func:`undecided_jacobians`).
    """
    B, n = posture.shape
    out = np.zeros((B, 3 * n + 2 + m * n))
    out[:, :n], out[:, n : 2 * n], out[:, 2 * n : 3 * n] = posture, limit, centre
    out[:, 3 * n], out[:, 3 * n + 1] = rate, dls
    return out


def undecided_jacobians(null, m, n):
    """The Ĵ (B, m, n) :func:`sliding_stage` wrote into :func:`null_rows`'s array."""
    return null[:, 3 * n + 2 :].reshape(-1, m, n)


@njit(inline="always")
def _row_reference(q, J, X_r, rcond_min, null, general, v_r, info, s):
    """A row's q̇_r of (N3), Ĵ^# Ẋ_r2 + N q̇₀ (redundant: m < n), else the damped Ĵ^# Ẋ_r2.

    Ĵ^# and N are (G1)–(G2) with W = I and the row's λ, by the row functions
    of :mod:`cartesian_smc.numerics.kernels.generalised` (those of
    :class:`~cartesian_smc.numerics.generalised.GeneralisedInverse`), q̇₀ is
    :func:`~.nullspace_kernels.row_posture_velocity`'s.  ``null`` is the row's
    :func:`null_rows` (3n + 2 + m n,), ``general`` :func:`_reference_scratch`'s.
    A row whose rank bound is not accepted gets (UNDECIDED, bound) in
    info[s : s + 2] and its Ĵ in ``null``, for the SVD to decide; its v_r (n,) is the one
    it has if accepted (NaN where the factors are).
    """
    m, n = J.shape
    WJT, chol, y, z, work = general
    if m < n:  # q̇₀ of (N3)
        row_posture_velocity(q, null[:n], null[n : 2 * n], null[2 * n : 3 * n], null[3 * n], y)
    else:
        y[:] = 0.0
    bound = generalised_factor(J, J, False, null[3 * n + 1], WJT, chol, work)  # (G1), W = I
    if not accepted(bound, rcond_min):
        info[s], info[s + 1] = UNDECIDED, bound
        for i in range(m):
            for j in range(n):
                null[3 * n + 2 + i * n + j] = J[i, j]
    row_apply(WJT, chol, J, X_r, y, z, v_r)  # (N3): q̇_r = Ĵ^# Ẋ_r2 + N q̇₀


@njit
def _row_damping(minus_K_d, d, full, v, v_r, u):
    """(17): u = −K_d2 Ŝ_r2 with Ŝ_r2 = q̇ − q̇_r (12), −K_d2 (n, n) full or diagonal.

    −K_d2 is minus_K_d[d : d + n n], row-major (a flat array and an offset).
    A call, not inlined: a small function's reference counts on its arrays are
    pruned, an inlined one's cost two atomic counts per array and row.
    """
    n = v.shape[0]
    for i in range(n):
        if full:
            s = 0.0
            for j in range(n):
                s += minus_K_d[d + i * n + j] * (v[j] - v_r[j])
            u[i] = s
        else:
            u[i] = minus_K_d[d + i * n + i] * (v[i] - v_r[i])


@njit
def damping_rows(minus_K_d, full, V, V_r):
    """(17) of every row: U (B, n) from −K_d2 (B, n, n), q̇ and q̇_r (B, n)."""
    U = np.empty(V.shape)
    n = V.shape[1]
    flat = minus_K_d.reshape(-1)
    for b in range(V.shape[0]):
        _row_damping(flat, b * n * n, full, V[b], V_r[b], U[b])
    return U


@njit
def sliding_law(t, Q, V, X, Xdot, Z, x_d, xdot_d, alpha, gains, minus_K_d, full, square, ints,
                floats):
    """Eqs. (12), (13), (14) and, for a square Ĵ, (17) of every row.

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
    minus_K_d : ndarray, shape (B, n, n)
        −K_d2 (N·m·s/rad) per row; only its diagonal is read unless ``full``.
    full : bool
        Whether K_d2 is a full matrix.
    square : bool
        Solve Ĵ q̇_r = Ẋ_r2 and apply (17) (a square Ĵ without redundancy);
        else q̇_r and u are left to the caller (the (N3) of :mod:`.nullspace`
        and :func:`damping_rows`).
    ints, floats : ndarray
        The estimates' task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).

    Returns
    -------
    ndarray, shape (B (4m + 2n + m n + 2),)
        ż = (σ̇, 0) (B, 2m), S_e (B, m), Ẋ_r2 (B, m), q̇_r (B, n) and u (B, n)
        (NaN where refused or not ``square``), Ĵ (B, m, n) and per row
        (status, value) (B, 2) as :func:`_row_law` gives them; one after the other.
    """
    B, n, m = Q.shape[0], V.shape[1], X.shape[1]
    layout = unpack(ints, floats, B)
    out = np.empty(B * (4 * m + 2 * n + m * n + 2))
    e = np.cumsum(np.array([2 * m, m, m, n, n, m * n, 2]) * B)
    Zdot = out[: e[0]].reshape((B, 2 * m))
    S_e = out[e[0] : e[1]].reshape((B, m))
    X_r = out[e[1] : e[2]].reshape((B, m))
    V_r = out[e[2] : e[3]].reshape((B, n))
    U = out[e[3] : e[4]].reshape((B, n))
    J = out[e[4] : e[5]].reshape((B, m, n))
    flat_gains, flat_K_d = gains.reshape(-1), minus_K_d.reshape(-1)
    work = scratch(layout[4].shape[1], n)
    LU, piv, u, sign, x_hat = _lu_scratch(n, m)
    for b in range(B):
        r = b if x_d.shape[0] > 1 else 0
        a = b if alpha.shape[0] > 1 else 0
        angle = row_task(b, Q[b], layout, work, x_hat, J[b])
        _row_law(t, X[b], Xdot[b], Z[b], x_d, xdot_d, r, alpha, a, flat_gains, b * (m + 3),
                 square, angle, layout[5], LU, piv, u, sign, Zdot[b], S_e[b], X_r[b], V_r[b],
                 J[b], out, e[5] + 2 * b)
        if square:
            _row_damping(flat_K_d, b * n * n, full, V[b], V_r[b], U[b])
        else:
            U[b] = np.nan
    return out


@njit
def sliding_stage(constants, integers, full, shared_scratch, null, stage, t, h, S, work,
                  references, index):
    """One RK4 stage of B closed loops under Case 2's law (module docstring).

    The batch's constants come first, so that a stage's call binds them once
    (``functools.partial``).

    Parameters
    ----------
    constants, integers : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_constants` of the rows'
        gains, −K_d2 and the estimates' task arrays (as :func:`sliding_law`'s) and of
        the plants' task arrays (the true robots measured), or one layout of both.
    full : bool
        Whether K_d2 is a full matrix.
    shared_scratch : bool
        The plants' and the estimates' chains have one structure (one scratch serves both).
    null : ndarray, shape (B, 3n + 2 + m n), or None
        :func:`null_rows`'s: the rows' posture and λ for :func:`_row_reference`
        ((N3) for m < n, the damped inverse for m = n) and the Ĵ of the rows it
        leaves UNDECIDED; None for the exact inverse, q̇_r = Ĵ⁻¹ Ẋ_r2 by the
        checked LU (numba then prunes the (N3) branch: a kernel of its own).
    stage : int
        0–3 (:func:`~cartesian_smc.numerics.kernels.stages.stage_state`).
    t, h : float
        The stage's time and the step (s).
    S : ndarray, shape (B, 2n + 2m)
        The rows' states (q, q̇, z) at the step's start.
    work : ndarray
        :func:`~cartesian_smc.numerics.kernels.stages.stage_buffer`'s: the
        stage's derivative (q̇, ·, ż) goes into its K[stage], the stage's q,
        q̇ and u into its Q, V, U for ABA, each row's (status, value) into its
        info and, at stage 0, the step's outputs (x, ẋ, u) into its out.
    references : ndarray, shape (N, 3, R, m)
        A table of x_d (m), ẋ_d (m/s) and α₂ (1/s) (R = B rows, or 1 for all),
        such as :meth:`~.sliding._SlidingLaw.references`'s.
    index : int
        The table's row at the stage's time.

    Returns
    -------
    int
        How many rows failed or are UNDECIDED (their info says why:
        PLANT_ORIENTATION and the angle where the plant's orientation was
        refused); the failed rows' u is NaN, the UNDECIDED rows' the one
        they have if the SVD accepts Ĵ.
    """
    B, width = S.shape
    x_d, xdot_d, alpha = references[index, 0], references[index, 1], references[index, 2]
    m = x_d.shape[1]
    n, e_K = integers[0], integers[1]  # e_K: where −K_d2 starts in constants
    e_Q, e_V, e_U, _, e_info, e_out = offsets(B, width, n)  # work read flat: no views
    plant, layout, first, work_p, work_e = stage_layouts(constants, integers, B, shared_scratch)
    LU, piv, u_lu, sign, x_hat = _lu_scratch(n, m)
    if null is not None:
        general = _reference_scratch(n, m)
    row = np.empty(width + 2 * n + 6 * m + m * n)  # a row's vectors and J: one allocation
    y, u, v_r = row[:width], row[width : width + n], row[width + n : width + 2 * n]
    e = width + 2 * n
    x, xdot = row[e : e + m], row[e + m : e + 2 * m]
    S_e, X_r = row[e + 2 * m : e + 3 * m], row[e + 3 * m : e + 4 * m]
    zdot = row[e + 4 * m : e + 6 * m]
    J = row[e + 6 * m :].reshape((m, n))  # the plant's J, then (ẋ formed) the estimate's Ĵ
    q, v, z = y[:n], y[n : 2 * n], y[2 * n :]  # views made once: each costs per row
    failed = 0
    for b in range(B):
        stage_state(stage, h, S, work, b, n, y)
        angle = measure(b, q, v, plant, work_p, x, xdot, J)  # x = f(q), ẋ = J q̇ on the plant
        r = b if x_d.shape[0] > 1 else 0
        a = b if alpha.shape[0] > 1 else 0
        angle_e = row_task(first + b, q, layout, work_e, x_hat, J)  # the estimate's Ĵ replaces J
        g, s = b * (m + 3), e_info + 2 * b  # the row's gains and (status, value)
        _row_law(t, x, xdot, z, x_d, xdot_d, r, alpha, a, constants, g, null is None, angle_e,
                 layout[5], LU, piv, u_lu, sign, zdot, S_e, X_r, v_r, J, work, s)
        if null is not None:  # (N3), or the damped inverse (compiled only for them)
            if work[s] == DONE:
                _row_reference(q, J, X_r, constants[g + m + 2], null[b], general, v_r, work, s)
        _row_damping(constants, e_K + b * n * n, full, v, v_r, u)
        if not angle <= plant[5]:  # the plant's refusal is the row's (its x is NaN)
            work[s], work[s + 1] = PLANT_ORIENTATION, angle
            u[:] = np.nan
        if work[s] != DONE:
            failed += 1
        k = (stage * B + b) * width  # K[stage, b]
        for i in range(n):
            work[e_Q + b * n + i], work[e_V + b * n + i] = q[i], v[i]
            work[e_U + b * n + i], work[k + i] = u[i], v[i]
        for i in range(2 * m):
            work[k + 2 * n + i] = zdot[i]
        if stage == 0:
            o = e_out + b * (2 * m + n)  # out[b]
            for i in range(m):
                work[o + i], work[o + m + i] = x[i], xdot[i]
            for i in range(n):
                work[o + 2 * m + i] = u[i]
    return failed
