"""Gaits a real robot can run: the optimal 12-link swimmer and Cassie gaits re-optimised with self-collision, joint-range, torque and speed constraints.

- ``swimmer_12_executable``: seeded by the committed swimmer_12 optimum,
  no self-collision (signed distance at least ``executable.collision_margin``) and
  every joint within +-``swimmer_joint_limit`` rad, the range a real
  12-link robot would have;
- ``cassie_full_executable``: seeded by the committed cassie_full optimum,
  collision-free and within the motors' torque and the joints' speed limits
  (from the model's URDF) at ``cassie_period`` seconds.

The Cassie run starts from ``cassie_start``: the optimum of the same run
with self-collision sampled at 128 phases, whose shins dipped 2.2 mm into
each other between the samples (the check's refinement caught it); at 256
phases the run resumes from there.

Each optimum, and the unconstrained one it was seeded by, is checked by
``analysis.gait_feasibility`` (Drake's signed distances and inverse
dynamics); the table ``executable_gaits.csv/.md`` compares them:
efficiency, what the constraints cost in it, smallest distance, torque and
speed ratios at the period, the period, and the rotation rate (Cassie,
rad/s of pitch) or speed (swimmer, body lengths per period). Each run's
``result.json`` is published beside its gait as
``executable/NAME.result.json``.

    python studies/executable_gaits.py --out out/executable_gaits [--publish results]
"""

import dataclasses as dc
import json
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import check_gait
from drake_geomp.app import publish, run_optimization, study_main
from drake_geomp.files import PROVENANCE, sha256, write_json_atomic, write_provenance, write_table, write_text_atomic
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system, with_joint_limit
from drake_geomp.optimization import CoordinateOptions, ExecutableOptions, GaitOptimizationOptions, SolverOptions

REPO = Path(__file__).resolve().parents[1]
RESULT_FILES = "executable"


@dc.dataclass
class Config:
    swimmer: str = "swimmer_12"
    swimmer_seed: str = "results/gaits/swimmer_12.json"
    swimmer_joint_limit: float = 1.2
    cassie: str = "cassie_full"
    cassie_seed: str = "results/gaits/cassie_full.json"
    # Period [s] at which Cassie's torque and speed limits are imposed.
    cassie_period: float = 1.0
    # The gait the Cassie run starts from, if not the seed (e.g. an earlier run's optimum, to resume it
    # with finer collision sampling); the table's unconstrained row is the seed's either way.
    cassie_start: str = "studies/data/cassie_full_executable_128_phases.json"
    # Skip Cassie (a quick run).
    swimmer_only: bool = False
    options: GaitOptimizationOptions = dc.field(default_factory=lambda: GaitOptimizationOptions(
        solver=SolverOptions(max_iterations=120, rounds=4),
        coordinates=CoordinateOptions(fixed_rounds=3, live_iterations=40),
        executable=ExecutableOptions(collision_free=True, collision_margin=0.002, collision_samples=256,
                                     torque_samples=32)))


# A limit is active at a gait when it is this close to it: within this fraction of a joint's range or of a
# torque or speed limit, or within ACTIVE_DISTANCE [m] of the smallest distance the run asked for.
ACTIVE_FRACTION = 0.01
ACTIVE_DISTANCE = 1e-3


def active_limits(report, distance_margin: float = 0.0) -> list:
    """The limits ``report`` (a FeasibilityReport) finds the gait at or past, as short names."""
    m = report.margins
    out = []
    def span(rec):
        return float("inf") if rec["lower"] is None or rec["upper"] is None else rec["upper"] - rec["lower"]

    for rec in m.get("joint_ranges", []):
        if rec["margin"] is not None and rec["margin"] <= ACTIVE_FRACTION * span(rec):
            out.append(f"{rec['joint']} range ({rec['side']}, {rec['kind']})")
    # A shape variable's box counts on its own only where it is narrower than its driven joint's range.
    own = {tuple(r["moved_by"]): (r["lower"], r["upper"]) for r in m.get("joint_ranges", []) if r["kind"] == "driven"}
    for rec in m.get("shape_ranges", []):
        if own.get((rec["variable"],)) == (rec["lower"], rec["upper"]):
            continue
        if rec["margin"] is not None and rec["margin"] <= ACTIVE_FRACTION * span(rec):
            out.append(f"{rec['variable']} range ({rec['side']})")
    out += [f"{rec['actuator'] or rec['joint']} torque" for rec in m.get("torques", [])
            if rec["ratio"] is not None and rec["ratio"] >= 1 - ACTIVE_FRACTION]
    out += [f"{rec['joint']} speed" for rec in m.get("speeds", []) if rec["ratio"] >= 1 - ACTIVE_FRACTION]
    out += [f"{' / '.join(rec['pair'])} distance" for rec in m.get("distances", [])
            if rec["min_distance"] <= distance_margin + ACTIVE_DISTANCE]
    return out


