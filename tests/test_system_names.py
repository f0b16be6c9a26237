"""Every command that takes a SYSTEM finds ``swimmer_N`` and a system file anywhere, through one resolver.

The command lines are generated from the parser itself: every sub-command
with a ``system`` argument must have an entry in ``EXTRA`` (the other
arguments it needs), so a new command is covered or this test fails. Each
is run with generated swimmers of several lengths and with a shipped
system file copied, under a name of its own, beside its URDF into a
temporary folder. The fast tier runs the quick commands; the slow tier runs
the ones that optimise, plan or serve a page.
"""

import argparse
import contextlib
import io
import json

import pytest

from drake_geomp.app import main
from drake_geomp.app.command_parser import build_parser
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import SystemSource, models_dir, resolve_system, systems_dir

# The arguments each command needs besides SYSTEM ({gait}, {out}, {shape} filled per case), and
# whether the command is quick enough for the fast tier.
EXTRA = {
    "connection": (["--shape", "{shape}"], True),
    "displacement": (["--gait", "{gait}", "--integrator", "fast"], True),
    "coordinates": (["--gait", "{gait}"], True),
    "check": (["--gait", "{gait}"], True),
    "animate": (["--gait", "{gait}", "--out", "{out}.html", "--cycles", "1"], True),
    "plot": (["--gait", "{gait}", "--out", "{out}", "--grid", "4"], True),  # 'subspace' (any n) before SYSTEM
    "optimize": (["--out", "{out}", "--max-iterations", "3", "--time-limit", "60"], False),
    "family": (["--steps", "0.05", "--max-iterations", "100", "--time-limit", "120", "--out", "{out}"], False),
    "plan": (["--goal", "0.05,0,0", "--gaits", "x={gait}", "--execute", "none", "--out", "{out}"], False),
    "explore": (["--gait", "{gait}", "--duration", "0.5", "--save", "{out}.json"], False),
}
LINKS = (4, 5, 8)


def commands_with_a_system():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sorted(name for name, p in sub.choices.items() if any(a.dest == "system" for a in p._actions))


def test_every_command_with_a_system_is_covered():
    assert set(commands_with_a_system()) == set(EXTRA)


def copied_system(folder):
    """swimmer_3's system file and URDF copied into ``folder``, renamed, the URDF found relative to the file."""
    (folder / "robot.urdf").write_text((models_dir() / "swimmer_3.urdf").read_text())
    text = (systems_dir() / "swimmer_3.yaml").read_text()
    text = text.replace("package://drake_geomp/swimmer_3.urdf", "robot.urdf").replace("name: swimmer_3", "name: my_robot")
    path = folder / "my_robot.yaml"
    path.write_text(text)
    return str(path), "my_robot", 2


def run(command, system, name, n, tmp_path):
    """Run one generated command line; return (exit code, stdout, stderr)."""
    gait = tmp_path / "gait.json"
    # A small circle in the first two shape variables (a gait that moves, far from every limit).
    Gait.circle(name, n, radius=0.3, order=1).save(gait)
    fill = {"gait": str(gait), "out": str(tmp_path / "out"), "shape": ",".join(["0.1"] * n)}
    extra = [a.format(**fill) for a in EXTRA[command][0]]
    argv = [command] + (["subspace"] if command == "plot" else []) + [system] + extra
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue(), argv


def cases(fast: bool):
    for command in sorted(EXTRA):
        if EXTRA[command][1] != fast:
            continue
        for links in LINKS:
            yield pytest.param(command, links, id=f"{command}-swimmer_{links}")
        yield pytest.param(command, None, id=f"{command}-file")


def check_case(command, links, tmp_path):
    if links is None:
        system, name, n = copied_system(tmp_path)
    else:
        system, name, n = f"swimmer_{links}", f"swimmer_{links}", links - 1
    code, out, err, argv = run(command, system, name, n, tmp_path)
    # optimize may also end at its time limit (3) or unconverged (4) after so few iterations: the system was found
    assert code in ((0, 3, 4) if command == "optimize" else (0,)), (argv, err[-2000:])
    assert "FileNotFoundError" not in err and "Traceback" not in err, err
    written = sorted(p.name for p in tmp_path.rglob("*") if p.is_file())
    # The system is named in what the command prints or writes (a figure's name, the saved gait's system).
    assert name in out or any(name in w for w in written) or name in json.dumps(written), (argv, out, written)


@pytest.mark.parametrize("command, links", list(cases(fast=True)))
def test_quick_commands_take_generated_swimmers_and_system_files(command, links, tmp_path):
    check_case(command, links, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("command, links", list(cases(fast=False)))
def test_heavy_commands_take_generated_swimmers_and_system_files(command, links, tmp_path):
    check_case(command, links, tmp_path)


@pytest.mark.parametrize("given, kind", [("swimmer_3", "file"), ("swimmer_12", "file"), ("swimmer_7", "generated"),
                                         ("swimmer_201", "generated"), ("./x.yaml", "file"), ("dir/robot", "file")])
def test_the_resolver_tells_files_from_generated_swimmers(given, kind):
    dut = resolve_system(given)
    assert isinstance(dut, SystemSource) and dut.given == given
    if kind == "file":
        assert dut.links is None and dut.input_files == [dut.path]
        if "/" not in given:  # a shipped name: its file in the shipped folder
            assert dut.path == systems_dir() / f"{given}.yaml" and dut.path.is_file()
    else:
        assert dut.path is None and dut.input_files == [] and dut.links == int(given.split("_")[1])


@pytest.mark.parametrize("given", ["swimmer_2", "swimmer_202", "swimmer", "swimer_3", ""])
def test_the_resolver_refuses_unknown_names_by_name(given):
    from drake_geomp.errors import ConfigError

    with pytest.raises(ConfigError, match=repr(given).replace("'", "'")):
        resolve_system(given)
