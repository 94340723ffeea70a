"""How close a run came to the robot's limits (study/limit_metrics.py) and what simulate prints."""

import json

import numpy as np

from cartesian_smc.cli import main
from cartesian_smc.model import load_robot
from cartesian_smc.study.limit_metrics import limit_summary, limit_warnings


class _Run:
    def __init__(self, q, v):
        self.q, self.v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)


def test_margins_speeds_and_manipulability_are_those_of_the_samples():
    panda = load_robot("panda", task="position")
    home = panda.home
    q = np.array([home, home])
    q[1, 3] = -0.05  # joint 4 past its upper limit −0.0698 rad by 0.0198 rad
    v = np.zeros((2, 7))
    v[0, 4] = -2 * 2.61  # twice joint 5's 2.61 rad/s
    s = limit_summary(_Run(q, v), panda)
    assert s["min_position_margin_joint"] == "panda_joint4"
    assert s["min_position_margin_rad"] == np.float64(-0.0698) - np.float64(-0.05)
    assert s["exceeds_position_limit"] and s["exceeds_velocity_limit"]
    assert s["peak_speed_over_limit"][4] == 2.0
    sigma = [np.linalg.svd(panda.jacobian(qk), compute_uv=False) for qk in q]
    assert s["min_manipulability"] == min(float(np.prod(x)) for x in sigma)
    lines = limit_warnings({**s, "peak_over_limit": [0.5] * 7}, panda.joint_names)
    assert lines == [
        "limit exceeded: joint 'panda_joint4' passed its position limit by 0.0198 rad",
        "limit exceeded: joint 'panda_joint5' reached 2× its velocity limit",
    ]


def test_simulate_prints_the_limits_a_run_exceeds_and_records_its_margins(tmp_path, capsys):
    # Case 1 on the ur5 asks 429 N·m of its 150 N·m shoulder (measured, 1 s run)
    assert main(["simulate", "--robot", "ur5", "--controller", "case1", "--duration", "0.5",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "limit exceeded: joint 'shoulder_lift_joint' reached" in out
    assert "its effort limit of 150 N·m" in out
    run = json.loads((tmp_path / "summary.json").read_text())["run"]
    assert run["min_position_margin_rad"] > 1.0  # measured 1.72 rad (elbow)
    assert 0.05 < run["min_manipulability"] < 0.2  # measured 0.102


def test_sweep_and_compare_rows_carry_the_limits_simulate_records():
    import pandas as pd

    from cartesian_smc.study import build, run
    from cartesian_smc.study.compare import ranked_table
    from cartesian_smc.study.sweep import grid
    from cartesian_smc.study.sweep.rows import ROW_SAMPLES, run_point

    (point,) = grid(["osc"], [], 1, {"robot": "panda", "duration": 0.3})
    row = run_point(point)
    built = build(point.scenario)
    limits = limit_summary(run(point.scenario, built), built[0], samples=ROW_SAMPLES)
    assert row["status"] == "complete"
    assert row["min_position_margin_rad"] == limits["min_position_margin_rad"]
    assert row["max_speed_over_limit"] == np.nanmax(limits["peak_speed_over_limit"])
    assert row["min_manipulability"] == limits["min_manipulability"]
    frame = pd.DataFrame([{**row, "robot": "panda", "gravity": "world", "param_error": 0.0,
                           "cost_us": float("nan")}])
    line = next(x for x in ranked_table(frame) if x.startswith("| 1 | osc"))
    assert f"{row['min_position_margin_rad']:.2g} rad, {row['max_speed_over_limit']:.2f}×" in line
