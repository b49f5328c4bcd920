"""Write a robot's primitive MJCF (models/<robot>/) from its reference description (MJCF or URDF).

Run once per robot by a developer (the output is committed; nothing reads the reference at run time):

    python tools/make_robot_model.py g1 ../shared/data/reference/g1/g1_29dof.xml models/g1/g1_23dof.xml
    python tools/make_robot_model.py h1 ../shared/data/reference/h1/h1_19dof.urdf models/h1/h1_19dof.xml

What it does, and why:
- keeps the kinematic tree, joint axes, limits, masses and inertias of the reference description (a URDF is read
  into the same body tree as an MJCF: joint origins become body poses, inertias are turned into the body frame);
- keeps the spec's joints and locks every other one (the G1's six wrist joints: the paper's 23 DoF): the bodies
  kept are the root, those a kept joint moves and the keypoint bodies (the G1's folded wrist chain, the H1's hand
  point); every other body (contour, sphere markers, waist support, fingers, sensors) is folded, with exact
  composite mass and inertia, into its nearest kept ancestor, so the total mass is the reference's exactly;
- replaces meshes with primitives: capsule/box visuals, capsule limb collisions, four sphere contacts per foot
  (the spec's sole spheres); robot geoms collide with the floor only (contype 1, conaffinity 0);
- adds actuators and armature from the robot's spec (vpa_drake/robots/, one source of robot facts).

The per-robot tables (TABLES) hold only what is about the drawing: trunk and foot boxes, which limbs collide.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from vpa_drake.robots import get_robot  # noqa: E402
from vpa_drake.robots.spec import RobotSpec  # noqa: E402


@dataclass(frozen=True)
class Table:
    """A robot's drawing: primitive trunk and foot geometry (MJCF attribute text), and which limbs collide.

    Attributes:
        source: What the comment at the top of the model says it was written from.
        pelvis: (pos, visual size, collision size) of the pelvis box.
        torso: (pos, visual size, collision size) of the torso box.
        head: (pos, visual radius, collision radius) of the head sphere, on the torso link.
        foot_box: (x of its centre, size) of the foot's visual box, its bottom 5 mm above the sole.
        hand: (pos, radius) of the visual sphere on each wrist keypoint body.
        colliding_limbs: Link name endings whose capsule to the next kept body also collides (limbs that hit
            the floor in a fall).
    """

    source: str
    pelvis: tuple[str, str, str]
    torso: tuple[str, str, str]
    head: tuple[str, str, str]
    foot_box: tuple[str, str]
    hand: tuple[str, str]
    colliding_limbs: tuple[str, ...]


TABLES = {
    "g1": Table(
        source="the Unitree G1 29-DoF description (Apache-2.0, via holosoma); wrists locked",
        pelvis=("0 0 -0.06", "0.07 0.11 0.06", "0.06 0.1 0.05"),
        torso=("0 0 0.16", "0.07 0.1 0.12", "0.06 0.09 0.11"),
        head=("0.0 0 0.42", "0.07", "0.06"),
        foot_box=("0.035", "0.1 0.04 0.015"),
        hand=("0.08 0 0", "0.035"),
        colliding_limbs=("hip_yaw_link", "knee_link", "shoulder_yaw_link", "elbow_link"),
    ),
    "h1": Table(
        source="the Unitree H1 19-DoF description (Apache-2.0, holosoma-retargeting 0.1.0)",
        pelvis=("0 0 -0.06", "0.08 0.13 0.07", "0.07 0.12 0.06"),
        torso=("0 0 0.25", "0.08 0.12 0.2", "0.07 0.1 0.19"),
        head=("0.045 0 0.64", "0.08", "0.07"),
        foot_box=("0.05", "0.16 0.035 0.015"),
        hand=("0 0 0", "0.035"),
        colliding_limbs=("hip_pitch_link", "knee_link", "shoulder_yaw_link", "elbow_link"),
    ),
}
VISUAL = {"contype": "0", "conaffinity": "0", "group": "1", "density": "0", "rgba": "0.75 0.75 0.78 1"}
COLLISION = {"contype": "1", "conaffinity": "0", "group": "3", "rgba": "0.9 0.3 0.3 0.4"}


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


def rpy_to_mat(rpy: np.ndarray) -> np.ndarray:
    """URDF's roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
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


def fmt(values: np.ndarray) -> str:
    """Attribute text with enough digits to keep FK exact to well below 0.1 mm."""
    return " ".join(f"{v:.9g}" for v in np.asarray(values).ravel())


def mat_to_quat(rot: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    w = np.sqrt(max(0.0, 1 + rot[0, 0] + rot[1, 1] + rot[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + rot[0, 0] - rot[1, 1] - rot[2, 2])) / 2, rot[2, 1] - rot[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - rot[0, 0] + rot[1, 1] - rot[2, 2])) / 2, rot[0, 2] - rot[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - rot[0, 0] - rot[1, 1] + rot[2, 2])) / 2, rot[1, 0] - rot[0, 1])
    return np.array([w, x, y, z])


