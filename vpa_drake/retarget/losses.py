"""The paper's losses: BAE (Eq. 1), triplet (Eq. 2), reconstruction (Eq. 3), latent consistency (Eq. 4),
total (Eq. 5)."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from vpa_drake.retarget.features import bone_directions


def bae(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Bone-direction angular error (Eq. 1): mean angle (rad) between matched BAE bones of two 14-keypoint
    poses (B, 14, 3) -> (B,). 0 for identical poses, up to pi for opposite bones."""
    u, v = bone_directions(a), bone_directions(b)
    sin = (torch.linalg.cross(u, v) ** 2).sum(-1).add(1e-12).sqrt()  # atan2 is exact near 0 and pi, unlike arccos
    return torch.atan2(sin, (u * v).sum(-1)).mean(-1)


def triplet(anchor: torch.Tensor, positive: torch.Tensor, negative: torch.Tensor, margin: float) -> torch.Tensor:
    """Triplet loss (Eq. 2): mean of max(0, |a - p| - |a - n| + margin) with Euclidean latent distances."""
    d_pos = (anchor - positive).norm(dim=-1)
    d_neg = (anchor - negative).norm(dim=-1)
    return torch.relu(d_pos - d_neg + margin).mean()


def reconstruction(predicted: torch.Tensor, target: torch.Tensor, unit: float) -> torch.Tensor:
    """Reconstruction loss (Eq. 3): mean squared keypoint error in units of `unit` metres."""
    return (((predicted - target) / unit) ** 2).sum(-1).mean()


def latent_consistency(z: torch.Tensor, z_again: torch.Tensor) -> torch.Tensor:
    """Latent consistency (Eq. 4): mean squared distance between a latent and its decode-re-encode."""
    return ((z - z_again) ** 2).sum(-1).mean()


@dataclass(frozen=True)
class LossWeights:
    """Eq. 5: total = triplet * L1 + reconstruction * L2 + latent * L3 (the paper's 9.3, 4.7, 1)."""

    triplet: float = 9.3
    reconstruction: float = 4.7
    latent: float = 1.0


def total(l1: torch.Tensor, l2: torch.Tensor, l3: torch.Tensor, weights: LossWeights = LossWeights()) -> torch.Tensor:
    """Total loss (Eq. 5)."""
    return weights.triplet * l1 + weights.reconstruction * l2 + weights.latent * l3
