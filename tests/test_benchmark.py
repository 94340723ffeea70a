"""The benchmark: a fair protocol (same search and budget, disjoint seeds), its files, its rows."""

import contextlib
import io
import json
import textwrap

import numpy as np
import pandas as pd
import pytest
from test_own_controller import MODULE

from cartesian_smc.cli import main
from cartesian_smc.control.gain_space import Gain, resolve
from cartesian_smc.io.markup import markdown_text
from cartesian_smc.study import run
from cartesian_smc.study.benchmark.protocol import (
    PERTURBATIONS,
    TUNING_SEED0,
    Case,
    Protocol,
    case_scenario,
    evaluation_cases,
    gain_space,
    tuning_cases,
)
from cartesian_smc.study.benchmark.runner import leaderboard_section, run_benchmark
from cartesian_smc.study.building import build
from cartesian_smc.study.scenario import _GAIN_NAMES, ALL_CONTROLLERS, Scenario

QUICK = ("case2", "osc", "smc_bl")


def test_tuning_and_evaluation_seeds_are_disjoint_and_the_cases_are_the_stated_ones():
    p = Protocol()
    tuning, held_out = tuning_cases(p), evaluation_cases(p)
    assert min(c.seed for c in tuning) >= TUNING_SEED0 > max(c.seed for c in held_out)
    assert [c.level for c in tuning] == [0.0, 0.25, 0.5, 0.95] * 2
    # 3 levels × 20 seeds, level 0 once, the uniform ±95 %, 4 families × 20 seeds
    assert len(held_out) == 3 * 20 + 1 + 1 + 4 * 20
    assert p.trials * p.tuning_cases == p.budget == 256


@pytest.mark.parametrize("change, message", [
    ({"budget": 3}, "budget must be"),
    ({"controllers": ("case2", "pid")}, "controllers must be among"),
    ({"seeds": 20_000}, "below the tuning seeds"),
    ({"base": {"seed": 4}}, "cannot set ['seed']"),
    ({"perturbations": ("wind",)}, "unknown perturbations ['wind']"),
    ({"levels": (0.5, 1.2)}, "levels must be errors in [0, 0.95]"),
])
def test_a_protocol_that_could_not_run_fairly_is_refused_by_name(change, message):
    with pytest.raises(ValueError, match=None) as info:
        Protocol(**change)
    assert message in str(info.value)


@pytest.mark.parametrize("controller", ALL_CONTROLLERS)
def test_every_gain_space_names_gains_of_its_controller_and_resolves_to_a_controller(controller):
    space = gain_space(controller)
    assert {g.name for g in space} <= _GAIN_NAMES[controller]
    built = build(Scenario(controller, duration=0.5 if controller != "tbg" else 3.0))
    estimate = getattr(built[1], "estimate", None) or built[1].model
    middle = {g.name: float(np.sqrt(g.low * g.high)) if g.log else (g.low + g.high) / 2
              for g in space}
    gains = resolve(space, middle, estimate, built.q0)
    build(Scenario(controller, gains=gains))  # accepted by the controller's checks
    with pytest.raises(ValueError, match="lies outside"):
        resolve(space, {**middle, space[0].name: 10 * space[0].high}, estimate, built.q0)


def test_a_joint_scaled_gain_is_the_bandwidth_times_the_estimated_inertia():
    built = build(Scenario("case2", dynamic_error=0.5, kinematic_error=0.5))
    gains = resolve((Gain("K_d", 1.0, 100.0, scale="joint"),), {"K_d": 30.0},
                    built[1].estimate, built.q0)
    np.testing.assert_allclose(gains["K_d"], 30.0 * np.diag(built[1].estimate.inertia(built.q0)))
    with pytest.raises(ValueError, match="bounds 0 < low < high"):
        Gain("K_d", 5.0, 1.0)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """``benchmark --quick`` on the paper's arm with 3 controllers (16 tuning runs each),
    its folder and what it printed; measured on this 2-core machine: 64 s under a load of 10."""
    out = tmp_path_factory.mktemp("bench")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["benchmark", "--robot", "paper", "--controllers", *QUICK, "--quick",
                     "--workers", "2", "--no-progress", "--out", str(out)]) == 0
    return out, printed.getvalue()


@pytest.fixture(scope="module")
def quick(quick_run):
    """The quick benchmark's folder, its protocol and its leaderboard."""
    out, _ = quick_run
    return out, Protocol.quick(controllers=QUICK), pd.read_csv(out / "leaderboard.csv")


def test_the_benchmark_says_it_wrote_each_file_of_its_folder_figures_too(quick_run):
    out, printed = quick_run
    said = {line.removeprefix("wrote ") for line in printed.splitlines()
            if line.startswith("wrote ")}
    files = {str(path) for path in out.iterdir() if path.is_file()}
    assert said == files
    assert {str(out / "error_vs_level_paper.png"), str(out / "robustness_paper.png")} <= said


