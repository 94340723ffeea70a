"""The paper's claims beside what the simulation measures.

Each claim of Section 4 is a :class:`Claim` with a verdict computed from the
recorded results — ``reproduced``, ``partly`` or ``not reproduced`` — by one
table of rules (:func:`rule_table`, printed in the report), the same for
every claim, run and study.  The rules use the 1 mm band of
:data:`cartesian_smc.study.metrics.BAND`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .metrics import (
    BAND,
    CHATTERING_LIMIT_FRACTION,
    TRANSIENT_FRACTION,
    chattering,
    error_norm,
    steady_window,
    transient_window,
)
from .ripple import NUMERICAL_CHANGE, ripple_moves

__all__ = [
    "robustness_section",
    "Claim",
    "assess",
    "render_claims",
    "sliding_diagnostics",
    "sliding_forms",
    "rule_table",
    "tracking_verdict",
    "smoothness_verdict",
    "chatters",
    "SLIDING_BAND",
    "PARTLY_BANDS",
    "SMOOTHER",
    "format_mm",
    "format_settling",
]

REPRODUCED, PARTLY, NOT = "reproduced", "partly", "not reproduced"

#: "partly": the RMS error over the claim's window is below this many error bands (10 mm).
PARTLY_BANDS = 10.0
#: "smoother": Case 2's total variation is at most this fraction of Case 1's, on every joint.
SMOOTHER = 0.9


def rule_table() -> list:
    """The one table of verdict rules every claim of the report is judged by (Markdown lines)."""
    band, partly = format_mm(BAND), format_mm(PARTLY_BANDS * BAND)
    return [
        "| claim | reproduced | partly | not reproduced |",
        "|---|---|---|---|",
        "| tracking: Theorem 1, Theorem 2, TBG — judged over the claim's window W: the last "
        "third (t ≥ 2 s: \"in a few seconds\", \"after about 2 s\") for Theorems 1 and 2, "
        f"t ≥ t_b for the TBG | max error over W ≤ {band} | RMS error over W ≤ {partly} | "
        "otherwise |",
        "| smoother and chattering-free (Fig. 4) | Case 2 does not chatter, and its torque "
        f"total variation is ≤ {SMOOTHER:g} × Case 1's on every joint both over the transient "
        f"(the first {TRANSIENT_FRACTION:.0%} of the run) and over the last third | Case 2 does "
        "not chatter and is smoother in one of the two windows | otherwise |",
        "| *, with chattering* (added to any verdict but \"not reproduced\") | the torque "
        "ripple (content a decade above the circle's fundamental, over the last third) has a "
        f"peak-to-peak above {CHATTERING_LIMIT_FRACTION:.0%} of the joint's effort limit on some "
        "joint, at dt and at dt/2 | | |",
        "| *numerical* (label of a stated ripple) | its RMS or its dominant frequency changes by "
        f"more than {NUMERICAL_CHANGE:.0%} when the step is halved | | |",
        "| a sliding mode forms (sliding tables) | abs S_e ≤ "
        f"{SLIDING_BAND * 1e3:g} mm/s on every axis from some time on, that time before the "
        "last third | | |",
        "| robustness, seeds | a run counts when its tracking claim is *reproduced* by the "
        "rule above | | |",
    ]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and its measured counterpart."""

    key: str
    paper: str
    measured: str
    verdict: str


def format_mm(x: float) -> str:
    """A length in m, written in mm."""
    return f"{x * 1e3:.3g} mm"


def format_settling(t: float) -> str:
    """A settling time in s, or "never" for NaN."""
    return "never" if np.isnan(t) else f"{t:.3g} s"


def _joints(values, fmt: str) -> str:
    return ", ".join(format(v, fmt) for v in values)


def tracking_verdict(max_error: float, rms_error: float) -> str:
    """The verdict of a tracking claim from its window's max and RMS error (m), by the rule."""
    if max_error <= BAND:
        return REPRODUCED
    return PARTLY if rms_error <= PARTLY_BANDS * BAND else NOT


def _tracking(key: str, paper: str, r, window) -> Claim:
    e = error_norm(r)
    worst, rms = float(e[window].max()), float(np.sqrt(np.mean(e[window] ** 2)))
    return Claim(
        key,
        paper,
        f"over t ≥ {r.t[window][0]:.3g} s: max {format_mm(worst)}, RMS {format_mm(rms)} "
        f"(from {format_mm(e[0])})",
        tracking_verdict(worst, rms),
    )


def claim_case1(r) -> Claim:
    """Case 1: errors converge asymptotically to zero in a few seconds (Fig. 2b)."""
    return _tracking(
        "case1",
        "Theorem 1: the Cartesian errors converge asymptotically to zero in a few seconds (Fig. 2)",
        r,
        steady_window(r),
    )


def claim_case2(r) -> Claim:
    """Case 2: after about 2 s the end effector follows the trajectory (Fig. 3)."""
    return _tracking(
        "case2",
        "Theorem 2: after about 2 s the end effector follows the desired trajectory (Fig. 3)",
        r,
        steady_window(r),
    )


