"""The committed optimal gaits are what their tables say: measured again from the gait files alone."""

import csv
from pathlib import Path

import numpy as np
import pytest

from drake_geomp.analysis.displacement_reports import phase_averaged_axis
from drake_geomp.geometry import Gait
from drake_geomp.optimization import GaitOptimizationOptions, verify_gait

RESULTS = Path(__file__).resolve().parents[1] / "results"
# The tables print six significant digits.
TABLE_TOL = 1e-5
# The phase-averaged rotation axis of a Cassie optimum is within this of pitch.
AXIS_TOL_DEG = 1.0


def table(stem):
    with (RESULTS / f"{stem}.csv").open() as f:
        return {row["system"]: row for row in csv.DictReader(f)}


ROWS = {**table("swimmer_gaits"), **table("cassie_gaits")}


@pytest.mark.parametrize("label", sorted(ROWS))
def test_committed_gait_meets_its_constraints_in_its_own_coordinates(systems, label):
    row = ROWS[label]
    gait = Gait.load(RESULTS / "gaits" / f"{label}.json")
    dut = systems(gait.system)
    _, exact, _, violations = verify_gait(dut, gait, dut.direction_index, GaitOptimizationOptions())
    assert row["outcome"] == "solved" and not violations, [v.message for v in violations]
    assert exact.efficiency == pytest.approx(float(row["efficiency_exact"]), rel=TABLE_TOL)


def test_efficiency_rises_with_articulation():
    swimmers = [float(ROWS[f"swimmer_{n}"]["efficiency_exact"]) for n in (3, 6, 9, 12)]
    assert all(a < b for a, b in zip(swimmers, swimmers[1:]))
    assert float(ROWS["cassie_full"]["efficiency_exact"]) > float(ROWS["cassie_reduced"]["efficiency_exact"])


@pytest.mark.parametrize("label", [k for k in sorted(ROWS) if k.startswith("cassie")])
def test_cassie_turns_about_its_pitch_axis(systems, label):
    """The phase-averaged axis as the pelvis sees it is the table's; within 1 degree of pitch for the symmetric optima.

    The free model's optimum keeps the band in its optimal coordinates, not this average (the README says how far
    it is).
    """
    gait = Gait.load(RESULTS / "gaits" / f"{label}.json")
    axis = phase_averaged_axis(systems(gait.system), gait)
    angle = np.degrees(np.arccos(axis[1]))
    if not label.endswith("_free"):
        assert angle <= AXIS_TOL_DEG
    assert angle == pytest.approx(float(ROWS[label]["axis_angle_deg"]), abs=1e-3)
