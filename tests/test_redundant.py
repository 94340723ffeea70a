"""Redundant arms (m < n): the null-space posture of every law (control/nullspace.py)."""

import numpy as np
import pytest

from cartesian_smc.control import OperationalSpace, SlidingModeCartesian
from cartesian_smc.control.gain_rules import default_gains
from cartesian_smc.control.nullspace import NullSpaceRows, Redundancy, redundancy_for
from cartesian_smc.errors import SingularJacobianError
from cartesian_smc.model import load_robot
from cartesian_smc.numerics.generalised import GeneralisedInverse
from cartesian_smc.sim.simulator import simulate
from cartesian_smc.study import Scenario, build
from cartesian_smc.trajectory.orientation import ConstantOrientation
from cartesian_smc.trajectory.paths import SetPoint
from cartesian_smc.trajectory.pose import PoseTrajectory


@pytest.fixture(scope="module")
def panda_hold():
    """Panda (fingers locked) holding its home pose, and a start displaced in the null space."""
    panda = load_robot("panda")
    home = panda.home
    placement = panda.placement(home)
    robot = panda.with_reference(placement.rotation)
    hold = PoseTrajectory(SetPoint(placement.translation), ConstantOrientation(placement.rotation))
    null = np.linalg.svd(robot.jacobian(home))[2][-1]  # the one direction J leaves free
    return robot, hold, home, home + 0.3 * null


def test_the_generalised_inverse_is_a_right_inverse_and_its_projector_moves_no_task():
    xarm7 = load_robot("xarm7")
    q = xarm7.home
    robot = xarm7.with_reference(xarm7.placement(q).rotation)
    J = robot.jacobian(q)
    H = robot.inertia(q)
    for weight in (None, H):
        inverse = GeneralisedInverse(J, q, robot.rcond_min, weight=weight)
        b, y = np.arange(6.0), np.linspace(-1, 1, 7)
        np.testing.assert_allclose(J @ inverse.solve(b), b, atol=1e-12)
        np.testing.assert_allclose(J @ inverse.project(y), 0.0, atol=1e-12)
    # Khatib's projector: H N = Nᵀ H (the posture torque Nᵀ H a₀ is dynamically consistent)
    inverse = GeneralisedInverse(J, q, robot.rcond_min, weight=H)
    N = np.array([inverse.project(e) for e in np.eye(7)]).T
    np.testing.assert_allclose(H @ N, N.T @ H, atol=1e-12)


def _redundant_rows(name, rows=6, seed=0):
    """The robot, ``rows`` configurations near its home and there its Jacobians and inertias."""
    if name == "z1":  # its gripper joint unlocked (at 0): 7 joints, a 6-D task
        robot = load_robot(name, lock=())
        home = robot.home
    else:
        robot = load_robot(name)
        home = robot.home
        robot = robot.with_reference(robot.placement(home).rotation)
    assert robot.redundant
    rng = np.random.default_rng(seed)
    Q = home + 0.2 * rng.standard_normal((rows, robot.nq))
    J = np.array([robot.jacobian(q) for q in Q])
    H = np.array([robot.inertia(q) for q in Q])
    return robot, Q, J, H


@pytest.mark.parametrize("name", ["panda", "xarm7", "z1"])
def test_the_compiled_generalised_inverse_is_the_formula_and_a_row_is_a_batch_of_one(name):
    """(G1)–(G2) against NumPy's solves of the formula (weight I and H, damped and not)."""
    robot, Q, J, H = _redundant_rows(name)
    m, n = robot.m, robot.n
    rng = np.random.default_rng(1)
    b, y = rng.standard_normal((len(Q), m)), rng.standard_normal((len(Q), n))
    for weight in (None, H):
        for dls in (0.0, 0.05):
            inverse = GeneralisedInverse(J, Q, robot.rcond_min, weight=weight, damping=dls)
            assert inverse.failures == {}
            got = inverse.reference(b, y), inverse.solve(b), inverse.project(y)
            for r in range(len(Q)):
                W = np.eye(n) if weight is None else weight[r]
                WJT = np.linalg.solve(W, J[r].T)
                J_sharp = WJT @ np.linalg.inv(J[r] @ WJT + dls**2 * np.eye(m))
                N = np.eye(n) - J_sharp @ J[r]
                want = J_sharp @ b[r] + N @ y[r], J_sharp @ b[r], N @ y[r]
                one = GeneralisedInverse(J[r], Q[r], robot.rcond_min, weight=W if weight is not
                                         None else None, damping=dls)
                single = one.reference(b[r], y[r]), one.solve(b[r]), one.project(y[r])
                for g, w, s in zip(got, want, single, strict=True):
                    np.testing.assert_allclose(g[r], w, rtol=0, atol=1e-12)
                    assert np.array_equal(s, g[r])


