"""Foot contacts of a world-frame human motion, and planting them: the body follows its stance feet.

Monocular video places the body by its 2D pelvis track and apparent size, which need not agree with the stride
the legs make, so stance feet slide (0.3-0.7 m/s on the shared side-on walk) and a robot tracking the motion has
to choose between the root path and its feet. `plant_feet` removes, frame by frame, the horizontal motion of the
feet that are on the ground from the whole body: a translation in x and y, so poses, bone lengths and heights
stay as they were, and the body moves as far as its stance feet carry it. Frames with no foot on the ground
(a jump) keep their own horizontal motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake.pose.motion import JOINT_INDEX

# Per side, the joints whose lowest one decides contact and whose mean is the foot's position.
FOOT_POINTS: dict[str, tuple[str, str]] = {
    "left": ("left_foot", "left_toe_base"),
    "right": ("right_foot", "right_toe_base"),
}


@dataclass(frozen=True)
class FootPlantConfig:
    """Settings of `plant_feet`.

    Attributes:
        enabled: Plant the feet of video poses (mocap is read as recorded).
        contact_height_m: Only a foot whose ankle or toe is below this height (ground at z = 0) can be on the
            ground.
        still_speed_mps: Below this horizontal speed both low feet are on the ground (standing, double
            support); above it only the slower one (in walking the swing foot moves several times faster
            than the stance foot, sliding or not).
    """

    enabled: bool = True
    contact_height_m: float = 0.10
    still_speed_mps: float = 0.25


def _feet_xy(joints: np.ndarray) -> np.ndarray:
    """(T, 2, 2): horizontal position of the left and right foot (mean of ankle and toe)."""
    return np.stack(
        [joints[:, [JOINT_INDEX[n] for n in names], :2].mean(axis=1) for names in FOOT_POINTS.values()], axis=1
    )


def foot_contacts(joints: np.ndarray, fps: float, config: FootPlantConfig = FootPlantConfig()) -> np.ndarray:
    """(T, 2) bool, left and right foot on the ground: low, and the slower foot or standing still."""
    lowest = np.stack(
        [joints[:, [JOINT_INDEX[n] for n in names], 2].min(axis=1) for names in FOOT_POINTS.values()], axis=1
    )
    feet = _feet_xy(joints)
    speed = np.linalg.norm(np.gradient(feet, axis=0), axis=-1) * fps if len(feet) > 1 else np.zeros((1, 2))
    slower = speed <= speed.min(axis=1, keepdims=True)
    return (lowest < config.contact_height_m) & (slower | (speed < config.still_speed_mps))


def plant_feet(joints: np.ndarray, fps: float, config: FootPlantConfig = FootPlantConfig()) -> np.ndarray:
    """Joints (T, J, 3), world, z up, ground at z = 0 -> the same motion translated so stance feet stay put."""
    if not config.enabled or len(joints) < 2:
        return joints
    contact = foot_contacts(joints, fps, config)
    held = contact[1:] & contact[:-1]  # on the ground in both frames of a step
    count = held.sum(axis=1, keepdims=True)
    slide = (np.diff(_feet_xy(joints), axis=0) * held[..., None]).sum(axis=1) / np.maximum(count, 1)  # (T-1, 2)
    offset = np.concatenate([np.zeros((1, 2)), -np.cumsum(slide, axis=0)])
    out = np.array(joints, dtype=np.float64, copy=True)
    out[..., :2] += offset[:, None, :]
    return out.astype(joints.dtype)
