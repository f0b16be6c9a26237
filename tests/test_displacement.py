"""Exact displacement (Drake Simulator and the fast Magnus integrator), BVI, cBVI."""

import json
from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.tree import MultibodyForces
from pydrake.systems.analysis import Simulator

from drake_geomp.app import main
from drake_geomp.geometry import (
    DEFAULT_STEPS,
    SE2,
    SO3,
    Gait,
    actuator_effort,
    bvi,
    cone_bracket_integral,
    cone_curvature_integral,
    fast_displacement,
    integrate_samples,
    path_length,
    sample_gait,
)
from drake_geomp.mechanics import shipped_system_names
from drake_geomp.simulation import ReconstructionSystem, group_coords, simulate_gait
from drake_geomp.simulation.reconstruction import state_derivative

# The error-controlled run is accurate to ~1e-10; the fast integrator to ~1e-11.
INTEGRATOR_AGREEMENT = 1e-8
# Magnus steps per period for that agreement where the default (64) falls short:
# the space snake's test gait rolls it fast (thin links spin cheaply about
# their axes); measured error 3e-5 at 48 steps, 1e-6 at 64, 8e-9 at 96.
FAST_STEPS = {"space_snake_20": 128}


def test_gait_for(system, scale=0.25, seed=0):
    """A smooth gait inside the limits, away from the kinematic snakes' singular lines."""
    rng = np.random.default_rng(seed)
    lo, hi = system.shape_lower, system.shape_upper
    finite = np.isfinite(lo) & np.isfinite(hi)
    mid = np.where(finite, (lo + hi) / 2, 0.0)
    half = np.minimum(np.where(finite, (hi - lo) / 2, 1.0), 2.0) * scale
    if system.name.startswith("kinematic_snake"):
        mid = np.zeros(system.n)
        mid[0], mid[-1] = 0.8, -0.5
        half = np.full(system.n, 0.15)
    a = np.zeros((system.n, 3))
    b = np.zeros((system.n, 3))
    a[:, 0] = half * rng.uniform(0.5, 1, system.n)
    b[:, 0] = half * rng.uniform(-1, 1, system.n)
    a[:, 1] = 0.2 * half * rng.uniform(-1, 1, system.n)
    return Gait(system.name, mid, a, b)


test_gait_for.__test__ = False


@pytest.mark.parametrize("name", shipped_system_names())
def test_fast_integrator_matches_drake_simulator(systems, name):
    dut = systems(name)
    gait = test_gait_for(dut)
    exact = group_coords(dut, simulate_gait(dut, gait).g_final)
    fast = group_coords(dut, fast_displacement(dut, gait, FAST_STEPS.get(name, DEFAULT_STEPS)))
    assert np.abs(exact).max() > 1e-4  # the gait goes somewhere
    np.testing.assert_allclose(fast, exact, rtol=0, atol=INTEGRATOR_AGREEMENT)


def _circle_errors(system, center, plane, radii):
    errors = []
    for eps in radii:
        gait = Gait.circle(system.name, system.n, plane, center, eps, order=1)
        exact = group_coords(system, fast_displacement(system, gait))
        cbvi = bvi(sample_gait(system, gait)) + cone_bracket_integral(system, gait)
        errors.append(np.linalg.norm(cbvi - exact) / np.linalg.norm(exact))
    return np.array(errors)


@pytest.mark.parametrize("name", ["swimmer_3", "swimmer_6", "inertial_swimmer_3", "cassie_reduced", "diff_drive_3wheel"])
def test_cbvi_error_shrinks_like_the_circle_radius_in_every_plane(systems, name):
    dut = systems(name)
    rng = np.random.default_rng(1)
    lo, hi = dut.shape_lower, dut.shape_upper
    center = np.where(np.isfinite(lo), (lo + hi) / 2, 0.0) + 0.1 * rng.uniform(-1, 1, dut.n)
    planes = [(i, j) for i in range(dut.n) for j in range(i + 1, dut.n)][:6]
    radii = [0.08, 0.04, 0.02]
    for plane in planes:
        err = _circle_errors(dut, center, plane, radii)
        # First order: halving the radius at least halves the relative error
        # (a wrong bracket sign would leave an O(1) relative error).
        assert err[1] < 0.6 * err[0] and err[2] < 0.6 * err[1], (plane, err)
        assert err[2] < 0.05, (plane, err)


