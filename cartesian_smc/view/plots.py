"""The paper's figures (Figs. 2–5) and a path plot, from recorded results.

Each function takes results and returns a matplotlib Figure; nothing here
shows a window.  matplotlib is imported only in this module.  Figures are
built without pyplot (``matplotlib.figure.Figure``), so no GUI backend and no
global figure registry is involved: drawing works headless, in worker
processes, and in Jupyter, where a returned Figure shows inline.
"""

from __future__ import annotations

import textwrap

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter

__all__ = [
    "tracking_figure",
    "inputs_figure",
    "path_figure",
    "timing_figure",
    "sweep_line_figure",
    "sweep_heatmap_figure",
    "compare_figure",
    "ripple_figure",
    "kd_gamma_p_figure",
    "save",
    "subplots",
]

_AXES = ("x", "y")


def subplots(*grid, figsize, **kwargs):
    """(figure, axes) like ``pyplot.subplots``, without pyplot, laid out by constrained layout
    (legends and labels outside the axes included: :func:`save` draws the figure once)."""
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(*grid, **kwargs)


_TITLES = {
    "case1": "Theorem 1",
    "case2": "Theorem 2",
    "tbg": "TBG",
    "case2_tuned": "Theorem 2, tuned γ_p",
    "tbg_tuned": "TBG, tuned γ_p",
}


def _label(result) -> str:
    return result.scenario.get("name") or _TITLES.get(result.controller, result.controller)


def _coordinates(result) -> list:
    """(name, unit) of each task coordinate of a result (x, y for old results)."""
    if result.coordinates:
        return [tuple(c) for c in result.coordinates]
    return [(_AXES[i] if i < len(_AXES) else f"x{i}", "m") for i in range(result.x.shape[1])]


def tracking_figure(result, title: str | None = None):
    """(a) phase plane Δx against Δẋ per axis, (b) tracking errors over time (Figs. 2, 3, 5).

    Axes are labelled with the task's coordinates: position errors in mm; for a
    pose task, a third panel (c) gives the orientation errors in degrees.
    """
    title = title or _TITLES.get(result.controller, result.controller)
    coords = _coordinates(result)
    position = [i for i, (_, unit) in enumerate(coords) if unit == "m"]
    orientation = [i for i, (_, unit) in enumerate(coords) if unit == "rad"]
    panels = 3 if orientation else 2
    fig, axes = subplots(1, panels, figsize=(5 * panels, 4))
    ax_phase, ax_err = axes[0], axes[1]
    err, err_dot = result.error, result.error_dot
    for i in position:
        name = coords[i][0]
        ax_phase.plot(err[:, i], err_dot[:, i], label=f"Δ{name}")
        ax_phase.plot(err[0, i], err_dot[0, i], "o", color=ax_phase.lines[-1].get_color())
        ax_err.plot(result.t, err[:, i] * 1e3, label=f"Δ{name}")
    ax_phase.set(xlabel="position error (m)", ylabel="its rate (m/s)", title="(a) phase plane")
    # few ticks, in scientific notation: a pose task's small errors give long tick labels
    ax_phase.xaxis.set_major_locator(MaxNLocator(nbins=5))
    ax_phase.ticklabel_format(axis="both", style="sci", scilimits=(-2, 3))
    ax_err.set(xlabel="t (s)", ylabel="position error (mm)", title="(b) Cartesian tracking errors")
    fig.suptitle(title, fontsize=11)
    if orientation:
        ax_rot = axes[2]
        for i in orientation:
            ax_rot.plot(result.t, np.degrees(err[:, i]), label=f"Δ{coords[i][0]}")
        ax_rot.set(xlabel="t (s)", ylabel="orientation error (deg)",
                   title="(c) orientation errors")
    t_b = result.scenario.get("gains", {}).get("t_b") if result.controller == "tbg" else None
    if t_b:
        ax_err.axvline(t_b, color="k", ls=":", lw=1, label=f"t_b = {t_b} s")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    return fig


