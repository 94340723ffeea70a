"""The controllers: their defining properties, and closed-loop convergence.

Thresholds come from runs of the paper's scenario (gravity normal to the
plane, T = 3 s, +95% error, dt = 1 ms), measured when the tests were written:

* Case 1, Table 2 gains: final error 0.12 mm, within 1 mm from t = 0.21 s.
* Case 2, Table 2 gains: RMS error over the last second 6.9 mm (no sliding).
* Case 2 with γ_p = 5: within 1 mm from t = 0.86 s.
* TBG with γ_p = 20: 0.07 mm at t_b = 0.4 s, at most 0.09 mm after.
"""

import math

import numpy as np
import pytest

from cartesian_smc import paper_arm
from cartesian_smc.control import (
    AdaptiveCartesian,
    SlidingModeCartesian,
    SmoothSign,
    TimeBaseGenerator,
)
from cartesian_smc.sim.simulator import simulate
from cartesian_smc.study import Scenario, build, paper_experiments, run
from cartesian_smc.study.metrics import error_norm, settling_time, steady_window
from cartesian_smc.trajectory import PAPER_CIRCLE


def _measure(robot, q, v):
    x, J = robot._position_jacobian(np.asarray(q, float))
    return x, J @ np.asarray(v, float)


def test_case2_is_model_free():
    """Its torque depends on the measurements and Ĵ only, never on inertial parameters."""
    true = paper_arm()
    estimate = true.with_parameter_error(0.95, 0.95)
    controller = SlidingModeCartesian(estimate, PAPER_CIRCLE, (50, 20), 30, 0.01, 20)
    reshuffled = SlidingModeCartesian(
        estimate.with_parameters(7.0 * estimate.theta), PAPER_CIRCLE, (50, 20), 30, 0.01, 20
    )
    rng = np.random.default_rng(0)
    for _ in range(20):
        q, v = rng.uniform(-0.5, 1.5, 2), rng.normal(size=2)
        x, xdot = _measure(true, q, v)
        z = rng.normal(size=4)
        t = rng.uniform(0, 3)
        u, zdot = controller.torque(t, q, v, x, xdot, z)
        u2, zdot2 = reshuffled.torque(t, q, v, x, xdot, z)
        np.testing.assert_array_equal(u, u2)
        np.testing.assert_array_equal(zdot, zdot2)
    # Two plants that differ only in inertia: the same first torque, different motions.
    heavy = true.with_parameters(3.0 * true.theta)
    runs = [
        simulate(plant, controller, PAPER_CIRCLE, (-0.5, 0.9), dt=1e-3, duration=0.05)
        for plant in (true, heavy)
    ]
    np.testing.assert_array_equal(runs[0].u[0], runs[1].u[0])
    assert np.abs(runs[0].q[-1] - runs[1].q[-1]).max() > 1e-4
    robots = [v for v in vars(controller).values() if hasattr(v, "theta")]
    assert robots == [estimate]


def test_case2_S_e_is_zero_at_t0():
    true = paper_arm()
    for alpha in (30.0, TimeBaseGenerator(0.4, 2.2, 2)):
        controller = SlidingModeCartesian(
            true.with_parameter_error(0.95, 0.95), PAPER_CIRCLE, 60, alpha, 0.01, 20
        )
        q, v = np.array([-0.5, 0.9]), np.array([0.3, -0.1])
        x, xdot = _measure(true, q, v)
        z0 = controller.initial_state(q, v, x, xdot)
        S_e = controller.sliding_surface(0.0, x, xdot, z0)
        assert np.all(S_e == 0.0) and np.any(z0[2:] != 0.0)  # S_x(t₀) = z0[m:] ≠ 0


@pytest.mark.parametrize("Gamma, bound", [(1e-9, 1e-6), (0.01, 5e-3)])
def test_case1_with_exact_model_drives_S_r_to_zero(Gamma, bound):
    """With Θ̂(0) = Θ, S_r1 decays from 18 rad/s.  Measured |S_r1(1 s)|: 1.4e-8 rad/s when
    Γ is so small that Θ̂ stays at Θ (what is left is the RK4 error), 1.0e-3 rad/s with
    Table 2's Γ = 0.01, whose adaptation moves Θ̂ away from Θ during the transient."""
    true = paper_arm(gravity="normal")
    controller = AdaptiveCartesian(true, PAPER_CIRCLE, 60, 25, Gamma)
    r = simulate(true, controller, PAPER_CIRCLE, (-0.5, 0.9), dt=1e-3, duration=1.0)
    S_r = np.array(
        [
            v - controller.reference(t, q, v, x, xd)[0]
            for t, q, v, x, xd in zip(r.t, r.q, r.v, r.x, r.xdot, strict=True)
        ]
    )
    norms = np.linalg.norm(S_r, axis=1)
    assert norms[0] > 10.0
    assert norms[-1] < bound


def test_case1_paper_preset_converges():
    r = run(paper_experiments(gravity="normal")["case1"])
    assert error_norm(r)[-1] < 1e-3  # measured 0.12 mm
    assert settling_time(r) < 1.0  # measured 0.21 s


def test_case2_paper_gains_track_within_a_centimetre_but_do_not_converge():
    r = run(paper_experiments(gravity="normal")["case2"])
    rms = np.sqrt(np.mean(error_norm(r)[steady_window(r)] ** 2))
    assert 1e-3 < rms < 1e-2  # measured 6.9 mm: bounded, not zero (γ_p = 0.01 < ζ)


def test_case2_with_sliding_gamma_converges():
    r = run(paper_experiments(gravity="normal")["case2"].replace(gains={"gamma_p": 5.0}))
    assert settling_time(r) < 1.5  # measured 0.86 s


