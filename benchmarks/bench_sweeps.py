"""Sweep throughput: simulations per second on 1 and 2 local workers and on a Dask LocalCluster.

    python benchmarks/bench_sweeps.py [--points N] [--repeats N] [--out DIR]

The sweep is the parameter error from −95% to +95% for the three controllers
(paper gains, 0.5 s runs at dt = 1 ms), ``--points`` points in all (default
120).  Each configuration runs the whole sweep ``--repeats`` times (median):
the wall time includes starting the process pool, and for Dask connecting a
client to a two-worker ``LocalCluster`` on 127.0.0.1 started beforehand.
The speed-up is the 1-worker time over the 2-worker time (the target is at
least 1.8 on two cores).  Every configuration must give the same rows.
Writes ``sweeps.json`` and ``sweeps.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import pandas as pd

from cartesian_smc.sweep import Vary, grid, sweep
from cartesian_smc.timing import Timing, format_table, machine_info, write_results


def points(count: int):
    per_controller = max(1, count // 3)
    errors = tuple(-0.95 + 1.9 * k / max(per_controller - 1, 1) for k in range(per_controller))
    return grid(["case1", "case2", "tbg"], [Vary("param_error", errors)], base={"duration": 0.5})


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
        "local, 1 worker": lambda: sweep(pts, workers=1, progress=False),
        "local, 2 workers": lambda: sweep(pts, workers=2, progress=False),
    }
    timings, frames = {}, {}
    for label, run in configs.items():
        timings[label], frames[label] = timed(label, args.repeats, run)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        label = "Dask LocalCluster, 2 workers"
        timings[label], frames[label] = timed(
            label,
            args.repeats,
            lambda: sweep(pts, scheduler=cluster.scheduler_address, progress=False),
        )
    reference = frames["local, 1 worker"]
    for label, frame in frames.items():
        pd.testing.assert_frame_equal(frame, reference, obj=label)

    base = timings["local, 1 worker"].median
    rows = [
        {
            "configuration": label,
            "points": n,
            "sweep_s": t.median * 1e-6,
            "simulations_per_s": n / (t.median * 1e-6),
            "speed_up": base / t.median,
        }
        for label, t in timings.items()
    ]
    print(
        format_table(
            [
                [
                    r["configuration"],
                    str(n),
                    f"{r['sweep_s']:.2f}",
                    f"{r['simulations_per_s']:.1f}",
                    f"{r['speed_up']:.2f}",
                ]
                for r in rows
            ],
            ["configuration", "points", "sweep s", "simulations/s", "speed-up"],
        )
    )
    print(f"(µs per sweep: {', '.join(f'{t.median:.0f}' for t in timings.values())})")
    payload = {"machine": machine_info(("pin", "numpy", "dask", "distributed")), "rows": rows}
    payload["timings"] = [t.as_dict() for t in timings.values()]
    write_results(
        args.out, "sweeps", payload, timings.values(), f"One sweep of {n} runs (0.5 s each)"
    )
    return rows


if __name__ == "__main__":
    main()
