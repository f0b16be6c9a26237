"""Motion planning to a goal pose with gait cycles, and its execution open and closed loop.

``primitives`` (the gaits a plan is made of, measured in the body frame),
``planner`` (turn-go-turn plans solved exactly in the prediction),
``plan_model`` (a plan, its predicted path and cost), ``shape_paths`` (its
shape schedule in time), ``feedback`` (running a plan in a world, and
re-planning after every cycle).

Free-floating (SO(3)) robots: ``drift_prediction`` (the orientation over
real time along a shape schedule, with momentum drift), ``rotation_primitives``
(gaits turning about each body axis), ``rotation_planner`` (their factors
solved so the orientation at the plan's time is the goal), ``rotation_plan``
(the plan and its prediction), ``plan_limits`` (motors, joint ranges and
self-collision along the schedule), ``rotation_feedback`` (open and closed
loop).
"""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".drift_prediction": ["DRIFT_STEPS", "DriftPath", "DriftPredictor", "PathSamples", "path_samples"],
    ".feedback": ["Execution", "execute", "tolerance"],
    ".plan_limits": ["path_violations", "schedule_limits"],
    ".plan_model": ["Plan", "pose_error"],
    ".planner": ["PlanRequest", "goal_pose", "plan_to", "resolve_rest"],
    ".rotation_feedback": ["RotationExecution", "SUCCESS_DEG", "execute_rotation"],
    ".rotation_plan": ["RotationPlan", "rotation_error"],
    ".rotation_planner": ["RotationRequest", "goal_rotation", "plan_rotation", "resolve_rotation_rest"],
    ".rotation_primitives": ["AXES", "RotationPrimitive", "RotationPrimitives", "anchored_rotations",
        "load_rotation_primitives",
        "measure_rotation", "published_rotation_sources"],
    ".primitives": ["KINDS", "Primitive", "PrimitiveSet", "anchored", "load_primitives", "published_sources"],
    ".shape_paths": ["Piece", "ShapeSchedule", "Transition", "phase_shifted", "signed_scaled"],
})
