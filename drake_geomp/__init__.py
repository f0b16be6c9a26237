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

from . import lazy_exports as _lazy

# The main API, imported on first use (PEP 562), so that the command line
# starts (and answers Ctrl-C during start-up) before Drake is loaded. Each
# subpackage has its own public face (its ``__all__``).
__all__, __getattr__, __dir__ = _lazy.lazy_exports(__name__, {
    ".analysis.displacement_reports": ["displacement_report", "optimal_displacement_report"],
    ".errors": ["ConfigError", "GaitError", "ShapeError", "SingularConnectionError", "UserError"],
    ".geometry.coordinate_optimization": ["optimize_coordinates"],
    ".geometry.gait": ["Gait"],
    ".geometry.lie_groups": ["SE2", "SO3"],
    ".mechanics.locomotion_system": ["LocomotionSystem"],
    ".mechanics.systems": ["load_system", "shipped_system_names"],
    ".optimization.gait_library": ["reference_gait"],
    ".optimization.gait_optimization": ["optimize_gait"],
    ".optimization.gait_options": ["CoordinateOptions", "ExecutableOptions", "GaitOptimizationOptions",
        "QuadratureOptions", "SolverOptions"],
})

__version__ = "0.1.0"
