"""The adaptive Jacobian's update laws follow from its Lyapunov function (Cheah, Liu, Slotine 2006).

Along an ideal closed loop (both regressors represent the true robot, continuous
control, no noise) V = ½ sᵀH s + ½ Δθ_dᵀL_d⁻¹Δθ_d + ½ Δθ_kᵀL_k⁻¹Δθ_k + ½ Δxᵀ(K_p + αK_v)Δx
must not increase (the derivation is in the module docstring of
:mod:`cartesian_smc.control.adaptive_jacobian`).
"""

import numpy as np
import pinocchio as pin

from cartesian_smc import paper_arm
from cartesian_smc.control import AdaptiveJacobian
from cartesian_smc.model.dynamics import reference_regressors
from cartesian_smc.sim.simulator import simulate
from cartesian_smc.trajectory.paths import Circle

GAINS = dict(alpha=10.0, K=20.0, K_p=200.0, K_v=20.0, L_d=0.5, L_k=2e-3)


def _true_parameters(true, estimate, scales, rng):
    """(θ_k, θ_d, worst residuals) with Y_k θ_k = J q̇ and Y_d θ_d = H q̈_r + C q̇_r + g (true),
    Y_k and Y_d those of the estimate, by least squares over random states."""
    rows_k, rhs_k, rows_d, rhs_d = [], [], [], []
    for _ in range(40):
        q, v, v_r, a_r = (rng.normal(0, 1, true.n) for _ in range(4))
        rows_k.append(scales.terms(q, v)[0])
        rhs_k.append(true.jacobian(q) @ v)
        rows_d.append(reference_regressors([estimate], q, v, v_r, a_r))
        rhs_d.append(reference_regressors([true], q, v, v_r, a_r) @ true.theta)
    fits = []
    for rows, rhs in ((rows_k, rhs_k), (rows_d, rhs_d)):
        A, b = np.concatenate(rows), np.concatenate(rhs)
        theta = np.linalg.lstsq(A, b, rcond=None)[0]
        fits.append((theta, np.max(np.abs(A @ theta - b)) / np.max(np.abs(b))))
    return fits


def _lyapunov(result, ctrl, true, theta_k, theta_d):
    """V at every sample of a recorded run."""
    p = ctrl.estimate.n_parameters
    values = []
    for k, t in enumerate(result.t):
        q, v, x, z = result.q[k], result.v[k], result.x[k], result.z[k]
        x_d, xdot_d, _ = ctrl.trajectory(t)
        J_terms = ctrl.scales.terms(q, v)[1]
        J_hat = np.tensordot(z[p:], J_terms, axes=1)
        s = v - np.linalg.solve(J_hat, xdot_d - ctrl.alpha * (x - x_d))
        d_dyn, d_kin, dx = theta_d - z[:p], theta_k - z[p:], x - x_d
        values.append(
            0.5 * s @ true.inertia(q) @ s
            + 0.5 * d_dyn @ (d_dyn / ctrl.L_d)
            + 0.5 * d_kin @ (d_kin / ctrl.L_k)
            + 0.5 * dx @ ((ctrl.K_p + ctrl.alpha * ctrl.K_v) * dx)
        )
    return np.array(values)


def test_the_lyapunov_function_does_not_increase_along_an_ideal_closed_loop():
    true = paper_arm(gravity="normal")  # both regressors exact (in the plane Y_d is 0.5 % off)
    estimate = true.with_parameter_error(0.5, 0.2)  # lengths 20 % long, inertias 50 % heavy
    ctrl = AdaptiveJacobian(estimate, Circle(), **GAINS)
    (theta_k, fit_k), (theta_d, fit_d) = _true_parameters(
        true, estimate, ctrl.scales, np.random.default_rng(0)
    )
    assert fit_k < 1e-12 and fit_d < 1e-12  # measured: 1.3e-16 and 5.0e-16 relative
    np.testing.assert_allclose(theta_k, 1 / 1.2, rtol=1e-12)  # θ_j = 1/(1 + e)
    r = simulate(true, ctrl, Circle(), true.configuration((-0.5, 0.9)), dt=1e-3, duration=1.5)
    assert r.status == "complete"
    V = _lyapunov(r, ctrl, true, theta_k, theta_d)
    # measured: V falls from 220.7 to 212.1 J, every step down (the largest step is
    # −4.5e-5 J); the former update on K_v(Δẋ̂ + αΔx) rises by up to +6.1e-6 J on this run
    assert V[-1] < V[0] - 5.0
    assert np.diff(V).max() <= 1e-12 * V[0]


def test_the_link_terms_read_each_parents_jacobian_from_the_chains_columns():
    """J_ω, J̇_ω of each parent, taken from the chain's columns that support it, are
    Pinocchio's LOCAL_WORLD_ALIGNED getJointJacobian(TimeVariation) bit for bit."""
    robot = paper_arm(gravity="normal").with_parameter_error(0.5, 0.2)
    scales = AdaptiveJacobian(robot, Circle(), **GAINS).scales
    model, data, lwa = robot.model, robot.model.createData(), pin.LOCAL_WORLD_ALIGNED
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, v = rng.normal(0, 2, robot.n), rng.normal(0, 3, robot.n)
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        for columns, parent in zip(scales.columns, scales.parents, strict=True):
            for chain, reference in (
                (data.J, pin.getJointJacobian(model, data, parent, lwa)),
                (data.dJ, pin.getJointJacobianTimeVariation(model, data, parent, lwa)),
            ):
                taken = np.where(columns, chain[3:], 0.0)
                assert np.array_equal(taken, reference[3:])
                assert np.array_equal(np.signbit(taken), np.signbit(reference[3:]))
