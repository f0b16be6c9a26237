"""Mathematics of shape space, knowing nothing of plants or simulators: Lie groups, gaits, displacement integrals, coordinate changes."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".coordinate_change": ["IdentityCoordinates"],
    ".coordinate_grid_baseline": ["gait_box", "grid_for_box", "optimize_coordinates_on_grid"],
    ".coordinate_optimization": ["arc_length_samples", "default_settings", "optimize_coordinates",
        "optimize_coordinates_from_samples"],
    ".coordinate_sensitivity": ["optimal_coordinates_and_start_frame_jacobian"],
    ".displacement": ["DEFAULT_STEPS", "G3_NODES", "actuator_effort", "bvi", "cone_bracket_integral",
        "cone_curvature_integral", "efficiency", "fast_displacement", "integrate_samples", "magnus6", "net_coords",
        "path_length", "sample_gait"],
    ".gait": ["Gait", "SymmetryPair", "symmetric", "uniform_phases"],
    ".gait_parametrization": ["FourierParametrization"],
    ".lie_groups": ["SE2", "SO3"],
    ".magnus_series": ["magnus_prediction"],
})
