"""The command line end to end, checking the files a user opens."""

import json
import re

import numpy as np
import pandas as pd
import pytest

from cartesian_smc.cli import main
from cartesian_smc.io.result import Result
from cartesian_smc.study import Scenario, run
from cartesian_smc.study import reproduce as reproduce_module
from cartesian_smc.study.report import (
    NOT,
    SMOOTHER,
    format_mm,
    smoothness_verdict,
    tracking_verdict,
)

PNG = b"\x89PNG\r\n\x1a\n"


def _is_png(path):
    return path.read_bytes()[:8] == PNG and path.stat().st_size > 10_000


def test_simulate_writes_result_figures_summary(tmp_path, capsys):
    status = main(
        [
            "simulate",
            "--controller",
            "tbg",
            "--gamma-p",
            "20",
            "--duration",
            "0.5",
            "--out",
            str(tmp_path),
        ]
    )
    assert status == 0
    printed = capsys.readouterr().out
    for name in ("tbg.npz", "tbg.png", "tbg_inputs.png", "summary.json"):
        assert (tmp_path / name).is_file() and f"wrote {tmp_path / name}" in printed
    r = Result.load(tmp_path / "tbg.npz")
    assert r.controller == "tbg" and len(r.t) == 501 and r.scenario["gains"]["gamma_p"] == 20
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["run"]["final_error_m"] < 1e-3  # measured 0.07 mm after t_b = 0.4 s
    assert _is_png(tmp_path / "tbg.png")


