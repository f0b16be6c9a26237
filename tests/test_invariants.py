"""Invariants of the whole command line over generated command lines and files, valid and broken.

Each example builds a sandbox (system and gait files, a URDF, a folder
outside --out, symbolic links), snapshots it (paths, kinds, sizes, mtimes,
hashes), runs ``drake_geomp.app.cli.main`` in-process and checks:

1. only --out changed (its missing parents may be created);
2. no input changed, and nothing that existed under --out changed without
   --overwrite (a study's work folder excepted);
3. a result folder holds nothing or a complete, consistent unit (result.json's
   gait_sha256 is the gait.json beside it), and so does its unfinished/;
and that the exit status is in the README's table, never 2 (every generated
input is valid or a user error), with at most 3 lines on stderr and no
traceback.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from drake_geomp.app import main
from drake_geomp.mechanics import models_dir, systems_dir

SWIMMER = (systems_dir() / "swimmer_3.yaml").read_text()
URDF = (models_dir() / "swimmer_3.urdf").read_text()
GOOD_GAIT = {"system": "swimmer_3", "order": 1, "a0": [0.0, 0.0], "a": [[0.5], [0.0]], "b": [[0.0], [0.5]]}
EXIT_TABLE = {0, 1, 3, 4, 130, 143}
ROOT = hasattr(os, "geteuid") and os.geteuid() == 0

# No shrinking: each example builds a sandbox and runs a command; the assertion messages give its argv.
FAST = settings(max_examples=30, deadline=None, derandomize=True, database=None,
                phases=[Phase.explicit, Phase.generate],
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                       HealthCheck.function_scoped_fixture])
LONG = settings(FAST, max_examples=300)


# The command line's load_system memoised for shipped names, in every test of the module (conftest.py).
pytestmark = pytest.mark.usefixtures("shipped_systems_loaded_once")


# ------------------------------------------------------------- the sandbox
def snapshot(root: Path) -> dict:
    """{relative path: (kind, size, mtime_ns, sha256 or link target)} of everything under root, links not followed."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st_ = p.lstat()
            rel = p.relative_to(root).as_posix()
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir",)
            else:
                try:
                    digest = hashlib.sha256(p.read_bytes()).hexdigest()
                except OSError:
                    digest = "unreadable"
                out[rel] = ("file", st_.st_size, st_.st_mtime_ns, digest)
    return out


def under(rel: str, out_rel: str) -> bool:
    return rel == out_rel or rel.startswith(out_rel.rstrip("/") + "/")


def is_ancestor(rel: str, out_rel: str) -> bool:
    return out_rel.startswith(rel.rstrip("/") + "/")


def check_unit(folder: Path) -> None:
    """A result folder: empty of results, or gait.json + result.json + config.yaml + provenance.json that agree."""
    try:
        if not folder.is_dir() or folder.is_symlink():
            return
    except OSError:  # a name too long to exist
        return
    names = {p.name for p in folder.iterdir()}
    if not names & {"gait.json", "result.json", "config.yaml", "provenance.json"}:
        return
    assert {"gait.json", "result.json", "config.yaml", "provenance.json"} <= names, names
    result = json.loads((folder / "result.json").read_text())
    gait = (folder / "gait.json").read_bytes()
    assert result["gait_sha256"] == hashlib.sha256(gait).hexdigest()
    assert json.loads(gait)["system"] == result["system"]
    assert f"system: {result['system']}" in (folder / "config.yaml").read_text()
    json.loads((folder / "provenance.json").read_text())
    if "unfinished" in names:
        check_unit(folder / "unfinished")


def run_cli(argv):
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main([str(a) for a in argv])
    return code, stdout.getvalue(), stderr.getvalue()


def assert_reported(code, err, argv):
    assert code in EXIT_TABLE, (code, argv, err)
    assert code != 2, (argv, err)
    assert "Traceback" not in err and "bazel-out" not in err, (argv, err)
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) <= 3, (argv, err)
    assert all(len(ln) <= 1200 for ln in lines), (argv, [len(ln) for ln in lines])
    if code == 1:
        assert lines and lines[-1].startswith("error: "), (argv, err)


