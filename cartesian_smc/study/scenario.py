"""Scenarios: everything that determines one run, checked when it is made.

A :class:`Scenario` (robot, task, trajectory, parameter error, controller
and gains, initial state, conditions, dt, duration) fully determines one
:class:`~cartesian_smc.io.result.Result`: same scenario, same numbers.  It
round-trips through a TOML file (:mod:`cartesian_smc.study.scenario_file`), and
the scenario recorded in a result (gains and q0 resolved) repeats the run.
This module also names the controllers a scenario can run
(:data:`ALL_CONTROLLERS`) and the trajectory and orientation specifications it
accepts (:data:`TRAJECTORIES`, :data:`ORIENTATIONS`), which
:func:`~cartesian_smc.study.scenario_trajectory.make_trajectory` builds.
"""

from __future__ import annotations

from copy import deepcopy
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from ..control.protocol import controller_class, gain_names, is_custom
from ..errors import format_value
from ..model.parameters import check_parameter_error
from ..sim.conditions import Conditions
from .schema import ORIENTATIONS, TRAJECTORIES, check_scenario, plain

__all__ = [
    "Scenario",
    "CONTROLLERS",
    "BASELINES",
    "ALL_CONTROLLERS",
    "TRAJECTORIES",
    "ORIENTATIONS",
    "known_gains",
    "TASK_FIELDS",
    "task_of",
    "located",
]

#: The paper's controllers, in its order.
CONTROLLERS = ("case1", "case2", "tbg")
#: The baselines (:mod:`cartesian_smc.control`), gains from
#: :func:`~cartesian_smc.control.gain_rules.baseline_gains`.
BASELINES = ("osc", "jt_pd", "smc_bl", "adaptive_jacobian", "joint_pd")
#: Every controller a scenario can run.
ALL_CONTROLLERS = CONTROLLERS + BASELINES

_GAIN_NAMES = {
    "case1": {"K_d", "alpha", "Gamma"},
    "case2": {"K_d", "alpha", "gamma_p", "kappa"},
    "tbg": {"K_d", "alpha", "gamma_p", "kappa", "t_b", "epsilon", "delta", "after"},
    "osc": {"K_p", "K_v"},
    "jt_pd": {"K_p", "K_v"},
    "smc_bl": {"lam", "K_D", "beta", "eta", "phi"},
    "adaptive_jacobian": {"alpha", "K", "K_p", "K_v", "L_d", "L_k"},
    "joint_pd": {"K_p", "K_d", "k_ik"},
}
#: The null-space and inverse settings every controller takes
#: (:class:`~cartesian_smc.control.nullspace.Redundancy`): posture stiffness K_n (1/s²),
#: damping D_n (1/s), limit-avoidance weight k_lim (rad²), damped least squares λ.
NULL_SPACE_GAINS = {"posture_stiffness", "posture_damping", "limit_gain", "dls"}
for _names in _GAIN_NAMES.values():
    _names |= NULL_SPACE_GAINS


def known_gains(controller: str):
    """The gain names ``controller`` takes: a set, or None when it takes any (``**gains``).

    A built-in controller's, or those of the ``__init__`` of a controller of one's
    own named ``"module:Class"`` (imported by
    :func:`~cartesian_smc.control.protocol.controller_class`).

    Raises
    ------
    ValueError
        Neither a built-in controller nor an importable ``module:Class``.
    """
    if is_custom(controller):
        return gain_names(controller_class(controller))
    if controller not in ALL_CONTROLLERS:
        raise ValueError(
            f"controller must be one of {ALL_CONTROLLERS} or package.module:Class "
            f"(a controller of your own), got {controller!r}"
        )
    return _GAIN_NAMES[controller]


_CONDITION_FIELDS = frozenset(Conditions.__dataclass_fields__)


