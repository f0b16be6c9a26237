"""The local connection, its derivative and the cost metric from Drake.

Checked against an independent planar computation (closed-form chain
kinematics, no Drake), closed forms at the straight shape, the swimmer's
mirror symmetry, finite differences, and the change-of-body-frame law.
"""

import dataclasses as dc

import numpy as np
import pytest
from conftest import FD_STEP, FD_TOL

from drake_geomp.geometry import SE2
from drake_geomp.mechanics import BodyFrameConfig, LocomotionSystem, chain_urdf, shipped_system_names, swimmer_config

SWIMMERS = ["swimmer_3", "swimmer_6", "swimmer_9", "swimmer_12"]
# The independent reference differentiates poses numerically (h = 1e-6).
REFERENCE_TOL = 1e-7


def chain_poses(alpha, N, total_length=1.0):
    """Midpoint poses (x, y, theta) of the N links in the original body frame."""
    L = total_length / N
    theta = np.concatenate([[0.0], np.cumsum(alpha)])
    heading = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    starts = np.vstack([[0.0, 0.0], np.cumsum(L * heading, axis=0)[:-1]])
    mids = starts + 0.5 * L * heading
    if N % 2:
        k = N // 2
        body = np.array([*mids[k], theta[k]])
    else:
        k = N // 2
        body = np.array([*(starts[k]), 0.5 * (theta[k - 1] + theta[k])])
    g_F = SE2.from_coords(body)
    g_links = SE2.from_coords(np.column_stack([mids, theta]))
    return SE2.inverse(g_F)[None] @ g_links


def reference_drag_connection(alpha, N, k=2.0, c=1.0):
    """A and the power metric of an N-link drag swimmer, no Drake involved."""
    L = 1.0 / N
    n = N - 1
    g = chain_poses(alpha, N)
    Jr = np.zeros((N, 3, n))
    h = 1e-6
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        dg = (chain_poses(alpha + e, N) - chain_poses(alpha - e, N)) / (2 * h)
        Jr[:, :, j] = SE2.vee(SE2.inverse(g) @ dg)
    Jg = SE2.Ad(SE2.inverse(g))
    W = c * np.diag([L, k * L, k * L**3 / 12])
    H = np.einsum("nji,jk,nkl->il", Jg, W, Jg)
    B = np.einsum("nji,jk,nkl->il", Jg, W, Jr)
    D = np.einsum("nji,jk,nkl->il", Jr, W, Jr)
    A = np.linalg.solve(H, B)
    return A, D - B.T @ A


