"""A first run's compilation on two cores: kernel groups compiled in a child process meanwhile.

The first run after installing compiles the kernels into numba's disk cache
(:mod:`cartesian_smc.numerics.kernels.cache`), one after another in one
process: the task kernel, the checked LU and each law's RK4 stage take
seconds of CPU.  :func:`compiling` starts a child process per group of
:data:`CHILD` (a new Python, ``python -m cartesian_smc.study.warmup``) that
compiles it into the same cache while this process goes on, and waits for
them on leaving; a kernel a child compiled is then loaded from the cache by
its first call here (as a second run loads every kernel).  A child

* is skipped when its group's kernel is in the cache already (a warm run);
* compiles nothing unless its cache folder is this process's (an
  environment that differs);
* ignores SIGINT and runs in a session of its own, so that Ctrl-C reaches
  this process alone, which then kills it (:func:`compiling` kills it on
  any exception); on Linux the kernel kills it when this process dies;
* is a new Python rather than a fork: it inherits no thread's lock, and a
  process pool's (daemonic) worker may start it.

A group is a function that compiles its kernels by calling them the way a run
does, without calling the kernels of the other groups, so that each kernel is
compiled by one process.  numba's cache keeps an index file and data files
per function, each written to a temporary file and renamed over the old one:
two processes writing different functions write different files, and two
writing one function's entries in the same signatures, in the same order (a
callee both groups need, such as the LU's Hager estimate, compiled by both
at once) write the same names with the same contents.  One function compiled
in different signatures by both at once could lose an index entry, or give
two entries one data file: a group must not do that.  Adding a group is one
entry of :data:`CHILD`.
"""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
from contextlib import contextmanager
from typing import NamedTuple

from ..io.processes import SIGNAL_SLICE, die_with_parent

__all__ = ["Group", "CHILD", "compiling", "sliding_stages", "adaptive_stages", "cached"]


def _one_step(kind, name: str) -> None:
    """One RK4 step of the controller class ``kind`` at ``name``'s paper gains on the paper's arm.

    The controller is built on the paper's arm directly, without
    :func:`~cartesian_smc.study.building.build` and its workspace check
    (which calls the task and LU kernels, compiled meanwhile by the parent).
    """
    import numpy as np

    from ..control.gain_rules import PAPER_GAINS
    from ..model.assets import paper_arm
    from ..model.robots import PAPER_Q0
    from ..sim.steppers import law_of, staged
    from ..trajectory import Circle

    robot = paper_arm()
    controller = kind(robot, Circle(), **PAPER_GAINS[name])
    stages = law_of([controller]).stages([robot])
    width = robot.nq + robot.n + controller.n_state
    step, _ = staged(stages, [robot], width, 1e-3, {})
    state = np.zeros((1, width))
    state[0, : robot.nq] = PAPER_Q0
    step(0, 0.0, state)


def sliding_stages() -> None:
    """Compile Case 2's RK4 stage (``sliding_stage``, the TBG's too) by one step."""
    from ..control.sliding import SlidingModeCartesian

    _one_step(SlidingModeCartesian, "case2")


def adaptive_stages() -> None:
    """Compile Case 1's RK4 stages (``adaptive_stage``, ``adaptive_stage_torques``) by one step."""
    from ..control.adaptive import AdaptiveCartesian

    _one_step(AdaptiveCartesian, "case1")


class Group(NamedTuple):
    """Kernels compiled together: ``compile()`` compiles ``kernel`` (and what it calls)."""

    kernel: str
    compile: object


#: The groups compiled in child processes, one each: (module:kernel, compiling function).
CHILD = (
    Group("cartesian_smc.control.sliding_kernels:sliding_stage", sliding_stages),
    Group("cartesian_smc.control.adaptive_kernels:adaptive_stage", adaptive_stages),
)


def _kernel(spec: str):
    """The dispatcher ``module:name`` names."""
    import importlib

    module, name = spec.split(":")
    return getattr(importlib.import_module(module), name)


def cached(spec: str) -> bool:
    """Whether numba's disk cache holds an entry of the kernel ``module:name``.

    Reads the kernel's cache index (an index of another numba version or of
    other sources counts as none).
    """
    cache = getattr(_kernel(spec), "_cache", None)  # numba's Cache: not public
    try:
        return bool(cache._cache_file._load_index())
    except (AttributeError, OSError, EOFError, ValueError, pickle.UnpicklingError):
        return False


def _start(groups) -> list:
    """The children compiling ``groups``, one per group not cached (none without a cache
    folder, or when no interpreter can be started: everything is then compiled here)."""
    from ..numerics.kernels.cache import FOLDER

    if FOLDER is None:
        return []
    names = [g.compile.__name__ for g in groups if not cached(g.kernel)]
    # a child finds modules where this process does (this package among them)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    children = []
    for name in names:
        try:
            children.append(subprocess.Popen(
                [sys.executable, "-m", __name__, str(os.getpid()), FOLDER, name],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, env=env,
                start_new_session=True,
            ))
        except OSError:
            break
    return children


@contextmanager
def compiling(groups=CHILD):
    """The groups compiled in child processes while the body runs here; waited for on leaving.

    Nothing is started for a group already cached, nor without a cache folder
    (:data:`~cartesian_smc.numerics.kernels.cache.FOLDER`).  The wait returns
    every :data:`~cartesian_smc.io.processes.SIGNAL_SLICE` seconds to the
    interpreter, so that Ctrl-C is handled at once; on any exception the
    children are killed.  A child that fails only leaves its kernels to be
    compiled here, at their first call (its error is on stderr).
    """
    children = _start(groups)
    try:
        yield
        for child in children:
            while child.poll() is None:
                try:
                    child.wait(timeout=SIGNAL_SLICE)
                except subprocess.TimeoutExpired:
                    pass
    finally:
        for child in children:
            if child.poll() is None:
                child.kill()
                child.wait()


def _child(argv) -> int:
    """The child's work: ``PARENT FOLDER NAME...``; compiles the named groups of :data:`CHILD`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent, folder, *names = argv
    die_with_parent(int(parent))
    from ..numerics.kernels.cache import FOLDER

    if FOLDER != folder:  # another cache: what it compiled would not be found
        return 2
    chosen = {g.compile.__name__: g.compile for g in CHILD}
    for name in names:
        chosen[name]()
    return 0


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
