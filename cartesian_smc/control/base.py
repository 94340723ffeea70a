"""What every controller shares: one batched law, its single-run torque, a declared gain space.

A controller class names its batched law (``Law``, built from a list of
controllers of the class, one per row); :class:`Controller` then gives it

* ``batch(controllers)``: that law for several runs at once,
  ``law(t, Q, V, X, Xdot, Z) -> (U, Zdot, failures)``;
* ``torque(t, q, v, x, xdot, z) -> (u, ż)``: the same law with one row
  (:func:`~cartesian_smc.numerics.batching.single`), so that a law is written
  once and a run's numbers do not depend on the batch it runs in;
* ``initial_state``: an empty state, for the controllers that have none.

A subclass's ``__init__`` checks its gains, then builds its one-row law with
``self._law = self.batch([self])``.  ``gain_space`` declares the gains a tuner
may search (:mod:`cartesian_smc.control.gain_space`).

:class:`TaskPD` is the base of the stateless task PD laws; :class:`EstimateRows`
is what a batched law reads of its rows' estimated robots.
"""

from __future__ import annotations

import functools

import numpy as np

from ..model.tasks import TaskRows
from ..numerics.batching import Latest, sample, shared, single, stack
from ..numerics.kernels.stage_measure import stage_torques
from ..numerics.kernels.stages import stage_constants
from .gains import diagonal_gain
from .nullspace import NullSpaceRows, redundancy_for
from .stage_rows import pinocchio_stages, reference_table, row_failures

__all__ = ["Controller", "TaskPD", "TaskPDLaw", "EstimateRows"]


class Controller:
    """The base of every controller (module docstring); by default without internal state."""

    #: The batched law's class: ``Law(controllers)`` (set by each subclass).
    Law = None
    #: The gains a tuner may search (:class:`~cartesian_smc.control.gain_space.Gain`).
    gain_space: tuple = ()
    #: What the controller knows of the robot and what it measures (one line).
    knows: str = ""
    n_state = 0
    state_labels: list = []
    _zero = np.zeros(0)

    def initial_state(self, q, v, x, xdot) -> np.ndarray:
        """z(0): empty, shape (0,) (a controller with a state overrides this)."""
        return self._zero

    def torque(self, t, q, v, x, xdot, z):
        """u (N·m, shape (n,)) and ż at time t (s), from the batched law with one row.

        q (nq,), v (n,), x and ẋ (m,) and z (:attr:`n_state`,) are taken as
        float64 arrays.  Raises ValueError for an argument of another shape
        (before any kernel reads it), and what the row failed with (a singular
        Jacobian, say).
        """
        robot = getattr(self, "estimate", None)
        robot = getattr(self, "model", None) if robot is None else robot
        if robot is None:  # a controller of one's own without either: its law checks
            return single(self._law, t, q, v, x, xdot, z)
        shapes = {"q": robot.nq, "v": robot.n, "x": robot.m, "xdot": robot.m, "z": self.n_state}
        arrays = []
        for (name, size), value in zip(shapes.items(), (q, v, x, xdot, z), strict=True):
            array = np.ascontiguousarray(value, dtype=float)
            if array.shape != (size,):
                raise ValueError(f"{name} must have shape ({size},), got {array.shape}")
            arrays.append(array)
        return single(self._law, float(t), *arrays)

    @classmethod
    def batch(cls, controllers):
        """The batched law of several controllers of this class (see :mod:`..batching`)."""
        return cls.Law(controllers)


class TaskPD(Controller):
    """A stateless controller on the estimated robot with task gains K_p, K_v (shape (m,)).

    Parameters
    ----------
    estimate : Robot
        The controller's model.
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_p, K_v : float or array-like, shape (m,)
        Task stiffness and damping, > 0 (units: see the subclass).
    redundancy : Redundancy or dict, optional
        Null-space posture and damped least squares (:mod:`.nullspace`); default:
        for a redundant robot (m < n) its posture, for a square one none.
    """

    def __init__(self, estimate, trajectory, K_p, K_v, redundancy=None):
        self.estimate, self.trajectory = estimate, trajectory
        self.redundancy = redundancy_for(estimate, redundancy)
        self.K_p = diagonal_gain("K_p", K_p, estimate.m)
        self.K_v = diagonal_gain("K_v", K_v, estimate.m)
        self._law = self.batch([self])


class TaskPDLaw:
    """What the batched law of every :class:`TaskPD` holds for B controllers.

    The estimated robots' rows (:class:`EstimateRows`), their null-space rows
    (:class:`~cartesian_smc.control.nullspace.NullSpaceRows`, None for square
    arms) and the task gains K_p, K_v stacked by row.
    """

    def __init__(self, controllers):
        self._rows = EstimateRows(controllers)
        self._null = NullSpaceRows.of(controllers, self._rows.robots)
        self._K_p, self._K_v = stack(controllers, "K_p"), stack(controllers, "K_v")


