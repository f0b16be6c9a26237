"""The numbers in the README's results section are the ones in results/, to the digits printed."""

import csv
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "results"


def results_section() -> str:
    text = (REPO / "README.md").read_text()
    start = text.index("\n## Results\n")
    return text[start:text.index("\n## ", start + 1)]


def prose() -> str:
    """The results section with every run of whitespace (line breaks included) as one space."""
    return " ".join(results_section().split())


def markdown_table(section: str, first_header: str):
    """Rows (dicts) of the first table in ``section`` whose header starts with ``first_header``."""
    lines = section.splitlines()
    for i, line in enumerate(lines):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0] == first_header:
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append(dict(zip(cells, (c.strip() for c in row.strip().strip("|").split("|")))))
            return rows
    raise AssertionError(f"the README's results section has no table starting with {first_header!r}")


def table(stem: str):
    with (RESULTS / f"{stem}.csv").open() as f:
        return list(csv.DictReader(f))


def agrees(printed: str, value: float) -> bool:
    """``printed`` is ``value`` rounded to the decimals printed (half a unit in the last place)."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(float(printed) - value) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9)


def test_agrees_reads_the_printed_precision():
    assert agrees("0.1112", 0.111191) and not agrees("0.1112", 0.11125 + 1e-6)
    assert agrees("28", 28.49) and not agrees("28", 28.51) and agrees("0.02", 0.0185)


def gait_rows():
    return {row["system"]: row for stem in ("swimmer_gaits", "cassie_gaits") for row in table(stem)}


def test_efficiency_table_is_the_gait_tables():
    readme = markdown_table(results_section(), "system")
    rows = gait_rows()
    assert [r["system"] for r in readme] == list(rows), "the README lists other systems than the gait tables"
    for r in readme:
        source = rows[r["system"]]
        assert r["shape variables"] == source["n"], r["system"]
        assert agrees(r["efficiency"], float(source["efficiency_exact"])), (
            f"README: {r['system']} efficiency {r['efficiency']}, results: {source['efficiency_exact']}")


def test_sysplotter_comparison_holds():
    match = re.search(r"3-link optimum (beats|falls short of) the maximum-efficiency stroke stored in sysplotter "
                      r"\(([\d.]+) in the same convention\)", prose())
    assert match, "the README's sysplotter comparison is not in the expected words"
    ours = float(gait_rows()["swimmer_3"]["efficiency_exact"])
    assert (ours > float(match.group(2))) == (match.group(1) == "beats")


CBVI_CLAIM = (r"over all (\d+) gaits of its table, ([\d.]+)-([\d.]+) % in the original body frame and "
              r"([\d.]+)-([\d.]+) % in the gait-based optimal coordinates; for the (\d+) optimal gaits, "
              r"([\d.]+)-([\d.]+) % and ([\d.]+)-([\d.]+) %")


def test_cbvi_error_claim_is_optimal_coordinates_table():
    match = re.search(CBVI_CLAIM, prose())
    assert match, "the README's cBVI error claim is not in the expected words"
    rows = table("optimal_coordinates")
    optimal = [r for r in rows if r["gait"] == "optimal"]
    assert int(match.group(1)) == len(rows) and int(match.group(6)) == len(optimal)
    printed = iter(match.groups()[1:5] + match.groups()[6:])
    for subset in (rows, optimal):
        for frame in ("original", "optimal"):
            errors = [100 * float(r[f"rel_error_{frame}"]) for r in subset]
            low, high = next(printed), next(printed)
            assert agrees(low, min(errors)) and agrees(high, max(errors)), (frame, low, high, min(errors), max(errors))


def test_paper_scheme_table_is_its_results():
    if not (RESULTS / "paper_scheme.csv").is_file():
        pytest.fail("results/paper_scheme.csv is missing: drake-geomp study paper_scheme --publish results")
    readme = markdown_table(results_section(), "system (paper's scheme vs default)")
    rows = {(r["system"], r["scheme"]): r for r in table("paper_scheme")}
    assert len(readme) * 2 == len(rows), "the README's paper-scheme table and results/paper_scheme.csv differ in systems"
    for r in readme:
        name = r["system (paper's scheme vs default)"]
        for scheme, eff, time_s in (("paper", "paper: efficiency", "paper: time (s)"),
                                    ("default", "default: efficiency", "default: time (s)")):
            source = rows[(name, scheme)]
            assert agrees(r[eff], float(source["efficiency_exact"])), (name, scheme, r[eff])
            assert agrees(r[time_s], float(source["wall_time_s"])), (name, scheme, r[time_s])
    if "the paper's scheme reaches a lower exact efficiency than the default, and takes longer" in prose():
        for r in readme:
            name = r["system (paper's scheme vs default)"]
            paper, default = rows[(name, "paper")], rows[(name, "default")]
            assert float(paper["efficiency_exact"]) < float(default["efficiency_exact"]), name
            assert float(paper["wall_time_s"]) > float(default["wall_time_s"]), name


def test_paper_scheme_outcomes_claim():
    match = re.search(r"[Tt]he paper's scheme's result meets every constraint of the run on (\d+) of the (\d+) "
                      r"systems, the default's on (\d+)", prose())
    assert match, "the README's claim on the paper scheme's outcomes is not in the expected words"
    rows = table("paper_scheme")
    solved = {scheme: sum(r["outcome"] == "solved" for r in rows if r["scheme"] == scheme) for scheme in ("paper", "default")}
    assert int(match.group(2)) == len(rows) // 2
    assert (int(match.group(1)), int(match.group(3))) == (solved["paper"], solved["default"])


def benchmark_rows(stem: str, first_header: str = "n"):
    """The first table of results/benchmarks/STEM.md whose first column is ``first_header``."""
    path = RESULTS / "benchmarks" / f"{stem}.md"
    if not path.is_file():
        pytest.fail(f"{path.relative_to(REPO)} is missing: python benchmarks/{stem}.py")
    return markdown_table(path.read_text(), first_header)


def test_long_chain_table_is_the_gait_benchmark():
    """The README's default-method rows are the benchmark's, to the digits printed."""
    readme = markdown_table(results_section(), "links")
    rows = {r["links"]: r for r in benchmark_rows("gait_optimization")}
    assert [r["links"] for r in readme] == list(rows), "the README lists other chains than the benchmark"
    for r in readme:
        source = rows[r["links"]]
        for column in ("time [s]", "cpu [s]", "evaluations", "peak memory [MiB]", "efficiency (own coordinates)"):
            assert agrees(r[column], float(source[column])), (r["links"], column, r[column], source[column])
        assert r["outcome"] == source["outcome"], r["links"]


def test_connection_ratios_are_the_connection_benchmark():
    match = re.search(r"costs ([\d.]+) to ([\d.]+) times A alone over n = 2 \.\.\. 49", prose())
    assert match, "the README's connection benchmark claim is not in the expected words"
    ratios = [float(r["along/A"]) for r in benchmark_rows("connection")]
    assert agrees(match.group(1), min(ratios)) and agrees(match.group(2), max(ratios))
def test_space_snake_numbers_are_its_results():
    row = table("space_snake")[0]
    match = re.search(r"([\d.]+) rad of pitch per cycle at efficiency ([\d.]+).*?agrees to ([\d.]+)e-(\d+) after one "
                      r"period", prose())
    assert match, "the README's space snake sentence is not in the expected words"
    assert agrees(match.group(1), float(row["rotation_vector_per_cycle"].split()[1]))
    assert agrees(match.group(2), float(row["efficiency_exact"]))
    error = float(row["free_fall_relative_error_1_periods"])
    assert agrees(match.group(3), error * 10 ** int(match.group(4)))
    took = re.search(r"half-turn symmetry\) took (\d+) s", prose())
    assert took and agrees(took.group(1), float(row["wall_time_s"]))


def test_executable_table_is_its_results():
    readme = markdown_table(results_section(), "gait")
    rows = {r["gait"]: r for r in table("executable_gaits")}
    assert [r["gait"] for r in readme] == list(rows)
    for r in readme:
        source = rows[r["gait"]]
        assert agrees(r["efficiency"], float(source["efficiency_exact"])), r["gait"]
        assert agrees(r["min distance (mm)"], 1000 * float(source["min_distance_m"])), r["gait"]
        assert r["feasible"] == ("yes" if source["feasible"] == "True" else "no"), r["gait"]
        assert r["active limits"] == (source["active_limits"] or "none"), r["gait"]


def test_snopt_qp_claims_are_the_snopt_benchmark():
    match = re.search(r"grows as C\^([\d.]+) in the C coefficients.*?it grows as C\^([\d.]+) and is\s+([\d.]+) times "
                      r"less at 30 links", prose(), re.S)
    assert match, "the README's SNOPT QP claim is not in the expected words"
    text = (RESULTS / "benchmarks" / "snopt_qp.md").read_text()
    exponents = dict(re.findall(r"- (\w+): SNOPT's processor time per evaluation grows as C\^([\d.]+)", text))
    assert match.group(1) == exponents["Cholesky"] and match.group(2) == exponents["QN"]
    row = next(r for r in benchmark_rows("snopt_qp") if r["n"] == "29")
    assert agrees(match.group(3), float(row["SNOPT Cholesky / QN"]))


def test_direction_matrix_summary_is_the_direction_matrix():
    """The README's count of how the runs of every system in every direction ended is results/direction_matrix.csv's."""
    rows = table("direction_matrix")
    readme = markdown_table(results_section(), "ending")
    seeds = [key for key in readme[0] if key != "ending"]
    counted = {(row["ending"], row["seed"]) for row in rows}
    assert {r["ending"] for r in readme} == {ending for ending, _ in counted}
    for r in readme:
        for seed in seeds:
            assert int(r[seed]) == sum(1 for row in rows if row["ending"] == r["ending"] and row["seed"] == seed)
    assert not any(row["ending"] in ("INTERNAL ERROR", "HUNG") for row in rows)


def test_rotor_inertia_numbers_are_its_results():
    """The README's rotor paragraph is results/rotor_inertia.csv and rotor_inertia_torques.csv."""
    rows = {(r["row"], r["model"]): r for r in table("rotor_inertia")}
    torques = {r["model"]: r for r in table("rotor_inertia_torques")}
    match = re.search(r"the published cassie_full optimum turns ([\d.]+) rad of `rot_y` per cycle \(([\d.]+) without "
                      r"rotors\) at efficiency ([\d.]+) \(([\d.]+)\); re-optimised from it, cassie_full_rotors reaches "
                      r"([\d.]+) at ([\d.]+) rad\. The rotors cost the gait (\d+) % of its efficiency \(its effort rises "
                      r"by (\d+) %\).*?largest torque at 1 s rises from ([\d.]+) to ([\d.]+) of its limit", prose())
    assert match, "the README's rotor paragraph is not in the expected words"
    on, off = rows[("published optimum", "cassie_full_rotors")], rows[("published optimum", "cassie_full")]
    again = rows[("re-optimised", "cassie_full_rotors")]
    expected = [on["rotation_y_per_cycle"], off["rotation_y_per_cycle"], on["efficiency_exact"], off["efficiency_exact"],
                again["efficiency_exact"], again["rotation_y_per_cycle"],
                100 * (1 - float(on["efficiency_exact"]) / float(off["efficiency_exact"])),
                100 * (float(on["effort_E1"]) / float(off["effort_E1"]) - 1),
                torques["cassie_full"]["max_torque_ratio"], torques["cassie_full_rotors"]["max_torque_ratio"]]
    for printed, value in zip(match.groups(), expected):
        assert agrees(printed, float(value)), (printed, value)


