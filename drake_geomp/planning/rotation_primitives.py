"""Rotation primitives: the gaits a free-floating robot's plan is made of, one kind per body axis.

A plan that turns a free-floating (SO(3)) robot runs gaits that turn it
about each body axis: ``rot_x``, ``rot_y``, ``rot_z`` (the components of
the rotation vector, ``mechanics.system_config.COMPONENT_LABELS``). Each
axis has one or more gaits: the members of a family
(``results/gaits/families/SYSTEM_rot_x/``), the system's max-efficiency
gait for the axis of its own direction (``results/gaits/SYSTEM.json``, and
``SYSTEM_executable.json`` that keeps its limits),
a fixed-step primitive shipped beside the system files
(``systems/primitives/SYSTEM_rot_x.json``),
or a fixed-step optimum computed on demand (``app.plan_runs``). Every gait is
measured here on the plan's terms: the rotation one cycle makes in the body
frame from its phase-0 shape, with no momentum (the drift is the
planner's: it depends on time), and its cost. A gait that turns the wrong
way about its axis is run backwards (r(-t): the inverse rotation).
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from ..errors import UserError
from ..files.output_paths import path_in
from ..geometry.gait import Gait
from ..geometry.lie_groups import SO3
from ..mechanics.system_config import COMPONENT_LABELS, DIRECTIONS
from .plan_model import piece_motion
from .primitives import family_gaits
from .shape_paths import Piece, nearest_phase, phase_shifted

AXES = COMPONENT_LABELS["SO3"]
# The step a rotation primitive computed on demand is optimised for [rad per cycle].
PRIMITIVE_STEP = 0.3
# A gait moved to the anchor is kept if it keeps this share of its turn about its axis.
KEEP_STEP = 0.7


@dc.dataclass(frozen=True)
class RotationPrimitive:
    axis: str  # "rot_x", "rot_y" or "rot_z"
    gait: Gait
    rotation: np.ndarray  # (3,) rotation vector of one cycle in the body frame from its phase-0 shape, no momentum
    cost: float  # the cycle's path length in the cost metric
    source: str

    @property
    def index(self) -> int:
        return AXES.index(self.axis)

    @property
    def step(self) -> float:
        """The cycle's turn about its own axis [rad]."""
        return float(self.rotation[self.index])

    def to_dict(self) -> dict:
        return {"axis": self.axis, "source": self.source, "rotation": self.rotation.tolist(), "cost": self.cost}


def measure_rotation(system, axis: str, gait: Gait, source: str) -> RotationPrimitive:
    """A gait measured as a primitive of ``axis`` (run backwards if it turns the other way)."""
    m = piece_motion(system, Piece(gait, 1.0))
    v = SO3.log(m.displacement)
    if v[AXES.index(axis)] < 0:
        gait = Gait(gait.system, gait.a0, gait.a, -gait.b)  # r(-t): the same start, the inverse rotation
        m = piece_motion(system, Piece(gait, 1.0))
        v = SO3.log(m.displacement)
    return RotationPrimitive(axis, gait, v, m.cost, source)


@dc.dataclass
class RotationPrimitives:
    by_axis: Dict[str, List[RotationPrimitive]]

    def of(self, axis: str) -> List[RotationPrimitive]:
        return self.by_axis.get(axis, [])

    def check(self, system_name: str) -> None:
        for axis in AXES:
            usable = [p for p in self.of(axis) if p.step > 1e-6]
            if not usable:
                raise UserError(f"{system_name}: no {axis} gait to plan with; give one (--gaits {axis}=GAIT.json) "
                                "or let the planner compute it")
            self.by_axis[axis] = usable

    def best(self, axis: str) -> RotationPrimitive:
        """The gait of the axis that turns it most for its cost, among those that turn mostly about it."""
        own = [p for p in self.of(axis) if p.step >= 0.5 * np.linalg.norm(p.rotation)] or self.of(axis)
        return min(own, key=lambda p: p.cost / p.step)

    def all(self) -> List[RotationPrimitive]:
        return [p for axis in AXES for p in self.of(axis)]


