"""meshcat's viewer window, with every answer from the server awaited in short slices.

meshcat's ``ViewerWindow`` sends each request on a ZMQ REQ socket and blocks in
``recv`` for the answer; ``Visualizer.wait`` blocks there until a browser
connects, which may be never.  Python runs a signal handler only in the main
thread, and only when that thread returns to the interpreter.  Linux delivers a
process-directed signal (SIGTERM, SIGINT) to *any* thread that does not block
it, and the threads that NumPy's BLAS starts do not block it: when one of them
takes the signal, the main thread's ``recv`` is not interrupted and Ctrl-C or
SIGTERM is ignored until the server answers.  :class:`SlicedSocket` waits for
each answer in slices of :data:`~cartesian_smc.processes.SIGNAL_SLICE` seconds,
so that a signal taken by any thread is handled within one slice.  Between
slices it also checks that a server the window started itself is still running:
one that exited ends the wait with :class:`~cartesian_smc.errors.ViewerConnectionError`
instead of a wait for an answer that cannot come.

meshcat is imported here, so import this module only where a live viewer is used.
"""

from __future__ import annotations

import zmq
from meshcat.visualizer import ViewerWindow

from .errors import ViewerConnectionError
from .processes import SIGNAL_SLICE

__all__ = ["SlicedSocket", "SlicedWindow"]


class SlicedSocket(zmq.Socket):
    """A ZMQ socket whose blocking ``recv`` polls in slices of ``SIGNAL_SLICE`` seconds."""

    #: None, or a function called after each empty slice that raises when no answer can come.
    check = None

    def recv(self, flags: int = 0, copy: bool = True, track: bool = False):
        """``zmq.Socket.recv``; a blocking call returns to Python every ``SIGNAL_SLICE`` s."""
        if not flags & zmq.NOBLOCK:
            while not self.poll(int(1000 * SIGNAL_SLICE), zmq.POLLIN):
                if self.check is not None:  # back in the interpreter: a pending signal's
                    self.check()  # handler has run; then is the server still there?
        return super().recv(flags, copy=copy, track=track)


class SlicedWindow(ViewerWindow):
    """meshcat's ``ViewerWindow`` talking through a :class:`SlicedSocket`.

    Parameters
    ----------
    zmq_url : str or None
        ZMQ URL of a running server; None starts one on 127.0.0.1 (meshcat's
        own start-up, including its clean-up at exit).
    """

    def __init__(self, zmq_url: str | None = None):
        super().__init__(zmq_url=zmq_url, start_server=zmq_url is None, server_args=[])

    def connect_zmq(self) -> None:
        """Open the REQ socket to the server (meshcat's, with the sliced ``recv``)."""
        self.zmq_socket = self.context.socket(zmq.REQ, socket_class=SlicedSocket)
        self.zmq_socket.check = self._check_server
        self.zmq_socket.connect(self.zmq_url)

    def _check_server(self) -> None:
        """Raise if the server this window started has exited (one at a URL is not watched)."""
        server = self.server_proc
        if server is not None and server.poll() is not None:
            raise ViewerConnectionError(
                f"the meshcat server this command started (pid {server.pid}) exited with "
                f"status {server.returncode}; start the view again"
            )
