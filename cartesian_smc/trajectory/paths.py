"""Position paths x_d(t), ẋ_d(t), ẍ_d(t): circle, line, figure-eight, set point, your own.

Every trajectory is a callable ``traj(t) -> (x_d, xdot_d, xddot_d)``, each of
shape (m,) in m, m/s and m/s².  Assumption 1 of the paper asks for bounded,
uniformly continuous x_d with two bounded derivatives; the classes here
satisfy it by construction (:func:`~cartesian_smc.trajectory.workspace.check_workspace`
refuses, before any simulation, one the arm cannot follow).  Orientation laws
are in :mod:`~cartesian_smc.trajectory.orientation`, their composition with a
path into a pose in :mod:`~cartesian_smc.trajectory.pose`.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import format_value, format_vector
from ..numerics.batching import ExactRepr
from ..numerics.kernels.references import (
    CIRCLE,
    FIGURE_EIGHT,
    SET_POINT,
    reference_sample,
)
from .profiles import minimum_jerk

__all__ = [
    "Circle",
    "Line",
    "FigureEight",
    "SetPoint",
    "CustomTrajectory",
    "plane_basis",
    "PAPER_CIRCLE",
]


def _real(label: str, value) -> float:
    """``value`` as a finite float, or a ValueError naming ``label`` (path and setting)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not math.isfinite(number):
        raise ValueError(f"{label} must be a finite number, got {format_value(value)}")
    return number


def plane_basis(normal) -> tuple:
    """Unit vectors (e₁, e₂) spanning the plane normal to ``normal``, with e₁ × e₂ = n̂.

    e₁ is the projection on the plane of the world axis least aligned with n̂
    (for n̂ = z: e₁ = x, e₂ = y).
    """
    n = np.array(normal, dtype=float)
    if n.shape != (3,) or not np.all(np.isfinite(n)) or np.linalg.norm(n) == 0:
        raise ValueError(f"a plane normal must be a non-zero finite 3-vector, got {normal!r}")
    n = n / np.linalg.norm(n)
    axis = np.eye(3)[int(np.argmin(np.abs(n)))]
    e1 = axis - (axis @ n) * n
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


class _CompiledPath(ExactRepr):
    """A built-in path evaluated from its row ``self.row`` by the compiled row function
    :func:`~cartesian_smc.numerics.kernels.references.row_reference` (that module's layout),
    the one Case 2's compiled torque evaluates."""

    #: The row gives its ``__call__``'s values
    #: (:func:`~cartesian_smc.numerics.batching.compiled_row`).
    compiled_call = True

    def __call__(self, t: float):
        x_d, xdot_d, xddot_d = reference_sample(self.row, np.array([t], dtype=float))[:, 0]
        return x_d, xdot_d, xddot_d

    def sample(self, times):
        """(x_d, ẋ_d, ẍ_d) at each of ``times`` (s, shape (N,)), each of shape (N, m):
        :meth:`__call__`'s values (the same row function, in one compiled call)."""
        x_d, xdot_d, xddot_d = reference_sample(self.row, np.ascontiguousarray(times, dtype=float))
        return x_d, xdot_d, xddot_d


def _plane_axes(m: int, normal):
    """(e₁, e₂) of a path's plane: the unit axes for m = 2, :func:`plane_basis` for m = 3."""
    return plane_basis(normal) if m == 3 else (np.eye(2)[0], np.eye(2)[1])


class Circle(_CompiledPath):
    """Circle x_d = c + r (cos φ e₁ + sin φ e₂), φ = φ₀ + 2π t / T.

    Parameters
    ----------
    center : array-like, shape (2,) or (3,)
        Centre c (m); the paper's is (0.55, 0), in the plane of its arm.  A
        3-D centre draws the circle in the plane normal to ``normal``.
    radius : float
        Radius r (m); the paper's is 0.1.
    period : float
        Time T of one revolution (s).  The paper does not state it; the
        default 3 s draws the circle once in the paper's 3 s experiment.
    phase : float
        Start angle φ₀ (rad); 0 starts at c + r e₁.
    normal : array-like, shape (3,), optional
        Normal of the circle's plane, for a 3-D centre (default z); the
        circle turns counter-clockwise about it (:func:`plane_basis` gives e₁, e₂).
    """

    def __init__(
        self,
        center=(0.55, 0.0),
        radius: float = 0.1,
        period: float = 3.0,
        phase: float = 0.0,
        normal=(0.0, 0.0, 1.0),
    ):
        self.center = np.array(center, dtype=float)
        if self.center.shape not in ((2,), (3,)) or not np.all(np.isfinite(self.center)):
            raise ValueError(f"circle center must be 2 or 3 finite numbers (m), got {center!r}")
        radius, period, phase = (
            _real(f"circle {label}", value)
            for label, value in (("radius", radius), ("period", period), ("phase", phase))
        )
        if not radius > 0:
            raise ValueError(f"circle radius must be > 0 m, got {radius!r}")
        if not period > 0:
            raise ValueError(f"circle period must be > 0 s, got {period!r}")
        self.radius, self.period, self.phase = radius, period, phase
        self.m = len(self.center)
        self.normal = np.array(normal, dtype=float)
        omega = 2.0 * math.pi / self.period
        self.row = np.concatenate(
            ([CIRCLE, self.m, phase, omega, radius], self.center, *_plane_axes(self.m, normal))
        )

    def __repr__(self) -> str:
        normal = f", normal={self.normal.tolist()}" if self.m == 3 else ""
        return (
            f"Circle(center={self.center.tolist()}, radius={self.radius}, "
            f"period={self.period}, phase={self.phase}{normal})"
        )


