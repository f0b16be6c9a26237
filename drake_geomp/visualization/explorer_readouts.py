"""What the explorer reads out about a gait: the displacement over the cycle in both body frames, the
efficiency and heading in each, and the constraint status.

Every number comes from the library's own reports: ``analysis.displacement_report`` (original body
frame) and ``analysis.optimal_displacement_report`` (the gait's optimal coordinates) give the exact net
displacement (fixed-step Magnus), the BVI, the cBVI and the Magnus series to order 3;
``analysis.trajectory`` the body frame over the cycle; ``optimization.verify_gait`` the constraints an
optimised gait must hold (the band on the other directions, the joint limits, the half turn, the singular
shapes) and ``analysis.check_gait`` the executable checks (self-collision, torques and speeds).

The heading of travel is measured in the body frame at phase 0: for SE(2) the angle of the net
translation (x, y) from the body's x axis; for SO(3) the angle between the net rotation vector and the
axis of the system's direction.
"""

from __future__ import annotations

import dataclasses as dc
from typing import List, Optional

import numpy as np

from ..errors import UserError

ORIGINAL, OPTIMAL = "original", "optimal"
FRAME_NAMES = {ORIGINAL: "original body frame", OPTIMAL: "optimal coordinates"}
CYCLE_STEPS = 64  # steps of the body frame's path over the cycle
OK, BROKEN, UNKNOWN = "ok", "broken", "unknown"


@dc.dataclass
class FrameReadout:
    """One period of the gait from g = identity, in one body frame."""

    frame: str  # ORIGINAL or OPTIMAL
    phases: np.ndarray  # (S + 1,) [rad]
    path: np.ndarray  # (S + 1, 3): x, y, theta or the rotation vector, followed without wrap
    bvi_path: np.ndarray  # (S + 1, 3): the body velocity integral up to each phase
    exact: np.ndarray  # (3,) net displacement (exact, fixed-step Magnus)
    bvi: np.ndarray
    cbvi: np.ndarray
    magnus3: np.ndarray
    efficiency: float  # exact, in the system's direction
    efficiency_cbvi: float
    heading_deg: float  # direction of travel in the body frame at phase 0


def heading_deg(system, exact) -> float:
    """The direction of travel in the body frame at phase 0 [deg] (see the module's docstring)."""
    exact = np.asarray(exact, float)
    if system.planar:
        return float(np.degrees(np.arctan2(exact[1], exact[0])))
    norm = float(np.linalg.norm(exact))
    if norm == 0.0:
        return float("nan")
    return float(np.degrees(np.arccos(np.clip(exact[system.direction_index] / norm, -1.0, 1.0))))


def frame_readout(system, gait, coords=None) -> FrameReadout:
    """The readout in the original body frame (``coords`` None) or in the frame of ``coords``."""
    from ..analysis.displacement_reports import displacement_report, optimal_displacement_report, trajectory
    from ..geometry.displacement import sample_gait

    if coords is None:
        report = displacement_report(system, gait, exact="fast")
        samples = sample_gait(system, gait, CYCLE_STEPS)
    else:
        report = optimal_displacement_report(system, gait, exact="fast", coords=coords)
        samples = sample_gait(system, gait, CYCLE_STEPS, A_fn=coords.connection_fn())
    phases, path = trajectory(system, gait, coords, steps=CYCLE_STEPS)
    steps = np.einsum("sk,skd->sd", samples.weights, samples.xi)  # the BVI of each step
    bvi_path = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
    exact = np.asarray(report["exact"], float)
    return FrameReadout(ORIGINAL if coords is None else OPTIMAL, phases, path, bvi_path, exact,
                        np.asarray(report["bvi"], float), np.asarray(report["cbvi"], float),
                        np.asarray(report["magnus3"], float), float(report["efficiency"]),
                        float(report["efficiency_cbvi"]), heading_deg(system, exact))


@dc.dataclass
class Check:
    """One line of the constraint status."""

    name: str
    state: str  # OK, BROKEN or UNKNOWN (not measured yet, or not measurable)
    text: str


def constraint_checks(system, gait, coords, options=None) -> List[Check]:
    """The band, the joint limits and the other constraints of an optimised gait (``verify_gait``)."""
    from ..analysis.gait_feasibility import joint_limit_margin
    from ..optimization.gait_optimization import verify_gait
    from ..optimization.gait_options import GaitOptimizationOptions

    options = options or GaitOptimizationOptions()
    try:
        _, exact, _, violations = verify_gait(system, gait, system.direction_index, options, coords)
    except UserError as e:
        return [Check("gait", BROKEN, " ".join(str(e).split()))]
    by_kind = {}
    for v in violations:
        by_kind.setdefault(v.constraint, []).append(v.message)
    band = options.other_directions_band
    k = system.direction_index
    others = [i for i in range(3) if i != k]
    forward = abs(float(exact.vector[k])) or 1e-300
    ratios = ", ".join(f"{abs(float(exact.vector[i])) / forward:.3g}" for i in others)
    checks = [Check(f"band: the other directions within {band:g} of the forward step (optimal coordinates)",
                    BROKEN if "other directions band" in by_kind else OK,
                    "; ".join(by_kind.get("other directions band", [])) or f"ratios {ratios}")]
    margin, where = joint_limit_margin(system, gait)
    checks.append(Check("joint limits (every joint the shape moves)",
                        BROKEN if "joint limits" in by_kind else OK,
                        "; ".join(by_kind.get("joint limits", [])) or f"margin {margin:.3g} rad: {where}"))
    for kind, messages in by_kind.items():
        if kind not in ("other directions band", "joint limits"):
            checks.append(Check(kind, BROKEN, "; ".join(messages)))
    return checks


def executable_check(system, gait) -> Check:
    """Self-collision, torques and speeds at the shortest feasible period, singular shapes (``check_gait``)."""
    from ..analysis.gait_feasibility import check_gait

    try:
        report = check_gait(system, gait)
    except UserError as e:
        return Check("executable", UNKNOWN, " ".join(str(e).split()))
    parts = []
    if report.min_distance is not None:
        parts.append(f"closest bodies {report.min_distance * 1000:.3g} mm apart")
    if report.shortest_period is not None:
        parts.append(f"shortest period {report.shortest_period:.3g} s")
    if report.violations:
        return Check("executable (self-collision, torques, speeds)", BROKEN, "; ".join(report.violations))
    return Check("executable (self-collision, torques, speeds)", OK, ", ".join(parts) or "no limits to check")


@dc.dataclass
class GaitReadouts:
    """Everything the explorer reads out about one gait (parts are None until measured)."""

    frames: dict = dc.field(default_factory=dict)  # ORIGINAL / OPTIMAL -> FrameReadout
    coords: object = None  # the gait's optimal coordinates
    checks: Optional[List[Check]] = None
    executable: Optional[Check] = None
    error: str = ""

    @property
    def broken(self) -> List[Check]:
        checks = list(self.checks or []) + ([self.executable] if self.executable else [])
        return [c for c in checks if c.state == BROKEN]
