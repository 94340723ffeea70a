"""The tasks of a batch's rows, measured together: :class:`TaskRows` and :func:`along_axes`.

The batched controllers and rollouts measure B robots at once (Q of shape
(B, nq)), a single run as a batch of one.  The rows of one task kind on
chains of one structure are measured by one compiled call
(:func:`cartesian_smc.numerics.kernels.tasks.task_rows`), which reads each
row's Pinocchio model (:class:`~cartesian_smc.numerics.kernels.chain.Chain`)
and applies the formulas of the tasks' modules:

* position: x = A p, J = A J_v, J̇ = A J̇_v (A the task axes);
* planar pose: x = (A p, bᵀ log₃(R_refᵀ R)), J = (A J_v, nᵀ J_ω), J̇ likewise;
* pose: x = (p, φ), φ = log₃(R_e), R_e = R_refᵀ R, and with J_b = Rᵀ J_ω,
  J̇_b = Rᵀ (J̇_ω − [ω]× J_ω), ω_b = Rᵀ ω::

      J_a = (J_v, Jlog₃ J_b),   J̇_a = (J̇_v, Hlog₃(R_e, ω_b) J_b + Jlog₃ J̇_b)

Each row agrees with its task's own (Pinocchio) methods to 1e-14
(``tests/test_task_rows.py``, every robot of the README table).
"""

from __future__ import annotations

import numpy as np

from ...errors import OrientationSingularityError
from ...numerics.kernels.chain import Chain, structure
from ...numerics.kernels.tasks import PLANAR_POSE, POSE, POSITION, pack, task_rows
from .rotation import MAX_ROTATION_ANGLE

__all__ = ["TaskRows", "OneRow", "along_axes"]

_KINDS = {"position": POSITION, "planar_pose": PLANAR_POSE, "pose": POSE}


class TaskRows:
    """The tasks of a batch's rows, measured together at Q of shape (B, nq).

    Rows are grouped by task kind and chain structure, one compiled call per
    group and quantity.  A row whose task cannot be evaluated (an orientation
    too close to the rotation vector's singularity, or not a number) is
    reported in ``failures`` ``{row: exception}`` and its values are NaN.

    Parameters
    ----------
    tasks : list of PositionTask, PlanarPoseTask or PoseTask
        One per row, of one task dimension m on robots of one nv.

    Raises
    ------
    ModelError
        A joint the kernels do not know (more than one degree of freedom).
    """

    def __init__(self, tasks):
        self.tasks = list(tasks)
        groups = {}
        for row, task in enumerate(self.tasks):
            key = (task.kind, structure(task.model, task.frame_id))
            groups.setdefault(key, []).append(row)
        self._m, self._n = self.tasks[0].m, self.tasks[0].model.nv
        self._keys = list(groups)
        self._groups = [
            (np.array(rows), _KernelRows([self.tasks[r] for r in rows])) for rows in groups.values()
        ]

    @property
    def groups(self) -> list:
        """``[(rows, (ints, floats))]``: each group's rows and its kernel's task arrays.

        The arrays are :func:`~cartesian_smc.numerics.kernels.tasks.pack`'s for
        the group's rows, what a kernel calling
        :func:`~cartesian_smc.numerics.kernels.tasks.row_task` reads.
        """
        return [(rows, group._arguments) for rows, group in self._groups]

    def same_structure(self, other) -> bool:
        """Whether ``other``'s groups are of this one's task kinds and chain structures."""
        return self._keys == other._keys

    def _rows(self, Q, V=None):
        """(X, J, J̇, failures) of every row (J̇ zeros without V)."""
        if len(self._groups) == 1:
            return self._groups[0][1].rows(Q, V)
        B, m, n = len(Q), self._m, self._n
        X, J, J_dot = np.empty((B, m)), np.empty((B, m, n)), np.empty((B, m, n))
        failures = {}
        for rows, group in self._groups:
            X[rows], J[rows], J_dot[rows], failed = group.rows(
                Q[rows], None if V is None else V[rows]
            )
            failures.update({int(rows[b]): exc for b, exc in failed.items()})
        return X, J, J_dot, dict(sorted(failures.items()))

    def measure(self, Q):
        """(X, J, failures): shapes (B, m) and (B, m, n), and the rows that failed."""
        X, J, _, failures = self._rows(Q)
        return X, J, failures

    def jacobian(self, Q):
        """(J, failures): J of shape (B, m, n), and the rows that failed."""
        _, J, _, failures = self._rows(Q)
        return J, failures

    def kinematics(self, Q, V):
        """(J, J̇, failures) at (Q, V), J and J̇ of shape (B, m, n)."""
        _, J, J_dot, failures = self._rows(Q, V)
        return J, J_dot, failures