def test_tbg_meets_its_prescribed_time_with_conforming_gains():
    scenario = paper_experiments(gravity="normal")["tbg"].replace(gains={"gamma_p": 20.0})
    r = run(scenario)
    e = error_norm(r)
    k = int(np.searchsorted(r.t, 0.4))
    assert e[0] > 0.1 and e[k] < 1e-3 and e[k:].max() < 1e-3  # measured 0.07 mm, 0.09 mm
    assert e[int(np.searchsorted(r.t, 0.2))] > 1e-2  # it is the TBG, not plain speed


def test_time_base_generator_shape():
    tbg = TimeBaseGenerator(0.4, 2.2, 2)
    assert tbg.zeta(0.0) == (0.0, 0.0)
    zeta_end, zeta_dot_end = tbg.zeta(0.4)
    assert zeta_end == pytest.approx(1.0) and zeta_dot_end == pytest.approx(0.0)
    ts = np.linspace(0, 0.4, 401)
    zeta = np.array([tbg.zeta(t)[0] for t in ts])
    zeta_dot = np.array([tbg.zeta(t)[1] for t in ts])
    np.testing.assert_allclose(np.gradient(zeta, ts)[1:-1], zeta_dot[1:-1], atol=0.05)
    assert np.all(np.diff(zeta) >= 0)
    np.testing.assert_allclose(tbg(0.0), [2.2, 2.2])
    np.testing.assert_allclose(tbg(1.0), [2.2, 2.2])
    assert tbg(0.38)[0] > 50  # the gain peaks just before t_b
    switch = TimeBaseGenerator(0.4, 2.2, 2, after="switch")
    assert switch(0.0)[0] == 0.0 and switch(0.5)[0] == 2.2


def test_compiled_references_are_their_formulas_in_python_bit_for_bit():
    """The compiled row functions: eq. (32) with Python's powers (C's pow, not τ·τ, which
    differs in the last bit) and the circle with math's cos and sin, at the paper's RK4
    stage times and others."""
    tbg, circle = TimeBaseGenerator(0.4, 2.2, 2), PAPER_CIRCLE
    times = np.concatenate((np.arange(0.0, 0.4, 5e-4), np.random.default_rng(0).random(3000)))
    for t in times.tolist():
        tau = min(max(t / 0.4, 0.0), 1.0)
        zeta = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        zeta_dot = 30.0 * tau**2 * (1.0 - tau) ** 2 / 0.4
        assert tbg.zeta(t) == (zeta, zeta_dot)
        assert tbg(t)[0] == 2.2 + 1.01 * zeta_dot / (1.0 - zeta + 1e-3)  # (32)
        w = 2.0 * math.pi / 3.0
        c, s = math.cos(w * t), math.sin(w * t)
        x_d, xdot_d, xddot_d = circle(t)
        assert x_d.tolist() == [0.55 + 0.1 * c, 0.1 * s]
        assert xdot_d.tolist() == [-0.1 * w * s, 0.1 * w * c]
        assert xddot_d.tolist() == [-0.1 * w * w * c, -0.1 * w * w * s]


def test_smooth_sign_is_tanh():
    sign = SmoothSign(0.01)
    np.testing.assert_allclose(sign(np.array([0.005, -1.0])), [np.tanh(0.5), -np.tanh(100)])
    with pytest.raises(ValueError, match="width"):
        SmoothSign(0.0)


@pytest.mark.parametrize("K_d", [-1.0, 0.0, (50, -20), [[50, 1], [0, 20]], np.nan])
def test_bad_gains_refused_at_construction(K_d):
    est = paper_arm().with_parameter_error(0.95, 0.95)
    with pytest.raises(ValueError, match="K_d"):
        SlidingModeCartesian(est, PAPER_CIRCLE, K_d, 30, 0.01, 20)
    with pytest.raises(ValueError, match="K_d"):
        AdaptiveCartesian(paper_arm(), PAPER_CIRCLE, K_d, 25, 0.01)


def test_other_bad_gains_and_scenarios():
    est = paper_arm().with_parameter_error(0.95, 0.95)
    with pytest.raises(ValueError, match="gamma_p must be positive semi-definite"):
        SlidingModeCartesian(est, PAPER_CIRCLE, 50, 30, -0.01, 20)
    with pytest.raises(ValueError, match="kappa"):
        SlidingModeCartesian(est, PAPER_CIRCLE, 50, 30, 0.01, -20)
    with pytest.raises(ValueError, match="Gamma"):
        AdaptiveCartesian(paper_arm(), PAPER_CIRCLE, 60, 25, -0.01)
    with pytest.raises(ValueError, match="t_b"):
        TimeBaseGenerator(-0.4, 2.2, 2)
    with pytest.raises(ValueError, match="unknown gains"):
        Scenario("case1", gains={"gamma_p": 1.0})
    with pytest.raises(ValueError, match="controller must be"):
        Scenario("pid")


def test_case1_gets_exact_kinematics_case2_the_estimated_ones():
    _, case1, _ = build(paper_experiments(gravity="normal")["case1"])
    _, case2, _ = build(paper_experiments(gravity="normal")["case2"])
    true = paper_arm()
    np.testing.assert_array_equal(case1.model.jacobian([0.1, 0.5]), true.jacobian([0.1, 0.5]))
    np.testing.assert_allclose(case1.model.theta, 1.95 * true.theta)
    np.testing.assert_allclose(
        case2.estimate.jacobian([0.1, 0.5]), 1.95 * true.jacobian([0.1, 0.5])
    )
