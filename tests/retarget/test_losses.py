"""BAE and the paper's losses: zero where they should be, positive otherwise, with gradients."""

import numpy as np
import torch

from vpa_drake import robot
from vpa_drake.kinematics import keypoints_from_qpos
from vpa_drake.retarget.losses import bae, latent_consistency, reconstruction, total, triplet

KP = {n: i for i, n in enumerate(robot.KEYPOINT_NAMES)}


def standing_keypoints() -> torch.Tensor:
    return torch.tensor(
        keypoints_from_qpos(robot.default_qpos())[None, 0] - robot.default_qpos()[:3], dtype=torch.float32
    )


def test_bae_of_identical_poses_is_zero():
    pose = standing_keypoints().repeat(3, 1, 1)
    assert torch.allclose(bae(pose, pose), torch.zeros(3), atol=1e-3)


def test_bae_of_a_mirrored_limb_is_large():
    pose = standing_keypoints()
    mirrored = pose.clone()
    # the left forearm flipped about the elbow: the bone now points the other way
    elbow, wrist = KP["left_elbow"], KP["left_wrist"]
    mirrored[:, wrist] = 2 * pose[:, elbow] - pose[:, wrist]
    one_bone = float(bae(pose, mirrored))
    assert one_bone > np.pi / 10 * 0.9  # one of ten bones at ~180 degrees
    # the whole left arm mirrored to the right side (y -> -y): several bones differ
    arm = mirrored.clone()
    for k in ("left_elbow", "left_wrist"):
        arm[:, KP[k], 1] = 2 * pose[:, KP["left_shoulder"], 1] - pose[:, KP[k], 1] - 0.4
    assert float(bae(pose, arm)) > 0.1


def test_triplet_is_zero_when_the_margin_holds_and_has_gradients_otherwise():
    a = torch.tensor([[1.0, 0.0]], requires_grad=True)
    near, far = torch.tensor([[0.9, 0.1]]), torch.tensor([[-1.0, 0.0]])
    assert float(triplet(a, near, far, 0.3).detach()) == 0.0
    loss = triplet(a, far, near, 0.3)
    assert float(loss.detach()) > 0.3
    loss.backward()
    assert a.grad.abs().sum() > 0


def test_reconstruction_and_latent_consistency_are_zero_for_equal_inputs_with_gradients():
    x = torch.randn(4, 14, 3, requires_grad=True)
    assert float(reconstruction(x, x.detach(), 0.1).detach()) == 0.0
    assert float(latent_consistency(x.detach().flatten(1), x.detach().flatten(1))) == 0.0
    rec = reconstruction(x, torch.zeros(4, 14, 3), 0.1)
    lat = latent_consistency(x.flatten(1), torch.zeros(4, 42))
    loss = total(torch.tensor(0.5), rec, lat)
    loss.backward()
    rec, lat, loss = float(rec.detach()), float(lat.detach()), float(loss.detach())
    assert rec > 0 and lat > 0 and x.grad.abs().sum() > 0
    assert np.isclose(loss, 9.3 * 0.5 + 4.7 * rec + lat, rtol=1e-5)
