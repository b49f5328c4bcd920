"""Human motion -> robot-sized keypoint targets: automatic rest alignment, body-size scaling, stance detection.

No per-skeleton tuning: everything is derived from the clip and the robot's rest kinematics (the G1's by default;
any RobotSpec: its keypoint bodies say where the 14 keypoints are on it).
- Scale: the robot's leg length over the human's median leg length (from the clip) scales the root trajectory.
- Rigid parts (pelvis -> hips, pelvis -> torso, torso -> shoulders) take the robot's own rest offsets, turned by
  the human's pelvis / chest frame (built from the hip and shoulder joints), so differing rest geometry
  (where a skeleton puts its hip or shoulder joints) never bends the robot.
- Limbs take the human bone direction at the robot's bone length, parents first.
- Ground: the human's stance ankle height is mapped to the robot's ankle height over a flat sole.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from vpa_drake.contact import HUMAN_FOOT, SIDES, KinematicStance, kinematic_stance, runs
from vpa_drake.errors import InputError
from vpa_drake.pose.motion import JOINT_INDEX, HumanMotion
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import KEYPOINT_NAMES, LIMB_BONES

# Rigid offsets: child keypoint -> (parent keypoint, human body frame that turns the robot's rest offset).
RIGID: dict[str, tuple[str, str]] = {
    "left_hip": ("pelvis", "pelvis"),
    "right_hip": ("pelvis", "pelvis"),
    "torso": ("pelvis", "pelvis"),
    "left_shoulder": ("torso", "chest"),
    "right_shoulder": ("torso", "chest"),
}
# Human body frames: name -> (left joint, right joint, up-vector start joint, up-vector end joint).
BODY_FRAMES: dict[str, tuple[str, str, str, str]] = {
    "pelvis": ("left_up_leg", "right_up_leg", "hips", "thorax"),
    "chest": ("left_arm", "right_arm", "spine", "neck"),
}
FOOT_JOINTS = {side: (f"{side}_foot", f"{side}_toe_base") for side in SIDES}
LEG_CHAIN = {side: (f"{side}_up_leg", f"{side}_leg", f"{side}_foot") for side in SIDES}


@dataclass(frozen=True)
class TargetConfig:
    """How targets and stance are derived.

    Attributes:
        stance: When a human foot is in stance (`contact.HUMAN_FOOT`: its ankle or toe near its ground level and
            the foot slow), the one rule for human clips.
        ground_percentile: Percentile of the per-frame lowest human ankle height taken as its stance height (and of
            each foot joint's height, as that joint's ground level for the stance rule).
    """

    stance: KinematicStance = HUMAN_FOOT
    ground_percentile: float = 10.0


@dataclass(frozen=True)
class Targets:
    """Per-frame retargeting targets at the robot's scale.

    Attributes:
        keypoints: (T, 14, 3) robot-sized keypoint targets (KEYPOINT_NAMES order), world frame.
        bone_dirs: (T, len(LIMB_BONES), 3) unit human limb directions (LIMB_BONES order).
        frames: {"pelvis", "chest"} -> (T, 3, 3) human body rotations (columns forward, left, up).
        foot_forward: (T, 2, 3) unit horizontal human foot directions (left, right), held through each stance.
        stance: (T, 2) bool, foot in stance (left, right).
        scale: Robot leg length / human leg length.
    """

    keypoints: np.ndarray
    bone_dirs: np.ndarray
    frames: dict[str, np.ndarray]
    foot_forward: np.ndarray
    stance: np.ndarray
    scale: float


@dataclass(frozen=True)
class RobotRest:
    """A robot's rest kinematics (zero joints, root at the origin): keypoints, bone lengths, ankle height."""

    keypoints: dict[str, np.ndarray]
    leg_length: float
    ankle_height: float  # ankle keypoint above the flat sole


@cache
def robot_rest(spec: RobotSpec = G1) -> RobotRest:
    """The robot's rest geometry by FK of the zero pose."""
    from vpa_drake.kinematics import keypoints_from_qpos
    from vpa_drake.retarget.feet import sole_heights

    qpos = np.zeros((1, len(spec.qpos_names)))
    qpos[0, 3] = 1.0
    kp = keypoints_from_qpos(qpos, spec)[0]
    rest = {name: kp[i] for i, name in enumerate(KEYPOINT_NAMES)}
    legs = [
        np.linalg.norm(rest[f"{s}_knee"] - rest[f"{s}_hip"]) + np.linalg.norm(rest[f"{s}_ankle"] - rest[f"{s}_knee"])
        for s in SIDES
    ]
    ankle_height = float(rest["left_ankle"][2] - sole_heights(qpos, spec)[0, 0].min())
    return RobotRest(rest, float(np.mean(legs)), ankle_height)