class OneRow:
    """One task at one configuration through :class:`TaskRows` (a batch of one).

    The robot's hot path (``Robot._jacobian``, ``_position_jacobian``,
    ``_kinematics``), so that a single run's numbers are a batch row's.  A
    failure is raised, as the task's own methods raise it.  The kernel's
    arrays are built on the first call.

    Parameters
    ----------
    task : PositionTask, PlanarPoseTask or PoseTask
    """

    def __init__(self, task):
        self.task = task
        self._arguments = self._shape = self._ends = None  # (m, n) and the buffer's ends

    def _one(self, q, v=None):
        """task_rows' buffer for B = 1: x, J and J̇ (zeros without v), flat, one after another."""
        if self._arguments is None:  # _arguments set last: threads sharing the robot see all
            m, n = self.task.m, self.task.model.nv
            self._shape, self._ends = (m, n), (m, m + m * n, m + 2 * m * n)
            self._arguments = _KernelRows([self.task])._arguments
        Q = np.ascontiguousarray(q, dtype=float)[None]
        with_velocity = v is not None
        V = np.ascontiguousarray(v, dtype=float)[None] if with_velocity else Q
        out, refused = task_rows(Q, V, with_velocity, *self._arguments)
        if refused:
            raise OrientationSingularityError(out[-1], MAX_ROTATION_ANGLE)
        return out

    def position_jacobian(self, q):
        """(x, J) at q: shapes (m,) and (m, n)."""
        out = self._one(q)
        e0, e1, _ = self._ends
        return out[:e0], out[e0:e1].reshape(self._shape)

    def jacobian(self, q):
        """J(q), shape (m, n)."""
        out = self._one(q)
        e0, e1, _ = self._ends
        return out[e0:e1].reshape(self._shape)

    def kinematics(self, q, v):
        """(J, J̇) at (q, q̇), each of shape (m, n)."""
        out = self._one(q, v)
        e0, e1, e2 = self._ends
        return out[e0:e1].reshape(self._shape), out[e1:e2].reshape(self._shape)


class _KernelRows:
    """Rows of one task kind on chains of one structure: one compiled call per quantity."""

    def __init__(self, tasks):
        self.tasks = list(tasks)
        self.kind = self.tasks[0].kind
        B, first = len(self.tasks), self.tasks[0]
        self._m, self._nv = first.m, first.model.nv
        chain = Chain([t.model for t in self.tasks], [t.frame_id for t in self.tasks])
        axes, normal = np.zeros((B, 3, 3)), np.zeros((B, 2, 3))
        reference_t = np.broadcast_to(np.eye(3), (B, 3, 3)).copy()
        for b, task in enumerate(self.tasks):
            if self.kind != "pose":
                axes[b, : len(task.axes)] = task.axes
            if self.kind == "planar_pose":
                normal[b] = task.normal, task._body_normal
            if self.kind != "position":
                reference_t[b] = task._reference_t
        self._arguments = pack(
            _KINDS[self.kind], self._m, self._nv, axes, normal, reference_t, MAX_ROTATION_ANGLE,
            *chain.arrays(),
        )

    def rows(self, Q, V=None):
        """(X, J, J̇, failures) of every row (J̇ zeros without V)."""
        Q = np.ascontiguousarray(Q, dtype=float)
        with_velocity = V is not None
        V = np.ascontiguousarray(V, dtype=float) if with_velocity else Q
        out, refused = task_rows(Q, V, with_velocity, *self._arguments)
        B, m, nv = len(Q), self._m, self._nv
        e0 = B * m
        e1 = e0 + e0 * nv
        e2 = e1 + e0 * nv
        failures = {}
        if refused:
            angle = out[e2:]
            failures = {
                b: OrientationSingularityError(angle[b], MAX_ROTATION_ANGLE)
                for b in np.flatnonzero(~(angle <= MAX_ROTATION_ANGLE)).tolist()
            }
        return (
            out[:e0].reshape(B, m), out[e0:e1].reshape(B, m, nv), out[e1:e2].reshape(B, m, nv),
            failures,
        )


def along_axes(task, W):
    """World vectors W (B, 3), or matrices W (..., 3, k), along a position task's axes.

    The same numbers as :meth:`PositionTask.project` of each vector or matrix.
    """
    if W.ndim == 2:
        return W[:, task._rows] if task._rows is not None else np.matvec(task.axes, W)
    return W[..., task._rows, :] if task._rows is not None else np.matmul(task.axes, W)