@pytest.mark.parametrize(
    "args, message",
    [
        (["--K-d", "-5"], "K_d must be positive definite"),
        (["--K-d", "20,30;30,20"], "K_d must be positive definite: its smallest eigenvalue is -10"),
        (["--K-d", "20,1;2,20"], "K_d must be a finite symmetric 2x2 matrix, got [[20.0, 1.0], "),
        (["--K-d", "20,1;1"], "gains.K_d: expected a square matrix: 2 rows of 2 numbers, got "),
        (["--dt", "0.003", "--duration", "0.5"], "not a multiple of dt"),
        (["--period", "0"], "period: expected a number > 0, got 0.0"),
    ],
)
def test_simulate_refuses_bad_input(tmp_path, capsys, args, message):
    status = main(["simulate", "--controller", "case2", "--out", str(tmp_path), *args])
    assert status == 2 and message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_simulate_takes_a_full_K_d_matrix_as_a_scenario_file_does(tmp_path, capsys):
    """`--K-d '20,1;1,20'`: rows separated by ';', the run a scenario with that matrix gives."""
    args = ["simulate", "--controller", "case2", "--duration", "0.1", "--K-d", "20,1;1,20"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    recorded = Result.load(tmp_path / "case2.npz")
    assert np.array_equal(recorded.scenario["gains"]["K_d"], [[20.0, 1.0], [1.0, 20.0]])
    scenario = Scenario("case2", gains={"K_d": [[20.0, 1.0], [1.0, 20.0]]}, duration=0.1)
    np.testing.assert_array_equal(recorded.u, run(scenario).u)
    with pytest.raises(SystemExit) as info:
        main([*args[:-1], "20,x;1,20", "--out", str(tmp_path / "bad")])
    assert info.value.code == 2
    assert "--K-d: expected a matrix as rows of comma-separated numbers separated by ';', got " \
        "'20,x;1,20'" in capsys.readouterr().err


def test_help_is_complete(capsys):
    for command in ("reproduce", "simulate"):
        with pytest.raises(SystemExit) as info:
            main([command, "--help"])
        assert info.value.code == 0
    text = capsys.readouterr().out
    for option in ("--out", "--ambiguities", "--controller", "--gamma-p", "--sign", "--noise-q"):
        assert option in text
    assert "%%" not in text


_NUMBER = r"[-+\d.e]+"


def _numbers(text):
    return [float(v) for v in re.findall(_NUMBER, text)]


def _ripple_over(measured, after):
    """Whether the ripple p-p / limit stated after ``after`` exceeds 1 % on some joint."""
    part = measured.split(after, 1)[1]
    percents = re.search(r"\(([^)]*%)", part).group(1)
    return any(v > 1.0 for v in _numbers(percents.replace("%", "")))


def _expected(measured):
    """The verdict the rule table gives for a claim's measured text (as the report prints it)."""
    if measured.startswith("over t ≥"):
        worst, rms = _numbers(re.search(r"max (\S+) mm, RMS (\S+) mm", measured).group(0))
        verdict = tracking_verdict(worst * 1e-3, rms * 1e-3)
        loud = _ripple_over(measured, "ripple p-p") and _ripple_over(measured, "at dt/2: p-p")
        return f"{verdict}, with chattering" if loud and verdict != NOT else verdict
    tv = re.search(r"over t ≤ \S+ s: (.*?) N·m/s \(Case 2\) against (.*?) N·m/s \(Case 1\); "
                   r"over the last third: (.*?) against (.*?) N·m/s", measured).groups()
    tr2, tr1, st2, st1 = (np.array(_numbers(g)) for g in tv)
    quiet = not (_ripple_over(measured, "ripple p-p") and _ripple_over(measured, "at dt/2: p-p"))
    return smoothness_verdict(quiet, bool(np.all(tr2 <= SMOOTHER * tr1)),
                              bool(np.all(st2 <= SMOOTHER * st1)))


def check_verdicts_follow_the_rule_table(report):
    """Every claim's verdict in ``report`` is the one the rule table gives for its own numbers."""
    assert "## Verdict rules" in report and "| claim | reproduced | partly | not reproduced |" \
        in report
    judged = 0
    for line in report.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        found = [m.groups() for c in cells if (m := re.match(r"^\*\*(.+?)\*\*: (.*)$", c))]
        if len(cells) == 3 and re.match(r"^\*\*(.+)\*\*$", cells[2]):
            found.append((cells[2].strip("*"), cells[1]))
        for verdict, measured in found:
            assert verdict == _expected(measured), (verdict, measured)
            judged += 1
    return judged


def test_reproduce_ambiguities_writes_its_report(tmp_path, monkeypatch, capsys):
    """`reproduce --ambiguities` end to end (the TBG gain "switch", α(0) = 0, once failed).

    Only that reading of the five is rerun here, to keep the test short (about 45 s on two
    busy cores); the others go through the same code.
    """
    switch = "TBG: α = 2.2 only after t_b (switch)"
    monkeypatch.setattr(reproduce_module, "AMBIGUITIES",
                        {switch: reproduce_module.AMBIGUITIES[switch]})
    status = main(["reproduce", "--ambiguities", "--no-animations", "--no-robustness",
                   "--out", str(tmp_path)])
    assert status == 0, capsys.readouterr().err
    report = (tmp_path / "report.md").read_text()
    table = report.split("## Other open readings of the paper")[1].split("##")[0]
    rows = [line for line in table.splitlines() if line.startswith(f"| {switch}")]
    assert len(rows) == 2  # both gravity readings
    for row in rows:  # four claims, each "with Table 2's gains / tuned"
        assert len(re.findall(r"(?:reproduced|partly)[^|/]* / ", row)) == 4
    # 8 claims with Table 2's gains (4 per reading) and 8 with the tuned γ_p
    assert check_verdicts_follow_the_rule_table(report) == 16
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key, m in summary["runs"].items():
        assert m["at_half_step"]["duration_s"] == m["duration_s"]  # each run also at dt/2
        if key.startswith(("case1", "case2")):  # the claims' window is the summary's
            assert f"max {format_mm(m['max_error_m'])}, RMS {format_mm(m['rms_error_m'])}" \
                in report, key
    assert _is_png(tmp_path / "ripple_normal.png")


@pytest.mark.slow
def test_reproduce_end_to_end(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    # one progress line per phase: the runs (each distinct one once), the drawings, the benchmark
    assert "experiments (2 gravity readings), each also at dt/2, the studies (150 runs)" in err
    assert "drawing " in err and "benchmarking the 8 controllers" in err
    for reading in ("in_plane", "normal"):
        for stem in ("fig2_case1", "fig3_case2", "fig4_inputs", "fig5_tbg", "fig5_tbg_tuned",
                     "fig4_inputs_tuned", "paths"):
            assert _is_png(tmp_path / f"{stem}_{reading}.png"), stem
        for name in ("case1", "case2", "tbg", "case2_tuned", "tbg_tuned", "case2_vs_case1"):
            html = (tmp_path / f"{name}_{reading}.html").read_text()
            assert html.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in html, name
            assert len(html) > 800_000, name
        for name in ("case1", "case2", "tbg"):
            r = Result.load(tmp_path / f"{name}_{reading}.npz")
            assert r.status == "complete" and np.isclose(r.t[-1], 3.0)
            assert r.scenario["gravity"] == reading
    rows = (tmp_path / "studies" / "rows.csv").read_text().splitlines()
    assert len(rows) == 1 + 150  # 122 and the γ_p grids again at dt/2
    text = (tmp_path / "summary.json").read_text()
    summary = json.loads(text, parse_constant=lambda c: pytest.fail(f"bare {c} in summary.json"))
    assert len(summary["runs"]) == 10
    assert summary["runs"]["case1_normal"]["final_error_m"] < 1e-3  # measured 0.12 mm
    assert summary["runs"]["case1_in_plane"]["final_error_m"] > 1e-2  # measured 14.4 mm
    assert summary["runs"]["case1_in_plane"]["exceeds_effort_limit"]  # 1069 N·m > 100 N·m
    report = (tmp_path / "report.md").read_text()
    # both readings in the headline, each with its own verdict column
    head = report.split("## The paper's claims, with the paper's gains")[1].split("##")[0]
    assert "gravity in the plane (vertical arm)" in head and "gravity normal to the plane" in head
    case1_row = next(line for line in head.splitlines() if line.startswith("| Theorem 1"))
    # in the plane: max 14.4 mm, RMS 12.1 mm over t ≥ 2 s; normal to it: max 0.53 mm
    assert "**not reproduced**" in case1_row and "**reproduced**" in case1_row
    assert "Ĵ = 1.95 J exactly" in report and "of 5" in head
    # the studies the verdicts rest on are in the report, and no study it did not run
    assert "## The role of adaptation (Case 1, Γ study)" in report and "| 10 |" in report
    assert "## γ_p study" in report and "| 5 |" in report and "**numerical**" in report
    assert "reproduced, with chattering" in report and "**exceeds**" in report
    assert "relative degree two" in report and "--ambiguities" not in report
    assert "this project's assumption" in report and "robustness/" not in report
    assert "## K_d × γ_p study (Case 2)" in report and "**sliding**" in report
    assert _is_png(tmp_path / "studies" / "kd_gamma_p.png")
    assert check_verdicts_follow_the_rule_table(report) == 16
    assert len(summary["kd_gamma_p"]) == 24
    # the comparison is the benchmark's (its report protocol), pointing to the full one's
    section = report.split("## Compared with the baselines")[1].split("\n## ")[0]
    assert "**report protocol** (`Protocol.report()`" in section
    assert "benchmarks/results/benchmark/leaderboard.md" in section
    assert "### Benchmark: every controller tuned by the same search" in section
    assert "4 trials × 1 tuning case = 4 closed-loop runs" in section
    board = pd.read_csv(tmp_path / "benchmark" / "leaderboard.csv")
    assert len(board) == 8 + 3 and (board["peak_over_limit"] <= 1.0 + 1e-12).all()
    assert set(board["source"]) == {"tuned", "Table 2"} and "| 11 | " in section
