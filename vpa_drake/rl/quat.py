"""Batched quaternion helpers (torch, wxyz, unit quaternions), shared by observations, rewards and metrics."""

from __future__ import annotations

import torch


def rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors v (..., 3) by the inverse of q (..., 4): world -> body frame."""
    w, xyz = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v - w * t + torch.cross(xyz, t, dim=-1)


def rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors v (..., 3) by q (..., 4): body -> world frame."""
    w, xyz = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v + w * t + torch.cross(xyz, t, dim=-1)


def roll_pitch_yaw(q: torch.Tensor) -> torch.Tensor:
    """Z-Y-X Euler angles (roll, pitch, yaw) of q (..., 4) -> (..., 3)."""
    w, x, y, z = q.unbind(-1)
    roll = torch.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = torch.asin(torch.clamp(2 * (w * y - z * x), -1.0, 1.0))
    yaw = torch.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return torch.stack((roll, pitch, yaw), dim=-1)


def rotate_inverse_heading(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """World vectors v (N, K, 3) in the heading (yaw-only) frame of q (N, 4): a rotation about z by -yaw."""
    w, x, y, z = q.unbind(-1)
    cos, sin = 1 - 2 * (y * y + z * z), 2 * (w * z + x * y)  # of the yaw, times a common factor r >= 0
    r = torch.sqrt(cos * cos + sin * sin)
    flat = r < 1e-9  # body x axis vertical: yaw undefined, taken as 0 (as atan2(0, 0))
    cos = torch.where(flat, 1.0, cos / r.clamp(min=1e-9))[:, None]
    sin = torch.where(flat, 0.0, sin / r.clamp(min=1e-9))[:, None]
    vx, vy = v[..., 0], v[..., 1]
    return torch.stack((cos * vx + sin * vy, cos * vy - sin * vx, v[..., 2]), dim=-1)


def angle_between(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """Rotation angle (rad) from q1 to q2 (..., 4) -> (...)."""
    dot = torch.abs((q1 * q2).sum(-1)).clamp(max=1.0)
    return 2.0 * torch.acos(dot)


def body_z(q: torch.Tensor) -> torch.Tensor:
    """The body z axis of q (..., 4) in the world frame (..., 3): the third column of its rotation matrix."""
    w, x, y, z = q.unbind(-1)
    return torch.stack((2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)), dim=-1)


def tilt_between(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """Angle (rad) between the body z axes of q1 and q2 (roll/pitch error, heading ignored)."""
    return torch.acos((body_z(q1) * body_z(q2)).sum(-1).clamp(-1.0, 1.0))


def nlerp(q1: torch.Tensor, q2: torch.Tensor, frac: torch.Tensor) -> torch.Tensor:
    """Normalised linear interpolation between q1 and q2 (..., 4) with weight frac (...,), shortest arc."""
    sign = torch.where((q1 * q2).sum(-1, keepdim=True) < 0, -1.0, 1.0)
    q = q1 + frac[..., None] * (sign * q2 - q1)
    return q / q.norm(dim=-1, keepdim=True)
