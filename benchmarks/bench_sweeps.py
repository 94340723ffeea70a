"""Sweep throughput: batched and unbatched, on 1 and 2 local workers and Dask, beside MuJoCo.

    python benchmarks/bench_sweeps.py [--points N] [--repeats N] [--out DIR]

The sweep is the parameter error from −95% to +95% for the three controllers
(paper gains, 0.5 s runs at dt = 1 ms), ``--points`` points in all (default
120).  Each configuration runs the whole sweep ``--repeats`` times (median):
the wall time includes building every point, starting the process pool, the
metrics of every row, and for Dask connecting a client to a two-worker
``LocalCluster`` on 127.0.0.1 started beforehand.  "unbatched" runs the points
one at a time (:func:`~cartesian_smc.study.sweep.run_point`), the others in lockstep
batches (:mod:`cartesian_smc.sim.rollouts`).  Every configuration must give the
same rows.

Throughput is in simulated steps per second per core, beside MuJoCo's
plant-only throughput on the same arm in the same run: ``mj_step`` (RK4,
dt = 1 ms, :mod:`cartesian_smc.model.mjcf`) for as many runs and steps, each run
reset to its own state, with no controller.  The ratio is ours / MuJoCo's
(issue 25's target: at least 0.5 per core, printed after the table for the
best configuration).  Writes ``sweeps.json`` and
``sweeps.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import pandas as pd

from cartesian_smc.model.robots import PAPER_Q0, load_robot
from cartesian_smc.study.sweep import Vary, grid, run_point, sweep
from cartesian_smc.study.timing import Timing, format_table, machine_info, write_results

DURATION, DT = 0.5, 1e-3
#: Issue 25's target: simulated steps per second per core, over MuJoCo's plant-only rate.
TARGET_PER_CORE = 0.5


def points(count: int):
    per_controller = max(1, count // 3)
    errors = tuple(-0.95 + 1.9 * k / max(per_controller - 1, 1) for k in range(per_controller))
    return grid(
        ["case1", "case2", "tbg"], [Vary("param_error", errors)], base={"duration": DURATION}
    )


def mujoco_sweep(runs: int, steps: int):
    """MuJoCo's plant alone for ``runs`` runs of ``steps`` steps on the paper's arm: seconds."""
    import mujoco

    from cartesian_smc.model.mjcf import mjcf

    model = mujoco.MjModel.from_xml_string(mjcf(load_robot("paper"), DT))
    data = mujoco.MjData(model)
    start = time.perf_counter()
    for _ in range(runs):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = PAPER_Q0
        for _ in range(steps):
            mujoco.mj_step(model, data)
    if not np.all(np.isfinite(data.qpos)):
        raise AssertionError("MuJoCo's run diverged")
    return time.perf_counter() - start


def unbatched(pts):
    """The sweep's rows with every point run alone, in one process."""
    frame = pd.DataFrame([run_point(p) for p in pts]).sort_values("index")
    return frame.reset_index(drop=True)


def timed(label, repeats, run):
    """Run ``run()`` ``repeats`` times; its Timing (µs per sweep) and its last table."""
    seconds, frame = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        frame = run()
        seconds.append(time.perf_counter() - start)
    us = [s * 1e6 for s in seconds]
    q1, med, q3 = statistics.quantiles(us, n=4) if len(us) > 1 else us * 3
    return Timing(label, med, q1, q3, repeats, 1), frame


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=int, default=120, help="points in the sweep")
    parser.add_argument("--repeats", type=int, default=3, help="sweeps per configuration")
    parser.add_argument("--number", type=int, help="unused; accepted for a uniform command line")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    from dask.distributed import LocalCluster

    pts = points(args.points)
    n = len(pts)
    configs = {
        "unbatched, 1 worker": lambda: unbatched(pts),
        "batched, 1 worker": lambda: sweep(pts, workers=1, progress=False),
        "batched, 2 workers": lambda: sweep(pts, workers=2, progress=False),
    }
    timings, frames = {}, {}
    for label, run in configs.items():
        timings[label], frames[label] = timed(label, args.repeats, run)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        label = "batched, Dask LocalCluster, 2 workers"
        timings[label], frames[label] = timed(
            label,
            args.repeats,
            lambda: sweep(pts, scheduler=cluster.scheduler_address, progress=False),
        )
    steps = round(DURATION / DT)
    mj_seconds = sorted(mujoco_sweep(n, steps) for _ in range(args.repeats))[args.repeats // 2]
    label = "MuJoCo mj_step, plant only, 1 core"
    timings[label] = Timing(label, mj_seconds * 1e6, mj_seconds * 1e6, mj_seconds * 1e6, 1, 1)
    reference = frames["batched, 1 worker"]
    for label, frame in frames.items():
        columns = [c for c in reference.columns if c in frame.columns]
        pd.testing.assert_frame_equal(
            frame[columns].reset_index(drop=True), reference[columns].reset_index(drop=True),
            obj=label, check_dtype=False, check_exact=True,
        )

    mj_rate = n * steps / mj_seconds
    base = timings["unbatched, 1 worker"].median
    rows = []
    for label, t in timings.items():
        cores = 2 if "2 workers" in label else 1
        rate = n * steps / (t.median * 1e-6)
        rows.append(
            {
                "configuration": label,
                "points": n,
                "sweep_s": t.median * 1e-6,
                "simulations_per_s": n / (t.median * 1e-6),
                "steps_per_s_per_core": rate / cores,
                "over_mujoco_per_core": rate / cores / mj_rate,
                "speed_up": base / t.median,
            }
        )
    print(
        format_table(
            [
                [
                    r["configuration"],
                    str(n),
                    f"{r['sweep_s']:.2f}",
                    f"{r['simulations_per_s']:.1f}",
                    f"{r['steps_per_s_per_core']:.0f}",
                    f"{r['over_mujoco_per_core']:.2f}",
                    f"{r['speed_up']:.2f}",
                ]
                for r in rows
            ],
            ["configuration", "points", "sweep s", "simulations/s", "steps/s per core",
             "÷ MuJoCo per core", "speed-up"],
        )
    )
    print(f"(µs per sweep: {', '.join(f'{t.median:.0f}' for t in timings.values())})")
    best = max(rows[:-1], key=lambda r: r["over_mujoco_per_core"])  # the last row is MuJoCo's
    verdict = "met" if best["over_mujoco_per_core"] >= TARGET_PER_CORE else "not met"
    print(
        f"target: sweep throughput per core / MuJoCo's plant-only >= {TARGET_PER_CORE:g}: "
        f"measured {best['over_mujoco_per_core']:.2f} ({best['configuration']}; {verdict})"
    )
    payload = {
        "machine": machine_info(("pin", "numpy", "dask", "distributed", "mujoco")),
        "rows": rows,
    }
    payload["timings"] = [t.as_dict() for t in timings.values()]
    write_results(
        args.out, "sweeps", payload, timings.values(), f"One sweep of {n} runs (0.5 s each)",
        unit="s", per="sweep",
    )
    return rows


if __name__ == "__main__":
    main()
