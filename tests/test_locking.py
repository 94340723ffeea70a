"""Locked joints (model/locking.py) and the robots that lock them by default."""

import numpy as np
import pytest

from cartesian_smc.errors import ModelError
from cartesian_smc.model import Robot, load_robot
from cartesian_smc.model.locking import parse_locks
from cartesian_smc.study import Scenario, run


def test_locks_parse_from_names_values_and_mappings():
    assert parse_locks(["a", "b=0.02"]) == {"a": None, "b": 0.02}
    assert parse_locks({"a": 1}) == {"a": 1.0}
    with pytest.raises(ModelError, match="'b' is locked twice"):
        parse_locks(["b", "b=1"])
    with pytest.raises(ModelError, match="position 'x' is not a number"):
        parse_locks(["a=x"])


def test_locked_fingers_leave_the_arm_and_stay_in_its_dynamics_and_view():
    full = Robot.from_example_robot_data("panda", "panda_hand_tcp", task="pose")
    fingers = ("panda_finger_joint1=0.02", "panda_finger_joint2=0.02")
    locked = Robot.from_example_robot_data("panda", "panda_hand_tcp", task="pose", locked=fingers)
    assert locked.n == 7 and locked.locked == {"panda_finger_joint1": 0.02,
                                               "panda_finger_joint2": 0.02}
    assert locked.joint_names == full.joint_names[:7]
    q = np.array([0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7])
    qf = np.r_[q, 0.02, 0.02]
    # the fingers' mass is carried: the gravity torques of the arm's joints are the full model's
    np.testing.assert_allclose(locked.gravity_torque(q), full.gravity_torque(qf)[:7], atol=1e-10)
    np.testing.assert_allclose(locked.placement(q).homogeneous, full.placement(qf).homogeneous,
                               atol=1e-12)
    names = {g.name for g in locked.visual_model().geometryObjects}
    assert any("finger" in n for n in names)  # the fingers are still drawn
    assert locked.with_parameter_error(0.5).locked == locked.locked


@pytest.mark.parametrize(
    "locked, match",
    [
        (["no_joint"], "no such joint .*panda_finger_joint1"),
        (["panda_finger_joint1=0.5"], r"outside its limits \[0, 0.04\]"),
    ],
)
def test_a_joint_that_cannot_be_locked_is_refused(locked, match):
    with pytest.raises(ModelError, match=match):
        Robot.from_example_robot_data("panda", "panda_hand_tcp", locked=locked)


def test_known_grippers_are_locked_by_default_and_ur3_is_a_ur3():
    z1 = load_robot("z1")
    assert z1.n == 6 and z1.locked == {"jointGripper": 0.0}
    assert load_robot("panda").n == 7 and load_robot("panda", lock=()).n == 9
    ur3 = load_robot("ur3")
    assert ur3.source.endswith("ur3_robot.urdf")
    # the UR3's upper arm is 0.24365 m long along z (the UR5's 0.425 m)
    elbow = ur3.model.jointPlacements[ur3.model.getJointId("elbow_joint")].translation
    assert elbow[2] == pytest.approx(0.24365)


def test_view_locks_the_joints_of_the_urdf_it_is_given():
    """`view --urdf panda.urdf --lock …` draws the arm the run locked (same fingerprint)."""
    from argparse import Namespace
    from pathlib import Path

    from cartesian_smc.cli.view import _robot

    panda = load_robot("panda")
    given = Namespace(urdf=Path(panda.source), frame="panda_hand_tcp", offset=None,
                      task="pose", lock=["panda_finger_joint1", "panda_finger_joint2"])
    robot = _robot(given, None)
    assert robot.n == 7 and robot.fingerprint == panda.fingerprint
    unlocked = _robot(Namespace(**{**vars(given), "lock": None}), None)
    assert unlocked.n == 9 and unlocked.fingerprint != panda.fingerprint
    with pytest.raises(ValueError, match="--lock panda_finger_joint1 needs --urdf"):
        _robot(Namespace(urdf=None, lock=["panda_finger_joint1"]), None)


@pytest.mark.parametrize("name, lock, joints", [
    ("z1", (), 7),  # the gripper unlocked: it takes its default lock's position
    ("panda", (), 9),
    ("panda", ("panda_joint7", "panda_finger_joint1", "panda_finger_joint2"), 6),
])
def test_a_known_robot_with_other_locks_takes_its_home_joint_by_joint(name, lock, joints):
    default = load_robot(name)
    robot = load_robot(name, lock=lock)
    assert robot.n == len(robot.home) == joints
    by_name = dict(zip(default.joint_names, default.home, strict=True)) | default.locked
    np.testing.assert_array_equal(robot.home, [by_name[j] for j in robot.joint_names])
    assert run(Scenario("case2", robot=name, lock=lock, duration=0.01)).status == "complete"
