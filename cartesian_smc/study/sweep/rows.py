"""One point of a sweep simulated into one row: its metrics, its claim verdict, or why it failed.

:func:`run_points` runs points in lockstep
(:func:`~cartesian_smc.study.building.run_batch`) and turns each outcome into a
row of the sweep's table (columns in :mod:`cartesian_smc.study.sweep`); a
failed run is a row with its status (:data:`STATUSES`) and reason, never an
exception.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import SimulationError, SingularJacobianError, WorkspaceError
from ..building import run_batch
from .grid import Point

_METRICS = (
    "settling_time_s",
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "rms_orientation_error_deg",
    "max_orientation_error_deg",
    "final_orientation_error_deg",
    "peak_torque_max_Nm",
    "peak_over_limit",
    "torque_tv_max_Nm_per_s",
    "ripple_rms_max_Nm",
    "ripple_max_fraction",
    "error_at_t_b_m",
    "control_energy_N2m2s",
    "min_position_margin_rad",
    "max_speed_over_limit",
    "min_manipulability",
)
_ORIENTATION = ("rms_orientation_error_deg", "max_orientation_error_deg",
                "final_orientation_error_deg")
_COLUMNS = ("index", "point_id", "name", "controller", "seed")
_OUTCOME = ("status", "reason", *_METRICS, "chatters", "meets_claim")


#: Samples of a run at which a row's smallest manipulability is taken (simulate's
#: summary takes :data:`~cartesian_smc.study.limit_metrics.SAMPLES`): 60 ms apart on a
#: 3 s run, a few ms per row.
ROW_SAMPLES = 50

#: Every status a row can have (see :mod:`cartesian_smc.study.sweep`).
STATUSES = ("complete", "diverged", "singular", "unreachable", "invalid", "error")


def run_point(point: Point) -> dict:
    """Simulate one point; its row (a failed run is a row with its status and reason)."""
    return run_points([point])[0]


def run_points(points) -> list:
    """Simulate points together, batched in lockstep (:func:`~cartesian_smc.study.run_batch`); rows.

    A point's row is the same whichever points it runs with.
    """
    from ..ripple import ripple_signals

    ran = run_batch([p.scenario for p in points], with_plants=True)
    highs = ripple_signals([outcome for outcome, _ in ran])  # one filter call for the batch
    return [point_row(point, outcome_columns(point.controller, outcome, plant, high))
            for point, (outcome, plant), high in zip(points, ran, highs, strict=True)]


def point_row(point: Point, columns: dict) -> dict:
    """A point's row: what defines the point, then the outcome ``columns`` of its run."""
    row = {"index": point.index, "point_id": point.point_id, "name": point.scenario.name}
    row["controller"] = point.controller
    row.update(seed=point.seed, **point.values)
    row.update(columns)
    return row


def outcome_columns(controller: str, outcome, plant, high=None) -> dict:
    """The status, reason, metric and verdict columns of a run's outcome.

    ``outcome`` and ``plant`` are what :func:`~cartesian_smc.study.run_batch` gives
    for the run with ``with_plants``: its result, or the exception that stopped or
    refused it (a row with its status and reason, never an exception), and the true
    robot it ran on.  ``high`` is the ripple signal of its torques, when the caller
    filtered the batch's together (:func:`~cartesian_smc.study.ripple.ripple_signals`).
    """
    row = {k: math.nan for k in _METRICS}
    row.update(status="complete", reason="", chatters=False, meets_claim=False)
    try:
        if isinstance(outcome, BaseException):
            raise outcome
        row.update(_outcome(controller, outcome, plant, high))
    except SimulationError as exc:
        singular = isinstance(exc.__cause__, SingularJacobianError)
        row.update(status="singular" if singular else "diverged", reason=str(exc))
    except WorkspaceError as exc:
        row.update(status="unreachable", reason=str(exc))
    except ValueError as exc:  # a setting refused when the run is built, e.g. a gain ≤ 0
        row.update(status="invalid", reason=str(exc))
    except Exception as exc:  # noqa: BLE001 - one point's failure must not stop the sweep
        row.update(status="error", reason=f"{type(exc).__name__}: {exc}")
    return row


def _outcome(controller: str, result, plant, high=None) -> dict:
    """The metric columns and the claim verdict of a completed run on the robot ``plant``
    (``high``: the ripple signal of its torques, or None)."""
    from ..limit_metrics import limit_summary
    from ..metrics import error_norm, summarize
    from ..report import REPRODUCED, claim_case1, claim_case2, claim_tbg

    m = summarize(result, high=high)
    limits = limit_summary(result, plant, samples=ROW_SAMPLES)
    speed = np.asarray(limits["peak_speed_over_limit"], dtype=float)
    speed = float(speed[np.isfinite(speed)].max()) if np.isfinite(speed).any() else math.nan
    claim = {"case1": claim_case1, "case2": claim_case2, "tbg": claim_tbg}.get(controller)
    at_t_b = math.nan
    if controller == "tbg":
        k = int(np.searchsorted(result.t, result.scenario["gains"]["t_b"]))
        at_t_b = float(error_norm(result)[min(k, len(result.t) - 1)])
    return dict(
        settling_time_s=m["settling_time_s"],
        rms_error_m=m["rms_error_m"],
        max_error_m=m["max_error_m"],
        final_error_m=m["final_error_m"],
        **{k: m.get(k, math.nan) for k in _ORIENTATION},
        peak_torque_max_Nm=max(m["peak_torque_Nm"]),
        peak_over_limit=max(m.get("peak_over_limit", [math.nan])),
        torque_tv_max_Nm_per_s=max(m["torque_total_variation_Nm_per_s"]),
        ripple_rms_max_Nm=float(np.nanmax(m["torque_ripple_rms_Nm"])),
        ripple_max_fraction=float(np.nanmax(m["torque_ripple_fraction"])),
        error_at_t_b_m=at_t_b,
        chatters=m["chatters"],
        control_energy_N2m2s=m["control_energy_N2m2s"],
        min_position_margin_rad=_or_nan(limits["min_position_margin_rad"]),
        max_speed_over_limit=speed,
        min_manipulability=limits["min_manipulability"],
        meets_claim=claim is not None and claim(result).verdict == REPRODUCED,
    )


def _or_nan(value) -> float:
    """``value``, or NaN for None (a robot without that limit)."""
    return math.nan if value is None else float(value)