def inputs_figure(results, zoom_after: float = 0.1):
    """Control inputs per joint, one column per result (Fig. 4).

    The top row shows the whole run; the bottom row the same torques from
    ``zoom_after`` s on, on their own scale, so that the torques after the
    first instant (Case 1 starts at about 1000 N·m) can be read.
    """
    fig, axes = subplots(2, len(results), figsize=(5 * len(results), 6.5), squeeze=False)
    for col, (result, letter) in enumerate(zip(results, "abcdefgh", strict=False)):
        later = result.t >= zoom_after
        title = f"({letter}) {_TITLES.get(result.controller, result.controller)}: {_label(result)}"
        for row, mask in ((0, slice(None)), (1, later)):
            ax = axes[row, col]
            for j in range(result.u.shape[1]):
                ax.plot(result.t[mask], result.u[mask, j], label=f"u{j + 1}", lw=0.8)
            ax.grid(alpha=0.3)
            ax.set(xlabel="t (s)", ylabel="torque (N·m)")
        axes[0, col].set_title(title, fontsize=10)
        axes[0, col].legend()
        axes[1, col].set_title(f"the same from t = {zoom_after:g} s", fontsize=9)
    return fig


def path_figure(results):
    """The end-effector paths beside the desired one, in the first two position coordinates."""
    fig, ax = subplots(figsize=(5.5, 5))
    (a, _), (b, _) = _coordinates(results[0])[:2]
    ax.plot(results[0].x_d[:, 0], results[0].x_d[:, 1], "k--", lw=1, label="desired")
    for result in results:
        ax.plot(result.x[:, 0], result.x[:, 1], label=_label(result))
    ax.plot(*results[0].x[0, :2], "ko", ms=4)
    ax.set(xlabel=f"{a} (m)", ylabel=f"{b} (m)", title="End-effector paths", aspect="equal")
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


#: The units a timing chart can show its bars in, and their size in µs.
TIME_UNITS = {"µs": 1.0, "ms": 1e3, "s": 1e6}


def timing_figure(timings, title: str, reference=None, unit: str = "µs", per: str = "call"):
    """Horizontal bars of median cost with quartile whiskers.

    Parameters
    ----------
    timings : list of cartesian_smc.study.timing.Timing
        The bars, top to bottom (their times in µs).
    title : str
        Title of the chart.
    reference : (float, str), optional
        A vertical line (µs) and its label, e.g. ``(1000.0, "1 kHz period")``.
    unit : {"µs", "ms", "s"}, optional
        The unit the bars are drawn and labelled in.
    per : str, optional
        What one timing is of, for the axis label ("call", "sweep").
    """
    if unit not in TIME_UNITS:
        raise ValueError(f"unit must be one of {sorted(TIME_UNITS)}, got {unit!r}")
    scale = 1.0 / TIME_UNITS[unit]
    fig, ax = subplots(figsize=(8, 0.42 * len(timings) + 1.5))
    fig.get_layout_engine().set(w_pad=6 / 72)  # the longest name's first letter inside the figure
    timings = timings[::-1]
    medians = [t.median * scale for t in timings]
    spread = [[(t.median - t.q1) * scale for t in timings],
              [(t.q3 - t.median) * scale for t in timings]]
    rows = np.arange(len(timings))  # positions, not names: two bars may share a name
    ax.barh(rows, medians, xerr=spread, color="#1f77b4", capsize=3)
    ax.set_yticks(rows, [t.name for t in timings])
    ax.set_ylim(-0.6, len(timings) - 0.4)
    for y, t in zip(rows, timings, strict=True):
        ax.text(t.q3 * scale * 1.2, y, f"{t.median * scale:.3g}", va="center", fontsize=8)
    if reference is not None:
        ax.axvline(reference[0] * scale, color="#d62728", lw=1, label=reference[1])
        ax.legend(loc="lower right", fontsize=8)
    ax.set_xscale("log")
    low, high = ax.get_xlim()
    if high < 100 * low:  # within two decades: 1, 2 and 5 of each, in plain numbers
        ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels collide
    ax.set_xlabel(f"median time per {per} ({unit}, log scale); whiskers: quartiles")
    ax.set_title(textwrap.fill(title, 60), fontsize=10)  # within the axes, in characters
    ax.grid(axis="x", alpha=0.3, which="both")
    return fig


def _median_error_mm(frame, by):
    """Median over seeds of the RMS error (mm) of complete runs, and the failed points."""
    ok = frame[frame["status"] == "complete"]
    median = ok.groupby(by)["rms_error_m"].median() * 1e3
    failed = frame[frame["status"] != "complete"].groupby(by).size()
    return median, failed


