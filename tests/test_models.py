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
