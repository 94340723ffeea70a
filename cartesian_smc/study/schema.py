"""The declared schema of a scenario's settings: strict types, stated bounds, field paths.

:func:`check_scenario` validates the settings of a
:class:`~cartesian_smc.study.scenario.Scenario` (a TOML or JSON file's table,
or :meth:`Scenario.as_dict`) against the pydantic models of the schema before anything
is built.  Types are strict: ``"false"`` is not a boolean, ``true`` is not a
number, ``"12"`` is not a list; a key the schema does not declare is refused.
An error names the field's path and the value::

    trajectory.radius: expected a number, got [0.1]

What each setting may hold (SI units; "vector" is a list of numbers):

=================================== ===================================================
setting                             accepted
=================================== ===================================================
controller, robot, frame, name      text of at most 64, 4096, 200, 200 characters
task, sign, gravity                 one of their names (``""``: the default)
dt                                  :data:`~cartesian_smc.sim.simulator.MIN_DT` = 1 µs
                                    ≤ dt ≤ 1 s
duration                            0 < duration ≤ 10⁶ s, a whole number of steps and
                                    at most :data:`~cartesian_smc.sim.simulator.MAX_STEPS`
period, the periods and durations  0 < T ≤ :data:`MAX_TIME` = 10⁶ s
of trajectory and orientation
payload_time; control_dt            0 ≤ t ≤ 10⁶ s; null or 1 µs ≤ T ≤ 10⁶ s
dynamic_error, kinematic_error      −1 < e ≤ :data:`MAX_RELATIVE_ERROR` = 10
seed, noise_seed                    integers 0 ≤ seed < 2⁶⁴
q0, v0                              vectors of at most :data:`MAX_JOINTS` = 64 entries,
                                    |q| ≤ 10³ rad, |v| ≤ 10³ rad/s
offset; start_offset                3 entries; at most 6; |x| ≤ :data:`MAX_LENGTH` = 10³ m
center, end, start, displacement    2 or 3 entries, |x| ≤ 10³ m
radius, size                        0 < r ≤ 10³ m
normal, axis, rotation              3 entries, |x| ≤ 10³
amplitude, phase                    |a| ≤ 10³ rad
sign_width                          0 < w ≤ 10³ m/s
gains                               at most 16 names, each a number, a vector of at
                                    most 64 or a square matrix of at most 64 rows,
                                    |g| ≤ :data:`MAX_GAIN` = 10⁹ (or a mode's name of
                                    at most 32 characters)
noise_q; noise_v                    0 ≤ σ ≤ 10 rad; 0 ≤ σ ≤ 10³ rad/s
payload_mass                        0 ≤ m ≤ 10⁴ kg
viscous, coulomb                    a number or a vector of at most 64, 0 ≤ F ≤ 10⁶
saturate, random_error              true or false
lock                                at most 64 texts "JOINT" or "JOINT=VALUE", each of
                                    at most :data:`MAX_NAME` + 32 characters
=================================== ===================================================

Every number is finite.  Which gain names a controller takes, which robot
exists and whether the path is reachable are checked when the scenario is
built; the schema bounds what can be read.

The field types and bounds are declared in :mod:`.schema_fields`, the
trajectory table in :mod:`.schema_trajectory`, the messages in
:mod:`.schema_messages`.  A scenario file's size and nesting are bounded
before it is parsed (:mod:`cartesian_smc.study.scenario_file`).
"""

from __future__ import annotations

import dataclasses
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BeforeValidator, Field, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from ..errors import SettingError
from ..model.robots import GRAVITIES
from ..sim.simulator import MAX_STEPS, MIN_DT, check_timing
from .schema_fields import (
    MAX_GAIN,
    MAX_JOINTS,
    MAX_LENGTH,
    MAX_NAME,
    MAX_RELATIVE_ERROR,
    MAX_TIME,
    Table,
    number,
    scalar_or_vector,
    text,
    vector,
)
from .schema_messages import field_path, reason
from .schema_trajectory import ORIENTATIONS, TAGS, TRAJECTORIES, Trajectory

__all__ = [
    "check_scenario",
    "plain",
    "TRAJECTORIES",
    "ORIENTATIONS",
    "ScenarioSettings",
    "MIN_DT",
    "MAX_TIME",
    "MAX_LENGTH",
    "MAX_JOINTS",
    "MAX_GAIN",
    "MAX_RELATIVE_ERROR",
    "MAX_NAME",
]

_Length = number(-MAX_LENGTH, MAX_LENGTH)
_Time = number(0.0, MAX_TIME, gt=True)
_Seed = Annotated[int, Field(strict=True, ge=0, lt=2**64)]


