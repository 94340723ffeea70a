"""The closed loop under realistic conditions, for runs advanced in lockstep.

:func:`stepper` is the batch stepper of :func:`cartesian_smc.sim.rollouts.simulate_batch`
for runs under the conditions of :mod:`cartesian_smc.sim.conditions` (sensor noise,
torque saturation, a digital controller with zero-order hold, a payload
change, joint friction); a single run is a batch of one.  Per run and step:

* the true robot in effect is the one at the step's start (with the payload
  from its time on);
* the controller sees x = f(q ⊕ n_q), ẋ = J(q ⊕ n_q)(q̇ + n_v) of that robot (⊕ is
  + for revolute and prismatic joints, Pinocchio's ``integrate`` where q lives
  on a group: continuous joints),
  the noise drawn once per step (continuous control: the four RK4 stages see
  the same noise) or once per control sample (digital control: u and ż are
  computed at the sample and held for ``control_dt / dt`` steps);
* the actuators deliver u clipped at the effort limits (``saturate``); the
  friction τ_f = F_v q̇ + F_c sgn(q̇) is subtracted in the true plant, whose ABA
  gives q̈;
* the recorded x, ẋ are the true ones at the step's start.

Under saturation alone a law with compiled stages (Case 2's, the TBG's, Case 1's) is
stepped by :func:`~cartesian_smc.sim.steppers.staged`, u clipped at the limits
before ABA and recorded clipped: the same loop, to rounding.

Each run keeps its own noise generator and held control (:class:`RunConditions`)
from step to step, whichever runs share its batch, so that a run gives the
same numbers alone and in a batch.  The runs of one batch share their control
timing (:func:`timing`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..control.protocol import n_state
from ..model.tasks import TaskRows
from ..numerics.integrators import rk4_step
from .conditions import Plant
from .steppers import PlantDynamics, law_of, note, one_row, plus_of, staged

__all__ = ["RunConditions", "stepper", "timing", "saturated_only"]


def timing(conditions, dt: float):
    """What runs must share to share a batch: None (continuous control) or steps per sample."""
    return None if conditions.control_dt is None else conditions.samples_per_control(dt)


class RunConditions:
    """One run's true plant under its conditions, its noise generator and its held control.

    Parameters
    ----------
    robot : Robot
        The true robot.
    conditions : Conditions
        The run's conditions.

    Raises
    ------
    ValueError
        Conditions the robot cannot meet (saturation without effort limits).
    """

    def __init__(self, robot, conditions):
        self.plant = Plant(robot, conditions)
        self.conditions = conditions
        self._rng = np.random.default_rng(conditions.noise_seed)
        self._zero = np.zeros(robot.n)
        self.noisy = conditions.noise_q > 0 or conditions.noise_v > 0
        self.held = None  # (u, ż) of the last control sample (digital control)

    def draw(self):
        """(n_q, n_v) of one sample (rad, rad/s), each of shape (n,); zero without noise."""
        if not self.noisy:
            return self._zero, self._zero
        c, n = self.conditions, len(self._zero)
        return self._rng.normal(0.0, c.noise_q, n), self._rng.normal(0.0, c.noise_v, n)


class _Plants:
    """The rows' true robots: their task measurement and ABA at a time, actuation, friction.

    For a single run, everything is unbatched.
    """

    def __init__(self, runs):
        self._runs = runs
        self._cache = {}
        self._single = len(runs) == 1
        plants = [r.plant for r in runs]
        n = plants[0].robot.n
        limits = [p.limit for p in plants]
        self._limit = (
            None
            if all(lim is None for lim in limits)
            else self._rows([np.full(n, np.inf) if lim is None else lim for lim in limits])
        )
        self._low = None if self._limit is None else -self._limit
        # no payload in any run: the true robots never change (one entry, no look-up per step)
        self._fixed = all(r.plant.loaded is r.plant.robot for r in runs)
        friction = any(p._friction for p in plants)
        self._viscous = self._rows([p.viscous for p in plants]) if friction else None
        self._coulomb = self._rows([p.coulomb for p in plants]) if friction else None

    def _rows(self, values):
        return values[0] if self._single else np.array(values)

    def at(self, t: float):
        """(measure, aba) of the true robots in effect at time t (s)."""
        if self._fixed and self._cache:
            return next(iter(self._cache.values()))
        robots = [r.plant.at(t) for r in self._runs]
        key = tuple(id(r) for r in robots)
        if key not in self._cache:
            if self._single:
                self._cache[key] = (robots[0]._position_jacobian, robots[0]._aba)
            else:
                self._cache[key] = (TaskRows([r.task for r in robots]).measure,
                                    PlantDynamics(robots))
        return self._cache[key]

    @property
    def limit(self):
        """The rows' effort limits ((n,) for a single run, else (B, n)), or None."""
        return self._limit

    def applied(self, U):
        """The torques the actuators deliver: U clipped at the effort limits where saturating."""
        if self._limit is None:
            return U
        return np.minimum(np.maximum(U, self._low), self._limit)  # np.clip's values, cheaper

    def net(self, U, V):
        """U minus the joint friction F_v q̇ + F_c sgn(q̇), where there is friction."""
        if self._viscous is None:
            return U
        return U - (self._viscous * V + self._coulomb * np.sign(V))


