"""Every joint of the plant within its range: driven, coupled (through the shape map) and locked joints.

A small generated system couples a joint to a shape variable and locks
another; Cassie's tarsus follows the knee through the four-bar fit of its
facts. The joint positions are checked against the plant's own joint
angles, the ranges against the URDF's numbers and the facts.
"""

import dataclasses as dc
import json
from pathlib import Path

import numpy as np
import pytest

from drake_geomp.app import main
from drake_geomp.errors import ConfigError
from drake_geomp.geometry import Gait, uniform_phases
from drake_geomp.mechanics import ShapeVariableConfig, chain_urdf, dump_config, load_system, swimmer_config

DATA = Path(__file__).resolve().parent / "data"
# The committed executable Cassie gait as it was before the tarsus range was in the model.
OLD_EXECUTABLE = DATA / "cassie_full_executable_before_tarsus_range.json"
# The chain's coupled joint: joint_3 = COUPLING * alpha_2, within +-COUPLED_LIMIT rad; joint_4 locked at LOCKED.
COUPLING, COUPLED_LIMIT, LOCKED = 0.8, 0.3, 0.1
# Cassie's tarsus from its knee (the facts' linear fit), and the tarsus range (MuJoCo's, in the facts).
TARSUS_GAIN, TARSUS_OFFSET = -0.988873, 0.235772
TARSUS_RANGE = (0.872665, 2.96706)
# Joint positions are sums of a few products: round-off only.
ALGEBRA_TOL = 1e-12


def coupled_chain(folder: Path, locked_at: float = LOCKED) -> Path:
    """A 5-link swimmer whose alpha_2 also drives joint_3 (narrow range) and whose joint_4 is locked."""
    urdf = chain_urdf("coupled_chain", 5)
    head, tail = urdf.split('<joint name="joint_3"', 1)
    tail = tail.replace('lower="-2.5" upper="2.5"', f'lower="{-COUPLED_LIMIT}" upper="{COUPLED_LIMIT}"', 1)
    (folder / "coupled_chain.urdf").write_text(head + '<joint name="joint_3"' + tail)
    config = swimmer_config(5, "coupled_chain.urdf", name="coupled_chain")
    config = dc.replace(config, shape=[ShapeVariableConfig(name="alpha_1", joints={"joint_1": 1.0}),
                                       ShapeVariableConfig(name="alpha_2", joints={"joint_2": 1.0, "joint_3": COUPLING})],
                        nominal_joint_positions={"joint_4": locked_at},
                        body_frame=dc.replace(config.body_frame, rotation_from_shape=[]))
    config.reference_gait = dc.replace(config.reference_gait, pattern="ellipse", variables=["alpha_1", "alpha_2"],
                                       amplitude=0.3)
    path = folder / "coupled_chain.yaml"
    path.write_text(dump_config(config))
    return path


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    path = coupled_chain(tmp_path_factory.mktemp("coupled"))
    return path, load_system(str(path))


def test_kinds_and_the_rows_the_box_does_not_imply(chain):
    _, dut = chain
    kinds = {j.name: j.kind for j in dut.joint_ranges.joints}
    assert kinds == {"joint_1": "driven", "joint_2": "driven", "joint_3": "coupled", "joint_4": "locked"}
    joints, G, lower, upper = dut.joint_ranges.rows_beyond(dut.shape_lower, dut.shape_upper)
    # Only the coupled joint needs rows of its own: the box lets alpha_2 reach 2.5 rad, joint_3 2.0 rad.
    assert [j.name for j in joints] == ["joint_3"]
    np.testing.assert_allclose(G, [[0.0, COUPLING]])
    np.testing.assert_allclose([lower[0], upper[0]], [-COUPLED_LIMIT, COUPLED_LIMIT])


def test_joint_positions_are_the_plants_joint_angles(chain, systems):
    rng = np.random.default_rng(0)
    for dut in (chain[1], systems("cassie_full")):
        lo, hi = dut.shape_box
        for r in rng.uniform(lo, hi, size=(4, dut.n)):
            dut.plant.SetPositions(dut.context, dut.joint_positions(r))
            angles = [dut.plant.GetJointByName(j.name).get_angle(dut.context) for j in dut.joint_ranges.joints]
            np.testing.assert_allclose(dut.joint_ranges.positions(r)[0], angles, atol=ALGEBRA_TOL)


def test_ranges_are_the_urdfs_and_the_facts(chain, systems):
    _, dut = chain
    ranges = {j.name: (j.lower, j.upper) for j in dut.joint_ranges.joints}
    assert ranges["joint_3"] == (-COUPLED_LIMIT, COUPLED_LIMIT) and ranges["joint_1"] == (-2.5, 2.5)
    cassie = {j.name: j for j in systems("cassie_full").joint_ranges.joints}
    facts = json.loads((DATA / "cassie_model_facts.json").read_text())["joint_ranges_rad"]
    assert set(facts) == set(cassie)
    for name, (lower, upper) in facts.items():
        assert (cassie[name].lower, cassie[name].upper) == (lower, upper), name
    assert cassie["ankle_joint_left"].kind == "coupled" and cassie["knee_to_shin_left"].kind == "locked"
    np.testing.assert_allclose(cassie["ankle_joint_left"].gains[3], TARSUS_GAIN)
    assert cassie["ankle_joint_left"].offset == TARSUS_OFFSET


