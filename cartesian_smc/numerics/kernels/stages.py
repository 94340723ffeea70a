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

One float buffer (:func:`stage_buffer`) holds the four derivatives and the
arrays Pinocchio's ``abaInParallel`` reads and writes (Q, V, U and A, each
(B, n) and C-contiguous) and each row's status; Python keeps views of it
made once, the kernels carve it again (:func:`carve`), so a call passes one
array instead of seven.
"""

from __future__ import annotations

import numpy as np

from .cache import njit

__all__ = ["stage_buffer", "carve", "stage_state", "rk4_sum", "within", "record"]

def stage_buffer(B: int, width: int, n: int):
    """The buffer of a batch of B rows of state width ``width`` and n joints, and its views.

    Returns
    -------
    work : ndarray
        The flat buffer :func:`carve` cuts.
    views : tuple
        ``(K, Q, V, U, A, info)``: the stages' derivatives (4, B, width), the
        stage's joint positions, velocities, torques and accelerations (B, n)
        and the rows' (status, value) (B, 2).
    """
    work = np.zeros(4 * B * width + 4 * B * n + 2 * B)
    return work, carve(work, B, width, n)


@njit
def carve(work, B, width, n):
    """:func:`stage_buffer`'s views, in a kernel: (K, Q, V, U, A, info)."""
    e0 = 4 * B * width
    e1 = e0 + B * n
    e2 = e1 + B * n
    e3 = e2 + B * n
    e4 = e3 + B * n
    return (
        work[:e0].reshape((4, B, width)), work[e0:e1].reshape((B, n)),
        work[e1:e2].reshape((B, n)), work[e2:e3].reshape((B, n)), work[e3:e4].reshape((B, n)),
        work[e4 : e4 + 2 * B].reshape((B, 2)),
    )


@njit
def stage_state(stage, h, S, K, A, b, n, y):
    """Row b's state y of ``stage`` (0–3) into ``y`` (width,); the previous stage's q̈ kept.

    The previous stage's accelerations, which ABA wrote into A after that
    stage's kernel, become the q̈ part of its derivative K[stage − 1] first.
    A call, not inlined into the stage kernels: inlined, its four arrays
    would cost two atomic reference counts each per row.
    """
    width = y.shape[0]
    if stage == 0:
        for i in range(width):
            y[i] = S[b, i]
        return
    for i in range(n):  # K indexed, not viewed: a view costs two atomic reference counts
        K[stage - 1, b, n + i] = A[b, i]
    a = 0.5 * h if stage < 3 else h  # y₂, y₃ = S + (h/2) k; y₄ = S + h k₃
    for i in range(width):
        y[i] = S[b, i] + a * K[stage - 1, b, i]


@njit
def rk4_sum(h, S, work, n, S_next):
    """S(t + h) = S + (h/6) (k₁ + 2 (k₂ + k₃) + k₄) of every row into S_next (B, width).

    ``work`` is :func:`stage_buffer`'s after the four stages; the last
    stage's q̈ (in its A) first becomes part of k₄.
    """
    B, width = S.shape
    K, _, _, _, A, _ = carve(work, B, width, n)
    c = h / 6.0
    for b in range(B):
        k1, k2, k3, k4 = K[0, b], K[1, b], K[2, b], K[3, b]
        for i in range(n):
            k4[n + i] = A[b, i]
        for i in range(width):
            S_next[b, i] = S[b, i] + c * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])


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
def record(samples, count, rows, k, S, X, Xdot, U):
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
