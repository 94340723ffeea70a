"""Reproduce the paper's experiments into a folder: data, figures, studies, summary, report.

What runs is in :mod:`~cartesian_smc.study.reproduce_setup` (both gravity
readings, with equal weight); the report's text in
:mod:`~cartesian_smc.study.reproduce_report` and
:mod:`~cartesian_smc.study.reproduce_studies`.  :func:`reproduce` writes

* ``<run>_<reading>.npz`` — each recorded result (keys in :mod:`cartesian_smc.io.result`);
* ``fig2_case1_<reading>.png`` … ``fig5_tbg_<reading>.png``, the tuned runs'
  figures, the paths and ``ripple_<reading>.png`` (the tuned runs' ripple at dt
  and dt/2) — the paper's figures and the step check;
* ``<run>_<reading>.html`` — standalone meshcat animations;
* ``studies/`` — one resumable sweep (``rows.csv``) holding the studies the
  report rests on: Γ of Case 1, γ_p of Case 2 and the TBG (also at dt/2),
  seeded per-parameter errors and the uniform parameter error, each under both
  readings; and ``kd_gamma_p.png``, the K_d × γ_p study of Case 2;
* ``benchmark/`` — the paper's controllers beside the baselines, every one
  tuned by the same search and scored on held-out errors with the actuators
  saturated: the benchmark's report protocol
  (:meth:`~cartesian_smc.study.benchmark.protocol.Protocol.report`, a
  miniature; the full protocol's leaderboard is committed in the repository);
* ``summary.json`` (strict JSON) and ``report.md``.

Every run whose ripple the report states is also run at dt/2.  The
experiments, the studies and the K_d × γ_p study name some runs more than
once; each distinct run is simulated once, all of them cut together into batches on
one pool (:mod:`~cartesian_smc.study.reproduce_runs`).  The benchmark runs
alongside them from the start, in a thread of this process, on the same pool:
its search is a chain of rounds, each asked when the one before has ended, so
its tasks go to the pool first (:class:`~cartesian_smc.io.lanes.Lanes`), then
the figures and animations, drawn as soon as their runs are done, then the
other runs; this process meanwhile writes the results, summaries and the
K_d × γ_p table.  With ``ambiguities=True`` it also reruns
the experiments under the other open readings of the paper (circle speed, sign
of the error, gain after t_b, sign function) and tabulates the verdicts.
"""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import Future
from contextlib import contextmanager

from ..io.files import output_folder, write_text
from ..io.lanes import Lanes
from ..io.processes import check_workers, result_of, worker_pool
from .building import build, run_batch
from .metrics import chattering, strict_json, summarize
from .report import sliding_diagnostics
from .reproduce_figures import draw, figure_jobs, sweep_figure
from .reproduce_report import ReportInputs, render_report
from .reproduce_runs import Runs
from .reproduce_setup import (
    AMBIGUITIES,
    READINGS,
    RUNS,
    halved,
    kd_scenarios,
    scenarios,
    study_points,
    verdicts,
)
from .reproduce_studies import kd_rows

__all__ = ["reproduce", "run_many"]

#: Priorities of the pool's lanes (:class:`~cartesian_smc.io.lanes.Lanes`; lower: sooner):
#: the benchmark's chain of rounds, the drawings, the other runs.
BENCHMARK, DRAWINGS, RUNS_LANE = 0, 1, 2
#: The baselines whose laws have compiled stages (their ``stages`` method), warmed in :func:`_pool`.
COMPILED_BASELINES = ("smc_bl", "jt_pd", "joint_pd", "osc")


