"""Worker processes that never outlive the command that started them.

Every process pool of the package (``reproduce``, sweeps) comes from
:func:`worker_pool`.  Its workers

* ignore SIGINT, so that Ctrl-C reaches the parent alone, which then stops
  the pool and reports what it kept (instead of one traceback per worker);
* on Linux, ask the kernel to kill them when their parent dies
  (``prctl(PR_SET_PDEATHSIG, SIGKILL)``), so a parent killed by SIGKILL
  leaves no worker behind.  Elsewhere this is a no-op.

:func:`stop_pool` ends a pool at once (cancelled tasks, workers killed) when
the parent stops early.

How many workers a machine may be asked for is one stated rule,
:func:`check_workers`: at least 1, at most :data:`WORKERS_PER_CORE` per core, and
no more than the available memory holds at :data:`MEMORY_PER_WORKER` each.  Every
pool checks it before it forks.

The parent waits for its workers through :func:`finished` and :func:`result_of`,
which return to the interpreter every :data:`SIGNAL_SLICE` seconds.  Python
runs a signal handler only in the main thread, between bytecodes, while Linux
may hand a process's SIGINT or SIGTERM to any thread that does not block it
(the pool's own threads, NumPy's BLAS threads).  A wait with no timeout would
then sit on until the next task finished; a sliced wait handles the signal
within one slice.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import numbers
import os
import signal
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager

__all__ = [
    "worker_pool",
    "stop_pool",
    "finished",
    "result_of",
    "check_workers",
    "default_workers",
    "die_with_parent",
    "SIGNAL_SLICE",
    "WORKERS_PER_CORE",
    "MEMORY_PER_WORKER",
]

_PR_SET_PDEATHSIG = 1
#: Longest time (s) the main thread blocks in one call while it waits for other
#: processes, so that a signal taken by another thread is handled that soon.
SIGNAL_SLICE = 0.1


#: Most workers per core: more only wait for a core, each holding its memory.
WORKERS_PER_CORE = 4
#: Memory (bytes) a worker is counted at: a worker running a batch of 64 of the
#: paper's 3 s runs peaks at 158 MB resident (measured, ru_maxrss), 107 MB of it
#: the imports; 200 MB leaves room for larger robots.
MEMORY_PER_WORKER = 200 * 2**20


def _available_memory() -> int | None:
    """MemAvailable of /proc/meminfo (bytes), or None where it cannot be read."""
    try:
        with open("/proc/meminfo", encoding="ascii") as info:
            for line in info:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def default_workers() -> int:
    """How many local workers a pool has when none is asked for: one per core."""
    return os.cpu_count() or 1


def check_workers(workers, label: str = "workers") -> int:
    """Refuse a worker count the machine cannot hold; return it as an int.

    The rule: 1 ≤ workers ≤ :data:`WORKERS_PER_CORE` × ``os.cpu_count()``, and
    workers × :data:`MEMORY_PER_WORKER` ≤ the available memory (MemAvailable,
    where the system reports it).

    Raises
    ------
    ValueError
        Not an integer, or outside the rule (the message states it with this
        machine's figures).
    """
    cores = os.cpu_count() or 1
    most = WORKERS_PER_CORE * cores
    memory = _available_memory()
    if memory is not None:
        most = max(1, min(most, memory // MEMORY_PER_WORKER))
    whole = isinstance(workers, numbers.Integral) and not isinstance(workers, bool)
    if not (whole and 1 <= workers <= most):
        held = f", {memory / 2**30:.1f} GB available" if memory is not None else ""
        raise ValueError(
            f"{label} must be an integer from 1 to {most}, got {workers!r}: at most "
            f"{WORKERS_PER_CORE} per core ({cores} cores) and {MEMORY_PER_WORKER // 2**20} MB "
            f"of memory each{held}"
        )
    return int(workers)


def die_with_parent(parent: int | None = None) -> None:
    """Ask the kernel to SIGKILL this process when its parent dies (Linux; elsewhere a no-op).

    Called in a child (a pool worker's initializer, a server's ``preexec_fn``):
    the child then ends even when its parent is killed by SIGKILL and runs no
    clean-up.  ``parent`` (default: the parent now) is compared after the call,
    so that a parent that died before it took effect is not outlived either.
    """
    if sys.platform.startswith("linux"):
        parent = os.getppid() if parent is None else parent
        libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent:  # the parent died before prctl took effect
            os._exit(1)


def _worker_init(parent: int) -> None:
    """Initializer of every pool worker (see the module docstring)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and kill the workers of ``pool`` now."""
    # ProcessPoolExecutor has no public kill before Python 3.14 (kill_workers).
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.kill()
    for process in processes:
        process.join(timeout=5)


@contextmanager
def worker_pool(workers: int):
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes.

    On leaving normally the pool is shut down as usual; on an exception
    (Ctrl-C included) it is stopped at once with :func:`stop_pool`.

    Raises
    ------
    ValueError
        ``workers`` outside the rule of :func:`check_workers` (before any fork).
    """
    check_workers(workers)
    pool = ProcessPoolExecutor(
        max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),)
    )
    try:
        yield pool
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)


def finished(futures):
    """The futures as they finish (as ``as_completed``), waiting in :data:`SIGNAL_SLICE` slices.

    Parameters
    ----------
    futures : iterable of concurrent.futures.Future

    Yields
    ------
    concurrent.futures.Future
        Each future once it is done; those done together come in submission order.
    """
    pending = list(futures)
    while pending:
        wait(pending, timeout=SIGNAL_SLICE, return_when=FIRST_COMPLETED)
        done, rest = [], []
        for future in pending:
            (done if future.done() else rest).append(future)
        yield from done
        pending = rest


def result_of(future):
    """``future.result()``, waited for in :data:`SIGNAL_SLICE` slices (see the module docstring)."""
    for done in finished([future]):
        return done.result()
