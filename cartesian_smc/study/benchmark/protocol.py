"""The benchmark's protocol: which runs tune, which runs score, and what each controller knows.

Every run is the robot's task (the paper's circle on its arm) with
per-parameter random errors of the estimated robot (dynamic and kinematic, at
a level e: each parameter off by a seeded draw within ±e), the actuators
saturated at the URDF's effort limits, and otherwise ideal conditions unless a
perturbation family says otherwise.

* **Tuning cases** (:func:`tuning_cases`): the evaluated levels in turn, seeds
  from :data:`TUNING_SEED0` on.
* **Held-out cases** (:func:`evaluation_cases`): each level × seeds 0 … S − 1
  (level 0 once: its runs would be identical), the uniform ±95 % error (the
  paper's, Ĵ = 1.95 J: a labelled special case), and one perturbation family
  at a time (:data:`PERTURBATIONS`) at one level × the same seeds.

Evaluation seeds lie below :data:`TUNING_SEED0`, tuning seeds at or above it:
no held-out case is seen by the search (:meth:`Protocol.check`).

A controller of one's own is named ``"package.module:Class"``
(:mod:`cartesian_smc.control.protocol`) and is tuned like the built-ins, from
the ``gain_space`` its class declares (:mod:`cartesian_smc.control.gain_space`)
and described by its ``knows`` line.  A class without a gain space is refused
(:func:`check_tunable`), not ranked at its own gains: every row of the
leaderboard is tuned by the same search, except the paper's published Table 2
gains, which are labelled so.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

from ...control import (
    AdaptiveCartesian,
    AdaptiveJacobian,
    BoundaryLayerSMC,
    JointPD,
    OperationalSpace,
    SlidingModeCartesian,
    TimeBaseGenerator,
    TransposePD,
)
from ...control.gain_space import Gain
from ...control.protocol import ControllerProtocolError, controller_class, gain_names, is_custom
from ..scenario import ALL_CONTROLLERS, Scenario

__all__ = [
    "Protocol",
    "Case",
    "PERTURBATIONS",
    "TUNING_SEED0",
    "CLASSES",
    "gain_space",
    "check_tunable",
    "knows",
    "tuning_cases",
    "evaluation_cases",
    "case_scenario",
]

#: The first seed of the tuning cases; evaluation seeds are all below it.
TUNING_SEED0 = 10_000

#: The controller class of each name a scenario takes.
CLASSES = {
    "case1": AdaptiveCartesian,
    "case2": SlidingModeCartesian,
    "tbg": SlidingModeCartesian,
    "osc": OperationalSpace,
    "jt_pd": TransposePD,
    "smc_bl": BoundaryLayerSMC,
    "adaptive_jacobian": AdaptiveJacobian,
    "joint_pd": JointPD,
}

#: One perturbation family at a time (Conditions fields), on top of saturation.
#:
#: Sensor noise is zero-mean Gaussian, drawn afresh at every step (1 kHz) from the
#: case's seed (``noise_seed``: each held-out seed has its own noise, a rerun the
#: same).  The sensor is a 16-bit joint encoder read at 1 kHz, q̇ its backward
#: difference low-passed at 10 Hz (first order): σ_q = 2.8e-5 rad is its quantisation
#: noise (LSB 2π/2¹⁶ = 9.6e-5 rad, σ = LSB/√12), σ_v = 1.5e-3 rad/s that of q̇
#: (√2 σ_q / dt = 0.039 rad/s before the filter, 1.2e-3 after a bilinear and 1.8e-3
#: after a forward-Euler first-order filter, measured on 4·10⁵ samples).  Today's arms
#: carry 17–20-bit encoders, so this is the noisy side.  Under it every *tuned*
#: controller of the paper's arm chatters by the report's measure (torque ripple 1.8–9 %
#: of the effort limit, medians of the full protocol) while tracking to 0.15–0.75 mm:
#: the search sees no noise.  The two noises are drawn white and independent: the
#: filter's lag (16 ms at 10 Hz) and the correlation between q and q̇ are not modelled.
PERTURBATIONS = {
    "noise": {"noise_q": 2.8e-5, "noise_v": 1.5e-3},  # rad, rad/s; seeded by the case's seed
    "digital": {"control_dt": 4e-3},  # s: 250 Hz, torque held between samples
    "payload": {"payload_mass": 1.0, "payload_time": 1.0},  # kg at the task point from 1 s
    "friction": {"viscous": 0.5, "coulomb": 0.5},  # N·m·s/rad, N·m in every joint
}


def _class(controller: str):
    """The class of a built-in name or of a ``module:Class`` (imported)."""
    return controller_class(controller) if is_custom(controller) else CLASSES[controller]


def gain_space(controller: str) -> tuple:
    """The searched gains of a controller name (the TBG: Case 2's with its α floor and t_b)."""
    space = tuple(_class(controller).gain_space)
    if controller != "tbg":
        return space
    extra = {g.name: g for g in TimeBaseGenerator.gain_space}
    return tuple(extra.pop(g.name, g) for g in space) + tuple(extra.values())


def check_tunable(controller: str) -> None:
    """Refuse a controller of one's own that the search cannot tune, in one line.

    Raises
    ------
    ControllerProtocolError
        The class cannot be imported, declares no ``gain_space``, or declares
        entries that are not :class:`~cartesian_smc.control.gain_space.Gain`
        or name gains its ``__init__`` does not take (all named).
    """
    cls = controller_class(controller)
    space = getattr(cls, "gain_space", ())
    if not isinstance(space, (tuple, list)) or not space:
        raise ControllerProtocolError(
            f"controller {controller!r} declares no gain space to tune: give {cls.__name__} a "
            "class attribute gain_space = (Gain('K_p', 1.0, 1e3), ...) of "
            "cartesian_smc.control.gain_space.Gain, one per gain its __init__ takes"
        )
    bad = [g for g in space if not isinstance(g, Gain)]
    if bad:
        raise ControllerProtocolError(
            f"controller {controller!r}: gain_space entries must be "
            f"cartesian_smc.control.gain_space.Gain, got {bad!r}"
        )
    names = gain_names(cls)
    unknown = sorted(g.name for g in space if names is not None and g.name not in names)
    if unknown:
        raise ControllerProtocolError(
            f"controller {controller!r}: its gain_space names {unknown}, which "
            f"{cls.__name__}(estimate, trajectory, **gains) does not take (it takes "
            f"{sorted(names)})"
        )


def knows(controller: str) -> str:
    """What the controller knows and measures (its class's ``knows``, or that it says nothing)."""
    return getattr(_class(controller), "knows", "") or "not stated (its class has no knows)"


@dataclass(frozen=True)
class Case:
    """One case of the protocol: an error level and seed, maybe a perturbation.

    Attributes
    ----------
    family : str
        ``"error"`` (per-parameter random errors), ``"uniform"`` or a key of
        :data:`PERTURBATIONS`.
    level : float
        Parameter error level e (relative).
    seed : int
        Seed of the random errors (and of the noise).
    """

    family: str
    level: float
    seed: int

    @property
    def label(self) -> str:
        if self.family == "uniform":
            return f"uniform {self.level:+.0%}"
        return f"{self.family} {self.level:.0%} seed {self.seed}"


@dataclass(frozen=True)
class Protocol:
    """Everything that fixes a benchmark (recorded in ``benchmark.json``).

    Attributes
    ----------
    robots, controllers : tuple of str
        What is benchmarked: robot names or URDF files; controller names of
        :data:`~..scenario.ALL_CONTROLLERS` or ``"package.module:Class"`` with a
        ``gain_space`` (:func:`check_tunable`).
    budget : int
        Closed-loop runs of the search per controller and robot (trials × tuning cases).
    trials_per_round : int
        Trials asked of the search at once; their runs go through the rollouts in lockstep.
    tuning_cases : int
        Runs per trial.
    levels : tuple of float
        Evaluated per-parameter error levels.
    seeds : int
        Held-out seeds per level and perturbation family.
    perturbation_level : float
        The error level the perturbation families are applied at.
    perturbations : tuple of str
        Keys of :data:`PERTURBATIONS`.
    success_m : float
        A run succeeds when complete, not chattering, and its RMS error over the
        last third is at most this (m).
    search_seed : int
        Seed of the search (the same for every controller).
    duration, dt : float
        Length and step of every run (s).
    gravity : str
        Gravity reading ("" : the robot's default).
    base : dict
        Scenario fields of a task of one's own (``--scenario FILE``): robot, task,
        trajectory, q0, ...; the benchmark sets controller, gains, errors, seed and
        conditions.
    """

    robots: tuple = ("paper",)
    controllers: tuple = ALL_CONTROLLERS
    budget: int = 256
    trials_per_round: int = 8
    tuning_cases: int = 8
    levels: tuple = (0.0, 0.25, 0.5, 0.95)
    seeds: int = 20
    perturbation_level: float = 0.5
    perturbations: tuple = tuple(PERTURBATIONS)
    success_m: float = 5e-3
    search_seed: int = 0
    duration: float = 3.0
    dt: float = 1e-3
    gravity: str = ""
    base: dict = field(default_factory=dict)

    @classmethod
    def quick(cls, **changes) -> Protocol:
        """A few minutes' protocol for CI and a first look (fewer trials, cases and seeds)."""
        settings = dict(budget=16, trials_per_round=4, tuning_cases=4, levels=(0.0, 0.5, 0.95),
                        seeds=3)
        return cls(**{**settings, **changes})

    @classmethod
    def report(cls, **changes) -> Protocol:
        """The miniature ``reproduce`` runs for its report's comparison (65 runs).

        Every controller on the paper's arm, searched with 4 trials (2 random,
        then 2 asked of TPE) on one tuning case (95 % per-parameter errors),
        and held out on 2 seeds of 95 % per-parameter errors and the uniform
        ±95 % error; no perturbation family.  Why not the quick protocol: on
        all 8 controllers it holds 348 runs, and ``reproduce`` is meant to take
        seconds; this one holds 65 (32 of search, 33 held out), four times the
        16 runs of the comparison it replaced.  Its search is too short to rank
        the controllers: the report says so and points to the full protocol's
        leaderboard.
        """
        settings = dict(budget=4, trials_per_round=2, tuning_cases=1, levels=(0.95,),
                        seeds=2, perturbations=())
        return cls(**{**settings, **changes})

    def __post_init__(self):
        self.check()

    @property
    def trials(self) -> int:
        """Trials of the search per controller and robot: budget // tuning cases."""
        return self.budget // self.tuning_cases

    def check(self) -> None:
        """Refuse a protocol that could not run or would not be fair.

        Raises
        ------
        ValueError
            Naming the setting and its value.
        """
        unknown = sorted(set(self.controllers) - set(ALL_CONTROLLERS))
        if any(not is_custom(c) for c in unknown) or not self.controllers:
            raise ValueError(f"controllers must be among {ALL_CONTROLLERS} or "
                             f"package.module:Class, got {list(self.controllers)}")
        if len(set(self.controllers)) != len(self.controllers):
            raise ValueError(f"controllers are named twice: {list(self.controllers)}")
        for controller in unknown:
            check_tunable(controller)
        if not self.robots:
            raise ValueError("give at least one robot")
        for name in ("trials_per_round", "tuning_cases", "seeds"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name} must be an integer ≥ 1, got {value!r}")
        if not (isinstance(self.budget, int) and self.budget >= self.tuning_cases):
            raise ValueError(f"budget must be an integer ≥ tuning_cases ({self.tuning_cases}) "
                             f"runs, got {self.budget!r}")
        if self.seeds > TUNING_SEED0:
            raise ValueError(f"seeds must be ≤ {TUNING_SEED0} (evaluation seeds stay below the "
                             f"tuning seeds), got {self.seeds}")
        if not self.levels or not all(0 <= e <= 0.95 for e in self.levels):
            raise ValueError(f"levels must be errors in [0, 0.95], got {list(self.levels)}")
        if not 0 <= self.perturbation_level <= 0.95:
            raise ValueError(f"perturbation_level must lie in [0, 0.95], got "
                             f"{self.perturbation_level!r}")
        bad = sorted(set(self.perturbations) - set(PERTURBATIONS))
        if bad:
            raise ValueError(f"unknown perturbations {bad}; known: {sorted(PERTURBATIONS)}")
        if not self.success_m > 0:
            raise ValueError(f"success_m must be > 0 m, got {self.success_m!r}")
        fixed = {"controller", "gains", "dynamic_error", "kinematic_error", "random_error",
                 "seed", "conditions", "name", "dt", "duration"}
        clash = sorted(set(self.base) & fixed)
        if clash:
            raise ValueError(f"a benchmark's base scenario cannot set {clash}: the protocol sets "
                             "them")

    def as_dict(self) -> dict:
        """JSON-ready settings."""
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d


def tuning_cases(protocol: Protocol) -> list:
    """The search's cases: the evaluated levels in turn, seeds from :data:`TUNING_SEED0`."""
    levels = protocol.levels
    return [Case("error", levels[k % len(levels)], TUNING_SEED0 + k)
            for k in range(protocol.tuning_cases)]


def evaluation_cases(protocol: Protocol) -> list:
    """The held-out cases (module docstring), seeds 0 … seeds − 1."""
    seeds = range(protocol.seeds)
    cases = [Case("error", e, s) for e in protocol.levels for s in (seeds if e > 0 else [0])]
    cases.append(Case("uniform", 0.95, 0))
    cases += [Case(p, protocol.perturbation_level, s) for p in protocol.perturbations
              for s in seeds]
    return cases


def case_scenario(protocol: Protocol, robot: str, controller: str, case: Case, gains: dict,
                  name: str) -> Scenario:
    """The scenario of one run: the protocol's task, the case's errors and conditions."""
    fields = dict(robot=robot, dt=protocol.dt, duration=protocol.duration,
                  gravity=protocol.gravity)
    fields.update({k: v for k, v in protocol.base.items() if k != "robot"})
    scenario = Scenario(controller, name=name).replace(**fields)
    conditions = dict(saturate=True, noise_seed=case.seed)
    if case.family in PERTURBATIONS:
        conditions.update(PERTURBATIONS[case.family])
    return replace(
        scenario.replace(**conditions),
        gains=dict(gains),
        dynamic_error=case.level,
        kinematic_error=case.level,
        random_error=case.family != "uniform",
        seed=case.seed,
    )
