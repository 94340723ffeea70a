"""Redundant arms (m < n): the null-space posture of every law (control/nullspace.py)."""

import numpy as np
import pytest

from cartesian_smc.control import OperationalSpace, SlidingModeCartesian
from cartesian_smc.control.gain_rules import default_gains
from cartesian_smc.control.nullspace import NullSpaceRows, Redundancy, redundancy_for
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
