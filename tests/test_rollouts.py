"""Lockstep rollouts: a batch's rows are the unbatched runs, bit for bit, failures included."""

import numpy as np
import pinocchio as pin
import pytest

from cartesian_smc.control import SlidingModeCartesian, TimeBaseGenerator
from cartesian_smc.errors import SimulationError, SingularJacobianError
from cartesian_smc.model.tasks import TaskRows
from cartesian_smc.numerics.batching import Latest, Shared, key
from cartesian_smc.sim.rollouts import Run, simulate_batch
from cartesian_smc.sim.steppers import law_of
from cartesian_smc.study import (
    ALL_CONTROLLERS,
    Scenario,
    build,
    run,
    run_batch,
)
from cartesian_smc.study.building import _runnable
from cartesian_smc.study.sweep import Vary, chunks, concatenate, grid, run_point, run_points
from cartesian_smc.trajectory import Circle, CustomTrajectory


def _same_result(a, b):
    for field in ("q", "v", "z", "x", "xdot", "u", "x_d", "xdot_d"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
    assert a.status == b.status and a.message == b.message and a.scenario == b.scenario


def test_a_batch_with_a_divergent_a_singular_and_a_refused_run_gives_the_unbatched_runs():
    """Kinova's TBG with the exact model and a per-joint K_d = 30 s⁻¹ × Ĥ_ii stops on a
    singular Ĵ at 0.744 s; Case 1 with Γ = 10 diverges at 3 ms; K_d = −1 is refused when
    built.  Each outcome, and the runs beside them, equal the run alone: same arrays bit for
    bit, same status and message."""
    kinova = Scenario("tbg", robot="kinova", dynamic_error=0, kinematic_error=0, duration=1.0)
    built = build(kinova)
    per_joint = tuple(30.0 * np.diag(built[1].estimate.inertia(built.q0)))
    scenarios = [
        kinova.replace(gains={"K_d": per_joint}),
        Scenario("tbg", robot="kinova", duration=1.0),
        Scenario("case1", gains={"Gamma": 10.0}, duration=1.0),
        Scenario("case1", duration=1.0),
        Scenario("case1", gains={"K_d": -1}),
        Scenario("case1", dynamic_error=0.5, duration=1.0),
    ]
    outcomes = run_batch(scenarios)
    kinds = [type(o).__name__ for o in outcomes]
    assert kinds == ["SimulationError", "Result", "SimulationError", "Result", "ValueError",
                     "Result"]
    assert isinstance(outcomes[0].__cause__, SingularJacobianError)
    assert outcomes[0].t == pytest.approx(0.744) and outcomes[2].t == pytest.approx(0.003)
    for scenario, outcome in zip(scenarios, outcomes, strict=True):
        try:
            alone = run(scenario)
        except SimulationError as exc:
            assert str(exc) == str(outcome) and exc.t == outcome.t
            np.testing.assert_array_equal(exc.state, outcome.state)
            _same_result(exc.result, outcome.result)
        except ValueError as exc:
            assert str(exc) == str(outcome)
        else:
            _same_result(alone, outcome)


def test_batched_sweep_rows_equal_the_rows_of_points_run_one_by_one():
    """Rows of a sweep whose points differ in gains, errors and gravity, with runs that
    diverge (Γ = 10, 3): identical, whatever the batches."""
    points = concatenate(
        *(
            grid(["case1"], [Vary("Gamma", (0.0, 0.01, 3.0, 10.0))],
                 base={"duration": 0.5, "gravity": g})
            for g in ("normal", "in_plane")
        ),
        grid(["case2", "tbg"], [Vary("param_error", (-0.5, 0.95))], base={"duration": 0.5}),
    )
    alone = {r["index"]: r for r in (run_point(p) for p in points)}
    statuses = sorted(r["status"] for r in alone.values())
    assert "diverged" in statuses and "complete" in statuses
    for workers in (1, 3):
        batched = [row for batch in chunks(points, workers) for row in run_points(batch)]
        assert len(batched) == len(points)
        for row in batched:
            expected = alone[row["index"]]
            assert row.keys() == expected.keys()
            for name, value in row.items():
                other = expected[name]
                same = value == other or (value != value and other != other)  # NaN == NaN
                assert same, (row["name"], name, value, other)


@pytest.mark.parametrize("name", ALL_CONTROLLERS)
def test_each_batched_law_equals_its_single_run_law_row_by_row(name):
    """Three controllers of one class that differ in gains and model errors, evaluated
    together at three states: each row equals that controller's own torque, bit for bit."""
    built = [
        build(Scenario(name, dynamic_error=e, kinematic_error=e / 2))
        for e in (0.0, 0.5, 0.95)
    ]
    controllers = [b[1] for b in built]
    plant = built[0][0]
    rng = np.random.default_rng(4)
    Q = built[0].q0 + rng.uniform(-0.2, 0.2, (3, plant.n))
    V = rng.uniform(-1, 1, (3, plant.n))
    X = np.array([plant.position(q) for q in Q])
    Xdot = np.array([plant.task_velocity(q, v) for q, v in zip(Q, V, strict=True)])
    Z = np.array([c.initial_state(q, v, x, xd) for c, q, v, x, xd
                  in zip(controllers, Q, V, X, Xdot, strict=True)])
    U, Zdot, failures = law_of(controllers)(0.7, Q, V, X, Xdot, Z)
    assert failures == {}
    for b, c in enumerate(controllers):
        u, zdot = c.torque(0.7, Q[b], V[b], X[b], Xdot[b], Z[b])
        np.testing.assert_array_equal(U[b], u)
        np.testing.assert_array_equal(Zdot[b], zdot)


def test_a_singular_row_of_a_law_is_reported_and_the_others_are_untouched():
    built = build(Scenario("case2"))
    plant, c = built[0], built[1]
    Q = np.array([built.q0, [0.3, 0.0], built.q0 + 0.1])  # q₂ = 0: the arm stretched
    V = np.zeros((3, 2))
    X = np.array([plant.position(q) for q in Q])
    Z = np.array([c.initial_state(q, v, x, 0 * x) for q, v, x in zip(Q, V, X, strict=True)])
    U, _, failures = law_of([c, c, c])(0.1, Q, V, X, 0 * X, Z)
    assert list(failures) == [1] and isinstance(failures[1], SingularJacobianError)
    assert np.all(np.isnan(U[1])) and np.all(np.isfinite(U[[0, 2]]))
    np.testing.assert_array_equal(U[2], c.torque(0.1, Q[2], V[2], X[2], 0 * X[2], Z[2])[0])
    with pytest.raises(SingularJacobianError):
        c.torque(0.1, Q[1], V[1], X[1], 0 * X[1], Z[1])


@pytest.mark.parametrize(
    "robot, task",
    [("ur5", "pose"), ("kinova", "pose"), ("finger_edu", None), ("paper", None),
     ("paper", "tilted")],
)
def test_task_rows_measure_what_a_single_run_measures(robot, task):
    """A batch's rows are a single run's (the robot's hot path, a batch of one), exactly.

    Also along axes that are not world axes (the paper's plane, tilted by 0.3 rad).
    Against the tasks' own Pinocchio methods: tests/test_task_rows.py (to 1e-12).
    """
    built = build(Scenario("case2", robot=robot, task="pose" if task == "pose" else ""))
    plant = built[0]
    if task == "tilted":
        c, s = np.cos(0.3), np.sin(0.3)
        plant = plant.with_task("position", axes=[[c, s, 0.0], [-s, c, 0.0]])
    rng = np.random.default_rng(2)
    Q = np.array([plant.integrate(built.q0, rng.uniform(-0.3, 0.3, plant.n)) for _ in range(4)])
    X, J, failures = TaskRows([plant.task] * 4).measure(Q)
    J_hat = TaskRows([plant.task] * 4).jacobian(Q)[0]
    assert failures == {}
    for b, q in enumerate(Q):
        x, J1 = plant._position_jacobian(q)
        np.testing.assert_array_equal(X[b], x)
        np.testing.assert_array_equal(J[b], J1)
        np.testing.assert_array_equal(J_hat[b], plant._jacobian(q))


def test_rows_share_a_trajectory_only_when_its_key_says_they_are_equal():
    a, b = Circle(), Circle()
    c = Circle(radius=0.2)
    zero = lambda t: np.zeros(2)  # noqa: E731
    custom = CustomTrajectory(zero, zero, zero, 2)
    assert key(a) == key(b) != key(c)
    assert key(custom) == id(custom)
    shared = Shared([a, b, c, custom])
    x_d = shared(0.5)[0]
    assert x_d.shape == (4, 2)
    np.testing.assert_array_equal(x_d[0], a(0.5)[0])
    np.testing.assert_array_equal(x_d[2], c(0.5)[0])
    assert len(Shared([a, b])._functions) == 1
    t1, t2 = TimeBaseGenerator(0.4, 2.2, 2), TimeBaseGenerator(0.4, 2.2, 2, delta=1e-2)
    assert key(t1) == key(TimeBaseGenerator(0.4, 2.2, 2)) != key(t2)


def test_simulate_batch_keeps_going_when_every_other_row_stops():
    """Half the rows diverge at once (Γ = 10): the rest run to the end."""
    ok = Scenario("case1", duration=0.2)
    bad = Scenario("case1", gains={"Gamma": 10.0}, duration=0.2)
    runs = [_runnable(s, build(s)) for s in (ok, bad, ok, bad)]
    out = simulate_batch(runs, dt=1e-3, steps=200)
    assert [type(o).__name__ for o in out] == ["Result", "SimulationError"] * 2
    assert len(out[0].t) == 201 and out[0].status == "complete"
    assert len(out[1].result.t) == 3  # t = 0, 1, 2 ms; diverged at 3 ms
    _same_result(out[0], out[2])


def test_a_custom_sign_law_is_batched_row_by_row():
    est = build(Scenario("case2"))[1].estimate
    signs = [None, lambda s: np.clip(s * 100, -1, 1)]
    controllers = [SlidingModeCartesian(est, Circle(), 60, 30, 0.01, 20, sign=s) for s in signs]
    Q, V = np.array([[-0.5, 0.9]] * 2), np.zeros((2, 2))
    X = np.array([est.position(q) for q in Q]) + 0.01
    Z = np.array([c.initial_state(q, v, x, 0 * x) for c, q, v, x
                  in zip(controllers, Q, V, X, strict=True)])
    Z[:, :2] = 0.003
    _, Zdot, _ = law_of(controllers)(0.2, Q, V, X, 0 * X, Z)
    for b, c in enumerate(controllers):
        np.testing.assert_array_equal(Zdot[b], c.torque(0.2, Q[b], V[b], X[b], 0 * X[b], Z[b])[1])


class _Damping:
    """A user's controller with no batched law (u = −D q̇): a batch runs it row by row."""

    name, n_state, state_labels = "user_damping", 0, []

    def __init__(self, D):
        self.D = D

    def initial_state(self, q, v, x, xdot):
        return np.zeros(0)

    def torque(self, t, q, v, x, xdot, z):
        if t > 0.05 and self.D < 0:
            raise ValueError(f"negative damping {self.D}")
        return -self.D * v, np.zeros(0)


def test_a_controller_without_a_batched_law_runs_row_by_row_and_equals_its_runs_alone():
    plant, _, trajectory = built = build(Scenario("case2"))
    controllers = [_Damping(d) for d in (1.0, -1.0, 3.0)]
    assert type(law_of(controllers)).__name__ == "RowLaw"
    runs = [Run(plant, c, trajectory, built.q0, np.zeros(plant.n), {}) for c in controllers]
    together = simulate_batch(runs, dt=1e-3, steps=100)
    alone = [simulate_batch([r], dt=1e-3, steps=100)[0] for r in runs]
    assert [type(o).__name__ for o in together] == ["Result", "ValueError", "Result"]
    assert str(together[1]) == str(alone[1]) == "negative damping -1.0"
    _same_result(together[0], alone[0])
    _same_result(together[2], alone[2])
    assert not np.array_equal(together[0].q, together[2].q)


def test_runs_under_realistic_conditions_are_batched_and_equal_their_runs_alone():
    """Noise of several seeds, saturation, friction, a payload from 0.1 s, digital control
    at two rates (two batches), a run whose Ĵ turns singular (the adaptive Jacobian with
    saturation and L_k = 3e-3, at 0.1 s), one that diverges at 3 ms, one refused (a negative
    gain) and kinova (continuous joints: noise applied by Pinocchio's integrate): each outcome
    is the run's alone, bit for bit, message and partial result included."""
    case2 = Scenario("case2", gains={"gamma_p": 5.0}, duration=0.3)
    scenarios = [
        *(case2.replace(noise_q=1e-4, noise_v=1e-3, noise_seed=s) for s in (1, 2)),
        case2.replace(saturate=True, viscous=(2.0, 1.0), coulomb=0.5),
        case2.replace(payload_mass=3.0, payload_time=0.1, noise_q=1e-5),
        case2.replace(control_dt=3e-3, noise_q=1e-4),
        case2.replace(control_dt=3e-3, coulomb=1.0),
        case2.replace(control_dt=5e-3),
        Scenario("case1", gains={"Gamma": 10.0}, duration=0.3).replace(noise_q=1e-4),
        Scenario("case1", duration=0.3).replace(saturate=True),
        Scenario("adaptive_jacobian", duration=0.3, gains={"L_k": 3e-3}).replace(saturate=True),
        Scenario("adaptive_jacobian", duration=0.3, gains={"L_k": 1e-3}).replace(viscous=0.5),
        Scenario("case2", duration=0.3, gains={"K_d": -1.0}).replace(noise_q=1e-4),
        Scenario("case2", robot="kinova", duration=0.1).replace(noise_q=1e-4),
        Scenario("case2", robot="kinova", duration=0.1).replace(noise_q=1e-4, noise_seed=9),
        case2,  # an ideal run beside them
    ]
    outcomes = run_batch(scenarios)
    kinds = [type(o).__name__ for o in outcomes]
    assert kinds == ["Result"] * 7 + ["SimulationError", "Result", "SimulationError", "Result",
                                      "ValueError", "Result", "Result", "Result"]
    assert isinstance(outcomes[9].__cause__, SingularJacobianError)
    assert outcomes[9].t == pytest.approx(0.1) and outcomes[7].t == pytest.approx(0.003)
    assert not np.array_equal(outcomes[0].u, outcomes[1].u)  # two seeds, two draws
    for scenario, outcome in zip(scenarios, outcomes, strict=True):
        try:
            alone = run(scenario)
        except SimulationError as exc:
            assert str(exc) == str(outcome) and exc.t == outcome.t
            _same_result(exc.result, outcome.result)
        except ValueError as exc:
            assert str(exc) == str(outcome)
        else:
            _same_result(alone, outcome)


def test_realistic_runs_share_a_batch_only_with_the_same_control_timing(monkeypatch):
    import cartesian_smc.sim.simulator as simulator

    sizes = []
    real = simulator.simulate_batch

    def counting(runs, **kwargs):
        sizes.append((len(runs), kwargs["stepper"] is None))
        return real(runs, **kwargs)

    monkeypatch.setattr(simulator, "simulate_batch", counting)
    base = Scenario("case2", duration=0.05)
    run_batch([base, base.replace(noise_q=1e-4), base.replace(noise_q=1e-4, noise_seed=3),
               base.replace(control_dt=5e-3), base.replace(control_dt=5e-3, saturate=True),
               base.replace(control_dt=1e-2)])
    assert sorted(sizes) == [(1, False), (1, True), (2, False), (2, False)]


def test_realistic_conditions_on_continuous_joints_that_change_nothing_give_the_ideal_run():
    """kinova (3 continuous joints, nq = 9, nv = 6) saturating at limits it never reaches
    (peak 17.5 N·m against 20–80 N·m, measured): the ideal run, bit for bit; with noise,
    another run whose configurations stay unit (cos, sin) pairs."""
    base = Scenario("case2", robot="kinova", duration=0.3)
    ideal, saturated = run(base), run(base.replace(saturate=True))
    assert np.abs(ideal.u).max() < 20.0
    for field in ("q", "v", "z", "x", "u"):
        np.testing.assert_array_equal(getattr(saturated, field), getattr(ideal, field))
    noisy = run(base.replace(noise_q=1e-3, noise_seed=2))
    assert np.abs(noisy.x - ideal.x).max() > 1e-6
    model = build(base)[0].model
    for q in noisy.q[::50]:
        np.testing.assert_allclose(pin.normalize(model, q), q, atol=1e-12)


def test_latest_keeps_the_last_value_while_t_holds():
    calls = []
    latest = Latest(lambda t: calls.append(t) or (t, 2 * t))
    assert latest(0.5) == (0.5, 1.0) and latest(0.5) == (0.5, 1.0)
    assert latest(1.0) == (1.0, 2.0) and latest(0.5) == (0.5, 1.0)
    assert calls == [0.5, 1.0, 0.5]
