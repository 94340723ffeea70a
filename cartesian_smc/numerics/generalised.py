"""Generalised inverses of a wide task Jacobian (m < n), weighted and optionally damped.

For a redundant arm the task Jacobian J (shape (m, n), m < n) has no
inverse.  With a symmetric positive definite weight W (shape (n, n); the
identity, or the inertia H for Khatib's dynamically consistent inverse J̄)
and a damping λ ≥ 0:

* J^# = W⁻¹Jᵀ (J W⁻¹ Jᵀ + λ² I)⁻¹                     (G1)
* N = I − J^# J                                      (G2)

With λ = 0, J J^# = I, J^# b is the W-weighted minimum-norm solution of
J q̇ = b, and N projects onto the null space of J (J N = 0): a joint motion
N y does not move the task.  With λ > 0 (damped least squares) J^# b
trades accuracy for a bounded norm near a singularity, and J N = λ² (J W⁻¹ Jᵀ
+ λ²I)⁻¹ J ≠ 0.  A square J with λ > 0 takes the same formula (N is then
not a projector and is not used).

Conditioning: an undamped wide J is refused when σ_min(J)/σ_max(J) < ``rcond_min``
(the 2-norm reciprocal condition number; square Jacobians are checked by
:mod:`.linalg`'s LU-based estimate instead).  The decision is the SVD's, taken
cheaply first: a compiled lower bound of (σ_min/σ_max)² from G = J Jᵀ,
1/(tr(G⁻¹) ‖G‖_F), accepts a row when it reaches rcond_min² (with a margin
for rounding, :data:`~.kernels.generalised.MARGIN`); it is within a factor
m^{3/2} of (σ_min/σ_max)², so only rows within that factor of the
threshold (or non-finite) take an SVD, which decides and gives the message its
σ_min.  With λ > 0 nothing is refused but non-finite matrices (row by row):
damping is what carries a run through a singular configuration.

The Cholesky factors of W and of the gram J W⁻¹ Jᵀ + λ² I (both symmetric
positive definite) and every solve against them are
:mod:`.kernels.generalised`'s compiled kernels over the batch; a single
Jacobian is a batch of one.  A weight that is not positive definite is
refused (:class:`numpy.linalg.LinAlgError`), and so is an undamped J whose
gram is not numerically positive definite.
"""

from __future__ import annotations

import numpy as np

from ..errors import SingularJacobianError
from .kernels.generalised import apply_generalised, factor_generalised
from .linalg import factor_checked, lu_solve

__all__ = ["GeneralisedInverse", "refusal", "solve_any"]


