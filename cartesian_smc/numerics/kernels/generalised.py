"""Generalised inverses (G1)–(G2) of a batch of wide Jacobians and their rank check, compiled.

For each row J (m × n), a weight W (n × n, symmetric positive definite, or
the identity) and a damping λ ≥ 0 (:mod:`cartesian_smc.numerics.generalised`):

* W⁻¹Jᵀ, by W's Cholesky factors (one solve per column of Jᵀ);
* the Cholesky factors of the gram G_λ = J W⁻¹ Jᵀ + λ² I (m × m);
* for an undamped row, a lower bound of (σ_min(J)/σ_max(J))², from G = J Jᵀ
  (σᵢ(J)² are its eigenvalues μᵢ): 1/tr(G⁻¹) ≤ μ_min and μ_max ≤ ‖G‖_F give

      L = 1 / (tr(G⁻¹) ‖G‖_F) ≤ μ_min / μ_max = (σ_min / σ_max)²,

  within a factor m^{3/2} of it (tr(G⁻¹) ≤ m/μ_min, ‖G‖_F ≤ √m μ_max).
  tr(G⁻¹) = ‖L⁻¹‖_F² with G = L Lᵀ: L⁻¹ by forward substitution (G = G_λ when
  W = I and λ = 0, else factored apart).
  A row with L ≥ rcond_min² (with a margin for rounding) is accepted: its
  σ_min/σ_max reaches rcond_min.  The others are decided by the caller from an
  SVD (a row near a singularity, or a non-finite one: L is NaN);
* applying them: x = y + W⁻¹Jᵀ G_λ⁻¹ (b − J y), i.e. J^# b + N y of (G1)–(G2)
  in one pass (y = 0: J^# b; b = 0: N y).

Each is a row function (:func:`row_factor`, :func:`accepted`, :func:`row_apply`)
called by the batch kernels here and by the stage kernels of the laws
(:func:`cartesian_smc.control.sliding_kernels.sliding_stage`).  A row's numbers
depend on that row alone; a single Jacobian is a batch of one.  Compiled once
and cached on disk (``cache=True``).  Both matrices are symmetric positive
definite, so Cholesky rather than :mod:`.lu`'s LU: half the work, and half the
compile time (measured: 4.2 s against 8.6 s for the factor kernel with
:func:`.lu.row_factor` at load 6.4).
"""

from __future__ import annotations

import numpy as np

from .cache import njit

__all__ = [
    "MARGIN", "accepted", "generalised_scratch", "row_factor", "row_apply",
    "factor_generalised", "apply_generalised",
]

#: Relative margin on rcond_min² before the bound accepts a row: the rounding of G = J Jᵀ
#: and of tr(G⁻¹) near the threshold (relative ≈ m cond(G) ε ≈ 1e-7 at rcond_min = 1e-4)
#: stays far below it, so the bound never accepts a row the SVD would refuse.
MARGIN = 1e-3


@njit
def _cholesky(A, L):
    """L (lower, into ``L``) with A = L Lᵀ; False when a pivot is not > 0 (A not definite)."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:  # NaN included
            return False
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit
def _forward(L, x):
    """x ← L⁻¹ x in place."""
    for i in range(L.shape[0]):
        s = x[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]


@njit
def _inverse_trace(L, e):
    """tr((L Lᵀ)⁻¹) = ‖L⁻¹‖_F² for a lower triangular L (m, m); ``e`` (m,) is scratch.

    Column i of L⁻¹ by forward substitution from its row i (the rows above are
    0): the numbers of :func:`_forward` on the unit vector, without its zeros.
    """
    m = L.shape[0]
    trace = 0.0
    for i in range(m):
        e[i] = 1.0 / L[i, i]
        for j in range(i + 1, m):
            s = 0.0
            for k in range(i, j):
                s -= L[j, k] * e[k]
            e[j] = s / L[j, j]
        for j in range(i, m):
            trace += e[j] * e[j]
    return trace


@njit
def _cholesky_solve(L, x):
    """x ← (L Lᵀ)⁻¹ x in place."""
    _forward(L, x)
    for i in range(L.shape[0] - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, L.shape[0]):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]


@njit
def accepted(bound, rcond_min):
    """Whether a row's rank bound L accepts it: L ≥ rcond_min² (1 + :data:`MARGIN`) (NaN: no)."""
    return bound >= rcond_min * rcond_min * (1.0 + MARGIN)


@njit
def generalised_scratch(m, n):
    """Scratch of :func:`row_factor`: two (m, m) grams, W's factor (n, n), an n- and an m-vector.

    Views of one allocation (a stage kernel makes its scratch at every call).
    """
    e0 = m * m
    e1 = 2 * e0
    e2 = e1 + n * n
    e3 = e2 + n
    buffer = np.empty(e3 + m)
    return (buffer[:e0].reshape((m, m)), buffer[e0:e1].reshape((m, m)),
            buffer[e1:e2].reshape((n, n)), buffer[e2:e3], buffer[e3:])


