"""Cassie's URDF from its physical facts (the ``cassie_model_facts v1`` JSON): no meshes, an open-loop tree."""

from __future__ import annotations

import numpy as np

from drake_geomp.mechanics.chain_models import capsule_collision_xml, inertial_xml

CASSIE_HEADER = """<?xml version="1.0"?>
<!--
  Cassie (Agility Robotics) as an open-loop tree for a Drake MultibodyPlant,
  pelvis as the floating base, no meshes.
  Written by models/build_models.py from the physical facts of the
  UMich-BipedLab cassie_description kinematics (joint origins, axes, limits)
  and its link masses and centres of mass.
  INERTIAS: the source URDF's six numbers are really inertias about the link
  frame origin with flipped product signs; the values below are the
  COM-CORRECTED inertia tensors about each link's centre of mass (checked
  against the independent cassie-mujoco-sim model to < 1 %). Total 31.884 kg.
  Closed-loop parts (achilles rod, springs, plantar rod) are omitted as in the
  source; the tarsus (ankle_joint) is coupled to the knee in the system files.
  JOINT RANGES: the source's limits; the passive knee_to_shin and ankle_joint,
  which the source bounds only by +-100 rad placeholders, get the range of the
  same joint in the MuJoCo model (tarsus 0.8727 to 2.9671 rad).
-->
"""


def _bone_visual(vector, radius=0.012):
    """A cylinder from a link's origin to ``vector`` (a child joint's origin), for drawings."""
    from pydrake.math import RollPitchYaw, RotationMatrix

    d = np.asarray(vector, float)
    length = float(np.linalg.norm(d))
    if length < 1e-6:
        return ""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d / length)
    s, c = np.linalg.norm(axis), float(z @ d / length)
    if s < 1e-9:
        R = RotationMatrix() if c > 0 else RotationMatrix.MakeXRotation(np.pi)
    else:
        from pydrake.common.eigen_geometry import AngleAxis

        R = RotationMatrix(AngleAxis(np.arctan2(s, c), axis / s))
    rpy = RollPitchYaw(R).vector()
    mid = d / 2
    return (f'    <visual>\n      <origin xyz="{mid[0]:.6g} {mid[1]:.6g} {mid[2]:.6g}" rpy="{rpy[0]:.6g} {rpy[1]:.6g} {rpy[2]:.6g}"/>\n'
            f'      <geometry><cylinder radius="{radius}" length="{length:.6g}"/></geometry>\n    </visual>\n')


# Collision shapes of Cassie (no meshes): the pelvis a box (centre, size in
# its frame), every leg link a capsule along its bone (to its child joint's
# origin) of this radius [m], the hip a sphere around the pitch motor, the
# foot a capsule along the toe's y axis (forward). Sized to the robot's
# housings, rods and foot.
CASSIE_PELVIS_BOX = ((0.03, 0.0, 0.07), (0.2, 0.16, 0.12))
CASSIE_LINK_RADII = {"pelvis_rotation": 0.035, "hip": 0.04, "thigh": 0.035, "knee": 0.025,
                     "shin": 0.025, "tarsus": 0.02, "toe": 0.015}
CASSIE_FOOT = ((0.0, -0.04, 0.0), (0.0, 0.08, 0.0))
# Links that touch by construction around each joint region of a leg
# ({s}: left or right); the pairs inside a group are never checked.
CASSIE_FILTER_GROUPS = {"hip": ("pelvis", "{s}_pelvis_rotation", "{s}_hip", "{s}_thigh"),
                        "knee": ("{s}_thigh", "{s}_knee", "{s}_shin"),
                        "ankle": ("{s}_shin", "{s}_tarsus", "{s}_toe")}


def _cassie_collision(name, joints):
    if name == "pelvis":
        (cx, cy, cz), (sx, sy, sz) = CASSIE_PELVIS_BOX
        return (f'    <collision>\n      <origin xyz="{cx:.6g} {cy:.6g} {cz:.6g}" rpy="0 0 0"/>\n'
                f'      <geometry><box size="{sx:.6g} {sy:.6g} {sz:.6g}"/></geometry>\n    </collision>\n')
    part = name.split("_", 1)[1] if name.startswith(("left_", "right_")) else name
    if part not in CASSIE_LINK_RADII:
        return ""
    if part == "toe":
        return capsule_collision_xml(*CASSIE_FOOT, CASSIE_LINK_RADII[part])
    children = [j["origin_xyz"] for j in joints.values() if j["parent"] == name]
    end = children[0] if children else [0.0, 0.0, 0.0]
    return capsule_collision_xml([0.0, 0.0, 0.0], end, CASSIE_LINK_RADII[part])


