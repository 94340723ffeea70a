"""Parameter sweeps: grids and seeded Monte Carlo over scenario fields, resumable, in parallel.

A sweep is a list of :class:`Point` (one scenario each) built by :func:`grid`
or :func:`monte_carlo` from base scenarios and the fields to vary
(:func:`parse_vary` reads ``"param_error=-0.95:0.95:21"``).  :func:`sweep` runs
them on a local process pool (default, one process per core) or on a Dask
cluster (``scheduler="tcp://..."``, needs the ``cluster`` extra) and returns one
row per point as a ``pandas.DataFrame``:

=================== ==================================================================
column              meaning
=================== ==================================================================
index               position of the point in the sweep
point_id            digest of the point's scenario (what makes a rerun skip it)
name, controller    the scenario's name and its controller
seed                the seed of random parameter errors and of noise
<varied fields>     the value of each varied field
status              ``complete``, ``diverged``, ``singular`` (a singular (estimated)
                    Jacobian stopped it), ``unreachable`` (path out of the workspace),
                    ``invalid`` (a setting refused when the run was built, e.g. a gain ≤ 0)
reason              why it failed (empty when complete)
settling_time_s     first time after which the error stays within 1 mm (NaN: never)
rms_error_m         RMS of the error norm over the last third of the run
max_error_m         its maximum over the last third
final_error_m       error norm at the end
peak_torque_Nm      largest |u| over joints and time
torque_tv_Nm_per_s  torque total variation per second, largest over joints
torque_hf_fraction  fraction of torque power above 50 Hz, largest over joints
meets_claim         the paper's claim for this controller holds (see
                    :mod:`cartesian_smc.report`: Case 1 within 1 mm, Case 2 within 1 mm
                    by 2.5 s, TBG within 1 mm at and after t_b)
=================== ==================================================================

A failed point is a row, not a crash of the sweep.  With an output folder,
rows are appended to ``rows.csv`` as points finish; a rerun with the same
folder skips the points already there, so an interrupted sweep loses nothing
(a line cut by a kill is dropped and its point rerun).  ``sweep.json`` in the
folder records which points the sweep holds (and the package version that
computed them), and a different sweep is refused there.  Rows depend only on
their scenario, so the table of an interrupted and resumed sweep equals that
of an uninterrupted one.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import SimulationError, SingularJacobianError, WorkspaceError
from .experiments import _GAIN_NAMES, CONTROLLERS, Scenario, run
from .files import write_text

__all__ = [
    "FIELDS",
    "Vary",
    "Point",
    "parse_vary",
    "grid",
    "monte_carlo",
    "concatenate",
    "load",
    "run_point",
    "sweep",
    "sweep_figures",
]

#: Fields of a :class:`~cartesian_smc.experiments.Scenario` that a sweep can vary (unit).
_SCENARIO_FIELDS = {
    "dynamic_error": "relative",
    "kinematic_error": "relative",
    "period": "s",
    "noise_q": "rad",
    "noise_v": "rad/s",
    "control_dt": "s",
    "payload_mass": "kg",
    "payload_time": "s",
    "viscous": "N·m·s/rad",
    "coulomb": "N·m",
    "sign_width": "m/s",
}
#: Gains that a sweep can vary, one value for every axis (unit).
_GAIN_FIELDS = {
    "K_d": "N·m·s/rad",
    "alpha": "1/s",
    "gamma_p": "m/s²",
    "kappa": "1/s",
    "Gamma": "-",
    "t_b": "s",
}
#: Everything a sweep can vary, with its unit; ``param_error`` sets the dynamic and the
#: kinematic error together, ``q0[i]`` the initial position of joint i (rad).
FIELDS = {
    "param_error": "relative",
    **_SCENARIO_FIELDS,
    **_GAIN_FIELDS,
    "q0[0]": "rad",
    "q0[1]": "rad",
}

_METRICS = (
    "settling_time_s",
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "peak_torque_Nm",
    "torque_tv_Nm_per_s",
    "torque_hf_fraction",
)
_COLUMNS = ("index", "point_id", "name", "controller", "seed")
_OUTCOME = ("status", "reason", *_METRICS, "meets_claim")


@dataclass(frozen=True)
class Vary:
    """One varied field and its values."""

    field: str
    values: tuple


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its position, the values that define it, and its scenario."""

    index: int
    controller: str
    seed: int
    values: dict
    scenario: Scenario = field(repr=False)

    @property
    def point_id(self) -> str:
        text = json.dumps(self.scenario.as_dict(), sort_keys=True)
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def parse_vary(spec: str) -> Vary:
    """Read ``"field=start:stop:count"`` (inclusive, evenly spaced) or ``"field=v1,v2,..."``.

    Raises
    ------
    ValueError
        No ``=``, an unknown field (the message lists the known ones), a
        non-numeric value, or an empty range (count < 1).
    """
    name, sep, values = spec.partition("=")
    name = name.strip()
    if not sep:
        raise ValueError(f"--vary {spec!r}: expected FIELD=START:STOP:COUNT or FIELD=V1,V2,...")
    if name not in FIELDS:
        raise ValueError(f"--vary {spec!r}: unknown field {name!r}; known: {sorted(FIELDS)}")
    try:
        if ":" in values:
            start, stop, count = values.split(":")
            count = float(count)
            if count != int(count):
                raise ValueError
            numbers = tuple(np.linspace(float(start), float(stop), int(count)).tolist())
        else:
            numbers = tuple(float(v) for v in values.split(",") if v.strip())
    except ValueError:
        raise ValueError(
            f"--vary {spec!r}: values must be numbers, as START:STOP:COUNT (COUNT an integer) "
            "or V1,V2,..."
        ) from None
    if not numbers or not all(math.isfinite(v) for v in numbers):
        raise ValueError(f"--vary {spec!r}: empty range or non-finite values; nothing to sweep")
    return Vary(name, numbers)


