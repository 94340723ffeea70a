"""Robots by name: the paper's arm, arms of ``example-robot-data``, or any URDF file.

Each known robot has a default task frame, task and offset, and a reference
configuration (``home``: example-robot-data's ``q0``, the paper's q(0) for
its arm) from which inverse kinematics starts and about which default
trajectories are placed:

================ === ========================= =========== ===================================
robot            n   frame                     task        notes
================ === ========================= =========== ===================================
paper            2   ee                        position    Table 1 arm (``urdf/planar_2dof.urdf``)
double_pendulum  2   link2, offset (0, 0, 0.2) position    moves in the y–z plane
finger_edu       3   finger_tip_link           position    3-D position of the fingertip
planar_3r        3   tool                      planar_pose x, y and angle about z (``urdf/``)
ur3, ur5, ur10   6   tool0                     pose        position and orientation
kinova           6   j2s6s200_end_effector     pose        3 continuous joints (nq = 9, nv = 6)
z1               6   gripperStator             pose        gripper joint locked (7 → 6)
panda            7   panda_hand_tcp            pose        redundant; both fingers locked (9 → 7)
xarm7            7   link_eef                  pose        redundant
================ === ========================= =========== ===================================

Any other example-robot-data name, or a path to a URDF file, loads with
an explicit frame.  ``lock`` (:mod:`.locking`) fixes joints of the URDF;
the default locks are the gripper joints above.  A redundant arm (more joints
than task coordinates, m < n) is controlled through a generalised inverse of
the task Jacobian and a null-space posture term
(:mod:`cartesian_smc.control.nullspace`); its default posture is its home.

Every robot's URDF is example-robot-data's own file of that name, except
``paper`` and ``planar_3r`` (``urdf/``) and ``ur3``: example-robot-data's
loader of that name reads ``ur5_robot.urdf``, so ``ur3`` here reads the
package's ``ur_description/urdf/ur3_robot.urdf`` (:data:`URDF_FILES`).

Gravity: ``"in_plane"`` and ``"normal"`` are the paper's two readings for a
planar position task; ``"world"`` is (0, 0, −9.80665) m/s² in the world frame
(the default for every other robot) and ``"none"`` switches it off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError, format_value
from .assets import DEFAULT_GRAVITY, urdf_path
from .loading import example_robot, example_robot_data_package_dirs, urdf_model
from .robot import Robot
from .task_setup import STANDARD_GRAVITY
from .urdf_checks import checked_urdf

__all__ = [
    "KNOWN_ROBOTS",
    "URDF_FILES",
    "RobotSpec",
    "load_robot",
    "check_robot_name",
    "home_configuration",
    "GRAVITIES",
]

#: The paper's initial configuration q(0) (rad).
PAPER_Q0 = (-0.5, 0.9)

#: The gravity readings a scenario can name.
GRAVITIES = ("in_plane", "normal", "world", "none")



@dataclass(frozen=True)
class RobotSpec:
    """Defaults of a known robot: task frame, task, offset (m) in the frame, home and locks.

    ``home`` holds one coordinate per joint the default locks leave (rad; with other
    locks it is taken joint by joint, by name): a configuration away from
    singularities and inside the joint limits, about which default
    trajectories are placed.  ``lock`` names the joints locked by default
    (:mod:`.locking`: at their neutral position, moved into their limits).
    """

    frame: str
    task: str = "position"
    offset: tuple = (0.0, 0.0, 0.0)
    home: tuple = ()
    lock: tuple = ()


_UR_HOME = (0.1, -1.2, 1.4, -1.8, -1.5, 0.3)  # elbow up, wrist clear of its singularity

#: The robots known by name, with their defaults (module docstring).  Homes: example-robot-
#: data's ``q0`` is the stretched (singular) zero configuration for most of them, and kinova's
#: puts joint 3 outside its URDF limits; the ones here are that q0 made regular.
KNOWN_ROBOTS = {
    "paper": RobotSpec("ee", home=PAPER_Q0),
    "planar_3r": RobotSpec("tool", "planar_pose", home=(0.0, 1.5, 1.2)),
    "double_pendulum": RobotSpec("link2", offset=(0.0, 0.0, 0.2), home=(0.3, 1.6)),
    "finger_edu": RobotSpec("finger_tip_link", home=(0.0, 0.7, -1.4)),
    "ur3": RobotSpec("tool0", "pose", home=_UR_HOME),
    "ur5": RobotSpec("tool0", "pose", home=_UR_HOME),
    "ur10": RobotSpec("tool0", "pose", home=_UR_HOME),
    "kinova": RobotSpec(
        "j2s6s200_end_effector", "pose", home=(1.5708, 2.618, 4.7124, 3.1416, 2.618, 0.0)
    ),
    # σ_min/σ_max of the 6×n pose Jacobian at these homes: z1 0.081, panda 0.13, xarm7 0.11
    "z1": RobotSpec("gripperStator", "pose", home=(0.2, 1.4, -1.2, -0.3, 0.2, 0.1),
                    lock=("jointGripper",)),
    "panda": RobotSpec("panda_hand_tcp", "pose", home=(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
                       lock=("panda_finger_joint1", "panda_finger_joint2")),
    "xarm7": RobotSpec("link_eef", "pose", home=(0.0, -0.3, 0.0, 0.9, 0.0, 1.2, 0.0)),
}

#: Robots whose URDF is not the one example-robot-data's loader of that name reads:
#: name → (folder, file) under example-robot-data's ``robots`` folder.
URDF_FILES = {"ur3": ("ur_description/urdf", "ur3_robot.urdf")}


#: Robots shipped in ``urdf/`` besides the paper's arm, by name: their files.
SHIPPED = {"paper": "planar_2dof.urdf", "planar_3r": "planar_3r.urdf"}


def _example_robot_names() -> list:
    """The names example-robot-data can load (empty if its loader does not list them)."""
    try:
        import example_robot_data
    except ImportError:  # pragma: no cover - a dependency of the package
        raise ModelError("example-robot-data is not installed") from None

    return sorted(getattr(example_robot_data.robots_loader, "ROBOTS", {}))


def check_robot_name(name: str) -> None:
    """Refuse a name that is neither ``"paper"``, a URDF file nor example-robot-data's.

    Loads nothing but a URDF's checked text: a command checks every robot it
    names this way before its first run.

    Raises
    ------
    ModelError
        An unknown name (with the known ones), or a URDF file that cannot be read.
    """
    if name in SHIPPED:
        return
    if str(name).endswith(".urdf"):
        checked_urdf(name)
        return
    names = _example_robot_names()
    if names and name not in names:
        raise ModelError(
            f"unknown robot {name!r}: give 'paper', a path to a .urdf file or an "
            f"example-robot-data name ({', '.join(names)})"
        )


def _body_frames(name: str) -> list:
    """The body frames of robot ``name`` (what a task frame may be), or [] if it does not load."""
    import pinocchio as pin

    try:
        model = urdf_model(name)[1] if str(name).endswith(".urdf") else example_robot(name).model
    except Exception:  # noqa: BLE001 - only for a hint; loading it again reports the error
        return []
    return [f.name for f in model.frames if f.type == pin.FrameType.BODY]


def _offset(offset):
    """The task point's offset (m): None or empty for the robot's, else 3 finite numbers."""
    if offset is None:
        return None
    try:
        value = np.array(offset, dtype=float)
    except (TypeError, ValueError):
        value = np.full(4, np.nan)
    if value.size == 0:
        return None
    if value.shape != (3,) or not np.all(np.isfinite(value)):
        raise ModelError(f"offset must be 3 finite numbers (m) in the frame, got "
                         f"{format_value(offset)}")
    return tuple(value.tolist())


def _spec(name: str, frame, task, offset) -> RobotSpec:
    offset = _offset(offset)
    known = KNOWN_ROBOTS.get(name)
    if known is None and not frame:
        frames = _body_frames(name)
        listed = f"; its body frames: {', '.join(frames)}" if frames else ""
        raise ModelError(
            f"robot {name!r} has no default task frame: give one (frame=..., --frame){listed}; "
            f"the robots with defaults are {', '.join(sorted(KNOWN_ROBOTS))}"
        )
    known = known or RobotSpec(frame)
    return RobotSpec(
        frame or known.frame,
        task or known.task,
        offset or known.offset,
    )


def _gravity(gravity: str | None):
    """The ``gravity`` argument of :class:`Robot` for a reading of :data:`GRAVITIES`."""
    if gravity is None or gravity in ("in_plane", "normal"):
        return gravity  # Robot refuses the planar readings for a non-planar task
    if gravity not in GRAVITIES:
        raise ModelError(f"gravity must be one of {GRAVITIES}, got {gravity!r}")
    return np.zeros(3) if gravity == "none" else np.array([0.0, 0.0, -STANDARD_GRAVITY])


def load_robot(
    name: str = "paper",
    *,
    frame: str | None = None,
    task: str | None = None,
    offset=None,
    gravity: str | None = None,
    reference=None,
    lock=None,
) -> Robot:
    """Load a robot by name (:data:`KNOWN_ROBOTS`, any example-robot-data name) or URDF path.

    Parameters
    ----------
    name : str
        ``"paper"``, an example-robot-data name, or a path ending in ``.urdf``.
    frame, task, offset : optional
        Task frame, ``"position"``, ``"pose"`` or ``"planar_pose"``, and the task point's offset (m)
        in the frame; default the robot's (module docstring).
    gravity : str, optional
        One of :data:`GRAVITIES`; default the paper's
        :data:`~cartesian_smc.model.assets.DEFAULT_GRAVITY` for its arm and
        ``"world"`` for every other robot, as a scenario resolves it.
    reference : array-like, shape (3, 3), optional
        R_ref of a pose task.
    lock : mapping or sequence of str, optional
        Joints to lock (:mod:`.locking`); None: the robot's default locks
        (:data:`KNOWN_ROBOTS`), an empty sequence: none.

    Raises
    ------
    ModelError
        Unknown robot or frame (listing the known ones), a task the robot cannot
        have (m > n), a gravity reading that does not apply, a joint that cannot be locked.
    """
    robot = _load(name, frame, task, offset, gravity, reference, lock)
    if name in KNOWN_ROBOTS:
        robot.home = home_configuration(name, robot)
    return robot


def _load(name, frame, task, offset, gravity, reference, lock) -> Robot:
    """:func:`load_robot` without setting the home."""
    if not isinstance(name, str) or not name:
        raise ModelError(f"robot must be a name or a URDF path, got {format_value(name)}")
    check_robot_name(name)
    spec = _spec(name, frame, task, offset)
    if gravity is None and name != "paper":
        gravity = "world"
    kwargs = {"offset": spec.offset, "task": spec.task, "gravity": _gravity(gravity)}
    kwargs["locked"] = KNOWN_ROBOTS[name].lock if lock is None and name in KNOWN_ROBOTS else lock
    if spec.task in ("pose", "planar_pose"):
        kwargs["reference"] = reference
    if name == "paper":
        if kwargs["gravity"] is None:
            kwargs["gravity"] = DEFAULT_GRAVITY
        return Robot.from_urdf(urdf_path(), frame=spec.frame, name="planar_2dof", **kwargs)
    if name in SHIPPED:
        return Robot.from_urdf(urdf_path(SHIPPED[name]), frame=spec.frame, name=name, **kwargs)
    if str(name).endswith(".urdf"):
        return Robot.from_urdf(name, frame=spec.frame, **kwargs)
    if name in URDF_FILES:
        return _from_example_robot_data_file(name, spec.frame, kwargs)
    try:
        return Robot.from_example_robot_data(name, spec.frame, **kwargs)
    except ModelError:
        raise
    except (ValueError, KeyError, ImportError, AttributeError, OSError) as exc:
        raise ModelError(
            f"example-robot-data could not load robot {name!r} ({type(exc).__name__}: {exc})"
        ) from None


def _from_example_robot_data_file(name: str, frame: str, kwargs: dict) -> Robot:
    """Robot ``name`` from its file of :data:`URDF_FILES` in example-robot-data's folder."""
    from pathlib import Path

    from example_robot_data.robots_loader import getModelPath

    folder, file = URDF_FILES[name]
    path = (Path(getModelPath(f"{folder}/{file}")) / folder / file).resolve()
    return Robot.from_urdf(
        path, frame=frame, name=name,
        package_dirs=example_robot_data_package_dirs(str(path)), **kwargs,
    )