def _none_or_three(value):
    """An offset is 3 numbers (m), or none (the robot's default)."""
    if len(value) not in (0, 3):
        raise PydanticCustomError("three", "expected 3 numbers (m) or none")
    return value


def _empty_is_default(value):
    """``{}`` (the default trajectory, as :meth:`Scenario.as_dict` writes it) as None."""
    if value is None:
        raise PydanticCustomError("model_type", "expected a table of settings")
    return None if isinstance(value, dict) and not value else value


class _Conditions(Table):
    noise_q: number(0.0, 10.0) = 0.0
    noise_v: number(0.0, 1e3) = 0.0
    noise_seed: _Seed = 0
    saturate: bool = False
    control_dt: number(MIN_DT, MAX_TIME) | None = None
    payload_mass: number(0.0, 1e4) = 0.0
    payload_time: number(0.0, MAX_TIME) = 0.0
    viscous: scalar_or_vector("N·m·s/rad per joint", 0.0, 1e6) = 0.0
    coulomb: scalar_or_vector("N·m per joint", 0.0, 1e6) = 0.0


class ScenarioSettings(Table):
    """The settings of one scenario (see the module docstring for the bounds)."""

    controller: text(MAX_NAME)
    gains: Annotated[
        dict[text(64), scalar_or_vector("a gain", -MAX_GAIN, MAX_GAIN, words=True)],
        Field(strict=True, max_length=16),
    ] = {}
    robot: Annotated[str, Field(strict=True, min_length=1, max_length=4096)] = "paper"
    frame: text(MAX_NAME) = ""
    offset: Annotated[vector(_Length, 0, 3), AfterValidator(_none_or_three)] = []
    task: Literal["", "position", "pose", "planar_pose"] = ""
    lock: vector(text(MAX_NAME + 32)) = []
    trajectory: Annotated[Trajectory | None, BeforeValidator(_empty_is_default)] = None
    start_offset: vector(_Length, 0, 6) = []
    dynamic_error: number(-1.0, MAX_RELATIVE_ERROR, gt=True) = 0.95
    kinematic_error: number(-1.0, MAX_RELATIVE_ERROR, gt=True) = 0.95
    random_error: bool = False
    seed: _Seed = 0
    gravity: Literal[("",) + tuple(GRAVITIES)] = ""
    period: _Time = 3.0
    q0: vector(number(-1e3, 1e3)) = []
    v0: vector(number(-1e3, 1e3)) = []
    dt: number(MIN_DT, 1.0) = 1e-3
    duration: _Time = 3.0
    sign: Literal["exact", "smooth"] = "exact"
    sign_width: number(0.0, 1e3, gt=True) = 1e-3
    name: text(MAX_NAME) = ""
    conditions: _Conditions = _Conditions()

    @model_validator(mode="after")
    def _whole_steps(self):
        try:
            check_timing(self.dt, self.duration, MAX_STEPS)
        except ValueError as exc:
            raise PydanticCustomError("timing", "{reason}", {"reason": str(exc)}) from None
        return self


def plain(value):
    """``value`` as a file would hold it: tuples and arrays as lists, NumPy scalars as Python's.

    A dataclass (a :class:`~cartesian_smc.sim.conditions.Conditions`, a scenario)
    becomes the dict of its fields; anything else is left as it is, for the
    schema to judge.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def check_scenario(settings, where: str = "scenario") -> ScenarioSettings:
    """Validate a scenario's settings against the schema; return them as the model.

    Parameters
    ----------
    settings : dict
        A scenario's table (a TOML or JSON file, :meth:`Scenario.as_dict`).
    where : str
        What to name in the message (a file).

    Raises
    ------
    SettingError
        A ``ValueError`` of one line, ``WHERE: PATH: what was expected, got VALUE``,
        for the first refused setting (and how many more were refused); its
        ``path`` holds the setting's keys.
    """
    try:
        return ScenarioSettings.model_validate(settings)
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        first = errors[0]
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        loc = ("duration",) if first["type"] == "timing" else first["loc"]
        path = tuple(k for k, p in zip(loc, (None, *loc)[: len(loc)], strict=True)
                     if not (k in TAGS and p in ("trajectory", "orientation")))
        if first["type"] == "unknown_keys":
            path += (first["ctx"]["key"],)
        elif first["type"].startswith("union_tag"):
            path += ("kind",)
        why = first["msg"] if first["type"] == "unknown_keys" else reason(first)
        if len(path) == 1 and path[0] in _Conditions.model_fields:
            why = "a condition: give it in the [conditions] table"
        raise SettingError(f"{where}: {field_path(path)}: {why}{more}", path) from None
