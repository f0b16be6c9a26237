"""The executable Cassie gait run by its own saturated motors in Drake, against the predicted rotation.

Runs ``results/gaits/cassie_full_executable.json`` (from the
executable_gaits study) on the MultibodyPlant in free fall at its period,
only the model's actuators acting, each clipped at its effort limit
(``simulation.saturated_free_fall``), and compares the pelvis rotation after
whole periods with the reconstruction's prediction. Writes
``executable_validation.csv/.md`` and a Meshcat recording
``GAIT_PERIODS_periods.html`` with the collision shapes drawn in
translucent red (recordings stay in the output folder).

    python studies/executable_validation.py --out out/executable_validation [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis.gait_feasibility import check_gait
from drake_geomp.app.study_arguments import study_config, study_parser
from drake_geomp.files.results_io import publish, write_provenance, write_table
from drake_geomp.geometry.gait import Gait
from drake_geomp.mechanics.systems import cached_system
from drake_geomp.simulation.saturated_free_fall import TIME_STEP, simulate_saturated
from drake_geomp.visualization.animation import MeshcatRecording

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    system: str = "cassie_full"
    gait: str = "results/gaits/cassie_full_executable.json"
    # The period the gait was made executable at [s], and how many periods to run.
    period: float = 1.0
    # One period turns about 1.56 rad: the rotation vector stays short of pi, where its sign is ambiguous.
    periods: List[int] = dc.field(default_factory=lambda: [1])
    record: bool = True


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    system = cached_system(config.system)
    gait = Gait.load(REPO / config.gait)
    report = check_gait(system, gait, period=config.period)
    rows = []
    for periods in config.periods:
        html = output_dir / f"{Path(config.gait).stem}_{periods}_periods.html" if config.record else None
        result = simulate_saturated(system, gait, config.period, periods=periods, recording=MeshcatRecording(html, collision=True, frame_camera=True) if html else None)
        rows.append({
            "gait": Path(config.gait).stem, "period_s": config.period, "periods": periods, "time_step_s": TIME_STEP,
            "feasible_at_period": report.feasible, "predicted_torque_ratio": report.max_torque_ratio,
            "commanded_torque_ratio": result.max_torque_ratio, "clipped_fraction": result.clipped_fraction,
            "rotation_predicted": np.round(result.rotation_predicted, 6).tolist(),
            "rotation_simulated": np.round(result.rotation_simulated, 6).tolist(),
            "net_rotation_rad": float(np.linalg.norm(result.rotation_predicted)),
            "pitch_rate_rad_per_s": float(result.rotation_simulated[1] / (periods * config.period)),
            "relative_error": result.relative_error, "max_tracking_error_rad": result.max_tracking_error,
        })
    write_table(output_dir, "executable_validation", rows)
    return rows


def main(argv=None):
    parser = study_parser(__doc__, "out/executable_validation", publishes=True)
    args = parser.parse_args(argv)
    config = study_config(Config, args)
    run(config, Path(args.out))
    if args.publish:
        publish("executable_validation", args.out, args.publish, inputs=[REPO / config.gait])


if __name__ == "__main__":
    main()
