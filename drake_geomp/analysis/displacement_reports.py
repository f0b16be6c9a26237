"""What the displacement and coordinates commands report: exact (Drake's simulator or the fast integrator), BVI, cBVI, the Magnus series to order 3, efficiency.

``displacement_report`` measures in the original body frame; the rest in optimal coordinates. Both
name their ``frame`` and give the ``heading`` of travel in the original body frame at phase 0
(``travel_heading``).

For a gait starting at r0 the net displacement in the new frame is
``g_new = beta(r0)^-1 g beta(r0)``; along the cycle the new frame sits at
``beta(r0)^-1 g(t) beta(r(t))``. BVI and cBVI use the transformed
connection A_new, evaluated along the gait and over the cone; so does the
Magnus series (``magnus3``: Omega_1 + Omega_2 + Omega_3, reported as the
coordinates of exp(Omega) like the exact displacement).
"""

from __future__ import annotations

import numpy as np

from ..geometry.coordinate_change import CoordinateChange
from ..geometry.coordinate_optimization import arc_length_samples, optimize_coordinates
from ..geometry.displacement import (
    DEFAULT_STEPS,
    bvi,
    check_usable_gait,
    cone_bracket_integral,
    cost_of,
    efficiency,
    integrate_samples,
    net_coords,
    sample_gait,
)
from ..geometry.gait import Gait, uniform_phases
from ..geometry.lie_groups import continuous_coords
from ..geometry.magnus_series import magnus_prediction
from ..mechanics.system_config import COMPONENT_LABELS, direction_index
from ..simulation.reconstruction import group_coords, simulate_gait
from .heading_of_travel import START_BODY_FRAME, travel_heading


def displacement_report(system, gait: Gait, exact: str = "simulator", steps: int = DEFAULT_STEPS, source: str = "gait",
                        direction: str | None = None) -> dict:
    """Everything the ``displacement`` command prints, in the original body frame.

    ``exact`` is "simulator" (Drake's error-controlled integrator) or "fast"
    (the fixed-step Magnus integrator). The efficiency is the one in
    ``direction`` (default: the system's).
    """
    check_usable_gait(system, gait, source)
    samples = sample_gait(system, gait, steps, derivatives=system.config.cost_metric == "inertia")
    G, exact_coords = exact_displacement(system, gait, exact, samples)
    b = bvi(samples)
    cb = b + cone_bracket_integral(system, gait)
    direction = direction or system.direction
    k = direction_index(system.config, direction)
    out = {
        "system": system.name,
        "direction": direction,
        "exact": exact_coords.tolist(),
        "bvi": b.tolist(),
        "cbvi": cb.tolist(),
        "magnus3": magnus_prediction(system, gait, order=3).coords().tolist(),
    }
    out.update(efficiency(system, float(exact_coords[k]), samples))
    out["efficiency_cbvi"] = float(cb[k] / cost_of(system, out))
    out["frame"] = START_BODY_FRAME
    out["heading"] = travel_heading(system, exact_coords, direction)
    return out


def exact_displacement(system, gait, exact: str, samples, budget=None, stop=None):
    """The net displacement (3, 3) in the original frame and its coordinates without wrap (3,).

    ``exact``: "simulator" (Drake's error-controlled integrator, bounded by
    ``budget`` seconds and ``stop``) or "fast" (the Magnus steps of ``samples``).
    """
    if exact == "simulator":
        run = simulate_gait(system, gait, budget=budget, stop=stop)
        return run.g_final, run.coords
    return net_coords(system.group, samples)


def displacement_in(system, coords: CoordinateChange, gait, G_original, near=None) -> np.ndarray:
    """Coordinates of beta(r0)^-1 g beta(r0) for a net displacement g in the original frame.

    ``near``: g's coordinates without wrap (the new frame's net turn is the
    same turn, seen from the frame beta(r0)).
    """
    b0 = coords.beta(gait(0.0)[None])[0]
    b0inv = system.group.inverse(b0)
    if near is not None:
        near = system.group.Ad(b0inv) @ np.asarray(near, float)
    return group_coords(system, b0inv @ G_original @ b0, near)


def trajectory(system, gait, coords: CoordinateChange | None = None, steps: int = 2 * DEFAULT_STEPS):
    """Body-frame position over one cycle: phases (steps+1,), coordinates (steps+1, 3).

    In the original frame if ``coords`` is None, else in the new frame.
    """
    samples = sample_gait(system, gait, steps)
    _, path = integrate_samples(system.group, samples, return_path=True)
    phases = uniform_phases(steps, endpoint=True)
    if coords is not None:
        r = gait(phases)
        b0inv = system.group.inverse(coords.beta(gait(0.0)[None])[0])
        path = np.einsum("ij,pjk,pkl->pil", b0inv, path, coords.beta(r))
    return phases, continuous_coords(system.group, path)


