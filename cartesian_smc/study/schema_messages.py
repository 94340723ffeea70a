"""The one-line message of a setting the scenario schema refuses: its path and what it expected.

:func:`field_path` writes a setting's keys as a reader names the setting
(``trajectory.center[1]``); :func:`reason` turns one pydantic error into what
was expected and the value given (``expected a number ≤ 1e+06, got 1e+308``).
:func:`~cartesian_smc.study.schema.check_scenario` joins the two.
"""

from __future__ import annotations

from ..errors import format_value

__all__ = ["field_path", "reason"]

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


def field_path(keys) -> str:
    """``("trajectory", "center", 1)`` as ``trajectory.center[1]``; ``()`` as ``scenario``."""
    parts = [f"[{k}]" if isinstance(k, int) else ("." if i else "") + str(k)
             for i, k in enumerate(keys)]
    return "".join(parts) or "scenario"


def reason(error: dict) -> str:
    """What one pydantic error (of ``ValidationError.errors()``) expected, and the value given."""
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
    return error["msg"] + got
