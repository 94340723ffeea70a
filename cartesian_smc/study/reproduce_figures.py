"""The drawings of :func:`~cartesian_smc.study.reproduce.reproduce`: which, and each drawn alone.

:func:`figure_jobs` lists one reading's figures and animations as jobs
``(path, kind, runs, title)``; :func:`draw` draws one job and
:func:`sweep_figure` one study's figure, each in a worker process of the
reproduction's pool.
"""

from __future__ import annotations

import time
from pathlib import Path

from .reproduce_setup import READINGS, RUNS, TUNED_GAMMA_P

__all__ = ["figure_jobs", "sweep_figure", "draw", "ripple_traces"]


def figure_jobs(out: Path, results: dict, fine: dict, reading: str, animations: bool) -> list:
    """(path, kind, runs, title) of every drawing of one reading."""
    r = {k: results[(k, reading)] for k in RUNS}
    label = READINGS[reading]
    jobs = [
        (out / f"fig2_case1_{reading}.png", "tracking", [r["case1"]], f"Theorem 1, {label}"),
        (out / f"fig3_case2_{reading}.png", "tracking", [r["case2"]], f"Theorem 2, {label}"),
        (out / f"fig4_inputs_{reading}.png", "inputs", [r["case1"], r["case2"]], None),
        (out / f"fig5_tbg_{reading}.png", "tracking", [r["tbg"]], f"TBG, {label}"),
        (out / f"fig5_tbg_tuned_{reading}.png", "tracking", [r["tbg_tuned"]],
         f"TBG, γ_p = {TUNED_GAMMA_P['tbg']:g}, {label}"),
        (out / f"fig4_inputs_tuned_{reading}.png", "inputs",
         [r["case2_tuned"], r["tbg_tuned"]], None),
        (out / f"paths_{reading}.png", "paths", [r["case1"], r["case2"], r["tbg"]], None),
        (out / f"ripple_{reading}.png", "ripple",
         [r["case2_tuned"], fine[("case2_tuned", reading)], r["tbg_tuned"],
          fine[("tbg_tuned", reading)]],
         f"Torque ripple above the cut-off over the last 0.25 s, at dt and dt/2: {label}"),
    ]
    if animations:
        jobs += [(out / f"{k}_{reading}.html", "animation", [r[k]], None) for k in RUNS]
        jobs.append(
            (out / f"case2_vs_case1_{reading}.html", "animation", [r["case2"], r["case1"]], None)
        )
    return jobs


def sweep_figure(job):
    """A study's figure of the error against one field (runs in a worker process)."""
    from .sweep import sweep_figures

    frame, folder, field = job
    return sweep_figures(frame, [field], folder)


def draw(job):
    """Draw and save one figure or animation (runs in a worker process).

    Returns the path written and the seconds it took.
    """
    from ..view import plots

    start = time.perf_counter()
    path, kind, runs, title = job
    if kind == "animation":
        from ..view.result_view import ResultView

        ghost = runs[1] if len(runs) > 1 else None
        return ResultView(runs[0], ghost=ghost).write_html(path), time.perf_counter() - start
    if kind == "tracking":
        fig = plots.tracking_figure(runs[0], title)
    elif kind == "inputs":
        fig = plots.inputs_figure(runs)
    elif kind == "ripple":
        fig = plots.ripple_figure([ripple_traces(runs[k : k + 2]) for k in (0, 2)], title)
    elif kind == "kd":
        fig = plots.kd_gamma_p_figure(runs[0], READINGS)
    else:
        fig = plots.path_figure(runs)
    return plots.save(fig, path), time.perf_counter() - start


def ripple_traces(pair, seconds: float = 0.25):
    """(label, traces) of a run at dt and at dt/2: the ripple over the last ``seconds`` s."""
    from .ripple import ripple_cutoff, ripple_signal

    traces = []
    for r in pair:
        last = r.t >= r.t[-1] - seconds
        high = ripple_signal(r.t, r.u, ripple_cutoff(r))[last]
        traces.append((r.t[last], high, f"dt = {(r.t[1] - r.t[0]) * 1e3:g} ms"))
    name = pair[0].scenario.get("name") or pair[0].controller
    return name, traces
