"""One writer per output folder, and a lock file that cannot be turned against another
file (issue 21, items 3 and 5).  Real files and real subprocesses."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cartesian_smc.errors import FolderInUseError
from cartesian_smc.io.locks import lock_folder
from cartesian_smc.io.result import Result
from cartesian_smc.study.scenario_file import load_scenario

CLI = [sys.executable, "-m", "cartesian_smc.cli"]


def _env():
    return {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}


def _simulate(out, *args):
    command = [*CLI, "simulate", "--controller", "tbg", "--out", str(out), *args]
    return subprocess.run(command, capture_output=True, text=True, env=_env(), timeout=300)


@pytest.mark.parametrize("kind", ["symlink", "hardlink", "fifo"])
def test_a_lock_file_that_is_not_a_plain_file_of_its_own_is_refused(tmp_path, kind):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    lock = out / "writer.lock"
    {"symlink": lambda: lock.symlink_to("../victim.txt"),
     "hardlink": lambda: os.link(victim, lock),
     "fifo": lambda: os.mkfifo(lock)}[kind]()
    match = {"symlink": "symbolic link", "hardlink": "2 names", "fifo": "not a regular file"}
    with pytest.raises(OSError, match=match[kind]):
        lock_folder(out, "writer.lock")
    assert victim.read_text() == "precious"


def test_simulate_through_a_planted_lock_link_leaves_the_victim(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / "writer.lock").symlink_to("../victim.txt")
    done = _simulate(out, "--duration", "0.5")
    assert done.returncode == 2 and "symbolic link" in done.stderr, done.stderr
    assert victim.read_text() == "precious" and not (out / "tbg.npz").exists()


def test_a_folder_held_by_another_process_is_refused_naming_it(tmp_path):
    with lock_folder(tmp_path, "writer.lock"):
        done = _simulate(tmp_path, "--duration", "0.5")
        assert done.returncode == 2 and f"pid {os.getpid()}" in done.stderr, done.stderr
        assert done.stderr.strip().count("\n") == 0 and not (tmp_path / "tbg.npz").exists()
        with pytest.raises(FolderInUseError, match="being written by another run"):
            lock_folder(tmp_path, "writer.lock")
    assert not (tmp_path / "writer.lock").exists()  # released: removed
    assert _simulate(tmp_path, "--duration", "0.5").returncode == 0
    assert not (tmp_path / "writer.lock").exists()


def test_a_lock_left_by_a_killed_writer_is_taken_over(tmp_path, spawn):
    holder = spawn(
        [sys.executable, "-c", "import sys, time; from cartesian_smc.io.locks import "
         "lock_folder; lock_folder(sys.argv[1], 'writer.lock'); print('held', flush=True); "
         "time.sleep(60)", str(tmp_path)], stdout=subprocess.PIPE, text=True, env=_env())
    assert holder.stdout.readline().strip() == "held"
    holder.kill()
    holder.wait()
    assert (tmp_path / "writer.lock").exists()  # SIGKILL: the file stays, its lock does not
    lock_folder(tmp_path, "writer.lock").release()


def test_two_simulate_runs_into_one_folder_leave_the_files_of_one(tmp_path, spawn):
    """The first (γ_p = 20, 60 s) holds the folder; the second (γ_p = 1) is refused while
    it runs; the first, interrupted, leaves its partial run, and every file left is its.

    The first run's sensor noise keeps it on the Python stepper (about 6 s for its 60 s):
    the compiled stages would finish it in about 1.3 s, before the second is refused."""
    command = [*CLI, "simulate", "--controller", "tbg", "--out", str(tmp_path),
               "--gamma-p", "20", "--duration", "60", "--noise-q", "1e-9"]
    first = spawn(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    deadline = time.monotonic() + 120
    while f"pid {first.pid}" not in _read(tmp_path / "writer.lock"):
        assert first.poll() is None and time.monotonic() < deadline, first.stderr.read()
        time.sleep(0.05)
    second = _simulate(tmp_path, "--gamma-p", "1", "--duration", "0.5")
    assert second.returncode == 2 and f"pid {first.pid}" in second.stderr, second.stderr
    first.send_signal(signal.SIGINT)
    assert first.wait(timeout=120) == 130
    summary = json.loads((tmp_path / "summary.json").read_text())
    scenario = load_scenario(tmp_path / "scenario.toml")
    recorded = Result.load(tmp_path / "tbg.npz")
    assert summary["scenario"]["gains"]["gamma_p"] == 20.0
    assert scenario.gains["gamma_p"] == 20.0 and recorded.scenario["gains"]["gamma_p"] == 20.0
    assert recorded.status == "stopped" and np.isclose(summary["scenario"]["duration"], 60.0)


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except FileNotFoundError:
        return ""


@pytest.mark.parametrize("planted", ["writer.lock", "rows.csv"])
def test_a_sweep_through_a_planted_link_leaves_the_victim(tmp_path, planted):
    """``ln -s ../victim.txt out/writer.lock; sweep --out out`` (and the same with rows.csv)."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / planted).symlink_to("../victim.txt")
    done = subprocess.run([*CLI, "sweep", "--controller", "case2", "--vary",
                           "param_error=0,0.5", "--duration", "0.05", "--workers", "1",
                           "--no-progress", "--out", str(out)],
                          capture_output=True, text=True, env=_env(), timeout=300)
    assert done.returncode == 2 and "symbolic link" in done.stderr, done.stderr
    assert planted in done.stderr and done.stderr.strip().count("\n") == 0
    assert victim.read_text() == "precious"


def test_a_run_and_a_sweep_exclude_each_other_in_one_folder(tmp_path):
    """Both take ``writer.lock``: a sweep into a folder a run holds is refused, and back."""
    from cartesian_smc.errors import SweepFolderError
    from cartesian_smc.study.sweep import grid, sweep

    points = grid(["case2"], [], 1, {"duration": 0.01})
    with lock_folder(tmp_path, writer="run"):
        with pytest.raises(SweepFolderError, match="being written by another run .pid"):
            sweep(points, tmp_path, workers=1)
    with lock_folder(tmp_path, writer="sweep"):
        done = _simulate(tmp_path, "--duration", "0.5")
        assert done.returncode == 2 and "being written by another sweep (pid" in done.stderr
    assert not (tmp_path / "rows.csv").exists() and not (tmp_path / "tbg.npz").exists()
