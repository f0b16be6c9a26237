"""From a URDF and a system file to the local connection: local metrics, system configs, the LocomotionSystem, shipped models."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".actuator_limits": ["with_joint_limit"],
    ".chain_models": ["chain_urdf", "swimmer_config"],
    ".collision_geometry": ["CollisionModel"],
    ".config_loading": ["load_config_text"],
    ".floating_base_dynamics": ["FreeBaseInverseDynamics"],
    ".locomotion_system": ["LocomotionSystem"],
    ".models": ["model_url", "models_dir", "systems_dir"],
    ".momentum_drift": ["drift_velocity", "initial_momentum", "locked_inertia"],
    ".system_config": ["BodyFrameConfig", "COMPONENT_LABELS", "ShapeVariableConfig", "direction_index",
        "dump_config"],
    ".systems": ["SystemSource", "cached_system", "generated_swimmer", "load_system", "resolve_system",
        "shipped_system_names"],
})
