"""Case 2's compiled law against eqs. (12), (13), (17) in NumPy on Pinocchio's Ĵ, every robot;
its one-call torque against the general path."""

import sys
import threading

import numpy as np
import pytest

from cartesian_smc.control import SlidingModeCartesian, SmoothSign, TimeBaseGenerator
from cartesian_smc.errors import SingularJacobianError
from cartesian_smc.model.robots import KNOWN_ROBOTS, home_configuration, load_robot
from cartesian_smc.numerics.batching import compiled_row, single
from cartesian_smc.trajectory.paths import Circle, FigureEight, SetPoint

ROWS = 4
# Measured: the largest relative difference over the table's robots is about 1e-13 (the
# wrists of the 6-D arms, cond(Ĵ) ~ 1e2-1e3); the LU solves differ from LAPACK's in the last bits.
TOLERANCE = 1e-10


class _Still:
    """x_d fixed at a point, ẋ_d = 0 (a trajectory the test can evaluate anywhere)."""

    def __init__(self, x_d):
        self.x_d = np.asarray(x_d, dtype=float)

    def __call__(self, t):
        zero = np.zeros_like(self.x_d)
        return self.x_d, zero, zero


def _rows(name, sign=None, tbg=False):
    base = load_robot(name)
    home = home_configuration(name, base)
    base = base.with_reference(base.placement(home).rotation)
    trajectory = _Still(base.position(home))
    m = base.m
    controllers = []
    for s in range(ROWS):
        estimate = base.with_parameter_error(0.5, 0.3, random=True, seed=s)
        alpha = TimeBaseGenerator(0.4, 2.0 + s, m) if tbg else np.linspace(20.0, 30.0, m) + s
        controllers.append(
            SlidingModeCartesian(estimate, trajectory, 40.0 + s, alpha, 0.01 * (s + 1), 20.0 + s,
                                 sign=sign)
        )
    rng = np.random.default_rng(7)
    Q = np.array([base.integrate(home, rng.normal(scale=0.2, size=base.n)) for _ in range(ROWS)])
    V = rng.normal(size=(ROWS, base.n))
    X = np.array([base.position(q) for q in Q])
    Xdot = np.array([base.jacobian(q) @ v for q, v in zip(Q, V, strict=True)])
    Z = np.concatenate((rng.normal(scale=0.1, size=(ROWS, m)), rng.normal(size=(ROWS, m))), axis=1)
    return controllers, Q, V, X, Xdot, Z


def _reference(controller, t, q, v, x, xdot, z):
    """(u, ż) from eqs. (13), (12), (14), (17) in NumPy, Ĵ from the estimate's task (Pinocchio)."""
    m = len(x)
    x_d, xdot_d, _ = controller.trajectory(t)
    alpha = controller.alpha(t)
    S_x = xdot - xdot_d + alpha * (x - x_d)  # (13)
    S_e = S_x - z[m:] * np.exp(-controller.kappa * t)  # (13)
    X_r = xdot_d - alpha * (x - x_d) + z[m:] * np.exp(-controller.kappa * t) - (
        controller.gamma_p * z[:m]
    )  # (13): Ẋ_r2 = ẋ_d − α₂Δx + S_d − γ_p σ
    J_hat = controller.estimate.task.jacobian(q)
    S_r = v - np.linalg.solve(J_hat, X_r)  # (12), (14)
    return -controller.K_d * S_r, np.concatenate((controller.sign(S_e), np.zeros(m)))  # (17)


SQUARE = sorted(n for n in KNOWN_ROBOTS if not load_robot(n).redundant)


