"""The space snake: a free-floating 20-link 3-D chain, checked against Drake and closed forms."""

import csv
from pathlib import Path

import numpy as np
import pytest
from builders.space_snake import space_chain_joint_axis, space_snake_models
from pydrake.multibody.tree import RevoluteJoint

from drake_geomp.geometry import SO3, Gait, symmetric
from drake_geomp.mechanics import models_dir
from drake_geomp.optimization import reference_gait
from drake_geomp.simulation import simulate_gait

NAME = "space_snake_20"
LINKS = 20
RESULTS = Path(__file__).resolve().parents[1] / "results"
# Round-off of sums over 20 bodies and of 6x6 solves.
MOMENTUM_TOL = 1e-12
# The reconstruction's integrator (Drake's, 1e-10 accuracy) on a rotation of radians
# (measured: below 1e-12 of the pitch on the symmetric gaits below).
ROTATION_TOL = 1e-10


@pytest.fixture(scope="module")
def dut(systems):
    return systems(NAME)


def test_shipped_files_are_the_builders(dut):
    stale = [rel for rel, text in space_snake_models() if (models_dir().parent / rel).read_text() != text]
    assert not stale, f"regenerate with python models/build_models.py: {stale}"


def test_joints_alternate_pitch_and_yaw_between_consecutive_links(dut):
    plant = dut.plant
    expected = {"pitch": [0.0, 1.0, 0.0], "yaw": [0.0, 0.0, 1.0]}
    kinds = []
    for j in range(1, LINKS):
        joint = plant.GetJointByName(f"joint_{j}")
        assert isinstance(joint, RevoluteJoint)
        assert (joint.parent_body().name(), joint.child_body().name()) == (f"link_{j}", f"link_{j + 1}")
        kinds.append(space_chain_joint_axis(j))
        np.testing.assert_allclose(joint.revolute_axis(), expected[kinds[-1]], atol=0)
    assert kinds[::2] == ["pitch"] * 10 and kinds[1::2] == ["yaw"] * 9
    assert dut.n == LINKS - 1 and not dut.planar


def test_straight_chain_is_one_uniform_cylinder(dut):
    """Mass 1, centre at the middle, inertia of a solid cylinder of length 1 and radius 0.02 (closed form)."""
    plant, ctx = dut.plant, dut.plant.CreateDefaultContext()
    bodies = [plant.GetBodyByName(f"link_{i}") for i in range(1, LINKS + 1)]
    mass = sum(b.default_mass() for b in bodies)
    p_com = plant.CalcCenterOfMassPositionInWorld(ctx)
    inertia = np.zeros((3, 3))
    for body in bodies:
        X = plant.EvalBodyPoseInWorld(ctx, body)
        M = body.CalcSpatialInertiaInBodyFrame(ctx).ReExpress(X.rotation())
        inertia += M.Shift(p_com - X.translation()).CalcRotationalInertia().CopyToFullMatrix3()
    radius, length = 0.02, 1.0
    assert mass == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(p_com, [0.5, 0.0, 0.0], atol=1e-12)
    transverse = mass * (3 * radius**2 + length**2) / 12
    np.testing.assert_allclose(inertia, np.diag([mass * radius**2 / 2, transverse, transverse]), atol=1e-12)


def test_connection_makes_drakes_total_momentum_vanish_along_a_gait(dut):
    """With the floating base moving as the connection says, Drake's spatial momentum is zero at every phase."""
    gait = reference_gait(dut)
    plant, ctx = dut.plant, dut.context
    for phase in np.linspace(0.0, 2 * np.pi, 7, endpoint=False):
        r, r_dot = gait(phase), gait(phase, 1)
        v = dut.plant_velocities(r, r_dot)  # sets the positions at r too
        plant.SetVelocities(ctx, v)
        # The body frame does turn (the momentum of the joints alone is not zero) ...
        assert np.linalg.norm(dut.local_connection(r) @ r_dot) > 1e-3
        for point in (np.zeros(3), plant.CalcCenterOfMassPositionInWorld(ctx)):
            h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, point)
            np.testing.assert_allclose(h.get_coeffs(), 0.0, atol=MOMENTUM_TOL)


def test_connection_derivative_is_the_finite_difference(dut):
    from conftest import FD_STEP, FD_TOL

    r = np.random.default_rng(3).uniform(-0.8, 0.8, dut.n)
    dA = dut.connection_derivative(r)
    for b in range(dut.n):
        e = np.zeros(dut.n)
        e[b] = FD_STEP
        fd = (dut.local_connection(r + e) - dut.local_connection(r - e)) / (2 * FD_STEP)
        np.testing.assert_allclose(dA[:, :, b], fd, atol=FD_TOL, err_msg=dut.shape_names[b])


def _com_positions(dut, context, r):
    plant = dut.plant
    plant.SetPositions(context, dut.joint_positions(r))
    return np.array([plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(f"link_{i}")).multiply(
        plant.GetBodyByName(f"link_{i}").CalcCenterOfMassInBodyFrame(context)) for i in range(1, LINKS + 1)])


def _is_turned_reversed(c, tol=1e-9):
    """Whether a rotation maps link i's centre to link N + 1 - i's (same distances, same handedness)."""
    d = np.linalg.norm(c[:, None] - c[None, :], axis=-1)
    rev = c[::-1]
    same_distances = np.allclose(d, d[::-1, ::-1], atol=tol)
    vol = [np.linalg.det(np.array([c[b] - c[a], c[k] - c[a], c[m] - c[a]])) for a, b, k, m in QUADS]
    vol_rev = [np.linalg.det(np.array([rev[b] - rev[a], rev[k] - rev[a], rev[m] - rev[a]])) for a, b, k, m in QUADS]
    return same_distances and np.allclose(vol, vol_rev, atol=tol) and np.abs(vol).max() > 1e-6