def _row(label, system, gait, period, constraints, efficiency, unconstrained_efficiency, distance_margin=0.0):
    report = check_gait(system, gait, period=period)
    per_period = report.displacement_per_period
    return {
        "gait": label, "constraints": constraints, "feasible": report.feasible,
        "efficiency_exact": efficiency,
        "efficiency_cost_percent": 100 * (1 - efficiency / unconstrained_efficiency),
        "min_distance_m": report.min_distance, "closest_pair": " / ".join(report.closest_pair or ()),
        "joint_limit_margin_rad": report.joint_limit_margin,
        "max_torque_ratio": report.max_torque_ratio, "max_velocity_ratio": report.max_velocity_ratio,
        "period_s": report.period, "shortest_period_s": report.shortest_period,
        "displacement_per_period": per_period, "rate_per_s": report.rate, "rate_unit": report.rate_unit,
        "first_violation": report.violations[0] if report.violations else "",
        "active_limits": "; ".join(active_limits(report, distance_margin)),
    }, report


def run(config: Config, output_dir: Path, progress=print):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rows = []
    starts = {config.cassie: config.cassie_start} if config.cassie_start else {}
    jobs = [(config.swimmer, config.swimmer_seed,
             config.options.with_(executable={"joint_limit": config.swimmer_joint_limit, "period": None,
                                             "torque_limits": False}),
             f"collision-free, joints within +-{config.swimmer_joint_limit:g} rad")]
    if not config.swimmer_only:
        jobs.append((config.cassie, config.cassie_seed, config.options.with_(executable={"period": config.cassie_period}),
                     f"collision-free, torque and speed limits at {config.cassie_period:g} s"))
    for name, seed_path, options, constraints in jobs:
        system = cached_system(name)
        seed = Gait.load(REPO / seed_path)
        checked = with_joint_limit(system, options.executable.joint_limit) if options.executable.joint_limit else system
        label = f"{name}_executable"
        start_path = starts.get(name, seed_path)
        progress(f"== {label}: seeded by {seed_path}" + (f", started from {start_path}" if start_path != seed_path else "")
                 + f"; {constraints}")
        start = Gait.load(REPO / start_path)
        summary = run_optimization(system, start, output_dir / label, options=options, init_label=start_path,
                                   progress=progress, overwrite=True)
        gait = Gait.load(Path(summary["out_dir"]) / "gait.json")
        base_eff = _seed_efficiency(system, seed)
        margin = options.executable.collision_margin if options.executable.collision_free else 0.0
        row_u, _ = _row(name, checked, seed, options.executable.period, "none (the published optimum)", base_eff, base_eff, margin)
        row_e, report = _row(label, checked, gait, options.executable.period, constraints, summary["efficiency_exact"], base_eff,
                             margin)
        row_e["outcome"], row_u["outcome"] = summary["outcome"], "solved"
        rows += [row_u, row_e]
        summary["feasibility"] = report.to_dict()
        write_json_atomic(output_dir / label / "result.json", summary)
    columns = ["gait", "constraints", "outcome", "feasible", "efficiency_exact", "efficiency_cost_percent",
               "min_distance_m", "closest_pair", "joint_limit_margin_rad", "max_torque_ratio", "max_velocity_ratio",
               "period_s", "shortest_period_s", "displacement_per_period", "rate_per_s", "rate_unit", "first_violation",
               "active_limits"]
    write_table(output_dir, "executable_gaits", rows, columns)
    notes = ["", f"`active_limits`: the limits each gait is at (or past), from `drake-geomp check`'s margins of every "
             f"limit: a joint's range (every joint of the plant: driven, coupled, locked; the shape variables' "
             f"own box where narrower) within {100 * ACTIVE_FRACTION:g} % of the range, a motor's torque or a "
             f"joint's speed within {100 * ACTIVE_FRACTION:g} % of its limit at the period, a pair of bodies within "
             f"{1000 * ACTIVE_DISTANCE:g} mm of the distance the run asked for "
             f"({1000 * config.options.executable.collision_margin:g} mm). The full margins are in each run's "
             "`executable/NAME.result.json` (`feasibility.margins`)."]
    path = output_dir / "executable_gaits.md"
    write_text_atomic(path, path.read_text() + "\n".join(notes) + "\n")
    return rows


def _seed_efficiency(system, gait) -> float:
    """The seed's exact efficiency in its own optimal coordinates (as its table reports it)."""
    from drake_geomp.analysis import optimal_displacement_report

    return float(optimal_displacement_report(system, gait, exact="simulator")["efficiency"])


def publish_results(config: Config, output_dir, results_dir):
    """Publish the table and gaits, then the runs' result files, all in the study's provenance record."""
    output_dir, results_dir = Path(output_dir), Path(results_dir)
    seeds = [REPO / config.swimmer_seed] + ([] if config.swimmer_only else [REPO / config.cassie_seed])
    seeds += [REPO / config.cassie_start] if config.cassie_start and not config.swimmer_only else []
    publish("executable_gaits", output_dir, results_dir, inputs=seeds)
    record_path = results_dir / PROVENANCE / "executable_gaits.json"
    record = json.loads(record_path.read_text())
    for run_dir in sorted(p for p in output_dir.iterdir() if p.is_dir() and (p / "result.json").is_file()):
        dst = f"{RESULT_FILES}/{run_dir.name}.result.json"
        result = json.loads((run_dir / "result.json").read_text())
        result.pop("out_dir", None)  # a path of the machine that ran it
        write_json_atomic(results_dir / dst, result)
        record["files"][dst] = {"source": f"{run_dir.name}/result.json", "sha256": sha256(results_dir / dst)}
    write_json_atomic(record_path, record)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/executable_gaits", publish_results=publish_results)


if __name__ == "__main__":
    main()