@contextmanager
def _pool(workers: int):
    """The lanes of one worker pool for the whole of :func:`reproduce` (None for ``workers`` ≤ 1).

    The modules every phase needs are imported first, and the compiled kernels
    loaded by a run of 0.1 s of Case 2 (alone and in a batch of two) and one of
    Case 1, a saturated run of 10 ms of each baseline of
    :data:`COMPILED_BASELINES` (the benchmark's runs are saturated: they take
    their stages), Case 2's sweep row and its S_e (the stages, the metrics'
    kinematics, the surfaces: every kernel a run of the report calls, in each
    signature it is called with), so that the workers, forked from this
    process, do neither once each.  The first time after installing numba
    compiles them here, on two cores with more than one worker: the laws'
    stages in child processes (:mod:`.warmup`) while this one compiles the
    task and LU kernels, then loads the stages from the cache.  The laws'
    batched kernels (``sliding_law``, ``adaptive_references``, the Python
    loop's) are not among them: the report's runs take the compiled stages.
    The workers are forked here, by a first task, before the benchmark's
    thread starts (a pool forks all of them at its first task): a process forked
    while another thread holds an import's lock inherits the lock held, and its
    own import of that module then waits forever.
    """
    from .scenario import Scenario
    from .sweep.rows import outcome_columns
    from .warmup import CHILD, compiling

    with compiling(CHILD if workers > 1 else ()):  # the stages' kernels in children meanwhile
        import scipy.signal  # noqa: F401 - the metrics' filters (ripple)

        from ..view import plots  # noqa: F401 - matplotlib

        build(Scenario("case2"))  # the task and LU kernels (its workspace check)
    short = Scenario("case2", dt=1e-3, duration=0.1)
    for rows in (1, 2):  # a batch of one's outputs, and a batch's (column views: layout "A")
        (result, plant), *_ = run_batch([short] * rows, with_plants=True)
    run_batch([Scenario("case1", dt=1e-3, duration=0.1)])  # Case 1's stages
    run_batch([Scenario(c, dt=1e-3, duration=0.01).replace(saturate=True)  # the benchmark's
               for c in COMPILED_BASELINES])  # baselines: their stages, clipped
    outcome_columns("case2", result, plant)
    build(Scenario("case2"))[1].sliding_error(result)  # the controller's S_e
    if workers <= 1:
        yield None
        return
    with worker_pool(workers) as pool, Lanes(pool, workers) as lanes:
        result_of(pool.submit(int))  # fork the workers now, in a process of one thread
        yield lanes


def _lane(lanes, priority: int):
    """The lane of ``priority`` of ``lanes``, or None (no pool: work runs in this process)."""
    return None if lanes is None else lanes.lane(priority)


def _alongside(lanes, fn, *args) -> Future:
    """``fn(*args)`` in a thread of its own beside this one, or here and now without lanes.

    The thread is a daemon: when this process stops early it ends with it
    (its waits for the pool end as the pool's tasks are cancelled).
    """
    future = Future()

    def work():
        future.set_running_or_notify_cancel()
        try:
            future.set_result(fn(*args))
        except BaseException as exc:  # noqa: BLE001 - raised where the future is waited for
            future.set_exception(exc)

    if lanes is None:
        work()
    else:
        threading.Thread(target=work, name=getattr(fn, "__name__", "alongside"),
                         daemon=True).start()
    return future


def _benchmark(protocol, folder, workers, pool) -> float:
    """The benchmark's report protocol into ``folder`` (:func:`run_benchmark`); its seconds."""
    from .benchmark.runner import run_benchmark

    start = time.perf_counter()
    run_benchmark(protocol, folder, workers=workers, pool=pool, costs=False)
    return time.perf_counter() - start


def _submit(pool, fn, items) -> list:
    """``fn(i)`` for each item: futures in ``pool``, or the values themselves without one."""
    if pool is None:
        return [fn(i) for i in items]
    return [pool.submit(fn, i) for i in items]


def _gather(started) -> list:
    """The values of what :func:`_submit` started, in order."""
    return [result_of(s) if isinstance(s, Future) else s for s in started]


