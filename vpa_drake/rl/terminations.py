"""Named failures that end an episode, kept apart from time-outs (which bootstrap the value)."""

from __future__ import annotations

import torch

from vpa_drake.rl import quat
from vpa_drake.rl.config import Terminations


def pelvis_height(z: torch.Tensor, ref_z: torch.Tensor, limit: float) -> torch.Tensor:
    """The pelvis height differs from the reference's by more than `limit` (m)."""
    return (z - ref_z).abs() > limit


def orientation(q: torch.Tensor, ref_q: torch.Tensor, limit: float) -> torch.Tensor:
    """The root's tilt (roll/pitch) differs from the reference's by more than `limit` (rad)."""
    return quat.tilt_between(q, ref_q) > limit


def keypoint_deviation(kp: torch.Tensor, ref_kp: torch.Tensor, limit: float) -> torch.Tensor:
    """The mean keypoint distance to the reference exceeds `limit` (m)."""
    return (kp - ref_kp).norm(dim=-1).mean(-1) > limit


def failures(
    root_pos: torch.Tensor,
    root_quat: torch.Tensor,
    keypoints: torch.Tensor,
    ref_root_pos: torch.Tensor,
    ref_root_quat: torch.Tensor,
    ref_keypoints: torch.Tensor,
    cfg: Terminations,
) -> dict[str, torch.Tensor]:
    """Each named failure (N,) bool."""
    return {
        "pelvis_height": pelvis_height(root_pos[:, 2], ref_root_pos[:, 2], cfg.pelvis_height_error_m),
        "orientation": orientation(root_quat, ref_root_quat, cfg.orientation_error_rad),
        "keypoint_deviation": keypoint_deviation(keypoints, ref_keypoints, cfg.keypoint_deviation_m),
    }
