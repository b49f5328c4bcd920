"""The lifter's inputs and targets synthesized from world poses: augmented, seen by random virtual cameras,
projected to 2D with MediaPipe-like errors.

Every window is mirrored (half of them), its bones scaled (left and right alike), its limbs turned about their
joints, the whole scaled, and a share frozen into one repeated frame (single images); then viewed by a random
pinhole camera around the person (`VirtualCameraConfig`) and projected to 2D with errors like MediaPipe's
(`KeypointNoiseConfig`: a per-sample noise level, larger at wrists and ankles, occasional gross outliers, landmark
definitions offset from the mocap joint centres), normalized like video keypoints. The target is the centre
frame's 21 joints in that camera's frame relative to the hips.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake.pose.lifter_clips import TrainingPoses, pose_windows
from vpa_drake.pose.lifting import INPUT_INDEX, LIFTER_INPUT_JOINTS, MIRROR_BONES, MIRROR_JOINTS, normalize_keypoints
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX

# Pose augmentation: (pivot joint, joints that turn about it), parents before children.
LIMB_SUBTREES: tuple[tuple[str, tuple[str, ...]], ...] = tuple(
    item
    for side in ("left", "right")
    for item in (
        (f"{side}_up_leg", (f"{side}_leg", f"{side}_foot", f"{side}_toe_base")),
        (f"{side}_leg", (f"{side}_foot", f"{side}_toe_base")),
        (f"{side}_arm", (f"{side}_forearm", f"{side}_hand")),
        (f"{side}_forearm", (f"{side}_hand",)),
    )
)


@dataclass(frozen=True)
class VirtualCameraConfig:
    """Ranges of the random cameras (uniform)."""

    distance_m: tuple[float, float] = (2.0, 8.0)
    elevation_deg: tuple[float, float] = (-10.0, 45.0)  # eye-level lab cameras to high site cameras
    roll_deg: float = 5.0
    aim_offset_m: float = 0.4  # the person is off the optical axis by up to this much
    scale: tuple[float, float] = (0.85, 1.15)
    bone_scale: float = 0.1  # every bone (left and right alike) scaled by up to this fraction
    limb_rotation_deg: float = 60.0  # a limb's subtree turned about its joint by up to this angle ...
    limb_rotation_probability: float = 0.25  # ... this often per limb, for poses the mocap lacks (sitting)
    static_fraction: float = 0.2  # samples that are one repeated frame (single images)


@dataclass(frozen=True)
class KeypointNoiseConfig:
    """2D errors like MediaPipe's, in units of the body's RMS radius unless stated."""

    std: float = 0.04  # mean 2D noise std ...
    level: tuple[float, float] = (0.3, 1.7)  # ... times a per-sample factor (clean and noisy detections)
    distal_factor: float = 1.5  # wrists, ankles and toes are noisier
    outlier_probability: float = 0.04  # per joint and sample: a gross error held over the window
    outlier_std: float = 0.3
    definition_offset_m: float = 0.02  # per joint and sample: the landmark is not the mocap joint centre


def _look_at(position: np.ndarray, target: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """Camera rotations (B, 3, 3), rows = camera x (right), y (down), z (forward) in world coordinates."""
    z = target - position
    z /= np.linalg.norm(z, axis=-1, keepdims=True)
    x = np.cross(z, np.array([0.0, 0.0, 1.0]))
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(z, x)
    c, s = np.cos(roll)[:, None], np.sin(roll)[:, None]
    return np.stack([c * x + s * y, -s * x + c * y, z], axis=1)


def random_rotations(count: int, max_angle: float, rng: np.random.Generator) -> np.ndarray:
    """(count, 3, 3) rotations about uniformly random axes by uniform angles in [0, max_angle] (Rodrigues)."""
    axis = rng.normal(size=(count, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(0, max_angle, count)[:, None, None]
    k = np.zeros((count, 3, 3))
    k[:, [2, 0, 1], [1, 2, 0]] = axis
    k[:, [1, 2, 0], [2, 0, 1]] = -axis
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def turn_limbs(windows: np.ndarray, cams: VirtualCameraConfig, rng: np.random.Generator) -> np.ndarray:
    """Windows (B, T, 21, 3) with random limb subtrees turned about their joints (`LIMB_SUBTREES`)."""
    out = windows.copy()
    for pivot, moved in LIMB_SUBTREES:
        chosen = np.flatnonzero(rng.random(len(out)) < cams.limb_rotation_probability)
        rotation = random_rotations(len(chosen), np.radians(cams.limb_rotation_deg), rng)
        idx = [JOINT_INDEX[n] for n in moved]
        centre = out[chosen][:, :, JOINT_INDEX[pivot], None]
        out[chosen[:, None, None], np.arange(out.shape[1])[None, :, None], np.array(idx)[None, None]] = (
            centre + np.einsum("bij,btkj->btki", rotation, out[chosen][:, :, idx] - centre)
        )
    return out


def scale_bones(windows: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """Windows (B, T, 21, 3) with bone b of sample i lengthened by factors[i, b], from the hips out."""
    out = windows.copy()
    for b, (parent, child) in enumerate(HUMAN_BONES):
        p, c = JOINT_INDEX[parent], JOINT_INDEX[child]
        out[:, :, c] = out[:, :, p] + factors[:, b, None, None] * (windows[:, :, c] - windows[:, :, p])
    return out


DISTAL = np.array([n.endswith(("_hand", "_foot", "_toe_base")) for n in LIFTER_INPUT_JOINTS])


def view_windows(
    windows: np.ndarray, cams: VirtualCameraConfig, noise: KeypointNoiseConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Augment world windows (B, T, 21, 3), view them by random cameras: inputs (B, T, 14, 2) with 2D
    errors, targets (B, 21, 3) = the centre frame in the camera frame relative to the hips."""
    batch, window = windows.shape[:2]
    half = window // 2
    windows = windows.copy()
    static = rng.random(batch) < cams.static_fraction
    windows[static] = windows[static, half : half + 1]
    mirror = rng.random(batch) < 0.5
    windows[mirror] = windows[mirror][:, :, list(MIRROR_JOINTS)] * np.array([-1.0, 1.0, 1.0])
    bones = rng.uniform(-cams.bone_scale, cams.bone_scale, (batch, len(HUMAN_BONES)))
    windows = turn_limbs(scale_bones(windows, 1.0 + 0.5 * (bones + bones[:, list(MIRROR_BONES)])), cams, rng)
    windows *= rng.uniform(*cams.scale, size=(batch, 1, 1, 1))

    hips = windows[:, half, JOINT_INDEX["hips"]]
    yaw = rng.uniform(0, 2 * np.pi, batch)
    elevation = np.radians(rng.uniform(*cams.elevation_deg, batch))
    distance = rng.uniform(*cams.distance_m, batch)
    direction = np.stack([np.cos(elevation) * np.cos(yaw), np.cos(elevation) * np.sin(yaw), np.sin(elevation)], -1)
    target = hips + rng.uniform(-cams.aim_offset_m, cams.aim_offset_m, (batch, 3))
    position = target + distance[:, None] * direction
    rotation = _look_at(position, target, np.radians(rng.uniform(-cams.roll_deg, cams.roll_deg, batch)))
    camera = np.einsum("bij,btkj->btki", rotation, windows - position[:, None, None])

    seen = camera[:, :, INPUT_INDEX] + rng.normal(0.0, noise.definition_offset_m, (batch, 1, len(INPUT_INDEX), 3))
    inputs = normalize_keypoints(seen[..., :2] / seen[..., 2:3])
    std = noise.std * rng.uniform(*noise.level, (batch, 1, 1, 1)) * np.where(DISTAL, noise.distal_factor, 1.0)[:, None]
    inputs += rng.normal(0.0, 1.0, inputs.shape) * std
    outliers = rng.random((batch, 1, len(INPUT_INDEX), 1)) < noise.outlier_probability
    inputs += outliers * rng.normal(0.0, noise.outlier_std, (batch, 1, len(INPUT_INDEX), 2))
    centre = camera[:, half]
    targets = centre - centre[:, JOINT_INDEX["hips"] : JOINT_INDEX["hips"] + 1]
    return inputs.astype(np.float32), targets.astype(np.float32)


def sample_batch(
    poses: TrainingPoses,
    batch: int,
    window: int,
    cams: VirtualCameraConfig,
    noise: KeypointNoiseConfig,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (B, window, 14, 2) and targets (B, 21, 3): random poses seen by random cameras."""
    return view_windows(pose_windows(poses, batch, window, rng), cams, noise, rng)
