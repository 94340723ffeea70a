"""The compiled parts of an RK4 step whose stages are law kernels: buffers, stage states, sum.

A step of the batch's closed loops S' = F(t, S) by the classic RK4 of
:func:`cartesian_smc.numerics.integrators.rk4_step`, taken stage by stage:
a law's stage kernel (such as
:func:`cartesian_smc.control.sliding_kernels.sliding_stage`) forms the stage's
state, measures the plant and evaluates the law for every row in one call;
Pinocchio's ABA gives q̈ between two kernel calls; :func:`rk4_sum` ends the
step.  With k₁ … k₄ the stages' derivatives (q̇, q̈, ż):

* stage states  y₁ = S,  y₂ = S + (h/2) k₁,  y₃ = S + (h/2) k₂,  y₄ = S + h k₃;
* the step      S(t + h) = S + (h/6) (k₁ + 2 (k₂ + k₃) + k₄),

each written with the operations of :func:`~cartesian_smc.numerics.integrators.rk4_step`
in its order, so that a row's numbers are that function's.  The state is
(q, q̇, z) with q in the velocity's coordinates (nq = nv); a robot with
continuous joints (nq ≠ nv) steps through the Python loop instead.

One float buffer (:func:`stage_buffer`) holds the four derivatives, the
arrays Pinocchio's ``abaInParallel`` reads and writes (Q, V, U and A, each
(B, n) and C-contiguous), each row's status and the step's outputs; Python
keeps views of it made once (:func:`carve`), so a call passes one array
instead of eight, and
the kernels index it flat at :func:`offsets` (a view made in a kernel costs
two atomic reference counts and a reshape, about 60 ns a call).
"""

from __future__ import annotations

import numpy as np

from .cache import njit

__all__ = [
    "stage_buffer", "offsets", "carve", "stage_state", "rk4_sum", "within", "record",
    "stage_constants", "stage_arrays", "DONE", "SINGULAR", "ORIENTATION", "PLANT_ORIENTATION",
    "UNDECIDED", "UNREACHED",
]

#: A row's status in the kernels' ``info[:, 0]``: computed (the Jacobian's rcond beside it).
DONE = 0.0
#: A row's status: the law's Jacobian refused (its rcond beside it).
SINGULAR = 1.0
#: A row's status: the law's model's orientation refused (the rotation angle beside it).
ORIENTATION = 2.0
#: A row's status: the plant's orientation refused at a stage (the rotation angle beside it).
PLANT_ORIENTATION = 3.0
#: A row's status: a generalised inverse's rank bound did not accept Ĵ (the bound beside
#: it): the SVD decides (:func:`~cartesian_smc.numerics.generalised.refusal`).
UNDECIDED = 4.0
#: A row's status: its state holds no reference to track (the joint PD's q_d(0) NaN: the
#: estimate could not reach x_d(0)).
UNREACHED = 5.0

def stage_buffer(B: int, width: int, n: int, m: int):
    """The buffer of B rows of state width ``width``, n joints and task dimension m, and its views.

    Returns
    -------
    work : ndarray
        The flat buffer :func:`carve` cuts.
    views : tuple
        ``(K, Q, V, U, A, info, out)``: the stages' derivatives (4, B, width),
        the stage's joint positions, velocities, torques and accelerations
        (B, n), the rows' (status, value) (B, 2) and the step's outputs
        (x, ẋ, u) per row (B, 2m + n).
    """
    work = np.zeros(4 * B * width + 4 * B * n + 2 * B + B * (2 * m + n))
    return work, carve(work, B, width, n)


@njit(inline="always")
def offsets(B, width, n):
    """Where :func:`stage_buffer`'s parts start in it: Q, V, U, A, info and out.

    K[stage, b, i] is ``work[(stage B + b) width + i]``, Q[b, i] is
    ``work[Q + b n + i]`` and so on, info[b, j] ``work[info + 2 b + j]``,
    out[b, i] ``work[out + b (2m + n) + i]``.
    """
    e_Q = 4 * B * width
    e_info = e_Q + 4 * B * n
    return e_Q, e_Q + B * n, e_Q + 2 * B * n, e_Q + 3 * B * n, e_info, e_info + 2 * B


@njit
def carve(work, B, width, n):
    """:func:`stage_buffer`'s views: (K, Q, V, U, A, info, out)."""
    e_Q, e_V, e_U, e_A, e_info, e_out = offsets(B, width, n)
    return (
        work[:e_Q].reshape((4, B, width)), work[e_Q:e_V].reshape((B, n)),
        work[e_V:e_U].reshape((B, n)), work[e_U:e_A].reshape((B, n)),
        work[e_A:e_info].reshape((B, n)), work[e_info:e_out].reshape((B, 2)),
        work[e_out:].reshape((B, -1)),
    )


@njit
def stage_state(stage, h, S, work, b, n, y):
    """Row b's state y of ``stage`` (0–3) into ``y`` (width,); the previous stage's q̈ kept.

    ``work`` is :func:`stage_buffer`'s, indexed at :func:`offsets`.  The
    previous stage's accelerations, which ABA wrote into its A after that
    stage's kernel, become the q̈ part of its derivative K[stage − 1] first.
    A call, not inlined into the stage kernels: inlined, its arrays would
    cost two atomic reference counts each per row.
    """
    B, width = S.shape
    if stage == 0:
        for i in range(width):
            y[i] = S[b, i]
        return
    k = ((stage - 1) * B + b) * width  # K[stage − 1, b]
    e_A = offsets(B, width, n)[3] + b * n  # A[b]
    for i in range(n):
        work[k + n + i] = work[e_A + i]
    a = 0.5 * h if stage < 3 else h  # y₂, y₃ = S + (h/2) k; y₄ = S + h k₃
    for i in range(width):
        y[i] = S[b, i] + a * work[k + i]


