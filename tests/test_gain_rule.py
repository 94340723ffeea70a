"""The default gain rule of Case 2 and the TBG on robots other than the paper's arm.

K_d = λ Ĥ(q0) (control/gain_rules.py, default_gains): why a full matrix, what the
law does with it, and the issue's bar on the Panda, xArm7 and z1.
"""

import numpy as np
import pytest

from cartesian_smc.control import SlidingModeCartesian
from cartesian_smc.control.gain_rules import VELOCITY_BANDWIDTH, default_gains
from cartesian_smc.control.gains import damping_gain
from cartesian_smc.errors import SettingError
from cartesian_smc.model import load_robot
from cartesian_smc.sim.rollouts import Run
from cartesian_smc.sim.simulator import simulate, simulate_many
from cartesian_smc.study import Scenario, build, run
from cartesian_smc.study.limit_metrics import limit_summary
from cartesian_smc.study.metrics import summarize
from cartesian_smc.study.scenario_file import load_scenario, save_scenario


def test_the_rule_puts_every_mode_of_the_velocity_loop_at_its_bandwidth():
    """H q̈ ≈ −K_d (q̇ − q̇_r): its modes are eig(H⁻¹K_d); a diagonal K_d spreads them."""
    xarm7 = load_robot("xarm7")
    q = xarm7.home
    H = xarm7.inertia(q)
    K_d = np.array(default_gains("case2", xarm7, q)["K_d"])
    np.testing.assert_allclose(np.linalg.eigvals(np.linalg.solve(H, K_d)).real,
                               VELOCITY_BANDWIDTH, rtol=1e-9)
    # per joint, λ Ĥ_ii: joints 1 and 3 are collinear at the home, and q̇₁ = −q̇₃ moves
    # almost no inertia; measured spread 48.8 (fastest over slowest mode)
    modes = np.linalg.eigvals(np.linalg.solve(H, np.diag(np.diag(H)))).real
    assert modes.max() / modes.min() > 40
    # Case 1 keeps its per-joint damping (its Y_r Θ̂ term carries the dynamics)
    assert np.ndim(default_gains("case1", xarm7, q)["K_d"]) == 1


def test_a_full_damping_gain_must_be_symmetric_positive_definite():
    np.testing.assert_array_equal(damping_gain("K_d", [[2.0, 0.0], [0.0, 3.0]], 2), [2.0, 3.0])
    full = damping_gain("K_d", [[2.0, 1.0], [1.0, 3.0]], 2)
    assert full.shape == (2, 2)
    with pytest.raises(ValueError, match=r"K_d must be a finite symmetric 2x2 matrix, got "
                                         r"\[\[2.0, 1.0\], \[0.5, 3.0\]\]"):
        damping_gain("K_d", [[2.0, 1.0], [0.5, 3.0]], 2)
    with pytest.raises(ValueError, match="K_d must be positive definite: its smallest "
                                         "eigenvalue is -1"):
        damping_gain("K_d", [[1.0, 2.0], [2.0, 1.0]], 2)


def test_a_scenario_file_records_the_full_matrix_and_reads_it_back(tmp_path):
    K_d = ((2.0, 1.0), (1.0, 3.0))
    path = save_scenario(Scenario("case2", robot="double_pendulum", gains={"K_d": K_d}),
                         tmp_path / "s.toml")
    assert load_scenario(path).gains["K_d"] == K_d
    path.write_text(path.read_text().replace("3.0,\n", "3.0, 4.0,\n"))
    with pytest.raises(SettingError, match=r"gains.K_d: expected a square matrix: 2 rows of 2"):
        load_scenario(path)


def test_a_batch_mixing_diagonal_and_full_damping_runs_each_row_as_alone():
    true, controller, trajectory = built = build(
        Scenario("case2", robot="ur5", duration=0.1, dynamic_error=0.0, kinematic_error=0.0)
    )
    full = np.array(controller.K_d)
    laws = [SlidingModeCartesian(controller.estimate, trajectory, K_d, 30.0, 1.0, 20.0)
            for K_d in (np.diag(full), full)]
    alone = [simulate(true, law, trajectory, built.q0, duration=0.1) for law in laws]
    rows = [Run(true, law, trajectory, built.q0, np.zeros(true.n), {}) for law in laws]
    together = simulate_many(rows, dt=1e-3, duration=0.1)
    assert np.abs(alone[0].u - alone[1].u).max() > 1e-3  # the two rows differ
    for one, row in zip(alone, together, strict=True):
        np.testing.assert_allclose(row.u, one.u, rtol=0, atol=1e-9)


# The bar: a pose circle to under 1 mm and 0.1° at 0 % error, the null-space posture
# |N (q ⊖ q_home)| under POSTURE_TOLERANCE.  Measured on 1.5 s runs (the last third, dt = 1 ms):
# OSC 2.5e-9 mm, 2e-11° (posture 0.0086, 0.0098 rad); Case 2 1.3-1.8e-4 mm, 1.1-2.1e-4°
# (posture 0.0017, 0.019); TBG 4.3-4.8e-3 mm, 3.4-7.5e-4° (posture 0.0018, 0.019), on the
# Panda, xArm7 and z1 (6 joints: no posture).  With K_d = 30 s⁻¹ × Ĥ_ii instead, Case 2 on
# the Panda ends at 1.3 mm, 2.2° and the TBG at 1.7 mm, 22° on the same runs.
POSTURE_TOLERANCE = 0.15  # rad, the README's: it swings with the circle, up to 0.105 rad


@pytest.mark.parametrize("robot", ["panda", "xarm7", "z1"])
@pytest.mark.parametrize("controller", ["osc", "case2", "tbg"])
def test_every_arm_tracks_a_pose_circle_under_a_millimetre_and_a_tenth_of_a_degree(
    robot, controller
):
    scenario = Scenario(controller, robot=robot, task="pose", dynamic_error=0.0,
                        kinematic_error=0.0, duration=1.5)
    built = build(scenario)
    result = run(scenario, built)
    m, limits = summarize(result), limit_summary(result, built[0])
    assert result.status == "complete"
    assert m["rms_error_m"] < 1e-3 and m["max_orientation_error_deg"] < 0.1
    if robot != "z1":
        assert limits["null_space_posture_error_rad"] < POSTURE_TOLERANCE