def random_shapes(system, count, rng, fraction=0.6):
    lo, hi = system.shape_lower, system.shape_upper
    lo = np.where(np.isfinite(lo), lo, -1.0)
    hi = np.where(np.isfinite(hi), hi, 1.0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * fraction
    return mid + half * rng.uniform(-1, 1, size=(count, system.n))


@pytest.mark.parametrize("name", SWIMMERS)
def test_swimmer_connection_and_metric_match_independent_chain_kinematics(systems, name):
    dut = systems(name)
    N = dut.n + 1
    rng = np.random.default_rng(N)
    # Scale the joint range with 1/N so the chain does not fold onto itself.
    shapes = rng.uniform(-1, 1, size=(6, dut.n)) * min(2.0, 6.0 / N)
    data = dut.evaluate(shapes, derivatives=False)
    for p, r in enumerate(shapes):
        A_ref, M_ref = reference_drag_connection(r, N)
        np.testing.assert_allclose(data.A[p], A_ref, rtol=0, atol=REFERENCE_TOL * np.abs(A_ref).max())
        np.testing.assert_allclose(data.metric[p], M_ref, rtol=0, atol=REFERENCE_TOL * np.abs(M_ref).max())


def test_three_link_swimmer_closed_form_at_straight_shape(systems):
    # Force and moment balance of three straight links of length 1/3 give
    # v_x = 0, v_y = -(r1_dot + r2_dot)/18, omega = (7/27)(r1_dot - r2_dot).
    A = systems("swimmer_3").local_connection([0.0, 0.0])
    expected = np.array([[0.0, 0.0], [1 / 18, 1 / 18], [-7 / 27, 7 / 27]])
    np.testing.assert_allclose(A, expected, atol=1e-13)


@pytest.mark.parametrize("name", SWIMMERS + ["inertial_swimmer_3"])
def test_swimmer_mirror_symmetry(systems, name):
    # Mirroring the motion in the body x axis flips r, v_y and omega: so
    # A_x(-r) = -A_x(r) while A_y and A_theta are even in r.
    dut = systems(name)
    rng = np.random.default_rng(3)
    r = random_shapes(dut, 3, rng, 0.3)
    A, A_mirror = dut.local_connection(r), dut.local_connection(-r)
    np.testing.assert_allclose(A_mirror[:, 0], -A[:, 0], atol=1e-12)
    np.testing.assert_allclose(A_mirror[:, 1:], A[:, 1:], atol=1e-12)


@pytest.mark.parametrize("name", shipped_system_names())
def test_connection_and_metric_derivatives_match_finite_differences(systems, name):
    dut = systems(name)
    rng = np.random.default_rng(11)
    points = random_shapes(dut, 2, rng, 0.5)
    if name.startswith("kinematic_snake"):
        points[:, 0] += 0.3  # keep away from the straight, singular shape
    data = dut.evaluate(points)
    h = FD_STEP
    for p, r in enumerate(points):
        for b in range(dut.n):
            e = np.zeros(dut.n)
            e[b] = h
            plus, minus = dut.evaluate(r + e, derivatives=False), dut.evaluate(r - e, derivatives=False)
            scale_A = max(1.0, np.abs(data.A).max())
            np.testing.assert_allclose(data.dA[p, :, :, b], (plus.A[0] - minus.A[0]) / (2 * h), atol=FD_TOL * scale_A)
            scale_M = max(1e-3, np.abs(data.metric).max())
            np.testing.assert_allclose(data.dmetric[p, :, :, b], (plus.metric[0] - minus.metric[0]) / (2 * h), atol=FD_TOL * scale_M)


@pytest.mark.parametrize("name", shipped_system_names())
def test_curvature_is_antisymmetric_with_the_documented_formula(systems, name):
    dut = systems(name)
    r = random_shapes(dut, 1, np.random.default_rng(5), 0.4)[0]
    if name.startswith("kinematic_snake"):
        r[0] += 0.3
    D = dut.constraint_curvature(r)
    data = dut.evaluate(r)
    A, dA = data.A[0], data.dA[0]
    assert D.shape == (dut.dim, dut.n, dut.n)
    np.testing.assert_allclose(D, -np.swapaxes(D, -1, -2), atol=1e-14)
    if dut.n >= 2:
        i, j = 0, 1
        expected = -(dA[:, j, i] - dA[:, i, j]) + dut.group.bracket(A[:, i], A[:, j])
        np.testing.assert_allclose(D[:, i, j], expected, atol=1e-14)


def _swimmer_with_body_frame(base, body_frame):
    config = dc.replace(base.config, body_frame=body_frame)
    return LocomotionSystem(config)


@pytest.mark.parametrize("name", ["swimmer_3", "swimmer_6"])
def test_change_of_body_frame_transforms_A_and_keeps_the_metric(systems, name):
    """-A_new = -Ad(beta^-1) A + beta^-1 dbeta/dr, and M is frame independent."""
    base = systems(name)
    N = base.n + 1
    L = 1.0 / N
    new = _swimmer_with_body_frame(base, BodyFrameConfig(body="link_1", xyz=[0.3 * L, 0.02, 0.0], rpy=[0, 0, 0.4]))
    rng = np.random.default_rng(7)
    r = rng.uniform(-0.6, 0.6, size=base.n)

    def beta(r):  # pose of the new frame in the old one, from the same plant
        plant, ctx = base.plant, base.context
        plant.SetPositions(ctx, base.joint_positions(r))
        X_WF0 = plant.CalcRelativeTransform(ctx, plant.world_frame(), base.frame_F0).GetAsMatrix4()
        phi = base.body_frame_angle(r)
        X_F0F = np.eye(4)
        X_F0F[:2, :2] = [[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]]
        X_WG = plant.CalcRelativeTransform(ctx, plant.world_frame(), new.plant.GetFrameByName("geomp_body_frame").body().body_frame()).GetAsMatrix4()
        X_WG = X_WG @ new.frame_F0.GetFixedPoseInBodyFrame().GetAsMatrix4()
        X = np.linalg.inv(X_WF0 @ X_F0F) @ X_WG
        return SE2.from_coords([X[0, 3], X[1, 3], np.arctan2(X[1, 0], X[0, 0])])

    b = beta(r)
    dbeta = np.zeros((3, base.n))
    for k in range(base.n):
        e = np.zeros(base.n)
        e[k] = FD_STEP
        dbeta[:, k] = SE2.vee(SE2.inverse(b) @ (beta(r + e) - beta(r - e)) / (2 * FD_STEP))
    A_old, A_new = base.local_connection(r), new.local_connection(r)
    predicted = SE2.Ad(SE2.inverse(b)) @ A_old - dbeta
    np.testing.assert_allclose(A_new, predicted, atol=FD_TOL)
    np.testing.assert_allclose(new.metric(r), base.metric(r), atol=1e-12)


def test_a_chain_built_by_code_loads_like_a_shipped_one(tmp_path):
    path = tmp_path / "swimmer_5.urdf"
    path.write_text(chain_urdf("swimmer_5", 5))
    dut = LocomotionSystem(swimmer_config(5, str(path)))
    A_ref, _ = reference_drag_connection(np.full(4, 0.2), 5)
    np.testing.assert_allclose(dut.local_connection(np.full(4, 0.2)), A_ref, atol=REFERENCE_TOL)


@pytest.mark.parametrize("name", ["swimmer_3", "swimmer_12", "swimmer_30", "inertial_swimmer_3", "cassie_reduced",
                                  "kinematic_snake_5"])
def test_derivatives_along_a_velocity_match_finite_differences(systems, name):
    """evaluate_along: d(A v)/dr and d(v^T M v)/dr against central differences of A and M themselves."""
    dut = systems(name)
    rng = np.random.default_rng(5)
    points = random_shapes(dut, 3, rng, 0.4)
    if name.startswith("kinematic_snake"):
        points[:, 0] += 0.3
    v = rng.normal(size=points.shape)
    along = dut.evaluate_along(points, v)
    full = dut.evaluate(points, derivatives=False)
    np.testing.assert_allclose(along.A, full.A, atol=1e-12)
    Mv = np.einsum("pij,pj->pi", full.metric, v)
    np.testing.assert_allclose(along.metric_v, Mv, atol=1e-12 * max(1.0, np.abs(Mv).max()))
    if along.metric is not None:  # the planar-chain path forms M v only
        np.testing.assert_allclose(along.metric, full.metric, atol=1e-12 * max(1.0, np.abs(full.metric).max()))
    h = FD_STEP
    for b in range(dut.n):
        e = np.zeros(dut.n)
        e[b] = h
        plus, minus = dut.evaluate(points + e, derivatives=False), dut.evaluate(points - e, derivatives=False)
        dAv = np.einsum("pdn,pn->pd", plus.A - minus.A, v) / (2 * h)
        dq = np.einsum("pi,pij,pj->p", v, plus.metric - minus.metric, v) / (2 * h)
        np.testing.assert_allclose(along.dA_along[:, :, b], dAv, atol=FD_TOL * max(1.0, np.abs(dAv).max()))
        np.testing.assert_allclose(along.dmetric_along[:, b], dq, atol=FD_TOL * max(1e-3, np.abs(dq).max()))


@pytest.mark.parametrize("name", ["swimmer_12", "cassie_full", "kinematic_snake_5"])
def test_frame_jacobians_from_joint_twists_match_drakes_per_frame_jacobians(systems, name):
    """The batched kinematics (one Jacobian per path end) equal one Drake Jacobian query per frame."""
    dut = systems(name)
    assert dut.kinematics.representatives is not None
    points = random_shapes(dut, 4, np.random.default_rng(2), 0.8)
    context = dut.create_context()
    X_fast, J_fast = dut.kinematics.by_twists(context, points)
    X_slow, J_slow = dut.kinematics.frame_by_frame(context, points)
    np.testing.assert_allclose(X_fast, X_slow, atol=1e-12)
    np.testing.assert_allclose(J_fast, J_slow, atol=1e-12)
