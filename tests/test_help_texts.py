"""Every --help gives every default, generated from the parsers themselves; a study's --help lists its own options.

The parsers are walked as built: the command line's, every sub-command's, and
every study's (recorded as ``study NAME --help`` builds it). For each option
that takes a value and has a default, the option's entry in the printed help
must give it: the value itself, or for a default of None (nothing given) the
word "default" with what happens then.
"""

import argparse
import contextlib
import io
import math
import re

import pytest

from drake_geomp.app import main, study_runs
from drake_geomp.app.arguments import shows_default
from drake_geomp.app.command_parser import build_parser
from drake_geomp.app.study_command import STUDIES


def sub_parsers(parser, prefix="drake-geomp"):
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from sub_parsers(sub, f"{prefix} {name}")


def entry(help_text: str, option: str) -> str:
    """The option's entry in a --help text (its line and the lines of its help), whitespace made single."""
    lines = help_text.splitlines()
    start = next(i for i, line in enumerate(lines) if re.match(rf"^  {re.escape(option)}\b", line))
    end = start + 1
    while end < len(lines) and lines[end].strip() and not re.match(r"^  -", lines[end]):
        end += 1
    return " ".join(" ".join(lines[start:end]).split())


def written(value) -> list:
    """How a default may be written in a help text."""
    if isinstance(value, bool):
        return [str(value).lower(), str(value)]
    if isinstance(value, (int, float)) and math.isfinite(value):
        return [str(value), f"{value:g}"]
    return [str(value)]


def missing_defaults(parser) -> list:
    text = parser.format_help()
    out = []
    for action in parser._actions:
        if not shows_default(action) or action.required:  # a required option has no default
            continue
        block = entry(text, action.option_strings[-1])
        lowered = block.lower()
        default = action.default
        if default in (None, "", []):
            ok = "default" in lowered
        elif isinstance(default, (list, tuple)):
            ok = all(any(w in block for w in written(v)) for v in default)
        else:
            ok = any(w in block for w in written(default))
        if not ok:
            out.append(f"{parser.prog} {action.option_strings[-1]} (default {default!r}): {block}")
    return out


@pytest.fixture(autouse=True)
def wide_help(monkeypatch):
    monkeypatch.setenv("COLUMNS", "400")  # no wrapped lines: an entry reads as written


def test_every_command_option_shows_its_default():
    found = [m for _, p in sub_parsers(build_parser()) for m in missing_defaults(p)]
    assert not found, "\n".join(found)


def study_parser_of(name, monkeypatch):
    """The parser ``study NAME --help`` builds, and the help it prints."""
    built = {}
    real = study_runs.study_parser

    def record(*args, **kwargs):
        built["parser"] = parser = real(*args, **kwargs)
        return parser

    monkeypatch.setattr(study_runs, "study_parser", record)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["study", name, "--help"])
    assert code == 0
    return built["parser"], out.getvalue()


@pytest.mark.parametrize("name", STUDIES)
def test_every_study_help_shows_its_own_options_and_their_defaults(name, monkeypatch):
    parser, text = study_parser_of(name, monkeypatch)
    assert text.startswith(f"usage: drake-geomp study {name} ")
    assert not missing_defaults(parser), missing_defaults(parser)
    # Its Config's fields, each with its default: the options a --config file sets.
    module = __import__("sys").modules.get(parser.prog.split()[-1]) or None
    fields = re.findall(r"^  (\w+): ", text.split("Config fields", 1)[1], flags=re.MULTILINE)
    assert fields, text[-2000:]
    if module is not None and hasattr(module, "Config"):
        import dataclasses

        assert fields == [f.name for f in dataclasses.fields(module.Config)]


def test_plot_subspace_prints_a_table_of_its_summary(tmp_path, capsys):
    """One aligned row per number of the summary, each named and explained, no Python dict."""
    from pathlib import Path

    from drake_geomp.app.figure_commands import SUBSPACE_MEANINGS

    gait = Path(__file__).resolve().parents[1] / "results" / "gaits" / "swimmer_6.json"
    assert main(["plot", "subspace", "swimmer_6", "--gait", str(gait), "--out", str(tmp_path), "--grid", "5"]) == 0
    text = capsys.readouterr().out
    assert "{" not in text and "': " not in text
    rows = [line.split() for line in text.splitlines()[2:]]
    assert [row[0] for row in rows] == list(SUBSPACE_MEANINGS)
    for row in rows:
        float(row[1])  # a number
        assert len(row) > 2  # and what it measures
