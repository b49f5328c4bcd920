"""Plausibility measures of a generated motion: bone-length drift, ground penetration, foot sliding, speeds.

Peak joint speed bounds (m/s). Walking at 1.2-1.5 m/s moves the swing foot at up to about 4-5 m/s
(Winter 1991, toe speed ~ 3-4x walking speed); hands in walking and manual handling stay below 2-3 m/s and
reach about 4-5 m/s in brisk gestures, while 10 m/s is only met in throwing-type motions (Fradet et al.,
J. Biomech. 2008; ball-release hand speeds in overarm throws are 15-25 m/s). Bounds: hands 10 m/s, feet and
toes 8 m/s, knees 6 m/s (the swing knee peaks near 2-2.5x walking speed), every other joint 4 m/s.
"""

from __future__ import annotations

import numpy as np

from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion

SPEED_BOUNDS: dict[str, float] = {"hand": 10.0, "foot": 8.0, "toe_base": 8.0, "leg": 6.0}  # by joint, side dropped
DEFAULT_SPEED_BOUND = 4.0
CONTACT_BAND_M = 0.005  # a foot joint within this of its lowest height counts as planted
FOOT_JOINTS = ("left_foot", "left_toe_base", "right_foot", "right_toe_base")


def speed_bound(joint: str) -> float:
    """The documented peak speed bound of a joint (m/s)."""
    part = joint.split("_", 1)[1] if joint.startswith(("left_", "right_")) else joint
    return SPEED_BOUNDS.get(part, DEFAULT_SPEED_BOUND)


def bone_length_drift(motion: HumanMotion) -> float:
    """Largest relative deviation of any bone from its clip-median length."""
    lengths = motion.bone_lengths()
    median = np.median(lengths, axis=0)
    return float(np.max(np.abs(lengths - median) / median))


def lowest_foot_z(motion: HumanMotion) -> float:
    """Lowest height reached by any ankle or toe joint (m)."""
    return float(min(motion.joint(j)[:, 2].min() for j in FOOT_JOINTS))


def foot_slides(motion: HumanMotion) -> list[float]:
    """Horizontal travel (m) of each planted foot joint over each of its contacts.

    A contact is a run of frames where the ankle (or toe) is within `CONTACT_BAND_M` of its lowest height
    over the clip; the slide is the largest horizontal distance from the contact's first frame.
    """
    slides = []
    for name in FOOT_JOINTS:
        p = motion.joint(name)
        planted = p[:, 2] < p[:, 2].min() + CONTACT_BAND_M
        edges = np.flatnonzero(np.diff(np.r_[0, planted.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=False):
            slides.append(float(np.linalg.norm(p[start:stop, :2] - p[start, :2], axis=-1).max()))
    return slides


def peak_speeds(motion: HumanMotion) -> dict[str, float]:
    """Peak speed (m/s) of every joint, by finite differences."""
    v = np.linalg.norm(np.diff(motion.joints, axis=0), axis=-1) * motion.fps
    return {name: float(v[:, i].max()) for i, name in enumerate(HUMAN_JOINTS)}


def speed_violations(motion: HumanMotion) -> dict[str, float]:
    """Joints whose peak speed exceeds their bound, with that peak."""
    return {j: s for j, s in peak_speeds(motion).items() if s > speed_bound(j)}


def summary(motion: HumanMotion) -> dict[str, float]:
    """The figures the tests bound, for reports."""
    speeds = peak_speeds(motion)
    return {
        "duration_s": motion.duration_s,
        "bone_drift": bone_length_drift(motion),
        "lowest_foot_z_m": lowest_foot_z(motion),
        "max_slide_m": max(foot_slides(motion), default=0.0),
        "peak_hand_speed": max(speeds["left_hand"], speeds["right_hand"]),
        "peak_foot_speed": max(speeds[j] for j in FOOT_JOINTS),
        "peak_other_speed": max(s for j, s in speeds.items() if speed_bound(j) == DEFAULT_SPEED_BOUND),
    }
