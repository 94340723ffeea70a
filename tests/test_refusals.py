"""Refused at the boundary (issue 21, items 6, 11, 13 and its raw tracebacks): one line, exit 2.

Each parametrized case is a probe that used to end in a traceback, a fork
bomb, a silent acceptance or a line that did not name the problem.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cartesian_smc.cli import main
from cartesian_smc.io import processes
from cartesian_smc.io.processes import MEMORY_PER_WORKER, check_workers, worker_pool


def _refused(capsys, argv) -> str:
    """Run the CLI in-process; assert exit 2 and one line on stderr; return that line."""
    try:
        code = main(argv)
    except SystemExit as exc:  # refused by the parser
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


# ------------------------------------------------------------------ item 6: --workers
@pytest.mark.parametrize("workers", [0, -1, -4, 100_000, 2.0, True, None])
def test_a_worker_count_outside_the_rule_is_refused_with_the_rule(workers):
    with pytest.raises(ValueError, match=r"workers must be an integer from 1 to \d+, got .*at most "
                       r"4 per core \(\d+ cores\) and 200 MB of memory each"):
        check_workers(workers)


def test_the_rule_takes_the_smaller_of_the_cores_and_the_memory(monkeypatch):
    monkeypatch.setattr(processes.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(processes, "_available_memory", lambda: 3 * MEMORY_PER_WORKER + 1)
    assert check_workers(3) == 3
    with pytest.raises(ValueError, match="from 1 to 3, got 4"):
        check_workers(4)
    monkeypatch.setattr(processes, "_available_memory", lambda: None)  # not reported: cores only
    assert check_workers(8) == 8
    with pytest.raises(ValueError, match="from 1 to 8, got 9"):
        check_workers(9)


def test_a_pool_beyond_the_rule_is_refused_before_it_forks(monkeypatch):
    forked = []
    monkeypatch.setattr(processes, "ProcessPoolExecutor", lambda *a, **k: forked.append(a))
    with pytest.raises(ValueError, match="got 100000"), worker_pool(100_000):
        pass
    assert forked == []


@pytest.mark.parametrize("command", [
    ["compare", "--controllers", "case2", "--duration", "0.1", "--no-progress"],
    ["reproduce", "--no-robustness", "--no-animations"],
    ["sweep", "--controller", "case2", "--vary", "K_d=20,40", "--no-progress"],
])
@pytest.mark.parametrize("workers", ["0", "-1", "100000"])
def test_the_commands_refuse_a_worker_count_the_machine_cannot_hold(tmp_path, capsys, command,
                                                                    workers):
    err = _refused(capsys, [*command, "--workers", workers, "--out", str(tmp_path / "out")])
    assert "workers must be an integer from 1 to" in err and f"got {workers}:" in err


# ------------------------------------------------------------------ item 13: compare
@pytest.mark.parametrize("options, expected", [
    (["--robot", "nope"], "unknown robot 'nope': give 'paper', a path to a .urdf file"),
    (["--controllers", "case2", "case2"], "controllers ['case2', 'case2'] name case2 more than "
     "once"),
    (["--param-error", "0,0"], "parameter errors [0.0, 0.0] name 0.0 more than once"),
    (["--robot", "paper", "paper"], "robots ['paper', 'paper'] name paper more than once"),
    (["--gravity", "normal", "normal"], "gravity readings ['normal', 'normal'] name normal"),
])
def test_compare_refuses_a_robot_that_does_not_exist_and_runs_named_twice(tmp_path, capsys,
                                                                          options, expected):
    out = tmp_path / "out"
    err = _refused(capsys, ["compare", *options, "--duration", "0.1", "--no-progress",
                            "--out", str(out)])
    assert expected in err
    assert not out.exists()  # refused before the folder was made


# ------------------------------------------------------------------ SIGKILL of a live view
def _children(pid: int) -> list:
    """Process ids whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and int((entry / "stat").read_text().rsplit(")", 1)[1]
                                            .split()[1]) == pid:
                found.append(int(entry.name))
        except OSError:
            continue
    return found


