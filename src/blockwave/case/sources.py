"""Where a case comes from: a case file's path, or the name of a case shipped with blockwave.

The shipped cases are the ``*.toml`` files of the package data folder ``blockwave/cases``
(found through :mod:`importlib.resources`, so they are there in an installed wheel as in a
source tree); a case's name is its file name without ``.toml``. A source that is an existing
file is read as such, whatever its name; otherwise it must be a shipped name. The text is
parsed as TOML v1.0.0 by :mod:`tomllib`, whose syntax errors become one
:class:`~blockwave.case.errors.CaseError` line with the line and column.
"""

from __future__ import annotations

import re
import tomllib
from importlib import resources
from pathlib import Path

from .errors import CaseError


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
    raise CaseError(
        "case",
        str(source),
        f"no such file, nor a shipped case ({', '.join(sorted(shipped)) or 'none'})",
    )


def parse_toml(text: str, origin: str = "case") -> dict:
    """Parse TOML; a syntax error becomes one :class:`CaseError` line with its line number."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        where = re.search(r"\(at line (\d+), column (\d+)\)$", message)
        place = f"line {where[1]}, column {where[2]}" if where else "end of file"
        reason = re.sub(r"\s*\(at [^)]*\)$", "", message)
        raise CaseError(f"{origin}: {place}", CaseError.NO_VALUE, f"invalid TOML ({reason})") from None
