"""Where the shipped models and system files live, and how URDFs are resolved.

Every model is loaded through ``add_models`` with a ``package://drake_geomp/``
URL (the package is ``models/package.xml``), or from a user's file path.
The folders are found beside the installed package (inside the wheel they
are ``drake_geomp/models`` and ``drake_geomp/systems``) or, in a source
checkout, at the repository root. Every URDF is read with xml.etree first
(``check_urdf``), so that what Drake would assert on (joint limits with
lower > upper, kinematic loops) or accept although it is not physical
(negative masses, inertias that are not positive definite or break the
triangle inequality) is a ConfigError naming the file and the link or joint.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.multibody.parsing import Parser

from ..errors import ConfigError
from ..files.input_files import read_text_file
from .rotors import add_rotors

PACKAGE_NAME = "drake_geomp"
PACKAGE_URL_PREFIX = f"package://{PACKAGE_NAME}/"


def _data_dir(name: str, marker: str) -> Path:
    package = Path(__file__).resolve().parents[1]
    for candidate in (package / name, package.parent / name):
        if candidate.is_dir() and any(candidate.glob(marker)):
            return candidate
    raise FileNotFoundError(
        f"the {name}/ folder of drake_geomp is missing; reinstall the package (pip install drake_geomp)"
    )


def models_dir() -> Path:
    """The folder holding ``package.xml`` and the shipped URDFs."""
    return _data_dir("models", "package.xml")


def systems_dir() -> Path:
    """The folder holding the shipped ``*.yaml`` system files."""
    return _data_dir("systems", "*.yaml")


def make_parser(plant) -> Parser:
    """A Parser whose package map knows ``package://drake_geomp``."""
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(models_dir() / "package.xml"))
    return parser


def model_url(file_name: str) -> str:
    """The package URL of a shipped model file."""
    return PACKAGE_URL_PREFIX + file_name


# A URDF is XML text of at most this many bytes (meshes live in their own files).
MAX_URDF_BYTES = 20_000_000
# Relative slack of the checks on inertias (round-off of the numbers written in URDFs).
INERTIA_TOLERANCE = 1e-9
_LIMITED_JOINTS = ("revolute", "prismatic")


def _number(element, attribute, default, where, source):
    text = element.get(attribute)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ConfigError(f"{source}: {where}: {attribute}={text[:40]!r} is not a finite number; fix the URDF")
    return value


