"""Typed configuration of a locomoting system, read from ``systems/*.yaml``.

A system file names a URDF, the position group, the body frame, one local
metric per constraint frame, the shape variables and how they drive the
plant's joints (``q = q_nominal + S r``), and the cost metric. Loading checks
every key against these dataclasses (``pydrake.common.yaml``) and then checks
that required keys are present and values make sense, naming the file and key
in every error. Files over MAX_FILE_BYTES (1 MB), duplicate keys, YAML tags,
aliases and anchors, more than MAX_SHAPE_VARIABLES (200) shape variables
and more than MAX_CONSTRAINT_FRAMES constraint frames are refused; numbers
may be written in any notation (``333e-3``). Lengths, drag coefficients
and densities must be physical (positive where the metric needs them, at
most MAX_PHYSICAL), and the body frame must be on a robot body, not the
world. The URDF's masses, inertias and joints are checked in models.py.
"""


import dataclasses as dc
import difflib
import math
import re
import typing
from pathlib import Path
from typing import Dict, List, Optional

import yaml
from pydrake.common.yaml import yaml_load_typed

from ..errors import ConfigError
from ..files.input_files import MAX_SHAPE_VARIABLES, read_text_file
from .local_metrics import METRIC_KINDS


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


# More constraint frames than this are refused (bounded work per shape point).
MAX_CONSTRAINT_FRAMES = 1000
# Lengths [m], ratios, coefficients and densities beyond this are not physical (and overflow the metric).
MAX_PHYSICAL = 1e6
REQUIRED_TOP_KEYS = ("name", "urdf", "group", "constraint_frames", "shape", "cost_metric")
COST_METRICS = ("power", "inertia", "euclidean")
DIRECTIONS = {"SE2": ("x", "y", "theta"), "SO3": ("roll", "pitch", "yaw")}
# What each direction's number is: SO(3) directions name the rotation
# vector's components about the body's x, y and z axes (for a net rotation
# about one body axis, the angle about it), not roll-pitch-yaw angles.
COMPONENT_LABELS = {"SE2": ("x", "y", "theta"), "SO3": ("rot_x", "rot_y", "rot_z")}


def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _field_names(cls) -> List[str]:
    return [f.name for f in dc.fields(cls)]


def _explain_yaml_error(message: str, source: str) -> str:
    match = re.search(r"The fields \[(.*)\] were unknown to the schema", message)
    if match:
        unknown = [s.strip().strip("'\"") for s in match.group(1).split(",")]
        known = set()
        for cls in (SystemConfig, BodyFrameConfig, ConstraintFrameConfig, ShapeVariableConfig):
            known.update(_field_names(cls))
        hints = "; ".join(f"unknown key {u!r}{_suggest(u, known)}" for u in unknown)
        return f"{source}: {hints}. Fix the key's spelling (the keys are documented in drake_geomp/mechanics/system_config.py)."
    return f"{source}: {' '.join(message.split())}"


class _Refused(Exception):
    """A YAML construct system files may not use (a duplicate key, an alias, a key that is not text)."""


