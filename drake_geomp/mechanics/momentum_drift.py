"""Momentum drift of a free-floating system whose angular momentum is not zero.

With total angular momentum pi about the centre of mass, constant in the
world frame, the body velocity of the body frame F (world from F: R) is

    xi = -A(r) r_dot + I_loc(r)^-1 R^T pi,

I_loc the locked inertia: the rotational inertia about the centre of mass,
in F, of every body welded at shape r. Why: the total spatial momentum in F
about F's origin is h = H xi6 + B r_dot (H the locked spatial inertia, 6x6,
A_full = H^-1 B), its linear part p; the rotation rows of H^-1 h are
I_loc^-1 (L_Fo - c x p) = I_loc^-1 L_cm, c the centre of mass in F, whatever
the linear momentum. pi = 0 gives back the connection (Shammas, Choset and
Rizzi, IJRR 2007, write the same in the body frame).

Only SO(3) systems whose constraint frames all carry the momentum metric
conserve a momentum their plant knows: planar systems are reduced to
SE(2), drag and kinematic constraints take momentum from the environment,
and the added mass of a fluid is no body of the plant.

Everything here is read off Drake: ``CalcSpatialInertia`` for I_loc and
``CalcSpatialMomentumInWorldAboutPoint`` for the initial momentum.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable

from ..errors import UserError
from .system_model import joint_coordinates

# Why a constraint frame's metric leaves no momentum of the plant conserved.
_TAKES_MOMENTUM = {
    "drag": "drag frames: the surrounding fluid takes momentum from the body",
    "nonslip": "wheels (nonslip frames): the ground takes momentum from the body",
    "nonslip_nonslide": "wheels (nonslip frames): the ground takes momentum from the body",
    "fluid_added_momentum": "added-mass frames: the fluid carries momentum no body of the plant has",
}


def no_conserved_momentum(system) -> str:
    """Why ``system`` has no conserved angular momentum to drift with, or '' when it has one."""
    metrics = {fc.config.metric for fc in system.constraint_frames}
    reasons = sorted({_TAKES_MOMENTUM[m] for m in metrics if m in _TAKES_MOMENTUM})
    if reasons:
        return f"it has {'; '.join(reasons)}"
    if system.config.group != "SO3":
        return f"it moves in the plane ({system.config.group}); the drift is for free-floating SO3 systems"
    return ""


def check_conserved_momentum(system, what: str = "an initial angular velocity") -> None:
    """Raise UserError unless the system conserves its angular momentum (free-floating, momentum metric)."""
    why = no_conserved_momentum(system)
    if why:
        raise UserError(f"{system.name}: {what} needs a free-floating system with conserved angular momentum, "
                        f"and this one has none: {why}; leave the option out")


def _bodies(plant):
    return [BodyIndex(i) for i in range(1, plant.num_bodies())]


def _posed(system, r):
    """The shape r (n,), checked, and this module's own Context of the plant (made once, kept in the
    system's ``model_cache``) posed at it."""
    r = system.check_shape(r)[0]
    ctx = system.model_cache.get("momentum_drift_context")
    if ctx is None:
        ctx = system.model_cache["momentum_drift_context"] = system.create_context()
    system.set_shape(ctx, r)
    return r, ctx


def locked_inertia(system, r) -> np.ndarray:
    """I_loc (3, 3): rotational inertia about the centre of mass, in the body frame, at shape r (n,).

    Every body of the plant welded where the shape puts it (rotor bodies
    included), from Drake's ``CalcSpatialInertia`` about F's origin, shifted
    to the centre of mass.
    """
    plant = system.plant
    _, ctx = _posed(system, r)
    M_SFo_F = plant.CalcSpatialInertia(ctx, system.frame_F0, _bodies(plant))
    return M_SFo_F.Shift(M_SFo_F.get_com()).CalcRotationalInertia().CopyToFullMatrix3()


