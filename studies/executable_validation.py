"""The executable Cassie gait run by its own saturated motors in Drake, against the predicted rotation.

Runs ``results/gaits/cassie_full_executable.json`` (from the
executable_gaits study) on the MultibodyPlant in free fall at its period,
only the model's actuators acting, each clipped at its effort limit
(``simulation.saturated_free_fall``), and compares the pelvis rotation after
whole periods with the reconstruction's prediction.

The plant is discrete (the mechanism's coupler and lock constraints need
Drake's SAP solver), so the run has an error of its own, first order in
the time step. The study runs it at each of ``time_steps`` (each half the
one before) and reports, under separate names, the simulated rotation, the
predicted one, their difference, and the run's own error from its step
(``analysis.simulation_error.step_halving``), with Richardson's
extrapolation to a zero step as a last row. A difference is attributed to
physics only where it is larger than the run's own error.

Writes ``executable_validation.csv/.md`` and a Meshcat recording
``GAIT_PERIODS_periods.html`` of the run at the first step, with the
collision shapes drawn in translucent red (recordings stay in the output
folder).

    python studies/executable_validation.py --out out/executable_validation [--publish results]
"""

import dataclasses as dc
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import attributed_to, check_gait, rotation_distance, step_halving
from drake_geomp.app import study_main
from drake_geomp.files import path_in, write_provenance, write_table, write_text_atomic
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.simulation import TIME_STEP, simulate_saturated
from drake_geomp.visualization import MeshcatRecording

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    system: str = "cassie_full"
    gait: str = "results/gaits/cassie_full_executable.json"
    # The period the gait was made executable at [s], and how many periods to run.
    period: float = 1.0
    # One period turns about 1.56 rad: the rotation vector stays short of pi, where its sign is ambiguous.
    periods: List[int] = dc.field(default_factory=lambda: [1])
    # Time steps of the discrete plant [s], each half the one before (at least two: the run's own error).
    time_steps: List[float] = dc.field(default_factory=lambda: [TIME_STEP, TIME_STEP / 2, TIME_STEP / 4])
    record: bool = True


def _vector(v) -> List[float]:
    return np.round(np.asarray(v, float), 7).tolist()


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    system = cached_system(config.system)
    gait = Gait.load(REPO / config.gait)
    report = check_gait(system, gait, period=config.period)
    k = system.direction_index
    rows = []
    for periods in config.periods:
        runs = []
        for i, h in enumerate(config.time_steps):
            record = config.record and i == 0
            html = path_in(output_dir, f"{Path(config.gait).stem}_{periods}_periods", ".html") if record else None
            runs.append(simulate_saturated(system, gait, config.period, periods=periods, time_step=h,
                                         recording=MeshcatRecording(html, collision=True, frame_camera=True) if html else None))
        predicted = runs[0].rotation_predicted
        accuracy = step_halving([r.rotation_simulated for r in runs], config.time_steps, rotation_distance)
        # Each run's error estimate is itself uncertain by as much as the extrapolation (with two steps, by
        # nothing known: then the estimate alone).
        slack = accuracy.extrapolation_uncertainty or 0.0
        for h, result, step_error in zip(config.time_steps, runs, accuracy.errors):
            difference = rotation_distance(result.rotation_simulated, predicted)
            rows.append(_row(config, report, periods, h, result.rotation_simulated, predicted, difference, step_error,
                             step_error + slack, k, result))
        x0 = accuracy.extrapolated
        rows.append(_row(config, report, periods, 0.0, x0, predicted, rotation_distance(x0, predicted),
                         accuracy.extrapolation_uncertainty, accuracy.extrapolation_uncertainty, k, None,
                         order=accuracy.order))
    write_table(output_dir, "executable_validation", rows)
    _append_notes(output_dir, rows, config)
    return rows


def _row(config, report, periods, h, simulated, predicted, difference, own_error, error_bound, k, result, order=None):
    """One run (or, with ``result`` None, the extrapolation to a zero step); ``error_bound``: the run's own
    error with the uncertainty of its estimate, which a difference must exceed to be physics."""
    net_predicted = float(np.linalg.norm(predicted))
    return {
        "gait": Path(config.gait).stem, "period_s": config.period, "periods": periods,
        "time_step_s": h, "run": "discrete plant" if result is not None else f"h -> 0 (Richardson, order {order:.2f})",
        "feasible_at_period": report.feasible, "predicted_torque_ratio": report.max_torque_ratio,
        "commanded_torque_ratio": None if result is None else result.max_torque_ratio,
        "clipped_fraction": None if result is None else result.clipped_fraction,
        "rotation_vector_predicted": _vector(predicted), "rotation_vector_simulated": _vector(simulated),
        "net_rotation_predicted_rad": net_predicted, "net_rotation_simulated_rad": float(np.linalg.norm(simulated)),
        "pitch_predicted_rad": float(predicted[k]), "pitch_simulated_rad": float(simulated[k]),
        "difference_rad": difference, "relative_difference": difference / net_predicted,
        # The run's own error: from halving its step (the extrapolation: its change from the steps before).
        "simulation_error_rad": own_error,
        "difference_attributed_to": attributed_to(difference, error_bound) if error_bound is not None else "",
        "max_tracking_error_rad": None if result is None else result.max_tracking_error,
    }


def _append_notes(output_dir, rows, config):
    """A paragraph under the table: what is simulated, what predicted, and what the difference is."""
    first, last = rows[0], rows[-1]
    notes = [
        "",
        f"Simulated: the pelvis rotation of the MultibodyPlant (discrete, SAP, time step `time_step_s`) after "
        f"{first['periods']} period(s) of {first['period_s']:g} s, only the motors acting, clipped at their limits. "
        "Predicted: the reconstruction equation's exact rotation (error-controlled integration). "
        "`difference_rad` is the angle of the rotation between them; `simulation_error_rad` the run's own error "
        "from its time step, estimated by halving the step (in the last row, Richardson's extrapolation to a zero "
        "step, the change of the extrapolation from the coarser pair of steps); `difference_attributed_to` says "
        "\"physics\" only where the difference exceeds that error and the uncertainty of its estimate.",
        "",
        f"At the step {first['time_step_s']:g} s the plant turns {first['net_rotation_simulated_rad']:.4f} rad "
        f"(predicted {first['net_rotation_predicted_rad']:.4f} rad), a difference of {first['difference_rad']:.3g} rad "
        f"({100 * first['relative_difference']:.2f} % of the predicted rotation) against a step error of "
        f"{first['simulation_error_rad']:.3g} rad: {first['difference_attributed_to']}. Extrapolated to a zero step "
        f"the difference is {last['difference_rad']:.2g} rad (uncertainty of the extrapolation "
        f"{last['simulation_error_rad']:.2g} rad): {last['difference_attributed_to']}.",
    ]
    path = Path(output_dir) / "executable_validation.md"
    write_text_atomic(path, path.read_text() + "\n".join(notes) + "\n")


def inputs(config: Config) -> list:
    """The files the study reads."""
    return [REPO / config.gait]


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/executable_validation", inputs=inputs)


if __name__ == "__main__":
    main()
