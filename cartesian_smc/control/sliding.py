"""Case 2: the model-free second-order sliding-mode controller of Theorem 2.

With Δx = x − x_d, Δẋ = ẋ − ẋ_d (x and ẋ measured):

* S_x = Δẋ + α₂ Δx                                   (13)
* S_d = S_x(t₀) e^{−κ (t − t₀)},  S_e = S_x − S_d     (13)
* σ̇ = sgn(S_e)                                       (13)
* Ẋ_r2 = ẋ_d − α₂ Δx + S_d − γ_p σ                    (13)
* Ŝ_r2 = q̇ − Ĵ⁻¹ Ẋ_r2                                (12), (14)
* u = −K_d2 Ŝ_r2                                     (17)

It is handed only the measurements, the trajectory and the *estimated*
robot, of which it uses Ĵ alone: it cannot reach the true robot's
parameters.  State z = (σ, S_x(t₀)), shape (2m,); the second half is
constant, kept in the state so that the controller stays immutable.
S_e(t₀) = 0 by construction.

The law is compiled (:mod:`.sliding_kernels`), one implementation for every
row of a batch, a single run being a batch of one: the estimate's Ĵ, eqs.
(13), the checked LU solve q̇_r = Ĵ⁻¹ Ẋ_r2 of (12)/(14) and (17).  The
ideal closed loop steps it stage by stage (:meth:`_SlidingLaw.stages`: one
compiled call per RK4 stage measures the plants and evaluates the law,
Pinocchio's ABA between two calls); the other loops call
:func:`~.sliding_kernels.sliding_law`, and so does ``torque`` but for built-in
references, a square Ĵ and sgn or tanh: one compiled call then evaluates the
references and the law (:func:`~.torque_kernels.sliding_torque`, the same row
functions).  At t = t₀ = 0, S_e = 0 exactly.  A
sign function other than :class:`ExactSign` and :class:`SmoothSign` is
applied to the kernel's S_e (and such rows take the Python loop).

A redundant arm (m < n), or a damped inverse, takes Ĵ^# Ẋ_r2 + N q̇₀ for
Ĵ⁻¹ Ẋ_r2 ((N3) of :mod:`.nullspace`, unweighted: the law knows no inertia)
from the kernel's Ẋ_r2 and Ĵ, with the same row functions in the stages;
Theorem 2 does not cover it.
"""

from __future__ import annotations

import functools

import numpy as np

from ..model.tasks import TaskRows
from ..numerics.batching import ExactRepr, Latest, compiled_row, sample, shared, stack
from ..numerics.generalised import refusal as rank_refusal
from ..numerics.kernels.stages import carve, stage_constants
from .base import Controller
from .gain_space import Gain
from .gains import check_schedule, damping_gain, diagonal_gain, positive_scalar
from .nullspace import NullSpaceRows, redundancy_for, reference_velocity
from .sliding_kernels import (
    DONE,
    UNDECIDED,
    damping_rows,
    null_rows,
    sliding_law,
    sliding_stage,
    surfaces,
    undecided_jacobians,
)
from .stage_rows import reference_table, row_failures
from .tbg import ConstantGain, TimeBaseGenerator
from .torque_kernels import out_size, sliding_torque, torque_constants

__all__ = ["ExactSign", "SmoothSign", "SlidingModeCartesian", "sliding_law", "surfaces"]

class ExactSign(ExactRepr):
    """sgn(s), as in the paper (sgn(0) = 0)."""

    #: The kernel's sign: width 0 is sgn.
    width = 0.0

    def __call__(self, s):
        return np.sign(s)

    def __repr__(self) -> str:
        return "ExactSign()"


class SmoothSign(ExactRepr):
    """tanh(s / w), a smooth sign with boundary-layer width w (same unit as s, m/s).

    Parameters
    ----------
    width : float
        Boundary-layer width w > 0.
    """

    def __init__(self, width: float):
        self.width = positive_scalar("sign width", width)

    def __call__(self, s):
        return np.tanh(s / self.width)

    def __repr__(self) -> str:
        return f"SmoothSign({self.width})"


