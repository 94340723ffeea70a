"""What the laws' compiled kernels share on the Python side: the references' table, the errors.

A law with compiled RK4 stages (Case 2's :mod:`.sliding`, Case 1's
:mod:`.adaptive`) reads its references from a table sampled for many steps
at once (:func:`reference_table`) and reports the rows its kernels refused
by their (status, value) (:func:`row_failures`), with the errors the Python
loop raises for them.
"""

from __future__ import annotations

import numpy as np

from ..errors import OrientationSingularityError
from ..model.tasks.rotation import MAX_ROTATION_ANGLE
from ..numerics.kernels.stages import ORIENTATION, PLANT_ORIENTATION
from ..numerics.linalg import refusal

__all__ = ["reference_table", "row_failures"]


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
