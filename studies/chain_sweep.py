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
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_dump_typed

from drake_geomp.app.arguments import int_in
from drake_geomp.app.study_runs import study_main
from drake_geomp.app.sweeps import chain_task, run_sweep
from drake_geomp.errors import UserError
from drake_geomp.files.input_files import MAX_SHAPE_VARIABLES
from drake_geomp.files.results_io import write_provenance, write_table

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


def run(config: Config, output_dir: Path):
    output_dir = Path(output_dir)
    write_provenance(output_dir, yaml_dump_typed(config))
    tasks = [{"links": N, "seed": s, **({"optimize": True} if config.optimize else {})}
             for N in config.links for s in config.seeds]
    rows = run_sweep(chain_task, tasks, output_dir, config.backend, config.workers, config.scheduler or None)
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