def test_stokes_cone_integral_of_the_whole_curvature_equals_bvi_plus_brackets(systems):
    dut = systems("swimmer_9")
    gait = test_gait_for(dut)
    cbvi = bvi(sample_gait(dut, gait)) + cone_bracket_integral(dut, gait)
    np.testing.assert_allclose(cone_curvature_integral(dut, gait), cbvi, atol=1e-9)


def _random_beta(group, n, seed):
    rng = np.random.default_rng(seed)
    L1, L2 = rng.normal(size=(3, n)) * 0.3, rng.normal(size=(3, n, n)) * 0.1

    def coords(r):  # smooth coordinates of beta(r)
        return np.einsum("dn,pn->pd", L1, r) + np.einsum("dij,pi,pj->pd", L2, r, r)

    def beta(r):
        return group.from_coords(coords(np.atleast_2d(r)))

    return beta


@pytest.mark.parametrize("name", ["swimmer_3", "cassie_reduced"])
def test_transformation_law_of_the_displacement(systems, name):
    """Integrating A_new = Ad(beta^-1) A - beta^-1 dbeta gives beta(r0)^-1 g beta(r0)."""
    dut = systems(name)
    G = dut.group
    beta = _random_beta(G, dut.n, 3)
    h = 1e-6

    def A_new(r, data):
        b = beta(r)
        binv = G.inverse(b)
        dbeta = np.zeros((len(r), 3, dut.n))
        for k in range(dut.n):
            e = np.zeros(dut.n)
            e[k] = h
            dbeta[:, :, k] = G.vee(binv @ (beta(r + e) - beta(r - e)) / (2 * h))
        return np.einsum("pij,pjn->pin", G.Ad(binv), data.A) - dbeta

    gait = test_gait_for(dut, scale=0.3)
    g_old = integrate_samples(G, sample_gait(dut, gait))
    g_new = integrate_samples(G, sample_gait(dut, gait, A_fn=A_new))
    b0 = beta(gait(0.0))[0]
    np.testing.assert_allclose(g_new, G.inverse(b0) @ g_old @ b0, atol=1e-8)


def test_reconstruction_system_structure_then_numbers(systems):
    swimmer = systems("swimmer_3")
    dut = ReconstructionSystem(swimmer)
    assert dut.num_input_ports() == 2 and dut.num_output_ports() == 2
    assert dut.r_input_port().size() == 2 and dut.g_output_port().size() == 3 and dut.xi_output_port().size() == 3
    context = dut.CreateDefaultContext()
    assert context.num_continuous_states() == 3
    r, r_dot = np.array([0.4, -0.2]), np.array([0.3, 0.7])
    dut.r_input_port().FixValue(context, r)
    dut.r_dot_input_port().FixValue(context, r_dot)
    context.SetContinuousState([0.1, -0.2, 0.6])
    xi = -swimmer.local_connection(r) @ r_dot
    np.testing.assert_allclose(dut.xi_output_port().Eval(context), xi, atol=1e-15)
    # g_dot = g hat(xi): the translation rate is R(theta) (xi_x, xi_y).
    R = np.array([[np.cos(0.6), -np.sin(0.6)], [np.sin(0.6), np.cos(0.6)]])
    derivs = dut.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(derivs, [*(R @ xi[:2]), xi[2]], atol=1e-15)
    # With r frozen and r_dot constant, xi is constant and g(T) = g0 exp(T xi).
    simulator = Simulator(dut, context)
    simulator.get_mutable_integrator().set_target_accuracy(1e-12)
    simulator.AdvanceTo(2.0)
    g_T = context.get_continuous_state_vector().CopyToVector()
    expected = SE2.from_coords([0.1, -0.2, 0.6]) @ SE2.exp(2.0 * xi)
    np.testing.assert_allclose(SE2.from_coords(g_T), expected, atol=1e-9)