VALIDATION_CLAIM = (r"the pelvis turns ([\d.]+) rad in one period against the predicted ([\d.]+) rad \(at a "
                    r"([\d.]+) ms step\)\. The difference, ([\d.]+) rad \(([\d.]+) % of the predicted rotation\), is "
                    r"the discrete plant's time-step error: it halves with the step \(observed order ([\d.]+)\), and "
                    r"extrapolated to a zero step the simulated rotation agrees with the prediction to ([\d.]+)e-(\d+) "
                    r"rad, within the uncertainty of the extrapolation, ([\d.]+)e-(\d+) rad \(nothing is clipped: the "
                    r"largest commanded torque is ([\d.]+) % of its limit\)")


def test_executable_validation_claim_is_its_results():
    """Simulated and predicted rotation under their own names; the difference is the step's error, as the table says."""
    match = re.search(VALIDATION_CLAIM, prose())
    assert match, "the README's executable validation sentence is not in the expected words"
    rows = table("executable_validation")
    first, last = rows[0], rows[-1]
    g = match.groups()
    assert agrees(g[0], float(first["net_rotation_simulated_rad"]))
    assert agrees(g[1], float(first["net_rotation_predicted_rad"]))
    assert agrees(g[2], 1000 * float(first["time_step_s"]))
    assert agrees(g[3], float(first["difference_rad"])) and agrees(g[4], 100 * float(first["relative_difference"]))
    # "is the time-step error": the difference is within the run's own error, and halves with the step.
    assert first["difference_attributed_to"] != "physics"
    assert float(rows[1]["difference_rad"]) == pytest.approx(float(first["difference_rad"]) / 2, rel=0.05)
    assert f"order {g[5]}" in last["run"]
    assert agrees(g[6], float(last["difference_rad"]) * 10 ** int(g[7]))
    assert agrees(g[8], float(last["simulation_error_rad"]) * 10 ** int(g[9]))
    assert float(last["difference_rad"]) <= float(last["simulation_error_rad"])
    assert float(first["clipped_fraction"]) == 0 and agrees(g[10], 100 * float(first["commanded_torque_ratio"]))


