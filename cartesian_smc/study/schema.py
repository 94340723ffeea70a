"""The declared schema of a scenario's settings: strict types, stated bounds, field paths.

:func:`check_scenario` validates the settings of a
:class:`~cartesian_smc.study.scenario.Scenario` (a TOML or JSON file's table,
or :meth:`Scenario.as_dict`) against the pydantic models below before anything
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

A scenario file's size and nesting are bounded before it is parsed
(:mod:`cartesian_smc.study.scenario_file`).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PlainValidator,
    ValidationError,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ..errors import SettingError, format_value
from ..model.robots import GRAVITIES
from ..sim.simulator import MAX_STEPS, MIN_DT, check_timing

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

#: Longest time (s) of a period, a motion or a run.
MAX_TIME = 1e6
#: Largest |length| (m) of a trajectory setting or an offset.
MAX_LENGTH = 1e3
#: Most joints (entries of q0, v0 and of a per-joint gain or friction).
MAX_JOINTS = 64
#: Largest |gain|.
MAX_GAIN = 1e9
#: Largest relative parameter error (a parameter at most 11 times its true value).
MAX_RELATIVE_ERROR = 10.0
#: Longest name of a run or a frame (characters).
MAX_NAME = 200
#: Most waypoints a trajectory may have.
MAX_WAYPOINTS = 10_000


def _number(low: float | None = None, high: float | None = None, *, gt: bool = False):
    """A strict finite float within [low, high] (or (low, high] with ``gt``)."""
    bounds = {"gt" if gt else "ge": low} if low is not None else {}
    if high is not None:
        bounds["le"] = high
    return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]


def _vector(entry, low: int = 0, high: int = MAX_JOINTS):
    return Annotated[list[entry], Field(strict=True, min_length=low, max_length=high)]


def _text(most: int):
    return Annotated[str, Field(strict=True, max_length=most)]


_Length = _number(-MAX_LENGTH, MAX_LENGTH)
_Point = _vector(_Length, 2, 3)
_Direction = _vector(_number(-MAX_LENGTH, MAX_LENGTH), 3, 3)
_Time = _number(0.0, MAX_TIME, gt=True)
_Angle = _number(-1e3, 1e3)
_Seed = Annotated[int, Field(strict=True, ge=0, lt=2**64)]


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _scalar_or_vector(unit: str, low: float, high: float, words: bool = False):
    """A number or a list of at most MAX_JOINTS numbers, each finite in [low, high].

    With ``words``, a short name too (a mode, such as the TBG's ``after = "switch"``),
    or a square matrix: a list of at most MAX_JOINTS rows of as many numbers
    (Case 2's K_d of the default gain rule).
    """

    def check(value):
        if words and isinstance(value, str) and len(value) <= 32:
            return value
        entries = value if isinstance(value, list) else [value]
        if words and entries and all(isinstance(row, list) for row in entries):
            if not all(len(row) == len(entries) for row in entries):
                raise PydanticCustomError(
                    "square_matrix", "expected a square matrix: {rows} rows of {rows} numbers",
                    {"rows": len(entries)},
                )
            entries = [entry for row in entries for entry in row]
            most = MAX_JOINTS * MAX_JOINTS
        else:
            most = MAX_JOINTS
        if not entries or len(entries) > most or not all(map(_is_number, entries)):
            raise PydanticCustomError(
                "number_or_vector",
                "expected a number or a list of 1 to {most} numbers ({unit})",
                {"unit": unit, "most": MAX_JOINTS},
            )
        for entry in entries:
            if not (math.isfinite(entry) and low <= entry <= high):
                raise PydanticCustomError(
                    "number_or_vector_range",
                    "expected finite numbers within [{low}, {high}] ({unit})",
                    {"low": f"{low:g}", "high": f"{high:g}", "unit": unit},
                )
        return value

    return Annotated[Any, PlainValidator(check)]


class _Table(BaseModel):
    """A table of settings: strict types, no key it does not declare."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data):
        if isinstance(data, dict):
            known = set(cls.model_fields)
            unknown = sorted(str(k) for k in data if k not in known)
            if unknown:
                others = f" (and {unknown[1:]})" if len(unknown) > 1 else ""
                raise PydanticCustomError(
                    "unknown_keys",
                    "unknown key{others}; known: {known}",
                    {"key": unknown[0], "others": others, "known": sorted(known)},
                )
        return data


class _Constant(_Table):
    kind: Literal["constant"]


class _Axis(_Table):
    kind: Literal["axis"]
    axis: _Direction | None = None
    amplitude: _Angle | None = None
    period: _Time | None = None


class _Slerp(_Table):
    kind: Literal["slerp"]
    rotation: _Direction | None = None
    duration: _Time | None = None


_Orientation = Annotated[_Constant | _Axis | _Slerp, Field(discriminator="kind")]


class _Circle(_Table):
    kind: Literal["circle"]
    center: _Point | None = None
    radius: _number(0.0, MAX_LENGTH, gt=True) | None = None
    normal: _Direction | None = None
    period: _Time | None = None
    phase: _Angle | None = None
    orientation: _Orientation | None = None


class _Line(_Table):
    kind: Literal["line"]
    start: _Point | None = None
    end: _Point | None = None
    displacement: _Point | None = None
    duration: _Time | None = None
    orientation: _Orientation | None = None


class _FigureEight(_Table):
    kind: Literal["figure_eight"]
    center: _Point | None = None
    size: _number(0.0, MAX_LENGTH, gt=True) | None = None
    normal: _Direction | None = None
    period: _Time | None = None
    orientation: _Orientation | None = None


class _Waypoints(_Table):
    kind: Literal["waypoints"]
    times: _vector(_number(0.0, MAX_TIME), 2, MAX_WAYPOINTS) | None = None
    positions: _vector(_Point, 2, MAX_WAYPOINTS) | None = None
    rotations: _vector(_Direction, 2, MAX_WAYPOINTS) | None = None
    bc: Literal["clamped", "natural"] | None = None
    file: Annotated[str, Field(strict=True, min_length=1, max_length=4096)] | None = None
    orientation: _Orientation | None = None


_Trajectory = Annotated[
    _Circle | _Line | _FigureEight | _Waypoints, Field(discriminator="kind")
]


def _keys(table) -> set:
    return set(table.model_fields) - {"kind", "orientation"}


#: Trajectory kinds and their keys (m, s, rad), as declared above.
TRAJECTORIES = {"circle": _keys(_Circle), "line": _keys(_Line),
                "figure_eight": _keys(_FigureEight), "waypoints": _keys(_Waypoints)}
#: Orientation laws of a pose trajectory and their keys.
ORIENTATIONS = {"constant": _keys(_Constant), "axis": _keys(_Axis), "slerp": _keys(_Slerp)}

#: The tags of the unions above: a field path leaves them out.
_TAGS = {"circle", "line", "figure_eight", "constant", "axis", "slerp"}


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


class _Conditions(_Table):
    noise_q: _number(0.0, 10.0) = 0.0
    noise_v: _number(0.0, 1e3) = 0.0
    noise_seed: _Seed = 0
    saturate: bool = False
    control_dt: _number(MIN_DT, MAX_TIME) | None = None
    payload_mass: _number(0.0, 1e4) = 0.0
    payload_time: _number(0.0, MAX_TIME) = 0.0
    viscous: _scalar_or_vector("N·m·s/rad per joint", 0.0, 1e6) = 0.0
    coulomb: _scalar_or_vector("N·m per joint", 0.0, 1e6) = 0.0


class ScenarioSettings(_Table):
    """The settings of one scenario (see the module docstring for the bounds)."""

    controller: _text(MAX_NAME)
    gains: Annotated[
        dict[_text(64), _scalar_or_vector("a gain", -MAX_GAIN, MAX_GAIN, words=True)],
        Field(strict=True, max_length=16),
    ] = {}
    robot: Annotated[str, Field(strict=True, min_length=1, max_length=4096)] = "paper"
    frame: _text(MAX_NAME) = ""
    offset: Annotated[_vector(_Length, 0, 3), AfterValidator(_none_or_three)] = []
    task: Literal["", "position", "pose", "planar_pose"] = ""
    lock: _vector(_text(MAX_NAME + 32)) = []
    trajectory: Annotated[_Trajectory | None, BeforeValidator(_empty_is_default)] = None
    start_offset: _vector(_Length, 0, 6) = []
    dynamic_error: _number(-1.0, MAX_RELATIVE_ERROR, gt=True) = 0.95
    kinematic_error: _number(-1.0, MAX_RELATIVE_ERROR, gt=True) = 0.95
    random_error: bool = False
    seed: _Seed = 0
    gravity: Literal[("",) + tuple(GRAVITIES)] = ""
    period: _Time = 3.0
    q0: _vector(_number(-1e3, 1e3)) = []
    v0: _vector(_number(-1e3, 1e3)) = []
    dt: _number(MIN_DT, 1.0) = 1e-3
    duration: _Time = 3.0
    sign: Literal["exact", "smooth"] = "exact"
    sign_width: _number(0.0, 1e3, gt=True) = 1e-3
    name: _text(MAX_NAME) = ""
    conditions: _Conditions = _Conditions()

    @model_validator(mode="after")
    def _whole_steps(self):
        try:
            check_timing(self.dt, self.duration, MAX_STEPS)
        except ValueError as exc:
            raise PydanticCustomError("timing", "{reason}", {"reason": str(exc)}) from None
        return self


# ------------------------------------------------------------------ messages
_EXPECTED = {
    "float_type": "expected a number",
    "finite_number": "expected a finite number",
    "int_type": "expected an integer",
    "bool_type": "expected true or false",
    "string_type": "expected text",
    "list_type": "expected a list",
    "dict_type": "expected a table of settings",
    "model_type": "expected a table of settings",
    "model_attributes_type": "expected a table of settings",
    "missing": "missing (required)",
}


def _path(keys) -> str:
    """``("trajectory", "center", 1)`` as ``trajectory.center[1]``; ``()`` as ``scenario``."""
    parts = [f"[{k}]" if isinstance(k, int) else ("." if i else "") + str(k)
             for i, k in enumerate(keys)]
    return "".join(parts) or "scenario"


def _reason(error: dict) -> str:
    kind, ctx, value = error["type"], error.get("ctx", {}), error.get("input")
    got = f", got {format_value(value)}"
    if kind in _EXPECTED:
        return _EXPECTED[kind] + ("" if kind == "missing" else got)
    bounds = {"greater_than": ">", "greater_than_equal": "≥", "less_than": "<",
              "less_than_equal": "≤"}
    if kind in bounds:
        limit = next(iter(ctx.values()))
        what = "an integer" if isinstance(value, int) else "a number"
        return f"expected {what} {bounds[kind]} {limit:g}{got}"
    if kind in ("too_short", "too_long", "string_too_short", "string_too_long"):
        many = "characters" if isinstance(value, str) else "entries"
        limit = f"at most {ctx['max_length']}" if kind.endswith("long") else (
            f"at least {ctx['min_length']}")
        return f"expected {limit} {many}, got {len(value)}"
    if kind == "literal_error":
        return f"expected {ctx['expected']}{got}"
    if kind == "union_tag_invalid":
        return f"expected one of {ctx['expected_tags']}, got {ctx['tag']!r}"
    if kind == "union_tag_not_found":
        return "missing (required)"
    if kind == "timing":
        return ctx["reason"]
    if kind.startswith("number_or_vector"):
        return error["msg"] + got
    return error["msg"] + got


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
                     if not (k in _TAGS and p in ("trajectory", "orientation")))
        if first["type"] == "unknown_keys":
            path += (first["ctx"]["key"],)
        elif first["type"].startswith("union_tag"):
            path += ("kind",)
        reason = first["msg"] if first["type"] == "unknown_keys" else _reason(first)
        if len(path) == 1 and path[0] in _Conditions.model_fields:
            reason = "a condition: give it in the [conditions] table"
        raise SettingError(f"{where}: {_path(path)}: {reason}{more}", path) from None
