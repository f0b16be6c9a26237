"""The local metrics of the paper's eq. (1): one linear map per constraint frame.

A local metric W_i maps the body velocity of a constraint frame to the
physical quantity whose aggregate vanishes (momentum, drag force, or a
kinematic constraint violation). Planar metrics act on ``(v_x, v_y, omega_z)``
of the constraint frame; the spatial momentum metric acts on Drake's spatial
velocity ordering ``(w_x, w_y, w_z, v_x, v_y, v_z)``.

- momentum: the body's spatial inertia about the constraint frame origin;
- drag: ``c * diag(L, k L, k L^3 / 12)`` of a slender link of length L whose
  lateral drag is k times its longitudinal drag (defaults k = 2, c = 1);
- fluid-added momentum: the body's planar inertia plus the added mass of an
  ellipse with semi-axes a (along x) and b, ``rho * pi * diag(b^2, a^2,
  (a^2 - b^2)^2 / 8)``. The added rotational inertia is the textbook value
  ``(pi/8) rho (a^2 - b^2)^2``; the paper's table drops the pi/8.
- nonslip: ``diag(0, 1, 0)`` (no lateral velocity);
- nonslip and nonslide: ``diag(1, 1, 0)`` (no velocity at all, a rolling
  wheel's contact point).
"""

from __future__ import annotations

import numpy as np

# Indices of (v_x, v_y, omega_z) inside Drake's spatial velocity (w, v).
PLANAR_INDICES = np.array([3, 4, 2])

METRIC_KINDS = {
    "momentum": "inertial",
    "fluid_added_momentum": "inertial",
    "drag": "dissipative",
    "nonslip": "kinematic",
    "nonslip_nonslide": "kinematic",
}


def drag(length: float, drag_ratio: float = 2.0, coefficient: float = 1.0) -> np.ndarray:
    """Resistive-force drag of a slender link, shape (3, 3), planar."""
    L, k, c = float(length), float(drag_ratio), float(coefficient)
    return c * np.diag([L, k * L, k * L**3 / 12.0])


def nonslip() -> np.ndarray:
    """A wheel or skate that cannot slide sideways, shape (3, 3), planar."""
    return np.diag([0.0, 1.0, 0.0])


def nonslip_nonslide() -> np.ndarray:
    """A contact point that neither slips sideways nor slides along, (3, 3)."""
    return np.diag([1.0, 1.0, 0.0])


def planar_block(M6: np.ndarray) -> np.ndarray:
    """The (v_x, v_y, omega_z) block of a 6x6 spatial matrix, shape (3, 3)."""
    M6 = np.asarray(M6, dtype=float)
    return M6[np.ix_(PLANAR_INDICES, PLANAR_INDICES)]


def momentum(spatial_inertia_6: np.ndarray, planar: bool) -> np.ndarray:
    """Spatial inertia about the constraint frame origin, expressed in it.

    ``spatial_inertia_6`` is Drake's 6x6 matrix in (w, v) ordering. For a
    planar system the (v_x, v_y, omega_z) block is returned.
    """
    M6 = np.asarray(spatial_inertia_6, dtype=float)
    return planar_block(M6) if planar else M6


def fluid_added_momentum(
    spatial_inertia_6: np.ndarray, semi_major: float, semi_minor: float, fluid_density: float
) -> np.ndarray:
    """Planar inertia of an ellipse-shaped link plus the fluid's added mass.

    The ellipse's major axis lies along the constraint frame's x axis and the
    frame sits at the ellipse's centre. Shape (3, 3).
    """
    a, b, rho = float(semi_major), float(semi_minor), float(fluid_density)
    added = rho * np.pi * np.diag([b**2, a**2, (a**2 - b**2) ** 2 / 8.0])
    return planar_block(spatial_inertia_6) + added
