"""Motion primitives: the gaits a plan is built from, each measured in the body frame.

A plan for a planar robot moves it with two kinds of cycle: ``x`` gaits
(a step forward) and ``theta`` gaits (a turn). Each kind has one or more
gaits: the members of a gait family (``results/gaits/families/SYSTEM_x/``,
``..._theta/``), the max-efficiency gait, or a fixed-step optimum computed
on demand. Every gait is measured here on the plan's own terms: its net
displacement over one cycle in the system's body frame (not in the gait's
optimal coordinates, where families are optimised) and its cost.
"""

from __future__ import annotations

import dataclasses as dc
import math
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..errors import UserError
from ..geometry.gait import Gait
from ..optimization.singular_shapes import VERIFY_SLACK, singular_distance
from .plan_model import piece_motion
from .shape_paths import Piece, nearest_phase, phase_shifted

KINDS = ("x", "theta")
# A forward gait moved to the anchor is kept if it still goes nearly straight: it turns at most this many
# radians per unit of its step.
STRAIGHT = 0.1
# ... and any gait moved to the anchor if it keeps this share of its step.
KEEP_STEP = 0.7


@dc.dataclass(frozen=True)
class Primitive:
    kind: str  # "x" or "theta"
    gait: Gait
    displacement: np.ndarray  # (3,) x, y, theta of one cycle in the body frame, from its phase-0 shape
    cost: float  # power-metric path length of one cycle
    source: str

    @property
    def step(self) -> float:
        """The cycle's step in its kind: the distance moved, or the turn."""
        return float(np.hypot(*self.displacement[:2])) if self.kind == "x" else float(self.displacement[2])

    @property
    def heading(self) -> float:
        """The direction the body frame moves in over a cycle, relative to its own x axis [rad]."""
        return float(math.atan2(self.displacement[1], self.displacement[0]))


def measure(system, kind: str, gait: Gait, source: str) -> Primitive:
    m = piece_motion(system, Piece(gait, 1.0))
    d = system.group.to_coords(m.displacement)
    if kind == "theta" and d[2] < 0:  # a turn primitive turns left; the planner runs it backwards to turn right
        gait = Gait(gait.system, gait.a0, gait.a, -gait.b)  # r(-t): the same start, the inverse displacement
        d = system.group.to_coords(piece_motion(system, Piece(gait, 1.0)).displacement)
    return Primitive(kind, gait, d, m.cost, source)


@dc.dataclass
class PrimitiveSet:
    by_kind: Dict[str, List[Primitive]]
    anchor: Optional[np.ndarray] = None  # the shape every gait starts at, once ``anchored``

    def of(self, kind: str) -> List[Primitive]:
        return self.by_kind.get(kind, [])

    def check(self, system_name: str) -> None:
        for kind in KINDS:
            usable = [p for p in self.of(kind) if abs(p.step) > 1e-9]
            if not usable:
                raise UserError(f"{system_name}: no {kind} gait to plan with; give one (--gaits {kind}=GAIT.json) "
                                f"or let the planner compute it")
            self.by_kind[kind] = usable

    def best(self, kind: str) -> Primitive:
        """The gait of the least cost per step of its kind."""
        return min(self.of(kind), key=lambda p: p.cost / abs(p.step))

    def least_cost_per_step(self, kind: str) -> float:
        return self.best(kind).cost / abs(self.best(kind).step)

    def nearest(self, kind: str, step: float) -> Primitive:
        """The gait of the kind whose step is nearest ``step`` (in ratio)."""
        return min(self.of(kind), key=lambda p: abs(math.log(abs(p.step) / max(abs(step), 1e-12))))


def _clear_of_singular(system, gait) -> bool:
    """The gait keeps the distance from the singular shapes that the optimiser holds its gaits to (none to keep
    for robots without such shapes). A moved loop could pass nearer: kinematic_snake_3's 0.3 rad turning gait,
    moved to the forward gait's anchor, passed within 6e-8 of them (limit 0.5: through the shapes where its
    wheels' axles meet) and was predicted to turn 2.3 rad a cycle; with a wheel rolling resistance of 1.5 %
    it turned 0.07 rad in Drake."""
    near = singular_distance(system, gait)
    return near is None or near["distance"] >= near["limit"] * (1 - VERIFY_SLACK)


