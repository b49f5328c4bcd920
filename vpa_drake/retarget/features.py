"""Canonical body frames for the network: pelvis-relative, heading (yaw) removed, for humans and robots.

Without them the latent must also encode where the body is and which way it faces; public reproductions of
the paper's loss report large orientation errors for exactly that reason.
"""

from __future__ import annotations

import numpy as np

from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX
from vpa_drake.retarget.targets import body_frame
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import KEYPOINT_NAMES, QPOS_ROOT_QUAT
from vpa_drake.rotations import quat_to_matrix

# Keypoint bones compared by BAE (Eq. 1): the eight limb bones and the hip and shoulder lines. Both skeletons
# have them with the same meaning (the spine and pelvis->hip offsets differ between skeletons by design).
BAE_BONES: tuple[tuple[str, str], ...] = (
    ("left_hip", "left_knee"),
    ("left_knee", "left_ankle"),
    ("right_hip", "right_knee"),
    ("right_knee", "right_ankle"),
    ("left_shoulder", "left_elbow"),
    ("left_elbow", "left_wrist"),
    ("right_shoulder", "right_elbow"),
    ("right_elbow", "right_wrist"),
    ("right_hip", "left_hip"),
    ("right_shoulder", "left_shoulder"),
)
_KP = {n: i for i, n in enumerate(KEYPOINT_NAMES)}
BAE_BONE_INDEX = np.array([[_KP[a], _KP[b]] for a, b in BAE_BONES])
HUMAN_BONE_INDEX = np.array([[JOINT_INDEX[a], JOINT_INDEX[b]] for a, b in HUMAN_BONES])
HUMAN_FEATURES = 3 * len(HUMAN_BONES)
ROBOT_FEATURES = 3 * len(KEYPOINT_NAMES)


def human_keypoint_index(spec: RobotSpec = G1) -> np.ndarray:
    """Indices into HUMAN_JOINTS of the human joints the robot's 14 keypoints follow (spec.human_keypoints)."""
    return np.array([JOINT_INDEX[spec.human_keypoints[n]] for n in KEYPOINT_NAMES])


def yaw_rotation(yaw: np.ndarray) -> np.ndarray:
    """Rotations (T, 3, 3) about z by `yaw` (T,)."""
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.zeros((len(yaw), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out


def human_heading(joints: np.ndarray) -> np.ndarray:
    """Yaw (T,) of the human pelvis frame's forward axis."""
    forward = body_frame(joints, "pelvis")[:, :, 0]
    return np.arctan2(forward[:, 1], forward[:, 0])


def canonical_human(joints: np.ndarray, spec: RobotSpec = G1) -> tuple[np.ndarray, np.ndarray]:
    """Human joints (T, 21, 3) -> (unit bone directions (T, 20, 3), the 14 keypoints matched to the robot's
    (T, 14, 3)), both pelvis-relative with the heading removed (keypoints still in metres, human scale)."""
    joints = np.asarray(joints, dtype=np.float64)
    inv = yaw_rotation(-human_heading(joints))
    local = np.einsum("tij,tkj->tki", inv, joints - joints[:, [JOINT_INDEX["hips"]]])
    bones = local[:, HUMAN_BONE_INDEX[:, 1]] - local[:, HUMAN_BONE_INDEX[:, 0]]
    bones /= np.maximum(np.linalg.norm(bones, axis=-1, keepdims=True), 1e-9)
    return bones, local[:, human_keypoint_index(spec)]


def root_yaw_tilt(quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Root quaternions (T, 4) -> (yaw (T,), tilt (T, 2) = (roll, pitch)) with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r = quat_to_matrix(quat)
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    pitch = np.arcsin(np.clip(-r[:, 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    return yaw, np.stack([roll, pitch], axis=1)


def tilt_matrix(tilt: np.ndarray) -> np.ndarray:
    """(roll, pitch) (T, 2) -> Ry(pitch) Rx(roll) (T, 3, 3)."""
    roll, pitch = tilt[:, 0], tilt[:, 1]
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    zero, one = np.zeros_like(roll), np.ones_like(roll)
    rx = np.stack([np.stack([one, zero, zero], -1), np.stack([zero, cr, -sr], -1), np.stack([zero, sr, cr], -1)], -2)
    ry = np.stack([np.stack([cp, zero, sp], -1), np.stack([zero, one, zero], -1), np.stack([-sp, zero, cp], -1)], -2)
    return ry @ rx


def canonical_robot(qpos: np.ndarray, keypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Robot keypoints (T, 14, 3) -> pelvis-relative, heading-removed keypoints (T, 14, 3), and the tilt (T, 2)."""
    yaw, tilt = root_yaw_tilt(qpos[:, QPOS_ROOT_QUAT])
    rel = keypoints - keypoints[:, [0]]
    return np.einsum("tij,tkj->tki", yaw_rotation(-yaw), rel), tilt


def bone_directions(keypoints: np.ndarray) -> np.ndarray:
    """Unit directions (..., len(BAE_BONES), 3) of the BAE bones of 14-keypoint poses (..., 14, 3) (numpy/torch)."""
    v = keypoints[..., BAE_BONE_INDEX[:, 1], :] - keypoints[..., BAE_BONE_INDEX[:, 0], :]
    norm = (v * v).sum(-1, keepdims=True) ** 0.5
    return v / (norm + 1e-9)
