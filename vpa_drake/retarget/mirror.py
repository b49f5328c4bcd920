"""Left-right mirroring of human and G1 motions (training-data augmentation: doubles the pairs, and every
asymmetric pose is seen on both sides). The mirror plane is the world xz-plane (y -> -y)."""

from __future__ import annotations

import numpy as np

from vpa_drake import robot
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, HumanMotion
from vpa_drake.retarget.motion import RobotMotion

MIRROR_SUFFIX = "~mirror"
# Joint kinds whose angle changes sign in the mirror (rotations about the x or z axis); the rest keep it.
NEGATED_KINDS = ("hip_roll", "hip_yaw", "ankle_roll", "waist_yaw", "waist_roll", "shoulder_roll", "shoulder_yaw")


def _swap(name: str) -> str:
    if name.startswith("left_"):
        return "right_" + name.removeprefix("left_")
    if name.startswith("right_"):
        return "left_" + name.removeprefix("right_")
    return name


HUMAN_MIRROR = np.array([JOINT_INDEX[_swap(n)] for n in HUMAN_JOINTS])
JOINT_MIRROR = np.array([robot.JOINT_INDEX[_swap(n)] for n in robot.JOINT_NAMES])
JOINT_SIGN = np.array([-1.0 if n.removeprefix("left_").removeprefix("right_").removesuffix("_joint") in NEGATED_KINDS
                       else 1.0 for n in robot.JOINT_NAMES])


def mirror_human(motion: HumanMotion) -> HumanMotion:
    """The mirrored human motion (y negated, left and right joints swapped)."""
    joints = motion.joints[:, HUMAN_MIRROR].copy()
    joints[..., 1] *= -1.0
    return HumanMotion(joints, motion.fps, motion.confidence[:, HUMAN_MIRROR], motion.source + MIRROR_SUFFIX)


def mirror_robot(motion: RobotMotion) -> RobotMotion:
    """The mirrored G1 motion: root y and the quaternion's x, z negated; joints swapped with sign flips."""
    qpos = motion.qpos.copy()
    qpos[:, 1] *= -1.0
    qpos[:, 4] *= -1.0  # qx
    qpos[:, 6] *= -1.0  # qz
    qpos[:, robot.QPOS_JOINTS] = motion.joint_positions[:, JOINT_MIRROR] * JOINT_SIGN
    return RobotMotion.from_qpos(qpos, motion.fps, motion.source + MIRROR_SUFFIX)
