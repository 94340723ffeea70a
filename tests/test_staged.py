"""The compiled RK4 stages of Case 2's law (sim.steppers.staged) against the Python loop.

The staged step measures the plants, evaluates the law and forms the stages'
states in one compiled call per stage; the Python loop (``rk4_step`` over
``loop``) computes the same equations with NumPy between Pinocchio calls.
Their rows differ only in the last bits (ẋ = J q̇ summed in another order,
the last stage's time (k + 1) h for t + h), so the runs agree to rounding.
Redundant arms and damped inverses take (N3) in the stages, with the
generalised inverse's row functions; the rows whose rank bound does not
decide are decided by the SVD between the kernel and ABA.
"""

import math

import numpy as np
import pinocchio as pin
import pytest

from cartesian_smc.control import SlidingModeCartesian, TimeBaseGenerator, sliding
from cartesian_smc.control.gain_rules import default_gains
from cartesian_smc.control.sliding import _SlidingLaw
from cartesian_smc.control.tbg import ConstantGain
from cartesian_smc.errors import (
    OrientationSingularityError,
    SimulationError,
    SingularJacobianError,
)
from cartesian_smc.io.result import Result
from cartesian_smc.model import load_robot
from cartesian_smc.numerics.batching import Shared, sample
from cartesian_smc.numerics.kernels.generalised import factor_generalised
from cartesian_smc.sim.rollouts import Run, simulate_batch
from cartesian_smc.sim.steppers import CHUNK, ideal, law_of
from cartesian_smc.study import Scenario, build, run
from cartesian_smc.study.building import run_batch
from cartesian_smc.trajectory.orientation import ConstantOrientation
from cartesian_smc.trajectory.paths import Circle, CustomTrajectory, FigureEight, SetPoint
from cartesian_smc.trajectory.pose import PoseTrajectory

#: Largest difference accepted between the staged and the Python loop's runs, relative to
#: each field's largest magnitude (at least 1).  Measured 8.7e-15 (u of ur5's Case 2 at 95 %
#: error over these 0.5 s runs), 2.2e-15 on the paper's arm; with λ = 0.01 (damped
#: inverse) 3.3e-14 on ur5, 2.2e-15 on the paper's arm.
AGREEMENT = 1e-13
#: The same for the redundant arms, (N3) through Ĵ^# and N: measured 2.7e-13 (u of xarm7's
#: Case 2 at 95 % error), 5.9e-14 on panda (the TBG at 95 %).  The order of ẋ = J q̇'s sum
#: makes it: the Python loop summing ẋ in the kernel's order measured 1.3e-14 on xarm7.
REDUNDANT_AGREEMENT = 1e-12
#: The same near the singular configuration of :func:`near_singular` (σ_min/σ_max 1e-4 to
#: 4e-4, where Ĵ^# amplifies rounding 1e2 times more than on panda's runs): measured 4.8e-10
#: (u of the row that stops at 23 ms; 8.9e-16 with ẋ summed in the kernel's order) and
#: 1.5e-10 (u of the row at 3.7e-4).
NEAR_SINGULAR_AGREEMENT = 5e-9


@pytest.fixture
def python_loop(monkeypatch):
    """Case 2's law without compiled stages: every run takes the Python loop."""

    def use_python_loop():
        monkeypatch.setattr(_SlidingLaw, "stages", lambda self, plants: None)

    return use_python_loop


def _agree(a, b, within=AGREEMENT):
    for field in ("q", "v", "z", "x", "xdot", "u"):
        x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
        assert x.shape == y.shape, field
        scale = max(1.0, float(np.abs(x).max(initial=0.0)))
        assert np.abs(x - y).max(initial=0.0) <= within * scale, field


def _scenarios(robot, gains=None):
    return [
        Scenario(controller, robot=robot, duration=0.5, dynamic_error=e, kinematic_error=e,
                 gains=gains or {})
        for controller in ("case2", "tbg")
        for e in (0.0, 0.95)
    ]


@pytest.mark.parametrize("robot, gains, within", [
    ("paper", None, AGREEMENT), ("ur5", None, AGREEMENT), ("panda", None, REDUNDANT_AGREEMENT),
    ("xarm7", None, REDUNDANT_AGREEMENT), ("ur5", {"dls": 0.01}, AGREEMENT),
])
def test_the_staged_runs_are_the_python_loops_runs(robot, gains, within, python_loop):
    """Case 2 and the TBG, exact and 95 % wrong models: the paper's arm, ur5's 6-D pose, and
    (N3) on panda's and xarm7's (7 joints, 6-D pose) and ur5's damped inverse."""
    scenarios = _scenarios(robot, gains)
    plant, controller, _ = build(scenarios[0])
    assert law_of([controller]).stages([plant]) is not None  # the compiled stages are tested
    staged = [run(s) for s in scenarios]
    python_loop()
    assert law_of([controller]).stages([plant]) is None
    for a, s in zip(staged, scenarios, strict=True):
        assert a.status == "complete"
        _agree(a, run(s), within)


