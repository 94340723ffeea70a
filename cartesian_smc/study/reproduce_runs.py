"""The simulations of :func:`~.reproduce.reproduce`: each distinct run once, in shared batches.

The experiments, their dt/2 checks, the studies' sweep and the K_d × γ_p study
name some runs more than once: the γ_p grids hold Table 2's γ_p and the tuned
ones, the parameter-error grids +95 % (the experiments' error), the Γ grid
Table 2's Γ, the K_d grid Table 2's K_d.  :func:`run_key` says when two
scenarios are the same run, and :class:`Runs` simulates each such run once:
every part's runs are cut together into batches of about equal cost
(:func:`~.sweep.chunks`: alike runs share a lockstep batch, whichever part
asked for them), all submitted to the pool at once, so that no part waits for
another one to end and no core idles between them.  A worker sends back a
recorded result only where this process needs one (the experiments, the
K_d × γ_p runs) and a sweep row otherwise, its metrics computed there.
"""

from __future__ import annotations

import json
from concurrent.futures.process import BrokenProcessPool

from ..control.gain_rules import PAPER_GAINS
from ..errors import SweepStoppedError
from ..io.processes import finished
from .building import run_batch
from .sweep import Point, chunks, outcome_columns, point_row

__all__ = ["run_key", "Runs"]


def run_key(scenario) -> str:
    """What determines a scenario's numbers, as text: two scenarios with one key are one run.

    The scenario's settings without its name (a label), with the paper's
    controllers on the paper's arm given Table 2's gains where the scenario
    leaves them out (:func:`~.building.build` fills them in so), and a number
    given for a vector gain of Table 2 (K_d, α, γ_p) as the vector it
    broadcasts to (the laws broadcast it so: the same floats).
    """
    settings = scenario.as_dict()
    settings.pop("name")
    table = PAPER_GAINS.get(scenario.controller) if scenario.robot == "paper" else None
    if table is not None:
        gains = {**table, **scenario.gains}
        for name, value in gains.items():
            if isinstance(table.get(name), tuple) and isinstance(value, (int, float)):
                value = (float(value),) * len(table[name])
            gains[name] = list(value) if isinstance(value, tuple) else value
        settings["gains"] = gains
    return json.dumps(settings, sort_keys=True)


def _simulate(part) -> list:
    """Run a part's scenarios batched in lockstep (in a worker): per run, (result, row columns).

    ``part`` holds (scenario, wants its result, wants a row) per run; the result
    (or the exception that stopped the run) is sent back only when wanted, the
    row's outcome columns (:func:`~.sweep.outcome_columns`) only when wanted.
    """
    ran = run_batch([scenario for scenario, _, _ in part], with_plants=True)
    return [
        (outcome if result else None,
         outcome_columns(scenario.controller, outcome, plant) if row else None)
        for (scenario, result, row), (outcome, plant) in zip(part, ran, strict=True)
    ]


class Runs:
    """Every run of a reproduction, each distinct one simulated once, in batches on one pool.

    Ask for every run first: :meth:`want` for scenarios' recorded results,
    :meth:`ask_rows` for sweep points' rows; :meth:`start` cuts them all into
    batches and submits them at once.  Then :meth:`rows` gives the rows of some
    of those points as their batches finish (a sweep's ``runner``), and
    :meth:`results` the results; either takes, while it waits, the outcomes of
    every batch that finishes, for the others.

    Parameters
    ----------
    pool : concurrent.futures.Executor or None
        Where the batches run (None: in this process, when they are started).
    workers : int
        The workers the batches are cut for (:func:`~.sweep.chunks`).
    """

    def __init__(self, pool, workers: int):
        self._pool, self._workers = pool, workers
        self._scenarios = {}  # key -> the scenario simulated (the first one asked for)
        self._wants_result, self._wants_row = set(), set()
        self._results = {}  # key -> Result (or the exception that stopped it)
        self._columns = {}  # key -> the row's outcome columns
        self._futures = None  # future -> the keys of its batch, once started

    def _add(self, scenario) -> str:
        if self._futures is not None:
            raise RuntimeError("every run is asked for before the runs start")
        key = run_key(scenario)
        self._scenarios.setdefault(key, scenario)
        return key

    def want(self, scenarios) -> list:
        """Ask for the recorded results of ``scenarios``; their keys, in order."""
        keys = [self._add(s) for s in scenarios]
        self._wants_result.update(keys)
        return keys

    def ask_rows(self, points) -> None:
        """Ask for the rows of sweep ``points``."""
        self._wants_row.update(self._add(p.scenario) for p in points)

    def start(self) -> None:
        """Cut every run asked for into batches (:func:`~.sweep.chunks`) and submit them all."""
        keys = list(self._scenarios)
        runs = [Point(i, self._scenarios[k].controller, 0, {}, self._scenarios[k])
                for i, k in enumerate(keys)]
        self._futures = {}
        for batch in chunks(runs, self._workers):
            part = [keys[p.index] for p in batch]
            work = [(self._scenarios[k], k in self._wants_result, k in self._wants_row)
                    for k in part]
            if self._pool is None:
                self._take(part, _simulate(work))
            else:
                self._futures[self._pool.submit(_simulate, work)] = part

    def _take(self, keys, outcomes) -> None:
        for key, (result, columns) in zip(keys, outcomes, strict=True):
            if result is not None:
                self._results[key] = result
            if columns is not None:
                self._columns[key] = columns

    def _wait(self, ready):
        """Take batches' outcomes as they finish, until ``ready()``; yield after each one."""
        if ready():
            return
        try:
            for future in finished(list(self._futures)):
                self._take(self._futures.pop(future), future.result())
                yield
                if ready():
                    return
        except BrokenProcessPool as exc:
            raise SweepStoppedError(f"a local worker process died ({exc})") from None

    def rows(self, points):
        """The rows of ``points`` (asked for before :meth:`start`), as their batches finish.

        Yields
        ------
        dict
            One row per point (:func:`~.sweep.point_row`).
        """
        waiting = {}
        for point in points:
            key = run_key(point.scenario)
            if key not in self._wants_row:
                raise RuntimeError(f"the row of point {point.index} was not asked for")
            waiting.setdefault(key, []).append(point)

        def ready():
            return not waiting

        def taken():
            for key in [k for k in waiting if k in self._columns]:
                for point in waiting.pop(key):
                    yield point_row(point, self._columns[key])

        yield from taken()
        for _ in self._wait(ready):
            yield from taken()

    def results(self, keys) -> list:
        """The recorded results of ``keys`` (from :meth:`want`), waiting for them.

        Raises
        ------
        Exception
            The error that stopped one of these runs.
        """
        for _ in self._wait(lambda: all(k in self._results for k in keys)):
            pass
        outcomes = [self._results[k] for k in keys]
        for outcome in outcomes:
            if isinstance(outcome, Exception):
                raise outcome
        return outcomes