def drift_velocity(system, r, R, pi) -> np.ndarray:
    """I_loc(r)^-1 R^T pi (3,): the body angular velocity that momentum pi (world frame) adds at orientation R."""
    return np.linalg.solve(locked_inertia(system, r), np.asarray(R, float).T @ np.asarray(pi, float))


def body_velocity(system, r, r_dot, R, pi) -> np.ndarray:
    """xi = -A(r) r_dot + I_loc(r)^-1 R^T pi (3,), the body angular velocity with momentum."""
    return -system.local_connection(r) @ np.asarray(r_dot, float) + drift_velocity(system, r, R, pi)


class InitialMomentum(NamedTuple):
    """A start with the base turning: the plant velocities, the momentum, the body frame's orientation.

    ``v`` (nv,) the plant's generalized velocities (the shape moving at
    r_dot, the body frame turning at omega, the centre of mass at rest
    unless a linear velocity was given);
    ``pi`` (3,) the angular momentum about the centre of mass in the body
    frame at the start (the world frame of the reconstruction, which starts
    at the identity); ``pi_world`` (3,) the same in the plant's world frame;
    ``R_WF`` (3, 3) the body frame's orientation in the plant's world.
    """

    v: np.ndarray
    pi: np.ndarray
    pi_world: np.ndarray
    R_WF: np.ndarray


def base_velocities(system, ctx, r_dot, xi6) -> np.ndarray:
    """Plant velocities (nv,): joints at S_v r_dot, the floating base solved so the body frame has xi6 = (w, v) in F.

    ``ctx``: a Context of the plant posed at the shape (any base pose).
    """
    plant, F0 = system.plant, system.frame_F0
    base, _, joints = joint_coordinates(plant)
    J = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, F0, np.zeros(3), plant.world_frame(), F0)
    v = system.S_v @ np.asarray(r_dot, float)
    v[base] = np.linalg.solve(J[:, base], np.asarray(xi6, float) - J[:, joints] @ v[joints])
    return v


def initial_momentum(system, r, r_dot, omega, linear_velocity=None) -> InitialMomentum:
    """The momentum of the plant at shape r moving at r_dot, its body frame turning at omega (3,) in F.

    Ground truth from Drake: the momentum is
    ``CalcSpatialMomentumInWorldAboutPoint`` about the centre of mass.
    ``linear_velocity`` (3,): the body frame origin's velocity, in F; None
    chooses it so the centre of mass is at rest. The angular momentum about
    the centre of mass does not depend on it (a uniform velocity u of every
    body adds m u to the linear momentum and nothing to the angular one).
    """
    check_conserved_momentum(system)
    plant = system.plant
    r, ctx = _posed(system, r)
    omega = np.asarray(omega, float).reshape(3)
    R_WF = plant.CalcRelativeTransform(ctx, plant.world_frame(), system.frame_F0).rotation().matrix()
    given = linear_velocity is not None
    xi6 = np.concatenate([omega, np.asarray(linear_velocity, float).reshape(3) if given else np.zeros(3)])
    if not given:
        plant.SetVelocities(ctx, base_velocities(system, ctx, r_dot, xi6))
        p_W = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, np.zeros(3)).translational()
        xi6[3:] -= R_WF.T @ p_W / plant.CalcTotalMass(ctx)
    v = base_velocities(system, ctx, r_dot, xi6)
    plant.SetVelocities(ctx, v)
    h = plant.CalcSpatialMomentumInWorldAboutPoint(ctx, plant.CalcCenterOfMassPositionInWorld(ctx))
    pi_world = h.rotational().copy()
    plant.SetVelocities(ctx, np.zeros(plant.num_velocities()))
    return InitialMomentum(v, R_WF.T @ pi_world, pi_world, R_WF)


def momentum_of(system, r, r_dot, omega) -> np.ndarray:
    """pi = I_loc(r) (omega + A(r) r_dot) (3,) in the body frame: the closed form ``initial_momentum`` measures."""
    return locked_inertia(system, r) @ (np.asarray(omega, float) + system.local_connection(r) @ np.asarray(r_dot, float))
