"""Optimal pitch gaits of Cassie in free fall: the reduced 4-DOF model, then the full 10-DOF model seeded by it.

Legs half a period apart (the right leg is the left delayed by pi), joint
limits from the model, efficiency at unit average actuator-force effort
(rotation per cycle / E1^(1/4)), rotation measured in each gait's optimal
coordinates with no net roll or yaw. Writes ``SYSTEM/gait.json`` and
``result.json`` per model and ``cassie_gaits.csv/.md``; ``--publish`` copies
the gaits into ``results/gaits/``.

    python studies/cassie_gaits.py --out out/cassie_gaits [--publish]
"""

import dataclasses as dc
import shutil
import sys
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.gait import Gait
from drake_geomp.gait_library import embed_reduced_gait
from drake_geomp.gait_optimization import GaitOptimizationOptions
from drake_geomp.optimization_runs import initial_gait, run_optimization
from drake_geomp.results_io import study_config, study_parser, write_provenance, write_table
from drake_geomp.systems import cached_system

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    reduced: str = "cassie_reduced"
    full: str = "cassie_full"
    # Skip the full model (a quick run).
    reduced_only: bool = False
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)
    random_seed: int = 0


def run(config: Config, output_dir: Path, publish: bool = False):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    rows = []
    plan = [(config.reduced, None)] + ([] if config.reduced_only else [(config.full, config.reduced)])
    try:
        for name, seed_from in plan:
            system = cached_system(name)
            if seed_from is None:
                gait, label = initial_gait(system, "circle", system.direction_index), "reference gait"
            else:
                seed = Gait.load(output_dir / seed_from / "gait.json")
                gait, label = embed_reduced_gait(seed, cached_system(seed_from), system), f"{seed_from} optimum"
            print(f"== {name}: seeded by {label}", flush=True)
            summary = run_optimization(system, gait, output_dir / name, options=config.options, init_label=label)
            rows.append({"system": name, "n": system.n, "seed": label, "efficiency_exact": summary["efficiency_exact"],
                         "efficiency_cbvi": summary["efficiency_cbvi"], "pitch_per_cycle": summary["displacement_exact"][1],
                         "effort_E1": summary.get("effort", float("nan")), "status": summary["status"],
                         "evaluations": summary["iterations"], "wall_time_s": summary["wall_time_s"]})
            if summary["interrupted"]:
                raise KeyboardInterrupt
    except KeyboardInterrupt:
        print("interrupted: writing what was finished", file=sys.stderr)
        if rows:
            write_table(output_dir, "cassie_gaits", rows)
        raise
    write_table(output_dir, "cassie_gaits", rows)
    if publish:
        for row in rows:
            shutil.copyfile(output_dir / row["system"] / "gait.json", REPO / "results" / "gaits" / f"{row['system']}.json")
        shutil.copyfile(output_dir / "cassie_gaits.md", REPO / "results" / "cassie_gaits.md")
    return rows


def main(argv=None):
    parser = study_parser(__doc__, "out/cassie_gaits")
    parser.add_argument("--publish", action="store_true", help="copy the gaits and table into results/")
    args = parser.parse_args(argv)
    config = study_config(Config, args)
    run(config, Path(args.out), args.publish)


if __name__ == "__main__":
    main()
