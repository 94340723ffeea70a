"""Controllers of one's own: the protocol, named as module:Class in scenarios, the CLI, compare."""

import textwrap

import numpy as np
import pytest

from cartesian_smc.cli import main
from cartesian_smc.control.protocol import (
    ControllerProtocol,
    ControllerProtocolError,
    check_controller,
    controller_class,
)
from cartesian_smc.io.result import Result
from cartesian_smc.sim.simulator import simulate
from cartesian_smc.study import Scenario, build, run
from cartesian_smc.study.compare import compare, compare_points
from cartesian_smc.study.sweep import sweep

#: A computed-torque law in the task (the tutorial's), and two broken controllers.
MODULE = textwrap.dedent(
    '''
    import numpy as np

    class ComputedTorque:
        name = "computed_torque"
        n_state = 0
        state_labels = []

        def __init__(self, estimate, trajectory, K_p=400.0, K_v=40.0):
            self.estimate, self.trajectory = estimate, trajectory
            self.K_p, self.K_v = K_p, K_v

        def initial_state(self, q, v, x, xdot):
            return np.zeros(0)

        def torque(self, t, q, v, x, xdot, z):
            x_d, xdot_d, xddot_d = self.trajectory(t)
            a = xddot_d - self.K_v * (xdot - xdot_d) - self.K_p * (x - x_d)
            J, J_dot = self.estimate.jacobian(q), self.estimate.jacobian_dot(q, v)
            return self.estimate.rnea(q, v, np.linalg.solve(J, a - J_dot @ v)), np.zeros(0)

    class Nameless(ComputedTorque):
        name = None

    class WrongState(ComputedTorque):
        n_state = 2
    '''
)


@pytest.fixture
def own(tmp_path, monkeypatch):
    """The module ``own_law`` on the path (of this process and of its forked workers)."""
    (tmp_path / "own_law.py").write_text(MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    return "own_law"


def test_a_controller_of_ones_own_runs_from_its_scenario_and_meets_the_protocol(own):
    scenario = Scenario(f"{own}:ComputedTorque", gains={"K_v": 40.0}, duration=0.5,
                        dynamic_error=0.0, kinematic_error=0.0)
    built = build(scenario)
    assert isinstance(built[1], ControllerProtocol) and built[1].K_v == 40.0
    result = run(scenario, built)
    assert result.controller == "computed_torque" and result.status == "complete"
    # exact model: Δẍ + 40 Δẋ + 400 Δx = 0 from 15.2 cm off (the paper's q(0)): measured
    # 0.079 mm at 0.5 s, as (1 + 20t) e^(−20t) predicts (0.069 mm)
    assert np.linalg.norm(result.x[-1] - result.x_d[-1]) < 2e-4
    assert Scenario.from_dict(result.scenario).controller == f"{own}:ComputedTorque"


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("own_law:Missing", "module 'own_law' has no class 'Missing'"),
        ("no_such_module_24:Law", "cannot import module 'no_such_module_24'"),
        ("own_law", "must be one of"),
        ("own law:X", "package.module:Class"),
    ],
)
def test_a_bad_name_is_refused_naming_it(own, name, message):
    with pytest.raises(ValueError, match=message):
        Scenario(name)


def test_unknown_gains_of_ones_own_are_named(own):
    with pytest.raises(ValueError, match=r"unknown gains \['K_d'\].*known: \['K_p', 'K_v'\]"):
        Scenario(f"{own}:ComputedTorque", gains={"K_d": 3.0})


def test_a_missing_attribute_is_named_not_an_attribute_error(own):
    class Bare:
        def torque(self, t, q, v, x, xdot, z):
            return np.zeros(2), np.zeros(0)

    with pytest.raises(ControllerProtocolError, match="lacks name, state_labels, initial_state"):
        check_controller(Bare())
    plant, law, trajectory = build(Scenario("case2", duration=0.1))
    with pytest.raises(ControllerProtocolError, match="lacks name"):
        simulate(plant, Bare(), trajectory, [0.5, 1.0], duration=0.1)
    with pytest.raises(ControllerProtocolError, match="name must be a non-empty string"):
        build(Scenario(f"{own}:Nameless", duration=0.1))
    wrong = build(Scenario(f"{own}:WrongState", duration=0.1))[1]
    with pytest.raises(ControllerProtocolError, match=r"shape \(0,\), state_labels has 0 "
                       r"labels and n_state is 2"):
        simulate(plant, wrong, trajectory, [0.5, 1.0], duration=0.1)
    assert controller_class(f"{own}:ComputedTorque").name == "computed_torque"


def test_simulate_takes_module_class_and_refuses_a_bad_one_in_one_line(own, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--controller", f"{own}:ComputedTorque", "--duration", "0.2",
                 "--out", str(out)]) == 0
    assert Result.load(out / "computed_torque.npz").controller == "computed_torque"
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--controller", f"{own}:Missing", "--out", str(out)])
    assert exit_.value.code == 2 and "has no class 'Missing'" in capsys.readouterr().err


def test_compare_ranks_ones_own_beside_the_builtins_on_two_workers(own, tmp_path):
    points = compare_points(("paper",), ("case2", f"{own}:ComputedTorque"), (0.0,),
                            ("in_plane",), base={"duration": 0.3})
    frame = compare(points, tmp_path, workers=2, costs=False)
    assert list(frame["status"]) == ["complete", "complete"]
    assert set(frame["controller"]) == {"case2", f"{own}:ComputedTorque"}
    assert f"{own}:ComputedTorque" in (tmp_path / "compare.md").read_text()


def test_a_dask_cluster_imports_ones_own_module_it_did_not_have(cluster_without):
    scheduler = cluster_without("own_law_dask", MODULE)
    points = compare_points(("paper",), ("own_law_dask:ComputedTorque",), (0.0, 0.95),
                            ("in_plane",), base={"duration": 0.1})
    rows = sweep(points, scheduler=scheduler, progress=False)
    assert list(rows["status"]) == ["complete", "complete"]