def sweep_line_figure(frame, field: str, unit: str):
    """RMS tracking error against one varied field, one line per controller.

    One line per scenario name (the controller's, unless the sweep named it);
    the other varied fields are pooled with the seeds (median over all of them).
    """
    fig, ax = subplots(figsize=(8.5, 4))
    pooled = frame.groupby(["name", field]).size().max() > 1
    any_failed = bool((frame["status"] != "complete").any())
    for name, rows in frame.groupby("name", sort=False):
        median, failed = _median_error_mm(rows, field)
        line = ax.plot(median.index, median.values, "o-", ms=3, label=_TITLES.get(name, name))
        if len(failed):
            top = median.max() if len(median) else 1.0
            ax.plot(failed.index, [top] * len(failed), "x", color=line[0].get_color(), ms=7)
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":", label="1 mm")
    ax.set_yscale("log")
    values = frame[field].to_numpy(dtype=float)
    if np.all(values > 0) and values.max() / values.min() >= 100:
        ax.set_xscale("log")  # gains over decades, e.g. γ_p from 0.01 to 100
    ax.set(xlabel=f"{field} ({unit})", ylabel="RMS error, last third (mm)")
    notes = [n for n, on in (("median over seeds", pooled), ("✕: a run failed", any_failed)) if on]
    ax.set_title(
        f"Tracking error against {field}" + (f" ({'; '.join(notes)})" if notes else ""),
        fontsize=10,
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def sweep_heatmap_figure(frame, fields, name: str, units=None):
    """Median RMS error (mm, log colour) over two varied fields for one scenario name.

    ``units`` maps a field to its unit, written on its axis.
    """
    from matplotlib.colors import LogNorm

    median, failed = _median_error_mm(frame, list(fields))
    xs = sorted(frame[fields[0]].unique())
    ys = sorted(frame[fields[1]].unique())
    grid = np.full((len(ys), len(xs)), np.nan)
    for (x, y), value in median.items():
        grid[ys.index(y), xs.index(x)] = value
    fig, ax = subplots(figsize=(6, 4.5))
    finite = grid[np.isfinite(grid)]
    norm = LogNorm(vmin=max(finite.min(), 1e-4), vmax=finite.max()) if finite.size else None
    # the grid values as categories, evenly spaced: a sweep's values are discrete
    mesh = ax.pcolormesh(np.arange(len(xs)), np.arange(len(ys)), grid, norm=norm,
                         cmap="viridis", shading="nearest")
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
    for x, y in failed.index:
        ax.plot(xs.index(x), ys.index(y), "rx", ms=8)
    fig.colorbar(mesh, ax=ax, label="median RMS error (mm)")
    units = units or {}
    ax.set(
        xlabel=f"{fields[0]} ({units.get(fields[0], '-')})",
        ylabel=f"{fields[1]} ({units.get(fields[1], '-')})",
    )
    failed_note = " (✕: a run failed)" if len(failed) else ""
    ax.set_title(f"{_TITLES.get(name, name)}{failed_note}", fontsize=10)
    return fig


def compare_figure(frame):
    """(a) RMS error against the parameter error per controller, (b) error against effort.

    One line (a) and one colour (b) per controller; line style per robot and
    gravity reading.  (b) is a Pareto plot: RMS error over the last third
    against ∫ uᵀu dt, each run a point (the lower left is better on both).
    """
    fig, (ax_err, ax_pareto) = subplots(1, 2, figsize=(13, 4.8))
    done = frame[frame["status"] == "complete"]
    controllers = list(dict.fromkeys(frame["controller"]))
    colors = {c: f"C{i % 10}" for i, c in enumerate(controllers)}
    styles = ["-", "--", ":", "-."]
    markers = ["o", "s", "^", "D"]
    names = list(dict.fromkeys(done["name"]))
    for k, name in enumerate(names):
        rows = done[done["name"] == name]
        for controller, group in rows.groupby("controller", sort=False):
            med = group.groupby("param_error")["rms_error_m"].median() * 1e3
            ax_err.plot(med.index, med.values, styles[k % 4], marker=markers[k % 4], ms=5,
                        mfc="none" if k else None, color=colors[controller],
                        label=f"{controller}, {name}")
            ax_pareto.scatter(group["control_energy_N2m2s"], group["rms_error_m"] * 1e3, s=30,
                              marker=markers[k % 4], facecolors="none" if k else colors[controller],
                              edgecolors=colors[controller],
                              label=controller if k == 0 else None)
    for k, name in enumerate(names):  # the marker of each robot and gravity reading
        ax_pareto.scatter([], [], marker=markers[k % 4], facecolors="none" if k else "k",
                          edgecolors="k", label=name)
    ax_err.set(yscale="log", xlabel="parameter error (relative)",
               ylabel="RMS error, last third (mm)", title="(a) tracking error against model error")
    ax_pareto.set(xscale="log", yscale="log", xlabel="control effort ∫ uᵀu dt (N²·m²·s)",
                  ylabel="RMS error, last third (mm)", title="(b) error against effort")
    for ax in (ax_err, ax_pareto):
        ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
        ax.grid(alpha=0.3, which="both")
    ax_err.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax_pareto.legend(fontsize=7)
    return fig


def ripple_figure(panels, title: str):
    """Torque ripple traces at several steps, one row per run, one column per joint.

    ``panels`` is a list of (run label, traces), each trace (t (s) shape (N,),
    ripple (N·m) shape (N, n), label of the step).
    """
    n = panels[0][1][0][1].shape[1]
    fig, axes = subplots(len(panels), n, figsize=(5.5 * n, 2.6 * len(panels)), squeeze=False)
    for row, (run, traces) in enumerate(panels):
        for (t, high, step), style in zip(traces, ("-", "--", ":"), strict=False):
            for j in range(n):
                axes[row, j].plot(t, high[:, j], style, lw=0.8, label=step)
        for j in range(n):
            ax = axes[row, j]
            ax.set(xlabel="t (s)", ylabel=f"u{j + 1} ripple (N·m)", title=f"{run}, joint {j + 1}")
            ax.title.set_fontsize(9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(title, fontsize=10)
    return fig


def kd_gamma_p_figure(rows, readings):
    """The K_d × γ_p study: RMS error (mm, log colour) per K_d factor and γ_p, per reading.

    ``rows`` from :func:`cartesian_smc.study.reproduce_studies.kd_rows`; each cell is
    annotated with the time from which the sliding mode holds (at dt; "–": never, or
    only in the last third) and the peak torque of joint 1 (N·m); discrete axes.
    """
    from matplotlib.colors import LogNorm

    factors = sorted({k[1] for k in rows})
    gammas = sorted({k[2] for k in rows})
    fig, axes = subplots(1, len(readings), figsize=(5.2 * len(readings), 4.2), squeeze=False)
    values = [r["rms_error_m"] * 1e3 for r in rows.values()]
    norm = LogNorm(vmin=max(min(values), 1e-4), vmax=max(values))
    for ax, (reading, label) in zip(axes[0], readings.items(), strict=True):
        grid = np.array([[rows[(reading, f, g)]["rms_error_m"] * 1e3 for g in gammas]
                         for f in factors])
        mesh = ax.pcolormesh(np.arange(len(gammas)), np.arange(len(factors)), grid, norm=norm,
                             cmap="viridis", shading="nearest")
        for i, f in enumerate(factors):
            for k, g in enumerate(gammas):
                r = rows[(reading, f, g)]
                when = f"{r['sliding_from_s']:.2f} s" if r["forms"] else "–"
                ax.text(k, i, f"{when}\n{r['peak_torque_Nm'][0]:.0f} N·m", ha="center",
                        va="center", fontsize=8, color="w" if grid[i, k] < 1 else "k")
        ax.set_xticks(range(len(gammas)), [f"{g:g}" for g in gammas])
        ax.set_yticks(range(len(factors)), [f"× {f:g}" for f in factors])
        ax.set(xlabel="γ_p (m/s²)", ylabel="K_d / Table 2's", title=label)
        ax.title.set_fontsize(9)
    fig.colorbar(mesh, ax=axes[0].tolist(), label="RMS error, last third (mm)")
    fig.suptitle("Case 2: sliding from (s, at dt) and peak torque of joint 1", fontsize=10)
    return fig


def save(fig, path):
    """Save a figure atomically as PNG (110 dpi) and close it; return the path.

    The figure is laid out once (its constrained layout, if it has one) and
    drawn once: ``savefig`` would lay it out and draw it twice (a pass without
    rendering to place the decorations, then the real one), for the same pixels.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from ..io.files import atomic_path

    fig.set_dpi(110)
    canvas = FigureCanvasAgg(fig)
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
        fig.set_layout_engine("none")
    with atomic_path(path, suffix=".png") as tmp:
        canvas.print_png(tmp)
    return path
