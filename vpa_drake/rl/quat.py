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


def yaw_quat(q: torch.Tensor) -> torch.Tensor:
    """The heading (rotation about world z) part of q (..., 4)."""
    yaw = roll_pitch_yaw(q)[..., 2]
    zero = torch.zeros_like(yaw)
    return torch.stack((torch.cos(yaw / 2), zero, zero, torch.sin(yaw / 2)), dim=-1)


def angle_between(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """Rotation angle (rad) from q1 to q2 (..., 4) -> (...)."""
    dot = torch.abs((q1 * q2).sum(-1)).clamp(max=1.0)
    return 2.0 * torch.acos(dot)


def tilt_between(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """Angle (rad) between the body z axes of q1 and q2 (roll/pitch error, heading ignored)."""
    z = torch.zeros(q1.shape[:-1] + (3,), dtype=q1.dtype)
    z[..., 2] = 1.0
    cos = (rotate(q1, z) * rotate(q2, z)).sum(-1).clamp(-1.0, 1.0)
    return torch.acos(cos)


def nlerp(q1: torch.Tensor, q2: torch.Tensor, frac: torch.Tensor) -> torch.Tensor:
    """Normalised linear interpolation between q1 and q2 (..., 4) with weight frac (...,), shortest arc."""
    sign = torch.where((q1 * q2).sum(-1, keepdim=True) < 0, -1.0, 1.0)
    q = q1 + frac[..., None] * (sign * q2 - q1)
    return q / q.norm(dim=-1, keepdim=True)
