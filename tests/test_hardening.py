"""Bad input, hand edits, concurrency and interruption: each a clear error, nothing lost.

One test (or one parametrized case) per probe that used to end in a raw
traceback, a silent acceptance or lost work.
"""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import cartesian_smc as cs
from cartesian_smc.cli import main
from cartesian_smc.control import SlidingModeCartesian
from cartesian_smc.errors import NotASchedulerError, SimulationError, SweepFolderError
from cartesian_smc.io.files import write_text
from cartesian_smc.io.result import Result
from cartesian_smc.model.robots import load_robot
from cartesian_smc.sim.conditions import Conditions, Plant
from cartesian_smc.sim.simulator import simulate
from cartesian_smc.study import Scenario, build, paper_experiments
from cartesian_smc.study.sweep import grid, parse_vary, sweep
from cartesian_smc.trajectory import PAPER_CIRCLE, Circle

SHORT = {"duration": 0.3, "gravity": "normal"}
CLI = [sys.executable, "-m", "cartesian_smc.cli"]


def _children(pid: int) -> list:
    """Process ids whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


# ------------------------------------------------------------------ gains and scenarios
@pytest.mark.parametrize("value", [[20, 20], None, "x"])
def test_scalar_gains_refuse_per_axis_values_with_a_clear_message(value):
    est = cs.paper_arm().with_parameter_error(0.95, 0.95)
    with pytest.raises(ValueError, match="kappa must be one finite number"):
        SlidingModeCartesian(est, PAPER_CIRCLE, 50, 30, 0.01, value)


def test_cli_scalar_gain_given_per_axis_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["simulate", "--controller", "case2", "--kappa", "1,2", "--out", str(tmp_path)])
    assert info.value.code == 2 and "--kappa" in capsys.readouterr().err


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"gains": {"t_b": 100.0}}, "not before the end of the run"),
        ({"gains": {"t_b": 1e-12}}, "shorter than 10 steps"),
        ({"q0": (100.0, 0.9)}, "outside the limits of joint 'joint1'"),
    ],
)
def test_settings_the_run_cannot_honour_are_refused_when_built(changes, match):
    with pytest.raises(ValueError, match=match):
        build(paper_experiments(duration=0.5)["tbg"].replace(**changes))


def test_sign_width_is_checked_whichever_sign_is_used():
    with pytest.raises(ValueError, match="sign_width: expected a number > 0, got -1.0"):
        Scenario("case2", sign="exact", sign_width=-1.0)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Circle(phase=float("nan")), "phase must be a finite number"),
        (lambda: Circle(radius="a"), "radius must be a finite number"),
        (lambda: cs.paper_arm(rcond_min=float("nan")), "rcond_min must be in"),
        (lambda: Plant(cs.paper_arm(), Conditions(coulomb=(1, 2, 3))), "one per joint \\(2\\)"),
        (lambda: Conditions(noise_q="a"), "noise_q must be a finite number"),
    ],
)
def test_api_messages_name_the_value(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_a_nan_gain_schedule_is_refused_before_the_run():
    est = cs.paper_arm().with_parameter_error(0.0, 0.0)
    with pytest.raises(ValueError, match=r"alpha\(t\) must return 2 finite values"):
        SlidingModeCartesian(est, PAPER_CIRCLE, 50, lambda t: np.array([np.nan, 1.0]), 0.01, 20)


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_a_seed_that_is_not_a_non_negative_integer_is_refused_by_name(seed):
    with pytest.raises(ValueError, match=f"^scenario: seed: expected an integer.*, got {seed!r}"):
        Scenario("case2", seed=seed)
    with pytest.raises(ValueError, match="^noise_seed must be an integer ≥ 0"):
        Conditions(noise_seed=seed)
    with pytest.raises(ValueError, match="^seed must be an integer ≥ 0"):
        load_robot("paper").with_parameter_error(0.5, random=True, seed=seed)


def test_a_numpy_integer_seed_is_kept_as_an_int():
    scenario = Scenario("case2", seed=np.int64(3), conditions=Conditions(noise_seed=np.uint8(4)))
    assert type(scenario.seed) is int and type(scenario.conditions.noise_seed) is int


def test_max_speed_nan_is_refused():
    true = cs.paper_arm()
    controller = SlidingModeCartesian(true, PAPER_CIRCLE, 50, 30, 0.01, 20)
    with pytest.raises(ValueError, match="max_speed must be > 0"):
        simulate(true, controller, PAPER_CIRCLE, (-0.5, 0.9), duration=0.1, max_speed=np.nan)


def test_too_long_a_run_is_refused_before_allocating():
    start = time.perf_counter()
    with pytest.raises(ValueError, match="more than the 2000000 a run may record"):
        Scenario("case2", duration=1e6)
    assert time.perf_counter() - start < 1.0


# ------------------------------------------------------------------------ robot input
@pytest.mark.parametrize(
    "args, error, match",
    [
        (([0.1, 0.2], [0.0, 0.0]), TypeError, r"position\(\) takes 1 argument"),
        (("ab",), ValueError, "q must be 2 real numbers"),
        (([1j, 0.0],), ValueError, "q must be 2 real numbers"),
    ],
)
def test_robot_methods_name_the_argument(args, error, match):
    with pytest.raises(error, match=match):
        cs.paper_arm().position(*args)


def test_huge_but_finite_input_is_not_called_non_finite():
    assert np.all(np.isfinite(cs.paper_arm().position([1e308, 1e308])))


def _urdf_with(tmp_path, old, new):
    text = cs.urdf_path().read_text()
    assert old in text
    path = tmp_path / "edited.urdf"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "old, new, match",
    [
        ('<mass value="8"/>', '<mass value="-5"/>', "joint 'joint1' has mass -5"),
        ('izz="0.02"', 'izz="-0.5"', "one is negative"),
        ('ixx="0.001" ixy="0" ixz="0" iyy="0.02"', 'ixx="0.001" ixy="0" ixz="0" iyy="0.9"',
         "triangle inequality"),
    ],
)
def test_unphysical_urdf_inertias_are_refused_naming_the_body(tmp_path, old, new, match):
    with pytest.raises(cs.ModelError, match=match):
        cs.Robot.from_urdf(_urdf_with(tmp_path, old, new), frame="ee")


def test_negative_parameters_are_refused():
    arm = cs.paper_arm()
    with pytest.raises(cs.ModelError, match="mass -8"):
        arm.with_parameters(-arm.theta)


def test_fingerprint_sees_the_joint_types(tmp_path):
    path = _urdf_with(tmp_path, '<joint name="joint2" type="revolute">',
                      '<joint name="joint2" type="prismatic">')
    prismatic = cs.Robot.from_urdf(path, frame="ee", axes="xy")
    assert prismatic.fingerprint != cs.paper_arm().fingerprint


# ------------------------------------------------------------------------- simulation
def test_a_singular_jacobian_on_the_first_step_is_named_with_an_empty_partial_result():
    arm = cs.paper_arm()
    controller = SlidingModeCartesian(arm, PAPER_CIRCLE, 50, 30, 0.01, 20)
    with pytest.raises(SimulationError, match="singular") as info:
        simulate(arm, controller, PAPER_CIRCLE, [0.3, 0.0], duration=0.1)
    partial = info.value.result
    assert partial.status == "stopped" and partial.t.shape == (0,) and partial.q.shape == (0, 2)


@pytest.mark.parametrize(
    "args",
    [["--dt", "0.5", "--duration", "0.5"], ["--gamma-p", "1e6", "--duration", "0.5"]],
)
def test_a_diverged_simulate_writes_its_partial_result_and_exits_non_zero(
    tmp_path, capsys, args
):
    status = main(["simulate", "--controller", "case2", *args, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert status == 1 and "diverged" in err and str(tmp_path) in err
    assert len(err.strip().splitlines()) == 1
    partial = Result.load(tmp_path / "case2.npz")
    assert partial.status == "stopped" and "diverged" in partial.message
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["run"]["status"] == "stopped"


def test_simulate_rerun_never_leaves_a_summary_of_another_run(tmp_path, capsys):
    assert main(["simulate", "--controller", "case2", "--duration", "0.2",
                 "--out", str(tmp_path)]) == 0
    assert (tmp_path / "summary.json").is_file()
    # a refused rerun writes nothing; an accepted one removes the old summary first
    write_text(tmp_path / "summary.json", '{"old": true}')
    assert main(["simulate", "--controller", "case2", "--duration", "0.2", "--q0", "9", "0",
                 "--out", str(tmp_path)]) == 2
    assert json.loads((tmp_path / "summary.json").read_text()) == {"old": True}


def test_simulate_prints_metrics_and_exports_the_series(tmp_path, capsys):
    args = ["simulate", "--controller", "case2", "--duration", "0.2", "--noise-q", "1e-5",
            "--saturate", "--export", "csv", "--out", str(tmp_path)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "error over the last third" in out and "torque ripple" in out
    import pandas as pd

    frame = pd.read_csv(tmp_path / "case2.csv")
    assert len(frame) == 201 and {"t", "q[0]", "u[1]", "sigma[0]"} <= set(frame.columns)
    scenario = json.loads((tmp_path / "summary.json").read_text())["scenario"]
    assert scenario["conditions"]["noise_q"] == 1e-5 and scenario["conditions"]["saturate"]


# ------------------------------------------------------------------ files and folders
@pytest.mark.parametrize("kind", ["file", "under_file"])
def test_an_output_folder_that_cannot_be_one_is_a_one_line_error(tmp_path, capsys, kind):
    blocker = tmp_path / "blocker"
    blocker.write_text("x")
    out = blocker if kind == "file" else blocker / "sub"
    status = main(["simulate", "--controller", "case2", "--duration", "0.1", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and str(out) in err and ".part" not in err
    assert len(err.strip().splitlines()) == 1


def test_view_html_onto_a_directory_names_it(tmp_path, capsys):
    r = simulate_short(tmp_path)
    status = main(["view", str(r), "--html", str(tmp_path)])
    err = capsys.readouterr().err
    assert status == 2 and str(tmp_path) in err and "directory" in err.lower()


def simulate_short(tmp_path) -> Path:
    main(["simulate", "--controller", "case2", "--duration", "0.1", "--out", str(tmp_path)])
    return tmp_path / "case2.npz"


@pytest.mark.parametrize(
    "meta, match",
    [
        ([1, 2], "metadata is a list"),
        ({"controller": "case2", "robot": "x", "extra": 1}, "unknown keys \\['extra'\\]"),
        ({"robot": "x"}, "lacks \\['controller'\\]"),
    ],
)
def test_result_files_with_bad_metadata_are_named(tmp_path, meta, match):
    r = Result.load(simulate_short(tmp_path))
    path = tmp_path / "bad.npz"
    np.savez(path, meta=json.dumps(meta), **{k: getattr(r, k) for k in
                                            ("t", "q", "v", "x", "xdot", "x_d", "xdot_d", "u",
                                             "z")})
    with pytest.raises(ValueError, match=match):
        Result.load(path)


def test_stale_part_files_of_dead_writers_are_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    stale = tmp_path / f".report.md.{dead.stdout.strip()}.abcd.part"
    stale.write_text("half")
    live = tmp_path / f".report.md.{os.getpid()}.efgh.part"
    live.write_text("being written")
    write_text(tmp_path / "report.md", "whole")
    assert not stale.exists() and live.exists()
    assert (tmp_path / "report.md").read_text() == "whole"


# ------------------------------------------------------------------------------ sweeps
def test_a_sweep_point_whose_deadline_is_after_the_run_is_a_row(tmp_path):
    points = grid(["tbg"], [parse_vary("t_b=0.1,0.6")], base={"duration": 0.5})
    frame = sweep(points, tmp_path, workers=1, progress=False)
    assert frame["status"].tolist() == ["complete", "invalid"]
    assert "not before the end of the run" in frame["reason"][1]
    assert len((tmp_path / "rows.csv").read_text().splitlines()) == 3


def test_every_point_failing_before_its_claim_is_still_a_row(tmp_path):
    frame = sweep(grid(["tbg", "case2"], [parse_vary("param_error=0")],
                       base={"duration": 0.3}), tmp_path, workers=1, progress=False)
    assert frame["status"].tolist() == ["invalid", "complete"]


@pytest.mark.parametrize(
    "spec, match",
    [
        ("param_error=0:1:1e9", "more than a sweep may hold"),
        ("param_error=0,0", "appear more than once"),
    ],
)
def test_vary_specs_that_cannot_be_a_sweep_are_refused_at_once(spec, match):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        parse_vary(spec)
    assert time.perf_counter() - start < 1.0


def test_a_grid_too_large_is_refused_before_it_is_built():
    vary = [parse_vary("param_error=0:0.9:1000"), parse_vary("period=1:3:1000")]
    with pytest.raises(ValueError, match="1000000 points"):
        grid(["case2"], vary)


def _points():
    return grid(["case2"], [parse_vary("param_error=0,0.5,0.9")], base=SHORT)


def _edited(tmp_path, edit):
    sweep(_points(), tmp_path, workers=1, progress=False)
    rows = tmp_path / "rows.csv"
    rows.write_text(edit(rows.read_text()))
    return rows


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda t: t.replace(t.splitlines()[2].split(",")[1], "0123456789abcdef"),
         "line 3: point .* is not in this sweep"),
        (lambda t: "\n".join(t.splitlines()[:-1] + [t.splitlines()[-1][:30]]) + "\n",
         "line 4: .* fields where the header has"),
        (lambda t: "\n".join(t.splitlines()[1:]) + "\n", "line 1: the header is"),
        (lambda t: t + "garbage,line\n", "line 5:"),
        (lambda t: t + t.splitlines()[1] + "\n", "line 5: point 0 appears a second time"),
    ],
)
def test_a_hand_edited_rows_file_is_named_by_file_and_line(tmp_path, edit, match):
    rows = _edited(tmp_path, edit)
    with pytest.raises(SweepFolderError, match=match) as info:
        sweep(_points(), tmp_path, workers=1, progress=False)
    assert str(rows) in str(info.value) and "delete that line" in str(info.value)


def test_a_deleted_sweep_json_does_not_let_another_sweep_append(tmp_path):
    sweep(_points(), tmp_path, workers=1, progress=False)
    (tmp_path / "sweep.json").unlink()
    other = grid(["case2"], [parse_vary("period=2,3")], base=SHORT)
    with pytest.raises(SweepFolderError, match="header is"):
        sweep(other, tmp_path, workers=1, progress=False)
    # the same sweep may still resume and rewrite its sweep.json
    frame = sweep(_points(), tmp_path, workers=1, progress=False)
    assert len(frame) == 3 and (tmp_path / "sweep.json").is_file()


def test_a_corrupt_sweep_json_is_named(tmp_path):
    sweep(_points(), tmp_path, workers=1, progress=False)
    (tmp_path / "sweep.json").write_text("{not json")
    with pytest.raises(SweepFolderError, match="sweep.json is corrupt"):
        sweep(_points(), tmp_path, workers=1, progress=False)


def _sweep_cli(out, *extra):
    return [*CLI, "sweep", "--controller", "case2", "--vary", "param_error=-0.9:0.9:10",
            "--duration", "0.3", "--gravity", "normal", "--workers", "1", "--no-progress",
            "--out", str(out), *extra]


@pytest.mark.slow
def test_two_sweeps_started_on_one_folder_never_duplicate_a_row(tmp_path, spawn):
    first = spawn(_sweep_cli(tmp_path), stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)
    second = subprocess.run(_sweep_cli(tmp_path), capture_output=True, text=True, timeout=120)
    first.communicate(timeout=120)
    assert first.returncode == 0
    if second.returncode != 0:  # refused while the first held the folder
        assert second.returncode == 2 and "being written by another sweep" in second.stderr
        assert f"pid {first.pid}" in second.stderr
    rows = (tmp_path / "rows.csv").read_text().splitlines()
    ids = [line.split(",")[1] for line in rows[1:]]
    assert len(ids) == 10 and len(set(ids)) == 10


def test_a_scheduler_address_must_look_like_one(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["sweep", "--vary", "param_error=0", "--scheduler", "", "--out", str(tmp_path)])
    assert info.value.code == 2 and "tcp://HOST:PORT" in capsys.readouterr().err


@pytest.mark.slow
def test_a_server_that_is_not_a_dask_scheduler_is_named_within_the_timeout(tmp_path, spawn):
    pytest.importorskip("dask.distributed")
    server = spawn([sys.executable, "-m", "http.server", "0", "--bind", "127.0.0.1"],
                              stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        line = server.stdout.readline()  # "Serving HTTP on 127.0.0.1 port N ..."
        port = int(line.split(" port ")[1].split()[0])
        start = time.perf_counter()
        with pytest.raises(NotASchedulerError, match=f"127.0.0.1:{port}' is not a Dask"):
            sweep(_points(), tmp_path / "out", scheduler=f"tcp://127.0.0.1:{port}",
                  progress=False)
        assert time.perf_counter() - start < 20.0
    finally:
        server.kill()
        server.wait()


@pytest.fixture
def loopback_server():
    """``serve(reply)``: a TCP server on 127.0.0.1 that sends ``reply`` (or, for None, nothing)
    to each connection and closes it after at most 15 s; returns its port."""
    import socket
    import threading

    servers = []

    def serve(reply):
        server = socket.create_server(("127.0.0.1", 0))
        server.settimeout(15.0)
        servers.append(server)

        def answer():
            with contextlib.suppress(OSError):
                while True:
                    conn, _ = server.accept()
                    with conn:
                        if reply is None:
                            conn.settimeout(15.0)
                            conn.recv(1)  # until the client gives up
                        else:
                            conn.sendall(reply)

        threading.Thread(target=answer, daemon=True).start()
        return server.getsockname()[1]

    yield serve
    for server in servers:
        server.close()


@pytest.mark.parametrize("reply", [b"SSH-2.0-OpenSSH_9.6\r\n" * 4,
                                   b"HTTP/1.0 400 Bad Request\r\n\r\n"])
def test_a_sweep_on_a_server_that_is_not_a_dask_scheduler_says_so_and_exits_2(
        tmp_path, capsys, loopback_server, reply):
    pytest.importorskip("dask.distributed")
    address = f"tcp://127.0.0.1:{loopback_server(reply)}"
    start = time.perf_counter()
    code = main(["sweep", "--controller", "case2", "--vary", "param_error=0", "--duration",
                 "0.1", "--no-progress", "--scheduler", address, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.splitlines() == [f"cartesian-smc: error: {address!r} is not a Dask scheduler: the "
                                "server there answered in another protocol; give the address a "
                                "`dask scheduler` prints (tcp://HOST:PORT, port 8786 by default)"]
    assert time.perf_counter() - start < 15.0


@pytest.mark.slow
def test_a_server_that_never_answers_is_not_a_dask_scheduler_either(tmp_path, loopback_server):
    pytest.importorskip("dask.distributed")
    address = f"tcp://127.0.0.1:{loopback_server(None)}"
    with pytest.raises(NotASchedulerError, match="accepted the connection but did not answer"):
        sweep(_points(), tmp_path, scheduler=address, progress=False)


# ------------------------------------------------------------------- interruption
def _wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.slow
def test_ctrl_c_on_simulate_keeps_the_partial_run_and_exits_130(tmp_path, spawn):
    out = tmp_path / "run"
    proc = spawn(
        [*CLI, "simulate", "--controller", "case1", "--duration", "60", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    assert _wait_for(out.is_dir, 60)  # the folder is made once every check has passed
    time.sleep(1.0)  # into the run
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "interrupted (Ctrl-C)" in err and "partial result" in err
    partial = Result.load(out / "case1.npz")
    assert partial.status == "stopped" and 0 < partial.t[-1] < 60


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupting_a_sweep_leaves_no_worker_and_keeps_its_rows(tmp_path, sig, code, spawn):
    # Rows are written as batches finish: 256 points are at least four batches of 64
    # (sweep.batches.BATCH_SIZE), two after each other on each worker, so that the signal
    # sent once the first rows are in lands while the second ones run.
    command = _sweep_cli(tmp_path)
    command[command.index("--workers") + 1] = "2"
    command[command.index("param_error=-0.9:0.9:10")] = "param_error=-0.9:0.9:256"
    proc = spawn(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert _wait_for(lambda: len(_children(proc.pid)) >= 2, 30)
    rows = tmp_path / "rows.csv"
    assert _wait_for(lambda: rows.exists() and len(rows.read_text().splitlines()) > 2, 120)
    workers = _children(proc.pid)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert "Traceback" not in err and "rerun the same command to resume" in err
    assert _wait_for(lambda: not any(_alive(w) for w in workers), 10)
    done = len(rows.read_text().splitlines()) - 1
    again = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0
    assert len(rows.read_text().splitlines()) - 1 == 256 and 0 < done < 256


@pytest.mark.slow
def test_a_view_whose_meshcat_server_dies_says_so_instead_of_waiting(tmp_path, spawn):
    result = simulate_short(tmp_path)
    proc = spawn([*CLI, "view", str(result)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        lines = [proc.stdout.readline() for _ in range(5)]
        assert lines[-1].startswith("waiting for a browser"), lines
        (server,) = _children(proc.pid)
        os.kill(server, signal.SIGKILL)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGTERM)
            proc.wait(10)
    assert proc.returncode == 2 and "Traceback" not in err, err
    assert f"meshcat server this command started (pid {server}) exited" in err


@pytest.mark.slow
def test_sigterm_taken_by_another_thread_stops_a_sweep_before_its_batch_ends(tmp_path, spawn):
    # The parent waits for a batch that takes about a minute; a SIGTERM handed to one of its
    # other threads is handled within one slice of the wait (processes.finished), not when
    # the batch ends.
    command = _sweep_cli(tmp_path)
    command[command.index("--workers") + 1] = "2"
    command[command.index("param_error=-0.9:0.9:10")] = "param_error=-0.9:0.9:2"
    command[command.index("--duration") + 1] = "600"
    proc = spawn(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_for(lambda: len(_children(proc.pid)) >= 2, 30)
        time.sleep(1.0)  # into the batches
        others = _threads_taking(proc.pid, signal.SIGTERM)
        assert others, "no other thread takes SIGTERM: this test would prove nothing"
        os.kill(others[0], signal.SIGTERM)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 143, err
    assert "Traceback" not in err  # a 600 s batch: no row can have finished, and it says so
    assert "no point had finished, so no row was kept" in err


@pytest.mark.slow
def test_sigkill_of_reproduce_leaves_no_pool_worker(tmp_path, spawn):
    proc = spawn([*CLI, "reproduce", "--no-animations", "--out", str(tmp_path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert _wait_for(lambda: len(_children(proc.pid)) >= 2, 60)
    workers = _children(proc.pid)
    proc.kill()
    proc.wait()
    assert _wait_for(lambda: not any(_alive(w) for w in workers), 10)



@pytest.mark.slow
def test_a_killed_local_worker_stops_the_sweep_with_its_rows_kept(tmp_path, spawn):
    # 256 points: two batches after each other on each worker (see the test above), so
    # that the worker is killed while its second batch runs, not after the last one
    command = _sweep_cli(tmp_path)
    command[command.index("--workers") + 1] = "2"
    command[command.index("param_error=-0.9:0.9:10")] = "param_error=-0.9:0.9:256"
    proc = spawn(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rows = tmp_path / "rows.csv"
    assert _wait_for(lambda: rows.exists() and len(rows.read_text().splitlines()) > 2, 60)
    os.kill(_children(proc.pid)[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "Traceback" not in err and "a local worker process died" in err
    assert "rerun the same sweep to resume" in err


@pytest.mark.slow
def test_sigterm_of_a_live_view_leaves_no_meshcat_server(tmp_path, spawn):
    result = simulate_short(tmp_path)
    proc = spawn([*CLI, "view", str(result)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().startswith("robot 'planar_2dof'")  # the robot drawn
    assert proc.stdout.readline().startswith("You can open")  # meshcat started its server
    assert _wait_for(lambda: len(_children(proc.pid)) >= 1, 30)
    servers = _children(proc.pid)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143 and "terminated (SIGTERM)" in err and "Traceback" not in err
    assert _wait_for(lambda: not any(_alive(s) for s in servers), 10)


def _threads_taking(pid: int, sig: int) -> list:
    """Ids of the threads of ``pid``, other than its main thread, that do not block ``sig``."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        status = (task / "status").read_text()
        blocked = int(status.split("SigBlk:")[1].split()[0], 16)
        if int(task.name) != pid and not blocked >> (sig - 1) & 1:
            found.append(int(task.name))
    return found