class Line(ExactRepr):
    """Point to point: x_d = a + s(t / T) (b − a), s the minimum-jerk quintic; then held at b.

    Parameters
    ----------
    start, end : array-like, shape (m,)
        End points a, b (m).
    duration : float
        T (s), > 0: the motion takes T and rests at b afterwards (C² throughout).
    """

    def __init__(self, start, end, duration: float):
        self.start, self.end = np.array(start, dtype=float), np.array(end, dtype=float)
        if self.start.shape != self.end.shape or self.start.ndim != 1 or not (
            np.all(np.isfinite(self.start)) and np.all(np.isfinite(self.end))
        ):
            raise ValueError(f"line end points must be finite and alike, got {start!r}, {end!r}")
        self.duration = _real("line duration", duration)
        if not self.duration > 0:
            raise ValueError(f"line duration must be > 0 s, got {duration!r}")
        self.m = len(self.start)

    def __call__(self, t: float):
        s, ds, dds = minimum_jerk(t / self.duration)
        d = self.end - self.start
        return self.start + s * d, (ds / self.duration) * d, (dds / self.duration**2) * d

    def __repr__(self) -> str:
        return f"Line(start={self.start.tolist()}, end={self.end.tolist()}, T={self.duration})"


class FigureEight(_CompiledPath):
    """Lemniscate of Gerono: x_d = c + a (sin φ e₁ + ½ sin 2φ e₂), φ = 2π t / T.

    Parameters
    ----------
    center : array-like, shape (2,) or (3,)
        Centre c (m), the crossing point; the motion starts there.
    size : float
        Half-width a (m) along e₁ (the height along e₂ is a / 2 on each side).
    period : float
        Time T of one figure (s).
    normal : array-like, shape (3,), optional
        Normal of the plane, for a 3-D centre (default z).
    """

    def __init__(self, center, size: float, period: float, normal=(0.0, 0.0, 1.0)):
        self.center = np.array(center, dtype=float)
        if self.center.shape not in ((2,), (3,)) or not np.all(np.isfinite(self.center)):
            raise ValueError(f"figure-eight center must be 2 or 3 numbers (m), got {center!r}")
        self.size = _real("figure-eight size", size)
        self.period = _real("figure-eight period", period)
        if not (self.size > 0 and self.period > 0):
            raise ValueError(f"figure-eight size and period must be > 0, got {size!r}, {period!r}")
        self.m = len(self.center)
        self.normal = np.array(normal, dtype=float)
        omega = 2.0 * math.pi / self.period
        self.row = np.concatenate(
            ([FIGURE_EIGHT, self.m, omega, self.size], self.center, *_plane_axes(self.m, normal))
        )

    def __repr__(self) -> str:
        normal = f", normal={self.normal.tolist()}" if self.m == 3 else ""
        return (
            f"FigureEight(center={self.center.tolist()}, size={self.size}, "
            f"T={self.period}{normal})"
        )


#: The paper's circle (radius 0.1 m about (0.55, 0) m), one revolution in 3 s.
PAPER_CIRCLE = Circle()


class SetPoint(_CompiledPath):
    """A constant target x_d (regulation), with zero derivatives.

    Parameters
    ----------
    x : array-like, shape (m,)
        Target position (m).
    """

    def __init__(self, x):
        self.x = np.array(x, dtype=float)
        if self.x.ndim != 1 or not np.all(np.isfinite(self.x)):
            raise ValueError(f"set-point must be a finite vector (m), got {x!r}")
        self.m = self.x.shape[0]
        self.row = np.concatenate(([SET_POINT, self.m], self.x))

    def __repr__(self) -> str:
        return f"SetPoint({self.x.tolist()})"


class CustomTrajectory:
    """A user-supplied trajectory from three functions of time.

    Parameters
    ----------
    position, velocity, acceleration : callable
        ``f(t) -> array of shape (m,)``: x_d (m), ẋ_d (m/s), ẍ_d (m/s²).  They
        must be consistent (each the derivative of the previous);
        :meth:`check_derivatives` verifies it by central differences.
    m : int
        Task dimension.
    """

    def __init__(self, position, velocity, acceleration, m: int):
        self.position, self.velocity, self.acceleration, self.m = (
            position,
            velocity,
            acceleration,
            int(m),
        )

    def __call__(self, t: float):
        return (
            np.asarray(self.position(t), dtype=float),
            np.asarray(self.velocity(t), dtype=float),
            np.asarray(self.acceleration(t), dtype=float),
        )

    def check_derivatives(self, times, h: float = 1e-6, rtol: float = 1e-4):
        """Raise ``ValueError`` if velocity/acceleration are not the derivatives.

        Parameters
        ----------
        times : array-like
            Times (s) at which to compare with central differences.
        """
        for t in np.asarray(times, dtype=float):
            for name, f, df in (
                ("velocity", self.position, self.velocity),
                ("acceleration", self.velocity, self.acceleration),
            ):
                fd = (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2 * h)
                given = np.asarray(df(t), dtype=float)
                if not np.allclose(given, fd, rtol=rtol, atol=rtol * (1 + np.abs(fd).max())):
                    raise ValueError(
                        f"the {name} of the custom trajectory at t = {t:g} s is "
                        f"{format_vector(given)}, but the derivative is {format_vector(fd)}"
                    )