def test_joint_range_cost_claim_is_its_results():
    match = re.search(r"Keeping the tarsus in its range costs the Cassie optima ([\d.]+)-([\d.]+) % of their "
                      r"efficiency", prose())
    assert match, "the README's joint range cost sentence is not in the expected words"
    costs = [float(r["range_cost_percent"]) for r in table("joint_range_cost")]
    assert len(costs) == 4 and agrees(match.group(1), min(costs)) and agrees(match.group(2), max(costs))


def test_gait_family_numbers_are_the_families_table():
    """Each family the README describes is its row of results/gait_families.csv."""
    rows = {r["family"]: r for r in table("gait_families")}
    pattern = (r"`(\w+)` in (\w+): the max-efficiency gait steps ([\d.]+) per cycle at efficiency ([\d.]+), and the "
               r"family's member at that step costs ([\d.]+) times its step over that efficiency; between the two "
               r"smallest steps the cost grows as step\^([\d.]+); it reaches from ([\d.]+) to ([\d.]+) per cycle, "
               r"and over it the cBVI errs by up to ([\d.]+) % of the exact step, the third-order Magnus prediction "
               r"by up to ([\d.e-]+) %")
    found = re.findall(pattern, prose())
    assert {f"{name}:{direction}" for name, direction, *_ in found} == set(rows), "a family is not described"
    for name, direction, *numbers in found:
        row = rows[f"{name}:{direction}"]
        keys = ("step_max_efficiency", "efficiency_max", "consistency", "small_step_exponent", "smallest_step",
                "largest_step")
        for printed, key in zip(numbers, keys):
            assert agrees(printed, float(row[key])), (name, direction, key)
        cbvi, magnus = numbers[6:]
        assert agrees(cbvi, 100 * float(row["cbvi_error_max"]))
        assert float(magnus) == pytest.approx(100 * float(row["magnus3_error_max"]), rel=0.05)
    least = re.search(r"Along the `(\w+)` family the\s+least cost per step, ([\d.]+), comes at its largest step, below the\s+"
                      r"max-efficiency gait's \(the inverse of ([\d.]+)\)", prose())
    assert least, "the README's least-cost sentence is not in the expected words"
    row = next(r for r in rows.values() if r["family"].startswith(least.group(1) + ":x"))
    assert agrees(least.group(2), float(row["least_cost_per_step"])) and agrees(least.group(3), float(row["efficiency_max"]))
    assert float(row["least_cost_per_step"]) < 1 / float(row["efficiency_max"])
    members = [r for r in table("gait_family_members") if r["family"] == row["family"] and r["outcome"] == "solved"]
    assert max(members, key=lambda r: abs(float(r["step"])))["cost_per_step"] == min(
        members, key=lambda r: float(r["cost_per_step"]))["cost_per_step"]


