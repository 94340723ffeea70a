"""The whole benchmark into one folder: tune, evaluate, rank, write; resumable.

``run_benchmark(protocol, out)`` writes

================== ==========================================================
leaderboard.md     the protocol and, per robot, the ranked rows (escaped text)
leaderboard.csv    the same rows, every column
runs.csv           every closed-loop run (tuning and evaluation) with its case
                   and ``scenario_file``, which ``simulate --scenario`` repeats
scenarios/         one TOML file per run
gains.json         per robot and controller: the gain space, the best trial,
                   the whole search history, Table 2's gains where they apply
benchmark.json     the protocol, seeds, budget, threshold, robustness formula,
                   package versions and wall times
error_vs_level_<robot>.png, robustness_<robot>.png
work/              the sweeps (a rerun with the same protocol resumes them)
================== ==========================================================
"""

from __future__ import annotations

import contextlib
import json
import platform
import time
from pathlib import Path

from ...io.files import atomic_path, write_text
from ...io.processes import default_workers, worker_pool
from ..metrics import strict_json
from .evaluation import entries, evaluate
from .leaderboard import ROBUSTNESS_FORMULA, render, summarize
from .protocol import TUNING_SEED0, evaluation_cases, gain_space, tuning_cases
from .tuning import FAILED_ERROR_M, tune

__all__ = ["run_benchmark", "figure_paths", "leaderboard_section", "versions"]


def versions() -> dict:
    """The versions of Python and the packages that computed the numbers."""
    from importlib.metadata import PackageNotFoundError, version

    from ... import __version__

    found = {"python": platform.python_version(), "cartesian_smc": __version__}
    for name in ("numpy", "pin", "optuna", "scipy", "pandas"):
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = "not installed"
    return found


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def run_benchmark(protocol, out, *, workers=None, scheduler=None, progress=False, costs=True,
                  pool=None):
    """Tune, evaluate and rank every controller of ``protocol``; write ``out`` (module docstring).

    Parameters
    ----------
    protocol : Protocol
        What to run.
    out : str or Path
        Output folder; a rerun with the same protocol resumes its sweeps.
    workers : int, optional
        Local processes (default: one per core).
    scheduler : str, optional
        Address of a Dask scheduler to run the sweeps on instead (``tcp://host:8786``).
    progress : bool
        Progress bars on stderr.
    costs : bool
        Time each controller's evaluation (:func:`~..compare.controller_costs`).
    pool : concurrent.futures.Executor, optional
        A worker pool of one's own to run the sweeps in (``reproduce``'s); default:
        one of ``workers`` processes for this call (none with ``scheduler``).

    Returns
    -------
    pandas.DataFrame
        The leaderboard (``leaderboard.csv``).
    """
    out = Path(out)
    workers = workers or default_workers()
    times = {}
    found = _rows_done(out / "work")
    start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        if pool is None and not scheduler:
            pool = stack.enter_context(worker_pool(workers))
        searches, rounds = tune(protocol, out / "work" / "tuning", workers=workers, pool=pool,
                                scheduler=scheduler, progress=progress)
        times["tuning"] = time.perf_counter() - start
        rows = entries(protocol, searches)
        frame, scenarios = evaluate(protocol, rows, out / "work" / "evaluation",
                                    workers=workers, pool=pool, scheduler=scheduler,
                                    progress=progress)
        times["evaluation"] = time.perf_counter() - start - times["tuning"]
    cost = {}
    if costs:
        from ..compare import controller_costs

        moment = time.perf_counter()
        cost = controller_costs(protocol.robots, protocol.controllers,
                                tasks={r: protocol.base for r in protocol.robots},
                                gains=_nominal_gains(protocol, rows))
        times["costs"] = time.perf_counter() - moment
    table = summarize(frame, protocol, cost)
    moment = time.perf_counter()
    _write_runs(out, rounds, frame, scenarios)
    _write_gains(out, searches, rows)
    with atomic_path(out / "leaderboard.csv", suffix=".csv") as tmp:
        table.to_csv(tmp, index=False)
    _write_figures(out, frame, table, protocol)
    times["writing"] = time.perf_counter() - moment
    times["total"] = time.perf_counter() - start
    computed = _rows_done(out / "work") - found
    write_text(out / "leaderboard.md",
               "\n".join(render(table, protocol, times, computed=computed)) + "\n")
    write_text(out / "benchmark.json", strict_json({
        "protocol": protocol.as_dict(),
        "budget_runs_per_controller": protocol.trials * protocol.tuning_cases,
        "trials": protocol.trials,
        "tuning_cases": [c.label for c in tuning_cases(protocol)],
        "tuning_seeds": sorted({c.seed for c in tuning_cases(protocol)}),
        "evaluation_seeds": sorted({c.seed for c in evaluation_cases(protocol)}),
        "seeds_disjoint": max(c.seed for c in evaluation_cases(protocol)) < TUNING_SEED0,
        "evaluation_cases": len(evaluation_cases(protocol)),
        "success_threshold_m": protocol.success_m,
        "failed_run_error_m": FAILED_ERROR_M,
        "robustness_formula": ROBUSTNESS_FORMULA,
        "search": "optuna TPESampler(multivariate=True, constant_liar=True), ask/tell in "
                  "rounds of trials_per_round",
        "wall_time_s": times,
        "runs_computed": computed,
        "runs_found_done": found,
        "workers": workers,
        "versions": versions(),
    }))
    return table


