"""Figures of merit of a recorded run.

All take a :class:`~cartesian_smc.io.result.Result`.  "After the transient"
means the last third of the run by default (t ≥ 2 s for the paper's 3 s
experiments), the window in which the paper says its controllers track.

The torque *ripple* (:mod:`.ripple`) is the torque content a decade above the
reference's fundamental, over the last third of the run.

The chattering flag is set on that ripple in N·m against the actuator, not
against the torque itself: a run *chatters* when the ripple's peak-to-peak
on some joint exceeds :data:`CHATTERING_LIMIT_FRACTION` (1 %) of the joint's
effort limit.  The torque's own RMS is no scale for it: it contains the
static load (gravity), so the same 0.22 N·m ripple would count as 0.9 % of
the torque with gravity in the plane and 22 % with gravity normal to it.
Where the 1 % comes from: industrial servo drives specify their own torque
ripple at about 1–2 % of rated torque peak to peak, so a controller ripple
below 1 % of the limit cannot be told from the drive's.  A joint without an
effort limit (0 in the URDF) is not judged.

Smoothness is measured in two windows, because a whole-run total variation
is dominated by the first instants (98–100 % of Case 1's comes from
t ≤ 0.3 s): :func:`total_variation` over the transient (the first
:data:`TRANSIENT_FRACTION` of the run) and over the last third.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .ripple import fundamental_frequency, ripple

__all__ = [
    "error_norm",
    "orientation_error",
    "settling_time",
    "steady_window",
    "chattering",
    "total_variation",
    "transient_window",
    "control_energy",
    "effort_excess",
    "summarize",
    "format_summary",
    "strict_json",
    "BAND",
    "CHATTERING_LIMIT_FRACTION",
    "TRANSIENT_FRACTION",
]

#: Default error band (m) for the settling time: 1 mm.
BAND = 1e-3
#: A run "chatters" when its ripple's peak-to-peak exceeds this fraction of a joint's effort
#: limit (after the transient; see the module docstring for where 1 % comes from).
CHATTERING_LIMIT_FRACTION = 0.01
#: The transient window of the smoothness measure: the first tenth of the run (0.3 s of the
#: paper's 3 s, where the audit found 98-100 % of Case 1's total variation).
TRANSIENT_FRACTION = 0.1


def _columns(result, unit: str) -> np.ndarray:
    return np.array([u == unit for u in result.units], dtype=bool)


def error_norm(result) -> np.ndarray:
    """Position error ‖p − p_d‖ (m) over time, shape (N,): the task coordinates in m."""
    return np.linalg.norm(result.error[:, _columns(result, "m")], axis=1)


def orientation_error(result) -> np.ndarray:
    """Orientation error ‖φ − φ_d‖ (rad) over time, shape (N,); zeros for position tasks.

    For a pose task φ is the rotation vector about R_ref, and near R_ref (where
    the runs are) ‖φ − φ_d‖ is the angle between the actual and desired
    orientations to first order.
    """
    return np.linalg.norm(result.error[:, _columns(result, "rad")], axis=1)


def settling_time(result, band: float = BAND) -> float:
    """First time (s) after which ‖x − x_d‖ stays within ``band`` (m); NaN if never."""
    outside = np.flatnonzero(error_norm(result) > band)
    if outside.size == 0:
        return float(result.t[0])
    if outside[-1] == len(result.t) - 1:
        return float("nan")
    return float(result.t[outside[-1] + 1])


def steady_window(result, start: float | None = None) -> np.ndarray:
    """Boolean mask of the samples after the transient (t ≥ start, default 2/3 of the run)."""
    if start is None:
        start = result.t[0] + (2.0 / 3.0) * (result.t[-1] - result.t[0])
    return result.t >= start


def total_variation(result, window=None) -> np.ndarray:
    """Σ|u[k+1] − u[k]| over ``window`` divided by its duration (N·m/s), per joint.

    ``window`` is a boolean mask of contiguous samples, shape (N,) (default: the whole run).
    """
    t, u = result.t, result.u
    if window is not None:
        t, u = t[window], u[window]
    return np.abs(np.diff(u, axis=0)).sum(axis=0) / (t[-1] - t[0])


def transient_window(result) -> np.ndarray:
    """Boolean mask of the first :data:`TRANSIENT_FRACTION` of the run, shape (N,)."""
    return result.t <= result.t[0] + TRANSIENT_FRACTION * (result.t[-1] - result.t[0])


def chattering(result, start: float | None = None, limits=None, high=None) -> dict:
    """Torque total variation in two windows and the ripple after the transient, per joint.

    Returns
    -------
    dict
        ``total_variation`` (N·m/s, whole run), ``total_variation_transient`` (the first
        :data:`TRANSIENT_FRACTION` of the run) and ``total_variation_steady`` (the window
        of :func:`steady_window`); the entries of :func:`ripple` prefixed ``ripple_``
        against ``limits`` (N·m per joint; default the URDF effort limits the result
        recorded); ``chatters`` is True when the ripple's
        peak-to-peak exceeds :data:`CHATTERING_LIMIT_FRACTION` of the limit on any joint.
        ``high`` is the ripple signal of the result's torques, when the caller has it
        (:func:`~.ripple.ripple_signals`).
    """
    steady = steady_window(result, start)
    limits = result.effort_limit if limits is None else limits
    r = ripple(result.t, result.u, steady, fundamental_frequency(result), limits, high=high)
    fraction = r["fraction"][np.isfinite(r["fraction"])]
    return {
        "total_variation": total_variation(result),
        "total_variation_transient": total_variation(result, transient_window(result)),
        "total_variation_steady": total_variation(result, steady),
        **{f"ripple_{k}": v for k, v in r.items()},
        "chatters": bool(np.any(fraction > CHATTERING_LIMIT_FRACTION)),
    }


def control_energy(result) -> float:
    """∫ uᵀu dt (N²·m²·s), by the trapezoidal rule."""
    return float(np.trapezoid(np.sum(result.u**2, axis=1), result.t))


def effort_excess(result, limits) -> np.ndarray:
    """Peak |u| per joint divided by the actuator limit (> 1: the run asks too much).

    NaN for a joint whose URDF gives no limit (0).
    """
    limits = np.asarray(limits, dtype=float)
    peak = np.abs(result.u).max(axis=0)
    return np.divide(peak, limits, out=np.full_like(peak, np.nan), where=limits > 0)


def summarize(
    result, band: float = BAND, steady_start: float | None = None, limits=None, high=None
) -> dict:
    """All metrics of a run as a JSON-ready dict (SI units, errors in m).

    ``limits`` (N·m per joint; default the URDF effort limits the result
    recorded) adds the peak torque's ratio to them and whether any is exceeded;
    ``high`` is the ripple signal of its torques, when the caller has it
    (:func:`~.ripple.ripple_signals`, a batch's filtered together).
    """
    if limits is None and len(result.effort_limit):
        limits = result.effort_limit
    e = error_norm(result)
    steady = steady_window(result, steady_start)
    chat = chattering(result, steady_start, limits, high)
    summary = {
        "controller": result.controller,
        "status": result.status,
        "duration_s": float(result.t[-1] - result.t[0]),
        "initial_error_m": float(e[0]),
        "settling_time_s": settling_time(result, band),
        "band_m": band,
        "steady_start_s": float(result.t[steady][0]) if steady.any() else None,
        "rms_error_m": float(np.sqrt(np.mean(e[steady] ** 2))),
        "max_error_m": float(e[steady].max()),
        "final_error_m": float(e[-1]),
        **_orientation_summary(result, steady),
        "peak_torque_Nm": np.abs(result.u).max(axis=0).tolist(),
        "torque_total_variation_Nm_per_s": chat["total_variation"].tolist(),
        "torque_tv_transient_Nm_per_s": chat["total_variation_transient"].tolist(),
        "torque_tv_steady_Nm_per_s": chat["total_variation_steady"].tolist(),
        "ripple_cutoff_Hz": chat["ripple_cutoff_Hz"],
        "torque_ripple_rms_Nm": chat["ripple_rms_Nm"].tolist(),
        "torque_ripple_peak_to_peak_Nm": chat["ripple_peak_to_peak_Nm"].tolist(),
        "torque_ripple_frequency_Hz": chat["ripple_frequency_Hz"].tolist(),
        "torque_ripple_fraction": chat["ripple_fraction"].tolist(),
        "chatters": chat["chatters"],
        "control_energy_N2m2s": control_energy(result),
    }
    if limits is not None:
        excess = effort_excess(result, limits)
        summary["effort_limit_Nm"] = np.asarray(limits, dtype=float).tolist()
        summary["peak_over_limit"] = excess.tolist()
        summary["exceeds_effort_limit"] = bool(np.any(excess[np.isfinite(excess)] > 1.0))
    return summary


def _orientation_summary(result, steady) -> dict:
    """Orientation errors (degrees) of a pose task; nothing for a position task."""
    if "rad" not in result.units:
        return {}
    e = np.degrees(orientation_error(result))
    return {
        "rms_orientation_error_deg": float(np.sqrt(np.mean(e[steady] ** 2))),
        "max_orientation_error_deg": float(e[steady].max()),
        "final_orientation_error_deg": float(e[-1]),
    }


def format_summary(m: dict) -> str:
    """The headline metrics of :func:`summarize` as a few readable lines."""
    def joints(values, fmt):
        return ", ".join(format(v, fmt) for v in values)

    settling = m["settling_time_s"]
    lines = [
        f"status {m['status']}; settling (within {m['band_m'] * 1e3:g} mm): "
        + ("never" if settling is None or math.isnan(settling) else f"{settling:.3g} s"),
        f"error over the last third: RMS {m['rms_error_m'] * 1e3:.3g} mm, "
        f"max {m['max_error_m'] * 1e3:.3g} mm; final {m['final_error_m'] * 1e3:.3g} mm"
        + (
            f"; orientation RMS {m['rms_orientation_error_deg']:.3g}°, "
            f"max {m['max_orientation_error_deg']:.3g}°"
            if "rms_orientation_error_deg" in m
            else ""
        ),
        f"peak torque {joints(m['peak_torque_Nm'], '.3g')} N·m; torque ripple above "
        f"{m['ripple_cutoff_Hz']:.3g} Hz: RMS {joints(m['torque_ripple_rms_Nm'], '.3g')} N·m, "
        f"peak to peak {joints(m['torque_ripple_peak_to_peak_Nm'], '.3g')} N·m "
        f"({joints(m['torque_ripple_fraction'], '.2%')} of the effort limit)"
        + (" — chattering" if m["chatters"] else ""),
    ]
    return "\n".join(lines)


def _finite(value):
    """``value`` with every non-finite float replaced by None (JSON null)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, np.generic):
        return _finite(value.item())
    if isinstance(value, np.ndarray):
        return _finite(value.tolist())
    return value


def strict_json(value) -> str:
    """JSON text that strict parsers accept: NaN and ±inf written as ``null``."""
    return json.dumps(_finite(value), indent=2, allow_nan=False)