def test_momentum_drift_numbers_are_its_results():
    import numpy as np

    rows = table("momentum_drift")
    match = re.search(r"agrees with Drake's free fall .*? to ([\d.]+)e-(\d+) rad or better after one period "
                      r"\(relative ([\d.]+)e-(\d+)\).*? changes the rotation vector by ([\d.]+) to ([\d.]+) rad", prose())
    assert match, "the README's momentum drift sentence is not in the expected words"
    assert agrees(match.group(1), max(float(r["rotation_error_rad"]) for r in rows) * 10 ** int(match.group(2)))
    assert agrees(match.group(3), max(float(r["relative_error"]) for r in rows) * 10 ** int(match.group(4)))
    moved = [np.linalg.norm(np.array(r["rotation_vector_predicted"].split(), float)
                            - np.array(r["rotation_vector_zero_momentum"].split(), float)) for r in rows]
    assert agrees(match.group(5), min(moved)) and agrees(match.group(6), max(moved))
    tight = re.search(r"tighter accuracy it is at most ([\d.]+)e-(\d+) rad", prose())
    assert tight, "the README's momentum drift sentence on the tighter accuracy is not in the expected words"
    assert agrees(tight.group(1), max(float(r["rotation_error_tight_rad"]) for r in rows) * 10 ** int(tight.group(2)))


