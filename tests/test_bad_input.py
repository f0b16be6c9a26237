"""Bad input gives one clear line naming the input, and exit status 1."""

import json
from pathlib import Path

import pytest

from drake_geomp.app import main
from drake_geomp.mechanics import systems_dir

SWIMMER = (systems_dir() / "swimmer_3.yaml").read_text()


def run(capsys, *argv):
    code = main(list(argv))
    err = capsys.readouterr().err.strip()
    return code, err


def write(tmp_path, text, name="mine.yaml"):
    path = Path(tmp_path) / name
    path.write_text(text)
    return str(path)


def test_unknown_system_suggests_the_closest(capsys):
    code, err = run(capsys, "connection", "swimer_3", "--shape", "0.1,0.2")
    assert code == 1 and "swimer_3" in err and "swimmer_3" in err and len(err.splitlines()) == 1


def test_misspelled_key_names_it_the_file_and_the_fix(capsys, tmp_path):
    path = write(tmp_path, SWIMMER.replace("cost_metric:", "cost_metirc:"))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and path in err and "cost_metirc" in err and "cost_metric" in err


def test_misspelled_nested_key(capsys, tmp_path):
    path = write(tmp_path, SWIMMER.replace("  metric: drag", "  metrc: drag", 1))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "metrc" in err and "'metric'" in err


def test_missing_key_names_it(capsys, tmp_path):
    lines = [ln for ln in SWIMMER.splitlines() if not ln.startswith("group:")]
    path = write(tmp_path, "\n".join(lines))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "'group'" in err and "missing" in err


def test_urdf_that_does_not_parse(capsys, tmp_path):
    write(tmp_path, "<robot name='x'><link name='a'></robot>", "broken.urdf")
    path = write(tmp_path, SWIMMER.replace("package://drake_geomp/swimmer_3.urdf", "broken.urdf"))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "broken.urdf" in err and "does not parse" in err and len(err.splitlines()) == 1


def test_missing_urdf(capsys, tmp_path):
    path = write(tmp_path, SWIMMER.replace("package://drake_geomp/swimmer_3.urdf", "nowhere.urdf"))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "nowhere.urdf" in err and "does not exist" in err


def test_a_model_drake_cannot_finalize_is_a_one_line_error_naming_the_file(capsys, tmp_path, monkeypatch):
    # Whatever Finalize() rejects beyond what the URDF checks foresee: Drake's reason, one line,
    # the file and the key, exit 1 (not an internal error).
    from pydrake.multibody.plant import MultibodyPlant

    def refuse(self):
        raise RuntimeError("Finalize(): a made-up reason\n  with a second line of detail")

    monkeypatch.setattr(MultibodyPlant, "Finalize", refuse)
    path = write(tmp_path, SWIMMER)
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and len(err.splitlines()) == 1, err
    assert "mine.yaml" in err and "key 'urdf'" in err and "a made-up reason" in err and "second line" not in err


def test_unknown_body_and_joint_are_named(capsys, tmp_path):
    path = write(tmp_path, SWIMMER.replace("body: link_2", "body: link_22", 1))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "link_22" in err
    path = write(tmp_path, SWIMMER.replace("joint_1: 1.0", "joint_7: 1.0"))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "joint_7" in err


@pytest.mark.parametrize("shape, words", [
    ("0.1", ["2 values", "alpha_1, alpha_2"]),
    ("0.1,0.2,0.3", ["2 values"]),
    ("0.1,nan", ["alpha_2", "nan"]),
    ("0.1,inf", ["alpha_2", "inf"]),
    ("3.0,0.2", ["alpha_1", "outside its limits"]),
    ("a,b", ["comma-separated numbers"]),
])
def test_bad_shapes(capsys, shape, words):
    code, err = run(capsys, "connection", "swimmer_3", "--shape", shape)
    assert code == 1 and len(err.splitlines()) == 1
    for w in words:
        assert w in err


def test_singular_pfaffian_names_the_shape_and_condition(capsys):
    code, err = run(capsys, "connection", "kinematic_snake_3", "--shape", "0,0")
    assert code == 1 and "[0.0, 0.0]" in err and "condition number" in err


def test_cassie_knee_outside_its_range(capsys):
    # The knee range of Cassie is [-2.86, -0.65] rad: -3.0 is past it.
    code, err = run(capsys, "connection", "cassie_reduced", "--shape", "0.5,-3.0,0.5,-1.2")
    assert code == 1 and "knee_left" in err


