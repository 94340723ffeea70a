"""Exceptions raised by cartesian_smc.

Every error names the offending value, so that a user can act on the
message alone.  All derive from :class:`CartesianSMCError`, and each also
derives from the built-in exception a caller would naturally catch
(``ValueError`` for bad input, ``ArithmeticError`` for a singular Jacobian,
``RuntimeError`` for a failed simulation).
"""

from __future__ import annotations

import numpy as np

#: Most entries of a vector an error message shows.
SHOWN_ENTRIES = 16


def format_vector(a) -> str:
    """A short, readable rendering of a vector for error messages (at most 16 entries)."""
    flat = np.ravel(a)
    shown = ", ".join(f"{float(v):.6g}" for v in flat[:SHOWN_ENTRIES])
    more = f", ... ({flat.size} entries)" if flat.size > SHOWN_ENTRIES else ""
    return f"[{shown}{more}]"


def format_value(value, most: int = 80) -> str:
    """``repr(value)`` for an error message, never the whole of a huge one.

    A list, tuple, dict or array of more than 8 entries is named by its type and
    size; any other repr longer than ``most`` characters is cut, its length said.
    """
    size = getattr(value, "size", None) if isinstance(value, np.ndarray) else (
        len(value) if isinstance(value, (list, tuple, dict)) else None)
    if size is not None and size > 8:
        return f"a {type(value).__name__} of {size} entries"
    text = repr(value)
    return text if len(text) <= most else f"{text[: most - 20]}... ({len(text)} characters)"


__all__ = [
    "CartesianSMCError",
    "ModelError",
    "RobotMismatchError",
    "SingularJacobianError",
    "OrientationSingularityError",
    "ViewerConnectionError",
    "WorkspaceError",
    "SimulationError",
    "SettingError",
    "RunInterrupted",
    "FolderInUseError",
    "SweepFolderError",
    "SweepStoppedError",
]


class CartesianSMCError(Exception):
    """Base class of every error raised by this package."""


class ModelError(CartesianSMCError, ValueError):
    """A robot model cannot be built or used as asked (file, frame, dimensions)."""


class SingularJacobianError(CartesianSMCError, ArithmeticError):
    """The task Jacobian is singular or too ill-conditioned to be inverted.

    Attributes
    ----------
    q : ndarray, shape (n,)
        Joint configuration (rad) at which the Jacobian was evaluated.
    sigma_min : float
        Smallest singular value of the Jacobian (m/rad).
    rcond : float
        LAPACK estimate of the reciprocal 1-norm condition number.
    threshold : float
        The ``rcond`` below which the Jacobian is refused.
    """

    def __init__(self, q, sigma_min: float, rcond: float, threshold: float, label: str = "J"):
        self.q = np.array(q, dtype=float)
        self.sigma_min = float(sigma_min)
        self.rcond = float(rcond)
        self.threshold = float(threshold)
        super().__init__(
            f"{label}(q) is singular or ill-conditioned at q = {format_vector(self.q)}"
            f" rad: smallest singular value {self.sigma_min:.3e}, reciprocal condition number "
            f"{self.rcond:.3e} < threshold {self.threshold:.1e}. Keep the trajectory and the "
            "initial configuration away from singular configurations."
        )


class OrientationSingularityError(SingularJacobianError):
    """A pose task's rotation vector is too close to its singularity (angle π).

    Attributes
    ----------
    angle : float
        Rotation angle (rad) of R_refᵀ R at the refused configuration.
    limit : float
        The largest angle accepted (rad).
    """

    def __init__(self, angle: float, limit: float):
        self.angle, self.limit = float(angle), float(limit)
        self.q = np.zeros(0)
        self.sigma_min, self.rcond, self.threshold = 0.0, 0.0, 0.0
        CartesianSMCError.__init__(
            self,
            f"the task frame's orientation is {np.degrees(self.angle):.1f}° from the task's "
            f"reference orientation R_ref, beyond {np.degrees(self.limit):.0f}°: the rotation "
            "vector log3(R_refᵀ R) is singular at 180°. Choose R_ref near the orientations of "
            "the motion (a pose scenario takes the desired orientation at t = 0)",
        )


class WorkspaceError(CartesianSMCError, ValueError):
    """A desired trajectory leaves the reachable, singularity-free workspace."""


class SettingError(CartesianSMCError, ValueError):
    """A scenario setting the schema refuses (:mod:`cartesian_smc.study.schema`).

    Attributes
    ----------
    path : tuple
        The setting's keys from the scenario's top (``("trajectory", "radius")``),
        list indices as ints; empty for the whole scenario.
    """

    def __init__(self, message: str, path=()):
        self.path = tuple(path)
        super().__init__(message)


class SimulationError(CartesianSMCError, RuntimeError):
    """A simulation stopped before its end.

    Attributes
    ----------
    t : float
        Time (s) at which the run stopped.
    state : ndarray
        The offending state ``s = (q, v, z)``.
    result : Result
        Everything recorded up to the last good step (a partial result).
    """

    def __init__(self, message: str, t: float, state, result):
        self.t = float(t)
        self.state = np.array(state, dtype=float)
        self.result = result
        super().__init__(message)


class RobotMismatchError(CartesianSMCError, ValueError):
    """A result is shown or compared on a robot other than the one that produced it."""


class ViewerConnectionError(CartesianSMCError, ConnectionError):
    """No meshcat server answered at the given ZMQ URL, or the one started has exited."""


class FolderInUseError(CartesianSMCError, ValueError):
    """An output folder is being written by another process (its lock file is held)."""


class SweepFolderError(CartesianSMCError, ValueError):
    """A sweep's output folder cannot be used: locked, another sweep's, or hand-edited."""


class SweepStoppedError(CartesianSMCError, RuntimeError):
    """A sweep stopped before its end (a worker or the scheduler failed).

    The rows finished before the failure are kept in the folder's ``rows.csv``;
    rerunning the same sweep resumes from them.
    """


class NotASchedulerError(CartesianSMCError, ValueError):
    """The address given as a Dask scheduler's is a server of another kind (HTTP, SSH, ...)."""


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) during a simulation: still a ``KeyboardInterrupt``, with the run so far.

    Attributes
    ----------
    t : float
        Time (s) reached when the run was interrupted.
    result : Result
        Everything recorded up to then (status ``"stopped"``).
    """

    def __init__(self, t: float, result):
        self.t = float(t)
        self.result = result
        super().__init__(f"interrupted at t = {self.t:.6g} s")
