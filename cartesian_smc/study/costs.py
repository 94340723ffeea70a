"""What one evaluation of each controller costs, beside its floor, one RK4 step and one run.

Shared by ``benchmarks/bench_controllers.py`` and the notebooks, so that a
user outside a checkout can time the controllers with the package alone.
Everything is timed in the same run, on the paper's experiments, at 16 states
recorded along each controller's own 3 s run, visited in turn:

* ``torque``: one evaluation u, ż = controller.torque(t, q, q̇, x, ẋ, z) of one run;
* ``batched torque``: the same law evaluated for a batch of :data:`BATCH`
  runs at once (:mod:`cartesian_smc.numerics.batching`), per run, the runs
  with their own parameter errors (:data:`BATCH_ERRORS`, dynamic and
  kinematic, as a sweep's ``param_error``);
* ``floor``: the bare Pinocchio calls one evaluation cannot avoid — for
  Case 1 the kinematics pass giving J and J̇ and the two regressor
  evaluations of Y_r (:func:`~cartesian_smc.model.dynamics.reference_regressors`);
  for Case 2 and the TBG the Jacobian Ĵ of the estimated robot (:func:`floor`);
* ``rk4 step``: one step of the closed loop (four measurements, controller
  evaluations and ABA calls), for one run and per run of the same batch of
  :data:`BATCH` (:mod:`cartesian_smc.sim.rollouts`);
* ``mj_step``: MuJoCo's plant-only RK4 step on the same arm
  (:mod:`cartesian_smc.model.mjcf`), when MuJoCo is installed and the arm is a chain
  of revolute joints;
* ``experiment``: one whole 3 s run at dt = 1 ms, and its real-time factor;
  divided by its steps, the whole-run step;
* ``build``: building the scenario again in the same process (robot, estimate,
  trajectory, controller), after its first build;
* ``kinematics``: a batch's task kinematics — x and J (``measure``), J and
  J̇ (``kinematics``) — for :data:`BATCH` rows with their own parameter
  errors, per row, from the compiled kernel
  (:class:`~cartesian_smc.model.tasks.TaskRows`) and from each row's task
  methods (Pinocchio calls row by row).

Medians and quartiles come from :func:`cartesian_smc.study.timing.measure`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..model.tasks import TaskRows
from ..sim.steppers import ideal, law_of
from .building import build, run
from .scenario import Scenario
from .timing import cycling, measure

__all__ = ["CONTROLLERS", "PERIOD_US", "BATCH", "states", "floor", "bench", "mujoco_step"]

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: The controllers timed by default: the paper's three (``bench`` takes any, baselines too).
CONTROLLERS = ("case1", "case2", "tbg")
#: One control period at 1 kHz (µs).
PERIOD_US = 1000.0
#: Runs in the batches timed (per run figures divide by it).
BATCH = 64
#: The batch's parameter errors (relative, dynamic and kinematic alike): −95 % to +95 %.
BATCH_ERRORS = tuple(np.linspace(-0.95, 0.95, BATCH))


def states(result, count: int = 16):
    """``count`` recorded (t, q, v, x, xdot, z) tuples spread over a run."""
    idx = np.linspace(0, len(result.t) - 2, count).astype(int)
    return [
        (result.t[k], result.q[k], result.v[k], result.x[k], result.xdot[k], result.z[k])
        for k in idx
    ]


def _kinematics_pass(model, data, fid):
    """J and J̇ of a frame from one pass with velocities: what Case 1 and OSC-like laws need."""

    def passing(q, v):
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacement(model, data, fid)
        pin.getFrameJacobian(model, data, fid, LWA)
        pin.getFrameJacobianTimeVariation(model, data, fid, LWA)

    return passing


def floor(controller):
    """The bare Pinocchio calls one evaluation of ``controller`` cannot avoid: f(q, v).

    ========================= ===========================================================
    case1, smc_bl             the kinematics pass (J, J̇) and two regressor evaluations
    case2, tbg                Ĵ of the estimate
    osc                       the kinematics pass and one RNEA
    jt_pd, joint_pd           Ĵ and ĝ
    adaptive_jacobian         one joint-Jacobian pass with velocities, the parent joints'
                              Jacobians and their time variations, two regressors
    ========================= ===========================================================
    """
    robot = controller.model if controller.name == "case1" else controller.estimate
    model, data, fid = robot.model, robot.data, robot.frame_id
    zero = np.zeros(model.nv)
    kinematics = _kinematics_pass(model, data, fid)

    def regressors(q, v):  # Y_r's two evaluations (reference_regressors)
        pin.computeJointTorqueRegressor(model, data, q, v, v)
        pin.computeJointTorqueRegressor(model, data, q, v, v)

    name = controller.name
    if name in ("case1", "smc_bl"):
        return lambda q, v: (kinematics(q, v), regressors(q, v))
    if name == "osc":
        return lambda q, v: (kinematics(q, v), pin.rnea(model, data, q, v, zero))
    if name in ("jt_pd", "joint_pd"):
        return lambda q, v: (
            pin.computeFrameJacobian(model, data, q, fid, LWA),
            pin.computeGeneralizedGravity(model, data, q),
        )
    if name == "adaptive_jacobian":
        parents = controller.scales.parents

        def adaptive_floor(q, v):
            pin.computeJointJacobiansTimeVariation(model, data, q, v)
            for p in parents:
                pin.getJointJacobian(model, data, p, LWA)
                pin.getJointJacobianTimeVariation(model, data, p, LWA)
            regressors(q, v)

        return adaptive_floor
    return lambda q, v: pin.computeFrameJacobian(model, data, q, fid, LWA)


def mujoco_step(robot, points, dt, repeats, number, name="mj_step"):
    """Timing of MuJoCo's ``mj_step`` (RK4, plant only) on ``robot``'s arm, or None.

    ``name`` labels the timing (each row of a benchmark times its own).

    None when MuJoCo is not installed or the arm cannot be written as an MJCF
    (:func:`cartesian_smc.model.mjcf.mjcf`).
    """
    try:
        import mujoco

        from ..model.mjcf import mjcf

        model = mujoco.MjModel.from_xml_string(mjcf(robot, dt))
    except (ImportError, ValueError):
        return None
    data = mujoco.MjData(model)

    def step(q, v):
        data.qpos[:], data.qvel[:] = q, v
        mujoco.mj_step(model, data)

    return measure(name, cycling(step, [(p[1], p[2]) for p in points]), repeats, number)


def _batched(points, rows: int):
    """The recorded states repeated into a batch of ``rows``: (t, Q, V, X, Xdot, Z)."""
    picks = [points[i % len(points)] for i in range(rows)]
    return [np.array([p[k] for p in picks]) for k in range(1, 6)]


def kinematics_timings(plant, points, repeats, number):
    """(kernel, Pinocchio) timings of a batch's ``measure`` and ``kinematics``, per row.

    :data:`BATCH` rows of ``plant`` with their own random parameter errors
    (their placements differ), at the recorded states.
    """
    robots = [plant.with_parameter_error(0.5, 0.5, random=True, seed=s) for s in range(BATCH)]
    Q, V = (np.array([points[b % len(points)][k] for b in range(BATCH)]) for k in (1, 2))
    calls = max(1, number // BATCH)
    rows = TaskRows([r.task for r in robots])

    def compiled():
        rows.measure(Q)
        rows.kinematics(Q, V)

    def row_by_row():
        for robot, q, v in zip(robots, Q, V, strict=True):
            robot.task.position_jacobian(q)
            robot.task.kinematics(q, v)

    timings = [
        measure(f"{plant.name} task kinematics, {label}, per row of {BATCH}", f, repeats, calls)
        .per(BATCH)
        for label, f in (("kernel", compiled), ("Pinocchio row by row", row_by_row))
    ]
    return tuple(timings)


def bench(controller_name, repeats, number, experiment_repeats, robot: str = "paper"):
    """Timings of one controller on ``robot``'s default scenario; (row dict, list of Timing)."""
    scenario = Scenario(controller_name, robot=robot, name=controller_name)
    plant, controller, _ = built = build(scenario)
    points = states(run(scenario, built))
    dt = scenario.dt
    label = controller_name if robot == "paper" else f"{controller_name} on {robot}"

    torque = measure(f"{label} torque", cycling(controller.torque, points), repeats, number)
    batch = [build(scenario.replace(dynamic_error=e, kinematic_error=e)) for e in BATCH_ERRORS]
    controllers = [b[1] for b in batch]
    law = law_of(controllers)
    Q, V, X, Xdot, Z = _batched(points, BATCH)
    t = points[len(points) // 2][0]
    batched = measure(
        f"{label} torque, per run of {BATCH}", lambda: law(t, Q, V, X, Xdot, Z), repeats,
        max(1, number // BATCH),
    ).per(BATCH)
    bare = floor(controller)
    floor_t = measure(
        f"{label} floor", cycling(bare, [(p[1], p[2]) for p in points]), repeats, number
    )
    aba = measure(
        "aba",
        cycling(plant._aba, [(p[1], p[2], np.zeros(plant.n)) for p in points]),
        repeats,
        number,
    )
    # step k = 0 at each recorded state: the compiled stages then read step 0's row of
    # their reference table at every call (a table sampled again per point would be
    # timed too); the references' values do not change a step's cost
    step1 = ideal(dt)([plant], [controller], {})[0]
    step_states = [(p[0], np.concatenate((p[1], p[2], p[5]))[None]) for p in points]
    step = measure(
        f"{label} rk4 step",
        cycling(lambda t, S: step1(0, t, S), step_states),
        repeats,
        number,
    )
    stepB = ideal(dt)([b[0] for b in batch], controllers, {})[0]
    S = np.concatenate((Q, V, Z), axis=1)
    batched_step = measure(
        f"{label} rk4 step, per run of {BATCH}", lambda: stepB(0, t, S), repeats,
        max(1, number // BATCH),
    ).per(BATCH)
    mj = mujoco_step(plant, points, dt, repeats, number, f"{label} mj_step")
    experiment = measure(f"{label} 3 s run", lambda: run(scenario), experiment_repeats, 1)
    rebuilt = measure(f"{label} build", lambda: build(scenario), repeats, 1)
    kernel, reference = kinematics_timings(plant, points, repeats, number)
    mj_us = mj.median if mj else float("nan")
    run_step_us = experiment.median / round(scenario.duration / dt)
    row = {
        "controller": label,
        "torque_us": torque.median,
        "batched_torque_us": batched.median,
        "floor_us": floor_t.median,
        "torque_over_floor": torque.median / floor_t.median,
        "batched_over_floor": batched.median / floor_t.median,
        "aba_us": aba.median,
        "rk4_step_us": step.median,
        "batched_step_us": batched_step.median,
        "mj_step_us": mj_us,
        "step_over_mj_step": step.median / mj_us,
        "batched_step_over_mj_step": batched_step.median / mj_us,
        "batched_throughput_over_mj": mj_us / batched_step.median,
        "experiment_s": experiment.median * 1e-6,
        "run_step_us": run_step_us,
        "run_step_over_mj_step": run_step_us / mj_us,
        "build_ms": rebuilt.median * 1e-3,
        "kinematics_kernel_us": kernel.median,
        "kinematics_pinocchio_us": reference.median,
        "real_time_factor": scenario.duration / (experiment.median * 1e-6),
        "fraction_of_1khz_period": torque.median / PERIOD_US,
        "timings": [
            t.as_dict()
            for t in (torque, batched, floor_t, aba, step, batched_step, mj, experiment, rebuilt,
                      kernel, reference)
            if t is not None
        ],
    }
    return row, [t for t in (torque, batched, floor_t, step, batched_step, mj) if t is not None]
