"""Stopping an optimisation never loses its result: signals and time limits at a given evaluation.

The signal is raised by the process itself when the evaluation counter
reaches k, so what is tested does not depend on the machine's speed.
"""

import json
import os
import signal

import numpy as np
import pytest

from drake_geomp.analysis import displacement_in
from drake_geomp.app import main, optimization_runs
from drake_geomp.geometry import Gait, optimize_coordinates
from drake_geomp.mechanics.system_config import DIRECTIONS
from drake_geomp.optimization import gait_program
from drake_geomp.simulation import simulate_gait

ORIGINAL_EVALUATE = gait_program.GaitRound.evaluate


def stop_at(monkeypatch, k, signals=(signal.SIGINT,), deadline=False):
    """From the k-th evaluation on, raise the given signals one per evaluation (or pass the deadline)."""
    pending = list(signals)

    def evaluate(self, z):
        if self.log.evaluations >= k:
            if deadline:
                self.deadline = -np.inf
            elif pending:
                os.kill(os.getpid(), pending.pop(0))
        return ORIGINAL_EVALUATE(self, z)

    monkeypatch.setattr(gait_program.GaitRound, "evaluate", evaluate)


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def independent_efficiency(system, gait, direction):
    """The efficiency in ``direction`` of a saved gait: simulated, moved into its own coordinates, divided by its cost."""
    from drake_geomp.geometry import efficiency, sample_gait

    G = simulate_gait(system, gait).g_final
    coords = optimize_coordinates(system, gait)
    x = displacement_in(system, coords, gait, G)
    k = DIRECTIONS[system.config.group].index(direction)
    samples = sample_gait(system, gait, derivatives=system.config.cost_metric == "inertia")
    return efficiency(system, float(x[k]), samples)["efficiency"]


@pytest.mark.parametrize("solver", ["snopt", "ipopt"])
@pytest.mark.parametrize("mode", ["sigint", "sigint-twice", "sigterm"])
def test_a_signal_keeps_the_best_gait(monkeypatch, capsys, tmp_path, systems, solver, mode):
    signum = signal.SIGTERM if mode == "sigterm" else signal.SIGINT
    stop_at(monkeypatch, 6, (signum,))
    if mode == "sigint-twice":  # the second Ctrl-C lands while the result is being measured and saved
        report = optimization_runs.optimal_displacement_report
        sent = []

        def report_after_a_signal(*args, **kwargs):
            if not sent:  # once: it stops the check's simulation, and the run saves what it has
                sent.append(True)
                os.kill(os.getpid(), signal.SIGINT)
            return report(*args, **kwargs)

        monkeypatch.setattr(optimization_runs, "optimal_displacement_report", report_after_a_signal)
    out = tmp_path / "run"
    code, _, err = run(capsys, "optimize", "swimmer_6", "--solver", solver, "--out", str(out))
    assert code == 128 + signum
    result = json.loads((out / "result.json").read_text())
    assert result["interrupted"] and result["outcome"] == "interrupted" and not result["success"]
    gait = Gait.load(out / "gait.json")
    assert result["efficiency_exact"] == pytest.approx(independent_efficiency(systems("swimmer_6"), gait, "x"), rel=1e-6)
    assert "Traceback" not in err


def test_a_signal_before_any_evaluation_writes_nothing(monkeypatch, capsys, tmp_path):
    stop_at(monkeypatch, 0)
    out = tmp_path / "run"
    code, _, err = run(capsys, "optimize", "swimmer_3", "--out", str(out))
    assert code == 130 and "nothing to save" in err
    assert not (out / "gait.json").exists() and not (out / "result.json").exists()


@pytest.mark.parametrize("solver", ["snopt", "ipopt"])
def test_time_limit_is_its_own_outcome(monkeypatch, capsys, tmp_path, solver):
    stop_at(monkeypatch, 8, deadline=True)
    out = tmp_path / "run"
    code, _, _ = run(capsys, "optimize", "swimmer_3", "--solver", solver, "--time-limit", "1000", "--out", str(out))
    result = json.loads((out / "result.json").read_text())
    assert code == 3 and result["outcome"] == "time limit" and result["time_limit_reached"]
    assert not result["interrupted"]
    Gait.load(out / "gait.json")