# Numbers in every notation YAML users write: 333e-3 and 1e3 too, which the
# YAML 1.1 resolver of PyYAML reads as text (it wants a point in a float).
FLOAT_NOTATION = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader refusing aliases and anchors and a key given twice in one mapping."""

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            kind = "alias" if isinstance(event, yaml.AliasEvent) else "anchor"
            mark = f"&{event.anchor}" if kind == "anchor" else f"*{event.anchor}"
            raise _Refused(f"YAML {kind} {mark} at line {event.start_mark.line + 1} is not allowed (a system file "
                           "writes every value out); replace it with the value itself")
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        self.flatten_mapping(node)
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                duplicate = key in seen
            except TypeError:  # a list or mapping as a key
                raise _Refused(f"the key at line {line} is not text; keys are names such as 'length'") from None
            if duplicate:
                raise _Refused(f"key {key!r} appears twice in one mapping (line {line}); keep one")
            seen.add(key)
        return super().construct_mapping(node, deep)


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", FLOAT_NOTATION, list("-+0123456789."))


def read_yaml(text: str, source: str):
    """The YAML document as Python data (safe: no tags, no aliases), one-line ConfigErrors for every way it can fail."""
    try:
        data = yaml.load(text, Loader=_StrictLoader)
    except _Refused as e:
        raise ConfigError(f"{source}: {e}") from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = " ".join(str(e.problem or e.context or "").split())
        if isinstance(e, yaml.constructor.ConstructorError):
            problem += " (YAML tags such as !!python are not allowed)"
        raise ConfigError(f"{source}: not valid YAML{where}: {problem}; fix the file there") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{source}: not valid YAML: {' '.join(str(e).split())}") from None
    except RecursionError:
        raise ConfigError(f"{source}: the YAML is nested too deeply; a system file is a few levels of keys") from None
    except (ValueError, OverflowError) as e:  # an integer of thousands of digits, a malformed timestamp
        what = "an integer has too many digits" if "digits" in str(e) else " ".join(str(e).split())
        raise ConfigError(f"{source}: a value cannot be read ({what}); give ordinary numbers") from None
    if data is None:
        raise ConfigError(f"{source}: the file is empty; a system file needs the keys {list(REQUIRED_TOP_KEYS)}")
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: the top level is a {type(data).__name__}, not a mapping of keys; "
                          f"a system file needs the keys {list(REQUIRED_TOP_KEYS)}")
    return data


def _type_problem(value, tp, key):
    """(key, what it needs) for the first value in ``value`` that does not fit type ``tp``, or None."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if dc.is_dataclass(tp):
        if not isinstance(value, dict):
            return key, "needs a mapping of keys"
        hints = typing.get_type_hints(tp)
        found = (_type_problem(v, hints[k], f"{key}.{k}" if key else k) for k, v in value.items() if k in hints)
        return next((f for f in found if f), None)
    if origin is list:
        if not isinstance(value, list):
            return key, "needs a list [...]"
        return next((f for f in (_type_problem(v, args[0], f"{key}[{i}]") for i, v in enumerate(value)) if f), None)
    if origin is dict:
        if not isinstance(value, dict):
            return key, "needs a mapping of joint names to numbers"
        bad = next((k for k in value if not isinstance(k, str)), None)
        if bad is not None:
            return f"{key}.{bad}", "joint names must be text"
        return next((f for f in (_type_problem(v, args[1], f"{key}.{k}") for k, v in value.items()) if f), None)
    if tp is float and (isinstance(value, bool) or not isinstance(value, (int, float))):
        return key, f"needs a number, got {_short(value)}"
    if tp is bool and not isinstance(value, bool):
        return key, f"needs true or false, got {_short(value)}"
    if tp is str and not isinstance(value, str):
        return key, f"needs text, got {_short(value)}"
    return None


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def load_config_text(text: str, source: str = "<string>") -> SystemConfig:
    """Parse and validate a system YAML document. ``source`` names it in errors."""
    data = read_yaml(text, source)
    problem = _type_problem(data, SystemConfig, "")
    if problem:
        key, what = problem
        raise ConfigError(f"{source}: key {key!r} {what}; fix its value")
    try:
        # Drake reads the document as this loader understood it (numbers in every notation, no aliases).
        config = yaml_load_typed(schema=SystemConfig, data=yaml.safe_dump(data, width=1 << 20, sort_keys=False), defaults=SystemConfig())
    except RuntimeError as e:
        raise ConfigError(_explain_yaml_error(str(e), source)) from None
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{source}: a value has the wrong type ({' '.join(str(e).split())}); fix it") from None
    validate_config(config, source)
    validate_symmetry(config, source)
    validate_reference_gait(config, source)
    return config