def test_non_finite_yaml_values_are_named(capsys, tmp_path):
    path = write(tmp_path, SWIMMER.replace("metric: drag\n  length: 0.3333333333333333", "metric: drag\n  length: .nan", 1))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "length" in err
    path = write(tmp_path, SWIMMER.replace("xyz: [0.16666666666666666, 0.0, 0.0]", "xyz: [.inf, 0.0, 0.0]", 1), "inf.yaml")
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    assert code == 1 and "finite" in err


# ------------------------------------------------------- the command line
GOOD_GAIT = {"system": "swimmer_3", "order": 1, "a0": [0.0, 0.0], "a": [[0.5], [0.0]], "b": [[0.0], [0.5]]}


def gait_file(tmp_path, name="gait.json", **changes):
    path = Path(tmp_path) / name
    path.write_text(json.dumps({**GOOD_GAIT, **changes}))
    return str(path)


def one_line_error(code, err, *words):
    assert code == 1, err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)


@pytest.mark.parametrize("shape", ["-0.1,-0.2", "-.1,-.2", "-1e-1,-2e-1"])
def test_negative_shape_values_parse_with_or_without_equals(capsys, shape):
    assert main(["connection", "swimmer_3", "--shape", shape, "--json"]) == 0
    spaced = json.loads(capsys.readouterr().out)
    assert main(["connection", "swimmer_3", f"--shape={shape}", "--json"]) == 0
    joined = json.loads(capsys.readouterr().out)
    assert spaced["shape"] == joined["shape"] == [float(v) for v in shape.split(",")]


