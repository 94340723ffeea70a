"""The text of ``report.md``: every verdict by the one rule table, each beside its figure."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model.robots import PAPER_Q0
from .metrics import BAND, CHATTERING_LIMIT_FRACTION
from .report import format_mm, format_settling, render_claims, robustness_section, rule_table
from .reproduce_setup import READINGS, RUNS, SEEDS, TUNED_GAMMA_P, verdicts
from .reproduce_studies import gamma_p_study, gamma_study, kd_study, sliding_table
from .ripple import ripple_moves

__all__ = ["ReportInputs", "render_report"]


@dataclass
class ReportInputs:
    """What the report is written from (filled in by :func:`~.reproduce.reproduce`).

    ``results``/``fine``/``scenarios`` are keyed (run, reading), ``fine`` at dt/2;
    ``summary`` by "run_reading"; ``diagnostics`` (run, reading) → (sliding
    diagnostics, duration s); ``frame`` the studies' sweep table; ``kd_rows``
    from :func:`~.reproduce_studies.kd_rows`; ``benchmark`` the folder of the
    benchmark (its report protocol); ``ambiguity_rows`` (label, claims with Table 2's
    gains, tuned).
    """

    animations: bool = True
    results: dict = field(default_factory=dict)
    fine: dict = field(default_factory=dict)
    scenarios: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)
    frame: object = None
    kd_rows: dict | None = None
    benchmark: object = None
    ambiguity_rows: list | None = None


def _cells(values, fmt) -> str:
    return ", ".join(format(v, fmt) for v in values)


def _claims(inputs, reading):
    runs = {k: inputs.results[(k, reading)] for k in RUNS}
    return verdicts(runs, {k: inputs.fine[(k, reading)] for k in RUNS})


def _headline(inputs) -> list:
    """The claims with one verdict column per reading (and the seeded errors)."""
    claims = {g: _claims(inputs, g)[0] for g in READINGS}
    seeds = _seed_fractions(inputs.frame) if inputs.frame is not None else None
    head = "| claim of the paper | " + " | ".join(READINGS.values())
    sep = "|---|" + "---|" * len(READINGS)
    if seeds is not None:
        head += " | " + " | ".join(f"per-parameter errors, {g} ({SEEDS} seeds)" for g in READINGS)
        sep += "---|" * len(READINGS)
    lines = [head + " |", sep]
    for i, claim in enumerate(claims["in_plane"]):
        row = f"| {claim.paper} | " + " | ".join(
            f"**{claims[g][i].verdict}**: {claims[g][i].measured}" for g in READINGS
        )
        if seeds is not None:
            row += " | " + " | ".join(seeds[g].get(claim.key, "–") for g in READINGS)
        lines.append(row + " |")
    return lines


def _seed_fractions(frame) -> dict:
    """Per reading and claim: how many seeds of per-parameter errors meet the claim."""
    fractions = {}
    for reading in READINGS:
        rows = frame[frame["name"] == f"seeds [{reading}]"]
        fractions[reading] = {
            c: f"{int(r['meets_claim'].sum())} of {len(r)} reproduced"
            for c, r in rows.groupby("controller")
        }
        fractions[reading]["smooth"] = "–"
    return fractions


def _limits(summary) -> list:
    lines = [
        "The effort limits (200, 100 N·m in `urdf/planar_2dof.urdf`) are **this project's "
        "assumption**: the paper gives no actuator and no limit, and its simulation has "
        "none. Every comparison with them (this table, the chattering threshold of "
        f"{CHATTERING_LIMIT_FRACTION:.0%} of them) inherits the assumption.",
        "",
        "| run | reading | peak torque (N·m) | assumed effort limit (N·m) | peak / limit |",
        "|---|---|---|---|---|",
    ]
    exceeded = []
    for key, m in summary.items():
        name, reading = _run_and_reading(key)
        flag = " **exceeds**" if m["exceeds_effort_limit"] else ""
        if flag:
            exceeded.append(f"{name} ({reading})")
        lines.append(
            f"| {name} | {reading} | {_cells(m['peak_torque_Nm'], '.4g')} | "
            f"{_cells(m['effort_limit_Nm'], 'g')} | {_cells(m['peak_over_limit'], '.2f')}{flag} |"
        )
    lines += [
        "",
        (
            f"{len(exceeded)} runs ask for more torque than the assumed limits: "
            + ", ".join(exceeded)
            + ". None of these runs is clipped; `--saturate` (sweeps, `simulate`) clips at "
            "the limits."
        )
        if exceeded
        else "No run exceeds the assumed effort limits.",
    ]
    return lines


def _metrics(summary) -> list:
    """Every run's metrics; each ripple beside the same run's at dt/2."""
    lines = [
        "| run | reading | settling (1 mm) | RMS error, last third | TV, transient (N·m/s) | "
        "TV, last third (N·m/s) | ripple p-p (N·m) | p-p / limit | ripple RMS (N·m), dt / "
        "dt/2 | ripple frequency (Hz), dt / dt/2 | step check |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for key, m in summary.items():
        name, reading = _run_and_reading(key)
        h = m["at_half_step"]
        moves = ripple_moves(m["torque_ripple_rms_Nm"], m["torque_ripple_frequency_Hz"],
                             h["torque_ripple_rms_Nm"], h["torque_ripple_frequency_Hz"])
        lines.append(
            f"| {name} | {reading} | {format_settling(m['settling_time_s'])} | "
            f"{format_mm(m['rms_error_m'])} | {_cells(m['torque_tv_transient_Nm_per_s'], '.3g')}"
            f" | {_cells(m['torque_tv_steady_Nm_per_s'], '.3g')} | "
            f"{_cells(m['torque_ripple_peak_to_peak_Nm'], '.3g')} | "
            f"{_cells(m['torque_ripple_fraction'], '.2%')} | "
            f"{_cells(m['torque_ripple_rms_Nm'], '.3g')} / "
            f"{_cells(h['torque_ripple_rms_Nm'], '.3g')} | "
            f"{_cells(m['torque_ripple_frequency_Hz'], '.3g')} / "
            f"{_cells(h['torque_ripple_frequency_Hz'], '.3g')} | "
            f"{'**numerical**' if moves else 'the same'} |"
        )
    return lines


def _benchmark(folder) -> list:
    """The report's section on the baselines: the leaderboard of ``reproduce``'s benchmark."""
    from .benchmark.runner import leaderboard_section

    return [
        "The paper's three controllers beside five baselines: operational-space control "
        "(Khatib 1987), Jacobian-transpose PD with gravity compensation (Takegaki and Arimoto "
        "1981), a boundary-layer sliding mode (Slotine and Li 1991), adaptive Jacobian "
        "tracking (Cheah, Liu and Slotine 2006) and joint PD on an IK-resolved reference. "
        "They are compared by `cartesian-smc benchmark`: every controller's gains searched "
        "by the same seeded search with the same budget, scored on held-out per-parameter "
        "errors with the actuators saturated at the URDF's effort limits, gravity in the "
        "plane (the library's default reading) only. `reproduce` runs its **report "
        "protocol** (`Protocol.report()`: 4 trials on one tuning case per controller, 3 "
        "held-out cases), a miniature that fits in `reproduce`: the quick protocol would "
        "hold 348 runs, this one 65. Its search is too short to rank the controllers; the "
        "ranking is the full protocol's (32 trials × 8 tuning cases per controller, 20 "
        "held-out seeds per level, four perturbation families), committed in the "
        "repository as `benchmarks/results/benchmark/leaderboard.md` with its wall time "
        "and rerun by `cartesian-smc benchmark --robot paper --controllers all --out DIR`. "
        "This run's files are in `benchmark/` (`runs.csv`: every run, repeatable by "
        "`cartesian-smc simulate --scenario`).",
        "",
        leaderboard_section(folder, heading="###"),
        "![error against level](benchmark/error_vs_level_paper.png)",
        "",
    ]


def _run_and_reading(key: str):
    """("case2_tuned", "in_plane") from the summary key "case2_tuned_in_plane"."""
    for reading in READINGS:
        if key.endswith(f"_{reading}"):
            return key[: -len(reading) - 1], reading
    raise KeyError(key)


def _figures(stem: str) -> list:
    return [f"![{stem}, {g}]({stem}_{g}.png)" for g in READINGS] + [""]


def _setup(s) -> list:
    return [
        "## Set-up",
        "",
        "- Arm of Table 1 (`urdf/planar_2dof.urdf`). The paper does not say where gravity "
        "points, and its model (eq. 1, Property 3, the proof of Theorem 2) carries g(q): every "
        "run is made under both readings, " + " and ".join(f"*{v}*" for v in READINGS.values())
        + ", reported side by side.",
        f"- q(0) = {list(PAPER_Q0)} rad, q̇(0) = 0, {s.duration:g} s at dt = {s.dt * 1e3:g} ms "
        f"(RK4); every run whose ripple the report states is also run at dt = "
        f"{s.dt * 500:g} ms.",
        f"- Circle of radius 0.1 m about (0.55, 0) m, one revolution every {s.period:g} s "
        "(the paper does not state the speed; fundamental 1/3 Hz).",
        f"- Parameter error {s.dynamic_error:+.0%}, uniform: Θ̂ = {1 + s.dynamic_error:g} Θ, "
        f"and link lengths ×{1 + s.kinematic_error:g} for Ĵ (Case 2, TBG); Case 1 uses the "
        "exact J, as Theorem 1 requires. **A uniform kinematic error makes "
        f"Ĵ = {1 + s.kinematic_error:g} J exactly** (every length scaled by the same factor): "
        "a pure scalar, the mildest Jacobian error there is. The headline therefore also "
        "reports per-parameter errors (each parameter off by its own seeded draw within "
        "±95%), for which Ĵ is not a multiple of J.",
        "- Gains of Table 2; after t_b the TBG gain is α₂ = 2.2 + the TBG term (which is "
        "zero there). Runs called *tuned* raise γ_p by hand (Case 2: "
        f"{TUNED_GAMMA_P['case2']:g} m/s², TBG: {TUNED_GAMMA_P['tbg']:g} m/s²), values chosen "
        "from early trials that bring the error under 1 mm; not derived from the theory, and "
        "they do not imply a sliding mode (see the sliding table: whether one forms is "
        "measured there).",
        "",
        "## Verdict rules",
        "",
        "Every verdict of this report is computed by this one table:",
        "",
        *rule_table(),
        "",
        f"Error band {format_mm(BAND)}. Where the chattering threshold comes from: servo "
        "drives specify their own torque ripple at about 1–2 % of rated torque peak to peak, "
        "so a controller ripple below 1 % of the limit cannot be told from the drive's; the "
        "limit itself is this project's assumption (see *Actuator limits*). The torque's own "
        "RMS is no scale for chattering: it contains the static (gravity) load.",
        "",
    ]


def _sliding(inputs) -> list:
    kd = inputs.kd_rows or {}
    forms = [k for k, r in kd.items() if r["forms"] and r["forms_fine"]]
    start = [
        "## The sliding condition of Theorem 2",
        "",
        "The paper argues that the sliding mode S_e = 0 holds once γ_p > ζ (eqs. 27–29). "
        "That argument cannot be checked from a run:",
        "",
        "1. **It is circular as a measurement.** ζ bounds the time derivative of "
        "J(Ŝ_r2 + ΔJ Ẋ_r2), and Ẋ_r2 contains −γ_p σ, so ζ contains γ_p σ̇ terms itself: "
        "an instantaneous ζ estimated along a run follows γ_p.",
        "2. **The sign reaches S_e two integrations later (relative degree two).** "
        "sgn(S_e) sets σ̇; σ enters Ẋ_r2, hence u (eq. 17), hence q̈ and ẍ, hence Ṡ_e. "
        "Ṡ_e at a state does not depend on sgn(S_e) at all (a test evaluates the closed "
        "loop with the sign reversed and finds the same q̈ and Ṡ_e): the discontinuity "
        "appears in S̈_e. Part 2 of the proof treats it as if it entered Ṡ_e directly, the "
        "requirement of a first-order sliding mode; as written, that step does not hold. "
        "It does not follow that no sliding mode forms: "
        + (
            f"in {len(forms)} runs of the K_d × γ_p study below one does (S_e stays within "
            "the band at dt and dt/2), once K_d is raised above Table 2's, through the closed "
            "loop's dynamics rather than through eqs. 27–29."
            if forms
            else "but in no run of the K_d × γ_p study below does one form."
        ),
        "",
        "Theorem 2 is stated as local (\"small enough error in initial conditions\"), but "
        "locality is not what the runs test: every run starts on the sliding surface, "
        "S_e(0) = 0 and u(0) = 0 (the proof's equilibrium, columns below), however far "
        "(152 mm) the arm starts from the circle"
        + (", and the runs of the K_d × γ_p study that slide do so from that start."
           if forms else "."),
        "",
        *sliding_table(inputs.diagnostics, inputs.scenarios),
        "",
        "With Table 2's γ_p = 0.01 m/s² the closed loop is in effect the PD-like law "
        "u = −K_d2 (q̇ − Ĵ⁻¹(ẋ_d − α₂Δx + S_d)) plus a slow integral action; whether a "
        "sliding mode forms in each run is in the table above, by the rule table.",
        "",
        "## K_d × γ_p study (Case 2)",
        "",
    ]
    if inputs.kd_rows is None:
        return start + ["Not run (`--no-robustness`).", ""]
    return start + kd_study(inputs.kd_rows) + ["![K_d × γ_p](studies/kd_gamma_p.png)", ""]


def _ambiguities(rows) -> list:
    keys = [c.key for c in rows[0][1]]
    lines = [
        "## Other open readings of the paper",
        "",
        "Verdicts with the paper's gains / with the tuned γ_p, by the rule table (a run over "
        "the chattering threshold at dt is rerun at dt/2):",
        "",
        "| reading | " + " | ".join(keys) + " |",
        "|---|" + "---|" * len(keys),
    ]
    for label, paper, tuned in rows:
        lines.append(f"| {label} | " + " | ".join(
            f"{a.verdict} / {b.verdict}" for a, b in zip(paper, tuned, strict=True)) + " |")
    return lines + [""]


def render_report(inputs: ReportInputs) -> str:
    """``report.md`` from what :func:`~.reproduce.reproduce` ran."""
    frame, not_run = inputs.frame, ["Not run (`--no-robustness`).", ""]
    lines = [
        "# Reproduction report",
        "",
        "García-Rodríguez and Zegers, *Cartesian Controllers for Tracking of Robot "
        "Manipulators under Parametric Uncertainties*, Section 4, reproduced with "
        "cartesian_smc (Pinocchio, fixed-step RK4).",
        "",
        *_setup(inputs.scenarios[("case1", "in_plane")]),
        "## The paper's claims, with the paper's gains",
        "",
        *_headline(inputs),
        "",
        "Smoothness is judged in two windows: over the whole run a total variation is "
        "the transient's (Case 1 starts near 1000 N·m), so the claim is split into the "
        "transient and the last third (the *TV* columns of the metrics table); Fig. 4:",
        "",
        *_figures("fig4_inputs"),
        *_figures("fig2_case1"),
        *_figures("fig3_case2"),
        *_figures("fig5_tbg"),
        "## The same claims with the tuned γ_p",
        "",
    ]
    for g, label in READINGS.items():
        lines += [f"*{label}*:", "", render_claims(_claims(inputs, g)[1]), ""]
    lines += [
        "The tuned runs' torque ripple at dt and at dt/2 (the step check; a ripple that moves "
        "is the integrator's as much as the controller's):",
        "",
        *_figures("ripple"),
        *_figures("fig4_inputs_tuned"),
        *_figures("fig5_tbg_tuned"),
        "## The role of adaptation (Case 1, Γ study)",
        "",
    ]
    if frame is not None:
        case1 = inputs.results[("case1", "in_plane")]
        active = int(((case1.z[-1] - case1.z[0]) != 0).sum())
        lines += gamma_study(frame, active, case1.z.shape[1])
    else:
        lines += not_run
    lines += ["", *_sliding(inputs), "## γ_p study (Case 2 and the TBG)", ""]
    lines += gamma_p_study(frame) + ["![γ_p study](studies/error_vs_gamma_p.png)", ""] \
        if frame is not None else not_run
    lines += ["## Actuator limits", "", *_limits(inputs.summary), "",
              "## Metrics of every run", "", *_metrics(inputs.summary), "",
              "## Compared with the baselines", ""]
    lines += _benchmark(inputs.benchmark) if inputs.benchmark is not None else not_run
    lines += ["", "## Robustness: the uniform parameter error over which each claim holds", ""]
    if frame is None:
        lines += not_run
    else:
        for g, label in READINGS.items():
            rows = frame[frame["name"].str.endswith(f"[{g}]") & frame["param_error"].notna()]
            rows = rows[~rows["name"].str.startswith("seeds")]
            lines += [f"*{label}*:", "", *robustness_section(rows), ""]
        lines += ["![Robustness](studies/error_vs_param_error.png)", ""]
    if inputs.ambiguity_rows is not None:
        lines += _ambiguities(inputs.ambiguity_rows)
    lines += ["## Figures", "", *_figures("paths")]
    if inputs.animations:
        names = [f"{k}_{g}.html" for g in READINGS for k in (*RUNS, "case2_vs_case1")]
        lines += [
            "## Animations",
            "",
            "Standalone meshcat animations (open in any browser; `FILE.html#t=1.5` opens "
            "paused at t = 1.5 s): " + ", ".join(f"[{n}]({n})" for n in names) + ".",
            "",
        ]
    return "\n".join(lines)
