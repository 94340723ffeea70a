"""The compiled RK4 stages of Case 2's law (sim.steppers.staged) against the Python loop.

The staged step measures the plants, evaluates the law and forms the stages'
states in one compiled call per stage; the Python loop (``rk4_step`` over
``loop``) computes the same equations with NumPy between Pinocchio calls.
Their rows differ only in the last bits (ẋ = J q̇ summed in another order,
the last stage's time (k + 1) h for t + h), so the runs agree to rounding.
"""

import numpy as np
import pinocchio as pin
import pytest

from cartesian_smc.control.sliding import _SlidingLaw
from cartesian_smc.errors import (
    OrientationSingularityError,
    SimulationError,
    SingularJacobianError,
)
from cartesian_smc.io.result import Result
from cartesian_smc.sim.rollouts import Run, simulate_batch
from cartesian_smc.sim.steppers import ideal, law_of
from cartesian_smc.study import Scenario, build, run

#: Largest difference accepted between the staged and the Python loop's runs, relative to
#: each field's largest magnitude (at least 1).  Measured 8.7e-15 (u of ur5's Case 2 at 95 %
#: error over these 0.5 s runs), 2.2e-15 on the paper's arm.
AGREEMENT = 1e-13


@pytest.fixture
def python_loop(monkeypatch):
    """Case 2's law without compiled stages: every run takes the Python loop."""

    def use_python_loop():
        monkeypatch.setattr(_SlidingLaw, "stages", lambda self, plants: None)

    return use_python_loop


def _agree(a, b):
    for field in ("q", "v", "z", "x", "xdot", "u"):
        x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
        assert x.shape == y.shape, field
        scale = max(1.0, float(np.abs(x).max()))
        assert np.abs(x - y).max() <= AGREEMENT * scale, field


def _scenarios(robot):
    return [
        Scenario(controller, robot=robot, duration=0.5, dynamic_error=e, kinematic_error=e)
        for controller in ("case2", "tbg")
        for e in (0.0, 0.95)
    ]


@pytest.mark.parametrize("robot", ["paper", "ur5"])
def test_the_staged_runs_are_the_python_loops_runs(robot, python_loop):
    """Case 2 and the TBG, exact and 95 % wrong models: the paper's arm and ur5's 6-D pose."""
    scenarios = _scenarios(robot)
    plant, controller, _ = build(scenarios[0])
    assert law_of([controller]).stages([plant]) is not None  # the compiled stages are tested
    staged = [run(s) for s in scenarios]
    python_loop()
    assert law_of([controller]).stages([plant]) is None
    for a, s in zip(staged, scenarios, strict=True):
        _agree(a, run(s))


def test_a_staged_step_is_the_python_step_for_a_batch_with_its_own_errors(python_loop):
    """One step of 8 rows whose estimates differ: the state after it and (x, ẋ, u) at its start."""
    base = Scenario("case2", robot="ur5")
    errors = np.linspace(0, 0.9, 8)
    batch = [build(base.replace(dynamic_error=e, kinematic_error=e)) for e in errors]
    plants, controllers = [b[0] for b in batch], [b[1] for b in batch]
    rng = np.random.default_rng(3)
    q = np.array([b.q0 for b in batch]) + 0.05 * rng.standard_normal((8, 6))
    v = 0.3 * rng.standard_normal((8, 6))
    Z = 0.01 * rng.standard_normal((8, 12))
    S = np.concatenate((q, v, Z), axis=1)
    step = ideal(1e-3)(plants, controllers, {})[0]
    staged_next, staged_out = step(7, 7e-3, S)
    python_loop()
    python_next, python_out = ideal(1e-3)(plants, controllers, {})[0](7, 7e-3, S)
    np.testing.assert_allclose(staged_next, python_next, rtol=0, atol=1e-13)
    for a, b in zip(staged_out, python_out, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-10)  # u is O(1e2) N·m


def _outcomes(runs):
    return simulate_batch(runs, dt=1e-3, steps=50)


def test_a_singular_row_stops_at_t0_in_the_staged_loop_as_in_the_python_loop(python_loop):
    """q2 = 0 stretches the paper's arm: Ĵ is singular at the first stage, alone in its batch.

    (A scenario refuses such a start; the rollouts take what the caller checked.)"""
    plant, controller, trajectory = build(Scenario("case2"))
    runs = [
        Run(plant, controller, trajectory, q0, np.zeros(2), {})
        for q0 in (np.array([0.3, 1.2]), np.array([0.3, 0.0]), np.array([0.2, 1.3]))
    ]
    outcomes = _outcomes(runs)
    stopped = outcomes[1]
    assert isinstance(stopped, SimulationError) and stopped.t == 0.0
    assert isinstance(stopped.__cause__, SingularJacobianError) and "Ĵ" in str(stopped)
    assert len(stopped.result.t) == 0
    for r, outcome in zip(runs, outcomes, strict=True):  # the batch's rows are the runs alone
        (alone,) = _outcomes([r])
        assert type(alone) is type(outcome)
        if isinstance(alone, SimulationError):
            assert str(alone) == str(outcome)
        else:
            np.testing.assert_array_equal(alone.u, outcome.u)
            np.testing.assert_array_equal(alone.q, outcome.q)
    python_loop()
    assert str(_outcomes([runs[1]])[0]) == str(stopped)


def test_a_plant_beyond_the_largest_rotation_stops_as_in_the_python_loop(python_loop):
    """ur5's wrist starts 166° from the pose task's reference, turning at 20 rad/s: the true
    robot, whose task reference is turned 4° from the estimate's, passes 170° within a few
    steps; the row stops there with the plant's angle, not the estimate's, as in the Python
    loop, and the rows beside it go on."""
    _, controller, trajectory = build(Scenario("case2", robot="ur5"))
    estimate = controller.estimate
    turn = pin.exp3(np.array([0.0, 0.0, np.radians(4.0)]))
    plant = estimate.with_task("pose", reference=estimate.task.reference @ turn)
    q0, v0 = estimate.home.copy(), np.zeros(6)
    turned, turning = q0.copy(), v0.copy()
    turned[5] += 2.9
    turning[5] = 20.0
    runs = [Run(plant, controller, trajectory, q, v, {})
            for q, v in ((q0, v0), (turned, turning), (q0, v0))]
    outcomes = _outcomes(runs)
    stopped = outcomes[1]
    assert isinstance(stopped, SimulationError) and 0.0 < stopped.t < 0.05
    cause = stopped.__cause__
    assert isinstance(cause, OrientationSingularityError)
    q = stopped.state[:6]  # the step's start; the refusal came at one of its stages
    angles = [np.degrees(np.linalg.norm(pin.log3(r.task.reference.T @ r.placement(q).rotation)))
              for r in (plant, estimate)]
    assert abs(angles[0] - angles[1]) > 1.0
    assert isinstance(outcomes[0], Result) and isinstance(outcomes[2], Result)
    np.testing.assert_array_equal(outcomes[0].u, outcomes[2].u)
    python_loop()
    python = _outcomes(runs)
    assert str(python[1]) == str(stopped)
    _agree(python[0], outcomes[0])
