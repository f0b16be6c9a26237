"""What the motors' rotors change: Cassie's optimal gait, its efficiency and the executable gait's torques.

``cassie_full_rotors`` is ``cassie_full`` with ``rotor_inertia: true``
(drake_geomp/mechanics/rotors.py: each rotor spins at its gear ratio times
its joint's rate, a gyrostat in the connection, its reflected inertia in
the cost metric and the torques). The study

- measures the published cassie_full optimum (``results/gaits/cassie_full.json``)
  on both models: exact net rotation and efficiency in the gait's own
  optimal coordinates;
- optimises cassie_full_rotors from that gait (the options of
  studies/cassie_gaits.py) and measures its optimum the same way;
- checks the executable gait (``results/gaits/cassie_full_executable.json``)
  at its period on both models: the largest motor torque over its limit,
  joint speed over its limit, feasibility.

Writes ``rotor_inertia.csv/.md`` and the optimum ``cassie_full_rotors/gait.json``.

    python studies/rotor_inertia.py --out out/rotor_inertia [--publish results]
"""

import dataclasses as dc
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import check_gait
from drake_geomp.app import run_optimization, study_main
from drake_geomp.files import write_provenance, write_table
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import GaitOptimizationOptions, verify_gait

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    base: str = "cassie_full"
    rotors: str = "cassie_full_rotors"
    seed: str = "results/gaits/cassie_full.json"
    executable: str = "results/gaits/cassie_full_executable.json"
    # The period the executable gait was made executable at [s].
    period: float = 1.0
    # Skip the optimisation (a quick run: the measurements only).
    measure_only: bool = False
    options: GaitOptimizationOptions = dc.field(default_factory=GaitOptimizationOptions)


def _on(system, gait: Gait) -> Gait:
    return dc.replace(gait, system=system.name)


def _measured(label, system, gait, options, gait_name, **extra):
    """A row: the gait's exact net rotation and efficiency in its own optimal coordinates on ``system``."""
    _, exact, _, violations = verify_gait(system, gait, system.direction_index, options)
    return {"row": label, "model": system.name, "gait": gait_name,
            "rotation_y_per_cycle": float(exact.displacement), "effort_E1": float(exact.effort),
            "efficiency_exact": float(exact.efficiency), "violations": len(violations), **extra}


def _torques(label, system, gait, period):
    report = check_gait(system, gait, period=period)
    return {"row": label, "model": system.name, "gait": Path(label).stem, "period_s": period,
            "max_torque_ratio": report.max_torque_ratio, "max_velocity_ratio": report.max_velocity_ratio,
            "feasible": report.feasible, "first_violation": report.violations[0] if report.violations else ""}


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    base, rotors = cached_system(config.base), cached_system(config.rotors)
    seed = Gait.load(REPO / config.seed)
    rows = [_measured("published optimum", base, seed, config.options, Path(config.seed).stem),
            _measured("published optimum", rotors, _on(rotors, seed), config.options, Path(config.seed).stem)]
    if not config.measure_only:
        summary = run_optimization(rotors, _on(rotors, seed), output_dir / rotors.name, options=config.options,
                                   init_label=config.seed, overwrite=True)
        optimum = Gait.load(Path(summary["out_dir"]) / "gait.json")
        rows.append(_measured("re-optimised", rotors, optimum, config.options, rotors.name,
                              outcome=summary["outcome"], wall_time_s=summary["wall_time_s"]))
    executable = Gait.load(REPO / config.executable)
    torque_rows = [_torques(config.executable, base, executable, config.period),
                   _torques(config.executable, rotors, _on(rotors, executable), config.period)]
    write_table(output_dir, "rotor_inertia", rows)
    write_table(output_dir, "rotor_inertia_torques", torque_rows)
    return rows, torque_rows


def inputs(config: Config) -> list:
    """The gaits the study reads."""
    return [REPO / config.seed, REPO / config.executable]


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/rotor_inertia", inputs=inputs)


if __name__ == "__main__":
    main()
