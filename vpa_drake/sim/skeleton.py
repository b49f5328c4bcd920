"""An animated human skeleton in a Meshcat recording (spheres at joints, cylinders along bones)."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix

from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX

HUMAN_COLOUR = Rgba(0.2, 0.5, 0.9, 1.0)
# Recordings draw the human this far to the robot's left (m), so the two do not overlap.
SKELETON_OFFSET_M = np.array([0.0, 1.0, 0.0])


def bone_transform(a: np.ndarray, b: np.ndarray) -> RigidTransform:
    """Pose of a z-aligned cylinder centred between a and b, pointing from a to b."""
    d = b - a
    z = d / max(np.linalg.norm(d), 1e-9)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), (a + b) / 2)


def animate_skeleton(
    meshcat: Meshcat, joints: np.ndarray, times: np.ndarray, *, prefix: str = "human", colour: Rgba = HUMAN_COLOUR
) -> None:
    """Add a skeleton to the recording being made. joints: (T, 21, 3) world positions; times: (T,) s."""
    lengths = np.median(
        np.linalg.norm(
            joints[:, [JOINT_INDEX[b] for _, b in HUMAN_BONES]] - joints[:, [JOINT_INDEX[a] for a, _ in HUMAN_BONES]],
            axis=-1,
        ),
        axis=0,
    )
    for j in range(joints.shape[1]):
        meshcat.SetObject(f"{prefix}/joint{j}", Sphere(0.025), colour)
    for k, length in enumerate(lengths):
        meshcat.SetObject(f"{prefix}/bone{k}", Cylinder(0.012, max(float(length), 1e-3)), colour)
    for t, frame in zip(times, joints, strict=False):
        for j, p in enumerate(frame):
            meshcat.SetTransform(f"{prefix}/joint{j}", RigidTransform(p), time_in_recording=float(t))
        for k, (a, b) in enumerate(HUMAN_BONES):
            meshcat.SetTransform(
                f"{prefix}/bone{k}",
                bone_transform(frame[JOINT_INDEX[a]], frame[JOINT_INDEX[b]]),
                time_in_recording=float(t),
            )
