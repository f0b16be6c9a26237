"""Singular shapes are a constraint: a gait keeps a stated distance from where its constraints lose rank.

Where the constraint frames stop determining the body velocity (the
3-link kinematic snake at r1 = r2, where its three wheel axles meet at one
point), ``H = J_g^T W J_g`` loses rank and the connection diverges: a gait
through such a shape has an unbounded "efficiency" that no robot can run.
The distance from that set is measured by H's inverse condition number
``lambda_min / lambda_max`` (``LocomotionSystem.pfaffian_conditioning``),
relative to its median over the shape box (the system's typical
conditioning, so the measure has no units). A gait keeps it at least
``SINGULAR_DISTANCE`` at every sampled phase.

Only systems whose constraints are nonholonomic (the kinematic metric:
wheels) have such a set; drag and momentum metrics are positive definite
at every shape.
"""

from __future__ import annotations

import weakref
from typing import Optional

import numpy as np

from ..geometry.gait import uniform_phases
from .executable_constraints import ConstraintBlock

# The least conditioning a gait keeps, as a fraction of the system's median
# over its shape box (on the 3-link kinematic snake about 0.2 rad from r1 = r2).
SINGULAR_DISTANCE = 0.5
# Phases at which the optimiser holds it, and at which a result is checked.
# Near the singular set the conditioning falls as the square of the
# distance, so a fast stretch of gait can dip between sparse samples: at 64
# the 3-link snake's turning optimum came within 4e-4 between them.
CONSTRAINT_SAMPLES = 256
VERIFY_SAMPLES = 1024
# A trial gait that comes within this fraction of the stated distance is
# no gait for the solver (the unusable cost; its line search backs away):
# there the connection diverges and the efficiency reads thousands, and a
# quasi-Newton step drawn to it jumps across the singular set (the 3-link
# snake's turning loops, which then ran through r = 0). The constraint
# itself still holds the stated distance.
UNUSABLE_FRACTION = 0.1
# The check of a result allows this fraction below the limit: the solver
# holds it at CONSTRAINT_SAMPLES phases, the check looks between them.
VERIFY_SLACK = 0.02
# Random shapes (fixed seed) over the box that set the median.
BOX_SAMPLES = 256


# typical_conditioning per system, kept while the system lives.
_TYPICAL: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def has_singular_shapes(system) -> bool:
    """Whether the system's constraint frames can lose rank (wheels: the kinematic metric)."""
    return system.metric_kind == "kinematic"


def typical_conditioning(system) -> float:
    """The median inverse condition number of H over the shape box (fixed random shapes), once per system."""
    cached = _TYPICAL.get(system)
    if cached is None:
        lo, hi = system.shape_box
        r = np.random.default_rng(0).uniform(lo, hi, (BOX_SAMPLES, system.n))
        cached = _TYPICAL[system] = float(np.median(system.pfaffian_conditioning(r)[0]))
    return cached


def singular_distance(system, gait, samples: int = VERIFY_SAMPLES) -> Optional[dict]:
    """The gait's least distance from the singular shapes (relative conditioning) and where, or None if it has none."""
    if not has_singular_shapes(system):
        return None
    phases = uniform_phases(samples)
    ratio, _ = system.pfaffian_conditioning(gait(phases))
    relative = ratio / typical_conditioning(system)
    i = int(np.argmin(relative))
    return {"distance": float(relative[i]), "phase": float(phases[i]), "shape": gait(phases[i]).tolist(),
            "limit": SINGULAR_DISTANCE}


def singular_block(system, param, samples: int = CONSTRAINT_SAMPLES) -> Optional[ConstraintBlock]:
    """At each sampled phase, the relative conditioning at least SINGULAR_DISTANCE (None if the system has no singular shapes).

    A hard constraint: a stopped run's best gait is never one that breaks it
    while another evaluated gait does not (``EvaluationLog.record``).
    """
    if not has_singular_shapes(system):
        return None
    phases = uniform_phases(samples)
    B = param.basis(phases)  # (M, n, nc)
    P = param.P
    scale = 1.0 / typical_conditioning(system)

    def evaluate(z):
        # The solver holds the square root: the conditioning falls as the
        # square of the distance from the singular set, its root linearly,
        # so the linearised constraint does not step across the set.
        r = np.einsum("tic,c->ti", B, P @ z)
        ratio, grad = system.pfaffian_conditioning(r)
        root = np.sqrt(np.maximum(ratio * scale, 1e-300))
        return root, (0.5 * scale / root)[:, None] * np.einsum("ti,tic->tc", grad, B) @ P

    bound = np.sqrt(SINGULAR_DISTANCE)
    return ConstraintBlock("singular shapes", np.full(samples, bound), np.full(samples, np.inf), evaluate,
                           unusable_below=float(np.sqrt(UNUSABLE_FRACTION * SINGULAR_DISTANCE)))


def singular_violation(system, gait) -> Optional[tuple]:
    """(constraint, value, limit, message) if the gait comes closer to the singular shapes than allowed."""
    d = singular_distance(system, gait)
    if d is None or d["distance"] >= SINGULAR_DISTANCE * (1 - VERIFY_SLACK):
        return None
    return ("singular shapes", d["distance"], SINGULAR_DISTANCE,
            f"the gait comes within {d['distance']:.3g} (relative conditioning of J_g^T W J_g, limit "
            f"{SINGULAR_DISTANCE:g}) of the shapes where the constraints lose rank, at phase {d['phase']:.3f} rad, "
            f"shape {np.round(d['shape'], 4).tolist()}")