@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_a_staged_step_is_the_python_step_for_a_batch_with_its_own_errors(robot, python_loop):
    """One step of 8 rows whose estimates differ: the state after it and (x, ẋ, u) at its start."""
    base = Scenario("case2", robot=robot)
    errors = np.linspace(0, 0.9, 8)
    batch = [build(base.replace(dynamic_error=e, kinematic_error=e)) for e in errors]
    plants, controllers = [b[0] for b in batch], [b[1] for b in batch]
    n, m = plants[0].n, plants[0].m
    rng = np.random.default_rng(3)
    q = np.array([b.q0 for b in batch]) + 0.05 * rng.standard_normal((8, n))
    v = 0.3 * rng.standard_normal((8, n))
    Z = 0.01 * rng.standard_normal((8, 2 * m))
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


@pytest.fixture(scope="module")
def near_singular():
    """Panda holding a pose near a singular Ĵ (shoulder and wrist axes nearly aligned), and
    the direction q moves in to leave it: Ĵ's σ_min/σ_max is 1.7e-7 at q_s, about 1.1e-3 t
    at q_s + t d (measured: 9.5e-5 at t = 0.085, 1.06e-4 at 0.095, 3.7e-4 at 0.3)."""
    panda = load_robot("panda")
    q_s = np.array([0.0006, -0.906, 0.0004, -0.467, 0.0, 2.0735, 0.7947])
    placement = panda.placement(q_s)
    robot = panda.with_reference(placement.rotation)
    hold = PoseTrajectory(SetPoint(placement.translation), ConstantOrientation(placement.rotation))
    d = np.linalg.svd(robot.jacobian(q_s))[2][-1]
    K_d = default_gains("case2", robot, q_s)["K_d"]
    law = SlidingModeCartesian(robot, hold, K_d, 30.0, 1.0, 20.0, redundancy={"posture": q_s})
    return robot, law, hold, q_s, d


def test_rows_the_rank_bound_leaves_to_the_svd_are_decided_as_in_the_python_loop(
    near_singular, python_loop, monkeypatch
):
    """Starts where σ_min/σ_max is 9.5e-5 (the SVD refuses at t = 0), 1.06e-4 (the bound does
    not decide, the SVD accepts until the posture q_s pulls Ĵ below rcond_min at 23 ms) and
    3.7e-4 (the bound accepts): the staged loop stops and steps them as the Python loop, and
    each row of the batch as alone."""
    robot, law, hold, q_s, d = near_singular
    starts = [q_s + t * d for t in (0.085, 0.095, 0.3)]
    J = np.array([robot.jacobian(q) for q in starts])
    ones = np.ones(3)
    _, bound, undecided = factor_generalised(J, J, False, 0 * ones, robot.rcond_min * ones)
    assert undecided.tolist() == [0, 1]  # the bound leaves the first two to the SVD
    sigma = np.linalg.svd(J, compute_uv=False)
    assert (sigma[:, -1] / sigma[:, 0] >= robot.rcond_min).tolist() == [False, True, True]
    runs = [Run(robot, law, hold, q, np.zeros(7), {}) for q in starts]
    assert law_of([law]).stages([robot]) is not None
    decisions = []  # (q, refused) of the rows the stages' kernel left to the SVD

    def counted(*args):
        error = refusal(*args)
        decisions.append((args[1].tolist(), error is not None))
        return error

    refusal = sliding.rank_refusal
    monkeypatch.setattr(sliding, "rank_refusal", counted)
    staged = _outcomes(runs)
    assert (starts[0].tolist(), True) in decisions and (starts[1].tolist(), False) in decisions
    assert sum(not refused for _, refused in decisions) > 10  # stages the SVD accepted
    for outcome, t_stop in zip(staged, (0.0, 0.023), strict=False):
        assert isinstance(outcome, SimulationError) and outcome.t == pytest.approx(t_stop)
        assert isinstance(outcome.__cause__, SingularJacobianError) and "Ĵ" in str(outcome)
    assert staged[2].status == "complete"
    for r, outcome in zip(runs, staged, strict=True):  # the batch's rows are the runs alone
        (alone,) = _outcomes([r])
        assert type(alone) is type(outcome)
        if isinstance(alone, SimulationError):
            assert str(alone) == str(outcome) and alone.t == outcome.t
            alone, outcome = alone.result, outcome.result
        np.testing.assert_array_equal(alone.u, outcome.u)
        np.testing.assert_array_equal(alone.q, outcome.q)
    python_loop()
    for a, b in zip(staged, _outcomes(runs), strict=True):
        assert type(a) is type(b)
        if isinstance(a, SimulationError):
            assert str(a) == str(b) and a.t == b.t
            a, b = a.result, b.result
        _agree(a, b, NEAR_SINGULAR_AGREEMENT)