def check_motion(motion: HumanMotion) -> None:
    """Raise InputError if a motion cannot be retargeted (HumanMotion already checks shape and NaNs)."""
    if motion.num_frames < 2:
        raise InputError(f"{motion.source or 'motion'}: needs at least 2 frames to retarget, got {motion.num_frames}")
    if not (human_leg_length(motion.joints) > 0.05):
        raise InputError(f"{motion.source or 'motion'}: the legs have no length; not a human body")


def human_leg_length(joints: np.ndarray) -> float:
    """Median thigh + shank length over the clip, both legs averaged (m)."""
    lengths = []
    for chain in LEG_CHAIN.values():
        pts = joints[:, [JOINT_INDEX[j] for j in chain]]
        lengths.append(np.linalg.norm(np.diff(pts, axis=1), axis=-1).sum(axis=1))
    return float(np.median(np.mean(lengths, axis=0)))


def body_frame(joints: np.ndarray, name: str) -> np.ndarray:
    """Rotation (T, 3, 3) of a human body frame of BODY_FRAMES: columns forward, left, up."""
    left, right, up_a, up_b = (joints[:, JOINT_INDEX[j]] for j in BODY_FRAMES[name])
    y = _unit(left - right)
    up = up_b - up_a
    z = _unit(up - np.sum(up * y, axis=-1, keepdims=True) * y)
    x = np.cross(y, z)
    return np.stack([x, y, z], axis=-1)


def detect_stance(joints: np.ndarray, fps: float, config: TargetConfig) -> np.ndarray:
    """(T, 2) bool: each human foot (left, right) in stance by `config.stance` (`contact.kinematic_stance`): the
    lower of its ankle and toe near that joint's ground level, and the foot (their midpoint) slow."""
    heights, speeds = [], []
    for side in SIDES:
        z = joints[:, [JOINT_INDEX[j] for j in FOOT_JOINTS[side]], 2]
        heights.append((z - np.percentile(z, config.ground_percentile, axis=0)).min(axis=1))
        mid = joints[:, [JOINT_INDEX[j] for j in FOOT_JOINTS[side]], :2].mean(axis=1)
        speeds.append(np.linalg.norm(np.gradient(mid, 1.0 / fps, axis=0), axis=-1) if len(mid) > 1 else np.zeros(1))
    return kinematic_stance(np.stack(heights, axis=1), np.stack(speeds, axis=1), fps, config.stance)


def make_targets(motion: HumanMotion, config: TargetConfig = TargetConfig(), spec: RobotSpec = G1) -> Targets:
    """Robot-scale keypoint, bone-direction, body-frame and stance targets for every frame of `motion`."""
    check_motion(motion)
    rest = robot_rest(spec)
    joints = motion.joints.astype(np.float64)
    scale = rest.leg_length / human_leg_length(joints)
    frames = {name: body_frame(joints, name) for name in BODY_FRAMES}

    ankles = joints[:, [JOINT_INDEX["left_foot"], JOINT_INDEX["right_foot"]], 2].min(axis=1)
    ground = float(np.percentile(ankles, config.ground_percentile))
    hip_mid = 0.5 * (joints[:, JOINT_INDEX["left_up_leg"]] + joints[:, JOINT_INDEX["right_up_leg"]])
    hip_mid_target = scale * hip_mid
    hip_mid_target[:, 2] = scale * (hip_mid[:, 2] - ground) + rest.ankle_height

    kp = {}
    rest_hip_mid = 0.5 * (rest.keypoints["left_hip"] + rest.keypoints["right_hip"])
    kp["pelvis"] = hip_mid_target - frames["pelvis"] @ (rest_hip_mid - rest.keypoints["pelvis"])
    for child, (parent, frame) in RIGID.items():
        kp[child] = kp[parent] + frames[frame] @ (rest.keypoints[child] - rest.keypoints[parent])
    dirs = []
    for child, parent in LIMB_BONES.items():
        human_a, human_b = spec.human_keypoints[parent], spec.human_keypoints[child]
        d = _unit(joints[:, JOINT_INDEX[human_b]] - joints[:, JOINT_INDEX[human_a]])
        kp[child] = kp[parent] + d * np.linalg.norm(rest.keypoints[child] - rest.keypoints[parent])
        dirs.append(d)

    stance = detect_stance(joints, motion.fps, config)
    forward = []
    for k, side in enumerate(SIDES):
        ankle, toe = (joints[:, JOINT_INDEX[j]] for j in FOOT_JOINTS[side])
        f = toe - ankle
        f[:, 2] = 0.0
        f = _unit(f)
        for a, b in runs(stance[:, k]):  # a stance foot keeps the heading it landed with: a robot foot on its sole
            f[a:b] = f[a]  # spheres can only turn on the ground by sliding (a person pivots on the ball of the foot)
        forward.append(f)
    return Targets(
        keypoints=np.stack([kp[name] for name in KEYPOINT_NAMES], axis=1),
        bone_dirs=np.stack(dirs, axis=1),
        frames=frames,
        foot_forward=np.stack(forward, axis=1),
        stance=stance,
        scale=float(scale),
    )


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)
