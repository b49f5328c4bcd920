"""Closed-form quaternion shortcuts agree with the general rotations they replace."""

import math

import torch

from vpa_drake.rl import quat


def _random_quats(n: int, seed: int) -> torch.Tensor:
    q = torch.randn(n, 4, generator=torch.Generator().manual_seed(seed))
    return q / q.norm(dim=-1, keepdim=True)


def test_heading_frame_is_the_inverse_yaw_rotation():
    q = _random_quats(512, 0)
    v = torch.randn(512, 14, 3, generator=torch.Generator().manual_seed(1))
    yaw = quat.roll_pitch_yaw(q)[:, 2]
    zero = torch.zeros_like(yaw)
    q_yaw = torch.stack((torch.cos(yaw / 2), zero, zero, torch.sin(yaw / 2)), dim=-1)
    expected = quat.rotate_inverse(q_yaw[:, None, :].expand(-1, 14, -1), v)
    assert torch.allclose(quat.rotate_inverse_heading(q, v), expected, atol=1e-5)
    # A pure yaw of 90 degrees maps world x to heading -y.
    q90 = torch.tensor([[math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)]])
    out = quat.rotate_inverse_heading(q90, torch.tensor([[[1.0, 0.0, 0.5]]]))
    assert torch.allclose(out, torch.tensor([[[0.0, -1.0, 0.5]]]), atol=1e-6)


def test_body_z_and_tilt_match_the_general_rotation():
    q1, q2 = _random_quats(512, 2), _random_quats(512, 3)
    z = torch.tensor([0.0, 0.0, 1.0]).expand(512, 3)
    assert torch.allclose(quat.body_z(q1), quat.rotate(q1, z), atol=1e-6)
    cos = (quat.rotate(q1, z) * quat.rotate(q2, z)).sum(-1).clamp(-1.0, 1.0)
    assert torch.allclose(quat.tilt_between(q1, q2), torch.acos(cos), atol=1e-3)  # acos is steep near 0 and pi
    assert torch.all(quat.tilt_between(q1, q1) < 2e-3)  # float32: acos(1 - 1e-7) = 5e-4
