"""Every benchmark script runs (with a tiny repeat count) so that none rots."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).resolve().parents[1] / "benchmarks").glob("bench_*.py"))
#: What each script writes beside its table (JSON with machine information, a chart).
OUTPUTS = {
    "bench_controllers": ("controllers.json", "controllers.png"),
    "bench_peers": ("peers.json", "peers.png"),
    "bench_sweeps": ("sweeps.json", "sweeps.png"),
}
#: Extra arguments keeping a script short (the sweep benchmark's size is its point count).
EXTRA = {"bench_sweeps": ["--points", "6"]}


def _run(script, tmp_path):
    return subprocess.run(
        [sys.executable, str(script), "--repeats", "3", "--number", "2", "--out", str(tmp_path)]
        + EXTRA.get(script.stem, []),
        check=True,
        capture_output=True,
        text=True,
        timeout=600,
    ).stdout


@pytest.mark.parametrize("script", BENCHMARKS, ids=[p.stem for p in BENCHMARKS])
def test_benchmark_script_runs(script, tmp_path):
    out = _run(script, tmp_path)
    assert "µs" in out
    if script.stem in ("bench_controllers", "bench_sweeps"):  # issue 25's targets, each measured
        lines = [line for line in out.splitlines() if line.startswith("target: ")]
        expected = 7 if script.stem == "bench_controllers" else 1
        assert len(lines) == expected and all("measured " in line for line in lines), lines
    if script.stem == "bench_controllers":  # the load the ratios were measured at
        assert "load average (1, 5, 15 min): start " in out
    for name in OUTPUTS.get(script.stem, ()):
        path = tmp_path / name
        assert path.is_file() and path.stat().st_size > 0, name
        if name.endswith(".json"):
            payload = json.loads(path.read_text())
            assert payload["machine"]["python"] and payload["machine"]["cores"] >= 1
            assert payload["rows"] and all(r.get("median", 1.0) > 0 for r in payload["rows"])
        else:
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_peers_agree_with_pinocchio_to_1e9(tmp_path):
    """The peers of the test environment are cross-checked, not skipped."""
    script = next(p for p in BENCHMARKS if p.stem == "bench_peers")
    out = _run(script, tmp_path)
    assert "mujoco" in out and "roboticstoolbox-python" in out and "skipped" not in out
    for row in ("MuJoCo mj_step (RK4)", "roboticstoolbox rne", "cartesian_smc rk4_step + ABA"):
        assert out.count(f"  {row}  ") == 1, row  # one row of the table
    differences = json.loads((tmp_path / "peers.json").read_text())["largest_relative_differences"]
    assert len(differences) == 4 and max(differences.values()) <= 1e-9


def test_a_timing_chart_draws_its_bars_in_the_unit_it_names():
    from cartesian_smc.study.timing import Timing
    from cartesian_smc.view import plots

    sweep = Timing("batched, 1 worker", 0.85e6, 0.80e6, 0.90e6, 3, 1)  # 0.85 s, in µs
    fig = plots.timing_figure([sweep], "one sweep", unit="s", per="sweep")
    ax = fig.axes[0]
    assert ax.get_xlabel().startswith("median time per sweep (s, log scale)")
    (bar,) = ax.patches
    assert bar.get_width() == pytest.approx(0.85)
    assert [t.get_text() for t in ax.texts] == ["0.85"]
    with pytest.raises(ValueError, match="unit must be one of .*'min'"):
        plots.timing_figure([sweep], "one sweep", unit="min")
