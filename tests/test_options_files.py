"""Gait optimisation options in their groups: written grouped, and files written before the groups still read."""

import dataclasses as dc
import importlib.util
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_data

from drake_geomp import (
    CoordinateOptions,
    ExecutableOptions,
    GaitOptimizationOptions,
    QuadratureOptions,
    SolverOptions,
)
from drake_geomp.app import main
from drake_geomp.app.optimization_runs import OptimizationRunConfig
from drake_geomp.app.study_arguments import load_config
from drake_geomp.optimization import grouped_options_data
from drake_geomp.optimization.gait_options import FLAT_NAMES, GROUPS

REPO = Path(__file__).resolve().parents[1]
PROVENANCE = sorted((REPO / "results" / "provenance").glob("*.yaml"))
# Result configs (config.yaml of an optimize run) committed anywhere, and the one written before the groups.
RESULT_CONFIGS = sorted(REPO.glob("results/**/config.yaml")) + sorted((REPO / "tests" / "data").glob("*config*.yaml"))


def study_module(name):
    spec = importlib.util.spec_from_file_location(name, REPO / "studies" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def assert_holds(options: GaitOptimizationOptions, data: dict):
    """Every value of options data (grouped, or flat as written before the groups) is in ``options``."""
    for key, value in data.items():
        if key in GROUPS and isinstance(value, dict):
            for name, v in value.items():
                assert getattr(getattr(options, key), name) == v, f"{key}.{name}"
            continue
        group, name = FLAT_NAMES.get(key, (None, key))
        assert getattr(getattr(options, group) if group else options, name) == value, key


def test_the_flat_names_are_exactly_the_group_fields():
    moved = sorted(FLAT_NAMES.values())
    assert moved == sorted((group, f.name) for group, cls in GROUPS.items() for f in dc.fields(cls))
    assert {f.name: f.default_factory for f in dc.fields(GaitOptimizationOptions) if f.name in GROUPS} == GROUPS


def test_the_old_flat_names_are_not_attributes():
    options = GaitOptimizationOptions()
    assert not [key for key in FLAT_NAMES if key not in GROUPS and hasattr(options, key)]
    with pytest.raises(TypeError, match="max_iterations"):
        GaitOptimizationOptions(max_iterations=5)
    with pytest.raises(TypeError, match="SolverOptions"):  # the flat solver name
        GaitOptimizationOptions(solver="ipopt")


def test_with_changes_fields_of_a_group_and_keeps_the_rest():
    base = GaitOptimizationOptions(solver=SolverOptions(max_iterations=50), step={"x": 0.1})
    changed = base.with_(solver={"time_limit": 5.0}, step={}, executable=ExecutableOptions(period=1.0))
    assert changed.solver == SolverOptions(max_iterations=50, time_limit=5.0)
    assert changed.step == {} and changed.executable.period == 1.0 and changed.coordinates == base.coordinates
    assert base.solver.time_limit == 0.0 and base.step == {"x": 0.1}  # a copy
    with pytest.raises(TypeError):
        base.with_(solver={"max_iteration": 3})
    with pytest.raises(TypeError):
        base.with_(max_iterations=3)


def test_flat_options_data_moves_into_the_groups():
    flat = {"solver": "ipopt", "max_iterations": 40, "objective": "cbvi", "coordinates_update": "round",
            "optimal_coordinates": False, "line_samples": 12, "period": 1.5, "other_directions_band": 0.02}
    grouped = grouped_options_data(flat)
    assert grouped == {"objective": "cbvi", "other_directions_band": 0.02,
                       "solver": {"name": "ipopt", "max_iterations": 40},
                       "coordinates": {"update": "round", "optimal": False},
                       "quadrature": {"line_samples": 12}, "executable": {"period": 1.5}}
    assert grouped_options_data(grouped) == grouped  # grouped data comes back as it is
    mixed = grouped_options_data({"max_iterations": 40, "solver": {"name": "ipopt"}, "nosuch": 1})
    assert mixed == {"solver": {"name": "ipopt", "max_iterations": 40}, "nosuch": 1}  # unknown keys left in place
    with pytest.raises(ValueError, match="max_iterations"):
        grouped_options_data({"max_iterations": 40, "solver": {"max_iterations": 50}})


@pytest.mark.parametrize("path", PROVENANCE, ids=lambda p: p.stem)
def test_every_committed_provenance_config_loads(path):
    """results/provenance/STUDY.yaml (written before the groups) loads into the study's Config, every value kept."""
    schema = study_module(path.stem).Config
    config = load_config(schema, path.read_text())
    data = yaml_load_data(path.read_text())
    for key, value in data.items():
        if key != "options":
            assert np.array_equal(getattr(config, key), value) if isinstance(value, list) else getattr(config, key) == value, key
    if "options" in data:
        assert_holds(config.options, data["options"])
    if "max_iterations" in data.get("options", {}):  # written before the groups
        defaults = schema().options  # the keys the file leaves out (limit_rows, newer than some files) keep them
        for key in set(FLAT_NAMES) - set(data["options"]):
            group, name = FLAT_NAMES[key]
            assert getattr(getattr(config.options, group), name) == getattr(getattr(defaults, group), name), key


def test_some_committed_provenance_holds_flat_options():
    """The migration is exercised by the committed files (if none held flat options, it could go)."""
    assert any("max_iterations" in (yaml_load_data(p.read_text()).get("options") or {}) for p in PROVENANCE)


@pytest.mark.parametrize("path", RESULT_CONFIGS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_committed_result_config_loads(path):
    config = load_config(OptimizationRunConfig, path.read_text())
    data = yaml_load_data(path.read_text())
    assert (config.system, config.direction, config.init) == (data["system"], data["direction"], data["init"])
    assert_holds(config.options, data["options"])
    assert config == load_config(OptimizationRunConfig, yaml_dump_typed(config))


def test_the_flat_result_config_reads_as_its_run_was_asked():
    config = load_config(OptimizationRunConfig, (REPO / "tests" / "data" / "flat_options_config.yaml").read_text())
    assert config.options == GaitOptimizationOptions(solver=SolverOptions(max_iterations=30, progress_every=0.0))


def test_new_files_are_written_grouped_and_read_back():
    options = GaitOptimizationOptions(objective="cbvi", solver=SolverOptions(name="ipopt", rounds=2),
                                      coordinates=CoordinateOptions(update="round"),
                                      quadrature=QuadratureOptions(line_samples=12),
                                      executable=ExecutableOptions(collision_free=True, joint_limit=1.2))
    config = OptimizationRunConfig(system="swimmer_3", direction="x", options=options)
    text = yaml_dump_typed(config)
    written = yaml.safe_load(text)["options"]
    assert written["solver"]["name"] == "ipopt" and written["executable"]["joint_limit"] == 1.2
    assert not set(written) & (set(FLAT_NAMES) - set(GROUPS))
    assert load_config(OptimizationRunConfig, text) == config


@pytest.mark.parametrize("options, key", [("  nosuch_option: 1\n", "nosuch_option"),
                                          ("  solver:\n    nosuch: 1\n", "nosuch"),
                                          ("  max_iterations: 3\n  solver:\n    max_iterations: 4\n", "max_iterations")])
def test_a_bad_options_key_is_named(capsys, tmp_path, options, key):
    path = tmp_path / "study.yaml"
    path.write_text("systems: [swimmer_3]\noptions:\n" + options)
    assert main(["study", "swimmer_gaits", "--config", str(path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip()
    assert key in err and str(path) in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_study_runs_from_flat_options_and_writes_them_grouped(tmp_path):
    """--config with options as written before the groups: the run uses them, its config.yaml is grouped."""
    path = tmp_path / "old.yaml"
    path.write_text("systems: [swimmer_3]\noptions:\n  solver: snopt\n  max_iterations: 3\n  rounds: 1\n"
                    "  progress_every: 0.0\n  line_samples: 24\n")
    out = tmp_path / "out"
    assert main(["study", "swimmer_gaits", "--config", str(path), "--out", str(out)]) in (0, 4)
    written = yaml.safe_load((out / "config.yaml").read_text())["options"]
    assert written["solver"]["max_iterations"] == 3 and written["solver"]["rounds"] == 1
    assert "max_iterations" not in written