def claim_tbg(r) -> Claim:
    """TBG: the errors converge to zero at t_b = 0.4 s (Fig. 5)."""
    t_b = float(r.scenario.get("gains", {}).get("t_b", 0.4))
    paper = f"TBG: the errors reach zero at the prescribed t_b = {t_b:g} s (Fig. 5)"
    if r.t[-1] < t_b:
        return Claim("tbg", paper, f"the run ends at {r.t[-1]:g} s, before t_b", NOT)
    return _tracking("tbg", paper, r, r.t >= t_b)


def _ripple(c, fine=None) -> str:
    """The ripple of :func:`~cartesian_smc.study.metrics.chattering` as text (and at dt/2)."""
    text = (
        f"ripple p-p {_joints(c['ripple_peak_to_peak_Nm'], '.3g')} N·m "
        f"({_joints(c['ripple_fraction'], '.2%')} of the effort limit), RMS "
        f"{_joints(c['ripple_rms_Nm'], '.3g')} N·m at ≈ {_joints(c['ripple_frequency_Hz'], '.3g')}"
        " Hz"
    )
    if fine is None:
        return text
    moves = ripple_moves(c["ripple_rms_Nm"], c["ripple_frequency_Hz"], fine["ripple_rms_Nm"],
                         fine["ripple_frequency_Hz"])
    return (
        f"{text}; at dt/2: p-p {_joints(fine['ripple_peak_to_peak_Nm'], '.3g')} N·m "
        f"({_joints(fine['ripple_fraction'], '.2%')}), RMS "
        f"{_joints(fine['ripple_rms_Nm'], '.3g')} N·m at ≈ "
        f"{_joints(fine['ripple_frequency_Hz'], '.3g')} Hz"
        + (" — **numerical**" if moves else " — the same")
    )


def chatters(result, fine=None) -> bool:
    """The chattering rule: the ripple is above its threshold at dt (and at dt/2, if given)."""
    return chattering(result)["chatters"] and (fine is None or chattering(fine)["chatters"])


def _with_ripple(claim: Claim, result, fine=None) -> Claim:
    """The claim with its run's ripple; a claim met with chattering torques says so."""
    c = chattering(result)
    flag = chatters(result, fine) and claim.verdict != NOT
    return Claim(
        claim.key,
        claim.paper,
        f"{claim.measured}; {_ripple(c, None if fine is None else chattering(fine))}",
        f"{claim.verdict}, with chattering" if flag else claim.verdict,
    )


def smoothness_verdict(quiet: bool, transient: bool, steady: bool) -> str:
    """The verdict of the smoothness claim by the rule (Case 2 quiet, smoother where)."""
    if quiet and transient and steady:
        return REPRODUCED
    return PARTLY if quiet and (transient or steady) else NOT


def claim_smooth(case1, case2, fine2=None) -> Claim:
    """Case 2's torques are smoother and chattering-free compared with Case 1's (Fig. 4)."""
    c1, c2 = chattering(case1), chattering(case2)
    windows = {}
    for w in ("transient", "steady"):
        a, b = c1[f"total_variation_{w}"], c2[f"total_variation_{w}"]
        windows[w] = bool(np.all(b <= SMOOTHER * a))
    quiet = not chatters(case2, fine2)
    t_end = case1.t[transient_window(case1)][-1]
    return Claim(
        "smooth",
        "Case 2's inputs are smoother and chattering-free compared with Case 1's (Fig. 4)",
        f"torque total variation over t ≤ {t_end:.3g} s: "
        f"{_joints(c2['total_variation_transient'], '.3g')} N·m/s (Case 2) against "
        f"{_joints(c1['total_variation_transient'], '.3g')} N·m/s (Case 1); over the last third: "
        f"{_joints(c2['total_variation_steady'], '.3g')} against "
        f"{_joints(c1['total_variation_steady'], '.3g')} N·m/s; Case 2's "
        f"{_ripple(c2, None if fine2 is None else chattering(fine2))}",
        smoothness_verdict(quiet, windows["transient"], windows["steady"]),
    )


def assess(results: dict, fine: dict | None = None) -> list:
    """The four claims for results keyed ``case1``, ``case2``, ``tbg``.

    ``fine`` holds the same runs at dt/2 (same keys): the chattering rule then asks
    for the ripple at both steps, and every ripple stated is labelled *numerical*
    where it moves.
    """
    fine = fine or {}
    return [
        _with_ripple(claim_case1(results["case1"]), results["case1"], fine.get("case1")),
        _with_ripple(claim_case2(results["case2"]), results["case2"], fine.get("case2")),
        claim_smooth(results["case1"], results["case2"], fine.get("case2")),
        _with_ripple(claim_tbg(results["tbg"]), results["tbg"], fine.get("tbg")),
    ]


#: |S_e| (m/s) under which the sliding mode counts as holding.
SLIDING_BAND = 1e-3