class GeneralisedInverse:
    """J^# of (G1) and N of (G2), one per row of a batch, with the failed rows reported.

    The factors, the rank bound and the solves are :mod:`.kernels.generalised`'s
    compiled kernels; a single Jacobian is a batch of one.

    Parameters
    ----------
    J : ndarray, shape (B, m, n) or (m, n)
        The Jacobians (m/rad; rad/rad on orientation rows).
    Q : ndarray, shape (B, nq) or (nq,)
        Where they were evaluated (for the messages).
    rcond_min : ndarray, shape (B,), or float
        Smallest accepted σ_min/σ_max (undamped rows only).
    label : str, optional
        Name of the matrix in the messages.
    failed : dict, optional
        Rows that failed before (kept in ``failures``).
    weight : ndarray, shape (B, n, n) or (n, n), optional
        W of (G1), symmetric positive definite; default the identity.
    damping : ndarray, shape (B,), or float, optional
        λ of (G1) (same unit as J), ≥ 0.

    Attributes
    ----------
    failures : dict of int to Exception
        The rows refused; their solutions are NaN.
    """

    def __init__(self, J, Q, rcond_min, label="J", failed=None, weight=None, damping=0.0):
        self._one = J.ndim == 2
        Js = np.ascontiguousarray(J[None] if self._one else J, dtype=float)
        B = len(Js)
        limits, lam = _per_row(rcond_min, B), _per_row(damping, B)
        weighted = weight is not None
        W = Js  # not read without a weight
        if weighted:
            W = np.ascontiguousarray(np.broadcast_to(weight, (B,) + weight.shape[-2:]), dtype=float)
        self._factors, bound, undecided = factor_generalised(Js, W, weighted, lam, limits)
        self.failures = dict(failed) if failed else {}
        if len(undecided):
            Qs = Q[None] if self._one else Q
            for b in undecided.tolist():
                if b not in self.failures:
                    error = refusal(Js[b], Qs[b], limits[b], lam[b], bound[b], label)
                    if error is not None:
                        self.failures[b] = error
        ok = np.ones(B, dtype=bool)
        if self.failures:
            ok[list(self.failures)] = False
        self._J, self._ok = Js, ok

    def reference(self, b, y):
        """J^# b + N y = y + J^# (b − J y) per row, (G1)–(G2): shape (B, n) (or (n,)).

        NaN in the rows that failed.

        Parameters
        ----------
        b : ndarray, shape (B, m) or (m,)
            Task-space vectors (m/s, rad/s, or their rates).
        y : ndarray, shape (B, n) or (n,)
            Joint-space vectors (rad/s, or their rates).
        """
        if self._one:
            b, y = b[None], y[None]
        b, y = np.ascontiguousarray(b), np.ascontiguousarray(y)
        out = apply_generalised(self._factors, self._J, self._ok, b, y)
        return out[0] if self._one else out

    def solve(self, b):
        """J^# b per row, (G1): shape (B, n) (or (n,)); NaN in the rows that failed."""
        return self.reference(b, np.zeros(b.shape[:-1] + (self._J.shape[-1],)))

    def project(self, y):
        """N y = y − J^# J y per row, (G2): shape (B, n) (or (n,))."""
        return self.reference(np.zeros(y.shape[:-1] + (self._J.shape[-2],)), y)


def _per_row(value, B):
    """``value`` (a float, or one per row) as a contiguous float array of shape (B,)."""
    a = np.asarray(value, dtype=float)
    return a if a.shape == (B,) and a.flags.c_contiguous else np.full(B, a)


def refusal(A, q, rcond_min, damping, bound, label):
    """The error of a row the bound did not accept, or None: the SVD's σ_min/σ_max decides.

    ``A`` (m, n) is the row's J at ``q``, ``bound`` its
    :func:`~.kernels.generalised.row_factor`'s; ``rcond_min`` and ``damping`` (λ) its own.

    A non-finite J, a weight that is not positive definite (``bound`` −inf)
    and an undamped gram that is not numerically positive definite (``bound``
    NaN: J numerically rank-deficient) are refused whatever ``rcond_min``.
    """
    if not np.isfinite(A).all():
        if damping != 0.0:
            return ValueError(f"{label} is not finite")
        return SingularJacobianError(q, np.nan, np.nan, rcond_min, label)
    if bound == -np.inf:
        return np.linalg.LinAlgError(f"the weight of {label}^# is not positive definite")
    if damping != 0.0:
        return None
    sigma = np.linalg.svd(A, compute_uv=False)
    with np.errstate(invalid="ignore"):
        rcond = sigma[-1] / sigma[0]  # NaN for J = 0
    if rcond >= rcond_min and not np.isnan(bound):
        return None
    return SingularJacobianError(q, float(sigma[-1]), float(rcond), rcond_min, label)


def solve_any(A, b, q, rcond_min: float, label: str = "J"):
    """A⁻¹ b for a square A (:func:`.linalg.factor_checked`), A^# b of (G1) (W = I, λ = 0)
    for a wide one; an ill-conditioned A raises :class:`SingularJacobianError`."""
    if A.shape[0] == A.shape[1]:
        return lu_solve(factor_checked(A, q, rcond_min, label), b)
    inverse = GeneralisedInverse(A, q, rcond_min, label)
    if inverse.failures:
        raise inverse.failures[0]
    return inverse.solve(b)
