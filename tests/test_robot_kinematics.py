"""Task kinematics against finite differences and closed forms."""

import numpy as np
from conftest import random_states

from cartesian_smc import Robot, paper_arm

H = 1e-6


def _robots():
    return [
        paper_arm(),
        Robot.from_example_robot_data("double_pendulum", "link2", offset=(0.01, 0, 0.2)),
    ]


def test_jacobian_against_finite_differences():
    for robot in _robots():
        for q, _, _ in random_states(robot.n, seed=10):
            fd = np.column_stack(
                [
                    (robot.position(q + H * e) - robot.position(q - H * e)) / (2 * H)
                    for e in np.eye(robot.n)
                ]
            )
            np.testing.assert_allclose(robot.jacobian(q), fd, atol=1e-8)


def test_jacobian_dot_against_finite_differences():
    for robot in _robots():
        for q, v, _ in random_states(robot.n, seed=11):
            fd = (robot.jacobian(q + H * v) - robot.jacobian(q - H * v)) / (2 * H)
            np.testing.assert_allclose(robot.jacobian_dot(q, v), fd, atol=1e-7)
            np.testing.assert_allclose(
                robot.jacobian_dot_v(q, v), robot.jacobian_dot(q, v) @ v, atol=1e-12
            )
            np.testing.assert_allclose(robot.task_velocity(q, v), robot.jacobian(q) @ v, atol=1e-14)


def test_paper_arm_forward_kinematics_closed_form():
    arm, l1, l2 = paper_arm(), 0.5, 0.35
    for q, _, _ in random_states(2, seed=12):
        expected = [
            l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]),
            l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1]),
        ]
        np.testing.assert_allclose(arm.position(q), expected, atol=1e-14)


def test_solve_jacobian_inverts_J():
    arm = paper_arm()
    rng = np.random.default_rng(13)
    for q, _, _ in random_states(2, seed=13):
        if abs(np.sin(q[1])) < 0.05:
            continue
        b = rng.normal(size=2)
        np.testing.assert_allclose(arm.jacobian(q) @ arm.solve_jacobian(q, b), b, atol=1e-10)


def test_double_pendulum_moves_in_yz_plane():
    pendulum = Robot.from_example_robot_data("double_pendulum", "link2", offset=(0, 0, 0.2))
    assert pendulum.axis_names == "yz"
    np.testing.assert_allclose(pendulum.gravity, [0, 0, -9.80665])
    # the world x of the task point never changes: the yz task holds all the motion
    world_x = []
    for q, _, _ in random_states(2, seed=14):
        y_z = pendulum.position(q)
        p = pendulum.data.oMf[pendulum.frame_id].translation
        np.testing.assert_allclose(p[1:], y_z, atol=1e-15)
        world_x.append(p[0])
    assert np.ptp(world_x) < 1e-12
