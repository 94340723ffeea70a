"""Kernels compiled in two processes at once: the first run after installing.

numba compiles under one lock per process, so one process compiles its
kernels one after the other however many cores it has.  :func:`compile_beside`
runs one warm-up here while a forked process runs another: each compiles
the kernels its warm-up calls and writes them to the on-disk cache
(:mod:`.cache`); the forked process's warm-up is then run here again, which
loads from the cache what that process compiled (a fraction of a second), so
that the processes forked afterwards (a worker pool) inherit every kernel.
Once the kernels are cached, both warm-ups only load them.

The two warm-ups must compile different kernels, or one kernel for the same
argument types: numba gives a kernel's new entry the next free file name of
its cache folder, so two processes adding different entries of one kernel at
once could both write the same file.  What both need is compiled first, in
this process, before calling.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys

from ...io.processes import die_with_parent

__all__ = ["compile_beside"]


def compile_beside(here, there) -> None:
    """Run ``here()`` in this process while ``there()`` runs in a forked one, then ``there()`` here.

    The forked process ignores SIGINT and dies with this one, as a pool's
    workers (:mod:`cartesian_smc.io.processes`); it is waited for, or killed
    at once if ``here()`` raises: none is left behind.  Off Linux (no fork
    on Windows, fork unsafe on macOS once its frameworks are loaded), or if
    the forked process fails, ``there()`` compiles here: the same kernels, later.

    Parameters
    ----------
    here, there : callable
        Warm-ups without arguments that call the kernels a run needs
        (module docstring: they must compile different kernels).
    """
    if not sys.platform.startswith("linux"):
        here()
        there()
        return
    child = multiprocessing.get_context("fork").Process(
        target=_forked, args=(there, os.getpid()), name="compile", daemon=True)
    child.start()
    try:
        here()
    except BaseException:
        child.kill()
        raise
    finally:
        child.join()
    there()


def _forked(there, parent: int) -> None:
    """``there()`` in the forked process of :func:`compile_beside`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent)
    there()