def test_a_locked_joint_outside_its_range_is_refused(tmp_path):
    path = coupled_chain(tmp_path, locked_at=3.0)
    with pytest.raises(ConfigError) as info:
        load_system(str(path))
    message = str(info.value)
    assert "nominal_joint_positions" in message and "joint_4" in message and "\n" not in message


def test_check_names_the_coupled_joint(chain, tmp_path, capsys):
    path, dut = chain
    gait_file = tmp_path / "wide.json"
    # alpha_2 swings over [-0.25, 0.45] rad (inside its box), so joint_3 reaches 0.8 * 0.45 = 0.36 rad, past 0.3.
    Gait.circle(dut.name, 2, center=[0.0, 0.1], radius=0.35).save(gait_file)
    assert main(["check", str(path), "--gait", str(gait_file), "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    record = next(r for r in out["margins"]["joint_ranges"] if r["joint"] == "joint_3")
    assert record["max"] == pytest.approx(COUPLING * 0.45, abs=1e-6) and record["margin"] < 0
    assert record["side"] == "upper" and record["min"] == pytest.approx(-COUPLING * 0.25, abs=1e-6)
    assert out["joint_limit_margin"] == pytest.approx(COUPLED_LIMIT - COUPLING * 0.45, abs=1e-6)
    locked = next(r for r in out["margins"]["joint_ranges"] if r["joint"] == "joint_4")
    assert locked["min"] == locked["max"] == LOCKED and locked["margin"] == pytest.approx(2.5 - LOCKED)
    assert main(["check", str(path), "--gait", str(gait_file)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "joint_3 reaches 0.36 rad, above its upper limit 0.3 rad" in err[0]


def test_the_optimiser_keeps_the_coupled_joint_in_range(chain, tmp_path):
    from drake_geomp.optimization import CoordinateOptions, GaitOptimizationOptions, SolverOptions, optimize_gait

    _, dut = chain
    start = Gait.circle(dut.name, 2, radius=0.25)
    options = GaitOptimizationOptions(solver=SolverOptions(max_iterations=30, rounds=1, progress_every=0),
                                      coordinates=CoordinateOptions(fixed_rounds=1))
    result = optimize_gait(dut, start, options=options, progress=None)
    q3 = COUPLING * result.gait(uniform_phases(1024))[:, 1]
    # In range everywhere, and at its limit: without the coupled joint's rows alpha_2 could swing to 2.5 rad.
    assert np.abs(q3).max() <= COUPLED_LIMIT
    assert np.abs(q3).max() > 0.9 * COUPLED_LIMIT
    assert not [v for v in result.violations if v.constraint == "joint limits"]


def test_check_reports_the_old_executable_gaits_tarsus(capsys):
    gait = Gait.load(OLD_EXECUTABLE)
    knee = gait(uniform_phases(2048))[:, [3, 8]]
    tarsus_max = float((TARSUS_OFFSET + TARSUS_GAIN * knee).max())  # the four-bar fit, from the facts
    assert tarsus_max > TARSUS_RANGE[1] + 0.05
    assert main(["check", "cassie_full", "--gait", str(OLD_EXECUTABLE), "--period", "1", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert not out["feasible"] and "ankle_joint_" in out["violations"][0]
    ankles = [r for r in out["margins"]["joint_ranges"] if r["joint"].startswith("ankle_joint_")]
    assert max(r["max"] for r in ankles) == pytest.approx(tarsus_max, abs=1e-9)
    assert all(r["margin"] == pytest.approx(TARSUS_RANGE[1] - r["max"], abs=1e-12) for r in ankles)
    assert main(["check", "cassie_full", "--gait", str(OLD_EXECUTABLE), "--period", "1"]) == 1
    err = capsys.readouterr().err.strip()
    assert "reaches 3.055 rad, above its upper limit 2.967 rad" in err and "coupled joint, moved by knee_" in err


@pytest.mark.parametrize("name", ["cassie_reduced", "cassie_full", "cassie_full_free", "cassie_full_executable"])
def test_committed_cassie_gaits_keep_every_joint_in_range(name, systems):
    gait = Gait.load(Path(__file__).resolve().parents[1] / "results" / "gaits" / f"{name}.json")
    dut = systems(gait.system)
    plant, ctx = dut.plant, dut.context
    for r in gait(uniform_phases(512)):
        plant.SetPositions(ctx, dut.joint_positions(r))
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_positions() == 1:
                angle = joint.get_angle(ctx)
                assert joint.position_lower_limits()[0] <= angle <= joint.position_upper_limits()[0], joint.name()


def test_verify_gait_names_the_coupled_joint(chain):
    from drake_geomp.geometry import IdentityCoordinates
    from drake_geomp.optimization import GaitOptimizationOptions, verify_gait

    _, dut = chain
    gait = Gait.circle(dut.name, 2, center=[0.0, 0.1], radius=0.35)  # joint_3 up to 0.36 rad, alpha_2 in its box
    _, _, _, violations = verify_gait(dut, gait, dut.direction_index, GaitOptimizationOptions(),
                                      coords=IdentityCoordinates("SE2"))
    broken = [v for v in violations if v.constraint == "joint limits"]
    assert len(broken) == 1 and "joint_3 reaches 0.36 rad, above its upper limit 0.3 rad" in broken[0].message
    assert broken[0].value == pytest.approx(COUPLING * 0.45 - COUPLED_LIMIT, abs=1e-6)