def _physical_range(joint: dict):
    """(lower, upper) [rad] of a joint: the source's limits, or where the source has only
    placeholders (+-100 rad on the passive knee-to-shin spring and the tarsus), the range
    of the same joint in the MuJoCo model (the tarsus ends at 2.967 rad, where the
    achilles four-bar stops it)."""
    lim = joint["limits_in_source"]
    if lim.get("placeholder_unbounded"):
        lower, upper = joint["mujoco_equivalent"]["range_rad"]
        return lower, upper
    return lim["lower"], lim["upper"]


def cassie_urdf(facts: dict) -> str:
    """Cassie URDF text from the facts JSON (``cassie_model_facts v1``).

    Every actuated joint gets a transmission (a Drake JointActuator with the
    motor's rotor inertia and gear ratio, ``drake:rotor_inertia`` and
    ``drake:gear_ratio``: reflected inertia N^2 J, used only with a system
    file's ``rotor_inertia: true``, mechanics/rotors.py) whose effort limit
    is the joint-side peak torque (motor peak torque times gear ratio) and
    the joint speed limit of the facts; the
    passive joints keep effort 0 and no actuator. Every joint carries its
    physical range (``_physical_range``): the coupled tarsus and the locked
    knee-to-shin spring too, so the plant's limits hold every joint. Collision shapes and
    filter groups: see CASSIE_PELVIS_BOX, CASSIE_LINK_RADII and
    CASSIE_FILTER_GROUPS.
    """
    links, joints = facts["links"], facts["joints"]
    out = [CASSIE_HEADER, '<robot name="cassie" xmlns:drake="http://drake.mit.edu">\n']
    for name, link in links.items():
        out.append(f'  <link name="{name}">\n')
        if link["mass"] > 0:
            inertia = link["inertia_about_com_corrected"]
            out.append(inertial_xml(link["mass"], link["com_xyz"], inertia["ixx"], inertia["iyy"], inertia["izz"],
                                 inertia["ixy"], inertia["ixz"], inertia["iyz"]))
            out.append('    <visual><geometry><sphere radius="0.025"/></geometry></visual>\n')
        # Stick-and-link drawing: a bone to every child joint (and the toe's tip).
        for j in joints.values():
            if j["parent"] == name:
                out.append(_bone_visual(j["origin_xyz"]))
        if name.endswith("_toe"):
            out.append(_bone_visual([0.0, 0.06, 0.0]))
        out.append(_cassie_collision(name, joints))
        out.append("  </link>\n")
    actuated = []
    for name, j in joints.items():
        kind = "fixed" if j["type_in_source"] == "fixed" else "revolute"
        xyz = " ".join(f"{v:.12g}" for v in j["origin_xyz"])
        rpy = " ".join(f"{v:.12g}" for v in j["origin_rpy"])
        out.append(f'  <joint name="{name}" type="{kind}">\n    <parent link="{j["parent"]}"/>\n    <child link="{j["child"]}"/>\n'
                   f'    <origin xyz="{xyz}" rpy="{rpy}"/>\n')
        if kind == "revolute":
            axis = " ".join(f"{v:.12g}" for v in j["axis"])
            lim = j["limits_in_source"]
            lower, upper = _physical_range(j)
            effort = 0.0
            if j["role"] == "actuated":
                t = j["transmission"]
                effort = lim["effort_motor_side_Nm"] * t["gear_ratio"]
                actuated.append(name)
            out.append(f'    <axis xyz="{axis}"/>\n    <limit lower="{lower}" upper="{upper}" '
                       f'effort="{effort:.12g}" velocity="{lim["velocity_rad_s"]}"/>\n')
        out.append("  </joint>\n")
    for name in actuated:
        t = joints[name]["transmission"]
        out.append(f'  <transmission name="{name}_transmission">\n    <type>transmission_interface/SimpleTransmission</type>\n'
                   f'    <joint name="{name}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>\n'
                   f'    <actuator name="{name}_motor"><drake:rotor_inertia value="{t["motor_rotor_inertia_kgm2"]:.12g}"/>'
                   f'<drake:gear_ratio value="{t["gear_ratio"]:.12g}"/></actuator>\n'
                   '  </transmission>\n')
    for side in ("left", "right"):
        for group, members in CASSIE_FILTER_GROUPS.items():
            gname = f"{side}_{group}"
            out.append(f'  <drake:collision_filter_group name="{gname}">\n')
            out.extend(f'    <drake:member link="{m.format(s=side)}"/>\n' for m in members)
            out.append(f'    <drake:ignored_collision_filter_group name="{gname}"/>\n  </drake:collision_filter_group>\n')
    out.append("</robot>\n")
    return "".join(out)
