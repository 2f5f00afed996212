"""``python -m blockwave``: the command line of :mod:`blockwave.cli`."""

from .cli import command_line

command_line()
