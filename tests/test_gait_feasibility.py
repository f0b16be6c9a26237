"""Feasibility of gaits on a real robot: signed distances, free-fall torques, limits, and `drake-geomp check`."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from drake_geomp.analysis import FreeFallDynamics, check_gait
from drake_geomp.app import main
from drake_geomp.geometry import Gait, uniform_phases
from drake_geomp.mechanics import CollisionModel, load_system, models_dir
from drake_geomp.mechanics.actuator_limits import actuator_limits
from drake_geomp.mechanics.chain_models import ROD_RADIUS
from drake_geomp.mechanics.system_model import joint_coordinates
from drake_geomp.optimization import reference_gait

CASSIE_GAIT = "results/gaits/cassie_full.json"
SWIMMER_GAIT = "results/gaits/swimmer_12.json"


@pytest.fixture(scope="module")
def swimmer3(systems):
    s = systems("swimmer_3")
    return s, CollisionModel(s)


@pytest.fixture(scope="module")
def cassie(systems):
    s = systems("cassie_full")
    return s, FreeFallDynamics(s)


def _segment_distance_2d(p1, q1, p2, q2):
    """Closed form for two segments that do not cross: the smallest endpoint-to-segment distance."""
    def point_segment(p, a, b):
        d = b - a
        s = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
        return np.linalg.norm(p - (a + s * d))
    return min(point_segment(p1, p2, q2), point_segment(q1, p2, q2), point_segment(p2, p1, q1), point_segment(q2, p1, q1))


def _crosses(p1, q1, p2, q2):
    def side(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return side(p1, q1, p2) != side(p1, q1, q2) and side(p2, q2, p1) != side(p2, q2, q1)


def test_two_capsules_match_the_closed_form(swimmer3):
    """Links 1 and 3 of the 3-link swimmer are capsules (radius ROD_RADIUS, core from r to L - r)."""
    system, collision = swimmer3
    assert collision.pair_names == [("link_1", "link_3")]
    L, rad = 1.0 / 3.0, ROD_RADIUS
    rng = np.random.default_rng(3)
    shapes = np.vstack([rng.uniform(-2.5, 2.5, size=(40, 2)), [[2.5, 2.5], [2.4, 2.45], [-2.5, -2.3]]])
    checked, closest = 0, np.inf
    for a1, a2 in shapes:
        # Link 1 along +x from the origin; link 2 turned by a1; link 3 by a1 + a2.
        j1 = np.array([L, 0.0])
        j2 = j1 + L * np.array([np.cos(a1), np.sin(a1)])
        u3 = np.array([np.cos(a1 + a2), np.sin(a1 + a2)])
        core1 = (np.array([rad, 0.0]), np.array([L - rad, 0.0]))
        core3 = (j2 + rad * u3, j2 + (L - rad) * u3)
        if _crosses(*core1, *core3):
            continue
        expected = _segment_distance_2d(*core1, *core3) - 2 * rad
        got = collision.distances([a1, a2], far=1.0).distance[0, 0]
        # Drake (FCL) solves capsule pairs iteratively: ~1e-7 m here.
        assert got == pytest.approx(expected, abs=1e-6)
        checked += 1
        closest = min(closest, expected)
    # Within the joint limits the end links never cross; the folded shapes bring them within 0.2 m.
    assert checked > 30 and closest < 0.2


def test_distance_gradient_is_the_finite_difference(systems):
    """Witness-point gradients of the pairs near each other, on Cassie (sphere, capsule and box shapes)."""
    system = systems("cassie_full")
    collision = CollisionModel(system)
    # A folded shape (an earlier optimum at phase 0.3) whose nearest pairs are a hip sphere and a knee capsule.
    r = np.array([-0.1573, 0.0362, 1.1116, -1.7738, -0.6514, -0.0344, 0.3688, -0.8459, -2.3781, -2.3653])
    d = collision.distances(r, gradient=True, far=0.2)
    # The two closest pairs (a hip sphere and a knee capsule, each leg; nearly
    # parallel capsules have ill-conditioned witness points, so are left out).
    near = np.argsort(d.distance[0])[:2]
    assert d.distance[0, near].min() > 0
    # Drake solves capsule pairs iteratively (~1e-10 m): a wide step keeps that noise small.
    h = 1e-4
    fd = np.array([(collision.distances(r + h * e, far=0.2).distance[0, near]
                    - collision.distances(r - h * e, far=0.2).distance[0, near]) / (2 * h) for e in np.eye(system.n)]).T
    np.testing.assert_allclose(d.gradient[0, near], fd, atol=2e-5)
    assert np.abs(fd).max() > 1e-2


def test_free_fall_torques_match_mass_matrix_and_bias_route(cassie):
    """Drake's inverse dynamics with the base from the reconstruction vs M vdot + C with the base solved from zero momentum."""
    system, dyn = cassie
    gait = Gait.load(CASSIE_GAIT)
    phases = uniform_phases(6)
    tau, tau_r = dyn.generalized_forces(gait, phases)
    plant = system.plant
    ctx = plant.CreateDefaultContext()
    b, _, j = joint_coordinates(plant)
    for i, t in enumerate(phases):
        r, r1, r2 = gait(t), gait(t, 1), gait(t, 2)
        plant.SetPositions(ctx, system.joint_positions(r))
        M = plant.CalcMassMatrix(ctx)
        v = system.S_v @ r1
        v[b] = -np.linalg.solve(M[np.ix_(b, b)], M[np.ix_(b, j)] @ v[j])  # zero generalized momentum of the base
        plant.SetVelocities(ctx, v)
        C = plant.CalcBiasTerm(ctx)
        a = system.S_v @ r2
        a[b] = -np.linalg.solve(M[np.ix_(b, b)], M[np.ix_(b, j)] @ a[j] + C[b])
        expected = M @ a + C
        scale = np.abs(expected).max()
        np.testing.assert_allclose(tau[i], expected, atol=1e-6 * scale)
        # Free fall: the unactuated base needs no force.
        assert np.abs(tau[i][b]).max() < 1e-6 * scale
        np.testing.assert_allclose(tau_r[i], system.S_v.T @ expected, atol=1e-6 * scale)