def test_motion_planning_numbers_are_its_results():
    rows = {(r["system"], r["mode"]): r for r in table("motion_planning_summary")}
    systems = sorted({s for s, _ in rows})
    assert systems, "results/motion_planning_summary.csv has no rows"
    for system in systems:
        closed, opened = rows[(system, "closed loop")], rows[(system, "open loop")]
        pattern = (rf"`{system}`: closed loop reaches (\d+) of (\d+) goals \(median position error ([\d.]+) % of the "
                   rf"distance, worst ([\d.]+) %; heading within ([\d.]+) degrees\), open loop (\d+) of (\d+) \(median "
                   rf"([\d.]+) %\); the closed-loop runs cost a median ([\d.]+) times the straight-line bound, with a "
                   rf"median of (\d+) replans; a plan takes a median ([\d.]+) s of wall time")
        m = re.search(pattern, prose())
        assert m, f"the README's motion planning bullet for {system} is not in the expected words"
        assert int(m.group(1)) == int(closed["success"]) and int(m.group(2)) == int(closed["goals"])
        assert agrees(m.group(3), 100 * float(closed["median_position_error_share"]))
        assert agrees(m.group(4), 100 * float(closed["worst_position_error_share"]))
        assert agrees(m.group(5), float(closed["worst_heading_error_deg"]))
        assert int(m.group(6)) == int(opened["success"]) and int(m.group(7)) == int(opened["goals"])
        assert agrees(m.group(8), 100 * float(opened["median_position_error_share"]))
        assert agrees(m.group(9), float(closed["median_cost_over_bound"]))
        assert int(m.group(10)) == round(float(closed["median_replans"]))
        assert agrees(m.group(11), float(closed["median_planning_s"]))


def test_the_planning_miss_described_is_the_one_in_the_results():
    m = re.search(r"swimmer_6's one miss is goal (\d+) \(drag ratio ([\d.]+)\): it reaches the cycle limit (\d+) "
                  r"degrees off", prose())
    assert m, "the README's sentence on swimmer_6's miss is not in the expected words"
    closed = [r for r in table("motion_planning") if r["system"] == "swimmer_6" and r["mode"] == "closed loop"]
    missed = [r for r in closed if r["success"] != "True"]
    assert [int(r["goal"]) for r in missed] == [int(m.group(1))]
    assert agrees(m.group(2), float(missed[0]["drag_ratio_factor"]))
    assert int(m.group(3)) == int(float(missed[0]["heading_error_deg"]))
    assert int(missed[0]["cycles"]) == 3 * int(missed[0]["planned_cycles"]) + 20  # the closed loop's cycle limit


