"""What the baselines' stage kernels share: the rows' layouts, the plant's measurement, u.

A baseline's RK4 stage (:mod:`cartesian_smc.control.transpose_pd_kernels` and
the others) forms row b's stage state (:func:`~.stages.stage_state`), measures
its plant (x = f(q), ẋ = J q̇ on the true robot: :func:`measure`), evaluates
the law's row function on its model, and closes the row (:func:`close_row`:
the plant's refusal, the stage's q and q̇ for Pinocchio, q̇ into K[stage],
the step's x and ẋ at stage 0).  Pinocchio's per-row dynamics (ĝ, RNEA)
follow, then :func:`stage_torques` puts u into the buffer for ABA.
"""

from __future__ import annotations

from .cache import njit
from .stages import DONE, PLANT_ORIENTATION, offsets, stage_arrays
from .tasks import row_task, scratch, unpack

__all__ = ["stage_layouts", "measure", "close_row", "stage_torques"]


@njit(inline="always")
def stage_layouts(constants, integers, B, shared_scratch):
    """(plant, layout, first, work_p, work_e): the plants' and the models' task layouts of
    :func:`~.stages.stage_constants`' arrays, where the models' rows start in theirs, and
    :func:`~.tasks.scratch` for each (one where ``shared_scratch``: one chain structure)."""
    n, _, plant_ints, plant_floats, ints, floats = stage_arrays(constants, integers)
    if len(plant_ints) == 0:  # one layout: the plants' rows 0 … B − 1, the models' B … 2B − 1
        layout = unpack(ints, floats, 2 * B)
        plant, first = layout, B
    else:
        plant, layout, first = unpack(plant_ints, plant_floats, B), unpack(ints, floats, B), 0
    work_p = scratch(plant[4].shape[1], n)
    work_e = work_p if shared_scratch else scratch(layout[4].shape[1], n)
    return plant, layout, first, work_p, work_e


@njit(inline="always")
def measure(b, q, v, plant, work_p, x, xdot, J):
    """Row b's plant: x = f(q) (m,) and ẋ = J q̇ into x, xdot; J (m, n) its J; its angle (rad)."""
    angle = row_task(b, q, plant, work_p, x, J)
    for i in range(x.shape[0]):
        dot = 0.0
        for j in range(v.shape[0]):
            dot += J[i, j] * v[j]
        xdot[i] = dot
    return angle


@njit(inline="always")
def close_row(stage, work, B, width, b, q, v, x, xdot, u, angle, max_angle):
    """Row b's stage after its law: the plant's refusal, q, q̇ and u into ``work``; 1 if failed.

    ``work`` is :func:`~.stages.stage_buffer`'s: the row's (status, value) in
    its info (set by the law, PLANT_ORIENTATION and the angle where the
    plant's orientation was beyond ``max_angle``), q and q̇ into Q and V, q̇
    into K[stage], the law's u (n,) into U (Pinocchio's terms are added by
    :func:`stage_torques`) and at stage 0 x, ẋ (m,) into out.
    """
    n, m = q.shape[0], x.shape[0]
    e_Q, e_V, e_U, _, e_info, e_out = offsets(B, width, n)
    s = e_info + 2 * b
    if not angle <= max_angle:  # the plant's refusal is the row's (its x is NaN)
        work[s], work[s + 1] = PLANT_ORIENTATION, angle
    k = (stage * B + b) * width  # K[stage, b]
    for i in range(n):
        work[e_Q + b * n + i], work[e_V + b * n + i] = q[i], v[i]
        work[e_U + b * n + i] = u[i]
        work[k + i] = v[i]
    if stage == 0:
        o = e_out + b * (2 * m + n)  # out[b]
        for i in range(m):
            work[o + i], work[o + m + i] = x[i], xdot[i]
    return 0 if work[s] == DONE else 1


@njit
def stage_torques(stage, T, work, width, add):
    """The stage's u into ``work``'s U: U + T (``add``) or T, T (B, n) Pinocchio's (N·m).

    ``add``: T is ĝ, added to the law's part its kernel put into U (u = part + ĝ,
    the order of the Python law's sum); else T is u itself (RNEA's).  At stage 0
    u also goes into out, the step's recorded u.
    """
    B, n = T.shape
    _, _, e_U, _, _, e_out = offsets(B, width, n)
    size = (work.shape[0] - e_out) // B  # out's row: x, ẋ and u, 2m + n
    for b in range(B):
        o = e_out + (b + 1) * size - n  # out[b]'s u
        for i in range(n):
            u = work[e_U + b * n + i] + T[b, i] if add else T[b, i]
            work[e_U + b * n + i] = u
            if stage == 0:
                work[o + i] = u