def run_many(scenarios, workers: int = 2, pool=None):
    """Run scenarios batched in lockstep, split over ``workers`` processes; results in order.

    Alike scenarios (same step, same controller) share a batch; a run that fails
    raises its error.  With ``pool`` (from
    :func:`~cartesian_smc.io.processes.worker_pool`) the batches run there, and
    ``workers`` only sets how many parts they are cut into.
    """
    scenarios = list(scenarios)
    order = sorted(range(len(scenarios)),
                   key=lambda i: (scenarios[i].dt, scenarios[i].controller))
    size = math.ceil(len(order) / max(1, min(workers, len(order))))
    parts = [order[k : k + size] for k in range(0, len(order), size)]
    batches = [[scenarios[i] for i in part] for part in parts]
    if pool is None and workers > 1 and len(batches) > 1:
        with worker_pool(len(batches)) as own:
            done = _gather(_submit(own, run_batch, batches))
    else:
        done = _gather(_submit(pool, run_batch, batches))
    results = [None] * len(scenarios)
    for part, outcomes in zip(parts, done, strict=True):
        for i, outcome in zip(part, outcomes, strict=True):
            if isinstance(outcome, Exception):
                raise outcome
            results[i] = outcome
    return results


def reproduce(
    out,
    *,
    ambiguities: bool = False,
    animations: bool = True,
    robustness: bool = True,
    workers: int = 2,
    log=print,
    progress: bool = False,
):
    """Run the experiments and the studies; write data, figures, summary and report into ``out``.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    ambiguities : bool, optional
        Also rerun under the other open readings of the paper (:data:`AMBIGUITIES`).
    animations : bool, optional
        Write a standalone HTML animation (meshcat) of each run.
    robustness : bool, optional
        Run the studies (``studies/``, resumable): Γ, γ_p, K_d × γ_p, seeded
        per-parameter errors and the uniform parameter error, and the benchmark
        of every controller (its report protocol).  Without them the report says
        which of its sections were not run.
    workers : int, optional
        Processes for the simulations and the drawings.
    log : callable, optional
        Where one progress line per phase goes.
    progress : bool, optional
        Also show a progress bar of the studies on stderr (for a terminal).

    Returns
    -------
    list of Path
        The files written.
    """
    from .benchmark.protocol import Protocol
    from .sweep import check_folder, sweep

    check_workers(workers)  # before a folder is made
    out = output_folder(out)
    studies, kept = None, set()
    if robustness:  # refuse another sweep's folders before any work
        studies = study_points()
        kept = check_folder(studies, out / "studies")
    written, timing = [], {}
    inputs = ReportInputs(animations=animations)
    with _pool(workers) as lanes:
        start = time.perf_counter()
        if robustness:
            protocol = Protocol.report()
            log(f"benchmarking the {len(protocol.controllers)} controllers (the report "
                f"protocol) into {out / 'benchmark'}, alongside the runs ...")
            benchmark = _alongside(lanes, _benchmark, protocol, out / "benchmark", workers,
                                   _lane(lanes, BENCHMARK))
        pool = _lane(lanes, RUNS_LANE)
        runs = Runs(pool, workers)
        chosen = {(k, g): s for g in READINGS for k, s in scenarios(g).items()}
        coarse = runs.want(chosen.values())
        fine_keys = runs.want(halved(s) for s in chosen.values())
        kd = kd_scenarios() if robustness else {}
        kd_keys = runs.want(kd.values())
        if robustness:
            runs.ask_rows(p for p in studies if p.point_id not in kept)
        runs.start()
        log(f"running the {len(chosen)} experiments ({len(READINGS)} gravity readings), each "
            "also at dt/2" + (f", the studies ({len(studies)} runs) and the K_d × γ_p study "
                               f"({len(kd)}), each distinct run once" if robustness else "")
            + " ...")
        results = dict(zip(chosen, runs.results(coarse), strict=True))
        fine = dict(zip(chosen, runs.results(fine_keys), strict=True))
        inputs.scenarios, inputs.results, inputs.fine = chosen, results, fine
        timing["experiments_done_s"] = time.perf_counter() - start

        # The drawings go to the pool before the runs still waiting; this process goes on.
        drawing_start = time.perf_counter()
        jobs = [j for g in READINGS for j in figure_jobs(out, results, fine, g, animations)]
        log(f"drawing {len(jobs)} figures and animations (alongside what follows) ...")
        drawings = _submit(_lane(lanes, DRAWINGS), draw, jobs)
        for (name, reading), result in results.items():
            written.append(result.save(out / f"{name}_{reading}.npz"))
        for (name, reading), r in results.items():
            key = f"{name}_{reading}"
            inputs.summary[key] = summarize(r)
            inputs.summary[key]["at_half_step"] = summarize(fine[(name, reading)])
            if name != "case1":
                controller = build(chosen[(name, reading)])[1]
                d = sliding_diagnostics(controller, r)
                inputs.diagnostics[(name, reading)] = (d, float(r.t[-1] - r.t[0]))
                inputs.summary[key]["sliding"] = d
        figures = []
        if robustness:
            inputs.frame = frame = sweep(studies, out / "studies", workers=workers,
                                         progress=progress, runner=runs.rows)
            written.append(out / "studies" / "rows.csv")
            timing["studies_done_s"] = time.perf_counter() - start
            uniform = frame[frame["param_error"].notna() & ~frame["name"].str.startswith("seeds")]
            gamma_p = frame[frame["name"].str.startswith("γ_p")]
            drawn = _lane(lanes, DRAWINGS)
            figures = _submit(drawn, sweep_figure, [(uniform, out / "studies", "param_error"),
                                                      (gamma_p, out / "studies", "gamma_p")])
            inputs.kd_rows = kd_rows(kd, dict(zip(kd, runs.results(kd_keys), strict=True)))
            drawings += _submit(drawn, draw, [(out / "studies" / "kd_gamma_p.png", "kd",
                                                [inputs.kd_rows], None)])
            timing["kd_study_done_s"] = time.perf_counter() - start
            timing["benchmark_s"] = result_of(benchmark)
            inputs.benchmark = out / "benchmark"
            written += [out / "benchmark" / name for name in (
                "leaderboard.md", "leaderboard.csv", "runs.csv", "gains.json", "benchmark.json",
                "error_vs_level_paper.png", "robustness_paper.png")]
        if ambiguities:
            start = time.perf_counter()
            inputs.ambiguity_rows = _ambiguity_study(workers, pool, log)
            timing["ambiguities_s"] = time.perf_counter() - start
        for paths in _gather(figures):
            written += paths
        done = _gather(drawings)
        written += [path for path, _ in done]
        timing["drawings_done_s"] = time.perf_counter() - drawing_start
        for path, seconds in done:
            key = "animations_cpu_s" if path.suffix == ".html" else "figures_cpu_s"
            timing[key] = timing.get(key, 0.0) + seconds
    payload = {
        "runs": inputs.summary,
        "kd_gamma_p": [{"reading": g, "K_d_factor": f, "gamma_p": p, **row}
                       for (g, f, p), row in (inputs.kd_rows or {}).items()],
        "scenarios": {f"{n}_{g}": s.as_dict() for (n, g), s in chosen.items()},
        "timing": timing,
    }
    written.append(write_text(out / "summary.json", strict_json(payload)))
    written.append(write_text(out / "report.md", render_report(inputs)))
    log(f"wrote {len(written)} files into {out}")
    return written