@njit
def rk4_sum(h, S, work, n, S_next):
    """S(t + h) = S + (h/6) (k₁ + 2 (k₂ + k₃) + k₄) of every row into S_next (B, width).

    ``work`` is :func:`stage_buffer`'s after the four stages, indexed at
    :func:`offsets`; the last stage's q̈ (in its A) first becomes part of k₄.
    """
    B, width = S.shape
    e_A = offsets(B, width, n)[3]
    c = h / 6.0
    for b in range(B):
        k1, k2, k3, k4 = b * width, (B + b) * width, (2 * B + b) * width, (3 * B + b) * width
        for i in range(n):
            work[k4 + n + i] = work[e_A + b * n + i]
        for i in range(width):
            S_next[b, i] = S[b, i] + c * (
                work[k1 + i] + 2.0 * (work[k2 + i] + work[k3 + i]) + work[k4 + i])


@njit
def within(S, nq, n, max_speed):
    """Whether every entry of S (B, width) is finite and every joint speed |q̇ᵢ| ≤ ``max_speed``.

    q̇ is S[:, nq : nq + n].  One compiled pass: the three NumPy reductions it
    replaces cost a batch of one 2.6 µs a step, this 0.2 µs.
    """
    for b in range(S.shape[0]):
        for i in range(S.shape[1]):
            x = S[b, i]
            if not x - x == 0.0:  # NaN or ±inf
                return False
            if nq <= i < nq + n and not -max_speed <= x <= max_speed:
                return False
    return True


@njit
def record(samples, count, k, rows, S, X, Xdot, U):
    """Sample k of the batch's rows, (s, x, ẋ, u) side by side, into ``samples``.

    Row b of S (B, width), X, Xdot (B, m) and U (B, n) goes into
    ``samples[rows[b], k]`` (runs, steps + 1, width + 2m + n) and
    ``count[rows[b]]`` becomes k + 1.  One compiled pass: NumPy's
    concatenation and two assignments cost a batch of one 1.4–2.3 µs a step,
    this 0.5–0.7 µs.
    """
    width, m, n = S.shape[1], X.shape[1], U.shape[1]
    for b in range(S.shape[0]):
        r = rows[b]
        for i in range(width):
            samples[r, k, i] = S[b, i]
        for i in range(m):
            samples[r, k, width + i] = X[b, i]
            samples[r, k, width + m + i] = Xdot[b, i]
        for i in range(n):
            samples[r, k, width + 2 * m + i] = U[b, i]
        count[r] = k + 1


def stage_constants(n, gains, second, plant_ints, plant_floats, ints, floats):
    """A stage kernel's ``constants`` and ``integers``: a batch's arrays in two.

    ``gains`` and ``second`` are two blocks of the rows' gains (Case 2: its
    gains (B, m + 3) and −K_d2 (B, n, n); Case 1: (α₁, rcond_min) (B, m + 1)
    and (−K_d1, −Γ) (B, n + p)), read flat at their offsets.  Where the
    plants' and the models' task arrays differ only in their rows' parameters
    (one task kind, chain and axes), they go as one layout of 2B rows, the
    plants' first (:func:`_merged`): one
    :func:`~cartesian_smc.numerics.kernels.tasks.unpack` a call instead of two
    (its seven reshapes cost about 0.4 µs).

    numba's dispatch costs about 55 ns per array argument against 2 ns for a
    slice and 25 ns for a reshape in the kernel: the gains and the task
    arrays (the plants' and the models') go as one float and one int64 array,
    ``integers`` starting with n and the ends of the parts (:func:`stage_arrays`).
    """
    merged = _merged(plant_ints, plant_floats, ints, floats, len(gains))
    if merged is not None:  # no plants' arrays of their own (p = 0 in the kernel)
        plant_ints, plant_floats, (ints, floats) = plant_ints[:0], plant_floats[:0], merged
    ends = np.cumsum([gains.size, second.size, plant_floats.size])
    head = np.array([n, *ends, len(plant_ints)], dtype=np.int64)
    constants = np.concatenate((gains.ravel(), second.ravel(), plant_floats, floats))
    return constants, np.concatenate((head, plant_ints, ints)).astype(np.int64)


def _merged(plant_ints, plant_floats, ints, floats, B):
    """:func:`~cartesian_smc.numerics.kernels.tasks.pack`'s arrays of the plants' and then
    the models' rows as one layout of 2B rows, or None where their headers differ."""
    nj = int(ints[4])
    head = 1 + 3 * nj  # max_angle and the joints' axes; then the rows' parts
    if not (np.array_equal(plant_ints, ints)
            and np.array_equal(plant_floats[:head], floats[:head])):
        return None
    parts = [floats[:head]]
    start = head
    for size in (12 * nj, 12, 9, 6, 9):  # per row: placements, frame, axes, normal, R_refᵀ
        end = start + size * B
        parts += [plant_floats[start:end], floats[start:end]]
        start = end
    return ints, np.concatenate(parts)


@njit(inline="always")
def stage_arrays(constants, integers):
    """:func:`stage_constants`'s parts: n, where the second block starts in ``constants``
    (the gains start at 0), and the plants' and the models' task arrays."""
    n, e0, e1, e2, p = integers[0], integers[1], integers[2], integers[3], integers[4]
    return (n, e0, integers[5 : 5 + p], constants[e1:e2], integers[5 + p :], constants[e2:])