def oscillation(phases, values) -> np.ndarray:
    """Half the peak-to-peak of each coordinate about steady progress to its end value, (3,)."""
    detrended = values - np.outer(phases / phases[-1], values[-1] - values[0]) - values[0]
    return 0.5 * (detrended.max(axis=0) - detrended.min(axis=0))


def optimal_displacement_report(system, gait, exact: str = "simulator", steps: int = DEFAULT_STEPS,
                                source: str = "gait", coords: CoordinateChange | None = None,
                                direction: str | None = None, budget: float | None = None, stop=None) -> dict:
    """The displacement command's keys, measured in the optimal coordinates of ``gait``.

    The efficiency is the one in ``direction`` (default: the system's). For
    SO(3) systems the report adds the phase-averaged body axis of the net
    rotation (``phase_averaged_axis``).
    """
    check_usable_gait(system, gait, source)
    coords = coords or optimize_coordinates(system, gait, source=source)
    fn = coords.connection_fn()
    samples = sample_gait(system, gait, steps, derivatives=system.config.cost_metric == "inertia")
    G, lifted = exact_displacement(system, gait, exact, samples, budget, stop)
    exact_new = displacement_in(system, coords, gait, G, lifted)
    new_samples = sample_gait(system, gait, steps, A_fn=fn)
    b = bvi(new_samples)
    cb = b + cone_bracket_integral(system, gait, A_fn=fn)
    direction = direction or system.direction
    k = direction_index(system.config, direction)
    out = {"system": system.name, "direction": direction, "exact": exact_new.tolist(),
           "bvi": b.tolist(), "cbvi": cb.tolist(),
           "magnus3": magnus_prediction(system, gait, order=3, A_fn=fn).coords().tolist()}
    # Path length and effort do not depend on the body frame.
    out.update(efficiency(system, float(exact_new[k]), samples))
    out["efficiency_cbvi"] = float(cb[k] / cost_of(system, out))
    out["coordinates_settings"] = coords.settings() if hasattr(coords, "settings") else {}
    out["frame"] = "optimal coordinates of the gait at phase 0"
    # The heading as the robot's own body frame sees it (G in the original frame), whatever the report's frame.
    out["heading"] = travel_heading(system, lifted, direction)
    if not system.planar:
        axis = phase_averaged_axis(system, gait)
        out["rotation_axis_body_mean"] = axis.tolist()
        out["rotation_axis_angle_deg"] = float(np.degrees(np.arccos(np.clip(axis[k], -1.0, 1.0))))
    return out


def phase_averaged_axis(system, gait, steps: int = 4 * DEFAULT_STEPS) -> np.ndarray:
    """Unit axis of the net rotation as the body frame sees it, averaged over the starting phase, (3,).

    Started at phase phi, one period rotates the body by g(phi)^-1 G g(phi)
    (g(t) the body's orientation from g(0) = identity, G = g(2 pi)), whose
    rotation vector is R(phi)^T log(G): the same angle about an axis that
    the body sees turn with it. Its mean over phi is the pelvis's mean view.
    """
    samples = sample_gait(system, gait, steps)
    G, path = integrate_samples(system.group, samples, return_path=True)
    omega = continuous_coords(system.group, path)[-1]  # the turn followed through the cycle
    mean = np.einsum("pji,j->i", path[:-1], omega) / steps
    return mean / np.linalg.norm(mean)


def coordinates_report(system, gait, source: str = "gait") -> dict:
    """What the ``coordinates`` command prints: beta at the samples, settings, oscillations."""
    check_usable_gait(system, gait, source)
    coords = optimize_coordinates(system, gait, source=source)
    names = list(COMPONENT_LABELS[system.config.group])
    _, r, _, length = arc_length_samples(gait, coords.rbf_count)
    phases, orig = trajectory(system, gait)
    _, new = trajectory(system, gait, coords)
    osc_orig, osc_new = oscillation(phases, orig), oscillation(phases, new)
    k = system.direction_index
    return {
        "system": system.name, "direction": system.direction, "group": system.config.group,
        "beta_coordinates": names if system.planar else "rotation vector",
        "samples": r.tolist(), "beta": coords.coords(r).tolist(),
        "settings": {**coords.settings(), "gait_length": float(length)},
        "oscillation": {
            names[i]: {"original": float(osc_orig[i]), "optimal": float(osc_new[i]), "forward": i == k}
            for i in range(3)},
    }
