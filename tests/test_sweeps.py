"""Sweeps on local processes and on a real Dask LocalCluster (loopback), with the chain study's task."""

import importlib.util
import json
from pathlib import Path

import pytest

from drake_geomp.app import ScriptTask, run_sweep
from drake_geomp.app.sweeps import task_name
from drake_geomp.errors import UserError

CHAIN_SWEEP = Path(__file__).resolve().parents[1] / "studies" / "chain_sweep.py"
# The study's task as the study hands it to the runner (found by path in each worker).
chain_task = ScriptTask(str(CHAIN_SWEEP), "chain_task")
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


def test_a_script_task_is_the_scripts_function_however_the_script_was_loaded():
    spec = importlib.util.spec_from_file_location("chain_sweep", CHAIN_SWEEP)
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)  # by path, as the study command and the tests load it: no importable name
    assert study.CHAIN_TASK == chain_task
    by_file, direct = chain_task({"links": 3, "seed": 0}), study.chain_task({"links": 3, "seed": 0})
    assert by_file.pop("coordinates_s") > 0 and direct.pop("coordinates_s") > 0  # a time: not reproducible
    assert by_file == direct
