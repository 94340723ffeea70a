"""Per-step cost of each controller beside its floor, one RK4 step, and one whole run.

    python benchmarks/bench_controllers.py [--repeats N] [--number N] [--out DIR]

Everything is timed in the same run, on the paper's experiments (Table 1 arm,
Table 2 gains, 95% error), at 16 states recorded along each controller's own
3 s run, visited in turn:

* ``torque``: one controller evaluation u, ż = controller.torque(t, q, q̇, x, ẋ, z);
* ``floor``: the bare Pinocchio calls that evaluation cannot avoid — for
  Case 1 the kinematics pass giving J and J̇ and the three regressor
  evaluations of Y_r; for Case 2 and the TBG the Jacobian Ĵ of the estimated
  robot — and the ratio torque / floor;
* ``rk4 step``: one step of the closed loop (four controller evaluations, four
  measurements and four ABA calls), beside 4 × (torque + ABA) measured here;
* ``experiment``: one whole 3 s run at dt = 1 ms (build, workspace check,
  3000 steps, recording), and from it the real-time factor (simulated
  seconds per wall-clock second);
* the fraction of a 1 kHz control period (1000 µs) one evaluation uses.

Medians and quartiles over ``--repeats`` batches of ``--number`` calls (the
experiment: one call per batch).  Writes ``controllers.json`` (with machine
information) and ``controllers.png`` into ``--out`` (default
``benchmarks/results``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pinocchio as pin

from cartesian_smc.experiments import build, paper_experiments, run
from cartesian_smc.integrators import rk4_step
from cartesian_smc.simulator import closed_loop
from cartesian_smc.timing import cycling, format_table, measure, write_results

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
CONTROLLERS = ("case1", "case2", "tbg")
#: One control period at 1 kHz (µs).
PERIOD_US = 1000.0


def states(result, count: int = 16):
    """``count`` recorded (t, q, v, x, xdot, z) tuples spread over a run."""
    idx = np.linspace(0, len(result.t) - 2, count).astype(int)
    return [
        (result.t[k], result.q[k], result.v[k], result.x[k], result.xdot[k], result.z[k])
        for k in idx
    ]


def floor(controller):
    """The bare Pinocchio calls one evaluation of ``controller`` cannot avoid: f(q, v)."""
    if controller.name == "case1":
        model, data, fid = controller.model.model, controller.model.data, controller.model.frame_id
        zero = np.zeros(model.nv)

        def case1_floor(q, v):
            pin.computeJointJacobiansTimeVariation(model, data, q, v)
            pin.updateFramePlacement(model, data, fid)
            pin.getFrameJacobian(model, data, fid, LWA)
            pin.getFrameJacobianTimeVariation(model, data, fid, LWA)
            pin.computeJointTorqueRegressor(model, data, q, zero, v)
            pin.computeJointTorqueRegressor(model, data, q, v, zero)
            pin.computeJointTorqueRegressor(model, data, q, v, zero)

        return case1_floor
    model, data, fid = (
        controller.estimate.model,
        controller.estimate.data,
        controller.estimate.frame_id,
    )
    return lambda q, v: pin.computeFrameJacobian(model, data, q, fid, LWA)


def bench(controller_name, repeats, number, experiment_repeats):
    """Timings of one controller; returns (row dict, list of Timing)."""
    scenario = paper_experiments()[controller_name]
    plant, controller, _ = build(scenario)
    points = states(run(scenario))
    f = closed_loop(plant, controller)
    dt = scenario.dt

    torque = measure(
        f"{controller_name} torque", cycling(controller.torque, points), repeats, number
    )
    bare = floor(controller)
    floor_t = measure(
        f"{controller_name} floor", cycling(bare, [(p[1], p[2]) for p in points]), repeats, number
    )
    aba = measure(
        "aba",
        cycling(plant._aba, [(p[1], p[2], np.zeros(plant.n)) for p in points]),
        repeats,
        number,
    )
    step_states = [(p[0], np.concatenate((p[1], p[2], p[5]))) for p in points]
    step = measure(
        f"{controller_name} rk4 step",
        cycling(lambda t, s: rk4_step(f, t, s, dt), step_states),
        repeats,
        number,
    )
    experiment = measure(f"{controller_name} 3 s run", lambda: run(scenario), experiment_repeats, 1)
    row = {
        "controller": controller_name,
        "torque_us": torque.median,
        "floor_us": floor_t.median,
        "torque_over_floor": torque.median / floor_t.median,
        "aba_us": aba.median,
        "rk4_step_us": step.median,
        "four_torque_aba_us": 4 * (torque.median + aba.median),
        "step_over_four_torque_aba": step.median / (4 * (torque.median + aba.median)),
        "experiment_s": experiment.median * 1e-6,
        "real_time_factor": scenario.duration / (experiment.median * 1e-6),
        "fraction_of_1khz_period": torque.median / PERIOD_US,
        "timings": [t.as_dict() for t in (torque, floor_t, aba, step, experiment)],
    }
    return row, [torque, floor_t, step]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=50, help="batches (default 50)")
    parser.add_argument("--number", type=int, default=200, help="calls per batch (default 200)")
    parser.add_argument(
        "--experiment-repeats", type=int, default=None, help="whole runs timed (default 5)"
    )
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    experiment_repeats = args.experiment_repeats or min(5, max(args.repeats, 2))

    rows, bars = [], []
    for name in CONTROLLERS:
        row, timings = bench(name, args.repeats, args.number, experiment_repeats)
        rows.append(row)
        bars += timings
    table = format_table(
        [
            [
                r["controller"],
                f"{r['torque_us']:.1f}",
                f"{r['floor_us']:.2f}",
                f"{r['torque_over_floor']:.1f}",
                f"{r['rk4_step_us']:.1f}",
                f"{r['step_over_four_torque_aba']:.2f}",
                f"{r['experiment_s']:.2f}",
                f"{r['real_time_factor']:.1f}",
                f"{100 * r['fraction_of_1khz_period']:.1f} %",
            ]
            for r in rows
        ],
        [
            "controller",
            "torque µs",
            "floor µs",
            "torque/floor",
            "RK4 step µs",
            "step/4(u+ABA)",
            "3 s run, s",
            "real-time ×",
            "of 1 kHz",
        ],
    )
    print(table)
    write_results(
        args.out,
        "controllers",
        {"repeats": args.repeats, "number": args.number, "rows": rows},
        bars,
        "Controller evaluation, its Pinocchio floor, and one closed-loop RK4 step",
        reference=(PERIOD_US, "1 kHz control period"),
    )
    return rows


if __name__ == "__main__":
    main()