def _rows_done(folder: Path) -> int:
    """Runs already in the sweeps under ``folder`` (lines of their rows.csv, less headers)."""
    count = 0
    for path in folder.rglob("rows.csv"):
        with open(path, encoding="utf-8") as fh:
            count += max(0, sum(1 for _ in fh) - 1)
    return count


def _nominal_gains(protocol, rows) -> dict:
    """(robot, controller) → its tuned gains resolved on the exact model (for timing)."""
    from .evaluation import TUNED
    from .protocol import Case
    from .tuning import Estimates, case_gains

    estimates, nominal = Estimates(), Case("error", 0.0, 0)
    return {
        (r.robot, r.controller): case_gains(protocol, r.robot, r.controller, nominal, r.values,
                                            estimates, r.name).gains
        for r in rows if r.source == TUNED
    }


def _write_runs(out, rounds, frame, scenarios):
    """runs.csv (tuning and evaluation runs) and one scenario file per run."""
    import pandas as pd

    from ..scenario_file import save_scenario

    folder = out / "scenarios"
    folder.mkdir(parents=True, exist_ok=True)
    written = {p.name for p in folder.glob("*.toml")}
    parts = []
    for phase, part, members in [*(("tuning", f, s) for f, s in rounds),
                                 ("evaluation", frame, scenarios)]:
        part = part.copy()
        part.insert(0, "phase", phase)
        parts.append(part)
        for point_id, scenario in zip(part["point_id"], members, strict=True):
            if f"{point_id}.toml" not in written:
                save_scenario(scenario, folder / f"{point_id}.toml")
                written.add(f"{point_id}.toml")
    runs = pd.concat(parts, ignore_index=True)
    runs["scenario_file"] = [f"scenarios/{i}.toml" for i in runs["point_id"]]
    with atomic_path(out / "runs.csv", suffix=".csv") as tmp:
        runs.to_csv(tmp, index=False)


def _write_gains(out, searches, rows):
    """gains.json: per robot and controller, the space, the best trial and the history."""
    data = {}
    for search in searches:
        best = search.best()
        data.setdefault(search.robot, {})[search.controller] = {
            "gain_space": [
                {"name": g.name, "low": g.low, "high": g.high, "log": g.log, "scale": g.scale,
                 "unit": g.unit} for g in gain_space(search.controller)
            ],
            "best": best,
            "history": search.history,
            "table_2": next((dict(r.values) for r in rows if r.robot == search.robot
                             and r.controller == search.controller and r.source != "tuned"),
                            None),
        }
    write_text(out / "gains.json", strict_json(data))


def figure_paths(out, robot: str) -> tuple[Path, Path]:
    """The figures of ``robot`` in the benchmark folder ``out``: the error against the error
    level, and the robustness."""
    return (Path(out) / f"error_vs_level_{_safe(robot)}.png",
            Path(out) / f"robustness_{_safe(robot)}.png")


def _write_figures(out, frame, table, protocol):
    from ...view import plots
    from .figures import error_level_figure, robustness_figure

    for robot in protocol.robots:
        level, robustness = figure_paths(out, robot)
        plots.save(error_level_figure(frame, robot), level)
        plots.save(robustness_figure(table, robot, ROBUSTNESS_FORMULA), robustness)


def leaderboard_section(folder, heading: str = "##") -> str:
    """The leaderboard of a finished benchmark folder as a Markdown section (for the report).

    Reads ``leaderboard.csv`` and ``benchmark.json``; ``heading`` is the section's level.
    """
    import pandas as pd

    from .protocol import Protocol

    folder = Path(folder)
    spec = json.loads((folder / "benchmark.json").read_text(encoding="utf-8"))
    settings = {k: tuple(v) if isinstance(v, list) else v for k, v in spec["protocol"].items()}
    protocol = Protocol(**settings)
    table = pd.read_csv(folder / "leaderboard.csv", keep_default_na=True)
    return "\n".join(render(table, protocol, spec.get("wall_time_s"), heading,
                            spec.get("runs_computed"))) + "\n"
