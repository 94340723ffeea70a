"""The points of a sweep: the fields it can vary, their values, and the grids built from them.

:data:`FIELDS` names every field a sweep can vary, with its unit;
:func:`parse_vary` reads ``"param_error=-0.95:0.95:21"`` into a :class:`Vary`;
:func:`grid` (every combination) and :func:`monte_carlo` (seeded uniform draws)
turn base scenarios and varied fields into :class:`Point` objects, one scenario
each, refusing more than :data:`MAX_POINTS` before any is built.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..scenario import ALL_CONTROLLERS, Scenario, known_gains

#: Fields of a :class:`~cartesian_smc.study.scenario.Scenario` that a sweep can vary (unit).
_SCENARIO_FIELDS = {
    "dynamic_error": "relative",
    "kinematic_error": "relative",
    "period": "s",
    "noise_q": "rad",
    "noise_v": "rad/s",
    "control_dt": "s",
    "payload_mass": "kg",
    "payload_time": "s",
    "viscous": "N·m·s/rad",
    "coulomb": "N·m",
    "sign_width": "m/s",
}
#: Gains that a sweep can vary, one value for every axis (unit).
_GAIN_FIELDS = {
    "K_d": "N·m·s/rad",
    "alpha": "1/s",
    "gamma_p": "m/s²",
    "kappa": "1/s",
    "Gamma": "-",
    "t_b": "s",
}
#: Everything a sweep can vary, with its unit; ``param_error`` sets the dynamic and the
#: kinematic error together, ``q0[i]`` the initial position of joint i (rad).
FIELDS = {
    "param_error": "relative",
    **_SCENARIO_FIELDS,
    **_GAIN_FIELDS,
    "q0[0]": "rad",
    "q0[1]": "rad",
}

#: The largest sweep accepted (points); beyond it a sweep is refused before anything is built.
MAX_POINTS = 100_000


class SweepSizeError(ValueError):
    """Internal: a range with more values than :data:`MAX_POINTS`."""


@dataclass(frozen=True)
class Vary:
    """One varied field and its values."""

    field: str
    values: tuple


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its position, the values that define it, and its scenario."""

    index: int
    controller: str
    seed: int
    values: dict
    scenario: Scenario = field(repr=False)

    @cached_property
    def point_id(self) -> str:
        """Digest of the point's scenario (what makes a rerun skip it), computed once."""
        text = json.dumps(self.scenario.as_dict(), sort_keys=True)
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def parse_vary(spec: str) -> Vary:
    """Read ``"field=start:stop:count"`` (inclusive, evenly spaced) or ``"field=v1,v2,..."``.

    Raises
    ------
    ValueError
        No ``=``, an unknown field (the message lists the known ones), a
        non-numeric value, or an empty range (count < 1).
    """
    name, sep, values = spec.partition("=")
    name = name.strip()
    if not sep:
        raise ValueError(f"--vary {spec!r}: expected FIELD=START:STOP:COUNT or FIELD=V1,V2,...")
    if name not in FIELDS:
        raise ValueError(f"--vary {spec!r}: unknown field {name!r}; known: {sorted(FIELDS)}")
    try:
        if ":" in values:
            start, stop, count = values.split(":")
            count = float(count)
            if count != int(count):
                raise ValueError
            if count > MAX_POINTS:
                raise SweepSizeError(
                    f"--vary {spec!r}: {count:.0f} values is more than a sweep may hold "
                    f"({MAX_POINTS} points)"
                )
            numbers = tuple(np.linspace(float(start), float(stop), int(count)).tolist())
        else:
            numbers = tuple(float(v) for v in values.split(",") if v.strip())
    except SweepSizeError as exc:
        raise ValueError(str(exc)) from None
    except ValueError:
        raise ValueError(
            f"--vary {spec!r}: values must be numbers, as START:STOP:COUNT (COUNT an integer) "
            "or V1,V2,..."
        ) from None
    if not numbers or not all(math.isfinite(v) for v in numbers):
        raise ValueError(f"--vary {spec!r}: empty range or non-finite values; nothing to sweep")
    repeated = sorted({v for v in numbers if numbers.count(v) > 1})
    if repeated:
        raise ValueError(
            f"--vary {spec!r}: the values {repeated} appear more than once (each point would be "
            "run twice); give distinct values"
        )
    return Vary(name, numbers)


