"""The checked solve: the compiled LU and rcond estimate against LAPACK's, refusals, batches."""

import numpy as np
import pytest
from scipy.linalg.lapack import dgecon, dgetrf, dlange

from cartesian_smc.errors import SingularJacobianError
from cartesian_smc.numerics.linalg import RowFactors, factor_checked, lu_solve


def true_rcond(A):
    """1 / (‖A‖₁ ‖A⁻¹‖₁) of each matrix."""
    norms = np.linalg.norm(A, 1, axis=(1, 2)) * np.linalg.norm(np.linalg.inv(A), 1, axis=(1, 2))
    return 1.0 / norms


def lapack_rcond(A):
    lu, _, info = dgetrf(A)
    return 0.0 if info else dgecon(lu, dlange("1", A), norm="1")[0]


def matrices(n, count=400, seed=0):
    """Seeded n×n matrices, 2-norm condition number log-uniform in [1, 1e8], any scale."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        U, _ = np.linalg.qr(rng.normal(size=(n, n)))
        V, _ = np.linalg.qr(rng.normal(size=(n, n)))
        sigma = np.geomspace(1.0, 10.0 ** -rng.uniform(0, 8), n)
        yield U @ np.diag(sigma) @ V.T * 10.0 ** rng.uniform(-3, 3)


@pytest.mark.parametrize("n", [1, 2, 3, 6, 7])
def test_rcond_is_dgecons(n):
    """The same Hager–Higham steps as dgecon: the same estimate up to rounding."""
    A = np.array(list(matrices(n)))
    got = RowFactors(A, np.zeros((len(A), n)), np.inf).rcond  # no bound accepts: estimates
    want = np.array([lapack_rcond(a) for a in A])
    np.testing.assert_allclose(got, want, rtol=1e-6)  # rounding at condition numbers ~1e8
    norm = np.linalg.norm(A, 1, axis=(1, 2))
    true = 1.0 / (norm * np.linalg.norm(np.linalg.inv(A), 1, axis=(1, 2)))
    assert np.all(got >= true * (1 - 1e-6)) and np.all(got <= 3 * n * true)  # within a factor


@pytest.mark.parametrize("n", [2, 3, 6])
@pytest.mark.parametrize("rcond_min", [1e-4, 1e-2])
def test_decision_is_dgecons_and_refusals_name_the_row(n, rcond_min):
    A = np.array(list(matrices(n)))
    Q = np.arange(len(A) * n, dtype=float).reshape(len(A), n)
    factors = RowFactors(A, Q, np.full(len(A), rcond_min), "Ĵ")
    accepted = np.array([lapack_rcond(a) >= rcond_min for a in A])
    assert 0.1 < accepted.mean() < 0.9  # both outcomes exercised
    assert sorted(factors.failures) == np.flatnonzero(~accepted).tolist()
    for b, exc in factors.failures.items():
        assert isinstance(exc, SingularJacobianError) and "Ĵ(q)" in str(exc)
        np.testing.assert_array_equal(exc.q, Q[b])
        assert exc.rcond == factors.rcond[b] < rcond_min
        np.testing.assert_allclose(exc.sigma_min, np.linalg.svd(A[b])[1][-1])
    x = factors.solve(np.ones((len(A), n)))
    assert np.isnan(x[~accepted]).all() and np.isfinite(x[accepted]).all()
    estimates = np.array([lapack_rcond(a) for a in A])
    # accepted by (B), |det A| (n − 1)^{(n−1)/2} / (n ‖A‖_F^n): a lower bound of the true rcond₁
    by_bound = factors.rcond < estimates * (1 - 1e-6)
    assert np.all(factors.rcond[by_bound] >= rcond_min)
    assert by_bound.any()
    assert np.all(factors.rcond[by_bound] <= true_rcond(A[by_bound]) * (1 + 1e-12))


@pytest.mark.parametrize("n", [2, 3, 6])
def test_solutions_are_lapacks_on_well_conditioned_matrices(n):
    rng = np.random.default_rng(3)
    A = rng.normal(size=(300, n, n)) + 3 * np.eye(n)
    b = rng.normal(size=(300, n))
    factors = RowFactors(A, np.zeros((300, n)), 1e-3)
    ok = np.array([lapack_rcond(a) > 1e-2 for a in A])
    assert ok.mean() > 0.9 and not set(factors.failures) & set(np.flatnonzero(ok).tolist())
    x, want = factors.solve(b)[ok], np.linalg.solve(A[ok], b[ok][..., None])[..., 0]
    scale = np.abs(want).max(axis=1, keepdims=True)
    assert np.max(np.abs(x - want) / scale) < 1e-12


def test_singular_and_non_finite_rows_are_refused_alone_and_rows_do_not_depend_on_the_batch():
    rng = np.random.default_rng(4)
    A = rng.normal(size=(5, 3, 3)) + 3 * np.eye(3)
    A[1] = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]]  # rank 2
    A[2] = 0.0  # zero
    A[3, 0, 0] = np.nan
    b = rng.normal(size=(5, 3))
    factors = RowFactors(A, np.zeros((5, 3)), 1e-4)
    assert sorted(factors.failures) == [1, 2, 3]
    assert factors.rcond[2] == 0.0 and np.isnan(factors.rcond[3])
    assert isinstance(factors.failures[1], SingularJacobianError)
    assert isinstance(factors.failures[3], np.linalg.LinAlgError)
    x = factors.solve(b)
    for row in (0, 4):  # one row alone: the same numbers, bit for bit
        one = RowFactors(A[row], np.zeros(3), 1e-4)
        np.testing.assert_array_equal(one.solve(b[row]), x[row])
        np.testing.assert_array_equal(lu_solve(factor_checked(A[row], np.zeros(3)), b[row]), x[row])
    with pytest.raises(SingularJacobianError, match="J"):
        factor_checked(A[1], np.zeros(3))


def test_earlier_failures_are_kept_first():
    A = np.array([np.eye(2), np.zeros((2, 2))])
    earlier = ValueError("evaluating it failed")
    factors = RowFactors(A, np.zeros((2, 2)), 1e-4, failed={1: earlier, 0: earlier})
    assert factors.failures[1] is earlier and factors.failures[0] is earlier
    assert np.isnan(factors.solve(np.ones((2, 2)))).all()
