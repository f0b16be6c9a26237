"""Smoke tests: each study runs on a tiny configuration into a temporary folder."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def load_study(name):
    spec = importlib.util.spec_from_file_location(name, STUDIES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_predicted_vs_simulated_smoke(tmp_path):
    study = load_study("predicted_vs_simulated")
    rows = study.run(study.Config(systems=["swimmer_3", "cassie_reduced"], amplitudes=[0.1, 0.3]), tmp_path)
    assert len(rows) == 4
    for stem in ("predicted_vs_simulated.csv", "predicted_vs_simulated.md", "predicted_vs_simulated.png",
                 "predicted_vs_simulated.pdf", "provenance.json", "config.yaml"):
        assert (tmp_path / stem).is_file(), stem
    assert json.loads((tmp_path / "provenance.json").read_text())["package"] == "drake_geomp"
    # Small gaits: the cBVI is close to the exact displacement, closer than the BVI.
    small = [r for r in rows if r["amplitude"] == 0.1]
    for r in small:
        assert r["rel_error_cbvi"] < 0.1 and r["rel_error_cbvi"] < r["rel_error_bvi"]
    assert not list(tmp_path.glob(".*tmp"))


def test_optimal_coordinates_smoke(tmp_path):
    study = load_study("optimal_coordinates")
    config = study.Config(systems=["swimmer_3", "cassie_reduced"], amplitudes=[0.6], optimal_gaits="",
                          figure_systems=["swimmer_3"])
    rows = study.run(config, tmp_path)
    assert len(rows) == 2
    for r in rows:
        assert r["rel_error_optimal"] < r["rel_error_original"]
    assert (tmp_path / "displacement_over_cycle.png").is_file() and (tmp_path / "optimal_coordinates.md").is_file()


def test_swimmer_gaits_smoke(tmp_path):
    study = load_study("swimmer_gaits")
    from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions

    config = study.Config(systems=["swimmer_3"], options=GaitOptimizationOptions(solver=SolverOptions(rounds=1, progress_every=0)))
    rows = study.run(config, tmp_path)
    assert rows[0]["efficiency_exact"] > 0.1
    assert (tmp_path / "swimmer_3" / "gait.json").is_file() and (tmp_path / "swimmer_gaits.md").is_file()


def test_cassie_gaits_smoke(tmp_path):
    study = load_study("cassie_gaits")
    from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions

    config = study.Config(reduced_only=True, options=GaitOptimizationOptions(solver=SolverOptions(rounds=1, progress_every=0)))
    rows = study.run(config, tmp_path)
    assert rows[0]["system"] == "cassie_reduced" and rows[0]["efficiency_exact"] > 0.1
    assert (tmp_path / "cassie_gaits.csv").is_file() and (tmp_path / "cassie_reduced" / "result.json").is_file()


@pytest.mark.slow
def test_validate_with_multibody_smoke(tmp_path):
    study = load_study("validate_with_multibody")
    config = study.Config(cassie_systems=["cassie_reduced"], gaits_folder="", periods=[1], eps=[])
    free_fall, drag = study.run(config, tmp_path)
    assert free_fall[0]["relative_error"] < 1e-6 and not drag
    # The simulation's own error (a tighter accuracy): free fall is the prediction's physics, so the
    # difference is no larger than it.
    row = free_fall[0]
    assert 0 < row["simulation_error_rad"] < 1e-6
    assert (row["difference_attributed_to"] == "physics") == (row["rotation_error_rad"] > row["simulation_error_rad"])
    assert (tmp_path / "free_fall.md").is_file()
    assert (tmp_path / "cassie_reduced_1_periods.html").stat().st_size > 100000


@pytest.mark.slow
def test_paper_figures_smoke(tmp_path):
    study = load_study("paper_figures")
    study.run(study.Config(swimmers=["swimmer_3", "swimmer_6"], cassie=["cassie_reduced"], grid=9), tmp_path)
    for stem in ("connection_ccf_swimmer_3.png", "swimmer_gaits.png", "swimmer_gaits.pdf", "cassie_gaits.png"):
        assert (tmp_path / stem).stat().st_size > 1000, stem
    from drake_geomp.visualization import chromium_available

    assert (tmp_path / "cassie_renders.png").is_file() == chromium_available()  # skipped only without chromium


def test_subspace_figures_smoke(tmp_path):
    study = load_study("subspace_figures")
    rows = study.run(study.Config(systems=["swimmer_6"], grid=9), tmp_path)
    # Never clipped, so these could fail; 1e-9 is the round-off of the SVD.
    assert 0 <= rows[0]["capture_rate_min"] <= rows[0]["capture_rate_max"] <= 1 + 1e-9
    for name in ("subspace_swimmer_6.png", "subspace_analysis.md", "capture_readings.csv", "provenance.json"):
        assert (tmp_path / name).is_file(), name
    report = (tmp_path / "subspace_analysis.md").read_text()
    assert "swimmer_6" in report and "surface_integrated" in report


def test_animations_smoke(tmp_path):
    study = load_study("animations")
    written = study.run(study.Config(systems=["swimmer_3"], cycles=1), tmp_path)
    assert len(written) == 1 and (tmp_path / "swimmer_3.html").stat().st_size > 100000


def test_chain_sweep_smoke(tmp_path):
    study = load_study("chain_sweep")
    rows = study.run(study.Config(links=[3, 5], seeds=[0], workers=2), tmp_path)
    assert len(rows) == 2 and (tmp_path / "chain_sweep.md").is_file()


@pytest.mark.slow
def test_paper_scheme_smoke(tmp_path):
    study = load_study("paper_scheme")
    from drake_geomp.analysis import optimal_displacement_report

    config = study.Config(systems=["swimmer_3"], max_iterations=5, progress_every=0)
    rows = study.run(config, tmp_path)
    assert [(r["scheme"], r["objective"], r["coordinates_update"]) for r in rows] == [
        ("paper", "cbvi", "evaluation"), ("default", "exact", "hybrid")]
    # Both schemes start from the swimmer study's seed and improve on it, measured the same way.
    system = load_study("paper_scheme").cached_system("swimmer_3")
    seed, label = study.seed_for(system, config)
    start = optimal_displacement_report(system, seed, exact="simulator")["efficiency"]
    assert all(r["seed"] == label == "circle" and r["efficiency_exact"] > start for r in rows)
    for scheme in ("paper", "default"):
        assert (tmp_path / f"swimmer_3.{scheme}.gait.json").is_file()
    assert (tmp_path / "paper_scheme.md").is_file() and (tmp_path / "provenance.json").is_file()


def test_regenerate_results_smoke(tmp_path):
    """The gait study runs first and the table study reads the gait it published, both recorded."""
    study = load_study("regenerate_results")
    from drake_geomp.errors import UserError
    from drake_geomp.files import sha256
    from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions

    overrides = {"swimmer_gaits": {"systems": ["swimmer_3"], "options": GaitOptimizationOptions(solver=SolverOptions(rounds=1, progress_every=0))},
                 "optimal_coordinates": {"systems": ["swimmer_3"], "amplitudes": [0.6], "figure_systems": ["swimmer_3"]}}
    results = tmp_path / "results"
    config = study.Config(studies=["optimal_coordinates", "swimmer_gaits"], work=str(tmp_path / "work"))
    rows = study.run(config, results, overrides)
    assert [r["study"] for r in rows] == ["swimmer_gaits", "optimal_coordinates"]
    gaits = json.loads((results / "provenance" / "swimmer_gaits.json").read_text())
    tables = json.loads((results / "provenance" / "optimal_coordinates.json").read_text())
    assert gaits["files"]["gaits/swimmer_3.json"]["sha256"] == sha256(results / "gaits" / "swimmer_3.json")
    assert tables["inputs"] == {"gaits/swimmer_3.json": sha256(results / "gaits" / "swimmer_3.json")}
    assert "optimal" in (results / "optimal_coordinates.md").read_text()
    assert (results / "figures" / "displacement_over_cycle.png").is_file()
    with pytest.raises(UserError, match="swimmer_gait"):
        study.run(study.Config(studies=["swimmer_gait"]), results)


def test_study_publishes_from_the_command_line(tmp_path):
    """--publish copies the run's tables into the results folder and records the gaits it read."""
    study = load_study("optimal_coordinates")
    from drake_geomp.files import sha256

    results = tmp_path / "results"
    study.main(["--out", str(tmp_path / "out"), "--systems", "swimmer_3", "--publish", str(results)])
    record = json.loads((results / "provenance" / "optimal_coordinates.json").read_text())
    # No figure: its default systems (swimmer_12, cassie_full) were not run.
    assert set(record["files"]) == {"optimal_coordinates.md", "optimal_coordinates.csv"}
    committed = STUDIES.parent / "results" / "gaits" / "swimmer_3.json"
    assert record["inputs"]["results/gaits/swimmer_3.json"] == sha256(committed)
    assert "systems: [swimmer_3]" in (results / "provenance" / "optimal_coordinates.yaml").read_text()