# --------------------------------------------------------- generated files
def system_text(kind: str, pick) -> tuple:
    """(system YAML text, URDF text or None, valid?) for one way of writing a swimmer_3 file."""
    text, urdf = SWIMMER, None
    if kind == "valid":
        return text, None, True
    if kind == "evil_name":
        return text.replace("name: swimmer_3", f"name: {json.dumps(pick(['../../evil', '/tmp/abs', '..', '.hidden', 'a/b']))}"), None, True
    if kind == "long_name":
        return text.replace("name: swimmer_3", "name: " + "n" * pick([300, 5000, 500_000])), None, True
    if kind == "notation":
        return text.replace("length: 0.3333333333333333", "length: 333e-3"), None, True
    if kind == "alias":
        return text.replace("length: 0.3333333333333333", "length: &l 0.3333333333333333", 1).replace(
            "length: 0.3333333333333333", "length: *l"), None, False
    if kind == "alias_bomb":
        bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
            f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n" for p, c in zip("abcdefgh", "bcdefghi"))
        return bomb + text, None, False
    if kind == "duplicate":
        return text + "cost_metric: power\n", None, False
    if kind == "wrong_type":
        return text.replace("length: 0.3333333333333333", f"length: {json.dumps(pick(['abc', [1], {'a': 1}, True]))}", 1), None, False
    if kind == "huge_field":
        return text.replace("length: 0.3333333333333333", "length: " + json.dumps("x" * 500_000), 1), None, False
    if kind == "world":
        return text.replace("body_frame:\n  body: link_2", "body_frame:\n  body: world", 1), None, False
    if kind == "negative_drag":
        return text.replace("length: 0.3333333333333333", "length: 0.3333333333333333\n  drag_coefficient: -1.0", 1), None, False
    # A URDF of its own, broken in one way.
    text = text.replace("package://drake_geomp/swimmer_3.urdf", "robot.urdf")
    if kind == "urdf_limits":
        urdf = URDF.replace('<limit lower="-2.5" upper="2.5"/>', '<limit lower="2.5" upper="-2.5"/>', 1)
    elif kind == "urdf_loop":
        urdf = URDF.replace("</robot>", '<joint name="j_loop" type="revolute"><parent link="link_3"/>'
                                        '<child link="link_1"/><axis xyz="0 0 1"/></joint></robot>')
    elif kind == "urdf_mass":
        urdf = URDF.replace('<mass value="0.333333333333"/>', '<mass value="-1"/>', 1)
    elif kind == "urdf_inertia":
        urdf = URDF.replace('ixx="1.66666666667e-05"', 'ixx="1"', 1)
    elif kind == "urdf_xml":
        urdf = URDF[: len(URDF) // 2]
    else:
        raise AssertionError(kind)
    return text, urdf, False


SYSTEM_KINDS = ["valid", "evil_name", "long_name", "notation", "alias", "alias_bomb", "duplicate", "wrong_type",
                "huge_field", "world", "negative_drag", "urdf_limits", "urdf_loop", "urdf_mass", "urdf_inertia",
                "urdf_xml"]


def gait_text(kind: str, pick) -> tuple:
    if kind == "valid":
        return json.dumps(GOOD_GAIT), True
    if kind == "duplicate":
        return json.dumps(GOOD_GAIT)[:-1] + ', "order": 1}', False
    if kind == "wrong_type":
        return json.dumps({**GOOD_GAIT, pick(["order", "a0", "a"]): pick(["x", None, True, [[]]])}), False
    if kind == "huge_system":
        return json.dumps({**GOOD_GAIT, "system": "s" * 500_000}), False
    if kind == "truncated":
        return json.dumps(GOOD_GAIT)[:20], False
    raise AssertionError(kind)


GAIT_KINDS = ["valid", "valid", "duplicate", "wrong_type", "huge_system", "truncated"]
OUT_KINDS = ["new", "nested", "empty_dir", "existing_file", "dangling", "link_outside", "long_name", "the_gait",
             "the_system", "the_urdf", "unwritable", "earlier_result"]


def draw_case(data, commands):
    """(command, system kind, gait kind, out kind, overwrite, pick) from hypothesis's ``data``.

    Choices are uniform (a seeded random.Random drawn by hypothesis, so examples are reproducible): hypothesis's
    own draws favour the first entries of a list.
    """
    rng = data.draw(st.randoms(use_true_random=False), label="choices")
    pick = rng.choice
    # Valid inputs often enough that the commands also run to the end and write.
    return (pick(commands), pick(SYSTEM_KINDS + ["valid"] * 25), pick(GAIT_KINDS + ["valid"] * 12),
            pick(OUT_KINDS + ["new"] * 12 + ["earlier_result"] * 2), pick([True, False]), pick)


def build(tmp: Path, system_kind, gait_kind, out_kind, command, pick):
    """The sandbox's files; returns (system arg, gait path, out path, inputs, out is a folder?)."""
    inp, outside = tmp / "in", tmp / "outside"
    inp.mkdir()
    outside.mkdir()
    (outside / "keep.txt").write_text("keep")
    text, urdf, _ = system_text(system_kind, pick)
    (inp / "robot.yaml").write_text(text)
    if urdf is not None:
        (inp / "robot.urdf").write_text(urdf)
    gait, _ = gait_text(gait_kind, pick)
    (inp / "gait.json").write_text(gait)
    system = str(inp / "robot.yaml") if pick([True, False]) or system_kind != "valid" else "swimmer_3"
    inputs = [inp / "robot.yaml", inp / "gait.json"] + ([inp / "robot.urdf"] if urdf else [])
    folder = command in ("optimize", "plot", "study", "plan")
    suffix = "" if folder else (".json" if command == "explore" else ".html")
    out = tmp / "work" / f"out{suffix}"
    (tmp / "work").mkdir()
    if out_kind == "nested":
        out = tmp / "work" / "a" / "b" / f"out{suffix}"
    elif out_kind == "empty_dir":
        out.mkdir()
    elif out_kind == "existing_file":
        out.write_text("earlier")
    elif out_kind == "dangling":
        out.symlink_to(tmp / "nowhere")
    elif out_kind == "link_outside":
        out.symlink_to(outside if folder else outside / "keep.txt")
    elif out_kind == "long_name":
        out = tmp / "work" / ("l" * 300 + suffix)
    elif out_kind == "the_gait":
        out = inp / "gait.json"
    elif out_kind == "the_system":
        out = inp / "robot.yaml"
    elif out_kind == "the_urdf":
        out = (inp / "robot.urdf") if urdf else models_dir() / "swimmer_3.urdf"
    elif out_kind == "unwritable":
        locked = tmp / "work" / "locked"
        locked.mkdir()
        out = locked / f"out{suffix}"
        os.chmod(locked, 0o500)
    elif out_kind == "earlier_result":
        if folder:
            write_unit(out)
        else:
            out.write_text("earlier")
    return system, inp / "gait.json", out, inputs, folder


def write_unit(folder: Path, gait=None, system="swimmer_3"):
    """A complete earlier result (its gait, a result.json naming its hash, config.yaml, provenance.json)."""
    folder.mkdir(parents=True, exist_ok=True)
    gait = gait or {**GOOD_GAIT, "a": [[0.4], [0.0]], "b": [[0.0], [0.4]]}
    (folder / "gait.json").write_text(json.dumps(gait))
    digest = hashlib.sha256((folder / "gait.json").read_bytes()).hexdigest()
    (folder / "result.json").write_text(json.dumps({"system": system, "direction": "x", "outcome": "solved",
                                                    "efficiency_exact": 0.1, "gait_sha256": digest}))
    (folder / "config.yaml").write_text(f"system: {system}\ndirection: x\n")
    (folder / "provenance.json").write_text("{}")


def argv_for(command, system, gait, out, overwrite, pick):
    tail = ["--overwrite"] if overwrite else []
    if command == "systems":
        return ["systems", "--json"]
    if command == "connection":
        return ["connection", system, "--shape", pick(["0.1,0.2", "0.1", "9,9"])]
    if command == "displacement":
        return ["displacement", system, "--gait", gait, "--integrator", "fast"]
    if command == "coordinates":
        return ["coordinates", system, "--gait", gait]
    if command == "check":
        return ["check", system, "--gait", gait] + pick([[], ["--period", "1e-300"], ["--period", "2"]])
    if command == "plot":
        return ["plot", "connection", system, "--gait", gait, "--out", out, "--grid", "2"] + tail
    if command == "animate":
        return ["animate", system, "--gait", gait, "--out", out, "--cycles", "1"] + tail
    if command == "optimize":
        extra = pick([["--max-iterations", "1"], ["--time-limit", "1"], ["--torque-limits"],
                      ["--time-limit", "1e-9"], ["--max-iterations", "1", "--init", gait]])
        return ["optimize", system, "--out", out, "--time-limit", "5"] + extra + tail
    if command == "explore":  # serves for a moment when everything is valid (nothing is saved without a click)
        return ["explore", system, "--gait", gait, "--save", out, "--duration", "0.01"] + tail
    if command == "plan":  # the file given as both gaits; no run in Drake (the plan alone)
        return ["plan", system, "--goal", pick(["0.2,0.1,0.3", "0.2,0", "0,0,0", "0.1,0,nan"]), "--execute", "none",
                "--gaits", f"x={gait}", "--gaits", f"theta={gait}", "--out", out] + tail
    if command == "study":
        return ["study", "swimmer_gaits", "--systems", pick(["nosuch_system", system]), "--out", out,
                "--config", gait]
    raise AssertionError(command)


def check_example(case):
    command, system_kind, gait_kind, out_kind, overwrite, pick = case
    if out_kind == "unwritable" and ROOT:
        out_kind = "new"  # permission bits do not stop root
    with tempfile.TemporaryDirectory(prefix="drake_geomp_inv_") as tmp:
        tmp = Path(tmp)
        try:
            system, gait, out, inputs, folder = build(tmp, system_kind, gait_kind, out_kind, command, pick)
            argv = argv_for(command, system, gait, out, overwrite, pick)
            protected = {p: p.read_bytes() for p in inputs} | {models_dir() / "swimmer_3.urdf": URDF.encode()}
            before = snapshot(tmp)
            code, _out, err = run_cli(argv)
            after = snapshot(tmp)
            assert_reported(code, err, argv)
            writes = command in ("plot", "animate", "optimize", "explore", "study", "plan")
            out_rel = out.relative_to(tmp).as_posix() if out.is_relative_to(tmp) else None
            changed = {k for k in before.keys() | after.keys() if before.get(k) != after.get(k)}
            for rel in changed:  # 1. only --out changes (and its missing parents appear)
                assert writes and out_rel is not None, (argv, rel, err)
                assert under(rel, out_rel) or (is_ancestor(rel, out_rel) and rel not in before), (argv, rel)
            for path, data in protected.items():  # 2. inputs are read-only
                assert path.read_bytes() == data, (argv, path)
            existed = {k for k in changed if k in before and before[k][0] == "file"}
            if existed and command != "study":  # 2. nothing existing replaced without --overwrite
                assert overwrite, (argv, existed)
            if command == "optimize":  # 3. a result folder is one unit
                check_unit(out)
            if out_kind in ("the_gait", "the_system", "the_urdf", "dangling", "link_outside", "long_name") and writes:
                assert code == 1, (argv, code, err)
            if system_kind == "evil_name" and code == 0 and command == "plot":
                written = [k for k in after if k not in before]
                assert written and all(under(k, out_rel) for k in written)
        finally:
            for dirpath, dirnames, _ in os.walk(tmp):
                for d in dirnames:
                    with contextlib.suppress(OSError):
                        os.chmod(Path(dirpath) / d, 0o755)


# The commands that write come up twice as often as those that only read.
CHEAP = ["systems", "connection", "displacement", "coordinates", "check", "study", "plan"] + 2 * [
    "plot", "animate", "explore", "optimize"]


@FAST
@given(st.data())
def test_generated_command_lines_keep_the_invariants(data):
    check_example(draw_case(data, CHEAP))


@pytest.mark.slow
@LONG
@given(st.data())
def test_generated_command_lines_keep_the_invariants_long(data):
    check_example(draw_case(data, CHEAP))


# ------------------------------------------------------- targeted examples
def test_a_file_derived_name_stays_inside_out(tmp_path):
    """A system named ../../evil: plot writes its figures inside --out, under a harmless name."""
    (tmp_path / "robot.yaml").write_text(SWIMMER.replace("name: swimmer_3", 'name: "../../evil"'))
    (tmp_path / "gait.json").write_text(json.dumps({**GOOD_GAIT, "system": "../../evil"}))
    out = tmp_path / "deep" / "er" / "out"
    before = snapshot(tmp_path)
    code, stdout, err = run_cli(["plot", "connection", tmp_path / "robot.yaml", "--gait", tmp_path / "gait.json",
                                 "--out", out, "--grid", "2"])
    assert code == 0, err
    new = sorted(k for k in snapshot(tmp_path) if k not in before)
    assert sorted(p.name for p in out.iterdir()) == ["connection_ccf_.._.._evil.pdf", "connection_ccf_.._.._evil.png"]
    assert all(k.startswith("deep") for k in new) and not (tmp_path / "evil.png").exists()
    assert "connection_ccf_.._.._evil.png" in stdout



def test_no_module_joins_a_name_from_a_file_into_a_path_unsanitised():
    """Every ``folder / f"{...name...}"`` join in the package and the studies goes through path_in (safe_name)."""
    import re

    root = Path(__file__).resolve().parents[1]
    join = re.compile(r"/\s*f[\"'][^\"']*\{[^}]*name[^}]*\}")
    found = []
    for path in sorted([*(root / "drake_geomp").rglob("*.py"), *(root / "studies").glob("*.py")]):
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if join.search(line):
                found.append(f"{path.relative_to(root)}:{number}: {line.strip()}")
    assert not found, "names joined into paths without path_in:\n" + "\n".join(found)

def test_existing_outputs_need_overwrite_and_inputs_never_do(tmp_path):
    gait = tmp_path / "g.json"
    gait.write_text(json.dumps(GOOD_GAIT))
    (tmp_path / "a.html").write_text("earlier")
    code, _, err = run_cli(["animate", "swimmer_3", "--gait", gait, "--out", tmp_path / "a.html", "--cycles", "1"])
    assert code == 1 and "--overwrite" in err and (tmp_path / "a.html").read_text() == "earlier"
    for out in (gait, systems_dir() / "swimmer_3.yaml", models_dir() / "swimmer_3.urdf"):
        data = out.read_bytes()
        code, _, err = run_cli(["animate", "swimmer_3", "--gait", gait, "--out", out, "--cycles", "1", "--overwrite"])
        assert code == 1 and "input" in err and out.read_bytes() == data, err
    link = tmp_path / "link.html"
    link.symlink_to(gait)
    code, _, err = run_cli(["animate", "swimmer_3", "--gait", gait, "--out", link, "--cycles", "1", "--overwrite"])
    assert code == 1 and gait.read_text() == json.dumps(GOOD_GAIT), err
    code, _, err = run_cli(["plot", "connection", "swimmer_3", "--gait", gait, "--out", tmp_path, "--grid", "2"])
    assert code == 0, err
    first = (tmp_path / "connection_ccf_swimmer_3.png").read_bytes()
    code, _, err = run_cli(["plot", "connection", "swimmer_3", "--gait", gait, "--out", tmp_path, "--grid", "2"])
    assert code == 1 and "--overwrite" in err and (tmp_path / "connection_ccf_swimmer_3.png").read_bytes() == first
    assert run_cli(["plot", "connection", "swimmer_3", "--gait", gait, "--out", tmp_path, "--grid", "3",
                    "--overwrite"])[0] == 0


@pytest.mark.parametrize("out_kind", ["dangling", "link_outside", "long_name", "file_in_way"])
def test_unusable_out_is_refused_before_any_work(tmp_path, monkeypatch, out_kind):
    def no_work(*_a, **_k):
        raise AssertionError("a system was loaded before --out was checked")

    monkeypatch.setattr("drake_geomp.mechanics.systems.load_system", no_work)
    (tmp_path / "elsewhere").mkdir()
    out = tmp_path / "out"
    if out_kind == "dangling":
        out.symlink_to(tmp_path / "nowhere")
    elif out_kind == "link_outside":
        out.symlink_to(tmp_path / "elsewhere")
    elif out_kind == "long_name":
        out = tmp_path / ("x" * 256)
    else:
        (tmp_path / "file").write_text("x")
        out = tmp_path / "file" / "out"
    code, _, err = run_cli(["optimize", "swimmer_3", "--out", out])
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    assert not any((tmp_path / "elsewhere").iterdir()) and not (tmp_path / "nowhere").exists()


def test_a_nearly_full_disk_is_refused_before_any_work(tmp_path, monkeypatch):
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda _p: usage(10**9, 10**9 - 1000, 1000))
    code, _, err = run_cli(["optimize", "swimmer_3", "--out", tmp_path / "out"])
    assert code == 1 and "1000 bytes are free" in err and not (tmp_path / "out").exists()