def _with_singular_values(sigma, m=6, n=7, seed=2):
    """A (m, n) matrix with the singular values ``sigma``."""
    rng = np.random.default_rng(seed)
    U = np.linalg.qr(rng.standard_normal((m, m)))[0]
    V = np.linalg.qr(rng.standard_normal((n, n)))[0]
    return U @ np.diag(sigma) @ V[:m]


def test_the_rank_check_refuses_what_the_svd_refuses_row_by_row():
    """σ_min/σ_max just below and above rcond_min, exactly singular, non-finite; damped rows."""
    rcond_min = 1e-4
    spread = np.array([2.0, 1.0, 0.7, 0.3, 0.1, 1.0])
    rows = [_with_singular_values(spread * [1, 1, 1, 1, 1, s]) for s in
            (2e-4 * 0.999, 2e-4 * 1.001, 0.0, 1.0, 3e-4, 0.5)]  # σ_min/σ_max = s/2 for the small
    rows[3] = rows[3].copy()
    rows[3][0, 0] = np.nan
    J, Q = np.array(rows), np.zeros((6, 7))
    inverse = GeneralisedInverse(J, Q, rcond_min)
    assert sorted(inverse.failures) == [0, 2, 3]
    for r, error in inverse.failures.items():
        assert isinstance(error, SingularJacobianError)
        if r != 3:
            sigma = np.linalg.svd(J[r], compute_uv=False)
            assert error.sigma_min == pytest.approx(sigma[-1], abs=1e-15)
            assert error.rcond == pytest.approx(sigma[-1] / sigma[0], abs=1e-15)
            assert "smallest singular value" in str(error)
    out = inverse.reference(np.ones((6, 6)), np.ones((6, 7)))
    assert np.isnan(out[[0, 2, 3]]).all() and np.isfinite(out[[1, 4, 5]]).all()
    for r in range(6):  # a row alone is decided, and solved, as in the batch
        one = GeneralisedInverse(J[r], Q[r], rcond_min)
        assert bool(one.failures) == (r in inverse.failures)
        np.testing.assert_array_equal(one.reference(np.ones(6), np.ones(7)), out[r])
    damped = GeneralisedInverse(J, Q, rcond_min, damping=np.array([0.1, 0.1, 0.1, 0.1, 0, 0]))
    assert sorted(damped.failures) == [3]  # damping carries the singular rows; NaN is refused
    assert isinstance(damped.failures[3], ValueError)
    assert np.isfinite(damped.solve(np.ones((6, 6)))[[0, 1, 2, 4, 5]]).all()
    weight = np.array([np.eye(7), np.diag([1.0] * 6 + [-1.0])])  # the second not definite
    weighted = GeneralisedInverse(J[[1, 4]], Q[:2], rcond_min, weight=weight)
    assert list(weighted.failures) == [1]
    assert isinstance(weighted.failures[1], np.linalg.LinAlgError)


def test_the_rank_bound_is_below_the_squared_ratio_and_within_m_to_the_three_halves():
    from cartesian_smc.numerics.kernels.generalised import factor_generalised

    robot, Q, J, H = _redundant_rows("panda", rows=16)
    J = np.concatenate([J, [_with_singular_values(np.geomspace(1, 1e-3, 6))]])
    ones = np.ones(len(J))
    _, bound, undecided = factor_generalised(J, J, False, 0 * ones, 1e-4 * ones)
    sigma = np.linalg.svd(J, compute_uv=False)
    ratio2 = (sigma[:, -1] / sigma[:, 0]) ** 2
    assert len(undecided) == 0
    assert np.all(bound <= ratio2 * (1 + 1e-12)) and np.all(bound >= ratio2 / 6**1.5)


# Measured over t ≥ 5 s of a 10 s hold (dt = 2 ms) from 0.3 rad off the home in the null space:
# largest |q − home| (rad), largest |q − q(10 s)| (rad: the drift), largest task error (m, rad).
# OSC: 7.8e-11, 7.8e-11, 6.8e-15 (the exact model decouples the posture).  Case 2 is model-free
# (Theorem 2 covers no m < n), with the default rule's K_d = 100 s⁻¹ × Ĥ(home): gravity's
# null-space component holds the posture off the home: 0.0029, 1.6e-6, 1.2e-6 (with
# K_d = 30 s⁻¹ × Ĥ_ii: 0.0198, 0.0048, 0.0024).  Thresholds about 3× those (1e-6 where the
# measurement is rounding).
HOLDS = [("osc", 1e-6, 1e-6, 1e-6), ("case2", 0.009, 5e-6, 4e-6)]


