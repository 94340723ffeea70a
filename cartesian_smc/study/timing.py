"""Timing helpers shared by the benchmark scripts and the notebooks.

A benchmark here is a median over many repeats, never an assertion: the
machines are shared and noisy, so only medians and ratios measured in the
same run are reported.
"""

from __future__ import annotations

import importlib.metadata
import itertools
import json
import os
import platform
import statistics
import timeit
from dataclasses import dataclass, replace

__all__ = ["Timing", "measure", "cycling", "format_table", "machine_info", "write_results"]


@dataclass(frozen=True)
class Timing:
    """Per-call cost of one function.

    Attributes
    ----------
    name : str
        What was timed.
    median, q1, q3 : float
        Median and quartiles of the per-call time over the repeats (µs).
    repeats, number : int
        Repeats, and calls per repeat.
    """

    name: str
    median: float
    q1: float
    q3: float
    repeats: int
    number: int

    def as_dict(self) -> dict:
        """The fields as a plain dict (for JSON)."""
        return dict(self.__dict__)

    def per(self, count: int) -> Timing:
        """The same timing per one of ``count`` items done by each call (a batch's runs)."""
        return replace(self, median=self.median / count, q1=self.q1 / count, q3=self.q3 / count)


def measure(name: str, fn, repeats: int = 50, number: int = 200) -> Timing:
    """Time ``fn()``: ``repeats`` batches of ``number`` calls, per-call µs.

    Parameters
    ----------
    name : str
        Label of the measurement.
    fn : callable
        Function of no argument.
    repeats : int, optional
        Number of batches; the statistics are over batches.
    number : int, optional
        Calls per batch.
    """
    fn()  # warm up
    per_call = [t / number * 1e6 for t in timeit.repeat(fn, repeat=repeats, number=number)]
    q1, median, q3 = statistics.quantiles(per_call, n=4) if repeats > 1 else per_call * 3
    return Timing(name, median, q1, q3, repeats, number)


def cycling(fn, arguments):
    """A function of no argument calling ``fn(*a)`` for each ``a`` of ``arguments`` in turn.

    Timing it visits several states instead of one (no cache can flatter the result).
    """
    supply = itertools.cycle(arguments).__next__
    return lambda: fn(*supply())


def format_table(rows, headers) -> str:
    """A plain-text table: ``rows`` of already formatted cells."""
    widths = [max(len(str(c)) for c in col) for col in zip(headers, *rows, strict=True)]
    line = "  ".join(f"{{:<{w}}}" for w in widths)
    out = [line.format(*headers), line.format(*("-" * w for w in widths))]
    out += [line.format(*map(str, r)) for r in rows]
    return "\n".join(out)


def machine_info(packages=("pin", "numpy", "scipy", "cartesian-smc")) -> dict:
    """What a timing depends on: CPU, cores, OS, Python and library versions."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if "model name" in line)
    except (OSError, StopIteration):
        pass
    versions = {}
    for name in packages:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "versions": versions,
    }


def write_results(out, stem: str, payload: dict, timings, title: str, reference=None, **chart):
    """Write a benchmark's ``<stem>.json`` (with :func:`machine_info`) and ``<stem>.png``.

    Parameters
    ----------
    out : Path
        Folder (created).
    stem : str
        File name without suffix.
    payload : dict
        The results; ``machine`` is added unless present.
    timings : list of Timing
        The bars of the chart (:func:`cartesian_smc.view.plots.timing_figure`).
    title : str
        Title of the chart.
    reference : (float, str), optional
        A vertical line on the chart (µs) and its label.
    **chart
        ``unit`` and ``per`` of :func:`~cartesian_smc.view.plots.timing_figure`.

    Returns
    -------
    list of Path
        The two files, each also printed.
    """
    from ..io.files import write_text
    from ..view import plots

    payload = {"machine": machine_info(), **payload}
    written = [write_text(out / f"{stem}.json", json.dumps(payload, indent=2))]
    fig = plots.timing_figure(list(timings), title, reference=reference, **chart)
    written.append(plots.save(fig, out / f"{stem}.png"))
    for path in written:
        print(f"wrote {path}")
    return written
