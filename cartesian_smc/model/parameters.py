"""Dynamic and kinematic parameters of a model, and the errors of an estimated robot.

Θ is Pinocchio's vector of dynamic parameters, 10 per moving body:
[m, m·c_x, m·c_y, m·c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz], inertia about
the body's joint frame (kg, kg·m, kg·m²).  :class:`ParameterError` says how an
estimated robot departs from the true one; the functions here return a new
Pinocchio model with other parameters (:func:`model_with_parameters`), a
payload (:func:`model_with_payload`) or the relative errors applied
(:func:`model_with_parameter_error`), for
:class:`~cartesian_smc.model.robot.Robot`'s ``with_*`` methods, which check
their input first.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = [
    "ParameterError",
    "check_parameter_error",
    "check_seed",
    "dynamic_parameters",
    "model_with_parameters",
    "model_with_payload",
    "model_with_parameter_error",
]


@dataclass(frozen=True)
class ParameterError:
    """How an estimated robot departs from the true one.

    Attributes
    ----------
    dynamic : float
        Relative error e of the dynamic parameters: Θ̂ = (1 + e) Θ (uniform), or
        the half-width of the uniform distribution of per-parameter errors.
    kinematic : float
        Relative error of the link lengths (joint placements and task offset).
    random : bool
        False: every parameter off by exactly ``e``; True: each off by its own
        error drawn uniformly from [−|e|, |e|].
    seed : int or None
        Seed of the random draw (``random=True`` only).
    """

    dynamic: float = 0.0
    kinematic: float = 0.0
    random: bool = False
    seed: int | None = None


def check_parameter_error(label: str, e: float, random: bool = False) -> None:
    """Refuse a relative parameter error that would make a parameter ≤ 0.

    Raises
    ------
    ValueError
        ``e`` not finite, ``e ≤ −1``, or ``|e| ≥ 1`` with ``random`` (the
        per-parameter draws span [−|e|, |e|]).
    """
    if not math.isfinite(e) or e <= -1.0 or (random and abs(e) >= 1.0):
        raise ValueError(
            f"{label} parameter error must be a finite relative error > -1 "
            f"(and |e| < 1 when random=True, so every factor stays positive), got {e!r}"
        )


def check_seed(label: str, seed, none: bool = False) -> None:
    """Refuse a random seed that is not an integer ≥ 0 (None too, when ``none``).

    Raises
    ------
    ValueError
        ``seed`` is negative, not an integer (a bool or a float counts as not),
        or None where it may not be.
    """
    if seed is None and none:
        return
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"{label} must be an integer ≥ 0, got {seed!r}")


def dynamic_parameters(model: pin.Model) -> np.ndarray:
    """Θ of ``model``, shape (p,) with p = 10 per moving body."""
    return np.concatenate(
        [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)]
    )


def model_with_parameters(model: pin.Model, theta: np.ndarray) -> pin.Model:
    """A copy of ``model`` whose bodies have the dynamic parameters ``theta`` (shape (p,))."""
    model = pin.Model(model)
    for j in range(1, model.njoints):
        model.inertias[j] = pin.Inertia.FromDynamicParameters(theta[10 * (j - 1) : 10 * j])
    return model


def model_with_payload(model: pin.Model, frame_id: int, mass: float) -> pin.Model:
    """A copy of ``model`` with a point mass (kg) at the frame ``frame_id``.

    The mass is added to the body that carries the frame, at the frame's
    origin (no rotational inertia of its own); kinematics are unchanged.
    """
    model = pin.Model(model)
    task = model.frames[frame_id]
    joint = task.parentJoint
    model.inertias[joint] = model.inertias[joint] + pin.Inertia(
        float(mass), task.placement.translation, np.zeros((3, 3))
    )
    return model


def model_with_parameter_error(
    model: pin.Model,
    frame_id: int,
    dynamic: float,
    kinematic: float,
    random: bool,
    seed: int | None,
) -> pin.Model:
    """A copy of ``model`` with its parameters off by relative errors.

    Uniform (``random`` False): each body's Θ scaled by 1 + ``dynamic``, each
    joint placement's translation and the task frame ``frame_id``'s offset by
    1 + ``kinematic``.  Random: per body the mass, each coordinate of the
    centre of mass and the rotational inertia about it get their own factor
    1 + U[−|e|, |e|], per joint its placement's length, and the task offset
    its own (see :meth:`~cartesian_smc.model.robot.Robot.with_parameter_error`).
    The errors are not checked here.
    """
    rng = np.random.default_rng(seed) if random else None  # a uniform error draws nothing

    def factor(e, size=None):
        return 1.0 + (rng.uniform(-abs(e), abs(e), size) if random else e)

    model = pin.Model(model)
    for j in range(1, model.njoints):
        body = model.inertias[j]
        if random:
            model.inertias[j] = pin.Inertia(
                factor(dynamic) * body.mass,
                factor(dynamic, 3) * body.lever,
                factor(dynamic) * body.inertia,
            )
        else:
            model.inertias[j] = pin.Inertia.FromDynamicParameters(
                factor(dynamic) * body.toDynamicParameters()
            )
        placement = model.jointPlacements[j]
        model.jointPlacements[j] = pin.SE3(
            placement.rotation, factor(kinematic) * placement.translation
        )
    task = model.frames[frame_id]
    task.placement = pin.SE3(
        task.placement.rotation, factor(kinematic) * task.placement.translation
    )
    model.frames[frame_id] = task
    return model
