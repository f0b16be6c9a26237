"""A locomoting system: a Drake MultibodyPlant plus local metrics, what ``load_system`` returns.

LocomotionSystem composes three parts and delegates to them:

- system_model.SystemModel: the plant, F0, the constraint frames with
  their metrics and the shape map ``q = q_nominal + S r``, built and
  checked from a SystemConfig;
- frame_kinematics.FrameKinematics: the constraint frames' poses and
  Jacobians at shape points (two strategies);
- connection: A, dA along a velocity, the cost metric, the overconstraint
  projection, as functions of those Jacobians (planar_chain's recursions
  where they apply), and geometry's curvature of them.

Its queries pose the system's own Context, ``context``; a caller that
poses the plant itself makes its own (``create_context``, ``set_shape``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable

from ..geometry.constraint_curvature import curvature_from
from ..geometry.gait import SymmetryPair
from ..geometry.lie_groups import group_by_name
from . import connection
from .connection import ConnectionData, ConnectionStructure
from .connection_along import ConnectionAlong, along_from_full
from .frame_kinematics import FrameJacobians, FrameKinematics
from .local_metrics import PLANAR_INDICES
from .planar_chain import chain_for
from .system_config import SystemConfig, direction_index
from .system_model import SystemModel, joint_coordinates


def _of_model(name: str, doc: str) -> property:
    """A read-only attribute of the system that is the model's attribute ``name``."""
    return property(lambda self: getattr(self.model, name), doc=doc)


