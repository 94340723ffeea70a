"""The report's studies of the gains: Γ (Case 1), γ_p and K_d × γ_p (Case 2, TBG), sliding.

Each function returns Markdown lines; every statement in them is computed
from the table printed beside it, by the rules of
:func:`~cartesian_smc.study.report.rule_table`.
"""

from __future__ import annotations

import numpy as np

from ..control.gain_rules import PAPER_GAINS
from .metrics import chattering, error_norm, steady_window
from .report import (
    SLIDING_BAND,
    chatters,
    format_mm,
    format_settling,
    sliding_diagnostics,
    sliding_forms,
)
from .reproduce_setup import GAMMA_GRID, GAMMA_P_GRID, KD_FACTORS, KD_GAMMA_P, READINGS
from .ripple import ripple_moves

__all__ = ["gamma_study", "gamma_p_study", "kd_rows", "kd_study", "sliding_table"]

#: "lowers the error": the final error with Γ is at most this fraction of the one with Γ = 0.
LOWER = 0.9


def _cells(values, fmt) -> str:
    return ", ".join(format(v, fmt) for v in values)


def gamma_study(frame, active: int, total: int) -> list:
    """The Γ study of Case 1 (final error and settling per Γ, per reading).

    ``active`` of the ``total`` entries of Θ̂ move in the Table 2 run (the
    regressor's nonzero columns).
    """
    lines = [
        "Γ multiplies Pinocchio's dynamic-parameter vector: 10 entries per body (m, m c, the "
        f"inertia tensor's six), {total} for this arm, of which {active} move in the run "
        "(the others multiply zero columns of the regressor Y_r of the planar motion). The "
        "paper's Θ is not given; for a 2-link arm it is usually the base-parameter vector "
        "Θ_p = B Θ (sums like m₂ l₁ lc₂, I₁ + m₁ lc₁²). Eq. (10) in that basis is "
        "Θ̂̇_p = −Γ_p Y_pᵀ S_r1 with Y = Y_p B, so Γ = γ I here is Γ_p = γ B Bᵀ there: "
        "neither diagonal nor equal to γ, and its entries carry different units (kg, kg·m, "
        "kg·m²). Γ = 0.01 here is therefore the paper's Γ only in name; the grid shows the "
        "whole range.",
        "",
        "| Γ | " + " | ".join(f"final error, settling ({g})" for g in READINGS) + " |",
        "|---|" + "---|" * len(READINGS),
    ]
    by = {g: frame[frame["name"] == f"Γ [{g}]"].set_index("Gamma") for g in READINGS}
    for gamma in GAMMA_GRID:
        cells = []
        for g in READINGS:
            row = by[g].loc[gamma]
            cells.append(
                f"{format_mm(row['final_error_m'])}, {format_settling(row['settling_time_s'])}"
                if row["status"] == "complete"
                else f"{row['status']}"
            )
        lines.append(f"| {gamma:g} | " + " | ".join(cells) + " |")
    lines.append("")
    for g, label in READINGS.items():
        rows = by[g][by[g]["status"] == "complete"]
        zero = rows.loc[0.0, "final_error_m"]
        lower = rows[(rows.index > 0) & (rows["final_error_m"] <= LOWER * zero)]
        best = rows["final_error_m"].idxmin()
        text = f"- {label}: without adaptation (Γ = 0) Case 1 ends at {format_mm(zero)}; "
        if len(lower):
            text += (
                f"Γ ∈ {{{', '.join(f'{v:g}' for v in lower.index)}}} lowers it by at least "
                f"{1 - LOWER:.0%}, to {format_mm(rows.loc[best, 'final_error_m'])} at "
                f"Γ = {best:g}: the adaptation does work"
            )
        else:
            text += f"no Γ of the grid lowers it by {1 - LOWER:.0%} or more"
        failed = by[g][by[g]["status"] != "complete"]
        if len(failed):
            text += f"; Γ = {', '.join(f'{v:g}' for v in failed.index)}: {failed.iloc[0].status}"
        lines.append(text + ".")
    return lines