@pytest.mark.parametrize("name", SQUARE)
@pytest.mark.parametrize("variant", ["sgn", "tanh", "tbg"])
def test_kernel_is_the_equations_on_every_square_robot(name, variant):
    sign = SmoothSign(0.05) if variant == "tanh" else None
    controllers, Q, V, X, Xdot, Z = _rows(name, sign, tbg=variant == "tbg")
    t = 0.3
    law = type(controllers[0]).batch(controllers)
    U, Zdot, failures = law(t, Q, V, X, Xdot, Z)
    assert failures == {}
    for b, controller in enumerate(controllers):
        u, zdot = _reference(controller, t, Q[b], V[b], X[b], Xdot[b], Z[b])
        scale = np.abs(u).max()
        np.testing.assert_allclose(U[b], u, rtol=0, atol=TOLERANCE * scale)
        if variant == "sgn":
            np.testing.assert_array_equal(Zdot[b], zdot)
        else:
            np.testing.assert_allclose(Zdot[b], zdot, rtol=0, atol=1e-12)
        one = controller.torque(t, Q[b], V[b], X[b], Xdot[b], Z[b])  # a batch of one
        np.testing.assert_array_equal(one[0], U[b])
        np.testing.assert_array_equal(one[1], Zdot[b])


def test_at_t0_the_surface_is_zero_exactly_and_sgn_is_zero():
    controllers, Q, V, X, Xdot, _ = _rows("paper")
    c = controllers[0]
    z0 = c.initial_state(Q[0], V[0], X[0], Xdot[0])
    u, zdot = c.torque(0.0, Q[0], V[0], X[0], Xdot[0], z0)
    np.testing.assert_array_equal(zdot, 0.0)
    np.testing.assert_array_equal(c.sliding_surface(0.0, X[0], Xdot[0], z0), 0.0)


def test_a_singular_row_is_refused_alone_with_its_q_and_rcond():
    controllers, Q, V, X, Xdot, Z = _rows("paper")
    Q = Q.copy()
    Q[2] = [0.4, 0.0]  # stretched: Ĵ singular
    law = type(controllers[0]).batch(controllers)
    U, Zdot, failures = law(0.3, Q, V, X, Xdot, Z)
    assert list(failures) == [2]
    exc = failures[2]
    assert isinstance(exc, SingularJacobianError) and "Ĵ(q)" in str(exc)
    np.testing.assert_array_equal(exc.q, Q[2])
    assert exc.rcond < controllers[2].estimate.rcond_min
    assert np.isnan(U[2]).all() and np.isfinite(np.delete(U, 2, axis=0)).all()
    with pytest.raises(SingularJacobianError):
        controllers[2].torque(0.3, Q[2], V[2], X[2], Xdot[2], Z[2])


class _Own:
    """A reference of one's own giving a built-in's values: the general path (Python calls)."""

    def __init__(self, function):
        self.function = function

    def __call__(self, t):
        return self.function(t)


def _pair(name, trajectory, alpha, sign=None):
    """The same Case 2 controller with built-in references and with references of one's own."""
    estimate = load_robot(name).with_parameter_error(0.3, 0.2, random=True, seed=3)
    gains = dict(K_d=40.0, gamma_p=0.02, kappa=20.0, sign=sign)
    built_in = SlidingModeCartesian(estimate, trajectory, alpha=alpha, **gains)
    own = SlidingModeCartesian(estimate, _Own(trajectory), alpha=_Own(built_in.alpha), **gains)
    return built_in, own


def _states(name, count=12, seed=5):
    """(t, q, v, x, ẋ, z) of robot ``name`` about its home, t = 0 among them."""
    robot, rng = load_robot(name), np.random.default_rng(seed)
    home = home_configuration(name, robot)
    for k in range(count):
        t = 0.0 if k == 0 else float(rng.uniform(0.0, 3.0))
        q = home + rng.normal(scale=0.1, size=robot.n)
        v = rng.normal(size=robot.n)
        x, xdot = robot.position(q), robot.jacobian(q) @ v
        z = np.concatenate((rng.normal(scale=0.1, size=robot.m), rng.normal(size=robot.m)))
        yield t, q, v, x, xdot, z


PATHS = {"circle": Circle(), "figure-eight": FigureEight((0.5, 0.1), 0.1, 2.0),
         "set point": SetPoint([0.5, 0.1])}
SCHEDULES = {"constant": 30.0, "tbg": TimeBaseGenerator(0.4, 2.2, 2),
             "tbg switch": TimeBaseGenerator(0.4, [2.2, 3.0], 2, after="switch")}


