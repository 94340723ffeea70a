"""Checked solves against a square task Jacobian.

The controllers invert J (Case 1) or its estimate Ĵ (Case 2) at every
evaluation, eqs. (7) and (11).  A plain solve returns garbage near a
singular configuration; here every factorisation is checked first.

The check is LAPACK's: the LU factors with partial pivoting that the solve
needs, and from them ``dgecon``'s estimate of the reciprocal 1-norm
condition number (Hager's method with Higham's refinements, no SVD per
step; a sufficient |det| bound accepts first when it can, which never
changes the decision), computed for every row of a batch by one compiled call
(:mod:`cartesian_smc.numerics.kernels.lu`; a single matrix is a batch of
one).  A Jacobian whose estimate falls below ``rcond_min`` (default
:data:`RCOND_MIN` = 1e-4, i.e. a condition number above 10⁴) is refused with
:class:`~cartesian_smc.errors.SingularJacobianError`; only then is an SVD
taken, to report the smallest singular value.

For the Table 1 arm, cond₁(J) ≈ 4/|sin q₂| away from the stretched and folded
poses, so the default refuses roughly |q₂| < 0.03° from q₂ = 0 or π.
"""

from __future__ import annotations

import numpy as np

from ..errors import SingularJacobianError
from .kernels.lu import factor_rows, solve_rows

__all__ = ["RCOND_MIN", "RowFactors", "refusal", "factor_checked", "lu_solve", "solve_checked"]

#: Default smallest accepted reciprocal condition number of a task Jacobian.
RCOND_MIN = 1e-4


def refusal(A, q, rcond: float, rcond_min: float, label: str = "J"):
    """The error of a refused square Jacobian: :class:`SingularJacobianError`, with σ_min.

    A matrix with a non-finite entry cannot be checked: a
    :class:`numpy.linalg.LinAlgError` naming it.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        The refused Jacobian (m/rad).
    q : ndarray, shape (nq,)
        Where it was evaluated (rad).
    rcond : float
        Its reciprocal condition number estimate.
    rcond_min : float
        The smallest accepted.
    label : str, optional
        Its name in the message.
    """
    if not np.isfinite(A).all():
        return np.linalg.LinAlgError(f"{label}(q) is not finite at q = {np.asarray(q).tolist()}")
    sigma_min = np.linalg.svd(A, compute_uv=False)[-1]
    return SingularJacobianError(q, sigma_min, rcond, rcond_min, label)


def factor_checked(A, q, rcond_min: float = RCOND_MIN, label: str = "J"):
    """LU-factor a square Jacobian, refusing it when it is ill-conditioned.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Square task Jacobian (m/rad).
    q : ndarray, shape (nq,)
        Configuration (rad) at which ``A`` was evaluated; only used in the error.
    rcond_min : float, optional
        Smallest accepted reciprocal 1-norm condition number.
    label : str, optional
        Name of the matrix in the error message (``"J"`` or ``"Ĵ"``).

    Returns
    -------
    RowFactors
        The accepted factors, to be passed to :func:`lu_solve`.

    Raises
    ------
    SingularJacobianError
        When ``A`` is exactly singular or its reciprocal condition number is
        below ``rcond_min``.
    numpy.linalg.LinAlgError
        When ``A`` has a non-finite entry.
    """
    factors = RowFactors(A, q, rcond_min, label)
    if factors.failures:
        raise factors.failures[0]
    return factors


def lu_solve(factors, b):
    """Solve ``A x = b`` with the factors of :func:`factor_checked`.

    Parameters
    ----------
    factors : RowFactors
        As returned by :func:`factor_checked`.
    b : ndarray, shape (n,)
        Right-hand side.

    Returns
    -------
    x : ndarray, shape (n,)
    """
    return factors.solve(b)


def solve_checked(A, b, q, rcond_min: float = RCOND_MIN, label: str = "J"):
    """Solve ``A x = b`` for a square Jacobian, refusing an ill-conditioned one.

    See :func:`factor_checked` for the parameters and the errors raised.
    """
    return lu_solve(factor_checked(A, q, rcond_min, label), b)


class RowFactors:
    """Checked square Jacobians, one per run of a batch, and solves against them.

    One compiled call factors and checks every row (module docstring); rows
    that fail are reported, not raised, so that one singular run does not stop
    the others, and their solutions are NaN.  A single matrix is a batch of
    one: a row's numbers do not depend on the batch it is in.

    Parameters
    ----------
    A : ndarray, shape (B, n, n) or (n, n)
        The Jacobians (m/rad), one per row, or one unbatched (a single run, row 0).
    Q : ndarray, shape (B, nq) or (nq,)
        The configurations at which they were evaluated (for the error messages).
    rcond_min : ndarray, shape (B,), or float
        Smallest accepted reciprocal condition number, per row.
    label : str, optional
        Name of the matrix in the error message.
    failed : dict, optional
        Rows that already failed before ``A`` (evaluating it, say): kept in
        ``failures`` before this check's own.

    Attributes
    ----------
    rcond : ndarray, shape (B,)
        Each row's reciprocal condition number estimate, or the sufficient
        lower bound that accepted it (:mod:`.kernels.lu`); 0 for a zero pivot,
        NaN for a non-finite matrix.
    failures : dict of int to Exception
        The rows refused (:class:`SingularJacobianError`) or that could not be
        checked (a non-finite matrix: :class:`numpy.linalg.LinAlgError`).
    """

    def __init__(self, A, Q, rcond_min, label: str = "J", failed=None):
        self._one = A.ndim == 2
        A3 = np.ascontiguousarray(A[None] if self._one else A, dtype=float)
        B, n = A3.shape[0], A3.shape[1]
        self._shape = (B, n)
        if isinstance(rcond_min, float) or np.ndim(rcond_min) == 0:
            limits = np.full(B, float(rcond_min))
        else:
            limits = np.ascontiguousarray(rcond_min, dtype=float)
        self._limits = limits
        self._factors, refused = factor_rows(A3, limits)
        self.rcond = self._factors[B * n * (n + 1) :]
        self.failures = dict(failed) if failed else {}
        if refused:
            Qs = Q[None] if self._one else Q
            for b in np.flatnonzero(~(self.rcond >= limits)).tolist():
                self.failures.setdefault(
                    b, refusal(A3[b], Qs[b], float(self.rcond[b]), float(limits[b]), label)
                )

    def solve(self, b):
        """A⁻¹ b per row, shape (B, n) (or (n,) unbatched); NaN in the rows that failed.

        Parameters
        ----------
        b : ndarray, shape (B, n) or (n,)
        """
        B, n = self._shape
        b2 = np.ascontiguousarray(b[None] if b.ndim == 1 else b, dtype=float)
        out = solve_rows(self._factors, B, n, self._limits, b2)
        if self.failures:  # the rows that failed before this check too
            out[list(self.failures)] = np.nan
        return out[0] if b.ndim == 1 else out