class _SlidingLaw:
    """Eqs. (12), (13) and (17) for B controllers at once (rows may differ in every gain)."""

    def __init__(self, controllers):
        self._estimates = estimates = [c.estimate for c in controllers]
        self._reference = shared([c.trajectory for c in controllers])
        self._alpha = shared([c.alpha for c in controllers])
        self._minus_K_d, self._full = _damping_rows(controllers)
        self._rcond_min = stack(estimates, "rcond_min")
        self._m, self._n = estimates[0].m, estimates[0].n
        signs = [c.sign for c in controllers]
        widths = [getattr(s, "width", np.nan) for s in signs]
        #: rows whose sign is neither sgn nor tanh: applied to the kernel's S_e in Python
        self._custom = [(b, s) for b, s in enumerate(signs)
                        if type(s) not in (ExactSign, SmoothSign)]  # a subclass: its own
        self._gains = np.array(
            [[*c.gamma_p, c.kappa, w if np.isfinite(w) else 0.0, e.rcond_min]
             for c, w, e in zip(controllers, widths, estimates, strict=True)]
        )
        self._null = NullSpaceRows.of(controllers, estimates)
        # RK4's second and third stages share a time, and a step's first stage is the
        # previous step's last: the last time's values are kept
        self._at = Latest(self._references_at)
        self._tasks = TaskRows([e.task for e in estimates])
        self._groups = [
            (None if len(self._tasks.groups) == 1 else rows, self._gains[rows],
             self._minus_K_d[rows], arguments)
            for rows, arguments in self._tasks.groups
        ]

    def _references_at(self, t):
        """(x_d, ẋ_d, α₂) at t, each (B, m) or (1, m) (:attr:`_at` keeps the last time's)."""
        m = self._m
        x_d, xdot_d, _ = self._reference(t)
        return x_d.reshape(-1, m), xdot_d.reshape(-1, m), self._alpha(t).reshape(-1, m)

    def references(self, times):
        """(x_d, ẋ_d, α₂) at each of ``times`` (s, shape (N,)): the table of :meth:`stages`.

        Sampled at once (:func:`~cartesian_smc.numerics.batching.sample`: vectorised for
        the built-in trajectories and schedules, one call per time for one's own), with
        :meth:`_references_at`'s values.

        Returns
        -------
        ndarray, shape (N, 3, R, m)
            Per time x_d (m), ẋ_d (m/s) and α₂ (1/s), each (R, m): R = 1 when the rows
            share the trajectory and the schedule, else B.
        """
        x_d, xdot_d, _ = sample(self._reference, times)
        return reference_table(self._m, len(times), x_d, xdot_d, sample(self._alpha, times))

    def _kernel(self, t, Q, V, X, Xdot, Z):
        """:func:`sliding_law`'s buffer for every row: one call per task group."""
        m = self._m
        x_d, xdot_d, alpha = self._at(t)
        square = self._null is None
        if len(self._groups) == 1:
            return sliding_law(t, Q, V, X, Xdot, Z, x_d, xdot_d, alpha, self._gains,
                               self._minus_K_d, self._full, square, *self._groups[0][3])
        B, n = len(Q), self._n
        sizes = (2 * m, m, m, n, n, m * n, 2)
        out = np.empty(B * sum(sizes))
        for rows, gains, minus_K_d, arguments in self._groups:
            def pick(a, rows=rows):
                return a if len(a) == 1 else np.ascontiguousarray(a[rows])

            part = sliding_law(t, pick(Q), pick(V), pick(X), pick(Xdot), pick(Z), pick(x_d),
                               pick(xdot_d), pick(alpha), gains, minus_K_d, self._full, square,
                               *arguments)
            start, k = 0, len(rows)
            for size in sizes:  # each block of the group's buffer into its rows of the batch's
                block = out[start * B : (start + size) * B].reshape(B, size)
                block[rows] = part[start * k : (start + size) * k].reshape(k, size)
                start += size
        return out

    def __call__(self, t, Q, V, X, Xdot, Z):
        one = Q.ndim == 1
        if one:  # a single run: a batch of one
            Q, V, X, Xdot, Z = Q[None], V[None], X[None], Xdot[None], Z[None]
        Q, V, Z = (np.ascontiguousarray(a) for a in (Q, V, Z))
        B, m, n = len(Q), self._m, self._n
        out = self._kernel(float(t), Q, V, X, Xdot, Z)
        e0, e1, e2, e3 = 2 * m * B, 3 * m * B, 4 * m * B, (4 * m + n) * B
        e4, e5 = e3 + n * B, e3 + (n + m * n) * B
        Zdot, info, J = out[:e0].reshape(B, 2 * m), out[e5:].reshape(B, 2), out[e4:e5]
        failures = {}
        if info[:, 0].any():
            failures = self._failures(Q, J.reshape(B, m, n), info)
        if self._null is None:  # (17), in the kernel
            U = out[e3:e4].reshape(B, n)
        else:  # (N3): Ĵ^# Ẋ_r2 + N q̇₀, or the damped inverse; then (17)
            v_r, solver = reference_velocity(
                self._null, J.reshape(B, m, n), Q, self._rcond_min, "Ĵ", failures,
                out[e1:e2].reshape(B, m),
            )
            failures = solver.failures
            U = damping_rows(self._minus_K_d, self._full, V, np.ascontiguousarray(v_r))
        for b, sign in self._custom:
            Zdot[b, :m] = sign(out[e0:e1].reshape(B, m)[b])  # (13): σ̇ = sgn(S_e)
        return (U[0], Zdot[0], failures) if one else (U, Zdot, failures)

    def _failures(self, Q, J, info):
        """``{row: exception}`` of the rows the kernel refused (Ĵ at Q where it was)."""
        return row_failures(self._estimates, self._rcond_min, "Ĵ", Q, J, info)

    def one_call(self, path, schedule):
        """What ``torque`` needs to call :func:`~.torque_kernels.sliding_torque` or None.

        (the kernel, this row's constants, the length of ``out``, n, n + 2m):
        a tuple unpacked at each call, cheaper than attributes or a bound
        partial.  None for a redundant or damped inverse, a sign of one's own,
        or a path or schedule without a row (``path``, ``schedule``: their
        :func:`~cartesian_smc.numerics.batching.compiled_row`) or of another dimension.
        """
        if (path is None or schedule is None or self._custom or self._null is not None
                or not path[1] == schedule[1] == self._m):
            return None
        ints, floats = self._groups[0][3]
        constants = torque_constants(path, schedule, self._gains, self._minus_K_d, self._full,
                                     ints, floats, self._estimates[0].nq)
        n, m = self._minus_K_d.shape[-1], self._m
        return sliding_torque, constants, out_size(int(ints[4]), n, m), n, n + 2 * m

    def stages(self, plants):
        """The compiled RK4 stages of these rows on their true robots, or None.

        None (the rows then take the Python loop of
        :func:`~cartesian_smc.sim.steppers.loop`) for a sign of one's own,
        joints with two coordinates (nq ≠ nv), or estimates or plants whose
        tasks are not of one kind and chain structure.  A redundant or damped
        inverse ((N3)) is in the stages; the rows whose rank bound does not
        accept Ĵ are decided by the SVD, as :class:`GeneralisedInverse`'s,
        between the stage's kernel and ABA.

        Parameters
        ----------
        plants : list of Robot
            The true robots, one per row.

        Returns
        -------
        callable or None
            ``stages(stage, t, h, S, work, table, index) -> failed``
            running :func:`~.sliding_kernels.sliding_stage` at the references
            of row ``index`` of ``table``, a table of :meth:`references`, with
            ``stages.references`` that method and ``stages.failures(Q, info)``
            the ``{row: exception}`` of the rows it refused.
        """
        plant_tasks = TaskRows([p.task for p in plants])
        if (self._custom or plants[0].nq != plants[0].n
                or len(self._groups) != 1 or len(plant_tasks.groups) != 1):
            return None
        return _sliding_stages(self, plant_tasks, plant_tasks.same_structure(self._tasks))