def test_limits_come_from_the_urdf(systems):
    system = systems("cassie_full")
    effort, speed = actuator_limits(system)
    root = ET.parse(models_dir() / "cassie.urdf").getroot()
    joints = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    for var, limit in zip(system.config.shape, effort):
        assert limit == pytest.approx(float(joints[next(iter(var.joints))].get("effort")))
        assert limit > 0
    knee = system.plant.GetJointByName("knee_joint_left")
    assert speed[knee.velocity_start()] == pytest.approx(float(joints["knee_joint_left"].get("velocity")))


def test_ratios_scale_with_the_period_and_meet_one_at_the_shortest(cassie):
    system, _ = cassie
    gait = reference_gait(system)
    at_limits = check_gait(system, gait, distance_samples=16, torque_samples=16)
    assert at_limits.feasible and at_limits.shortest_period == pytest.approx(at_limits.period)
    assert max(at_limits.max_torque_ratio, at_limits.max_velocity_ratio) == pytest.approx(1.0)
    slower = check_gait(system, gait, period=2 * at_limits.period, distance_samples=16, torque_samples=16)
    assert slower.max_torque_ratio == pytest.approx(at_limits.max_torque_ratio / 4)
    assert slower.max_velocity_ratio == pytest.approx(at_limits.max_velocity_ratio / 2)
    assert slower.rate == pytest.approx(at_limits.rate / 2)


def test_check_exit_codes(capsys):
    assert main(["check", "swimmer_12", "--gait", SWIMMER_GAIT, "--joint-limit", "1.2"]) == 0
    assert "feasible" in capsys.readouterr().out
    # The unconstrained Cassie optimum: two of its links overlap; the line names the pair the check finds.
    assert main(["check", "cassie_full", "--gait", CASSIE_GAIT]) == 1
    err = capsys.readouterr().err.strip()
    pair = check_gait(load_system("cassie_full"), Gait.load(CASSIE_GAIT)).closest_pair
    assert len(err.splitlines()) == 1 and "self-collision" in err and all(body in err for body in pair)


