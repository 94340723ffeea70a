"""Figures of merit of a recorded run.

All take a :class:`~cartesian_smc.result.Result`.  "After the transient"
means the last third of the run by default (t ≥ 2 s for the paper's 3 s
experiments), the window in which the paper says its controllers track.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "error_norm",
    "settling_time",
    "steady_window",
    "chattering",
    "control_energy",
    "summarize",
    "BAND",
    "HF_CUTOFF",
]

#: Default error band (m) for the settling time: 1 mm.
BAND = 1e-3
#: Frequency (Hz) above which torque content counts as chattering.
HF_CUTOFF = 50.0


def error_norm(result) -> np.ndarray:
    """‖x − x_d‖ (m) over time, shape (N,)."""
    return np.linalg.norm(result.error, axis=1)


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


def chattering(result, cutoff: float = HF_CUTOFF) -> dict:
    """Two measures of torque chattering, per joint.

    Returns
    -------
    dict
        ``total_variation`` (N·m/s): Σ|u[k+1] − u[k]| divided by the duration;
        ``hf_fraction``: share of the torque's power (mean removed, Hann window)
        above ``cutoff`` Hz.  A smooth torque has a small total variation and
        an ``hf_fraction`` near zero; a chattering one, the opposite.
    """
    u, t = result.u, result.t
    duration = t[-1] - t[0]
    tv = np.abs(np.diff(u, axis=0)).sum(axis=0) / duration
    dt = t[1] - t[0]
    centered = (u - u.mean(axis=0)) * np.hanning(len(t))[:, None]
    power = np.abs(np.fft.rfft(centered, axis=0)) ** 2
    freq = np.fft.rfftfreq(len(t), dt)
    total = power[1:].sum(axis=0)
    hf = power[freq > cutoff].sum(axis=0) / np.where(total > 0, total, 1.0)
    return {"total_variation": tv, "hf_fraction": hf}


def control_energy(result) -> float:
    """∫ uᵀu dt (N²·m²·s), by the trapezoidal rule."""
    return float(np.trapezoid(np.sum(result.u**2, axis=1), result.t))


def summarize(result, band: float = BAND, steady_start: float | None = None) -> dict:
    """All metrics of a run as a JSON-ready dict (SI units, errors in m)."""
    e = error_norm(result)
    steady = steady_window(result, steady_start)
    chat = chattering(result)
    return {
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
        "peak_torque_Nm": np.abs(result.u).max(axis=0).tolist(),
        "torque_total_variation_Nm_per_s": chat["total_variation"].tolist(),
        "torque_hf_fraction": chat["hf_fraction"].tolist(),
        "control_energy_N2m2s": control_energy(result),
    }