@pytest.mark.parametrize("sign", [None, SmoothSign(0.05)], ids=["sgn", "tanh"])
@pytest.mark.parametrize("schedule", SCHEDULES)
@pytest.mark.parametrize("path", PATHS)
def test_one_call_torque_is_the_general_paths_bit_for_bit(path, schedule, sign):
    """Built-in references: one compiled call; the same references of one's own: the
    Python calls and the batched law; the same row functions give the same bits."""
    built_in, own = _pair("paper", PATHS[path], SCHEDULES[schedule], sign)
    assert built_in._one_call is not None and own._one_call is None
    for state in _states("paper"):
        for got, expected in zip(built_in.torque(*state), own.torque(*state), strict=True):
            np.testing.assert_array_equal(got, expected)


def test_one_call_torque_on_a_3d_task():
    built_in, own = _pair("finger_edu", Circle((0.0, 0.1, 0.2), 0.05, 2.0, 0.3, (1.0, 0.0, 1.0)),
                          TimeBaseGenerator(0.4, 2.2, 3))
    assert built_in._one_call is not None
    for state in _states("finger_edu"):
        for got, expected in zip(built_in.torque(*state), own.torque(*state), strict=True):
            np.testing.assert_array_equal(got, expected)


def test_one_call_torque_raises_the_laws_error_for_a_singular_jacobian():
    built_in, _ = _pair("paper", Circle(), 30.0)
    q = np.array([0.4, 0.0])  # stretched: Ĵ singular
    state = (0.3, q, np.ones(2), np.array([0.6, 0.1]), np.zeros(2), np.zeros(4))
    with pytest.raises(SingularJacobianError) as compiled:
        built_in.torque(*state)
    with pytest.raises(SingularJacobianError) as general:
        single(built_in._law, *state)
    assert str(compiled.value) == str(general.value)
    np.testing.assert_array_equal(compiled.value.q, q)


class _Shifted(Circle):
    """A subclass calling otherwise: its own calls, not the circle's row."""

    def __call__(self, t):
        x_d, xdot_d, xddot_d = super().__call__(t)
        return x_d + 0.01, xdot_d, xddot_d


def test_one_call_torque_applies_only_where_its_row_is_the_call():
    estimate = load_robot("paper")
    gains = dict(K_d=40.0, alpha=30.0, gamma_p=0.02, kappa=20.0)
    assert SlidingModeCartesian(estimate, Circle(), **gains)._one_call is not None
    for trajectory, extra in ((_Shifted(), {}), (Circle(), {"sign": np.tanh}),
                              (Circle((0.5, 0.1, 0.0)), {})):  # own sign; a 3-D path on m = 2
        c = SlidingModeCartesian(estimate, trajectory, **gains, **extra)
        assert c._one_call is None
    redundant = load_robot("panda")
    assert compiled_row(_Shifted()) is None and compiled_row(Circle()) is not None
    assert SlidingModeCartesian(redundant, SetPoint(np.zeros(6)), 40.0, 30.0, 0.02,
                                20.0)._one_call is None


def test_one_call_torque_from_two_threads_gives_each_its_own_result():
    """Each call's scratch is its own array (``out``): two threads calling one controller
    at different states get what a call alone gives, and kept results are not overwritten
    (the interpreter switching threads every microsecond)."""
    built_in, _ = _pair("paper", Circle(), TimeBaseGenerator(0.4, 2.2, 2))
    states = list(_states("paper", count=2))
    expected = [[a.copy() for a in built_in.torque(*state)] for state in states]
    kept = built_in.torque(*states[0])
    failures = []

    def calls(state, want):
        for _ in range(3000):
            got = built_in.torque(*state)
            if not all(np.array_equal(g, w) for g, w in zip(got, want, strict=True)):
                failures.append(got)

    threads = [threading.Thread(target=calls, args=pair)
               for pair in zip(states, expected, strict=True)]
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert not failures
    for got, want in zip(kept, expected[0], strict=True):
        np.testing.assert_array_equal(got, want)


def test_one_call_torque_refuses_an_out_of_another_length():
    """The kernel's scratch views are unchecked: ``out`` must be exactly ``out_size`` long."""
    built_in, _ = _pair("paper", Circle(), 30.0)
    kernel, constants, size = built_in._one_call[:3]
    state = next(_states("paper"))
    for length in (size - 1, size + 1):
        with pytest.raises(ValueError, match="out_size"):
            kernel(constants, *state, np.empty(length))