def urdf_root_body(path: str) -> ET.Element:
    """A URDF as an MJCF-style body tree (the root link's <body>, a <freejoint> on it): each joint's origin becomes
    its child body's pos/quat, a revolute joint a <joint> (axis, range), each <inertial> one with fullinertia in
    the body frame (links without one: massless)."""
    robot = ET.parse(path).getroot()
    links = {link.get("name"): link for link in robot.findall("link")}
    joints = defaultdict(list)  # parent link -> its joints, in file order
    for joint in robot.findall("joint"):
        joints[joint.find("parent").get("link")].append(joint)
    children = {joint.find("child").get("link") for joint in robot.findall("joint")}
    (root,) = [name for name in links if name not in children]

    def body(name: str, joint: ET.Element | None) -> ET.Element:
        out = ET.Element("body", name=name)
        if joint is None:
            ET.SubElement(out, "freejoint")
        else:
            origin = joint.find("origin")
            out.set("pos", fmt(floats(origin.get("xyz"), [0, 0, 0])))
            out.set("quat", fmt(mat_to_quat(rpy_to_mat(floats(origin.get("rpy"), [0, 0, 0])))))
            if joint.get("type") == "revolute":
                limit = joint.find("limit")
                ET.SubElement(
                    out,
                    "joint",
                    name=joint.get("name"),
                    axis=joint.find("axis").get("xyz"),
                    range=f"{limit.get('lower')} {limit.get('upper')}",
                )
        inertial = links[name].find("inertial")
        if inertial is None:
            ET.SubElement(out, "inertial", pos="0 0 0", mass="0", fullinertia="0 0 0 0 0 0")
        else:
            origin = inertial.find("origin")
            rot = rpy_to_mat(floats(origin.get("rpy") if origin is not None else None, [0, 0, 0]))
            i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
            tensor = (
                rot
                @ np.array(
                    [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]]
                )
                @ rot.T
            )
            full = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]
            ET.SubElement(
                out,
                "inertial",
                pos=origin.get("xyz") if origin is not None else "0 0 0",
                mass=inertial.find("mass").get("value"),
                fullinertia=fmt(full),
            )
        for child in joints[name]:
            out.append(body(child.find("child").get("link"), child))
        return out

    return body(root, None)


