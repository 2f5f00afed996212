"""Time-series logs (CSV) and the run summary (JSON).

CSV format (RFC 4180, written by :mod:`csv`): one header line with the column
names, then one row per :meth:`CsvLog.write` call, comma-separated, ``\\n`` line
ends. Floats are written with :func:`repr`, the shortest text that reads back to
the same binary64 value (as exact as ``%.17g``, and shorter), so a restarted run
can be compared with an uninterrupted one bit for bit. Integers and strings are
written as they are. Every row is flushed at once: an interrupted run keeps all
the rows it wrote. A restart (:meth:`CsvLog.resume`) cuts a log back to the size it
had at the checkpoint, then appends: rows written after the checkpoint are not repeated.
A run killed in the middle of a row (a row longer than the write buffer takes several
writes) leaves a torn last line; the restart cuts it off with the rest, and
:func:`read_rows` leaves it out when a killed run's logs are read as they are.

Every file that is replaced whole (a summary, a checkpoint, a figure, a field snapshot) is
first written to a hidden name beside it (``.<name>.<random>.tmp``, or ``.<name>.partial…``
where the writer picks the name) and renamed when complete. A run killed during such a
write leaves the hidden file behind and the previous version intact;
:func:`remove_partial_files` clears them before a restart writes again.

``summary.json`` is written by :func:`write_json_atomic`: to a temporary file in
the same folder, fsynced, then renamed over the target with :func:`os.replace`,
so a reader sees either the old summary or the new one, never half of one.
NumPy scalars and arrays are converted to Python numbers and lists; a number that is
not finite (NaN, ±infinity: an undefined ratio, a diverged run's last measure) is
written as ``null``, since JSON (RFC 8259) has no such numbers and strict readers
(``jq``, JavaScript) refuse a file with ``NaN`` in it.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import numbers
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .runfolder import RunFolderError


def format_value(value: Any) -> str:
    """Text of one CSV cell: floats round-trip exactly, others as ``str``. Python's and NumPy's
    floats and Python's ints, nearly every value of the logs, are told by their exact type first:
    the abstract ``numbers`` checks below cost 1.3 us more a value (docs/measurements.md)."""
    kind = type(value)
    if kind is float:
        return repr(value)
    if kind is np.float64:
        return repr(float(value))
    if kind is int:
        return str(value)
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    return str(value)


class CsvLog:
    """A CSV file with a fixed header, one flushed row per :meth:`write`.

    ``append=True`` continues an existing file (a restart): its header must equal
    ``columns``; a missing or empty file gets the header written first.
    """

    def __init__(self, path: str | os.PathLike, columns: Sequence[str], append: bool = False):
        self.path = Path(path)
        self.columns = tuple(columns)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        continuing = append and self.path.exists() and self.path.stat().st_size > 0
        if continuing:
            self._check_header()
        self._file = open(self.path, "a" if append else "w", newline="", encoding="utf-8")
        self._writer = csv.writer(self._file, lineterminator="\n")
        if not continuing:
            self._write_line(self.columns)

    @classmethod
    def resume(cls, path: str | os.PathLike, columns: Sequence[str], size: int) -> CsvLog:
        """Continue the log at ``path`` from its first ``size`` bytes (its :attr:`size` at a
        checkpoint); :class:`RunFolderError` if the file is missing or shorter."""
        check_log_size(path, size)
        os.truncate(path, size)
        return cls(path, columns, append=True)

    @property
    def size(self) -> int:
        """Bytes in the file so far (every row is flushed)."""
        return self._file.tell()

    def _check_header(self) -> None:
        with open(self.path, newline="", encoding="utf-8") as existing:
            header = tuple(next(csv.reader(existing)))
        if header != self.columns:
            raise ValueError(f"{self.path}: header {header} differs from columns {self.columns}")

    def _write_line(self, cells: Sequence[str]) -> None:
        self._writer.writerow(cells)
        self._file.flush()

    def _ordered(self, row: Mapping[str, Any] | Sequence[Any]) -> list[Any]:
        if isinstance(row, Mapping):
            if set(row) != set(self.columns):
                raise ValueError(f"{self.path}: row keys {sorted(row)} differ from columns {list(self.columns)}")
            return [row[name] for name in self.columns]
        if len(row) != len(self.columns):
            raise ValueError(f"{self.path}: row has {len(row)} values, expected {len(self.columns)}")
        return list(row)

    def write(self, row: Mapping[str, Any] | Sequence[Any]) -> None:
        """Append one row: a mapping with exactly the columns, or values in column order."""
        self._write_line([format_value(value) for value in self._ordered(row)])

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> CsvLog:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def read_rows(path: str | os.PathLike) -> tuple[list[str], list[list[str]]]:
    """The header and the complete rows of a log: a torn last line (no line end, or fewer
    cells than the header: a run killed while writing it) is left out."""
    with open(path, newline="", encoding="utf-8", errors="replace") as handle:
        text = handle.read()
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    header, *rows = list(csv.reader(text.splitlines())) or [[]]
    return header, [row for row in rows if len(row) == len(header)]


def check_log_size(path: str | os.PathLike, size: int) -> None:
    """Refuse (:class:`RunFolderError`) a log a restart cannot continue: missing, or shorter
    than the ``size`` bytes it had at the checkpoint."""
    source = Path(path)
    found = source.stat().st_size if source.is_file() else None
    if found is None or found < size:
        what = "missing" if found is None else f"{found} bytes"
        raise RunFolderError(
            "restart",
            source,
            f"{what}; the checkpoint expects at least {size} bytes (the run's logs must stay as the run left them)",
        )


@contextlib.contextmanager
def replacing(path: str | os.PathLike, sync: bool = True) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to: when the block ends without error the
    file is fsynced (``sync``) and renamed over ``path``, else removed, so a reader sees
    the old file or the new one, never a part."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(temporary)
        if sync:
            _fsync(temporary)
        replace_readable(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def is_partial_file(path: Path) -> bool:
    """Whether ``path`` is the hidden name of a write that has not finished (module docstring)."""
    return path.name.startswith(".") and (path.name.endswith(".tmp") or ".partial" in path.name)


def remove_partial_files(folder: str | os.PathLike) -> list[Path]:
    """Delete the files of unfinished writes in ``folder`` and its subfolders; returns them."""
    found = [path for path in Path(folder).rglob(".*") if path.is_file() and is_partial_file(path)]
    for path in found:
        path.unlink(missing_ok=True)
    return found


def _fsync(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Replace ``path`` by ``text`` atomically (:func:`replacing`)."""
    with replacing(path) as temporary:
        temporary.write_text(text, encoding="utf-8")


def replace_readable(temporary: str | os.PathLike, target: str | os.PathLike) -> None:
    """Rename a finished temporary file over ``target`` with the permissions a plain
    ``open`` would give it (a temporary file starts private, 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)
    os.replace(temporary, target)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def json_safe(data: Any) -> Any:
    """``data`` as plain JSON values: NumPy converted, non-finite numbers ``None``."""
    if isinstance(data, Mapping):
        return {key: json_safe(value) for key, value in data.items()}
    if isinstance(data, (list, tuple, np.ndarray)):
        return [json_safe(value) for value in data]
    if isinstance(data, np.generic):
        data = data.item()
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def write_json_atomic(path: str | os.PathLike, data: Any) -> None:
    """Write ``data`` as indented, strict JSON to ``path`` atomically (see module docstring)."""
    text = json.dumps(json_safe(data), indent=2, default=_json_default, allow_nan=False)
    write_text_atomic(path, text + "\n")
