"""The baselines' compiled RK4 stages (sim.steppers.staged) against the Python loop.

A staged step forms the stage's state, measures the plant and evaluates the
law's row functions in one compiled call per stage, with Pinocchio between
two calls where the law needs dynamics (the boundary-layer SMC's regressors
Y_r), then ABA.  The Python loop (``rk4_step`` over ``loop``) calls the same
row functions batched, with NumPy between them: the rows differ only in the
last bits (ẋ = J q̇ summed in another order, the last stage's time (k + 1) h
for t + h).  Redundant arms and damped inverses keep the Python loop.
"""

import numpy as np
import pinocchio as pin
import pytest

from cartesian_smc.control.boundary_layer import _BoundaryLayerLaw
from cartesian_smc.control.joint_pd import _JointLaw
from cartesian_smc.control.osc import _OperationalLaw
from cartesian_smc.control.transpose_pd import _TransposeLaw
from cartesian_smc.errors import (
    OrientationSingularityError,
    SimulationError,
    SingularJacobianError,
)
from cartesian_smc.io.result import Result
from cartesian_smc.sim.rollouts import Run, simulate_batch
from cartesian_smc.sim.steppers import ideal, law_of
from cartesian_smc.study import Scenario, build, run, run_batch

#: The baselines with compiled stages, and their batched laws.
LAWS = {"smc_bl": _BoundaryLayerLaw, "jt_pd": _TransposeLaw, "joint_pd": _JointLaw,
        "osc": _OperationalLaw}

#: The laws that invert Ĵ (a singular Ĵ stops their rows; a damped inverse is NumPy's).
INVERTING = ["smc_bl", "joint_pd", "osc"]

#: Largest difference accepted between the staged and the Python loop's runs, relative to
#: each field's largest magnitude (at least 1).  Measured over these 0.5 s runs: smc_bl
#: 7.7e-16 on the paper's arm (u), 4.1e-15 on ur5 (u at 95 % error), 1.7e-15 saturated (u);
#: jt_pd 1.2e-15, 8.2e-15 (u of ur5's exact model), 6.8e-16; joint_pd 1.6e-16, 5.9e-16,
#: 2.8e-16 (ẋ, ẋ, u); osc 1.2e-15 (u), 5.5e-16 (ẋ), 9.4e-16 (u).
AGREEMENT = 1e-13
#: The same for the rows beside the one the plant's rotation stops: ur5 at its 95 % wrong
#: estimate from home, u peaking at 7.7e3 N·m; measured 4.6e-13 (smc_bl's u).
ROTATION_AGREEMENT = 1e-11


@pytest.fixture
def python_loop(monkeypatch):
    """The baselines' laws without compiled stages: every run takes the Python loop."""

    def use_python_loop():
        for law in LAWS.values():
            monkeypatch.setattr(law, "stages", lambda self, plants: None)

    return use_python_loop


def _agree(a, b, within=AGREEMENT):
    for field in ("q", "v", "z", "x", "xdot", "u"):
        x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
        assert x.shape == y.shape, field
        scale = max(1.0, float(np.abs(x).max(initial=0.0)))
        assert np.abs(x - y).max(initial=0.0) <= within * scale, field


@pytest.mark.parametrize("controller", list(LAWS))
@pytest.mark.parametrize("robot", ["paper", "ur5"])
def test_the_staged_runs_are_the_python_loops_runs(controller, robot, python_loop):
    """Exact and 95 % wrong models: the paper's arm, and ur5's 6-D pose task."""
    scenarios = [Scenario(controller, robot=robot, duration=0.5, dynamic_error=e,
                          kinematic_error=e) for e in (0.0, 0.95)]
    plant, law, _ = build(scenarios[0])
    assert law_of([law]).stages([plant]) is not None  # the compiled stages are tested
    staged = [run(s) for s in scenarios]
    python_loop()
    assert law_of([law]).stages([plant]) is None
    for a, s in zip(staged, scenarios, strict=True):
        assert a.status == "complete"
        _agree(a, run(s))


@pytest.mark.parametrize("controller", list(LAWS))
def test_a_batchs_rows_are_the_runs_alone_bit_for_bit(controller):
    """Three ur5 rows of their own estimates in one batch: each is its run alone."""
    base = Scenario(controller, robot="ur5", duration=0.2)
    scenarios = [base.replace(dynamic_error=0.5, name="wrong"),
                 base.replace(kinematic_error=0.3, name="bent"), base]
    batched = run_batch(scenarios)
    for scenario, row in zip(scenarios, batched, strict=True):
        alone = run(scenario)
        for field in ("q", "v", "z", "x", "xdot", "u"):
            np.testing.assert_array_equal(getattr(alone, field), getattr(row, field))


