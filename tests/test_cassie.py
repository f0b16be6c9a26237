"""Cassie in free fall: zero momentum, mass properties, reduced mass matrix."""

import json
from pathlib import Path

import numpy as np
import pytest

from drake_geomp.geometry import SO3

# Home pose and whole-body mass properties of the Cassie model (a subset of
# the model facts the URDF was written from).
FACTS = Path(__file__).resolve().parent / "data" / "cassie_model_facts.json"
# Facts are given to 4-5 significant digits.
FACTS_TOL = 5e-4
MOMENTUM_TOL = 1e-12
CASSIE = ["cassie_reduced", "cassie_full"]


def random_inside(system, rng, fraction=0.6):
    mid = (system.shape_lower + system.shape_upper) / 2
    half = (system.shape_upper - system.shape_lower) / 2 * fraction
    return mid + half * rng.uniform(-1, 1, size=system.n)


def set_state(system, r, r_dot):
    """Plant state for shape r, shape velocity r_dot, pelvis at identity moving with xi."""
    data = system.evaluate(r, derivatives=False)
    xi = -data.A_full[0] @ r_dot  # (w, v) of the pelvis in the pelvis frame
    plant, ctx = system.plant, system.context
    plant.SetPositions(ctx, system.joint_positions(r))
    v = system.S_v @ r_dot
    v[:6] = xi  # free body velocity (w_WP, v_WP) in world = pelvis frame here
    plant.SetVelocities(ctx, v)
    return data, xi


@pytest.mark.parametrize("name", CASSIE)
def test_connection_makes_drakes_total_spatial_momentum_vanish(systems, name):
    dut = systems(name)
    rng = np.random.default_rng(2)
    for _ in range(5):
        r, r_dot = random_inside(dut, rng), rng.normal(size=dut.n)
        _, xi = set_state(dut, r, r_dot)
        h = dut.plant.CalcSpatialMomentumInWorldAboutPoint(dut.context, np.zeros(3))
        # Momentum of the moving parts alone is O(1); its sum must vanish.
        assert np.linalg.norm(xi) > 0.05
        np.testing.assert_allclose(h.rotational(), 0.0, atol=MOMENTUM_TOL)
        np.testing.assert_allclose(h.translational(), 0.0, atol=MOMENTUM_TOL)


@pytest.mark.parametrize("name", CASSIE)
def test_reduced_mass_matrix_is_drakes_schur_complement(systems, name):
    # Kinetic energy with zero momentum: M_r = S^T (M_jj - M_jb M_bb^-1 M_bj) S.
    dut = systems(name)
    r = random_inside(dut, np.random.default_rng(4))
    M_r = dut.metric(r)
    plant, ctx = dut.plant, dut.context
    plant.SetPositions(ctx, dut.joint_positions(r))
    M = plant.CalcMassMatrix(ctx)
    b, j = slice(0, 6), slice(6, None)
    schur = M[j, j] - M[j, b] @ np.linalg.solve(M[b, b], M[b, j])
    S = dut.S_v[6:]
    np.testing.assert_allclose(M_r, S.T @ schur @ S, rtol=1e-10, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M_r) > 0)


def test_mass_and_composite_inertia_at_home_match_the_facts(systems):
    facts = json.loads(FACTS.read_text())
    dut = systems("cassie_full")
    plant, ctx = dut.plant, dut.context
    q = plant.GetDefaultPositions()
    for joint, value in facts["home_configuration"]["joint_positions_rad"].items():
        q[plant.GetJointByName(joint).position_start()] = value
    plant.SetPositions(ctx, q)
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(plant.GetModelInstanceByName("cassie"))]
    mass = sum(b.default_mass() for b in bodies)
    expected = facts["whole_body_checks"]["home_pose_composite"]["umich_corrected_com"]
    assert mass == pytest.approx(expected["mass"], abs=1e-9)
    p_com = plant.CalcCenterOfMassPositionInWorld(ctx)
    np.testing.assert_allclose(p_com, expected["com_in_pelvis_frame"], atol=FACTS_TOL)
    inertia = np.zeros((3, 3))
    for body in bodies:
        X = plant.EvalBodyPoseInWorld(ctx, body)
        M_BBo_W = body.CalcSpatialInertiaInBodyFrame(ctx).ReExpress(X.rotation())
        inertia += M_BBo_W.Shift(p_com - X.translation()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(inertia, expected["inertia_about_com_in_pelvis_frame"], rtol=0, atol=FACTS_TOL)


def test_reduced_model_is_the_full_model_with_joints_locked(systems):
    # The rotation rows of both connections agree on the shared variables when
    # the full model's extra joints sit at the reduced model's locked values.
    full, reduced = systems("cassie_full"), systems("cassie_reduced")
    r4 = random_inside(reduced, np.random.default_rng(8))
    r10 = np.zeros(10)
    toe = reduced.q_nominal[reduced.plant.GetJointByName("toe_joint_left").position_start()]
    for k, name in enumerate(reduced.shape_names):
        r10[full.shape_names.index(name)] = r4[k]
    r10[full.shape_names.index("toe_left")] = toe
    r10[full.shape_names.index("toe_right")] = toe
    A10, A4 = full.local_connection(r10), reduced.local_connection(r4)
    cols = [full.shape_names.index(n) for n in reduced.shape_names]
    np.testing.assert_allclose(A10[:, cols], A4, atol=1e-12)
    assert SO3.dim == A4.shape[0]


# Mirror images of the model's body positions agree to the round-off of the
# URDF's rpy angles (printed to 11 digits).
MIRROR_TOL = 1e-9


def _com_positions(system, context, r):
    """World position of every body's centre of mass at shape r, by body name (pelvis at the origin)."""
    plant = system.plant
    plant.SetPositions(context, system.joint_positions(np.asarray(r, float)).reshape(-1))
    out = {}
    for body in (plant.get_body(i) for i in plant.GetBodyIndices(plant.GetModelInstanceByName("cassie"))):
        out[body.name()] = plant.EvalBodyPoseInWorld(context, body).multiply(body.CalcCenterOfMassInBodyFrame(context))
    return out


@pytest.mark.parametrize("name", CASSIE)
def test_declared_symmetry_is_the_sagittal_mirror(systems, name):
    """Each pair's sign: moving the leader by d and the follower by sign * d mirrors every body (y -> -y).

    The opposite sign must break the mirror, so each declared sign is the only
    one that fits the plant; the follower's limits are the leader's mirrored.
    """
    dut = systems(name)
    context = dut.plant.CreateDefaultContext()
    mirror = np.diag([1.0, -1.0, 1.0])
    base = 0.5 * (dut.shape_lower + dut.shape_upper)
    for p in dut.symmetry_pairs:
        base[p.follower] = p.sign * base[p.leader]

    def mirror_error(r):
        com = _com_positions(dut, context, r)
        return max(np.linalg.norm(mirror @ com[b] - com[b.replace("left", "right")]) for b in com if "left" in b)

    assert mirror_error(base) < MIRROR_TOL
    assert len(dut.symmetry_pairs) == dut.n // 2
    for p in dut.symmetry_pairs:
        for sign, holds in ((p.sign, True), (-p.sign, False)):
            r = base.copy()
            r[p.leader] += 0.1
            r[p.follower] += sign * 0.1
            assert (mirror_error(r) < MIRROR_TOL) == holds, (dut.shape_names[p.leader], sign)
        mirrored = sorted(p.sign * np.array([dut.shape_lower[p.leader], dut.shape_upper[p.leader]]))
        np.testing.assert_allclose([dut.shape_lower[p.follower], dut.shape_upper[p.follower]], mirrored, atol=1e-12)
