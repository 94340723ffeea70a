"""The compiled RK4 stages of Case 1's law (sim.steppers.staged) against the Python loop.

A staged step forms the stage's state, measures the plant and computes the
reference (7), its derivative and S_r (4) in one compiled call per stage,
Pinocchio's regressors Y_r between it and a second call ((9), (10)), then
ABA.  The Python loop (``rk4_step`` over ``loop``) calls the same row
functions batched, with NumPy between them: the rows differ only in the last
bits (ẋ = J q̇ summed in another order, the last stage's time (k + 1) h for
t + h).  Redundant arms and damped inverses ((N3)–(N4)) keep the Python loop.
"""

import numpy as np
import pytest

from cartesian_smc.control.adaptive import _AdaptiveLaw
from cartesian_smc.errors import SimulationError, SingularJacobianError
from cartesian_smc.io.result import Result
from cartesian_smc.sim.rollouts import Run, simulate_batch
from cartesian_smc.sim.steppers import ideal, law_of
from cartesian_smc.study import Scenario, build, paper_experiments, run, run_batch

#: Largest difference accepted between the staged and the Python loop's runs, relative to
#: each field's largest magnitude (at least 1).  Measured over these 0.5 s runs: 5.0e-15
#: (u of ur5 with the exact model), 6.7e-16 at 95 % error (ẋ), 1.8e-16 on the paper's arm (ẋ).
AGREEMENT = 1e-13


@pytest.fixture
def python_loop(monkeypatch):
    """Case 1's law without compiled stages: every run takes the Python loop."""

    def use_python_loop():
        monkeypatch.setattr(_AdaptiveLaw, "stages", lambda self, plants: None)

    return use_python_loop


def _agree(a, b, within=AGREEMENT):
    for field in ("q", "v", "z", "x", "xdot", "u"):
        x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
        assert x.shape == y.shape, field
        scale = max(1.0, float(np.abs(x).max(initial=0.0)))
        assert np.abs(x - y).max(initial=0.0) <= within * scale, field


@pytest.mark.parametrize("robot", ["paper", "ur5"])
def test_the_staged_runs_are_the_python_loops_runs(robot, python_loop):
    """Exact and 95 % wrong models (Θ̂(0)): the paper's arm, and ur5's 6-D pose task."""
    scenarios = [Scenario("case1", robot=robot, duration=0.5, dynamic_error=e, kinematic_error=e)
                 for e in (0.0, 0.95)]
    plant, controller, _ = build(scenarios[0])
    assert law_of([controller]).stages([plant]) is not None  # the compiled stages are tested
    staged = [run(s) for s in scenarios]
    python_loop()
    assert law_of([controller]).stages([plant]) is None
    for a, s in zip(staged, scenarios, strict=True):
        assert a.status == "complete"
        _agree(a, run(s))


def test_a_batchs_rows_are_the_runs_alone_bit_for_bit():
    """Three rows of their own Θ̂(0) and gains in one batch: each is its run alone."""
    base = Scenario("case1", robot="ur5", duration=0.2)
    scenarios = [base.replace(dynamic_error=0.5, name="wrong"),
                 base.replace(gains={"Gamma": 0.1}, name="fast"), base]
    batched = run_batch(scenarios)
    for scenario, row in zip(scenarios, batched, strict=True):
        alone = run(scenario)
        for field in ("q", "v", "z", "x", "xdot", "u"):
            np.testing.assert_array_equal(getattr(alone, field), getattr(row, field))


def test_a_staged_step_is_the_python_step_for_a_batch_with_its_own_errors(python_loop):
    """One step of 8 ur5 rows whose models differ: the state after it and (x, ẋ, u) at its
    start (measured 5.6e-17 and 1.4e-14, u of O(1e2) N·m)."""
    base = Scenario("case1", robot="ur5")
    batch = [build(base.replace(dynamic_error=e, kinematic_error=e))
             for e in np.linspace(0, 0.9, 8)]
    plants, controllers = [b[0] for b in batch], [b[1] for b in batch]
    n, p = plants[0].n, controllers[0].n_state
    rng = np.random.default_rng(3)
    q = np.array([b.q0 for b in batch]) + 0.05 * rng.standard_normal((8, n))
    v = 0.3 * rng.standard_normal((8, n))
    Z = np.array([c.model.theta for c in controllers]) * (1 + 0.01 * rng.standard_normal((8, p)))
    S = np.concatenate((q, v, Z), axis=1)
    staged_next, staged_out = ideal(1e-3)(plants, controllers, {})[0](7, 7e-3, S)
    python_loop()
    python_next, python_out = ideal(1e-3)(plants, controllers, {})[0](7, 7e-3, S)
    np.testing.assert_allclose(staged_next, python_next, rtol=0, atol=1e-13)
    for a, b in zip(staged_out, python_out, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-11)