class ModelWriter:
    """Converts a reference body tree into the robot's primitive MJCF."""

    def __init__(self, spec: RobotSpec, table: Table, root: ET.Element):
        self.spec, self.table, self.root = spec, table, root
        moved = {
            body.get("name")
            for body in root.iter("body")
            if any(j.get("name") in spec.joint_names for j in body.findall("joint"))
        }
        # Bodies kept as bodies; every other body is folded (mass and inertia) into its nearest kept ancestor.
        self.kept = {spec.root_body} | moved | set(spec.keypoint_bodies.values())

    def folded_parts(
        self, body: ET.Element, rot: np.ndarray, pos: np.ndarray
    ) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """Inertial parts of `body` and of its folded descendants, in the frame (rot, pos) maps into."""
        m, c, i = inertial_in_body(body)
        parts = [(m, rot @ c + pos, rot @ i @ rot.T)]
        for child in body.findall("body"):
            if child.get("name") in self.kept:
                continue
            crot, cpos = body_pose(child)
            parts += self.folded_parts(child, rot @ crot, rot @ cpos + pos)
        return parts

    def kept_children(self, body: ET.Element) -> list[tuple[ET.Element, np.ndarray, np.ndarray]]:
        """Kept descendants reached through folded bodies, with their pose in `body`."""
        found = []
        for child in body.findall("body"):
            crot, cpos = body_pose(child)
            if child.get("name") in self.kept:
                found.append((child, crot, cpos))
            else:
                for grand, grot, gpos in self.kept_children(child):
                    found.append((grand, crot @ grot, crot @ gpos + cpos))
        return found

    def convert_body(self, src: ET.Element, rot: np.ndarray, pos: np.ndarray) -> ET.Element:
        """Our <body> for a kept reference body, with its folded mass and primitive geometry."""
        name = src.get("name")
        out = ET.Element("body", name=name, pos=fmt(pos))
        if not np.allclose(rot, np.eye(3)):
            out.set("quat", fmt(mat_to_quat(rot)))
        mass, com, inertia = combine(self.folded_parts(src, np.eye(3), np.zeros(3)))
        full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        out.append(ET.Element("inertial", pos=fmt(com), mass=f"{mass:.9g}", fullinertia=fmt(full)))
        joint = src.find("joint")
        if joint is not None and joint.get("name") in self.spec.joint_names:
            jname = joint.get("name")
            lo, hi = floats(joint.get("range"), [])
            out.append(
                ET.Element(
                    "joint",
                    name=jname,
                    axis=joint.get("axis"),
                    range=f"{lo:.9g} {hi:.9g}",
                    armature=f"{self.spec.armature[jname]:.9g}",
                )
            )
        elif src.find("freejoint") is not None:
            out.append(ET.Element("freejoint", name="floating_base"))
        children = self.kept_children(src)
        for geom in self.geoms(name, [p for _, _, p in children]):
            out.append(geom)
        for child, crot, cpos in children:
            out.append(self.convert_body(child, crot, cpos))
        return out

    def geoms(self, name: str, child_positions: list[np.ndarray]) -> list[ET.Element]:
        """Primitive visuals and collisions for one link."""
        t, spec = self.table, self.spec
        if name == spec.root_body:
            return [
                ET.Element("geom", type="box", pos=t.pelvis[0], size=t.pelvis[1], **VISUAL),
                ET.Element("geom", name="pelvis_collision", type="box", pos=t.pelvis[0], size=t.pelvis[2], **COLLISION),
            ]
        if name == spec.oriented_bodies["chest"]:
            return [
                ET.Element("geom", type="box", pos=t.torso[0], size=t.torso[1], **VISUAL),
                ET.Element("geom", type="sphere", pos=t.head[0], size=t.head[1], **VISUAL),
                ET.Element("geom", name="torso_collision", type="box", pos=t.torso[0], size=t.torso[2], **COLLISION),
                ET.Element("geom", name="head_collision", type="sphere", pos=t.head[0], size=t.head[2], **COLLISION),
            ]
        for side, foot in spec.foot_bodies.items():
            if name == foot:
                sole_z = min(c[2] for c in spec.sole_spheres) - spec.sole_sphere_radius
                geoms = [
                    ET.Element(
                        "geom", type="box", pos=f"{t.foot_box[0]} 0 {sole_z + 0.015}", size=t.foot_box[1], **VISUAL
                    )
                ]
                for k, centre in enumerate(spec.sole_spheres):
                    geoms.append(
                        ET.Element(
                            "geom",
                            name=f"{side}_foot_contact_{k}",
                            type="sphere",
                            pos=fmt(centre),
                            size=f"{spec.sole_sphere_radius}",
                            **COLLISION,
                        )
                    )
                return geoms
        if name in (spec.keypoint_bodies["left_wrist"], spec.keypoint_bodies["right_wrist"]):
            return [ET.Element("geom", type="sphere", pos=t.hand[0], size=t.hand[1], **VISUAL)]
        geoms = []
        collide = name.endswith(t.colliding_limbs)
        for child in child_positions:
            if np.linalg.norm(child) > 0.05:
                radius = 0.03 if "knee" in name or "hip" in name else 0.025
                geoms.append(
                    ET.Element(
                        "geom", type="capsule", fromto=fmt(np.r_[np.zeros(3), child]), size=f"{radius}", **VISUAL
                    )
                )
                if collide:
                    geoms.append(
                        ET.Element(
                            "geom",
                            name=f"{name}_collision",
                            type="capsule",
                            fromto=fmt(np.r_[np.zeros(3), child]),
                            size=f"{radius * 0.9:.4g}",
                            **COLLISION,
                        )
                    )
        return geoms

    def actuators(self) -> ET.Element:
        """Position actuators: tau = Kp (ctrl - q) - Kd qdot, clipped to the effort limit (the spec's gains)."""
        spec = self.spec
        act = ET.Element("actuator")
        for name in spec.joint_names:
            act.append(
                ET.Element(
                    "position",
                    name=name.replace("_joint", ""),
                    joint=name,
                    kp=f"{spec.kp[name]:g}",
                    kv=f"{spec.kd[name]:g}",
                    forcelimited="true",
                    forcerange=f"{-spec.effort_limit[name]:g} {spec.effort_limit[name]:g}",
                )
            )
        return act

    def model(self) -> ET.Element:
        """The whole <mujoco> element."""
        model = ET.Element("mujoco", model=self.spec.name)
        model.append(
            ET.Comment(
                f" Written by tools/make_robot_model.py from {self.table.source}; "
                "primitive geometry. Do not edit by hand. "
            )
        )
        model.append(ET.Element("compiler", angle="radian", autolimits="true"))
        world = ET.SubElement(model, "worldbody")
        world.append(self.convert_body(self.root, np.eye(3), np.array([0.0, 0.0, self.spec.default_base_height])))
        model.append(self.actuators())
        ET.indent(model)
        return model


def reference_root(src: str, spec: RobotSpec) -> ET.Element:
    """The root body of a reference description, MJCF or URDF."""
    if src.endswith(".urdf"):
        return urdf_root_body(src)
    return ET.parse(src).getroot().find(f"worldbody/body[@name='{spec.root_body}']")


def main(robot: str, src: str, dst: str) -> None:
    """Convert `src` (the reference description of `robot`, a key of TABLES) into `dst` (our primitive MJCF)."""
    spec = get_robot(robot)
    writer = ModelWriter(spec, TABLES[robot], reference_root(src, spec))
    Path(dst).write_text(ET.tostring(writer.model(), encoding="unicode") + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:4])
