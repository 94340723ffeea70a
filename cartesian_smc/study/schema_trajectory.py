"""The schema of a scenario's trajectory table and of its orientation law.

Each kind of trajectory (circle, line, figure-eight, waypoints) and of
orientation law (constant, axis, slerp) is a :class:`~.schema_fields.Table`
tagged by its ``kind``; :data:`Trajectory` is their union, which
:class:`~cartesian_smc.study.schema.ScenarioSettings` holds as its
``trajectory``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from .schema_fields import MAX_LENGTH, MAX_TIME, MAX_WAYPOINTS, Table, number, vector

__all__ = ["Trajectory", "TRAJECTORIES", "ORIENTATIONS", "TAGS"]

_Length = number(-MAX_LENGTH, MAX_LENGTH)
_Point = vector(_Length, 2, 3)
_Direction = vector(number(-MAX_LENGTH, MAX_LENGTH), 3, 3)
_Time = number(0.0, MAX_TIME, gt=True)
_Angle = number(-1e3, 1e3)


class _Constant(Table):
    kind: Literal["constant"]


class _Axis(Table):
    kind: Literal["axis"]
    axis: _Direction | None = None
    amplitude: _Angle | None = None
    period: _Time | None = None


class _Slerp(Table):
    kind: Literal["slerp"]
    rotation: _Direction | None = None
    duration: _Time | None = None


_Orientation = Annotated[_Constant | _Axis | _Slerp, Field(discriminator="kind")]


class _Circle(Table):
    kind: Literal["circle"]
    center: _Point | None = None
    radius: number(0.0, MAX_LENGTH, gt=True) | None = None
    normal: _Direction | None = None
    period: _Time | None = None
    phase: _Angle | None = None
    orientation: _Orientation | None = None


class _Line(Table):
    kind: Literal["line"]
    start: _Point | None = None
    end: _Point | None = None
    displacement: _Point | None = None
    duration: _Time | None = None
    orientation: _Orientation | None = None


class _FigureEight(Table):
    kind: Literal["figure_eight"]
    center: _Point | None = None
    size: number(0.0, MAX_LENGTH, gt=True) | None = None
    normal: _Direction | None = None
    period: _Time | None = None
    orientation: _Orientation | None = None


class _Waypoints(Table):
    kind: Literal["waypoints"]
    times: vector(number(0.0, MAX_TIME), 2, MAX_WAYPOINTS) | None = None
    positions: vector(_Point, 2, MAX_WAYPOINTS) | None = None
    rotations: vector(_Direction, 2, MAX_WAYPOINTS) | None = None
    bc: Literal["clamped", "natural"] | None = None
    file: Annotated[str, Field(strict=True, min_length=1, max_length=4096)] | None = None
    orientation: _Orientation | None = None


#: A trajectory table: one of the kinds above, chosen by its ``kind``.
Trajectory = Annotated[_Circle | _Line | _FigureEight | _Waypoints, Field(discriminator="kind")]


def _keys(table) -> set:
    return set(table.model_fields) - {"kind", "orientation"}


#: Trajectory kinds and their keys (m, s, rad), as declared above.
TRAJECTORIES = {"circle": _keys(_Circle), "line": _keys(_Line),
                "figure_eight": _keys(_FigureEight), "waypoints": _keys(_Waypoints)}
#: Orientation laws of a pose trajectory and their keys.
ORIENTATIONS = {"constant": _keys(_Constant), "axis": _keys(_Axis), "slerp": _keys(_Slerp)}

#: The tags of the unions above: a field path leaves them out.
TAGS = {"circle", "line", "figure_eight", "constant", "axis", "slerp"}