def _check_inertial(link, source) -> None:
    """A link's <inertial>: positive finite mass, inertia positive definite with the triangle inequality."""
    name = link.get("name", "?")
    inertial = link.find("inertial")
    if inertial is None:
        return
    where = f"link {name!r} <inertial>"
    mass_element = inertial.find("mass")
    mass = _number(mass_element, "value", 0.0, where + " <mass>", source) if mass_element is not None else 0.0
    if not mass > 0:
        raise ConfigError(f"{source}: {where}: mass {mass:g} is not positive; give the link's mass in kg (> 0)")
    element = inertial.find("inertia")
    if element is None:
        return
    get = {k: _number(element, k, 0.0, where + " <inertia>", source) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    inertia = np.array([[get["ixx"], get["ixy"], get["ixz"]], [get["ixy"], get["iyy"], get["iyz"]],
                        [get["ixz"], get["iyz"], get["izz"]]])
    if not inertia.any():
        return  # a point mass
    moments = np.linalg.eigvalsh(inertia)
    scale = max(float(np.abs(moments).max()), 1e-300)
    if moments[0] <= INERTIA_TOLERANCE * scale:
        raise ConfigError(f"{source}: {where}: the inertia is not positive definite (principal moments "
                          f"{', '.join(f'{m:.3g}' for m in moments)}); fix ixx ... izz")
    if moments[0] + moments[1] < moments[2] * (1 - 1e-6):
        raise ConfigError(f"{source}: {where}: the principal moments {', '.join(f'{m:.3g}' for m in moments)} break "
                          "the triangle inequality (no body has such an inertia: the two smaller must add up to at "
                          "least the largest); fix ixx ... izz")


def check_urdf(text: str, source: str) -> None:
    """What Drake would assert on, checked first with a ConfigError naming the file and the link or joint.

    A URDF that is not XML, joints whose parent or child link is missing, a
    link that is the child of two joints or of itself, a loop of joints,
    joint limits with lower > upper or not finite, negative effort or
    velocity limits, and unphysical <inertial> elements.
    """
    if "<!ENTITY" in text:
        raise ConfigError(f"{source}: the URDF declares XML entities (<!ENTITY>); write the values out")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ConfigError(f"{source}: does not parse: not well-formed XML ({e}); fix the URDF there") from None
    if root.tag != "robot":
        raise ConfigError(f"{source}: does not parse: the top element is <{root.tag[:40]}>, not <robot>; give a URDF")
    links = [link.get("name") for link in root.iter("link")]
    for link in root.iter("link"):
        _check_inertial(link, source)
    known = set(links) | {"world"}
    parent_of = {}
    for joint in root.iter("joint"):
        name = joint.get("name", "?")
        where = f"joint {name!r}"
        kind = joint.get("type", "")
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            continue  # Drake names what is missing
        p, c = parent.get("link"), child.get("link")
        for role, link in (("parent", p), ("child", c)):
            if link not in known:
                raise ConfigError(f"{source}: {where}: its {role} link {str(link)[:60]!r} is not a link of the URDF; "
                                  "fix the link name")
        if p == c:
            raise ConfigError(f"{source}: {where} connects link {p!r} to itself; give two different links")
        if c in parent_of:
            raise ConfigError(f"{source}: {where}: link {c!r} is already the child of joint {parent_of[c][0]!r}; "
                              "a link has one parent joint (kinematic loops are not supported)")
        parent_of[c] = (name, p)
        limit = joint.find("limit")
        if limit is not None:
            lower = _number(limit, "lower", -math.inf if kind != "revolute" else 0.0, where + " <limit>", source)
            upper = _number(limit, "upper", math.inf if kind != "revolute" else 0.0, where + " <limit>", source)
            if kind in _LIMITED_JOINTS and lower > upper:
                raise ConfigError(f"{source}: {where}: <limit lower={lower:g} upper={upper:g}> has lower > upper; "
                                  "swap them or fix the limits")
            for attribute in ("effort", "velocity"):
                if _number(limit, attribute, 0.0, where + " <limit>", source) < 0:
                    raise ConfigError(f"{source}: {where}: <limit {attribute}> is negative; give a limit >= 0")
    for start in parent_of:  # a loop of joints: walking up from a link comes back to it
        path, link = [start], start
        while link in parent_of:
            link = parent_of[link][1]
            if link in path:
                loop = sorted(parent_of[k][0] for k in path[path.index(link):])
                raise ConfigError(f"{source}: joints {', '.join(repr(j) for j in loop[:6])} form a loop (kinematic "
                                  "loops are not supported); remove a joint of the loop")
            path.append(link)


def _urdf_path(urdf: str, base_dir: Path | None) -> Path:
    if urdf.startswith(PACKAGE_URL_PREFIX):
        return models_dir() / urdf[len(PACKAGE_URL_PREFIX):]
    path = Path(urdf)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    return path


def check_model_file(urdf: str, base_dir: Path | None, source: str) -> None:
    """check_urdf on a system file's model without building a plant; ConfigError naming ``source`` if it is missing."""
    if urdf.startswith("package://") and not urdf.startswith(PACKAGE_URL_PREFIX):
        return
    path = _urdf_path(urdf, base_dir)
    if not path.is_file():
        raise ConfigError(f"{source}: key 'urdf': file {path} does not exist; fix the path (relative paths are "
                          "relative to the system file)")
    if path.suffix.lower() == ".urdf":
        check_urdf(read_text_file(path, "URDF", ConfigError, MAX_URDF_BYTES), str(path))


def add_models(plant, urdf: str, base_dir: Path | None = None, text: str | None = None,
               rotor_inertia: bool = False):
    """Add the models of ``urdf`` (a package:// URL or a file path) to ``plant``.

    A relative path is taken relative to ``base_dir`` (the system file's
    folder). ``text``: URDF text to parse instead (a generated model; ``urdf``
    then only names it). ``rotor_inertia``: the system file's key of that
    name; the motors' rotors become bodies of the plant, and without it no
    rotor inertia is in the plant (``rotors.add_rotors``). Returns the model
    instances.
    """
    instances = _parse_models(plant, urdf, base_dir, text)
    add_rotors(plant, rotor_inertia)
    return instances


def _parse_models(plant, urdf, base_dir, text):
    parser = make_parser(plant)
    if text is not None:
        check_urdf(text, urdf)
        return parser.AddModelsFromString(text, "urdf")
    path = _urdf_path(urdf, base_dir)
    if urdf.startswith("package://") and not urdf.startswith(PACKAGE_URL_PREFIX):
        return parser.AddModels(url=urdf)  # another package: Drake finds it
    if not path.is_file():
        raise FileNotFoundError(str(path))
    if path.suffix.lower() == ".urdf":
        check_urdf(read_text_file(path, "URDF", ConfigError, MAX_URDF_BYTES), str(path))
    if urdf.startswith("package://"):
        return parser.AddModels(url=urdf)
    return parser.AddModels(file_name=str(path))
