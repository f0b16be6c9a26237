"""What the command line reports of the momentum drift: at a shape, and over one period of a gait.

The start: the body frame turning at omega (its angular velocity in the body
frame at t = 0), the shape moving as the gait says, the centre of mass at
rest; its angular momentum pi about the centre of mass comes from Drake
(``mechanics.momentum_drift.initial_momentum``) and stays constant in the
world frame, the body frame at the start. The displacement with drift is the
reconstruction of ``simulation.reconstruction`` with that momentum.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from ..geometry.displacement import check_usable_gait
from ..mechanics.momentum_drift import check_conserved_momentum, initial_momentum, locked_inertia
from ..simulation.reconstruction import simulate_gait


def check_angular_velocity(omega, option: str = "--initial-angular-velocity") -> np.ndarray:
    """omega as (3,) finite numbers [rad/s]; raise UserError naming ``option`` otherwise."""
    values = np.asarray(omega, float).ravel()
    if values.shape != (3,) or not np.all(np.isfinite(values)):
        raise UserError(f"{option} needs three finite numbers wx,wy,wz [rad/s] (the body frame's angular velocity "
                        f"in the body frame), got {np.asarray(omega).ravel().tolist()}; e.g. {option} 0,0.5,0")
    return values


def drift_at_shape(system, r, omega) -> dict:
    """The locked inertia at shape r, the momentum of omega with the shape at rest, and the drift it gives."""
    check_conserved_momentum(system)
    omega = check_angular_velocity(omega)
    start = initial_momentum(system, r, np.zeros(system.n), omega)
    inertia = locked_inertia(system, r)
    return {
        "initial_angular_velocity": omega.tolist(),
        "locked_inertia": inertia.tolist(),
        "momentum": start.pi.tolist(),
        "drift_per_momentum": np.linalg.inv(inertia).tolist(),
        # I_loc^-1 R^T pi at R = identity: the body velocity of the momentum alone.
        "drift": np.linalg.solve(inertia, start.pi).tolist(),
    }


def drift_displacement_report(system, gait, omega, period: float, source: str = "gait") -> dict:
    """One period of ``period`` seconds from the identity, the base turning at omega at t = 0."""
    check_conserved_momentum(system)
    omega = check_angular_velocity(omega)
    if not (np.isfinite(period) and period > 0):
        raise UserError(f"--period {period!r}: give the gait's period in seconds, a positive number, e.g. --period 1")
    check_usable_gait(system, gait, source)
    rate = 2 * np.pi / period
    start = initial_momentum(system, gait(0.0), rate * gait(0.0, 1), omega)
    result = simulate_gait(system, gait, momentum=start.pi, period=period)
    return {
        "initial_angular_velocity": omega.tolist(),
        "period": float(period),
        "momentum": start.pi.tolist(),
        "momentum_norm": float(np.linalg.norm(start.pi)),
        "exact": result.coords.tolist(),
    }
