"""Every benchmark script runs (with a tiny repeat count) so that none rots."""

import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).resolve().parents[1] / "benchmarks").glob("bench_*.py"))


@pytest.mark.parametrize("script", BENCHMARKS, ids=[p.stem for p in BENCHMARKS])
def test_benchmark_script_runs(script, tmp_path):
    out = subprocess.run(
        [sys.executable, str(script), "--repeats", "3", "--number", "2", "--out", str(tmp_path)],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    assert "µs" in out
