"""The leaderboard: per row, median error and interval, success, limits, ripple, cost, robustness.

Per leaderboard row (robot, controller, gain source), over its held-out runs:

* **median RMS error** over the per-parameter error cases (every level), a
  failed or chattering run counting as +∞, with a 95 % bootstrap interval of
  that median (:data:`BOOTSTRAP` resamples of the cases, seeded);
* **success rate** over the same cases: complete, not chattering and an RMS
  error over the last third ≤ the protocol's threshold;
* **robustness** (:data:`ROBUSTNESS_FORMULA`): the share of *all* held-out
  cases — every level, the uniform ±95 %, every perturbation family — that
  succeed, in [0, 1];
* peak |u| over the runs against the effort limit (the actuators saturate:
  never above 1) and the share of runs that reach it; the median ripple
  fraction; the controller's cost per evaluation (µs); what it knows.

Rows are ranked by robustness, then by the median error.  Text that reaches
Markdown (robot names, failure reasons) is escaped (:func:`markdown_text`).
"""

from __future__ import annotations

import math

import numpy as np

from ...io.markup import markdown_text
from .protocol import knows

__all__ = ["summarize", "markdown_text", "describe", "render", "ROBUSTNESS_FORMULA", "BOOTSTRAP",
           "AT_LIMIT"]

#: Bootstrap resamples of the median's interval.
BOOTSTRAP = 2000
#: A run "reaches the limit" when its peak |u| is at least this share of the effort limit.
AT_LIMIT = 0.999
#: The robustness score's definition, printed in the leaderboard.
ROBUSTNESS_FORMULA = (
    "robustness = (1/N) Σᵢ 1[run i complete, not chattering, RMS error ≤ threshold] over the "
    "N held-out cases of all families (every error level, the uniform ±95 %, each perturbation)"
)

def _success(rows, threshold):
    ok = (rows["status"] == "complete") & ~rows["chatters"].astype(bool)
    return ok & (rows["rms_error_m"] <= threshold)


def _errors(rows):
    """RMS errors (m), +∞ for a failed or chattering run."""
    ok = (rows["status"] == "complete") & ~rows["chatters"].astype(bool)
    return np.where(ok, rows["rms_error_m"].to_numpy(dtype=float), np.inf)


def _interval(errors, rng):
    """95 % bootstrap interval of the median (m)."""
    if len(errors) < 2:
        return float(np.median(errors)), float(np.median(errors))
    draws = rng.choice(errors, size=(BOOTSTRAP, len(errors)), replace=True)
    medians = np.median(draws, axis=1)
    return tuple(float(np.quantile(medians, q, method="inverted_cdf")) for q in (0.025, 0.975))


def summarize(frame, protocol, costs: dict):
    """One row per (robot, controller, source), ranked (module docstring).

    Parameters
    ----------
    frame : pandas.DataFrame
        The evaluation's runs (:func:`~.evaluation.evaluate`).
    protocol : Protocol
        Its threshold.
    costs : dict
        (robot, controller) → µs per evaluation.
    """
    import pandas as pd

    rng = np.random.default_rng(0)
    out = []
    for (robot, controller, source), rows in frame.groupby(
        ["robot", "controller", "source"], sort=False
    ):
        errors = rows[rows["family"] == "error"]
        e = _errors(errors)
        low, high = _interval(e, rng)
        record = {
            "robot": robot, "controller": controller, "source": source,
            "median_rms_mm": 1e3 * float(np.median(e)), "ci_low_mm": 1e3 * low,
            "ci_high_mm": 1e3 * high,
            "success_rate": float(_success(errors, protocol.success_m).mean()),
            "robustness": float(_success(rows, protocol.success_m).mean()),
            "peak_over_limit": float(np.nanmax(rows["peak_over_limit"].to_numpy(dtype=float),
                                               initial=math.nan)),
            "runs_at_limit": float((rows["peak_over_limit"] >= AT_LIMIT).mean()),
            "ripple_median": float(np.nanmedian(rows["ripple_max_fraction"]))
            if rows["ripple_max_fraction"].notna().any() else math.nan,
            "failed_runs": int((rows["status"] != "complete").sum()),
            "chattering_runs": int(rows["chatters"].astype(bool).sum()),
            "runs": len(rows),
            "cost_us": costs.get((robot, controller), math.nan),
            "knows": knows(controller),
        }
        for (family, level), part in rows.groupby(["family", "level"], sort=False):
            record[f"median_mm {_family(family, level)}"] = 1e3 * float(np.median(_errors(part)))
        out.append(record)
    table = pd.DataFrame(out)
    table = table.sort_values(["robot", "robustness", "median_rms_mm"],
                              ascending=[True, False, True], kind="stable")
    table.insert(0, "rank", table.groupby("robot").cumcount() + 1)
    return table.reset_index(drop=True)