def test_the_quick_benchmark_writes_its_files_and_ranks_every_row(quick):
    out, protocol, table = quick
    for name in ("leaderboard.md", "leaderboard.csv", "runs.csv", "gains.json",
                 "benchmark.json", "error_vs_level_paper.png", "robustness_paper.png"):
        assert (out / name).stat().st_size > 500, name
    assert set(zip(table["controller"], table["source"], strict=True)) == {
        ("case2", "tuned"), ("case2", "Table 2"), ("osc", "tuned"), ("smc_bl", "tuned")}
    assert table["rank"].tolist() == [1, 2, 3, 4]
    assert table["robustness"].between(0, 1).all()
    assert (table["ci_low_mm"] <= table["median_rms_mm"]).all()
    assert (table["median_rms_mm"] <= table["ci_high_mm"]).all()
    md = (out / "leaderboard.md").read_text()
    assert "robustness = (1/N)" in md and md.count("| paper") == 0  # robot is a heading
    assert "case2 | Table 2 |" in md
    assert leaderboard_section(out).startswith("## Benchmark")


def test_the_search_had_the_same_budget_for_every_controller_and_disjoint_seeds(quick):
    out, protocol, _ = quick
    runs = pd.read_csv(out / "runs.csv")
    tuning, held_out = runs[runs["phase"] == "tuning"], runs[runs["phase"] == "evaluation"]
    assert tuning.groupby("controller").size().to_dict() == {c: protocol.budget for c in QUICK}
    assert set(tuning["seed"]).isdisjoint(held_out["seed"])
    spec = json.loads((out / "benchmark.json").read_text())
    assert spec["seeds_disjoint"] and spec["budget_runs_per_controller"] == 16
    assert {"optuna", "numpy", "cartesian_smc"} <= set(spec["versions"])
    gains = json.loads((out / "gains.json").read_text())["paper"]
    assert all(len(gains[c]["history"]) == protocol.trials for c in QUICK)
    assert gains["case2"]["table_2"]["gamma_p"] == [0.01, 0.01]


def test_no_leaderboard_run_exceeds_the_effort_limits(quick):
    out, _, table = quick
    runs = pd.read_csv(out / "runs.csv")
    assert runs["peak_over_limit"].max() <= 1.0 + 1e-12  # the actuators saturate
    assert (table["peak_over_limit"] <= 1.0 + 1e-12).all()


def _sample(runs):
    """A tuning run, a Table 2 run, and one held-out run of every family (the first of each),
    and a run that did not complete, if any."""
    held_out = runs[runs["phase"] == "evaluation"]
    picks = [runs[runs["phase"] == "tuning"].iloc[0], held_out[held_out["source"] == "Table 2"]
             .iloc[0]]
    picks += [part.iloc[0] for _, part in held_out.groupby("family", sort=True)]
    picks += [part.iloc[0] for _, part in runs[runs["status"] != "complete"].groupby("phase")]
    return picks


def test_sampled_rows_of_runs_csv_repeat_exactly_through_simulate_scenario(quick, tmp_path):
    out, protocol, _ = quick
    runs = pd.read_csv(out / "runs.csv")
    picks = _sample(runs)
    assert {p["family"] for p in picks if p["phase"] == "evaluation"} == {
        "error", "uniform", *protocol.perturbations}
    for k, row in enumerate(picks):
        folder = tmp_path / str(k)
        assert main(["simulate", "--scenario", str(out / row["scenario_file"]),
                     "--out", str(folder)]) == 0
        run = json.loads((folder / "summary.json").read_text())["run"]
        assert run["status"] == row["status"], row["scenario_file"]
        if row["status"] != "complete":
            continue
        # bit for bit: the recorded floats are written with repr precision
        assert run["rms_error_m"] == row["rms_error_m"], row["scenario_file"]
        assert run["max_error_m"] == row["max_error_m"], row["scenario_file"]
        assert max(run["peak_over_limit"]) == row["peak_over_limit"], row["scenario_file"]


def test_the_noise_family_is_seeded_per_case():
    protocol = Protocol.quick(controllers=("osc",))
    noisy = [case_scenario(protocol, "paper", "osc", Case("noise", 0.5, seed), {}, "n")
             for seed in (0, 1)]
    assert [s.conditions.noise_seed for s in noisy] == [0, 1]
    assert all(s.conditions.noise_q == PERTURBATIONS["noise"]["noise_q"] == 2.8e-5
               and s.conditions.noise_v == 1.5e-3 for s in noisy)
    short = [s.replace(duration=0.05) for s in (*noisy, noisy[0])]
    first, other, again = (run(s).u for s in short)
    np.testing.assert_array_equal(first, again)  # same case, same noise
    assert not np.array_equal(first, other)  # another seed, other noise


def test_a_rerun_resumes_and_gives_the_same_leaderboard(quick):
    out, protocol, table = quick
    run_benchmark(protocol, out, workers=1, costs=False)  # every run is found done
    again = pd.read_csv(out / "leaderboard.csv")
    columns = [c for c in table.columns if c != "cost_us"]
    pd.testing.assert_frame_equal(again[columns], table[columns])


