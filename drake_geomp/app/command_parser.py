"""The parser of the ``drake-geomp`` command line: every command, each from the module of its concept."""

from __future__ import annotations

import argparse

from .arguments import ArgumentParser, int_in, nonnegative_float, positive_int
from .figure_commands import add_figure_commands
from .query_commands import add_query_commands
from .study_command import add_study_command


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command; each sets ``func``, the command's body, which ``cli.main`` calls."""
    parser = ArgumentParser(
        prog="drake-geomp",
        description="Geometric motion planning of locomoting robots, built on Drake.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    from .optimize_command import add_optimize_command

    add_query_commands(sub)
    add_optimize_command(sub)
    add_figure_commands(sub)
    add_study_command(sub)
    from .explore import add_explore_command
    from .family_command import add_family_command

    add_family_command(sub, positive_int, nonnegative_float, int_in)
    from .plan_command import add_plan_command

    add_plan_command(sub)
    add_explore_command(sub, nonnegative_float, int_in)

    from .check import add_check_command

    add_check_command(sub)
    for p in sub.choices.values():  # --debug is taken out of the line before parsing; listed for --help
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    return parser
