"""How much of a wheeled robot's planned motion survives wheels that do not roll freely.

The connection of a wheeled robot assumes ideal wheels: no motion across
them, none resisted along them. Its Drake world (``simulation.plan_execution``)
can give each wheel a rolling resistance, a drag along the wheel of a
share of its lateral stiffness (``ModelError.rolling_resistance``), which
the planning model does not know. For each primitive the planner would use
(the max-efficiency x gait and the turning gait of ``plan``: the system's
published ones, or optimised here, ``app.plan_runs``), one cycle runs in
the world at each rolling resistance of ``rolling_resistances``; the row
gives the measured net displacement against the predicted one, and the
share of the primitive's step (x: the forward displacement; theta: the
turn) that is left.

Writes ``wheel_sensitivity.csv/.md``, ``wheel_sensitivity.png`` and the
gaits optimised here (``computed_SYSTEM_KIND.json``).

    python studies/wheel_sensitivity.py --out out/wheel_sensitivity [--publish results]
"""

import dataclasses as dc
import time
from pathlib import Path
from typing import List

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pydrake.common.yaml import yaml_dump_typed  # noqa: E402

from drake_geomp.app import plan_primitives, study_main  # noqa: E402
from drake_geomp.files import path_in, write_provenance, write_table  # noqa: E402
from drake_geomp.geometry import SE2  # noqa: E402
from drake_geomp.mechanics import cached_system  # noqa: E402
from drake_geomp.planning import Piece, Plan  # noqa: E402
from drake_geomp.simulation import ModelError, PlanarWorld  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
# The component of each kind's step: the forward displacement, the turn.
STEP_COMPONENT = {"x": 0, "theta": 2}


@dc.dataclass
class Config:
    system: str = "kinematic_snake_3"
    rolling_resistances: List[float] = dc.field(default_factory=lambda: [0.0, 0.001, 0.003, 0.01, 0.03, 0.05])
    results_folder: str = "results"


def one_cycle(system, gait, error: ModelError):
    """(predicted, measured) net displacement of one cycle of ``gait`` as (x, y, theta), and the run's steps."""
    plan = Plan(system.name, np.eye(3), [Piece(gait, 1.0, 1)], gait(np.array([0.0]))[0]).predict(system)
    world = PlanarWorld(system, error)
    world.start(plan.schedule)
    world.advance_to(plan.duration)
    return SE2.to_coords(plan.final_pose), SE2.to_coords(world.pose()), world.integrator_steps


def run(config: Config, output_dir: Path) -> List[dict]:
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    system = cached_system(config.system)
    computed = {}
    prims = plan_primitives(system, {}, REPO / config.results_folder, print, computed)
    for kind, gait in computed.items():
        gait.save(path_in(output_dir, f"computed_{system.name}_{kind}", ".json"))
    rows = []
    for kind, k in STEP_COMPONENT.items():
        prim = prims.best(kind)
        for rr in config.rolling_resistances:
            t0 = time.perf_counter()
            predicted, measured, steps = one_cycle(system, prim.gait, ModelError(rolling_resistance=rr))
            rows.append({"system": system.name, "kind": kind, "gait": prim.source, "rolling_resistance": rr,
                         "predicted_step": float(predicted[k]), "measured_step": float(measured[k]),
                         "step_share": float(measured[k] / predicted[k]),
                         "predicted": " ".join(f"{v:.6g}" for v in predicted),
                         "measured": " ".join(f"{v:.6g}" for v in measured),
                         "integrator_steps": steps, "wall_s": time.perf_counter() - t0})
            print(f"{system.name} {kind} at rolling resistance {rr:g}: {rows[-1]['step_share']:.1%} of the step "
                  f"({measured[k]:.4g} of {predicted[k]:.4g})", flush=True)
            write_table(output_dir, "wheel_sensitivity", rows)
    plot(rows, path_in(output_dir, "wheel_sensitivity", ".png"))
    return rows


def plot(rows, path) -> None:
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for kind, label in (("x", "forward step (x gait)"), ("theta", "turn (theta gait)")):
        sel = [r for r in rows if r["kind"] == kind and r["rolling_resistance"] > 0]
        ax.plot([100 * r["rolling_resistance"] for r in sel], [100 * r["step_share"] for r in sel], "o-", label=label)
    ax.axhline(100.0, color="0.5", lw=0.8, ls=":")
    ax.set_xscale("log")
    ax.set_xlabel("rolling resistance [% of the wheel's lateral stiffness]")
    ax.set_ylabel("share of the predicted step in Drake [%]")
    ax.set_title(f"{rows[0]['system']}: one cycle with wheels that resist rolling")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/wheel_sensitivity")


if __name__ == "__main__":
    main()
