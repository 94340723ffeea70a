"""One seeded search of the same budget for every controller: Optuna's TPE, asked in rounds.

Each controller's gains (its declared :func:`~.protocol.gain_space`) are
searched by Optuna's tree-structured Parzen estimator (TPE, Bergstra et al.
2011) from the same seed, with the same number of trials, each trial scored on
the same tuning cases (:func:`~.protocol.tuning_cases`).  Why TPE: it handles
mixed log/linear bounds and 2–6 dimensions with a few dozen trials, and its
ask/tell interface lets a round of trials be asked at once (with a constant
liar for the ones still running), so that a round's runs — of every
controller and robot together — go through the batched rollouts in lockstep
on the process pool.  CMA-ES needs larger populations than a budget of 32
trials affords, and a grid of 5 values over 6 gains would cost 15 625 trials.

A trial's objective is the mean over its cases of the RMS task error over
the last third (m), a run that fails (diverges, stops, is refused) or chatters
(:data:`~cartesian_smc.study.metrics.CHATTERING_LIMIT_FRACTION`) counting as
:data:`FAILED_ERROR_M`.  The arithmetic mean weighs the large errors of the
large parameter errors (a geometric mean would be ruled by the exact-model
case, where a model-based law reaches 1e-9 m).

Each round is a sweep in its own folder: an interrupted benchmark rerun with
the same protocol replays the rounds already done (the seeded sampler asks
the same trials when told the same values) and runs only what is missing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from ...control.gain_space import resolve
from ...control.protocol import is_custom
from ..building import build
from ..sweep import Point, sweep
from .protocol import case_scenario, gain_space, tuning_cases

__all__ = ["FAILED_ERROR_M", "Search", "Estimates", "tune", "case_gains", "run_error"]

#: The error (m) a failed or chattering run counts as in the objective.
FAILED_ERROR_M = 1.0


def run_error(row) -> float:
    """A row's RMS error (m), or :data:`FAILED_ERROR_M` if it failed or chatters."""
    error = row["rms_error_m"]
    if row["status"] != "complete" or row["chatters"] or not math.isfinite(error):
        return FAILED_ERROR_M
    return float(error)


class Estimates:
    """The estimated robot and q0 of each (robot, controller, case), built once.

    Every controller but Case 1 (given the exact kinematics) is given the same
    estimate of a case; a controller of one's own (``module:Class``), which
    need not keep its estimate as an attribute, reads it from OSC's.
    """

    def __init__(self):
        self._cache = {}

    def __call__(self, scenario):
        kind = "case1" if scenario.controller == "case1" else "other"  # case 1: exact kinematics
        key = (scenario.robot, kind, scenario.dynamic_error, scenario.random_error,
               scenario.seed, repr(scenario.as_dict().get("task")))
        if key not in self._cache:
            if is_custom(scenario.controller):
                scenario = replace(scenario, controller="osc", gains={})
            built = build(scenario)
            controller = built[1]
            self._cache[key] = (getattr(controller, "estimate", None) or controller.model,
                                built.q0)
        return self._cache[key]


def case_gains(protocol, robot, controller, case, values, estimates, name):
    """The :class:`~..experiments.Scenario` of ``case`` with the searched ``values`` resolved
    on its estimated robot (``estimates``: an :class:`Estimates`)."""
    bare = case_scenario(protocol, robot, controller, case, {}, name)
    estimate, q0 = estimates(bare)
    return case_scenario(protocol, robot, controller, case,
                         resolve(gain_space(controller), values, estimate, q0), name)


@dataclass
class Search:
    """One controller's search on one robot: its Optuna study and history."""

    robot: str
    controller: str
    study: object
    distributions: dict
    history: list

    def best(self) -> dict:
        """The best trial: its values, objective and failed runs."""
        return min(self.history, key=lambda h: (h["objective_m"], h["trial"]))


def _search(protocol, robot, controller):
    import optuna

    sampler = optuna.samplers.TPESampler(
        seed=protocol.search_seed, multivariate=True, constant_liar=True,
        n_startup_trials=max(2, min(10, protocol.trials // 3)),
    )
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    distributions = {
        g.name: optuna.distributions.FloatDistribution(g.low, g.high, log=g.log)
        for g in gain_space(controller)
    }
    return Search(robot, controller, study, distributions, [])


def tune(protocol, folder, *, workers=None, pool=None, scheduler=None, progress=False):
    """Search every controller's gains on every robot; the searches with their histories.

    Parameters
    ----------
    protocol : Protocol
        Budget, tuning cases, robots and controllers.
    folder : Path
        Where each round's sweep is kept (``round_000`` …): a rerun resumes.
    workers, pool, scheduler, progress
        As :func:`~cartesian_smc.study.sweep.sweep`.

    Returns
    -------
    searches : list of Search
        In the order robot × controller.
    rounds : list of (pandas.DataFrame, list of Scenario)
        Each round's runs (the sweep's table) and their scenarios.
    """
    folder = Path(folder)
    cases = tuning_cases(protocol)
    estimates = Estimates()
    searches = [_search(protocol, r, c) for r in protocol.robots for c in protocol.controllers]
    done, rounds = 0, []
    for round_ in range(math.ceil(protocol.trials / protocol.trials_per_round)):
        count = min(protocol.trials_per_round, protocol.trials - done)
        asked, points = [], []
        for search in searches:
            for _ in range(count):
                trial = search.study.ask(search.distributions)
                first = len(points)
                for case in cases:
                    name = f"{search.controller} trial {trial.number}"
                    scenario = case_gains(protocol, search.robot, search.controller, case,
                                          trial.params, estimates, name)
                    points.append(Point(len(points), search.controller, case.seed,
                                        {"level": case.level, "trial": trial.number},
                                        scenario))
                asked.append((search, trial, first))
        frame = sweep(points, folder / f"round_{round_:03d}", workers=workers, pool=pool,
                      scheduler=scheduler, progress=progress)
        rounds.append((frame, [p.scenario for p in points]))
        rows = frame.to_dict("records")
        for search, trial, first in asked:
            errors = [run_error(r) for r in rows[first:first + len(cases)]]
            objective = sum(errors) / len(errors)
            search.study.tell(trial, objective)
            search.history.append({
                "trial": trial.number, "values": dict(trial.params), "objective_m": objective,
                "failed_runs": sum(e == FAILED_ERROR_M for e in errors),
            })
        done += count
    return searches, rounds
