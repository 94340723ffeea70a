"""Gain rules: the paper's Table 2, and the one rule each for other robots and for the baselines.

:data:`PAPER_GAINS` are the gains of the paper's arm (Table 2);
:func:`default_gains` sets the paper's controllers' gains on any other robot,
:func:`baseline_gains` those of every baseline, each by one documented rule
from the *estimated* robot at q(0).  Nothing here reads the true robot.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "PAPER_GAINS",
    "BASELINE_BANDWIDTH",
    "baseline_gains",
    "VELOCITY_BANDWIDTH",
    "CASE1_BANDWIDTH",
    "default_gains",
]

#: Table 2 of the paper.
PAPER_GAINS = {
    "case1": {"K_d": (60.0, 60.0), "alpha": (25.0, 25.0), "Gamma": 0.01},
    "case2": {"K_d": (50.0, 20.0), "alpha": (30.0, 30.0), "gamma_p": (0.01, 0.01), "kappa": 20.0},
    "tbg": {
        "K_d": (60.0, 60.0),
        "alpha": (2.2, 2.2),
        "gamma_p": (0.01, 0.01),
        "kappa": 20.0,
        "t_b": 0.4,
    },
}


#: The closed-loop bandwidth (rad/s) of every baseline: Case 2's α of Table 2.
BASELINE_BANDWIDTH = 30.0


def baseline_gains(controller: str, estimate, q, case2_K_d=None) -> dict:
    """The gains of a baseline, by one rule: Case 2's bandwidth, critically damped.

    Every baseline gets the closed-loop bandwidth ω = :data:`BASELINE_BANDWIDTH`
    (30 rad/s, Table 2's α for Case 2) with critical damping, a gain that turns an
    error into a force or torque being scaled by the *estimated* inertia it acts
    on at q(0): Λ̂ = (Ĵ Ĥ⁻¹ Ĵᵀ)⁻¹ for task forces, Ĥ for joint torques.  Gains that
    only damp the sliding variable take ``case2_K_d`` (N·m·s/rad, shape (n,)):
    Table 2's Case 2 K_d on the paper's arm; by default ω diag Ĥ, per joint
    like the other joint gains here (a diagonal: these laws take no full matrix).
    None was tuned per run.

    ========== ==================================================================
    osc        K_p = ω², K_v = 2ω (task accelerations)
    jt_pd      K_p = ω² diag Λ̂, K_v = 2ω diag Λ̂
    smc_bl     λ = ω, K_D = ``case2_K_d``, β = 1 (model term wrong by up to 100%),
               η = 0.1 N·m, Φ = 0.05 rad/s
    adaptive_  α = ω, K = ``case2_K_d``, K_p = ω² diag Λ̂, K_v = 2ω diag Λ̂,
    jacobian   L_d = 0.01 (Table 2's Γ), L_k = 1e-3 1/(N·m·s) (0.01 diverges within 0.01 s)
    joint_pd   K_p = ω² diag Ĥ, K_d = 2ω diag Ĥ, k_ik = 100 1/s
    ========== ==================================================================
    """
    w = BASELINE_BANDWIDTH
    m = estimate.m
    if controller == "osc":
        return {"K_p": (w * w,) * m, "K_v": (2 * w,) * m}
    H = estimate.inertia(q)
    if case2_K_d is None:
        case2_K_d = w * np.diag(H)
    if controller == "joint_pd":
        h = np.diag(H)
        return {"K_p": tuple(w * w * h), "K_d": tuple(2 * w * h), "k_ik": 100.0}
    if controller == "smc_bl":
        return {"lam": (w,) * m, "K_D": tuple(case2_K_d), "beta": 1.0, "eta": 0.1, "phi": 0.05}
    J = estimate.jacobian(q)
    lam = np.diag(np.linalg.inv(J @ np.linalg.solve(H, J.T)))
    task = {"K_p": tuple(w * w * lam), "K_v": tuple(2 * w * lam)}
    if controller == "jt_pd":
        return task
    return {"alpha": (w,) * m, "K": tuple(case2_K_d), **task, "L_d": 0.01, "L_k": 1e-3}


#: λ (1/s) of Case 2's and the TBG's joint velocity loop in :func:`default_gains`.
VELOCITY_BANDWIDTH = 100.0

#: λ₁ (1/s) of Case 1's per-joint damping in :func:`default_gains`.
CASE1_BANDWIDTH = 30.0


def default_gains(controller: str, robot, q) -> dict:
    """Gains for a robot other than the paper's arm, by one documented rule.

    ``robot`` is the controller's *estimated* robot: a gain rule must not read the
    true one.

    **Case 2 and the TBG**: K_d = λ Ĥ(q), the full estimated inertia matrix
    (N·m·s/rad) times λ = :data:`VELOCITY_BANDWIDTH` = 100 s⁻¹.  Why: the law
    u = −K_d (q̇ − q̇_r) knows no dynamics, so K_d alone closes the joint velocity
    loop H q̈ ≈ −K_d (q̇ − q̇_r), whose modes are the eigenvalues of H⁻¹K_d.
    With K_d = λ Ĥ they all sit at λ (exactly so for an exact model at q(0)).
    A *diagonal* K_d cannot do this on arms with aligned joint axes: the
    off-diagonal inertia couples them, and the modes of H⁻¹K_d then spread by
    κ(D^{-1/2} H D^{-1/2}) for K_d = D, at best (over every diagonal D,
    measured at the home) 7.4 on the Panda, 25 on the z1 (joints 3–4) and 46 on
    the xArm7 (joints 1 and 3 collinear at its home: q̇₁ = −q̇₃ moves almost no
    inertia).  The slowest mode must sit well above the task loop's α₂ (30 s⁻¹)
    for the cascade to track, and the fastest below RK4's stability limit
    (λ dt < 2.78) with the 95 % error's heavier estimate (uniform error: Ĥ ≈
    1.95³ H), which no diagonal K_d achieves on the xArm7 at dt = 1 ms:
    K_d = 30 s⁻¹ × Ĥ_ii leaves slow modes of 12–15 s⁻¹ on these arms (Case 2 at
    0 %: 1.3 mm on the Panda's pose circle), and six times that makes the
    xArm7's fast mode unstable.  λ = 100 s⁻¹ is about 3 α₂, and λ dt = 0.1 at
    dt = 1 ms (0.74 with the 95 % estimate).  λ Ĥ(q(0)) is constant, symmetric
    and positive definite; the paper's K_d2 is a positive diagonal, and whether
    Theorem 2's proof carries over to a full matrix is not shown here: the
    README's robot tables measure it.

    **Case 1**: K_d = λ₁ Ĥ_ii per joint (diagonal), λ₁ = :data:`CASE1_BANDWIDTH`
    = 30 s⁻¹: its Y_r Θ̂ term carries the dynamics and K_d only damps what is
    left (the paper's arm has H_ii of 0.3–2.7 kg·m² at q(0) and Table 2's K_d of
    60 N·m·s/rad, the same order).

    The task gains are Table 2's (α = 25 (Case 1), 30 (Case 2), 2.2 + TBG; κ = 20;
    t_b = 0.4 s; Γ = 0.01), except γ_p = 1 m/s² (rad/s² on orientation rows),
    the value with the smallest tracking error in the paper arm's γ_p study
    (the report): Table 2's 0.01 m/s² forms no sliding mode.

    Returns
    -------
    dict
        Gain name → value; Case 2's and the TBG's K_d as a tuple of n rows.
    """
    H = robot.inertia(q)
    m = robot.m
    if controller == "case1":
        K_d = CASE1_BANDWIDTH * np.diag(H)
        return {"K_d": tuple(K_d.tolist()), "alpha": (25.0,) * m, "Gamma": 0.01}
    K_d = VELOCITY_BANDWIDTH * 0.5 * (H + H.T)  # symmetric to the last bit
    gains = {"K_d": tuple(map(tuple, K_d.tolist())), "gamma_p": (1.0,) * m, "kappa": 20.0}
    if controller == "case2":
        return {**gains, "alpha": (30.0,) * m}
    return {**gains, "alpha": (2.2,) * m, "t_b": 0.4}
