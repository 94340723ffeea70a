"""The benchmark's figures: error against the error level with its interval, and robustness."""

from __future__ import annotations

import textwrap

import numpy as np

from ...view.plots import subplots
from .leaderboard import BOOTSTRAP, _errors

__all__ = ["error_level_figure", "robustness_figure"]


def _label(controller: str, source: str) -> str:
    return controller if source == "tuned" else f"{controller} ({source})"


def error_level_figure(frame, robot: str):
    """Median RMS error (mm) against the per-parameter error level, 95 % bootstrap band.

    One colour per controller; Table 2's gains dashed.
    """
    rows = frame[(frame["robot"] == robot) & (frame["family"] == "error")]
    fig, ax = subplots(figsize=(8.5, 4.2))
    rng = np.random.default_rng(0)
    colors = {c: f"C{i % 10}" for i, c in enumerate(dict.fromkeys(rows["controller"]))}
    for (controller, source), part in rows.groupby(["controller", "source"], sort=False):
        levels, medians, lows, highs = [], [], [], []
        for level, runs in part.groupby("level"):
            e = 1e3 * _errors(runs)
            draws = np.median(rng.choice(e, size=(BOOTSTRAP, len(e))), axis=1)
            levels.append(100 * level)
            medians.append(np.median(e))
            lows.append(np.quantile(draws, 0.025, method="inverted_cdf"))
            highs.append(np.quantile(draws, 0.975, method="inverted_cdf"))
        medians, lows, highs = (np.array(a, dtype=float) for a in (medians, lows, highs))
        style = "--" if source != "tuned" else "-"
        shown = np.where(np.isfinite(medians), medians, np.nan)
        line = ax.plot(levels, shown, "o" + style, ms=4, color=colors[controller],
                       label=_label(controller, source))[0]
        ax.fill_between(levels, np.where(np.isfinite(lows), lows, np.nan),
                        np.where(np.isfinite(highs), highs, 1e3), color=line.get_color(),
                        alpha=0.12)
        failed = [lv for lv, m in zip(levels, medians, strict=True) if not np.isfinite(m)]
        if failed:
            ax.plot(failed, [1e3] * len(failed), "x", color=line.get_color(), ms=8)
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":", label="1 mm")
    ax.set_yscale("log")
    ax.set(xlabel="per-parameter error level (%)", ylabel="RMS error, last third (mm)")
    ax.set_title(f"{robot}: median over held-out seeds, 95 % bootstrap band "
                 "(✕ at 1 m: the median run fails)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def robustness_figure(table, robot: str, formula: str):
    """The robustness score of each leaderboard row, ranked."""
    rows = table[table["robot"] == robot]
    fig, ax = subplots(figsize=(8.5, 0.45 * len(rows) + 1.4))
    labels = [_label(c, s) for c, s in zip(rows["controller"], rows["source"], strict=True)]
    y = np.arange(len(rows))[::-1]
    ax.barh(y, rows["robustness"], color="tab:blue", alpha=0.8)
    for yi, value in zip(y, rows["robustness"], strict=True):
        ax.text(min(value + 0.01, 0.93), yi, f"{value:.2f}", va="center", fontsize=8)
    ax.set_yticks(y, labels, fontsize=8)
    ax.set_xlim(0, 1)
    ax.set_xlabel("robustness score\n" + textwrap.fill(formula, 110), fontsize=8)
    ax.set_title(f"{robot}: share of held-out cases that succeed", fontsize=10)
    return fig