#: Joint displacements δ tried for the home of a robot that has none: every joint at δ
#: (rad; m for a prismatic joint) from its neutral configuration, clipped into its limits.
HOME_TRIALS = (0.3, 0.6, 0.9, 1.2)


def home_configuration(name: str, robot: Robot) -> np.ndarray:
    """The robot's reference configuration q (shape (nq,)).

    A known robot: its ``home`` (:data:`KNOWN_ROBOTS`).  Another
    example-robot-data robot: its ``q0`` if the task Jacobian is regular there.
    A URDF file, or a robot without a regular ``q0`` (most are the stretched,
    singular zero configuration): of neutral ⊕ δ for δ in :data:`HOME_TRIALS`,
    the best-conditioned (largest σ_min/σ_max of the task Jacobian), so that a
    default trajectory about it keeps clear of the workspace's boundary.
    """
    known = KNOWN_ROBOTS.get(name)
    if known is not None:
        return robot.configuration(_known_home(name, robot))
    q0 = None if str(name).endswith(".urdf") else example_robot(name).q0
    if q0 is not None and len(q0) == robot.nq and _conditioning(robot, np.array(q0)) > 0:
        return np.array(q0, dtype=float)
    trials = [robot.clip_to_limits(robot.configuration(np.full(robot.n, d))) for d in HOME_TRIALS]
    return max(trials, key=lambda q: _conditioning(robot, q))  # the first of equals


def _known_home(name: str, robot: Robot) -> tuple:
    """A known robot's ``home``, one coordinate per joint of ``robot`` (rad).

    ``home`` is given for the joints its default locks leave; a robot loaded with
    other locks takes it joint by joint, by name: a joint it also locks is left
    out, a joint locked by default but not here takes the default lock's position.
    """
    known = KNOWN_ROBOTS[name]
    if set(robot.locked) == set(known.lock):
        return known.home
    default = _load(name, None, None, None, None, None, None)
    by_name = dict(zip(default.joint_names, known.home, strict=True))
    by_name.update(default.locked)
    return tuple(by_name[joint] for joint in robot.joint_names)


def _conditioning(robot: Robot, q) -> float:
    """σ_min/σ_max of the task Jacobian at q (an orientation: measured from that at q).

    0 where it is below the robot's ``rcond_min`` (a configuration the loop refuses).
    """
    J = robot.with_reference(robot.placement(q).rotation).jacobian(q)
    sigma = np.linalg.svd(J, compute_uv=False)
    rcond = sigma[-1] / sigma[0] if sigma[0] > 0 else 0.0
    return float(rcond) if rcond > robot.rcond_min else 0.0