def _gone(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


@pytest.mark.slow
def test_sigkill_of_a_live_view_leaves_no_meshcat_server_running(tmp_path, spawn):
    assert main(["simulate", "--controller", "case2", "--duration", "0.1",
                 "--out", str(tmp_path)]) == 0
    proc = spawn([sys.executable, "-m", "cartesian_smc.cli", "view",
                             str(tmp_path / "case2.npz")], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    servers = []
    try:
        for _ in range(8):  # meshcat's lines, then ours (the robot and its files), then the wait
            line = proc.stdout.readline()
            if line.startswith("waiting for a browser") or not line:
                break
        assert line.startswith("waiting for a browser"), line
        servers = _children(proc.pid)
        assert len(servers) == 1
        proc.kill()  # no clean-up of its own can run
        proc.wait(10)
        deadline = time.monotonic() + 10.0
        while not _gone(servers[0]) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _gone(servers[0]), f"meshcat server {servers[0]} outlived its view"
    finally:
        if proc.poll() is None:
            proc.kill()
        for server in servers:
            if not _gone(server):
                os.kill(server, signal.SIGKILL)


# ------------------------------------------------------------------ raw tracebacks: the API
def test_a_control_period_beyond_any_step_count_is_refused_not_overflowed():
    from cartesian_smc.sim.conditions import Conditions

    with pytest.raises(ValueError, match="control_dt 1e[+]308 s is beyond any number of plant"):
        Conditions(control_dt=1e308).samples_per_control(1e-3)  # was an OverflowError


def test_a_million_element_gain_is_named_by_its_size_not_echoed():
    import cartesian_smc as cs
    from cartesian_smc.control import SlidingModeCartesian
    from cartesian_smc.trajectory import PAPER_CIRCLE

    est = cs.paper_arm().with_parameter_error(0.95, 0.95)
    with pytest.raises(ValueError) as info:
        SlidingModeCartesian(est, PAPER_CIRCLE, [1.0] * 1_000_000, 30, 0.01, 20)
    message = str(info.value)  # was a 5 MB line
    assert message == ("K_d must be a finite scalar or 2 diagonal entries, got a list of "
                       "1000000 entries")


@pytest.mark.parametrize("changes, match", [
    ({"frame": 5}, "frame must be a frame's name \\(text\\), got 5"),  # was a Boost signature error
    ({"offset": "x"}, "offset must be 3 finite numbers \\(m\\) in the frame, got 'x'"),
    ({"offset": [0.1, 0.0]}, "offset must be 3 finite numbers"),
    ({"name": 5}, "robot must be a name or a URDF path, got 5"),
])
def test_load_robot_refuses_a_mistyped_frame_offset_or_name(changes, match):
    from cartesian_smc.errors import ModelError
    from cartesian_smc.model.robots import load_robot

    with pytest.raises(ModelError, match=match):
        load_robot(**changes)


# ------------------------------------------------------------------ CLI options: one line, exit 2
SWEEP = ["sweep", "--controller", "case2", "--duration", "0.1", "--no-progress"]


@pytest.mark.parametrize("argv, expected", [
    ([*SWEEP, "--vary", "K_d=20,40", "--workers", "0"], "argument --workers: workers must be"),
    ([*SWEEP, "--vary", "K_d=20,40", "--workers", "-4"], "from 1 to"),
    ([*SWEEP, "--vary", "K_d=20,40", "--workers", "100000"], "got 100000: at most 4 per core"),
    ([*SWEEP, "--vary", "K_d=20,40", "--workers", "x"], "--workers: expected an integer, got 'x'"),
    ([*SWEEP, "--sample", "noise_q=0:inf"], "--sample: expected FIELD=LOW:HIGH with finite"),
    ([*SWEEP, "--sample", "noise_q=0:0.01", "--seed", "-1"], "--seed: expected an integer ≥ 0, "
     "got '-1'"),  # was numpy's "expected non-negative integer"
    (["simulate", "--controller", "case2", "--seed", "-1"], "--seed: expected an integer ≥ 0"),
    (["view", "r.npz", "--fps", "1e308"], "--fps: expected frames per simulated second in (0, "
     "1000], got '1e308'"),  # was "Maximum allowed size exceeded"
    (["view", "r.npz", "--fps", "nan"], "--fps: expected frames per simulated second"),
])
def test_an_option_the_command_cannot_honour_is_refused_in_one_line(tmp_path, capsys, argv,
                                                                     expected):
    out = [] if argv[0] == "view" else ["--out", str(tmp_path / "out")]
    assert expected in _refused(capsys, [*argv, *out])
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", [
    ["simulate", "--controller", "case2"],
    ["sweep", "--controller", "case2", "--vary", "K_d=20,40"],
    ["compare"],
    ["reproduce"],
])
def test_an_empty_output_folder_is_refused_not_taken_as_the_current_one(tmp_path, capsys,
                                                                        monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    assert "--out: expected a folder name, got ''" in _refused(capsys, [*command, "--out", ""])
    assert list(tmp_path.iterdir()) == []  # nothing written into the current folder


def test_export_parquet_without_pyarrow_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # an import of it raises ImportError
    err = _refused(capsys, ["simulate", "--controller", "case2", "--duration", "0.1",
                            "--export", "parquet", "--out", str(tmp_path / "out")])
    assert "--export parquet needs pyarrow, which is not installed" in err
    assert not (tmp_path / "out").exists()  # before the run and its files


def test_ctrl_c_while_the_files_are_written_says_which_were_kept(tmp_path, capsys, monkeypatch):
    from cartesian_smc.view import plots

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "save", interrupted)  # Ctrl-C in the first figure
    out = tmp_path / "out"
    assert main(["simulate", "--controller", "case2", "--duration", "0.1",
                 "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert "case2.npz, scenario.toml written, the rest not" in err and "nothing" not in err
    assert (out / "case2.npz").exists() and not (out / "summary.json").exists()


def test_sigterm_before_the_first_row_does_not_claim_rows_were_kept(tmp_path, capsys,
                                                                    monkeypatch):
    from cartesian_smc.study import sweep

    def terminated(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "sweep", terminated)
    out = tmp_path / "out"
    assert main([*SWEEP, "--vary", "K_d=20,40", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert "no point had finished, so no row was kept" in err and "rows.csv was not written" in err
    assert not (out / "rows.csv").exists()


def test_an_interrupted_sweep_counts_the_rows_it_kept(tmp_path):
    from cartesian_smc.cli.interrupt import rows_kept

    rows = tmp_path / "rows.csv"
    rows.write_text("index,point_id\n0,a\n1,b\n2,c")  # the last line cut by a kill
    assert rows_kept(rows, 10).startswith(f"2 of 10 rows are kept in {rows}; rerun")


# ------------------------------------------------------------------ item 11: threads
def test_two_threads_sharing_one_robot_compute_what_each_computes_alone():
    # Before the per-thread Pinocchio data (model.thread_data) the two runs below, sharing
    # one true robot and one estimated robot, ended up to 5e-2 rad from their lone runs.
    from concurrent.futures import ThreadPoolExecutor

    import numpy as np

    import cartesian_smc as cs
    from cartesian_smc.control import SlidingModeCartesian
    from cartesian_smc.sim.simulator import simulate
    from cartesian_smc.trajectory import PAPER_CIRCLE

    true = cs.paper_arm()
    estimate = true.with_parameter_error(0.95, 0.95)

    def one(q0):
        law = SlidingModeCartesian(estimate, PAPER_CIRCLE, (50, 20), 30, 0.01, 20)
        return simulate(true, law, PAPER_CIRCLE, q0, duration=0.3)

    starts = [(-0.5, 0.9), (-0.2, 1.3)]
    alone = [one(q0) for q0 in starts]
    previous = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # a thread switch every few bytecodes
    try:
        with ThreadPoolExecutor(2) as pool:
            together = list(pool.map(one, starts * 2))
    finally:
        sys.setswitchinterval(previous)
    for lone, shared in zip(alone * 2, together, strict=True):
        assert shared.status == "complete"
        np.testing.assert_array_equal(shared.q, lone.q)
        np.testing.assert_array_equal(shared.u, lone.u)


@pytest.mark.parametrize("model, frame, match", [
    ("paper", 5, "frame must be a frame's name \\(text\\), got 5"),  # was a Boost mismatch
    ("paper", None, "frame must be a frame's name \\(text\\), got None"),
    (None, "ee", "model must be a pinocchio.Model, got None"),
])
def test_robot_refuses_a_model_or_frame_of_the_wrong_type(model, frame, match):
    import cartesian_smc as cs
    from cartesian_smc.errors import ModelError
    from cartesian_smc.model.robot import Robot

    with pytest.raises(ModelError, match=match):
        Robot(cs.paper_arm().model if model == "paper" else model, frame)


@pytest.mark.parametrize("recorded", [[1, 2], "x"])
def test_view_refuses_a_result_whose_recorded_scenario_is_not_a_table(tmp_path, capsys, recorded):
    import json

    import numpy as np

    assert main(["simulate", "--controller", "case2", "--duration", "0.1",
                 "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    arrays = dict(np.load(tmp_path / "case2.npz"))
    meta = json.loads(str(arrays.pop("meta")))
    np.savez(tmp_path / "bad.npz", meta=json.dumps({**meta, "scenario": recorded}), **arrays)
    err = _refused(capsys, ["view", str(tmp_path / "bad.npz"), "--html", str(tmp_path / "v.html")])
    assert "metadata field 'scenario' is a" in err  # was an AttributeError
    assert not (tmp_path / "v.html").exists()


@pytest.mark.parametrize("kind, arguments, match", [
    ("Line", ((0.5, 0.0), (0.6, 0.0), "x"), "^line duration must be a finite number, got 'x'"),
    ("FigureEight", ((0.5, 0.0), 0.05, float("nan")), "^figure-eight period must be a finite"),
    ("Circle", ((0.5, 0.0), "x"), "^circle radius must be a finite number, got 'x'"),
])
def test_a_path_names_itself_in_its_refusal(kind, arguments, match):
    from cartesian_smc import trajectory

    with pytest.raises(ValueError, match=match):  # a line's was "circle duration ..."
        getattr(trajectory, kind)(*arguments)


def test_a_full_disk_is_named_by_the_file_being_written(tmp_path, capsys, monkeypatch):
    import errno

    import numpy as np

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savez_compressed", full)
    out = tmp_path / "out"
    err = _refused(capsys, ["simulate", "--controller", "case2", "--duration", "0.1",
                            "--out", str(out)])
    assert f"cannot write {str(out / 'case2.npz')!r}: No space left on device" in err
    assert [p.name for p in out.iterdir()] == []  # no temporary file left behind


def test_ctrl_c_in_a_sweeps_figures_says_its_rows_are_kept(tmp_path, capsys, monkeypatch):
    from cartesian_smc.study import sweep

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "sweep_figures", interrupted)
    out = tmp_path / "out"
    assert main([*SWEEP, "--vary", "K_d=20,40", "--workers", "1", "--out", str(out)]) == 130
    err = capsys.readouterr().err  # was "nothing was kept"
    assert f"2 of 2 rows are kept in {out / 'rows.csv'}; rerun the same command" in err


@pytest.mark.parametrize("workers", [0, -1])
def test_the_sweep_api_refuses_a_worker_count_outside_the_rule(tmp_path, workers):
    from cartesian_smc.study.sweep import Vary, grid, sweep

    points = grid(["case2"], [Vary("K_d", (20.0,))], base={"duration": 0.1})
    with pytest.raises(ValueError, match=f"workers must be an integer from 1 to .*got {workers}"):
        sweep(points, tmp_path / "out", workers=workers, progress=False)  # 0 meant "all", -1 one
    assert not (tmp_path / "out").exists()


def test_an_animation_rate_beyond_the_bound_is_refused_from_python_too():
    from cartesian_smc.study import Scenario, run
    from cartesian_smc.view.result_view import MAX_FPS, ResultView

    result = run(Scenario("case2", duration=0.01))
    for fps in (1e308, float("nan"), 0.0, -1.0):  # 1e308 was "Maximum allowed size exceeded"
        with pytest.raises(ValueError, match=r"fps must be a number of frames per simulated"):
            ResultView(result, fps=fps)
    assert ResultView(result, fps=MAX_FPS).fps == MAX_FPS


@pytest.mark.parametrize("controller", ["case1", "case2", "tbg", "osc", "jt_pd", "joint_pd",
                                        "smc_bl", "adaptive_jacobian"])
@pytest.mark.parametrize("argument", ["q", "v", "x", "xdot", "z"])
def test_torque_refuses_an_argument_of_another_length_before_a_kernel_reads_it(controller,
                                                                             argument):
    """The compiled laws index their arrays unchecked: a short or long one is refused first."""
    import numpy as np

    from cartesian_smc.study import Scenario
    from cartesian_smc.study.building import build

    built = build(Scenario(controller))
    plant, control, _ = built
    q, v = built.q0, built.v0
    x, J = plant._position_jacobian(q)
    xdot = J @ v
    z = control.initial_state(q, v, x, xdot)
    control.torque(0.0, q, v, x, xdot, z)  # the right lengths are taken
    arguments = {"q": q, "v": v, "x": x, "xdot": xdot, "z": z}
    wrong = np.append(arguments[argument], 0.0)
    with pytest.raises(ValueError, match=f"^{argument} must have shape \\({len(wrong) - 1},\\)"):
        control.torque(0.0, *({**arguments, argument: wrong}).values())
