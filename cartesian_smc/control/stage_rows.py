"""What the laws' compiled kernels share on the Python side: the references' table, the errors.

A law with compiled RK4 stages (Case 2's :mod:`.sliding`, Case 1's
:mod:`.adaptive`) reads its references from a table sampled for many steps
at once (:func:`reference_table`) and reports the rows its kernels refused
by their (status, value) (:func:`row_failures`), with the errors the Python
loop raises for them.  A batch's kernel runs once per task group
(:func:`by_groups`); a law that needs Pinocchio's dynamics at a stage (the
regressors, ĝ, RNEA) steps by two kernel calls with them between
(:func:`pinocchio_stages`).
"""

from __future__ import annotations

import numpy as np

from ..errors import OrientationSingularityError
from ..model.tasks.rotation import MAX_ROTATION_ANGLE
from ..numerics.kernels.stages import ORIENTATION, PLANT_ORIENTATION, carve
from ..numerics.linalg import refusal

__all__ = ["reference_table", "row_failures", "by_groups", "blocks", "pinocchio_stages"]


def reference_table(m, count, *parts):
    """The table of a stage kernel's references: the parts side by side, per time.

    Parameters
    ----------
    m : int
        The task dimension.
    count : int
        N, the number of times sampled.
    *parts : ndarray, each of shape (N, m) or (N, B, m)
        The references at each time (such as x_d (m), ẋ_d (m/s) and Case 1's
        ẍ_d (m/s²) or Case 2's α₂ (1/s)), one for all rows or one per row.

    Returns
    -------
    ndarray, shape (N, k, R, m)
        Per time the k parts, each (R, m): R = 1 when every part is one for all
        rows, else B (the shared parts repeated).
    """
    parts = [np.reshape(a, (count, -1, m)) for a in parts]
    table = np.empty((count, len(parts), max(p.shape[1] for p in parts), m))
    for i, part in enumerate(parts):
        table[:, i] = part
    return table


def row_failures(robots, rcond_min, label, Q, J, info):
    """``{row: exception}`` of the rows a kernel refused, by their (status, value).

    Parameters
    ----------
    robots : list of Robot
        The rows' models whose Jacobian the law inverts.
    rcond_min : ndarray, shape (B,), or float
        Their smallest accepted rcond.
    label : str
        The Jacobian's name in the messages (``"J"``, ``"Ĵ"``).
    Q : ndarray, shape (B, n)
        Where the rows were refused (rad).
    J : ndarray, shape (B, m, n), or None
        The Jacobians at Q, or None: a refused row's is evaluated again.
    info : ndarray, shape (B, 2)
        Per row the status of :mod:`~cartesian_smc.numerics.kernels.stages`
        and its value (rcond, or the rotation angle in rad).
    """
    limits = np.broadcast_to(rcond_min, (len(Q),))
    failures = {}
    for b in np.flatnonzero(info[:, 0]).tolist():
        status, value = info[b]
        if status in (ORIENTATION, PLANT_ORIENTATION):  # the model's, or the plant's
            failures[b] = OrientationSingularityError(value, MAX_ROTATION_ANGLE)
        else:
            J_b = robots[b]._jacobian(Q[b]) if J is None else J[b]
            failures[b] = refusal(J_b, Q[b], value, float(limits[b]), label)
    return failures


def by_groups(kernel, groups, sizes, arrays, gains):
    """A batch's kernel call per task group, its blocks into one flat buffer of the batch's.

    Parameters
    ----------
    kernel : callable
        ``kernel(*arrays, gains, ints, floats) -> out``: per row blocks of
        ``sizes``, each block (k, size) of the group's k rows, one after the other.
    groups : list
        The rows' task groups, ``[(rows, (ints, floats))]``
        (:attr:`~cartesian_smc.model.tasks.TaskRows.groups`): one call a group.
    sizes : tuple of int
        The blocks' sizes per row.
    arrays : tuple of ndarray, each of shape (B, ...) or (1, ...)
        The kernel's per-row arrays (one row: shared by all rows).
    gains : ndarray, shape (B, k)
        The rows' gains.

    Returns
    -------
    ndarray, shape (B sum(sizes),)
        The blocks (B, size), one after the other.
    """
    if len(groups) == 1:
        return kernel(*arrays, gains, *groups[0][1])
    B = len(gains)
    out = np.empty(B * sum(sizes))
    for rows, arguments in groups:
        part = kernel(*(a if len(a) == 1 else np.ascontiguousarray(a[rows]) for a in arrays),
                      gains[rows], *arguments)
        start, k = 0, len(rows)
        for size in sizes:
            block = out[start * B : (start + size) * B].reshape(B, size)
            block[rows] = part[start * k : (start + size) * k].reshape(k, size)
            start += size
    return out


def blocks(out, B, sizes):
    """The blocks (B, size) of a flat buffer of :func:`by_groups`, in order."""
    parts, start = [], 0
    for size in sizes:  # Python's integers: NumPy's cumsum costs a batch of one 3 µs
        end = start + B * size
        parts.append(out[start:end].reshape(B, size))
        start = end
    return parts


def pinocchio_stages(B, n, kernel, between, finish, failures, references):
    """A law's RK4 stages as two kernel calls with Pinocchio's per-row calls between them.

    Parameters
    ----------
    B, n : int
        The rows and the joints.
    kernel : callable
        ``kernel(stage, t, h, S, work) -> failed``: the stage's state, the
        plants' measurement and the law's rows up to what Pinocchio gives
        (the batch's constants and buffers bound).
    between : callable
        ``between(Q, V) -> T``: Pinocchio's (Y_r, ĝ, RNEA) of every row at the
        stage's q (rad) and q̇ (rad/s), (B, n) each: views of ``work``.
    finish : callable
        ``finish(stage, T, work)``: the stage's u (and ż) into ``work`` for ABA.
    failures : callable
        ``failures(Q, info) -> {row: exception}`` of the rows the stage refused.
    references : callable
        ``references(times)``: the law's table of references.

    Returns
    -------
    callable
        ``stages(stage, t, h, S, work, table, index) -> failed`` of
        :func:`~cartesian_smc.sim.steppers.staged`, with ``stages.failures``
        and ``stages.references``.
    """
    views = [None, None]  # the buffer's (Q, V), carved at its first stage

    def stages(stage, t, h, S, work, table, index):
        failed = kernel(stage, t, h, S, work, table, index)
        if views[0] is not work:
            views[:] = work, carve(work, B, S.shape[1], n)[1:3]
        finish(stage, between(*views[1]), work)
        return failed

    stages.failures, stages.references = failures, references
    return stages