QUADS = [(0, 3, 7, 12), (1, 5, 9, 18), (2, 8, 11, 15), (4, 6, 13, 19)]


def test_declared_symmetry_is_the_half_turn_read_from_the_other_end(dut):
    """A shape that obeys the pairs is itself turned about and reversed; the opposite sign on any pair breaks that."""
    context = dut.plant.CreateDefaultContext()
    rng = np.random.default_rng(5)
    r = rng.uniform(-0.6, 0.6, dut.n)
    for p in dut.symmetry_pairs:
        r[p.follower] = p.sign * r[p.leader]
    assert len(dut.symmetry_pairs) == 9
    assert _is_turned_reversed(_com_positions(dut, context, r))
    for p in dut.symmetry_pairs:
        wrong = r.copy()
        wrong[p.follower] = -p.sign * r[p.leader]
        assert not _is_turned_reversed(_com_positions(dut, context, wrong)), dut.shape_names[p.leader]


def test_symmetric_gaits_pitch_without_roll_or_yaw(dut):
    """The half turn about y keeps a rotation about y and reverses the others: a symmetric gait only pitches.

    The body frame (link 10's) is its own mirror image when the middle joint
    is straight, so the gait starts there.
    """
    rng = np.random.default_rng(7)
    order = 2
    a0 = rng.uniform(-0.4, 0.4, dut.n)
    gait = symmetric(Gait(dut.name, a0, rng.normal(0, 0.1, (dut.n, order)), rng.normal(0, 0.1, (dut.n, order))),
                     dut.symmetry_pairs)
    middle = dut.shape_names.index("alpha_10")
    a0 = gait.a0.copy()
    a0[middle] -= gait(0.0)[middle]  # the middle joint straight at phase 0
    gait = Gait(dut.name, a0, gait.a, gait.b)
    assert abs(gait(0.0)[middle]) < 1e-15 and abs(gait(1.0)[middle]) > 1e-3
    rotation = SO3.log(simulate_gait(dut, gait).g_final)
    assert abs(rotation[1]) > 1e-3
    np.testing.assert_allclose(rotation[[0, 2]], 0.0, atol=ROTATION_TOL * abs(rotation[1]))
    # Without the symmetry (one leader changed alone) it rolls or yaws.
    b = gait.b.copy()
    b[0, 0] += 0.1
    lopsided = SO3.log(simulate_gait(dut, Gait(dut.name, gait.a0, gait.a, b)).g_final)
    assert np.abs(lopsided[[0, 2]]).max() > 1e4 * ROTATION_TOL * abs(lopsided[1])
    # Nor does the symmetry promise a pure roll in link 10's frame when the middle joint starts bent.
    a0[middle] += 0.2
    bent = SO3.log(simulate_gait(dut, Gait(dut.name, a0, gait.a, gait.b)).g_final)
    assert np.abs(bent[[0, 2]]).max() > 1e4 * ROTATION_TOL * abs(bent[1])


def test_reference_wave_pitches_forwards_inside_the_limits(dut):
    gait = reference_gait(dut)
    phases = np.linspace(0, 2 * np.pi, 64)
    r = np.array([gait(t) for t in phases])
    assert np.all(np.abs(r) < dut.shape_upper)
    rotation = SO3.log(simulate_gait(dut, gait).g_final)
    assert rotation[1] > 0.05
    np.testing.assert_allclose(rotation[[0, 2]], 0.0, atol=ROTATION_TOL)
    assert "space_snake_20" in _listed_systems()


def _listed_systems():
    import contextlib
    import io

    from drake_geomp.app import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["systems"]) == 0
    return out.getvalue()


# ------------------------------------------------------- the committed optimum
def _row():
    path = RESULTS / "space_snake.csv"
    with path.open() as f:
        return next(row for row in csv.DictReader(f) if row["system"] == NAME)


@pytest.mark.skipif(not (RESULTS / "gaits" / f"{NAME}.json").is_file(), reason="no committed space snake gait")
def test_committed_gait_pitches_as_its_table_says(dut):
    from drake_geomp.analysis.displacement_reports import phase_averaged_axis
    from drake_geomp.optimization import GaitOptimizationOptions, verify_gait

    row = _row()
    gait = Gait.load(RESULTS / "gaits" / f"{NAME}.json")
    _, exact, _, violations = verify_gait(dut, gait, dut.direction_index, GaitOptimizationOptions())
    assert row["outcome"] == "solved" and not violations, [v.message for v in violations]
    assert exact.efficiency == pytest.approx(float(row["efficiency_exact"]), rel=1e-5)
    axis = phase_averaged_axis(dut, gait)
    angle = np.degrees(np.arccos(axis[1]))
    assert angle <= 1.0
    assert angle == pytest.approx(float(row["axis_angle_deg"]), abs=1e-3)
    # The rotation vector in the gait's optimal coordinates is within the band's angle of y.
    v = np.asarray(exact.vector, float)
    assert np.degrees(np.arctan2(np.linalg.norm(v[[0, 2]]), v[1])) == pytest.approx(
        float(row["optimal_frame_axis_angle_deg"]), abs=1e-3)


@pytest.mark.slow
def test_drakes_free_fall_turns_the_snake_as_the_connection_predicts(dut):
    from drake_geomp.simulation import simulate_free_fall

    result = simulate_free_fall(dut, reference_gait(dut), periods=1)
    assert result.rotation_predicted[1] > 0.05
    assert result.relative_error < 1e-6
    assert result.max_tracking_error < 1e-6
    assert result.max_momentum < 1e-6
