"""Evaluating the per-run parts of a control law over a batch of runs.

A batch is B runs advanced in lockstep (:mod:`cartesian_smc.sim.rollouts`).  Each
control law is written once, on arrays whose first axis is the run, with
``...`` indexing so that the same lines serve a single run unbatched (arrays of
shape (n,): NumPy is fastest on them one run at a time).  This module holds
what the laws share; each helper built for one row returns unbatched values:

* :class:`Shared` (through :func:`shared`) evaluates per-run functions of time
  (trajectories, gain schedules) once per distinct function and gathers the rows;
  :func:`sample` evaluates one at many times at once (the reference tables of
  compiled stages, the desired path of a result);
* :func:`compiled_row` gives a built-in reference's compiled row (Case 2's one-call torque);
* :func:`stack` stacks a per-run attribute into an array of shape (B, ...);
* :class:`RowLaw` runs, row by row, a controller that has no batched law;
* :class:`Latest` keeps a function of time's last value (an RK4 step asks for
  t + h/2 twice, and its t + h is often the next step's t).

A law's evaluation ``law(t, Q, V, X, Xdot, Z) -> (U, Zdot, failures)`` takes
arrays of shape (B, ·), or (·,) for a law built for one run, and returns the
torques (B, n), the state derivatives (B, n_z) and the rows it could not
evaluate, ``{row: exception}`` (a singular Jacobian, say; row 0 for a single
run); those rows' outputs are NaN and the others are unaffected.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ExactRepr", "Shared", "shared", "sample", "compiled_row", "key", "stack", "RowLaw",
           "single", "Latest"]


def key(function):
    """Two functions with the same key give the same values: ``function.batch_key()`` when the
    function defines it (from its parameters), else its identity."""
    batch_key = getattr(function, "batch_key", None)
    return batch_key() if batch_key is not None else id(function)


class ExactRepr:
    """A mix-in for functions whose ``repr`` states every parameter exactly (floats by their
    shortest round-trip repr): equal reprs, equal functions."""

    def batch_key(self):
        """The key of :func:`key`: the repr."""
        return repr(self)


class Shared:
    """Per-run functions of time, each evaluated once per distinct function.

    Parameters
    ----------
    functions : list of callable
        One per row: ``f(t)`` returning an array or a tuple of arrays.
    """

    def __init__(self, functions):
        keys = [key(f) for f in functions]
        distinct = list(dict.fromkeys(keys))
        self._functions = [functions[keys.index(k)] for k in distinct]
        self._rows = len(functions)
        self._index = np.array([distinct.index(k) for k in keys])

    def __call__(self, t):
        """The values at time t (s), each of shape (B, ...); for a single row, or when all
        rows share one function (it broadcasts against the batch), the function's own."""
        if len(self._functions) == 1:
            return self._functions[0](t)
        values = [f(t) for f in self._functions]
        if isinstance(values[0], tuple):
            return tuple(np.array(part)[self._index] for part in zip(*values, strict=True))
        return np.array(values)[self._index]

    def sample(self, times):
        """The values at each of ``times`` (s, shape (N,)), each of shape (N, B, ...)
        (:func:`sample` of each distinct function); the function's own, (N, ...), when all
        rows share one."""
        if len(self._functions) == 1:
            return sample(self._functions[0], times)
        values = [sample(f, times) for f in self._functions]
        if isinstance(values[0], tuple):
            parts = zip(*values, strict=True)
            return tuple(np.stack(part, axis=1)[:, self._index] for part in parts)
        return np.stack(values, axis=1)[:, self._index]


def sample(function, times):
    """A function of time at each of ``times`` (s, shape (N,)), stacked along a first axis.

    ``function.sample(times)`` where it has one (the built-in trajectories and
    gain schedules, vectorised, with their calls' values) from the class whose
    ``__call__`` it is, else one call per time (a trajectory or schedule of
    one's own, a subclass of a built-in that calls otherwise).  A function
    returning a tuple of arrays gives a tuple of arrays, each of shape (N, ...).
    """
    if _sampled(function):
        return function.sample(times)
    values = [function(t) for t in np.asarray(times, dtype=float).tolist()]
    if isinstance(values[0], tuple):
        return tuple(np.array(part, dtype=float) for part in zip(*values, strict=True))
    return np.array(values, dtype=float)


def _sampled(function) -> bool:
    """Whether ``function`` has a ``sample`` of the class that defines its ``__call__``."""
    owners = [c for c in type(function).__mro__ if "__call__" in vars(c) or "sample" in vars(c)]
    return bool(owners) and "sample" in vars(owners[0]) and "__call__" in vars(owners[0])


def compiled_row(function):
    """The row of a built-in reference whose ``__call__`` that row gives, else None.

    The row (:mod:`~cartesian_smc.numerics.kernels.references`) of a circle, figure-eight,
    set point, constant gain or time base generator, whose class defining the
    ``__call__`` in effect declares ``compiled_call``; None for a function of
    one's own or a subclass that calls otherwise (it is called).
    """
    owner = next((c for c in type(function).__mro__ if "__call__" in vars(c)), None)
    return function.row if owner is not None and vars(owner).get("compiled_call") else None


def shared(functions):
    """The one function all rows share, when they do (by :func:`key`), else a :class:`Shared`."""
    if len({key(f) for f in functions}) == 1:
        return functions[0]
    return Shared(functions)


def stack(objects, attribute: str) -> np.ndarray:
    """``getattr(o, attribute)`` of every object, stacked along a first axis (not for one)."""
    values = [getattr(o, attribute) for o in objects]
    if len(values) == 1:
        value = values[0]
        return float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
    return np.array(values, dtype=float)


class RowLaw:
    """The batched evaluation of controllers that have no batched law: one ``torque`` per row.

    Parameters
    ----------
    controllers : list
        One controller per row, each with ``torque(t, q, v, x, xdot, z)``.
    """

    def __init__(self, controllers):
        self.controllers = list(controllers)

    def __call__(self, t, Q, V, X, Xdot, Z):
        if Q.ndim == 1:  # one run, unbatched
            try:
                return (*self.controllers[0].torque(t, Q, V, X, Xdot, Z), {})
            except Exception as exc:  # noqa: BLE001 - the run stops with its error
                return np.full(V.shape, np.nan), np.full(Z.shape, np.nan), {0: exc}
        U = np.full(V.shape, np.nan)
        Zdot = np.full(Z.shape, np.nan)
        failures = {}
        for b, controller in enumerate(self.controllers):
            try:
                U[b], Zdot[b] = controller.torque(t, Q[b], V[b], X[b], Xdot[b], Z[b])
            except Exception as exc:  # noqa: BLE001 - the row leaves the batch with its error
                failures[b] = exc
        return U, Zdot, failures


class Latest:
    """A function of time that keeps its last value and returns it while t does not change.

    The values are the function's own (the same arrays, not to be written to).

    Parameters
    ----------
    function : callable
        ``function(t)``, a function of time alone (a trajectory, a :class:`Shared`).
    """

    def __init__(self, function):
        self._function = function
        self._last = (None, None)  # (t, value), replaced whole: safe between threads

    def __call__(self, t):
        last = self._last
        if last[0] != t:
            last = self._last = (t, self._function(t))
        return last[1]


def single(law, t, q, v, x, xdot, z):
    """One run's (u, ż) from a law built for one row; raises what the row failed with."""
    u, zdot, failures = law(t, q, v, x, xdot, z)
    if failures:
        raise failures[0]
    return u, zdot
