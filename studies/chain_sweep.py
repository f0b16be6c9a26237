"""A sweep over chain swimmers of many lengths: optimal coordinates and gaits, in parallel.

For each number of links N (chains built for the purpose, total length 1)
and each seed (a random phase perturbation of the serpenoid reference gait):
the gait-based coordinate optimization's cost and cBVI error, and
optionally an optimised gait's exact efficiency. Tasks run on local worker
processes (default) or a Dask cluster (``--backend dask``; the ``dask``
extra). Each task's result is saved as it finishes; a rerun skips finished
tasks. Writes ``chain_sweep.csv/.md``.

    python studies/chain_sweep.py --out out/chain_sweep --links 3 6 12 30 --seeds 0 1
"""

import dataclasses as dc
import tempfile
import time
from pathlib import Path
from typing import List

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_geomp import UserError
from drake_geomp.analysis import displacement_in
from drake_geomp.app import ScriptTask, int_in, run_sweep, study_main
from drake_geomp.files import MAX_SHAPE_VARIABLES, write_provenance, write_table
from drake_geomp.geometry import Gait, bvi, cone_bracket_integral, net_coords, optimize_coordinates, sample_gait
from drake_geomp.mechanics import LocomotionSystem, chain_urdf, swimmer_config
from drake_geomp.optimization import GaitOptimizationOptions, SolverOptions, optimize_gait, reference_gait

# A chain of N links has N - 1 shape variables: at least 2 for a gait.
MAX_LINKS = MAX_SHAPE_VARIABLES + 1


@dc.dataclass
class Config:
    links: List[int] = dc.field(default_factory=lambda: [3, 6, 12, 30])
    seeds: List[int] = dc.field(default_factory=lambda: [0, 1])
    # Optimise each gait too (slow for long chains); else coordinates only.
    optimize: bool = False
    backend: str = "processes"
    workers: int = 2
    scheduler: str = ""  # a Dask scheduler address; empty starts a LocalCluster


def chain_task(task):
    """A sweep task: one chain of ``links`` links and one ``seed``.

    The serpenoid reference gait with its harmonics perturbed by 10 % (the
    seed), its gait-based optimal coordinates (time, cBVI error), and with
    ``optimize`` an optimised gait's exact efficiency. The workers reach it
    by this file's path (``ScriptTask``).
    """
    N, seed = task["links"], task["seed"]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"chain_{N}.urdf"
        path.write_text(chain_urdf(f"chain_{N}", N))
        system = LocomotionSystem(swimmer_config(N, str(path), name=f"chain_{N}"))
        base = reference_gait(system, 0.8)
        rng = np.random.default_rng(seed)
        gait = Gait(system.name, base.a0, base.a * (1 + 0.1 * rng.normal(size=base.a.shape)),
                    base.b * (1 + 0.1 * rng.normal(size=base.b.shape)))
        t0 = time.perf_counter()
        coords = optimize_coordinates(system, gait)
        t_coords = time.perf_counter() - t0
        G, net = net_coords(system.group, sample_gait(system, gait))
        exact = displacement_in(system, coords, gait, G, net)
        fn = coords.connection_fn()
        cb = bvi(sample_gait(system, gait, A_fn=fn)) + cone_bracket_integral(system, gait, A_fn=fn)
        out = {"n": system.n, "coordinates_s": t_coords, "exact_x": float(exact[0]),
               "cbvi_error_optimal": float(abs(cb[0] - exact[0]) / abs(exact[0]))}
        if task.get("optimize"):
            options = GaitOptimizationOptions(solver=SolverOptions(progress_every=0, rounds=1))
            result = optimize_gait(system, gait, options=options, progress=None)
            out.update(efficiency_exact=result.efficiency_exact, status=result.status, optimize_s=result.wall_time_s)
        return out


# The task as the workers find it, whether this file runs as a script, by ``drake-geomp study`` or as a module.
CHAIN_TASK = ScriptTask(str(Path(__file__).resolve()), "chain_task")


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    tasks = [{"links": N, "seed": s, **({"optimize": True} if config.optimize else {})}
             for N in config.links for s in config.seeds]
    rows = run_sweep(CHAIN_TASK, tasks, output_dir, config.backend, config.workers, config.scheduler or None)
    write_table(output_dir, "chain_sweep", rows)
    return rows


def check(config: Config) -> None:
    """Every chain has 3 to MAX_LINKS links (UserError otherwise)."""
    bad = [N for N in config.links if not 3 <= N <= MAX_LINKS]
    if bad:
        raise UserError(f"chain_sweep: links {bad} out of range; each chain needs 3 to {MAX_LINKS} links")


def main(argv=None):
    return study_main(argv, __doc__, Config, run, out="out/chain_sweep", publishes=False, check=check, options={
        "--links": dict(nargs="*", type=int_in(3, MAX_LINKS), help=f"numbers of links, 3 to {MAX_LINKS} each"),
        "--seeds": dict(nargs="*", type=int), "--backend": dict(choices=["processes", "dask"]),
        "--workers": dict(type=int), "--optimize": dict(action="store_true", help="also optimise each gait")})


if __name__ == "__main__":
    main()