def test_benchmark_and_compare_take_the_task_of_a_scenario_file(tmp_path):
    from cartesian_smc.cli.benchmark import protocol_of
    from cartesian_smc.cli.main import build_parser
    from cartesian_smc.study.scenario_file import save_scenario

    line = {"kind": "line", "start": [0.5, 0.1], "end": [0.6, 0.1], "duration": 0.2}
    path = save_scenario(Scenario("osc", trajectory=line, gravity="normal", duration=0.3,
                                  gains={"K_p": 5.0}), tmp_path / "mine.toml")
    args = build_parser().parse_args(["benchmark", "--scenario", str(path), "--quick",
                                      "--out", str(tmp_path / "b")])
    protocol = protocol_of(args)
    assert protocol.base == {"trajectory": line, "gravity": "normal"}
    assert protocol.robots == ("paper",) and protocol.duration == 0.3
    assert main(["compare", "--scenario", str(path), "--controllers", "osc", "jt_pd",
                 "--param-error", "0", "--no-progress", "--out", str(tmp_path / "c")]) == 0
    table = pd.read_csv(tmp_path / "c" / "compare.csv")
    # the file's gravity reading only (the default would run both), its line tracked
    assert list(table["gravity"]) == ["normal", "normal"] and (table["status"] == "complete").all()


#: The computed-torque law of one's own (test_own_controller's), made tunable (a gain
#: space and a knows line), and two classes the search cannot tune.
OWN = MODULE + textwrap.dedent(
    '''
    from cartesian_smc.control.gain_space import Gain

    ComputedTorque.knows = "estimated kinematics and dynamics; measures q, q̇, x, ẋ"
    ComputedTorque.gain_space = (Gain("K_p", 10.0, 1e3, unit="1/s²"),
                                 Gain("K_v", 1.0, 100.0, unit="1/s"))

    class Untuned(ComputedTorque):
        gain_space = ()

    class Misnamed(ComputedTorque):
        gain_space = (Gain("K_d", 1.0, 10.0),)
    '''
)


@pytest.fixture
def own(tmp_path, monkeypatch):
    """The module ``own_bench_law`` on the path (of this process and its forked workers)."""
    (tmp_path / "own_bench_law.py").write_text(OWN)
    monkeypatch.syspath_prepend(str(tmp_path))
    return "own_bench_law"


def test_a_controller_of_ones_own_is_tuned_and_ranked_beside_a_builtin_on_two_workers(own,
                                                                                      tmp_path):
    mine = f"{own}:ComputedTorque"
    protocol = Protocol(controllers=(mine, "osc"), budget=4, trials_per_round=2,
                        tuning_cases=2, levels=(0.0, 0.5), seeds=1, perturbations=("noise",),
                        duration=0.5)
    table = run_benchmark(protocol, tmp_path / "b", workers=2, costs=False)
    assert set(table["controller"]) == {mine, "osc"} and set(table["source"]) == {"tuned"}
    runs = pd.read_csv(tmp_path / "b" / "runs.csv")
    assert runs.groupby(["phase", "controller"]).size()[("tuning", mine)] == protocol.budget
    assert (runs[runs["controller"] == mine]["status"] == "complete").all()
    gains = json.loads((tmp_path / "b" / "gains.json").read_text())["paper"][mine]
    assert [g["name"] for g in gains["gain_space"]] == ["K_p", "K_v"]
    assert len(gains["history"]) == protocol.trials
    md = (tmp_path / "b" / "leaderboard.md").read_text()
    assert f"| {markdown_text(mine)} | tuned |" in md and "dynamics; measures q, q̇" in md


@pytest.mark.parametrize(("name", "message"), [
    ("Untuned", "'own_bench_law:Untuned' declares no gain space to tune: give Untuned a class "
                "attribute gain_space"),
    ("Misnamed", r"gain_space names ['K_d'], which Misnamed(estimate, trajectory, **gains) "
                 r"does not take (it takes ['K_p', 'K_v'])"),
    ("Missing", "module 'own_bench_law' has no class 'Missing'"),
])
def test_a_controller_of_ones_own_the_search_cannot_tune_is_refused_in_one_line(
        own, name, message, tmp_path, capsys):
    code = main(["benchmark", "--controllers", "osc", f"{own}:{name}", "--quick",
                 "--no-progress", "--out", str(tmp_path / "b")])
    err = capsys.readouterr().err
    assert code != 0 and err.count("\n") == 1 and message in err
    assert not (tmp_path / "b").exists()  # refused before anything ran


def test_a_dask_cluster_benchmarks_ones_own_controller_it_did_not_have(tmp_path,
                                                                     cluster_without):
    scheduler = cluster_without("own_bench_dask", OWN)
    protocol = Protocol(controllers=("own_bench_dask:ComputedTorque",), budget=2,
                        trials_per_round=2, tuning_cases=1, levels=(0.5,), seeds=1,
                        perturbations=(), duration=0.3)
    table = run_benchmark(protocol, tmp_path / "b", scheduler=scheduler, costs=False)
    runs = pd.read_csv(tmp_path / "b" / "runs.csv")
    assert len(runs) == 2 + 2 and (runs["status"] == "complete").all()
    assert list(table["controller"]) == ["own_bench_dask:ComputedTorque"]
