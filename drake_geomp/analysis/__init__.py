"""Reports and analyses of gaits: displacement in the original and optimal frames, principal subspaces and flux capture."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".actuator_loads": ["FreeFallDynamics"],
    ".displacement_reports": ["displacement_in", "displacement_report", "optimal_displacement_report", "oscillation",
        "trajectory"],
    ".gait_feasibility": ["check_gait", "overconstrained", "rolling_slip", "slip_text"],
    ".simulation_error": ["attributed_to", "rotation_distance", "step_halving"],
    ".heading_of_travel": ["heading_text", "travel_heading"],
    ".subspace_analysis": ["Subspace", "capture_readings", "max_plane_comparison", "principal_subspace",
        "subspace_maps", "summary"],
})
