"""Where the shipped models and system files live, and how URDFs are resolved.

Every model is loaded through ``add_models`` with a ``package://drake_geomp/``
URL (the package is ``models/package.xml``), or from a user's file path.
The folders are found beside the installed package (inside the wheel they
are ``drake_geomp/models`` and ``drake_geomp/systems``) or, in a source
checkout, at the repository root.
"""

from __future__ import annotations

from pathlib import Path

from pydrake.multibody.parsing import Parser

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


def add_models(plant, urdf: str, base_dir: Path | None = None, text: str | None = None):
    """Add the models of ``urdf`` (a package:// URL or a file path) to ``plant``.

    A relative path is taken relative to ``base_dir`` (the system file's
    folder). ``text``: URDF text to parse instead (a generated model; ``urdf``
    then only names it). Returns the model instances.
    """
    parser = make_parser(plant)
    if text is not None:
        return parser.AddModelsFromString(text, "urdf")
    if urdf.startswith("package://"):
        return parser.AddModels(url=urdf)
    path = Path(urdf)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if not path.is_file():
        raise FileNotFoundError(str(path))
    return parser.AddModels(file_name=str(path))