def gamma_p_study(frame) -> list:
    """The γ_p study of Case 2 and the TBG, each ripple beside its run at dt/2."""
    lines = [
        "Each cell: the claim's error, settling into 1 mm, the largest torque ripple RMS over "
        "the joints at dt and at dt/2 (*numerical* where it moves by more than the rule's "
        "fraction; the sweep's table keeps the RMS, not the frequency), and whether the run "
        "chatters by the rule table.",
        "",
    ]
    for c in ("case2", "tbg"):
        metric = "RMS error over the last third" if c == "case2" else "error at t_b"
        lines += [
            f"**{'Case 2' if c == 'case2' else 'TBG'}** ({metric}):",
            "",
            "| γ_p (m/s²) | " + " | ".join(READINGS) + " |",
            "|---|" + "---|" * len(READINGS),
        ]
        by = {g: frame[frame["name"] == f"γ_p {c} [{g}]"].set_index("gamma_p") for g in READINGS}
        fine = {g: frame[frame["name"] == f"γ_p {c} dt/2 [{g}]"].set_index("gamma_p")
                for g in READINGS}
        for value in GAMMA_P_GRID:
            cells = []
            for g in READINGS:
                row, half = by[g].loc[value], fine[g].loc[value]
                if row["status"] != "complete" or half["status"] != "complete":
                    cells.append(f"{row['status']} (dt/2: {half['status']})")
                    continue
                err = row["rms_error_m"] if c == "case2" else row["error_at_t_b_m"]
                a, b = row["ripple_rms_max_Nm"], half["ripple_rms_max_Nm"]
                moves = ripple_moves([a], [0.0], [b], [0.0])
                cells.append(
                    f"{format_mm(err)}, {format_settling(row['settling_time_s'])}, ripple "
                    f"{a:.3g} / {b:.3g} N·m" + (" **numerical**" if moves else "")
                    + (" (chatters)" if row["chatters"] and half["chatters"] else "")
                )
            tag = " (Table 2)" if value == 0.01 else ""
            lines.append(f"| {value:g}{tag} | " + " | ".join(cells) + " |")
        lines.append("")
        for g, label in READINGS.items():
            rows = by[g][by[g]["status"] == "complete"]
            err = rows["rms_error_m"] if c == "case2" else rows["error_at_t_b_m"]
            if not len(err):
                continue
            quiet = rows[~(rows["chatters"] & fine[g].loc[rows.index, "chatters"])]
            quiet_err = err.loc[quiet.index]
            text = (
                f"- {label}: the smallest {metric} on the grid is {format_mm(err.min())} at "
                f"γ_p = {err.idxmin():g} m/s²"
            )
            text += (
                f"; the best run that does not chatter is γ_p = {quiet_err.idxmin():g} "
                f"({format_mm(quiet_err.min())})."
                if len(quiet_err)
                else "; every run of the grid chatters."
            )
            lines.append(text)
        lines.append("")
    return lines


def kd_rows(scenarios: dict, results: dict) -> dict:
    """Per (reading, K_d factor, γ_p): what the K_d × γ_p table shows, at dt and at dt/2.

    ``scenarios`` and ``results`` are keyed like
    :func:`~cartesian_smc.study.reproduce_setup.kd_scenarios`.
    """
    from .building import build

    rows = {}
    for (reading, factor, gamma_p, step), r in results.items():
        if step != "dt":
            continue
        half = results[(reading, factor, gamma_p, "dt/2")]
        controller = build(scenarios[(reading, factor, gamma_p, step)])[1]
        fine_controller = build(scenarios[(reading, factor, gamma_p, "dt/2")])[1]
        d, d2 = sliding_diagnostics(controller, r), sliding_diagnostics(fine_controller, half)
        c, c2 = chattering(r), chattering(half)
        e = error_norm(r)
        rows[(reading, factor, gamma_p)] = {
            "sliding_from_s": d["sliding_from_s"],
            "sliding_from_fine_s": d2["sliding_from_s"],
            "forms": sliding_forms(d["sliding_from_s"], r.t[-1] - r.t[0]),
            "forms_fine": sliding_forms(d2["sliding_from_s"], half.t[-1] - half.t[0]),
            "rms_error_m": float(np.sqrt(np.mean(e[steady_window(r)] ** 2))),
            "peak_torque_Nm": np.abs(r.u).max(axis=0).tolist(),
            "ripple_rms_Nm": c["ripple_rms_Nm"].tolist(),
            "ripple_rms_fine_Nm": c2["ripple_rms_Nm"].tolist(),
            "ripple_frequency_Hz": c["ripple_frequency_Hz"].tolist(),
            "ripple_frequency_fine_Hz": c2["ripple_frequency_Hz"].tolist(),
            "numerical": ripple_moves(c["ripple_rms_Nm"], c["ripple_frequency_Hz"],
                                      c2["ripple_rms_Nm"], c2["ripple_frequency_Hz"]),
            "chatters": chatters(r, half),
        }
    return rows