@pytest.mark.skipif(ROOT, reason="permission bits do not stop root")
def test_unreadable_inputs_and_unwritable_outputs_exit_1(tmp_path):
    gait = tmp_path / "g.json"
    gait.write_text(json.dumps(GOOD_GAIT))
    os.chmod(gait, 0)
    code, _, err = run_cli(["displacement", "swimmer_3", "--gait", gait, "--integrator", "fast"])
    assert code == 1 and "g.json" in err
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    code, _, err = run_cli(["optimize", "swimmer_3", "--out", locked / "out"])
    assert code == 1 and "permission" in err


def test_os_errors_on_the_users_paths_exit_1_in_one_line(tmp_path, monkeypatch):
    """A full disk (ENOSPC) while the result is written: one line, exit 1, nothing half-written."""
    import errno

    from drake_geomp.files import atomic_files

    write_unit(tmp_path / "D")
    before = snapshot(tmp_path)
    original = atomic_files.os.replace

    def full(src, dst):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(atomic_files.os, "replace", full)
    code, _, err = run_cli(["optimize", "swimmer_3", "--out", tmp_path / "D", "--overwrite", "--time-limit", "30"])
    monkeypatch.setattr(atomic_files.os, "replace", original)
    assert code == 1 and "No space left" in err and len(err.strip().splitlines()) == 1, err
    assert snapshot(tmp_path) == before