@pytest.mark.parametrize("argv, words", [
    (["optimize", "swimmer_3"], ["--out", "required"]),
    (["optimize", "swimmer_3", "--out", "o", "--solver", "nope"], ["--solver", "nope", "snopt"]),
    (["plot", "nosuch", "swimmer_3", "--gait", "g.json", "--out", "o"], ["nosuch", "connection"]),
    (["optimize", "swimmer_3", "--out", "o", "--max-iterations", "1.5"], ["--max-iterations", "1.5"]),
    (["optimize", "swimmer_3", "--out", "o", "--max-iterations", "-5"], ["--max-iterations", "-5"]),
    (["optimize", "swimmer_3", "--out", "o", "--time-limit", "-1"], ["--time-limit", "-1"]),
    (["optimize", "swimmer_3", "--out", "o", "--time-limit", "nan"], ["--time-limit", "nan"]),
    (["animate", "swimmer_3", "--gait", "g.json", "--out", "a.html", "--cycles", "0"], ["--cycles", "0"]),
    (["plot", "connection", "swimmer_3", "--gait", "g.json", "--out", "o", "--grid", "0"], ["--grid", "0"]),
    (["connection", "swimmer_3", "--shape", "0,,0"], ["--shape", "empty entry"]),
    (["connection", "swimmer_3", "--shape", "0.1,0.2", "--bogus"], ["--bogus"]),
    ([], ["COMMAND"]),
])
def test_usage_errors_exit_1_in_one_line(capsys, tmp_path, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    code, err = run(capsys, *argv)
    one_line_error(code, err, *words)
    assert not list(tmp_path.iterdir())


def test_help_exits_0_and_debug_works_after_the_subcommand(capsys):
    assert main(["connection", "--help"]) == 0
    assert "--shape" in capsys.readouterr().out
    code = main(["connection", "swimmer_3", "--shape", "a,b", "--debug"])
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" in err and err.strip().splitlines()[-1].startswith("error: ")



def test_every_study_help_names_the_study_and_its_default_out(capsys):
    from drake_geomp.app.study_command import STUDIES

    # A study has a main(); the other modules of studies/ are figure code the studies share.
    shipped = {p.stem for p in (Path(__file__).resolve().parents[1] / "studies").glob("*.py")
               if p.stem != "__init__" and "\ndef main(" in p.read_text()}
    assert set(STUDIES) == shipped  # every study runs as drake-geomp study NAME
    for name in STUDIES:
        assert main(["study", name, "--help"]) == 0, name
        out = capsys.readouterr().out
        assert out.startswith(f"usage: drake-geomp study {name} "), out[:200]
        assert "output folder (default: " in " ".join(out.split()), name

def refuse_work(monkeypatch):
    """Make loading a system fail loudly: an --out check must come before it."""
    def no_work(*_args, **_kwargs):
        raise AssertionError("a system was loaded before --out was checked")
    monkeypatch.setattr("drake_geomp.mechanics.systems.load_system", no_work)


@pytest.mark.parametrize("command", [
    ["optimize", "swimmer_3"],
    ["plot", "connection", "swimmer_3", "--gait", "g.json"],
    ["animate", "swimmer_3", "--gait", "g.json"],
])
@pytest.mark.parametrize("out, words", [
    ("", ["--out is empty"]),
    ("afile/below", ["'afile' is a file"]),
])
def test_unusable_out_is_refused_before_any_work(capsys, tmp_path, monkeypatch, command, out, words):
    monkeypatch.chdir(tmp_path)
    Path("afile").write_text("x")
    refuse_work(monkeypatch)
    code, err = run(capsys, *command, "--out", out)
    one_line_error(code, err, *words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_out_of_the_wrong_kind_is_refused_before_any_work(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("afile").write_text("x")
    Path("adir").mkdir()
    refuse_work(monkeypatch)
    for argv in (["optimize", "swimmer_3", "--out", "afile"],
                 ["plot", "connection", "swimmer_3", "--gait", "g.json", "--out", "afile"]):
        code, err = run(capsys, *argv)
        one_line_error(code, err, "afile", "existing file")
    code, err = run(capsys, "animate", "swimmer_3", "--gait", "g.json", "--out", "adir")
    one_line_error(code, err, "adir", "existing folder")
    assert Path("afile").read_text() == "x" and not list(Path("adir").iterdir())


# ---------------------------------------------------------- system files
@pytest.mark.parametrize("old, new, words", [
    ("length: 0.3333333333333333", "length: abc", ["constraint_frames[0].length", "number", "'abc'"]),
    ("length: 0.3333333333333333", "length: true", ["constraint_frames[0].length", "number"]),
    ("xyz: [0.16666666666666666, 0.0, 0.0]", "xyz: 5", ["body_frame.xyz", "list"]),
    ("name: swimmer_3", "name: [x", ["not valid YAML", "line 2"]),  # the list runs into line 2
    ("description:", "description: !!python/object/apply:os.system ['true']\nx:", ["line 2", "tags"]),
    ("group: SE2", "group: SE2\ngroup: SO3", ["'group' appears twice", "line 5"]),
    ("joint_1: 1.0", "joint_1: 0.0", ["shape[0].joints.joint_1", "nonzero"]),
    ("joint_2: 1.0", "joint_1: 1.0", ["shape[1].joints.joint_1", "alpha_1"]),
    ("  length: 0.3333333333333333", "  length: 0.3333333333333333\n  drag_ratio: 0", ["constraint_frames[0].drag_ratio"]),
    ("length: 0.3333333333333333", "length: " + "9" * 5000, ["too many digits"]),
])
def test_malformed_system_files_name_the_file_and_key(capsys, tmp_path, old, new, words):
    assert old in SWIMMER
    path = write(tmp_path, SWIMMER.replace(old, new, 1))
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    one_line_error(code, err, path, *words)


def test_unreadable_system_files(capsys, tmp_path):
    cases = {"empty.yaml": (b"", "empty"), "latin.yaml": (SWIMMER.encode() + b"# caf\xe9\n", "UTF-8"),
             "big.yaml": (b"#" * 1_000_001, "at most"), "deep.yaml": (b"a: " + b"[" * 100_000, "nested"),
             "list.yaml": (b"[1, 2]", "mapping")}
    for name, (data, word) in cases.items():
        path = Path(tmp_path) / name
        path.write_bytes(data)
        code, err = run(capsys, "connection", str(path), "--shape", "0.1,0.2")
        one_line_error(code, err, str(path), word)
    code, err = run(capsys, "connection", str(tmp_path) + "/", "--shape", "0.1,0.2")
    one_line_error(code, err, "is a folder")


def drop_frames(text, keep):
    """The system text with only the first ``keep`` constraint frames."""
    head, rest = text.split("constraint_frames:\n")
    frames, tail = rest.split("shape:\n")
    items = ["- " + f for f in frames.split("- ")[1:]]
    return head + "constraint_frames:\n" + "".join(items[:keep]) + "shape:\n" + tail


def test_a_body_no_constraint_holds_has_no_efficiency(capsys, tmp_path):
    # One drag frame on a 3-link chain: the body moves with the shape at no
    # cost, M = D - B^T A = 0; no efficiency exists.
    path = write(tmp_path, drop_frames(SWIMMER, 1))
    gait = gait_file(tmp_path)
    code, err = run(capsys, "displacement", path, "--gait", gait, "--integrator", "fast")
    one_line_error(code, err, path, "'cost_metric'", "shape point", "smallest eigenvalue")
    code, err = run(capsys, "connection", path, "--shape", "0.1,0.2")
    one_line_error(code, err, "[0.1, 0.2]", "smallest eigenvalue")


def test_zero_cost_is_refused(systems):
    from drake_geomp.errors import GaitError
    from drake_geomp.geometry import Gait, efficiency, sample_gait

    dut = systems("swimmer_3")
    samples = sample_gait(dut, Gait.from_dict(GOOD_GAIT))
    assert efficiency(dut, 1.0, samples)["path_length"] > 0
    samples.metric = samples.metric * 0.0
    with pytest.raises(GaitError, match="numerically zero"):
        efficiency(dut, 1.0, samples)


# ------------------------------------------------------------ gait files
@pytest.mark.parametrize("text, words", [
    ("[" * 100_000 + "]" * 100_000, ["nested"]),
    ('{"order": ' + "9" * 5000 + "}", ["too many digits"]),
    (json.dumps({**GOOD_GAIT, "order": True}), ["'order'", "up to 64", "True"]),
    (json.dumps({**GOOD_GAIT, "order": 300000}), ["'order'", "300000"]),
    (json.dumps({**GOOD_GAIT, "a0": [True, 0]}), ["'a0'", "numbers"]),
    (json.dumps({**GOOD_GAIT, "a": [[0.5], [0, 1]]}), ["'a'"]),
    (json.dumps({**GOOD_GAIT, "a0": [0.0] * 201, "a": [[0.0]] * 201, "b": [[0.0]] * 201}), ["'a0'", "200"]),
    ('{"system": "swimmer_3",', ["not valid JSON", "line 1"]),
])
def test_malformed_gait_files_give_one_line(capsys, tmp_path, text, words):
    path = write(tmp_path, text, "gait.json")
    code, err = run(capsys, "displacement", "swimmer_3", "--gait", path)
    one_line_error(code, err, path, *words)


def test_unreadable_gait_files(capsys, tmp_path):
    big = write(tmp_path, " " * 1_000_001, "big.json")
    latin = Path(tmp_path) / "latin.json"
    latin.write_bytes(b'{"system": "caf\xe9"}')
    for path, word in ((big, "at most"), (str(latin), "UTF-8"), (str(tmp_path), "is a folder")):
        code, err = run(capsys, "displacement", "swimmer_3", "--gait", path)
        one_line_error(code, err, word)


def test_huge_coefficients_give_one_line_without_warnings(capsys, tmp_path):
    path = gait_file(tmp_path, a=[[1e300], [0.0]], b=[[0.0], [1e300]])
    code, err = run(capsys, "displacement", "swimmer_3", "--gait", path)
    one_line_error(code, err, "alpha_1", "outside its limits")


def test_chain_sweep_refuses_too_few_links(tmp_path):
    import importlib.util

    from drake_geomp.app import UsageError
    from drake_geomp.errors import UserError

    spec = importlib.util.spec_from_file_location("chain_sweep", Path(__file__).resolve().parents[1] / "studies" / "chain_sweep.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    out = tmp_path / "sweep"
    with pytest.raises(UsageError, match="--links"):
        study.main(["--links", "0", "--out", str(out)])
    config = write(tmp_path, "links: [2]\n", "config.yaml")
    with pytest.raises(UserError, match=r"links \[2\]"):
        study.main(["--config", config, "--out", str(out)])
    assert not out.exists()


@pytest.mark.parametrize("text, words", [("systms: [swimmer_3]\n", ["systms"]), ("a: [\n", ["not a valid"]),
                                         ("systems: 3\n", ["not a valid"])])
def test_a_bad_study_config_is_one_line(capsys, tmp_path, text, words):
    path = write(tmp_path, text, "study.yaml")
    code, err = run(capsys, "study", "swimmer_gaits", "--config", path, "--out", str(tmp_path / "out"))
    assert code == 1 and path in err and all(w in err for w in words) and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()
