"""Bone proportions of a joint convention: measured on a motion, imposed on a motion.

Mocap sources place joint centres differently: the CMU BVH hip joints are 0.3 thigh lengths apart, the climb
captures' 0.5; forearms run from 0.46 (CMU) to 0.61 (DeepMimic) thigh lengths. None is MediaPipe's, whose
landmarks the lifter is fed. `vpa train-lifter --conform-proportions` conforms every training clip to the
proportions of MediaPipe's world landmarks (`MEDIAPIPE_PROPORTIONS`), so that the lifter's 3D joints would be
the 3D positions of the landmarks it sees. Tried in session 7 and not the committed recipe: on real images it
scored worse (BENCHMARKS.md, "Pose from video"); the lifter's short forearms come mostly from its point estimate
under depth ambiguity, which pulls uncertain joints towards their parents, not from the joint convention.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields

import numpy as np

from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX

SIDES = ("left", "right")


@dataclass(frozen=True)
class BoneProportions:
    """Lengths relative to the thigh (hip joint to knee, mean of both legs); limbs are means of both sides."""

    hip_width: float  # left hip joint to right hip joint
    shank: float  # knee to ankle
    foot: float  # ankle to toe
    shoulder_width: float  # left shoulder joint to right shoulder joint
    upper_arm: float  # shoulder joint to elbow
    forearm: float  # elbow to wrist
    torso: float  # mid hip joints to mid shoulder joints


# (parent, child) of each side's limb bone per proportion; hip, shoulder width and torso are measured between joints.
LIMB_BONES: dict[str, tuple[str, str]] = {
    "shank": ("leg", "foot"), "foot": ("foot", "toe_base"), "upper_arm": ("arm", "forearm"), "forearm": ("forearm", "hand"),
}  # fmt: skip
# Bones scaled to set hip width, shoulder width and torso length (the bones between those joints).
SPAN_BONES: dict[str, tuple[tuple[str, str], ...]] = {
    "hip_width": tuple(("hips", f"{s}_up_leg") for s in SIDES),
    "shoulder_width": tuple(b for s in SIDES for b in (("thorax", f"{s}_shoulder"), (f"{s}_shoulder", f"{s}_arm"))),
    "torso": (("hips", "spine"), ("spine", "thorax")),
}


def _lengths(joints: np.ndarray, a: str, b: str) -> np.ndarray:
    """Per-frame distance (T,) between joints a and b of (T, 21, 3)."""
    return np.linalg.norm(joints[:, JOINT_INDEX[a]] - joints[:, JOINT_INDEX[b]], axis=-1)


def _mid(joints: np.ndarray, joint: str) -> np.ndarray:
    return 0.5 * (joints[:, JOINT_INDEX[f"left_{joint}"]] + joints[:, JOINT_INDEX[f"right_{joint}"]])


def _thigh(joints: np.ndarray) -> float:
    return float(np.mean([np.median(_lengths(joints, f"{s}_up_leg", f"{s}_leg")) for s in SIDES]))


def measure(joints: np.ndarray) -> BoneProportions:
    """Median proportions of a motion's joints (T, 21, 3) in `HUMAN_JOINTS` order."""
    thigh = _thigh(joints)
    limbs = {k: np.mean([np.median(_lengths(joints, f"{s}_{p}", f"{s}_{c}")) for s in SIDES]) for k, (p, c) in LIMB_BONES.items()}
    spans = {
        "hip_width": np.median(_lengths(joints, "left_up_leg", "right_up_leg")),
        "shoulder_width": np.median(_lengths(joints, "left_arm", "right_arm")),
        "torso": np.median(np.linalg.norm(_mid(joints, "arm") - _mid(joints, "up_leg"), axis=-1)),
    }
    return BoneProportions(**{k: float(v / thigh) for k, v in {**limbs, **spans}.items()})


def mean_proportions(items: list[BoneProportions]) -> BoneProportions:
    """The field-wise mean of several measurements."""
    return BoneProportions(**{f.name: float(np.mean([getattr(p, f.name) for p in items])) for f in fields(BoneProportions)})


def scale_bones(windows: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """Windows (B, T, 21, 3) with bone b of sample i lengthened by factors[i, b], from the hips out."""
    out = windows.copy()
    for b, (parent, child) in enumerate(HUMAN_BONES):
        p, c = JOINT_INDEX[parent], JOINT_INDEX[child]
        out[:, :, c] = out[:, :, p] + factors[:, b, None, None] * (windows[:, :, c] - windows[:, :, p])
    return out


def conform(joints: np.ndarray, target: BoneProportions, iterations: int = 20) -> np.ndarray:
    """The motion (T, 21, 3) with `target`'s proportions (medians over the motion), its thigh length kept:
    every limb bone set to its length per side, the hip, shoulder and spine bones scaled together to give
    the hip width, shoulder width and torso length (spans, by fixed-point steps: 20 leave every span within 0.001 thigh lengths on the shared mocap)."""
    factors = np.ones(len(HUMAN_BONES))
    thigh = _thigh(joints)
    for s in SIDES:
        factors[HUMAN_BONES.index((f"{s}_up_leg", f"{s}_leg"))] = thigh / np.median(_lengths(joints, f"{s}_up_leg", f"{s}_leg"))
        for name, (p, c) in LIMB_BONES.items():
            bone = (f"{s}_{p}", f"{s}_{c}")
            factors[HUMAN_BONES.index(bone)] = getattr(target, name) * thigh / np.median(_lengths(joints, *bone))
    out = joints
    for _ in range(iterations):
        out = scale_bones(joints[None], factors[None])[0]
        now = measure(out)
        for name, bones in SPAN_BONES.items():
            factors[[HUMAN_BONES.index(b) for b in bones]] *= getattr(target, name) / getattr(now, name)
    return scale_bones(joints[None], factors[None])[0]


def landmark_proportions(videos: list[str | os.PathLike], min_visibility: float = 0.8) -> BoneProportions:
    """MediaPipe's world-landmark proportions: the mean over `videos` of each video's medians over the frames
    whose mean landmark visibility exceeds `min_visibility` (how `MEDIAPIPE_PROPORTIONS` was measured)."""
    from vpa_drake.pose.video import VideoPoseConfig, landmark_track

    measured = []
    for path in videos:
        _, track = landmark_track(path, VideoPoseConfig(), progress=False)
        keep = track.found & (track.visibility.mean(axis=1) > min_visibility) & np.isfinite(track.world).all(axis=(1, 2))
        measured.append(measure(track.world[keep]))
    return mean_proportions(measured)


# `landmark_proportions` of ../shared/data/video/{sports2d_walk_jump,walk_side_whitebg}.mp4 (rounded; not test data
# of `vpa eval-pose`'s PA-MPJPE; tests/pose/test_proportions.py re-measures it).
MEDIAPIPE_PROPORTIONS = BoneProportions(
    hip_width=0.57, shank=0.965, foot=0.345, shoulder_width=0.87, upper_arm=0.65, forearm=0.605, torso=1.24
)
