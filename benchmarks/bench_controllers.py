"""Per-step cost of each controller beside its floor, one RK4 step, and one whole run.

    python benchmarks/bench_controllers.py [--repeats N] [--number N] [--out DIR]

Everything is timed in the same run, on the paper's experiments (Table 1 arm,
Table 2 gains, 95% error; the baselines with their rule's gains) and on Case 2
tracking a 6-D pose on ur5 and panda (``--pose-robot``), at 16 states recorded along each
controller's own 3 s run, visited in turn (:mod:`cartesian_smc.study.costs`):

* ``torque``: one controller evaluation u, ż = controller.torque(t, q, q̇, x, ẋ, z);
* ``batched``: the same law evaluated for 64 runs at once, per run;
* ``floor``: the bare Pinocchio calls that evaluation cannot avoid — for
  Case 1 the kinematics pass giving J and J̇ and the three regressor
  evaluations of Y_r; for Case 2 and the TBG the Jacobian Ĵ of the estimated
  robot — and the ratios torque / floor;
* ``rk4 step``: one step of the closed loop (four measurements, controller
  evaluations and ABA calls) of one run, and per run of a batch of 64;
* ``mj_step``: MuJoCo's plant-only RK4 step (``mj_step``) on the same arm,
  written from the same Pinocchio model (:mod:`cartesian_smc.model.mjcf`);
* ``experiment``: one whole 3 s run at dt = 1 ms (build, workspace check,
  3000 steps, recording), and per step (``run step``);
* ``build``: the scenario built again in the same process;
* ``kinematics``: a batch's placement, Jacobian and J̇ q̇ per row, compiled
  kernel beside the row-by-row Pinocchio calls;
* the fraction of a 1 kHz control period (1000 µs) one evaluation uses.

After the table, each target of issue 25 this script measures, with its
ratio from this run, and the machine's load average at the start and the end
(the ratios of a shared machine move with it).

Medians and quartiles over ``--repeats`` batches of ``--number`` calls (the
experiment: one call per batch).  Writes ``controllers.json`` (with machine
information) and ``controllers.png`` into ``--out`` (default
``benchmarks/results``).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from cartesian_smc.study import ALL_CONTROLLERS
from cartesian_smc.study.costs import PERIOD_US, bench
from cartesian_smc.study.timing import format_table, write_results

#: Issue 25's targets measured here: (controller row, quantity, bound, what it is).
TARGETS = (
    ("case2", "batched_step_over_mj_step", 1.0, "batched step per run / mj_step, paper's arm"),
    ("case2 on ur5", "batched_step_over_mj_step", 1.5,
     "batched step per run / mj_step, ur5 6-D pose"),
    ("case2 on panda", "batched_step_over_mj_step", 2.0,
     "batched step per run / mj_step, panda 6-D pose (redundant)"),
    ("case2", "run_step_over_mj_step", 4.0, "one run's whole-run step / mj_step, paper's arm"),
    ("case2", "torque_over_floor", 3.0, "Case 2 torque, one call / its floor"),
    ("case2", "build_ms", 10.0, "building a scenario after the first, ms (paper's arm)"),
    ("case2 on ur5", "build_ms", 10.0, "building a scenario after the first, ms (ur5)"),
)


def targets(rows) -> list:
    """One line per target of :data:`TARGETS` whose row was measured: its value and verdict."""
    by_label = {r["controller"]: r for r in rows}
    lines = []
    for label, key, bound, what in TARGETS:
        if label in by_label:
            value = by_label[label][key]
            verdict = "met" if value <= bound else "not met"
            lines.append(f"target: {what} <= {bound:g}: measured {value:.2f} ({verdict})")
    return lines


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=50, help="batches (default 50)")
    parser.add_argument("--number", type=int, default=200, help="calls per batch (default 200)")
    parser.add_argument(
        "--experiment-repeats", type=int, default=None, help="whole runs timed (default 5)"
    )
    parser.add_argument(
        "--controllers", nargs="+", default=list(ALL_CONTROLLERS),
        help="controllers on the paper's arm (default: the paper's three and the baselines)",
    )
    parser.add_argument(
        "--pose-robot", nargs="+", default=["ur5", "panda"],
        help="also Case 2 on these robots' 6-D pose tasks (default ur5 panda; 'none' to skip)",
    )
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    experiment_repeats = args.experiment_repeats or min(5, max(args.repeats, 2))

    load_start = os.getloadavg()
    runs = [(name, "paper") for name in args.controllers]
    runs += [("case2", robot) for robot in args.pose_robot if robot != "none"]
    rows, bars = [], []
    for name, robot in runs:
        row, timings = bench(name, args.repeats, args.number, experiment_repeats, robot)
        rows.append(row)
        bars += timings
    table = format_table(
        [
            [
                r["controller"],
                f"{r['torque_us']:.1f}",
                f"{r['batched_torque_us']:.2f}",
                f"{r['floor_us']:.2f}",
                f"{r['torque_over_floor']:.1f}",
                f"{r['batched_over_floor']:.2f}",
                f"{r['rk4_step_us']:.1f}",
                f"{r['batched_step_us']:.1f}",
                f"{r['mj_step_us']:.2f}",
                f"{r['batched_step_over_mj_step']:.2f}",
                f"{r['experiment_s']:.2f}",
                f"{100 * r['fraction_of_1khz_period']:.1f} %",
            ]
            for r in rows
        ],
        [
            "controller",
            "torque µs",
            "batched µs/run",
            "floor µs",
            "torque/floor",
            "batched/floor",
            "RK4 step µs",
            "batched step µs/run",
            "mj_step µs",
            "batched step/mj_step",
            "3 s run, s",
            "of 1 kHz",
        ],
    )
    print(table)
    print(format_table(
        [
            [r["controller"], f"{r['build_ms']:.2f}", f"{r['run_step_us']:.1f}",
             f"{r['run_step_over_mj_step']:.1f}", f"{r['kinematics_kernel_us']:.2f}",
             f"{r['kinematics_pinocchio_us']:.2f}"]
            for r in rows
        ],
        ["controller", "build ms", "run step µs", "run step/mj_step",
         "kinematics kernel µs/row", "kinematics Pinocchio µs/row"],
    ))
    print("\n".join(targets(rows)))
    load = {"start": load_start, "end": os.getloadavg()}
    print("load average (1, 5, 15 min): start " + ", ".join(f"{v:.1f}" for v in load["start"])
          + "; end " + ", ".join(f"{v:.1f}" for v in load["end"]))
    write_results(
        args.out,
        "controllers",
        {"repeats": args.repeats, "number": args.number, "load_average": load, "rows": rows},
        bars,
        "Controller evaluation (one run, per run of a batch), its Pinocchio floor, one RK4 step",
        reference=(PERIOD_US, "1 kHz control period"),
    )
    return rows


if __name__ == "__main__":
    main()
