"""A locomoting system: a Drake MultibodyPlant plus local metrics.

Implements the paper's eqs. (2)-(4): with ``g_i = X_FC_i`` the pose of
constraint frame i in the body frame F,

    J_g^i = Ad(g_i^-1)                (body velocity xi of F -> body velocity of C_i)
    J_r^i = g_i^-1 dg_i/dr            (shape velocity -> body velocity of C_i)
    H = sum J_g^T W_i J_g,  B = sum J_g^T W_i J_r,  A = H^-1 B,  xi = -A r_dot.

J_r comes from Drake's ``CalcJacobianSpatialVelocity`` measured relative to
the body frame; g_i from ``CalcRelativeTransform``. dA/dr is exact and
analytic: for a kinematic chain the body Jacobian's columns satisfy
``dJ_m/dq_k = [J_m, J_k]`` when joint k lies after joint m on the path from F
to C_i (else 0), and ``dJ_g/dr_k = -ad(J_r,k) J_g``.

For SO(3) systems the translation of the body frame is solved too (the robot
is free; zero total spatial momentum) and only the rotation rows are reported:
the rotation part of the reconstruction does not depend on translation.

Overconstrained kinematic systems (paper appendix): the constraint
residuals at xi = -A r_dot, ``E = P^T W (J_r - J_g A)``, span the same rows
as the appendix's G (since J_g^T W (J_r - J_g A) = 0), so the feasible shape
velocities are ker(E) and ``A_feasible = A (I - E^+ E)``.
"""

from __future__ import annotations

import dataclasses as dc
import difflib
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, FixedOffsetFrame, JacobianWrtVariable

from ..errors import ConfigError, ShapeError, SingularConnectionError
from ..files.output_paths import shorten
from ..geometry.constraint_curvature import curvature_from
from ..geometry.gait import SymmetryPair
from ..geometry.lie_groups import group_by_name
from . import local_metrics
from .connection_along import ConnectionAlong, along_from_full, along_setup, along_velocity, connection_along, frame_sum
from .joint_ranges import JointRanges
from .models import add_models
from .planar_chain import chain_for
from .rotors import plant_rotors, rotor_body_name
from .spatial_algebra import Ad6_inverse, bracket6_columns, bracket6_pairs
from .system_config import ConstraintFrameConfig, SystemConfig, direction_index

# H = J_g^T W J_g with a condition number above this is treated as singular:
# A would carry fewer than ~4 significant digits.
SINGULAR_CONDITION = 1e12
# Relative singular-value cut for the rank of the overconstrained residual E.
RANK_TOLERANCE = 1e-9
# Shapes may exceed their limits by this much (rounding in saved gaits).
LIMIT_SLACK = 1e-9
# The cost metric M = D - B^T A must be positive definite: its smallest
# eigenvalue above this fraction of trace(D), the metric of the joints alone.
# Shipped systems sit at 1e-5 or more; a body that no constraint holds (a
# single drag frame) or a drag frame without lateral drag gives 1e-16 or less.
METRIC_DEFINITE = 1e-10


def _rounded(r) -> list:
    """A shape point for messages: 6 decimals (huge values as they are; rounding them overflows)."""
    r = np.asarray(r, float)
    return np.where(np.abs(r) < 1e15, np.round(r, 6), r).tolist()


def joint_coordinates(plant):
    """Indices of the floating bases' and the joints' coordinates of a finalized plant.

    Returns (v_base, q_joints, v_joints): velocity indices of every floating
    base body, and the position and velocity indices of everything else.
    """
    q_base, v_base = [], []
    for index in sorted(plant.GetFloatingBaseBodies(), key=int):
        body = plant.get_body(index)
        q_base.extend(range(body.floating_positions_start(), body.floating_positions_start() + 7))
        v_base.extend(range(body.floating_velocities_start_in_v(), body.floating_velocities_start_in_v() + 6))
    q_joints = np.setdiff1d(np.arange(plant.num_positions()), q_base)
    v_joints = np.setdiff1d(np.arange(plant.num_velocities()), v_base)
    return np.array(v_base, int), q_joints, v_joints


class ConstraintFrame(NamedTuple):
    """A constraint frame C of the plant: its config, the body whose material point it follows, its carrier, C."""

    config: object  # system_config.ConstraintFrameConfig
    body: object  # RigidBody
    carrier: object  # RigidBody
    frame: object  # FixedOffsetFrame on the carrier


@dc.dataclass
class ConnectionData:
    """Local connection and friends at P shape points.

    Shapes: ``A`` (P, d, n) with ``xi = -A r_dot``; ``dA`` (P, d, n, n) with
    ``dA[p, :, a, b] = d A[:, a] / d r_b``; ``metric`` (P, n, n) the cost
    metric; ``dmetric`` (P, n, n, n) with the derivative index last. d is dim G.
    ``A_full`` keeps the translation rows of SO(3) systems (P, 6, n).
    """

    A: np.ndarray
    dA: Optional[np.ndarray]
    metric: np.ndarray
    dmetric: Optional[np.ndarray]
    A_full: np.ndarray
    feasible_projector: Optional[np.ndarray] = None
    # trace(D) (P,), D = J_r^T W J_r the metric before the body's motion is
    # eliminated: the scale the cost metric's eigenvalues are measured on.
    metric_scale: Optional[np.ndarray] = None