def _sliding_stages(law, plant_tasks, shared_scratch):
    """:func:`~.sliding_kernels.sliding_stage` of a law's rows on their plants (:meth:`stages`).

    The kernel with the batch's constants bound (``functools.partial``: a
    batch of one's stage pays for every Python call and attribute looked
    up).  With a redundant or damped inverse, the rows the kernel left
    UNDECIDED are decided by :func:`_decide` before ABA.
    """
    B, m, n = len(law._gains), law._m, law._n
    null = law._null
    if null is None:  # the exact inverse: no (N3) (sliding_stage compiled without it)
        rows = dls = None
    else:
        dls = np.broadcast_to(null.dls, (B,))
        rows = null_rows(*null.rows, dls, m)
    limits = np.broadcast_to(law._rcond_min, (B,))
    constants = stage_constants(n, law._gains, law._minus_K_d, *plant_tasks.groups[0][1],
                                *law._groups[0][3])
    kernel = functools.partial(sliding_stage, *constants, law._full, shared_scratch, rows)
    refused = {}  # the rows the SVD refused at the last stage

    def decided(stage, t, h, S, work, table, index):
        failed = kernel(stage, t, h, S, work, table, index)
        if failed:
            failed = _decide(stage, S, work, undecided_jacobians(rows, m, n), limits, dls,
                             refused)
        return failed

    def failures(Q, info):
        """``{row: exception}`` of the rows the last stage refused, at its Q."""
        if not refused:
            return law._failures(Q, None, info)
        others = info.copy()
        others[list(refused), 0] = DONE
        return {**law._failures(Q, None, others), **refused}

    stages = kernel if null is None else decided
    stages.failures, stages.references = failures, law.references
    return stages


