"""Gain schedules for α₂ of Case 2: constant, or shaped by a time base generator.

The time base generator (TBG) of eq. (32) shapes the gain

    α₂(t) = α₀ ζ̇(t) / (1 − ζ(t) + δ),  α₀ = 1 + ε,  0 < δ ≪ 1,

with ζ rising from 0 to 1 on [0, t_b].  Here ζ is the C² quintic
ζ = 10τ³ − 15τ⁴ + 6τ⁵, τ = t / t_b, whose derivative
ζ̇ = 30 τ²(1 − τ)² / t_b is bell-shaped and vanishes at both ends.  On the
sliding surface (Δẋ = −α₂ Δx + S_d, eq. 30) the homogeneous error then
shrinks by ((1 − ζ + δ)/(1 + δ))^α₀, to about δ at t = t_b.

After t_b the expression is identically zero, which would leave the error
free to drift.  The paper's Table 2 lists α = 2.2 for this experiment; we
read it as a constant floor that holds at all times: α₂(t) = α_floor + the
TBG term (``after="sum"``, the default, continuous at t_b).  The
alternative ``after="switch"`` uses the TBG term alone before t_b and the
floor after it (a jump at t_b).
"""

from __future__ import annotations

import numpy as np

from ..numerics.batching import ExactRepr
from ..numerics.kernels.references import (
    CONSTANT_GAIN,
    TIME_BASE,
    reference_sample,
    time_base,
)
from .gain_space import Gain
from .gains import diagonal_gain, positive_scalar

__all__ = ["ConstantGain", "TimeBaseGenerator"]


class ConstantGain(ExactRepr):
    """α₂(t) = α, a constant positive diagonal gain.

    Parameters
    ----------
    alpha : float or array-like, shape (m,)
        Diagonal of α (1/s).
    m : int
        Task dimension.
    """

    #: Its row (α) gives its ``__call__``'s values
    #: (:func:`~cartesian_smc.numerics.batching.compiled_row`).
    compiled_call = True

    def __init__(self, alpha, m: int):
        self.alpha = diagonal_gain("alpha", alpha, m)
        self.row = np.concatenate(([CONSTANT_GAIN, m], self.alpha))

    def __call__(self, t: float) -> np.ndarray:
        return self.alpha

    def sample(self, times) -> np.ndarray:
        """α at each of ``times`` (s, shape (N,)): shape (N, m), read only."""
        return np.broadcast_to(self.alpha, (len(times), len(self.alpha)))

    def __repr__(self) -> str:
        return f"ConstantGain({self.alpha.tolist()})"


class TimeBaseGenerator(ExactRepr):
    """α₂(t) shaped by a time base generator, eq. (32).

    Parameters
    ----------
    t_b : float
        Prescribed convergence time (s), > 0.  Table 2: 0.4 s.
    alpha_floor : float or array-like, shape (m,)
        The constant gain α of Table 2 (1/s), > 0 (2.2 there); see the module
        docstring for how it combines with the TBG term.
    m : int
        Task dimension.
    epsilon : float, optional
        α₀ = 1 + ε (default ε = 0.01).
    delta : float, optional
        δ of eq. (32) (default 1e-3): the error left at t_b is about δ times
        its initial value.
    after : {"sum", "switch"}, optional
        How the floor combines with the TBG term (module docstring).
    """

    #: Its row gives its ``__call__``'s values
    #: (:func:`~cartesian_smc.numerics.batching.compiled_row`).
    compiled_call = True
    #: What the TBG changes in Case 2's gain space: α is its floor, t_b (s) its deadline.
    gain_space = (
        Gain("alpha", 0.5, 50.0, unit="1/s"),
        Gain("t_b", 0.1, 1.0, log=False, unit="s"),
    )

    def __init__(
        self,
        t_b,
        alpha_floor,
        m: int,
        epsilon: float = 0.01,
        delta: float = 1e-3,
        after: str = "sum",
    ):
        self.t_b = positive_scalar("t_b", t_b)
        self.alpha_floor = diagonal_gain("alpha", alpha_floor, m)
        self.alpha0 = 1.0 + positive_scalar("epsilon", epsilon)
        self.delta = positive_scalar("delta", delta)
        if after not in ("sum", "switch"):
            raise ValueError(f"after must be 'sum' or 'switch', got {after!r}")
        self.after = after
        switch = 1.0 if after == "switch" else 0.0
        self.row = np.concatenate(  # the powers' exponents 2 and 3 in it (kernel's docstring)
            ([TIME_BASE, m, self.t_b, self.alpha0, self.delta, switch, 2.0, 3.0],
             self.alpha_floor)
        )

    def zeta(self, t: float):
        """ζ(t) and ζ̇(t) (1/s) of the quintic time base."""
        return time_base(self.row, float(t))

    def __call__(self, t: float) -> np.ndarray:
        return reference_sample(self.row, np.array([t], dtype=float))[0, 0]

    def sample(self, times) -> np.ndarray:
        """α₂ at each of ``times`` (s, shape (N,)), shape (N, m): :meth:`__call__`'s values
        (the same row function, in one compiled call)."""
        return reference_sample(self.row, np.ascontiguousarray(times, dtype=float))[0]

    def __repr__(self) -> str:
        return (
            f"TimeBaseGenerator(t_b={self.t_b}, alpha_floor={self.alpha_floor.tolist()}, "
            f"alpha0={self.alpha0}, delta={self.delta}, after={self.after!r})"
        )

