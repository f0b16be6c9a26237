"""The benchmark scripts compute what their tables say: fits, ratios, rows, target checks (never their speed)."""

import importlib.util
import re
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
BENCHMARKS = REPO / "benchmarks"
# Table cells carry 4 significant digits: a quotient of two of them is good to about 1e-3.
TABLE_DIGITS_TOL = 2e-3


def load(name):
    """benchmarks/NAME.py as a module (benchmarks/ on the path for its ``_common``)."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    spec = importlib.util.spec_from_file_location(f"benchmark_{name}", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def common():
    return load("_common")


def test_fit_exponent_recovers_a_power_law(common):
    n = np.array([2, 5, 11, 19, 29, 39, 49])
    assert common.fit_exponent(n, 3.0 * n**1.3) == pytest.approx(1.3, abs=1e-12)
    assert common.fit_exponent(n, 0.01 * n**2.0) == pytest.approx(2.0, abs=1e-12)
    assert np.isnan(common.fit_exponent([5], [1.0]))


def test_markdown_table_parses_back(common):
    rows = [{"n": n, "time [s]": 0.1 * n, "outcome": "solved"} for n in (2, 5, 11)]
    parsed = common.parse_markdown_table("text\n\n" + common.markdown_table(("n", "time [s]", "outcome"), rows), "n")
    assert [int(r["n"]) for r in parsed] == [2, 5, 11]
    assert [float(r["time [s]"]) for r in parsed] == pytest.approx([0.2, 0.5, 1.1])
    with pytest.raises(ValueError):
        common.parse_markdown_table("| a |\n|---|\n", "n")


def test_peak_memory_is_at_least_what_this_process_holds(common):
    held = np.ones(20 * 2**20 // 8)  # 20 MiB, touched
    assert common.peak_rss_mib() >= 20.0 and held.sum() > 0


def test_connection_table_has_a_row_per_n_and_its_ratios_are_the_quotients(tmp_path, common):
    load("connection").main(["--n", "2", "5", "--repeats", "1", "--out", str(tmp_path)])
    text = (tmp_path / "connection.md").read_text()
    rows = common.parse_markdown_table(text, "n")
    assert [int(r["n"]) for r in rows] == [2, 5]
    for r in rows:
        A, along, full = (float(r[f"{k} [ms/pt]"]) for k in ("A", "along", "full"))
        assert float(r["along/A"]) == pytest.approx(along / A, rel=TABLE_DIGITS_TOL)
        assert float(r["full/A"]) == pytest.approx(full / A, rel=TABLE_DIGITS_TOL)
    worst = max(float(r["along/A"]) for r in rows)
    assert ("**pass**" in text) == (worst <= 3.0)
    assert re.search(r"Commit [0-9a-f]{40}", text)
    assert (tmp_path / "connection.png").read_bytes()[:4] == b"\x89PNG"


def test_coordinate_scaling_tables(tmp_path, common):
    load("coordinate_scaling").main(["--max-n", "3", "--repeats", "1", "--budget-seconds", "0.1",
                                     "--out", str(tmp_path)])
    text = (tmp_path / "coordinate_scaling.md").read_text()
    gait_rows = common.parse_markdown_table(text, "n")
    assert [int(r["n"]) for r in gait_rows] == [2, 3]
    grid_text = text[text.index("## Full-grid"):]
    grid_rows = common.parse_markdown_table(grid_text, "n")
    assert [int(r["nodes"]) for r in grid_rows] == [9**2, 9**3]
    for gait, grid in zip(gait_rows, grid_rows):
        quotient = float(grid["total [s]"]) / float(gait["total [s]"])
        assert float(grid["grid / gait-based time"]) == pytest.approx(quotient, rel=TABLE_DIGITS_TOL)
        assert float(gait["total [s]"]) == pytest.approx(float(gait["sample [s]"]) + float(gait["solve [s]"]),
                                                         rel=TABLE_DIGITS_TOL)
    assert (tmp_path / "coordinate_scaling.png").is_file()


def synthetic_rows(exponent=1.3, efficiencies=None, limited=()):
    """Default-method rows with t = 0.5 n^exponent."""
    dims = [2, 5, 8, 11, 19, 29, 39, 49]
    efficiencies = efficiencies or list(np.linspace(0.11, 0.30, len(dims)))
    return [{"n": n, "links": n + 1, "method": "default", "time [s]": 0.5 * n**exponent, "evaluations": 100,
             "peak memory [MiB]": 300.0, "efficiency (own coordinates)": e, "efficiency (original frame)": e,
             "band kept": "yes", "outcome": "time limit" if n in limited else "solved"}
            for n, e in zip(dims, efficiencies)]


def test_gait_report_fits_the_default_and_checks_its_targets(tmp_path, common):
    bench = load("gait_optimization")
    text = bench.report(synthetic_rows(1.3), ["default"], 300.0, common.machine_state(), [])
    assert "n^1.30 over the 8 finished runs" in text
    assert [int(r["n"]) for r in common.parse_markdown_table(text, "n")] == [2, 5, 8, 11, 19, 29, 39, 49]
    checks = dict(re.findall(r"- (.*?): .*: \*\*(pass|fail)\*\*", text))
    all_sizes = "time grows no faster than n^1.5 (all sizes, beside the local growth)"
    local = "local growth exponent at most 2 between consecutive sizes from 12 links on"
    assert checks[all_sizes] == "pass" and checks[local] == "pass"
    assert "n = 11 to 19: n^1.30" in text and "n = 39 to 49: n^1.30" in text and "n = 8 to 11" not in text
    assert checks["50-link swimmer (n = 49) in under 60 s"] == ("pass" if 0.5 * 49**1.3 < 60 else "fail")
    assert checks["the efficiency rises with the number of links"] == "pass"
    steep = bench.report(synthetic_rows(2.2, efficiencies=[0.2] * 8), ["default"], 300.0, common.machine_state(), [])
    checks = dict(re.findall(r"- (.*?): .*: \*\*(pass|fail)\*\*", steep))
    assert checks[all_sizes] == "fail" and checks[local] == "fail"
    assert checks["the efficiency rises with the number of links"] == "fail"


def test_gait_report_leaves_runs_stopped_by_the_budget_out_of_the_fit(common):
    bench = load("gait_optimization")
    rows = synthetic_rows(1.3, limited=(39, 49))
    assert [r["n"] for r in bench.finished(rows, "default")] == [2, 5, 8, 11, 19, 29]
    text = bench.report(rows, ["default"], 300.0, common.machine_state(), [])
    assert "n^1.30 over the 6 finished runs (n = 2 ... 29)" in text
    # The target needs every n: times cut by the budget only bound the growth from below.
    checks = dict(re.findall(r"- (.*?): .*: \*\*(pass|fail)\*\*", text))
    assert checks["time grows no faster than n^1.5 (all sizes, beside the local growth)"] == "fail"
    assert "so a lower bound" in text and "so lower bounds" in text


def test_a_baseline_that_hits_the_budget_is_not_run_at_larger_n(monkeypatch):
    bench = load("gait_optimization")
    calls = []

    def fake_child(n, method, budget):
        calls.append((n, method))
        outcome = "time limit" if n >= 5 else "solved"  # the default keeps running past its budget
        return {"n": n, "links": n + 1, "method": method, "time [s]": 1.0, "outcome": outcome}

    monkeypatch.setattr(bench, "run_in_child", fake_child)
    rows = bench.sweep([2, 5, 8], ["default", "direct"], 10.0, say=lambda _m: None)
    assert calls == [(2, "default"), (2, "direct"), (5, "default"), (5, "direct"), (8, "default")]
    assert rows[-1]["method"] == "direct" and rows[-1]["outcome"].startswith("not run")


def test_identity_coordinates_measure_the_original_frame(systems):
    """The identity baseline's objective is the exact displacement in the original body frame."""
    from drake_geomp.geometry import FourierParametrization, IdentityCoordinates, fast_displacement
    from drake_geomp.optimization import ExactEfficiency, GaitOptimizationOptions, reference_gait
    from drake_geomp.simulation import group_coords

    system = systems("swimmer_6")
    gait = reference_gait(system, 0.8)
    identity = IdentityCoordinates(system.config.group)
    r = gait(np.linspace(0, 6, 5))
    A = system.evaluate(r, derivatives=False).A
    assert np.array_equal(identity.transform_connection(r, A), A)
    options = GaitOptimizationOptions()
    param = FourierParametrization(gait.n, gait.order)
    evaluation = ExactEfficiency(system, param, identity, system.direction_index, options)(param.to_coefficients(gait))
    expected = group_coords(system, fast_displacement(system, gait, steps=options.quadrature.line_samples))
    # Both are the same 6th-order Magnus rule at the same 24 steps: equal to round-off.
    assert evaluation.vector == pytest.approx(expected, abs=1e-12)