def test_a_folder_with_a_result_is_refused_before_any_work(monkeypatch, capsys, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "result.json").write_text(json.dumps({"system": "swimmer_3", "outcome": "solved", "efficiency_exact": 0.11}))
    (out / "gait.json").write_text("earlier")
    monkeypatch.setattr(gait_program.GaitRound, "evaluate", lambda *_: pytest.fail("evaluated"))
    code, _, err = run(capsys, "optimize", "swimmer_3", "--out", str(out))
    assert code == 1 and "--overwrite" in err and len(err.strip().splitlines()) == 1
    assert (out / "gait.json").read_text() == "earlier"


def test_an_interrupted_run_never_replaces_a_solved_one(monkeypatch, capsys, tmp_path):
    out = tmp_path / "run"
    assert run(capsys, "optimize", "swimmer_3", "--out", str(out))[0] == 0
    solved = (out / "gait.json").read_text()
    stop_at(monkeypatch, 4)
    code, stdout, _ = run(capsys, "optimize", "swimmer_3", "--out", str(out), "--overwrite")
    assert code == 130 and (out / "gait.json").read_text() == solved
    assert json.loads((out / "unfinished" / "result.json").read_text())["interrupted"]
    assert "unfinished" in stdout


@pytest.mark.parametrize("system, direction", [("swimmer_3", d) for d in DIRECTIONS["SE2"]]
                         + [("cassie_reduced", d) for d in DIRECTIONS["SO3"]])
def test_reported_efficiency_is_the_requested_directions(monkeypatch, capsys, tmp_path, systems, system, direction):
    stop_at(monkeypatch, 10)  # any saved gait will do: the label is what is tested
    out = tmp_path / "run"
    # Cassie's declared symmetry closes roll and yaw (refused before any work): without it, they are open.
    free = ["--no-symmetry"] if system.startswith("cassie") else []
    code, _, _ = run(capsys, "optimize", system, "--direction", direction, "--out", str(out), *free)
    assert code == 130
    result = json.loads((out / "result.json").read_text())
    assert result["direction"] == direction
    gait = Gait.load(out / "gait.json")
    expected = independent_efficiency(systems(system), gait, direction)
    assert result["efficiency_exact"] == pytest.approx(expected, rel=1e-6)
    others = [d for d in DIRECTIONS[systems(system).config.group] if d != direction]
    assert all(abs(expected - independent_efficiency(systems(system), gait, d)) > 1e-6 for d in others)


def test_a_signal_in_a_study_ends_its_current_run_and_stops_the_study(monkeypatch, systems):
    """Work of many runs routes the signals once: the run that hears it keeps its best gait, the next run
    does not start, and a signal while no run listens stops the work at once."""
    from drake_geomp.optimization import (
        GaitOptimizationOptions,
        SolverOptions,
        StopRequest,
        optimize_gait,
        reference_gait,
        stop_on_signals,
    )
    from drake_geomp.optimization.interruption import INTERRUPTED

    system = systems("swimmer_3")
    stop_at(monkeypatch, 3)
    options = GaitOptimizationOptions(solver=SolverOptions(progress_every=0, time_limit=0.0))
    study = StopRequest()
    finished = []
    with pytest.raises(KeyboardInterrupt):
        with stop_on_signals(study, raise_when_idle=True):
            for _ in range(3):
                finished.append(optimize_gait(system, reference_gait(system), options=options, progress=None))
    assert len(finished) == 1 and finished[0].outcome == INTERRUPTED and finished[0].gait is not None
    assert study.reason == INTERRUPTED and study.signal == signal.SIGINT
    # Idle (no optimisation listening): the signal stops the work at once.
    with pytest.raises(KeyboardInterrupt):
        with stop_on_signals(StopRequest(), raise_when_idle=True):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                np.linalg.norm(np.ones(10))
    # A run's own time limit stops that run only: the next run of the same work starts.
    monkeypatch.setattr(gait_program.GaitRound, "evaluate", ORIGINAL_EVALUATE)
    stop_at(monkeypatch, 3, deadline=True)
    work = StopRequest()
    with stop_on_signals(work, raise_when_idle=True):
        first = optimize_gait(system, reference_gait(system), options=options, progress=None)
        second = optimize_gait(system, reference_gait(system), options=options, progress=None)
    assert first.outcome == "time limit" and second.outcome == "time limit" and not work
