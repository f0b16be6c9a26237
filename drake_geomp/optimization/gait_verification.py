"""A gait measured as it would be reported: its exact and cBVI efficiency in its own optimal coordinates,
and every constraint the run promised that it breaks there (``verify_gait``)."""

import numpy as np

from ..geometry.coordinate_change import CoordinateChange
from ..geometry.coordinate_optimization import optimize_coordinates
from ..geometry.gait import Gait, uniform_phases
from ..geometry.gait_parametrization import FourierParametrization
from ..mechanics.joint_ranges import excursion_text
from .executable_constraints import executable_violations
from .gait_objectives import CbviEfficiency, ExactEfficiency
from .gait_options import GaitOptimizationOptions, Violation
from .round_constraints import HALF_TURN, band_ratios
from .singular_shapes import singular_violation
from .step_goal import step_goal

# A gait whose efficiency is below this does not move forward: it returns the body where it
# started (for instance, a loop folded onto a line), a stationary point of the efficiency with
# every displacement zero, where the band's ratios say nothing. Efficiencies of moving gaits
# are many orders above it in every unit the systems use.
STANDING_STILL = 1e-9


def verify_gait(system, gait: Gait, k: int, options: GaitOptimizationOptions, coords: CoordinateChange | None = None):
    """The gait as it would be reported: (coords, exact Evaluation, cBVI Evaluation, violations).

    Both evaluations are in the gait's own optimal coordinates (solved here
    unless given); the violations list every constraint the run promised
    that the gait breaks there (with a fixed step: the step, not the band
    and the forward motion).
    """
    goal = step_goal(system, options.step, options.other_directions_band) if options.step else None
    param = FourierParametrization(gait.n, gait.order)
    coords = coords or optimize_coordinates(system, gait)
    c = param.to_coefficients(gait)
    exact = ExactEfficiency(system, param, coords, k, options)(c)
    cbvi = CbviEfficiency(system, param, coords, k, options).value(c)
    violations = [Violation(*v) for v in executable_violations(system, gait, options, options.executable.period,
                                                                executable_cache(system))]
    if not system.planar:
        angle = float(np.linalg.norm(exact.vector))
        if angle > HALF_TURN * (1 + 1e-3):
            violations.append(Violation(
                "half turn", angle, HALF_TURN,
                f"one cycle turns {angle:.4g} rad, past the half-turn boundary {HALF_TURN:.4g} rad of the efficiency"))
    if goal is None and exact.efficiency <= STANDING_STILL:
        violations.append(Violation(
            "forward motion", float(exact.efficiency), STANDING_STILL,
            f"the gait does not move forward (efficiency {exact.efficiency:.3g}): it ends where every "
            f"displacement is zero, a stationary point of the efficiency; start from another gait "
            f"(--init FILE, --starts N) or change the Fourier order (--order)"))
    singular = singular_violation(system, gait)
    if singular is not None:
        violations.append(Violation(*singular))
    if goal is not None:
        excess = goal.excess(exact.vector, 1 + options.band_tolerance)
        if excess > 0:
            residual = goal.residuals(exact.vector)
            i = int(np.argmax(np.abs(residual) / goal.bounds()[1]))
            violations.append(Violation(
                "fixed step", float(abs(residual[i])), float(goal.bounds()[1][i] * (1 + options.band_tolerance)),
                f"the cycle's {goal.labels[i]} is {exact.vector[i]:.6g} in the gait's own optimal coordinates, the step "
                f"{goal.text()} asks {goal.target[i]:.6g} (off by {abs(residual[i]):.3g} of the step's size)"))
    elif options.zero_other_directions:
        worst = float(np.abs(band_ratios(exact.vector, k)).max())
        limit = options.other_directions_band * (1 + options.band_tolerance)
        if worst > limit:
            violations.append(Violation(
                "other directions band", worst, limit,
                f"the other directions move {worst:.4g} times the forward displacement in the gait's own optimal "
                f"coordinates, {worst / options.other_directions_band:.3g} times the band of {options.other_directions_band:g}"))
    phases = uniform_phases(1024)
    r = gait(phases)
    excess = np.maximum(system.shape_lower - r, r - system.shape_upper)
    if excess.max() > 1e-9:
        phase, var = np.unravel_index(np.argmax(excess), excess.shape)
        violations.append(Violation(
            "joint limits", float(excess.max()), 0.0,
            f"{system.shape_names[var]} leaves its limits by {excess.max():.3g} at phase {phases[phase]:.3f} rad"))
    else:  # every joint of the plant the shape moves (coupled ones too) within its range
        joint_excess = system.joint_ranges.excess(r)
        if joint_excess.max(initial=-np.inf) > 1e-9:
            phase, col = np.unravel_index(np.argmax(joint_excess), joint_excess.shape)
            record = system.joint_ranges.margins(r[phase:phase + 1], phases[phase:phase + 1])[col]
            violations.append(Violation(
                "joint limits", float(joint_excess.max()), 0.0,
                f"{excursion_text(record)} at phase {phases[phase]:.3f} rad ({record['kind']} joint)"))
    if options.objective == "cbvi":
        gap = abs(cbvi.efficiency - exact.efficiency) / max(abs(exact.efficiency), 1e-12)
        if gap > options.estimate_tolerance:
            violations.append(Violation(
                "objective estimate", gap, options.estimate_tolerance,
                f"the cBVI efficiency {cbvi.efficiency:.4g} differs from the exact {exact.efficiency:.4g} by "
                f"{100 * gap:.3g} % (tolerance {100 * options.estimate_tolerance:g} %)"))
    return coords, exact, cbvi, violations


def executable_cache(system) -> dict:
    """Collision and torque models of the system, built once for a run's rounds and checks."""
    return system.model_cache
