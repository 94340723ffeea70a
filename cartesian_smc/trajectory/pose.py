"""Pose trajectories: a position path and an orientation law in a pose task's coordinates.

x_d = (p_d, φ_d) for a pose task (m = 6), x_d = (p_d, θ_d) for a planar pose
task (m = 3), with their first two derivatives; the angles are read about
the task's reference orientation R_ref (:mod:`cartesian_smc.model.tasks`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..model.tasks import check_rotation, hlog3
from ..numerics.batching import key

__all__ = ["PoseTrajectory", "PlanarPoseTrajectory"]


class PoseTrajectory:
    """A 6-D pose trajectory in the coordinates of a pose task: x_d = (p_d, φ_d).

    φ_d = log₃(R_refᵀ R_d) is the desired orientation's rotation vector about
    the task's reference R_ref (:class:`~cartesian_smc.model.tasks.PoseTask`); with
    R_e = R_refᵀ R_d and ω the desired angular velocity in the frame's axes,
    φ̇_d = Jlog₃(R_e) ω and φ̈_d = Hlog₃(R_e, ω) ω + Jlog₃(R_e) ω̇.

    Parameters
    ----------
    position : callable
        A 3-D position trajectory (:class:`~cartesian_smc.trajectory.paths.Circle`,
        :class:`~cartesian_smc.trajectory.paths.Line`, ...).
    orientation : callable
        An orientation law (:mod:`~cartesian_smc.trajectory.orientation`: constant,
        slerp, axis rotation).
    reference : array-like, shape (3, 3), optional
        R_ref; default the desired orientation at t = 0, so that the motion
        stays clear of the rotation vector's singularity.
    """

    m = 6

    def __init__(self, position, orientation, reference=None):
        self.position, self.orientation = position, orientation
        if getattr(position, "m", 3) != 3:
            raise ValueError("a pose trajectory needs a 3-D position trajectory (a 3-D center)")
        self.reference = check_rotation(
            orientation(0.0)[0] if reference is None else reference, "R_ref"
        )
        self._reference_t = self.reference.T.copy()

    def __call__(self, t: float):
        p, dp, ddp = self.position(t)
        R, w, w_dot = self.orientation(t)
        R_e = self._reference_t @ R
        phi = pin.log3(R_e)
        if not (w.any() or w_dot.any()):  # at rest (a constant orientation): φ̇_d = φ̈_d = 0
            zero = np.zeros(3)
            return np.concatenate((p, phi)), np.concatenate((dp, zero)), np.concatenate((ddp, zero))
        J = pin.Jlog3(R_e)
        return (
            np.concatenate((p, phi)),
            np.concatenate((dp, J @ w)),
            np.concatenate((ddp, hlog3(R_e, phi, w) @ w + J @ w_dot)),
        )

    def batch_key(self):
        """Equal keys, equal values (:func:`cartesian_smc.numerics.batching.key`)."""
        return ("PoseTrajectory", key(self.position), key(self.orientation),
                self.reference.tobytes())


class PlanarPoseTrajectory:
    """A planar pose trajectory in a planar pose task's coordinates: x_d = (p_d, θ_d), m = 3.

    θ_d = bᵀ log₃(R_refᵀ R_d) with b = R_refᵀ n, the angle of the desired
    orientation about the plane's normal n
    (:class:`~cartesian_smc.model.tasks.PlanarPoseTask`); the law turns about n only,
    so with ω the desired angular velocity in the frame's axes, θ̇_d = bᵀ ω
    and θ̈_d = bᵀ ω̇.

    Parameters
    ----------
    position : callable
        A position trajectory in the plane (m = 2:
        :class:`~cartesian_smc.trajectory.paths.Circle`, ...).
    orientation : callable
        An orientation law that turns about the normal
        (:mod:`~cartesian_smc.trajectory.orientation`: constant, slerp, or an
        axis rotation about b).
    normal : array-like, shape (3,)
        The plane's normal n in the world (the task's ``normal``).
    reference : array-like, shape (3, 3), optional
        R_ref; default the desired orientation at t = 0.

    Raises
    ------
    ValueError
        The position is not 2-D, or the law turns about another axis (checked
        at 41 times over its first 20 s).
    """

    m = 3

    def __init__(self, position, orientation, normal, reference=None):
        self.position, self.orientation = position, orientation
        if getattr(position, "m", 2) != 2:
            raise ValueError("a planar pose trajectory needs a position trajectory in the plane")
        self.reference = check_rotation(
            orientation(0.0)[0] if reference is None else reference, "R_ref"
        )
        self._reference_t = self.reference.T.copy()
        self.normal = np.array(normal, dtype=float)
        self._b = self._reference_t @ self.normal
        for t in np.linspace(0.0, 20.0, 41):
            R, w, w_dot = orientation(t)
            phi = pin.log3(self._reference_t @ R)
            if max(np.abs(v - (self._b @ v) * self._b).max() for v in (phi, w, w_dot)) > 1e-9:
                raise ValueError(
                    "a planar pose's orientation law must turn about the plane's normal "
                    f"{self.normal.tolist()} only; at t = {t:.3g} s it turns about another axis"
                )

    def __call__(self, t: float):
        p, dp, ddp = self.position(t)
        R, w, w_dot = self.orientation(t)
        theta = self._b @ pin.log3(self._reference_t @ R)
        return np.append(p, theta), np.append(dp, self._b @ w), np.append(ddp, self._b @ w_dot)

    def batch_key(self):
        """Equal keys, equal values (:func:`cartesian_smc.numerics.batching.key`)."""
        return ("PlanarPoseTrajectory", key(self.position), key(self.orientation),
                self.normal.tobytes(), self.reference.tobytes())
