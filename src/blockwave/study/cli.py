"""The command line of studies: ``blockwave sweep`` and ``blockwave plot`` of a study folder.

``blockwave sweep STUDY [--jobs N | --scheduler ADDRESS] [--out DIR] [--quiet]`` runs the
study (:func:`~blockwave.study.sweep.sweep`, its exit statuses); ``blockwave plot DIR
--metric M [--against P]`` of a folder holding ``study.toml`` draws ``M`` against ``P``
(:mod:`.plot`). A problem is one ``plot error:`` or ``study error:`` line, exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..case import CaseError
from ..output.runfolder import RunFolderError


def add_sweep_parser(commands) -> None:
    """The ``sweep`` subcommand's arguments."""
    sweep = commands.add_parser(
        "sweep",
        help="run a parameter study on Dask",
        description="Run every point of a study file (or a shipped study) on a Dask cluster.",
    )
    sweep.add_argument("study", help="a study .toml file, or the name of a shipped study")
    where = sweep.add_mutually_exclusive_group()
    where.add_argument(
        "--jobs", type=_positive, metavar="N", help="worker processes of a local cluster (default: cores)"
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://host:8786")
    sweep.add_argument("--out", type=Path, help="the study folder (default: out/<study name>)")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"--jobs {text}: must be a whole number ≥ 1")
    return value


def run_sweep(arguments: argparse.Namespace) -> int:
    from .sweep import sweep

    return sweep(arguments.study, arguments.out, arguments.jobs, arguments.scheduler, arguments.quiet)


def is_study_folder(folder: Path) -> bool:
    from .sweep import STUDY_FILE  # the study modules load for a study's commands only

    return (Path(folder) / STUDY_FILE).is_file()


def plot_study_folder(folder: Path, metric: str | None, against: str | None) -> int:
    from .plot import plot_study
    from .schema import StudyError
    from .sweep import EXIT_BAD_INPUT, EXIT_OK

    try:
        drawn = plot_study(folder, metric, against)
    except (RunFolderError, StudyError, CaseError) as error:
        print(error, file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"blockwave: {drawn} drawn", file=sys.stderr)
    return EXIT_OK