@pytest.mark.parametrize("controller", list(LAWS))
def test_a_staged_step_is_the_python_step_for_a_batch_with_its_own_errors(controller,
                                                                           python_loop):
    """One step of 8 ur5 rows whose estimates differ: the state after it and (x, ẋ, u) at
    its start (the tolerances of Case 1's test: u is O(1e2) N·m)."""
    base = Scenario(controller, robot="ur5")
    batch = [build(base.replace(dynamic_error=e, kinematic_error=e))
             for e in np.linspace(0, 0.9, 8)]
    plants, controllers = [b[0] for b in batch], [b[1] for b in batch]
    n = plants[0].n
    rng = np.random.default_rng(3)
    q = np.array([b.q0 for b in batch]) + 0.05 * rng.standard_normal((8, n))
    v = 0.3 * rng.standard_normal((8, n))
    Z = np.array([c.initial_state(b.q0, None, None, None) for c, b in zip(controllers, batch,
                                                                           strict=True)])
    S = np.concatenate((q, v, Z.reshape(8, -1)), axis=1)
    staged_next, staged_out = ideal(1e-3)(plants, controllers, {})[0](7, 7e-3, S)
    python_loop()
    python_next, python_out = ideal(1e-3)(plants, controllers, {})[0](7, 7e-3, S)
    np.testing.assert_allclose(staged_next, python_next, rtol=0, atol=1e-13)
    for a, b in zip(staged_out, python_out, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-11)


@pytest.mark.parametrize("controller", ["smc_bl", "osc"])  # the joint PD's Ĵ is at q_d: below
def test_a_singular_row_stops_at_t0_in_the_staged_loop_as_in_the_python_loop(controller,
                                                                               python_loop):
    """q2 = 0 stretches the paper's arm: Ĵ is singular at the first stage, alone in its batch."""
    plant, law, trajectory = build(Scenario(controller))
    runs = [Run(plant, law, trajectory, q0, np.zeros(2), {})
            for q0 in (np.array([0.3, 1.2]), np.array([0.3, 0.0]), np.array([0.2, 1.3]))]
    outcomes = simulate_batch(runs, dt=1e-3, steps=50)
    stopped = outcomes[1]
    assert isinstance(stopped, SimulationError) and stopped.t == 0.0
    assert isinstance(stopped.__cause__, SingularJacobianError) and "Ĵ" in str(stopped)
    for r, outcome in zip(runs, outcomes, strict=True):  # the batch's rows are the runs alone
        (alone,) = simulate_batch([r], dt=1e-3, steps=50)
        assert type(alone) is type(outcome)
        if isinstance(alone, Result):
            np.testing.assert_array_equal(alone.u, outcome.u)
            np.testing.assert_array_equal(alone.q, outcome.q)
        else:
            assert str(alone) == str(outcome)
    python_loop()
    python = simulate_batch(runs, dt=1e-3, steps=50)
    assert str(python[1]) == str(stopped)
    _agree(python[0], outcomes[0])


def test_the_joint_pds_singular_row_is_the_python_loops(python_loop):
    """A step of two rows of the paper's arm, one of them at a singular q_d (q_d2 = 0): the
    same error as the Python loop's, the other row's state to rounding."""
    plant, law, _ = build(Scenario("joint_pd"))
    S = np.array([[0.3, 1.2, 0.0, 0.0, 0.3, 0.0], [0.2, 1.3, 0.0, 0.0, 0.21, 1.29]])
    outcomes = []
    for python in (False, True):
        if python:
            python_loop()
        failed = {}
        S_next, _ = ideal(1e-3)([plant] * 2, [law] * 2, failed)[0](0, 0.0, S)
        outcomes.append((failed, S_next))
    (staged, S_staged), (loop, S_loop) = outcomes
    assert list(staged) == list(loop) == [0]
    assert isinstance(staged[0], SingularJacobianError) and "Ĵ" in str(staged[0])
    assert str(staged[0]) == str(loop[0])
    np.testing.assert_allclose(S_staged[1], S_loop[1], rtol=0, atol=1e-13)