@dataclass(frozen=True)
class Scenario:
    """Everything that determines one closed-loop run.

    Attributes
    ----------
    controller : str
        Which controller: one of :data:`ALL_CONTROLLERS`, or a controller of
        one's own named ``"package.module:Class"``
        (:mod:`cartesian_smc.control.protocol`), built as
        ``Class(estimate, trajectory, **gains)``.
    robot : str
        ``"paper"`` (default), an example-robot-data name or a URDF path
        (:mod:`cartesian_smc.model.robots`).
    frame, offset, task : optional
        Task frame, the task point's offset in it (m) and ``"position"``,
        ``"pose"`` or ``"planar_pose"`` (a planar 3-joint arm: position in its
        plane and angle about the normal); empty: the robot's defaults.
    lock : tuple of str
        Joints held fixed (:mod:`cartesian_smc.model.locking`), ``"NAME"`` (at
        its neutral position) or ``"NAME=VALUE"`` (rad, m); empty: the robot's
        default locks (panda's fingers, z1's gripper).  The result records them
        resolved, with their positions.
    trajectory : dict
        Kind and settings (:data:`TRAJECTORIES`, e.g. ``{"kind": "circle",
        "radius": 0.05}``, or ``{"kind": "waypoints", "times": [0, 1, 2],
        "positions": [[...], ...]}``, optional ``rotations`` (rotation vectors in
        world axes, rad) and ``bc``, or ``{"kind": "waypoints", "file": "path.csv"}``:
        :mod:`cartesian_smc.trajectory.waypoints`); empty: the paper's circle
        for its arm, a circle of 5 cm about the reference position for other
        robots.  Pose and planar
        pose tasks add an ``orientation`` table (:data:`ORIENTATIONS`; for a
        planar pose it turns about the plane's normal, the default axis).
    start_offset : tuple of float
        With q0 empty, solve q0 by inverse kinematics so that the start lies this
        far (m, along the task's position coordinates) from x_d(0); empty: start at
        the reference configuration.
    gains : dict
        Its gains (see :data:`~cartesian_smc.control.gain_rules.PAPER_GAINS` for
        the names); missing ones take Table 2's values on the paper's arm and
        :func:`~cartesian_smc.control.gain_rules.default_gains` on other robots,
        when the scenario is built (the result records them all).
    dynamic_error, kinematic_error : float
        Relative parameter errors of the estimated robot (0.95 = +95%).
        Case 1 always gets the exact kinematics (it needs the exact J).
    random_error : bool
        Per-parameter random errors (seeded by ``seed``) instead of uniform ones.
    seed : int
        Seed of the random parameter errors.
    gravity : {"", "in_plane", "normal", "world", "none"}
        The paper's arm: gravity in the plane of motion (a vertical arm; the
        default, :data:`~cartesian_smc.model.assets.DEFAULT_GRAVITY`) or normal to it.
        Other robots: ``"world"`` (−z, the default) or ``"none"``.  Empty: the
        default (resolved when the scenario is built, and recorded in its result).
    period : float
        Period of the circle (s).
    q0, v0 : tuple of float
        Initial joint position (rad; one per joint, or the nq coordinates) and
        velocity (rad/s); empty: the paper's q(0) for its arm, the reference
        configuration (or inverse kinematics, with ``start_offset``) otherwise,
        and zero velocity.
    dt, duration : float
        RK4 step and length of the run (s).
    sign : {"exact", "smooth"}
        sgn(·) of eq. (13), or tanh(·/``sign_width``).
    sign_width : float
        Boundary layer of the smooth sign (m/s).
    name : str
        Label of the run.
    conditions : Conditions
        Realistic conditions (noise, saturation, digital control, payload,
        friction), all off by default.  :meth:`replace` also takes their
        fields directly: ``scenario.replace(noise_q=1e-4)``.
    """

    controller: str
    gains: dict = field(default_factory=dict)
    robot: str = "paper"
    frame: str = ""
    offset: tuple = ()
    task: str = ""
    lock: tuple = ()
    trajectory: dict = field(default_factory=dict)
    start_offset: tuple = ()
    dynamic_error: float = 0.95
    kinematic_error: float = 0.95
    random_error: bool = False
    seed: int = 0
    gravity: str = ""
    period: float = 3.0
    q0: tuple = ()
    v0: tuple = ()
    dt: float = 1e-3
    duration: float = 3.0
    sign: str = "exact"
    sign_width: float = 1e-3
    name: str = ""
    conditions: Conditions = field(default_factory=Conditions)

    def __post_init__(self):
        check_scenario(plain(self))  # types, stated bounds and keys (study.schema)
        if not isinstance(self.conditions, Conditions):
            raise ValueError(
                f"conditions must be a Conditions (cartesian_smc.sim.conditions), got "
                f"{format_value(self.conditions)}"
            )
        known = known_gains(self.controller)
        unknown = set(self.gains) - known if known is not None else set()
        if unknown:
            raise ValueError(
                f"unknown gains {sorted(unknown)} for {self.controller}; "
                f"known: {sorted(known)}"
            )
        check_parameter_error("dynamic", self.dynamic_error, self.random_error)
        check_parameter_error("kinematic", self.kinematic_error, self.random_error)
        self.conditions.samples_per_control(self.dt)  # control_dt a whole number of steps
        object.__setattr__(self, "seed", int(self.seed))  # NumPy integers too, stored as int
        for label in ("offset", "start_offset", "q0", "v0"):  # stored as tuples of floats
            object.__setattr__(self, label, tuple(float(v) for v in getattr(self, label)))
        object.__setattr__(self, "lock", tuple(self.lock))  # "JOINT" or "JOINT=VALUE"
        object.__setattr__(self, "name", self.name or self.controller)

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed.

        Gains are merged, not replaced; fields of :class:`Conditions` (``noise_q``,
        ``control_dt``, ...) change the scenario's conditions.
        """
        if "gains" in changes:
            changes["gains"] = {**self.gains, **changes["gains"]}
        condition_changes = {k: changes.pop(k) for k in list(changes) if k in _CONDITION_FIELDS}
        if condition_changes:
            base = changes.get("conditions", self.conditions)
            changes["conditions"] = replace(base, **condition_changes)
        return replace(self, **changes)

    def as_dict(self) -> dict:
        """JSON-ready settings (lists for vectors; see :meth:`from_dict`)."""
        # the fields one by one (``dataclasses.asdict`` copies every value recursively,
        # most of them to be replaced here): only the trajectory's settings are copied
        d = {name: getattr(self, name) for name in _FIELDS}
        d["trajectory"] = deepcopy(self.trajectory)
        d["gains"] = {k: _listed(v) for k, v in self.gains.items()}
        for key in ("offset", "start_offset", "q0", "v0", "lock"):
            d[key] = list(d[key])
        d["conditions"] = self.conditions.as_dict()
        return d

    @classmethod
    def from_dict(cls, settings: dict) -> Scenario:
        """The scenario of :meth:`as_dict` (or of a result's recorded ``scenario``).

        Raises
        ------
        SettingError
            A setting the schema refuses (:func:`~cartesian_smc.study.schema.check_scenario`).
        ValueError
            A value refused when the scenario is made.
        """
        check_scenario(settings)  # unknown keys and types, named by their path
        settings = dict(settings)
        conditions = settings.pop("conditions", {})
        conditions = {
            k: tuple(v) if isinstance(v, list) else v for k, v in conditions.items()
        }
        gains = {k: _tupled(v) for k, v in settings.pop("gains", {}).items()}
        return cls(**settings, gains=gains, conditions=Conditions(**conditions))


#: The names of a scenario's fields, in order (:meth:`Scenario.as_dict`).
_FIELDS = tuple(f.name for f in fields(Scenario))

#: The fields of a scenario that define its task (robot, task, trajectory, start), which
#: ``compare --scenario`` takes from a file.
TASK_FIELDS = ("robot", "frame", "offset", "task", "trajectory", "start_offset", "gravity",
               "period", "q0", "v0", "sign", "sign_width")


def task_of(scenario: Scenario) -> dict:
    """The :data:`TASK_FIELDS` of a scenario that differ from the defaults (a task of one's own).

    Its controller, gains, parameter errors, seed, conditions, step and length are left out:
    a comparison sets them.
    """
    default = Scenario(scenario.controller)
    return {k: getattr(scenario, k) for k in TASK_FIELDS
            if getattr(scenario, k) != getattr(default, k)}


def _anchored(path: str, folder) -> str:
    """``path`` absolute: as it is, or taken in ``folder``, else (an older file) in the cwd."""
    given = Path(path).expanduser()
    if given.is_absolute():
        return str(given)
    anchored = Path(folder).resolve() / given
    return str(anchored if anchored.exists() or not given.exists() else given.resolve())


def located(scenario: Scenario, folder=".") -> Scenario:
    """The scenario with its files (a URDF robot, a waypoint file) named by absolute paths.

    A relative path is taken in ``folder`` (a scenario file's own folder when it is
    read, the working folder when a run is recorded or a file written); a relative
    path that is not there but is in the working folder (a file written before paths
    were recorded absolute) is taken there.  So results and scenario files reopen
    from any folder.
    """
    changes = {}
    if scenario.robot.endswith(".urdf"):
        changes["robot"] = _anchored(scenario.robot, folder)
    if "file" in scenario.trajectory:
        changes["trajectory"] = {**scenario.trajectory,
                                 "file": _anchored(scenario.trajectory["file"], folder)}
    return replace(scenario, **changes) if changes else scenario


def _listed(gain):
    """A gain as JSON/TOML wants it: tuples (a vector, a matrix's rows) as lists."""
    return [_listed(g) for g in gain] if isinstance(gain, tuple) else gain


def _tupled(gain):
    """A gain read from a file: lists (a vector, a matrix's rows) as tuples, hashable."""
    return tuple(_tupled(g) for g in gain) if isinstance(gain, list) else gain