def _decide(stage, S, work, J, limits, dls, refused):
    """The SVD's decision (:func:`rank_refusal`) on a stage's UNDECIDED rows; how many failed.

    An accepted row becomes DONE (its u is the kernel's); a refused one goes
    into ``refused`` (emptied first) and its u, in ``work``'s U and at stage 0
    in its outputs, becomes NaN before ABA.  ``J`` (B, m, n) holds the rows' Ĵ,
    ``limits`` and ``dls`` (B,) their rcond_min and λ.
    """
    refused.clear()
    B, n = S.shape[0], J.shape[2]
    _, Q, _, U, _, info, out = carve(work, B, S.shape[1], n)
    for b in np.flatnonzero(info[:, 0] == UNDECIDED).tolist():
        error = rank_refusal(J[b], Q[b], float(limits[b]), float(dls[b]), info[b, 1], "Ĵ")
        if error is None:
            info[b, 0] = DONE
            continue
        refused[b] = error
        U[b] = np.nan
        if stage == 0:
            out[b, -n:] = np.nan
    return int(np.count_nonzero(info[:, 0]))


def _damping_rows(controllers):
    """(−K_d2 of every row, (B, n, n); whether any row's K_d2 is a full matrix)."""
    gains = [c._minus_K_d for c in controllers]
    full = any(g.ndim == 2 for g in gains)
    return np.array([g if g.ndim == 2 else np.diag(g) for g in gains]), full


