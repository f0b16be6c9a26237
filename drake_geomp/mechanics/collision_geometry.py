"""Self-collision of a system's model: signed distances from Drake's SceneGraph.

The system's URDF is loaded again into a MultibodyPlant registered with a
SceneGraph, so its collision shapes and collision filters (Drake's own
filtering of bodies joined by a joint, and any ``drake:collision_filter_group``
of the file) decide which pairs of bodies may collide. ``CollisionModel``
sets a shape on that plant and asks SceneGraph for the signed distance of
every candidate pair (``ComputeSignedDistancePairwiseClosestPoints``):
positive apart, negative in penetration. The gradient of a pair's distance
with respect to the shape comes from its witness points and normal,

    d phi / d r = n_BA . (J_v(p_A) - J_v(p_B)) S_v

with J_v the translational velocity Jacobians of the witness points fixed
on their bodies (the base's pose does not change a distance, so the base
stays at the identity).
"""

from __future__ import annotations

import dataclasses as dc
from typing import List, Tuple

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

# Pairs further apart than this [m] are reported at this distance, with no
# gradient: far pairs cannot be the closest one, and Drake skips them quickly.
FAR_DISTANCE = 0.1


@dc.dataclass
class PairDistances:
    """Signed distances (P, pairs) [m] at P shapes, and their gradients (P, pairs, n) if asked."""

    distance: np.ndarray
    gradient: np.ndarray | None


class CollisionModel:
    """The system's model with its collision geometry; the candidate pairs are fixed at construction."""

    def __init__(self, system):
        self.system = system
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        system.add_model_to(plant)
        plant.Finalize()
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self.plant, self.scene_graph = plant, scene_graph
        self._plant_context = plant.GetMyMutableContextFromRoot(self._context)
        self._sg_context = scene_graph.GetMyContextFromRoot(self._context)
        inspector = scene_graph.model_inspector()
        self._inspector = inspector
        body_of = {}
        for index in range(plant.num_bodies()):
            body = plant.get_body(BodyIndex(index))
            for gid in plant.GetCollisionGeometriesForBody(body):
                body_of[gid] = body
        self._body_of = body_of
        # Candidate pairs of bodies (a body may carry several shapes).
        pairs = {}
        for a, b in inspector.GetCollisionCandidates():
            ba, bb = body_of[a], body_of[b]
            key = tuple(sorted((ba.name(), bb.name())))
            pairs.setdefault(key, (ba, bb) if key[0] == ba.name() else (bb, ba))
        self.pair_names: List[Tuple[str, str]] = sorted(pairs)
        self._pair_bodies = [pairs[k] for k in self.pair_names]
        self._pair_index = {k: i for i, k in enumerate(self.pair_names)}
        # The tracked plant's joint velocities match the system's (same URDF, same order).
        self._S_v = system.S_v
        self._q_nominal = system.q_nominal

    @property
    def num_pairs(self) -> int:
        return len(self.pair_names)

    def _set_shape(self, r):
        self.plant.SetPositions(self._plant_context, self._q_nominal + self.system.S_q @ np.asarray(r, float))

    def distances(self, shapes, gradient: bool = False, far: float = FAR_DISTANCE) -> PairDistances:
        """Signed distance of every candidate body pair at shapes (P, n) or (n,)."""
        shapes = np.atleast_2d(np.asarray(shapes, float))
        P, n = shapes.shape
        out = np.full((P, self.num_pairs), far)
        grad = np.zeros((P, self.num_pairs, n)) if gradient else None
        plant, ctx = self.plant, self._plant_context
        world = plant.world_frame()
        port = self.scene_graph.get_query_output_port()
        for p, r in enumerate(shapes):
            self._set_shape(r)
            query = port.Eval(self._sg_context)
            for pair in query.ComputeSignedDistancePairwiseClosestPoints(far):
                ba, bb = self._body_of[pair.id_A], self._body_of[pair.id_B]
                key = tuple(sorted((ba.name(), bb.name())))
                i = self._pair_index[key]
                if pair.distance >= out[p, i]:
                    continue
                out[p, i] = pair.distance
                if gradient:
                    # Witness points in their geometry frames -> in their bodies' frames.
                    X_BgA = self._inspector.GetPoseInFrame(pair.id_A)
                    X_BgB = self._inspector.GetPoseInFrame(pair.id_B)
                    p_A = X_BgA @ pair.p_ACa
                    p_B = X_BgB @ pair.p_BCb
                    JA = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, ba.body_frame(), p_A, world, world)
                    JB = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, bb.body_frame(), p_B, world, world)
                    grad[p, i] = pair.nhat_BA_W @ (JA - JB) @ self._S_v
        return PairDistances(out, grad)

    def closest(self, r) -> Tuple[float, Tuple[str, str]]:
        """The smallest signed distance at one shape and the pair of bodies it is between."""
        d = self.distances(r).distance[0]
        i = int(np.argmin(d))
        return float(d[i]), self.pair_names[i]