def test_the_joint_pds_unreached_rows_are_the_python_loops(python_loop):
    """Estimates that cannot reach x_d(0) (q_d(0) NaN) fail at the first stage with the
    inverse kinematics' reason, staged as in the Python loop (test_baselines' runs)."""
    from cartesian_smc.study.compare import compare_points
    from cartesian_smc.study.sweep import run_points

    points = compare_points(controllers=("joint_pd",), errors=(0.95,), gravities=("normal",),
                            seeds=3, base={"duration": 0.05})
    staged = run_points(points)
    python_loop()
    loop = run_points(points)
    assert [r["status"] for r in staged] == ["unreachable", "complete", "unreachable"]
    assert [r["reason"] for r in staged] == [r["reason"] for r in loop]


@pytest.mark.parametrize("controller", list(LAWS))
def test_a_plant_beyond_the_largest_rotation_stops_as_in_the_python_loop(controller,
                                                                        python_loop):
    """ur5's wrist starts 2.92 rad from its home, turning at 20 rad/s (the joint PD, which
    brakes it harder: 2.935 rad, 40 rad/s): the true robot, whose task reference is turned
    4° from the estimate's, passes 170° within a few steps (3 ms);
    the row stops there with the plant's angle, as in the Python loop, and the rows beside
    it go on."""
    _, law, trajectory = build(Scenario(controller, robot="ur5"))
    estimate = law.estimate
    turn = pin.exp3(np.array([0.0, 0.0, np.radians(4.0)]))
    plant = estimate.with_task("pose", reference=estimate.task.reference @ turn)
    q0, v0 = estimate.home.copy(), np.zeros(6)
    turned, turning = q0.copy(), v0.copy()
    turned[5], turning[5] = (2.935, 40.0) if controller == "joint_pd" else (2.92, 20.0)
    turned[5] += q0[5]
    runs = [Run(plant, law, trajectory, q, v, {}) for q, v in ((q0, v0), (turned, turning),
                                                                (q0, v0))]
    outcomes = simulate_batch(runs, dt=1e-3, steps=50)
    stopped = outcomes[1]
    assert isinstance(stopped, SimulationError) and 0.0 < stopped.t < 0.05
    assert isinstance(stopped.__cause__, OrientationSingularityError)
    assert isinstance(outcomes[0], Result) and isinstance(outcomes[2], Result)
    np.testing.assert_array_equal(outcomes[0].u, outcomes[2].u)
    python_loop()
    python = simulate_batch(runs, dt=1e-3, steps=50)
    assert str(python[1]) == str(stopped)
    _agree(python[0], outcomes[0], ROTATION_AGREEMENT)


@pytest.mark.parametrize("controller", list(LAWS))
def test_saturated_runs_take_the_compiled_stages(controller, monkeypatch):
    """Under saturation alone the law steps through its compiled stages, u clipped before
    ABA and recorded clipped: the Python stepper's realistic run to rounding, in a batch as
    alone, bit for bit."""
    import cartesian_smc.sim.realistic as realistic
    import cartesian_smc.sim.steppers as steppers

    scenario = Scenario(controller, duration=0.5, dynamic_error=0.5).replace(saturate=True)
    calls = []
    monkeypatch.setattr(realistic, "staged", lambda *a, **k: calls.append(k["limit"])
                        or steppers.staged(*a, **k))
    batched = run_batch([scenario, scenario.replace(kinematic_error=0.3, name="bent")])
    assert len(calls) == 1
    alone = run(scenario)
    np.testing.assert_array_equal(alone.u, batched[0].u)
    np.testing.assert_array_equal(alone.q, batched[0].q)
    monkeypatch.setattr(realistic, "saturated_only", lambda conditions: False)
    loop = run(scenario)
    limit = np.atleast_2d(calls[0])[0]
    assert np.isclose(np.abs(loop.u).max(axis=0), limit).any()  # it saturates
    _agree(batched[0], loop)


@pytest.mark.parametrize("controller", list(LAWS))
@pytest.mark.parametrize("robot, gains", [("panda", None), ("ur5", {"dls": 0.01})])
def test_redundant_and_damped_rows_keep_the_python_loop(controller, robot, gains):
    """(N3)–(N6) are NumPy's: no stages for a redundant arm, nor for a damped inverse of the
    laws that invert Ĵ (the transpose PD has none: its square rows are staged)."""
    plant, law, _ = build(Scenario(controller, robot=robot, gains=gains or {}))
    staged = law_of([law]).stages([plant]) is not None
    assert staged == (robot == "ur5" and controller not in INVERTING)