def test_check_names_a_too_short_period_and_bad_input(capsys, tmp_path, systems):
    import json

    gait_file = tmp_path / "reference.json"
    reference_gait(systems("cassie_full")).save(gait_file)
    assert main(["check", "cassie_full", "--gait", str(gait_file), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    shortest = out["shortest_period"]
    # The margin of every limit, not only the worst: the worst of each kind is the report's own number.
    margins, dut = out["margins"], systems("cassie_full")
    assert [r["joint"] for r in margins["joint_ranges"]] == dut.joint_ranges.names and len(margins["torques"]) == dut.n
    assert min(r["margin"] for r in margins["joint_ranges"] + margins["shape_ranges"] if r["margin"] is not None) == \
        out["joint_limit_margin"]
    assert max(r["ratio"] for r in margins["torques"]) == pytest.approx(out["max_torque_ratio"], rel=1e-12)
    assert max(r["ratio"] for r in margins["speeds"]) == pytest.approx(out["max_velocity_ratio"], rel=1e-12)
    assert len(margins["distances"]) == out["distance_pairs"]
    assert min(r["min_distance"] for r in margins["distances"]) == pytest.approx(out["min_distance"], abs=1e-12)
    assert {r["joint"] for r in margins["speeds"]} >= {"knee_joint_left", "ankle_joint_left"}
    assert main(["check", "cassie_full", "--gait", str(gait_file), "--period", str(0.9 * shortest)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ("speed" in err or "torque" in err)
    assert main(["check", "swimmer_12", "--gait", SWIMMER_GAIT, "--joint-limit", "0.5", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] is False and out["joint_limit_margin"] < 0 and "joint limits" in out["violations"][0]
    for bad in (["--period", "-1"], ["--period", "0"], ["--joint-limit", "x"]):
        assert main(["check", "cassie_full", "--gait", CASSIE_GAIT, *bad]) == 1
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and bad[0] in err
    assert main(["check", "swimmer_12", "--gait", CASSIE_GAIT]) == 1
    assert "cassie_full" in capsys.readouterr().err


@pytest.mark.slow
def test_executable_gaits_study_smoke(tmp_path):
    """The study on a tiny configuration: a constrained swimmer optimum checked feasible, its table and result file."""
    import importlib.util
    import json
    from pathlib import Path

    from drake_geomp.optimization import ExecutableOptions, GaitOptimizationOptions, SolverOptions

    path = Path(__file__).resolve().parents[1] / "studies" / "executable_gaits.py"
    spec = importlib.util.spec_from_file_location("executable_gaits", path)
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    options = GaitOptimizationOptions(
        executable=ExecutableOptions(collision_free=True, collision_margin=0.002, collision_samples=8),
        solver=SolverOptions(time_limit=4.0, progress_every=0))
    config = study.Config(swimmer="swimmer_3", swimmer_seed="results/gaits/swimmer_3.json", swimmer_only=True,
                          swimmer_joint_limit=2.5, options=options)
    rows = study.run(config, tmp_path / "out", progress=lambda _m: None)
    assert [r["gait"] for r in rows] == ["swimmer_3", "swimmer_3_executable"]
    executable = rows[1]
    assert executable["joint_limit_margin_rad"] >= 0 and executable["min_distance_m"] > 0
    results = tmp_path / "results"
    study.publish_results(config, tmp_path / "out", results)
    record = json.loads((results / "provenance" / "executable_gaits.json").read_text())
    assert {"gaits/swimmer_3_executable.json", "executable_gaits.md", "executable/swimmer_3_executable.result.json"} <= set(record["files"])
    result = json.loads((results / "executable" / "swimmer_3_executable.result.json").read_text())
    assert result["feasibility"]["min_distance"] == pytest.approx(executable["min_distance_m"])


@pytest.mark.parametrize("args", [["cassie_full", "--gait", "results/gaits/cassie_full_executable.json", "--period", "1"],
                                  ["swimmer_12", "--gait", "results/gaits/swimmer_12_executable.json", "--joint-limit", "1.2"]])
def test_committed_executable_gaits_are_feasible(args, capsys):
    import json

    assert main(["check", *args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] and out["min_distance"] >= 0 and out["joint_limit_margin"] >= 0
    for key in ("max_torque_ratio", "max_velocity_ratio"):
        assert out[key] is None or out[key] <= 1
    if args[0] == "cassie_full":
        assert out["max_torque_ratio"] is not None and out["max_velocity_ratio"] is not None