def test_long_values_are_echoed_short(tmp_path):
    gait = tmp_path / "g.json"
    gait.write_text(json.dumps({**GOOD_GAIT, "system": "s" * 500_000}))
    code, _, err = run_cli(["displacement", "swimmer_3", "--gait", gait])
    assert code == 1 and len(err) < 1200 and "characters)" in err and "g.json" in err, err[:300]
    code, _, err = run_cli(["connection", "swimmer_3", "--shape", "1," * 100_000])
    assert code == 1 and len(err) < 1200


@pytest.mark.parametrize("kind, words", [
    ("alias", ["anchor &l", "line 13"]), ("alias_bomb", ["anchor &a", "line 1"]), ("duplicate", ["'cost_metric'", "twice"]),
    ("world", ["body_frame.body", "world"]), ("urdf_limits", ["robot.urdf", "joint 'joint_1'", "lower > upper"]),
    ("urdf_loop", ["robot.urdf", "'j_loop'", "'joint_1'", "loop"]), ("urdf_mass", ["robot.urdf", "link 'link_1'", "mass"]),
    ("urdf_inertia", ["robot.urdf", "link 'link_1'", "triangle"]), ("negative_drag", ["drag_coefficient"]),
])
def test_broken_system_files_name_the_file_and_key(tmp_path, kind, words):
    text, urdf, valid = system_text(kind, None)
    assert not valid
    (tmp_path / "robot.yaml").write_text(text)
    if urdf:
        (tmp_path / "robot.urdf").write_text(urdf)
    code, _, err = run_cli(["connection", tmp_path / "robot.yaml", "--shape", "0.1,0.2"])
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    assert all(w in err for w in words), (words, err)
    assert "bazel-out" not in err