@njit
def row_factor(A, W, weighted, damping, WJT, chol, scratch):
    """One row's factors of (G1) into ``WJT`` (n, m) and ``chol`` (m, m); its rank bound.

    Parameters
    ----------
    A : ndarray, shape (m, n)
        The Jacobian J (m/rad; rad/rad on orientation rows).
    W : ndarray, shape (n, n)
        The weight (not read unless ``weighted``; else W = I).
    weighted : bool
    damping : float
        λ (same unit as J), ≥ 0.
    WJT, chol : ndarray, shape (n, m), (m, m)
        Filled with W⁻¹Jᵀ and G_λ's lower Cholesky factor; NaN when J is not
        finite or G_λ or W not positive definite.
    scratch : tuple
        :func:`generalised_scratch`'s.

    Returns
    -------
    float
        L of the module docstring for an undamped row; +inf for a damped one;
        NaN when J is not finite or G_λ not numerically positive definite;
        −inf when W is not.
    """
    m, n = A.shape
    gram, check, WL, column, e = scratch
    bound = np.nan
    finite = True
    for i in range(m):
        for k in range(n):
            if not np.isfinite(A[i, k]):
                finite = False
    if finite and weighted:  # W⁻¹Jᵀ, column by column
        finite = _cholesky(W, WL)
        if not finite:
            bound = -np.inf
        else:
            for i in range(m):
                for k in range(n):
                    column[k] = A[i, k]
                _cholesky_solve(WL, column)
                for k in range(n):
                    WJT[k, i] = column[k]
    elif finite:
        for k in range(n):
            for i in range(m):
                WJT[k, i] = A[i, k]
    if finite:
        lam2 = damping * damping
        for i in range(m):  # G_λ = J W⁻¹Jᵀ + λ² I
            for j in range(m):
                s = 0.0
                for k in range(n):
                    s += A[i, k] * WJT[k, j]
                gram[i, j] = s + lam2 if i == j else s
        finite = _cholesky(gram, chol)
        bound = np.inf if finite else np.nan
    if finite and damping == 0.0:
        G = chol
        if weighted:  # G = J Jᵀ, factored apart
            for i in range(m):
                for j in range(m):
                    s = 0.0
                    for k in range(n):
                        s += A[i, k] * A[j, k]
                    gram[i, j] = s
            G = check
            if not _cholesky(gram, G):
                bound = np.nan
                G = None
        if G is not None:
            frobenius = 0.0
            for i in range(m):
                for j in range(m):
                    frobenius += gram[i, j] * gram[i, j]
            bound = 1.0 / (_inverse_trace(G, e) * np.sqrt(frobenius))
    if not finite:
        WJT[:] = np.nan
        chol[:] = np.nan
    return bound


@njit
def row_apply(WJT, chol, A, b, y, z, x):
    """x = y + W⁻¹Jᵀ G_λ⁻¹ (b − J y) of one row into ``x`` (n,): J^# b + N y of (G1)–(G2).

    ``WJT``, ``chol`` are :func:`row_factor`'s for ``A`` (m, n); b (m,), y (n,);
    ``z`` (m,) is scratch.
    """
    m, n = A.shape
    for i in range(m):
        s = b[i]
        for k in range(n):
            s -= A[i, k] * y[k]
        z[i] = s
    _cholesky_solve(chol, z)
    for k in range(n):
        s = 0.0
        for i in range(m):
            s += WJT[k, i] * z[i]
        x[k] = y[k] + s


@njit
def factor_generalised(J, W, weighted, damping, rcond_min):
    """The factors of (G1) for every row (:func:`row_factor`), and each undamped row's rank bound.

    Parameters
    ----------
    J : ndarray, shape (B, m, n)
        The Jacobians (m/rad; rad/rad on orientation rows).
    W : ndarray, shape (B, n, n)
        The weights (any shape (B, n, n) when ``weighted`` is False: not read).
    weighted : bool
        Whether W is given (else W = I).
    damping : ndarray, shape (B,)
        λ per row (same unit as J), ≥ 0.
    rcond_min : ndarray, shape (B,)
        Each row's smallest accepted σ_min/σ_max.

    Returns
    -------
    factors : ndarray, shape (B (n m + m²),)
        W⁻¹Jᵀ (B, n, m) and G_λ's Cholesky factors (B, m, m), one after the
        other, each C-ordered.
    bound : ndarray, shape (B,)
        :func:`row_factor`'s per row.
    undecided : ndarray of int64
        The rows the bound does not accept (:func:`accepted`), in order.
    """
    B, m, n = J.shape
    out = np.empty(B * (n * m + m * m))
    WJT = out[: B * n * m].reshape((B, n, m))
    chol = out[B * n * m :].reshape((B, m, m))
    bound = np.empty(B)
    scratch = generalised_scratch(m, n)
    undecided = np.empty(B, dtype=np.int64)
    count = 0
    for r in range(B):
        bound[r] = row_factor(J[r], W[r], weighted, damping[r], WJT[r], chol[r], scratch)
        if not accepted(bound[r], rcond_min[r]):
            undecided[count] = r
            count += 1
    return out, bound, undecided[:count]


@njit
def apply_generalised(factors, J, ok, b, y):
    """x = y + W⁻¹Jᵀ G_λ⁻¹ (b − J y) of every row (:func:`row_apply`); NaN where not ``ok``.

    Parameters
    ----------
    factors : ndarray
        :func:`factor_generalised`'s buffer for ``J``.
    J : ndarray, shape (B, m, n)
    ok : ndarray of bool, shape (B,)
        The rows accepted.
    b : ndarray, shape (B, m)
        Task-space right-hand sides (m/s, rad/s; or their rates).
    y : ndarray, shape (B, n)
        Joint-space vectors to project (rad/s; or their rates).

    Returns
    -------
    ndarray, shape (B, n)
    """
    B, m, n = J.shape
    WJT = factors[: B * n * m].reshape((B, n, m))
    chol = factors[B * n * m :].reshape((B, m, m))
    out = np.empty((B, n))
    z = np.empty(m)
    for r in range(B):
        if not ok[r]:
            out[r] = np.nan
            continue
        row_apply(WJT[r], chol[r], J[r], b[r], y[r], z, out[r])
    return out
