"""The slow tier: a sample of the direction matrix as a user runs it, and turning optima against a direct baseline."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue
from pydrake.solvers import MathematicalProgram, SnoptSolver, SolverOptions

from drake_geomp.geometry import FourierParametrization, Gait, net_coords, path_length, sample_gait
from drake_geomp.optimization import LIMIT_MARGIN

pytestmark = pytest.mark.slow

# (system, direction): the README's allowed endings of each, and why it is in the sample.
CELLS = [
    ("swimmer_3", "y"),  # once ended in an exception from a degenerate trial gait
    ("kinematic_snake_3", "x"),  # once chased its singular shapes to an efficiency of 280
    ("diff_drive_3wheel", "theta"),  # closed: a loop of wheel angles cannot turn it
    ("cassie_reduced", "roll"),  # closed by its declared symmetry
    ("inertial_swimmer_3", "theta"),  # once wrapped past half a turn to -3.6
    ("swimmer_5", "theta"),  # a generated chain
]


def _optimize(tmp_path, system, direction, *extra, time_limit=120):
    out = tmp_path / f"{system}_{direction}"
    done = subprocess.run([sys.executable, "-m", "drake_geomp.cli", "optimize", system, "--direction", direction,
                           "--time-limit", str(time_limit), "--out", str(out), "--json", *extra],
                          capture_output=True, text=True, timeout=time_limit + 120, env={**os.environ})
    summary = json.loads(done.stdout) if done.stdout.strip() else {}
    return done.returncode, summary, done.stderr, out


@pytest.mark.parametrize("system,direction", CELLS)
def test_every_cell_ends_solved_saved_or_refused_with_a_reason(tmp_path, system, direction):
    code, summary, stderr, out = _optimize(tmp_path, system, direction)
    assert code in (0, 1, 3, 4), stderr
    assert "Traceback" not in stderr and "internal error" not in stderr
    if code == 1:
        lines = [line for line in stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and "cannot move in" in lines[0]
        return
    result = json.loads((out / "result.json").read_text())
    assert Gait.load(out / "gait.json").system == system
    assert np.isfinite(result["efficiency_exact"]) and result["efficiency_exact"] > 0
    if code == 0:
        assert result["outcome"] == "solved" and not result["violations"]
    if direction == "theta":  # a planar net turn is measured without wrap: it never reads negative
        assert result["displacement_exact"][2] > 0


def direct_turning_baseline(system, order: int, starts: int, seed: int = 0, band: float = 1e-2) -> float:
    """The best turning efficiency of SNOPT with central finite-difference gradients, from random starts.

    The objective (net turn / path length) is the same in every body frame;
    the band holds x and y within ``band`` of the turn in the original frame,
    the joint limits as the optimiser holds them. Independent of the
    optimiser's gradients, coordinates and seeds.
    """
    param = FourierParametrization(system.n, order)
    h = 1e-6

    def measure(c):
        samples = sample_gait(system, param.to_gait(system.name, c), 32)
        _, x = net_coords(system.group, samples)
        return np.array([x[2] / path_length(samples), x[0] / x[2], x[1] / x[2]])

    def with_gradient(c):
        f0 = measure(c)
        J = np.zeros((3, len(c)))
        for i in range(len(c)):
            e = np.zeros(len(c))
            e[i] = h
            J[:, i] = (measure(c + e) - measure(c - e)) / (2 * h)
        return f0, J

    cache = {}

    def cached(z):
        c = ExtractValue(z).reshape(-1)
        key = c.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = with_gradient(c)
        return cache[key], ExtractGradient(z)

    def cost(z):
        (f, J), dz = cached(z)
        return AutoDiffXd(-f[0], -J[0] @ dz)

    def others(z):
        (f, J), dz = cached(z)
        return np.array([AutoDiffXd(f[i], J[i] @ dz) for i in (1, 2)])

    phases = 2 * np.pi * np.arange(128) / 128
    rows = param.basis(phases).reshape(-1, param.P.shape[0])
    margin = LIMIT_MARGIN * (system.shape_upper - system.shape_lower)
    rng = np.random.default_rng(seed)
    best = -np.inf
    for _ in range(starts):
        prog = MathematicalProgram()
        z = prog.NewContinuousVariables(param.P.shape[0])
        prog.AddCost(cost, z)
        prog.AddConstraint(others, -np.full(2, band), np.full(2, band), z)
        prog.AddLinearConstraint(rows, np.tile(system.shape_lower + margin, 128),
                                 np.tile(system.shape_upper - margin, 128), z)
        options = SolverOptions()
        options.SetOption(SnoptSolver.id(), "Major iterations limit", 150)
        options.SetOption(SnoptSolver.id(), "Major optimality tolerance", 1e-5)
        a0 = rng.uniform(-0.6, 0.6, system.n)
        a = rng.uniform(-0.5, 0.5, (system.n, order))
        b = rng.uniform(-0.5, 0.5, (system.n, order))
        c0 = param.to_coefficients(Gait(system.name, a0, a, b))
        if measure(c0)[0] < 0:
            c0 = param.to_coefficients(Gait(system.name, a0, a, -b))
        result = SnoptSolver().Solve(prog, c0, options)
        c = result.GetSolution(z)
        f = measure(c)
        r = param.to_gait(system.name, c)(phases)
        inside = np.all(r >= system.shape_lower) and np.all(r <= system.shape_upper)
        if inside and np.abs(f[1:]).max() <= band * (1 + 1e-3):
            best = max(best, float(f[0]))
    return best


@pytest.mark.parametrize("name,order,starts", [("swimmer_3", 2, 4), ("swimmer_6", 1, 3)])
def test_turning_optimum_reaches_a_direct_finite_difference_baseline(systems, tmp_path, name, order, starts):
    baseline = direct_turning_baseline(systems(name), order, starts)
    assert np.isfinite(baseline) and baseline > 0  # the baseline found a feasible turning gait
    code, summary, stderr, _ = _optimize(tmp_path, name, "theta", "--starts", "2", time_limit=300)
    assert code == 0, stderr
    assert summary["efficiency_exact"] >= baseline * (1 - 1e-3), (summary["efficiency_exact"], baseline)
    assert summary["starts"]["count"] == 2
