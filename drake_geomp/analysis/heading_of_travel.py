"""The heading of travel: where a gait's net displacement points, as the body frame at phase 0 sees it.

A gait started at phase 0 with the body frame at the identity ends one
period at g = (x, y, theta) (SE(2)) or the rotation vector (SO(3)), both
expressed in that starting frame. Planar: the heading is the angle of
(x, y) from the frame's x axis, counter-clockwise, in degrees (the
swimmers' x axis is the middle link's; a gait whose efficiency is measured
along x may well travel off it). SO(3): the axis of the net rotation (the
unit rotation vector) in that frame, and its angle from the axis of the
requested direction (``rot_y`` for pitch).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..mechanics.system_config import COMPONENT_LABELS, direction_index

# The frame every heading is given in.
START_BODY_FRAME = "original body frame at phase 0"
# A net displacement shorter than this has no direction (a gait that goes nowhere).
NO_TRAVEL = 1e-12


def travel_heading(system, net_coords, direction: Optional[str] = None) -> dict:
    """The heading of the net displacement ``net_coords`` (3,), given in the body frame at phase 0.

    Planar: ``heading_deg`` (None if the body does not move), ``distance`` (|(x, y)|, the model's length
    unit). SO(3): ``axis`` (unit, (3,); None if it does not turn), ``angle_rad``, and ``axis_from_deg``, the
    angle of the axis from the +axis of ``direction`` (default: the system's).
    """
    v = np.asarray(net_coords, float)
    if system.planar:
        distance = math.hypot(v[0], v[1])
        heading = math.degrees(math.atan2(v[1], v[0])) if distance > NO_TRAVEL else None
        return {"frame": START_BODY_FRAME, "heading_deg": heading, "distance": distance}
    direction = direction or system.direction
    k = direction_index(system.config, direction)
    angle = float(np.linalg.norm(v))
    axis = v / angle if angle > NO_TRAVEL else None
    return {"frame": START_BODY_FRAME, "axis": None if axis is None else axis.tolist(), "angle_rad": angle,
            "axis_from": COMPONENT_LABELS[system.config.group][k],
            "axis_from_deg": None if axis is None else math.degrees(math.acos(min(1.0, max(-1.0, axis[k]))))}


def heading_text(heading: dict) -> str:
    """A heading in words, naming its frame (to follow the label ``heading``)."""
    if "heading_deg" in heading:
        if heading["heading_deg"] is None:
            return f"none (the body does not travel; {heading['frame']})"
        return f"{heading['heading_deg']:.4g} degrees from the x axis of the {heading['frame']} (counter-clockwise)"
    if heading["axis"] is None:
        return f"none (the body does not turn; {heading['frame']})"
    axis = ", ".join(f"{a:.4g}" for a in heading["axis"])
    return (f"net rotation about the axis ({axis}) of the {heading['frame']}, {heading['axis_from_deg']:.4g} "
            f"degrees from +{heading['axis_from']}")
