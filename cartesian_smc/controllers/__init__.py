"""The paper's controllers.

Every controller is a small immutable object with the same two methods, in
the argument order used throughout the package:

``initial_state(q, v, x, xdot) -> z0``
    The controller's internal state at t = 0 (shape (n_state,)).
``torque(t, q, v, x, xdot, z) -> (u, zdot)``
    The joint torque u (N·m, shape (n,)) and the derivative of the internal
    state, for the measured joint position q (rad), velocity v (rad/s),
    task position x (m) and velocity ẋ (m/s) at time t (s).

The simulator integrates z with the plant, so every RK4 stage sees a
consistent state, and a controller never mutates itself.  Time starts at
t₀ = 0.
"""

from .adaptive import AdaptiveCartesian
from .sliding import ExactSign, SlidingModeCartesian, SmoothSign
from .tbg import ConstantGain, TimeBaseGenerator

__all__ = [
    "AdaptiveCartesian",
    "ConstantGain",
    "ExactSign",
    "SlidingModeCartesian",
    "SmoothSign",
    "TimeBaseGenerator",
]
