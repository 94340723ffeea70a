"""The closed loop under realistic conditions, for runs advanced in lockstep.

:func:`stepper` is the batch stepper of :func:`cartesian_smc.rollouts.simulate_batch`
for runs under the conditions of :mod:`cartesian_smc.conditions` (sensor noise,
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

Each run keeps its own noise generator and held control (:class:`RunConditions`)
from step to step, whichever runs share its batch, so that a run gives the
same numbers alone and in a batch.  The runs of one batch share their control
timing (:func:`timing`).
"""

from __future__ import annotations

import numpy as np

from .conditions import Plant
from .integrators import rk4_step
from .rollouts import PlantDynamics, law_of, plus_of
from .tasks import TaskRows

__all__ = ["RunConditions", "stepper", "timing"]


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
        self.held = None  # (u, ż) of the last control sample (digital control)

    def draw(self):
        """(n_q, n_v) of one sample (rad, rad/s), each of shape (n,)."""
        c = self.conditions
        if c.noise_q == 0 and c.noise_v == 0:
            return self._zero, self._zero
        n = len(self._zero)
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
        friction = any(p._friction for p in plants)
        self._viscous = self._rows([p.viscous for p in plants]) if friction else None
        self._coulomb = self._rows([p.coulomb for p in plants]) if friction else None

    def _rows(self, values):
        return values[0] if self._single else np.array(values)

    def at(self, t: float):
        """(measure, aba) of the true robots in effect at time t (s)."""
        robots = [r.plant.at(t) for r in self._runs]
        key = tuple(id(r) for r in robots)
        if key not in self._cache:
            if self._single:
                self._cache[key] = (robots[0]._position_jacobian, robots[0]._aba)
            else:
                self._cache[key] = (TaskRows([r.task for r in robots]).measure,
                                    PlantDynamics(robots))
        return self._cache[key]

    def applied(self, U):
        """The torques the actuators deliver: U clipped at the effort limits where saturating."""
        return U if self._limit is None else np.clip(U, -self._limit, self._limit)

    def net(self, U, V):
        """U minus the joint friction F_v q̇ + F_c sgn(q̇), where there is friction."""
        if self._viscous is None:
            return U
        return U - (self._viscous * V + self._coulomb * np.sign(V))


def stepper(dt: float, runs):
    """The batch stepper of runs under realistic conditions (see the module docstring).

    Parameters
    ----------
    dt : float
        Plant step (s).
    runs : list of RunConditions
        One per run of the batch, in the order of the runs, all of one :func:`timing`.

    Returns
    -------
    callable
        ``stepper(plants, controllers, failed, rows) -> (step, sample)``, as
        :func:`cartesian_smc.rollouts.ideal`; ``rows`` are the runs still in the
        batch (indices into ``runs``).
    """
    ratio = timing(runs[0].conditions, dt)

    def build(plants, controllers, failed, rows):
        members = [runs[row] for row in rows]
        true = _Plants(members)
        law = law_of(controllers)
        plus = plus_of(plants)
        single = len(members) == 1
        nq, n = plants[0].nq, plants[0].n
        on_group = nq != n  # continuous joints: q ⊕ n_q by Pinocchio's integrate

        def noisy(Q, noise_q):
            """q ⊕ n_q per row (q itself for a row without position noise)."""
            if not on_group:
                return Q + noise_q
            rows = [
                p.integrate(q, d) if r.conditions.noise_q > 0 else q
                for p, r, q, d in zip(plants, members, np.atleast_2d(Q),
                                      np.atleast_2d(noise_q), strict=True)
            ]
            return rows[0] if single else np.array(rows)

        def keep(failures):
            for row, exc in failures.items():
                failed.setdefault(row, exc)

        def measured(measure, Q):
            """(X, J) of the rows at Q; failures noted."""
            if single:
                return measure(Q)
            X, J, failures = measure(Q)
            keep(failures)
            return X, J

        def noise():
            draws = [r.draw() for r in members]
            if single:
                return draws[0]
            return np.array([d[0] for d in draws]), np.array([d[1] for d in draws])

        def control(measure, t, S, noise_q, noise_v):
            """(U applied, Ż) from the noisy measurement of the states S."""
            Q_m, V_m = noisy(S[..., :nq], noise_q), S[..., nq : nq + n] + noise_v
            X_m, J_m = measured(measure, Q_m)
            U, Zdot, failures = law(t, Q_m, V_m, X_m, np.matvec(J_m, V_m), S[..., nq + n :])
            keep(failures)
            return true.applied(U), Zdot

        def derivative(aba, S, U, Zdot):  # (q̇, q̈, ż) in the tangent space
            Q, V = S[..., :nq], S[..., nq : nq + n]
            return np.concatenate((V, aba(Q, V, true.net(U, V)), Zdot), axis=-1)

        def truth(measure, S):
            X, J = measured(measure, S[..., :nq])
            return X, np.matvec(J, S[..., nq : nq + n])

        if ratio is None:  # continuous control: evaluated at every stage

            def step(k, t, S):
                measure, aba = true.at(t)
                noise_q, noise_v = noise()

                def f(tau, Y):
                    U, Zdot = control(measure, tau, Y, noise_q, noise_v)
                    return derivative(aba, Y, U, Zdot), U

                S_next, U = rk4_step(f, t, S, dt, plus)
                return S_next, (*truth(measure, S), U)

            def sample(k, t, S):
                measure, _ = true.at(t)
                return (*truth(measure, S), control(measure, t, S, *noise())[0])

        else:  # digital control: sampled every ``ratio`` steps, held in between

            def held(k, t, S):
                measure, aba = true.at(t)
                if k % ratio == 0:
                    U, Zdot = control(measure, t, S, *noise())
                    for b, r in enumerate(members):
                        r.held = (U, Zdot) if single else (U[b], Zdot[b])
                if single:
                    return measure, aba, *members[0].held
                return (measure, aba, np.array([r.held[0] for r in members]),
                        np.array([r.held[1] for r in members]))

            def step(k, t, S):
                measure, aba, U, Zdot = held(k, t, S)
                S_next = rk4_step(
                    lambda tau, Y: (derivative(aba, Y, U, Zdot), None), t, S, dt, plus
                )[0]
                return S_next, (*truth(measure, S), U)

            def sample(k, t, S):
                measure, _, U, _ = held(k, t, S)
                return (*truth(measure, S), U)

        if not single:
            return step, sample
        return _one_row(step, sample, failed, plants[0])

    return build


def _one_row(step, sample, failed, plant):
    """A single run's step and sample (unbatched inside) as batches of one row.

    A failure of the run (a singular Ĵ, say) is noted in ``failed`` and the step
    returns NaN, as :func:`cartesian_smc.rollouts.loop` does for a single run.
    """

    def nan_outputs():
        m, n = plant.m, plant.n
        return np.full((1, m), np.nan), np.full((1, m), np.nan), np.full((1, n), np.nan)

    def one_step(k, t, S):
        try:
            s_next, outputs = step(k, t, S[0])
        except Exception as exc:  # noqa: BLE001 - the run stops with its error
            failed.setdefault(0, exc)
            return np.full(S.shape, np.nan), nan_outputs()
        return s_next[None], tuple(o[None] for o in outputs)

    def one_sample(k, t, S):
        try:
            outputs = sample(k, t, S[0])
        except Exception as exc:  # noqa: BLE001 - the run stops with its error
            failed.setdefault(0, exc)
            return nan_outputs()
        return tuple(o[None] for o in outputs)

    return one_step, one_sample
