"""Overrides ``key.path=value`` (``blockwave run --set``), applied to parsed case data.

An override names a key by its path in the case file, parts separated by dots: table names,
then the key (``time.end``); an integer part indexes an array of tables (``body.0.velocity``:
the first ``[[body]]``). The value is read as a TOML value (``[64, 32]``, ``0.5``, ``true``,
``"text"``), and anything that is not one is taken as a plain string (``open``, ``x < 0.5``).
Overrides are applied in order to the parsed TOML, before validation, so an overridden value
is checked exactly as one written in the file (a value nested too deeply for the TOML
parser stays a string, refused by validation); a missing table is created, a missing entry
of an array of tables is refused (an override does not invent a body), and so is a path
through a value.
"""

from __future__ import annotations

import tomllib
import typing

from .errors import CaseError

SET_SYNTAX = "expected key.path=value, e.g. domain.cells=[64,32], body.0.velocity=[1,0], boundary.top=open"


def apply_overrides(data: dict, overrides: typing.Sequence[str]) -> dict:
    """Apply ``key.path=value`` assignments to parsed case data (in place; returned)."""
    for assignment in overrides:
        key, separator, text = assignment.partition("=")
        parts = [part.strip() for part in key.split(".")]
        if not separator or any(not part.strip() for part in parts):
            raise CaseError("--set", assignment, SET_SYNTAX)
        container = data
        for depth, part in enumerate(parts[:-1]):
            container = _child(container, part, ".".join(parts[: depth + 1]))
        _assign(container, parts[-1], parse_override_value(text), ".".join(parts))
    return data


def parse_override_value(text: str):
    """A TOML value (``[64, 32]``, ``0.5``, ``true``, ``"x"``), else the plain string."""
    try:
        parsed = tomllib.loads(f"value = {text}")
    except (tomllib.TOMLDecodeError, RecursionError):
        return text.strip()
    return parsed["value"] if list(parsed) == ["value"] else text.strip()


def _child(container, part: str, key: str):
    _refuse_missing_entry(container, part, key)
    if isinstance(container, list):
        return container[_list_index(container, part, key)]
    if not isinstance(container, dict):
        raise CaseError(key.rpartition(".")[0], container, f"is a value, not a table: cannot set {part!r} inside it")
    child = container.setdefault(part, {})
    if not isinstance(child, (dict, list)):
        raise CaseError(key, child, "is a value, not a table: cannot set keys inside it")
    return child


def _assign(container, part: str, value, key: str) -> None:
    _refuse_missing_entry(container, part, key)
    if isinstance(container, list):
        container[_list_index(container, part, key)] = value
    elif isinstance(container, dict):
        container[part] = value
    else:
        raise CaseError(key.rpartition(".")[0], container, f"is a value, not a table: cannot set {part!r} inside it")


def _refuse_missing_entry(container, part: str, key: str) -> None:
    """An index into an array of tables that the case does not have."""
    parent = key.rpartition(".")[0]
    if isinstance(container, dict) and part.isdigit() and parent:
        raise CaseError(key, CaseError.NO_VALUE, f"no such entry: the case file has no [[{parent}]] tables")


def _list_index(container: list, part: str, key: str) -> int:
    if not part.isdigit() or int(part) >= len(container):
        raise CaseError(key, CaseError.NO_VALUE, f"no such entry: there are {len(container)} (indices from 0)")
    return int(part)
