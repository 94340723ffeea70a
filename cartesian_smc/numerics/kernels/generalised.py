"""Generalised inverses (G1)–(G2) of a batch of wide Jacobians and their rank check, compiled.

For each row J (m × n), a weight W (n × n, symmetric positive definite, or
the identity) and a damping λ ≥ 0 (:mod:`cartesian_smc.numerics.generalised`):

* W⁻¹Jᵀ, by :mod:`.lu`'s LU factors of W (one solve per column of Jᵀ);
* the LU factors of the gram G_λ = J W⁻¹ Jᵀ + λ² I (m × m, :func:`.lu.row_factor`);
* for an undamped row, a lower bound of (σ_min(J)/σ_max(J))², from G = J Jᵀ
  (σᵢ(J)² are its eigenvalues μᵢ): 1/tr(G⁻¹) ≤ μ_min and μ_max ≤ ‖G‖_F give

      L = 1 / (tr(G⁻¹) ‖G‖_F) ≤ μ_min / μ_max = (σ_min / σ_max)²,

  within a factor m^{3/2} of it (tr(G⁻¹) ≤ m/μ_min, ‖G‖_F ≤ √m μ_max).
  tr(G⁻¹) takes m solves with G's LU factors (G = G_λ when W = I and λ = 0).
  A row with L ≥ rcond_min² (with a margin for rounding) is accepted: its
  σ_min/σ_max reaches rcond_min.  The others are decided by the caller from an
  SVD (a row near a singularity, or a non-finite one: L is NaN);
* applying them: x = y + W⁻¹Jᵀ G_λ⁻¹ (b − J y), i.e. J^# b + N y of (G1)–(G2)
  in one pass (y = 0: J^# b; b = 0: N y).

A row's numbers depend on that row alone; a single Jacobian is a batch of
one.  Compiled once and cached on disk (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .lu import row_factor, row_solve

__all__ = ["MARGIN", "factor_generalised", "apply_generalised"]

#: Relative margin on rcond_min² before the bound accepts a row: the rounding of G = J Jᵀ
#: and of tr(G⁻¹) near the threshold (relative ≈ m cond(G) ε ≈ 1e-7 at rcond_min = 1e-4)
#: stays far below it, so the bound never accepts a row the SVD would refuse.
MARGIN = 1e-3


@njit(cache=True)
def factor_generalised(J, W, weighted, damping, rcond_min):
    """The factors of (G1) for every row, and each undamped row's rank bound.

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
    factors : ndarray, shape (B (n m + m² + m),)
        W⁻¹Jᵀ (B, n, m), G_λ's LU factors (B, m, m) and pivots (B, m, as
        floats, exact), one after the other, each C-ordered.
    bound : ndarray, shape (B,)
        L of the module docstring for an undamped row (NaN when J is not
        finite), +inf for a damped finite one, NaN for a damped non-finite one.
    undecided : int
        How many rows have ``bound`` < rcond_min² (1 + :data:`MARGIN`), or NaN.
    """
    B, m, n = J.shape
    out = np.empty(B * (n * m + m * m + m))
    WJT = out[: B * n * m].reshape((B, n, m))
    LU = out[B * n * m : B * (n * m + m * m)].reshape((B, m, m))
    piv = out[B * (n * m + m * m) :].reshape((B, m))
    bound = np.empty(B)
    pivots = np.empty(m, dtype=np.int64)
    x, sign, e, col = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    gram = np.empty((m, m))
    WLU, wpiv = np.empty((n, n)), np.empty(n, dtype=np.int64)
    xn, signn, column = np.empty(n), np.empty(n), np.empty(n)
    check_LU = np.empty((m, m))
    undecided = 0
    for r in range(B):
        A = J[r]
        finite = True
        for i in range(m):
            for k in range(n):
                if not np.isfinite(A[i, k]):
                    finite = False
        if not finite:  # nothing to factor: the row is refused by the caller
            WJT[r] = np.nan
            LU[r] = np.nan
            piv[r] = 0.0
            bound[r] = np.nan
            undecided += 1
            continue
        if weighted:  # W⁻¹Jᵀ, column by column
            row_factor(W[r], WLU, wpiv, xn, signn, 0.0)
            for i in range(m):
                for k in range(n):
                    column[k] = A[i, k]
                row_solve(WLU, wpiv, column, xn)
                for k in range(n):
                    WJT[r, k, i] = xn[k]
        else:
            for k in range(n):
                for i in range(m):
                    WJT[r, k, i] = A[i, k]
        lam2 = damping[r] * damping[r]
        for i in range(m):  # G_λ = J W⁻¹Jᵀ + λ² I
            for j in range(m):
                s = 0.0
                for k in range(n):
                    s += A[i, k] * WJT[r, k, j]
                gram[i, j] = s + lam2 if i == j else s
        row_factor(gram, LU[r], pivots, x, sign, 0.0)
        for i in range(m):
            piv[r, i] = pivots[i]
        if damping[r] != 0.0:
            bound[r] = np.inf
            continue
        if weighted:  # G = J Jᵀ, factored apart
            for i in range(m):
                for j in range(m):
                    s = 0.0
                    for k in range(n):
                        s += A[i, k] * A[j, k]
                    gram[i, j] = s
            row_factor(gram, check_LU, pivots, x, sign, 0.0)
            G_LU = check_LU
        else:  # G = G_λ: its factors are LU[r]'s
            G_LU = LU[r]
        frobenius = 0.0
        for i in range(m):
            for j in range(m):
                frobenius += gram[i, j] * gram[i, j]
        trace = 0.0  # tr(G⁻¹) = Σᵢ eᵢᵀ G⁻¹ eᵢ
        for i in range(m):
            for j in range(m):
                e[j] = 0.0
            e[i] = 1.0
            row_solve(G_LU, pivots, e, col)
            trace += col[i]
        bound[r] = 1.0 / (trace * np.sqrt(frobenius))
        if not bound[r] >= rcond_min[r] * rcond_min[r] * (1.0 + MARGIN):
            undecided += 1
    return out, bound, undecided


@njit(cache=True)
def apply_generalised(factors, J, ok, b, y):
    """x = y + W⁻¹Jᵀ G_λ⁻¹ (b − J y) of every row: J^# b + N y of (G1)–(G2); NaN where not ``ok``.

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
    LU = factors[B * n * m : B * (n * m + m * m)].reshape((B, m, m))
    piv = factors[B * (n * m + m * m) :].reshape((B, m))
    out = np.empty((B, n))
    pivots = np.empty(m, dtype=np.int64)
    residual, z = np.empty(m), np.empty(m)
    for r in range(B):
        if not ok[r]:
            out[r] = np.nan
            continue
        for i in range(m):
            s = b[r, i]
            for k in range(n):
                s -= J[r, i, k] * y[r, k]
            residual[i] = s
            pivots[i] = int(piv[r, i])
        row_solve(LU[r], pivots, residual, z)
        for k in range(n):
            s = 0.0
            for i in range(m):
                s += WJT[r, k, i] * z[i]
            out[r, k] = y[r, k] + s
    return out
