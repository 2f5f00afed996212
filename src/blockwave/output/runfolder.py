"""The output folder of a run: made ready before a run, found by a restart or a redraw.

Before a run, :func:`prepare_out_folder` creates the folder (and its parents) and checks
that it can be written, so a path that is a file, lies under a file or an unwritable
folder, or has a name longer than the file system allows is one ``run error:`` line before
any work, never an exception in the middle of the run's set-up.

A run writes ``case.toml`` (the resolved case) into its folder first
(:mod:`blockwave.output.recorder`); ``blockwave run --restart DIR`` and ``blockwave plot
DIR`` read the case from there. Any problem with the folder or a file in it is one
:class:`RunFolderError` line: ``<action> error: <path>: <what is wrong>; <what is expected>``
(a long path, or a long quoted error, elided in the middle: :mod:`blockwave.messages`).
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

from ..messages import PATH_WIDTH, one_line

PROBLEM_WIDTH = 160  # characters of what is wrong: with the path, about one line

CASE_FILE = "case.toml"


class RunFolderError(ValueError):
    """A run folder, or a file in it, that a restart or a redraw cannot use (one line)."""

    def __init__(self, action: str, path: str | Path, problem: str):
        super().__init__(f"{action} error: {one_line(str(path), PATH_WIDTH)}: {one_line(problem, PROBLEM_WIDTH)}")


def case_file(run_dir: str | Path, action: str) -> Path:
    """``run_dir/case.toml``, or a :class:`RunFolderError` saying why there is none."""
    folder = Path(run_dir)
    if not folder.is_dir():
        raise RunFolderError(action, folder, "no such folder; expected the output folder of a blockwave run")
    path = folder / CASE_FILE
    if not path.is_file():
        raise RunFolderError(action, path, "missing; expected the copy of the case every blockwave run writes first")
    return path


def prepare_out_folder(out_dir: str | Path) -> Path:
    """Create ``out_dir`` for a run's outputs, or a :class:`RunFolderError` ``run error:``
    line saying why it cannot be (module docstring)."""
    folder = Path(out_dir)
    longest = max((len(os.fsencode(part)) for part in folder.parts), default=0)
    try:
        if folder.exists() and not folder.is_dir():
            raise RunFolderError("run", folder, "exists and is not a folder; --out names a folder for the outputs")
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise RunFolderError("run", folder, _mkdir_problem(error, folder, longest)) from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise RunFolderError("run", folder, "is not writable; give --out a folder you may write in")
    return folder


def _mkdir_problem(error: OSError, folder: Path, longest: int) -> str:
    if error.errno == errno.ENAMETOOLONG:
        allowed = _name_max(folder)
        return (
            f"a name in the path has {longest} bytes, the file system allows {allowed}; shorten --out or the case name"
        )
    if error.errno in (errno.ENOTDIR, errno.EEXIST):
        return "a part of the path is a file, not a folder; --out names a folder for the outputs"
    if error.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "cannot be created: permission denied (or a read-only file system); give --out a folder you may write in"
    return f"cannot be created: {error.strerror or error}"


def _name_max(folder: Path) -> int:
    """The longest file name the file system of ``folder``'s nearest existing parent allows."""
    for parent in folder.absolute().parents:
        try:
            return os.pathconf(parent, "PC_NAME_MAX")
        except (OSError, ValueError):
            continue
    return 255
