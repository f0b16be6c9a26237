"""Model files: every one parses, the generated ones are current, and they ship in the wheel."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from build_models import shipped_chain_models
from pydrake.multibody.plant import MultibodyPlant

from drake_geomp.mechanics import load_system, model_url, models_dir, shipped_system_names
from drake_geomp.mechanics.models import add_models

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("urdf", sorted(p.name for p in models_dir().glob("*.urdf")))
def test_every_model_parses_and_finalizes_by_package_url(urdf):
    plant = MultibodyPlant(0.0)
    add_models(plant, model_url(urdf))
    plant.Finalize()
    assert plant.num_positions() > 7


@pytest.mark.parametrize("name", shipped_system_names())
def test_every_system_file_loads(systems, name):
    system = systems(name)
    assert system.n == len(system.config.shape) > 0
    assert system.name == name


def test_generated_models_and_systems_are_current():
    stale = [rel for rel, text in shipped_chain_models() if (models_dir().parent / rel).read_text() != text]
    assert not stale, f"regenerate with python models/build_models.py: {stale}"


def test_models_ship_in_a_non_editable_install(tmp_path):
    target = tmp_path / "site"
    pip = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target)]
    subprocess.run(pip + [str(ROOT)], check=True, capture_output=True)
    script = textwrap.dedent("""
        import drake_geomp, drake_geomp.mechanics.models as m
        from drake_geomp import load_system
        s = load_system("swimmer_3")
        print(drake_geomp.__file__); print(m.models_dir()); print(s.n)
    """)
    env = dict(os.environ, PYTHONPATH=str(target))
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    assert out[0].startswith(str(target)) and out[1].startswith(str(target)), out
    assert out[2] == "2"
    # The shipped gaits and families are package data, found from the installed tree alone (run where no
    # results/ folder is beside it), and they are the source tree's files.
    script = textwrap.dedent("""
        import sys
        from drake_geomp.files import shipped_family, shipped_gait, shipped_results_folder
        print(shipped_results_folder()); print(shipped_gait(sys.argv[1])); print(len(shipped_family(sys.argv[1], "x")))
        from drake_geomp import load_system
        from drake_geomp.app import starting_gait
        print(starting_gait(load_system(sys.argv[1]), None)[1].replace(" ", "_"))  # the explorer's default
    """)
    out = subprocess.run([sys.executable, "-c", script, "swimmer_3"], cwd=tmp_path, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    assert out[0].startswith(str(target)) and out[1].startswith(str(target)), out
    assert Path(out[1]).read_bytes() == (ROOT / "results" / "gaits" / "swimmer_3.json").read_bytes()
    assert int(out[2]) == len(list((ROOT / "results" / "gaits" / "families" / "swimmer_3_x").glob("*.json"))) > 0
    assert out[3] == "the_shipped_gait_swimmer_3.json"  # not the reference gait
    shipped = {p.relative_to(ROOT / "results").as_posix() for p in (ROOT / "results" / "gaits").rglob("*.json")}
    installed = {p.relative_to(target / "drake_geomp" / "results").as_posix()
                 for p in (target / "drake_geomp" / "results").rglob("*") if p.is_file()}
    assert installed == shipped  # every gait, and only the gaits, of results/
    # Every module of the source tree is installed, and imports from the installed tree alone.
    modules = sorted(".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
                     for p in (ROOT / "drake_geomp").rglob("*.py") if p.stem != "__main__")
    script = "import importlib, sys\nfor m in sys.argv[1:]:\n    assert importlib.import_module(m).__file__.startswith(%r), m" % str(target)
    run = subprocess.run([sys.executable, "-c", script, *modules], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]


def test_user_system_with_relative_urdf_path(tmp_path):
    (tmp_path / "robot.urdf").write_text((models_dir() / "swimmer_3.urdf").read_text())
    text = (models_dir().parent / "systems" / "swimmer_3.yaml").read_text()
    (tmp_path / "mine.yaml").write_text(text.replace("package://drake_geomp/swimmer_3.urdf", "robot.urdf"))
    system = load_system(str(tmp_path / "mine.yaml"))
    assert system.n == 2


def test_shipped_results_in_a_source_checkout_are_the_top_level_results_folder(tmp_path):
    from drake_geomp.files import shipped_family, shipped_gait, shipped_results_folder

    results = ROOT / "results"
    assert shipped_results_folder() == results
    for path in sorted((results / "gaits").glob("*.json")):
        assert shipped_gait(path.stem) == path
    assert shipped_gait("no_such_system") is None and shipped_family("swimmer_3", "y") == []
    for family in sorted((results / "gaits" / "families").iterdir()):
        name, kind = family.name.rsplit("_", 1)
        assert shipped_family(name, kind) == sorted(family.glob("*.json"))
    # Another folder of the same layout is read instead when given.
    (tmp_path / "gaits").mkdir()
    (tmp_path / "gaits" / "swimmer_3.json").write_text((results / "gaits" / "swimmer_6.json").read_text())
    assert shipped_gait("swimmer_3", tmp_path) == tmp_path / "gaits" / "swimmer_3.json"
    assert shipped_family("swimmer_3", "x", tmp_path) == []
