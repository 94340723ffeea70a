"""Every controller on the same runs: the paper's three beside the baselines, ranked.

:func:`compare` runs each controller × parameter error (× robot × gravity
reading × seed) on the same trajectory through the sweep executor (parallel,
resumable, Dask), times each controller's evaluation, and writes

* ``compare.csv`` — one row per run (the sweep's columns, the robot, the
  gravity reading and ``cost_us``, the median controller evaluation in µs);
* ``compare.md`` — per robot, reading and error level, the controllers ranked
  by RMS error over the last third, with settling, peak torque against the
  URDF effort limit, torque total variation, ripple, chattering, the joint
  limits (position margin, speed over the velocity limit, manipulability) and
  cost (the median over the seeds of the complete runs); every failed run is a row with
  its reason (and seed);
* ``compare.png`` — the error against the parameter error per controller, and
  a Pareto plot of tracking error against control effort.

The controllers' gains follow :func:`~cartesian_smc.control.gain_rules.baseline_gains`
(baselines) and Table 2 / :func:`~cartesian_smc.control.gain_rules.default_gains`
(the paper's); none is tuned per run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.files import atomic_path, write_text
from ..io.markup import markdown_text
from ..model.robots import check_robot_name
from .building import build, run
from .report import format_mm, format_settling
from .scenario import ALL_CONTROLLERS, Scenario
from .sweep import Vary, concatenate, grid, sweep

__all__ = ["compare_points", "controller_costs", "compare", "ranked_table"]


def _name(robot: str, gravity: str) -> str:
    return f"{robot} [{gravity}]"


def compare_points(
    robots=("paper",),
    controllers=ALL_CONTROLLERS,
    errors=(0.0, 0.5, 0.95),
    gravities=("in_plane", "normal"),
    seeds: int = 1,
    base: dict | None = None,
) -> list:
    """The sweep points of a comparison (gravity readings apply to the paper's arm only).

    Raises
    ------
    ValueError
        A robot that does not exist, or a robot, controller, error or gravity
        reading named twice (it would run the same runs twice); before any run.
    """
    for label, values in (("robots", robots), ("controllers", controllers),
                          ("parameter errors", errors), ("gravity readings", gravities)):
        twice = sorted({str(v) for v in values if list(values).count(v) > 1})
        if twice:
            raise ValueError(
                f"{label} {list(values)} name {', '.join(twice)} more than once: each "
                "is compared once"
            )
    for robot in robots:
        check_robot_name(robot)
    parts = []
    for robot in robots:
        for gravity in gravities if robot == "paper" else ("world",):
            fields = {**(base or {}), "robot": robot, "gravity": gravity,
                      "name": _name(robot, gravity)}
            if seeds > 1:
                fields["random_error"] = True
            parts.append(grid(controllers, [Vary("param_error", tuple(errors))], seeds, fields))
    return concatenate(*parts)


def controller_costs(robots, controllers, repeats: int = 7, number: int = 50,
                     tasks: dict | None = None, gains: dict | None = None) -> dict:
    """Median cost (µs) of one controller evaluation, per (robot, controller).

    Each controller is timed at 16 states of a short run of its own on the
    robot's default scenario (0.6 s: past the TBG's t_b), with
    :func:`cartesian_smc.study.timing.measure`.  ``tasks`` maps a robot to the
    scenario fields of its task (``frame``, ``offset``, ``task``) where they
    are not the robot's defaults (a URDF file has none); ``gains`` maps (robot,
    controller) to gains to time it with (a benchmark's tuned ones), else its defaults.
    """
    from .costs import states
    from .timing import cycling, measure

    costs = {}
    for robot in robots:
        for controller in controllers:
            task = (tasks or {}).get(robot, {})
            scenario = Scenario(controller, robot=robot, duration=0.6, **task,
                                gains=(gains or {}).get((robot, controller), {}))
            try:
                built = build(scenario)
                points = states(run(scenario, built))
            except Exception:  # noqa: BLE001 - a controller that cannot run has no cost
                costs[(robot, controller)] = float("nan")
                continue
            fn = cycling(built[1].torque, points)
            costs[(robot, controller)] = measure(controller, fn, repeats, number).median
    return costs


def compare(points, out, *, workers=None, scheduler=None, progress=False, costs=True, pool=None):
    """Run a comparison into ``out`` and write its table, ranking and figure.

    ``workers``, ``scheduler``, ``progress`` and ``pool`` are those of
    :func:`~cartesian_smc.study.sweep.sweep`; ``costs`` also times each controller
    (:func:`controller_costs`).

    Returns
    -------
    pandas.DataFrame
        One row per run, with ``robot``, ``gravity`` and ``cost_us`` added.
    """
    out = Path(out)
    frame = sweep(
        points, out / "runs", workers=workers, scheduler=scheduler, progress=progress, pool=pool
    )
    frame["robot"] = [p.scenario.robot for p in points]
    frame["gravity"] = [p.scenario.gravity for p in points]
    robots = list(dict.fromkeys(frame["robot"]))
    controllers = list(dict.fromkeys(frame["controller"]))
    tasks = {p.scenario.robot: {"frame": p.scenario.frame, "offset": p.scenario.offset,
                                "task": p.scenario.task} for p in points}
    cost = controller_costs(robots, controllers, tasks=tasks) if costs else {}
    frame["cost_us"] = [
        cost.get((r, c), float("nan")) for r, c in zip(frame["robot"], frame["controller"],
                                                       strict=True)
    ]
    with atomic_path(out / "compare.csv", suffix=".csv") as tmp:
        frame.to_csv(tmp, index=False)
    write_text(out / "compare.md", "\n".join(ranked_table(frame)) + "\n")
    from ..view import plots

    plots.save(plots.compare_figure(frame), out / "compare.png")
    return frame


def ranked_table(frame) -> list:
    """Markdown lines: per robot, gravity and error level, the controllers ranked by RMS error."""
    lines = [
        "# Controllers compared on the same runs",
        "",
        "Ranked by the RMS tracking error over the last third of each run; failed runs "
        "last, with their reason. Peak torque is the largest |u| over joints and time, "
        "against the URDF effort limit (⚠ exceeded). Ripple: torque content a decade above "
        "the reference's fundamental, its peak-to-peak as a fraction of the effort limit "
        "(chattering above 1 %). Limits: the smallest margin of any joint to its position "
        "limits (rad), the largest peak speed over its velocity limit (⚠ exceeded) and the "
        "smallest manipulability √det(JJᵀ), along the run. "
        "Cost: median evaluation of the controller, µs.",
        "",
    ]
    keys = ["robot", "gravity", "param_error"]
    for (robot, gravity, error), rows in frame.groupby(keys, sort=False):
        lines += [
            f"## {markdown_text(robot)}, gravity {markdown_text(gravity)}, "
            f"parameter error {error:+.0%}",
            "",
            "| rank | controller | RMS error, last third | max error, last third | settling "
            "(1 mm) | peak torque / limit | torque TV (N·m/s) | ripple | limits | cost (µs) |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        done, failed = _by_controller(rows)
        for rank, (_, r) in enumerate(done.iterrows(), start=1):
            over = r["peak_over_limit"]
            flag = " ⚠" if np.isfinite(over) and over > 1 else ""
            lines.append(
                f"| {rank} | {markdown_text(r['controller'])} | {format_mm(r['rms_error_m'])} | "
                f"{format_mm(r['max_error_m'])} | {format_settling(r['settling_time_s'])} | "
                f"{r['peak_torque_max_Nm']:.3g} N·m ({over:.2f}×){flag} | "
                f"{r['torque_tv_max_Nm_per_s']:.3g} | {r['ripple_max_fraction']:.2%}"
                + (" (chatters)" if r["chatters"] else "")
                + f" | {_limits(r)}"
                + (f" | {r['cost_us']:.3g} |" if np.isfinite(r["cost_us"]) else " | – |")
            )
        for _, r in failed.iterrows():
            reason = markdown_text(str(r["reason"]).split(";")[0][:160])
            seed = f" (seed {r['seed']})" if len(rows[rows["controller"] == r["controller"]]) > 1 \
                else ""
            lines.append(f"| – | {markdown_text(r['controller'])}{seed} | "
                         f"{markdown_text(r['status'])}: {reason} | | | | | | | |")
        lines.append("")
    return lines


def _limits(r) -> str:
    """The limits cell of a ranked row: position margin, speed over its limit, manipulability
    ("–" for what the row does not hold, e.g. a table written before these columns)."""
    def shown(key, text):
        value = r.get(key, np.nan)
        return text.format(value) if np.isfinite(value) else "–"

    speed = r.get("max_speed_over_limit", np.nan)
    flag = " ⚠" if np.isfinite(speed) and speed > 1 else ""
    return (f"{shown('min_position_margin_rad', '{:.2g} rad')}, "
            f"{shown('max_speed_over_limit', '{:.2f}×')}{flag}, "
            f"w {shown('min_manipulability', '{:.2g}')}")


def _by_controller(rows):
    """(complete, failed): per controller the median over seeds of its complete runs, ranked;
    every failed run (a controller may fail on some seeds and not on others)."""
    import pandas as pd

    complete = rows[rows["status"] == "complete"]
    numeric = complete.select_dtypes("number").columns
    done = complete.groupby("controller", sort=False)[list(numeric)].median()
    done["chatters"] = complete.groupby("controller", sort=False)["chatters"].any()
    done["controller"] = done.index
    failed = rows[rows["status"] != "complete"]
    return done.sort_values("rms_error_m"), pd.DataFrame(failed)