def _apply(scenario: Scenario, name: str, value: float) -> Scenario:
    """The scenario with the field ``name`` set to ``value``."""
    if name == "param_error":
        return scenario.replace(dynamic_error=value, kinematic_error=value)
    if name in _SCENARIO_FIELDS:
        return scenario.replace(**{name: value})
    if name in _GAIN_FIELDS:
        if name not in _GAIN_NAMES[scenario.controller]:
            raise ValueError(
                f"gain {name!r} does not apply to {scenario.controller}; its gains: "
                f"{sorted(_GAIN_NAMES[scenario.controller])}"
            )
        return scenario.replace(gains={name: value})
    joint = int(name[3:-1])
    q0 = list(scenario.q0)
    q0[joint] = value
    return scenario.replace(q0=tuple(q0))


def _bases(controllers, base: dict | None) -> list:
    """One base scenario per controller: the paper's experiment with ``base`` changes."""
    unknown = set(controllers) - set(CONTROLLERS)
    if unknown or not controllers:
        raise ValueError(f"controllers must be among {CONTROLLERS}, got {list(controllers)}")
    return [Scenario(c, name=c).replace(**(base or {})) for c in controllers]


def _point(index: int, base: Scenario, seed: int, values: dict) -> Point:
    """Point ``index``: ``base`` with the seed (of random errors and noise) and ``values``."""
    scenario = base.replace(seed=seed, noise_seed=seed)
    for name, value in values.items():
        scenario = _apply(scenario, name, value)
    return Point(index, scenario.controller, seed, values, scenario)


def grid(controllers, varies, seeds: int = 1, base: dict | None = None) -> list:
    """Every combination of the varied values, per controller and seed.

    Parameters
    ----------
    controllers : sequence of str
        Controllers to sweep (``"case1"``, ``"case2"``, ``"tbg"``).
    varies : sequence of Vary
        Fields and values; their product is the grid.
    seeds : int, optional
        Seeds 0 … seeds − 1 per grid point; a seed sets both the random
        parameter errors (with ``random_error``) and the noise.
    base : dict, optional
        Scenario fields changed for every point (e.g. ``{"random_error": True}``).
    """
    if seeds < 1:
        raise ValueError(f"seeds must be ≥ 1, got {seeds!r}")
    combos = [{}]
    for vary in varies:
        combos = [{**c, vary.field: v} for c in combos for v in vary.values]
    points = []
    for scenario in _bases(controllers, base):
        for values in combos:
            for seed in range(seeds):
                points.append(_point(len(points), scenario, seed, values))
    return points