@pytest.mark.slow
def test_sigterm_taken_by_another_thread_still_stops_a_view_waiting_for_a_browser(tmp_path, spawn):
    # Linux may hand a process's SIGTERM to any thread that does not block it (NumPy's BLAS
    # threads do not); signalling such a thread directly makes that case certain.  Before
    # the sliced wait (viewer_window) the main thread stayed in meshcat's recv for good.
    result = simulate_short(tmp_path)
    proc = spawn([*CLI, "view", str(result)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(5):  # the robot drawn, meshcat's two lines, then ours; the last one
            line = proc.stdout.readline()  # is printed just before the wait for a browser
        assert line.startswith("waiting for a browser"), line
        others = _threads_taking(proc.pid, signal.SIGTERM)
        if not others:  # the view runs no thread that takes SIGTERM (seen once in a fresh
            pytest.skip("no thread of the view but its main one takes SIGTERM here: "
                        "the case this test covers cannot arise")  # clone's CI run)
        os.kill(others[0], signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:  # a failure leaves no process behind: SIGTERM the main thread, then kill
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGTERM)
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
    assert proc.returncode == 143 and "terminated (SIGTERM)" in err and "Traceback" not in err


def test_view_of_a_partial_result_says_so(tmp_path, capsys):
    main(["simulate", "--controller", "case2", "--gamma-p", "1e6", "--duration", "0.5",
          "--out", str(tmp_path)])
    capsys.readouterr()
    assert main(["view", str(tmp_path / "case2.npz"), "--html", str(tmp_path / "a.html")]) == 0
    err = capsys.readouterr().err
    assert "partial run (status 'stopped'" in err and "diverged" in err


def test_reproduce_refuses_a_foreign_studies_folder_before_writing_anything(tmp_path, capsys):
    studies = tmp_path / "studies"
    studies.mkdir()
    (studies / "sweep.json").write_text(json.dumps(
        {"point_ids": [], "columns": ["index"], "version": "0.0.1"}))
    assert main(["reproduce", "--no-animations", "--out", str(tmp_path)]) == 2
    assert "holds another sweep" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["studies"]


def test_a_path_component_too_long_is_a_one_line_error(tmp_path, capsys):
    out = tmp_path / ("x" * 300)
    status = main(["simulate", "--controller", "case2", "--duration", "0.1", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and "File name too long" in err and len(err.strip().splitlines()) == 1