class EstimateRows:
    """What a batched law reads of its rows' estimated robots, one run unbatched.

    Parameters
    ----------
    controllers : list
        One per row, each with ``estimate`` and ``trajectory``.
    """

    def __init__(self, controllers):
        self.robots = [c.estimate for c in controllers]
        self.trajectory = shared([c.trajectory for c in controllers])
        self.reference = Latest(self.trajectory)  # x_d, ẋ_d, ẍ_d at t
        self.rcond_min = stack(self.robots, "rcond_min")
        self._first = self.robots[0]
        self.tasks = TaskRows([r.task for r in self.robots])
        self.groups = self.tasks.groups  # [(rows, the kernels' task arrays)]
        self._zero = np.zeros((0,) if len(controllers) == 1 else (len(controllers), 0))
        self._bound = {}  # method name: the rows' bound methods (of :meth:`each`)

    def measure(self, Q):
        """(x̂, Ĵ, failures) at Q: the estimate's task point and Jacobian."""
        return (*self._first._position_jacobian(Q), {}) if Q.ndim == 1 else self.tasks.measure(Q)

    def kinematics(self, Q, V):
        """(Ĵ, J̇̂, failures) at (Q, V)."""
        if Q.ndim == 1:
            return (*self._first._kinematics(Q, V), {})
        return self.tasks.kinematics(Q, V)

    def each(self, method: str, *arrays):
        """``getattr(robot, method)(*row)`` per row (ĝ, RNEA): shape (B, ...), or one unbatched."""
        if arrays[0].ndim == 1:
            return getattr(self._first, method)(*arrays)
        calls = self._bound.get(method)
        if calls is None:
            calls = self._bound[method] = [getattr(r, method) for r in self.robots]
        return np.array([call(*row) for call, *row in zip(calls, *arrays, strict=True)])

    def reference_rows(self, t):
        """(x_d, ẋ_d, ẍ_d) at t (s), each (R, m): R = 1 when the rows share the trajectory."""
        x_d, xdot_d, xddot_d = self.reference(t)
        m = self._first.m
        return x_d.reshape(-1, m), xdot_d.reshape(-1, m), xddot_d.reshape(-1, m)

    def references(self, times):
        """(x_d, ẋ_d, ẍ_d) at each of ``times`` (s, shape (N,)): a stage kernel's table,
        (N, 3, R, m) (:func:`~.stage_rows.reference_table`)."""
        return reference_table(self._first.m, len(times), *sample(self.trajectory, times))

    def stages(self, plants, gains, kernel, between, add, width, failures=None, bound=()):
        """Compiled RK4 stages of these rows: ``kernel``, Pinocchio's ``between``, u; or None.

        None (the Python loop) for joints with two coordinates (nq ≠ nv), or
        estimates or plants whose tasks are not of one kind and chain structure.

        Parameters
        ----------
        plants : list of Robot
            The true robots, one per row.
        gains : ndarray, shape (B, k)
            The rows' gains, the kernel's (the first block of
            :func:`~cartesian_smc.numerics.kernels.stages.stage_constants`).
        kernel : callable
            The law's stage kernel, ``kernel(constants, integers, shared_scratch,
            *bound, stage, t, h, S, work, table, index) -> failed`` (such as
            :func:`~.transpose_pd_kernels.transpose_stage`).
        between : callable
            ``between(Q, V) -> T`` (B, n): Pinocchio's ĝ or RNEA of every row.
        add : bool
            u = the kernel's part + T (ĝ), else u = T
            (:func:`~cartesian_smc.numerics.kernels.stage_measure.stage_torques`).
        width : int
            The rows' state width (2n + the law's state).
        failures : callable, optional
            ``failures(Q, info)``; default: :func:`~.stage_rows.row_failures` of
            the estimates at Q.
        bound : tuple, optional
            The kernel's arguments after ``shared_scratch`` (its own buffers).

        Returns
        -------
        callable or None
            :func:`~.stage_rows.pinocchio_stages`'.
        """
        plant_tasks = TaskRows([p.task for p in plants])
        if (plants[0].nq != plants[0].n or len(self.groups) != 1
                or len(plant_tasks.groups) != 1):
            return None
        n = self._first.n
        constants = stage_constants(n, gains, np.zeros(0), *plant_tasks.groups[0][1],
                                    *self.groups[0][1])
        stage = functools.partial(kernel, *constants, plant_tasks.same_structure(self.tasks),
                                  *bound)

        def finish(stage, T, work):
            stage_torques(stage, T, work, width, add)

        if failures is None:
            def failures(Q, info):
                """``{row: exception}`` of the rows the last stage refused, at its Q."""
                return row_failures(self.robots, self.rcond_min, "Ĵ", Q, None, info)

        return pinocchio_stages(len(gains), n, stage, between, finish, failures, self.references)

    def no_state(self):
        """ż of a stateless controller: shape (B, 0), or (0,) unbatched."""
        return self._zero
