"""Sweeps that outgrow one process: many independent runs on local processes or a Dask cluster.

A sweep is a list of task dicts (systems x seeds x parameters) and a task
function taking one dict and returning a dict of results. ``run_sweep``
runs them on a ``concurrent.futures`` process pool (default) or on a Dask
distributed cluster (``backend="dask"``, the optional ``dask`` extra; a
``LocalCluster`` on loopback unless a scheduler address is given). Each
finished task's result is written at once (atomically) to
``OUT/tasks/NAME.json``, so an interrupted sweep keeps what it finished and a
rerun skips it. No scheduler of our own: the pool or Dask does the work.
"""

from __future__ import annotations

import json
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Dict, List, Optional

import numpy as np

from ..errors import UserError
from ..files.atomic_files import write_json_atomic
from ..files.output_paths import path_in, safe_name

BACKENDS = ("processes", "dask")


def task_name(task: Dict) -> str:
    """The task as one harmless file name (its values may come from files)."""
    return safe_name("_".join(f"{k}-{task[k]}" for k in sorted(task)))


def run_sweep(fn: Callable[[Dict], Dict], tasks: List[Dict], out_dir, backend: str = "processes",
              workers: int = 2, scheduler: Optional[str] = None, progress=print) -> List[Dict]:
    """Run ``fn`` on every task; results (task merged with fn's output) in task order."""
    if backend not in BACKENDS:
        raise UserError(f"backend {backend!r} is unknown; use one of {list(BACKENDS)}")
    out = Path(out_dir) / "tasks"
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    todo = []
    for task in tasks:
        path = path_in(out, task_name(task), ".json")
        if path.is_file():
            done[task_name(task)] = json.loads(path.read_text())
        else:
            todo.append(task)
    start = time.perf_counter()
    say = progress or (lambda _m: None)
    say(f"sweep: {len(tasks)} tasks, {len(done)} already done, {len(todo)} to run on {backend}")

    def finish(task, result):
        record = {**task, **result}
        write_json_atomic(path_in(out, task_name(task), ".json"), record)
        done[task_name(task)] = record
        say(f"[{time.perf_counter() - start:7.1f}s] done {task_name(task)} ({len(done)}/{len(tasks)})")

    if todo and backend == "processes":
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(fn, task): task for task in todo}
            for future in as_completed(futures):
                finish(futures[future], future.result())
    elif todo:
        try:
            from dask.distributed import Client, LocalCluster
            from dask.distributed import as_completed as dask_completed
        except ImportError:
            raise UserError("the dask backend needs the optional extra: pip install 'drake_geomp[dask]'") from None
        cluster = None if scheduler else LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                      host="127.0.0.1", dashboard_address=None)
        client = Client(scheduler or cluster)
        try:
            futures = {client.submit(fn, task, pure=False): i for i, task in enumerate(todo)}
            for future in dask_completed(list(futures)):
                finish(todo[futures[future]], future.result())
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return [done[task_name(task)] for task in tasks]


def chain_task(task):
    """A sweep task: one chain of ``links`` links and one ``seed``.

    The serpenoid reference gait with its harmonics perturbed by 10 % (the
    seed), its gait-based optimal coordinates (time, cBVI error), and with
    ``optimize`` an optimised gait's exact efficiency. Importable, so any
    worker (a forked process or a Dask worker) can run it.
    """
    from ..analysis.displacement_reports import displacement_in
    from ..geometry.coordinate_optimization import optimize_coordinates
    from ..geometry.displacement import bvi, cone_bracket_integral, net_coords, sample_gait
    from ..geometry.gait import Gait
    from ..mechanics.chain_models import chain_urdf, swimmer_config
    from ..mechanics.locomotion_system import LocomotionSystem
    from ..optimization.gait_library import reference_gait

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
            from ..optimization.gait_optimization import GaitOptimizationOptions, optimize_gait

            result = optimize_gait(system, gait, options=GaitOptimizationOptions(progress_every=0, rounds=1),
                                   progress=None)
            out.update(efficiency_exact=result.efficiency_exact, status=result.status, optimize_s=result.wall_time_s)
        return out