def test_identity_option_optimises_in_the_original_frame(systems):
    """coordinates.optimal False: the first evaluation is the seed's efficiency in the original frame."""
    from drake_geomp.geometry import FourierParametrization, IdentityCoordinates, optimize_coordinates
    from drake_geomp.optimization import (
        CoordinateOptions,
        ExactEfficiency,
        GaitOptimizationOptions,
        SolverOptions,
        optimize_gait,
        reference_gait,
    )

    system = systems("swimmer_3")
    gait = reference_gait(system, 0.8)
    options = GaitOptimizationOptions(coordinates=CoordinateOptions(optimal=False),
                                      solver=SolverOptions(max_iterations=1, rounds=1, progress_every=0))
    result = optimize_gait(system, gait, options=options, progress=None)
    param = FourierParametrization(gait.n, gait.order)
    c, k = param.to_coefficients(gait), system.direction_index
    original = ExactEfficiency(system, param, IdentityCoordinates("SE2"), k, options)(c).efficiency
    optimal = ExactEfficiency(system, param, optimize_coordinates(system, gait), k, options)(c).efficiency
    assert abs(original - optimal) > 1e-4  # the two frames differ on this gait, so the check can fail
    assert abs(result.history[0]["efficiency"]) == pytest.approx(abs(original), rel=1e-12)


