"""Where a sweep's batches run: in this process, on a local process pool, or on a Dask cluster.

:func:`_local` runs the batches of :func:`~.batches.chunks` in this process
(one worker) or on a process pool (:func:`~cartesian_smc.io.processes.worker_pool`,
its own or one shared by the caller); :func:`_dask` runs them on the workers of
a Dask scheduler (:func:`check_scheduler` checks its address, ``cluster``
extra), uploading the single-file modules of controllers of one's own.  Both
yield rows as points finish; a dead worker or a failed scheduler ends as a
:class:`~cartesian_smc.errors.SweepStoppedError`, an address where another
kind of server listens as a :class:`~cartesian_smc.errors.NotASchedulerError`.
"""

from __future__ import annotations

import re
import socket
from concurrent.futures import CancelledError
from concurrent.futures.process import BrokenProcessPool

from ...errors import NotASchedulerError, SweepStoppedError
from ...io.processes import finished, worker_pool
from .batches import chunks
from .rows import run_points

_SCHEDULER_ADDRESS = re.compile(r"[a-z][a-z0-9+.-]*://[^\s:/]+:\d{1,5}")


def _local(points, workers, pool=None):
    """Rows of the points as they finish: in this process, or in ``pool`` / a pool of its own."""
    batches = chunks(points, workers)
    if pool is None and workers <= 1:
        for batch in batches:
            yield from run_points(batch)
        return
    if pool is None:
        with worker_pool(workers) as own:
            yield from _pooled(own, batches)
    else:
        yield from _pooled(pool, batches)


def _pooled(pool, batches):
    futures = [pool.submit(run_points, b) for b in batches]
    try:
        for future in finished(futures):
            yield from future.result()
    except BrokenProcessPool as exc:
        raise SweepStoppedError(f"a local worker process died ({exc})") from None


#: Seconds to wait for a Dask scheduler to answer.
SCHEDULER_TIMEOUT = 10.0


def check_scheduler(address: str) -> str:
    """Refuse a Dask scheduler address that is not ``protocol://host:port``."""
    if not isinstance(address, str) or not _SCHEDULER_ADDRESS.fullmatch(address.strip()):
        raise ValueError(
            f"Dask scheduler address {address!r} is not of the form tcp://HOST:PORT "
            "(e.g. tcp://127.0.0.1:8786)"
        )
    return address.strip()


def _connect(scheduler: str, timeout: float = SCHEDULER_TIMEOUT):
    """A Dask client on ``scheduler``, or an error naming it within about ``timeout`` s.

    A server that accepts the connection but does not speak Dask's protocol
    (an HTTP server, say) can hold the handshake forever or send bytes that
    Dask reads as a frame length of exabytes; both end here as a
    :class:`NotASchedulerError` that names the address, and an address where no
    server answers as a :class:`SweepStoppedError`.
    """
    import threading

    from dask.distributed import Client

    box = {}

    def attempt():
        try:
            box["client"] = Client(scheduler, timeout=timeout)
        except BaseException as exc:  # noqa: BLE001 - reported in the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=attempt, daemon=True)
    thread.start()
    thread.join(timeout + 2.0)
    if "client" in box:
        return box["client"]
    cause = box.get("error")
    garbled = cause is not None and not isinstance(cause, OSError)  # e.g. a MemoryError
    if garbled or _listened(scheduler):
        did = "answered in another protocol" if garbled else (
            "accepted the connection but did not answer as one")
        raise NotASchedulerError(
            f"{scheduler!r} is not a Dask scheduler: the server there {did}; give the address "
            "a `dask scheduler` prints (tcp://HOST:PORT, port 8786 by default)"
        )
    why = f"{type(cause).__name__}: {cause}" if cause else f"no answer within {timeout:g} s"
    raise SweepStoppedError(
        f"no Dask scheduler answered at {scheduler!r} ({why}); is a `dask scheduler` "
        "running there?"
    ) from None


def _listened(address: str, timeout: float = 2.0) -> bool:
    """Whether a server accepts a TCP connection at ``tcp://HOST:PORT`` (False for another
    protocol, whose transport this does not speak)."""
    protocol, _, location = address.partition("://")
    host, _, port = location.rpartition(":")
    if protocol != "tcp":
        return False
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            return True
    except OSError:
        return False


def _own_modules(points) -> list:
    """The files of the single-file modules of the points' controllers of one's own.

    A Dask cluster's workers may not hold them: :func:`_dask` uploads them
    (``Client.upload_file``), so that the workers import them by name.  A
    controller in a package is not uploaded: the workers must have it installed.
    """
    import sys

    from ...control.protocol import is_custom

    files = []
    for name in dict.fromkeys(p.controller.partition(":")[0] for p in points
                              if is_custom(p.controller)):
        path = getattr(sys.modules.get(name), "__file__", None)  # imported by its Scenario
        if "." not in name and path and path.endswith(".py"):
            files.append(path)
    return files


def _dask(points, scheduler):
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise ImportError(
            "a Dask scheduler needs dask.distributed: pip install 'cartesian-smc[cluster]'"
        ) from None
    from dask.distributed import as_completed as dask_completed

    client = _connect(check_scheduler(scheduler))
    try:
        for path in _own_modules(points):
            client.upload_file(path)
        threads = max(1, sum(client.nthreads().values()))  # the cluster's workers
        futures = client.map(run_points, chunks(points, threads), pure=False)
        for future in dask_completed(futures):
            yield from future.result()
    except (OSError, MemoryError, CancelledError) as exc:
        raise SweepStoppedError(
            f"the Dask scheduler at {scheduler!r} failed ({type(exc).__name__}: {exc})"
        ) from None
    finally:
        client.close(timeout=5)
