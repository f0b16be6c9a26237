"""Bad input gives one clear line naming the input, and exit status 1."""

from pathlib import Path

import pytest

from drake_geomp.cli import main
from drake_geomp.models import systems_dir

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