def monte_carlo(controllers, ranges: dict, samples: int, seed: int = 0, base=None) -> list:
    """``samples`` points per controller, each field drawn uniformly from its range.

    Parameters
    ----------
    ranges : dict
        ``{field: (low, high)}`` for fields of :data:`FIELDS`.
    samples : int
        Points per controller.
    seed : int, optional
        Seed of the draw (and, point by point, of the random errors and noise).
    """
    unknown = set(ranges) - set(FIELDS)
    if unknown:
        raise ValueError(f"unknown fields {sorted(unknown)}; known: {sorted(FIELDS)}")
    if samples < 1:
        raise ValueError(f"samples must be ≥ 1, got {samples!r}")
    rng = np.random.default_rng(seed)
    points = []
    for scenario in _bases(controllers, base):
        for k in range(samples):
            values = {f: float(rng.uniform(lo, hi)) for f, (lo, hi) in ranges.items()}
            points.append(_point(len(points), scenario, seed + k, values))
    return points


def concatenate(*sweeps) -> list:
    """Several point lists as one sweep (indices renumbered in order)."""
    points = [p for s in sweeps for p in s]
    return [replace(p, index=i) for i, p in enumerate(points)]


def run_point(point: Point) -> dict:
    """Simulate one point; its row (a failed run is a row with its status and reason)."""
    from .metrics import summarize
    from .report import REPRODUCED, claim_case1, claim_case2, claim_tbg

    row = {"index": point.index, "point_id": point.point_id, "name": point.scenario.name}
    row["controller"] = point.controller
    row.update(seed=point.seed, **point.values)
    row.update({k: math.nan for k in _METRICS}, status="complete", reason="", meets_claim=False)
    try:
        result = run(point.scenario)
    except SimulationError as exc:
        singular = isinstance(exc.__cause__, SingularJacobianError)
        row.update(status="singular" if singular else "diverged", reason=str(exc))
        return row
    except WorkspaceError as exc:
        row.update(status="unreachable", reason=str(exc))
        return row
    except ValueError as exc:  # a setting refused when the run is built, e.g. a gain ≤ 0
        row.update(status="invalid", reason=str(exc))
        return row
    m = summarize(result)
    claim = {"case1": claim_case1, "case2": claim_case2, "tbg": claim_tbg}[point.controller]
    row.update(
        settling_time_s=m["settling_time_s"],
        rms_error_m=m["rms_error_m"],
        max_error_m=m["max_error_m"],
        final_error_m=m["final_error_m"],
        peak_torque_Nm=max(m["peak_torque_Nm"]),
        torque_tv_Nm_per_s=max(m["torque_total_variation_Nm_per_s"]),
        torque_hf_fraction=max(m["torque_hf_fraction"]),
        meets_claim=claim(result).verdict == REPRODUCED,
    )
    return row


# ------------------------------------------------------------------- execution
def _local(points, workers):
    if workers <= 1:
        for point in points:
            yield run_point(point)
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for future in as_completed([pool.submit(run_point, p) for p in points]):
            yield future.result()


def _dask(points, scheduler):
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise ImportError(
            "a Dask scheduler needs dask.distributed: pip install 'cartesian-smc[cluster]'"
        ) from None
    with Client(scheduler, timeout=10) as client:
        futures = client.map(run_point, points, pure=False)
        for future in dask_completed(futures):
            yield future.result()


class _Table:
    """``rows.csv`` of a sweep folder: appended row by row, read back exactly."""

    def __init__(self, folder: Path, columns, ids):
        self.path = folder / "rows.csv"
        self.columns = list(columns)
        folder.mkdir(parents=True, exist_ok=True)
        from . import __version__

        spec = folder / "sweep.json"
        wanted = {"point_ids": ids, "columns": self.columns, "version": __version__}
        if spec.exists():
            held = json.loads(spec.read_text())
            if held != wanted:
                raise ValueError(
                    f"{str(folder)!r} holds another sweep ({len(held.get('point_ids', []))} "
                    f"points, cartesian_smc {held.get('version')}); give a new output folder, "
                    "or delete that one"
                )
        else:
            write_text(spec, json.dumps(wanted))
        self._drop_cut_line()

    def _drop_cut_line(self):
        """A kill during a write leaves a line without its newline: drop it."""
        if not self.path.exists():
            return
        text = self.path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):
            write_text(self.path, text[: text.rfind("\n") + 1])

    def done(self) -> set:
        if not self.path.exists():
            return set()
        with open(self.path, newline="", encoding="utf-8") as fh:
            return {row["point_id"] for row in csv.DictReader(fh)}

    def append(self, row: dict):
        new = not self.path.exists() or self.path.stat().st_size == 0
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, self.columns, lineterminator="\n")
        if new:
            writer.writeheader()
        writer.writerow({k: _cell(row.get(k, math.nan)) for k in self.columns})
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(buffer.getvalue())  # one write per row
            fh.flush()

    def read(self):
        with open(self.path, newline="", encoding="utf-8") as fh:
            return _frame(list(csv.DictReader(fh)), self.columns)


