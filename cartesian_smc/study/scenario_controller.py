"""The controller of a scenario: its gains resolved, then the law built on the estimated robot.

:func:`scenario_gains` puts a scenario's gains over the defaults of its
controller (:mod:`cartesian_smc.control.gain_rules`, the paper's gains on the
paper's arm), :func:`check_deadline` refuses a TBG deadline the run cannot
show, and :func:`make_controller` builds the law (one of the paper's, a
baseline, or a controller of one's own) on the estimated robot only.
"""

from __future__ import annotations

from ..control import (
    AdaptiveCartesian,
    AdaptiveJacobian,
    BoundaryLayerSMC,
    JointPD,
    OperationalSpace,
    SlidingModeCartesian,
    SmoothSign,
    TimeBaseGenerator,
    TransposePD,
)
from ..control.gain_rules import PAPER_GAINS, baseline_gains, default_gains
from ..control.gains import positive_scalar
from ..control.protocol import (
    ControllerProtocolError,
    check_controller,
    controller_class,
    is_custom,
)
from .scenario import BASELINES

__all__ = [
    "NULL_SPACE_DEFAULTS",
    "MIN_TBG_STEPS",
    "scenario_gains",
    "redundancy_settings",
    "check_deadline",
    "make_controller",
]

#: The null-space gains of a redundant arm's default :class:`Redundancy` (recorded in its
#: result): K_n = 25 s⁻², D_n = 10 s⁻¹ (critical damping).
NULL_SPACE_DEFAULTS = {"posture_stiffness": 25.0, "posture_damping": 10.0}

_REDUNDANCY_KEYS = {"posture_stiffness": "stiffness", "posture_damping": "damping",
                    "limit_gain": "limit_gain", "dls": "dls"}


def scenario_gains(scenario, estimate, q0) -> dict:
    """The gains of a scenario: its own over its controller's defaults on ``estimate`` from ``q0``.

    A controller of one's own has no defaults (its ``__init__`` has them); a
    baseline takes those of :func:`~cartesian_smc.control.gain_rules.baseline_gains`,
    one of the paper's laws on the paper's arm
    :data:`~cartesian_smc.control.gain_rules.PAPER_GAINS`, elsewhere
    :func:`~cartesian_smc.control.gain_rules.default_gains`.  A redundant
    estimate's laws (not one of one's own) get :data:`NULL_SPACE_DEFAULTS` for the
    null-space gains not given, so that the result records them.
    """
    s = scenario
    paper = s.robot == "paper"
    if is_custom(s.controller):
        defaults = {}  # a controller of one's own: its own __init__'s defaults
    elif s.controller in BASELINES:
        case2_K_d = PAPER_GAINS["case2"]["K_d"] if paper else None
        defaults = baseline_gains(s.controller, estimate, q0, case2_K_d)
    elif paper:
        defaults = PAPER_GAINS[s.controller]
    else:
        defaults = default_gains(s.controller, estimate, q0)  # what the controller may know
    g = {**defaults, **s.gains}
    if not is_custom(s.controller) and estimate.redundant:
        for key, value in NULL_SPACE_DEFAULTS.items():
            g.setdefault(key, value)
    return g


def redundancy_settings(g: dict):
    """The ``redundancy`` argument of a controller from its gains ``g`` (None: the law's own)."""
    settings = {new: float(g[old]) for old, new in _REDUNDANCY_KEYS.items() if old in g}
    return settings or None


def make_controller(scenario, estimate, trajectory, g: dict, redundancy):
    """The controller of ``scenario`` on the estimated robot, following ``trajectory``.

    Parameters
    ----------
    scenario : Scenario
        Names the controller, and the sign of the sliding laws.
    estimate : Robot
        The estimated robot: all the controller may know.
    trajectory : Trajectory
        The desired trajectory.
    g : dict
        The gains (:func:`scenario_gains`).
    redundancy : dict or None
        The null-space settings (:func:`redundancy_settings`).
    """
    s = scenario
    if is_custom(s.controller):
        return _custom(s.controller, estimate, trajectory, g)
    if s.controller in BASELINES:
        return _baseline(s.controller, estimate, trajectory, g, redundancy)
    if s.controller == "case1":
        return AdaptiveCartesian(
            estimate, trajectory, g["K_d"], g["alpha"], g["Gamma"], redundancy=redundancy
        )
    if s.controller == "tbg":
        tbg = {k: g[k] for k in ("epsilon", "delta", "after") if k in g}
        alpha = TimeBaseGenerator(g["t_b"], g["alpha"], estimate.m, **tbg)
    else:
        alpha = g["alpha"]
    sign = SmoothSign(s.sign_width) if s.sign == "smooth" else None
    return SlidingModeCartesian(
        estimate, trajectory, g["K_d"], alpha, g["gamma_p"], g["kappa"], sign=sign,
        redundancy=redundancy,
    )


def _custom(spec: str, estimate, trajectory, g):
    """A controller of one's own: ``Class(estimate, trajectory, **gains)``, checked."""
    cls = controller_class(spec)
    try:
        controller = cls(estimate, trajectory, **g)
    except TypeError as exc:
        raise ControllerProtocolError(
            f"controller {spec!r} cannot be built as {cls.__name__}(estimate, trajectory, "
            f"**gains) with gains {sorted(g)}: {exc}"
        ) from None
    check_controller(controller)
    return controller


def _baseline(name: str, estimate, trajectory, g, redundancy=None):
    """The baseline controller ``name`` on the estimated robot, with gains ``g``."""
    r = {"redundancy": redundancy}
    if name == "osc":
        return OperationalSpace(estimate, trajectory, g["K_p"], g["K_v"], **r)
    if name == "jt_pd":
        return TransposePD(estimate, trajectory, g["K_p"], g["K_v"], **r)
    if name == "smc_bl":
        return BoundaryLayerSMC(
            estimate, trajectory, g["lam"], g["K_D"], g["beta"], g["eta"], g["phi"], **r
        )
    if name == "adaptive_jacobian":
        return AdaptiveJacobian(
            estimate, trajectory, g["alpha"], g["K"], g["K_p"], g["K_v"], g["L_d"], g["L_k"], **r
        )
    return JointPD(estimate, trajectory, g["K_p"], g["K_d"], g["k_ik"], **r)


#: Fewest steps of the time base: ζ(t) must be resolved by the fixed RK4 step.
MIN_TBG_STEPS = 10


def check_deadline(t_b, dt: float, duration: float) -> None:
    """Refuse a TBG deadline t_b (s) the run cannot show: beyond its end, or under 10 steps.

    Raises
    ------
    ValueError
        ``t_b ≥ duration`` (the claim at t_b could not be checked), or
        ``t_b < MIN_TBG_STEPS · dt`` (the time base would not be resolved).
    """
    t_b = positive_scalar("t_b", t_b)
    if t_b >= duration:
        raise ValueError(
            f"t_b = {t_b:g} s is not before the end of the run ({duration:g} s): the deadline "
            "could not be observed; lengthen the run or shorten t_b"
        )
    if t_b < MIN_TBG_STEPS * dt:
        raise ValueError(
            f"t_b = {t_b:g} s is shorter than {MIN_TBG_STEPS} steps of dt = {dt:g} s: the time "
            "base generator would not be resolved by the fixed step; take a smaller dt"
        )