def test_numbers_in_every_notation_are_read(tmp_path):
    (tmp_path / "robot.yaml").write_text(SWIMMER.replace("length: 0.3333333333333333", "length: 333e-3"))
    code, out, err = run_cli(["connection", tmp_path / "robot.yaml", "--shape", "0.1,0.2", "--json"])
    assert code == 0, err
    reference = run_cli(["connection", "swimmer_3", "--shape", "0.1,0.2", "--json"])[1]
    assert json.loads(out)["A"] != json.loads(reference)["A"]  # 0.333 is not 1/3: the value was read


def test_duplicate_keys_in_a_gait_are_refused(tmp_path):
    gait = tmp_path / "g.json"
    gait.write_text(json.dumps(GOOD_GAIT)[:-1] + ', "order": 2}')
    code, _, err = run_cli(["displacement", "swimmer_3", "--gait", gait])
    assert code == 1 and "'order' appears twice" in err


def test_options_that_do_not_apply_are_refused_before_any_work(tmp_path, monkeypatch):
    from drake_geomp.optimization import gait_program

    monkeypatch.setattr(gait_program.GaitRound, "evaluate", lambda *_: pytest.fail("evaluated"))
    code, _, err = run_cli(["optimize", "swimmer_3", "--torque-limits", "--out", tmp_path / "o"])
    assert code == 1 and "--torque-limits" in err and not (tmp_path / "o").exists()
    gait = tmp_path / "g.json"
    gait.write_text(json.dumps(GOOD_GAIT))
    code, _, err = run_cli(["check", "swimmer_3", "--gait", gait, "--period", "1e-300"])
    assert code == 1 and "--period" in err