_INTEGER_COLUMNS = {"index", "seed"}
_TEXT_COLUMNS = {"point_id", "name", "controller", "status", "reason"}


def _frame(rows, columns):
    """A DataFrame of rows (dicts, or CSV text cells) with the sweep's column types."""
    import pandas as pd

    def typed(column, value):
        if column in _TEXT_COLUMNS:
            return str(value)
        if column in _INTEGER_COLUMNS:
            return int(value)
        if column == "meets_claim":
            return value in (True, "True")
        return math.nan if value == "" else float(value)

    frame = pd.DataFrame(
        [[typed(c, row.get(c, "")) for c in columns] for row in rows], columns=list(columns)
    )
    return frame.sort_values("index").reset_index(drop=True)


def load(folder):
    """The table of the sweep in ``folder`` (its ``rows.csv``), as written so far."""
    folder = Path(folder)
    spec = json.loads((folder / "sweep.json").read_text())
    with open(folder / "rows.csv", newline="", encoding="utf-8") as fh:
        return _frame(list(csv.DictReader(fh)), spec["columns"])


def _cell(value):
    """A CSV cell: floats exactly (repr round-trips), NaN as empty."""
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return "" if math.isnan(value) else repr(value)
    return value


def sweep(
    points,
    out=None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
):
    """Run the points of a sweep; return the table of rows (see the module docstring).

    Parameters
    ----------
    points : list of Point
        From :func:`grid` or :func:`monte_carlo`.
    out : str or Path, optional
        Folder for ``rows.csv`` (appended as points finish) and ``sweep.json``;
        points already in it are not run again.  Without it, nothing is written.
    workers : int, optional
        Local processes (default: one per core); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``) to run the points on.
    progress : bool, optional
        Show a progress bar (points done, rate, time left) on stderr.

    Returns
    -------
    pandas.DataFrame
        One row per point, in the order of ``points``.
    """
    from tqdm import tqdm

    points = list(points)
    fields = list(dict.fromkeys(f for p in points for f in p.values))
    columns = [*_COLUMNS, *fields, *_OUTCOME]
    table = _Table(Path(out), columns, [p.point_id for p in points]) if out else None
    done = table.done() if table else set()
    pending = [p for p in points if p.point_id not in done]
    workers = workers or os.cpu_count() or 1
    rows = []
    runner = _dask(pending, scheduler) if scheduler else _local(pending, workers)
    with tqdm(
        total=len(points),
        initial=len(points) - len(pending),
        unit="point",
        disable=not progress,
        smoothing=0.1,
    ) as bar:
        for row in runner:
            if table:
                table.append(row)
            else:
                rows.append(row)
            bar.update()
    return table.read() if table else _frame(rows, columns)


# ---------------------------------------------------------------------- figures
def sweep_figures(frame, fields, out) -> list:
    """Error against each varied field per controller, and a heat map for two fields.

    Writes ``error_vs_<field>.png`` per field and, with two fields,
    ``heatmap_<field1>_<field2>_<name>.png`` per scenario name: the median over seeds of
    the RMS tracking error (mm, log scale); failed points are marked ✕.
    """
    from . import plots

    out = Path(out)
    written = []
    for name in fields:
        fig = plots.sweep_line_figure(frame, name, FIELDS[name])
        written.append(plots.save(fig, out / f"error_vs_{_safe(name)}.png"))
    if len(fields) == 2:
        for name in frame["name"].unique():
            fig = plots.sweep_heatmap_figure(frame[frame["name"] == name], fields, name)
            file = f"heatmap_{_safe(fields[0])}_{_safe(fields[1])}_{name}.png"
            written.append(plots.save(fig, out / file))
    return written


def _safe(name: str) -> str:
    return name.replace("[", "").replace("]", "")