def sliding_diagnostics(controller, result) -> dict:
    """What can be measured of Theorem 2's sliding mode S_e = 0 without circularity.

    The paper's condition γ_p > ζ (eqs. 27–29) cannot be checked from a run:
    ζ bounds d/dt(J(Ŝ_r2 + ΔJ Ẋ_r2)), which contains the closed loop's own
    γ_p σ̇ terms, so a "measured ζ" follows γ_p.  What does not depend on that
    reading:

    * ``S_x0_norm`` (m/s): |S_x(t₀)|, how far from the manifold S_x = 0 the run
      starts, and ``S_e0_norm`` (m/s): |S_e(t₀)|, which S_d(t₀) = S_x(t₀) makes
      zero: every run starts on the sliding surface S_e = 0 (the proof's
      equilibrium), however far the arm is from the circle;
    * ``u0_norm`` (N·m): |u(t₀)|, zero with it (u = −K_d Ŝ_r2, eq. 17);
    * ``sliding_from_s``: the first time after which |S_e| stays within
      :data:`SLIDING_BAND` on every axis (NaN: never — no sliding mode);
    * ``max_abs_S_e`` and ``max_abs_S_e_last_third`` (m/s), per axis;
    * ``switch_rate_last_third``: the fraction of steps over the last third at
      which sgn(S_e) changes, per axis (≈ 1: a discrete sliding mode chattering
      at the step; ≈ 0: no switching, the sign term is a constant drift).
    """
    S_e = controller.sliding_error(result)
    steady = steady_window(result)
    inside = np.all(np.abs(S_e) <= SLIDING_BAND, axis=1)
    outside = np.flatnonzero(~inside)
    if outside.size == 0:
        sliding_from = float(result.t[0])
    elif outside[-1] == len(result.t) - 1:
        sliding_from = float("nan")
    else:
        sliding_from = float(result.t[outside[-1] + 1])
    signs = np.sign(S_e[steady])
    switches = np.mean(signs[1:] != signs[:-1], axis=0) if len(signs) > 1 else np.zeros(0)
    m = S_e.shape[1]
    return {
        "S_x0_norm": float(np.linalg.norm(result.z[0, m : 2 * m])),
        "S_e0_norm": float(np.linalg.norm(S_e[0])),
        "u0_norm": float(np.linalg.norm(result.u[0])),
        "sliding_from_s": sliding_from,
        "max_abs_S_e": np.abs(S_e).max(axis=0).tolist(),
        "max_abs_S_e_last_third": np.abs(S_e[steady]).max(axis=0).tolist(),
        "switch_rate_last_third": switches.tolist(),
    }


def sliding_forms(sliding_from: float, duration: float) -> bool:
    """The rule "a sliding mode forms": S_e enters the band for good before the last third.

    ``sliding_from`` (s) from :func:`sliding_diagnostics`; ``duration`` (s) of the run.
    """
    return bool(np.isfinite(sliding_from) and sliding_from <= (2.0 / 3.0) * duration)


def _signed(e: float) -> str:
    return "0" if e == 0 else f"{e:+g}"


def _spans(values) -> str:
    """(start, end) pairs of grid values as text: "−0.5 to +0.25, +0.75"."""
    return ", ".join(_signed(a) if a == b else f"{_signed(a)} to {_signed(b)}" for a, b in values)


def robustness_section(frame) -> list:
    """Markdown lines: per run, the parameter errors of a sweep at which its claim holds.

    ``frame`` is a sweep table (:func:`cartesian_smc.study.sweep.sweep`) varying
    ``param_error``; the claim of each controller is the one of :func:`assess`.
    """
    grid = sorted(frame["param_error"].unique())
    lines = [
        f"Each run repeated with the dynamic and the kinematic error set to e ∈ "
        f"{{{', '.join(_signed(e) for e in grid)}}} (Case 1 keeps the exact J), everything "
        "else as above (`studies/rows.csv`, `studies/error_vs_param_error.png`).",
        "",
        "| run | claim holds for e in | RMS error over the grid | failed runs |",
        "|---|---|---|---|",
    ]
    for name, rows in frame.groupby("name", sort=False):
        held = sorted(rows.loc[rows["meets_claim"].astype(bool), "param_error"])
        spans, start = [], None
        for i, e in enumerate(grid):
            if e in held and start is None:
                start = e
            if start is not None and (e not in held or i == len(grid) - 1):
                spans.append((start, e if e in held else grid[i - 1]))
                start = None
        rms = rows.loc[rows["status"] == "complete", "rms_error_m"]
        failed = int((rows["status"] != "complete").sum())
        lines.append(
            f"| {name} | {_spans(spans) if spans else 'nowhere on the grid'} | "
            + (f"{format_mm(rms.min())} – {format_mm(rms.max())}" if len(rms) else "–")
            + f" | {failed} |"
        )
    return lines


def render_claims(claims) -> str:
    """A Markdown table of claims."""
    lines = ["| claim of the paper | measured here | verdict |", "|---|---|---|"]
    lines += [f"| {c.paper} | {c.measured} | **{c.verdict}** |" for c in claims]
    return "\n".join(lines)
