"""Write models/g1/g1_23dof.xml from the Unitree G1 29-DoF reference description.

Run once by a developer (the output is committed; nothing reads the reference at run time):

    python tools/make_g1_model.py ../shared/data/reference/g1/g1_29dof.xml models/g1/g1_23dof.xml

What it does, and why:
- keeps the kinematic tree, joint axes, limits, masses and inertias of the 29-DoF description;
- locks the six wrist joints (the paper's 23 DoF): each wrist chain is folded, with exact composite
  mass and inertia, into one jointless `*_wrist_roll_link` (the wrist keypoint) under the elbow;
- folds helper bodies (contour, sphere markers, waist support, fingers) into their parents, so the
  total mass is the reference's exactly;
- replaces meshes with primitives: capsule/box visuals, capsule limb collisions, four sphere contacts
  per foot; robot geoms collide with the floor only (contype 1, conaffinity 0);
- adds actuators and armature from `vpa_drake.robot` (one source of robot facts).
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from vpa_drake import robot  # noqa: E402

LOCKED_JOINTS = tuple(f"{side}_wrist_{axis}_joint" for side in ("left", "right") for axis in ("roll", "pitch", "yaw"))
# Bodies kept as bodies; every other body is folded (mass and inertia) into its nearest kept ancestor.
KEPT_BODIES = {"pelvis"} | {j.replace("_joint", "_link") for j in robot.JOINT_NAMES} | {
    "left_wrist_roll_link",
    "right_wrist_roll_link",
}
KEPT_BODIES.discard("waist_pitch_link")
KEPT_BODIES.add("torso_link")  # waist_pitch_joint moves torso_link


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def floats(text: str | None, default: list[float]) -> np.ndarray:
    """Parse a space-separated attribute."""
    return np.array([float(v) for v in text.split()]) if text else np.array(default, dtype=float)


def body_pose(body: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of a body in its parent."""
    return quat_to_mat(floats(body.get("quat"), [1, 0, 0, 0])), floats(body.get("pos"), [0, 0, 0])


def inertial_in_body(body: ET.Element) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, com, inertia about com) of a body's <inertial>, in the body frame."""
    inertial = body.find("inertial")
    mass = float(inertial.get("mass"))
    com = floats(inertial.get("pos"), [0, 0, 0])
    if inertial.get("fullinertia"):
        ixx, iyy, izz, ixy, ixz, iyz = floats(inertial.get("fullinertia"), [])
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    else:
        rot = quat_to_mat(floats(inertial.get("quat"), [1, 0, 0, 0]))
        inertia = rot @ np.diag(floats(inertial.get("diaginertia"), [])) @ rot.T
    return mass, com, inertia


