"""Reading a system file into a SystemConfig: strict YAML, the type of every key, the sense of every value.

Loading checks every key against the schema's dataclasses
(system_config.py, ``pydrake.common.yaml``) and then checks that required
keys are present and values make sense, naming the file and key in every
error, with a suggestion for a misspelled name. Files over MAX_FILE_BYTES
(1 MB), duplicate keys, YAML tags, aliases and anchors, more than
MAX_SHAPE_VARIABLES (200) shape variables and more than
MAX_CONSTRAINT_FRAMES constraint frames are refused; numbers may be written
in any notation (``333e-3``). Lengths, drag coefficients and densities must
be physical (positive where the metric needs them, at most MAX_PHYSICAL),
and the body frame must be on a robot body, not the world. The URDF's
masses, inertias and joints are checked in models.py.
"""


import dataclasses as dc
import difflib
import math
import re
import typing
from pathlib import Path
from typing import List

import yaml
from pydrake.common.yaml import yaml_load_typed

from ..errors import ConfigError
from ..files.input_files import MAX_SHAPE_VARIABLES, read_text_file
from .local_metrics import METRIC_KINDS
from .system_config import (
    COST_METRICS,
    DIRECTIONS,
    REFERENCE_PATTERNS,
    REQUIRED_TOP_KEYS,
    BodyFrameConfig,
    ConstraintFrameConfig,
    ShapeVariableConfig,
    SystemConfig,
)

# More constraint frames than this are refused (bounded work per shape point).
MAX_CONSTRAINT_FRAMES = 1000
# Lengths [m], ratios, coefficients and densities beyond this are not physical (and overflow the metric).
MAX_PHYSICAL = 1e6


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