def _family(family: str, level: float) -> str:
    return f"{family} {level:.0%}" if family != "uniform" else f"uniform ±{level:.0%}"


def _mm(value: float) -> str:
    if not math.isfinite(value):
        return "fails"
    return f"{value:.3g}"


def _families(protocol) -> str:
    if not protocol.perturbations:
        return "and no perturbation family"
    return (f"and one perturbation family at a time ({', '.join(protocol.perturbations)}) at "
            f"{protocol.perturbation_level:.0%}")


def _cost(value: float) -> str:
    return f"{value:.3g}" if math.isfinite(value) else "not timed"


def describe(protocol) -> str:
    """The protocol in one Markdown paragraph: search, cases, seeds, score (for the reader)."""
    cases = protocol.tuning_cases
    return (
        f"Protocol: gains searched by Optuna's TPE (seed {protocol.search_seed}), "
        f"{protocol.trials} trials × {cases} tuning case{'s' * (cases != 1)} = "
        f"{protocol.trials * cases} "
        "closed-loop runs per controller and robot, on per-parameter random errors at the "
        f"levels {', '.join(f'{e:.0%}' for e in protocol.levels)} with seeds ≥ 10000; "
        f"held out: each level × {protocol.seeds} seeds (seeds 0–{protocol.seeds - 1}; level "
        f"0 once), the uniform ±95 % error, {_families(protocol)}. "
        "Every run saturates the actuators at the URDF's effort limits. Objective and "
        "score: RMS task error over the last third; a run that fails or chatters "
        "(the report's measure, `cartesian_smc.study.metrics.chattering`) is a failure. Success: "
        "complete, not chattering, "
        f"RMS error ≤ {1e3 * protocol.success_m:g} mm. "
        f"{ROBUSTNESS_FORMULA}. Median and 95 % bootstrap interval over the "
        "per-parameter error cases (a failure counts as +∞: \"fails\")."
    )


def render(table, protocol, times: dict | None = None, heading: str = "#",
           computed: int | None = None) -> list:
    """Markdown lines of the leaderboard: the protocol, then per robot the ranked rows.

    ``heading`` is the level of the top heading ("#" for ``leaderboard.md``, "##" for a
    section of the report); ``times`` (s) and ``computed`` (runs simulated by this
    invocation, the others resumed) are stated when given.
    """
    sub = heading + "#"
    lines = [
        f"{heading} Benchmark: every controller tuned by the same search, scored on held-out "
        "errors",
        "",
        describe(protocol),
        "",
    ]
    if times:
        ran = f" ({computed} runs simulated, the others resumed)" if computed is not None else ""
        lines += ["Wall time: " + ", ".join(f"{k} {v:.0f} s" for k, v in times.items())
                  + f"{ran}.", ""]
    families = [c for c in table.columns if c.startswith("median_mm ")]
    for robot, rows in table.groupby("robot", sort=False):
        lines += [
            f"{sub} {markdown_text(robot)}",
            "",
            "| rank | controller | gains | robustness | median RMS error (mm) [95 % CI] | "
            "success | peak torque / limit (runs at limit) | ripple | cost (µs) | knows |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for _, r in rows.iterrows():
            lines.append(
                f"| {r['rank']} | {markdown_text(r['controller'])} | {markdown_text(r['source'])}"
                f" | {r['robustness']:.2f} | {_mm(r['median_rms_mm'])} "
                f"[{_mm(r['ci_low_mm'])}, {_mm(r['ci_high_mm'])}] | {r['success_rate']:.0%} | "
                f"{r['peak_over_limit']:.2f} ({r['runs_at_limit']:.0%}) | "
                f"{r['ripple_median']:.2%} | {_cost(r['cost_us'])} | {markdown_text(r['knows'])} |"
            )
        lines += [
            "",
            "Median RMS error (mm) per case family:",
            "",
            "| controller | gains | " + " | ".join(f.removeprefix("median_mm ")
                                                   for f in families) + " |",
            "|---|---|" + "---|" * len(families),
        ]
        for _, r in rows.iterrows():
            lines.append(f"| {markdown_text(r['controller'])} | {markdown_text(r['source'])} | "
                         + " | ".join(_mm(r[f]) for f in families) + " |")
        lines.append("")
    return lines