def test_step_limit_claim_is_the_step_limit_benchmark():
    match = re.search(r"At 50 links the limit cuts the processor time ([\d.]+) times \(([\d.]+) s to ([\d.]+) s, "
                      r"(\d+) to (\d+) evaluations\); at 12, 20, 30 and 100 links the evaluations differ by at most "
                      r"(\d+) and the processor time by at most (\d+) %", prose())
    assert match, "the README's step limit claim is not in the expected words"
    rows = benchmark_rows("step_limit")
    at = {(int(r["n"]), float(r["step limit"])): r for r in rows}
    off, on = at[(49, 2.0)], at[(49, 0.5)]
    assert agrees(match.group(2), float(off["cpu [s]"])) and agrees(match.group(3), float(on["cpu [s]"]))
    assert (int(match.group(4)), int(match.group(5))) == (int(off["evaluations"]), int(on["evaluations"]))
    assert agrees(match.group(1), float(off["cpu [s]"]) / float(on["cpu [s]"]))
    others = [(at[(n, 2.0)], at[(n, 0.5)]) for n in (11, 19, 29, 99)]
    assert max(abs(int(a["evaluations"]) - int(b["evaluations"])) for a, b in others) <= int(match.group(6))
    assert 100 * max(abs(float(a["cpu [s]"]) / float(b["cpu [s]"]) - 1) for a, b in others) <= int(match.group(7))
    same = re.search(r"at 12 links the same (\d+) evaluations took (\d+) % longer", prose())
    assert same, "the README's 12-link step limit reading is not in the expected words"
    twelve = at[(11, 2.0)], at[(11, 0.5)]
    assert int(twelve[0]["evaluations"]) == int(twelve[1]["evaluations"]) == int(same.group(1))
    slower = 100 * abs(float(twelve[1]["cpu [s]"]) / float(twelve[0]["cpu [s]"]) - 1)
    assert agrees(same.group(2), slower)


def test_long_chain_growth_is_the_gait_benchmark():
    """The README's local growth exponents and the all-size fit are the benchmark's."""
    text = (RESULTS / "benchmarks" / "gait_optimization.md").read_text()
    local = re.search(r"local growth exponent at most [\d.]+ between consecutive sizes from 12 links on: (.*?): \*\*",
                      text).group(1)
    measured = [float(p) for p in re.findall(r"n\^([\d.]+)", local)]
    match = re.search(r"grows between consecutive sizes as n\^([\d.]+) \(12 to 20 links.*?\), n\^([\d.]+), n\^([\d.]+) "
                      r"and n\^([\d.]+) \(50 to 100 links\); fitted over all sizes, as n\^([\d.]+)\.", prose())
    assert match, "the README's growth sentence is not in the expected words"
    assert [float(g) for g in match.groups()[:4]] == measured
    fitted = re.search(r"time grows no faster than n\^[\d.]+ \(all sizes.*?fitted n\^([\d.]+)", text).group(1)
    assert match.group(5) == fitted


def test_explorer_latency_claim_is_the_explorer_benchmark():
    """The explorer section's latencies are the browser-measured ones of results/benchmarks/explorer.md."""
    text = " ".join((REPO / "README.md").read_text().split())
    match = re.search(r"a shape slider answers in ([\d.]+) s median \(worst ([\d.]+) s\) for swimmer_12 and "
                      r"([\d.]+) s median for cassie_full; the gait's phase slider in ([\d.]+) s and ([\d.]+) s", text)
    assert match, "the README's explorer latency claim is not in the expected words"
    rows = {(r["system"], r["slider"].split()[0]): r for r in benchmark_rows("explorer", "system")}
    swimmer, cassie = rows[("swimmer_12", "shape")], rows[("cassie_full", "shape")]
    assert agrees(match.group(1), float(swimmer["median_s"])) and agrees(match.group(2), float(swimmer["worst_s"]))
    assert agrees(match.group(3), float(cassie["median_s"]))
    assert agrees(match.group(4), float(rows[("swimmer_12", "gait")]["median_s"]))
    assert agrees(match.group(5), float(rows[("cassie_full", "gait")]["median_s"]))
    harmonic = re.search(r"A harmonic's slider redraws the gait's loop in ([\d.]+) s median for swimmer_12, and the "
                         r"new gait's readouts follow from the worker in ([\d.]+) s", text)
    assert harmonic, "the README's harmonic latency sentence is not in the expected words"
    row = rows[("swimmer_12", "harmonic")]
    assert agrees(harmonic.group(1), float(row["median_s"])) and agrees(harmonic.group(2), float(row["readouts_median_s"]))


