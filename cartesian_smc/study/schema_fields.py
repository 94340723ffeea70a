"""The strict field types of the scenario schema and the bounds they state.

:mod:`cartesian_smc.study.schema` declares a scenario's tables with these: a
strict finite number within bounds (:func:`number`), a list of a bounded length
(:func:`vector`), text of a bounded length (:func:`text`), a number or a
per-joint vector (:func:`scalar_or_vector`), and :class:`Table`, the base of
every table, which refuses a key it does not declare and names the keys it
knows.
"""

from __future__ import annotations

import math
import numbers
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, model_validator
from pydantic_core import PydanticCustomError

__all__ = [
    "MAX_TIME",
    "MAX_LENGTH",
    "MAX_JOINTS",
    "MAX_GAIN",
    "MAX_RELATIVE_ERROR",
    "MAX_NAME",
    "MAX_WAYPOINTS",
    "number",
    "vector",
    "text",
    "scalar_or_vector",
    "Table",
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


def number(low: float | None = None, high: float | None = None, *, gt: bool = False):
    """A strict finite float within [low, high] (or (low, high] with ``gt``)."""
    bounds = {"gt" if gt else "ge": low} if low is not None else {}
    if high is not None:
        bounds["le"] = high
    return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]


def vector(entry, low: int = 0, high: int = MAX_JOINTS):
    """A list of ``low`` to ``high`` entries of the type ``entry``."""
    return Annotated[list[entry], Field(strict=True, min_length=low, max_length=high)]


def text(most: int):
    """Text of at most ``most`` characters."""
    return Annotated[str, Field(strict=True, max_length=most)]


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def scalar_or_vector(unit: str, low: float, high: float, words: bool = False):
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


class Table(BaseModel):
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