def _times():
    """Steps' times and their halves (s) across a TBG's t_b = 0.4 s, t = 0 included."""
    steps = np.arange(601) * 1e-3
    return np.concatenate((steps, steps + 0.5e-3))


@pytest.mark.parametrize("function", [
    Circle(), Circle((0.4, 0.1, 0.3), 0.1, 2.0, 0.3, (1.0, 1.0, 0.0)),
    FigureEight((0.5, 0.1), 0.1, 2.0), FigureEight((0.5, 0.1, 0.2), 0.1, 2.0, (0.0, 1.0, 1.0)),
    SetPoint([0.5, 0.1]), TimeBaseGenerator(0.4, 2.2, 2),
    TimeBaseGenerator(0.4, [2.2, 3.0], 2, after="switch"), ConstantGain(30.0, 2),
    CustomTrajectory(np.cos, np.sin, np.tan, 1), Shared([Circle(), Circle(radius=0.2)]),
], ids=repr)
def test_sampled_references_are_the_calls_bit_for_bit(function):
    """sample(f, times) of the stages' tables and the results' x_d is f(t) time by time."""
    times = _times()
    sampled = sample(function, times)
    called = [function(t) for t in times.tolist()]
    if isinstance(sampled, tuple):
        for i, part in enumerate(sampled):
            np.testing.assert_array_equal(part, np.array([c[i] for c in called]))
    else:
        np.testing.assert_array_equal(sampled, np.array(called))


def test_trajectories_and_schedules_of_ones_own_take_the_stages_as_the_python_loop(python_loop):
    """Rows with their own trajectory and α₂ schedule (one call per time in the tables, rows
    of their own) over more steps than a table holds: the Python loop's runs."""
    plant, controller, _ = built = build(Scenario("case2"))
    estimate = controller.estimate

    def own(radius):
        circle = Circle(radius=radius)
        return CustomTrajectory(*(lambda t, i=i: circle(t)[i] for i in range(3)), 2)

    def schedule(t):
        return np.array([30.0 + 5.0 * math.sin(t), 25.0])

    controllers = [SlidingModeCartesian(estimate, own(r), 60, a, 0.01, 20)
                   for r, a in ((0.1, schedule), (0.09, 30.0))]
    assert law_of(controllers).stages([plant] * 2) is not None
    runs = [Run(plant, c, c.trajectory, built.q0, np.zeros(plant.n), {}) for c in controllers]
    steps = 2 * CHUNK + 10
    staged = simulate_batch(runs, dt=1e-3, steps=steps)
    python_loop()
    for a, b in zip(staged, simulate_batch(runs, dt=1e-3, steps=steps), strict=True):
        _agree(a, b)


class _Shifted(Circle):
    """A subclass of a built-in trajectory that calls otherwise (its parent's sample is not its)."""

    def __call__(self, t):
        x, xdot, xddot = super().__call__(t)
        return x + 0.01, xdot, xddot


def test_a_subclass_calling_otherwise_is_sampled_by_its_calls():
    times = _times()
    sampled = sample(_Shifted(), times)
    called = [_Shifted()(t) for t in times.tolist()]
    for i, part in enumerate(sampled):
        np.testing.assert_array_equal(part, np.array([c[i] for c in called]))


def test_the_stages_ask_no_reference_past_the_runs_end():
    """A trajectory of one's own defined up to the run's end only: the tables stop there."""
    plant, controller, _ = built = build(Scenario("case2"))
    circle, steps, dt = Circle(), CHUNK + 10, 1e-3
    end = steps * dt

    def part(i):
        def value(t):
            if t > end * (1 + 1e-12):
                raise ValueError(f"t = {t} past the run's end {end}")
            return circle(t)[i]
        return value

    own = CustomTrajectory(*(part(i) for i in range(3)), 2)
    law = SlidingModeCartesian(controller.estimate, own, 60, 30.0, 0.01, 20)
    assert law_of([law]).stages([plant]) is not None
    run_ = Run(plant, law, own, built.q0, np.zeros(plant.n), {})
    (result,) = simulate_batch([run_], dt=dt, steps=steps)
    assert isinstance(result, Result) and result.status == "complete" and len(result.t) == steps + 1


def test_runs_of_other_chain_structures_share_no_batch():
    """ur5 and z1 (6 revolute joints, a 6-D pose each, chains of other joint types): run
    together they are batched apart, each by the compiled stages, as each alone."""
    scenarios = [Scenario("case2", robot=robot, duration=0.05) for robot in ("ur5", "z1")]
    for together, scenario in zip(run_batch(scenarios), scenarios, strict=True):
        (alone,) = run_batch([scenario])
        assert together.status == alone.status == "complete"
        np.testing.assert_array_equal(together.u, alone.u)
        np.testing.assert_array_equal(together.q, alone.q)
