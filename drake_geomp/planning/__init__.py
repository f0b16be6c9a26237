"""Motion planning to a goal pose with gait cycles, and its execution open and closed loop.

``primitives`` (the gaits a plan is made of, measured in the body frame),
``planner`` (turn-go-turn plans solved exactly in the prediction),
``plan_model`` (a plan, its predicted path and cost), ``shape_paths`` (its
shape schedule in time), ``feedback`` (running a plan in a world, and
re-planning after every cycle).
"""

from .feedback import Execution, execute, tolerance
from .plan_model import Plan, pose_error
from .planner import PlanRequest, goal_pose, plan_to, resolve_rest
from .primitives import Primitive, PrimitiveSet, anchored, load_primitives, published_sources

__all__ = ["Execution", "Plan", "PlanRequest", "Primitive", "PrimitiveSet", "anchored", "execute", "goal_pose",
           "load_primitives", "plan_to", "pose_error", "published_sources", "resolve_rest", "tolerance"]
