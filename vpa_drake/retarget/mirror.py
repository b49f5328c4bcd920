"""Left-right mirroring of human and robot motions (training-data augmentation: doubles the pairs, and every
asymmetric pose is seen on both sides). The mirror plane is the world xz-plane (y -> -y)."""

from __future__ import annotations

import numpy as np

from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, HumanMotion
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.robots import RobotSpec
from vpa_drake.robots.spec import joint_kind

MIRROR_SUFFIX = "~mirror"


def _swap(name: str) -> str:
    if name.startswith("left_"):
        return "right_" + name.removeprefix("left_")
    if name.startswith("right_"):
        return "left_" + name.removeprefix("right_")
    return name


HUMAN_MIRROR = np.array([JOINT_INDEX[_swap(n)] for n in HUMAN_JOINTS])


def joint_mirror(spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(index of each joint's mirror joint, sign) in spec.joint_names order: the kinds in spec.mirror_negated
    (rotations about the x or z axis) change sign, the rest keep it."""
    index = spec.joint_index
    return (
        np.array([index[_swap(n)] for n in spec.joint_names]),
        np.array([-1.0 if joint_kind(n) in spec.mirror_negated else 1.0 for n in spec.joint_names]),
    )


def mirror_human(motion: HumanMotion) -> HumanMotion:
    """The mirrored human motion (y negated, left and right joints swapped)."""
    joints = motion.joints[:, HUMAN_MIRROR].copy()
    joints[..., 1] *= -1.0
    return HumanMotion(joints, motion.fps, motion.confidence[:, HUMAN_MIRROR], motion.source + MIRROR_SUFFIX)


def mirror_robot(motion: RobotMotion) -> RobotMotion:
    """The mirrored robot motion: root y and the quaternion's x, z negated; joints swapped with sign flips."""
    mirror, sign = joint_mirror(motion.robot)
    qpos = motion.qpos.copy()
    qpos[:, 1] *= -1.0
    qpos[:, 4] *= -1.0  # qx
    qpos[:, 6] *= -1.0  # qz
    qpos[:, motion.robot.qpos_joints] = motion.joint_positions[:, mirror] * sign
    return RobotMotion.from_qpos(qpos, motion.fps, motion.source + MIRROR_SUFFIX, motion.robot)
