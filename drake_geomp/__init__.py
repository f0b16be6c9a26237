"""drake_geomp: geometric motion planning of locomoting robots, built on Drake.

Conventions
-----------
- Position group G: SE(2) with coordinates (x, y, theta), or SO(3) with the
  rotation vector (exponential coordinates).
- Shape ``r`` in R^n; plant joints ``q = q_nominal + S r`` (locked and coupled
  joints included).
- Body velocity ``xi = -A(r) r_dot``; ``A`` has shape (dim G, n) and is
  expressed in the system's body frame. Reconstruction: ``g_dot = g hat(xi)``.
- Constraint curvature, for each pair i < j:
  ``D(-A)_ij = -(dA_j/dr_i - dA_i/dr_j) + [A_i, A_j]``.
- A gait is a Fourier series ``r_j(t) = a0_j + sum_k a_jk cos(k t) + b_jk sin(k t)``,
  t in [0, 2 pi).

Glossary: ``r`` shape, ``r_dot`` shape velocity, ``xi`` body velocity, ``A``
local connection, ``g`` position, ``W`` local metric, ``J_g``/``J_r`` the
constraint frames' Jacobians with respect to xi and r_dot, ``M`` the cost
metric on shape space. Drake monogram names (``X_FC``: pose of frame C in F)
are used for frames.
"""

import importlib

# The main API, imported on first use (PEP 562), so that the command line
# starts (and answers Ctrl-C during start-up) before Drake is loaded.
_EXPORTS = {
    "displacement_report": ".analysis.displacement_reports",
    "optimal_displacement_report": ".analysis.displacement_reports",
    "ConfigError": ".errors", "GaitError": ".errors", "ShapeError": ".errors",
    "SingularConnectionError": ".errors", "UserError": ".errors",
    "optimize_coordinates": ".geometry.coordinate_optimization",
    "Gait": ".geometry.gait",
    "SE2": ".geometry.lie_groups", "SO3": ".geometry.lie_groups",
    "LocomotionSystem": ".mechanics.locomotion_system",
    "load_system": ".mechanics.systems", "shipped_system_names": ".mechanics.systems",
    "reference_gait": ".optimization.gait_library",
    "GaitOptimizationOptions": ".optimization.gait_optimization", "optimize_gait": ".optimization.gait_optimization",
}


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))


__version__ = "0.1.0"

__all__ = [
    "SE2", "SO3", "LocomotionSystem", "load_system", "shipped_system_names",
    "Gait", "reference_gait", "displacement_report", "optimal_displacement_report",
    "optimize_coordinates", "optimize_gait", "GaitOptimizationOptions",
    "UserError", "ConfigError", "ShapeError", "SingularConnectionError", "GaitError",
]
