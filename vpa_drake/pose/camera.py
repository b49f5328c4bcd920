"""Pinhole camera geometry: root translation from 2D joints, and the world frame from the feet.

Camera frame: x right, y down, z forward (OpenCV). World frame (HumanMotion): z up, ground at z = 0,
x along the camera's right, y = z cross x (away from the camera on a level camera).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake.pose.motion import JOINT_INDEX

FOOT_JOINTS: tuple[str, ...] = ("left_foot", "left_toe_base", "right_foot", "right_toe_base")


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics in pixels (no distortion)."""

    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, fov_deg: float) -> PinholeCamera:
        """Square pixels, principal point at the centre, `fov_deg` across the longer image side."""
        focal = 0.5 * max(width, height) / np.tan(np.radians(fov_deg) / 2)
        return cls(focal, focal, width / 2, height / 2)

    def normalize(self, pixels: np.ndarray) -> np.ndarray:
        """Pixels (..., 2) to normalized image coordinates (x/z, y/z)."""
        return (pixels - np.array([self.cx, self.cy])) / np.array([self.fx, self.fy])

    def project(self, points: np.ndarray) -> np.ndarray:
        """Camera-frame points (..., 3) to pixels (..., 2)."""
        xy = points[..., :2] / points[..., 2:3]
        return xy * np.array([self.fx, self.fy]) + np.array([self.cx, self.cy])


def solve_root_translation(
    relative: np.ndarray, pixels: np.ndarray, weights: np.ndarray, camera: PinholeCamera
) -> np.ndarray:
    """Camera-frame translation t per frame so that `relative + t` projects onto `pixels`.

    Linear least squares on x_n (Z + t_z) = X + t_x (and the same for y), weighted per joint.
    relative: (T, J, 3) root-relative joints in metres; pixels: (T, J, 2); weights: (T, J). Returns (T, 3).
    """
    norm = camera.normalize(pixels.astype(np.float64))
    rel = relative.astype(np.float64)
    w = np.sqrt(np.clip(weights, 1e-3, None))[..., None]
    count, joints = rel.shape[:2]
    a = np.zeros((count, joints, 2, 3))
    a[:, :, 0, 0] = 1.0
    a[:, :, 1, 1] = 1.0
    a[:, :, :, 2] = -norm
    b = norm * rel[..., 2:3] - rel[..., :2]
    a = (a * w[..., None]).reshape(count, 2 * joints, 3)
    b = (b * w).reshape(count, 2 * joints)
    ata = np.einsum("tki,tkj->tij", a, a)
    atb = np.einsum("tki,tk->ti", a, b)
    return np.linalg.solve(ata, atb[..., None])[..., 0]


@dataclass(frozen=True)
class GroundConfig:
    """How the ground plane is found from the feet.

    Attributes:
        min_extent_m: A direction along which the lowest foot travels with at least this standard
            deviation is taken to lie in the ground plane; with none, the camera is assumed level.
        max_tilt_deg: Such a direction must be within this angle of a level camera's floor; steeper
            ones (depth noise, the tracker jumping between people) are ignored.
    """

    min_extent_m: float = 0.3
    max_tilt_deg: float = 25.0


def stretch_labels(count: int, breaks: np.ndarray = ()) -> np.ndarray:
    """(count,) int: per frame, the number of `breaks` (frames that start a new stretch, ascending) at or before it."""
    return np.searchsorted(np.asarray(breaks, int), np.arange(count), side="right")


def world_rotation(
    joints_cam: np.ndarray, config: GroundConfig = GroundConfig(), breaks: np.ndarray = ()
) -> np.ndarray:
    """Rotation R (3x3, rows = world axes in camera coordinates) with world = R @ camera.

    Up starts as the camera's -y (a level camera) and is made perpendicular to every direction in
    which the lowest foot travels far (`min_extent_m`), so a walk fixes the ground plane's tilt. With
    `breaks` (see `camera_to_world`) only the travel within each stretch counts, not the step from one to the next.
    """
    level_up = np.array([0.0, -1.0, 0.0])
    up = level_up.copy()
    feet = joints_cam[:, [JOINT_INDEX[n] for n in FOOT_JOINTS]]
    lowest = feet[np.arange(len(feet)), np.argmin(feet @ up, axis=1)]
    labels = stretch_labels(len(lowest), breaks)
    means = np.stack([lowest[labels == k].mean(axis=0) for k in range(labels.max() + 1)])
    centred = lowest - means[labels]
    variances, directions = np.linalg.eigh(centred.T @ centred / max(len(lowest), 1))
    for k in np.argsort(variances)[::-1][:2]:
        steep = abs(directions[:, k] @ level_up) > np.sin(np.radians(config.max_tilt_deg))
        if np.sqrt(variances[k]) >= config.min_extent_m and not steep:
            up = up - (up @ directions[:, k]) * directions[:, k]
            up /= np.linalg.norm(up)
    x_axis = np.array([1.0, 0.0, 0.0]) - up[0] * up
    x_axis /= np.linalg.norm(x_axis)
    return np.stack([x_axis, np.cross(up, x_axis), up])


def camera_to_world(
    joints_cam: np.ndarray, config: GroundConfig = GroundConfig(), breaks: np.ndarray = ()
) -> tuple[np.ndarray, np.ndarray]:
    """Move camera-frame joints (T, J, 3) into the world: z up, the ground (median lowest foot) at z = 0,
    origin under the first frame's hips. Returns (world joints, R) with world = R @ camera + offset.

    `breaks`: frames where the track found another person (`motion.track_breaks`); each stretch between them stands
    on its own ground (a box top, the grass beside it), its median lowest foot at z = 0. One camera: one rotation.
    """
    rotation = world_rotation(joints_cam, config, breaks)
    world = joints_cam @ rotation.T
    feet_z = world[:, [JOINT_INDEX[n] for n in FOOT_JOINTS], 2].min(axis=1)
    labels = stretch_labels(len(world), breaks)
    ground = np.array([np.median(feet_z[labels == k]) for k in range(labels.max() + 1)])[labels]
    offset = np.zeros((len(world), 1, 3))
    offset[..., :2] = -world[0, JOINT_INDEX["hips"], :2]
    offset[..., 0, 2] = -ground
    return world + offset, rotation
