"""TOML text of plain case data: the resolved case that a run writes and loads back.

A document (TOML v1.0.0, https://toml.io/en/v1.0.0) is written as the top-level values
first, then one ``[table]`` per dict and one ``[[table]]`` per item of a list of dicts, in
the data's order. Every value is on one line (:func:`format_value`): booleans ``true`` /
``false``; integers and floats by :func:`repr`, the shortest text that reads back to the same
binary64 value, so a case written and read again is equal to the case; strings as JSON
strings (a subset of TOML's basic strings, with DEL escaped as TOML requires); lists as
``[...]`` and dicts as inline tables ``{ key = value }``. The same spelling names values in
:class:`~blockwave.case.errors.CaseError` lines.
"""

from __future__ import annotations

import json
import math


def format_value(value) -> str:
    """A value as a TOML file spells it, on one line (module docstring)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(item) for item in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{key} = {format_value(item)}" for key, item in value.items()) + " }"
    return " ".join(repr(value).split())


def toml_document(data: dict) -> str:
    """A TOML document of plain case data: top-level values, tables, arrays of tables."""
    lines = [f"{key} = {format_value(value)}" for key, value in data.items() if not _is_table(value)]
    for key, value in data.items():
        if isinstance(value, dict):
            lines += ["", f"[{key}]", *_toml_pairs(value)]
        elif _is_table(value):
            for table in value:
                lines += ["", f"[[{key}]]", *_toml_pairs(table)]
    return "\n".join(lines) + "\n"


def _is_table(value) -> bool:
    return isinstance(value, dict) or (
        isinstance(value, list) and bool(value) and all(isinstance(item, dict) for item in value)
    )


def _toml_pairs(table: dict) -> list[str]:
    return [f"{key} = {format_value(value)}" for key, value in table.items()]
