"""Optimal gaits turning Cassie in free fall about its pitch axis: the reduced 4-DOF model, then the full 10-DOF model seeded by it.

Legs half a period apart (the right leg is the left delayed by pi, hip
abduction and rotation mirrored, as the system files declare), then the full
model again with all 10 variables free (``cassie_full_free``); joint
limits from the model, efficiency at unit average actuator-force effort
(rotation per cycle / E1^(1/4)), rotation measured in each gait's optimal
coordinates as the rotation vector's component about the body y axis
(``rotation_vector_y_per_cycle``, rad; not a roll-pitch-yaw angle), with
the components about x and z held near zero. Writes ``SYSTEM/gait.json``
and ``result.json`` per model and ``cassie_gaits.csv/.md``; ``--publish
results`` also copies the table and the gaits (as ``results/gaits/SYSTEM.json``)
into the results folder, with their provenance in
``results/provenance/cassie_gaits.json``.

    python studies/cassie_gaits.py --out out/cassie_gaits [--publish results]
"""

import dataclasses as dc
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app import initial_gait, optimize_in_sequence, study_main
from drake_geomp.files import write_provenance
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import GaitOptimizationOptions, embed_reduced_gait


@dc.dataclass
class Config:
    reduced: str = "cassie_reduced"
    full: str = "cassie_full"
    # Skip the full model (a quick run).
    reduced_only: bool = False
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)
    random_seed: int = 0


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))

    def seed_for(system, previous):
        if previous is None:
            return initial_gait(system, "circle", system.direction_index), "reference gait"
        if previous.system == system.name:  # the free full model starts from the symmetric optimum
            return previous, f"{system.name} symmetric optimum"
        return embed_reduced_gait(previous, cached_system(config.reduced), system), f"{config.reduced} optimum"

    def columns(summary):
        return {"rotation_vector_y_per_cycle": summary["displacement_exact"][1],
                "axis_angle_deg": summary["rotation_axis_angle_deg"], "effort_E1": summary.get("effort", float("nan"))}

    # The full model twice: with the mirror symmetry its system file declares,
    # and with all 10 variables free (seeded by the symmetric optimum).
    free = dc.replace(config.options, symmetry=False)
    names = [config.reduced] + ([] if config.reduced_only else [config.full, (f"{config.full}_free", config.full, free)])
    return optimize_in_sequence(names, seed_for, output_dir, config.options, "cassie_gaits", columns)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/cassie_gaits")


if __name__ == "__main__":
    main()
