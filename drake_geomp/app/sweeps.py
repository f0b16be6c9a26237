"""Sweeps that outgrow one process: many independent runs on local processes or a Dask cluster.

A sweep is a list of task dicts (systems x seeds x parameters) and a task
function taking one dict and returning a dict of results. ``run_sweep``
runs them on a ``concurrent.futures`` process pool (default) or on a Dask
distributed cluster (``backend="dask"``, the optional ``dask`` extra; a
``LocalCluster`` on loopback unless a scheduler address is given). Each
finished task's result is written at once (atomically) to
``OUT/tasks/NAME.json``, so an interrupted sweep keeps what it finished and a
rerun skips it. No scheduler of our own: the pool or Dask does the work.

A task function must reach the workers by pickling. One in a script loaded
from its path (a study run by ``drake-geomp study``) has no importable
module name; ``ScriptTask`` names it by file instead.
"""

from __future__ import annotations

import dataclasses as dc
import json
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Dict, List, Optional

from ..errors import UserError
from ..files.atomic_files import write_json_atomic
from ..files.output_paths import path_in, safe_name

BACKENDS = ("processes", "dask")

# Scripts a worker process has loaded for ScriptTask, by path.
_SCRIPTS: Dict[str, object] = {}


@dc.dataclass(frozen=True)
class ScriptTask:
    """The task function ``name`` of the script at ``path``, loaded by each worker on its first task.

    Picklable however the script itself was loaded (by path, as ``__main__``
    or as a module), on either backend.
    """

    path: str
    name: str
    # (key, value) pairs every task is given besides its own (e.g. the run's folder): not in its name.
    context: tuple = ()

    def __call__(self, task: Dict) -> Dict:
        module = _SCRIPTS.get(self.path)
        if module is None:
            from .study_runs import module_from_file

            module = _SCRIPTS[self.path] = module_from_file(self.path)
        return getattr(module, self.name)({**dict(self.context), **task})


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
