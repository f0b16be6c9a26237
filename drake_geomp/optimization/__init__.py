"""Gait optimisation: reference gaits, objectives with analytic gradients, the MathematicalProgram rounds, interruption."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".direction_reach": ["DirectionClosed", "check_direction_open"],
    ".evaluation_log": ["EvaluationLog"],
    ".gait_family": ["GRID_STEPS", "default_steps", "follow_family", "follow_grid"],
    ".gait_library": ["embed_reduced_gait", "reference_gait", "refine_chain_gait"],
    ".gait_objectives": ["CbviEfficiency", "ExactEfficiency"],
    ".gait_optimization": ["final_result", "optimize_gait", "symmetry_parametrization", "verify_gait"],
    ".gait_options": ["CoordinateOptions", "ExecutableOptions", "GaitOptimizationOptions", "QuadratureOptions",
        "SolverOptions", "grouped_options_data"],
    ".gait_program": ["GaitRound"],
    ".interruption": ["StopRequest", "stop_on_signals"],
    ".round_constraints": ["LIMIT_MARGIN"],
    ".seeds": ["curvature_seeds"],
    ".step_goal": ["parse_step"],
})
