"""log₃, Jlog₃ and the rate of Jlog₃ of a batch of rotations, compiled.

With θ the rotation angle of R, from the antisymmetric part
s = vee(R − Rᵀ)/2 (‖s‖ = sin θ) and the trace (tr R − 1)/2 = cos θ::

    θ = atan2(‖s‖, cos θ),     log₃(R) = φ = (θ / sin θ) s                      (L1)
    Jlog₃(φ) = d(θ) I + β(θ) φ φᵀ + ½ [φ]×,                                       (L2)
    d(θ) = (θ/2) cot(θ/2),     β(θ) = (1 − d(θ)) / θ²

so that φ̇ = Jlog₃(φ) ω_b for Ṙ = R [ω_b]× (Pinocchio's ``Jlog3``), and its
rate along that motion (Pinocchio's ``Hlog3``), with φ·φ̇ = θ θ̇::

    d/dt Jlog₃ = (φ·φ̇) (c₁ I + c₂ φ φᵀ) + β (φ̇ φᵀ + φ φ̇ᵀ) + ½ [φ̇]×,             (L3)
    c₁ = d′(θ)/θ = cot(θ/2)/(2θ) − 1/(4 sin²(θ/2)),   c₂ = β′(θ)/θ = −(c₁ + 2β)/θ².

Below :data:`SERIES_BELOW` rad the even series θ/sin θ = 1 + θ²/6 + 7θ⁴/360,
d = 1 − θ²/12 − θ⁴/720, β = 1/12 + θ²/720 + θ⁴/30240,
c₁ = −1/6 − θ²/180 − θ⁴/5040, c₂ = 1/360 + θ²/7560 + θ⁴/201600 are used
(first neglected terms below 1e-16 there).  atan2 keeps θ exact to rounding at small
angles, where arccos of the trace loses half the digits.  Angles near π
(where φ's direction is read from the symmetric part) are not handled: the
pose tasks refuse them beyond 170°.
"""

from __future__ import annotations

import math

import numpy as np

from .cache import njit

__all__ = ["log3_jlog3", "jlog3_rate", "row_log3_jlog3", "row_jlog3_rate", "SERIES_BELOW"]

#: Rotation angle (rad) below which (L1) and (L2) use their series.
SERIES_BELOW = 1e-3


@njit
def row_log3_jlog3(R, phi, jlog):
    """log₃(R) into ``phi`` (3,) and Jlog₃ into ``jlog`` (3, 3), eqs. (L1), (L2); returns θ."""
    s0 = 0.5 * (R[2, 1] - R[1, 2])
    s1 = 0.5 * (R[0, 2] - R[2, 0])
    s2 = 0.5 * (R[1, 0] - R[0, 1])
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    t = math.atan2(math.sqrt(s0 * s0 + s1 * s1 + s2 * s2), c)  # (L1)
    t2 = t * t
    if t < SERIES_BELOW:
        k = 1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0
        d = 1.0 - t2 / 12.0 - t2 * t2 / 720.0
        beta = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    else:
        k = t / math.sin(t)
        d = 0.5 * t / math.tan(0.5 * t)
        beta = (1.0 - d) / t2
    p0, p1, p2 = k * s0, k * s1, k * s2
    phi[0], phi[1], phi[2] = p0, p1, p2
    # (L2)
    jlog[0, 0] = d + beta * p0 * p0
    jlog[1, 1] = d + beta * p1 * p1
    jlog[2, 2] = d + beta * p2 * p2
    jlog[0, 1] = beta * p0 * p1 - 0.5 * p2
    jlog[1, 0] = beta * p0 * p1 + 0.5 * p2
    jlog[0, 2] = beta * p0 * p2 + 0.5 * p1
    jlog[2, 0] = beta * p0 * p2 - 0.5 * p1
    jlog[1, 2] = beta * p1 * p2 - 0.5 * p0
    jlog[2, 1] = beta * p1 * p2 + 0.5 * p0
    return t


@njit
def log3_jlog3(R):
    """(φ, Jlog₃, θ) of every rotation: shapes (B, 3), (B, 3, 3), (B,) (module docstring).

    Parameters
    ----------
    R : ndarray, shape (B, 3, 3)
        Rotation matrices.
    """
    B = R.shape[0]
    phi = np.empty((B, 3))
    jlog = np.empty((B, 3, 3))
    theta = np.empty(B)
    for b in range(B):
        theta[b] = row_log3_jlog3(R[b], phi[b], jlog[b])
    return phi, jlog, theta


@njit
def row_jlog3_rate(phi, jlog, theta, w, H, rate):
    """d/dt Jlog₃ along Ṙ = R [w]× into ``H`` (3, 3), eq. (L3); ``rate`` (3,) scratch."""
    t = theta
    t2 = t * t
    if t < SERIES_BELOW:
        beta = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
        c1 = -1.0 / 6.0 - t2 / 180.0 - t2 * t2 / 5040.0
        c2 = 1.0 / 360.0 + t2 / 7560.0 + t2 * t2 / 201600.0
    else:
        half = 0.5 * t
        d = half / math.tan(half)
        beta = (1.0 - d) / t2
        c1 = 0.5 / (t * math.tan(half)) - 0.25 / (math.sin(half) ** 2)
        c2 = -(c1 + 2.0 * beta) / t2
    for i in range(3):  # φ̇ = Jlog₃ ω_b
        rate[i] = jlog[i, 0] * w[0] + jlog[i, 1] * w[1] + jlog[i, 2] * w[2]
    p = phi
    dot = p[0] * rate[0] + p[1] * rate[1] + p[2] * rate[2]
    for i in range(3):
        for k in range(3):
            H[i, k] = dot * c2 * p[i] * p[k] + beta * (rate[i] * p[k] + p[i] * rate[k])
        H[i, i] += dot * c1
    H[0, 1] -= 0.5 * rate[2]
    H[1, 0] += 0.5 * rate[2]
    H[0, 2] += 0.5 * rate[1]
    H[2, 0] -= 0.5 * rate[1]
    H[1, 2] -= 0.5 * rate[0]
    H[2, 1] += 0.5 * rate[0]


@njit
def jlog3_rate(phi, jlog, theta, W):
    """d/dt Jlog₃ of every row along Ṙ = R [ω_b]×, eq. (L3): shape (B, 3, 3).

    Parameters
    ----------
    phi, jlog, theta : ndarray, shapes (B, 3), (B, 3, 3), (B,)
        :func:`log3_jlog3` of the rotations.
    W : ndarray, shape (B, 3)
        ω_b, each rotation's angular velocity in its own axes (rad/s).
    """
    B = phi.shape[0]
    H = np.empty((B, 3, 3))
    rate = np.empty(3)
    for b in range(B):
        row_jlog3_rate(phi[b], jlog[b], theta[b], W[b], H[b], rate)
    return H