def kd_study(rows: dict) -> list:
    """The K_d × γ_p study of Case 2 as Markdown: where the sliding mode forms, at what torque."""
    K_d = PAPER_GAINS["case2"]["K_d"]
    lines = [
        "Theorem 2 asks for K_d2 \"large enough\" as well as γ_p; Table 2's K_d is "
        f"({_cells(K_d, 'g')}) N·m·s/rad. Case 2 with K_d × {{{_cells(KD_FACTORS, 'g')}}} and "
        f"γ_p ∈ {{{_cells(KD_GAMMA_P, 'g')}}} m/s², each at dt and dt/2. Each cell: *sliding "
        f"from* (abs S_e ≤ {SLIDING_BAND * 1e3:g} mm/s on both axes to the end) at dt / dt/2, "
        "the RMS error over the last third, the peak torque per joint, and the torque ripple "
        "RMS per joint at dt / dt/2 (*numerical* where it moves).",
        "",
    ]
    for reading, label in READINGS.items():
        lines += [
            f"*{label}*:",
            "",
            "| K_d factor | " + " | ".join(f"γ_p = {g:g}" for g in KD_GAMMA_P) + " |",
            "|---|" + "---|" * len(KD_GAMMA_P),
        ]
        for factor in KD_FACTORS:
            cells = []
            for gamma_p in KD_GAMMA_P:
                r = rows[(reading, factor, gamma_p)]
                cells.append(
                    f"{format_settling(r['sliding_from_s'])} / "
                    f"{format_settling(r['sliding_from_fine_s'])}"
                    + (" **sliding**" if r["forms"] and r["forms_fine"] else "")
                    + f"; {format_mm(r['rms_error_m'])}; peak {_cells(r['peak_torque_Nm'], '.3g')}"
                    f" N·m; ripple {_cells(r['ripple_rms_Nm'], '.2g')} / "
                    f"{_cells(r['ripple_rms_fine_Nm'], '.2g')} N·m"
                    + (" **numerical**" if r["numerical"] else "")
                )
            lines.append(f"| × {factor:g} | " + " | ".join(cells) + " |")
        lines.append("")
        sliding = [(f, g) for (rd, f, g), r in rows.items()
                   if rd == reading and r["forms"] and r["forms_fine"]]
        if sliding:
            earliest = min(sliding, key=lambda k: rows[(reading, *k)]["sliding_from_s"])
            r = rows[(reading, *earliest)]
            lines.append(
                f"- A sliding mode forms at both steps in {len(sliding)} of "
                f"{len(KD_FACTORS) * len(KD_GAMMA_P)} runs ("
                + ", ".join(f"K_d × {f:g}, γ_p = {g:g}" for f, g in sliding)
                + f"); earliest at K_d × {earliest[0]:g}, γ_p = {earliest[1]:g}: from "
                f"{format_settling(r['sliding_from_s'])}, RMS error {format_mm(r['rms_error_m'])}, "
                f"peak torque {_cells(r['peak_torque_Nm'], '.3g')} N·m"
                + (", its ripple numerical (it moves with the step: a discrete-time sliding "
                   "mode switching at the integrator's rate)" if r["numerical"] else "")
                + "."
            )
        else:
            lines.append("- No run of the grid forms a sliding mode at both steps.")
        table2 = [g for (rd, f, g), r in rows.items() if rd == reading and f == 1.0 and r["forms"]]
        lines.append(
            "- With Table 2's K_d (× 1) a sliding mode forms for γ_p ∈ "
            f"{{{_cells(table2, 'g')}}}." if table2 else
            "- With Table 2's K_d (× 1) no γ_p of the grid forms a sliding mode."
        )
        lines.append("")
    return lines


def sliding_table(diagnostics, scenarios) -> list:
    """The sliding diagnostics of the runs of Case 2 and the TBG, one row each."""
    lines = [
        "| run | reading | γ_p (m/s²) | abs S_x(0) (m/s) | abs S_e(0) (m/s) | abs u(0) (N·m) | "
        f"sliding from (abs S_e ≤ {SLIDING_BAND * 1e3:g} mm/s) | a sliding mode forms | "
        "max abs S_e, last third (m/s) | sign switches per step, last third |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (name, reading), (d, duration) in diagnostics.items():
        gains = {**PAPER_GAINS[scenarios[(name, reading)].controller],
                 **scenarios[(name, reading)].gains}
        gamma = gains["gamma_p"]
        gamma = gamma[0] if isinstance(gamma, (list, tuple)) else gamma
        lines.append(
            f"| {name} | {reading} | {gamma:g} | {d['S_x0_norm']:.3g} | {d['S_e0_norm']:.3g} | "
            f"{d['u0_norm']:.3g} | {format_settling(d['sliding_from_s'])} | "
            f"{'yes' if sliding_forms(d['sliding_from_s'], duration) else 'no'} | "
            f"{_cells(d['max_abs_S_e_last_third'], '.3g')} | "
            f"{_cells(d['switch_rate_last_third'], '.2f')} |"
        )
    return lines
