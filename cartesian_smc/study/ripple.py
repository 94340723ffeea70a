"""Torque ripple: the torque content above the reference motion's own frequencies.

Chattering is measured against the reference motion, not at a fixed
frequency: the paper's circle has its fundamental at f₀ = 1/T = 1/3 Hz, and
what a tracking torque needs lies at f₀ and its first few harmonics.  The
*ripple* is the torque content above a cut-off a decade above f₀
(:data:`RIPPLE_DECADES` = 1, so 3.3 Hz for T = 3 s), isolated by a zero-phase
4th-order Butterworth high-pass over the whole run and measured over the
last third: its RMS (N·m), its peak-to-peak (N·m), its dominant frequency
(Hz) and its peak-to-peak as a fraction of the joint's effort limit.
A 23 Hz, 8.8 N·m peak-to-peak oscillation is seen as such, wherever its
frequency lies above the cut-off.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = [
    "ripple",
    "ripple_signal",
    "ripple_signals",
    "ripple_cutoff",
    "ripple_moves",
    "fundamental_frequency",
    "RIPPLE_DECADES",
    "NUMERICAL_CHANGE",
]

#: The ripple cut-off lies this many decades above the reference's fundamental frequency.
RIPPLE_DECADES = 1.0
#: A ripple is *numerical* (the integrator's, not the controller's) when its RMS or its
#: dominant frequency changes by more than this fraction when the step is halved.
#: Measured: Case 2 at γ_p = 5 with gravity normal to the plane moves 2 % (1.69 -> 1.72 N·m),
#: a discrete sliding mode (K_d × 4) moves 30-50 % and doubles its frequency.
NUMERICAL_CHANGE = 0.2


def fundamental_frequency(result) -> float:
    """The reference motion's fundamental frequency (Hz): 1 / the circle's period."""
    period = (result.scenario or {}).get("period")
    if period:
        return 1.0 / float(period)
    return 1.0 / float(result.t[-1] - result.t[0])  # one cycle per run, when not recorded


@lru_cache(maxsize=64)
def _highpass(wn: float) -> np.ndarray:
    """The 4th-order Butterworth high-pass at ``wn`` (of Nyquist) as second-order sections.

    Designed once per cut-off (about 1 ms each; a sweep's runs share one); callers
    filter with a copy, so the cached design is never changed.
    """
    from scipy.signal import butter

    return butter(4, wn, btype="highpass", output="sos")


def ripple_signal(t, u, cutoff: float) -> np.ndarray:
    """The torque content above ``cutoff`` (Hz), shape (N, n) like ``u`` (N·m).

    A zero-phase 4th-order Butterworth high-pass over the whole run; ``t`` (s) uniform.
    """
    from scipy.signal import sosfiltfilt

    dt = float(t[1] - t[0])
    sos = _highpass(cutoff * 2.0 * dt).copy()
    # odd extension over three periods of the cut-off: the default pad (a few samples)
    # leaves an edge transient at the end of the run, inside the measured window
    padlen = min(len(t) - 1, int(3.0 / (cutoff * dt)))
    return sosfiltfilt(sos, u, axis=0, padtype="odd", padlen=padlen)


def _measured(dt: float, count: int, cutoff: float) -> bool:
    """Whether a ripple above ``cutoff`` (Hz) is measured in ``count`` samples ``dt`` apart
    (below 0.9 of Nyquist, 30 samples at least)."""
    return cutoff < 0.9 * (0.5 / dt) and count >= 30


def ripple_signals(results, decades: float = RIPPLE_DECADES) -> list:
    """:func:`ripple_signal` of each result's torques at its cut-off, filtered together.

    The torques of results of one length, step and cut-off
    (:func:`ripple_cutoff`) are filtered as the columns of one array, one call
    for them all: the filter runs along each column alone, so each result's
    numbers are those of its own call.  None for an entry that is not a
    :class:`~cartesian_smc.io.result.Result` (an exception), whose ripple is not
    measured (see :func:`ripple`), or whose group the filter refused (then
    :func:`ripple` meets the refusal for that result alone).
    """
    from ..io.result import Result

    signals = [None] * len(results)
    groups = {}
    for k, result in enumerate(results):
        if not isinstance(result, Result) or len(result.t) < 2 or result.u.ndim != 2:
            continue
        t = result.t
        dt, cutoff = float(t[1] - t[0]), ripple_cutoff(result, decades)
        if _measured(dt, len(t), cutoff) and len(result.u) == len(t):
            groups.setdefault((len(t), dt, cutoff), []).append(k)
    for members in groups.values():
        first = results[members[0]]
        u = [results[k].u for k in members]
        try:
            high = ripple_signal(first.t, np.concatenate(u, axis=1), ripple_cutoff(first, decades))
        except ValueError:  # e.g. not a number in the torques: each result meets it alone
            continue
        ends = np.cumsum([part.shape[1] for part in u])
        for k, start, end in zip(members, ends - ends[0], ends, strict=True):
            signals[k] = high[:, start:end]
    return signals


def ripple_cutoff(result, decades: float = RIPPLE_DECADES) -> float:
    """The ripple cut-off (Hz) of a run: ``decades`` decades above its fundamental."""
    return fundamental_frequency(result) * 10.0**decades


def ripple(
    t, u, steady, fundamental: float, limits=None, decades: float = RIPPLE_DECADES, high=None
) -> dict:
    """Torque ripple above ``decades`` decades over ``fundamental`` (see the module docstring).

    Parameters
    ----------
    t : ndarray, shape (N,)
        Uniform sample times (s).
    u : ndarray, shape (N, n)
        Torques (N·m).
    steady : ndarray of bool, shape (N,)
        Samples over which the ripple is measured.
    fundamental : float
        Fundamental frequency of the reference motion (Hz).
    limits : array-like, shape (n,), optional
        Effort limits (N·m); 0 or absent: the joint has none.
    decades : float, optional
        Cut-off f_c = fundamental · 10**decades.
    high : ndarray, shape (N, n), optional
        :func:`ripple_signal` of ``u`` at that cut-off, when the caller has it
        (:func:`ripple_signals`).

    Returns
    -------
    dict
        ``cutoff_Hz``; per joint ``rms_Nm``, ``peak_to_peak_Nm``, ``frequency_Hz``
        (dominant frequency of the ripple; NaN without ripple) and ``fraction``
        (ripple peak-to-peak / effort limit; NaN for a joint without a limit).
    """
    dt = float(t[1] - t[0])
    cutoff = fundamental * 10.0**decades
    n = u.shape[1]
    nan = np.full(n, np.nan)
    limits = np.zeros(n) if limits is None or not len(limits) else np.asarray(limits, float)
    if not _measured(dt, len(t), cutoff):
        return {"cutoff_Hz": cutoff, "rms_Nm": nan, "peak_to_peak_Nm": nan,
                "frequency_Hz": nan, "fraction": nan}
    high = (ripple_signal(t, u, cutoff) if high is None else high)[steady]
    rms = np.sqrt(np.mean(high**2, axis=0))
    peak_to_peak = high.max(axis=0) - high.min(axis=0)
    spectrum = np.abs(np.fft.rfft(high * np.hanning(len(high))[:, None], axis=0))
    freq = np.fft.rfftfreq(len(high), dt)
    dominant = np.where(rms > 0, freq[np.argmax(spectrum, axis=0)], np.nan)
    return {
        "cutoff_Hz": cutoff,
        "rms_Nm": rms,
        "peak_to_peak_Nm": peak_to_peak,
        "frequency_Hz": dominant,
        "fraction": np.divide(peak_to_peak, limits, out=nan.copy(), where=limits > 0),
    }


def ripple_moves(rms, frequency, rms_fine, frequency_fine) -> bool:
    """Whether a ripple is numerical: it changes by > :data:`NUMERICAL_CHANGE` at dt/2.

    Parameters
    ----------
    rms, frequency : array-like, shape (n,)
        Ripple RMS (N·m) and dominant frequency (Hz) per joint at the step dt.
    rms_fine, frequency_fine : array-like, shape (n,)
        The same at dt/2.  A value zero or NaN at both steps does not move.
    """
    def moved(a, b):
        a, b = np.asarray(a, float), np.asarray(b, float)
        scale = np.fmax(np.abs(a), np.abs(b))
        change = np.abs(a - b) / np.where(scale > 0, scale, 1.0)
        return np.nan_to_num(change, nan=0.0) > NUMERICAL_CHANGE

    return bool(np.any(moved(rms, rms_fine) | moved(frequency, frequency_fine)))
