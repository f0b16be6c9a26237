"""The model of a locomoting system: its plant, its frames and its shape map, built from a SystemConfig.

The plant holds the system file's URDF; F0 is fixed to the body-frame body
(the body frame is F = F0 Rz(c . r)); each constraint frame C_i is fixed to
its carrier body and carries the local metric W_i of the body whose
material point it follows (rotor bodies get a momentum frame each). The
shape variables r drive the plant's joints by ``q = q_nominal + S_q r``
and ``v = S_v r_dot``. Everything the system file gets wrong about the
model (a link or joint it does not have, a metric that is not positive
definite, a locked joint outside its limits) is a ConfigError naming the
file and key.

The model owns no Context: ``create_context`` makes one, ``set_shape``
poses one at a shape.
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, FixedOffsetFrame

from ..errors import ConfigError, ShapeError
from ..files.output_paths import shorten
from . import local_metrics
from .connection import METRIC_DEFINITE
from .joint_ranges import JointRanges
from .models import add_models
from .rotors import plant_rotors, rotor_body_name
from .system_config import ConstraintFrameConfig, SystemConfig

# Shapes may exceed their limits by this much (rounding in saved gaits).
LIMIT_SLACK = 1e-9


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


def parent_map(plant) -> dict:
    """{child body index: (joint, parent body index)} of every joint of the plant."""
    parent = {}
    for ji in plant.GetJointIndices():
        joint = plant.get_joint(ji)
        parent[int(joint.child_body().index())] = (joint, int(joint.parent_body().index()))
    return parent


class ConstraintFrame(NamedTuple):
    """A constraint frame C of the plant: its config, the body whose material point it follows, its carrier, C."""

    config: object  # system_config.ConstraintFrameConfig
    body: object  # RigidBody
    carrier: object  # RigidBody
    frame: object  # FixedOffsetFrame on the carrier


def _pose(xyz, rpy):
    return RigidTransform(RollPitchYaw(np.asarray(rpy, float)), np.asarray(xyz, float))


def _all_body_names(plant):
    return [plant.get_body(BodyIndex(i)).name() for i in range(1, plant.num_bodies())]


class SystemModel:
    """The plant of a system file, F0, the constraint frames with their metrics W, and the shape map.

    Attributes: ``plant`` (finalized), ``frame_F0``, ``constraint_frames``
    (ConstraintFrame tuples in system-file order, rotor frames last),
    ``rotors``; ``S_q`` (nq, n), ``S_v`` (nv, n), ``q_nominal`` (nq,),
    ``shape_lower``/``shape_upper`` (n,), ``joint_ranges``; ``active_joints``
    (the joints some shape variable drives), ``active_v`` their velocity
    indices, ``S_ext`` (m+1, n) S on them plus a row for the body frame's
    rotation ``rotation_from_shape`` (n,); ``W`` (N, d, d) the frames' local
    metrics, ``metric_kind`` and, for kinematic metrics, ``constraint_rows``
    (P_i^T W_i of each frame).
    """

    def __init__(self, config: SystemConfig, base_dir: Optional[Path] = None, source: str = "",
                 model_text: Optional[str] = None):
        self.config = config
        self.source = source or config.name
        self.name = config.name
        self.planar = config.group == "SE2"
        self.n = len(config.shape)
        self.shape_names = [v.name for v in config.shape]
        # Where the model comes from, for every other plant built of it (simulations, collision queries).
        self.base_dir, self.model_text = base_dir, model_text
        plant = MultibodyPlant(0.0)
        try:
            add_models(plant, config.urdf, base_dir, text=model_text, rotor_inertia=config.rotor_inertia)
        except FileNotFoundError as e:
            raise ConfigError(f"{self.source}: key 'urdf': file {e} does not exist; fix the path (relative paths are relative to the system file)") from None
        except RuntimeError as e:
            first = str(e).strip().splitlines()[0] if str(e).strip() else repr(e)
            raise ConfigError(f"{self.source}: key 'urdf': {config.urdf} does not parse: {first}") from None

        carrier = self._body(plant, config.body_frame.body, "body_frame.body")
        self.frame_F0 = plant.AddFrame(FixedOffsetFrame(
            "geomp_body_frame", carrier.body_frame(), _pose(config.body_frame.xyz, config.body_frame.rpy)))
        frames = []
        for i, fc in enumerate(config.constraint_frames):
            key = f"constraint_frames[{i}]"
            moving = self._body(plant, fc.body, f"{key}.body")
            carrier_body = self._body(plant, fc.attached_to, f"{key}.attached_to") if fc.attached_to else moving
            frame = plant.AddFrame(FixedOffsetFrame(
                f"geomp_constraint_{i}", carrier_body.body_frame(), _pose(fc.xyz, fc.rpy)))
            frames.append(ConstraintFrame(fc, moving, carrier_body, frame))
        self.rotors = plant_rotors(plant)
        frames += self._rotor_frames(plant)
        self.constraint_frames = tuple(frames)
        try:
            plant.Finalize()
        except RuntimeError as e:  # what check_urdf does not foresee: Drake's reason, in one line, with the file
            first = str(e).strip().splitlines()[0] if str(e).strip() else repr(e)
            raise ConfigError(f"{self.source}: key 'urdf': Drake cannot build a plant from {config.urdf}: "
                              f"{shorten(first)}; fix the model there") from None
        self.plant = plant
        self._build_shape_map()
        self._check_wheel_frames()
        self._build_metrics()

    def _rotor_frames(self, plant) -> list:
        """A momentum constraint frame on each rotor body (``rotors``): the rotor is a body like a link."""
        if not self.config.rotor_inertia:
            return []
        if not self.rotors:
            self._fail("rotor_inertia", f"is true but {self.config.urdf} declares no rotor inertia; give each motor's "
                       "<transmission> <actuator> a <drake:rotor_inertia value=...> and <drake:gear_ratio value=...>, "
                       "or set rotor_inertia: false")
        if any(fc.metric not in ("momentum", "fluid_added_momentum") for fc in self.config.constraint_frames):
            self._fail("rotor_inertia", "is true, but rotors only enter inertial systems (momentum metrics); set it false")
        frames = []
        for rotor in self.rotors:
            body = plant.GetBodyByName(rotor_body_name(rotor.joint))
            fc = ConstraintFrameConfig(name=body.name(), body=body.name(), metric="momentum")
            frame = plant.AddFrame(FixedOffsetFrame(f"geomp_{body.name()}", body.body_frame(), RigidTransform()))
            frames.append(ConstraintFrame(fc, body, body, frame))
        return frames

    def _fail(self, key, what):
        raise ConfigError(f"{self.source}: key {key!r}: {what}")

    def _body(self, plant, name, key):
        if not plant.HasBodyNamed(name):
            names = _all_body_names(plant)
            close = difflib.get_close_matches(name, names, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f"; bodies are {names}"
            self._fail(key, f"the URDF has no link named {name!r}{hint}")
        return plant.GetBodyByName(name)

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
        self.active_joints = active
        self.active_v = np.array([j.velocity_start() for j in active], int)
        # S restricted to active dofs, plus one virtual row for the body
        # frame's shape-dependent rotation (zero when there is none).
        c = np.asarray(cfg.body_frame.rotation_from_shape or np.zeros(self.n), float)
        self._rotation_coeff = c
        self.S_ext = np.vstack([self.S_v[self.active_v], c[None, :]])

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

    def _check_wheel_frames(self):
        """A frame following another body's material point (a wheel on its axle) needs that body a child of its carrier."""
        parent = parent_map(self.plant)
        for i, (fc, moving, carrier, frame) in enumerate(self.constraint_frames):
            if moving.index() != carrier.index():
                joint, par = parent.get(int(moving.index()), (None, None))
                if par != int(carrier.index()):
                    self._fail(f"constraint_frames[{i}].attached_to", f"body {moving.name()!r} must be a direct child of {carrier.name()!r}")

    def _build_metrics(self):
        plant = self.plant
        ctx = self.create_context()
        metrics, kinds = [], []
        for fc, moving, carrier, frame in self.constraint_frames:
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
        # Constraint rows P_i^T W_i of kinematic metrics (for overconstraint).
        self.constraint_rows = None
        if self.metric_kind == "kinematic":
            rows = []
            for W in self.W:
                evals, evecs = np.linalg.eigh(W)
                keep = evals > 1e-12
                rows.append((evecs[:, keep] * evals[keep]).T)
            self.constraint_rows = rows

    # ----------------------------------------------------------------- frames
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
        return add_models(plant, self.config.urdf, self.base_dir, text=self.model_text,
                          rotor_inertia=self.config.rotor_inertia)

    def add_body_frame_to(self, plant):
        """Add F0 (same name and pose) to another, not yet finalized, plant of the same model; returns it."""
        F0 = self.frame_F0
        carrier = plant.GetBodyByName(F0.body().name())
        return plant.AddFrame(FixedOffsetFrame(F0.name(), carrier.body_frame(), F0.GetFixedPoseInBodyFrame()))

    def constraint_frames_in(self, plant) -> list:
        """(body in ``plant``, X_BC the frame's fixed pose in its carrier) for each constraint frame."""
        return [(plant.GetBodyByName(cf.body.name()), cf.frame.GetFixedPoseInBodyFrame()) for cf in self.constraint_frames]

    # ----------------------------------------------------------------- shapes
    def joint_positions(self, r) -> np.ndarray:
        """Plant positions ``q = q_nominal + S r`` for one shape (n,)."""
        return self.q_nominal + self.S_q @ np.asarray(r, float)

    def set_shape(self, context, r) -> None:
        """Pose a Context of ``plant`` at the shape r (n,): positions ``q_nominal + S r``, the base at the plant's origin."""
        self.plant.SetPositions(context, self.joint_positions(r))

    def create_context(self, r=None):
        """A new Context of ``plant``, at the shape r (n,), or at q_nominal when r is None."""
        context = self.plant.CreateDefaultContext()
        self.plant.SetPositions(context, self.q_nominal if r is None else self.joint_positions(r))
        return context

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
