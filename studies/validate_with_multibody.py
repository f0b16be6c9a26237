"""Drake multibody simulations against the kinematic predictions.

1. Cassie in free fall: the plant's joints track each optimal gait (computed
   torque, the base free); the pelvis rotation after 1 and several periods
   against the ReconstructionSystem's exact prediction.
2. A swimmer in a drag field: link masses scaled by eps, drag on every link;
   the net displacement against the kinematic prediction as eps -> 0, with
   the observed order.

Each run is error-controlled (Drake's default integrator at ``accuracy``)
and run again at ``accuracy`` times ``error_check_factor``: the distance
between the two is the simulation's own error. The tables give the
simulated and the predicted value under their own names, their difference
and that error; a difference is attributed to physics
(``difference_attributed_to``) only where it is larger than the error.
In free fall the physics is the same as the prediction's (zero momentum),
so the difference should be within the error; in the drag field the link
masses make a difference of order eps.

Writes ``free_fall.csv/.md`` (pelvis rotations as rotation vectors, rad),
``drag_field.csv/.md``, ``drag_convergence.png/.pdf`` and a Meshcat
recording (HTML, plays offline) of every run (``record``; not published).

    python studies/validate_with_multibody.py --out out/validate_with_multibody [--publish results]
"""

import dataclasses as dc
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.analysis import attributed_to, rotation_distance
from drake_geomp.app import gait_files, study_main
from drake_geomp.files import path_in, save_figure, write_provenance, write_table
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import cached_system
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import simulate_free_fall, simulate_in_drag
from drake_geomp.visualization import MeshcatRecording

REPO = Path(__file__).resolve().parents[1]


@dc.dataclass
class Config:
    cassie_systems: List[str] = dc.field(default_factory=lambda: ["cassie_reduced", "cassie_full"])
    # Gaits: results/gaits/SYSTEM.json where present, else the reference gait.
    gaits_folder: str = "results/gaits"
    periods: List[int] = dc.field(default_factory=lambda: [1, 3])
    swimmer: str = "swimmer_3"
    eps: List[float] = dc.field(default_factory=lambda: [1e-1, 3e-2, 1e-2, 3e-3, 1e-3])
    # Target accuracy of the error-controlled integrator in free fall and in the drag field.
    free_fall_accuracy: float = 1e-8
    drag_accuracy: float = 1e-9
    # Each run again at its accuracy times this: the distance between the two is the simulation's own error.
    error_check_factor: float = 1e-2
    # Save a Meshcat recording (HTML) of every run.
    record: bool = True
    random_seed: int = 0


def gait_for(system, config):
    path = path_in(REPO / config.gaits_folder, system.name, ".json")
    return (Gait.load(path), "optimal") if config.gaits_folder and path.is_file() else (reference_gait(system, 0.6), "reference")


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    start = time.perf_counter()
    free_fall = []
    for name in config.cassie_systems:
        system = cached_system(name)
        gait, label = gait_for(system, config)
        for periods in config.periods:
            html = path_in(output_dir, f"{name}_{periods}_periods", ".html") if config.record else None
            res = simulate_free_fall(system, gait, periods, accuracy=config.free_fall_accuracy,
                                     recording=MeshcatRecording(html) if html else None)
            tight = simulate_free_fall(system, gait, periods, accuracy=config.free_fall_accuracy * config.error_check_factor)
            own_error = rotation_distance(res.rotation_simulated, tight.rotation_simulated)
            free_fall.append({"system": name, "gait": label, "periods": periods, "accuracy": config.free_fall_accuracy,
                              "rotation_vector_predicted": " ".join(f"{v:.9f}" for v in res.rotation_predicted),
                              "rotation_vector_simulated": " ".join(f"{v:.9f}" for v in res.rotation_simulated),
                              "net_rotation_predicted_rad": float(np.linalg.norm(res.rotation_predicted)),
                              "net_rotation_simulated_rad": float(np.linalg.norm(res.rotation_simulated)),
                              "rotation_error_rad": res.rotation_error, "relative_error": res.relative_error,
                              "simulation_error_rad": own_error,
                              "difference_attributed_to": attributed_to(res.rotation_error, own_error),
                              "max_tracking_error_rad": res.max_tracking_error, "max_momentum": res.max_momentum})
            print(f"[{time.perf_counter() - start:6.1f}s] {name} {label} x{periods}: relative rotation error "
                  f"{res.relative_error:.2e} (the simulation's own error {own_error:.1e} rad), tracking "
                  f"{res.max_tracking_error:.1e} rad", flush=True)
    if free_fall:
        write_table(output_dir, "free_fall", free_fall)
    swimmer = cached_system(config.swimmer)
    gait, label = gait_for(swimmer, config)
    drag = []
    for eps in config.eps:
        html = path_in(output_dir, f"{swimmer.name}_eps_{eps:g}", ".html") if config.record else None
        res = simulate_in_drag(swimmer, gait, eps, accuracy=config.drag_accuracy,
                               recording=MeshcatRecording(html) if html else None)
        tight = simulate_in_drag(swimmer, gait, eps, accuracy=config.drag_accuracy * config.error_check_factor)
        # The simulation's own error, relative to the predicted displacement as the error is.
        own_error = float(np.linalg.norm(res.displacement_simulated - tight.displacement_simulated)
                          / np.linalg.norm(res.displacement_predicted))
        drag.append({"system": swimmer.name, "gait": label, "eps": eps, "accuracy": config.drag_accuracy,
                     "relative_error": res.error, "simulation_error": own_error,
                     "difference_attributed_to": attributed_to(res.error, own_error),
                     "simulated": " ".join(f"{v:.6f}" for v in res.displacement_simulated),
                     "predicted": " ".join(f"{v:.6f}" for v in res.displacement_predicted),
                     "max_tracking_error_rad": res.max_tracking_error})
        print(f"[{time.perf_counter() - start:6.1f}s] {swimmer.name} eps {eps:.0e}: relative error {res.error:.2e}", flush=True)
    if len(drag) >= 2:
        e = np.array([r["eps"] for r in drag])
        err = np.array([r["relative_error"] for r in drag])
        order = float(np.polyfit(np.log(e), np.log(err), 1)[0])
        for r in drag:
            r["observed_order"] = order
        plot(e, err, order, swimmer.name, label, output_dir)
    if drag:
        write_table(output_dir, "drag_field", drag)
    return free_fall, drag


def plot(eps, err, order, name, label, output_dir):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.8, 3.6))
    ax.loglog(eps, err, "o-", lw=2, label=f"simulation, observed order {order:.2f}")
    ax.loglog(eps, err[0] * (eps / eps[0]), "k--", lw=1, label="order 1")
    ax.set_xlabel("link mass scale eps")
    ax.set_ylabel("relative error of net displacement")
    ax.set_title(f"{name} ({label} gait) in a drag field", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, output_dir, "drag_convergence")
    plt.close(fig)


def inputs(config: Config) -> list:
    """The files the study reads."""
    return gait_files(REPO / config.gaits_folder)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/validate_with_multibody", inputs=inputs)


if __name__ == "__main__":
    main()
