"""The built-in references compiled: a path's x_d, ẋ_d, ẍ_d and a gain schedule's α₂ at t.

Each formula is written once, in :func:`row_reference` (the circle, the
figure-eight, the set point, the constant gain and the time base generator
of eq. 32), and called by

* :func:`reference_sample`, the classes' ``sample`` and, at one time, their
  ``__call__`` (one kernel: one compilation at a first run)
  (:class:`~cartesian_smc.trajectory.paths.Circle`,
  :class:`~cartesian_smc.trajectory.paths.FigureEight`,
  :class:`~cartesian_smc.trajectory.paths.SetPoint`,
  :class:`~cartesian_smc.control.tbg.TimeBaseGenerator`; a
  :class:`~cartesian_smc.control.tbg.ConstantGain` returns its own α), and
* Case 2's one-call torque (:mod:`cartesian_smc.control.torque_kernels`),

so a reference has the same bits wherever it is evaluated.  A reference
is a float array ``p`` (a row): p[0] its kind, p[1] its dimension m, then

============== ==========================================================
CIRCLE         φ₀, ω (rad/s), r (m), c (m), e₁, e₂ (m entries each)
FIGURE_EIGHT   ω (rad/s), a (m), c (m), e₁, e₂ (m entries each)
SET_POINT      x (m entries, m)
CONSTANT_GAIN  α (m entries, 1/s)
TIME_BASE      t_b (s), α₀, δ, switch (1: ``after="switch"``, 0: "sum"),
               2, 3 (the powers' exponents), α_floor (m entries, 1/s)
============== ==========================================================

The operations are those of the classes' former NumPy expressions, in their
order (a 2-D path's e₁, e₂ are the unit axes: the same values).  The time
base's powers are the C library's ``pow``, as Python's ``float ** int``:
the exponents are read from the row because LLVM replaces pow(τ, 2.0) by
τ·τ, which differs from ``pow`` in the last bit (the sliding mode
amplifies that to 1e-11 N·m in u over the paper's TBG experiment).
"""

from __future__ import annotations

import math

import numpy as np

from .cache import njit

__all__ = [
    "CIRCLE", "FIGURE_EIGHT", "SET_POINT", "CONSTANT_GAIN", "TIME_BASE", "rows_of",
    "row_reference", "reference_sample", "time_base",
]

#: Kind of a reference row (p[0]): the circle x_d = c + r (cos φ e₁ + sin φ e₂).
CIRCLE = 0.0
#: Kind: the lemniscate of Gerono x_d = c + a (sin φ e₁ + ½ sin 2φ e₂).
FIGURE_EIGHT = 1.0
#: Kind: a constant x_d, zero derivatives.
SET_POINT = 2.0
#: Kind: a constant gain α₂ = α.
CONSTANT_GAIN = 3.0
#: Kind: the time base generator's α₂ of eq. (32).
TIME_BASE = 4.0


@njit(inline="always")
def rows_of(p):
    """How many (m,) parts a reference gives: 3 for a path (x_d, ẋ_d, ẍ_d), 1 for α₂."""
    return 3 if p[0] < CONSTANT_GAIN else 1


@njit(inline="always")
def _quintic(p, tau):
    """ζ and ζ̇ (1/s) of the quintic time base at τ = t / t_b (the C library's powers)."""
    two, three = p[6], p[7]
    zeta = math.pow(tau, three) * (10.0 - 15.0 * tau + 6.0 * math.pow(tau, two))
    return zeta, 30.0 * math.pow(tau, two) * math.pow(1.0 - tau, two) / p[2]


@njit(inline="always")
def row_reference(p, t, out, o):
    """Reference ``p`` at time t (s) into out[o : o + rows_of(p) m], flat (module docstring).

    A path gives x_d (m), ẋ_d (m/s), ẍ_d (m/s²) one after the other, a
    schedule α₂ (1/s).  Indices into flat arrays: no view is made.
    """
    kind, m = p[0], int(p[1])
    v, a = o + m, o + 2 * m
    if kind == CIRCLE:
        w, r = p[3], p[4]
        phi = p[2] + w * t  # φ = φ₀ + ω t
        c, s = math.cos(phi), math.sin(phi)
        for i in range(m):
            e1, e2 = p[5 + m + i], p[5 + 2 * m + i]
            out[o + i] = p[5 + i] + r * (c * e1 + s * e2)  # x_d = c + r (cos φ e₁ + sin φ e₂)
            out[v + i] = r * w * (c * e2 - s * e1)
            out[a + i] = -r * w * w * (c * e1 + s * e2)
    elif kind == FIGURE_EIGHT:
        w, size = p[2], p[3]
        phi = w * t  # φ = ω t
        s1, c1, s2, c2 = math.sin(phi), math.cos(phi), math.sin(2 * phi), math.cos(2 * phi)
        for i in range(m):
            e1, e2 = p[4 + m + i], p[4 + 2 * m + i]
            # x_d = c + a (sin φ e₁ + ½ sin 2φ e₂)
            out[o + i] = p[4 + i] + size * (s1 * e1 + 0.5 * s2 * e2)
            out[v + i] = size * w * (c1 * e1 + c2 * e2)
            out[a + i] = -size * w * w * (s1 * e1 + 2.0 * s2 * e2)
    elif kind == SET_POINT:
        for i in range(m):
            out[o + i], out[v + i], out[a + i] = p[2 + i], 0.0, 0.0
    elif kind == CONSTANT_GAIN:
        for i in range(m):
            out[o + i] = p[2 + i]
    else:  # TIME_BASE
        t_b = p[2]
        zeta, zeta_dot = _quintic(p, min(max(t / t_b, 0.0), 1.0))
        shaped = p[3] * zeta_dot / (1.0 - zeta + p[4])  # (32): α₀ ζ̇ / (1 − ζ + δ)
        for i in range(m):
            if p[5] != 0.0:  # the TBG term before t_b, the floor after it
                out[o + i] = p[8 + i] if t >= t_b else shaped
            else:  # the floor plus the TBG term
                out[o + i] = p[8 + i] + shaped


@njit
def reference_sample(p, times):
    """Reference ``p`` at each of ``times`` (s, shape (N,)): shape (3, N, m) or (1, N, m).

    A path's parts are x_d (m), ẋ_d (m/s) and ẍ_d (m/s²), a schedule's α₂ (1/s).
    """
    rows, m, N = rows_of(p), int(p[1]), times.shape[0]
    out = np.empty((rows, N, m))
    row = np.empty(rows * m)
    for k in range(N):
        row_reference(p, times[k], row, 0)
        for j in range(rows):
            for i in range(m):
                out[j, k, i] = row[j * m + i]
    return out


@njit
def time_base(p, t):
    """ζ(t) and ζ̇(t) (1/s) of a TIME_BASE row's quintic, τ = t / t_b clamped to [0, 1]."""
    return _quintic(p, min(max(t / p[2], 0.0), 1.0))