@pytest.mark.parametrize("law, offset, drift, error", HOLDS)
def test_the_posture_converges_where_the_task_leaves_room_and_does_not_drift(
    panda_hold, law, offset, drift, error
):
    robot, hold, home, q0 = panda_hold
    if law == "osc":
        controller = OperationalSpace(robot, hold, 100.0, 20.0)
    else:
        K_d = default_gains("case2", robot, home)["K_d"]
        controller = SlidingModeCartesian(robot, hold, K_d, 30.0, 1.0, 20.0)
    assert controller.redundancy.posture.tolist() == home.tolist()  # default: the home
    r = simulate(robot, controller, hold, q0, duration=10.0, dt=2e-3)
    assert r.status == "complete"
    assert np.abs(r.q[0] - home).max() > 0.1  # it starts 0.3 rad off in the null space
    late = r.t >= 5.0
    assert np.abs(r.q[late] - home).max() < offset
    assert np.abs(r.q[late] - r.q[-1]).max() < drift
    assert np.abs(r.error[late]).max() < error


def test_the_task_error_does_not_depend_on_the_null_space_term():
    """OSC on the exact model: Δẍ + K_v Δẋ + K_p Δx = 0 whatever the posture task does."""
    true, controller, trajectory = built = build(
        Scenario("osc", robot="panda", duration=1.0, dynamic_error=0.0, kinematic_error=0.0)
    )
    runs = []
    for redundancy in ({}, {"stiffness": 400.0, "damping": 40.0,
                            "posture": true.home + 0.2}):
        osc = OperationalSpace(controller.estimate, trajectory, controller.K_p, controller.K_v,
                               redundancy=redundancy)
        runs.append(simulate(true, osc, trajectory, built.q0, duration=1.0, dt=1e-3))
    assert np.abs(runs[0].q - runs[1].q).max() > 0.01  # the null-space motions differ
    # measured 3.9e-12 (m, rad): rounding only
    np.testing.assert_allclose(runs[0].error, runs[1].error, atol=1e-9)


def test_a_square_arm_runs_its_exact_inverse_unless_damping_is_asked_for():
    ur5 = load_robot("ur5")
    assert redundancy_for(ur5) is None
    damped = redundancy_for(ur5, {"dls": 0.01})
    assert isinstance(damped, Redundancy) and damped.dls == 0.01
    with pytest.raises(ValueError, match="dls must be a finite number ≥ 0, got -1.0"):
        Redundancy(ur5.home, dls=-1)



def test_the_limit_avoidance_term_pushes_each_joint_toward_the_middle_of_its_range():
    panda = load_robot("panda")
    q = panda.home.copy()
    q[3] = -0.2  # joint 4 near its upper limit: range [−3.0718, −0.0698] rad
    avoiding = NullSpaceRows([redundancy_for(panda, {"limit_gain": 0.5})], [panda])
    plain = NullSpaceRows([redundancy_for(panda)], [panda])
    # (N1): the limit term k_lim (q − c)/h², c and h the middle and half-range of joint 4
    centre, half = (-3.0718 - 0.0698) / 2, (3.0718 - 0.0698) / 2
    term = avoiding.error(q) - plain.error(q)
    assert term[3] == pytest.approx(0.5 * (q[3] - centre) / half**2)
    assert avoiding.velocity(q)[3] < plain.velocity(q)[3] < 0  # away from the upper limit


def test_damped_least_squares_on_a_square_arm_changes_the_run_by_what_the_damping_costs():
    true, controller, trajectory = built = build(Scenario("case2", robot="ur5", duration=0.3))
    runs = {}
    for dls in (None, 0.0, 1e-3):
        law = SlidingModeCartesian(
            controller.estimate, trajectory, controller.K_d, controller.alpha,
            controller.gamma_p, controller.kappa,
            redundancy=None if dls is None else {"dls": dls},
        )
        runs[dls] = simulate(true, law, trajectory, built.q0, duration=0.3, dt=1e-3)
    exact, undamped, damped = (runs[k].error for k in (None, 0.0, 1e-3))
    # measured: λ = 0 through (G1) differs from the LU solve by rounding (2.9e-16);
    # λ = 1e-3 moves the error by 2.4e-6 (m, rad) at most over the first 0.3 s
    np.testing.assert_allclose(undamped, exact, atol=1e-12)
    assert 1e-8 < np.abs(damped - exact).max() < 1e-5
