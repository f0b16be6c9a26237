"""Motion planning to a goal pose with gait cycles, and its execution open and closed loop.

``primitives`` (the gaits a plan is made of, measured in the body frame),
``planner`` (turn-go-turn plans solved exactly in the prediction),
``plan_model`` (a plan, its predicted path and cost), ``shape_paths`` (its
shape schedule in time), ``feedback`` (running a plan in a world, and
re-planning after every cycle).
"""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".feedback": ["Execution", "execute", "tolerance"],
    ".plan_model": ["Plan", "pose_error"],
    ".planner": ["PlanRequest", "goal_pose", "plan_to", "resolve_rest"],
    ".primitives": ["Primitive", "PrimitiveSet", "anchored", "load_primitives", "published_sources"],
    ".shape_paths": ["Piece", "ShapeSchedule", "Transition", "phase_shifted", "signed_scaled"],
})