def own_axis(system) -> str:
    """The axis of the system's own direction (pitch: rot_y)."""
    return AXES[DIRECTIONS["SO3"].index(system.config.direction)] if system.config.direction else AXES[0]


def published_rotation_sources(system, results: Path) -> Dict[str, List[Path]]:
    """axis -> gait files: the families under ``results``, the primitives shipped beside the system files,
    the max-efficiency gait under ``results``."""
    from ..mechanics.models import systems_dir

    out: Dict[str, List[Path]] = {a: [] for a in AXES}
    for axis in AXES:
        out[axis] += family_gaits(path_in(results / "gaits" / "families", f"{system.name}_{axis}"))
        primitive = path_in(systems_dir() / "primitives", f"{system.name}_{axis}", ".json")
        if primitive.is_file():
            out[axis].append(primitive)
    for suffix in ("", "_executable"):  # the max-efficiency gait, and the one that keeps the robot's limits
        optimum = path_in(results / "gaits", system.name + suffix, ".json")
        if optimum.is_file():
            out[own_axis(system)].append(optimum)
    return out


def load_rotation_primitives(system, sources: Dict[str, Sequence[Path]]) -> RotationPrimitives:
    """Primitives from gait files: axis -> files; a file that is not a gait of this system is a clear error."""
    from ..geometry.gait import check_gait_for

    out: Dict[str, List[RotationPrimitive]] = {a: [] for a in AXES}
    for axis, files in sources.items():
        for path in files:
            gait = Gait.load(path)
            check_gait_for(gait, system, str(path))
            out[axis].append(measure_rotation(system, axis, gait, _source_name(path)))
    return RotationPrimitives(out)


def _source_name(path) -> str:
    """A gait file's name for plans and tables: relative to the working folder or to the shipped systems'
    parent, never absolute when it can be helped."""
    from ..mechanics.models import systems_dir

    path = Path(path)
    for base in (Path.cwd(), systems_dir().parent):
        try:
            return path.resolve().relative_to(base.resolve()).as_posix()
        except ValueError:
            continue
    return str(path)


def anchored_rotations(system, prims: RotationPrimitives, check="limits") -> RotationPrimitives:
    """Every axis' gaits started at one shape, the anchor: the phase-0 shape of the own axis' cheapest gait
    (for Cassie the pitch gait). Each other gait is started at its phase nearest the anchor and shifted
    (its centre moved) by what it still misses, if the shifted loop stays in the shape box, passes
    ``check(gait)`` (a list of broken limits; by default ``plan_limits.path_violations``, the joint ranges
    and self-collision; empty: kept) and keeps
    ``KEEP_STEP`` of its turn about its axis, still mostly about it; else it stays as it was (a
    transition joins it to the others). Cycles about any axis then follow one another with no
    transition, so a plan's turn is its cycles' alone: corrections are as small as what they correct."""
    if check == "limits":
        from .plan_limits import path_violations

        def check(gait):
            return path_violations(system, [gait])
    prims.check(system.name)
    anchor = prims.best(own_axis(system)).gait(0.0)
    out: Dict[str, List[RotationPrimitive]] = {a: [] for a in AXES}
    dense = np.linspace(0.0, 2 * np.pi, 1024, endpoint=False)
    for axis in AXES:
        for p in prims.of(axis):
            near = phase_shifted(p.gait, nearest_phase(p.gait, anchor))
            moved = Gait(near.system, near.a0 + (anchor - near(0.0)), near.a, near.b)
            kept = p
            r = moved(dense)
            if np.all(r >= system.shape_lower) and np.all(r <= system.shape_upper) and not (check and check(moved)):
                m = measure_rotation(system, axis, moved, p.source + " (anchored)")
                if m.step >= KEEP_STEP * p.step and m.step >= 0.5 * np.linalg.norm(m.rotation):
                    kept = m
            out[axis].append(kept)
    return RotationPrimitives(out)
