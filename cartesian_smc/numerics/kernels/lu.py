"""Checked LU factors of a batch of square matrices and solves against them, compiled.

For each row A (n × n):

* LU factors with partial pivoting, P A = L U (L unit lower, U upper; the
  row interchanges of LAPACK's ``dgetrf``, the first largest pivot);
* the reciprocal 1-norm condition number estimate of LAPACK's ``dgecon``,
  rcond = 1 / (‖A‖₁ · est), with est the estimate of ‖A⁻¹‖₁ = ‖U⁻¹ L⁻¹‖₁
  (the permutation does not change a 1-norm) by Hager's method with
  Higham's refinements, step for step LAPACK's ``dlacn2``: at most five
  iterations of x ← sgn(A⁻¹ x), e_j ← argmax |A⁻ᵀ x|, then the alternating
  vector xᵢ = (−1)ⁱ (1 + i/(n − 1)), whose 2‖A⁻¹ x‖₁ / 3n is kept when
  larger.  It never exceeds ‖A⁻¹‖₁, so rcond is an upper bound of the true
  1-norm reciprocal condition number (in practice within a factor of a few);
  a zero pivot gives rcond = 0, a non-finite matrix NaN.  Most Jacobians of
  a run are far from singular, and a cheaper sufficient test decides first:
  |det A| = σ_min ∏ᵢ₌₁ⁿ⁻¹ σᵢ with ∏ᵢ₌₁ⁿ⁻¹ σᵢ² ≤ (‖A‖_F² / (n − 1))ⁿ⁻¹ (the
  means of the other n − 1 squared singular values) gives
  σ_min ≥ |det A| ((n − 1) / ‖A‖_F²)^{(n−1)/2} (Yu and Gu's bound); with
  σ_max ≤ ‖A‖_F and rcond₁ ≥ rcond₂ / n::

      rcond₁ ≥ |det A| (n − 1)^{(n−1)/2} / (n ‖A‖_F^n)                        (B)

  |det A| being the product of the pivots.  When this lower bound already
  reaches the row's ``rcond_min``, so does the true rcond₁, hence the
  estimate (it bounds ‖A⁻¹‖₁ from below): the bound is returned and the
  estimate skipped, so the decision is always the one the estimate alone
  would take.  For the identity (B) is (n − 1)^{(n−1)/2} / n^{n/2+1}
  (1/8 at n = 2, 0.017 at n = 6): it accepts the 6-D Jacobians of a pose
  task away from singularities as well as the paper's 2 × 2;
* x = A⁻¹ b by the row interchanges, forward substitution with L and back
  substitution with U.

A row's numbers depend on that row alone.  Compiled once and cached on disk
(``cache=True``); the factor and solve of a row are inlined into their
callers (a call passing arrays costs more than a 2 × 2 solve), the
estimate, taken only when the bound does not accept, is compiled once.
"""

from __future__ import annotations

import numpy as np

from .cache import njit

__all__ = ["row_factor", "row_solve", "factor_rows", "solve_rows", "ITERATIONS"]

#: Hager–Higham iterations at most, LAPACK's ``ITMAX`` of ``dlacn2``.
ITERATIONS = 5


