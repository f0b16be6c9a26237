"""Momentum drift: the reconstruction with nonzero angular momentum against Drake free fall.

Each free-floating system runs its gait (results/gaits/SYSTEM.json where
present, else the reference gait) for one period of ``period`` seconds,
started with the body frame turning at each of ``angular_velocities``
(rad/s, body frame, the shape moving as the gait says, the centre of mass at
rest). Drake's MultibodyPlant in free fall, its joints tracking the gait
(``simulation.free_fall_simulation``), against the reconstruction with the
drift xi = -A(r) r_dot + I_loc(r)^-1 R^T pi (``mechanics.momentum_drift``),
pi the momentum Drake measures at the start. Each free fall is run again at
its accuracy times ``error_check_factor``: the distance between the two is
the simulation's own error, and that tighter run's distance from the
prediction is given too (``rotation_error_tight_rad``): a difference that is
the simulator's shrinks with its accuracy. The zero-momentum rotation of the
same gait is beside it, to show what the drift does.

Writes ``momentum_drift.csv/.md`` (rotation vectors of the body frame in its
starting frame, rad; momentum kg m^2/s).

    python studies/momentum_drift.py --out out/momentum_drift [--publish results]
"""

import dataclasses as dc
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp import UserError
from drake_geomp.analysis import attributed_to, rotation_distance
from drake_geomp.app import gait_files, study_main
from drake_geomp.files import path_in, write_provenance, write_table
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import simulate_free_fall, simulate_gait

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    systems: List[str] = dc.field(default_factory=lambda: ["cassie_reduced", "space_snake_20"])
    # Gaits: results/gaits/SYSTEM.json where present, else the reference gait.
    gaits_folder: str = "results/gaits"
    # Initial angular velocities of the body frame [rad/s, body frame]: about each axis, and about all three.
    # (one row each; an array, since pydrake's typed YAML reads no list of lists)
    angular_velocities: np.ndarray = dc.field(default_factory=lambda: np.array([
        [0.5, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.5], [0.3, -0.4, 0.6]]))
    period: float = 1.0
    # Target accuracy of the free fall's error-controlled integrator.
    free_fall_accuracy: float = 1e-8
    # Each run again at its accuracy times this: the distance between the two is the simulation's own error.
    error_check_factor: float = 1e-2
    random_seed: int = 0

    def __post_init__(self):
        # An array, whether given as one or as lists (the typed YAML writes and reads an array).
        self.angular_velocities = np.asarray(self.angular_velocities, float)


def check(config: Config) -> None:
    """The angular velocities are rows of three finite numbers (UserError naming the key otherwise)."""
    omega = np.asarray(config.angular_velocities, float)
    if omega.ndim != 2 or omega.shape[0] == 0 or omega.shape[1] != 3 or not np.all(np.isfinite(omega)):
        raise UserError(f"momentum_drift: angular_velocities must be rows of three finite numbers [rad/s, body "
                        f"frame], e.g. [[0.5, 0.0, 0.0]]; got an array of shape {omega.shape}")
    config.angular_velocities = omega


def gait_for(system, config):
    path = path_in(REPO / config.gaits_folder, system.name, ".json") if config.gaits_folder else None
    if path is not None and path.is_file():
        return Gait.load(path), "optimal"
    return (reference_gait(system, 0.3) if system.name.startswith("cassie") else reference_gait(system)), "reference"


def vector(v) -> str:
    return " ".join(f"{x:.9f}" for x in v)


def run(config: Config, output_dir: Path) -> List[dict]:
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    start = time.perf_counter()
    rows = []
    for name in config.systems:
        system = cached_system(name)
        gait, label = gait_for(system, config)
        zero = simulate_gait(system, gait).coords
        for omega in config.angular_velocities:
            omega = np.asarray(omega, float)
            res = simulate_free_fall(system, gait, 1, period=config.period, accuracy=config.free_fall_accuracy,
                                     base_angular_velocity=omega)
            tight = simulate_free_fall(system, gait, 1, period=config.period, base_angular_velocity=omega,
                                       accuracy=config.free_fall_accuracy * config.error_check_factor)
            own_error = rotation_distance(res.rotation_simulated, tight.rotation_simulated)
            rows.append({
                "system": name, "gait": label, "period_s": config.period,
                "initial_angular_velocity": " ".join(f"{x:g}" for x in omega),
                "momentum": vector(res.momentum), "momentum_norm": float(np.linalg.norm(res.momentum)),
                "rotation_vector_zero_momentum": vector(zero),
                "rotation_vector_predicted": vector(res.rotation_predicted),
                "rotation_vector_simulated": vector(res.rotation_simulated),
                "net_rotation_predicted_rad": float(np.linalg.norm(res.rotation_predicted)),
                "rotation_error_rad": res.rotation_error, "relative_error": res.relative_error,
                "simulation_error_rad": own_error,
                "difference_attributed_to": attributed_to(res.rotation_error, own_error),
                "accuracy_tight": config.free_fall_accuracy * config.error_check_factor,
                "rotation_error_tight_rad": tight.rotation_error,
                "max_tracking_error_rad": res.max_tracking_error, "max_momentum_change": res.max_momentum})
            print(f"[{time.perf_counter() - start:6.1f}s] {name} {label} omega {omega}: rotation error "
                  f"{res.rotation_error:.2e} rad (relative {res.relative_error:.2e}; the simulation's own error "
                  f"{own_error:.1e} rad; {tight.rotation_error:.1e} rad at the tighter accuracy), "
                  f"|pi| {np.linalg.norm(res.momentum):.4g}", flush=True)
    write_table(output_dir, "momentum_drift", rows)
    return rows


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.gaits_folder)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/momentum_drift", inputs=inputs, check=check)


if __name__ == "__main__":
    main()