def load_config_file(path) -> SystemConfig:
    """Read ``systems/NAME.yaml`` (or any system file) into a SystemConfig."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{path}: no such system file. Give a path to a .yaml file or a shipped system name.")
    return load_config_text(read_text_file(path, "system", ConfigError), source=str(path))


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


def validate_config(c: SystemConfig, source: str) -> None:
    """Check presence and sense of every key; raise ConfigError naming it."""

    def fail(key, what):
        raise ConfigError(f"{source}: key {key!r}: {what}")

    for key in REQUIRED_TOP_KEYS:
        value = getattr(c, key)
        if value in ("", [], None):
            fail(key, "is missing or empty; every system file needs it")
    if c.group not in DIRECTIONS:
        fail("group", f"{c.group!r} is not a position group; use SE2 or SO3")
    if c.cost_metric not in COST_METRICS:
        fail("cost_metric", f"{c.cost_metric!r}{_suggest(c.cost_metric, COST_METRICS)} is unknown; use one of {list(COST_METRICS)}")
    if c.direction and c.direction not in DIRECTIONS[c.group]:
        fail("direction", f"{c.direction!r} is not a direction of {c.group}; use one of {list(DIRECTIONS[c.group])}")
    if not c.body_frame.body:
        fail("body_frame.body", "is missing; name the plant body the body frame is fixed to")
    if c.body_frame.body == "world":
        fail("body_frame.body", "is 'world', which never moves; name a body of the robot")
    for key, vec in (("body_frame.xyz", c.body_frame.xyz), ("body_frame.rpy", c.body_frame.rpy),
                     ("body_frame.rotation_from_shape", c.body_frame.rotation_from_shape)):
        if key != "body_frame.rotation_from_shape" and len(vec) != 3:
            fail(key, f"needs 3 numbers, got {len(vec)}")
        if not all(math.isfinite(v) for v in vec):
            fail(key, f"must be finite numbers, got {vec}")
    n = len(c.shape)
    if c.body_frame.rotation_from_shape and len(c.body_frame.rotation_from_shape) != n:
        fail("body_frame.rotation_from_shape", f"needs one coefficient per shape variable ({n}), got {len(c.body_frame.rotation_from_shape)}")
    if c.body_frame.rotation_from_shape and c.group != "SE2":
        fail("body_frame.rotation_from_shape", "is only defined for SE2 systems")
    if len(c.shape) > MAX_SHAPE_VARIABLES:
        fail("shape", f"has {len(c.shape)} shape variables; at most {MAX_SHAPE_VARIABLES} are supported")
    if len(c.constraint_frames) > MAX_CONSTRAINT_FRAMES:
        fail("constraint_frames", f"has {len(c.constraint_frames)} frames; at most {MAX_CONSTRAINT_FRAMES} are supported")
    _validate_constraint_frames(c, fail)
    _validate_shape(c, fail)
    for j, v in c.nominal_joint_positions.items():
        if not math.isfinite(v):
            fail(f"nominal_joint_positions.{j}", "must be finite")


def _validate_constraint_frames(c: SystemConfig, fail) -> None:
    """Each constraint frame: a body, a known metric with its parameters, finite poses; one metric kind."""
    names = set()
    for i, frame in enumerate(c.constraint_frames):
        key = f"constraint_frames[{i}]"
        if not frame.body:
            fail(f"{key}.body", "is missing; name the plant body this constraint frame moves with")
        if frame.metric not in METRIC_KINDS:
            fail(f"{key}.metric", f"{frame.metric!r}{_suggest(frame.metric, METRIC_KINDS)} is unknown; use one of {sorted(METRIC_KINDS)}")
        for sub in ("length", "drag_ratio", "drag_coefficient"):
            if frame.metric == "drag" and not getattr(frame, sub) > 0:
                fail(f"{key}.{sub}", f"a drag metric needs {sub} > 0 (else the link does not resist motion in every direction)")
        if frame.body == "world":
            fail(f"{key}.body", "is 'world', which never moves; name a body of the robot")
        if frame.metric == "fluid_added_momentum":
            for sub in ("semi_major", "semi_minor", "fluid_density"):
                if not getattr(frame, sub) > 0:
                    fail(f"{key}.{sub}", f"a fluid_added_momentum metric needs {sub} > 0, got {getattr(frame, sub)}")
        if c.group == "SO3" and frame.metric != "momentum":
            fail(f"{key}.metric", f"{frame.metric!r} is a planar metric; SO3 systems take momentum only")
        for sub, vec in (("xyz", frame.xyz), ("rpy", frame.rpy)):
            if len(vec) != 3:
                fail(f"{key}.{sub}", f"needs 3 numbers, got {len(vec)}")
            if not all(math.isfinite(v) for v in vec):
                fail(f"{key}.{sub}", f"must be finite numbers, got {vec}")
        for sub in ("length", "drag_ratio", "drag_coefficient", "semi_major", "semi_minor", "fluid_density"):
            value = getattr(frame, sub)
            if not math.isfinite(value) or value < 0:
                fail(f"{key}.{sub}", f"must be a finite non-negative number, got {value}")
            if value > MAX_PHYSICAL:
                fail(f"{key}.{sub}", f"is {value:g}; give a physical value (at most {MAX_PHYSICAL:g} in SI units)")
        for sub, vec in (("xyz", frame.xyz),):
            if any(abs(v) > MAX_PHYSICAL for v in vec):
                fail(f"{key}.{sub}", f"is {vec}; give a position within {MAX_PHYSICAL:g} m of the body")
        names.add(frame.name or frame.body)
    kinds = {METRIC_KINDS[f.metric] for f in c.constraint_frames}
    if len(kinds) > 1:
        fail("constraint_frames", f"mixes metric kinds {sorted(kinds)}; use one kind per system")


def _validate_shape(c: SystemConfig, fail) -> None:
    """Each shape variable: a unique name, joints with finite nonzero gains (each joint once), sane limits."""
    seen, driven = set(), {}
    for i, var in enumerate(c.shape):
        key = f"shape[{i}]"
        if not var.name:
            fail(f"{key}.name", "is missing")
        if var.name in seen:
            fail(f"{key}.name", f"{var.name!r} appears twice")
        seen.add(var.name)
        if not var.joints:
            fail(f"{key}.joints", f"shape variable {var.name!r} drives no joint; map it to at least one joint")
        if var.limits and (len(var.limits) != 2 or not var.limits[0] < var.limits[1]
                           or not all(math.isfinite(v) for v in var.limits)):
            fail(f"{key}.limits", f"needs [lower, upper] with lower < upper, got {var.limits}")
        for j, g in var.joints.items():
            if not math.isfinite(g) or g == 0:
                fail(f"{key}.joints.{j}", f"gain must be finite and nonzero, got {g}; remove the joint or give its gain")
            if j in driven:
                fail(f"{key}.joints.{j}", f"joint {j!r} is driven by shape variable {driven[j]!r} too; "
                     "each joint belongs to one shape variable (list all its gains there)")
            driven[j] = var.name


def validate_symmetry(c: SystemConfig, source: str) -> None:
    """Each pair names two distinct shape variables, used once, with sign +-1 and a finite shift."""
    names = [var.name for var in c.shape]
    used = set()
    for i, pair in enumerate(c.symmetry):
        key = f"symmetry[{i}]"
        for sub in ("leader", "follower"):
            name = getattr(pair, sub)
            if name not in names:
                raise ConfigError(f"{source}: key '{key}.{sub}': {name!r}{_suggest(name, names)} is not a shape "
                                  f"variable; use one of {names}")
            if name in used:
                raise ConfigError(f"{source}: key '{key}.{sub}': {name!r} is already in another symmetry pair; "
                                  "each shape variable may appear in one pair only")
            used.add(name)
        if pair.leader == pair.follower:
            raise ConfigError(f"{source}: key '{key}': leader and follower are both {pair.leader!r}; name two variables")
        if pair.sign not in (1.0, -1.0):
            raise ConfigError(f"{source}: key '{key}.sign': must be 1 or -1, got {pair.sign}")
        if not math.isfinite(pair.shift):
            raise ConfigError(f"{source}: key '{key}.shift': must be a finite number of periods, got {pair.shift}")


def validate_reference_gait(c: SystemConfig, source: str) -> None:
    """A known pattern over shape variables the file declares, with finite values."""
    ref, names = c.reference_gait, [var.name for var in c.shape]

    def fail(key, what):
        raise ConfigError(f"{source}: key 'reference_gait.{key}': {what}")

    if ref.pattern and ref.pattern not in REFERENCE_PATTERNS:
        fail("pattern", f"{ref.pattern!r}{_suggest(ref.pattern, REFERENCE_PATTERNS)} is unknown; use one of {list(REFERENCE_PATTERNS)}")
    for key, values in (("center", ref.center), ("cos", ref.cos), ("sin", ref.sin)):
        for name, value in values.items():
            if name not in names:
                fail(f"{key}.{name}", f"{name!r}{_suggest(name, names)} is not a shape variable; use one of {names}")
            if not math.isfinite(value):
                fail(f"{key}.{name}", f"must be a finite number, got {value}")
    for name in ref.variables:
        if name not in names:
            fail("variables", f"{name!r}{_suggest(name, names)} is not a shape variable; use one of {names}")
    if ref.variables and len(ref.variables) != 2:
        fail("variables", f"an ellipse needs two shape variables, got {len(ref.variables)}")
    if not math.isfinite(ref.amplitude) or ref.amplitude < 0:
        fail("amplitude", f"must be a finite non-negative number, got {ref.amplitude}")


def direction_index(config: SystemConfig, direction: Optional[str] = None) -> int:
    """Index of a direction name in the group's algebra coordinates."""
    direction = direction or config.direction or DIRECTIONS[config.group][0]
    options = DIRECTIONS[config.group]
    if direction not in options:
        raise ConfigError(
            f"direction {direction!r} is not a direction of {config.group}; use one of {list(options)}"
        )
    return options.index(direction)