@njit
def _lu_solve_factors(LU, x, transposed):
    """x ← U⁻¹ L⁻¹ x, or (transposed) x ← L⁻ᵀ U⁻ᵀ x, in place (no row interchanges)."""
    n = LU.shape[0]
    if not transposed:
        for i in range(n):
            s = x[i]
            for k in range(i):
                s -= LU[i, k] * x[k]
            x[i] = s
        for i in range(n - 1, -1, -1):
            s = x[i]
            for k in range(i + 1, n):
                s -= LU[i, k] * x[k]
            x[i] = s / LU[i, i]
        return
    for i in range(n):
        s = x[i]
        for k in range(i):
            s -= LU[k, i] * x[k]
        x[i] = s / LU[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= LU[k, i] * x[k]
        x[i] = s


@njit
def _first_largest(x):
    """The index of the first entry of largest magnitude (BLAS ``idamax``)."""
    j, best = 0, abs(x[0])
    for i in range(1, x.shape[0]):
        if abs(x[i]) > best:
            j, best = i, abs(x[i])
    return j


@njit
def _inverse_norm(LU, x, sign):
    """‖A⁻¹‖₁ estimated from the LU factors (``dlacn2`` driven as ``dgecon`` drives it)."""
    n = LU.shape[0]
    for i in range(n):
        x[i] = 1.0 / n
    _lu_solve_factors(LU, x, False)
    if n == 1:
        return abs(x[0])
    est = 0.0
    for i in range(n):
        est += abs(x[i])
        sign[i] = 1.0 if x[i] >= 0.0 else -1.0
        x[i] = sign[i]
    _lu_solve_factors(LU, x, True)
    j = _first_largest(x)
    iteration = 2
    while True:
        for i in range(n):
            x[i] = 0.0
        x[j] = 1.0
        _lu_solve_factors(LU, x, False)
        old = est
        est = 0.0
        repeated = True
        for i in range(n):
            est += abs(x[i])
            if (1.0 if x[i] >= 0.0 else -1.0) != sign[i]:
                repeated = False
        if repeated or est <= old:
            break
        for i in range(n):
            sign[i] = 1.0 if x[i] >= 0.0 else -1.0
            x[i] = sign[i]
        _lu_solve_factors(LU, x, True)
        last = j
        j = _first_largest(x)
        if x[last] == abs(x[j]) or iteration >= ITERATIONS:
            break
        iteration += 1
    alternating = 1.0
    for i in range(n):
        x[i] = alternating * (1.0 + i / (n - 1))
        alternating = -alternating
    _lu_solve_factors(LU, x, False)
    total = 0.0
    for i in range(n):
        total += abs(x[i])
    return max(est, 2.0 * total / (3.0 * n))


@njit(inline="always")
def row_factor(A, LU, piv, x, sign, rcond_min):
    """LU factors of A into ``LU`` (n, n) and ``piv`` (n,); rcond returned (module docstring).

    ``x`` and ``sign`` (n,) are scratch.  rcond is the estimate, or the
    sufficient bound when it already reaches ``rcond_min``; 0 for a zero pivot
    (the factors are then not usable), NaN for a matrix with a non-finite entry.
    """
    n = A.shape[0]
    norm = 0.0  # ‖A‖₁, the largest column sum
    frobenius = 0.0
    for k in range(n):
        column = 0.0
        for i in range(n):
            LU[i, k] = A[i, k]
            column += abs(A[i, k])
            frobenius += A[i, k] * A[i, k]
        if not column <= norm:  # NaN propagates
            norm = column
    singular = False
    for k in range(n):
        p, best = k, abs(LU[k, k])
        for i in range(k + 1, n):
            if abs(LU[i, k]) > best:
                p, best = i, abs(LU[i, k])
        piv[k] = p
        if p != k:
            for c in range(n):
                LU[k, c], LU[p, c] = LU[p, c], LU[k, c]
        pivot = LU[k, k]
        if pivot == 0.0:
            singular = True
            continue
        for i in range(k + 1, n):
            LU[i, k] /= pivot
            f = LU[i, k]
            for c in range(k + 1, n):
                LU[i, c] -= f * LU[k, c]
    if norm != norm:
        return np.nan
    if singular or norm == 0.0:
        return 0.0
    det = 1.0
    for k in range(n):
        det *= LU[k, k]
    # (B): rcond₁ ≥ |det A| (n − 1)^{(n−1)/2} / (n ‖A‖_F^n)
    bound = abs(det) * (n - 1) ** (0.5 * (n - 1)) / (n * np.sqrt(frobenius) ** n)
    if bound >= rcond_min:
        return bound
    return (1.0 / _inverse_norm(LU, x, sign)) / norm


@njit(inline="always")
def row_solve(LU, piv, b, out):
    """x = A⁻¹ b into ``out`` (n,) from :func:`row_factor`'s factors."""
    n = LU.shape[0]
    for i in range(n):
        out[i] = b[i]
    for k in range(n):
        p = piv[k]
        if p != k:
            out[k], out[p] = out[p], out[k]
    _lu_solve_factors(LU, out, False)


@njit
def factor_rows(A, rcond_min):
    """:func:`row_factor` of every row: one buffer (LU (B, n, n), pivots (B, n), rcond (B,)).

    Parameters
    ----------
    A : ndarray, shape (B, n, n)
    rcond_min : ndarray, shape (B,)
        Each row's smallest accepted rcond (where the sufficient bound stops).

    Returns
    -------
    factors : ndarray, shape (B (n² + n + 1),)
        The factors, the pivots (as floats, exact) and the rcond estimates,
        one after the other, each C-ordered.
    refused : int
        How many rows have rcond < ``rcond_min`` (or NaN).
    """
    B, n = A.shape[0], A.shape[1]
    out = np.empty(B * (n * n + n + 1))
    LU = out[: B * n * n].reshape((B, n, n))
    piv = out[B * n * n : B * n * (n + 1)].reshape((B, n))
    rcond = out[B * n * (n + 1) :]
    pivots = np.empty(n, dtype=np.int64)
    x, sign = np.empty(n), np.empty(n)
    refused = 0
    for b in range(B):
        rcond[b] = row_factor(A[b], LU[b], pivots, x, sign, rcond_min[b])
        if not rcond[b] >= rcond_min[b]:
            refused += 1
        for i in range(n):
            piv[b, i] = pivots[i]
    return out, refused


@njit
def solve_rows(factors, B, n, rcond_min, b):
    """A⁻¹ b of every row from :func:`factor_rows`'s buffer; NaN in the rows it refused.

    Parameters
    ----------
    factors : ndarray
        :func:`factor_rows`'s buffer for B matrices n × n.
    B, n : int
    rcond_min : ndarray, shape (B,)
        What :func:`factor_rows` was given: a row with rcond below it is refused.
    b : ndarray, shape (B, n)

    Returns
    -------
    ndarray, shape (B, n)
    """
    LU = factors[: B * n * n].reshape((B, n, n))
    piv = factors[B * n * n : B * n * (n + 1)].reshape((B, n))
    rcond = factors[B * n * (n + 1) :]
    out = np.empty((B, n))
    pivots = np.empty(n, dtype=np.int64)
    for r in range(B):
        if not rcond[r] >= rcond_min[r]:
            out[r] = np.nan
            continue
        for i in range(n):
            pivots[i] = int(piv[r, i])
        row_solve(LU[r], pivots, b[r], out[r])
    return out
