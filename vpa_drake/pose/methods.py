"""The 3D pose methods: hip-relative camera-frame joints (T, 21, 3) from a gap-free landmark track.

One definition for `vpa pose` (video.py) and `vpa eval-pose` (evaluation.py):
  "blend"      the lifter's joints averaged with MediaPipe's world landmarks similarity-aligned onto them
               (limbs; torso from the lifter), then per-clip bone lengths: the most accurate (BENCHMARKS.md)
  "lifted"     the project's lifting network, then per-clip bone lengths
  "mediapipe"  MediaPipe's world landmarks (the baseline)
"""

from __future__ import annotations

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.lifting import INPUT_INDEX, Lifter, enforce_bone_lengths, lift_sequence
from vpa_drake.pose.motion import JOINT_INDEX

METHOD_LABELS = {
    "blend": "ours + MediaPipe world landmarks, averaged",
    "lifted": "ours (lifter + bone lengths)",
    "mediapipe": "MediaPipe world landmarks",
}
METHODS: tuple[str, ...] = tuple(METHOD_LABELS)
BLEND_WEIGHT = 0.5  # the lifter's share in "blend" (fixed a priori, not tuned)
_HIPS = JOINT_INDEX["hips"]


def needs_lifter(methods: tuple[str, ...]) -> bool:
    """Whether any of `methods` runs the lifting network (all but the MediaPipe baseline)."""
    return bool(set(methods) - {"mediapipe"})


def needs_world(methods: tuple[str, ...]) -> bool:
    """Whether any of `methods` uses the detector's metric 3D world landmarks (all but "lifted")."""
    return bool(set(methods) - {"lifted"})


def procrustes_align(prediction: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The similarity transform of `prediction` (J, 3) that best fits `target` (J, 3), applied."""
    mu_p, mu_t = prediction.mean(0), target.mean(0)
    p, t = prediction - mu_p, target - mu_t
    u, s, vt = np.linalg.svd(p.T @ t)
    d = np.sign(np.linalg.det(u @ vt))
    s[-1] *= d
    u[:, -1] *= d
    rotation = u @ vt
    scale = s.sum() / (p**2).sum()
    return scale * p @ rotation + mu_t


def blend_world_landmarks(lifted: np.ndarray, world: np.ndarray, weight: float = BLEND_WEIGHT) -> np.ndarray:
    """Per frame, MediaPipe's hip-relative world landmarks (T, 21, 3) similarity-aligned onto the lifted
    joints over the limbs and averaged with them (`weight` = the lifter's share); torso from the lifter."""
    limbs = [_HIPS, *INPUT_INDEX]
    out = lifted.copy()
    for t in range(len(lifted)):
        aligned = procrustes_align(world[t, limbs], lifted[t, limbs])
        out[t, limbs] = weight * lifted[t, limbs] + (1.0 - weight) * aligned
    return out - out[:, _HIPS : _HIPS + 1]


def hip_relative_joints(
    methods: tuple[str, ...],
    pixels: np.ndarray,
    world: np.ndarray,
    visibility: np.ndarray,
    camera: PinholeCamera,
    lifter: Lifter | None,
    fps: float,
) -> dict[str, np.ndarray]:
    """Hip-relative joints per method. pixels (T, 21, 2) and world (T, 21, 3) gap-free, at `fps`; visibility
    (T, 21) BlazePose's (0 where no person was found), whose frame means weight the bone lengths; `lifter` may be
    None when only "mediapipe" is asked for."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise InputError(f"unknown pose method {unknown[0]!r}; choose one of {METHODS}")
    world = world - world[:, _HIPS : _HIPS + 1]
    out = {"mediapipe": world} if "mediapipe" in methods else {}
    if needs_lifter(methods):
        if lifter is None:
            raise ValueError("the lifted and blend methods need a lifter")
        lifted = lift_sequence(lifter, pixels, camera, fps)
        weights = visibility.mean(axis=1)
        if "lifted" in methods:
            out["lifted"] = enforce_bone_lengths(lifted, weights)
        if "blend" in methods:
            out["blend"] = enforce_bone_lengths(blend_world_landmarks(lifted, world), weights)
    return {m: out[m] for m in methods}
