"""Gaits and plans the explorer can open besides its gait: the members of the gait families published for
the system (``optimization.gait_family``'s folders, SYSTEM_COMPONENT/step_NN.json) and plans written by
``drake-geomp plan`` (plan.json: its pieces, each a gait cycle or a transition, and its goal)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..geometry.gait import Gait


def family_members(families: Path, system_name: str) -> dict:
    """Label -> file of every member (and optimum) of the families of ``system_name`` under ``families``."""
    members = {}
    if not families.is_dir():
        return members
    for folder in sorted(families.iterdir()):
        if not folder.is_dir() or not folder.name.startswith(f"{system_name}_"):
            continue
        component = folder.name[len(system_name) + 1:]
        if "_" in component:  # another system's family (swimmer_3 is not swimmer_3_free)
            continue
        for path in sorted(folder.glob("*.json")):
            members[f"family in {component}: {path.stem.replace('_', ' ')}"] = path
    return members


def load_plan(path, system):
    """The plan in a plan.json, its pieces rebuilt and predicted (``planning.Plan``)."""
    from ..planning.plan_model import Plan
    from ..planning.shape_paths import Piece, Transition

    path = Path(path)
    try:
        data = json.loads(path.read_text())
        pieces = []
        for p in data["pieces"]:
            shape_path = (Gait.from_dict(p["gait"], str(path)) if "gait" in p else
                          Transition(np.asarray(p["from_shape"], float), np.asarray(p["to_shape"], float)))
            pieces.append(Piece(shape_path, float(p["period_s"]), int(p["repeats"]), p["kind"], p.get("label", "")))
        if data["system"] != system.name:
            raise UserError(f"--plan {path}: the plan is for {data['system']}, not {system.name}; give a plan of "
                            f"{system.name}")
        plan = Plan(system.name, system.group.from_coords(np.asarray(data["goal"], float)), pieces,
                    np.asarray(data["start_shape"], float))
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise UserError(f"--plan {path}: not a plan.json written by drake-geomp plan ({e}); give one") from None
    return plan.predict(system)
