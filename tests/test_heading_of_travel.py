"""The heading of travel that displacement, check and optimize print, against an independent computation.

The reports take the heading from the net displacement's coordinates (the
fast integrator's, or Drake's simulator's without wrap). The reference here
is the pose the robot's body frame reaches after one period in Drake's
simulator, as a homogeneous matrix or rotation matrix: the angle of its
translation, or the axis of scipy's rotation vector of it.
"""

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from drake_geomp.analysis import displacement_report, optimal_displacement_report, travel_heading
from drake_geomp.app import main
from drake_geomp.geometry import Gait
from drake_geomp.simulation.reconstruction import simulate_gait

GAITS = Path(__file__).resolve().parents[1] / "results" / "gaits"
# The fast integrator's net displacement against Drake's error-controlled one: both converge to the
# exact one, to about 1e-6 relative at the default steps; an angle of that displacement agrees as well.
ANGLE_TOL_DEG = 1e-3


def reference_heading_deg(system, gait):
    G = simulate_gait(system, gait).g_final  # (3, 3): the body frame at phase 0 -> after one period
    return math.degrees(math.atan2(G[1, 2], G[0, 2]))


def reference_axis(system, gait):
    v = Rotation.from_matrix(simulate_gait(system, gait).g_final).as_rotvec()
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("name", ["swimmer_3", "swimmer_12"])
def test_planar_heading_is_the_angle_of_the_body_frames_travel(systems, name):
    dut = systems(name)
    gait = Gait.load(GAITS / f"{name}.json")
    expected = reference_heading_deg(dut, gait)
    for report in (displacement_report(dut, gait, exact="fast"), optimal_displacement_report(dut, gait, exact="fast")):
        heading = report["heading"]
        assert heading["frame"] == "original body frame at phase 0"
        assert abs(heading["heading_deg"] - expected) < ANGLE_TOL_DEG, (heading, expected)
    # The published 12-link optimum travels well off the middle link's axis: the frame matters.
    if name == "swimmer_12":
        assert abs(expected) > 10.0


def test_spatial_heading_is_the_axis_of_the_net_rotation(systems):
    dut = systems("cassie_reduced")
    gait = Gait.load(GAITS / "cassie_reduced.json")
    heading = displacement_report(dut, gait, exact="fast")["heading"]
    expected = reference_axis(dut, gait)
    np.testing.assert_allclose(heading["axis"], expected, atol=1e-5)
    assert abs(heading["axis_from_deg"] - math.degrees(math.acos(expected[1]))) < ANGLE_TOL_DEG  # pitch is rot_y


@pytest.mark.parametrize("coords, angle", [((0.0, 2.0, 0.3), 90.0), ((-1.0, 0.0, 0.0), 180.0),
                                           ((1.0, -1.0, 0.0), -45.0)])
def test_planar_heading_of_given_displacements(systems, coords, angle):
    heading = travel_heading(systems("swimmer_3"), coords)
    assert abs(heading["heading_deg"] - angle) < 1e-12
    assert abs(heading["distance"] - math.hypot(coords[0], coords[1])) < 1e-12


def test_no_travel_has_no_heading(systems):
    assert travel_heading(systems("swimmer_3"), (0.0, 0.0, 0.4))["heading_deg"] is None
    assert travel_heading(systems("cassie_reduced"), (0.0, 0.0, 0.0))["axis"] is None


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_check_and_displacement_print_the_frame_and_the_heading(systems):
    dut = systems("swimmer_12")
    gait_file = str(GAITS / "swimmer_12.json")
    expected = reference_heading_deg(dut, Gait.load(gait_file))
    code, text, err = run(["check", "swimmer_12", "--gait", gait_file])
    assert code == 0, err
    line = next(s for s in text.splitlines() if s.strip().startswith("displacement"))
    assert "original body frame at phase 0" in line and "body lengths" in line
    heading_line = next(s for s in text.splitlines() if s.strip().startswith("heading"))
    assert f"{expected:.4g} degrees" in heading_line and "original body frame at phase 0" in heading_line
    code, text, err = run(["check", "swimmer_12", "--gait", gait_file, "--json"])
    assert abs(json.loads(text)["heading"]["heading_deg"] - expected) < ANGLE_TOL_DEG
    for frame, words in (("original", "original body frame at phase 0"), ("optimal", "optimal coordinates")):
        code, text, err = run(["displacement", "swimmer_12", "--gait", gait_file, "--coordinates", frame])
        assert code == 0, err
        efficiency = next(s for s in text.splitlines() if s.strip().startswith("efficiency"))
        assert words in efficiency
        assert f"heading {expected:.4g} degrees" in text
