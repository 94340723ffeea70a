"""Shared fixtures: the paper's arm, seeded random states, a meshcat server on loopback."""

import contextlib
import os
import selectors
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from cartesian_smc import paper_arm


@pytest.fixture(scope="session")
def arm():
    """The Table 1 arm, gravity in the plane of motion (the default)."""
    return paper_arm()


def random_states(n, count=50, seed=0, scale=2.0):
    """Seeded random (q, v, a) triples, each of shape (n,)."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield (
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-scale, scale, n),
            rng.uniform(-scale, scale, n),
        )


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (at the time of asking)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextlib.contextmanager
def meshcat_server_process():
    """A real meshcat server on 127.0.0.1, killed on leaving: (its ZMQ URL, its process)."""
    url = f"tcp://127.0.0.1:{free_port()}"
    proc = subprocess.Popen(
        [sys.executable, "-u", "-m", "meshcat.servers.zmqserver", "--zmq-url", url],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        bufsize=0,  # unbuffered, so that select() sees every line still unread
    )
    selector = selectors.DefaultSelector()
    selector.register(proc.stdout, selectors.EVENT_READ)
    deadline, lines = time.monotonic() + 30.0, []
    try:
        while not any(line.startswith("web_url=") for line in lines):
            if proc.poll() is not None or not selector.select(deadline - time.monotonic()):
                pytest.fail(f"meshcat server did not start within 30 s: {lines}")
            lines.append(proc.stdout.readline().decode().strip())
        yield url, proc
    finally:
        proc.kill()
        proc.wait(timeout=10)


@pytest.fixture(scope="session")
def meshcat_server():
    """A meshcat server shared by the tests (:func:`meshcat_server_process`); its ZMQ URL."""
    with meshcat_server_process() as (url, _):
        yield url


@pytest.fixture
def spawn():
    """Start commands as ``subprocess.Popen`` does, each in its own process group.

    Every group is killed at teardown, whether the test passed or not, so that a
    failing assertion leaves no CLI, worker or meshcat server behind.
    """
    started = []

    def start(command, **kwargs):
        proc = subprocess.Popen(command, start_new_session=True, **kwargs)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=10)


@pytest.fixture
def cluster_without(tmp_path, monkeypatch):
    """``own(name, text)``: a two-worker Dask ``LocalCluster`` started *before* module
    ``name`` (``text``) is written into ``tmp_path`` and put on this process's path, so
    that its workers cannot import it; returns the scheduler's address."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        def own(name: str, text: str) -> str:
            (tmp_path / f"{name}.py").write_text(text)
            monkeypatch.syspath_prepend(str(tmp_path))
            return cluster.scheduler_address

        yield own