def stepper(dt: float, runs, steps: int | None = None):
    """The batch stepper of runs under realistic conditions (see the module docstring).

    Parameters
    ----------
    dt : float
        Plant step (s).
    runs : list of RunConditions
        One per run of the batch, in the order of the runs, all of one :func:`timing`.
    steps : int, optional
        The runs' number of steps: the compiled stages' references stop at its end
        (:func:`~cartesian_smc.sim.steppers.staged`).

    Returns
    -------
    callable
        ``stepper(plants, controllers, failed, rows) -> (step, sample)``, as
        :func:`cartesian_smc.sim.steppers.ideal`; ``rows`` are the runs still in the
        batch (indices into ``runs``).
    """
    ratio = timing(runs[0].conditions, dt)
    compiled = all(saturated_only(r.conditions) for r in runs)

    def build(plants, controllers, failed, rows):
        members = [runs[row] for row in rows]
        true = _Plants(members)
        law = law_of(controllers)
        stages = law.stages(plants) if compiled and hasattr(law, "stages") else None
        if stages is not None:  # the ideal loop's compiled stages, u clipped before ABA
            width = plants[0].nq + plants[0].n + n_state(controllers[0])
            return staged(stages, plants, width, dt, failed, limit=true.limit, steps=steps)
        plus = plus_of(plants)
        single = len(members) == 1
        nq, n = plants[0].nq, plants[0].n
        noisy_rows = any(r.noisy for r in members)
        # without position noise the first stage measures at q itself: that is the truth
        exact_q = not any(r.conditions.noise_q > 0 for r in members)
        integrates = nq != n  # continuous joints: q ⊕ n_q by Pinocchio's integrate
        held = (  # the rows' held (U, Ż) under digital control, re-stacked when rows leave
            None if members[0].held is None
            else _stack([r.held for r in members], single)
        )

        def noise():
            """(N_q, N_v) of the rows for one sample; zero without noise (no draw)."""
            if not noisy_rows:
                return 0.0, 0.0
            draws = [r.draw() for r in members]
            return _stack(draws, single)

        def noisy(Q, noise_q):
            """q ⊕ n_q per row."""
            if exact_q:
                return Q
            if not integrates:
                return Q + noise_q
            out = [
                p.integrate(q, d) if r.conditions.noise_q > 0 else q
                for p, r, q, d in zip(plants, members, np.atleast_2d(Q),
                                      np.atleast_2d(noise_q), strict=True)
            ]
            return out[0] if single else np.array(out)

        def measured(measure, Q):
            """(X, J) of the rows at Q; failures noted."""
            if single:
                return measure(Q)
            X, J, failures = measure(Q)
            note(failed, failures)
            return X, J

        def control(measure, t, S, noise_q, noise_v):
            """(U applied, Ż, (X_m, J_m)) from the noisy measurement of the states S."""
            V = S[..., nq : nq + n]
            Q_m, V_m = noisy(S[..., :nq], noise_q), V + noise_v if noisy_rows else V
            X_m, J_m = measured(measure, Q_m)
            U, Zdot, failures = law(t, Q_m, V_m, X_m, np.matvec(J_m, V_m), S[..., nq + n :])
            note(failed, failures)
            return true.applied(U), Zdot, (X_m, J_m)

        def derivative(aba, S, U, Zdot):  # (q̇, q̈, ż) in the tangent space
            Q, V = S[..., :nq], S[..., nq : nq + n]
            return np.concatenate((V, aba(Q, V, true.net(U, V)), Zdot), axis=-1)

        def truth(measure, S, at_q=None):
            """(X, Ẋ) of the true states S; ``at_q``: (X, J) already measured at their q."""
            X, J = at_q if at_q is not None and exact_q else measured(measure, S[..., :nq])
            return X, np.matvec(J, S[..., nq : nq + n])

        if ratio is None:  # continuous control: evaluated at every stage

            def step(k, t, S):
                measure, aba = true.at(t)
                noise_q, noise_v = noise()

                def f(tau, Y):
                    U, Zdot, at_q = control(measure, tau, Y, noise_q, noise_v)
                    return derivative(aba, Y, U, Zdot), (U, at_q)

                S_next, (U, at_q) = rk4_step(f, t, S, dt, plus)
                return S_next, (*truth(measure, S, at_q), U)

            def sample(k, t, S):
                measure, _ = true.at(t)
                U, _, at_q = control(measure, t, S, *noise())
                return (*truth(measure, S, at_q), U)

        else:  # digital control: sampled every ``ratio`` steps, held in between

            def hold(k, t, S):
                """(measure, aba, U, Ż, at_q) with the held control; a new sample every ratio."""
                nonlocal held
                measure, aba = true.at(t)
                at_q = None
                if k % ratio == 0:
                    U, Zdot, at_q = control(measure, t, S, *noise())
                    held = (U, Zdot)
                    for b, r in enumerate(members):  # kept per run, should rows leave
                        r.held = held if single else (U[b], Zdot[b])
                return measure, aba, *held, at_q

            def step(k, t, S):
                measure, aba, U, Zdot, at_q = hold(k, t, S)
                S_next = rk4_step(
                    lambda tau, Y: (derivative(aba, Y, U, Zdot), None), t, S, dt, plus
                )[0]
                return S_next, (*truth(measure, S, at_q), U)

            def sample(k, t, S):
                measure, _, U, _, at_q = hold(k, t, S)
                return (*truth(measure, S, at_q), U)

        return (step, sample) if not single else one_row(step, sample, failed, plants[0])

    return build


def saturated_only(conditions) -> bool:
    """Whether saturation is a run's only condition (then a law's compiled stages serve).

    Runs share a batch only when this agrees
    (:func:`~cartesian_smc.sim.simulator.simulate_many`), so that a run takes the
    same path alone and in any batch.
    """
    return conditions.saturate and replace(conditions, saturate=False).ideal


def _stack(pairs, single: bool):
    """Per-row pairs (a, b) as (A, B) stacked along the rows; the one pair for a single run."""
    if single:
        return pairs[0]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