class LocomotionSystem:
    """A system file turned into a plant, its frames and its local metrics.

    Build once and reuse: the plant and its context are made here, and every
    query sets positions on the same context.
    """

    def __init__(self, config: SystemConfig, base_dir: Optional[Path] = None, source: str = "",
                 model_text: Optional[str] = None):
        self.config = config
        self.source = source or config.name
        self.name = config.name
        self.group = group_by_name(config.group)
        self.planar = config.group == "SE2"
        self.n = len(config.shape)
        self.shape_names = [v.name for v in config.shape]
        self.direction = config.direction or ("x" if self.planar else "pitch")
        self.direction_index = direction_index(config, self.direction)
        index = {name: i for i, name in enumerate(self.shape_names)}
        # Declared symmetry of the gaits (system file key 'symmetry').
        self.symmetry_pairs = tuple(SymmetryPair(index[p.leader], index[p.follower], p.shift, p.sign)
                                    for p in config.symmetry)

        # Where the model comes from, for every other plant built of it (simulations, collision queries).
        self._model_base_dir, self._model_text = base_dir, model_text
        plant = MultibodyPlant(0.0)
        try:
            add_models(plant, config.urdf, base_dir, text=model_text, rotor_inertia=config.rotor_inertia)
        except FileNotFoundError as e:
            raise ConfigError(f"{self.source}: key 'urdf': file {e} does not exist; fix the path (relative paths are relative to the system file)") from None
        except RuntimeError as e:
            first = str(e).strip().splitlines()[0] if str(e).strip() else repr(e)
            raise ConfigError(f"{self.source}: key 'urdf': {config.urdf} does not parse: {first}") from None

        self._body_frame_cfg = config.body_frame
        carrier = self._body(plant, config.body_frame.body, "body_frame.body")
        self._F0 = plant.AddFrame(FixedOffsetFrame(
            "geomp_body_frame", carrier.body_frame(), self._pose(config.body_frame.xyz, config.body_frame.rpy)))
        self._frames = []
        for i, fc in enumerate(config.constraint_frames):
            key = f"constraint_frames[{i}]"
            moving = self._body(plant, fc.body, f"{key}.body")
            carrier_body = self._body(plant, fc.attached_to, f"{key}.attached_to") if fc.attached_to else moving
            frame = plant.AddFrame(FixedOffsetFrame(
                f"geomp_constraint_{i}", carrier_body.body_frame(), self._pose(fc.xyz, fc.rpy)))
            self._frames.append(ConstraintFrame(fc, moving, carrier_body, frame))
        self.rotors = plant_rotors(plant)
        self._add_rotor_frames(plant)
        try:
            plant.Finalize()
        except RuntimeError as e:  # what check_urdf does not foresee: Drake's reason, in one line, with the file
            first = str(e).strip().splitlines()[0] if str(e).strip() else repr(e)
            raise ConfigError(f"{self.source}: key 'urdf': Drake cannot build a plant from {config.urdf}: "
                              f"{shorten(first)}; fix the model there") from None
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self._build_shape_map()
        self._build_paths()
        self._build_metrics()
        self._v_base, _, self._v_joints = joint_coordinates(plant)
        # Planar serial chains take O(N) recursions instead of Drake's dense Jacobians (None: the general path).
        self.planar_chain = chain_for(self)

    def _add_rotor_frames(self, plant):
        """A momentum constraint frame on each rotor body (``rotors``): the rotor is a body like a link."""
        if not self.config.rotor_inertia:
            return
        if not self.rotors:
            self._fail("rotor_inertia", f"is true but {self.config.urdf} declares no rotor inertia; give each motor's "
                       "<transmission> <actuator> a <drake:rotor_inertia value=...> and <drake:gear_ratio value=...>, "
                       "or set rotor_inertia: false")
        if any(fc.metric not in ("momentum", "fluid_added_momentum") for fc in self.config.constraint_frames):
            self._fail("rotor_inertia", "is true, but rotors only enter inertial systems (momentum metrics); set it false")
        for rotor in self.rotors:
            body = plant.GetBodyByName(rotor_body_name(rotor.joint))
            fc = ConstraintFrameConfig(name=body.name(), body=body.name(), metric="momentum")
            frame = plant.AddFrame(FixedOffsetFrame(f"geomp_{body.name()}", body.body_frame(), RigidTransform()))
            self._frames.append(ConstraintFrame(fc, body, body, frame))

    # ----------------------------------------------------------------- frames
    @property
    def frame_F0(self):
        """F0, fixed to the body-frame body; the body frame is F = F0 Rz(body_frame_angle(r))."""
        return self._F0

    @property
    def constraint_frames(self) -> tuple:
        """The constraint frames in system-file order, as ConstraintFrame tuples."""
        return tuple(self._frames)

    @property
    def rotation_from_shape(self) -> np.ndarray:
        """c (n,): the body frame turns by c . r about F0's z axis (zero when the file declares none)."""
        return self._rotation_coeff.copy()

    def body_frame_angle(self, r):
        """phi = c . r [rad] for a shape (n,) or shapes (P, n)."""
        return np.asarray(r) @ self._rotation_coeff

    def add_model_to(self, plant):
        """Add the system's model to another, not yet finalized, plant: the same file (a relative path taken
        from the system file's folder) or the same generated text; returns the model instances."""
        return add_models(plant, self.config.urdf, self._model_base_dir, text=self._model_text,
                          rotor_inertia=self.config.rotor_inertia)

    def with_config(self, config: SystemConfig) -> "LocomotionSystem":
        """The system rebuilt from a changed config, its model found where this one's was."""
        return LocomotionSystem(config, base_dir=self._model_base_dir, source=self.source, model_text=self._model_text)

    def add_body_frame_to(self, plant):
        """Add F0 (same name and pose) to another, not yet finalized, plant of the same model; returns it."""
        carrier = plant.GetBodyByName(self._F0.body().name())
        return plant.AddFrame(FixedOffsetFrame(self._F0.name(), carrier.body_frame(), self._F0.GetFixedPoseInBodyFrame()))

    def constraint_frames_in(self, plant) -> list:
        """(body in ``plant``, X_BC the frame's fixed pose in its carrier) for each constraint frame."""
        return [(plant.GetBodyByName(cf.body.name()), cf.frame.GetFixedPoseInBodyFrame()) for cf in self._frames]

    # ------------------------------------------------------------------ setup
    def _fail(self, key, what):
        raise ConfigError(f"{self.source}: key {key!r}: {what}")

    @staticmethod
    def _pose(xyz, rpy):
        return RigidTransform(RollPitchYaw(np.asarray(rpy, float)), np.asarray(xyz, float))

    def _body(self, plant, name, key):
        if not plant.HasBodyNamed(name):
            names = self._all_body_names(plant)
            close = difflib.get_close_matches(name, names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f"; bodies are {names}"
            self._fail(key, f"the URDF has no link named {name!r}{hint}")
        return plant.GetBodyByName(name)

    @staticmethod
    def _all_body_names(plant):
        return [plant.get_body(BodyIndex(i)).name() for i in range(1, plant.num_bodies())]

    def _build_shape_map(self):
        plant, cfg = self.plant, self.config
        nq, nv = plant.num_positions(), plant.num_velocities()
        joint_names = [plant.get_joint(j).name() for j in plant.GetJointIndices()]
        active = []  # joints driven by some shape variable, in first-seen order
        self.S_q = np.zeros((nq, self.n))
        self.S_v = np.zeros((nv, self.n))
        lower, upper = [], []
        for k, var in enumerate(cfg.shape):
            for jname, gain in var.joints.items():
                if not plant.HasJointNamed(jname):
                    close = difflib.get_close_matches(jname, joint_names, n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    self._fail(f"shape[{k}].joints", f"the URDF has no joint named {jname!r}{hint}")
                joint = plant.GetJointByName(jname)
                if joint.num_positions() != 1 or joint.num_velocities() != 1:
                    self._fail(f"shape[{k}].joints", f"joint {jname!r} has {joint.num_positions()} positions; shape variables drive 1-DOF (revolute or prismatic) joints")
                self.S_q[joint.position_start(), k] += gain
                self.S_v[joint.velocity_start(), k] += gain
                if joint not in active:
                    active.append(joint)
            primary = plant.GetJointByName(next(iter(var.joints)))
            if var.limits:
                lo, hi = var.limits
            else:
                lo, hi = primary.position_lower_limits()[0], primary.position_upper_limits()[0]
            lower.append(lo)
            upper.append(hi)
        self.shape_lower = np.array(lower, float)
        self.shape_upper = np.array(upper, float)
        # A rotor turns at N times its motor's joint, whatever drives that joint.
        rotor_joints = [(plant.GetJointByName(r.joint_name), plant.GetJointByName(r.joint), r.gear_ratio)
                        for r in self.rotors]
        for rotor, motor, N in rotor_joints:
            self.S_q[rotor.position_start()] = N * self.S_q[motor.position_start()]
            self.S_v[rotor.velocity_start()] = N * self.S_v[motor.velocity_start()]
            if self.S_v[rotor.velocity_start()].any():
                active.append(rotor)
        self._active_joints = active
        self._active_v = np.array([j.velocity_start() for j in active], int)
        # S restricted to active dofs, plus one virtual row for the body
        # frame's shape-dependent rotation (zero when there is none).
        c = np.asarray(cfg.body_frame.rotation_from_shape or np.zeros(self.n), float)
        self._rotation_coeff = c
        self._S_ext = np.vstack([self.S_v[self._active_v], c[None, :]])

        q0 = plant.GetDefaultPositions().copy()
        for jname, value in cfg.nominal_joint_positions.items():
            if not plant.HasJointNamed(jname):
                close = difflib.get_close_matches(jname, joint_names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                self._fail("nominal_joint_positions", f"the URDF has no joint named {jname!r}{hint}")
            joint = plant.GetJointByName(jname)
            if joint.num_positions() != 1:
                self._fail("nominal_joint_positions", f"joint {jname!r} is not a 1-DOF joint")
            q0[joint.position_start()] = value
        for rotor, motor, N in rotor_joints:
            q0[rotor.position_start()] = N * q0[motor.position_start()]
        self.q_nominal = q0
        # The range of every joint of the plant, driven, coupled or locked, as the shape moves it.
        self.joint_ranges = JointRanges(plant, self.S_q, q0, [var.joints for var in cfg.shape])
        locked = self.joint_ranges.locked_outside()
        if locked is not None:
            key = "nominal_joint_positions" if locked.name in cfg.nominal_joint_positions else "shape"
            self._fail(key, f"joint {locked.name!r} is locked at {locked.offset:.6g} {locked.unit}, outside its URDF "
                            f"limits [{locked.lower:.6g}, {locked.upper:.6g}]; give it a nominal position inside "
                            "them (or drive it by a shape variable)")

    def _parent_map(self):
        parent = {}
        for ji in self.plant.GetJointIndices():
            joint = self.plant.get_joint(ji)
            parent[int(joint.child_body().index())] = (joint, int(joint.parent_body().index()))
        return parent

    def _path_joints(self, parent, from_body, to_body):
        """Joints on the tree path from ``from_body`` to ``to_body``, in order."""
        def chain(b):
            out = [b]
            while b in parent:
                b = parent[b][1]
                out.append(b)
            return out
        up, down = chain(from_body), chain(to_body)
        common = next(b for b in up if b in set(down))
        joints_up = [parent[b][0] for b in up[: up.index(common)]]
        joints_down = [parent[b][0] for b in down[: down.index(common)]][::-1]
        return joints_up + joints_down

    def _build_paths(self):
        parent = self._parent_map()
        f0_body = int(self._F0.body().index())
        m = len(self._active_joints)
        self._masks, self._moves_frame = [], []
        for i, (fc, moving, carrier, frame) in enumerate(self._frames):
            path = self._path_joints(parent, f0_body, int(carrier.index()))
            order = np.full(m + 1, -1)
            order[m] = 0  # the virtual body-frame rotation comes first
            for pos, joint in enumerate(path):
                if joint in self._active_joints:
                    order[self._active_joints.index(joint)] = pos + 1
            if moving.index() != carrier.index():
                joint, par = parent.get(int(moving.index()), (None, None))
                if par != int(carrier.index()):
                    self._fail(f"constraint_frames[{i}].attached_to", f"body {moving.name()!r} must be a direct child of {carrier.name()!r}")
            mask = (order[:, None] >= 0) & (order[None, :] > order[:, None])
            self._masks.append(mask)
            self._moves_frame.append(order >= 0)
        self._masks = np.array(self._masks, float)  # (N, m+1, m+1)
        self._choose_path_representatives()
        # Dofs that move the constraint frame itself (not only its material
        # point: a wheel's spin moves the contact point, not the contact frame).
        self._moves_frame = np.array(self._moves_frame, float)  # (N, m+1)

    def _choose_path_representatives(self):
        """Bodies whose Jacobians about F0's origin hold every frame's joint twists (a chain: its two ends).

        The twist of a joint in F0, as the velocity of the point at F0's
        origin, is the same for every body beyond it: one Jacobian per
        representative body gives the columns of every frame on its path.
        None when a frame follows a material point of another body (wheels).
        """
        self._representatives = None
        if not all(self._moving_is_carrier_of(i) for i in range(len(self._frames))):
            return
        paths = self._masks[:, -1, :-1] > 0  # (N, m): the joints on each frame's path
        order = np.argsort(-paths.sum(axis=1), kind="stable")
        reps, rep_of = [], np.empty(len(paths), int)
        for i in order:
            for j, rep in enumerate(reps):
                if not (paths[i] & ~paths[rep]).any():
                    rep_of[i] = j
                    break
            else:
                rep_of[i] = len(reps)
                reps.append(i)
        self._representatives = ([self._frames[i][2] for i in reps], rep_of, paths.astype(float))

    def _moving_is_carrier_of(self, i):
        _, moving, carrier, _ = self._frames[i]
        return moving.index() == carrier.index()

    def _build_metrics(self):
        plant, ctx = self.plant, self.context
        plant.SetPositions(ctx, self.q_nominal)
        metrics, kinds = [], []
        for fc, moving, carrier, frame in self._frames:
            M_BBo_B = moving.CalcSpatialInertiaInBodyFrame(ctx)
            X_BC = plant.CalcRelativeTransform(ctx, moving.body_frame(), frame)
            M6 = M_BBo_B.Shift(X_BC.translation()).ReExpress(X_BC.rotation().inverse()).CopyToFullMatrix6()
            if fc.metric == "momentum":
                W = local_metrics.momentum(M6, self.planar)
            elif fc.metric == "fluid_added_momentum":
                W = local_metrics.fluid_added_momentum(M6, fc.semi_major, fc.semi_minor, fc.fluid_density)
            elif fc.metric == "drag":
                W = local_metrics.drag(fc.length, fc.drag_ratio, fc.drag_coefficient)
            elif fc.metric == "nonslip":
                W = local_metrics.nonslip()
            else:
                W = local_metrics.nonslip_nonslide()
            kind = local_metrics.METRIC_KINDS[fc.metric]
            if kind != "kinematic" and not np.linalg.eigvalsh(W)[0] > METRIC_DEFINITE * max(np.trace(W), 0.0):
                key = f"constraint_frames[{len(metrics)}]"
                what = ("drag_ratio and drag_coefficient must be > 0" if fc.metric == "drag"
                        else f"body {fc.body!r} needs positive mass and rotational inertia in the URDF")
                self._fail(f"{key}.metric", f"the {fc.metric} metric {np.round(W, 6).tolist()} is not positive definite; {what}")
            metrics.append(W)
            kinds.append(kind)
        self.W = np.array(metrics)
        self.metric_kind = kinds[0]
        self.d_solve = 3 if self.planar else 6
        self.dim = self.group.dim
        # Rows of the solved body velocity that are reported (SO(3): rotation).
        self._report_rows = np.arange(3)
        # Constraint rows P_i^T W_i of kinematic metrics (for overconstraint).
        if self.metric_kind == "kinematic":
            rows = []
            for W in self.W:
                evals, evecs = np.linalg.eigh(W)
                keep = evals > 1e-12
                rows.append((evecs[:, keep] * evals[keep]).T)
            self._constraint_rows = rows
        self._moving_is_carrier = [moving.index() == carrier.index() for _, moving, carrier, _ in self._frames]

    # ----------------------------------------------------------------- shapes
    def joint_positions(self, r) -> np.ndarray:
        """Plant positions ``q = q_nominal + S r`` for one shape (n,)."""
        return self.q_nominal + self.S_q @ np.asarray(r, float)

    def check_shape(self, r, check_limits: bool = True) -> np.ndarray:
        """Validate shape points; returns them as an array (P, n) (or (n,) in, (1, n) out)."""
        try:
            arr = np.array(r, dtype=float)
        except (TypeError, ValueError):
            raise ShapeError(f"{self.name}: the shape {r!r} is not a list of numbers") from None
        if arr.ndim == 1:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] != self.n:
            got = arr.shape[-1] if arr.ndim >= 1 else 0
            raise ShapeError(
                f"{self.name}: a shape needs {self.n} values ({', '.join(self.shape_names)}), got {got}")
        bad = ~np.isfinite(arr)
        if bad.any():
            p, k = np.argwhere(bad)[0]
            raise ShapeError(f"{self.name}: shape variable {self.shape_names[k]!r} is {arr[p, k]} at shape point {arr[p].tolist()}; give finite numbers")
        if check_limits:
            self._check_limits(arr)
        return arr

    def _check_limits(self, arr):
        low = arr < self.shape_lower - LIMIT_SLACK
        high = arr > self.shape_upper + LIMIT_SLACK
        if low.any() or high.any():
            p, k = np.argwhere(low | high)[0]
            raise ShapeError(
                f"{self.name}: shape variable {self.shape_names[k]!r} = {arr[p, k]:.6g} is outside its limits "
                f"[{self.shape_lower[k]:.6g}, {self.shape_upper[k]:.6g}] at shape point {_rounded(arr[p])}; "
                "move the shape (or gait) inside the limits")
        outside = self.joint_ranges.excess(arr) > LIMIT_SLACK
        if outside.any():
            p, col = np.argwhere(outside)[0]
            joint = self.joint_ranges.joints[col]
            q = self.joint_ranges.positions(arr[p])[0, col]
            raise ShapeError(
                f"{self.name}: joint {joint.name!r} ({joint.kind}) = {q:.6g} is outside its URDF limits "
                f"[{joint.lower:.6g}, {joint.upper:.6g}] at shape point {_rounded(arr[p])}; move the shape inside the limits")

    # ------------------------------------------------------------- kinematics
    def _kinematics(self, shapes):
        """Relative poses X_F0C (P, N, 4, 4) and joint body Jacobians (P, N, 6, m)."""
        if self._representatives is not None:
            return self._kinematics_by_twists(shapes)
        return self._kinematics_frame_by_frame(shapes)

    def _kinematics_by_twists(self, shapes):
        """As ``_kinematics``: the body poses in one port evaluation, the twists from the representatives.

        J_C = Ad(X_F0C^-1) (T restricted to C's path), T the joints' twists in
        F0 about its origin.
        """
        plant, ctx, F0 = self.plant, self.context, self._F0
        bodies, rep_of, paths = self._representatives
        P, N, m = len(shapes), len(self._frames), len(self._active_joints)
        poses = plant.get_body_poses_output_port()
        body_index = [int(carrier.index()) for _, _, carrier, _ in self._frames]
        X_BC = np.array([frame.GetFixedPoseInBodyFrame().GetAsMatrix4() for _, _, _, frame in self._frames])
        f0_body = int(F0.body().index())
        X_BF0 = F0.GetFixedPoseInBodyFrame().GetAsMatrix4()
        X_WB = np.empty((P, N + 1, 4, 4))
        T = np.empty((P, len(bodies), 6, m))
        kV, av = JacobianWrtVariable.kV, self._active_v
        for p, r in enumerate(shapes):
            plant.SetPositions(ctx, self.joint_positions(r))
            X_W = poses.Eval(ctx)
            for i, b in enumerate(body_index):
                X_WB[p, i] = X_W[b].GetAsMatrix4()
            X_WB[p, N] = X_W[f0_body].GetAsMatrix4()
            for j, body in enumerate(bodies):
                p_BF0 = plant.CalcRelativeTransform(ctx, body.body_frame(), F0).translation()
                T[p, j] = plant.CalcJacobianSpatialVelocity(ctx, kV, body.body_frame(), p_BF0, F0, F0)[:, av]
        X_WF0 = X_WB[:, N] @ X_BF0
        X = np.linalg.inv(X_WF0)[:, None] @ X_WB[:, :N] @ X_BC[None]  # X_F0C (P, N, 4, 4)
        J = Ad6_inverse(X) @ (T[:, rep_of] * paths[None, :, None, :])
        return X, J

    def _kinematics_frame_by_frame(self, shapes):
        """As ``_kinematics``, one Drake query per frame and shape point."""
        plant, ctx, F0 = self.plant, self.context, self._F0
        P, N, m = len(shapes), len(self._frames), len(self._active_joints)
        X = np.empty((P, N, 4, 4))
        J = np.empty((P, N, 6, m))
        zero = np.zeros(3)
        kV = JacobianWrtVariable.kV
        av = self._active_v
        for p, r in enumerate(shapes):
            plant.SetPositions(ctx, self.joint_positions(r))
            for i, (fc, moving, carrier, frame) in enumerate(self._frames):
                X[p, i] = plant.CalcRelativeTransform(ctx, F0, frame).GetAsMatrix4()
                if self._moving_is_carrier[i]:
                    Ji = plant.CalcJacobianSpatialVelocity(ctx, kV, frame, zero, F0, frame)
                else:
                    p_BC = plant.CalcRelativeTransform(ctx, moving.body_frame(), frame).translation()
                    Ji = plant.CalcJacobianSpatialVelocity(ctx, kV, moving.body_frame(), p_BC, F0, frame)
                J[p, i] = Ji[:, av]
        return X, J

    def _frame_jacobians(self, shapes):
        """Jq_ext (P, N, 6, m+1), J_g (P, N, 6, 6) and J_r (P, N, 6, n) of every constraint frame.

        Jq_ext: the frame's body Jacobian in the active joints' velocities
        plus the virtual rotation of F about F0; J_r = Jq_ext S_ext, the
        frame's velocity per unit shape velocity; J_g = Ad(X_FC^-1), per unit
        body velocity of F.
        """
        P = len(shapes)
        X_F0C, Jq = self._kinematics(shapes)
        phi = shapes @ self._rotation_coeff  # (P,)
        # X_FC = Rz(-phi) X_F0C, batched over the P shapes (MakeZRotation takes one angle).
        Rz = np.zeros((P, 4, 4))
        c, s = np.cos(phi), np.sin(phi)
        Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1] = c, s, -s, c
        Rz[:, 2, 2] = Rz[:, 3, 3] = 1.0
        X_FC = np.einsum("pij,pnjk->pnik", Rz, X_F0C)
        e_z = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
        J_virtual = np.einsum("pnij,j->pni", Ad6_inverse(X_F0C), e_z)
        Jq_ext = np.concatenate([Jq, J_virtual[..., None]], axis=-1)  # (P, N, 6, m+1)
        return Jq_ext, Ad6_inverse(X_FC), Jq_ext @ self._S_ext

    @property
    def _solved_indices(self):
        """The rows of se(3) the connection is solved in (SE(2): w_z, v_x, v_y)."""
        return local_metrics.PLANAR_INDICES if self.planar else np.arange(6)

    def evaluate(self, r, derivatives: bool = True, check_limits: bool = True) -> ConnectionData:
        """A, dA/dr and the cost metric at shape points r, shape (n,) or (P, n)."""
        shapes = self.check_shape(r, check_limits)
        P, n = shapes.shape
        if self.planar_chain is not None and not derivatives:
            return self._evaluate_chain(shapes)
        Jq_ext, Jg6, Jr6 = self._frame_jacobians(shapes)

        idx = self._solved_indices
        Jg = Jg6[..., idx[:, None], idx[None, :]]
        Jr = Jr6[..., idx, :]
        W = self.W
        WJg, WJr = W[None] @ Jg, W[None] @ Jr
        H = frame_sum(Jg, WJg)
        B = frame_sum(Jg, WJr)
        self._check_conditioning(H, shapes)
        A_full = np.linalg.solve(H, B)
        D = frame_sum(Jr, WJr)

        dA_full = dB = dD = dJg = dJr = None
        if derivatives:
            dJq = bracket6_pairs(Jq_ext) * self._masks[None, :, None, :, :]  # [J_m, J_k] (P, N, 6, m+1, m+1)
            # dJr6[..., a, b] = sum_mk S_ma S_kb dJq[..., m, k], as two matrix products.
            dJr6 = np.swapaxes(np.swapaxes(dJq @ self._S_ext, -1, -2) @ self._S_ext, -1, -2)
            # g_i changes only through the dofs that move the frame itself.
            Jr6_frame = (Jq_ext * self._moves_frame[None, :, None, :]) @ self._S_ext
            # dJg/dr_b = -ad(J_r,b) J_g, column by column of J_g.
            dJg6 = -bracket6_columns(Jr6_frame, Jg6)
            dJg = dJg6[..., idx[:, None], idx[None, :]]  # (P, N, n, d, d)
            dJr = dJr6[:, :, idx]  # (P, N, d, n, n)
            dH = np.einsum("pnbji,njk,pnkl->pbil", dJg, W, Jg, optimize=True)
            dH = dH + np.swapaxes(dH, -1, -2)
            dB = np.einsum("pnbji,njk,pnkl->pbil", dJg, W, Jr, optimize=True) + np.einsum("pnji,njk,pnklb->pbil", Jg, W, dJr, optimize=True)
            rhs = dB - np.einsum("pbij,pjk->pbik", dH, A_full)
            dA_b = np.linalg.solve(H[:, None], rhs)  # (P, n_b, d, n)
            dA_full = np.moveaxis(dA_b, 1, -1)  # (P, d, n, n_b)
            dD = np.einsum("pnjib,njk,pnkl->pbil", dJr, W, Jr, optimize=True)
            dD = dD + np.swapaxes(dD, -1, -2)

        projector = None
        A_use, dA_use = A_full, dA_full
        if self.metric_kind == "kinematic":
            A_use, dA_use, projector = self._project_feasible(Jg, Jr, A_full, dJg, dJr, dA_full)

        # Cost metric M = D - B^T A (power or reduced mass matrix).
        if self.config.cost_metric == "euclidean" or self.metric_kind == "kinematic":
            metric = np.broadcast_to(np.eye(n), (P, n, n)).copy()
            dmetric = np.zeros((P, n, n, n)) if derivatives else None
        else:
            metric = D - np.einsum("pji,pjk->pik", B, A_full)
            metric = 0.5 * (metric + np.swapaxes(metric, -1, -2))
            dmetric = None
            if derivatives:
                dM = dD - np.einsum("pbji,pjk->pbik", dB, A_full) - np.einsum("pji,pjkb->pbik", B, dA_full)
                dM = 0.5 * (dM + np.swapaxes(dM, -1, -2))
                dmetric = np.moveaxis(dM, 1, -1)

        rows = self._report_rows
        return ConnectionData(
            A=A_use[:, rows], dA=None if dA_use is None else dA_use[:, rows],
            metric=metric, dmetric=dmetric, A_full=A_full, feasible_projector=projector,
            metric_scale=np.trace(D, axis1=-2, axis2=-1))

    def _evaluate_chain(self, shapes) -> ConnectionData:
        chain = self.planar_chain
        kin = chain.kinematics(shapes)
        self._check_conditioning(kin.H, shapes)
        A, B, Bq = chain.connection(kin)
        metric, scale = chain.metric(kin, B, A, Bq)
        if self.config.cost_metric == "euclidean":
            metric = np.broadcast_to(np.eye(self.n), metric.shape).copy()
        return ConnectionData(A=A, dA=None, metric=metric, dmetric=None, A_full=A, metric_scale=scale)

    @property
    def shape_box(self):
        """(lower, upper) of the shape space one samples: the limits, +-pi for a variable without them."""
        return (np.where(np.isfinite(self.shape_lower), self.shape_lower, -np.pi),
                np.where(np.isfinite(self.shape_upper), self.shape_upper, np.pi))

    def pfaffian_conditioning(self, r, check_limits: bool = False):
        """How far shapes are from the singular set: 1 / cond(J_g^T W J_g), (P,), and its gradient in r, (P, n).

        H = J_g^T W J_g loses rank where the constraints stop determining the
        body velocity (a kinematic snake's wheel axles meeting at one point,
        a car's parallel axles); its inverse condition number
        lambda_min / lambda_max is 1 for perfectly conditioned constraints and
        0 on that set. The gradient follows from dH/dr by first-order
        eigenvalue perturbation (dlambda = v^T dH v).
        """
        shapes = self.check_shape(r, check_limits)
        Jq_ext, Jg6, Jr6 = self._frame_jacobians(shapes)
        idx = self._solved_indices
        Jg = Jg6[..., idx[:, None], idx[None, :]]
        H = frame_sum(Jg, self.W[None] @ Jg)
        Jr6_frame = (Jq_ext * self._moves_frame[None, :, None, :]) @ self._S_ext
        dJg = (-bracket6_columns(Jr6_frame, Jg6))[..., idx[:, None], idx[None, :]]
        dH = np.einsum("pnbji,njk,pnkl->pbil", dJg, self.W, Jg, optimize=True)
        dH = dH + np.swapaxes(dH, -1, -2)  # (P, n_b, d, d)
        lam, V = np.linalg.eigh(H)
        lo, hi = lam[:, 0], lam[:, -1]
        v_lo, v_hi = V[:, :, 0], V[:, :, -1]
        d_lo = np.einsum("pi,pbij,pj->pb", v_lo, dH, v_lo)
        d_hi = np.einsum("pi,pbij,pj->pb", v_hi, dH, v_hi)
        ratio = lo / hi
        return ratio, d_lo / hi[:, None] - (lo / hi**2)[:, None] * d_hi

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
        if self.metric_kind == "kinematic" or self.config.cost_metric == "inertia":
            return along_from_full(self.evaluate(shapes, derivatives=True, check_limits=False), r_dot)
        if self.planar_chain is not None:
            kin = self.planar_chain.kinematics(shapes)
            self._check_conditioning(kin.H, shapes)
            along = self.planar_chain.along(kin, r_dot, with_metric=self.config.cost_metric != "euclidean")
            return dc.replace(along, H=None)
        Jq_ext, Jg6, Jr6 = self._frame_jacobians(shapes)
        along = connection_along(Jq_ext, Jg6, Jr6, self.W, self._masks, self._moves_frame, self._S_ext,
                                 self._solved_indices, r_dot, with_metric=self.config.cost_metric != "euclidean")
        self._check_conditioning(along.H, shapes)
        rows = self._report_rows
        return dc.replace(along, A=along.A[:, rows], dA_along=along.dA_along[:, rows], H=None)

    def connection_and_pullback(self, r, check_limits: bool = True):
        """A at shape points r (P, n), and a function taking a cotangent L (P, d, n) to the gradient (P, n).

        The gradient is ``sum_ij L[p, i, j] dA[p, i, j] / dr[p, b]``, what a
        reverse-mode derivative through A needs: one ``connection_along`` per
        row of A (with that row of L as the velocity) on the frame Jacobians
        computed here once, never the (d, n, n) tensor. Kinematic systems
        (overconstraint projection) contract the full derivative.
        """
        shapes = self.check_shape(r, check_limits)
        if self.metric_kind == "kinematic":
            data = self.evaluate(shapes, derivatives=True, check_limits=False)
            return data.A, lambda L: np.einsum("pij,pijb->pb", L, data.dA)
        if self.planar_chain is not None:
            chain, kin = self.planar_chain, self.planar_chain.kinematics(shapes)
            self._check_conditioning(kin.H, shapes)
            return chain.connection(kin)[0], lambda L: chain.pullback(kin, L)
        setup = along_setup(*self._frame_jacobians(shapes), self.W, self._masks, self._moves_frame, self._S_ext,
                            self._solved_indices)
        self._check_conditioning(setup.H, shapes)
        rows = self._report_rows

        def pullback(L):
            out = np.zeros_like(shapes)
            for i, row in enumerate(rows):
                if np.any(L[:, i]):
                    out += along_velocity(setup, L[:, i], with_metric=False).dA_along[:, row]
            return out

        return setup.A[:, rows], pullback

    def check_cost_metric(self, shapes, data: ConnectionData) -> None:
        """Raise ConfigError unless the cost metric is positive definite at every shape point (P, n).

        Cheap (one batched eigvalsh); run it where gaits are checked for use,
        not in optimisation loops. Kinematic and euclidean systems use the
        identity and pass.
        """
        if self.config.cost_metric == "euclidean" or self.metric_kind == "kinematic":
            return
        lowest = np.linalg.eigvalsh(data.metric)[:, 0]
        ratio = lowest / np.maximum(data.metric_scale, np.finfo(float).tiny)
        bad = ~(ratio > METRIC_DEFINITE)
        if bad.any():
            p = int(np.argmax(bad))
            self._fail("cost_metric", f"the {self.config.cost_metric} metric is not positive definite at shape point "
                       f"{np.round(np.asarray(shapes, float)[p], 6).tolist()}: smallest eigenvalue {lowest[p]:.3g} "
                       f"({ratio[p]:.2g} of trace {data.metric_scale[p]:.3g}); the constraint frames must hold the "
                       "body in every direction (give more than one frame, with drag_ratio > 0 and bodies with mass)")

    def _check_conditioning(self, H, shapes):
        cond = np.linalg.cond(H)
        bad = ~np.isfinite(cond) | (cond > SINGULAR_CONDITION)
        if bad.any():
            p = int(np.argmax(bad))
            raise SingularConnectionError(
                f"{self.name}: J_g^T W J_g is singular at shape point {np.round(shapes[p], 6).tolist()} "
                f"(condition number {cond[p]:.3g}); the constraints do not determine the body velocity there "
                "(e.g. all wheel axles parallel or meeting at one point); move the shape away from it")

    def _project_feasible(self, Jg, Jr, A, dJg, dJr, dA):
        """Appendix eq. (proj): A_feasible = A (I - E^+ E)."""
        resid = Jr - np.einsum("pnij,pjk->pnik", Jg, A)  # (P, N, d, n)
        E = np.concatenate([np.einsum("ij,pjk->pik", R, resid[:, i]) for i, R in enumerate(self._constraint_rows)], axis=1)
        n = E.shape[-1]
        U, sv, Vt = np.linalg.svd(E, full_matrices=False)
        tol = RANK_TOLERANCE * np.maximum(1.0, sv[:, :1])
        keep = sv > tol
        Epinv = np.einsum("pki,pk,pjk->pij", Vt, np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0), U, optimize=True)
        Prow = Epinv @ E
        Pi = np.eye(n)[None] - Prow
        A_f = A @ Pi
        dA_f = None
        if dA is not None:
            # d resid_b = dJr_b - dJg_b A - Jg dA_b
            dres = (dJr - np.einsum("pnbij,pjk->pnikb", dJg, A) - np.einsum("pnij,pjkb->pnikb", Jg, dA))
            dE = np.concatenate([np.einsum("ij,pjkb->pikb", R, dres[:, i]) for i, R in enumerate(self._constraint_rows)], axis=1)
            # Orthogonal projector onto the row space: dP = E^+ dE Pi + (E^+ dE Pi)^T
            T = np.einsum("pij,pjkb,pkl->pilb", Epinv, dE, Pi, optimize=True)
            dProw = T + np.swapaxes(T, 1, 2)
            dA_f = np.einsum("pijb,pjk->pikb", dA, Pi) - np.einsum("pij,pjkb->pikb", A, dProw)
        return A_f, dA_f, Pi

    def plant_velocities(self, r, r_dot, check_limits: bool = True) -> np.ndarray:
        """Plant generalized velocities for shape velocity r_dot at r, the body moving with xi = -A r_dot.

        The plant's positions must be set to ``joint_positions(r)`` (any base
        pose); the floating base's velocity is solved so that the body frame
        has the connection's body velocity (full spatial for SO(3)).
        """
        plant, ctx = self.plant, self.context
        r, r_dot = np.asarray(r, float), np.asarray(r_dot, float)
        plant.SetPositions(ctx, self.joint_positions(r))
        data = self.evaluate(r, derivatives=False, check_limits=check_limits)
        xi6 = np.zeros(6)
        if self.planar:
            xi6[local_metrics.PLANAR_INDICES] = -data.A_full[0] @ r_dot
            # F = F0 Rz(phi): the body velocity of F0 is Ad(Rz(phi)) (xi - phi_dot e_z).
            xi6[2] -= self._rotation_coeff @ r_dot
            R = RotationMatrix.MakeZRotation(r @ self._rotation_coeff).matrix()
            xi6 = np.concatenate([R @ xi6[:3], R @ xi6[3:]])  # (w, v) of F0 in F0
        else:
            xi6 = -data.A_full[0] @ r_dot
        J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, self._F0, np.zeros(3), plant.world_frame(), self._F0)
        v = self.S_v @ r_dot
        base, joints = self._v_base, self._v_joints
        v[base] = np.linalg.solve(J[:, base], xi6 - J[:, joints] @ v[joints])
        return v

    # ------------------------------------------------------------ public API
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

