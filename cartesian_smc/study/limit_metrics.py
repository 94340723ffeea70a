"""How close a run came to the robot's limits: position and velocity limits, singularities.

Added to a run's summary (:func:`~cartesian_smc.study.metrics.summarize`
gives the errors and the effort): along the recorded run,

* the smallest margin of each joint to its URDF position limits,
  min_t min(q_i − q_i,low, q_i,up − q_i) (rad or m; negative: outside);
* the peak speed of each joint over its URDF velocity limit, max_t |q̇_i| / q̇_i,max;
* the smallest manipulability w = √det(J Jᵀ) of the task Jacobian (Yoshikawa
  1985), and the smallest σ_min(J)/σ_max(J), both at most ``samples`` (default
  :data:`SAMPLES`) evenly spaced samples (exact at the recorded samples);
* for a redundant arm (m < n), the null-space posture error at the end,
  max_i |(N (q ⊖ q_p))_i| with N = I − J⁺J and q_p the robot's default posture
  (its home; :attr:`~cartesian_smc.model.robot.Robot.posture`): the part of the
  distance to the posture that the task leaves free.

Joints without position limits (continuous, or lower = upper in the URDF),
and joints whose velocity limit is zero or missing, are left out (NaN).
"""

from __future__ import annotations

import weakref

import numpy as np

from ..numerics.generalised import GeneralisedInverse

__all__ = ["SAMPLES", "limit_summary", "limit_warnings"]

#: Most samples of a run at which the task Jacobian is evaluated.
SAMPLES = 500


def limit_summary(result, robot, samples: int = SAMPLES) -> dict:
    """The limit metrics of the module docstring, JSON-ready.

    Parameters
    ----------
    result : Result
        A recorded run (q of shape (N, nq), v of shape (N, n)).
    robot : Robot
        The true robot of the run (its limits and task Jacobian).
    samples : int, optional
        Most samples at which the manipulability is taken (default :data:`SAMPLES`).
    """
    # writable copies: a recorded result's arrays are read-only, and a read-only array
    # is another type to numba, whose kinematics would be compiled again for it
    q, v = np.array(result.q), np.array(result.v)
    iq, iv, low, high, speed_limit = _limits(robot)
    margin = np.full(robot.n, np.nan)
    margin[iv] = np.minimum(q[:, iq] - low, high - q[:, iq]).min(axis=0, initial=np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.where(speed_limit > 0, np.abs(v).max(axis=0) / speed_limit, np.nan)
    rows = np.unique(np.linspace(0, len(q) - 1, min(samples, len(q))).astype(int))
    # one stacked SVD (LAPACK per matrix: the numbers of one call each)
    sigma = np.linalg.svd(_jacobians(robot, q[rows]), compute_uv=False)
    w = float(np.prod(sigma, axis=1).min())
    rcond = float((sigma[:, -1] / sigma[:, 0]).min())
    names = robot.joint_names
    limited = np.isfinite(margin)
    posture = None
    if robot.redundant:
        q_end = q[-1]
        inverse = GeneralisedInverse(robot.jacobian(q_end), q_end, 0.0)
        posture = float(np.abs(inverse.project(robot.difference(robot.posture, q_end))).max())
    worst = int(np.nanargmin(margin)) if limited.any() else None
    return {
        "position_margin_rad": margin.tolist(),
        "min_position_margin_rad": float(margin[worst]) if worst is not None else None,
        "min_position_margin_joint": names[worst] if worst is not None else None,
        "exceeds_position_limit": bool(limited.any() and margin[limited].min() < 0.0),
        "peak_speed_over_limit": speed.tolist(),
        "exceeds_velocity_limit": bool(np.any(speed[np.isfinite(speed)] > 1.0)),
        "min_manipulability": w,
        "min_jacobian_rcond": rcond,
        "null_space_posture_error_rad": posture,
    }


#: Each robot's :class:`~cartesian_smc.model.tasks.rows.TaskRows` of its task repeated, by
#: the number of samples, and its limits (:func:`_limits`): the robots of a process's runs
#: are shared, built once each (:func:`~cartesian_smc.study.building.build`).
_SAMPLED = weakref.WeakKeyDictionary()
_LIMITS = weakref.WeakKeyDictionary()


def _limits(robot) -> tuple:
    """(idx_q, idx_v, lower, upper, velocity limits) of a robot's limited joints.

    The joints with position limits (one coordinate, lower < upper): their
    indices in q and in q̇ and their limits, shape (k,); the velocity limits of
    every joint, shape (n,) (0: none).
    """
    if robot not in _LIMITS:
        model = robot.model
        lower, upper = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
        joints = [model.joints[j] for j in range(1, model.njoints)]
        limited = [j for j in joints if j.nq == 1 and lower[j.idx_q] < upper[j.idx_q]]
        iq = np.array([j.idx_q for j in limited], dtype=int)
        iv = np.array([j.idx_v for j in limited], dtype=int)
        speed = np.asarray(model.velocityLimit, dtype=float).copy()
        _LIMITS[robot] = iq, iv, lower[iq], upper[iq], speed
    return _LIMITS[robot]


def _jacobians(robot, Q) -> np.ndarray:
    """The task Jacobians at the configurations Q (shape (k, nq)): shape (k, m, n).

    One compiled call for the k samples, whose rows are the numbers of
    ``robot.jacobian`` at each (a batch row is a batch of one's); a sample it
    cannot evaluate raises that method's error.
    """
    from ..model.tasks.rows import TaskRows

    if not np.all(np.isfinite(Q)):
        return np.array([robot.jacobian(q) for q in Q])  # the error names what is wrong
    by_count = _SAMPLED.setdefault(robot, {})
    if len(Q) not in by_count:
        by_count[len(Q)] = TaskRows([robot.task] * len(Q))
    J, failures = by_count[len(Q)].jacobian(Q)
    if failures:
        raise next(iter(failures.values()))
    return J


def limit_warnings(summary: dict, joint_names) -> list:
    """One line per limit the run exceeded (position, velocity, effort), from its summary."""
    lines = []
    margins = summary.get("position_margin_rad", [])
    for name, margin in zip(joint_names, margins, strict=False):
        if _finite(margin) and margin < 0.0:
            lines.append(
                f"limit exceeded: joint {name!r} passed its position limit by {-margin:.3g} rad"
            )
    efforts = summary.get("effort_limit_Nm", [])
    for key, label in (("peak_speed_over_limit", "velocity"), ("peak_over_limit", "effort")):
        for i, (name, ratio) in enumerate(zip(joint_names, summary.get(key, []), strict=False)):
            if _finite(ratio) and ratio > 1.0:
                of = f" of {efforts[i]:.3g} N·m" if label == "effort" and i < len(efforts) else ""
                lines.append(
                    f"limit exceeded: joint {name!r} reached {ratio:.3g}× its {label} limit{of}"
                )
    return lines


def _finite(value) -> bool:
    return value is not None and bool(np.isfinite(value))
