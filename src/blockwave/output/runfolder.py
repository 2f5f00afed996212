"""The output folder of a run, as a restart or a redraw finds it.

A run writes ``case.toml`` (the resolved case) into its folder first
(:mod:`blockwave.output.recorder`); ``blockwave run --restart DIR`` and ``blockwave plot
DIR`` read the case from there. Any problem with the folder or a file in it is one
:class:`RunFolderError` line: ``<action> error: <path>: <what is wrong>; <what is expected>``.
"""

from __future__ import annotations

from pathlib import Path

CASE_FILE = "case.toml"


class RunFolderError(ValueError):
    """A run folder, or a file in it, that a restart or a redraw cannot use (one line)."""

    def __init__(self, action: str, path: str | Path, problem: str):
        super().__init__(f"{action} error: {path}: {' '.join(problem.split())}")


def case_file(run_dir: str | Path, action: str) -> Path:
    """``run_dir/case.toml``, or a :class:`RunFolderError` saying why there is none."""
    folder = Path(run_dir)
    if not folder.is_dir():
        raise RunFolderError(action, folder, "no such folder; expected the output folder of a blockwave run")
    path = folder / CASE_FILE
    if not path.is_file():
        raise RunFolderError(action, path, "missing; expected the copy of the case every blockwave run writes first")
    return path
