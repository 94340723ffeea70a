"""The paper's controllers on other arms and tasks: closed loops, scenarios, files, CLI."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from test_view import scene_commands

from cartesian_smc import Robot
from cartesian_smc.cli import main
from cartesian_smc.errors import ModelError, WorkspaceError
from cartesian_smc.io.result import Result
from cartesian_smc.model.robots import home_configuration, load_robot
from cartesian_smc.study import Scenario, build, run
from cartesian_smc.study.metrics import error_norm, orientation_error, steady_window
from cartesian_smc.study.scenario_file import load_scenario, save_scenario
from cartesian_smc.view.result_view import ResultView


def _rms_mm(result):
    e = error_norm(result)[steady_window(result)]
    return 1e3 * np.sqrt(np.mean(e**2))


def _orientation_deg(result):
    return np.degrees(orientation_error(result)[steady_window(result)].max())


# Measured with the default scenario of each robot (a 5 cm circle about its home position,
# start at the centre, constant orientation, 3 s, default gains from the estimated robot):
# RMS position error over the last third (mm) and largest orientation error there (deg).
# Thresholds are about 3× those.
CLOSED_LOOPS = [
    # robot, controller, error, mm measured, deg measured
    ("double_pendulum", "case1", 0.0, 0.200, None),
    ("double_pendulum", "case2", 0.95, 0.000557, None),
    ("finger_edu", "case1", 0.0, 0.214, None),
    ("finger_edu", "case2", 0.95, 0.000475, None),
    ("ur5", "case1", 0.0, 0.118, 0.022),
    ("ur5", "case2", 0.95, 0.000443, 0.000107),
    ("ur10", "case1", 0.0, 0.062, 0.043),
    ("ur10", "case2", 0.95, 0.000469, 0.000158),
    ("kinova", "case1", 0.0, 0.041, 0.011),
    ("kinova", "case2", 0.95, 0.0354, 0.0144),
    ("planar_3r", "case1", 0.0, 0.080, 0.0507),  # planar pose: x, y and the angle about z
    ("planar_3r", "case2", 0.95, 0.00673, 0.00426),
]


@pytest.mark.parametrize("robot, controller, error, mm, deg", CLOSED_LOOPS)
def test_the_paper_controllers_track_on_other_arms(robot, controller, error, mm, deg):
    r = run(Scenario(controller, robot=robot, dynamic_error=error, kinematic_error=error))
    assert r.status == "complete"
    assert error_norm(r)[0] > 0.04  # it starts 5 cm from the circle
    assert _rms_mm(r) < 3 * mm
    if deg is not None:
        assert _orientation_deg(r) < 3 * deg
        angles = ["θz"] if robot == "planar_3r" else ["θx", "θy", "θz"]
        assert [c for c, unit in r.coordinates if unit == "rad"] == angles


def test_a_pose_trajectory_with_a_moving_orientation_is_tracked():
    s = Scenario("case2", robot="ur5", dynamic_error=0, kinematic_error=0,
                 trajectory={"kind": "figure_eight", "size": 0.05,
                             "orientation": {"kind": "axis", "amplitude": 0.3}})
    r = run(s)
    assert np.ptp(r.x_d[:, 3:]) > 0.5  # the orientation moves by ±0.3 rad
    assert _rms_mm(r) < 0.01 and _orientation_deg(r) < 0.05  # measured 0.0004 mm, 0.011°


def test_inverse_kinematics_starts_the_run_at_the_stated_offset():
    s = Scenario("case2", robot="ur5", start_offset=(0.0, 0.0, 0.03), duration=0.2)
    true, _, trajectory = built = build(s)
    x0 = true.position(built.q0)
    np.testing.assert_allclose(x0 - trajectory(0.0)[0], [0, 0, 0.03, 0, 0, 0], atol=1e-9)


def test_an_unreachable_start_says_how_close_inverse_kinematics_got():
    with pytest.raises(WorkspaceError, match="did not reach .* closest"):
        build(Scenario("case2", robot="ur5", start_offset=(3.0, 0.0, 0.0)))


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"robot": "paper", "task": "pose"}, "m = 6 .* n = 2 .* more task coordinates"),
        ({"robot": "iris", "frame": "iris__rotor_3", "task": "pose"},
         "'root_joint' of 'iris' is a JointModelFreeFlyer with 6 degrees of freedom"),
        ({"robot": "ur5", "frame": "no_such_frame"}, "unknown frame 'no_such_frame'.*tool0"),
        ({"robot": "no_such_robot"}, "unknown robot 'no_such_robot': .*, panda, .*ur5"),
        ({"robot": "ur5_gripper"}, "no default task frame: .*body frames: .*tool0"),
        ({"robot": "ur5", "gravity": "in_plane"}, "planar"),
        ({"robot": "double_pendulum", "trajectory": {"kind": "circle", "radius": 2.0}},
         "out of reach"),
        ({"robot": "ur5", "trajectory": {"kind": "circle",
                                         "orientation": {"kind": "axis", "amplitude": 3.1}}},
         "singular"),
    ],
)
def test_tasks_a_robot_cannot_have_are_refused_before_any_simulation(changes, match):
    with pytest.raises((ModelError, WorkspaceError, ValueError), match=match):
        build(Scenario("case2", **changes))


@pytest.mark.parametrize(
    "trajectory, match",
    [
        ({"kind": "spiral"}, "trajectory.kind: expected one of 'circle', 'line', "),
        ({"kind": "circle", "radius": 0.1, "radiuss": 2}, "trajectory.radiuss: unknown key"),
        ({"kind": "line", "orientation": {"kind": "wobble"}},
         "trajectory.orientation.kind: expected one of 'constant', 'axis', 'slerp'"),
    ],
)
def test_trajectory_specifications_are_checked(trajectory, match):
    with pytest.raises(ValueError, match=match):
        Scenario("case2", robot="ur5", trajectory=trajectory)


def test_a_scenario_round_trips_through_toml_and_repeats_its_run(tmp_path):
    s = Scenario("tbg", robot="finger_edu", dynamic_error=0.5, random_error=True, seed=3,
                 trajectory={"kind": "line", "displacement": [0.0, 0.02, 0.0], "duration": 0.5},
                 duration=0.6).replace(noise_q=1e-6)
    path = save_scenario(s, tmp_path / "s.toml")
    assert load_scenario(path) == s
    first = run(s)
    recorded = Result.load(first.save(tmp_path / "r.npz"))
    again = run(load_scenario(tmp_path / "r.npz"))  # the scenario the result recorded
    np.testing.assert_array_equal(first.x, again.x)
    np.testing.assert_array_equal(recorded.u, again.u)


def test_a_toml_key_the_scenario_does_not_know_is_named_with_its_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('controller = "case2"\nrobot = "ur5"\nduraton = 3.0\n')
    with pytest.raises(ValueError, match=r"bad.toml \(line 3\): duraton: unknown key"):
        load_scenario(path)
    path.write_text('controller = "case2"\n[trajectory]\nkind = "circle"\nradus = 0.1\n')
    with pytest.raises(ValueError, match=r"\(line 4\): trajectory.radus: unknown key"):
        load_scenario(path)
    path.write_text('controller = "case2"\nrobot = \n')
    with pytest.raises(ValueError, match="not valid TOML"):
        load_scenario(path)


def test_simulate_on_ur5_from_the_command_line_and_again_from_its_files(tmp_path, capsys):
    args = ["simulate", "--robot", "ur5", "--frame", "tool0", "--task", "pose",
            "--trajectory", "circle", "--center", "0.6", "0.18", "0.33", "--radius", "0.04",
            "--normal", "0", "0", "1", "--period", "3", "--controller", "case2",
            "--duration", "0.5", "--out", str(tmp_path / "a")]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "orientation RMS" in out
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["scenario"]["robot"] == "ur5" and len(summary["scenario"]["q0"]) == 6
    for source in ("scenario.toml", "summary.json", "case2.npz"):
        assert main(["simulate", "--scenario", str(tmp_path / "a" / source),
                     "--out", str(tmp_path / source)]) == 0
        again = Result.load(tmp_path / source / "case2.npz")
        np.testing.assert_array_equal(again.x, Result.load(tmp_path / "a" / "case2.npz").x)
    # view needs nothing but the result: the robot is rebuilt from what it recorded
    assert main(["view", str(tmp_path / "a" / "case2.npz"), "--html",
                 str(tmp_path / "ur5.html")]) == 0
    html = (tmp_path / "ur5.html").read_text()
    assert html.count("set_object") > 0 and len(html) > 5_000_000  # measured 9.9 MB: meshes


def test_describe_a_robot_lists_frames_limits_and_parameters(capsys):
    assert main(["describe", "--robot", "ur5"]) == 0
    out = capsys.readouterr().out
    assert "n = 6" in out and "tool0" in out and "effort" in out
    assert "shoulder_lift_joint" in out and "kg·m²" in out and "m·c_x" in out


def test_a_sweep_runs_on_another_robot(tmp_path, capsys):
    args = ["sweep", "--robot", "finger_edu", "--controller", "case2", "osc", "--vary",
            "param_error=0,0.95", "--duration", "0.5", "--workers", "1", "--no-progress",
            "--out", str(tmp_path)]
    assert main(args) == 0
    import pandas as pd

    rows = pd.read_csv(tmp_path / "rows.csv")
    assert len(rows) == 4 and (rows["status"] == "complete").all()


def _two_joint_urdf(folder, first, second, tip=(0.5, 0.0, 0.0)):
    """A 2-joint arm, joint 2 0.5 m along x from joint 1 and the tip at ``tip`` from joint 2.

    ``first`` and ``second`` are (type, axis), e.g. ("prismatic", "1 0 0").
    """
    inertia = 'ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"'
    joints = "".join(
        f'<joint name="j{k}" type="{kind}"><parent link="l{k - 1}"/><child link="l{k}"/>'
        f'<origin xyz="{0.5 * (k - 1)} 0 0"/><axis xyz="{axis}"/>'
        '<limit lower="-3" upper="3" effort="100" velocity="5"/></joint>'
        for k, (kind, axis) in enumerate((first, second), start=1)
    )
    links = "".join(
        f'<link name="l{k}"><inertial><origin xyz="0.25 0 0"/><mass value="{m}"/>'
        f"<inertia {inertia}/></inertial></link>"
        for k, m in ((1, 2.0), (2, 1.0))
    )
    tip_joint = (f'<joint name="j3" type="fixed"><parent link="l2"/><child link="tip"/>'
                 f'<origin xyz="{" ".join(map(str, tip))}"/></joint>')
    path = folder / f"arm_{first[0]}_{second[0]}_{abs(hash((first, second, tip)))}.urdf"
    path.write_text(f'<?xml version="1.0"?><robot name="two_joint"><link name="l0"/>{links}'
                    f'<link name="tip"/>{joints}{tip_joint}</robot>')
    return str(path)


@pytest.mark.parametrize(
    "first, second, axes",
    [
        (("prismatic", "1 0 0"), ("revolute", "0 0 1"), "xy"),  # a slider carrying an arm
        (("prismatic", "1 0 0"), ("revolute", "0 1 0"), "zx"),  # the same, moving in x-z
        (("revolute", "0 0 1"), ("revolute", "0 0 1"), "xy"),
        (("prismatic", "1 0 0"), ("prismatic", "0 1 0"), "xy"),  # a gantry
    ],
)
def test_the_plane_of_a_two_joint_arm_is_where_its_task_point_moves(tmp_path, first, second,
                                                                    axes):
    assert Robot.from_urdf(_two_joint_urdf(tmp_path, first, second), frame="tip").axis_names == axes


def test_a_two_joint_arm_that_does_not_move_in_a_world_plane_is_refused(tmp_path):
    tilted = _two_joint_urdf(tmp_path, ("revolute", "0 0 1"), ("revolute", "1 0 0"),
                             tip=(0.5, 0.0, 0.3))
    with pytest.raises(ModelError, match="does not move in one plane normal to a world axis"):
        Robot.from_urdf(tilted, frame="tip")
    on_axis = _two_joint_urdf(tmp_path, ("revolute", "0 0 1"), ("revolute", "0 0 1"))
    with pytest.raises(ModelError, match="moves along one line at most .* give an offset"):
        Robot.from_urdf(on_axis, frame="l2")  # joint 2's origin: only joint 1 moves it


# Measured on the slider carrying an arm (3 s default scenario): Case 1 exact, 0.0027 mm;
# Case 2 at +95 % error, 0.00029 mm.  Thresholds about 4× those.
@pytest.mark.parametrize("controller, error, limit_mm", [("case1", 0.0, 0.01),
                                                         ("case2", 0.95, 0.0012)])
def test_the_paper_controllers_track_on_an_arm_with_a_prismatic_joint(tmp_path, controller,
                                                                      error, limit_mm):
    path = _two_joint_urdf(tmp_path, ("prismatic", "1 0 0"), ("revolute", "0 0 1"))
    result = run(Scenario(controller, robot=path, frame="tip", dynamic_error=error,
                          kinematic_error=error))
    assert result.status == "complete" and _rms_mm(result) < limit_mm


def test_the_adaptive_jacobian_refuses_a_prismatic_joint_by_name(tmp_path):
    path = _two_joint_urdf(tmp_path, ("prismatic", "1 0 0"), ("revolute", "0 0 1"))
    refusal = r"needs revolute joints; 'two_joint' has j1 \(JointModelPX\)"
    with pytest.raises(ValueError, match=refusal):
        build(Scenario("adaptive_jacobian", robot=path, frame="tip"))


def test_compare_and_sweep_take_a_urdf_task_frame_from_the_command_line(tmp_path):
    pd = pytest.importorskip("pandas")
    path = _two_joint_urdf(tmp_path, ("prismatic", "1 0 0"), ("revolute", "0 0 1"))
    common = ["--robot", path, "--frame", "tip", "--duration", "0.3", "--workers", "1",
              "--no-progress"]
    assert main(["compare", *common, "--controllers", "case2", "osc", "--param-error", "0.5",
                 "--out", str(tmp_path / "c")]) == 0
    rows = pd.read_csv(tmp_path / "c" / "compare.csv")
    assert len(rows) == 2 and (rows["status"] == "complete").all()
    assert rows["cost_us"].notna().all()  # timed on the same task frame
    assert main(["sweep", *common, "--controller", "case2", "--vary", "param_error=0:0.5:2",
                 "--out", str(tmp_path / "s")]) == 0
    assert len(pd.read_csv(tmp_path / "s" / "rows.csv")) == 2


def test_a_urdf_arm_gets_the_same_gravity_from_load_robot_describe_and_a_scenario(tmp_path,
                                                                                   capsys):
    path = _two_joint_urdf(tmp_path, ("prismatic", "1 0 0"), ("revolute", "0 0 1"))  # in x-y
    loaded = load_robot(path, frame="tip")
    np.testing.assert_array_equal(loaded.gravity, [0.0, 0.0, -9.80665])  # "world", as documented
    np.testing.assert_array_equal(build(Scenario("case2", robot=path, frame="tip"))[0].gravity,
                                  loaded.gravity)
    assert main(["describe", "--robot", path, "--frame", "tip"]) == 0
    assert "gravity=[0.0, 0.0, -9.8066]" in capsys.readouterr().out


# Measured: the two-link arm above (links 0.5 m and 0.5 m) with its default scenario, Case 2
# at +95 %: 0.00049 mm (its home, joints at 1.2 rad, is the best conditioned of HOME_TRIALS;
# at 0.3 rad the default circle left its workspace).  Threshold about 4× that.
def test_a_urdf_arm_of_ones_own_runs_its_default_scenario(tmp_path):
    path = _two_joint_urdf(tmp_path, ("revolute", "0 0 1"), ("revolute", "0 0 1"))
    np.testing.assert_array_equal(home_configuration(path, load_robot(path, frame="tip")),
                                  [1.2, 1.2])
    result = run(Scenario("case2", robot=path, frame="tip"))
    assert result.status == "complete" and _rms_mm(result) < 0.002


@pytest.mark.parametrize("reference", ["package://my_arm_description/meshes/shoulder.stl",
                                       "../meshes/shoulder.stl"])
def test_the_meshes_of_a_description_package_are_found_and_drawn(tmp_path, reference):
    package = tmp_path / "my_arm_description"
    (package / "urdf").mkdir(parents=True)
    (package / "meshes").mkdir()
    ur5 = Path(load_robot("ur5").source).resolve().parents[1]  # ur_description
    shutil.copy(ur5 / "meshes" / "ur5" / "collision" / "shoulder.stl", package / "meshes")
    text = Path(_two_joint_urdf(tmp_path, ("revolute", "0 0 1"), ("revolute", "0 0 1"))).read_text()
    text = text.replace('<link name="l1"><inertial>',
                        f'<link name="l1"><visual><geometry><mesh filename="{reference}"/>'
                        "</geometry></visual><inertial>")
    urdf = package / "urdf" / "arm.urdf"
    urdf.write_text(text)
    result = run(Scenario("case2", robot=str(urdf), frame="tip", duration=0.1))
    meshes = [c for c in scene_commands(ResultView(result).html()) if c["type"] == "set_object"
              and c["path"].endswith("visuals/l1_0")]
    (geometry,) = meshes[0]["object"]["geometries"]  # the STL's triangles, baked
    drawn = np.frombuffer(geometry["data"]["attributes"]["position"]["array"].data, np.float32)
    stl = trimesh.load(package / "meshes" / "shoulder.stl", force="mesh")
    np.testing.assert_allclose(drawn.reshape(-1, 3).min(0), stl.bounds[0], atol=1e-6)
    np.testing.assert_allclose(drawn.reshape(-1, 3).max(0), stl.bounds[1], atol=1e-6)


def test_an_example_robot_data_urdf_loaded_by_its_path_finds_its_package_meshes():
    # ur5_robot.urdf names package://example-robot-data/..., four folders above the file
    by_path = Robot.from_urdf(load_robot("ur5").source, frame="tool0", task="pose")
    meshes = [g.meshPath for g in by_path.visual_model().geometryObjects]
    assert len(meshes) >= 6 and all(Path(m).is_file() for m in meshes)


def test_a_planar_pose_angle_is_the_sum_of_the_joint_angles_from_the_reference():
    arm = load_robot("planar_3r")
    q0 = np.array([0.2, 1.1, -0.4])
    arm = arm.with_reference(arm.placement(q0).rotation)
    for q in (q0, np.array([0.5, 0.9, 0.3]), np.array([-0.4, 1.6, -1.0])):
        x = arm.position(q)
        np.testing.assert_allclose(x[2], q.sum() - q0.sum(), atol=1e-14)
        np.testing.assert_allclose(x[:2], arm.placement(q).translation[:2], atol=1e-15)


@pytest.mark.parametrize("robot, match", [
    ("ur5", "planar pose task .* needs a 3-joint arm; 'ur5' has n = 6"),
    ("finger_edu", "moves in space .* not in a plane"),
])
def test_a_planar_pose_on_an_arm_that_is_not_planar_is_refused(robot, match):
    with pytest.raises(ModelError, match=match):
        load_robot(robot, task="planar_pose")


def test_a_planar_pose_refuses_an_arm_whose_frame_turns_off_the_normal(tmp_path):
    # joints 1-2 about z move the tip in x-y; joint 3 about x, at the tip, turns the frame off z
    path = _two_joint_urdf(tmp_path, ("revolute", "0 0 1"), ("revolute", "0 0 1"))
    text = Path(path).read_text().replace(
        '<joint name="j3" type="fixed"><parent link="l2"/><child link="tip"/>',
        '<joint name="j3" type="revolute"><parent link="l2"/><child link="tip"/>'
        '<axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="10" velocity="5"/>')
    text = text.replace('<link name="tip"/>', '<link name="tip"><inertial><mass value="0.1"/>'
                        '<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>'
                        "</inertial></link>")
    Path(path).write_text(text)
    with pytest.raises(ModelError, match="needs every joint .* to turn about the plane's normal"):
        Robot.from_urdf(path, frame="tip", task="planar_pose")


def test_a_planar_pose_orientation_law_must_turn_about_the_normal():
    tilted = {"kind": "circle", "orientation": {"kind": "axis", "axis": [1.0, 0.0, 0.0]}}
    with pytest.raises(ValueError, match="must turn about the plane's normal"):
        build(Scenario("case2", robot="planar_3r", trajectory=tilted))


def test_a_planar_pose_run_draws_its_desired_and_actual_frames(tmp_path):
    swing = {"kind": "circle", "orientation": {"kind": "axis", "amplitude": 0.4}}
    result = run(Scenario("case2", robot="planar_3r", trajectory=swing, duration=0.5))
    assert result.status == "complete" and np.ptp(result.x_d[:, 2]) > 0.3  # it swings
    commands = scene_commands(ResultView(result).html())
    drawn = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {"/meshcat/cartesian_smc/desired_frame", "/meshcat/cartesian_smc/actual_frame"} <= drawn
    assert "/meshcat/cartesian_smc/arm/visuals/link3_0" in drawn


def test_planar_pose_runs_batched_equal_the_runs_alone():
    from cartesian_smc.study import run_batch

    base = Scenario("case2", robot="planar_3r", duration=0.5)
    scenarios = [base, base.replace(gains={"alpha": 20.0}), base.replace(noise_q=1e-4),
                 Scenario("tbg", robot="planar_3r", duration=0.5)]
    for alone, batched in zip(map(run, scenarios), run_batch(scenarios), strict=True):
        assert batched.status == alone.status == "complete"
        np.testing.assert_array_equal(batched.x, alone.x)
        np.testing.assert_array_equal(batched.u, alone.u)


def test_the_panda_with_locked_fingers_tracks_a_pose_from_the_command_line(tmp_path, capsys):
    """The issue's command: OSC on the Panda, fingers locked, a pose circle at 0 % error."""
    assert main(["simulate", "--robot", "panda", "--lock", "panda_finger_joint1",
                 "panda_finger_joint2=0.01", "--task", "pose", "--controller", "osc",
                 "--dynamic-error", "0", "--kinematic-error", "0", "--duration", "1.5",
                 "--dls", "0", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    run_, scenario = summary["run"], summary["scenario"]
    assert scenario["lock"] == ["panda_finger_joint1=0.0", "panda_finger_joint2=0.01"]
    assert scenario["gains"]["dls"] == 0.0 and scenario["gains"]["posture_stiffness"] == 25.0
    # measured: 2.5e-12 m, 2.4e-11°, null-space posture 0.0157 rad from the home after 1.5 s
    assert run_["rms_error_m"] < 1e-9 and run_["max_orientation_error_deg"] < 1e-8
    assert run_["null_space_posture_error_rad"] < 0.05
    again = load_scenario(tmp_path / "scenario.toml")
    assert again.lock == ("panda_finger_joint1=0.0", "panda_finger_joint2=0.01")


@pytest.mark.parametrize("controller", ["case2", "tbg"])
def test_the_paper_controllers_track_the_issues_panda_command(tmp_path, controller):
    """The same command with Case 2 and the TBG (K_d = 100 s⁻¹ × Ĥ(q0), default_gains)."""
    assert main(["simulate", "--robot", "panda", "--lock", "panda_finger_joint1",
                 "panda_finger_joint2", "--task", "pose", "--controller", controller,
                 "--dynamic-error", "0", "--kinematic-error", "0", "--duration", "1.5",
                 "--out", str(tmp_path)]) == 0
    run_ = json.loads((tmp_path / "summary.json").read_text())["run"]
    # measured: Case 2 1.8e-7 m, 1.1e-4°, posture 0.0017 rad; TBG 4.3e-6 m, 3.4e-4°, 0.0018 rad
    # (the issue's bar: 1 mm, 0.1°; the README's posture tolerance 0.15 rad)
    assert run_["rms_error_m"] < 1e-3 and run_["max_orientation_error_deg"] < 0.1
    assert run_["null_space_posture_error_rad"] < 0.15
    K_d = load_scenario(tmp_path / "scenario.toml").gains["K_d"]
    assert len(K_d) == 7 and {len(row) for row in K_d} == {7}  # the full matrix, recorded
