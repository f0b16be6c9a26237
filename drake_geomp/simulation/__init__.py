"""Drake diagrams that evaluate gaits: the reconstruction LeafSystem, free fall and drag-field multibody simulations."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".drag_field_simulation": ["simulate_in_drag"],
    ".free_fall_simulation": ["simulate_free_fall"],
    ".free_floating_world": ["FreeFloatingWorld", "TorqueNoise"],
    ".plan_execution": ["ModelError", "PlanarWorld"],
    ".reconstruction": ["ReconstructionSystem", "SimulationStopped", "build_diagram", "group_coords",
        "simulate_gait"],
    ".saturated_free_fall": ["TIME_STEP", "simulate_saturated"],
})