def test_a_tiny_time_limit_is_not_an_interruption(tmp_path):
    code, _, err = run_cli(["optimize", "swimmer_3", "--time-limit", "1e-9", "--out", tmp_path / "o"])
    assert code in (1, 3) and "--time-limit" in err, (code, err)
    assert not (tmp_path / "o").exists() or code == 3
    assert sorted(p.name for p in tmp_path.iterdir()) in ([], ["o"])


def test_a_result_folder_holding_other_files_or_its_inputs_is_refused(tmp_path):
    (tmp_path / "D").mkdir()
    (tmp_path / "D" / "notes.txt").write_text("mine")
    code, _, err = run_cli(["optimize", "swimmer_3", "--out", tmp_path / "D", "--overwrite"])
    assert code == 1 and "notes.txt" in err and (tmp_path / "D" / "notes.txt").read_text() == "mine"
    write_unit(tmp_path / "E")
    code, _, err = run_cli(["optimize", "swimmer_3", "--out", tmp_path / "E", "--overwrite",
                            "--init", tmp_path / "E" / "gait.json"])
    assert code == 1 and "input" in err
    check_unit(tmp_path / "E")


def test_studies_check_their_systems_before_writing(tmp_path):
    out = tmp_path / "out"
    write_unit(out / "swimmer_3")
    before = snapshot(tmp_path)
    code, _, err = run_cli(["study", "swimmer_gaits", "--systems", "swimmer_3", "nosuch", "--out", out])
    assert code == 1 and "nosuch" in err
    assert snapshot(tmp_path) == before


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.text(max_size=400))
def test_safe_name_is_one_harmless_path_component(text):
    from drake_geomp.files import path_in, safe_name
    from drake_geomp.files.output_paths import SAFE_NAME_CHARS

    name = safe_name(text)
    assert name not in ("", ".", "..") and not name.startswith(".") and "/" not in name and "\x00" not in name
    assert len(name.encode()) <= SAFE_NAME_CHARS <= 255
    assert path_in("out", text, ".png").parent == Path("out")
    if len(text) >= SAFE_NAME_CHARS:  # long names that differ only at the end stay apart
        assert safe_name(text + "x") != safe_name(text + "y")
