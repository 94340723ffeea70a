"""Case 2's torque of one run in one compiled call: its references, eqs. (12)–(14) and (17).

:func:`sliding_torque` evaluates at t the run's desired path x_d, ẋ_d and its
gain α₂(t) by :func:`~cartesian_smc.numerics.kernels.references.row_reference`
(the row function the built-in trajectories' and schedules' own calls run),
Ĵ by the estimate's :func:`~cartesian_smc.numerics.kernels.tasks.row_task`,
then the law by :mod:`.sliding_kernels`' row functions ``_row_law`` (eqs.
12–14, the checked LU solve) and ``_row_damping`` (17), those of
:func:`~.sliding_kernels.sliding_law` and of the RK4 stages: no formula of
its own.  ``SlidingModeCartesian.torque`` calls it for a square Ĵ, built-in
references and sgn or tanh (:meth:`~.sliding._SlidingLaw.one_call`); any
other controller, and a call it refuses, take
:func:`~.sliding_kernels.sliding_law`'s path, which raises the row's error.

numba's dispatch is most of a call's cost (about 55 ns per array argument,
and about 0.5 µs to box an array it returns, twice that for a tuple of two):
the run's constants go as one float array bound once, its integers the
int64 words of its head (:func:`torque_constants`), u and ż into one array
the caller allocates, the call's scratch after them (:func:`out_size`).
The kernel allocates nothing, so it is compiled without numba's reference
counting (``_nrt=False``; the functions it calls are compiled so for it):
each of its some forty array views would otherwise cost two atomic counts,
and each array argument a memory-info block of its own (about 0.75 µs a
call in all, measured).
"""

from __future__ import annotations

import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from ..numerics.kernels.cache import njit
from ..numerics.kernels.references import row_reference
from ..numerics.kernels.tasks import row_task, unpack
from .sliding_kernels import _row_damping, _row_law

__all__ = ["torque_constants", "out_size", "sliding_torque"]

#: :func:`~cartesian_smc.numerics.kernels.tasks.unpack` inlined (its views made in the kernel,
#: not returned from a call: about 0.2 µs a call, measured).
_unpack = njit(inline="always")(unpack.py_func)


@intrinsic
def _view(typingctx, flat, start, shape):
    """flat[start : start + prod(shape)] as a C-contiguous array of ``shape``: a view.

    What ``flat[start:stop].reshape(shape)`` gives, without its checks and
    its call into numba's C helper (about 15 ns a reshape, measured): the
    caller keeps within ``flat`` (:func:`_carve`'s offsets, :func:`out_size`).
    """
    ndim = len(shape)
    view = types.Array(flat.dtype, ndim, "C")

    def codegen(context, builder, signature, arguments):
        source = make_array(signature.args[0])(context, builder, arguments[0])
        result = make_array(view)(context, builder)
        dims = cgutils.unpack_tuple(builder, arguments[2], ndim)
        strides, stride = [], source.itemsize
        for d in reversed(dims):  # row-major
            strides.insert(0, stride)
            stride = builder.mul(stride, d)
        populate_array(result, data=cgutils.gep_inbounds(builder, source.data, arguments[1]),
                       shape=dims, strides=strides, itemsize=source.itemsize,
                       meminfo=source.meminfo, parent=source.parent)
        if context.enable_nrt:  # a new reference to flat's memory
            context.nrt.incref(builder, signature.args[0], arguments[0])
        return result._getvalue()

    return view(flat, types.intp, shape), codegen


#: :func:`sliding_torque`'s status for an argument of another length than the run's.
WRONG_SHAPE = -1.0


def torque_constants(path, schedule, gains, minus_K_d, full, ints, floats, nq):
    """:func:`sliding_torque`'s ``constants`` for one run: one float64 array.

    Parameters
    ----------
    path, schedule : ndarray
        The rows of x_d(t) and α₂(t)
        (:func:`~cartesian_smc.numerics.batching.compiled_row`).
    gains : ndarray, shape (1, m + 3)
        γ_p (m/s²), κ (1/s), the sign's width and rcond_min, as
        :func:`~.sliding_kernels.sliding_law`'s.
    minus_K_d : ndarray, shape (1, n, n)
        −K_d2 (N·m·s/rad).
    full : bool
        Whether K_d2 is a full matrix.
    ints, floats : ndarray
        The estimate's task arrays (:func:`~cartesian_smc.numerics.kernels.tasks.pack`).
    nq : int
        The length of q.

    Returns
    -------
    ndarray
        A head of int64 words stored as float64 (their bits, read back by a
        view): its length h, n, ``full``, where the schedule's row, the
        gains, −K_d2 and ``floats`` start, nq and m, then ``ints``; after it the path's
        and the schedule's rows, the gains, −K_d2 (row-major) and ``floats``.
        An argument fewer than an int64 array of its own (about 55 ns a call).
    """
    h = 9 + len(ints)
    starts = h + np.cumsum([path.size, schedule.size, gains.size, minus_K_d.size])
    m = gains.shape[-1] - 3
    head = np.concatenate(([h, minus_K_d.shape[-1], full], starts, [nq, m], ints))
    head = head.astype(np.int64)
    return np.concatenate(
        (head.view(np.float64), path, schedule, gains.ravel(), minus_K_d.ravel(), floats)
    )


def out_size(nj, n, m):
    """The length of :func:`sliding_torque`'s ``out``: u, ż, then the call's scratch.

    Parameters
    ----------
    nj : int
        Joints in the estimate's chain, the universe included.
    n, m : int
        Joints (the length of u) and the task's dimension.

    Returns
    -------
    int
        n + 2m for u and ż, then the scratch :func:`_carve` lays out.
    """
    return n + 2 * m + 27 * nj + n * n + m * n + 22 * n + 7 * m + 89


