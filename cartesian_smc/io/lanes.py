"""Several callers' tasks on one process pool, the more urgent ones first.

A :class:`~concurrent.futures.ProcessPoolExecutor` runs its tasks in the order
they were submitted.  ``reproduce`` submits a few hundred CPU-seconds of work
at once (the experiments and the studies) and runs beside them the
benchmark, whose search is a chain of rounds: each round is asked only when
the one before has finished, so in submission order each would wait behind
everything queued before it.  :class:`Lanes` keeps at most ``slots`` tasks in
the pool (one per worker) and holds the others back, handing the pool, each
time a worker is free, the waiting task of the most urgent lane (the lowest
priority number; first come first served within a lane).

Each lane (:meth:`Lanes.lane`) has the ``submit`` of an executor, so a sweep
or a batch runner given a lane in place of the pool needs no change.  The
futures a lane returns end as their task in the pool ends (its value, its
error, or cancelled); on leaving the ``with`` block of :class:`Lanes` the
tasks still held back are cancelled, so that nobody waits for them.
"""

from __future__ import annotations

import heapq
import itertools
import threading
from concurrent.futures import CancelledError, Future, InvalidStateError

__all__ = ["Lanes"]


class Lanes:
    """Lanes of priority in front of a process pool (see the module docstring).

    Parameters
    ----------
    pool : concurrent.futures.Executor
        The pool the tasks run in.
    slots : int
        Most tasks in the pool at once: its number of workers.

    Examples
    --------
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> with ThreadPoolExecutor(1) as pool, Lanes(pool, 1) as lanes:
    ...     lanes.lane(0).submit(pow, 2, 10).result()
    1024
    """

    def __init__(self, pool, slots: int):
        if slots < 1:
            raise ValueError(f"slots must be at least 1, got {slots!r}")
        self._pool, self._free = pool, slots
        self._waiting = []  # heap of (priority, order, future, fn, args, kwargs)
        self._order = itertools.count()
        self._lock = threading.Lock()

    def lane(self, priority: int) -> _Lane:
        """An executor-like view whose tasks wait with ``priority`` (lower: sooner)."""
        return _Lane(self, priority)

    def submit(self, priority: int, fn, /, *args, **kwargs) -> Future:
        """Queue ``fn(*args, **kwargs)`` with ``priority``; its future."""
        future = Future()
        with self._lock:
            heapq.heappush(self._waiting,
                           (priority, next(self._order), future, fn, args, kwargs))
        self._dispatch()
        return future

    def _dispatch(self) -> None:
        """Hand the pool the most urgent waiting tasks while it has a free slot."""
        while True:
            with self._lock:
                if not self._free or not self._waiting:
                    return
                _, _, future, fn, args, kwargs = heapq.heappop(self._waiting)
                if not future.set_running_or_notify_cancel():
                    continue  # cancelled while it waited
                self._free -= 1
            try:
                running = self._pool.submit(fn, *args, **kwargs)
            except BaseException as exc:  # noqa: BLE001 - the task's outcome (a shut pool)
                self._release()
                future.set_exception(exc)
                continue
            running.add_done_callback(lambda done, mine=future: self._finished(mine, done))

    def _release(self) -> None:
        with self._lock:
            self._free += 1

    def _finished(self, future: Future, done: Future) -> None:
        """Pass a pool task's outcome to its lane's future, then fill the freed slot.

        Called by the pool (its management thread) as the task ends.
        """
        self._release()
        try:
            if done.cancelled():
                future.set_exception(CancelledError("the pool cancelled the task"))
            elif done.exception() is not None:
                future.set_exception(done.exception())
            else:
                future.set_result(done.result())
        except InvalidStateError:  # already settled by close()
            pass
        self._dispatch()

    def close(self) -> None:
        """Cancel the tasks still waiting (their futures end cancelled)."""
        with self._lock:
            waiting, self._waiting = self._waiting, []
            self._free = 0  # nothing more goes to the pool
        for _, _, future, _, _, _ in waiting:
            future.cancel()

    def __enter__(self) -> Lanes:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class _Lane:
    """One priority of :class:`Lanes`, with an executor's ``submit``."""

    def __init__(self, lanes: Lanes, priority: int):
        self._lanes, self.priority = lanes, priority

    def submit(self, fn, /, *args, **kwargs) -> Future:
        """Queue ``fn(*args, **kwargs)`` in this lane; its future."""
        return self._lanes.submit(self.priority, fn, *args, **kwargs)