def test_quaternion_state_derivative_is_body_angular_velocity():
    rng = np.random.default_rng(0)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = rng.normal(size=3)
    from pydrake.common.eigen_geometry import Quaternion

    R = Quaternion(q).rotation()
    h = 1e-6
    R_next = Quaternion((q + h * state_derivative(q, w, planar=False)) / 1.0).rotation()
    np.testing.assert_allclose(R.T @ (R_next - R) / h, SO3.hat(w), atol=1e-5)


def test_path_length_of_a_circle_in_the_euclidean_metric(systems):
    dut = systems("diff_drive_3wheel")
    gait = Gait.circle(dut.name, 3, (0, 2), [0.1, 0.2, 0.3], 0.7)
    assert path_length(sample_gait(dut, gait)) == pytest.approx(2 * np.pi * 0.7, rel=1e-12)


def test_effort_torques_are_drakes_inverse_dynamics(systems):
    """tau = M_r r_ddot + C r_dot is S^T of Drake's joint torques, the base floating free."""
    dut = systems("cassie_reduced")
    gait = test_gait_for(dut)
    samples = sample_gait(dut, gait, steps=4, derivatives=True)
    assert actuator_effort(samples) > 0
    plant, ctx = dut.plant, dut.context
    for k in range(2):
        t0 = samples.t[k, 0]
        M, dM = samples.metric[k, 0], samples.dmetric[k, 0]
        v, a = samples.r_dot[k, 0], samples.r_ddot[k, 0]
        tau = M @ a + np.einsum("ijl,j,l->i", dM, v, v) - 0.5 * np.einsum("jli,j,l->i", dM, v, v)

        def xi(t):  # spatial body velocity (w, v) of the pelvis, pelvis held at identity
            return -dut.evaluate(gait(t), derivatives=False).A_full[0] @ gait(t, 1)

        h = 1e-5
        xi0, xi_dot = xi(t0), (xi(t0 + h) - xi(t0 - h)) / (2 * h)
        qv, qv_dot = dut.S_v @ v, dut.S_v @ a
        qv[:6] = xi0
        # Drake's floating-base velocity is (w, v) in world: its rate adds w x v.
        qv_dot[:3] = xi_dot[:3]
        qv_dot[3:6] = xi_dot[3:] + np.cross(xi0[:3], xi0[3:])
        plant.SetPositions(ctx, dut.joint_positions(gait(t0)))
        plant.SetVelocities(ctx, qv)
        generalized = plant.CalcInverseDynamics(ctx, qv_dot, MultibodyForces(plant))
        np.testing.assert_allclose(generalized[:6], 0.0, atol=1e-7)
        np.testing.assert_allclose(dut.S_v[6:].T @ generalized[6:], tau, rtol=1e-6, atol=1e-8)


def test_displacement_command_json(capsys, tmp_path):
    gait = Gait.circle("swimmer_3", 2, (0, 1), [0.3, -0.2], 0.6)
    path = tmp_path / "g.json"
    gait.save(path)
    assert main(["displacement", "swimmer_3", "--gait", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("exact", "bvi", "cbvi", "path_length", "efficiency", "direction"):
        assert key in out
    assert out["direction"] == "x" and len(out["exact"]) == 3
    assert abs(out["cbvi"][0] - out["exact"][0]) < abs(out["bvi"][0] - out["exact"][0])


def test_displacement_command_rejects_a_gait_of_another_system(capsys, tmp_path):
    path = tmp_path / "g.json"
    Gait.circle("swimmer_6", 5, (0, 1)).save(path)
    assert main(["displacement", "swimmer_3", "--gait", str(path)]) == 1
    assert "swimmer_6" in capsys.readouterr().err


def test_sysplotter_maximum_efficiency_gait(systems):
    """sysplotter's stored Low-Re maximum-efficiency stroke: about 0.111 per unit path length."""
    from drake_geomp.analysis import displacement_report

    gait = Gait.load(Path(__file__).parent / "data" / "sysplotter_lowre_max_efficiency.json")
    report = displacement_report(systems("swimmer_3"), gait)
    assert report["efficiency"] == pytest.approx(0.111, abs=0.001)
    # Symmetric stroke: no net sideways motion or turning.
    assert abs(report["exact"][1]) < 1e-9 and abs(report["exact"][2]) < 1e-9