@njit(inline="always")
def _carve(out, nj, n, m):
    """The scratch of :func:`sliding_torque` in ``out`` after u and ż, zeroed: views, no allocation.

    :func:`~cartesian_smc.numerics.kernels.tasks.scratch`'s arrays (the
    chain's :func:`~cartesian_smc.numerics.kernels.kinematics.workspace`
    first, the universe's rotation the identity), :func:`.sliding_kernels._lu_scratch`'s
    (the pivots an int64 view) and the row of the references, the law's
    vectors, Ĵ and (status, value).  Sized by :func:`out_size`.
    """
    work = out[n + 2 * m :]
    work[:] = 0.0  # as np.zeros gives them (J6 must hold zeros off the frame's support)
    oR = _view(work, 0, (nj, 3, 3))
    per_joint = _view(work, 9 * nj, (6, nj, 3))
    e = 27 * nj
    rotations = _view(work, e, (3, 3, 3))
    matrices = _view(work, e + 27, (4, 3, 3))  # R, R_e, Jlog₃, Hlog₃
    vectors = work[e + 63 : e + 87]  # p, W, A (6 each), φ, ω_b, rate
    e += 87
    J6 = _view(work, e, (2, 6, n))
    J_b = _view(work, e + 12 * n, (2, 3, n))
    e += 18 * n
    task = (
        (oR, per_joint, rotations[:2], rotations[2]), vectors[:3], matrices[0], J6[0], J6[1],
        vectors[3:9], vectors[9:15], matrices[1], vectors[15:18], matrices[2], matrices[3],
        vectors[18:21], vectors[21:24], J_b[0], J_b[1],
    )
    LU = _view(work, e, (n, n))
    e += n * n
    piv = work[e : e + n].view(np.int64)
    lu = work[e + n : e + 3 * n + m]  # the LU's two vectors and x̂
    e += 3 * n + m
    size = 6 * m + n + m * n + 2
    if work.shape[0] != e + size:  # the views above are made unchecked
        raise ValueError("out's length is not out_size(nj, n, m)")
    row = work[e : e + size]
    for i in range(3):  # the universe: identity placement, at rest
        oR[0, i, i] = 1.0
    return task, LU, piv, lu[:n], lu[n : 2 * n], lu[2 * n :], row


@njit(_nrt=False)
def sliding_torque(constants, t, q, v, x, xdot, z, out):
    """u and ż of Case 2's law for one run at time t, its references evaluated at t.

    Parameters
    ----------
    constants : ndarray
        :func:`torque_constants`'s.
    t : float
        Time (s).
    q, v : ndarray, shape (nq,), (n,)
        Joint positions (rad) and velocities (rad/s).
    x, xdot : ndarray, shape (m,)
        Measured task position (m, rad) and velocity.
    z : ndarray, shape (2m,)
        The controller's state (σ, S_x(t₀)).
    out : ndarray, shape (:func:`out_size`,)
        Receives u (N·m, (17)) and then ż = (σ̇, 0) ((13)); after them the
        call's scratch (:func:`_carve`): a new array per call is the whole
        call's memory, so that calls from several threads share none.

    Returns
    -------
    float
        The row's status: DONE, or SINGULAR or ORIENTATION
        (:mod:`.sliding_kernels`; ``out`` then holds NaN in u), or
        :data:`WRONG_SHAPE` (nothing computed: an argument's length is not
        the run's; the views below are unchecked).
    """
    integers = constants.view(np.int64)  # the head's words
    h, n, full, nq, m = integers[0], integers[1], integers[2] != 0, integers[7], integers[8]
    if (q.shape[0] != nq or v.shape[0] != n or x.shape[0] != m or xdot.shape[0] != m
            or z.shape[0] != 2 * m):
        return WRONG_SHAPE
    # where the schedule's row, the gains, −K_d2 and the task's floats start
    schedule, gains, minus_K_d, task = integers[3], integers[4], integers[5], integers[6]
    layout = _unpack(integers[9:h], constants[task:], 1)
    work, LU, piv, u_lu, sign, x_hat, row = _carve(out, layout[4].shape[1], n, m)
    s = 6 * m + n + m * n  # where the (status, value) go
    # row: x_d, ẋ_d, ẍ_d, α₂; S_e, Ẋ_r2; q̇_r; Ĵ; (status, value)
    row_reference(constants[h:schedule], t, row, 0)  # x_d(t), ẋ_d(t), ẍ_d(t)
    row_reference(constants[schedule:gains], t, row, 3 * m)  # α₂(t)
    references = _view(row, 0, (4, m))
    J = _view(row, 6 * m + n, (m, n))
    v_r = row[6 * m : 6 * m + n]
    angle = row_task(0, q, layout, work, x_hat, J)  # Ĵ of the estimate
    # (12)–(14): x_d is row 0 of the references, ẋ_d row 0 of the rows after it, α₂ row 3
    _row_law(t, x, xdot, z, references, references[1:], 0, references, 3, constants,
             gains, True, angle, layout[5], LU, piv, u_lu, sign, out[n : n + 2 * m],
             row[4 * m : 5 * m], row[5 * m : 6 * m], v_r, J, row, s)
    _row_damping(constants, minus_K_d, full, v, v_r, out[:n])  # (17): u = −K_d2 Ŝ_r2
    return row[s]