def combine(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """Composite (mass, com, inertia about com) of rigid parts given in one frame."""
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def folded_parts(body: ET.Element, rot: np.ndarray, pos: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Inertial parts of `body` and of its folded descendants, expressed in the frame (rot, pos) maps into."""
    m, c, i = inertial_in_body(body)
    parts = [(m, rot @ c + pos, rot @ i @ rot.T)]
    for child in body.findall("body"):
        if child.get("name") in KEPT_BODIES:
            continue
        crot, cpos = body_pose(child)
        parts += folded_parts(child, rot @ crot, rot @ cpos + pos)
    return parts


def fmt(values: np.ndarray) -> str:
    """Attribute text with enough digits to keep FK exact to well below 0.1 mm."""
    return " ".join(f"{v:.9g}" for v in np.asarray(values).ravel())


def principal_inertial(mass: float, com: np.ndarray, inertia: np.ndarray) -> ET.Element:
    """An <inertial> with fullinertia (MuJoCo and Drake both read it)."""
    full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    return ET.Element("inertial", pos=fmt(com), mass=f"{mass:.9g}", fullinertia=fmt(full))


def kept_children(body: ET.Element) -> list[tuple[ET.Element, np.ndarray, np.ndarray]]:
    """Kept descendants reached through folded bodies, with their pose in `body`."""
    found = []
    for child in body.findall("body"):
        crot, cpos = body_pose(child)
        if child.get("name") in KEPT_BODIES:
            found.append((child, crot, cpos))
        else:
            for grand, grot, gpos in kept_children(child):
                found.append((grand, crot @ grot, crot @ gpos + cpos))
    return found


def mat_to_quat(rot: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    w = np.sqrt(max(0.0, 1 + rot[0, 0] + rot[1, 1] + rot[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + rot[0, 0] - rot[1, 1] - rot[2, 2])) / 2, rot[2, 1] - rot[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - rot[0, 0] + rot[1, 1] - rot[2, 2])) / 2, rot[0, 2] - rot[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - rot[0, 0] - rot[1, 1] + rot[2, 2])) / 2, rot[1, 0] - rot[0, 1])
    return np.array([w, x, y, z])


def convert_body(src: ET.Element, rot: np.ndarray, pos: np.ndarray) -> ET.Element:
    """Our <body> for a kept reference body, with its folded mass and primitive geometry."""
    name = src.get("name")
    out = ET.Element("body", name=name, pos=fmt(pos))
    if not np.allclose(rot, np.eye(3)):
        out.set("quat", fmt(mat_to_quat(rot)))
    out.append(principal_inertial(*combine(folded_parts(src, np.eye(3), np.zeros(3)))))
    joint = src.find("joint")
    if joint is not None and joint.get("name") not in LOCKED_JOINTS:
        jname = joint.get("name")
        lo, hi = floats(joint.get("range"), [])
        out.append(ET.Element("joint", name=jname, axis=joint.get("axis"), range=f"{lo:.9g} {hi:.9g}",
                              armature=f"{robot.ARMATURE[jname]:.9g}"))
    elif src.find("freejoint") is not None:
        out.append(ET.Element("freejoint", name="floating_base"))
    children = kept_children(src)
    for geom in robot_geoms(name, [p for _, _, p in children]):
        out.append(geom)
    for child, crot, cpos in children:
        out.append(convert_body(child, crot, cpos))
    return out


def capsule(name: str, start: np.ndarray, end: np.ndarray, radius: float, collide: bool) -> list[ET.Element]:
    """A visual capsule and, if `collide`, a matching collision capsule."""
    geoms = [ET.Element("geom", type="capsule", fromto=fmt(np.r_[start, end]), size=f"{radius}", **VISUAL)]
    if collide:
        geoms.append(ET.Element("geom", name=f"{name}_collision", type="capsule", fromto=fmt(np.r_[start, end]),
                                size=f"{radius * 0.9:.4g}", **COLLISION))
    return geoms


VISUAL = {"contype": "0", "conaffinity": "0", "group": "1", "density": "0", "rgba": "0.75 0.75 0.78 1"}
COLLISION = {"contype": "1", "conaffinity": "0", "group": "3", "rgba": "0.9 0.3 0.3 0.4"}
# Foot contact spheres (x, y) under each ankle roll link, from the reference's sole markers; sole at z = -0.035.
FOOT_SPHERES = ((0.12, 0.03), (0.12, -0.03), (-0.05, 0.025), (-0.05, -0.025))
FOOT_SPHERE_RADIUS = 0.01
SOLE_Z = -0.035
# Links with a collision capsule to the next kept body (limbs that hit the floor in a fall).
COLLIDING_LIMBS = ("hip_yaw_link", "knee_link", "shoulder_yaw_link", "elbow_link")


def robot_geoms(name: str, child_positions: list[np.ndarray]) -> list[ET.Element]:
    """Primitive visuals and collisions for one link."""
    if name == "pelvis":
        return [
            ET.Element("geom", type="box", pos="0 0 -0.06", size="0.07 0.11 0.06", **VISUAL),
            ET.Element("geom", name="pelvis_collision", type="box", pos="0 0 -0.06", size="0.06 0.1 0.05", **COLLISION),
        ]
    if name == "torso_link":
        return [
            ET.Element("geom", type="box", pos="0 0 0.16", size="0.07 0.1 0.12", **VISUAL),
            ET.Element("geom", type="sphere", pos="0.0 0 0.42", size="0.07", **VISUAL),
            ET.Element("geom", name="torso_collision", type="box", pos="0 0 0.16", size="0.06 0.09 0.11", **COLLISION),
            ET.Element("geom", name="head_collision", type="sphere", pos="0.0 0 0.42", size="0.06", **COLLISION),
        ]
    if name.endswith("ankle_roll_link"):
        side = name.split("_")[0]
        geoms = [ET.Element("geom", type="box", pos=f"0.035 0 {SOLE_Z + 0.015}", size="0.1 0.04 0.015", **VISUAL)]
        for k, (x, y) in enumerate(FOOT_SPHERES):
            geoms.append(ET.Element("geom", name=f"{side}_foot_contact_{k}", type="sphere",
                                    pos=fmt([x, y, SOLE_Z + FOOT_SPHERE_RADIUS]), size=f"{FOOT_SPHERE_RADIUS}",
                                    **COLLISION))
        return geoms
    if name.endswith("wrist_roll_link"):
        return [ET.Element("geom", type="sphere", pos="0.08 0 0", size="0.035", **VISUAL)]
    geoms = []
    collide = name.endswith(COLLIDING_LIMBS)
    for child in child_positions:
        if np.linalg.norm(child) > 0.05:
            geoms += capsule(name, np.zeros(3), child, 0.03 if "knee" in name or "hip" in name else 0.025, collide)
    return geoms


def actuators() -> ET.Element:
    """Position actuators: tau = Kp (ctrl - q) - Kd qdot, clipped to the effort limit (robot.py gains)."""
    act = ET.Element("actuator")
    for name in robot.JOINT_NAMES:
        act.append(ET.Element("position", name=name.replace("_joint", ""), joint=name,
                              kp=f"{robot.KP[name]:g}", kv=f"{robot.KD[name]:g}", forcelimited="true",
                              forcerange=f"{-robot.EFFORT_LIMIT[name]:g} {robot.EFFORT_LIMIT[name]:g}"))
    return act


def main(src: str, dst: str) -> None:
    """Convert `src` (reference MJCF) into `dst` (our 23-DoF primitive MJCF)."""
    ref = ET.parse(src).getroot()
    pelvis = ref.find("worldbody/body[@name='pelvis']")
    model = ET.Element("mujoco", model="g1_23dof")
    model.append(ET.Comment(" Written by tools/make_g1_model.py from the Unitree G1 29-DoF description "
                            "(Apache-2.0, via holosoma); wrists locked; primitive geometry. Do not edit by hand. "))
    model.append(ET.Element("compiler", angle="radian", autolimits="true"))
    world = ET.SubElement(model, "worldbody")
    base = convert_body(pelvis, np.eye(3), np.array([0.0, 0.0, robot.DEFAULT_BASE_HEIGHT]))
    world.append(base)
    model.append(actuators())
    ET.indent(model)
    Path(dst).write_text(ET.tostring(model, encoding="unicode") + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:3])
