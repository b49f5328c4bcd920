"""Legs the camera does not see: a worker at a bench, a flagger behind a barrier, a video framed on the upper body.

The 2D detector still places every landmark and the lifter invents legs for them; their visibility says they were
not seen. Where the legs are unseen (BlazePose's visibility of the knees, ankles and toes under `LEG_VISIBILITY` on
a frame, stretches of at least `MIN_STRETCH_S`), `stand_unseen_legs` replaces them by a standing stance: feet still
and flat on the ground under the hip joints, pointing where the pelvis faces on average, the legs reaching them from
the moving hips (the farther one straight, the other's knee bent forward), with the clip's bone lengths (or typical
proportions when the legs are never seen), the pelvis held over them (a stance that moves its pelvis would skate).
Their confidence stays low: the joints are marked unseen, not invented, and the robot tracks the upper body on a
balanced stance.
"""

from __future__ import annotations

import numpy as np

from vpa_drake.contact import SIDES, runs
from vpa_drake.pose.motion import JOINT_INDEX

LEG_JOINTS = tuple(f"{s}_{j}" for s in SIDES for j in ("leg", "foot", "toe_base"))
# A leg joint counts as seen above this visibility.
LEG_VISIBILITY = 0.5
# Unseen stretches shorter than this (s) keep the lifted legs (a brief occlusion).
MIN_STRETCH_S = 0.5
# Typical proportions, of the hip-to-neck length, where a clip never shows its legs (Winter 2009: thigh 0.245 H,
# shank 0.246 H, ankle height 0.039 H, foot length 0.152 H, hips to neck about 0.30 H).
THIGH, SHANK, ANKLE_HEIGHT, FOOT = np.array([0.245, 0.246, 0.039, 0.12]) / 0.30


def legs_unseen(confidence: np.ndarray, fps: float) -> np.ndarray:
    """(T,) bool: frames within a stretch (>= MIN_STRETCH_S) where some knee, ankle or toe is unseen."""
    seen = confidence[:, [JOINT_INDEX[n] for n in LEG_JOINTS]].min(axis=1) >= LEG_VISIBILITY
    out = np.zeros(len(seen), bool)
    for a, b in runs(~seen):
        if (b - a) / fps >= MIN_STRETCH_S:
            out[a:b] = True
    return out


def _lengths(joints: np.ndarray, seen: np.ndarray) -> tuple[float, float, float, float]:
    """Thigh, shank, ankle height and foot length (m): median over seen frames, else typical proportions."""
    if seen.any():
        j = joints[seen]
        bone = lambda a, b: float(np.median(np.linalg.norm(j[:, JOINT_INDEX[a]] - j[:, JOINT_INDEX[b]], axis=-1)))  # noqa: E731
        thigh = np.mean([bone(f"{s}_up_leg", f"{s}_leg") for s in SIDES])
        shank = np.mean([bone(f"{s}_leg", f"{s}_foot") for s in SIDES])
        foot = np.mean([bone(f"{s}_foot", f"{s}_toe_base") for s in SIDES])
        return thigh, shank, ANKLE_HEIGHT / THIGH * thigh, foot
    trunk = float(np.median(np.linalg.norm(joints[:, JOINT_INDEX["neck"]] - joints[:, JOINT_INDEX["hips"]], axis=-1)))
    return THIGH * trunk, SHANK * trunk, ANKLE_HEIGHT * trunk, FOOT * trunk


def stand_unseen_legs(joints: np.ndarray, confidence: np.ndarray, fps: float) -> np.ndarray:
    """World joints (T, 21, 3), z up, ground z = 0 -> the same with the unseen stretches' legs standing under a held
    pelvis, the whole body placed so the feet are on the ground. Frames whose legs were seen are unchanged."""
    unseen = legs_unseen(confidence, fps)
    if not unseen.any():
        return joints
    out = np.array(joints, dtype=np.float64, copy=True)
    thigh, shank, ankle_height, foot = _lengths(out, ~unseen)
    reach = thigh + shank
    for a, b in runs(unseen):
        body = out[a:b]
        held = np.median(body[:, JOINT_INDEX["hips"], :2], axis=0)
        body[..., :2] += held - body[:, JOINT_INDEX["hips"], None, :2]  # the pelvis held over the feet
        left = np.median(body[:, JOINT_INDEX["left_up_leg"]] - body[:, JOINT_INDEX["right_up_leg"]], axis=0) * [1, 1, 0]
        left /= max(np.linalg.norm(left), 1e-9)
        forward = np.cross(left, [0.0, 0.0, 1.0])
        ankles = {s: np.append(np.median(body[:, JOINT_INDEX[f"{s}_up_leg"], :2], axis=0), ankle_height) for s in SIDES}
        # the whole body up or down so the farther hip's leg is straight: every leg then reaches its still foot
        lift = np.min(
            [
                ankle_height
                + np.sqrt(
                    np.clip(
                        reach**2 - np.sum((body[:, JOINT_INDEX[f"{s}_up_leg"], :2] - ankles[s][:2]) ** 2, axis=-1),
                        0,
                        None,
                    )
                )
                - body[:, JOINT_INDEX[f"{s}_up_leg"], 2]
                for s in SIDES
            ],
            axis=0,
        )
        body[..., 2] += lift[:, None]
        for s in SIDES:
            hip = body[:, JOINT_INDEX[f"{s}_up_leg"]]
            d = ankles[s] - hip
            length = np.clip(np.linalg.norm(d, axis=-1), 1e-6, reach)
            axis = d / length[:, None]
            bend = forward - (axis @ forward)[:, None] * axis  # the knee bends forward
            bend /= np.maximum(np.linalg.norm(bend, axis=-1, keepdims=True), 1e-9)
            along = (length**2 + thigh**2 - shank**2) / (2 * length)
            body[:, JOINT_INDEX[f"{s}_leg"]] = (
                hip + along[:, None] * axis + np.sqrt(np.clip(thigh**2 - along**2, 0, None))[:, None] * bend
            )
            body[:, JOINT_INDEX[f"{s}_foot"]] = ankles[s]
            body[:, JOINT_INDEX[f"{s}_toe_base"]] = ankles[s] + foot * forward - [0.0, 0.0, ankle_height]
    return out.astype(joints.dtype)