def _ambiguity_study(workers, pool, log):
    """Verdicts of the four claims under each other reading, for both gravity readings.

    A run whose ripple is above the chattering threshold at dt is rerun at dt/2,
    as the chattering rule asks; the others cannot chatter by it.
    """
    chosen = {(label, g, k): s for label, changes in AMBIGUITIES.items() for g in READINGS
              for k, s in scenarios(g, changes).items()}
    log(f"ambiguities: {len(chosen)} runs ...")
    results = dict(zip(chosen, run_many(chosen.values(), workers, pool), strict=True))
    loud = [key for key, r in results.items() if chattering(r)["chatters"]]
    log(f"ambiguities: {len(loud)} runs over the chattering threshold, again at dt/2 ...")
    fine = dict(zip(loud, run_many([halved(chosen[k]) for k in loud], workers, pool),
                    strict=True))
    rows = []
    for label in AMBIGUITIES:
        for g in READINGS:
            runs = {k: results[(label, g, k)] for k in RUNS}
            halves = {k: fine[(label, g, k)] for k in RUNS if (label, g, k) in fine}
            paper, tuned = verdicts(runs, halves)
            rows.append((f"{label}, {READINGS[g]}", paper, tuned))
            log(f"ambiguity: {label}, {g}: " + ", ".join(c.verdict for c in paper))
    return rows