def test_committed_benchmark_tables_carry_their_provenance_and_figure():
    folder = REPO / "results" / "benchmarks"
    tables = sorted(folder.glob("*.md"))
    for table in tables:
        text = table.read_text()
        assert re.search(r"Commit [0-9a-f]{40}", text) and "load average" in text, table.name
        assert table.with_suffix(".png").is_file(), table.name


def test_snopt_qp_table_splits_the_round_into_solver_and_objective(tmp_path, common):
    """Each solver's row: SNOPT's share is the round's time less the objective's, the ratio their quotient."""
    load("snopt_qp").main(["--n", "2", "--iterations", "5", "--out", str(tmp_path)])
    rows = common.parse_markdown_table((tmp_path / "snopt_qp.md").read_text(), "n")
    assert [int(r["n"]) for r in rows] == [2] and int(rows[0]["variables C"]) == 2 * 9
    r = rows[0]
    for qp in ("Cholesky", "QN"):
        assert 2 <= int(r[f"{qp}: evaluations"]) <= 12
        assert float(r[f"{qp}: SNOPT [ms/evaluation]"]) > 0 and float(r[f"{qp}: objective [ms/evaluation]"]) > 0
    quotient = float(r["Cholesky: SNOPT [ms/evaluation]"]) / float(r["QN: SNOPT [ms/evaluation]"])
    assert float(r["SNOPT Cholesky / QN"]) == pytest.approx(quotient, rel=TABLE_DIGITS_TOL)


def test_provenance_names_no_absolute_path(common):
    state = {"commit": "0" * 40, "time_utc": "2026-01-01 00:00:00Z", "cores": 2, "load": (0.0, 0.0, 0.0)}
    note = common.provenance_note(state, ["--out", "/somewhere/checkout/results/benchmarks", "--n", "2"])
    assert "--out results/benchmarks --n 2`" in note and "/somewhere" not in note


def test_step_limit_table_has_both_limits_per_n_and_its_ratios_are_the_quotients(tmp_path, common):
    module = load("step_limit")
    module.main(["--n", "2", "--budget", "60", "--out", str(tmp_path)])
    text = (tmp_path / "step_limit.md").read_text()
    rows = common.parse_markdown_table(text, "n")
    assert sorted(float(r["step limit"]) for r in rows) == sorted(module.LIMITS)
    cpu = {float(r["step limit"]): float(r["cpu [s]"]) for r in rows}
    off, on = module.LIMITS
    ratio = float(re.search(rf"over {on:g}: ([0-9.]+)x", text).group(1))
    assert ratio == pytest.approx(cpu[off] / cpu[on], rel=2e-2)
    assert all(r["outcome"] == "solved" for r in rows)
    assert (tmp_path / "step_limit.png").is_file()


def test_long_chains_counted_work_is_a_lower_bound_on_the_measured_evaluation(tmp_path, common):
    """The evaluation's counted work at the rate of a large matrix product stays below its measured time."""
    module = load("long_chains")
    rows = module.main(["--n", "5", "--out", str(tmp_path)])
    row = rows[0]
    assert 0 < row["work at the product rate [ms]"] < row["evaluation [ms]"]
    assert row["evaluation over that bound"] == pytest.approx(row["evaluation [ms]"] / row["work at the product rate [ms]"])
    parsed = common.parse_markdown_table((tmp_path / "long_chains.md").read_text(), "n")
    assert float(parsed[0]["counted work [Mflop]"]) == pytest.approx(row["counted work [Mflop]"], rel=TABLE_DIGITS_TOL)