def anchored(system, prims: PrimitiveSet) -> PrimitiveSet:
    """Every gait started at one shape, the anchor: where the cheapest forward gait passes nearest the
    cheapest turning one. Each gait is started at its phase nearest the anchor and moved (its centre
    shifted) by what it still misses, so that it passes through it, if the moved gait stays in the shape
    box, as far from the singular shapes as the optimiser keeps its gaits, keeps most of its step
    (``KEEP_STEP``) and, going forward, still goes straight (``STRAIGHT``);
    else it stays where it is, started at its phase nearest the anchor. In a shape space of two
    dimensions the loops of a forward and a turning gait cross, and the move is small; in more they
    pass each other at a distance, and a transition joins them. Every gait is measured again. Cycles of any of them then follow one another at the
    anchor with no transition."""
    prims.check(system.name)
    t = np.linspace(0.0, 2 * math.pi, 256, endpoint=False)
    rx, rt = prims.best("x").gait(t), prims.best("theta").gait(t)
    gap = np.linalg.norm(rx[:, None, :] - rt[None, :, :], axis=2)
    i, _ = np.unravel_index(int(np.argmin(gap)), gap.shape)
    anchor = rx[i]
    out: Dict[str, List[Primitive]] = {k: [] for k in KINDS}
    dense = np.linspace(0.0, 2 * math.pi, 1024, endpoint=False)
    for kind in KINDS:
        for p in prims.of(kind):
            near = phase_shifted(p.gait, nearest_phase(p.gait, anchor))
            gait = Gait(near.system, near.a0 + (anchor - near(0.0)), near.a, near.b)
            r = gait(dense)
            moved = None
            if np.all(r >= system.shape_lower) and np.all(r <= system.shape_upper) and _clear_of_singular(system, gait):
                moved = measure(system, kind, gait, p.source)
                straight = kind != "x" or abs(moved.displacement[2]) <= STRAIGHT * abs(moved.step)
                if not (straight and abs(moved.step) >= KEEP_STEP * abs(p.step)):
                    moved = None
            # A gait the move would spoil stays where it is, started nearest the anchor (a transition
            # joins it to the others).
            out[kind].append(moved if moved is not None else measure(system, kind, near, p.source))
    result = PrimitiveSet(out, anchor)
    result.check(system.name)
    return result


def family_gaits(folder: Path) -> List[Path]:
    """The gait files of a published family folder: its optimum and its members."""
    return sorted(p for p in Path(folder).glob("*.json") if p.is_file())


def load_primitives(system, sources: Dict[str, Sequence[Path]]) -> PrimitiveSet:
    """Primitives from gait files: kind -> files; a file that is not a gait of this system is a clear error."""
    from ..geometry.gait import check_gait_for

    out: Dict[str, List[Primitive]] = {k: [] for k in KINDS}
    for kind, files in sources.items():
        for path in files:
            gait = Gait.load(path)
            check_gait_for(gait, system, str(path))
            out[kind].append(measure(system, kind, gait, str(path)))
    return PrimitiveSet(out)


def published_sources(system, results: Optional[Path] = None) -> Dict[str, List[Path]]:
    """kind -> published gait files: the system's families, and its max-efficiency x gait.

    ``results``: a folder laid out as the shipped results (``gaits/``, ``gaits/families/``); None, the
    results shipped with the package (``files.shipped_results``).
    """
    from ..files.shipped_results import shipped_family, shipped_gait

    out: Dict[str, List[Path]] = {k: shipped_family(system.name, k, results) for k in KINDS}
    optimum = shipped_gait(system.name, results)
    if not out["x"] and optimum is not None and system.config.direction == "x":
        out["x"].append(optimum)
    return out


def merged(*sets: PrimitiveSet) -> PrimitiveSet:
    out: Dict[str, List[Primitive]] = {k: [] for k in KINDS}
    for s in sets:
        for k in KINDS:
            out[k] += s.of(k)
    return PrimitiveSet(out)


def primitive_step_default(kind: str) -> Optional[float]:
    """The step a primitive computed on demand is optimised for: None (the max-efficiency gait) for x; a
    turn of 0.3 rad for theta (the max-efficiency turning gaits of long chains coil the chain through
    itself)."""
    return None if kind == "x" else 0.3
