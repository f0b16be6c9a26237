"""The results shipped with the package: the published gaits and gait families, found wherever it is installed.

In the wheel they are package data, ``drake_geomp/results/gaits/`` (the
source tree keeps them at the top level, ``results/gaits/``; pyproject maps
one onto the other); in a source checkout run in place they are read from
there. Every caller that wants a system's published gait or family asks
here, never by its own path:

- ``shipped_results_folder()``: the folder holding ``gaits/``, or None if none ships;
- ``shipped_gait(name)``: ``gaits/NAME.json``, the max-efficiency gait;
- ``shipped_family(name, kind)``: the gait files of ``gaits/families/NAME_KIND/``.

Each takes ``results``, another folder of the same layout (a study's
``--publish`` folder, the ``plan --results`` option), instead of the shipped one.
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

from .output_paths import path_in

GAITS, FAMILIES = "gaits", "families"


def shipped_results_folder() -> Optional[Path]:
    """The folder of the shipped results (holding ``gaits/``): inside the installed package, else the source tree's."""
    package = Path(__file__).resolve().parent.parent
    for candidate in (package / "results", package.parent / "results"):
        if (candidate / GAITS).is_dir():
            return candidate
    return None


def gaits_folder(results: Optional[Path] = None) -> Optional[Path]:
    """``results/gaits`` (the shipped one if ``results`` is None); None if there is no such folder."""
    folder = Path(results) if results is not None else shipped_results_folder()
    return folder / GAITS if folder is not None and (folder / GAITS).is_dir() else None


def shipped_gait(system_name: str, results: Optional[Path] = None) -> Optional[Path]:
    """The published gait file of ``system_name`` (``gaits/NAME.json``), or None if there is none."""
    folder = gaits_folder(results)
    path = path_in(folder, system_name, ".json") if folder is not None else None
    return path if path is not None and path.is_file() else None


def shipped_family(system_name: str, kind: str, results: Optional[Path] = None) -> List[Path]:
    """The gait files of the published family of ``system_name`` along ``kind`` (its optimum and members,
    sorted by name), or [] if there is none."""
    folder = gaits_folder(results)
    if folder is None:
        return []
    family = path_in(folder / FAMILIES, f"{system_name}_{kind}")
    return sorted(p for p in family.glob("*.json") if p.is_file())