def _apply(scenario: Scenario, name: str, value: float) -> Scenario:
    """The scenario with the field ``name`` set to ``value``."""
    if name == "param_error":
        return scenario.replace(dynamic_error=value, kinematic_error=value)
    if name in _SCENARIO_FIELDS:
        return scenario.replace(**{name: value})
    if name in _GAIN_FIELDS:
        known = known_gains(scenario.controller)
        if known is not None and name not in known:
            raise ValueError(
                f"gain {name!r} does not apply to {scenario.controller}; its gains: "
                f"{sorted(known)}"
            )
        return scenario.replace(gains={name: value})
    joint = int(name[3:-1])
    from ...model.robots import PAPER_Q0

    q0 = list(scenario.q0 or (PAPER_Q0 if scenario.robot == "paper" else ()))
    if joint >= len(q0):
        raise ValueError(f"{name} needs the scenario's q0 (its robot's q0 is not given)")
    q0[joint] = value
    return scenario.replace(q0=tuple(q0))


def _bases(controllers, base: dict | None) -> list:
    """One base scenario per controller: the paper's experiment with ``base`` changes."""
    if not controllers:
        raise ValueError(f"controllers must be among {ALL_CONTROLLERS} or module:Class, got []")
    for controller in controllers:
        known_gains(controller)  # refuses an unknown one, naming it
    return [Scenario(c, name=c).replace(**(base or {})) for c in controllers]


def _point(index: int, base: Scenario, seed: int, values: dict) -> Point:
    """Point ``index``: ``base`` with the seed (of random errors and noise) and ``values``."""
    scenario = base.replace(seed=seed, noise_seed=seed)
    for name, value in values.items():
        scenario = _apply(scenario, name, value)
    return Point(index, scenario.controller, seed, values, scenario)


def grid(controllers, varies, seeds: int = 1, base: dict | None = None) -> list:
    """Every combination of the varied values, per controller and seed.

    Parameters
    ----------
    controllers : sequence of str
        Controllers to sweep (``"case1"``, ``"case2"``, ``"tbg"``).
    varies : sequence of Vary
        Fields and values; their product is the grid.
    seeds : int, optional
        Seeds 0 … seeds − 1 per grid point; a seed sets both the random
        parameter errors (with ``random_error``) and the noise.
    base : dict, optional
        Scenario fields changed for every point (e.g. ``{"random_error": True}``).
    """
    if seeds < 1:
        raise ValueError(f"seeds must be ≥ 1, got {seeds!r}")
    _check_size(len(controllers) * seeds * math.prod(len(v.values) for v in varies))
    combos = [{}]
    for vary in varies:
        combos = [{**c, vary.field: v} for c in combos for v in vary.values]
    points = []
    for scenario in _bases(controllers, base):
        for values in combos:
            for seed in range(seeds):
                points.append(_point(len(points), scenario, seed, values))
    return points


def monte_carlo(controllers, ranges: dict, samples: int, seed: int = 0, base=None) -> list:
    """``samples`` points per controller, each field drawn uniformly from its range.

    Parameters
    ----------
    ranges : dict
        ``{field: (low, high)}`` for fields of :data:`FIELDS`.
    samples : int
        Points per controller.
    seed : int, optional
        Seed of the draw (and, point by point, of the random errors and noise).
    """
    unknown = set(ranges) - set(FIELDS)
    if unknown:
        raise ValueError(f"unknown fields {sorted(unknown)}; known: {sorted(FIELDS)}")
    if samples < 1:
        raise ValueError(f"samples must be ≥ 1, got {samples!r}")
    _check_size(len(controllers) * samples)
    rng = np.random.default_rng(seed)
    points = []
    for scenario in _bases(controllers, base):
        for k in range(samples):
            values = {f: float(rng.uniform(lo, hi)) for f, (lo, hi) in ranges.items()}
            points.append(_point(len(points), scenario, seed + k, values))
    return points


def _check_size(points: int) -> None:
    """Refuse a sweep of more than :data:`MAX_POINTS` points, before building it."""
    if points > MAX_POINTS:
        raise ValueError(
            f"the sweep would have {points} points, more than the {MAX_POINTS} accepted "
            "(each point is a full simulation); use fewer values, seeds or samples, or split it"
        )


def concatenate(*sweeps) -> list:
    """Several point lists as one sweep (indices renumbered in order)."""
    points = [p for s in sweeps for p in s]
    return [replace(p, index=i) for i, p in enumerate(points)]