def test_a_singular_row_stops_at_t0_in_the_staged_loop_as_in_the_python_loop(python_loop):
    """q2 = 0 stretches the paper's arm: J is singular at the first stage, alone in its batch."""
    plant, controller, trajectory = build(Scenario("case1"))
    runs = [Run(plant, controller, trajectory, q0, np.zeros(2), {})
            for q0 in (np.array([0.3, 1.2]), np.array([0.3, 0.0]), np.array([0.2, 1.3]))]
    outcomes = simulate_batch(runs, dt=1e-3, steps=50)
    stopped = outcomes[1]
    assert isinstance(stopped, SimulationError) and stopped.t == 0.0
    assert isinstance(stopped.__cause__, SingularJacobianError) and "J" in str(stopped)
    for r, outcome in zip(runs, outcomes, strict=True):  # the batch's rows are the runs alone
        (alone,) = simulate_batch([r], dt=1e-3, steps=50)
        assert type(alone) is type(outcome)
        if isinstance(alone, Result):
            np.testing.assert_array_equal(alone.u, outcome.u)
            np.testing.assert_array_equal(alone.z, outcome.z)
        else:
            assert str(alone) == str(outcome)
    python_loop()
    python = simulate_batch(runs, dt=1e-3, steps=50)
    assert str(python[1]) == str(stopped)
    _agree(python[0], outcomes[0])


def test_saturated_case1_takes_its_compiled_stages(monkeypatch):
    """Under saturation alone Case 1 steps through the compiled stages, u clipped before ABA
    and recorded clipped: the Python loop's run to rounding (measured 3.7e-13 N·m, 2.8e-16
    rad/s over 0.5 s), in a batch as alone, bit for bit."""
    import cartesian_smc.sim.realistic as realistic
    import cartesian_smc.sim.steppers as steppers

    scenario = paper_experiments()["case1"].replace(saturate=True, duration=0.5)
    calls = []
    monkeypatch.setattr(realistic, "staged", lambda *a, **k: calls.append(k["limit"])
                        or steppers.staged(*a, **k))
    batched = run_batch([scenario, scenario.replace(dynamic_error=0.5, name="wrong")])
    assert [np.atleast_2d(limit)[0].tolist() for limit in calls] == [[200.0, 100.0]]
    alone = run(scenario)
    np.testing.assert_array_equal(alone.u, batched[0].u)
    np.testing.assert_array_equal(alone.q, batched[0].q)
    monkeypatch.setattr(realistic, "saturated_only", lambda conditions: False)
    loop = run(scenario)
    assert np.abs(loop.u).max(axis=0).tolist() == [200.0, 100.0]  # it saturates
    _agree(batched[0], loop)


@pytest.mark.parametrize("robot, gains", [("panda", None), ("ur5", {"dls": 0.01})])
def test_redundant_and_damped_rows_keep_the_python_loop(robot, gains):
    """(N3)–(N4) are NumPy's: no stages for a redundant arm or a damped inverse."""
    plant, controller, _ = build(Scenario("case1", robot=robot, gains=gains or {}))
    assert law_of([controller]).stages([plant]) is None


def test_a_law_of_two_chain_structures_is_each_rows_law():
    """ur5's and z1's rows in one law (one reference call per task group): each row's u and
    Θ̂̇ are its law's alone, bit for bit."""
    built = [build(Scenario("case1", robot=robot)) for robot in ("ur5", "z1")]
    controllers = [b[1] for b in built]
    law = law_of(controllers)
    assert len(law._square._groups) == 2  # the compiled reference (SquareReference)
    rng = np.random.default_rng(5)
    Q = np.array([b[0].home for b in built]) + 0.1 * rng.standard_normal((2, 6))
    V = 0.3 * rng.standard_normal((2, 6))
    measured = [b[0]._position_jacobian(q) for b, q in zip(built, Q, strict=True)]
    X = np.array([x for x, _ in measured])
    Xdot = np.array([J @ v for (_, J), v in zip(measured, V, strict=True)])
    Z = np.array([c.model.theta for c in controllers])
    U, Zdot, failures = law(0.1, Q, V, X, Xdot, Z)
    assert not failures
    for b, controller in enumerate(controllers):
        u, zdot = controller.torque(0.1, Q[b], V[b], X[b], Xdot[b], Z[b])
        np.testing.assert_array_equal(U[b], u)
        np.testing.assert_array_equal(Zdot[b], zdot)
