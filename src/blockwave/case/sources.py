"""Where a case comes from: a case file's path, or the name of a case shipped with blockwave.

The shipped cases are the ``*.toml`` files of the package data folder ``blockwave/cases``
(found through :mod:`importlib.resources`, so they are there in an installed wheel as in a
source tree); a case's name is its file name without ``.toml``. A source that is an existing
file is read as such, whatever its name; otherwise it must be a shipped name. The text is
parsed as TOML v1.0.0 by :mod:`tomllib`, whose syntax errors become one
:class:`~blockwave.case.errors.CaseError` line with the line and column. Parsed data nested
deeper than :data:`MAX_NESTING` tables and arrays (a case needs five: ``body``, an entry,
``vertices``, a point, a coordinate) is refused by :func:`check_nesting` before anything
recurses over it, and so is text too deeply nested for the parser itself.
"""

from __future__ import annotations

import re
import tomllib
from importlib import resources
from pathlib import Path

from .errors import CaseError

MAX_NESTING = 16  # levels of tables and arrays a case may nest (module docstring)


def shipped_cases() -> dict[str, str]:
    """Name → one-line description of every case file shipped in ``blockwave/cases``."""
    cases = {}
    for name, resource in sorted(_shipped_files().items()):
        data = parse_toml(resource.read_text(encoding="utf-8"), resource.name)
        cases[name] = " ".join(str(data.get("description", "")).split())
    return cases


def _shipped_files() -> dict:
    folder = resources.files("blockwave").joinpath("cases")
    return {entry.name.removesuffix(".toml"): entry for entry in folder.iterdir() if entry.name.endswith(".toml")}


def read_source(source: str | Path) -> tuple[str, str]:
    """Text and a short origin name of a case file path or a shipped case name."""
    path = Path(source)
    shipped = _shipped_files()
    if path.is_file():
        try:
            return path.read_text(encoding="utf-8"), path.name
        except (OSError, UnicodeDecodeError) as error:
            raise CaseError("case", str(source), f"cannot be read ({error})") from None
    if str(source) in shipped:
        return shipped[str(source)].read_text(encoding="utf-8"), f"{source}.toml"
    if path.is_dir():
        hint = " (to continue the run in it: blockwave run --restart DIR)" if (path / "case.toml").is_file() else ""
        raise CaseError("case", str(source), f"is a folder, not a case file{hint}")
    raise CaseError(
        "case",
        str(source),
        f"no such file, nor a shipped case ({', '.join(sorted(shipped)) or 'none'})",
    )


def parse_toml(text: str, origin: str = "case") -> dict:
    """Parse TOML; a syntax error becomes one :class:`CaseError` line with its line number."""
    try:
        return check_nesting(tomllib.loads(text), origin)
    except RecursionError:
        raise CaseError(
            origin, CaseError.NO_VALUE, f"invalid TOML (nested too deeply; at most {MAX_NESTING} levels)"
        ) from None
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        where = re.search(r"\(at line (\d+), column (\d+)\)$", message)
        place = f"line {where[1]}, column {where[2]}" if where else "end of file"
        reason = re.sub(r"\s*\(at [^)]*\)$", "", message)
        raise CaseError(f"{origin}: {place}", CaseError.NO_VALUE, f"invalid TOML ({reason})") from None


def check_nesting(data, origin: str = "case"):
    """``data``, or a :class:`CaseError` naming the first key path nested deeper than
    :data:`MAX_NESTING` (walked without recursion)."""
    pending = [(data, ())]
    while pending:
        node, path = pending.pop()
        if len(path) > MAX_NESTING:
            key = ".".join(map(str, path)) or origin
            raise CaseError(
                key, CaseError.NO_VALUE, f"nested {len(path)}+ levels deep; a case nests at most {MAX_NESTING}"
            )
        if isinstance(node, dict):
            pending += [(value, (*path, key)) for key, value in node.items()]
        elif isinstance(node, list):
            pending += [(value, (*path, index)) for index, value in enumerate(node)]
    return data
