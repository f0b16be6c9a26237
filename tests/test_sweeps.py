"""Sweeps on local processes and on a real Dask LocalCluster (loopback)."""

import json

import pytest

from drake_geomp.app.sweeps import chain_task, run_sweep, task_name
from drake_geomp.errors import UserError

TASKS = [{"links": 3, "seed": 0}, {"links": 4, "seed": 1}]


def check(rows, tmp_path):
    assert [r["links"] for r in rows] == [3, 4]
    for r in rows:
        assert r["n"] == r["links"] - 1 and r["exact_x"] > 0 and r["cbvi_error_optimal"] < 0.05
        assert json.loads((tmp_path / "tasks" / f"{task_name({'links': r['links'], 'seed': r['seed']})}.json").read_text())


def test_sweep_on_processes_and_rerun_skips_finished_tasks(tmp_path):
    rows = run_sweep(chain_task, TASKS, tmp_path, "processes", workers=2, progress=None)
    check(rows, tmp_path)
    messages = []
    again = run_sweep(chain_task, TASKS, tmp_path, "processes", progress=messages.append)
    assert again == rows and "2 already done, 0 to run" in messages[0]


def test_sweep_on_a_dask_local_cluster(tmp_path):
    pytest.importorskip("dask.distributed", reason="the optional dask extra is not installed")
    rows = run_sweep(chain_task, TASKS, tmp_path, "dask", workers=2, progress=None)
    check(rows, tmp_path)


def test_unknown_backend_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="backend"):
        run_sweep(chain_task, TASKS, tmp_path, "slurm")
