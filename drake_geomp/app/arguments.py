"""Command-line parsing that reports every mistake as one line (a UsageError).

``ArgumentParser`` is argparse's, except that a usage error raises
``UsageError`` (the command line prints it and exits with status 1) and a
value that starts with ``-`` followed by a digit, a point, ``inf`` or ``nan``
is a value, not an option: ``--shape -0.1,-1.9`` and ``--time-limit -1``
reach the option (and its range check) with or without ``=``. The ``*_arg``
functions are argparse ``type`` callables that check ranges.
"""

from __future__ import annotations

import argparse
import json
import math
import re

from ..errors import UserError

# A token such as -1, -.5, -1e-3,0 or -inf: a (list of) number(s), never an
# option (no option of this package starts with a digit or a point).
NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


class UsageError(UserError):
    """A command line that does not parse: unknown option, bad choice, missing argument."""


# Actions whose default is no value a user chooses: flags (their default is their absence) and --help.
_FLAG_ACTIONS = (argparse._StoreTrueAction, argparse._StoreFalseAction, argparse._HelpAction,
                 argparse._VersionAction, argparse._CountAction)


def shows_default(action) -> bool:
    """Whether an option's --help must give its default: an option (not a flag) with a default value."""
    return bool(action.option_strings) and not isinstance(action, _FLAG_ACTIONS) and action.default is not argparse.SUPPRESS


class DefaultsHelpFormatter(argparse.HelpFormatter):
    """Help that gives every option's default: ``(default: VALUE)`` added where the help does not say it.

    An option whose default is None or empty must say in its own words what
    happens when it is left out (``default: the system's``).
    """

    def _get_help_string(self, action):
        text = action.help or ""
        if not shows_default(action) or "default" in text or action.default in (None, "", []):
            return text
        value = ", ".join(map(str, action.default)) if isinstance(action.default, (list, tuple)) else "%(default)s"
        return f"{text} (default: {value})"


class RawDescriptionDefaultsHelpFormatter(argparse.RawDescriptionHelpFormatter, DefaultsHelpFormatter):
    """DefaultsHelpFormatter that keeps the description's own line breaks (a study's docstring)."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one-line usage errors, negative numbers as values, and every default in --help."""

    def __init__(self, *args, **kwargs):
        # No abbreviated options: a prefix such as --a would silently pick
        # whichever option it happens to begin today.
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", DefaultsHelpFormatter)
        super().__init__(*args, **kwargs)
        # argparse only treats plain numbers (-1, -0.5) as values; widen that.
        self._negative_number_matcher = NEGATIVE_VALUE

    def error(self, message):
        message = " ".join(message.split())
        raise UsageError(f"{self.prog}: {message}; see '{self.prog} --help'")


def parse_number(text: str, kind, what: str):
    try:
        value = kind(text)
    except (TypeError, ValueError):
        name = "a whole number" if kind is int else "a number"
        raise argparse.ArgumentTypeError(f"{text!r} is not {name}; give {what}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite; give {what}")
    return value


def int_in(low: int, high=None, what: str = ""):
    """A type callable: an integer in [low, high] (no upper bound if high is None)."""
    what = what or (f"a whole number from {low} to {high}" if high is not None else f"a whole number of at least {low}")

    def parse(text):
        value = parse_number(text, int, what)
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"{value} is out of range; give {what}")
        return value

    return parse


def positive_int(text: str) -> int:
    return int_in(1, None, "a whole number of at least 1")(text)


def nonnegative_float(text: str) -> float:
    value = parse_number(text, float, "a number >= 0")
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text} is negative; give a number >= 0")
    return value


def positive_float(text: str) -> float:
    value = parse_number(text, float, "a number > 0")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text} is not positive; give a number > 0")
    return value


def parse_numbers(text: str, option: str) -> list:
    """The comma-separated numbers of an option, e.g. ``-0.1,2e-3``; raise UserError if malformed."""
    example = f"e.g. {option} 0.5,-0.5"
    parts = text.replace(" ", "").split(",")
    if parts == [""]:
        raise UserError(f"{option} is empty: give comma-separated numbers, {example}")
    if "" in parts:
        raise UserError(f"{option} {text!r} has an empty entry (two commas or a trailing comma); "
                        f"give one number between each pair of commas, {example}")
    try:
        return [float(v) for v in parts]
    except ValueError:
        raise UserError(f"{option} {text!r}: give comma-separated numbers, {example}") from None


class OutputFolderParser(ArgumentParser):
    """An ArgumentParser whose ``--out`` (and ``--publish``, if given) must be usable output folders (checked after parsing)."""

    def parse_args(self, args=None, namespace=None):
        from ..files.output_paths import check_output_dir

        namespace = super().parse_args(args, namespace)
        inputs = [getattr(namespace, "config", None)]
        check_output_dir(namespace.out, inputs=inputs)
        if getattr(namespace, "publish", None):
            check_output_dir(namespace.publish, "--publish", inputs=inputs)
        return namespace


def run_inputs(args) -> list:
    """The input files a command line names (system file, gait, initial gait, config), for the output checks."""
    paths = []
    system = getattr(args, "system", None)
    if system:
        from ..mechanics.systems import resolve_system

        try:
            paths += [str(path) for path in resolve_system(system).input_files]
        except UserError:  # reported when the system is loaded
            pass
    for attr in ("gait", "init", "config"):
        value = getattr(args, attr, None)
        if value and not (attr == "init" and value in ("circle", "curvature")):  # the keywords name no file
            paths.append(str(value))
    return paths


def print_result(obj, as_json: bool, text_lines) -> None:
    """A command's result: ``obj`` as JSON, or the lines ``text_lines()`` gives."""
    if as_json:
        print(json.dumps(obj, indent=2))
    else:
        print("\n".join(text_lines()))
