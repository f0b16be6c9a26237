"""Motor rotors (``rotor_inertia: true``): the rotor bodies against Drake's reflected inertia and the gyrostat terms,
the connection against the plant's momentum, the option off leaving no rotor inertia in the model."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from drake_geomp.analysis import FreeFallDynamics
from drake_geomp.errors import ConfigError
from drake_geomp.geometry import Gait
from drake_geomp.mechanics import dump_config, load_config_text, load_system
from drake_geomp.mechanics.models import make_parser
from drake_geomp.mechanics.rotors import ROTOR_MASS, declared_rotors, rotor_spatial_inertia
from drake_geomp.optimization.executable_constraints import FreeFallTorques

# The rotors' placeholder mass (ROTOR_MASS, not in the closed forms) moves
# the compared numbers by about ROTOR_MASS * (1 m)^2 over ~1 kg m^2; the
# issue asks for 1e-6.
GYROSTAT = 1e-6
# Two routes through the same plant quantities (connection vs momentum): rounding.
ALGEBRA = 1e-9
GAIT = "results/gaits/cassie_full.json"


@pytest.fixture(scope="module")
def models(systems):
    """cassie_full (rotors off), cassie_full_rotors, and the URDF as Drake parses it (reflected inertia on)."""
    plain = MultibodyPlant(0.0)
    make_parser(plain).AddModels(url="package://drake_geomp/cassie.urdf")
    plain.Finalize()
    return systems("cassie_full"), systems("cassie_full_rotors"), plain


def _pose(plant, system_off, r, seed):
    """A context of ``plant`` at the shape r of cassie_full (rotors at N q), the pelvis at a random pose."""
    ctx = plant.CreateDefaultContext()
    q_off = system_off.joint_positions(r)
    for name in _joint_names(system_off.plant):
        if plant.HasJointNamed(name):
            plant.GetJointByName(name).set_angle(ctx, q_off[system_off.plant.GetJointByName(name).position_start()])
    rng = np.random.default_rng(seed)
    plant.SetFreeBodyPose(ctx, plant.GetBodyByName("pelvis"), RigidTransform(RollPitchYaw(rng.uniform(-1, 1, 3)), rng.normal(size=3)))
    return ctx


def _joint_names(plant):
    return [plant.get_joint(j).name() for j in plant.GetJointIndices() if plant.get_joint(j).num_velocities() == 1]


def _set_rotors(system_on, plant, ctx):
    for rotor in system_on.rotors:
        motor = plant.GetJointByName(rotor.joint)
        plant.GetJointByName(rotor.joint_name).set_angle(ctx, rotor.gear_ratio * motor.get_angle(ctx))


def _velocity_map(system_on, plant_on, plant_off):
    """G (nv_on, nv_off): a velocity of the model without rotors to the one with them (rotor rate N q_dot)."""
    G = np.zeros((plant_on.num_velocities(), plant_off.num_velocities()))
    b_on = plant_on.GetBodyByName("pelvis").floating_velocities_start_in_v()
    b_off = plant_off.GetBodyByName("pelvis").floating_velocities_start_in_v()
    G[b_on:b_on + 6, b_off:b_off + 6] = np.eye(6)
    for name in _joint_names(plant_off):
        G[plant_on.GetJointByName(name).velocity_start(), plant_off.GetJointByName(name).velocity_start()] = 1.0
    for rotor in system_on.rotors:
        G[plant_on.GetJointByName(rotor.joint_name).velocity_start(),
          plant_off.GetJointByName(rotor.joint).velocity_start()] = rotor.gear_ratio
    return G


def test_the_urdf_declares_the_rotors_and_the_option_off_leaves_them_out(models):
    off, on, plain = models
    rotors = declared_rotors(plain)
    assert [r.joint for r in rotors] == [r.joint for r in on.rotors] and len(rotors) == 10
    assert not off.rotors and off.plant.num_velocities() == plain.num_velocities()
    ctx_plain, ctx_off = plain.CreateDefaultContext(), off.plant.CreateDefaultContext()
    M_plain, M_off = plain.CalcMassMatrix(ctx_plain), off.plant.CalcMassMatrix(ctx_off)
    reflected = np.zeros(plain.num_velocities())
    for index in plain.GetJointActuatorIndices():
        actuator = plain.get_joint_actuator(index)
        reflected[actuator.joint().velocity_start()] = actuator.default_reflected_inertia()
        assert off.plant.get_joint_actuator(index).default_rotor_inertia() == 0.0
    # Drake's reflected inertia N^2 J (0.093 kg m^2 at the knee) on the diagonal, and nothing of it with the option off.
    assert reflected.max() > 0.09
    assert np.allclose(M_plain - M_off, np.diag(reflected), atol=1e-14)


def test_rotor_bodies_are_drakes_reflected_inertia_plus_the_gyrostat_terms(models):
    """G^T M_rotors G = M (Drake's reflected inertia) + sum_k [rigid J_w^T I_R J_w + J N (e_j d + d^T e_j^T)]."""
    off, on, plain = models
    gait = Gait.load(GAIT)
    r = gait(1.1)
    ctx_on, ctx_plain = _pose(on.plant, off, r, 0), _pose(plain, off, r, 0)
    _set_rotors(on, on.plant, ctx_on)
    G = _velocity_map(on, on.plant, plain)
    reduced = G.T @ on.plant.CalcMassMatrix(ctx_on) @ G
    expected = plain.CalcMassMatrix(ctx_plain)
    for rotor in on.rotors:
        joint = plain.GetJointByName(rotor.joint)
        F = joint.frame_on_parent()
        J_w = plain.CalcJacobianSpatialVelocity(ctx_plain, JacobianWrtVariable.kV, F, np.zeros(3), plain.world_frame(), F)[:3]
        axis = joint.revolute_axis()
        I_R = rotor_spatial_inertia(rotor, axis).CalcRotationalInertia().CopyToFullMatrix3()
        d = axis @ J_w  # a . w_P per unit generalized velocity
        e = np.zeros(plain.num_velocities())
        e[joint.velocity_start()] = 1.0
        expected += J_w.T @ I_R @ J_w + rotor.inertia * rotor.gear_ratio * (np.outer(e, d) + np.outer(d, e))
    assert ROTOR_MASS < 1e-8
    assert np.abs(reduced - expected).max() < GYROSTAT * np.abs(expected).max()
    # The gyrostat terms are far above that tolerance: the knee's coupling J N with the base's rotation.
    knee = plain.GetJointByName("knee_joint_left").velocity_start()
    coupling = np.abs(expected - plain.CalcMassMatrix(ctx_plain))[knee].max()
    assert coupling > 1e3 * GYROSTAT


def _momentum_connection(system, plant, ctx):
    """-A from Drake's spatial momentum: the pelvis' angular velocity per unit shape velocity at zero momentum."""
    nv = plant.num_velocities()
    H = np.empty((6, nv))
    probe = plant.CreateDefaultContext()
    probe.SetTimeStateAndParametersFrom(ctx)
    for i in range(nv):
        v = np.zeros(nv)
        v[i] = 1.0
        plant.SetVelocities(probe, v)
        H[:, i] = plant.CalcSpatialMomentumInWorldAboutPoint(probe, np.zeros(3)).get_coeffs()
    b = plant.GetBodyByName("pelvis").floating_velocities_start_in_v() + np.arange(6)
    j = np.setdiff1d(np.arange(nv), b)
    v_b = -np.linalg.solve(H[:, b], H[:, j] @ system.S_v[j])  # (6, n): base velocity per unit shape velocity
    return v_b[:3]


def test_gyrostat_connection_matches_the_momentum_of_the_model_with_rotors(models):
    """A of cassie_full_rotors (frame Jacobians, local metrics) against Drake's momentum of its plant, and the
    gyrostat written out on the plain model (its momentum plus each rotor's I_R w_P + J N q_dot a), to 1e-6."""
    off, on, plain = models
    gait = Gait.load(GAIT)
    for phase in (0.4, 2.9):
        r = gait(phase)
        A = on.local_connection(r)
        ctx = on.plant.CreateDefaultContext()
        on.plant.SetPositions(ctx, on.joint_positions(r))  # the pelvis at the identity: world = body frame
        assert np.abs(A + _momentum_connection(on, on.plant, ctx)).max() < ALGEBRA * np.abs(A).max()
        # The closed form on the plant without rotor bodies.
        ctx_plain = plain.CreateDefaultContext()
        plain.SetPositions(ctx_plain, off.joint_positions(r))
        nv = plain.num_velocities()
        H = np.empty((6, nv))
        probe = plain.CreateDefaultContext()
        probe.SetTimeStateAndParametersFrom(ctx_plain)
        for i in range(nv):
            v = np.zeros(nv)
            v[i] = 1.0
            plain.SetVelocities(probe, v)
            H[:, i] = plain.CalcSpatialMomentumInWorldAboutPoint(probe, np.zeros(3)).get_coeffs()
        for rotor in on.rotors:
            joint = plain.GetJointByName(rotor.joint)
            F = joint.frame_on_parent()
            R_WF = F.CalcPoseInWorld(ctx_plain).rotation().matrix()
            J_w = plain.CalcJacobianSpatialVelocity(ctx_plain, JacobianWrtVariable.kV, F, np.zeros(3),
                                                    plain.world_frame(), F)[:3]
            axis = joint.revolute_axis()
            I_R = rotor_spatial_inertia(rotor, axis).CalcRotationalInertia().CopyToFullMatrix3()
            e = np.zeros(nv)
            e[joint.velocity_start()] = 1.0
            H[:3] += R_WF @ (I_R @ J_w + rotor.inertia * rotor.gear_ratio * np.outer(axis, e))
        b = plain.GetBodyByName("pelvis").floating_velocities_start_in_v() + np.arange(6)
        j = np.setdiff1d(np.arange(nv), b)
        A_gyrostat = np.linalg.solve(H[:, b], H[:, j] @ off.S_v[j])[:3]
        assert np.abs(A - A_gyrostat).max() < GYROSTAT * np.abs(A).max()
        # The rotors change the connection by far more than that.
        assert np.abs(A - off.local_connection(r)).max() > 1e3 * GYROSTAT * np.abs(A).max()


def test_torques_with_rotors_agree_between_the_two_routes(models):
    """The optimiser's torques (zero momentum, AutoDiff plant) and the check's (the connection's base velocity)."""
    _, on, _ = models
    gait = Gait.load(GAIT)
    phases = np.linspace(0.0, 2 * np.pi, 5, endpoint=False)
    _, check = FreeFallDynamics(on).generalized_forces(gait, phases)
    torques = FreeFallTorques(on)
    optimiser = np.array([torques(gait(t), gait(t, 1), gait(t, 2))[0] for t in phases])
    assert np.allclose(optimiser, check, atol=1e-6 * np.abs(check).max())


def test_rotor_inertia_must_be_a_boolean_and_needs_rotors():
    yaml_text = dump_config(load_system("swimmer_3").config)
    with pytest.raises(ConfigError, match="rotor_inertia.*true or false"):
        load_config_text(yaml_text + "rotor_inertia: 3\n", "s.yaml")
    config = load_config_text(yaml_text + "rotor_inertia: true\n", "s.yaml")
    with pytest.raises(ConfigError, match="rotor_inertia.*declares no rotor inertia"):
        load_system(config)