def test_rotation_planning_numbers_are_its_results():
    for system in ("space_snake_20", "cassie_full"):
        path = RESULTS / f"motion_planning_{system}_summary.csv"
        if not path.is_file():
            assert f"`{system}`: closed loop reaches" not in prose()
            continue
        rows = {r["mode"]: r for r in table(f"motion_planning_{system}_summary")}
        closed, opened = rows["closed loop"], rows["open loop"]
        pattern = (rf"`{system}`: closed loop reaches (\d+) of (\d+) goals within 2 degrees \(median error ([\d.]+) "
                   rf"degrees, worst ([\d.]+)\), open loop (\d+) of (\d+) \(median ([\d.]+) degrees\); the closed-loop "
                   rf"runs cost a median ([\d.]+) times the bound, with a median of (\d+) replans; a plan takes a "
                   rf"median ([\d.]+) s of wall time")
        m = re.search(pattern, prose())
        assert m, f"the README's rotation planning bullet for {system} is not in the expected words"
        assert int(m.group(1)) == int(closed["success"]) and int(m.group(2)) == int(closed["goals"])
        assert agrees(m.group(3), float(closed["median_error_deg"]))
        assert agrees(m.group(4), float(closed["worst_error_deg"]))
        assert int(m.group(5)) == int(opened["success"]) and int(m.group(6)) == int(opened["goals"])
        assert agrees(m.group(7), float(opened["median_error_deg"]))
        assert agrees(m.group(8), float(closed["median_cost_over_bound"]))
        assert int(m.group(9)) == round(float(closed["median_replans"]))
        assert agrees(m.group(10), float(closed["median_planning_s"]))


def test_tumbling_cassie_numbers_are_its_results():
    rows = {r["mode"]: r for r in table("motion_planning_tumbling")}
    opened, closed = rows["open loop"], rows["closed loop"]
    pattern = (r"the drift alone would end ([\d.]+) degrees from it\. The plan: (\d+) cycles of ([\d.]+) s, "
               r"its limits holding along the schedule \(peak torque ([\d.]+) % of a motor's limit, joint speed "
               r"([\d.]+) % of its limit; the closest pair of collision shapes overlaps by ([\d.]+) mm, within the "
               r"1 mm the check allows for the coarseness of Cassie's capsules and boxes\)\. Under link masses and inertias within ±10 % and motor torques off by "
               r"5 % noise, open loop ends ([\d.]+) degrees from upright, closed loop ([\d.]+) degrees with (\d+) "
               r"replans")
    m = re.search(pattern, prose())
    assert m, "the README's tumbling-Cassie sentence is not in the expected words"
    assert agrees(m.group(1), float(opened["drift_alone_error_deg"]))
    assert int(m.group(2)) == int(opened["cycles"]) and agrees(m.group(3), float(opened["period_s"]))
    assert opened["limits_hold"] == "True"
    assert agrees(m.group(4), 100 * float(opened["torque_ratio"]))
    assert agrees(m.group(5), 100 * float(opened["speed_ratio"]))
    from drake_geomp.planning.plan_limits import CONTACT_TOLERANCE

    assert CONTACT_TOLERANCE == 1e-3, "the README states the check's allowance as 1 mm"
    assert agrees(m.group(6), -1000 * float(opened["min_distance_m"]))
    assert agrees(m.group(7), float(opened["error_deg"]))
    assert agrees(m.group(8), float(closed["error_deg"]))
    assert int(m.group(9)) == int(closed["replans"])


def test_the_wheel_sensitivity_numbers_are_its_results():
    rows = {(r["kind"], float(r["rolling_resistance"])): float(r["step_share"]) for r in table("wheel_sensitivity")}
    m = re.search(r"at a rolling resistance of ([\d.]+) % of the wheels'\s+lateral stiffness its max-efficiency gait "
                  r"keeps ([\d.]+) % of its forward step,\s+at ([\d.]+) % ([\d.]+) % and at ([\d.]+) % ([\d.]+) %; its "
                  r"turning gait keeps ([\d.]+) % of its turn\s+at ([\d.]+) % and ([\d.]+) % at ([\d.]+) %", prose())
    assert m, "the README's wheel sensitivity sentence is not in the expected words"
    for at, share, kind in ((1, 2, "x"), (3, 4, "x"), (5, 6, "x"), (8, 7, "theta"), (10, 9, "theta")):
        assert agrees(m.group(share), 100 * rows[(kind, float(m.group(at)) / 100)]), (kind, m.group(at))
