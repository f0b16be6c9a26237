"""Typed configuration of a locomoting system, the schema of ``systems/*.yaml``.

A system file names a URDF, the position group, the body frame, one local
metric per constraint frame, the shape variables and how they drive the
plant's joints (``q = q_nominal + S r``), and the cost metric. The
dataclasses below are the schema: every key, its type, its default and
what it means. Reading a file into them, with every check and its message,
is config_loading.py; ``dump_config`` writes a config back as YAML.
"""


import dataclasses as dc
from typing import Dict, List, Optional

import yaml

from ..errors import ConfigError


@dc.dataclass
class BodyFrameConfig:
    # Plant body the system's body frame is fixed to.
    body: str = ""
    # Frame origin in that body's frame [m].
    xyz: List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Frame orientation in that body's frame, fixed-axis roll-pitch-yaw [rad].
    rpy: List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Optional extra rotation about the frame's z axis by c . r (one
    # coefficient per shape variable): e.g. the mean orientation of two links
    # is the first link's frame turned by half the joint between them.
    rotation_from_shape: List[float] = dc.field(default_factory=list)


@dc.dataclass
class ConstraintFrameConfig:
    # Label used in messages and plots.
    name: str = ""
    # Plant body whose material point at the frame origin the metric acts on.
    body: str = ""
    # Plant body that carries the frame's location and orientation; empty
    # means `body`. For a wheel: the axle's body, with `body` the wheel itself
    # (the wheel must be a direct child of the axle's body).
    attached_to: str = ""
    # Frame origin and orientation in the carrier body's frame.
    xyz: List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy: List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # One of: momentum, drag, fluid_added_momentum, nonslip, nonslip_nonslide.
    metric: str = ""
    # drag: link length L [m], lateral/longitudinal ratio k, scale c.
    length: float = 0.0
    drag_ratio: float = 2.0
    drag_coefficient: float = 1.0
    # fluid_added_momentum: ellipse semi-axes a (along x), b [m], density.
    semi_major: float = 0.0
    semi_minor: float = 0.0
    fluid_density: float = 1.0


@dc.dataclass
class ShapeVariableConfig:
    # Name of the shape variable (used on the command line and in plots).
    name: str = ""
    # Joint gains: each listed joint moves by gain * r (a coupling matrix
    # column). The first joint is the variable's primary joint.
    joints: Dict[str, float] = dc.field(default_factory=dict)
    # [lower, upper] bounds of the variable [rad or m]; empty means the
    # primary joint's URDF limits.
    limits: List[float] = dc.field(default_factory=list)


@dc.dataclass
class SymmetryPairConfig:
    # The shape variable the optimiser moves freely.
    leader: str = ""
    # The shape variable that copies it:
    # follower(t) = sign * leader(t - 2 pi shift) (+ nothing else).
    follower: str = ""
    # Delay of the follower in periods: 0.5 is half a period (legs in
    # antiphase); 0 is a mirror in step.
    shift: float = 0.5
    # +1 or -1. -1 where the mirror image of the leader's joint motion is the
    # negative angle of the follower's joint (left and right joints that share
    # one axis direction, e.g. hip abduction and hip rotation on Cassie).
    sign: float = 1.0


@dc.dataclass
class ReferenceGaitConfig:
    # The first harmonic of a starting gait, for studies and as the gait
    # optimiser's first guess (gait_library.reference_gait; its ``scale``
    # multiplies every amplitude). Empty: a travelling wave for chains
    # (shape variables alpha_1..alpha_n), else an ellipse in two variables.
    #   serpenoid: r_j = c_j + amplitude cos(t + (j - 1) 2 pi / (n + 2)), every variable [rad].
    #   ellipse: variables [u, v]: u = c_u + amplitude h_u cos t, v = c_v + amplitude h_v sin t,
    #     h the half range of the limits (at most 1); the symmetry pairs then fill in the followers.
    #   harmonics: r_j = c_j + cos[j] cos t + sin[j] sin t.
    pattern: str = ""
    # serpenoid: the wave's amplitude [rad]; ellipse: the fraction of each half range.
    amplitude: float = 0.0
    # ellipse: the two shape variables (default: the first two, or the first two symmetry leaders).
    variables: List[str] = dc.field(default_factory=list)
    # harmonics: first-harmonic cosine and sine amplitudes per shape variable (others 0).
    cos: Dict[str, float] = dc.field(default_factory=dict)
    sin: Dict[str, float] = dc.field(default_factory=dict)
    # The gait's centre c per shape variable; others at mid-range (0 where unbounded).
    center: Dict[str, float] = dc.field(default_factory=dict)