@pytest.mark.slow
def test_rotor_inertia_smoke(tmp_path):
    """The measurements alone: the same gait on both models; the rotors raise its torques and lower its efficiency."""
    study = load_study("rotor_inertia")
    rows, torques = study.run(study.Config(measure_only=True), tmp_path)
    assert [r["model"] for r in rows] == ["cassie_full", "cassie_full_rotors"]
    assert rows[1]["efficiency_exact"] < rows[0]["efficiency_exact"]
    assert torques[1]["max_torque_ratio"] > torques[0]["max_torque_ratio"]
    assert (tmp_path / "rotor_inertia.md").is_file() and (tmp_path / "rotor_inertia_torques.csv").is_file()


def test_executable_validation_smoke(tmp_path):
    """The saturated-motor run at halved steps: its difference from the prediction halves with the step."""
    from drake_geomp.mechanics import cached_system
    from drake_geomp.optimization import reference_gait

    study = load_study("executable_validation")
    gait_file = tmp_path / "reference.json"
    reference_gait(cached_system("cassie_reduced")).save(gait_file)
    config = study.Config(system="cassie_reduced", gait=str(gait_file), period=2.0, time_steps=[1e-3, 5e-4, 2.5e-4],
                          record=False)
    rows = study.run(config, tmp_path / "out")
    runs, limit = rows[:3], rows[3]
    assert [r["time_step_s"] for r in rows] == [1e-3, 5e-4, 2.5e-4, 0.0]
    assert runs[1]["difference_rad"] == pytest.approx(runs[0]["difference_rad"] / 2, rel=0.1)
    assert limit["difference_rad"] < 0.1 * runs[2]["difference_rad"]
    assert all(r["net_rotation_simulated_rad"] != r["net_rotation_predicted_rad"] for r in runs)