class LocomotionSystem:
    """A system file turned into a plant, its frames and its local metrics.

    Build once and reuse: the plant is made here, and every query of the
    system sets positions on the system's own Context ``context``.
    """

    def __init__(self, config: SystemConfig, base_dir: Optional[Path] = None, source: str = "",
                 model_text: Optional[str] = None):
        self.group = group_by_name(config.group)
        self.direction = config.direction or ("x" if config.group == "SE2" else "pitch")
        self.direction_index = direction_index(config, self.direction)
        index = {v.name: i for i, v in enumerate(config.shape)}
        # Declared symmetry of the gaits (system file key 'symmetry').
        self.symmetry_pairs = tuple(SymmetryPair(index[p.leader], index[p.follower], p.shift, p.sign)
                                    for p in config.symmetry)
        self.model = model = SystemModel(config, base_dir, source, model_text)
        self.context = model.create_context()
        self.kinematics = FrameKinematics(model)
        self.structure = ConnectionStructure(
            name=model.name, W=model.W, masks=self.kinematics.masks, moves_frame=self.kinematics.moves_frame,
            S_ext=model.S_ext, solved=connection.solved_indices(model.planar), reported=np.arange(3),
            metric_kind=model.metric_kind, cost_metric=config.cost_metric, constraint_rows=model.constraint_rows)
        self.d_solve = 3 if model.planar else 6
        self.dim = self.group.dim
        self._v_base, _, self._v_joints = joint_coordinates(model.plant)
        # Planar serial chains take O(N) recursions instead of Drake's dense Jacobians (None: the general path).
        self.planar_chain = chain_for(model)
        # What other modules build of this system once and reuse (collision and torque models, a Context of
        # their own), by name.
        self.model_cache: dict = {}

    config = _of_model("config", "The SystemConfig the system was built from.")
    source = _of_model("source", "The system file (or the system's name) errors name.")
    name = _of_model("name", "The system's name.")
    planar = _of_model("planar", "True for SE(2) systems.")
    n = _of_model("n", "The number of shape variables.")
    shape_names = _of_model("shape_names", "The shape variables' names.")
    plant = _of_model("plant", "The finalized MultibodyPlant.")
    rotors = _of_model("rotors", "The rotors of the plant (rotors.Rotor).")
    frame_F0 = _of_model("frame_F0", "F0, fixed to the body-frame body; the body frame is F = F0 Rz(body_frame_angle(r)).")
    constraint_frames = _of_model("constraint_frames", "The constraint frames in system-file order, as ConstraintFrame tuples.")
    S_q = _of_model("S_q", "(nq, n): q = q_nominal + S_q r.")
    S_v = _of_model("S_v", "(nv, n): v = S_v r_dot.")
    q_nominal = _of_model("q_nominal", "(nq,): the plant's positions at r = 0.")
    shape_lower = _of_model("shape_lower", "(n,): the shape variables' lower limits.")
    shape_upper = _of_model("shape_upper", "(n,): the shape variables' upper limits.")
    joint_ranges = _of_model("joint_ranges", "The range of every joint of the plant as the shape moves it (JointRanges).")
    W = _of_model("W", "(N, d, d): the constraint frames' local metrics.")
    metric_kind = _of_model("metric_kind", "inertial, dissipative or kinematic.")
    rotation_from_shape = _of_model("rotation_from_shape", "c (n,): the body frame turns by c . r about F0's z axis.")

    @property
    def group_name(self) -> str:
        """The position group's name: SE2 or SO3."""
        return self.config.group

    @property
    def cost_metric(self) -> str:
        """The cost metric: power, inertia or euclidean."""
        return self.config.cost_metric

    @property
    def shape_box(self):
        """(lower, upper) of the shape space one samples: the limits, +-pi for a variable without them."""
        return (np.where(np.isfinite(self.shape_lower), self.shape_lower, -np.pi),
                np.where(np.isfinite(self.shape_upper), self.shape_upper, np.pi))

    # ------------------------------------------------------ model and contexts
    def body_frame_angle(self, r):
        """phi = c . r [rad] for a shape (n,) or shapes (P, n)."""
        return self.model.body_frame_angle(r)

    def joint_positions(self, r) -> np.ndarray:
        """Plant positions ``q = q_nominal + S r`` for one shape (n,)."""
        return self.model.joint_positions(r)

    def set_shape(self, context, r) -> None:
        """Pose a Context of ``plant`` (the caller's own) at the shape r (n,), the base at the plant's origin."""
        self.model.set_shape(context, r)

    def create_context(self, r=None):
        """A new Context of ``plant`` for the caller, at the shape r (n,), or at q_nominal when r is None."""
        return self.model.create_context(r)

    def check_shape(self, r, check_limits: bool = True) -> np.ndarray:
        """Validate shape points; returns them as an array (P, n) (or (n,) in, (1, n) out)."""
        return self.model.check_shape(r, check_limits)

    def add_model_to(self, plant):
        """Add the system's model to another, not yet finalized, plant; returns the model instances."""
        return self.model.add_model_to(plant)

    def add_body_frame_to(self, plant):
        """Add F0 (same name and pose) to another, not yet finalized, plant of the same model; returns it."""
        return self.model.add_body_frame_to(plant)

    def constraint_frames_in(self, plant) -> list:
        """(body in ``plant``, X_BC the frame's fixed pose in its carrier) for each constraint frame."""
        return self.model.constraint_frames_in(plant)

    def with_config(self, config: SystemConfig) -> "LocomotionSystem":
        """The system rebuilt from a changed config, its model found where this one's was."""
        return LocomotionSystem(config, base_dir=self.model.base_dir, source=self.source,
                                model_text=self.model.model_text)

    def frame_jacobians(self, shapes, context=None) -> FrameJacobians:
        """The constraint frames' Jacobians at shapes (P, n), posing ``context`` (default: the system's)."""
        return self.kinematics.frame_jacobians(self.context if context is None else context, shapes)

    # ------------------------------------------------------------- connection
    def evaluate(self, r, derivatives: bool = True, check_limits: bool = True) -> ConnectionData:
        """A, dA/dr and the cost metric at shape points r, shape (n,) or (P, n)."""
        shapes = self.check_shape(r, check_limits)
        if self.planar_chain is not None and not derivatives:
            return connection.chain_connection_data(self.planar_chain, self.structure, shapes)
        return connection.connection_data(self.structure, self.frame_jacobians(shapes), shapes, derivatives)

    def pfaffian_conditioning(self, r, check_limits: bool = False):
        """How far shapes are from the singular set: 1 / cond(J_g^T W J_g), (P,), and its gradient in r, (P, n).

        H = J_g^T W J_g loses rank where the constraints stop determining the
        body velocity (a kinematic snake's wheel axles meeting at one point,
        a car's parallel axles); its inverse condition number
        lambda_min / lambda_max is 1 for perfectly conditioned constraints and
        0 on that set.
        """
        shapes = self.check_shape(r, check_limits)
        return connection.pfaffian_conditioning(self.structure, self.frame_jacobians(shapes))

    def evaluate_along(self, r, r_dot, check_limits: bool = True) -> ConnectionAlong:
        """A, the cost metric and their derivatives along fixed shape velocities, at shape points r (P, n).

        What the gait objective's gradient needs of dA/dr and dM/dr: the
        derivative of A(r) r_dot and of r_dot^T M(r) r_dot in r with r_dot
        held fixed. For drag and momentum metrics these come from the frame
        Jacobians in O(N m^2) work per shape point, never forming the
        (d, n, n) tensor; kinematic systems (overconstraint projection) and
        the inertia cost (which needs the whole dM/dr) contract ``evaluate``.
        """
        shapes = self.check_shape(r, check_limits)
        r_dot = np.asarray(r_dot, float).reshape(shapes.shape)
        if connection.needs_full_derivative(self.structure):
            return along_from_full(self.evaluate(shapes, derivatives=True, check_limits=False), r_dot)
        if self.planar_chain is not None:
            return connection.along_of_chain(self.planar_chain, self.structure, shapes, r_dot)
        return connection.along_of_frames(self.structure, self.frame_jacobians(shapes), shapes, r_dot)

    def connection_and_pullback(self, r, check_limits: bool = True):
        """A at shape points r (P, n), and a function taking a cotangent L (P, d, n) to the gradient (P, n).

        A batch of cotangents (o, P, d, n) gives (o, P, n), in one pass where the path allows.

        The gradient is ``sum_ij L[p, i, j] dA[p, i, j] / dr[p, b]``, what a
        reverse-mode derivative through A needs, never the (d, n, n) tensor
        but for kinematic systems (overconstraint projection).
        """
        shapes = self.check_shape(r, check_limits)
        if self.structure.kinematic:
            return connection.pullback_of_full(self.evaluate(shapes, derivatives=True, check_limits=False))
        if self.planar_chain is not None:
            return connection.pullback_of_chain(self.planar_chain, self.structure, shapes)
        return connection.pullback_of_frames(self.structure, self.frame_jacobians(shapes), shapes)

    def check_cost_metric(self, shapes, data: ConnectionData) -> None:
        """Raise ConfigError unless the cost metric is positive definite at every shape point (P, n).

        Cheap (one batched eigvalsh); run it where gaits are checked for use,
        not in optimisation loops. Kinematic and euclidean systems use the
        identity and pass.
        """
        connection.check_cost_metric(self.structure, shapes, data, self.source)

    def plant_velocities(self, r, r_dot, check_limits: bool = True, context=None) -> np.ndarray:
        """Plant generalized velocities for shape velocity r_dot at r, the body moving with xi = -A r_dot.

        Poses ``context`` (default: the system's) at ``joint_positions(r)``;
        the floating base's velocity is solved so that the body frame has
        the connection's body velocity (full spatial for SO(3)).
        """
        plant, ctx, F0 = self.plant, self.context if context is None else context, self.frame_F0
        r, r_dot = np.asarray(r, float), np.asarray(r_dot, float)
        self.set_shape(ctx, r)
        data = self.evaluate(r, derivatives=False, check_limits=check_limits)
        xi6 = np.zeros(6)
        if self.planar:
            c = self.model.rotation_from_shape
            xi6[PLANAR_INDICES] = -data.A_full[0] @ r_dot
            # F = F0 Rz(phi): the body velocity of F0 is Ad(Rz(phi)) (xi - phi_dot e_z).
            xi6[2] -= c @ r_dot
            R = RotationMatrix.MakeZRotation(r @ c).matrix()
            xi6 = np.concatenate([R @ xi6[:3], R @ xi6[3:]])  # (w, v) of F0 in F0
        else:
            xi6 = -data.A_full[0] @ r_dot
        J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, F0, np.zeros(3), plant.world_frame(), F0)
        v = self.S_v @ r_dot
        base, joints = self._v_base, self._v_joints
        v[base] = np.linalg.solve(J[:, base], xi6 - J[:, joints] @ v[joints])
        return v

    # ------------------------------------------------- one shape or a batch
    def _single_or_batch(self, r, value):
        return value[0] if np.ndim(r) == 1 else value

    def local_connection(self, r) -> np.ndarray:
        """A(r) with ``xi = -A r_dot`` in the body frame: (d, n), or (P, d, n) for r (P, n)."""
        return self._single_or_batch(r, self.evaluate(r, derivatives=False).A)

    def connection_derivative(self, r) -> np.ndarray:
        """dA/dr: (d, n, n) with ``[:, a, b] = dA[:, a]/dr_b`` (batched like local_connection)."""
        return self._single_or_batch(r, self.evaluate(r).dA)

    def metric(self, r) -> np.ndarray:
        """Cost metric (n, n): power dissipation, reduced mass matrix, or identity."""
        return self._single_or_batch(r, self.evaluate(r, derivatives=False).metric)

    def constraint_curvature(self, r) -> np.ndarray:
        """D(-A): (d, n, n), antisymmetric in the last two axes (batched like A)."""
        data = self.evaluate(r)
        return self._single_or_batch(r, curvature_from(self.group, data.A, data.dA))