REFERENCE_PATTERNS = ("serpenoid", "ellipse", "harmonics")


@dc.dataclass
class SystemConfig:
    # Short name of the system (file stem for shipped systems).
    name: str = ""
    # One line saying what the system is.
    description: str = ""
    # The model: a package:// URL or a path relative to this file.
    urdf: str = ""
    # Position group: SE2 or SO3.
    group: str = ""
    # Frame whose motion the position g describes.
    body_frame: BodyFrameConfig = dc.field(default_factory=BodyFrameConfig)
    # Local metric of each constraint frame.
    constraint_frames: List[ConstraintFrameConfig] = dc.field(default_factory=list)
    # Shape variables r and the joints they drive.
    shape: List[ShapeVariableConfig] = dc.field(default_factory=list)
    # q_nominal: joint positions at r = 0; joints not driven by any shape
    # variable stay locked here (default 0).
    nominal_joint_positions: Dict[str, float] = dc.field(default_factory=dict)
    # Cost metric: power (drag systems), inertia (inertial systems: the
    # reduced mass matrix and actuator-force effort) or euclidean.
    cost_metric: str = ""
    # Default locomotion direction: x, y, theta (SE2) or roll, pitch, yaw (SO3).
    direction: str = ""
    # Symmetry of the gaits to look for: each pair's follower variable copies
    # its leader with a phase shift and a sign. Gait optimisation keeps it
    # unless told not to (``symmetry: false`` in its options).
    symmetry: List[SymmetryPairConfig] = dc.field(default_factory=list)
    # Optional starting gait (see ReferenceGaitConfig).
    reference_gait: ReferenceGaitConfig = dc.field(default_factory=ReferenceGaitConfig)
    # true: the motors' rotors are part of the model (mechanics/rotors.py):
    # each URDF <transmission> with drake:rotor_inertia and drake:gear_ratio
    # adds a rotor spinning at gear ratio times its joint's rate, to the
    # connection (a gyrostat), the cost metric and the torques. false (the
    # paper's model): no rotors, and no reflected inertia either.
    rotor_inertia: bool = False


REQUIRED_TOP_KEYS = ("name", "urdf", "group", "constraint_frames", "shape", "cost_metric")
COST_METRICS = ("power", "inertia", "euclidean")
DIRECTIONS = {"SE2": ("x", "y", "theta"), "SO3": ("roll", "pitch", "yaw")}
# What each direction's number is: SO(3) directions name the rotation
# vector's components about the body's x, y and z axes (for a net rotation
# about one body axis, the angle about it), not roll-pitch-yaw angles.
COMPONENT_LABELS = {"SE2": ("x", "y", "theta"), "SO3": ("rot_x", "rot_y", "rot_z")}


def dump_config(config: SystemConfig) -> str:
    """The config as YAML with default-valued keys left out; reads back equal."""
    return yaml.dump(_plain(config), Dumper=_FlowListDumper, sort_keys=False, width=100)


def _plain(obj):
    if dc.is_dataclass(obj):
        default = type(obj)()
        return {f.name: _plain(getattr(obj, f.name)) for f in dc.fields(obj)
                if getattr(obj, f.name) != getattr(default, f.name)}
    if isinstance(obj, list):
        return [_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    return obj


class _FlowListDumper(yaml.SafeDumper):
    """Lists of numbers on one line; everything else in block style."""


def _represent_list(dumper, data):
    flow = all(isinstance(v, (int, float)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_FlowListDumper.add_representer(list, _represent_list)


def direction_index(config: SystemConfig, direction: Optional[str] = None) -> int:
    """Index of a direction name in the group's algebra coordinates."""
    direction = direction or config.direction or DIRECTIONS[config.group][0]
    options = DIRECTIONS[config.group]
    if direction not in options:
        raise ConfigError(
            f"direction {direction!r} is not a direction of {config.group}; use one of {list(options)}"
        )
    return options.index(direction)
