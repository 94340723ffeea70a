"""reproduce's runs: each distinct run simulated once, its rows and results those of its own run."""

import math

import numpy as np

from cartesian_smc.study import paper_experiments, reproduce_runs, run
from cartesian_smc.study.reproduce_runs import Runs, run_key
from cartesian_smc.study.sweep import Vary, grid, run_points

SHORT = {"duration": 0.5}


def test_run_key_names_one_run_by_its_numbers():
    """The name is a label; Table 2's gains left out or given (a vector gain as a number)
    are the same run; another value is another run."""
    case2 = paper_experiments(**SHORT)["case2"]
    assert run_key(case2) == run_key(case2.replace(name="γ_p case2", gains={"gamma_p": 0.01}))
    assert run_key(case2) == run_key(case2.replace(gains={"gamma_p": (0.01, 0.01)}))
    assert run_key(case2) != run_key(case2.replace(gains={"gamma_p": 0.02}))
    assert run_key(case2) != run_key(case2.replace(dt=5e-4))
    assert run_key(case2) != run_key(paper_experiments(**SHORT)["tbg"])


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(
        (isinstance(v, float) and math.isnan(v) and math.isnan(b[k])) or v == b[k]
        for k, v in a.items()
    )


def test_runs_simulate_each_distinct_run_once(monkeypatch):
    """A γ_p grid holding Table 2's γ_p and an experiment asked for as a result: the
    shared run is simulated once; every row equals run_points' row of its point, the
    result equals the run alone (bit for bit)."""
    simulated = []
    real = reproduce_runs.run_batch

    def counted(scenarios, **options):
        simulated.extend(scenarios)
        return real(scenarios, **options)

    monkeypatch.setattr(reproduce_runs, "run_batch", counted)
    experiment = paper_experiments(**SHORT)["case2"]
    points = grid(["case2"], [Vary("gamma_p", (0.01, 5.0))], base={**SHORT, "name": "γ_p"})
    runs = Runs(None, 1)
    (key,) = runs.want([experiment])
    runs.ask_rows(points)
    runs.start()
    rows = sorted(runs.rows(points), key=lambda r: r["index"])
    assert len(simulated) == 2  # three asked for, two distinct
    assert all(_same(a, b) for a, b in zip(rows, run_points(points), strict=True))
    (result,) = runs.results([key])
    alone = run(experiment)
    assert result.scenario == alone.scenario
    assert np.array_equal(result.u, alone.u) and np.array_equal(result.q, alone.q)
