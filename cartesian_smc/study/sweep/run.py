"""Running a sweep: its points' rows, resumed from its folder, on the chosen executor.

:func:`sweep` skips the points already in the folder's table
(:mod:`.table`), runs the others on a local pool or a Dask cluster
(:mod:`.executors`), appends each row as it finishes and returns the table.
"""

from __future__ import annotations

from pathlib import Path

from ...errors import SweepStoppedError
from ...io.processes import check_workers, default_workers
from .executors import _dask, _local, check_scheduler
from .table import _columns, _frame, _Table


def sweep(
    points,
    out=None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    pool=None,
    runner=None,
):
    """Run the points of a sweep; return the table of rows (see :mod:`cartesian_smc.study.sweep`).

    Parameters
    ----------
    points : list of Point
        From :func:`grid` or :func:`monte_carlo`.
    out : str or Path, optional
        Folder for ``rows.csv`` (appended as points finish) and ``sweep.json``;
        points already in it are not run again.  Without it, nothing is written.
    workers : int, optional
        Local processes (default: one per core), within the rule of
        :func:`~cartesian_smc.io.processes.check_workers` (refused before any row);
        with ``scheduler``, only how the points are cut into batches.
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``) to run the points on.
    progress : bool, optional
        Show a progress bar (points done, rate, time left) on stderr.
    pool : concurrent.futures.Executor, optional
        A process pool to run the batches on, shared with other work (from
        :func:`~cartesian_smc.io.processes.worker_pool`; it is left running);
        ``workers`` then only sets how the points are cut into batches.
    runner : callable, optional
        ``runner(pending)`` gives the rows of the points not yet in the folder,
        as they finish, in place of the local pool or Dask: for a caller that
        runs them together with other work
        (:class:`~cartesian_smc.study.reproduce_runs.Runs`).

    Returns
    -------
    pandas.DataFrame
        One row per point, in the order of ``points``.
    """
    from tqdm import tqdm

    points = list(points)
    if scheduler is not None:
        scheduler = check_scheduler(scheduler)
    workers = default_workers() if workers is None else check_workers(workers)  # before a row
    columns = _columns(points)
    table = _Table(Path(out), columns, [p.point_id for p in points]) if out else None
    try:
        done = table.done() if table else set()
        pending = [p for p in points if p.point_id not in done]
        rows = []
        if runner is not None:
            rows_of = runner(pending)
        elif scheduler:
            rows_of = _dask(pending, scheduler)
        else:
            rows_of = _local(pending, workers, pool)
        with tqdm(
            total=len(points),
            initial=len(points) - len(pending),
            unit="point",
            disable=not progress,
            smoothing=0.1,
        ) as bar:
            try:
                for row in rows_of:
                    if table:
                        table.append(row)
                    else:
                        rows.append(row)
                    bar.update()
            except SweepStoppedError as exc:
                kept = (
                    f"the {len(table.done())} rows done are kept in {table.path}; rerun the "
                    "same sweep to resume"
                    if table
                    else "nothing was kept (no output folder)"
                )
                raise SweepStoppedError(f"the sweep stopped: {exc}; {kept}") from None
        return table.read() if table else _frame(rows, columns)
    finally:
        if table:
            table.close()