class SlidingModeCartesian(Controller):
    """Model-free Cartesian second-order sliding-mode controller (Case 2).

    Parameters
    ----------
    estimate : Robot
        The estimated robot; only its Jacobian Ĵ is used.
    trajectory : callable
        ``trajectory(t) -> (x_d, xdot_d, xddot_d)``.
    K_d : float or array-like, shape (n,) or (n, n)
        K_d2 (N·m·s/rad), positive definite: its diagonal (Table 2: 50, 20),
        or a full symmetric matrix (the default rule on other robots,
        :func:`~cartesian_smc.control.gain_rules.default_gains`).
    alpha : float, array-like of shape (m,), or callable
        α₂ (1/s): a constant diagonal gain, or a schedule ``alpha(t) -> (m,)``
        such as :class:`~cartesian_smc.control.TimeBaseGenerator`.
        Table 2: 30, 30.
    gamma_p : float or array-like, shape (m,)
        Diagonal of γ_p (m/s²), ≥ 0.  Table 2: 0.01, 0.01.
    kappa : float
        κ (1/s), > 0, the decay rate of S_d.  Table 2 (column "k_p"): 20.
    sign : callable, optional
        The sign function; default :class:`ExactSign`.
    redundancy : Redundancy or dict, optional
        Generalised inverse, null-space posture and damped least squares
        (:mod:`.nullspace`); default: for a redundant robot (m < n) its
        posture at the default gains, for a square one none (the exact inverse).
    """

    Law = _SlidingLaw
    gain_space = (
        Gain("K_d", 1.0, 300.0, scale="joint", unit="1/s"),
        Gain("alpha", 1.0, 100.0, unit="1/s"),
        Gain("gamma_p", 1e-3, 100.0, unit="m/s²"),
        Gain("kappa", 1.0, 100.0, unit="1/s"),
    )
    knows = "estimated kinematics (Ĵ only); no dynamics; measures q, q̇, x, ẋ"

    def __init__(
        self, estimate, trajectory, K_d, alpha, gamma_p, kappa, sign=None, redundancy=None
    ):
        self.estimate, self.trajectory = estimate, trajectory
        self.redundancy = redundancy_for(estimate, redundancy)
        m = estimate.m
        self.K_d = damping_gain("K_d", K_d, estimate.n)
        self.alpha = alpha if callable(alpha) else ConstantGain(alpha, m)
        # ≥ 0: the TBG term alone (after="switch") vanishes at t = 0 (ζ̇(0) = 0, eq. 32)
        check_schedule("alpha", self.alpha, m, (0.0,), allow_zero=True)
        #: "tbg" when α₂ is shaped by a time base generator, else "case2".
        self.name = "tbg" if isinstance(alpha, TimeBaseGenerator) else "case2"
        self.gamma_p = diagonal_gain("gamma_p", gamma_p, m, allow_zero=True)
        self.kappa = positive_scalar("kappa", kappa)
        self.sign = sign or ExactSign()
        self._minus_K_d = -self.K_d
        self.n_state = 2 * m
        self.state_labels = [f"sigma[{i}]" for i in range(m)] + [f"S_x0[{i}]" for i in range(m)]
        self._law = self.batch([self])
        self._one_call = self._law.one_call(compiled_row(trajectory), compiled_row(self.alpha))

    def torque(self, t, q, v, x, xdot, z):
        """u (N·m, shape (n,)) and ż (shape (2m,)) at time t (s).

        One compiled call (:meth:`_SlidingLaw.one_call`) where it applies,
        else the batched law with one row; raises what the row failed with (a
        singular Ĵ, say: a call the kernel refuses is made again by the law,
        and an argument of another length is refused by
        :meth:`Controller.torque`'s check).  u and ż are views of a new array
        of their own (with the call's scratch), never overwritten by a later
        call.  The compiled call takes float64 arrays (another dtype or a
        list compiles or takes the checked path).
        """
        one_call = self._one_call
        if one_call is not None:
            kernel, constants, size, n, k = one_call
            out = np.empty(size)
            if not kernel(constants, t, q, v, x, xdot, z, out):  # DONE is 0.0
                return out[:n], out[n:k]
        return Controller.torque(self, t, q, v, x, xdot, z)

    def initial_state(self, q, v, x, xdot) -> np.ndarray:
        """z(0) = (σ(0) = 0, S_x(t₀)), shape (2m,)."""
        x_d, xdot_d, _ = self.trajectory(0.0)
        S_x0 = xdot - xdot_d + self.alpha(0.0) * (x - x_d)
        return np.concatenate([np.zeros_like(S_x0), S_x0])

    def sliding_surface(self, t, x, xdot, z) -> np.ndarray:
        """S_e = S_x − S_d of eq. (13) at one time, shape (m,)."""
        x_d, xdot_d, _ = self.trajectory(t)
        rows = (np.atleast_2d(np.asarray(a, dtype=float)) for a in
                (x, xdot, z, x_d, xdot_d, self.alpha(t)))
        return surfaces(np.array([float(t)]), *rows, np.array([self.kappa]))[0]

    def sliding_error(self, result) -> np.ndarray:
        """S_e over a recorded run, shape (N, m): zero while the sliding mode holds."""
        # copies: writable arrays whatever the result's, so that the kernel compiles once
        t = np.array(result.t, dtype=float)
        references = [self.trajectory(tk)[:2] for tk in t]
        x_d = np.array([r[0] for r in references], dtype=float)
        xdot_d = np.array([r[1] for r in references], dtype=float)
        alpha = np.array([self.alpha(tk) for tk in t], dtype=float)
        kappa = np.full(len(t), self.kappa)
        rows = (np.array(a, dtype=float) for a in (result.x, result.xdot, result.z))
        return surfaces(t, *rows, x_d, xdot_d, alpha, kappa)
