"""Small exact kinematics helpers: two-link analytic IK, rotations, smooth ramps (all vectorised over frames)."""

from __future__ import annotations

import numpy as np


def two_link_ik(
    root: np.ndarray, target: np.ndarray, upper: float, lower: float, hint: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Middle and end joints of a two-segment chain reaching toward `target` with exact segment lengths.

    root, target, hint: (T, 3). The middle joint (elbow, knee) bends toward `hint`. A target out of reach
    is pulled onto the reachable shell along the root-target line, so the lengths never change.
    Returns (middle, end), each (T, 3).
    """
    d = target - root
    dist = np.linalg.norm(d, axis=-1, keepdims=True)
    u = d / np.maximum(dist, 1e-9)
    dist = np.clip(dist, abs(upper - lower) + 1e-4, (upper + lower) * (1.0 - 1e-4))
    along = (upper**2 - lower**2 + dist**2) / (2.0 * dist)
    radius = np.sqrt(np.maximum(upper**2 - along**2, 0.0))
    n = hint - np.sum(hint * u, axis=-1, keepdims=True) * u
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-9)
    middle = root + along * u + radius * n
    end = root + dist * u
    return middle, end


def rot_x(angle: np.ndarray) -> np.ndarray:
    """Rotations about x, (T, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    o, z = np.ones_like(angle), np.zeros_like(angle)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def rot_y(angle: np.ndarray) -> np.ndarray:
    """Rotations about y, (T, 3, 3); a positive angle tips +z toward +x (leaning forward)."""
    c, s = np.cos(angle), np.sin(angle)
    o, z = np.ones_like(angle), np.zeros_like(angle)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rot_z(angle: np.ndarray) -> np.ndarray:
    """Rotations about z (heading), (T, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    o, z = np.ones_like(angle), np.zeros_like(angle)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def apply(rot: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """Rotate per-frame vectors: rot (T, 3, 3), vec (3,) or (T, 3) -> (T, 3)."""
    return np.einsum("tij,tj->ti", rot, np.broadcast_to(vec, rot.shape[:-1]))


def smoothstep(x: np.ndarray) -> np.ndarray:
    """C1 ramp from 0 (x <= 0) to 1 (x >= 1)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)
