"""Sweeps: specs, failed points as rows, resuming after a kill, Dask against the local pool."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from cartesian_smc.cli import main
from cartesian_smc.errors import SweepStoppedError
from cartesian_smc.study.sweep import (
    FIELDS,
    Vary,
    batch_cost,
    chunks,
    concatenate,
    grid,
    load,
    monte_carlo,
    parse_vary,
    sweep,
)

#: Short runs: a point costs about 0.1 s.
SHORT = {"duration": 0.6, "gravity": "normal"}


def test_parse_vary_reads_ranges_and_lists():
    assert parse_vary("param_error=-0.95:0.95:3").values == (-0.95, 0.0, 0.95)
    assert parse_vary("K_d=20, 40,60").values == (20.0, 40.0, 60.0)
    assert parse_vary("q0[1]=0.5:0.5:1").values == (0.5,)


@pytest.mark.parametrize(
    "spec, match",
    [
        ("nonsense=1:2:3", "unknown field 'nonsense'"),
        ("param_error=1:2:0", "empty range"),
        ("param_error=", "empty range"),
        ("param_error=a:b:3", "numbers"),
        ("param_error=0:1:2.5", "integer"),
        ("param_error", "FIELD="),
    ],
)
def test_bad_vary_spec_is_refused_with_its_name(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_vary(spec)


def test_bad_vary_on_the_command_line_names_it(tmp_path, capsys):
    assert main(["sweep", "--vary", "speed=1:2:3", "--out", str(tmp_path)]) == 2
    assert "speed" in capsys.readouterr().err
    assert not (tmp_path / "rows.csv").exists()


@pytest.mark.parametrize(
    "spec, match",
    [("param_error=-1.5,0", "dynamic_error: expected a number > -1"), ("period=0,3", "period")],
)
def test_settings_out_of_range_are_refused_before_any_run(spec, match):
    with pytest.raises(ValueError, match=match):
        grid(["case2"], [parse_vary(spec)])


def test_gain_of_another_controller_is_refused():
    with pytest.raises(ValueError, match="gamma_p.*case1"):
        grid(["case1"], [parse_vary("gamma_p=1,2")])


def test_grid_is_the_product_of_axes_seeds_and_controllers():
    points = grid(
        ["case1", "case2"], [parse_vary("param_error=0,0.5"), parse_vary("period=2,3")], seeds=3
    )
    assert len(points) == 2 * 2 * 2 * 3
    assert [p.index for p in points] == list(range(24))
    assert len({p.point_id for p in points}) == 24
    p = points[-1]
    assert (p.controller, p.seed, p.scenario.dynamic_error, p.scenario.period) == (
        "case2",
        2,
        0.5,
        3,
    )
    assert p.scenario.kinematic_error == 0.5 and p.scenario.conditions.noise_seed == 2


def test_monte_carlo_is_seeded():
    a = monte_carlo(["case2"], {"noise_q": (0, 1e-3), "q0[0]": (-0.6, -0.4)}, 5, seed=4)
    b = monte_carlo(["case2"], {"noise_q": (0, 1e-3), "q0[0]": (-0.6, -0.4)}, 5, seed=4)
    assert [p.values for p in a] == [p.values for p in b]
    assert all(0 <= p.values["noise_q"] <= 1e-3 for p in a)
    assert a[0].scenario.q0[0] == a[0].values["q0[0]"]


def test_failed_points_are_rows_not_crashes():
    points = concatenate(
        # a digital Case 1 at 8 ms with Table 2's gains diverges (measured at t = 0.024 s)
        grid(["case1"], [parse_vary("control_dt=0.008")], base=SHORT),
        # the stretched arm, q2 = 0, is singular: refused before the run
        grid(["case2"], [parse_vary("q0[1]=0")], base=SHORT),
        grid(["case2"], [parse_vary("param_error=0")], base=SHORT),
        # a negative gain is refused when the run is built
        grid(["case2"], [parse_vary("K_d=-5")], base=SHORT),
    )
    frame = sweep(points, workers=1, progress=False)
    assert frame["status"].tolist() == ["diverged", "unreachable", "complete", "invalid"]
    assert "K_d" in frame["reason"][3] and "-5" in frame["reason"][3]
    assert "diverged at t" in frame["reason"][0] and "singular" in frame["reason"][1]
    assert np.isnan(frame["rms_error_m"][0]) and frame["rms_error_m"][2] < 1e-3
    assert frame["reason"][2] == ""


def _sweep_command(out):
    return [
        sys.executable,
        "-m",
        "cartesian_smc.cli",
        "sweep",
        "--controller",
        "case1",
        "case2",
        "--vary",
        "param_error=-0.9:0.9:8",
        "--duration",
        "0.6",
        "--gravity",
        "normal",
        "--workers",
        "1",
        "--no-progress",
        "--out",
        str(out),
    ]


def _rows(path):
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def test_sweep_killed_half_way_and_rerun_gives_the_uninterrupted_table(tmp_path, spawn):
    killed = tmp_path / "killed"
    proc = spawn(_sweep_command(killed), stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _rows(killed / "rows.csv") < 4 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    done_before = _rows(killed / "rows.csv")
    assert 4 <= done_before < 16, "the sweep must have been stopped half-way"
    subprocess.run(_sweep_command(killed), check=True, stdout=subprocess.DEVNULL, timeout=300)

    points = grid(["case1", "case2"], [parse_vary("param_error=-0.9:0.9:8")], base=SHORT)
    uninterrupted = sweep(points, tmp_path / "whole", workers=2, progress=False)
    resumed = load(killed)
    assert len(uninterrupted) == 16 and resumed["status"].eq("complete").all()
    pd.testing.assert_frame_equal(resumed, uninterrupted)


def test_rerun_skips_points_already_done(tmp_path, monkeypatch):
    points = grid(["case2"], [parse_vary("param_error=0,0.5")], base=SHORT)
    import cartesian_smc.study.sweep.executors as executors

    calls = []
    original = executors.run_points
    def counted(batch):
        calls.extend(batch)
        return original(batch)

    monkeypatch.setattr(executors, "run_points", counted)
    first = sweep(points, tmp_path, workers=1, progress=False)
    assert len(calls) == len(points)  # the patched runner is the one a sweep calls
    calls.clear()
    again = sweep(points, tmp_path, workers=1, progress=False)
    assert calls == []
    pd.testing.assert_frame_equal(first, again)


def test_another_sweep_in_the_same_folder_is_refused(tmp_path):
    sweep(grid(["case2"], [parse_vary("param_error=0")], base=SHORT), tmp_path, progress=False)
    with pytest.raises(ValueError, match="another sweep"):
        sweep(grid(["case2"], [parse_vary("period=2")], base=SHORT), tmp_path, progress=False)


def test_dask_local_cluster_gives_the_rows_of_the_local_pool():
    distributed = pytest.importorskip("dask.distributed")
    points = grid(["case1", "tbg"], [parse_vary("param_error=-0.5,0.5")], base=SHORT)
    local = sweep(points, workers=2, progress=False)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        remote = sweep(points, scheduler=cluster.scheduler_address, progress=False)
    pd.testing.assert_frame_equal(local, remote)


def test_unreachable_scheduler_is_named():
    pytest.importorskip("dask.distributed")
    points = grid(["case2"], [parse_vary("param_error=0")], base=SHORT)
    with pytest.raises(SweepStoppedError, match="127.0.0.1:9"):
        sweep(points, scheduler="tcp://127.0.0.1:9", progress=False)


def test_sweep_cli_writes_table_and_figures(tmp_path, capsys):
    args = ["sweep", "--controller", "case2", "--vary", "param_error=0,0.9"]
    args += ["--vary", "period=2,3", "--duration", "0.6", "--workers", "2"]
    assert main([*args, "--no-progress", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("4 points on 2 local workers; rows go to ")
    assert "4 complete" in out
    frame = pd.read_csv(tmp_path / "rows.csv")
    assert len(frame) == 4 and set(frame["period"]) == {2.0, 3.0}
    for name in ("error_vs_param_error.png", "error_vs_period.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "heatmap_param_error_period_case2.png").is_file()


def test_sweep_cli_names_the_number_of_local_workers_it_runs_on(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 1)  # the default: one worker per core
    args = ["sweep", "--controller", "case2", "--vary", "param_error=0", "--duration", "0.1",
            "--no-progress", "--out", str(tmp_path)]
    assert main(args) == 0
    assert capsys.readouterr().out.startswith(
        f"1 point on 1 local worker; rows go to {tmp_path / 'rows.csv'}\n")


def test_every_field_is_documented_with_a_unit():
    assert all(isinstance(unit, str) and unit for unit in FIELDS.values())


def test_monte_carlo_on_the_command_line_is_seeded(tmp_path, capsys):
    args = ["sweep", "--controller", "case2", "--sample", "noise_q=0:1e-3", "--samples", "3"]
    args += ["--duration", "0.6", "--seed", "5", "--workers", "1", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = load(tmp_path / "a"), load(tmp_path / "b")
    pd.testing.assert_frame_equal(a, b)
    assert a["noise_q"].nunique() == 3 and a["seed"].tolist() == [5, 6, 7]
    assert main([*args, "--vary", "period=2", "--out", str(tmp_path / "c")]) == 2
    assert "not both" in capsys.readouterr().err


def test_chunks_share_the_workers_time_without_needless_cuts():
    """Every point once, alike points next to each other, costliest first, at most
    batch_size points each; one worker gets one batch per controller (a cut only adds a
    fixed cost per step); with more workers the most loaded one has within 25 % of an
    equal share of the uncut cost (measured: 10.7 % for 2 workers, 21.5 % for 3; two
    batches of equal cost per worker, the rule before, gave 31.7 % and 36 %)."""
    from cartesian_smc.study.sweep.batches import _busiest

    points = concatenate(
        grid(["case1"], [Vary("Gamma", tuple(np.linspace(0.1, 1.0, 30)))]),
        grid(["case2", "tbg"], [Vary("gamma_p", tuple(np.linspace(1.0, 10.0, 40)))]),
    )
    uncut = sum(batch_cost(b) for b in chunks(points, 1))
    for workers in (1, 2, 3):
        batches = chunks(points, workers)
        assert sorted(p.index for b in batches for p in b) == list(range(len(points)))
        assert all(len({p.controller for p in b}) <= 2 for b in batches)
        costs = [batch_cost(b) for b in batches]
        assert costs == sorted(costs, reverse=True)
        if workers == 1:
            assert [len(b) for b in batches] == [30, 40, 40]  # one per controller
        assert _busiest(batches, workers) < 1.25 * uncut / workers, (workers, costs)
    small = chunks(points, 2, batch_size=8)
    assert max(len(b) for b in small) == 8 and sum(len(b) for b in small) == len(points)


def test_rows_of_a_pose_task_carry_its_orientation_error():
    """ur5 tracking a 6-D pose: the orientation columns are the run's own summary (degrees);
    the paper's position task has none (NaN)."""
    from cartesian_smc.study import run
    from cartesian_smc.study.metrics import summarize
    from cartesian_smc.study.sweep import run_points

    pose = grid(["case2"], [Vary("kinematic_error", (0.5,))],
                base={"robot": "ur5", "task": "pose", "duration": 0.5})
    position = grid(["case2"], [Vary("kinematic_error", (0.5,))], base={"duration": 0.5})
    row, plain = run_points(pose + position)
    m = summarize(run(pose[0].scenario))
    for column in ("rms_orientation_error_deg", "max_orientation_error_deg",
                   "final_orientation_error_deg"):
        assert row[column] == m[column] > 0
        assert np.isnan(plain[column])