@pytest.mark.slow
def test_momentum_drift_smoke(tmp_path):
    study = load_study("momentum_drift")
    config = study.Config(systems=["cassie_reduced"], gaits_folder="", angular_velocities=[[0.0, 0.5, 0.0]],
                          error_check_factor=0.1)
    row = study.run(config, tmp_path)[0]
    assert row["gait"] == "reference" and row["rotation_error_rad"] < 1e-6 and row["max_momentum_change"] < 1e-8
    assert 0 < row["simulation_error_rad"] < 1e-6
    # The drift is what moves the body: the prediction with momentum is far from the zero-momentum one.
    predicted = np.array(row["rotation_vector_predicted"].split(), float)
    assert np.linalg.norm(predicted - np.array(row["rotation_vector_zero_momentum"].split(), float)) > 0.1
    assert (tmp_path / "momentum_drift.md").is_file() and (tmp_path / "config.yaml").is_file()


@pytest.mark.parametrize("rows", ["- [0.5, 0.0]", "[]", "- [0.5, .nan, 0.0]"])
def test_momentum_drift_refuses_angular_velocities_that_are_not_rows_of_three(tmp_path, rows):
    """Named before the study writes anything, whatever shape the YAML gives."""
    from drake_geomp import UserError

    study = load_study("momentum_drift")
    (tmp_path / "bad.yaml").write_text(f"angular_velocities:\n{rows}\n" if rows.startswith("-")
                                       else f"angular_velocities: {rows}\n")
    with pytest.raises(UserError, match="angular_velocities must be rows of three"):
        study.main(["--config", str(tmp_path / "bad.yaml"), "--out", str(tmp_path / "out")])
    assert not (tmp_path / "out").exists()


def test_motion_planning_reuses_a_finished_goal_only_from_the_same_setup():
    mp = load_study("motion_planning")
    base = mp.Config()
    same = mp.config_fingerprint(base)
    # Where the tasks run, and which other systems run beside it, do not change a goal's run (each system
    # draws from its own generator: checked here too); anything else that shapes it does.
    assert mp.config_fingerprint(mp.Config(workers=7, backend="dask", scheduler="tcp://x:1")) == same
    assert mp.config_fingerprint(mp.Config(systems=["swimmer_3"])) == same
    alone, beside = mp.planar_draws(mp.Config(systems=["swimmer_3"])), mp.planar_draws(base)
    assert alone[0] == beside[0] and alone[1].uniform() == beside[1].uniform()
    for changed in (mp.Config(drag_ratio_error=0.1), mp.Config(random_seed=1), mp.Config(goals=5),
                    mp.Config(rolling_resistance=0.05), mp.Config(results_folder="elsewhere")):
        assert mp.config_fingerprint(changed) != same
